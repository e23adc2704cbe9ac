//! The generation loop: rank the population (Swiss, round robin or random
//! pairing), log it, keep the hall of fame, breed the next generation,
//! checkpoint.
//!
//! Run directory:
//! - `config.toml`: the resolved config of the run
//! - `log.jsonl`: one JSON line per generation
//! - `champion.json`: the champion of the last ranked generation
//! - `hall_of_fame/gen-NNNNNN.json`: the champion of every k-th generation
//! - `checkpoint.json`: everything needed to continue bit for bit (written
//!   before generation 0 too, so a run killed at any moment can `--resume`)
//! - `checkpoint.prev.json`: the checkpoint before it; `--resume` falls back to
//!   it when `checkpoint.json` is damaged (moved aside to `checkpoint.damaged.json`)
//!
//! Every random stream is derived from the run seed and the generation (see
//! [`crate::seeds`]), so a checkpoint holds the population and counters but no
//! RNG state, and `--resume` reaches the same champion as an uninterrupted run.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use sos_soccer::{GameResult, GuidelineCounts, MatchConfig};
use thiserror::Error;

use crate::evaluate::{round_specs, EvalError, Executor, GameSpec, LocalExecutor};
use crate::files::{atomic_write, bad_field, remove_stale_temps};
use crate::ga::{GaConfig, GaConfigError};
use crate::genome::{Genome, GenomeError, Provenance};
use crate::network::{Shape, DEFAULT_HIDDEN, MAX_HIDDEN};
use crate::seeds::{self, stream};
use crate::swiss::Outcome;
use crate::{random_pairing, round_robin, swiss};

/// Format tag and version of `checkpoint.json`.
pub const CHECKPOINT_FORMAT: &str = "sos-evolve-checkpoint";
pub const CHECKPOINT_VERSION: u32 = 1;

/// Largest population accepted (a round robin of it is ~5 million games a generation).
pub const MAX_POPULATION: usize = 100_000;

/// How a generation is ranked.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Ranking {
    /// ceil(log2 n) rounds of floor(n/2) games (the paper's method).
    Swiss,
    /// All n(n-1)/2 games (the paper's baseline).
    RoundRobin,
    /// The Swiss game count on random pairings, ranked by points (a control;
    /// see [`crate::random_pairing`]).
    RandomPairing,
}

impl Ranking {
    pub fn as_str(self) -> &'static str {
        match self {
            Ranking::Swiss => "swiss",
            Ranking::RoundRobin => "round-robin",
            Ranking::RandomPairing => "random-pairing",
        }
    }

    /// Games this ranking plays for a population of n.
    pub fn games(self, n: usize) -> usize {
        match self {
            Ranking::Swiss => swiss::games(n),
            Ranking::RoundRobin => round_robin::games(n),
            Ranking::RandomPairing => random_pairing::games(n),
        }
    }
}

/// Everything that defines a training run (the TOML file; flags override it).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrainConfig {
    /// Genomes per generation (>= 2).
    pub population: usize,
    /// Generations to rank (>= 1).
    pub generations: u64,
    /// Hidden neurons of the network (0..=64).
    pub hidden: usize,
    pub ranking: Ranking,
    /// The run seed: every random stream derives from it.
    pub seed: u64,
    /// Worker threads for the games (0 = one per core). Does not change results.
    pub threads: usize,
    /// The run directory.
    pub out_dir: PathBuf,
    /// Every k-th generation's champion goes into the hall of fame (paper: 10).
    pub hall_of_fame_interval: u64,
    /// A checkpoint every k generations (and always at the end and on Ctrl-C).
    pub checkpoint_interval: u64,
    pub ga: GaConfig,
    /// The simulator config of every game (raw units: `normalize` must stay false).
    #[serde(rename = "match")]
    pub game: MatchConfig,
}

impl Default for TrainConfig {
    fn default() -> Self {
        Self {
            population: 20,
            generations: 100,
            hidden: DEFAULT_HIDDEN,
            ranking: Ranking::Swiss,
            seed: 1,
            threads: 0,
            out_dir: PathBuf::from("runs/default"),
            hall_of_fame_interval: 10,
            checkpoint_interval: 10,
            ga: GaConfig::default(),
            game: MatchConfig::default(),
        }
    }
}

