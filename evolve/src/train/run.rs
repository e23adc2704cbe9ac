//! A training run: start or resume it, then the generation loop (rank, log,
//! hall of fame, breed, checkpoint).

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::checkpoint::{
    load_checkpoint, replaces_kept, restore_previous_checkpoint, write_checkpoint, OpponentFile,
    RunState,
};
use super::config::TrainConfig;
use super::error::{io_err, TrainError};
use super::log::{champion_stats, check_log, diversity, LogLine};
use super::playoff;
use super::report::{Progress, Reporter, Warnings};
use super::run_dir::{
    hall_of_fame_file, is_hall_of_fame_file, is_trainer_file, lock_run_dir, remove_trainer_files,
    trainer_files, RunLock, CHAMPION_FILE, CHECKPOINT_FILE, CONFIG_FILE, DAMAGED_LOG_FILE,
    HALL_OF_FAME_DIR, LOG_FILE, PREV_CHECKPOINT_FILE,
};
use crate::evaluate::{EvalError, Executor, LocalExecutor, Stoppable};
use crate::files::{atomic_write, remove_stale_temps, size};
use crate::ga::GaConfig;
use crate::genome::{Genome, Provenance};
use crate::opponents::{GenerationOpponents, ScoreRule};
use crate::ranking::{round_robin, RankedGeneration, RankingMethod};
use crate::seeds::{self, stream};
use crate::strategy::{Standing, StrategyKind};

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
    /// The champion of the last ranked generation, or with `ga.keep_best`
    /// the one the judgings kept, or with `playoff_games` the playoff's pick.
    pub champion: Genome,
    /// With `playoff_games`: the candidate the playoff chose (then
    /// `champion` is it, and `kept_from` tells what the run kept before it).
    pub playoff: Option<playoff::Choice>,
    /// With `ga.keep_best`: the generation the judgings kept a champion from
    /// (champion.json unless a playoff chose another).
    pub kept_from: Option<u64>,
    pub games_total: u64,
    pub wall_s: f64,
    /// Fresh starts that have ranked a generation (`ga.restart_after`).
    pub restarts: u64,
    /// The bots of `opponents.ladder` the current start has climbed to.
    pub climbed: Vec<sos_soccer::BotKind>,
    /// The scenarios of `curriculum.scenarios` the current start is done with
    /// (passed, or left by `curriculum.patience`), of `scenarios`.
    pub scenarios_passed: usize,
    pub scenarios: usize,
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

/// Options of one `train` call that are not part of the run's config.
pub struct RunOptions<'a> {
    /// Start over in a directory that already holds a run.
    pub force: bool,
    /// Stop (with a checkpoint) after this many generations are done in total.
    pub stop_after: Option<u64>,
    /// Stop (with a checkpoint) after the first generation at which the run's
    /// wall time, summed over all its sittings, reaches this many seconds; a
    /// resume already past it ranks nothing.
    pub time_budget_s: Option<f64>,
    /// Set by Ctrl-C or SIGTERM: stop the games at once, checkpoint the last
    /// complete generation and stop.
    pub stop: Option<&'a AtomicBool>,
    pub progress: Progress,
    /// Where warnings go (a resume that falls back to the previous checkpoint).
    pub warnings: Warnings<'a>,
}

impl Default for RunOptions<'_> {
    fn default() -> Self {
        Self {
            force: false,
            stop_after: None,
            time_budget_s: None,
            stop: None,
            progress: Progress::Quiet,
            warnings: Warnings::Stderr,
        }
    }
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
    same(
        "strategy",
        was.strategy.as_str().into(),
        now.strategy.as_str().into(),
    )?;
    same("ga", format!("{:?}", was.ga), format!("{:?}", now.ga))?;
    same(
        "cmaes",
        format!("{:?}", was.cmaes),
        format!("{:?}", now.cmaes),
    )?;
    same(
        "openai_es",
        format!("{:?}", was.openai_es),
        format!("{:?}", now.openai_es),
    )?;
    same(
        "match",
        format!("{:?}", was.game),
        format!("{:?}", now.game),
    )?;
    same(
        "opponents",
        format!("{:?}", was.opponents),
        format!("{:?}", now.opponents),
    )?;
    same(
        "benchmark",
        format!("{:?}", was.benchmark),
        format!("{:?}", now.benchmark),
    )?;
    same(
        "curriculum",
        format!("{:?}", was.curriculum),
        format!("{:?}", now.curriculum),
    )?;
    Ok(())
}

/// Overrides a resumed run may apply: generations, threads, the intervals
/// and the playoff (none of them changes a generation).
#[derive(Clone, Debug, Default)]
pub struct ResumeOverrides {
    pub generations: Option<u64>,
    pub playoff_games: Option<usize>,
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
    if !dir.is_dir() {
        // The usual "cannot read the checkpoint ... is this a run directory?".
        load_checkpoint(dir)?;
    }
    // Held until the run ends: no other trainer reads or writes here meanwhile.
    let lock = lock_run_dir(dir)?;
    let mut loaded = load_checkpoint(dir)?;
    let checkpoint_path = loaded.path.clone();
    // Why checkpoint.json was not used, when this is the previous one.
    let fallback = loaded.fallback.take();
    let unchecked = loaded.unchecked;
    let (mut config, mut state) = loaded.into_run();
    // What checkpoint.json holds, to tell whether a stop must rewrite it.
    let saved = config.clone();
    if let Some(now) = changed {
        check_resume(&config, now)?;
    }
    if let Some(g) = overrides.generations {
        if g < state.next_generation {
            return Err(TrainError::Option {
                option: "generations".into(),
                value: g.to_string(),
                allowed: format!(
                    "at least {} when resuming: the run has done {} generations",
                    state.next_generation, state.next_generation
                ),
            });
        }
        config.generations = g;
    }
    if state.next_generation >= config.generations {
        // Otherwise the summary alone reads as if this sitting had trained.
        let playoff = if overrides.playoff_games.unwrap_or(config.playoff_games) > 0 {
            "; the playoff is played"
        } else {
            ""
        };
        options.warnings.warn(format!(
            "{} has done all its {} generations: nothing to train (a larger --generations goes on){playoff}",
            dir.display(),
            config.generations
        ));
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
    if let Some(k) = overrides.playoff_games {
        config.playoff_games = k;
    }
    config.out_dir = dir.to_path_buf();
    config.validate()?;
    check_memory(&config)?;
    // Read and compared before anything is written: a changed opponent would
    // silently make a champion unlike the uninterrupted run's.
    let (fixed_opponents, files) = load_opponent_genomes(&config)?;
    let mut on_disk = config == saved;
    if state.opponent_files.is_empty() && !files.is_empty() {
        options.warnings.warn(format!(
            "{}: a checkpoint without the opponent files' hashes (an older sos-evolve): \
             {} used as they are now; the next checkpoint records them",
            checkpoint_path.display(),
            config.opponents.genomes.len()
        ));
        state.opponent_files = files;
        on_disk = false;
    } else if let Some((was, now)) = state
        .opponent_files
        .iter()
        .zip(&files)
        .find(|(was, now)| was != now)
    {
        return Err(TrainError::OpponentChanged {
            path: PathBuf::from(&now.path),
            was: was.sha256.clone(),
            now: now.sha256.clone(),
        });
    }
    // The log must hold exactly the generations the checkpoint has done; it
    // is checked before anything is changed.
    let log = dir.join(LOG_FILE);
    let text = match std::fs::read_to_string(&log) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => String::new(),
        Err(e) => {
            return Err(TrainError::Log {
                path: log,
                message: format!("cannot read the log: {e}"),
            })
        }
    };
    let repair = check_log(
        &text,
        state.next_generation,
        state.games_total,
        state.round_robin_games_total,
    )
    .map_err(|message| TrainError::Log {
        path: log.clone(),
        message: format!(
            "{message}; checkpoint: {}; start over with `train --force`",
            checkpoint_path.display()
        ),
    })?;
    if let Some(why) = &fallback {
        restore_previous_checkpoint(dir, why, state.next_generation, &options.warnings)?;
    }
    if unchecked {
        options.warnings.warn(format!(
            "{}: a checkpoint of an older sos-evolve (version 1), without a checksum: \
             its content is used unchecked; the next checkpoint carries one",
            checkpoint_path.display()
        ));
    }
    if !repair.dropped.is_empty() {
        let damaged = dir.join(DAMAGED_LOG_FILE);
        atomic_write(&damaged, text.as_bytes()).map_err(io_err(&damaged))?;
        options.warnings.warn(format!(
            "{}: dropped {} damaged or repeated line(s) ({}); the log as it was is kept as {}",
            log.display(),
            repair.dropped.len(),
            repair.dropped.join("; "),
            damaged.display()
        ));
    }
    // Lines past the checkpoint belong to generations that will be ranked again.
    if text.len() != repair.kept.len() {
        atomic_write(&log, repair.kept.as_bytes()).map_err(io_err(&log))?;
    }
    run(
        config,
        state,
        fixed_opponents,
        on_disk,
        options,
        executor,
        lock,
    )
}

/// Bytes a run holds per gene of each genome at its peak: two generations of
/// genes and a checkpoint being written (its JSON values, those parsed back for
/// the checksum, its text) while the previous one is read back to be checked.
/// Measured: population 500, hidden 64 (5 576 genes), one generation, peak RSS
/// 716 MB, 256 bytes a gene; the rest is room for address space the allocator
/// holds beyond what is resident.
const RUN_BYTES_PER_GENE: u64 = 320;

