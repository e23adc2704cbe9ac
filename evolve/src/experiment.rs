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
//! 2. **Accuracy** (`OUT/accuracy.json`): on the saved populations, Swiss and
//!    random pairing against the round robin of the same population
//!    ([`crate::accuracy`]).
//! 3. **Outcome** (`OUT/outcome.json`): cross-tournaments among the arms'
//!    champions at equal games played and at equal generations, and progress
//!    curves per game played: hall-of-fame champions against a fixed panel
//!    (the equal-games champions of every arm), plus the logs' champion
//!    statistics.
//!
//! Every game seed derives from the config, so the same config gives the same
//! files on any thread count (wall times aside).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use sos_soccer::MatchConfig;
use thiserror::Error;

use crate::accuracy::{self, PopulationAccuracy, Stat, Summary};
use crate::evaluate::{EvalError, Executor, GameSpec, LocalExecutor};
use crate::files::atomic_write;
use crate::ga::GaConfig;
use crate::genome::Genome;
use crate::network::DEFAULT_HIDDEN;
use crate::seeds::{self, stream};
use crate::swiss::Outcome;
use crate::trainer::{
    self, LogLine, Progress, Ranking, ResumeOverrides, RunOptions, TrainConfig, TrainError,
    CHECKPOINT_FILE, HALL_OF_FAME_DIR, LOG_FILE,
};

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

fn option(option: &'static str, message: impl Into<String>) -> ExperimentError {
    ExperimentError::Option {
        option,
        message: message.into(),
    }
}

fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<(), ExperimentError> {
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
        if self.outcome.games_per_side == 0 || self.outcome.curve_games_per_side == 0 {
            return Err(option("outcome.games_per_side", "games per side >= 1"));
        }
        for &r in &self.rankings {
            self.train_config(r, self.seeds[0]).validate()?;
        }
        Ok(())
    }

    /// The settings that decide the runs (everything but threads and the
    /// analysis tables), to detect a changed config in an existing OUT.
    fn run_settings(&self) -> ExperimentConfig {
        ExperimentConfig {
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

fn say(options: &ExperimentOptions, args: std::fmt::Arguments) {
    if options.verbose {
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), "{args}");
    }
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
                stop: None,
                progress: Progress::Quiet,
            };
            match current {
                None => trainer::train(tc.clone(), options)?,
                Some(_) => {
                    let overrides = ResumeOverrides {
                        generations: Some(tc.generations),
                        threads: Some(tc.threads),
                        hall_of_fame_interval: Some(1),
                        checkpoint_interval: Some(tc.checkpoint_interval),
                    };
                    trainer::resume(&dir, &overrides, None, options)?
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

fn hall_of_fame_champion(dir: &Path, generation: u64) -> Result<Genome, ExperimentError> {
    Genome::load(
        &dir.join(HALL_OF_FAME_DIR)
            .join(trainer::hall_of_fame_file(generation)),
    )
    .map_err(|e| TrainError::from(e).into())
}

/// The accuracy phase's file.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct AccuracyReport {
    pub config: AccuracyConfig,
    pub population: usize,
    pub populations: Vec<PopulationAccuracy>,
    /// Over every population and trial.
    pub overall: Vec<Summary>,
    pub by_generation: Vec<GroupSummary>,
    pub by_arm: Vec<GroupSummary>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct GroupSummary {
    pub group: String,
    pub summaries: Vec<Summary>,
}

/// Summaries of a set of measured populations, overall and grouped.
pub fn summarize_accuracy(
    pops: &[PopulationAccuracy],
    n: usize,
) -> (Vec<Summary>, Vec<GroupSummary>, Vec<GroupSummary>) {
    let all: Vec<&accuracy::Trial> = pops.iter().flat_map(|p| &p.trials).collect();
    let group = |key: &dyn Fn(&PopulationAccuracy) -> String| -> Vec<GroupSummary> {
        let mut keys: Vec<String> = Vec::new();
        for p in pops {
            let k = key(p);
            if !keys.contains(&k) {
                keys.push(k);
            }
        }
        keys.into_iter()
            .map(|k| {
                let t: Vec<&accuracy::Trial> = pops
                    .iter()
                    .filter(|p| key(p) == k)
                    .flat_map(|p| &p.trials)
                    .collect();
                GroupSummary {
                    group: k,
                    summaries: accuracy::summarize(&t, n),
                }
            })
            .collect()
    };
    let mut by_gen = group(&|p| format!("generation {}", p.generation));
    by_gen.sort_by_key(|g| {
        g.group
            .trim_start_matches("generation ")
            .parse::<u64>()
            .unwrap_or(0)
    });
    (
        accuracy::summarize(&all, n),
        by_gen,
        group(&|p| p.ranking_of_run.clone()),
    )
}

fn accuracy_phase(
    config: &ExperimentConfig,
    executor: &dyn Executor,
    options: &ExperimentOptions,
) -> Result<Option<AccuracyReport>, ExperimentError> {
    let path = config.out_dir.join(ACCURACY_FILE);
    if config.accuracy.arms.is_empty() {
        return Ok(None);
    }
    if !options.redo_analysis {
        if let Ok(text) = std::fs::read_to_string(&path) {
            if let Ok(r) = serde_json::from_str::<AccuracyReport>(&text) {
                if r.config == config.accuracy {
                    say(
                        options,
                        format_args!("accuracy: {} is there", path.display()),
                    );
                    return Ok(Some(r));
                }
            }
        }
    }
    let mut pops = Vec::new();
    for &arm in &config.accuracy.arms {
        for &seed in &config.seeds {
            let dir = config.run_dir(arm, seed).join(accuracy::POPULATIONS_DIR);
            let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
                .map_err(|e| ExperimentError::Io {
                    path: dir.clone(),
                    message: e.to_string(),
                })?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "json"))
                .collect();
            files.sort();
            let t = std::time::Instant::now();
            let measured = accuracy::measure_files(executor, &files, None, config.accuracy.trials)?;
            say(
                options,
                format_args!(
                    "accuracy: {} seed {seed}: {} populations, {:.1} s",
                    arm.as_str(),
                    measured.len(),
                    t.elapsed().as_secs_f64()
                ),
            );
            pops.extend(measured);
        }
    }
    let (overall, by_generation, by_arm) = summarize_accuracy(&pops, config.population);
    let report = AccuracyReport {
        config: config.accuracy.clone(),
        population: config.population,
        populations: pops,
        overall,
        by_generation,
        by_arm,
    };
    write_json(&path, &report)?;
    Ok(Some(report))
}

/// A team in a cross-tournament: a run's champion at some generation.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Entrant {
    pub ranking: String,
    pub seed: u64,
    pub generation: u64,
    /// Games the run had played when this champion was ranked.
    pub games_total: u64,
    /// The comparison point was reached (false: the run ended before it).
    pub reached: bool,
    pub wins: u32,
    pub draws: u32,
    pub losses: u32,
    /// (wins + draws / 2) / games.
    pub score: f64,
}

/// One arm's champions against another's.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct HeadToHead {
    pub arm: String,
    pub opponent: String,
    pub games: u32,
    pub wins: u32,
    pub draws: u32,
    pub losses: u32,
    /// (wins + draws / 2) / games; 0.5 is parity.
    pub score: f64,
}

/// A cross-tournament: every entrant against every other, both sides, K games a side.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CrossTournament {
    pub label: String,
    pub at_games: Option<u64>,
    pub at_generation: Option<u64>,
    pub games: usize,
    pub entrants: Vec<Entrant>,
    /// Per arm, over its champions' games against other arms only.
    pub arms: Vec<HeadToHead>,
    /// Arm against arm.
    pub head_to_head: Vec<HeadToHead>,
}

