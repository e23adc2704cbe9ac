//! The Swiss-claim experiment end to end on a tiny config (population 5, 3
//! generations, 30-cycle games of 3 a side): every phase writes its files, a
//! second call skips the finished runs, an interrupted run is resumed to the
//! same champion as an uninterrupted one, and the thread count changes nothing.

use std::path::{Path, PathBuf};

use sos_evolve::study::{self, ExperimentConfig, ExperimentOptions, OutcomeReport};
use sos_evolve::train::{self, RunOptions};
use sos_evolve::Ranking;
use sos_soccer::MatchConfig;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sos-experiment-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn tiny(name: &str, threads: usize) -> ExperimentConfig {
    let mut c: ExperimentConfig = toml::from_str(
        r#"
population = 5
generations = 3
seeds = [1, 2]
hidden = 1
snapshots = [0, 2]
[accuracy]
arms = ["swiss", "random-pairing"]
trials = 2
reference_round_robins = 2
[outcome]
games_per_side = 1
curve_points = 3
"#,
    )
    .unwrap();
    c.out_dir = tmp(name);
    c.threads = threads;
    c.game = MatchConfig {
        max_cycles: 30,
        players_per_team: 3,
        noise: true,
        start_jitter: 2.0,
        ..Default::default()
    };
    c
}

fn quiet() -> ExperimentOptions {
    ExperimentOptions::default()
}

fn outcome(dir: &Path) -> OutcomeReport {
    serde_json::from_str(&std::fs::read_to_string(dir.join(study::OUTCOME_FILE)).unwrap()).unwrap()
}

/// outcome.json without the wall times.
fn outcome_bits(dir: &Path) -> String {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join(study::OUTCOME_FILE)).unwrap())
            .unwrap();
    for c in v["curves"].as_array_mut().unwrap() {
        for p in c["curve"].as_array_mut().unwrap() {
            p["wall_s"] = 0.into();
        }
        for p in c["log"].as_array_mut().unwrap() {
            p["wall_s"] = 0.into();
        }
    }
    v.to_string()
}