/// Why a run could not start or go on.
#[derive(Debug, Error)]
pub enum TrainError {
    #[error("invalid option `{option}` = {value}: expected {allowed}")]
    Option {
        option: String,
        value: String,
        allowed: String,
    },
    #[error(transparent)]
    Ga(#[from] GaConfigError),
    #[error("invalid match config: {0}")]
    Match(#[from] sos_soccer::ConfigError),
    #[error("cannot read config file {path}: {message}")]
    ConfigFile { path: PathBuf, message: String },
    #[error("{path} already holds a run; continue it with `--resume {path}`, start over with `--force`, or choose another `--out`")]
    RunExists { path: PathBuf },
    #[error("{path}: {message}")]
    Checkpoint { path: PathBuf, message: String },
    #[error(
        "`{option}` cannot change when resuming: the run was started with {was}, asked for {now}"
    )]
    ResumeChange {
        option: &'static str,
        was: String,
        now: String,
    },
    #[error("cannot write {path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error(transparent)]
    Genome(#[from] GenomeError),
    #[error(transparent)]
    Eval(#[from] EvalError),
}

fn bad(option: &str, value: impl ToString, allowed: &str) -> TrainError {
    TrainError::Option {
        option: option.into(),
        value: value.to_string(),
        allowed: allowed.into(),
    }
}

impl TrainConfig {
    /// Reads a TOML config; missing keys take their defaults, unknown keys are an error.
    pub fn from_toml_file(path: &Path) -> Result<Self, TrainError> {
        let text = std::fs::read_to_string(path).map_err(|e| TrainError::ConfigFile {
            path: path.into(),
            message: e.to_string(),
        })?;
        toml::from_str(&text).map_err(|e| TrainError::ConfigFile {
            path: path.into(),
            message: e.to_string(),
        })
    }

    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a TrainConfig always serializes")
    }

    pub fn shape(&self) -> Shape {
        Shape::new(self.hidden).expect("validated")
    }

    pub fn validate(&self) -> Result<(), TrainError> {
        if !(2..=MAX_POPULATION).contains(&self.population) {
            return Err(bad(
                "population",
                self.population,
                "an integer in 2..=100000",
            ));
        }
        if self.generations == 0 {
            return Err(bad("generations", 0, "an integer >= 1"));
        }
        if self.hidden > MAX_HIDDEN {
            return Err(bad("hidden", self.hidden, "an integer in 0..=64"));
        }
        if self.hall_of_fame_interval == 0 {
            return Err(bad("hall_of_fame_interval", 0, "an integer >= 1"));
        }
        if self.checkpoint_interval == 0 {
            return Err(bad("checkpoint_interval", 0, "an integer >= 1"));
        }
        if self.threads > 1024 {
            return Err(bad("threads", self.threads, "0 (one per core) or 1..=1024"));
        }
        self.ga.validate()?;
        self.game.validate()?;
        if self.game.normalize {
            return Err(bad(
                "match.normalize",
                true,
                "false: the paper's networks read and write raw units",
            ));
        }
        Ok(())
    }
}

/// How the run reports progress.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Progress {
    /// A bar with ETA on a terminal, a plain line per generation otherwise.
    Auto,
    /// A plain line per generation on stderr.
    Lines,
    /// Nothing.
    Quiet,
}

/// How a run ended.
#[derive(Clone, Debug)]
pub struct TrainOutcome {
    pub run_dir: PathBuf,
    /// Generations ranked so far (the next one to rank).
    pub generations_done: u64,
    /// All configured generations are done.
    pub finished: bool,
    /// Stopped by the stop flag (Ctrl-C) or `stop_after`.
    pub stopped: bool,
    /// The champion of the last ranked generation.
    pub champion: Genome,
    pub games_total: u64,
    pub wall_s: f64,
}

impl TrainOutcome {
    pub fn champion_path(&self) -> PathBuf {
        self.run_dir.join(CHAMPION_FILE)
    }
    pub fn log_path(&self) -> PathBuf {
        self.run_dir.join(LOG_FILE)
    }
    pub fn hall_of_fame_dir(&self) -> PathBuf {
        self.run_dir.join(HALL_OF_FAME_DIR)
    }
    pub fn checkpoint_path(&self) -> PathBuf {
        self.run_dir.join(CHECKPOINT_FILE)
    }
}

pub const CONFIG_FILE: &str = "config.toml";
pub const LOG_FILE: &str = "log.jsonl";
pub const CHAMPION_FILE: &str = "champion.json";
pub const HALL_OF_FAME_DIR: &str = "hall_of_fame";
pub const CHECKPOINT_FILE: &str = "checkpoint.json";
pub const PREV_CHECKPOINT_FILE: &str = "checkpoint.prev.json";
pub const DAMAGED_CHECKPOINT_FILE: &str = "checkpoint.damaged.json";

/// The file name of generation g's hall-of-fame champion.
pub fn hall_of_fame_file(generation: u64) -> String {
    format!("gen-{generation:06}.json")
}

/// The saved state between generations.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Checkpoint {
    format: String,
    version: u32,
    config: TrainConfig,
    /// The generation `population` is (not yet ranked).
    next_generation: u64,
    population: Vec<serde_json::Value>,
    /// Champion of generation next_generation - 1.
    champion: serde_json::Value,
    games_total: u64,
    round_robin_games_total: u64,
    wall_s: f64,
}

/// A ranked generation.
#[derive(Clone, Debug)]
pub struct RankedGeneration {
    /// Population indices, best first.
    pub order: Vec<usize>,
    /// Every game played, with its result (home/away per [`GameSpec::sides`]).
    pub games: Vec<(GameSpec, GameResult)>,
}

/// Ranks one generation with the Swiss system: a round is one executor call.
pub fn rank_swiss(
    executor: &dyn Executor,
    population: &[Genome],
    run_seed: u64,
    generation: u64,
) -> Result<RankedGeneration, EvalError> {
    let mut played = Vec::with_capacity(swiss::games(population.len()));
    let tournament = swiss::run(population.len(), |round, pairing| {
        let specs = round_specs(&pairing.games, run_seed, generation, round as u64);
        let results = executor.play_round(population, &specs)?;
        let outcomes: Vec<Outcome> = specs
            .iter()
            .zip(&results)
            .map(|(s, r)| s.outcome(r))
            .collect();
        played.extend(specs.into_iter().zip(results));
        Ok::<_, EvalError>(outcomes)
    })?;
    Ok(RankedGeneration {
        order: tournament.standings(),
        games: played,
    })
}