fn score(w: u32, d: u32, games: u32) -> f64 {
    if games == 0 {
        f64::NAN
    } else {
        (w as f64 + d as f64 / 2.0) / games as f64
    }
}

/// Seeds of analysis games: `tag` names the tournament, the top bit the side.
fn analysis_seed(tag: &[u64], leg: u64) -> u64 {
    let mut path = vec![stream::EXPERIMENT, 2];
    path.extend_from_slice(tag);
    (seeds::derive(0, &path) >> 1) | (leg << 63)
}

/// Plays every pair of `teams` `per_side` times with each side at home.
/// Returns per team (wins, draws, losses) and the games as (a, b, outcome for a).
fn cross_games(
    executor: &dyn Executor,
    teams: &[Genome],
    per_side: u64,
    tag: u64,
) -> Result<Vec<(usize, usize, Outcome)>, EvalError> {
    let mut specs = Vec::new();
    for i in 0..teams.len() {
        for j in i + 1..teams.len() {
            for leg in 0..2u64 {
                for k in 0..per_side {
                    let s = analysis_seed(&[tag, i as u64, j as u64, k], leg);
                    specs.push(GameSpec::new(i, j, s));
                }
            }
        }
    }
    let results = executor.play_round(teams, &specs)?;
    Ok(specs
        .iter()
        .zip(&results)
        .map(|(s, r)| (s.a, s.b, s.outcome(r)))
        .collect())
}

fn tally(
    games: &[(usize, usize, Outcome)],
    who: &dyn Fn(usize) -> bool,
    against: &dyn Fn(usize) -> bool,
) -> (u32, u32, u32) {
    let (mut w, mut d, mut l) = (0, 0, 0);
    for &(a, b, o) in games {
        for (me, them, mine) in [(a, b, o), (b, a, flip(o))] {
            if who(me) && against(them) {
                match mine {
                    Outcome::FirstWins => w += 1,
                    Outcome::Draw => d += 1,
                    Outcome::SecondWins => l += 1,
                }
            }
        }
    }
    (w, d, l)
}

fn flip(o: Outcome) -> Outcome {
    match o {
        Outcome::FirstWins => Outcome::SecondWins,
        Outcome::SecondWins => Outcome::FirstWins,
        Outcome::Draw => Outcome::Draw,
    }
}

fn cross_tournament(
    executor: &dyn Executor,
    label: &str,
    entrants: Vec<(Entrant, Genome)>,
    at_games: Option<u64>,
    at_generation: Option<u64>,
    per_side: u64,
    tag: u64,
) -> Result<CrossTournament, ExperimentError> {
    let teams: Vec<Genome> = entrants.iter().map(|e| e.1.clone()).collect();
    let mut info: Vec<Entrant> = entrants.into_iter().map(|e| e.0).collect();
    let games = cross_games(executor, &teams, per_side, tag)?;
    for (i, e) in info.iter_mut().enumerate() {
        let (w, d, l) = tally(&games, &|x| x == i, &|_| true);
        e.wins = w;
        e.draws = d;
        e.losses = l;
        e.score = score(w, d, w + d + l);
    }
    let mut arms: Vec<String> = Vec::new();
    for e in &info {
        if !arms.contains(&e.ranking) {
            arms.push(e.ranking.clone());
        }
    }
    let arm_of: Vec<String> = info.iter().map(|e| e.ranking.clone()).collect();
    let h2h = |a: &str, b: Option<&str>| {
        let (w, d, l) = tally(&games, &|x| arm_of[x] == a, &|y| match b {
            Some(b) => arm_of[y] == b,
            None => arm_of[y] != a,
        });
        HeadToHead {
            arm: a.into(),
            opponent: b.unwrap_or("other arms").into(),
            games: w + d + l,
            wins: w,
            draws: d,
            losses: l,
            score: score(w, d, w + d + l),
        }
    };
    let summary = arms.iter().map(|a| h2h(a, None)).collect();
    let mut pairs = Vec::new();
    for a in &arms {
        for b in &arms {
            if a != b {
                pairs.push(h2h(a, Some(b)));
            }
        }
    }
    Ok(CrossTournament {
        label: label.into(),
        at_games,
        at_generation,
        games: games.len(),
        entrants: info,
        arms: summary,
        head_to_head: pairs,
    })
}

