//! Runs with CMA-ES and OpenAI-ES: the same games and counts as the GA's,
//! deterministic on any thread count, `--resume` bit-identical with the
//! strategy's whole state in the checkpoint, and clear errors for bad settings.

use std::path::{Path, PathBuf};

use sos_soccer::{BotKind, MatchConfig};

use super::checkpoint::{checksum_of, load_checkpoint, write_checkpoint};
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
        "`sigma` is -1, expected a number in [1e-12, 1e6]",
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
        "invalid option `cmaes.sigma0` = -1: expected a number in [1e-12, 1e6] (the range CMA-ES keeps its step size in)",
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
        "invalid option `openai_es.learning_rate` = 0: expected a number in [1e-12, 1e6]",
    );
    // What a strategy needs of the population only when it is the run's
    // strategy; every table's ranges always (a NaN does not read back equal).
    let c: TrainConfig = toml::from_str("population = 7\n[openai_es]\nsigma = 0.5").unwrap();
    c.validate().unwrap();
    check(
        "strategy = \"ga\"\n[cmaes]\nsigma0 = nan",
        "invalid option `cmaes.sigma0` = NaN: expected a number in [1e-12, 1e6]",
    );
    // The written config reads back with the strategy.
    let c: TrainConfig = toml::from_str("strategy = \"openai-es\"").unwrap();
    assert_eq!(c.strategy, StrategyKind::OpenaiEs);
    let back: TrainConfig = toml::from_str(&c.to_toml()).unwrap();
    assert_eq!(back, c);
}

#[test]
fn in_range_settings_that_could_not_work_are_refused_with_the_key_the_value_and_the_range() {
    // Issue 39: each passed validation, then panicked (NaN genes) or, for
    // sigma = 1e-300, wrote an infinity into the checkpoint.
    for (table, expected) in [
        (
            "strategy = \"cmaes\"\n[cmaes]\nweight_scale = 1e-310",
            "invalid option `cmaes.weight_scale` = 1e-310: expected a number in [1e-6, 1e6] (a smaller scale puts the genes out of the search's reach)",
        ),
        (
            "strategy = \"cmaes\"\n[cmaes]\nbias_scale = 5e-324",
            "invalid option `cmaes.bias_scale` = 5e-324: expected a number in [1e-6, 1e6]",
        ),
        (
            "strategy = \"cmaes\"\n[cmaes]\nsigma0 = 5e-324",
            "invalid option `cmaes.sigma0` = 5e-324: expected a number in [1e-12, 1e6]",
        ),
        (
            "strategy = \"openai-es\"\n[openai_es]\nsigma = 5e-324",
            "invalid option `openai_es.sigma` = 5e-324: expected a number in [1e-12, 1e6] (a narrower noise makes the gradient (x - mean) / sigma overflow)",
        ),
        (
            "strategy = \"openai-es\"\n[openai_es]\nsigma = 1e-300",
            "invalid option `openai_es.sigma` = 1e-300: expected a number in [1e-12, 1e6]",
        ),
        (
            "strategy = \"openai-es\"\n[openai_es]\nweight_scale = 5e-324",
            "invalid option `openai_es.weight_scale` = 5e-324: expected a number in [1e-6, 1e6]",
        ),
        (
            "strategy = \"openai-es\"\n[openai_es]\nepsilon = 1e-320",
            "invalid option `openai_es.epsilon` = 1e-320: expected a number in [1e-12, 1e6]",
        ),
    ] {
        let c: TrainConfig = toml::from_str(table).unwrap();
        let e = c.validate().unwrap_err().to_string();
        assert!(e.contains(expected) && !e.contains('\n'), "{table}: {e}");
    }
    // The edges themselves train.
    for (kind, name) in [
        (StrategyKind::Cmaes, "edge-cmaes"),
        (StrategyKind::OpenaiEs, "edge-es"),
    ] {
        let mut c = small(name, kind, 1);
        c.generations = 3;
        c.cmaes.sigma0 = 1e-12;
        c.cmaes.weight_scale = 1e-6;
        c.cmaes.bias_scale = 1e6;
        c.openai_es.sigma = 1e-12;
        c.openai_es.learning_rate = 1e6;
        c.openai_es.epsilon = 1e-12;
        c.openai_es.weight_scale = 1e6;
        c.openai_es.bias_scale = 1e-6;
        assert!(train(c.clone(), RunOptions::default()).unwrap().finished);
        std::fs::remove_dir_all(&c.out_dir).unwrap();
    }
}