/// Ranks one generation with the full round robin (one executor call).
pub fn rank_round_robin(
    executor: &dyn Executor,
    population: &[Genome],
    run_seed: u64,
    generation: u64,
) -> Result<RankedGeneration, EvalError> {
    let n = population.len();
    let pairs = round_robin::pairs(n);
    let specs: Vec<GameSpec> = pairs
        .iter()
        .enumerate()
        .map(|(k, &(a, b))| {
            GameSpec::new(a, b, seeds::game_seed(run_seed, generation, 0, k as u64))
        })
        .collect();
    let results = executor.play_round(population, &specs)?;
    let outcomes: Vec<Outcome> = specs
        .iter()
        .zip(&results)
        .map(|(s, r)| s.outcome(r))
        .collect();
    let records = round_robin::records(n, &pairs, &outcomes);
    Ok(RankedGeneration {
        order: round_robin::order_by_points(&records),
        games: specs.into_iter().zip(results).collect(),
    })
}

/// Ranks one generation with `ranking`.
pub fn rank(
    ranking: Ranking,
    executor: &dyn Executor,
    population: &[Genome],
    run_seed: u64,
    generation: u64,
) -> Result<RankedGeneration, EvalError> {
    match ranking {
        Ranking::Swiss => rank_swiss(executor, population, run_seed, generation),
        Ranking::RoundRobin => rank_round_robin(executor, population, run_seed, generation),
        Ranking::RandomPairing => {
            random_pairing::rank(executor, population, run_seed, generation).map(|r| r.0)
        }
    }
}

/// How the champion did in its generation's games.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ChampionStats {
    pub games: u32,
    pub wins: u32,
    pub draws: u32,
    pub losses: u32,
    /// Guideline counts summed over its games.
    pub counts: GuidelineCounts,
    /// Mean fitness per game.
    pub mean_fitness: f64,
}

/// The champion's record in a ranked generation.
pub fn champion_stats(ranked: &RankedGeneration) -> ChampionStats {
    let champ = ranked.order[0];
    let mut s = ChampionStats::default();
    let mut fitness = 0.0;
    for (spec, result) in &ranked.games {
        let side = if spec.a == champ {
            spec.side_of_a()
        } else if spec.b == champ {
            1 - spec.side_of_a()
        } else {
            continue;
        };
        s.games += 1;
        match result.winner() {
            None => s.draws += 1,
            Some(w) if w == side => s.wins += 1,
            Some(_) => s.losses += 1,
        }
        let c = &result.counts[side];
        let t = &mut s.counts;
        t.coverage += c.coverage;
        t.near_ball += c.near_ball;
        t.kicks += c.kicks;
        t.counted_kicks += c.counted_kicks;
        t.counted_out_kicks += c.counted_out_kicks;
        t.out_kicks += c.out_kicks;
        t.ball_towards_goal += c.ball_towards_goal;
        t.goals += c.goals;
        fitness += result.fitness[side];
    }
    if s.games > 0 {
        s.mean_fitness = fitness / s.games as f64;
    }
    s
}

/// Mean pairwise L1 distance between genomes, per gene.
pub fn diversity(population: &[Genome]) -> f64 {
    let n = population.len();
    if n < 2 {
        return 0.0;
    }
    let mut sum = 0.0;
    for i in 0..n {
        for j in i + 1..n {
            sum += population[i].l1_distance(&population[j]);
        }
    }
    let genes = population[0].genes.len().max(1);
    sum / ((n * (n - 1) / 2) as f64 * genes as f64)
}

/// One line of `log.jsonl`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LogLine {
    pub generation: u64,
    /// Games played to rank this generation.
    pub games: u64,
    pub games_total: u64,
    /// What a round robin of every generation so far would have played.
    pub round_robin_games_total: u64,
    /// 1 - games_total / round_robin_games_total.
    pub saving: f64,
    /// Seconds since the run started (over all sessions of a resumed run).
    pub wall_s: f64,
    pub generation_s: f64,
    pub champion: ChampionStats,
    /// Mean pairwise L1 distance per gene of the ranked population.
    pub diversity: f64,
}

/// Options of one `train` call that are not part of the run's config.
pub struct RunOptions<'a> {
    /// Start over in a directory that already holds a run.
    pub force: bool,
    /// Stop (with a checkpoint) after this many generations are done in total.
    pub stop_after: Option<u64>,
    /// Set by Ctrl-C: checkpoint after the current generation and stop.
    pub stop: Option<&'a AtomicBool>,
    pub progress: Progress,
}

impl Default for RunOptions<'_> {
    fn default() -> Self {
        Self {
            force: false,
            stop_after: None,
            stop: None,
            progress: Progress::Quiet,
        }
    }
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> TrainError + '_ {
    move |source| TrainError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// A checked checkpoint and the file it came from.
struct Loaded {
    path: PathBuf,
    /// Why `checkpoint.json` was not used, when this is `checkpoint.prev.json`.
    fallback: Option<TrainError>,
    checkpoint: Checkpoint,
    population: Vec<Genome>,
    champion: Genome,
}

/// Reads a run's checkpoint, or the previous one when it is missing or damaged.
fn load_checkpoint(dir: &Path) -> Result<Loaded, TrainError> {
    let path = dir.join(CHECKPOINT_FILE);
    let why = match load_checkpoint_file(&path) {
        Ok(x) => return Ok(Loaded::new(path, None, x)),
        Err(e) => e,
    };
    let prev = dir.join(PREV_CHECKPOINT_FILE);
    match load_checkpoint_file(&prev) {
        Ok(x) => Ok(Loaded::new(prev, Some(why), x)),
        // Report what is wrong with the newest one.
        Err(_) => Err(why),
    }
}

