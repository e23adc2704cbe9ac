//! Runs against what issue 39 found: bad or changed opponent genome files, a
//! deleted lock file.

use std::path::{Path, PathBuf};

use sos_soccer::{BotKind, MatchConfig};

use super::run::tests::bits;
use super::run::{resume, train, ResumeOverrides, RunOptions};
use super::run_dir::{lock_run_dir, LOCK_FILE};
use super::{TrainConfig, TrainError, CHECKPOINT_FILE, CONFIG_FILE, LOG_FILE};
use crate::opponents::OpponentsConfig;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sos-guarded-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// 8 genomes of hidden 2, Swiss games and 2 games each against chase, 4 generations.
fn small(name: &str) -> TrainConfig {
    TrainConfig {
        population: 8,
        generations: 4,
        hidden: 2,
        threads: 2,
        seed: 9,
        out_dir: tmp(name),
        opponents: OpponentsConfig {
            bots: vec![BotKind::Chase],
            games: 2,
            swiss_weight: 0.5,
            ..Default::default()
        },
        benchmark: crate::benchmark::BenchmarkConfig {
            every: 0,
            ..Default::default()
        },
        game: MatchConfig {
            max_cycles: 60,
            players_per_team: 5,
            ..Default::default()
        },
        ..Default::default()
    }
}

fn resume_plain(dir: &Path) -> Result<super::TrainOutcome, TrainError> {
    resume(
        dir,
        &ResumeOverrides::default(),
        None,
        RunOptions::default(),
    )
}

/// A genome of the run's shape saved in `dir` as `name`.
fn opponent_file(dir: &Path, name: &str, c: &TrainConfig, seed: u64) -> PathBuf {
    use rand::SeedableRng;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let g = c.ga.random_genome(c.shape(), &mut rng);
    std::fs::create_dir_all(dir).unwrap();
    let path = dir.join(name);
    g.save(&path).unwrap();
    path
}

#[test]
fn a_bad_opponent_file_is_refused_before_anything_is_written() {
    let files = tmp("opponent-files");
    let mut c = small("bad-opponent");
    let bad = files.join("broken.json");
    std::fs::create_dir_all(&files).unwrap();
    std::fs::write(&bad, "{ not a genome").unwrap();
    let wrong_shape = {
        let mut other = c.clone();
        other.hidden = 3;
        opponent_file(&files, "hidden3.json", &other, 1)
    };
    for path in [&bad, &wrong_shape, &files.join("missing.json")] {
        c.opponents.genomes = vec![path.clone()];
        let e = train(c.clone(), RunOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains(&path.display().to_string()), "{e}");
        // Before: checkpoint.json and config.toml were written, and the
        // corrected command was refused ("already holds a run").
        for f in [CHECKPOINT_FILE, CONFIG_FILE, LOG_FILE] {
            assert!(!c.out_dir.join(f).exists(), "{f} written for {e}");
        }
    }
    c.opponents.genomes = vec![opponent_file(&files, "good.json", &c, 2)];
    assert!(train(c.clone(), RunOptions::default()).unwrap().finished);
    for d in [&files, &c.out_dir] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

#[test]
fn a_changed_opponent_file_refuses_the_resume_and_the_original_resumes_bit_for_bit() {
    let files = tmp("changed-opponent-files");
    let mut c = small("changed-opponent");
    let path = opponent_file(&files, "rival.json", &c, 3);
    c.opponents.genomes = vec![path.clone()];
    let mut whole = c.clone();
    whole.out_dir = tmp("changed-opponent-whole");
    let uninterrupted = train(whole.clone(), RunOptions::default()).unwrap();
    let stop = RunOptions {
        stop_after: Some(2),
        ..Default::default()
    };
    assert!(train(c.clone(), stop).unwrap().stopped);
    let original = std::fs::read(&path).unwrap();
    let checkpoint = std::fs::read(c.out_dir.join(CHECKPOINT_FILE)).unwrap();
    // Another genome under the same name, as if edited between a kill and --resume.
    opponent_file(&files, "rival.json", &c, 4);
    let e = resume_plain(&c.out_dir).unwrap_err().to_string();
    assert!(
        e.contains(&format!("opponent genome {} changed", path.display()))
            && e.contains("sha256:")
            && !e.contains('\n'),
        "{e}"
    );
    // Refused before anything was written.
    assert_eq!(
        std::fs::read(c.out_dir.join(CHECKPOINT_FILE)).unwrap(),
        checkpoint
    );
    std::fs::write(&path, &original).unwrap();
    let resumed = resume_plain(&c.out_dir).unwrap();
    assert_eq!(bits(&resumed.champion), bits(&uninterrupted.champion));
    for d in [&files, &c.out_dir, &whole.out_dir] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

#[test]
fn deleting_the_lock_file_does_not_free_a_run_directory() {
    let dir = tmp("lock");
    let held = lock_run_dir(&dir).unwrap();
    std::fs::remove_file(dir.join(LOCK_FILE)).unwrap();
    // Before: the second trainer made a new lock file and locked that.
    let e = lock_run_dir(&dir).unwrap_err();
    let lock = format!("it holds the lock on {}", dir.join(LOCK_FILE).display());
    assert!(
        matches!(e, TrainError::Busy { .. }) && e.to_string().contains(&lock),
        "{e}"
    );
    drop(held);
    // Released with its holder (as when the process dies).
    drop(lock_run_dir(&dir).unwrap());
    std::fs::remove_dir_all(&dir).unwrap();
}