/// A population too large for the memory this process can get is refused
/// before anything is allocated or written, with the figures, instead of an
/// abort (SIGABRT) on a failed allocation somewhere in the run. The probe only
/// reserves address space (nothing is touched) and gives it back at once.
fn check_memory(config: &TrainConfig) -> Result<(), TrainError> {
    let genes = config.shape().genes() as u64;
    let genomes = config.population as u64 + 1;
    let need = genomes
        .saturating_mul(genes)
        .saturating_mul(RUN_BYTES_PER_GENE);
    let mut probe: Vec<u8> = Vec::new();
    let fits = usize::try_from(need).is_ok_and(|n| probe.try_reserve_exact(n).is_ok());
    drop(probe);
    if fits {
        return Ok(());
    }
    Err(TrainError::Option {
        option: "population".into(),
        value: config.population.to_string(),
        allowed: format!(
            "a population this process has memory for: {} networks of {genes} genes \
             (hidden = {}) need about {} while a generation is ranked and checkpointed, \
             more than it can allocate; lower --population or --hidden",
            config.population,
            config.hidden,
            size(need)
        ),
    })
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
    check_memory(&config)?;
    // A bad opponent file is refused before anything is written (a directory
    // with a checkpoint of a run that cannot start would refuse the fixed command).
    let (fixed_opponents, opponent_files) = load_opponent_genomes(&config)?;
    let dir = config.out_dir.clone();
    // Held until the run ends: two trainers on one --out get a clear error.
    let lock = lock_run_dir(&dir)?;
    if options.force {
        remove_trainer_files(&dir)?;
    } else if [CHECKPOINT_FILE, PREV_CHECKPOINT_FILE, LOG_FILE]
        .iter()
        .any(|f| dir.join(f).exists())
    {
        return Err(TrainError::RunExists { path: dir });
    } else {
        // A user's own champion.json or config.toml is not overwritten unasked.
        let files = trainer_files(&dir);
        if !files.is_empty() {
            return Err(TrainError::NotARun { path: dir, files });
        }
    }
    let shape = config.shape();
    let mut population = fresh_population(&config, &[stream::INITIAL_POPULATION]);
    // A strategy starts its distribution at the GA's first fresh genome, so
    // every strategy starts from the same network, and samples generation 0.
    let strategy = config.settings().start(&population[0]);
    if let Some(es) = &strategy {
        population = es.ask(
            &config.settings(),
            shape,
            config.population,
            &mut strategy_rng(&config, 0),
        );
    }
    let state = RunState {
        next_generation: 0,
        champion: population[0].clone(),
        population,
        games_total: 0,
        round_robin_games_total: 0,
        wall_before: 0.0,
        archive: vec![],
        strategy,
        opponent_files,
        attempt: Default::default(),
        kept_rungs: None,
    };
    run(
        config,
        state,
        fixed_opponents,
        false,
        options,
        executor,
        lock,
    )
}

/// A population of fresh genomes drawn from the run's random stream at `position`.
fn fresh_population(config: &TrainConfig, position: &[u64]) -> Vec<Genome> {
    let mut rng = ChaCha8Rng::seed_from_u64(seeds::derive(config.seed, position));
    (0..config.population)
        .map(|_| config.ga.random_genome(config.shape(), &mut rng))
        .collect()
}

/// The random stream of a strategy's samples of generation `g`.
fn strategy_rng(config: &TrainConfig, g: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seeds::derive(config.seed, &[stream::STRATEGY, g]))
}

/// Runs the generation loop from `state`; `on_disk`: checkpoint.json holds
/// exactly this state and config already.
/// Island `island`'s best (islands are contiguous ranges of `size`): its
/// first member in the generation's `order`.
fn island_best(order: &[usize], size: usize, island: usize) -> usize {
    *order
        .iter()
        .find(|&&c| c / size == island)
        .expect("every island has members")
}