/// One point of a progress curve.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CurvePoint {
    pub generation: u64,
    pub games_total: u64,
    pub wall_s: f64,
    /// Score of this generation's champion against the panel.
    pub panel_score: f64,
    pub panel_games: u32,
}

/// A downsampled log row.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct LogRow {
    pub generation: u64,
    pub games_total: u64,
    pub wall_s: f64,
    pub champion_mean_fitness: f64,
    pub champion_win_rate: f64,
    pub champion_coverage_per_game: f64,
    pub champion_near_ball_per_game: f64,
    pub champion_counted_kicks_per_game: f64,
    pub champion_ball_towards_goal_per_game: f64,
    pub champion_goals_per_game: f64,
    pub diversity: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RunCurve {
    pub ranking: String,
    pub seed: u64,
    pub curve: Vec<CurvePoint>,
    pub log: Vec<LogRow>,
}

/// The outcome phase's file.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct OutcomeReport {
    pub config: OutcomeConfig,
    pub equal_games: CrossTournament,
    pub equal_generations: CrossTournament,
    /// The panel of the progress curves: the equal-games champions.
    pub panel: Vec<String>,
    pub curves: Vec<RunCurve>,
}

fn log_row(l: &LogLine) -> LogRow {
    let c = &l.champion;
    let g = c.games.max(1) as f64;
    LogRow {
        generation: l.generation,
        games_total: l.games_total,
        wall_s: l.wall_s,
        champion_mean_fitness: c.mean_fitness,
        champion_win_rate: (c.wins as f64 + c.draws as f64 / 2.0) / g,
        champion_coverage_per_game: c.counts.coverage as f64 / g,
        champion_near_ball_per_game: c.counts.near_ball as f64 / g,
        champion_counted_kicks_per_game: c.counts.counted_kicks as f64 / g,
        champion_ball_towards_goal_per_game: c.counts.ball_towards_goal as f64 / g,
        champion_goals_per_game: c.counts.goals as f64 / g,
        diversity: l.diversity,
    }
}

/// `k` generations spread evenly over 0..len (first and last included).
fn spread(len: usize, k: usize) -> Vec<usize> {
    if len == 0 {
        return Vec::new();
    }
    let k = k.clamp(1, len);
    if k == 1 {
        return vec![len - 1];
    }
    let mut v: Vec<usize> = (0..k)
        .map(|i| ((i * (len - 1)) as f64 / (k - 1) as f64).round() as usize)
        .collect();
    v.dedup();
    v
}

