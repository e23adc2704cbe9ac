//! Phase 1, the runs: one ordinary training run per (ranking, seed), with its
//! population saved at the snapshot generations.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::accuracy;
use super::config::{ExperimentConfig, ExperimentError};
use crate::files::atomic_write;
use crate::genome::Genome;
use crate::ranking::Ranking;
use crate::train::{
    self, LogLine, Progress, ResumeOverrides, RunOptions, TrainConfig, TrainError, CHECKPOINT_FILE,
    HALL_OF_FAME_DIR, LOG_FILE,
};

/// What one run did.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RunRecord {
    pub ranking: String,
    pub seed: u64,
    pub dir: String,
    pub generations: u64,
    pub games_total: u64,
    pub wall_s: f64,
    /// Skipped: it was complete already.
    pub skipped: bool,
}

/// The generation a checkpoint holds next, with its config, if it reads.
fn checkpoint_state(dir: &Path) -> Option<(u64, TrainConfig)> {
    accuracy::load_population(&dir.join(CHECKPOINT_FILE))
        .ok()
        .map(|s| (s.generation, s.config))
}

fn same_run(a: &TrainConfig, b: &TrainConfig) -> bool {
    let norm = |c: &TrainConfig| TrainConfig {
        threads: 0,
        out_dir: PathBuf::new(),
        checkpoint_interval: 1,
        ..c.clone()
    };
    norm(a) == norm(b)
}

/// Brings one run to completion (see the module docs) and returns its record.
pub fn execute_run(
    config: &ExperimentConfig,
    ranking: Ranking,
    seed: u64,
) -> Result<RunRecord, ExperimentError> {
    let tc = config.train_config(ranking, seed);
    let dir = tc.out_dir.clone();
    let pops = dir.join(accuracy::POPULATIONS_DIR);
    let snapshots: Vec<u64> = {
        let mut s: Vec<u64> = config
            .snapshots
            .iter()
            .copied()
            // A run stops after one generation at the earliest.
            .map(|g| g.max(1))
            .filter(|&g| g <= tc.generations)
            .collect();
        s.sort_unstable();
        s.dedup();
        s
    };
    let missing: Vec<u64> = snapshots
        .iter()
        .copied()
        .filter(|&g| !pops.join(accuracy::population_file(g)).exists())
        .collect();
    let state = checkpoint_state(&dir);
    let mut current = match &state {
        Some((next, was))
            if same_run(was, &tc)
                && *next <= tc.generations
                && missing.iter().all(|&g| g >= *next) =>
        {
            Some(*next)
        }
        _ => None,
    };
    let skipped = current == Some(tc.generations) && missing.is_empty();
    if current.is_none() {
        let _ = std::fs::remove_dir_all(&pops);
    }
    std::fs::create_dir_all(&pops).map_err(|e| ExperimentError::Io {
        path: pops.clone(),
        message: e.to_string(),
    })?;
    let mut stops: Vec<u64> = if current.is_none() {
        snapshots.clone()
    } else {
        missing.clone()
    };
    stops.push(tc.generations);
    stops.sort_unstable();
    stops.dedup();
    for s in stops {
        if current.is_some_and(|c| c > s) {
            continue;
        }
        if current != Some(s) {
            let options = RunOptions {
                force: true,
                stop_after: Some(s),
                time_budget_s: None,
                stop: None,
                progress: Progress::Quiet,
                warnings: train::Warnings::Stderr,
            };
            match current {
                None => train::train(tc.clone(), options)?,
                Some(_) => {
                    let overrides = ResumeOverrides {
                        generations: Some(tc.generations),
                        threads: Some(tc.threads),
                        hall_of_fame_interval: Some(1),
                        checkpoint_interval: Some(tc.checkpoint_interval),
                        playoff_games: None,
                    };
                    train::resume(&dir, &overrides, None, options)?
                }
            };
            current = Some(s);
        }
        if snapshots.contains(&s) {
            let to = pops.join(accuracy::population_file(s));
            if !to.exists() {
                let text =
                    std::fs::read(dir.join(CHECKPOINT_FILE)).map_err(|e| ExperimentError::Io {
                        path: dir.join(CHECKPOINT_FILE),
                        message: e.to_string(),
                    })?;
                atomic_write(&to, &text).map_err(|e| ExperimentError::Io {
                    path: to.clone(),
                    message: e.to_string(),
                })?;
            }
        }
    }
    let log = read_log(&dir)?;
    let last = log.last();
    Ok(RunRecord {
        ranking: ranking.as_str().into(),
        seed,
        dir: dir.display().to_string(),
        generations: log.len() as u64,
        games_total: last.map_or(0, |l| l.games_total),
        wall_s: last.map_or(0.0, |l| l.wall_s),
        skipped,
    })
}

/// A run's log lines.
pub fn read_log(dir: &Path) -> Result<Vec<LogLine>, ExperimentError> {
    let path = dir.join(LOG_FILE);
    let text = std::fs::read_to_string(&path).map_err(|e| TrainError::Checkpoint {
        path: path.clone(),
        message: format!("cannot read the log ({e})"),
    })?;
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            serde_json::from_str(l).map_err(|e| {
                TrainError::Checkpoint {
                    path: path.clone(),
                    message: format!("damaged log line: {e}"),
                }
                .into()
            })
        })
        .collect()
}

/// The hall-of-fame champion of `generation` in the run `dir`.
pub(crate) fn hall_of_fame_champion(
    dir: &Path,
    generation: u64,
) -> Result<Genome, ExperimentError> {
    Genome::load(
        &dir.join(HALL_OF_FAME_DIR)
            .join(train::hall_of_fame_file(generation)),
    )
    .map_err(|e| TrainError::from(e).into())
}