fn run(
    config: TrainConfig,
    mut state: RunState,
    fixed_opponents: Vec<Genome>,
    mut on_disk: bool,
    options: RunOptions,
    make_executor: Option<&ExecutorFactory>,
    _lock: RunLock,
) -> Result<TrainOutcome, TrainError> {
    let dir = config.out_dir.clone();
    let hof = dir.join(HALL_OF_FAME_DIR);
    remove_stale_temps(&dir, &|target| is_trainer_file(target, false));
    // Checkpointed before anything else is written, a run killed at any moment
    // can resume (and a new run never finds only a config.toml of its own).
    if state.next_generation == 0 {
        write_checkpoint(&config, &state, state.wall_before)?;
        on_disk = true;
    }
    let cfg_path = dir.join(CONFIG_FILE);
    atomic_write(&cfg_path, config.to_toml().as_bytes()).map_err(io_err(&cfg_path))?;
    // A sitting that ranks generations makes a new champion, and one without
    // a playoff keeps the checkpoint's: an old playoff record no longer holds.
    if state.next_generation < config.generations || config.playoff_games == 0 {
        playoff::forget(&dir)?;
    }
    std::fs::create_dir_all(&hof).map_err(io_err(&hof))?;
    // Never through a symlink: its target is not the run's to clean.
    if !std::fs::symlink_metadata(&hof).is_ok_and(|m| m.file_type().is_symlink()) {
        remove_stale_temps(&hof, &is_hall_of_fame_file);
    }
    let own_executor: Box<dyn Executor + '_> = match make_executor {
        Some(make) => make(&config)?,
        None => Box::new(LocalExecutor::new(config.game.clone(), config.threads)?),
    };
    // A stop request ends the games within about a game's time (a generation
    // of 100 000 took minutes), not at the generation's end.
    let executor = Stoppable::new(&*own_executor, options.stop);
    // The benchmark is not selection: it plays here, on its own (noisy) match.
    let own_bench_executor =
        LocalExecutor::new(config.benchmark.match_config(&config.game), config.threads)?;
    let bench_executor = Stoppable::new(&own_bench_executor, options.stop);
    // The curriculum's scenarios before the run's own game, each played on an
    // executor of its own game, made when the run reaches it.
    let stages = config.curriculum.stages(&config.game, &config.opponents);
    let mut stage_executor: Option<(u64, Box<dyn Executor + '_>)> = None;
    let mut latest_benchmark = String::new();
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

    let over_budget = |wall_s: f64| options.time_budget_s.is_some_and(|b| wall_s >= b);
    if over_budget(state.wall_before) && state.next_generation < config.generations {
        stopped = true;
    }

    // Set when a stop request cut a generation short: nothing of it is kept.
    let mut cut = false;
    // The games of a generation end early on a stop request; the state is
    // changed only once they are all played.
    macro_rules! played {
        ($e:expr) => {
            match $e {
                Ok(v) => v,
                Err(EvalError::Stopped) => {
                    cut = true;
                    break;
                }
                Err(e) => return Err(e.into()),
            }
        };
    }
    while !stopped && state.next_generation < config.generations {
        let g = state.next_generation;
        let t = Instant::now();
        // The curriculum's stage, or None: the run's own game.
        let stage = stages.get(state.attempt.stage as usize);
        if let Some(s) = stage {
            if stage_executor
                .as_ref()
                .is_none_or(|(k, _)| *k != state.attempt.stage)
            {
                let made: Box<dyn Executor + '_> = match make_executor {
                    Some(make) => make(&TrainConfig {
                        game: s.game.clone(),
                        ..config.clone()
                    })?,
                    None => Box::new(LocalExecutor::new(s.game.clone(), config.threads)?),
                };
                stage_executor = Some((state.attempt.stage, made));
            }
        }
        let stage_games = stage
            .and(stage_executor.as_ref())
            .map(|(_, e)| Stoppable::new(&**e, options.stop));
        let games_executor: &dyn Executor = match &stage_games {
            Some(e) => e,
            None => &executor,
        };
        let game = stage.map_or(&config.game, |s| &s.game);
        let opponents_config = stage.map_or(&config.opponents, |s| &s.opponents);
        let mut opponents = GenerationOpponents::draw(
            opponents_config,
            &state.archive,
            &fixed_opponents,
            state.attempt.rungs as usize,
            config.seed,
            g,
        );
        // A scenario's learner plays its own side in every opponent game.
        opponents.learner_team = game.learner_side().map(|s| s.team());
        // With swiss_weight 0 the Swiss places could only break exact ties of
        // the opponent scores: the games are not played, generation order breaks them.
        let mut ranked = if opponents.is_empty() || opponents_config.plays_swiss() {
            played!(config
                .ranking
                .rank(games_executor, &state.population, config.seed, g))
        } else {
            RankedGeneration::unplayed(state.population.len())
        };
        let mut opponent_games = 0;
        let mut opponent_scores = None;
        if !opponents.is_empty() {
            let n = state.population.len();
            let specs = opponents.games(n, opponents_config.games, config.seed, g);
            let mut teams = state.population.clone();
            teams.extend(opponents.genomes.iter().cloned());
            let results = played!(games_executor.play_games(&teams, &opponents.bots, &specs));
            opponent_games = specs.len() as u64;
            let played: Vec<_> = specs.into_iter().zip(results).collect();
            let scores = crate::opponents::scores_by(
                opponents_config.score,
                if config.strategy == StrategyKind::Ga {
                    config.ga.islands
                } else {
                    1
                },
                n,
                &played,
                game.fitness.goal_weight,
            );
            ranked.order =
                crate::opponents::combine(&ranked.order, &scores, opponents_config.swiss_weight);
            ranked.games.extend(played);
            opponent_scores = Some(scores);
        }
        // The islands' judges: each island's best against the generation's
        // opponents on seeds of their own (not counted as ranking games).
        let judged = if config.strategy == StrategyKind::Ga && config.ga.recolonizes(g) {
            let m = state.population.len() / config.ga.islands;
            let mut teams: Vec<Genome> = (0..config.ga.islands)
                .map(|i| state.population[island_best(&ranked.order, m, i)].clone())
                .collect();
            let islands = teams.len();
            // The kept champion plays the same games after the islands' bests
            // (a game's seed does not depend on who plays it, so theirs are
            // unchanged); it is kept on the run's own game only.
            if state.kept_rungs.is_some() && stage.is_none() {
                teams.push(state.champion.clone());
            }
            let judged_teams = teams.len();
            let specs = opponents.games_of(
                stream::ISLAND_GAME,
                judged_teams,
                config.ga.recolonize_games,
                config.seed,
                g,
            );
            teams.extend(opponents.genomes.iter().cloned());
            let results = played!(games_executor.play_games(&teams, &opponents.bots, &specs));
            let played: Vec<_> = specs.into_iter().zip(results).collect();
            let by = |rule| {
                crate::opponents::scores_by(
                    rule,
                    judged_teams,
                    judged_teams,
                    &played,
                    game.fitness.goal_weight,
                )
            };
            // Restarts and the ladder are decided on the run's own game.
            let weakest = (stage.is_none()
                && (config.ga.restart_after > 0 || !config.opponents.ladder.is_empty()))
            .then(|| by(ScoreRule::Worst)[..islands].to_vec());
            let mut scores = by(opponents_config.score.judge());
            let kept_score = (judged_teams > islands).then(|| scores[islands]);
            scores.truncate(islands);
            Some((scores, weakest, kept_score))
        } else {
            None
        };
        let (island_scores, weakest, kept_score) = match judged {
            Some((scores, weakest, kept_score)) => (Some(scores), weakest, kept_score),
            None => (None, None, None),
        };
        let mut attempt = match &weakest {
            Some(w) => state.attempt.judged(w, g, &config.ga, &config.opponents),
            None => state.attempt,
        };
        let restarted = attempt.restarts > state.attempt.restarts;
        let climbed = attempt.rungs > state.attempt.rungs;
        // A judged generation's champion is the best island's best: 10 games a
        // bot on fresh seeds decide between the islands' bests more surely than
        // the ranking's few games decide among all candidates.
        let best_island = island_scores.as_ref().map(|scores| {
            (0..scores.len())
                .max_by(|&a, &b| scores[a].total_cmp(&scores[b]).then(b.cmp(&a)))
                .expect("islands")
        });
        let top = match best_island {
            Some(i) => island_best(&ranked.order, state.population.len() / config.ga.islands, i),
            None => ranked.order[0],
        };
        // `ga.keep_best`: the judging's best replaces the kept champion when
        // it beats it on the same games (rungs: the opponents just judged).
        let keep = config.ga.keep_best
            && stage.is_none()
            && island_scores
                .as_ref()
                .zip(best_island)
                .is_some_and(|(scores, i)| {
                    replaces_kept(
                        state.kept_rungs.zip(kept_score),
                        state.attempt.rungs,
                        scores[i],
                    )
                });
        // A stage's check: the champion against the stage's bot on seeds of
        // their own; it moves on once it succeeds often enough. Played before
        // the state changes, as the benchmark.
        let stage_success = match stage {
            Some(_) => {
                let specs = opponents.games_of(
                    stream::CURRICULUM,
                    1,
                    config.curriculum.games,
                    config.seed,
                    g,
                );
                let results = played!(games_executor.play_games(
                    std::slice::from_ref(&state.population[top]),
                    &opponents.bots,
                    &specs
                ));
                let played: Vec<_> = specs.into_iter().zip(results).collect();
                Some(super::curriculum::success_rate(&played))
            }
            None => None,
        };
        let passed = stage_success.is_some_and(|rate| rate >= config.curriculum.success);
        // `curriculum.patience`: a stage not passed in that many generations is left.
        let out_of_patience = !passed
            && stage.is_some()
            && config.curriculum.patience > 0
            && g + 1 - attempt.stage_start.max(attempt.start) >= config.curriculum.patience;
        let advanced = passed || out_of_patience;
        if advanced {
            attempt.stage += 1;
            attempt.stage_start = g + 1;
            if attempt.stage as usize == stages.len() {
                // The start's clock for restarts begins on the run's own game.
                attempt.start = g + 1;
                attempt.found = false;
            }
        }
        // The benchmark plays before the state changes, so a stop in it cuts
        // the generation cleanly.
        let benchmark = if config.benchmark.due(g) {
            Some(played!(crate::benchmark::run(
                &config.benchmark,
                &bench_executor,
                &state.population[top],
                config.game.learner_side().map(|s| s.team()),
            )))
        } else {
            None
        };
        let games = ranked.games.len() as u64;
        state.games_total += games;
        // A round robin with the same opponents would play the same opponent games.
        state.round_robin_games_total +=
            round_robin::games(config.population) as u64 + opponent_games;
        let mut champion = state.population[top].clone();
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
            champion: champion_stats(&ranked, top),
            diversity: diversity(&state.population),
            opponent_games,
            opponents: opponents.names,
            benchmark,
            islands: island_scores.clone(),
            islands_weakest: weakest.filter(|_| config.opponents.score.judge() != ScoreRule::Worst),
            restarted,
            climbed,
            kept_score,
            kept: keep,
            stage: stage.map(|s| s.name.clone()),
            stage_success,
            advanced,
            out_of_patience,
        };
        if let Some(b) = &line.benchmark {
            latest_benchmark = crate::benchmark::summary(b);
        }
        {
            use std::io::Write;
            let text = serde_json::to_string(&line).expect("a log line always serializes");
            writeln!(log, "{text}").map_err(io_err(&log_path))?;
        }
        if g.is_multiple_of(config.hall_of_fame_interval) {
            champion.save(&hof.join(hall_of_fame_file(g)))?;
            if config.opponents.hall_of_fame > 0 {
                state.archive.push(champion.clone());
            }
        }
        // Breed the next generation from the ranked one.
        state.population = if let Some(es) = &mut state.strategy {
            // Tied: the same Swiss key and the same opponent score.
            let standing = Standing::new(ranked.order.clone(), |a, b| {
                ranked.keys[a] == ranked.keys[b]
                    && opponent_scores
                        .as_ref()
                        .is_none_or(|s: &Vec<f64>| s[a] == s[b])
            });
            let settings = config.settings();
            es.tell(&settings, &state.population, &standing);
            // Never checkpointed past its bounds (they keep it finite): the run
            // stops with the last checkpoint as it was.
            if let Some(why) = es.problem(config.strategy, config.shape().genes()) {
                return Err(TrainError::Diverged {
                    strategy: config.strategy.as_str(),
                    generation: g,
                    why,
                });
            }
            es.ask(
                &settings,
                config.shape(),
                config.population,
                &mut strategy_rng(&config, g + 1),
            )
        } else if config.ga.islands == 1 {
            let mut rng = ChaCha8Rng::seed_from_u64(seeds::derive(config.seed, &[stream::GA, g]));
            let ranked_refs: Vec<&Genome> =
                ranked.order.iter().map(|&i| &state.population[i]).collect();
            config.ga.next_generation(&ranked_refs, &mut rng)
        } else if restarted {
            fresh_population(&config, &[stream::RESTART, g])
        } else {
            let mut rngs: Vec<ChaCha8Rng> = (0..config.ga.islands as u64)
                .map(|i| ChaCha8Rng::seed_from_u64(seeds::derive(config.seed, &[stream::GA, g, i])))
                .collect();
            let mut next =
                config
                    .ga
                    .next_generation_islands(&state.population, &ranked.order, g, &mut rngs);
            if let Some(scores) = &island_scores {
                GaConfig::recolonize(&mut next, scores);
            }
            next
        };
        if !config.ga.keep_best || keep || state.kept_rungs.is_none() {
            state.champion = champion;
        }
        if keep {
            state.kept_rungs = Some(state.attempt.rungs);
        }
        state.attempt = attempt;
        state.next_generation = g + 1;
        on_disk = false;
        reporter.report(&line, config.generations, &latest_benchmark);

        let done = state.next_generation;
        let interrupted = options.stop.is_some_and(|s| s.load(Ordering::SeqCst));
        let stop_here = options.stop_after.is_some_and(|k| done >= k)
            || over_budget(wall(&start, state.wall_before));
        if interrupted
            || stop_here
            || done.is_multiple_of(config.checkpoint_interval)
            || done == config.generations
        {
            write_checkpoint(&config, &state, wall(&start, state.wall_before))?;
            on_disk = true;
        }
        if (interrupted || stop_here) && done < config.generations {
            stopped = true;
            break;
        }
    }
    if cut {
        // The last complete generation: resuming ranks the cut one again, bit
        // for bit. Already on disk, it is not written again (a checkpoint of a
        // big population takes seconds; the cut generation's time is not kept).
        if !on_disk {
            write_checkpoint(&config, &state, wall(&start, state.wall_before))?;
        }
        stopped = true;
    }
    reporter.finish();
    if state.next_generation >= config.generations && state.next_generation == first_generation {
        // A resume of a finished run has its final checkpoint too (with the
        // new config); a run that ranked generations wrote it in the loop.
        write_checkpoint(&config, &state, wall(&start, state.wall_before))?;
    }
    let mut champion = state.champion.clone();
    let mut chosen_by_playoff = None;
    if !stopped && state.next_generation >= config.generations && config.playoff_games > 0 {
        match playoff::play(
            &config,
            &state.champion,
            state.next_generation,
            &fixed_opponents,
            &executor,
            options.progress != Progress::Quiet,
        )? {
            Some((genome, record)) => {
                playoff::save(&dir, &genome, &record)?;
                chosen_by_playoff = Some(playoff::Choice {
                    generation: genome.provenance.generation,
                    candidates: record.candidates.len(),
                });
                champion = genome;
            }
            // Stopped: champion.json is the checkpoint's, or an earlier
            // playoff's pick; a resume plays it.
            None => {
                stopped = true;
                if let Some((genome, choice)) = playoff::earlier(&dir) {
                    champion = genome;
                    chosen_by_playoff = Some(choice);
                }
            }
        }
    }
    Ok(TrainOutcome {
        run_dir: dir,
        generations_done: state.next_generation,
        finished: state.next_generation >= config.generations,
        stopped,
        kept_from: state.kept_rungs.and(state.champion.provenance.generation),
        playoff: chosen_by_playoff,
        champion,
        games_total: state.games_total,
        wall_s: wall(&start, state.wall_before),
        // A restart decided on the last generation bred a start that never ran
        // (a start at the run's own game after the curriculum is no restart).
        restarts: state.attempt.restarts
            - u64::from(
                state.attempt.restarts > 0
                    && state.attempt.start >= state.next_generation
                    && (stages.is_empty() || (state.attempt.stage as usize) < stages.len()),
            ),
        climbed: config.opponents.ladder
            [..(state.attempt.rungs as usize).min(config.opponents.ladder.len())]
            .to_vec(),
        scenarios_passed: state.attempt.stage as usize,
        scenarios: stages.len(),
    })
}