/// A run of `kind` stopped after 2 generations, without its previous
/// checkpoint (so a refused one is not replaced by it).
fn stopped_run(name: &str, kind: StrategyKind) -> TrainConfig {
    let c = small(name, kind, 1);
    let stop = RunOptions {
        stop_after: Some(2),
        ..Default::default()
    };
    assert!(train(c.clone(), stop).unwrap().stopped);
    std::fs::remove_file(c.out_dir.join(PREV_CHECKPOINT_FILE)).unwrap();
    c
}

/// Resumes `dir` from its checkpoint edited by `edit`: sealed with a new
/// checksum (version 2) or as a version 1 file without one.
fn resume_edited(
    dir: &Path,
    good: &[u8],
    seal: bool,
    edit: &dyn Fn(&mut serde_json::Value),
) -> Result<super::TrainOutcome, super::TrainError> {
    let mut v: serde_json::Value = serde_json::from_slice(good).unwrap();
    edit(&mut v);
    if seal {
        v["checksum"] = checksum_of(&v).into();
    } else {
        v.as_object_mut().unwrap().remove("checksum");
        v["version"] = 1.into();
    }
    std::fs::write(dir.join(CHECKPOINT_FILE), v.to_string()).unwrap();
    resume(
        dir,
        &ResumeOverrides::default(),
        None,
        RunOptions::default(),
    )
}

#[test]
fn strategy_states_that_would_overflow_are_refused_when_read_naming_the_field() {
    // Issue 39: each passed the load checks (sealed anew, or a version 1 file
    // with no seal at all), then panicked.
    let cmaes = stopped_run("bounds-cmaes", StrategyKind::Cmaes);
    let es = stopped_run("bounds-es", StrategyKind::OpenaiEs);
    type Edit = fn(&mut serde_json::Value);
    let cases: [(&TrainConfig, bool, Edit, &str); 7] = [
        (
            &cmaes,
            true,
            |v| v["strategy"]["sigma"] = 5e-324.into(),
            "`sigma` is 5e-324, expected a number in [1e-12, 1e6]",
        ),
        (
            &cmaes,
            true,
            |v| v["strategy"]["eigenvectors"][3] = 1e300.into(),
            "`eigenvectors`[3] is 1e300, expected a number in [-1.000001, 1.000001]",
        ),
        (
            &cmaes,
            true,
            |v| v["strategy"]["axis_lengths"][0] = 0.0.into(),
            "`axis_lengths`[0] is 0, expected a number in [1e-100, 1e50]",
        ),
        (
            &es,
            true,
            |v| v["strategy"]["mean"][0] = 1e308.into(),
            "`mean`[0] is 1e308, expected a number in [-1e12, 1e12]",
        ),
        (
            &es,
            true,
            |v| v["strategy"]["adam_m"][1] = (-1e308).into(),
            "`adam_m`[1] is -1e308, expected a number in [-1e30, 1e30]",
        ),
        (
            &es,
            true,
            |v| v["strategy"]["adam_v"][2] = (-1.0).into(),
            "`adam_v`[2] is -1, expected a number in [0, 1e60]",
        ),
        (
            &es,
            false,
            |v| v["strategy"]["mean"][5] = 1e300.into(),
            "`mean`[5] is 1e300, expected a number in [-1e12, 1e12]",
        ),
    ];
    for (c, seal, edit, expected) in cases {
        let good = std::fs::read(c.out_dir.join(CHECKPOINT_FILE)).unwrap();
        let e = resume_edited(&c.out_dir, &good, seal, &edit)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("damaged checkpoint: its `strategy` state: ") && e.contains(expected),
            "{expected}: {e}"
        );
        std::fs::write(c.out_dir.join(CHECKPOINT_FILE), &good).unwrap();
    }
    // A null (an infinity an older build wrote) is named where it is, not as `checksum`.
    let good = std::fs::read(es.out_dir.join(CHECKPOINT_FILE)).unwrap();
    let e = resume_edited(&es.out_dir, &good, true, &|v| {
        v["strategy"]["adam_v"][4] = serde_json::Value::Null
    })
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("field `strategy.adam_v[4]` is null, not a number") && !e.contains("checksum"),
        "{e}"
    );
    std::fs::write(es.out_dir.join(CHECKPOINT_FILE), &good).unwrap();
    // Counters at their end go on (saturating), for both strategies.
    for (c, field) in [(&cmaes, "updates"), (&es, "steps")] {
        let good = std::fs::read(c.out_dir.join(CHECKPOINT_FILE)).unwrap();
        let edit = |v: &mut serde_json::Value| v["strategy"][field] = u64::MAX.into();
        assert!(
            resume_edited(&c.out_dir, &good, true, &edit)
                .unwrap()
                .finished
        );
    }
    for c in [&cmaes, &es] {
        std::fs::remove_dir_all(&c.out_dir).unwrap();
    }
}

