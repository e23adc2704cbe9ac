//! Fuzzing of the files the simulator reads (issue 8, item 2): match config
//! JSON (`MatchConfig::from_json`) and replays (`Replay::from_bytes` /
//! `Replay::load`, plain and gzip). Valid files are damaged (see
//! `common/mutate.rs`); every input must give Ok or an Err with a message,
//! never a panic, and whatever is accepted must be usable: a config starts
//! and steps a match, a replay draws every frame and verifies without panic.
//!
//! Counts go to stderr (`cargo test --release --test fuzz_files -- --nocapture`);
//! `SOS_FUZZ_CASES=N` sets the cases per property.

#[path = "common/mutate.rs"]
mod mutate;

use std::cell::{Cell, RefCell};
use std::io::Write;
use std::path::PathBuf;

use mutate::{
    apply_bytes, apply_json_case, byte_op, check_message, check_message_or_count, json_case,
    runner, JsonCase, Tally,
};
use proptest::prelude::*;
use sos_soccer::{Match, MatchConfig, Replay, ReplayError};

fn small_config() -> MatchConfig {
    MatchConfig {
        players_per_team: 2,
        max_cycles: 12,
        noise: true,
        ..Default::default()
    }
}

/// Starts and steps an accepted config: it must not panic.
fn exercise(config: &MatchConfig) {
    let mut m = Match::new(config.clone(), 3).expect("a validated config starts a match");
    let actions = vec![50.0f32; config.num_players() * 4];
    for _ in 0..config.max_cycles.min(3) {
        m.step(&actions).unwrap();
    }
    assert!(m.observations().iter().all(|o| o.is_finite()) || config.max_distance.is_infinite());
}

#[test]
fn fuzz_match_config_json() {
    let tally = RefCell::new(Tally::default());
    let valids = [
        serde_json::to_value(MatchConfig::default()).unwrap(),
        serde_json::to_value(small_config()).unwrap(),
    ];
    let mut r = runner(3000, 1);
    r.run(&(json_case(), any::<bool>()), |(case, second)| {
        let mut tally = tally.borrow_mut();
        tally.cases += 1;
        let valid = &valids[usize::from(second)];
        let (bytes, touched) = apply_json_case(valid, &case);
        let Ok(text) = std::str::from_utf8(&bytes) else {
            // Files are read as UTF-8 text first (read_to_string), which fails cleanly.
            tally.rejected += 1;
            return Ok(());
        };
        match MatchConfig::from_json(text) {
            Ok(config) => {
                tally.accepted += 1;
                config.validate().unwrap();
                let back = MatchConfig::from_json(&config.to_json()).unwrap();
                prop_assert_eq!(&back, &config);
                if config.max_cycles <= 10_000 {
                    exercise(&config);
                }
            }
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(msg.contains("config option"), "{}", msg);
                check_message(&mut tally, &msg, &touched, case.byte_ops.is_empty())?;
            }
        }
        Ok(())
    })
    .unwrap();
    tally.borrow().report("match config JSON");
}

fn sample_replay() -> Replay {
    let mut k = 0u32;
    Replay::play(small_config(), 11, |_, actions| {
        for a in actions.iter_mut() {
            k = k.wrapping_mul(1_103_515_245).wrapping_add(12_345);
            *a = (k >> 16) as f32 / 65_536.0 * 200.0 - 100.0;
        }
    })
    .unwrap()
}

fn gzip(bytes: &[u8]) -> Vec<u8> {
    let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    enc.write_all(bytes).unwrap();
    enc.finish().unwrap()
}

/// Reads an accepted replay every way the viewer and `verify` do.
fn exercise_replay(replay: &Replay) {
    for c in 0..replay.num_frames() + 1 {
        let _ = replay.state_at(c);
    }
    // Either it reproduces or it says where it diverged; never a panic.
    let _ = replay.verify();
}

#[derive(Clone, Debug)]
enum ReplayCase {
    /// The JSON damaged, stored plain or gzip-compressed.
    Json(JsonCase, bool),
    /// The gzip-compressed bytes damaged.
    Gzip(Vec<mutate::ByteOp>),
}