impl Loaded {
    fn new(
        path: PathBuf,
        fallback: Option<TrainError>,
        (checkpoint, population, champion): (Checkpoint, Vec<Genome>, Genome),
    ) -> Self {
        Self {
            path,
            fallback,
            checkpoint,
            population,
            champion,
        }
    }
}

/// The checkpoint `--resume` would continue from and its next generation
/// (reads and checks it all; changes nothing).
pub fn checkpoint_generation(dir: &Path) -> Result<(PathBuf, u64), TrainError> {
    load_checkpoint(dir).map(|l| (l.path, l.checkpoint.next_generation))
}

/// Reads one checkpoint file: its config, the population to rank next and the counters.
fn load_checkpoint_file(path: &Path) -> Result<(Checkpoint, Vec<Genome>, Genome), TrainError> {
    let path = path.to_path_buf();
    let text = std::fs::read_to_string(&path).map_err(|e| TrainError::Checkpoint {
        path: path.clone(),
        message: format!("cannot read the checkpoint ({e}); is this a run directory?"),
    })?;
    let value: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| TrainError::Checkpoint {
            path: path.clone(),
            message: format!("damaged checkpoint (not valid JSON: {e})"),
        })?;
    if value.get("format").and_then(|v| v.as_str()) != Some(CHECKPOINT_FORMAT) {
        return Err(TrainError::Checkpoint {
            path,
            message: format!(
                "not a sos-evolve checkpoint (expected \"format\": \"{CHECKPOINT_FORMAT}\")"
            ),
        });
    }
    if value.get("version").and_then(|v| v.as_u64()) != Some(CHECKPOINT_VERSION as u64) {
        return Err(TrainError::Checkpoint {
            path,
            message: format!(
                "checkpoint version {:?}; this build reads version {CHECKPOINT_VERSION}",
                value.get("version")
            ),
        });
    }
    let cp: Checkpoint = serde_json::from_value(value.clone()).map_err(|e| {
        let good = serde_json::to_value(Checkpoint {
            format: CHECKPOINT_FORMAT.into(),
            version: CHECKPOINT_VERSION,
            config: TrainConfig::default(),
            next_generation: 0,
            population: vec![],
            champion: serde_json::Value::Null,
            games_total: 0,
            round_robin_games_total: 0,
            wall_s: 0.0,
        })
        .expect("a checkpoint always serializes");
        let ok = |v: &serde_json::Value| serde_json::from_value::<Checkpoint>(v.clone()).is_ok();
        TrainError::Checkpoint {
            path: path.clone(),
            message: match bad_field(&good, &value, &ok) {
                Some(field) => format!("damaged checkpoint: field `{field}`: {e}"),
                None => format!("damaged checkpoint: {e}"),
            },
        }
    })?;
    cp.config.validate().map_err(|e| TrainError::Checkpoint {
        path: path.clone(),
        message: format!("damaged checkpoint: its config has {e}"),
    })?;
    let shape = cp.config.shape();
    // Errors name the genome inside the file: `checkpoint.json#population[3]`.
    let inside = |what: String| PathBuf::from(format!("{}#{what}", path.display()));
    let mut population = Vec::with_capacity(cp.population.len());
    for (i, g) in cp.population.iter().enumerate() {
        let at = inside(format!("population[{i}]"));
        let genome = Genome::from_value(g.clone(), &at)?;
        if genome.shape != shape {
            return Err(GenomeError::WrongShape {
                path: at,
                expected: shape,
                found: genome.shape,
            }
            .into());
        }
        population.push(genome);
    }
    if population.len() != cp.config.population {
        return Err(TrainError::Checkpoint {
            path,
            message: format!(
                "{} genomes for a population of {}",
                population.len(),
                cp.config.population
            ),
        });
    }
    let champion = Genome::from_value(cp.champion.clone(), &inside("champion".into()))?;
    Ok((cp, population, champion))
}

/// Where a resumed run may differ from the one it continues.
fn check_resume(was: &TrainConfig, now: &TrainConfig) -> Result<(), TrainError> {
    let same = |option: &'static str, a: String, b: String| {
        if a == b {
            Ok(())
        } else {
            Err(TrainError::ResumeChange {
                option,
                was: a,
                now: b,
            })
        }
    };
    same(
        "population",
        was.population.to_string(),
        now.population.to_string(),
    )?;
    same("hidden", was.hidden.to_string(), now.hidden.to_string())?;
    same(
        "ranking",
        was.ranking.as_str().into(),
        now.ranking.as_str().into(),
    )?;
    same("seed", was.seed.to_string(), now.seed.to_string())?;
    same("ga", format!("{:?}", was.ga), format!("{:?}", now.ga))?;
    same(
        "match",
        format!("{:?}", was.game),
        format!("{:?}", now.game),
    )?;
    Ok(())
}

/// Overrides a resumed run may apply: generations, threads and the intervals.
#[derive(Clone, Debug, Default)]
pub struct ResumeOverrides {
    pub generations: Option<u64>,
    pub threads: Option<usize>,
    pub hall_of_fame_interval: Option<u64>,
    pub checkpoint_interval: Option<u64>,
}

/// Continues the run in `dir` from its checkpoint (same final champion, bit
/// for bit, as a run never interrupted). `changed`, when given, must agree
/// with the run on everything but generations, threads and intervals.
pub fn resume(
    dir: &Path,
    overrides: &ResumeOverrides,
    changed: Option<&TrainConfig>,
    options: RunOptions,
) -> Result<TrainOutcome, TrainError> {
    resume_with(dir, overrides, changed, options, None)
}