/// The genome files of `opponents.genomes`, read at every start of the run
/// before anything is written, each with the hash a checkpoint keeps of it
/// (a resumed run needs them unchanged); each must have the run's shape.
fn load_opponent_genomes(
    config: &TrainConfig,
) -> Result<(Vec<Genome>, Vec<OpponentFile>), TrainError> {
    let shape = config.shape();
    config
        .opponents
        .genomes
        .iter()
        .map(|path| {
            let g = Genome::load(path)?;
            if g.shape != shape {
                return Err(TrainError::Option {
                    option: "opponents.genomes".into(),
                    value: path.display().to_string(),
                    allowed: format!(
                        "genomes of the run's shape ({shape}); this one is {}",
                        g.shape
                    ),
                });
            }
            let file = OpponentFile::of(path, &g);
            Ok((g, file))
        })
        .collect::<Result<Vec<_>, _>>()
        .map(|v| v.into_iter().unzip())
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::ranking::{swiss, Ranking};
    use crate::train::checkpoint::{checkpoint_generation, checksum_of};
    use crate::train::run_dir::{
        hall_of_fame, lock_run_dir, DAMAGED_CHECKPOINT_FILE, DAMAGED_LOG_FILE, LOCK_FILE,
    };
    use sos_soccer::MatchConfig;

    pub(in crate::train) fn tmp(name: &str) -> PathBuf {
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

    /// A run's log lines with the wall-clock fields zeroed: what two runs must share.
    pub(in crate::train) fn log_without_timings(p: &Path) -> Vec<serde_json::Value> {
        std::fs::read_to_string(p)
            .unwrap()
            .lines()
            .map(|l| {
                let mut v: serde_json::Value = serde_json::from_str(l).unwrap();
                v["wall_s"] = 0.into();
                v["generation_s"] = 0.into();
                v
            })
            .collect()
    }

    pub(in crate::train) fn bits(g: &Genome) -> Vec<u32> {
        g.genes.iter().map(|x| x.to_bits()).collect()
    }

    #[test]
    fn one_and_two_threads_reach_the_same_champion() {
        let a = train(small("t1", 1), RunOptions::default()).unwrap();
        let b = train(small("t2", 2), RunOptions::default()).unwrap();
        assert_eq!(bits(&a.champion), bits(&b.champion));
        assert_eq!(a.games_total, 6 * swiss::games(7) as u64);
        assert_eq!(
            log_without_timings(&a.log_path()),
            log_without_timings(&b.log_path())
        );
        assert_eq!(log_without_timings(&a.log_path()).len(), 6);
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
    fn resuming_a_finished_run_says_there_is_nothing_to_train() {
        let c = small("finished", 1);
        train(c.clone(), RunOptions::default()).unwrap();
        let resumed = |generations: Option<u64>| {
            let warnings = std::sync::Mutex::new(Vec::new());
            let out = resume(
                &c.out_dir,
                &ResumeOverrides {
                    generations,
                    ..Default::default()
                },
                None,
                RunOptions {
                    warnings: Warnings::Collect(&warnings),
                    ..Default::default()
                },
            )
            .unwrap();
            (out, warnings.into_inner().unwrap())
        };
        let (out, warnings) = resumed(None);
        assert_eq!(out.generations_done, 6);
        assert_eq!(warnings.len(), 1, "{warnings:?}");
        assert!(
            warnings[0].contains("has done all its 6 generations: nothing to train")
                && warnings[0].contains("--generations"),
            "{warnings:?}"
        );
        // With more generations it trains them, and says nothing.
        let (out, warnings) = resumed(Some(8));
        assert_eq!(out.generations_done, 8);
        assert!(warnings.is_empty(), "{warnings:?}");
        std::fs::remove_dir_all(&c.out_dir).unwrap();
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
    fn opponent_games_are_deterministic_and_survive_resume() {
        let mut full = small("opp-full", 2);
        full.opponents = crate::opponents::OpponentsConfig {
            bots: vec![sos_soccer::BotKind::Chase, sos_soccer::BotKind::Still],
            hall_of_fame: 1,
            games: 2,
            swiss_weight: 0.25,
            ..Default::default()
        };
        full.benchmark.every = 2;
        full.benchmark.seeds = 2;
        let whole = train(full.clone(), RunOptions::default()).unwrap();
        // Swiss games plus 7 candidates x (2 bots + the hall of fame once it holds a champion) x 2.
        let swiss = swiss::games(7) as u64;
        assert_eq!(whole.games_total, 6 * swiss + 7 * 2 * 2 + 5 * 7 * 3 * 2);
        let second = same_on_one_thread_and_resumed(&full, &whole, "opp");
        let lines = log_without_timings(&second.log_path());
        assert_eq!(lines, log_without_timings(&whole.log_path()));
        // The log names the opponents and holds the benchmark every 2 generations.
        assert_eq!(lines[0]["opponents"], serde_json::json!(["chase", "still"]));
        assert_eq!(lines[1]["opponents"][0], "hall-of-fame:0");
        let benchmarked: Vec<usize> = (0..6)
            .filter(|&g| lines[g].get("benchmark").is_some())
            .collect();
        assert_eq!(benchmarked, vec![1, 3, 5]);
        assert_eq!(lines[1]["benchmark"]["chase"]["games"], 4);
        for d in [&full.out_dir, &second.run_dir] {
            std::fs::remove_dir_all(d).unwrap();
        }
    }

    #[test]
    fn islands_are_deterministic_and_survive_resume() {
        let mut full = small("islands-full", 2);
        full.population = 8;
        full.ga.islands = 2;
        full.ga.migration_interval = 2;
        let whole = train(full.clone(), RunOptions::default()).unwrap();
        let resumed = same_on_one_thread_and_resumed(&full, &whole, "islands");
        // One island is not two: the breeding differs.
        let mut single = full.clone();
        single.ga.islands = 1;
        single.out_dir = tmp("islands-single");
        let other = train(single.clone(), RunOptions::default()).unwrap();
        assert_ne!(bits(&other.champion), bits(&whole.champion));
        // Islands must divide the population into islands of 4 or more.
        let mut bad = full.clone();
        bad.ga.islands = 3;
        let e = bad.validate().unwrap_err().to_string();
        assert!(e.contains("ga.islands") && e.contains("divisor"), "{e}");
        for d in [&full.out_dir, &resumed.run_dir, &single.out_dir] {
            std::fs::remove_dir_all(d).unwrap();
        }
    }

    #[test]
    fn the_worst_opponent_rule_ranks_by_the_weakest_matchup() {
        // Two bots; the same games, ranked by the mean margin or the worst one.
        let mut mean = small("score-mean", 2);
        mean.opponents.bots = vec![sos_soccer::BotKind::Chase, sos_soccer::BotKind::Still];
        mean.opponents.swiss_weight = 0.0;
        let mut worst = mean.clone();
        worst.opponents.score = crate::opponents::ScoreRule::Worst;
        worst.out_dir = tmp("score-worst");
        let a = train(mean.clone(), RunOptions::default()).unwrap();
        let b = train(worst.clone(), RunOptions::default()).unwrap();
        let (la, lb) = (
            log_without_timings(&a.log_path()),
            log_without_timings(&b.log_path()),
        );
        // Generation 0 plays the same games; the orders and so what is bred differ.
        assert_eq!(la[0]["games_total"], lb[0]["games_total"]);
        assert_ne!(la, lb);
        // A resume keeps the rule (it is part of the config the checkpoint holds).
        let mut part = worst.clone();
        part.out_dir = tmp("score-worst-part");
        let resumed = stopped_then_resumed(&part, 3);
        assert_eq!(bits(&resumed.champion), bits(&b.champion));
        for d in [&mean.out_dir, &worst.out_dir, &part.out_dir] {
            std::fs::remove_dir_all(d).unwrap();
        }
    }

    #[test]
    fn recolonized_islands_are_judged_logged_and_survive_resume() {
        let mut full = small("recolonize-full", 2);
        full.population = 8;
        full.ga.islands = 2;
        full.ga.migration_interval = 0;
        full.ga.recolonize_interval = 2;
        full.ga.recolonize_games = 2;
        full.opponents.bots = vec![sos_soccer::BotKind::Chase];
        full.opponents.swiss_weight = 0.0;
        let whole = train(full.clone(), RunOptions::default()).unwrap();
        let lines = log_without_timings(&whole.log_path());
        // Judged after generations 1, 3 and 5 (every 2nd), one score per island.
        for (g, line) in lines.iter().enumerate() {
            let judged = line.get("islands").and_then(|v| v.as_array());
            assert_eq!(judged.is_some(), g % 2 == 1, "generation {g}: {line}");
            if let Some(scores) = judged {
                assert_eq!(scores.len(), 2);
            }
        }
        let resumed = same_on_one_thread_and_resumed(&full, &whole, "recolonize");
        // Without the judges the population differs from generation 2 on (the
        // worse island is not replaced), the first generations not at all.
        let mut never = full.clone();
        never.ga.recolonize_interval = 0;
        never.out_dir = tmp("recolonize-never");
        let other = train(never.clone(), RunOptions::default()).unwrap();
        let other_lines = log_without_timings(&other.log_path());
        assert_eq!(other_lines[1]["diversity"], lines[1]["diversity"]);
        assert_ne!(other_lines[2]["diversity"], lines[2]["diversity"]);
        // Judges need islands and opponents.
        let mut bad = full.clone();
        bad.ga.islands = 1;
        let e = bad.validate().unwrap_err().to_string();
        assert!(e.contains("ga.recolonize_interval"), "{e}");
        let mut bad = full.clone();
        bad.opponents.bots.clear();
        let e = bad.validate().unwrap_err().to_string();
        assert!(e.contains("ga.recolonize_interval"), "{e}");
        for d in [&full.out_dir, &resumed.run_dir, &never.out_dir] {
            std::fs::remove_dir_all(d).unwrap();
        }
    }

    /// The restart rule replayed from the log: a second implementation of
    /// `ga.restart_after`, `ga.restart_margin` and `ga.restart_early_margin`.
    fn replay_restarts(
        lines: &[serde_json::Value],
        key: &str,
        after: u64,
        margin: f64,
        early: Option<f64>,
    ) -> (u64, u64) {
        let (mut start, mut found, mut restarts, mut founds) = (0u64, false, 0u64, 0u64);
        for (g, line) in lines.iter().enumerate() {
            let g = g as u64;
            let restarted = line.get("restarted").is_some_and(|v| v == true);
            let Some(weakest) = line.get(key).and_then(|v| v.as_array()) else {
                assert!(!restarted, "generation {g} restarted unjudged");
                continue;
            };
            if !found && weakest.iter().any(|w| w.as_f64().unwrap() >= margin) {
                found = true;
                founds += 1;
            }
            let age = g + 1 - start;
            let behind = early.is_some_and(|e| {
                2 * age >= after && weakest.iter().all(|w| w.as_f64().unwrap() < e)
            });
            let expected = !found && (age >= after || behind);
            assert_eq!(restarted, expected, "generation {g}: {line}");
            if expected {
                (start, found, restarts) = (g + 1, false, restarts + 1);
            }
        }
        (restarts, founds)
    }

    /// 12 generations of 2 islands of 4, judged every 2 by 2 games a bot.
    fn judged_islands(name: &str) -> TrainConfig {
        let mut c = small(name, 2);
        c.population = 8;
        c.generations = 12;
        c.ga.islands = 2;
        c.ga.migration_interval = 0;
        c.ga.recolonize_interval = 2;
        c.ga.recolonize_games = 2;
        c
    }

    #[test]
    fn a_start_without_an_island_that_beats_every_opponent_is_restarted() {
        let mut full = judged_islands("restart-full");
        full.ga.restart_after = 3;
        full.opponents.bots = vec![sos_soccer::BotKind::Chase, sos_soccer::BotKind::Still];
        full.opponents.swiss_weight = 0.0;
        let whole = train(full.clone(), RunOptions::default()).unwrap();
        let lines = log_without_timings(&whole.log_path());
        // Judged by the mean, so the weakest matchups are logged beside: never
        // above the mean of the two bots' margins, and below it unless equal.
        for line in &lines {
            if let (Some(mean), Some(weakest)) = (line.get("islands"), line.get("islands_weakest"))
            {
                for (m, w) in mean
                    .as_array()
                    .unwrap()
                    .iter()
                    .zip(weakest.as_array().unwrap())
                {
                    assert!(w.as_f64().unwrap() <= m.as_f64().unwrap() + 1e-12, "{line}");
                }
            }
        }
        let (restarts, _) = replay_restarts(&lines, "islands_weakest", 3, 1.0, None);
        assert!(restarts >= 1, "no restart to check: {lines:?}");
        // The generation after a restart is a fresh draw of its own stream.
        let g = lines
            .iter()
            .position(|l| l.get("restarted").is_some())
            .unwrap() as u64;
        let mut cut = full.clone();
        cut.out_dir = tmp("restart-cut");
        let stop = RunOptions {
            stop_after: Some(g + 1),
            ..Default::default()
        };
        train(cut.clone(), stop).unwrap();
        let (_, state) = load_checkpoint(&cut.out_dir).unwrap().into_run();
        let mut rng = ChaCha8Rng::seed_from_u64(seeds::derive(42, &[stream::RESTART, g]));
        for genome in &state.population {
            let fresh = full.ga.random_genome(full.shape(), &mut rng);
            assert_eq!(bits(genome), bits(&fresh));
        }
        assert_eq!((state.attempt.start, state.attempt.restarts), (g + 1, 1));
        // Same on one thread, and after a stop and resume (the checkpoint
        // keeps the start), whatever generation the stop falls on.
        let resumed = same_on_one_thread_and_resumed(&full, &whole, "restart");
        let mut later = full.clone();
        later.out_dir = tmp("restart-later");
        assert_eq!(
            bits(&stopped_then_resumed(&later, g + 2).champion),
            bits(&whole.champion)
        );
        // Judged by the weakest matchup (one bot here, so it is the mean): the
        // log's own scores decide, and a start whose island reached the
        // margin once is never restarted.
        let mut worst = full.clone();
        worst.opponents.bots = vec![sos_soccer::BotKind::Still];
        worst.opponents.score = crate::opponents::ScoreRule::Worst;
        worst.out_dir = tmp("restart-worst");
        // (A margin these small teams reach: no goals in 60 cycles, only the
        // lower guidelines, a few 1e-4 goals.)
        worst.ga.restart_margin = 2e-4;
        let w = train(worst.clone(), RunOptions::default()).unwrap();
        let lines = log_without_timings(&w.log_path());
        assert!(lines.iter().all(|l| l.get("islands_weakest").is_none()));
        let (_, founds) = replay_restarts(&lines, "islands", 3, 2e-4, None);
        assert!(founds >= 1, "no start found a team to check: {lines:?}");
        let mut high = worst.clone();
        high.ga.restart_margin = 1e5;
        high.out_dir = tmp("restart-high");
        let h = train(high.clone(), RunOptions::default()).unwrap();
        let lines = log_without_timings(&h.log_path());
        let (restarts, founds) = replay_restarts(&lines, "islands", 3, 1e5, None);
        assert!(restarts >= 1 && founds == 0, "{lines:?}");
        // An early margin no team reaches: every start ends at its first
        // judging from half of restart_after (2 generations in), sooner than
        // the age limit (4, the first judging from 3).
        let mut early = high.clone();
        early.ga.restart_early_margin = Some(1e5);
        early.out_dir = tmp("restart-early");
        let run = train(early.clone(), RunOptions::default()).unwrap();
        let lines = log_without_timings(&run.log_path());
        let (early_restarts, _) = replay_restarts(&lines, "islands", 3, 1e5, Some(1e5));
        assert_eq!(early_restarts, 6, "a restart at every judging: {lines:?}");
        assert!(early_restarts > restarts);
        // With restarts off (restart_after 0) there is no early restart either.
        let mut off = early.clone();
        off.ga.restart_after = 0;
        off.out_dir = tmp("restart-early-off");
        let run = train(off.clone(), RunOptions::default()).unwrap();
        let lines = log_without_timings(&run.log_path());
        assert!(
            lines.iter().all(|l| l.get("restarted").is_none()),
            "{lines:?}"
        );
        std::fs::remove_dir_all(&off.out_dir).unwrap();
        // Without judging there is nothing to decide a restart by.
        let mut bad = full.clone();
        bad.ga.recolonize_interval = 0;
        let e = bad.validate().unwrap_err().to_string();
        assert!(e.contains("ga.restart_after"), "{e}");
        for d in [
            &full.out_dir,
            &cut.out_dir,
            &resumed.run_dir,
            &later.out_dir,
            &worst.out_dir,
            &high.out_dir,
            &early.out_dir,
        ] {
            std::fs::remove_dir_all(d).unwrap();
        }
    }

    #[test]
    fn the_ladder_adds_its_bots_one_at_a_time_when_every_opponent_is_beaten() {
        let mut c = judged_islands("ladder");
        c.opponents.bots = vec![sos_soccer::BotKind::Still];
        c.opponents.swiss_weight = 0.0;
        c.opponents.score = crate::opponents::ScoreRule::Worst;
        c.opponents.ladder = vec![sos_soccer::BotKind::Random, sos_soccer::BotKind::Chase];
        // A margin these small teams reach against still (the lower
        // guidelines, a few 1e-4 goals), as in the restarts test.
        c.opponents.ladder_margin = 2e-4;
        let whole = train(c.clone(), RunOptions::default()).unwrap();
        let lines = log_without_timings(&whole.log_path());
        // Replayed from the log: a generation's opponents are still and the
        // rungs climbed before it; a rung is climbed after a judging whose
        // best weakest matchup (`islands`, judged by the worst rule) reaches
        // the margin, while the ladder has one left.
        let ladder = ["random", "chase"];
        let mut rungs = 0;
        for (g, line) in lines.iter().enumerate() {
            let mut expected = vec!["still"];
            expected.extend(&ladder[..rungs]);
            assert_eq!(
                line["opponents"],
                serde_json::json!(expected),
                "generation {g}"
            );
            let climbed = line.get("climbed").is_some_and(|v| v == true);
            let reached = line
                .get("islands")
                .and_then(|v| v.as_array())
                .is_some_and(|a| a.iter().any(|s| s.as_f64().unwrap() >= 2e-4));
            assert_eq!(
                climbed,
                reached && rungs < ladder.len(),
                "generation {g}: {line}"
            );
            rungs += usize::from(climbed);
        }
        assert!(rungs >= 1, "no rung climbed to check: {lines:?}");
        // The rungs are in the checkpoint: one thread, and a stop and resume,
        // give the same champion.
        let resumed = same_on_one_thread_and_resumed(&c, &whole, "ladder");
        // A ladder needs the islands' judging, and its bots once each.
        let mut bad = c.clone();
        bad.ga.recolonize_interval = 0;
        assert!(bad
            .validate()
            .unwrap_err()
            .to_string()
            .contains("opponents.ladder"));
        let mut bad = c.clone();
        bad.opponents.ladder = vec![sos_soccer::BotKind::Still];
        assert!(bad
            .validate()
            .unwrap_err()
            .to_string()
            .contains("opponents.ladder"));
        bad.opponents.ladder = vec![];
        bad.opponents.ladder_margin = f64::INFINITY;
        assert!(bad
            .validate()
            .unwrap_err()
            .to_string()
            .contains("opponents.ladder_margin"));
        for d in [&c.out_dir, &resumed.run_dir] {
            std::fs::remove_dir_all(d).unwrap();
        }
    }

    /// `ga.keep_best` replayed from the log by a second implementation: the
    /// first judging keeps its best island's best; a later one replaces the
    /// kept champion when its best scores higher on the same games and its
    /// opponents have as many ladder rungs as the kept one's had.
    /// Returns the generation kept at each judging and the judgings that
    /// kept the old one on its score and on its rungs alone.
    fn replay_kept(lines: &[serde_json::Value], bots: usize) -> (Vec<(u64, u64)>, usize, usize) {
        let mut kept: Option<(u64, usize)> = None;
        let (mut at_judgings, mut on_score, mut on_rungs) = (vec![], 0, 0);
        for (g, line) in lines.iter().enumerate() {
            let flagged = line.get("kept").is_some_and(|v| v == true);
            let Some(scores) = line.get("islands").and_then(|v| v.as_array()) else {
                assert!(!flagged && line.get("kept_score").is_none(), "{g}: {line}");
                continue;
            };
            let scores: Vec<f64> = scores.iter().map(|s| s.as_f64().unwrap()).collect();
            let best = scores.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let rungs = line["opponents"].as_array().unwrap().len() - bots;
            let kept_score = line.get("kept_score").and_then(|v| v.as_f64());
            assert_eq!(kept_score.is_some(), kept.is_some(), "{g}: {line}");
            let expected = match (kept, kept_score) {
                (Some((_, kept_rungs)), Some(k)) => {
                    on_score += usize::from(rungs >= kept_rungs && best <= k);
                    on_rungs += usize::from(rungs < kept_rungs && best > k);
                    rungs >= kept_rungs && best > k
                }
                _ => true,
            };
            assert_eq!(flagged, expected, "generation {g}: {line}");
            if expected {
                kept = Some((g as u64, rungs));
            }
            at_judgings.push((g as u64, kept.unwrap().0));
        }
        (at_judgings, on_score, on_rungs)
    }

    /// The weakest-matchup score of `team` in generation `g`'s judging,
    /// played again here: `games` games against each of `bots` (the log's
    /// opponents), on the judging's seeds, sides alternating.
    fn judged_again(c: &TrainConfig, team: &Genome, bots: &[sos_soccer::BotKind], g: u64) -> f64 {
        let executor = LocalExecutor::new(c.game.clone(), 1).unwrap();
        let mut worst = f64::INFINITY;
        for (o, &bot) in bots.iter().enumerate() {
            let specs: Vec<crate::evaluate::GameSpec> = (0..c.ga.recolonize_games as u64)
                .map(|k| {
                    let seed = seeds::derive(c.seed, &[stream::ISLAND_GAME, g, o as u64, k]);
                    crate::evaluate::GameSpec::new(0, 1, (seed & !(1 << 63)) | ((k % 2) << 63))
                })
                .collect();
            let results = executor
                .play_games(std::slice::from_ref(team), &[bot], &specs)
                .unwrap();
            let margin: f64 = specs
                .iter()
                .zip(&results)
                .map(|(s, r)| {
                    let a = usize::from(s.seed >> 63 == 1);
                    (r.fitness[a] - r.fitness[1 - a]) / c.game.fitness.goal_weight
                })
                .sum();
            worst = worst.min(margin / specs.len() as f64);
        }
        worst
    }

    #[test]
    fn the_kept_champion_is_the_best_the_judgings_saw() {
        let mut plain = judged_islands("keep-plain");
        plain.generations = 20;
        plain.hall_of_fame_interval = 1;
        plain.opponents.bots = vec![sos_soccer::BotKind::Still];
        plain.opponents.swiss_weight = 0.0;
        plain.opponents.score = crate::opponents::ScoreRule::Worst;
        plain.opponents.ladder = vec![sos_soccer::BotKind::Random, sos_soccer::BotKind::Chase];
        plain.opponents.ladder_margin = 2e-4;
        // Restarts put the ladder back to its foot: a kept champion that met
        // more rungs stays until a start has climbed as far.
        plain.ga.restart_after = 6;
        plain.ga.restart_margin = 1e5;
        let mut keep = plain.clone();
        keep.ga.keep_best = true;
        keep.out_dir = tmp("keep");
        let without = train(plain.clone(), RunOptions::default()).unwrap();
        let with = train(keep.clone(), RunOptions::default()).unwrap();
        let lines = log_without_timings(&with.log_path());
        // It changes nothing but the champion: the same log without its two
        // fields, and the same hall of fame (each generation's champion).
        let strip = |mut l: serde_json::Value| {
            let o = l.as_object_mut().unwrap();
            o.remove("kept");
            o.remove("kept_score");
            l
        };
        let stripped: Vec<_> = lines.iter().cloned().map(strip).collect();
        assert_eq!(stripped, log_without_timings(&without.log_path()));
        for g in 0..plain.generations {
            let name = hall_of_fame_file(g);
            assert_eq!(
                std::fs::read(plain.out_dir.join(HALL_OF_FAME_DIR).join(&name)).unwrap(),
                std::fs::read(keep.out_dir.join(HALL_OF_FAME_DIR).join(&name)).unwrap(),
                "{name}"
            );
        }
        let (at_judgings, on_score, on_rungs) = replay_kept(&lines, 1);
        let replaced = lines.iter().filter(|l| l.get("kept").is_some()).count();
        assert!(
            replaced >= 2 && on_score >= 1 && on_rungs >= 1,
            "every outcome to check: {lines:?}"
        );
        // The kept champion's logged score is its own: its games played again
        // on the judging's seeds (the hall of fame of the run without
        // keep_best holds every generation's champion).
        let hall = |g: u64| {
            Genome::load(
                &plain
                    .out_dir
                    .join(HALL_OF_FAME_DIR)
                    .join(hall_of_fame_file(g)),
            )
            .unwrap()
        };
        for pair in at_judgings.windows(2) {
            let ((_, before), (g, _)) = (pair[0], pair[1]);
            let line = &lines[g as usize];
            let bots: Vec<_> = line["opponents"]
                .as_array()
                .unwrap()
                .iter()
                .map(|n| sos_soccer::BotKind::from_name(n.as_str().unwrap()).unwrap())
                .collect();
            let logged = line["kept_score"].as_f64().unwrap();
            let again = judged_again(&keep, &hall(before), &bots, g);
            assert!(
                (logged - again).abs() < 1e-9,
                "generation {g}: {logged} != {again}"
            );
        }
        let kept = at_judgings.last().unwrap().1;
        // The kept champion is that generation's champion, the one the run
        // without keep_best put in its hall of fame then.
        assert_eq!(with.kept_from, Some(kept));
        assert_eq!(without.kept_from, None);
        let from_hall = hall(kept);
        assert_eq!(bits(&with.champion), bits(&from_hall));
        assert_eq!(
            bits(&Genome::load(&with.champion_path()).unwrap()),
            bits(&from_hall)
        );
        if kept != plain.generations - 1 {
            assert_ne!(bits(&with.champion), bits(&without.champion));
        }
        // The kept champion is in the checkpoint: one thread, and a stop and
        // resume, give the same one.
        let resumed = same_on_one_thread_and_resumed(&keep, &with, "keep");
        assert_eq!(resumed.kept_from, with.kept_from);
        // A checkpoint whose kept champion contradicts its run is refused.
        let cp_path = keep.out_dir.join(CHECKPOINT_FILE);
        let good = std::fs::read(&cp_path).unwrap();
        // (Without the previous checkpoint to fall back to.)
        std::fs::remove_file(keep.out_dir.join(PREV_CHECKPOINT_FILE)).unwrap();
        for kept_rungs in [serde_json::Value::Null, serde_json::json!(3)] {
            let mut v: serde_json::Value = serde_json::from_slice(&good).unwrap();
            match &kept_rungs {
                serde_json::Value::Null => v.as_object_mut().unwrap().remove("kept_rungs"),
                r => v
                    .as_object_mut()
                    .unwrap()
                    .insert("kept_rungs".into(), r.clone()),
            };
            v["checksum"] = checksum_of(&v).into();
            std::fs::write(&cp_path, v.to_string()).unwrap();
            let e = load_checkpoint(&keep.out_dir).err().unwrap().to_string();
            assert!(e.contains("damaged checkpoint: `kept_rungs` is"), "{e}");
        }
        std::fs::write(&cp_path, &good).unwrap();
        // It is decided at the islands' judging.
        let mut bad = keep.clone();
        bad.ga.recolonize_interval = 0;
        bad.ga.restart_after = 0;
        bad.opponents.ladder.clear();
        let e = bad.validate().unwrap_err().to_string();
        assert!(e.contains("ga.keep_best"), "{e}");
        for d in [&plain.out_dir, &keep.out_dir, &resumed.run_dir] {
            std::fs::remove_dir_all(d).unwrap();
        }
    }

    #[test]
    fn a_zero_swiss_weight_plays_only_the_opponent_games() {
        let mut c = small("opp-only", 1);
        c.generations = 3;
        c.opponents = crate::opponents::OpponentsConfig {
            bots: vec![sos_soccer::BotKind::Chase],
            games: 2,
            swiss_weight: 0.0,
            ..Default::default()
        };
        c.benchmark.every = 0;
        let out = train(c.clone(), RunOptions::default()).unwrap();
        // 7 candidates x 1 bot x 2 games a generation, no Swiss game.
        assert_eq!(out.games_total, 3 * 7 * 2);
        let mut last = serde_json::Value::Null;
        for line in std::fs::read_to_string(out.log_path()).unwrap().lines() {
            let v: serde_json::Value = serde_json::from_str(line).unwrap();
            assert_eq!(v["games"], 14);
            assert_eq!(v["opponent_games"], 14);
            // The champion's record is its own two games against chase.
            assert_eq!(v["champion"]["games"], 2);
            last = v;
        }
        // The round-robin equivalent still counts the 21 games it would play.
        assert_eq!(last["round_robin_games_total"], 3 * (21 + 14));
        std::fs::remove_dir_all(&c.out_dir).unwrap();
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
        let warnings = std::sync::Mutex::new(Vec::new());
        let out = resume(
            &c.out_dir,
            &ResumeOverrides::default(),
            None,
            RunOptions {
                warnings: Warnings::Collect(&warnings),
                ..Default::default()
            },
        )
        .unwrap();
        assert!(out.finished);
        let warnings = warnings.into_inner().unwrap();
        assert_eq!(warnings.len(), 1, "{warnings:?}");
        assert!(
            warnings[0].contains("checkpoint.json: damaged checkpoint")
                && warnings[0].contains("resuming from the previous checkpoint"),
            "{warnings:?}"
        );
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
    fn a_time_budget_stops_with_a_checkpoint_over_all_sittings() {
        let c = small("time-budget", 1);
        let budget = |s: f64| RunOptions {
            time_budget_s: Some(s),
            ..Default::default()
        };
        // Any generation takes longer than a nanosecond: it stops after the first,
        // with a checkpoint (checkpoint_interval is 4).
        let first = train(c.clone(), budget(1e-9)).unwrap();
        assert!(first.stopped && !first.finished);
        assert_eq!(first.generations_done, 1);
        let cp: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(c.out_dir.join(CHECKPOINT_FILE)).unwrap(),
        )
        .unwrap();
        assert_eq!(cp["next_generation"], 1);
        // Resumed with the budget already spent: nothing more is ranked.
        let none = resume(&c.out_dir, &ResumeOverrides::default(), None, budget(1e-9)).unwrap();
        assert!(none.stopped);
        assert_eq!(none.generations_done, 1);
        assert_eq!(log_without_timings(&c.out_dir.join(LOG_FILE)).len(), 1);
        // A budget it cannot reach: to the end, the same as a run never stopped.
        let rest = resume(&c.out_dir, &ResumeOverrides::default(), None, budget(1e9)).unwrap();
        assert!(rest.finished && !rest.stopped);
        let whole = small("time-budget-whole", 1);
        train(whole.clone(), RunOptions::default()).unwrap();
        assert_eq!(
            log_without_timings(&c.out_dir.join(LOG_FILE)),
            log_without_timings(&whole.out_dir.join(LOG_FILE))
        );
        for d in [&c.out_dir, &whole.out_dir] {
            std::fs::remove_dir_all(d).unwrap();
        }
    }

    /// Trains `c` until it stops after `at` generations, then resumes it to the end.
    /// `config` on one thread, and stopped after generation 3 then resumed, ends
    /// with `whole`'s champion (results depend on neither); returns the resumed
    /// run, kept in `NAME-part`.
    fn same_on_one_thread_and_resumed(
        config: &TrainConfig,
        whole: &TrainOutcome,
        name: &str,
    ) -> TrainOutcome {
        let mut one = config.clone();
        one.threads = 1;
        one.out_dir = tmp(&format!("{name}-one"));
        let single = train(one.clone(), RunOptions::default()).unwrap();
        assert_eq!(bits(&single.champion), bits(&whole.champion));
        std::fs::remove_dir_all(&one.out_dir).unwrap();
        let mut part = config.clone();
        part.out_dir = tmp(&format!("{name}-part"));
        let resumed = stopped_then_resumed(&part, 3);
        assert_eq!(bits(&resumed.champion), bits(&whole.champion));
        resumed
    }

    fn stopped_then_resumed(c: &TrainConfig, at: u64) -> TrainOutcome {
        let stop = RunOptions {
            stop_after: Some(at),
            ..Default::default()
        };
        assert!(train(c.clone(), stop).unwrap().stopped);
        resume_plain(&c.out_dir).unwrap()
    }

    fn resume_plain(dir: &Path) -> Result<TrainOutcome, TrainError> {
        resume(
            dir,
            &ResumeOverrides::default(),
            None,
            RunOptions::default(),
        )
    }

    fn stopped_at(name: &str, generations: u64) -> TrainConfig {
        let c = small(name, 1);
        train(
            c.clone(),
            RunOptions {
                stop_after: Some(generations),
                ..Default::default()
            },
        )
        .unwrap();
        c
    }

    #[test]
    fn a_locked_run_directory_is_a_clear_error_and_is_not_touched() {
        let c = stopped_at("locked", 3);
        let before = std::fs::read(c.out_dir.join(CHECKPOINT_FILE)).unwrap();
        let held = lock_run_dir(&c.out_dir).unwrap();
        let busy = format!("another sos-evolve is using {}", c.out_dir.display());
        let e = resume_plain(&c.out_dir).unwrap_err();
        assert!(e.to_string().contains(&busy), "{e}");
        let forced = RunOptions {
            force: true,
            ..Default::default()
        };
        let e = train(c.clone(), forced).unwrap_err();
        assert!(e.to_string().contains(&busy), "{e}");
        assert_eq!(
            std::fs::read(c.out_dir.join(CHECKPOINT_FILE)).unwrap(),
            before
        );
        // Released (as when the other trainer ends or is killed): usable again.
        drop(held);
        assert!(resume_plain(&c.out_dir).unwrap().finished);
        assert!(c.out_dir.join(LOCK_FILE).exists());
        std::fs::remove_dir_all(&c.out_dir).unwrap();
    }

    #[test]
    fn a_directory_of_other_files_is_refused_and_force_deletes_only_the_trainers_files() {
        let c = small("not-a-run", 1);
        let hof = c.out_dir.join(HALL_OF_FAME_DIR);
        std::fs::create_dir_all(&hof).unwrap();
        std::fs::write(c.out_dir.join(CHAMPION_FILE), b"my champion").unwrap();
        std::fs::write(c.out_dir.join(CONFIG_FILE), b"mine = 1").unwrap();
        std::fs::write(c.out_dir.join("notes.txt"), b"keep").unwrap();
        std::fs::write(hof.join("README"), b"keep").unwrap();
        let e = train(c.clone(), RunOptions::default()).unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains("holds files but no run (champion.json, config.toml)"),
            "{msg}"
        );
        assert!(msg.contains("--force"), "{msg}");
        assert_eq!(
            std::fs::read(c.out_dir.join(CHAMPION_FILE)).unwrap(),
            b"my champion"
        );
        // Files of an empty or foreign folder that a run does not write do not count.
        let other = small("other-files", 1);
        std::fs::create_dir_all(&other.out_dir).unwrap();
        std::fs::write(other.out_dir.join("notes.txt"), b"keep").unwrap();
        train(other.clone(), RunOptions::default()).unwrap();
        assert_eq!(
            std::fs::read(other.out_dir.join("notes.txt")).unwrap(),
            b"keep"
        );
        // --force: the run's files go (and come back new), the user's stay.
        let forced = || RunOptions {
            force: true,
            ..Default::default()
        };
        train(c.clone(), forced()).unwrap();
        train(c.clone(), forced()).unwrap();
        assert_eq!(std::fs::read(c.out_dir.join("notes.txt")).unwrap(), b"keep");
        assert_eq!(std::fs::read(hof.join("README")).unwrap(), b"keep");
        assert_eq!(hall_of_fame(&c.out_dir).unwrap().len(), 3);
        // A hall_of_fame symlink: --force removes the link, never what it points to.
        #[cfg(unix)]
        {
            let elsewhere = tmp("hof-target");
            std::fs::create_dir_all(&elsewhere).unwrap();
            for f in ["gen-000000.json", ".x.tmp-1", ".gen-000002.json.tmp-1-2"] {
                std::fs::write(elsewhere.join(f), b"theirs").unwrap();
            }
            std::fs::remove_dir_all(&hof).unwrap();
            std::os::unix::fs::symlink(&elsewhere, &hof).unwrap();
            // A resume writes through it but cleans nothing there.
            let ext = resume(
                &c.out_dir,
                &ResumeOverrides {
                    generations: Some(7),
                    ..Default::default()
                },
                None,
                RunOptions::default(),
            )
            .unwrap();
            assert!(ext.finished);
            assert!(elsewhere.join(".gen-000002.json.tmp-1-2").exists());
            train(c.clone(), forced()).unwrap();
            let mut left: Vec<String> = std::fs::read_dir(&elsewhere)
                .unwrap()
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect();
            left.sort();
            // The resume's champion of generation 6 went there too; --force leaves it.
            assert_eq!(
                left,
                [
                    ".gen-000002.json.tmp-1-2",
                    ".x.tmp-1",
                    "gen-000000.json",
                    "gen-000006.json"
                ]
            );
            assert_eq!(
                std::fs::read(elsewhere.join("gen-000000.json")).unwrap(),
                b"theirs"
            );
            assert!(!std::fs::symlink_metadata(&hof)
                .unwrap()
                .file_type()
                .is_symlink());
            std::fs::remove_dir_all(&elsewhere).unwrap();
        }
        for d in [&c.out_dir, &other.out_dir] {
            std::fs::remove_dir_all(d).unwrap();
        }
    }

    #[test]
    fn rotation_keeps_the_previous_checkpoint_when_the_newest_was_damaged_meanwhile() {
        let c = stopped_at("rotation", 3);
        let prev = std::fs::read(c.out_dir.join(PREV_CHECKPOINT_FILE)).unwrap();
        // Damaged while the run goes on: the next rotation must not copy it
        // over the good previous one.
        let mut state_cp: serde_json::Value =
            serde_json::from_slice(&std::fs::read(c.out_dir.join(CHECKPOINT_FILE)).unwrap())
                .unwrap();
        state_cp["population"][0]["weights"] = serde_json::json!("garbage");
        let mut loaded = load_checkpoint(&c.out_dir).unwrap();
        loaded.fallback.take();
        let (config, state) = loaded.into_run();
        std::fs::write(c.out_dir.join(CHECKPOINT_FILE), state_cp.to_string()).unwrap();
        write_checkpoint(&config, &state, 0.0).unwrap();
        assert_eq!(
            std::fs::read(c.out_dir.join(PREV_CHECKPOINT_FILE)).unwrap(),
            prev
        );
        let damaged = std::fs::read(c.out_dir.join(DAMAGED_CHECKPOINT_FILE)).unwrap();
        assert_eq!(damaged, state_cp.to_string().into_bytes());
        // And the newest is whole again.
        assert_eq!(checkpoint_generation(&c.out_dir).unwrap().1, 3);
        std::fs::remove_dir_all(&c.out_dir).unwrap();
    }

    #[test]
    fn absurd_or_inconsistent_checkpoints_are_refused() {
        let c = stopped_at("absurd", 4);
        let cp_path = c.out_dir.join(CHECKPOINT_FILE);
        let good = std::fs::read(&cp_path).unwrap();
        // Each edit is sealed with a new checksum, as if a trainer had written
        // it: what is refused here is the content, not the checksum.
        let edit = |f: &dyn Fn(&mut serde_json::Value)| {
            let mut v: serde_json::Value = serde_json::from_slice(&good).unwrap();
            f(&mut v);
            v["checksum"] = checksum_of(&v).into();
            std::fs::write(&cp_path, v.to_string()).unwrap();
        };
        std::fs::remove_file(c.out_dir.join(PREV_CHECKPOINT_FILE)).unwrap();
        edit(&|v| v["next_generation"] = serde_json::json!(1_000_000_000_000_000_000u64));
        let e = resume_plain(&c.out_dir).unwrap_err().to_string();
        assert!(e.contains("is past the run's 6 generations"), "{e}");
        // Within the run's generations, but ahead of the log.
        edit(&|v| v["next_generation"] = serde_json::json!(5));
        let e = resume_plain(&c.out_dir).unwrap_err().to_string();
        assert!(
            e.contains("log.jsonl") && e.contains("no line for generation 4"),
            "{e}"
        );
        // The game counters of another run.
        edit(&|v| v["games_total"] = serde_json::json!(7));
        let e = resume_plain(&c.out_dir).unwrap_err().to_string();
        assert!(e.contains("the checkpoint says 7"), "{e}");
        // A start past the generation bred, or more restarts than generations
        // (the age of a start would underflow).
        for attempt in [
            serde_json::json!({"start": 5, "found": false, "restarts": 1}),
            serde_json::json!({"start": 3, "found": false, "restarts": 4}),
        ] {
            edit(&|v| v["attempt"] = attempt.clone());
            let e = resume_plain(&c.out_dir).unwrap_err().to_string();
            assert!(e.contains("damaged checkpoint: `attempt` starts at"), "{e}");
        }
        // A kept champion's rungs in a run without ga.keep_best.
        edit(&|v| v["kept_rungs"] = serde_json::json!(0));
        let e = resume_plain(&c.out_dir).unwrap_err().to_string();
        assert!(e.contains("damaged checkpoint: `kept_rungs` is 0"), "{e}");
        // More rungs climbed than the ladder has (this run has none).
        edit(&|v| {
            v["attempt"] = serde_json::json!({"start": 0, "found": true, "restarts": 0, "rungs": 1})
        });
        let e = resume_plain(&c.out_dir).unwrap_err().to_string();
        assert!(
            e.contains("`attempt` has climbed 1 rungs of a ladder of 0"),
            "{e}"
        );
        // More scenarios passed than the curriculum has (this run has none).
        edit(&|v| {
            v["attempt"] = serde_json::json!({"start": 0, "found": true, "restarts": 0, "stage": 2})
        });
        let e = resume_plain(&c.out_dir).unwrap_err().to_string();
        assert!(
            e.contains("`attempt` has passed 2 scenarios of a curriculum of 0"),
            "{e}"
        );
        // Nothing was changed by the refusals.
        std::fs::write(&cp_path, &good).unwrap();
        let log_before = std::fs::read(c.out_dir.join(LOG_FILE)).unwrap();
        let e = resume(
            &c.out_dir,
            &ResumeOverrides {
                generations: Some(3),
                ..Default::default()
            },
            None,
            RunOptions::default(),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("at least 4 when resuming"), "{e}");
        assert_eq!(std::fs::read(c.out_dir.join(LOG_FILE)).unwrap(), log_before);
        assert!(resume_plain(&c.out_dir).unwrap().finished);
        std::fs::remove_dir_all(&c.out_dir).unwrap();
    }

    /// `checkpoint.json` of `c` after `f`, without re-sealing its checksum.
    fn tamper(c: &TrainConfig, f: &dyn Fn(&mut serde_json::Value)) -> Vec<u8> {
        let path = c.out_dir.join(CHECKPOINT_FILE);
        let mut v: serde_json::Value =
            serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
        f(&mut v);
        let bytes = v.to_string().into_bytes();
        std::fs::write(&path, &bytes).unwrap();
        bytes
    }

    /// Resumes `dir` to the end, collecting its warnings.
    fn resume_collecting(dir: &Path) -> (TrainOutcome, Vec<String>) {
        let warnings = std::sync::Mutex::new(Vec::new());
        let out = resume(
            dir,
            &ResumeOverrides::default(),
            None,
            RunOptions {
                warnings: Warnings::Collect(&warnings),
                ..Default::default()
            },
        )
        .unwrap();
        (out, warnings.into_inner().unwrap())
    }

    #[test]
    fn a_changed_gene_that_is_still_a_valid_number_is_damage_and_resume_falls_back() {
        let c = stopped_at("gene", 4);
        let whole = train(small("gene-whole", 1), RunOptions::default()).unwrap();
        let cp = c.out_dir.join(CHECKPOINT_FILE);
        let prev = c.out_dir.join(PREV_CHECKPOINT_FILE);
        let damaged = tamper(&c, &|v| {
            let w = &mut v["population"][2]["weights"][1][0];
            *w = (w.as_f64().unwrap() + 0.25).into();
        });
        // Alone, it is a clear error naming the file and the checksum.
        let prev_bytes = std::fs::read(&prev).unwrap();
        std::fs::remove_file(&prev).unwrap();
        let e = checkpoint_generation(&c.out_dir).unwrap_err().to_string();
        assert!(e.contains(&*cp.to_string_lossy()), "{e}");
        assert!(e.contains("does not match its `checksum`"), "{e}");
        // With the previous checkpoint (before generation 0) beside it, resume
        // falls back to it and still reaches the uninterrupted champion.
        std::fs::write(&prev, &prev_bytes).unwrap();
        assert_eq!(
            checkpoint_generation(&c.out_dir).unwrap(),
            (prev.clone(), 0)
        );
        let (out, warnings) = resume_collecting(&c.out_dir);
        assert_eq!(warnings.len(), 1, "{warnings:?}");
        assert!(warnings[0].contains("does not match its `checksum`"));
        assert!(warnings[0].contains("resuming from the previous checkpoint"));
        assert!(out.finished);
        assert_eq!(bits(&out.champion), bits(&whole.champion));
        assert_eq!(
            std::fs::read(c.out_dir.join(DAMAGED_CHECKPOINT_FILE)).unwrap(),
            damaged
        );
        for d in [&c.out_dir, &whole.run_dir] {
            std::fs::remove_dir_all(d).unwrap();
        }
    }

    #[test]
    fn a_changed_next_generation_or_a_removed_checksum_is_damage() {
        let c = stopped_at("next-generation", 4);
        std::fs::remove_file(c.out_dir.join(PREV_CHECKPOINT_FILE)).unwrap();
        let good = std::fs::read(c.out_dir.join(CHECKPOINT_FILE)).unwrap();
        let refused = |f: &dyn Fn(&mut serde_json::Value), why: &str| {
            std::fs::write(c.out_dir.join(CHECKPOINT_FILE), &good).unwrap();
            tamper(&c, f);
            let e = resume_plain(&c.out_dir).unwrap_err().to_string();
            assert!(e.contains("damaged checkpoint") && e.contains(why), "{e}");
        };
        // Lower, the log would have been cut silently to match it.
        refused(
            &|v| v["next_generation"] = 3.into(),
            "does not match its `checksum`",
        );
        refused(
            &|v| v["games_total"] = 0.into(),
            "does not match its `checksum`",
        );
        refused(
            &|v| {
                v.as_object_mut().unwrap().remove("checksum");
            },
            "no `checksum` (version 2 checkpoints carry one)",
        );
        refused(
            &|v| v["version"] = 1.into(),
            "a `checksum` in a version 1 checkpoint",
        );
        // Layout is not content: the same checkpoint pretty-printed is whole.
        let v: serde_json::Value = serde_json::from_slice(&good).unwrap();
        let pretty = serde_json::to_string_pretty(&v).unwrap();
        std::fs::write(c.out_dir.join(CHECKPOINT_FILE), pretty).unwrap();
        assert_eq!(checkpoint_generation(&c.out_dir).unwrap().1, 4);
        std::fs::remove_dir_all(&c.out_dir).unwrap();
    }

    #[test]
    fn a_version_1_checkpoint_without_a_checksum_resumes_with_a_warning() {
        let c = stopped_at("version-1", 4);
        let whole = train(small("version-1-whole", 1), RunOptions::default()).unwrap();
        std::fs::remove_file(c.out_dir.join(PREV_CHECKPOINT_FILE)).unwrap();
        // What a build before checksums wrote: version 1, the same fields.
        tamper(&c, &|v| {
            v["version"] = 1.into();
            v.as_object_mut().unwrap().remove("checksum");
        });
        let (out, warnings) = resume_collecting(&c.out_dir);
        assert_eq!(warnings.len(), 1, "{warnings:?}");
        assert!(
            warnings[0].contains("(version 1), without a checksum"),
            "{warnings:?}"
        );
        assert_eq!(bits(&out.champion), bits(&whole.champion));
        // The checkpoints it wrote are version 2, sealed.
        let v: serde_json::Value =
            serde_json::from_slice(&std::fs::read(c.out_dir.join(CHECKPOINT_FILE)).unwrap())
                .unwrap();
        assert_eq!(v["version"], 2);
        assert_eq!(v["checksum"], checksum_of(&v).as_str());
        for d in [&c.out_dir, &whole.run_dir] {
            std::fs::remove_dir_all(d).unwrap();
        }
    }

    #[test]
    fn a_damaged_log_is_repaired_with_a_copy_kept_or_refused_when_lines_are_missing() {
        let c = stopped_at("log", 4);
        let whole = train(small("log-whole", 1), RunOptions::default()).unwrap();
        let log = c.out_dir.join(LOG_FILE);
        let text = std::fs::read_to_string(&log).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        let damaged = format!(
            "{}\n{{garbage\n{}\n{}\n{}\n{}\n",
            lines[0], lines[1], lines[1], lines[2], lines[3]
        );
        std::fs::write(&log, &damaged).unwrap();
        assert!(resume_plain(&c.out_dir).unwrap().finished);
        assert_eq!(
            std::fs::read_to_string(c.out_dir.join(DAMAGED_LOG_FILE)).unwrap(),
            damaged
        );
        let strip = |p: &Path| -> Vec<String> {
            std::fs::read_to_string(p)
                .unwrap()
                .lines()
                .map(|l| {
                    serde_json::from_str::<LogLine>(l)
                        .unwrap()
                        .generation
                        .to_string()
                })
                .collect()
        };
        assert_eq!(strip(&log), strip(&whole.log_path()));
        // A missing line cannot be repaired: a clear error, nothing changed.
        let c2 = stopped_at("log-missing", 4);
        let log2 = c2.out_dir.join(LOG_FILE);
        let text = std::fs::read_to_string(&log2).unwrap();
        let cut: String = text.lines().take(2).map(|l| format!("{l}\n")).collect();
        std::fs::write(&log2, &cut).unwrap();
        let e = resume_plain(&c2.out_dir).unwrap_err().to_string();
        assert!(e.contains("no line for generations 2..3"), "{e}");
        assert!(e.contains("--force"), "{e}");
        assert_eq!(std::fs::read_to_string(&log2).unwrap(), cut);
        for d in [&c.out_dir, &whole.run_dir, &c2.out_dir] {
            std::fs::remove_dir_all(d).unwrap();
        }
    }

    #[test]
    fn huge_checkpoints_and_genomes_are_refused_before_they_are_parsed() {
        let c = stopped_at("huge", 3);
        let cp_path = c.out_dir.join(CHECKPOINT_FILE);
        std::fs::remove_file(c.out_dir.join(PREV_CHECKPOINT_FILE)).unwrap();
        let good: serde_json::Value =
            serde_json::from_slice(&std::fs::read(&cp_path).unwrap()).unwrap();
        // The head as sos-evolve writes it, then 64 MiB of genes: far more
        // than 7 genomes of hidden 2 can take.
        let head = format!(
            "{{\"format\":\"sos-evolve-checkpoint\",\"version\":1,\"config\":{},\"next_generation\":3,\"population\":[",
            good["config"]
        );
        let mut bomb = head.into_bytes();
        bomb.extend(std::iter::repeat_n(b"0.5,".as_slice(), 16 << 20).flatten());
        bomb.extend(b"0]}");
        std::fs::write(&cp_path, &bomb).unwrap();
        let e = resume_plain(&c.out_dir).unwrap_err().to_string();
        assert!(
            e.contains("64.0 MiB is more than any checkpoint of its run can hold"),
            "{e}"
        );
        // The config after a huge array: no bound yet, so no read past 1 MiB.
        let mut late = b"{\"population\":[".to_vec();
        late.extend(std::iter::repeat_n(b"0.5,".as_slice(), 1 << 20).flatten());
        late.extend(format!("0],\"config\":{},\"next_generation\":3}}", good["config"]).bytes());
        std::fs::write(&cp_path, &late).unwrap();
        let e = resume_plain(&c.out_dir).unwrap_err().to_string();
        assert!(e.contains("are not within its first 1.0 MiB"), "{e}");
        // A genome file: bounded by the largest network.
        let g = c.out_dir.join("big.json");
        let mut big = b"{\"format\":\"sos-evolve-genome\",\"weights\":[".to_vec();
        big.extend(std::iter::repeat_n(b"0.5,".as_slice(), 1 << 20).flatten());
        std::fs::write(&g, &big).unwrap();
        let e = Genome::load(&g).unwrap_err().to_string();
        assert!(
            e.contains("bytes (4.0 MiB), more than any genome file holds"),
            "{e}"
        );
        std::fs::write(&g, [0x1f, 0x8b, 8, 0, 0, 0, 0, 0, 0, 3, 0xff]).unwrap();
        let e = Genome::load(&g).unwrap_err().to_string();
        assert!(
            e.contains("is gzip-compressed (a replay, .json.gz?), not a genome file"),
            "{e}"
        );
        std::fs::remove_dir_all(&c.out_dir).unwrap();
    }
}
