//! Fuzzing of the files the trainer reads (issue 8, item 2): genome JSON
//! (`Genome::load`), the trainer's TOML config (`TrainConfig::from_toml_file`)
//! and checkpoints (`train::checkpoint_generation`, `train::resume`).
//! Valid files are damaged (see `rust/core/tests/common/mutate.rs`); every
//! input gives Ok or an Err whose message names the file, never a panic.
//! A damaged newest checkpoint never costs the previous one: resume falls
//! back to it, leaves it byte for byte as it was, and reaches the champion of
//! an uninterrupted run.
//!
//! Counts go to stderr (`cargo test --release -p sos-evolve --test fuzz_files -- --nocapture`);
//! `SOS_FUZZ_CASES=N` sets the cases per property.

#[path = "../../rust/core/tests/common/mutate.rs"]
mod mutate;

use std::cell::{Cell, RefCell};
use std::fs;
use std::path::{Path, PathBuf};

use mutate::{
    apply_json_case, apply_toml_case, check_message, json_case, runner, toml_case, Tally,
};
use proptest::prelude::*;
use rand::SeedableRng;
use sos_evolve::train::{self, ResumeOverrides, RunOptions};
use sos_evolve::{GaConfig, Genome, Player, Shape, TrainConfig};
use sos_soccer::MatchConfig;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sos-fuzz-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

fn tiny_game() -> MatchConfig {
    MatchConfig {
        players_per_team: 1,
        max_cycles: 8,
        ..Default::default()
    }
}

#[test]
fn fuzz_genome_files() {
    let dir = tmp("genome");
    let path = dir.join("champion.json");
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let genome = GaConfig::default().random_genome(Shape::new(2).unwrap(), &mut rng);
    let valid: serde_json::Value = serde_json::from_str(&genome.to_json()).unwrap();
    let mut player = Player::new(tiny_game()).unwrap();
    let tally = RefCell::new(Tally::default());
    let too_large = Cell::new(0u64);
    let mut r = runner(3000, 3);
    r.run(&json_case(), |case| {
        let mut tally = tally.borrow_mut();
        tally.cases += 1;
        let (bytes, touched) = apply_json_case(&valid, &case);
        fs::write(&path, &bytes).unwrap();
        match Genome::load(&path) {
            Ok(g) => {
                tally.accepted += 1;
                prop_assert_eq!(g.genes.len(), g.shape.genes());
                prop_assert!(g.genes.iter().all(|x| x.is_finite()));
                // It plays, and writes back to itself.
                let mut p = Player::new(tiny_game()).unwrap();
                p.play(&g, &genome, 1).unwrap();
                let again = Genome::from_json(&g.to_json(), &path).unwrap();
                prop_assert_eq!(again, g);
            }
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(
                    msg.contains(&*path.to_string_lossy()),
                    "no path in: {}",
                    msg
                );
                if msg.contains("more than any genome file holds") {
                    // Grown past the largest genome (a 20 000-element array, a
                    // 100 000-character string): refused by its size, unparsed.
                    tally.rejected += 1;
                    too_large.set(too_large.get() + 1);
                } else {
                    check_message(&mut tally, &msg, &touched, case.byte_ops.is_empty())?;
                }
            }
        }
        Ok(())
    })
    .unwrap();
    player.play(&genome, &genome, 0).unwrap();
    tally.borrow().report("genome JSON");
    eprintln!(
        "fuzz genome JSON: {} of the rejections were by size",
        too_large.get()
    );
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn fuzz_train_config_toml() {
    let dir = tmp("toml");
    let path = dir.join("train.toml");
    let valid = TrainConfig {
        game: tiny_game(),
        ..Default::default()
    }
    .to_toml();
    let tally = RefCell::new(Tally::default());
    let valid_after = Cell::new(0u64);
    let mut r = runner(3000, 4);
    r.run(&toml_case(), |case| {
        let mut tally = tally.borrow_mut();
        tally.cases += 1;
        let (bytes, touched) = apply_toml_case(&valid, &case);
        fs::write(&path, &bytes).unwrap();
        match TrainConfig::from_toml_file(&path) {
            Ok(c) => match c.validate() {
                Ok(()) => {
                    tally.accepted += 1;
                    valid_after.set(valid_after.get() + 1);
                    let _ = c.shape();
                    let back: TrainConfig = toml::from_str(&c.to_toml()).unwrap();
                    prop_assert_eq!(back, c);
                }
                Err(e) => {
                    // Parsed but out of range: the message names the option.
                    let msg = e.to_string();
                    prop_assert!(msg.contains('`') || msg.contains("invalid"), "{}", msg);
                    check_message(&mut tally, &msg, &touched, false)?;
                }
            },
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(
                    msg.contains(&*path.to_string_lossy()),
                    "no path in: {}",
                    msg
                );
                check_message(&mut tally, &msg, &touched, case.byte_ops.is_empty())?;
            }
        }
        Ok(())
    })
    .unwrap();
    tally.borrow().report("trainer TOML config");
    fs::remove_dir_all(&dir).unwrap();
}