fn outcome_phase(
    config: &ExperimentConfig,
    executor: &dyn Executor,
    options: &ExperimentOptions,
) -> Result<OutcomeReport, ExperimentError> {
    let path = config.out_dir.join(OUTCOME_FILE);
    if !options.redo_analysis {
        if let Ok(text) = std::fs::read_to_string(&path) {
            if let Ok(r) = serde_json::from_str::<OutcomeReport>(&text) {
                if r.config == config.outcome {
                    say(
                        options,
                        format_args!("outcome: {} is there", path.display()),
                    );
                    return Ok(r);
                }
            }
        }
    }
    let mut runs: Vec<(Ranking, u64, PathBuf, Vec<LogLine>)> = Vec::new();
    for &r in &config.rankings {
        for &s in &config.seeds {
            let dir = config.run_dir(r, s);
            let log = read_log(&dir)?;
            if log.is_empty() {
                return Err(option(
                    "generations",
                    format!("{} ranked nothing", dir.display()),
                ));
            }
            runs.push((r, s, dir, log));
        }
    }
    let at_games = config
        .outcome
        .at_games
        .or(config.budget)
        .unwrap_or_else(|| {
            runs.iter()
                .map(|r| r.3.last().map_or(0, |l| l.games_total))
                .min()
                .unwrap_or(0)
        });
    let at_generation = config
        .outcome
        .at_generation
        .unwrap_or_else(|| runs.iter().map(|r| r.3.len() as u64 - 1).min().unwrap_or(0));
    let entrant = |r: &(Ranking, u64, PathBuf, Vec<LogLine>), line: &LogLine, reached: bool| {
        Ok::<_, ExperimentError>((
            Entrant {
                ranking: r.0.as_str().into(),
                seed: r.1,
                generation: line.generation,
                games_total: line.games_total,
                reached,
                wins: 0,
                draws: 0,
                losses: 0,
                score: f64::NAN,
            },
            hall_of_fame_champion(&r.2, line.generation)?,
        ))
    };
    let mut by_games = Vec::new();
    let mut by_gen = Vec::new();
    for r in &runs {
        let log = &r.3;
        let (line, reached) = match log.iter().find(|l| l.games_total >= at_games) {
            Some(l) => (l, true),
            None => (log.last().expect("not empty"), false),
        };
        by_games.push(entrant(r, line, reached)?);
        let (line, reached) = match log.iter().find(|l| l.generation == at_generation) {
            Some(l) => (l, true),
            None => (log.last().expect("not empty"), false),
        };
        by_gen.push(entrant(r, line, reached)?);
    }
    let panel: Vec<Genome> = by_games.iter().map(|e| e.1.clone()).collect();
    let panel_names: Vec<String> = by_games
        .iter()
        .map(|e| format!("{} seed {} gen {}", e.0.ranking, e.0.seed, e.0.generation))
        .collect();
    let t = std::time::Instant::now();
    let per_side = config.outcome.games_per_side;
    let equal_games = cross_tournament(
        executor,
        "equal games played",
        by_games,
        Some(at_games),
        None,
        per_side,
        1,
    )?;
    let equal_generations = cross_tournament(
        executor,
        "equal generations",
        by_gen,
        None,
        Some(at_generation),
        per_side,
        2,
    )?;
    say(
        options,
        format_args!(
            "outcome: cross-tournaments ({} + {} games), {:.1} s",
            equal_games.games,
            equal_generations.games,
            t.elapsed().as_secs_f64()
        ),
    );
    // Progress curves: each sampled champion against the whole panel, both sides.
    let mut curves = Vec::new();
    let t = std::time::Instant::now();
    let k = config.outcome.curve_games_per_side;
    for (ri, r) in runs.iter().enumerate() {
        let log = &r.3;
        let picks = spread(log.len(), config.outcome.curve_points);
        let mut teams = panel.clone();
        let mut specs = Vec::new();
        for (pi, &g) in picks.iter().enumerate() {
            teams.push(hall_of_fame_champion(&r.2, log[g].generation)?);
            let me = panel.len() + pi;
            for p in 0..panel.len() {
                for leg in 0..2u64 {
                    for rep in 0..k {
                        let s = analysis_seed(&[3, ri as u64, g as u64, p as u64, rep], leg);
                        specs.push(GameSpec::new(me, p, s));
                    }
                }
            }
        }
        let results = executor.play_round(&teams, &specs)?;
        let mut points = Vec::new();
        for (pi, &g) in picks.iter().enumerate() {
            let me = panel.len() + pi;
            let (mut w, mut d, mut l) = (0, 0, 0);
            for (s, res) in specs.iter().zip(&results) {
                if s.a == me {
                    match s.outcome(res) {
                        Outcome::FirstWins => w += 1,
                        Outcome::Draw => d += 1,
                        Outcome::SecondWins => l += 1,
                    }
                }
            }
            points.push(CurvePoint {
                generation: log[g].generation,
                games_total: log[g].games_total,
                wall_s: log[g].wall_s,
                panel_score: score(w, d, w + d + l),
                panel_games: w + d + l,
            });
        }
        let step = log.len().div_ceil(100).max(1);
        let mut rows: Vec<LogRow> = log.iter().step_by(step).map(log_row).collect();
        if (log.len() - 1) % step != 0 {
            rows.push(log_row(log.last().expect("not empty")));
        }
        curves.push(RunCurve {
            ranking: r.0.as_str().into(),
            seed: r.1,
            curve: points,
            log: rows,
        });
    }
    say(
        options,
        format_args!(
            "outcome: progress curves, {:.1} s",
            t.elapsed().as_secs_f64()
        ),
    );
    let report = OutcomeReport {
        config: config.outcome.clone(),
        equal_games,
        equal_generations,
        panel: panel_names,
        curves,
    };
    write_json(&path, &report)?;
    Ok(report)
}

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
            say(
                &options,
                format_args!(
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
                ),
            );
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