#[test]
fn fuzz_replay_files() {
    let valid = sample_replay();
    valid.verify().unwrap();
    let value: serde_json::Value = serde_json::from_str(&valid.to_json()).unwrap();
    let gz = valid.to_bytes(true);
    let dir = std::env::temp_dir().join(format!("sos-fuzz-replay-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file: PathBuf = dir.join("damaged.replay.json.gz");
    let tally = RefCell::new(Tally::default());
    let via_file = Cell::new(0u64);
    let strategy = (
        prop_oneof![
            3 => (json_case(), any::<bool>()).prop_map(|(c, z)| ReplayCase::Json(c, z)),
            1 => prop::collection::vec(byte_op(), 1..4).prop_map(ReplayCase::Gzip),
        ],
        0u8..8,
    );
    let mut r = runner(2500, 2);
    r.run(&strategy, |(case, k)| {
        let mut tally = tally.borrow_mut();
        tally.cases += 1;
        let (bytes, touched, value_only) = match &case {
            ReplayCase::Json(c, z) => {
                let (b, t) = apply_json_case(&value, c);
                (if *z { gzip(&b) } else { b }, t, c.byte_ops.is_empty())
            }
            ReplayCase::Gzip(ops) => {
                let mut b = gz.clone();
                for op in ops {
                    apply_bytes(&mut b, op);
                }
                (b, vec![], false)
            }
        };
        // One case in 8 goes through a file, whose path the error must name.
        let result = if k == 0 {
            via_file.set(via_file.get() + 1);
            std::fs::write(&file, &bytes).unwrap();
            Replay::load(&file)
        } else {
            Replay::from_bytes(&bytes)
        };
        match result {
            Ok(replay) => {
                tally.accepted += 1;
                replay.check().unwrap();
                exercise_replay(&replay);
            }
            Err(e) => {
                let msg = e.to_string();
                if k == 0 && matches!(e, ReplayError::Damaged(_) | ReplayError::NotAReplay(_)) {
                    prop_assert!(msg.contains(&*file.to_string_lossy()), "{}", msg);
                }
                // Replay errors from a parsed document name the file (via load)
                // but serde's type errors not the field: counted, not failed.
                check_message_or_count(&mut tally, &msg, &touched, value_only, false)?;
            }
        }
        Ok(())
    })
    .unwrap();
    tally.borrow().report("replay (JSON and gzip)");
    eprintln!(
        "fuzz replay: {} of them read from a file with Replay::load",
        via_file.get()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn hostile_replays_and_configs_are_errors() {
    let deep = format!("{}{}", "[".repeat(100_000), "]".repeat(100_000));
    let deep_obj = format!("{}1{}", "{\"a\":".repeat(100_000), "}".repeat(100_000));
    // (`[]` is left out: serde reads a struct from a JSON array too, so `[]` is
    // the default config; see RELIABILITY.md.)
    for text in [
        deep.as_str(),
        deep_obj.as_str(),
        "",
        "null",
        "1e999",
        "{\"a\": NaN}",
    ] {
        let Err(e) = MatchConfig::from_json(text) else {
            panic!("accepted as a match config: {:.40}", text)
        };
        assert!(e.to_string().contains("config option"), "{e}");
        assert!(Replay::from_bytes(text.as_bytes()).is_err());
        assert!(Replay::from_bytes(&gzip(text.as_bytes())).is_err());
    }
    // 64 MiB of zeros in a small gzip: refused as not JSON, without a panic.
    let bomb = gzip(&vec![0u8; 64 << 20]);
    assert!(bomb.len() < 1 << 20);
    let e = Replay::from_bytes(&bomb).unwrap_err();
    assert!(
        e.to_string().contains("JSON") || e.to_string().contains("replay"),
        "{e}"
    );
    // A gzip header alone, and a truncated stream.
    let gz = sample_replay().to_bytes(true);
    for cut in [2, 10, 18, gz.len() / 2, gz.len() - 1] {
        let e = Replay::from_bytes(&gz[..cut]).unwrap_err();
        assert!(e.to_string().contains("gzip"), "{e}");
    }
}