/// A finished tiny run with a checkpoint every generation: checkpoint.json
/// (generation 3) and checkpoint.prev.json (generation 2).
fn finished_run(dir: &Path) -> TrainConfig {
    let config = TrainConfig {
        population: 4,
        generations: 3,
        hidden: 1,
        seed: 9,
        threads: 1,
        out_dir: dir.to_path_buf(),
        hall_of_fame_interval: 1,
        checkpoint_interval: 1,
        game: tiny_game(),
        ..Default::default()
    };
    train::train(config.clone(), RunOptions::default()).unwrap();
    config
}

fn copy_dir(from: &Path, to: &Path) {
    let _ = fs::remove_dir_all(to);
    fs::create_dir_all(to).unwrap();
    for e in fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &to.join(e.file_name()));
        } else {
            fs::copy(e.path(), to.join(e.file_name())).unwrap();
        }
    }
}

#[test]
fn fuzz_checkpoints() {
    let root = tmp("checkpoint");
    let good = root.join("good");
    finished_run(&good);
    let champion = fs::read(good.join("champion.json")).unwrap();
    let cp_text = fs::read_to_string(good.join("checkpoint.json")).unwrap();
    let prev = fs::read(good.join("checkpoint.prev.json")).unwrap();
    let valid: serde_json::Value = serde_json::from_str(&cp_text).unwrap();
    assert_eq!(valid["next_generation"], 3);
    let case_dir = root.join("case");
    let tally = RefCell::new(Tally::default());
    let (fell_back, resumed, alone) = (Cell::new(0u64), Cell::new(0u64), Cell::new(0u64));
    let mut r = runner(1000, 5);
    r.run(&(json_case(), 0u8..4), |(case, k)| {
        let mut tally = tally.borrow_mut();
        tally.cases += 1;
        let (bytes, touched) = apply_json_case(&valid, &case);
        copy_dir(&good, &case_dir);
        let cp = case_dir.join("checkpoint.json");
        fs::write(&cp, &bytes).unwrap();
        if k == 0 {
            // Without a previous checkpoint: a clear error naming the file.
            alone.set(alone.get() + 1);
            fs::remove_file(case_dir.join("checkpoint.prev.json")).unwrap();
            match train::checkpoint_generation(&case_dir) {
                Ok(_) => tally.accepted += 1,
                Err(e) => {
                    let msg = e.to_string();
                    prop_assert!(msg.contains(&*cp.to_string_lossy()), "no path in: {}", msg);
                    check_message(&mut tally, &msg, &touched, case.byte_ops.is_empty())?;
                }
            }
            return Ok(());
        }
        // With the previous one: always resumable, and the previous one untouched.
        let (from, generation) = train::checkpoint_generation(&case_dir)
            .map_err(|e| TestCaseError::fail(format!("not resumable: {e}")))?;
        prop_assert_eq!(
            fs::read(case_dir.join("checkpoint.prev.json")).unwrap(),
            prev.clone()
        );
        if from.ends_with("checkpoint.json") {
            tally.accepted += 1;
            return Ok(());
        }
        tally.rejected += 1;
        fell_back.set(fell_back.get() + 1);
        prop_assert_eq!(generation, 2);
        // One fallback in 32 is resumed for real (its warning collected, not
        // printed): it must reach the uninterrupted run's champion.
        if fell_back.get() % 32 == 1 {
            resumed.set(resumed.get() + 1);
            let warnings = std::sync::Mutex::new(Vec::new());
            let out = train::resume(
                &case_dir,
                &ResumeOverrides::default(),
                None,
                RunOptions {
                    warnings: train::Warnings::Collect(&warnings),
                    ..RunOptions::default()
                },
            )
            .map_err(|e| TestCaseError::fail(format!("resume failed: {e}")))?;
            let warnings = warnings.into_inner().unwrap();
            prop_assert_eq!(warnings.len(), 1);
            prop_assert!(warnings[0].contains("resuming from the previous checkpoint"));
            prop_assert!(out.finished);
            prop_assert_eq!(
                fs::read(case_dir.join("champion.json")).unwrap(),
                champion.clone()
            );
            // The damaged file is kept aside, the good one back in place.
            prop_assert_eq!(
                fs::read(case_dir.join("checkpoint.damaged.json")).unwrap(),
                bytes
            );
            prop_assert_eq!(train::checkpoint_generation(&case_dir).unwrap().1, 3);
        }
        Ok(())
    })
    .unwrap();
    let t = tally.borrow();
    eprintln!(
        "fuzz checkpoint: {} cases; {} without a previous checkpoint ({} of all rejected with an error naming the file); \
         with one: {} fell back to it, {} of those resumed to the uninterrupted champion",
        t.cases,
        alone.get(),
        t.rejected - fell_back.get(),
        fell_back.get(),
        resumed.get()
    );
    fs::remove_dir_all(&root).unwrap();
}
