//! Runs against what issue 39 found: a stop request in the middle of a
//! generation, bad or changed opponent genome files, a deleted lock file.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use sos_soccer::{BotKind, GameResult, MatchConfig};

use super::run::tests::{bits, log_without_timings};
use super::run::{resume, train, train_with, ResumeOverrides, RunOptions};
use super::run_dir::{lock_run_dir, LOCK_FILE};
use super::{TrainConfig, TrainError, CHECKPOINT_FILE, CONFIG_FILE, LOG_FILE};
use crate::evaluate::{EvalError, Executor, GameSpec, LocalExecutor};
use crate::genome::Genome;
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

/// Plays on a local executor, and raises `stop` (as Ctrl-C would) during
/// its `at`-th call: the call itself finishes, the next one must not start.
struct StopDuring<'a> {
    inner: LocalExecutor,
    stop: &'a AtomicBool,
    calls: AtomicUsize,
    at: usize,
}

impl Executor for StopDuring<'_> {
    fn play_games(
        &self,
        teams: &[Genome],
        bots: &[BotKind],
        games: &[GameSpec],
    ) -> Result<Vec<GameResult>, EvalError> {
        if self.calls.fetch_add(1, Ordering::SeqCst) + 1 == self.at {
            self.stop.store(true, Ordering::SeqCst);
        }
        self.inner.play_games(teams, bots, games)
    }
}

#[test]
fn a_stop_in_the_middle_of_a_generation_checkpoints_the_last_complete_one() {
    let whole = train(small("stop-whole"), RunOptions::default()).unwrap();
    // A generation is 3 Swiss rounds and the chase games: 4 executor calls.
    // The stop comes during call 6, the second round of generation 1.
    let c = small("stop-part");
    let stop = AtomicBool::new(false);
    let factory = |config: &TrainConfig| -> Result<Box<dyn Executor + '_>, EvalError> {
        Ok(Box::new(StopDuring {
            inner: LocalExecutor::new(config.game.clone(), config.threads)?,
            stop: &stop,
            calls: AtomicUsize::new(0),
            at: 6,
        }))
    };
    let options = RunOptions {
        stop: Some(&stop),
        ..Default::default()
    };
    let cut = train_with(c.clone(), options, Some(&factory)).unwrap();
    // Before: the whole of generation 1 was played first.
    assert!(cut.stopped && !cut.finished);
    assert_eq!(cut.generations_done, 1);
    let log = log_without_timings(&c.out_dir.join(LOG_FILE));
    assert_eq!(log.len(), 1, "nothing of the cut generation is logged");
    let cp: serde_json::Value =
        serde_json::from_slice(&std::fs::read(c.out_dir.join(CHECKPOINT_FILE)).unwrap()).unwrap();
    assert_eq!(cp["next_generation"], 1);
    // Stopped again before a game: the checkpoint on disk is the state, so it
    // is not written again (a big population's takes seconds), unless the
    // resume changed the config (here its generations), which it must keep.
    let set = AtomicBool::new(true);
    let stopped_at_once = |generations: Option<u64>| {
        let overrides = ResumeOverrides {
            generations,
            ..Default::default()
        };
        let options = RunOptions {
            stop: Some(&set),
            ..Default::default()
        };
        let o = resume(&c.out_dir, &overrides, None, options).unwrap();
        assert!(o.stopped && o.generations_done == 1);
        std::fs::read(c.out_dir.join(CHECKPOINT_FILE)).unwrap()
    };
    let before = std::fs::read(c.out_dir.join(CHECKPOINT_FILE)).unwrap();
    assert_eq!(stopped_at_once(None), before);
    let longer: serde_json::Value = serde_json::from_slice(&stopped_at_once(Some(5))).unwrap();
    assert_eq!(longer["config"]["generations"], 5);
    let back = stopped_at_once(Some(4));
    assert_ne!(back, before, "written again with 4 generations");
    // Resumed: bit for bit the run never stopped.
    let rest = resume_plain(&c.out_dir).unwrap();
    assert!(rest.finished);
    assert_eq!(bits(&rest.champion), bits(&whole.champion));
    assert_eq!(
        log_without_timings(&c.out_dir.join(LOG_FILE)),
        log_without_timings(&whole.run_dir.join(LOG_FILE))
    );
    // A stop already requested: not one game (generation 0 is checkpointed as it was).
    let early = small("stop-early");
    let none = train(
        early.clone(),
        RunOptions {
            stop: Some(&set),
            ..Default::default()
        },
    )
    .unwrap();
    assert!(none.stopped && none.generations_done == 0 && none.games_total == 0);
    assert!(bits(&resume_plain(&early.out_dir).unwrap().champion) == bits(&whole.champion));
    for d in [&whole.run_dir, &c.out_dir, &early.out_dir] {
        std::fs::remove_dir_all(d).unwrap();
    }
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