/// Makes the executor of a run from its config (a cluster's, say); without
/// one a run plays on a [`LocalExecutor`] of `config.threads` threads. Every
/// executor gives the same results, so the run's files do not depend on it.
pub type ExecutorFactory<'a> =
    dyn Fn(&TrainConfig) -> Result<Box<dyn Executor + 'a>, EvalError> + Sync + 'a;

/// [`resume`] with the games played by `executor`'s executor.
pub fn resume_with(
    dir: &Path,
    overrides: &ResumeOverrides,
    changed: Option<&TrainConfig>,
    options: RunOptions,
    executor: Option<&ExecutorFactory>,
) -> Result<TrainOutcome, TrainError> {
    let loaded = load_checkpoint(dir)?;
    if let Some(why) = &loaded.fallback {
        restore_previous_checkpoint(dir, why, loaded.checkpoint.next_generation)?;
    }
    let Loaded {
        checkpoint: cp,
        population,
        champion,
        ..
    } = loaded;
    let mut config = cp.config.clone();
    if let Some(now) = changed {
        check_resume(&config, now)?;
    }
    if let Some(g) = overrides.generations {
        config.generations = g;
    }
    if let Some(t) = overrides.threads {
        config.threads = t;
    }
    if let Some(k) = overrides.hall_of_fame_interval {
        config.hall_of_fame_interval = k;
    }
    if let Some(k) = overrides.checkpoint_interval {
        config.checkpoint_interval = k;
    }
    config.out_dir = dir.to_path_buf();
    config.validate()?;
    // Log lines past the checkpoint belong to generations that will be ranked again.
    let log = dir.join(LOG_FILE);
    if let Ok(text) = std::fs::read_to_string(&log) {
        let kept: String = text
            .lines()
            .filter(|l| {
                serde_json::from_str::<LogLine>(l).is_ok_and(|x| x.generation < cp.next_generation)
            })
            .map(|l| format!("{l}\n"))
            .collect();
        atomic_write(&log, kept.as_bytes()).map_err(io_err(&log))?;
    }
    let state = State {
        next_generation: cp.next_generation,
        population,
        champion,
        games_total: cp.games_total,
        round_robin_games_total: cp.round_robin_games_total,
        wall_before: cp.wall_s,
    };
    run(config, state, options, executor)
}

/// Puts the previous checkpoint back in place of a missing or damaged
/// `checkpoint.json` (kept as `checkpoint.damaged.json`), so that the next
/// checkpoint write cannot rotate a damaged file over the good one.
fn restore_previous_checkpoint(
    dir: &Path,
    why: &TrainError,
    generation: u64,
) -> Result<(), TrainError> {
    let path = dir.join(CHECKPOINT_FILE);
    let prev = dir.join(PREV_CHECKPOINT_FILE);
    let damaged = dir.join(DAMAGED_CHECKPOINT_FILE);
    if path.exists() {
        std::fs::rename(&path, &damaged).map_err(io_err(&damaged))?;
    }
    let bytes = std::fs::read(&prev).map_err(io_err(&prev))?;
    atomic_write(&path, &bytes).map_err(io_err(&path))?;
    err_line(format_args!(
        "warning: {why}\nresuming from the previous checkpoint {} (generation {generation}); {}",
        prev.display(),
        if damaged.exists() {
            format!("the damaged one is kept as {}", damaged.display())
        } else {
            "checkpoint.json was missing".to_string()
        }
    ));
    Ok(())
}

/// Starts a new run in `config.out_dir`.
pub fn train(config: TrainConfig, options: RunOptions) -> Result<TrainOutcome, TrainError> {
    train_with(config, options, None)
}

/// [`train`] with the games played by `executor`'s executor.
pub fn train_with(
    config: TrainConfig,
    options: RunOptions,
    executor: Option<&ExecutorFactory>,
) -> Result<TrainOutcome, TrainError> {
    config.validate()?;
    let dir = config.out_dir.clone();
    if [CHECKPOINT_FILE, PREV_CHECKPOINT_FILE, LOG_FILE]
        .iter()
        .any(|f| dir.join(f).exists())
    {
        if !options.force {
            return Err(TrainError::RunExists { path: dir });
        }
        for f in [
            CHECKPOINT_FILE,
            PREV_CHECKPOINT_FILE,
            DAMAGED_CHECKPOINT_FILE,
            LOG_FILE,
            CHAMPION_FILE,
            "tournament.json",
        ] {
            let _ = std::fs::remove_file(dir.join(f));
        }
        let _ = std::fs::remove_dir_all(dir.join(HALL_OF_FAME_DIR));
    }
    let mut rng =
        ChaCha8Rng::seed_from_u64(seeds::derive(config.seed, &[stream::INITIAL_POPULATION]));
    let shape = config.shape();
    let population: Vec<Genome> = (0..config.population)
        .map(|_| config.ga.random_genome(shape, &mut rng))
        .collect();
    let state = State {
        next_generation: 0,
        champion: population[0].clone(),
        population,
        games_total: 0,
        round_robin_games_total: 0,
        wall_before: 0.0,
    };
    run(config, state, options, executor)
}

struct State {
    next_generation: u64,
    population: Vec<Genome>,
    champion: Genome,
    games_total: u64,
    round_robin_games_total: u64,
    wall_before: f64,
}

