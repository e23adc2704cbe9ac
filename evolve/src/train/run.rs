//! A training run: start or resume it, then the generation loop (rank, log,
//! hall of fame, breed, checkpoint).

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::checkpoint::{load_checkpoint, restore_previous_checkpoint, write_checkpoint, RunState};
use super::config::TrainConfig;
use super::error::{io_err, TrainError};
use super::log::{champion_stats, diversity, LogLine};
use super::report::{err_line, Progress, Reporter};
use super::run_dir::{
    hall_of_fame_file, CHAMPION_FILE, CHECKPOINT_FILE, CONFIG_FILE, DAMAGED_CHECKPOINT_FILE,
    HALL_OF_FAME_DIR, LOG_FILE, PREV_CHECKPOINT_FILE,
};
use crate::evaluate::{EvalError, Executor, LocalExecutor};
use crate::files::{atomic_write, remove_stale_temps};
use crate::genome::{Genome, Provenance};
use crate::opponents::GenerationOpponents;
use crate::ranking::{round_robin, RankedGeneration, RankingMethod};
use crate::seeds::{self, stream};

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

/// Options of one `train` call that are not part of the run's config.
pub struct RunOptions<'a> {
    /// Start over in a directory that already holds a run.
    pub force: bool,
    /// Stop (with a checkpoint) after this many generations are done in total.
    pub stop_after: Option<u64>,
    /// Set by Ctrl-C: checkpoint after the current generation and stop.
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
            stop: None,
            progress: Progress::Quiet,
            warnings: Warnings::Stderr,
        }
    }
}

/// Where a run's warnings go: stderr for a person, a list for a test that
/// checks them (and keeps the test output clean).
#[derive(Clone, Copy, Debug, Default)]
pub enum Warnings<'a> {
    #[default]
    Stderr,
    Collect(&'a std::sync::Mutex<Vec<String>>),
}

impl Warnings<'_> {
    pub fn warn(&self, message: String) {
        match self {
            Warnings::Stderr => err_line(format_args!("warning: {message}")),
            Warnings::Collect(list) => list
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner)
                .push(message),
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
    same("ga", format!("{:?}", was.ga), format!("{:?}", now.ga))?;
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
        restore_previous_checkpoint(dir, why, loaded.next_generation(), &options.warnings)?;
    }
    let (mut config, state) = loaded.into_run();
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
                serde_json::from_str::<LogLine>(l)
                    .is_ok_and(|x| x.generation < state.next_generation)
            })
            .map(|l| format!("{l}\n"))
            .collect();
        atomic_write(&log, kept.as_bytes()).map_err(io_err(&log))?;
    }
    run(config, state, options, executor)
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
    let state = RunState {
        next_generation: 0,
        champion: population[0].clone(),
        population,
        games_total: 0,
        round_robin_games_total: 0,
        wall_before: 0.0,
        archive: vec![],
    };
    run(config, state, options, executor)
}

fn run(
    config: TrainConfig,
    mut state: RunState,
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
    let fixed_opponents = load_opponent_genomes(&config)?;
    // The benchmark is not selection: it plays here, on its own (noisy) match.
    let bench_executor =
        LocalExecutor::new(config.benchmark.match_config(&config.game), config.threads)?;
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

    while state.next_generation < config.generations {
        let g = state.next_generation;
        let t = Instant::now();
        let opponents = GenerationOpponents::draw(
            &config.opponents,
            &state.archive,
            &fixed_opponents,
            config.seed,
            g,
        );
        // With swiss_weight 0 the Swiss places could only break exact ties of
        // the opponent scores: the games are not played, generation order breaks them.
        let mut ranked = if opponents.is_empty() || config.opponents.plays_swiss() {
            config
                .ranking
                .rank(&*executor, &state.population, config.seed, g)?
        } else {
            RankedGeneration::unplayed(state.population.len())
        };
        let mut opponent_games = 0;
        if !opponents.is_empty() {
            let n = state.population.len();
            let specs = opponents.games(n, config.opponents.games, config.seed, g);
            let mut teams = state.population.clone();
            teams.extend(opponents.genomes.iter().cloned());
            let results = executor.play_games(&teams, &opponents.bots, &specs)?;
            opponent_games = specs.len() as u64;
            let played: Vec<_> = specs.into_iter().zip(results).collect();
            let scores = crate::opponents::scores(n, &played, config.game.fitness.goal_weight);
            ranked.order =
                crate::opponents::combine(&ranked.order, &scores, config.opponents.swiss_weight);
            ranked.games.extend(played);
        }
        let games = ranked.games.len() as u64;
        state.games_total += games;
        // A round robin with the same opponents would play the same opponent games.
        state.round_robin_games_total +=
            round_robin::games(config.population) as u64 + opponent_games;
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
            opponent_games,
            opponents: opponents.names,
            benchmark: if config.benchmark.due(g) {
                Some(crate::benchmark::run(
                    &config.benchmark,
                    &bench_executor,
                    &champion,
                )?)
            } else {
                None
            },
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
        let mut rng = ChaCha8Rng::seed_from_u64(seeds::derive(config.seed, &[stream::GA, g]));
        let ranked_refs: Vec<&Genome> =
            ranked.order.iter().map(|&i| &state.population[i]).collect();
        state.population = config.ga.next_generation(&ranked_refs, &mut rng);
        state.champion = champion;
        state.next_generation = g + 1;
        reporter.report(&line, config.generations, &latest_benchmark);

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

/// The genome files of `opponents.genomes`, read at every start of the run
/// (a resumed run needs them unchanged); each must have the run's shape.
fn load_opponent_genomes(config: &TrainConfig) -> Result<Vec<Genome>, TrainError> {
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
            Ok(g)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ranking::{swiss, Ranking};
    use crate::train::checkpoint::checkpoint_generation;
    use crate::train::run_dir::hall_of_fame;
    use sos_soccer::MatchConfig;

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
        let mut one = full.clone();
        one.threads = 1;
        one.out_dir = tmp("opp-one");
        let single = train(one.clone(), RunOptions::default()).unwrap();
        assert_eq!(bits(&single.champion), bits(&whole.champion));
        // Swiss games plus 7 candidates x (2 bots + the hall of fame once it holds a champion) x 2.
        let swiss = swiss::games(7) as u64;
        assert_eq!(whole.games_total, 6 * swiss + 7 * 2 * 2 + 5 * 7 * 3 * 2);
        let mut part = full.clone();
        part.out_dir = tmp("opp-part");
        let first = train(
            part.clone(),
            RunOptions {
                stop_after: Some(3),
                ..Default::default()
            },
        )
        .unwrap();
        assert!(first.stopped);
        let second = resume(
            &part.out_dir,
            &ResumeOverrides::default(),
            None,
            RunOptions::default(),
        )
        .unwrap();
        assert_eq!(bits(&second.champion), bits(&whole.champion));
        let strip = |p: &Path| -> Vec<serde_json::Value> {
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
        };
        let lines = strip(&second.log_path());
        assert_eq!(lines, strip(&whole.log_path()));
        // The log names the opponents and holds the benchmark every 2 generations.
        assert_eq!(lines[0]["opponents"], serde_json::json!(["chase", "still"]));
        assert_eq!(lines[1]["opponents"][0], "hall-of-fame:0");
        let benchmarked: Vec<usize> = (0..6)
            .filter(|&g| lines[g].get("benchmark").is_some())
            .collect();
        assert_eq!(benchmarked, vec![1, 3, 5]);
        assert_eq!(lines[1]["benchmark"]["chase"]["games"], 4);
        for d in [&full.out_dir, &one.out_dir, &part.out_dir] {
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
}