#[test]
fn tiny_experiment_end_to_end() {
    let c = tiny("one", 1);
    let s = study::run(&c, quiet()).unwrap();
    assert_eq!(s.runs.len(), 6);
    for r in &s.runs {
        assert!(!r.skipped);
        assert_eq!(r.generations, 3);
        // Swiss and random pairing: 3 rounds x 2 games; round robin: 10 games.
        let per = if r.ranking == "round-robin" { 10 } else { 6 };
        assert_eq!(r.games_total, 3 * per, "{}", r.ranking);
        let dir = Path::new(&r.dir);
        assert_eq!(train::hall_of_fame(dir).unwrap().len(), 3);
        // Snapshot 0 is taken at the earliest stop, generation 1.
        for g in [1, 2] {
            assert!(dir.join(format!("populations/gen-{g:06}.json")).exists());
        }
    }
    // Accuracy: 2 arms x 2 seeds x 2 saved populations, 2 trials each.
    let acc: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(c.out_dir.join(study::ACCURACY_FILE)).unwrap(),
    )
    .unwrap();
    assert_eq!(acc["populations"].as_array().unwrap().len(), 8);
    // The reference pools 2 round robins of 10 games.
    assert_eq!(acc["populations"][0]["trials"][0]["reference_games"], 20);
    // Swiss, random pairing and TrueSkill after 1, 2 and 3 rounds (2 games a
    // round), then one round robin.
    let overall = s.accuracy.as_ref().unwrap();
    let costs: Vec<(&str, Option<usize>, usize)> = overall
        .iter()
        .map(|m| (m.method.as_str(), m.rounds, m.games_per_ranking))
        .collect();
    let mut expected = Vec::new();
    for m in ["swiss", "random-pairing", "trueskill"] {
        for r in 1..=3 {
            expected.push((m, Some(r), 2 * r));
        }
    }
    expected.push(("round-robin", None, 10));
    assert_eq!(costs, expected);
    for m in overall {
        assert_eq!(m.elite_overlap.n, 16, "{} {:?}", m.method, m.rounds);
        assert!((0.0..=1.0).contains(&m.elite_overlap.mean));
        assert!((-1.0..=1.0).contains(&m.tau_b.mean));
    }
    // Outcome: 6 champions, 15 pairs, both sides once.
    let o = outcome(&c.out_dir);
    assert_eq!(o.equal_games.entrants.len(), 6);
    assert_eq!(o.equal_games.games, 30);
    assert_eq!(o.equal_games.at_games, Some(18));
    // Equal games: the round robin reaches 18 games in its 2nd generation.
    for e in &o.equal_games.entrants {
        let g = if e.ranking == "round-robin" { 1 } else { 2 };
        assert_eq!(e.generation, g, "{}", e.ranking);
        assert!(e.reached);
    }
    assert_eq!(o.equal_generations.at_generation, Some(2));
    assert!(o
        .equal_generations
        .entrants
        .iter()
        .all(|e| e.generation == 2));
    assert_eq!(o.equal_games.arms.len(), 3);
    assert_eq!(o.equal_games.head_to_head.len(), 6);
    let h = &o.equal_games.arms[0];
    assert_eq!(h.games, 2 * 4 * 2); // 2 champions x 4 other-arm champions x 2 sides
    assert_eq!(o.curves.len(), 6);
    assert!(o
        .curves
        .iter()
        .all(|c| c.curve.len() == 3 && c.log.len() == 3));

    // A second call skips everything.
    let again = study::run(&c, quiet()).unwrap();
    assert!(again.runs.iter().all(|r| r.skipped));
    // A moved experiment, reached at its new place, is the same experiment.
    let moved_dir = c.out_dir.with_extension("moved");
    std::fs::rename(&c.out_dir, &moved_dir).unwrap();
    let mut moved = c.clone();
    moved.out_dir = moved_dir.clone();
    let s_moved = study::run(&moved, quiet()).unwrap();
    assert!(s_moved.runs.iter().all(|r| r.skipped));
    std::fs::rename(&moved_dir, &c.out_dir).unwrap();
    // Another run setting in the same OUT is refused, not mixed in.
    let mut changed = c.clone();
    changed.population = 6;
    let e = study::run(&changed, quiet()).unwrap_err();
    assert!(e.to_string().contains("population"), "{e}");

    // Two threads: the same results; an interrupted run resumes to the same bits.
    // (Snapshots do not change a run, only what the accuracy phase measures;
    // with none before generation 2 the stopped run is resumed, not restarted.)
    let mut c2 = tiny("two", 2);
    c2.snapshots = vec![2];
    let tc = c2.train_config(Ranking::Swiss, 2);
    train::train(
        tc,
        RunOptions {
            stop_after: Some(1),
            ..Default::default()
        },
    )
    .unwrap();
    let s2 = study::run(&c2, quiet()).unwrap();
    assert!(s2.runs.iter().all(|r| !r.skipped));
    assert_eq!(outcome_bits(&c.out_dir), outcome_bits(&c2.out_dir));
    for r in ["swiss", "round-robin", "random-pairing"] {
        for seed in [1, 2] {
            let a = c.out_dir.join(r).join(format!("seed-{seed}/champion.json"));
            let b = c2
                .out_dir
                .join(r)
                .join(format!("seed-{seed}/champion.json"));
            assert_eq!(
                std::fs::read_to_string(a).unwrap(),
                std::fs::read_to_string(b).unwrap()
            );
        }
    }

    // The CLI: experiment (skips) and accuracy on one run directory.
    let cfg = c.out_dir.join(study::EXPERIMENT_FILE);
    let run = |args: &[&str]| {
        sos_evolve::run_cli(std::iter::once("sos-evolve").chain(args.iter().copied()))
    };
    assert_eq!(run(&["experiment", cfg.to_str().unwrap(), "--quiet"]), 0);
    let swiss1 = c.out_dir.join("swiss/seed-1");
    assert_eq!(
        run(&[
            "accuracy",
            swiss1.to_str().unwrap(),
            "--generations",
            "1,2",
            "--trials",
            "1",
            "--json"
        ]),
        0
    );
    assert_eq!(run(&["accuracy", "/nonexistent/run"]), 1);
    assert_eq!(run(&["experiment", "/nonexistent/x.toml"]), 1);
    for d in [&c.out_dir, &c2.out_dir] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

/// `ranking = "random-pairing"` and `"trueskill"` train like the others, at the
/// Swiss game count, to the same champion on 1 and 2 threads.
#[test]
fn rankings_at_the_swiss_cost_train_at_it_on_any_thread_count() {
    for ranking in ["random-pairing", "trueskill"] {
        let mut champions = Vec::new();
        for threads in [1, 2] {
            let dir = tmp(&format!("{ranking}-{threads}-train"));
            let config: train::TrainConfig = toml::from_str(&format!(
                "population = 7\ngenerations = 2\nhidden = 1\nranking = {ranking:?}\nthreads = {threads}\nout_dir = {:?}\n[match]\nmax_cycles = 20\nplayers_per_team = 2\n",
                dir.display().to_string()
            ))
            .unwrap();
            let out = train::train(config, RunOptions::default()).unwrap();
            assert_eq!(
                out.games_total,
                2 * sos_evolve::ranking::swiss::games(7) as u64
            );
            assert_eq!(out.champion.provenance.ranking.as_deref(), Some(ranking));
            champions.push(std::fs::read(dir.join("champion.json")).unwrap());
            std::fs::remove_dir_all(&dir).unwrap();
        }
        assert_eq!(champions[0], champions[1], "{ranking}");
    }
}