fn write_checkpoint(config: &TrainConfig, state: &State, wall_s: f64) -> Result<(), TrainError> {
    let cp = Checkpoint {
        format: CHECKPOINT_FORMAT.into(),
        version: CHECKPOINT_VERSION,
        config: config.clone(),
        next_generation: state.next_generation,
        population: state.population.iter().map(Genome::to_value).collect(),
        champion: state.champion.to_value(),
        games_total: state.games_total,
        round_robin_games_total: state.round_robin_games_total,
        wall_s,
    };
    let path = config.out_dir.join(CHECKPOINT_FILE);
    let text = serde_json::to_string(&cp).expect("a checkpoint always serializes");
    // Keep the one it replaces: resume falls back to it if this one is ever damaged.
    if let Ok(old) = std::fs::read(&path) {
        let prev = config.out_dir.join(PREV_CHECKPOINT_FILE);
        atomic_write(&prev, &old).map_err(io_err(&prev))?;
    }
    atomic_write(&path, text.as_bytes()).map_err(io_err(&path))?;
    // Before generation 0 is ranked there is no champion yet.
    if state.next_generation > 0 {
        state.champion.save(&config.out_dir.join(CHAMPION_FILE))?;
    }
    Ok(())
}

/// A line on stderr; a closed stderr is not worth a panic.
fn err_line(args: std::fmt::Arguments) {
    use std::io::Write as _;
    let _ = writeln!(std::io::stderr(), "{args}");
}

/// The progress display.
enum Reporter {
    Bar(indicatif::ProgressBar),
    Lines,
    Quiet,
}

impl Reporter {
    fn new(progress: Progress, config: &TrainConfig, start: u64) -> Self {
        let terminal = std::io::stderr().is_terminal();
        match progress {
            Progress::Quiet => Reporter::Quiet,
            Progress::Lines => Reporter::Lines,
            Progress::Auto if !terminal => Reporter::Lines,
            Progress::Auto => {
                let bar = indicatif::ProgressBar::new(config.generations);
                bar.set_style(
                    indicatif::ProgressStyle::with_template(
                        "{elapsed_precise} [{bar:30}] gen {pos}/{len} ETA {eta} {wide_msg}",
                    )
                    .expect("a valid template")
                    .progress_chars("=> "),
                );
                bar.set_position(start);
                bar.reset_eta();
                Reporter::Bar(bar)
            }
        }
    }

    fn report(&self, line: &LogLine, generations: u64) {
        let c = &line.champion;
        let n = c.games.max(1) as f64;
        let summary = format!(
            "champion {}W {}D {}L, per game: coverage {:.0} near-ball {:.1} kicks {:.1} ball-to-goal {:.1} goals {:.2}; diversity {:.3}",
            c.wins,
            c.draws,
            c.losses,
            c.counts.coverage as f64 / n,
            c.counts.near_ball as f64 / n,
            c.counts.counted_kicks as f64 / n,
            c.counts.ball_towards_goal as f64 / n,
            c.counts.goals as f64 / n,
            line.diversity
        );
        match self {
            Reporter::Quiet => {}
            Reporter::Lines => err_line(format_args!(
                "generation {}/{generations}: {} games ({} so far, a round robin: {}), {:.2} s; {summary}",
                line.generation + 1,
                line.games,
                line.games_total,
                line.round_robin_games_total,
                line.generation_s
            )),
            Reporter::Bar(bar) => {
                bar.set_position(line.generation + 1);
                bar.set_message(format!("{} games; {summary}", line.games_total));
            }
        }
    }

    fn finish(&self) {
        if let Reporter::Bar(bar) = self {
            bar.finish();
        }
    }
}

