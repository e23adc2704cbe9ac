//! The experiment's config (TOML), its checks, the options of a call, and the
//! files it writes.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use sos_soccer::MatchConfig;
use thiserror::Error;

use crate::evaluate::EvalError;
use crate::files::atomic_write;
use crate::ga::GaConfig;
use crate::network::DEFAULT_HIDDEN;
use crate::ranking::{Ranking, RankingMethod};
use crate::train::{TrainConfig, TrainError};

/// The experiment's config (TOML). Run settings, then `[accuracy]`,
/// `[outcome]`, `[ga]` and `[match]` tables.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ExperimentConfig {
    /// OUT: every run goes to OUT/RANKING/seed-S.
    pub out_dir: PathBuf,
    pub population: usize,
    /// Most generations of any run.
    pub generations: u64,
    /// Games per run: an arm stops at the first generation whose cumulative
    /// games reach it (absent = no budget).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub budget: Option<u64>,
    pub rankings: Vec<Ranking>,
    pub seeds: Vec<u64>,
    pub hidden: usize,
    /// Worker threads (0 = one per core); results do not depend on it.
    pub threads: usize,
    pub checkpoint_interval: u64,
    /// Generations whose population is saved for the accuracy phase (those
    /// past a run's end are ignored; 0 means 1, the first a run can stop at).
    pub snapshots: Vec<u64>,
    pub accuracy: AccuracyConfig,
    pub outcome: OutcomeConfig,
    pub ga: GaConfig,
    #[serde(rename = "match")]
    pub game: MatchConfig,
}

/// Settings of the accuracy phase.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AccuracyConfig {
    /// Measure the populations of these arms' runs (empty = skip the phase).
    pub arms: Vec<Ranking>,
    /// Tournament seeds per population.
    pub trials: u64,
    /// Round robins pooled into the reference ranking (1 = a single round
    /// robin; more = a longer, less noisy reference).
    pub reference_round_robins: u64,
}

/// Settings of the outcome phase.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OutcomeConfig {
    /// Equal-games comparison point (absent: the budget, else the fewest
    /// games any run played).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub at_games: Option<u64>,
    /// Equal-generations comparison point (absent: the last generation every run ranked).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub at_generation: Option<u64>,
    /// Games per ordered pair (home and away each) in the cross-tournaments.
    pub games_per_side: u64,
    /// Points of each run's progress curve.
    pub curve_points: usize,
    /// Games per side of a curve champion against each panel member.
    pub curve_games_per_side: u64,
}

impl Default for AccuracyConfig {
    fn default() -> Self {
        Self {
            arms: vec![Ranking::Swiss],
            trials: 5,
            reference_round_robins: 1,
        }
    }
}

impl Default for OutcomeConfig {
    fn default() -> Self {
        Self {
            at_games: None,
            at_generation: None,
            games_per_side: 5,
            curve_points: 16,
            curve_games_per_side: 1,
        }
    }
}

impl Default for ExperimentConfig {
    fn default() -> Self {
        Self {
            out_dir: PathBuf::from("runs/experiment"),
            population: 20,
            generations: 100,
            budget: None,
            rankings: vec![Ranking::Swiss, Ranking::RoundRobin, Ranking::RandomPairing],
            seeds: vec![1, 2, 3],
            hidden: DEFAULT_HIDDEN,
            threads: 0,
            checkpoint_interval: 10,
            snapshots: vec![0, 10, 50, 100],
            accuracy: AccuracyConfig::default(),
            outcome: OutcomeConfig::default(),
            ga: GaConfig::default(),
            game: MatchConfig::default(),
        }
    }
}