/// `sos-evolve experiment CONFIG.toml`.
#[derive(clap::Args, Debug)]
pub struct ExperimentArgs {
    /// The experiment config (TOML; see the `experiment` module docs).
    pub config: PathBuf,
    /// Override the config's out_dir.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Worker threads (0 = one per core); results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Go on although OUT was started with other run settings (changed runs start over).
    #[arg(long)]
    pub force: bool,
    /// Recompute accuracy.json and outcome.json even when present.
    #[arg(long)]
    pub redo_analysis: bool,
    /// No progress lines.
    #[arg(long, short)]
    pub quiet: bool,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
}

/// `sos-evolve accuracy RUN_DIR`.
#[derive(clap::Args, Debug)]
pub struct AccuracyArgs {
    /// A run directory (its populations/ snapshots and checkpoint.json are measured).
    pub run_dir: PathBuf,
    /// Only these generations (comma-separated).
    #[arg(long, value_delimiter = ',')]
    pub generations: Option<Vec<u64>>,
    /// Tournament seeds per population.
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u64).range(1..))]
    pub trials: u64,
    /// Worker threads (0 = one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Print the results as JSON.
    #[arg(long)]
    pub json: bool,
}

fn out_line(s: &str) {
    use std::io::Write as _;
    let _ = writeln!(std::io::stdout(), "{s}");
}

fn fmt_stat(s: &Stat) -> String {
    format!("{:.3} ± {:.3}", s.mean, s.sd)
}

fn print_summaries(summaries: &[Summary]) {
    out_line(&format!(
        "{:<18} {:>6}  {:>15}  {:>15}  {:>15}  {:>15}  {:>10}",
        "method",
        "games",
        "tau-b (keys)",
        "tau (orders)",
        "champion agrees",
        "elite overlap",
        "champ. place"
    ));
    for s in summaries {
        out_line(&format!(
            "{:<18} {:>6}  {:>15}  {:>15}  {:>15}  {:>15}  {:>10.2}",
            s.method,
            s.games_per_ranking,
            fmt_stat(&s.tau_b),
            fmt_stat(&s.tau_order),
            fmt_stat(&s.champion_agreement),
            fmt_stat(&s.elite_overlap),
            s.champion_reference_place.mean
        ));
    }
}