#[test]
fn a_strategy_state_that_is_not_finite_is_never_checkpointed() {
    // Issue 39: OpenAI-ES wrote an infinity of `adam_v` as null, and every
    // later rotation failed on the file. Now writing it is refused and the
    // checkpoint on disk stays as it was.
    let c = stopped_run("not-finite", StrategyKind::OpenaiEs);
    let before = std::fs::read(c.out_dir.join(CHECKPOINT_FILE)).unwrap();
    let (config, mut state) = load_checkpoint(&c.out_dir).unwrap().into_run();
    if let Some(crate::strategy::StrategyState::OpenaiEs(s)) = &mut state.strategy {
        s.adam_v[7] = f64::INFINITY;
    }
    let e = write_checkpoint(&config, &state, 1.0)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains(
            "not written: its `strategy` state `adam_v`[7] is inf, expected a number in [0, 1e60]"
        ),
        "{e}"
    );
    assert_eq!(
        std::fs::read(c.out_dir.join(CHECKPOINT_FILE)).unwrap(),
        before
    );
    assert!(!c.out_dir.join(PREV_CHECKPOINT_FILE).exists());
    std::fs::remove_dir_all(&c.out_dir).unwrap();
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(6))]

    /// Whole runs (games, checkpoints, a resume) under accepted settings of
    /// either strategy, drawn as `strategy::fuzz` draws them.
    #[test]
    fn any_accepted_strategy_settings_train_and_resume(
        cmaes in crate::strategy::fuzz::cmaes_config(),
        openai_es in crate::strategy::fuzz::openai_es_config(),
        cmaes_run in proptest::prelude::any::<bool>(),
        seed in 0u64..1000,
    ) {
        let kind = if cmaes_run { StrategyKind::Cmaes } else { StrategyKind::OpenaiEs };
        let mut c = small(&format!("fuzz-{seed}-{cmaes_run}"), kind, 1);
        c.cmaes = cmaes;
        c.openai_es = openai_es;
        c.population = 4;
        c.hidden = 0;
        c.generations = 3;
        c.seed = seed;
        c.game.max_cycles = 20;
        proptest::prop_assume!(c.validate().is_ok());
        let stop = RunOptions { stop_after: Some(2), ..Default::default() };
        proptest::prop_assert!(train(c.clone(), stop).unwrap().stopped);
        let done = resume(&c.out_dir, &ResumeOverrides::default(), None, RunOptions::default());
        proptest::prop_assert!(done.unwrap().finished);
        std::fs::remove_dir_all(&c.out_dir).unwrap();
    }
}