fn run(
    config: TrainConfig,
    mut state: State,
    options: RunOptions,
    make_executor: Option<&ExecutorFactory>,
) -> Result<TrainOutcome, TrainError> {
    let dir = config.out_dir.clone();
    let hof = dir.join(HALL_OF_FAME_DIR);
    std::fs::create_dir_all(&hof).map_err(io_err(&hof))?;
    remove_stale_temps(&dir);
    remove_stale_temps(&hof);
    let cfg_path = dir.join(CONFIG_FILE);
    atomic_write(&cfg_path, config.to_toml().as_bytes()).map_err(io_err(&cfg_path))?;
    // Checkpointed before the first generation, a run killed at any moment can resume.
    if state.next_generation == 0 {
        write_checkpoint(&config, &state, state.wall_before)?;
    }
    let executor: Box<dyn Executor + '_> = match make_executor {
        Some(make) => make(&config)?,
        None => Box::new(LocalExecutor::new(config.game.clone(), config.threads)?),
    };
    let log_path = dir.join(LOG_FILE);
    let mut log = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&log_path)
        .map_err(io_err(&log_path))?;
    let reporter = Reporter::new(options.progress, &config, state.next_generation);
    let start = Instant::now();
    let wall = |start: &Instant, before: f64| before + start.elapsed().as_secs_f64();
    let ranking_name = config.ranking.as_str().to_string();
    let mut stopped = false;
    let first_generation = state.next_generation;

    while state.next_generation < config.generations {
        let g = state.next_generation;
        let t = Instant::now();
        let ranked = rank(
            config.ranking,
            &*executor,
            &state.population,
            config.seed,
            g,
        )?;
        let games = ranked.games.len() as u64;
        state.games_total += games;
        state.round_robin_games_total += round_robin::games(config.population) as u64;
        let mut champion = state.population[ranked.order[0]].clone();
        champion.provenance = Provenance {
            run_seed: Some(config.seed),
            generation: Some(g),
            ranking: Some(ranking_name.clone()),
            rank: Some(0),
        };
        let line = LogLine {
            generation: g,
            games,
            games_total: state.games_total,
            round_robin_games_total: state.round_robin_games_total,
            saving: 1.0 - state.games_total as f64 / state.round_robin_games_total.max(1) as f64,
            wall_s: wall(&start, state.wall_before),
            generation_s: t.elapsed().as_secs_f64(),
            champion: champion_stats(&ranked),
            diversity: diversity(&state.population),
        };
        {
            use std::io::Write;
            let text = serde_json::to_string(&line).expect("a log line always serializes");
            writeln!(log, "{text}").map_err(io_err(&log_path))?;
        }
        if g.is_multiple_of(config.hall_of_fame_interval) {
            champion.save(&hof.join(hall_of_fame_file(g)))?;
        }
        // Breed the next generation from the ranked one.
        let mut rng = ChaCha8Rng::seed_from_u64(seeds::derive(config.seed, &[stream::GA, g]));
        let ranked_refs: Vec<&Genome> =
            ranked.order.iter().map(|&i| &state.population[i]).collect();
        state.population = config.ga.next_generation(&ranked_refs, &mut rng);
        state.champion = champion;
        state.next_generation = g + 1;
        reporter.report(&line, config.generations);

        let done = state.next_generation;
        let interrupted = options.stop.is_some_and(|s| s.load(Ordering::SeqCst));
        let stop_here = options.stop_after.is_some_and(|k| done >= k);
        if interrupted
            || stop_here
            || done.is_multiple_of(config.checkpoint_interval)
            || done == config.generations
        {
            write_checkpoint(&config, &state, wall(&start, state.wall_before))?;
        }
        if (interrupted || stop_here) && done < config.generations {
            stopped = true;
            break;
        }
    }
    reporter.finish();
    if state.next_generation >= config.generations && state.next_generation == first_generation {
        // A resume of a finished run has its final checkpoint too (with the
        // new config); a run that ranked generations wrote it in the loop.
        write_checkpoint(&config, &state, wall(&start, state.wall_before))?;
    }
    Ok(TrainOutcome {
        run_dir: dir,
        generations_done: state.next_generation,
        finished: state.next_generation >= config.generations,
        stopped,
        champion: state.champion,
        games_total: state.games_total,
        wall_s: wall(&start, state.wall_before),
    })
}

/// The hall-of-fame genomes of a run, in generation order.
pub fn hall_of_fame(dir: &Path) -> Result<Vec<(PathBuf, Genome)>, TrainError> {
    let hof = dir.join(HALL_OF_FAME_DIR);
    let entries = std::fs::read_dir(&hof).map_err(|e| TrainError::Checkpoint {
        path: hof.clone(),
        message: format!("no hall of fame here ({e}); is this a run directory?"),
    })?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.extension().is_some_and(|x| x == "json")
                && p.file_name()
                    .is_some_and(|n| n.to_string_lossy().starts_with("gen-"))
        })
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|p| Genome::load(&p).map(|g| (p, g)).map_err(TrainError::from))
        .collect()
}

