//! The Swiss-claim experiment (`sos-evolve experiment CONFIG.toml`): the same
//! evolution under several rankings and seeds, then what the rankings cost
//! and what they bought.
//!
//! Phases, each skipped when its output is already there:
//! 1. **Runs**: one ordinary training run per (ranking, seed) in
//!    `OUT/RANKING/seed-S/`, for `generations` or until its games reach
//!    `budget` (whichever comes first), with every generation's champion in
//!    the hall of fame. The runs stop at the `snapshots` generations to copy
//!    their checkpoint (the population about to be ranked) to
//!    `populations/gen-G.json`; a stop and resume is bit for bit an
//!    uninterrupted run. A finished run is skipped, an unfinished one resumed,
//!    one whose snapshots cannot be recovered started over.
//! 2. **Accuracy** (`OUT/accuracy.json`): on the saved populations, Swiss,
//!    random pairing and TrueSkill pairing after every round, and one round
//!    robin, against pooled round robins of the same population
//!    ([`super::accuracy`]).
//! 3. **Outcome** (`OUT/outcome.json`): cross-tournaments among the arms'
//!    champions at equal games played and at equal generations, and progress
//!    curves per game played: hall-of-fame champions against a fixed panel
//!    (the equal-games champions of every arm), plus the logs' champion
//!    statistics.
//!
//! Every game seed derives from the config, so the same config gives the same
//! files on any thread count (wall times aside).

use serde::{Deserialize, Serialize};

use super::accuracy::{accuracy_phase, Summary};
use super::config::{
    write_json, ExperimentConfig, ExperimentError, ExperimentOptions, EXPERIMENT_FILE, SUMMARY_FILE,
};
use super::cross_tournament::HeadToHead;
use super::outcome::outcome_phase;
use super::runs::{execute_run, RunRecord};
use crate::evaluate::LocalExecutor;
use crate::files::atomic_write;

/// Everything an experiment produced (also `OUT/summary.json`).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ExperimentSummary {
    pub population: usize,
    pub elite: usize,
    pub runs: Vec<RunRecord>,
    pub accuracy: Option<Vec<Summary>>,
    pub equal_games: Vec<HeadToHead>,
    pub equal_generations: Vec<HeadToHead>,
    pub at_games: Option<u64>,
    pub at_generation: Option<u64>,
    pub analysis_wall_s: f64,
}

/// Runs the whole experiment (see the module docs).
pub fn run(
    config: &ExperimentConfig,
    options: ExperimentOptions,
) -> Result<ExperimentSummary, ExperimentError> {
    config.validate()?;
    let out = &config.out_dir;
    std::fs::create_dir_all(out).map_err(|e| ExperimentError::Io {
        path: out.clone(),
        message: e.to_string(),
    })?;
    let cfg_path = out.join(EXPERIMENT_FILE);
    if let Ok(was) = ExperimentConfig::from_toml_file(&cfg_path) {
        let (a, b) = (was.run_settings(), config.run_settings());
        if a != b && !options.force {
            let what = if a.population != b.population {
                "population"
            } else if a.generations != b.generations || a.budget != b.budget {
                "generations or budget"
            } else if a.seeds != b.seeds || a.rankings != b.rankings {
                "seeds or rankings"
            } else if a.game != b.game {
                "match"
            } else if a.ga != b.ga {
                "ga"
            } else {
                "a run setting"
            };
            return Err(ExperimentError::Changed {
                path: out.clone(),
                what: what.into(),
            });
        }
    }
    atomic_write(&cfg_path, config.to_toml().as_bytes()).map_err(|e| ExperimentError::Io {
        path: cfg_path.clone(),
        message: e.to_string(),
    })?;
    let mut runs = Vec::new();
    for &r in &config.rankings {
        for &s in &config.seeds {
            let t = std::time::Instant::now();
            let rec = execute_run(config, r, s)?;
            options.say(format_args!(
                "run {} seed {s}: {} generations, {} games, {:.1} s{}",
                r.as_str(),
                rec.generations,
                rec.games_total,
                t.elapsed().as_secs_f64(),
                if rec.skipped {
                    " (complete: skipped)"
                } else {
                    ""
                }
            ));
            runs.push(rec);
        }
    }
    let start = std::time::Instant::now();
    let executor = LocalExecutor::new(config.game.clone(), config.threads)?;
    let acc = accuracy_phase(config, &executor, &options)?;
    let outcome = outcome_phase(config, &executor, &options)?;
    let summary = ExperimentSummary {
        population: config.population,
        elite: config.ga.counts(config.population).elite,
        runs,
        accuracy: acc.map(|a| a.overall),
        equal_games: outcome.equal_games.arms.clone(),
        equal_generations: outcome.equal_generations.arms.clone(),
        at_games: outcome.equal_games.at_games,
        at_generation: outcome.equal_generations.at_generation,
        analysis_wall_s: start.elapsed().as_secs_f64(),
    };
    write_json(&out.join(SUMMARY_FILE), &summary)?;
    Ok(summary)
}
