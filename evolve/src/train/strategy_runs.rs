//! Runs with CMA-ES and OpenAI-ES: the same games and counts as the GA's,
//! deterministic on any thread count, `--resume` bit-identical with the
//! strategy's whole state in the checkpoint, and clear errors for bad settings.

use std::path::{Path, PathBuf};

use sos_soccer::{BotKind, MatchConfig};

use super::checkpoint::checksum_of;
use super::run::tests::{bits, log_without_timings};
use super::run::{resume, train, ResumeOverrides, RunOptions};
use super::{TrainConfig, CHECKPOINT_FILE, PREV_CHECKPOINT_FILE};
use crate::opponents::OpponentsConfig;
use crate::ranking::swiss;
use crate::strategy::StrategyKind;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sos-strategy-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// A small run of `strategy`: 8 candidates of hidden 2, Swiss games and 2
/// games each against chase, 6 generations.
fn small(name: &str, strategy: StrategyKind, threads: usize) -> TrainConfig {
    TrainConfig {
        population: 8,
        generations: 6,
        hidden: 2,
        threads,
        seed: 5,
        out_dir: tmp(name),
        hall_of_fame_interval: 2,
        checkpoint_interval: 4,
        strategy,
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

fn checkpoint(dir: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(dir.join(CHECKPOINT_FILE)).unwrap()).unwrap()
}

/// The log without its wall-clock fields.
fn log(dir: &Path) -> Vec<serde_json::Value> {
    log_without_timings(&dir.join(super::LOG_FILE))
}

#[test]
fn each_strategy_plays_the_ga_s_games_on_any_thread_count_and_resumes_bit_identically() {
    let ga = train(small("ga", StrategyKind::Ga, 2), RunOptions::default()).unwrap();
    // The GA's checkpoint holds no strategy state (its state is its population).
    assert!(checkpoint(&ga.run_dir).get("strategy").is_none());
    for (kind, name) in [
        (StrategyKind::Cmaes, "cmaes"),
        (StrategyKind::OpenaiEs, "openai-es"),
    ] {
        let c = small(name, kind, 2);
        let whole = train(c.clone(), RunOptions::default()).unwrap();
        // The same games as the GA: Swiss rounds of 8 and 8 x 2 chase games a generation.
        assert_eq!(whole.games_total, 6 * (swiss::games(8) as u64 + 16));
        assert_eq!(whole.games_total, ga.games_total);
        // A strategy of its own: other genomes than the GA's.
        assert_ne!(bits(&whole.champion), bits(&ga.champion));
        let state = checkpoint(&whole.run_dir)["strategy"].clone();
        assert_eq!(state["kind"], name);
        // One thread: the same bits.
        let mut one = c.clone();
        one.threads = 1;
        one.out_dir = tmp(&format!("{name}-one"));
        let single = train(one.clone(), RunOptions::default()).unwrap();
        assert_eq!(bits(&single.champion), bits(&whole.champion));
        assert_eq!(log(&single.run_dir), log(&whole.run_dir));
        // Stopped after 3 generations (no checkpoint multiple), then resumed.
        let mut part = c.clone();
        part.out_dir = tmp(&format!("{name}-part"));
        let first = train(
            part.clone(),
            RunOptions {
                stop_after: Some(3),
                ..Default::default()
            },
        )
        .unwrap();
        assert!(first.stopped);
        let stopped_state = checkpoint(&part.out_dir)["strategy"].clone();
        assert_ne!(stopped_state, state, "the state moves with the generations");
        let second = resume(
            &part.out_dir,
            &ResumeOverrides::default(),
            None,
            RunOptions::default(),
        )
        .unwrap();
        assert!(second.finished);
        assert_eq!(bits(&second.champion), bits(&whole.champion));
        assert_eq!(log(&second.run_dir), log(&whole.run_dir));
        let (a, b) = (checkpoint(&whole.run_dir), checkpoint(&second.run_dir));
        assert_eq!(a["strategy"], b["strategy"]);
        assert_eq!(a["population"], b["population"]);
        for d in [&c.out_dir, &one.out_dir, &part.out_dir] {
            std::fs::remove_dir_all(d).unwrap();
        }
    }
    std::fs::remove_dir_all(&ga.run_dir).unwrap();
}

#[test]
fn a_checkpoint_whose_strategy_state_is_missing_or_damaged_is_refused() {
    let c = small("damaged", StrategyKind::Cmaes, 1);
    train(
        c.clone(),
        RunOptions {
            stop_after: Some(2),
            ..Default::default()
        },
    )
    .unwrap();
    std::fs::remove_file(c.out_dir.join(PREV_CHECKPOINT_FILE)).unwrap();
    let path = c.out_dir.join(CHECKPOINT_FILE);
    let good = std::fs::read(&path).unwrap();
    // Each edit sealed with a new checksum: the content is what is refused.
    let refused = |edit: &dyn Fn(&mut serde_json::Value), why: &str| {
        let mut v: serde_json::Value = serde_json::from_slice(&good).unwrap();
        edit(&mut v);
        v["checksum"] = checksum_of(&v).into();
        std::fs::write(&path, v.to_string()).unwrap();
        let e = resume(
            &c.out_dir,
            &ResumeOverrides::default(),
            None,
            RunOptions::default(),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("damaged checkpoint") && e.contains(why), "{e}");
    };
    refused(
        &|v| {
            v.as_object_mut().unwrap().remove("strategy");
        },
        "no `strategy` state, but its config's strategy is cmaes",
    );
    refused(
        &|v| v["config"]["strategy"] = "ga".into(),
        "a `strategy` state, but its config's strategy is ga",
    );
    refused(
        &|v| v["config"]["strategy"] = "openai-es".into(),
        "the strategy state is cmaes, the run's strategy is openai-es",
    );
    refused(
        &|v| {
            v["strategy"]["mean"].as_array_mut().unwrap().pop();
        },
        "`mean` has 119 values, expected 120",
    );
    refused(
        &|v| v["strategy"]["sigma"] = (-1.0).into(),
        "`sigma` is -1, expected a number > 0",
    );
    // Untouched, it resumes.
    std::fs::write(&path, &good).unwrap();
    assert!(
        resume(
            &c.out_dir,
            &ResumeOverrides::default(),
            None,
            RunOptions::default()
        )
        .unwrap()
        .finished
    );
    std::fs::remove_dir_all(&c.out_dir).unwrap();
}

#[test]
fn a_resume_may_not_change_the_strategy_or_its_settings() {
    let c = small("change", StrategyKind::OpenaiEs, 1);
    train(
        c.clone(),
        RunOptions {
            stop_after: Some(1),
            ..Default::default()
        },
    )
    .unwrap();
    let mut other = c.clone();
    other.strategy = StrategyKind::Cmaes;
    let e = resume(
        &c.out_dir,
        &ResumeOverrides::default(),
        Some(&other),
        RunOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("`strategy` cannot change when resuming") && e.contains("openai-es"),
        "{e}"
    );
    let mut other = c.clone();
    other.openai_es.sigma = 0.5;
    let e = resume(
        &c.out_dir,
        &ResumeOverrides::default(),
        Some(&other),
        RunOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("`openai_es` cannot change"), "{e}");
    std::fs::remove_dir_all(&c.out_dir).unwrap();
}

#[test]
fn bad_strategy_settings_name_the_key_and_what_is_allowed() {
    let check = |toml_text: &str, expected: &str| {
        let e = match toml::from_str::<TrainConfig>(toml_text) {
            Err(e) => e.to_string(),
            Ok(c) => c.validate().unwrap_err().to_string(),
        };
        assert!(e.contains(expected), "{toml_text}: {e}");
    };
    check(
        "strategy = \"cma\"",
        "unknown variant `cma`, expected one of `ga`, `cmaes`, `openai-es`",
    );
    check(
        "strategy = \"cmaes\"\n[cmaes]\nsigma0 = -1.0",
        "invalid option `cmaes.sigma0` = -1: expected a number in (0, 1e6]",
    );
    check(
        "strategy = \"cmaes\"\npopulation = 20\n[cmaes]\nmu = 21",
        "invalid option `cmaes.mu` = 21: expected 0 (floor(population / 2)) or an integer in 1..=20",
    );
    check(
        "strategy = \"cmaes\"\nhidden = 30",
        "invalid option `hidden` = 30: expected an integer in 0..=21 with strategy = \"cmaes\"",
    );
    check("[cmaes]\nsigma = 1.0", "unknown field `sigma`");
    check(
        "strategy = \"openai-es\"\npopulation = 7",
        "invalid option `population` = 7: expected an even number with strategy = \"openai-es\"",
    );
    check(
        "strategy = \"openai-es\"\n[openai_es]\nbeta2 = 1.0",
        "invalid option `openai_es.beta2` = 1: expected a number in [0, 1)",
    );
    check(
        "strategy = \"openai-es\"\n[openai_es]\nlearning_rate = 0.0",
        "invalid option `openai_es.learning_rate` = 0: expected a number in (0, 1e6]",
    );
    // What a strategy needs of the population only when it is the run's
    // strategy; every table's ranges always (a NaN does not read back equal).
    let c: TrainConfig = toml::from_str("population = 7\n[openai_es]\nsigma = 0.5").unwrap();
    c.validate().unwrap();
    check(
        "strategy = \"ga\"\n[cmaes]\nsigma0 = nan",
        "invalid option `cmaes.sigma0` = NaN: expected a number in (0, 1e6]",
    );
    // The written config reads back with the strategy.
    let c: TrainConfig = toml::from_str("strategy = \"openai-es\"").unwrap();
    assert_eq!(c.strategy, StrategyKind::OpenaiEs);
    let back: TrainConfig = toml::from_str(&c.to_toml()).unwrap();
    assert_eq!(back, c);
}