/// The match config a run used (its config.toml), or the default without one.
pub fn run_match_config(dir: &Path) -> Result<MatchConfig, TrainError> {
    let path = dir.join(CONFIG_FILE);
    if path.exists() {
        Ok(TrainConfig::from_toml_file(&path)?.game)
    } else {
        Ok(MatchConfig::default())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("sos-trainer-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    fn small(name: &str, threads: usize) -> TrainConfig {
        TrainConfig {
            population: 7,
            generations: 6,
            hidden: 2,
            threads,
            seed: 42,
            out_dir: tmp(name),
            hall_of_fame_interval: 2,
            checkpoint_interval: 4,
            game: MatchConfig {
                max_cycles: 60,
                players_per_team: 5,
                ..Default::default()
            },
            ..Default::default()
        }
    }

    fn bits(g: &Genome) -> Vec<u32> {
        g.genes.iter().map(|x| x.to_bits()).collect()
    }

    #[test]
    fn one_and_two_threads_reach_the_same_champion() {
        let a = train(small("t1", 1), RunOptions::default()).unwrap();
        let b = train(small("t2", 2), RunOptions::default()).unwrap();
        assert_eq!(bits(&a.champion), bits(&b.champion));
        assert_eq!(a.games_total, 6 * swiss::games(7) as u64);
        let strip = |p: &Path| -> Vec<String> {
            std::fs::read_to_string(p)
                .unwrap()
                .lines()
                .map(|l| {
                    let mut v: serde_json::Value = serde_json::from_str(l).unwrap();
                    v["wall_s"] = 0.into();
                    v["generation_s"] = 0.into();
                    v.to_string()
                })
                .collect()
        };
        assert_eq!(strip(&a.log_path()), strip(&b.log_path()));
        assert_eq!(strip(&a.log_path()).len(), 6);
        let hof = hall_of_fame(&a.run_dir).unwrap();
        let gens: Vec<u64> = hof
            .iter()
            .map(|(_, g)| g.provenance.generation.unwrap())
            .collect();
        assert_eq!(gens, vec![0, 2, 4]);
        for d in [&a.run_dir, &b.run_dir] {
            std::fs::remove_dir_all(d).unwrap();
        }
    }

    #[test]
    fn resume_equals_uninterrupted() {
        for ranking in [Ranking::Swiss, Ranking::RoundRobin] {
            let mut full = small("full", 2);
            full.ranking = ranking;
            let whole = train(full.clone(), RunOptions::default()).unwrap();
            let mut part = full.clone();
            part.out_dir = tmp("part");
            // Stop after 3 generations (not a checkpoint multiple), then resume.
            let first = train(
                part.clone(),
                RunOptions {
                    stop_after: Some(3),
                    ..Default::default()
                },
            )
            .unwrap();
            assert!(first.stopped && !first.finished);
            assert_eq!(first.generations_done, 3);
            let second = resume(
                &part.out_dir,
                &ResumeOverrides::default(),
                None,
                RunOptions::default(),
            )
            .unwrap();
            assert!(second.finished);
            assert_eq!(bits(&second.champion), bits(&whole.champion));
            assert_eq!(second.games_total, whole.games_total);
            let a = std::fs::read_to_string(whole.champion_path()).unwrap();
            let b = std::fs::read_to_string(second.champion_path()).unwrap();
            assert_eq!(a, b);
            let lines = std::fs::read_to_string(second.log_path()).unwrap();
            let gens: Vec<u64> = lines
                .lines()
                .map(|l| serde_json::from_str::<LogLine>(l).unwrap().generation)
                .collect();
            assert_eq!(gens, (0..6).collect::<Vec<_>>());
            // Extending a finished run equals a longer run.
            let more = resume(
                &part.out_dir,
                &ResumeOverrides {
                    generations: Some(8),
                    ..Default::default()
                },
                None,
                RunOptions::default(),
            )
            .unwrap();
            let mut longer = full.clone();
            longer.generations = 8;
            longer.out_dir = tmp("longer");
            let long = train(longer.clone(), RunOptions::default()).unwrap();
            assert_eq!(bits(&more.champion), bits(&long.champion));
            for d in [&full.out_dir, &part.out_dir, &longer.out_dir] {
                std::fs::remove_dir_all(d).unwrap();
            }
        }
    }

    #[test]
    fn existing_runs_are_protected_and_resume_changes_are_refused() {
        let c = small("exists", 1);
        train(c.clone(), RunOptions::default()).unwrap();
        let e = train(c.clone(), RunOptions::default()).unwrap_err();
        assert!(e.to_string().contains("--resume"), "{e}");
        let mut other = c.clone();
        other.population = 9;
        let e = resume(
            &c.out_dir,
            &ResumeOverrides::default(),
            Some(&other),
            RunOptions::default(),
        )
        .unwrap_err();
        assert!(e.to_string().contains("population"), "{e}");
        // Force starts over.
        train(
            c.clone(),
            RunOptions {
                force: true,
                ..Default::default()
            },
        )
        .unwrap();
        // A damaged checkpoint: resume falls back to the previous one, keeps
        // the damaged one aside and puts the good one back.
        let prev = std::fs::read(c.out_dir.join(PREV_CHECKPOINT_FILE)).unwrap();
        std::fs::write(c.out_dir.join(CHECKPOINT_FILE), "{ not json").unwrap();
        assert_eq!(
            checkpoint_generation(&c.out_dir).unwrap(),
            (c.out_dir.join(PREV_CHECKPOINT_FILE), 4)
        );
        let out = resume(
            &c.out_dir,
            &ResumeOverrides::default(),
            None,
            RunOptions::default(),
        )
        .unwrap();
        assert!(out.finished);
        let damaged = c.out_dir.join(DAMAGED_CHECKPOINT_FILE);
        assert_eq!(std::fs::read(damaged).unwrap(), b"{ not json");
        assert_eq!(
            std::fs::read(c.out_dir.join(PREV_CHECKPOINT_FILE)).unwrap(),
            prev
        );
        // Without a good previous one, a damaged checkpoint is a clear error.
        std::fs::write(c.out_dir.join(CHECKPOINT_FILE), "{ not json").unwrap();
        std::fs::remove_file(c.out_dir.join(PREV_CHECKPOINT_FILE)).unwrap();
        let e = resume(
            &c.out_dir,
            &ResumeOverrides::default(),
            None,
            RunOptions::default(),
        )
        .unwrap_err();
        assert!(e.to_string().contains("damaged"), "{e}");
        std::fs::remove_dir_all(&c.out_dir).unwrap();
    }

    #[test]
    fn config_validation_names_the_option() {
        let c = TrainConfig {
            population: 1,
            ..Default::default()
        };
        assert!(c.validate().unwrap_err().to_string().contains("population"));
        let c = TrainConfig {
            hidden: 65,
            ..Default::default()
        };
        assert!(c.validate().unwrap_err().to_string().contains("hidden"));
        let mut c = TrainConfig::default();
        c.game.normalize = true;
        assert!(c.validate().unwrap_err().to_string().contains("normalize"));
        let e = toml::from_str::<TrainConfig>("populaton = 3").unwrap_err();
        assert!(e.to_string().contains("populaton"), "{e}");
        let c: TrainConfig = toml::from_str("population = 30\nranking = \"round-robin\"\n[ga]\nmutation_rate = 0.1\n[match]\nplayers_per_team = 5\n").unwrap();
        assert_eq!(c.population, 30);
        assert_eq!(c.ranking, Ranking::RoundRobin);
        assert_eq!(c.ga.mutation_rate, 0.1);
        assert_eq!(c.game.players_per_team, 5);
        // The written config reads back.
        let back: TrainConfig = toml::from_str(&c.to_toml()).unwrap();
        assert_eq!(back, c);
    }
}