/// Why an experiment could not go on.
#[derive(Debug, Error)]
pub enum ExperimentError {
    #[error(transparent)]
    Train(#[from] TrainError),
    #[error(transparent)]
    Eval(#[from] EvalError),
    #[error("invalid experiment option `{option}`: {message}")]
    Option {
        option: &'static str,
        message: String,
    },
    #[error("{path} holds an experiment with other run settings ({what} differs); choose another out_dir, or pass --force to start the changed runs over")]
    Changed { path: PathBuf, what: String },
    #[error("cannot write {path}: {message}")]
    Io { path: PathBuf, message: String },
}

pub(crate) fn option(option: &'static str, message: impl Into<String>) -> ExperimentError {
    ExperimentError::Option {
        option,
        message: message.into(),
    }
}

/// Writes `value` as pretty JSON, atomically.
pub(crate) fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<(), ExperimentError> {
    let text = serde_json::to_string_pretty(value).expect("results always serialize");
    atomic_write(path, text.as_bytes()).map_err(|e| ExperimentError::Io {
        path: path.into(),
        message: e.to_string(),
    })
}

impl ExperimentConfig {
    pub fn from_toml_file(path: &Path) -> Result<Self, ExperimentError> {
        let text = std::fs::read_to_string(path).map_err(|e| TrainError::ConfigFile {
            path: path.into(),
            message: e.to_string(),
        })?;
        toml::from_str(&text).map_err(|e| {
            TrainError::ConfigFile {
                path: path.into(),
                message: e.to_string(),
            }
            .into()
        })
    }

    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("an ExperimentConfig always serializes")
    }

    /// The directory of one run.
    pub fn run_dir(&self, ranking: Ranking, seed: u64) -> PathBuf {
        self.out_dir
            .join(ranking.as_str())
            .join(format!("seed-{seed}"))
    }

    /// Generations of the `ranking` arm: `generations`, or fewer when the
    /// budget is reached first (the generation whose games reach it is the last).
    pub fn arm_generations(&self, ranking: Ranking) -> u64 {
        let per = ranking.games(self.population).max(1) as u64;
        match self.budget {
            Some(b) => self.generations.min(b.div_ceil(per)).max(1),
            None => self.generations,
        }
    }

    /// The training config of one run.
    pub fn train_config(&self, ranking: Ranking, seed: u64) -> TrainConfig {
        TrainConfig {
            population: self.population,
            generations: self.arm_generations(ranking),
            hidden: self.hidden,
            ranking,
            seed,
            threads: self.threads,
            out_dir: self.run_dir(ranking, seed),
            hall_of_fame_interval: 1,
            checkpoint_interval: self.checkpoint_interval,
            ga: self.ga.clone(),
            game: self.game.clone(),
            // The Swiss-claim study is about the paper's closed population, and
            // its runs reproduce the published figures: no benchmark games.
            opponents: Default::default(),
            benchmark: crate::benchmark::BenchmarkConfig {
                every: 0,
                ..Default::default()
            },
            // The paper's GA.
            ..Default::default()
        }
    }

    pub fn validate(&self) -> Result<(), ExperimentError> {
        if self.rankings.is_empty() {
            return Err(option("rankings", "name at least one ranking"));
        }
        for (i, r) in self.rankings.iter().enumerate() {
            if self.rankings[..i].contains(r) {
                return Err(option(
                    "rankings",
                    format!("{} is listed twice", r.as_str()),
                ));
            }
        }
        if self.seeds.is_empty() {
            return Err(option("seeds", "name at least one seed"));
        }
        for (i, s) in self.seeds.iter().enumerate() {
            if self.seeds[..i].contains(s) {
                return Err(option("seeds", format!("seed {s} is listed twice")));
            }
        }
        if self.budget == Some(0) {
            return Err(option("budget", "a number of games >= 1 (or leave it out)"));
        }
        for a in &self.accuracy.arms {
            if !self.rankings.contains(a) {
                return Err(option(
                    "accuracy.arms",
                    format!("{} is not one of the rankings", a.as_str()),
                ));
            }
        }
        if !self.accuracy.arms.is_empty() && self.accuracy.trials == 0 {
            return Err(option("accuracy.trials", "an integer >= 1"));
        }
        if self.accuracy.reference_round_robins == 0 {
            return Err(option(
                "accuracy.reference_round_robins",
                "an integer >= 1 (the round robins pooled into the reference)",
            ));
        }
        if self.outcome.games_per_side == 0 || self.outcome.curve_games_per_side == 0 {
            return Err(option("outcome.games_per_side", "games per side >= 1"));
        }
        for &r in &self.rankings {
            self.train_config(r, self.seeds[0]).validate()?;
        }
        Ok(())
    }

    /// The settings that decide the runs (everything but where they are, threads
    /// and the analysis tables), to detect a changed config in an existing OUT.
    pub(crate) fn run_settings(&self) -> ExperimentConfig {
        ExperimentConfig {
            // Where the experiment lives is not a run setting: a moved
            // directory, reached with --out, is the same experiment.
            out_dir: PathBuf::new(),
            threads: 0,
            accuracy: AccuracyConfig::default(),
            outcome: OutcomeConfig::default(),
            ..self.clone()
        }
    }
}

pub const EXPERIMENT_FILE: &str = "experiment.toml";
pub const ACCURACY_FILE: &str = "accuracy.json";
pub const OUTCOME_FILE: &str = "outcome.json";
pub const SUMMARY_FILE: &str = "summary.json";

/// Options of one `experiment` call.
#[derive(Clone, Copy, Debug, Default)]
pub struct ExperimentOptions {
    /// Run even when OUT was started with other run settings (changed runs start over).
    pub force: bool,
    /// Recompute the analysis files even when present.
    pub redo_analysis: bool,
    /// A line per run and phase on stderr.
    pub verbose: bool,
}

impl ExperimentOptions {
    /// A progress line on stderr when verbose (a closed stderr is ignored).
    pub(crate) fn say(&self, args: std::fmt::Arguments) {
        if self.verbose {
            use std::io::Write as _;
            let _ = writeln!(std::io::stderr(), "{args}");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arm_generations_follow_the_budget() {
        let c = ExperimentConfig {
            population: 20,
            generations: 300,
            budget: Some(15_000),
            ..Default::default()
        };
        assert_eq!(c.arm_generations(Ranking::Swiss), 300);
        assert_eq!(c.arm_generations(Ranking::RandomPairing), 300);
        // 15 000 / 190 = 78.9: generation 79 (index 78) is the one reaching it.
        assert_eq!(c.arm_generations(Ranking::RoundRobin), 79);
        let c = ExperimentConfig { budget: None, ..c };
        assert_eq!(c.arm_generations(Ranking::RoundRobin), 300);
    }

    #[test]
    fn config_reads_and_checks() {
        let c: ExperimentConfig = toml::from_str(
            "population = 6\nrankings = [\"swiss\", \"random-pairing\"]\nbudget = 100\n[accuracy]\narms = [\"swiss\"]\n[outcome]\ngames_per_side = 2\n[match]\nmax_cycles = 30\n",
        )
        .unwrap();
        assert_eq!(c.rankings, vec![Ranking::Swiss, Ranking::RandomPairing]);
        assert_eq!(c.budget, Some(100));
        c.validate().unwrap();
        let back: ExperimentConfig = toml::from_str(&c.to_toml()).unwrap();
        assert_eq!(back, c);
        let bad = ExperimentConfig {
            accuracy: AccuracyConfig {
                arms: vec![Ranking::RoundRobin],
                trials: 1,
                reference_round_robins: 1,
            },
            ..c.clone()
        };
        assert!(bad
            .validate()
            .unwrap_err()
            .to_string()
            .contains("accuracy.arms"));
        let mut bad = c.clone();
        bad.accuracy.reference_round_robins = 0;
        let e = bad.validate().unwrap_err().to_string();
        assert!(
            e.contains("accuracy.reference_round_robins") && e.contains(">= 1"),
            "{e}"
        );
        let bad = ExperimentConfig {
            seeds: vec![1, 1],
            ..c
        };
        assert!(bad.validate().unwrap_err().to_string().contains("seeds"));
        assert!(toml::from_str::<ExperimentConfig>("populaton = 3").is_err());
    }
}