/// The `experiment` subcommand.
pub fn experiment_cmd(a: ExperimentArgs) -> Result<i32, String> {
    let mut config = ExperimentConfig::from_toml_file(&a.config).map_err(|e| e.to_string())?;
    if let Some(o) = a.out {
        config.out_dir = o;
    }
    if let Some(t) = a.threads {
        config.threads = t;
    }
    let summary = run(
        &config,
        ExperimentOptions {
            force: a.force,
            redo_analysis: a.redo_analysis,
            verbose: !a.quiet,
        },
    )
    .map_err(|e| e.to_string())?;
    if a.json {
        out_line(&serde_json::to_string_pretty(&summary).expect("a summary serializes"));
        return Ok(0);
    }
    out_line(&format!(
        "experiment in {}: population {}, elite {}",
        config.out_dir.display(),
        summary.population,
        summary.elite
    ));
    for r in &summary.runs {
        out_line(&format!(
            "  {:<15} seed {:<4} {:>5} generations {:>8} games {:>8.1} s",
            r.ranking, r.seed, r.generations, r.games_total, r.wall_s
        ));
    }
    if let Some(acc) = &summary.accuracy {
        out_line("ranking accuracy against the round robin of the same population:");
        print_summaries(acc);
    }
    for (label, rows) in [
        (
            format!("equal games ({} per run)", summary.at_games.unwrap_or(0)),
            &summary.equal_games,
        ),
        (
            format!(
                "equal generations (generation {})",
                summary.at_generation.unwrap_or(0)
            ),
            &summary.equal_generations,
        ),
    ] {
        out_line(&format!(
            "cross-tournament at {label}: score against the other arms' champions"
        ));
        for h in rows {
            out_line(&format!(
                "  {:<15} {:>5} games  {}W {}D {}L  score {:.3}",
                h.arm, h.games, h.wins, h.draws, h.losses, h.score
            ));
        }
    }
    out_line(&format!(
        "results: {}/{{{ACCURACY_FILE},{OUTCOME_FILE},{SUMMARY_FILE}}}",
        config.out_dir.display()
    ));
    Ok(0)
}

/// The `accuracy` subcommand.
pub fn accuracy_cmd(a: AccuracyArgs) -> Result<i32, String> {
    let files = accuracy::run_populations(&a.run_dir).map_err(|e| e.to_string())?;
    let first = accuracy::load_population(&files[0]).map_err(|e| e.to_string())?;
    let executor =
        LocalExecutor::new(first.config.game.clone(), a.threads).map_err(|e| e.to_string())?;
    let pops = accuracy::measure_files(&executor, &files, a.generations.as_deref(), a.trials)
        .map_err(|e| e.to_string())?;
    if pops.is_empty() {
        return Err(format!(
            "{}: no saved population of the generations asked for",
            a.run_dir.display()
        ));
    }
    let n = first.population.len();
    let (overall, by_generation, _) = summarize_accuracy(&pops, n);
    if a.json {
        #[derive(Serialize)]
        struct Out<'a> {
            run_dir: String,
            population: usize,
            populations: &'a [PopulationAccuracy],
            overall: &'a [Summary],
            by_generation: &'a [GroupSummary],
        }
        let out = Out {
            run_dir: a.run_dir.display().to_string(),
            population: n,
            populations: &pops,
            overall: &overall,
            by_generation: &by_generation,
        };
        out_line(&serde_json::to_string_pretty(&out).expect("results serialize"));
        return Ok(0);
    }
    out_line(&format!(
        "ranking accuracy of {} (population {n}, {} trials per population) against the round robin:",
        a.run_dir.display(),
        a.trials
    ));
    for g in &by_generation {
        out_line(&format!("{}:", g.group));
        print_summaries(&g.summaries);
    }
    out_line("all populations:");
    print_summaries(&overall);
    Ok(0)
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
    fn spread_covers_first_and_last() {
        assert_eq!(spread(10, 4), vec![0, 3, 6, 9]);
        assert_eq!(spread(3, 16), vec![0, 1, 2]);
        assert_eq!(spread(5, 1), vec![4]);
        assert!(spread(0, 3).is_empty());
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
            },
            ..c.clone()
        };
        assert!(bad
            .validate()
            .unwrap_err()
            .to_string()
            .contains("accuracy.arms"));
        let bad = ExperimentConfig {
            seeds: vec![1, 1],
            ..c
        };
        assert!(bad.validate().unwrap_err().to_string().contains("seeds"));
        assert!(toml::from_str::<ExperimentConfig>("populaton = 3").is_err());
    }
}
