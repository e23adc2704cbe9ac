//! `sos-evolve train`: a run from flags and a TOML config, or `--resume`; with
//! `--plot`, the hall-of-fame tournament and the plots at the end.

use std::path::Path;
use std::sync::atomic::Ordering;

use clap::CommandFactory;

use super::args::Preset;
use super::args::{Cli, ExecutorKind, TournamentArgs, TrainArgs};
use super::failure::Failure;
use super::hooks::{CliHooks, ExecutorChoice};
use super::interrupt::{CtrlC, SIGTERM_EXIT, STOP, TERMINATED};
use super::print::{errln, outln};
use super::tournament::tournament;
use crate::train::{
    self, Progress, ResumeOverrides, RunOptions, TrainConfig, TrainOutcome, CHAMPION_FILE,
    HALL_OF_FAME_DIR, LOG_FILE, PLAYOFF_FILE,
};

/// The executor flags, checked: `--address` and `--games-per-task` only go with `--executor ray`.
fn executor_choice(a: &TrainArgs) -> Result<ExecutorChoice, Failure> {
    match a.executor {
        ExecutorKind::Ray => Ok(ExecutorChoice::Ray {
            address: a.address.clone(),
            games_per_task: a.games_per_task,
        }),
        ExecutorKind::Local => {
            let ray_only: Vec<&str> = [
                a.address.as_ref().map(|_| "--address"),
                a.games_per_task.map(|_| "--games-per-task"),
            ]
            .into_iter()
            .flatten()
            .collect();
            if ray_only.is_empty() {
                return Ok(ExecutorChoice::Local);
            }
            let mut command = Cli::command();
            let train = command
                .find_subcommand_mut("train")
                .expect("train is a subcommand");
            Err(Failure::Usage(train.error(
                clap::error::ErrorKind::ArgumentConflict,
                format!(
                    "{} only {} to a Ray cluster: add --executor ray",
                    ray_only.join(" and "),
                    if ray_only.len() == 1 {
                        "applies"
                    } else {
                        "apply"
                    }
                ),
            )))
        }
    }
}

/// The run config from `--config` and the flags that override it.
fn config_of(a: &TrainArgs) -> Result<TrainConfig, String> {
    with_flags(base_config(a)?, a)
}

/// The config of `--resume DIR` with the flags given: the checkpoint's
/// under them, unless `--config` or `--preset` replaces it, so a refused
/// change names the flag's option, not a default's. Without a checkpoint
/// that reads, the defaults under them (the resume then says what is wrong).
fn resumed_config_of(dir: &std::path::Path, a: &TrainArgs) -> Result<TrainConfig, String> {
    if a.config.is_none() && a.preset.is_none() {
        if let Ok(loaded) = crate::train::checkpoint::load_checkpoint(dir) {
            return with_flags(loaded.config().clone(), a);
        }
    }
    config_of(a)
}

/// The config file or preset, before the flags.
fn base_config(a: &TrainArgs) -> Result<TrainConfig, String> {
    Ok(match (&a.config, a.preset) {
        (Some(p), None) => TrainConfig::from_toml_file(p).map_err(|e| e.to_string())?,
        (Some(_), Some(_)) => return Err(
            "--preset and --config: put the preset's settings in the config file, or drop --config"
                .into(),
        ),
        (None, Some(Preset::Chase)) => TrainConfig::chase(),
        (None, Some(Preset::Islands)) => TrainConfig::islands(),
        (None, Some(Preset::Restarts)) => TrainConfig::restarts(),
        (None, Some(Preset::Strong)) => TrainConfig::strong(),
        (None, _) => TrainConfig::default(),
    })
}

/// `config` with the flags of `a` applied.
fn with_flags(mut config: TrainConfig, a: &TrainArgs) -> Result<TrainConfig, String> {
    if let Some(name) = &a.scenario {
        let s = sos_soccer::scenario::scenario(name).map_err(|e| format!("--scenario: {e}"))?;
        config.game = s.config;
        let o = &mut config.opponents;
        o.bots = vec![s.opponent];
        o.genomes.clear();
        o.hall_of_fame = 0;
        // The candidates meet the scenario's opponent only (their own games
        // would pit the learner's side against the opponent's, unlike the task).
        o.swiss_weight = 0.0;
    }
    if let Some(list) = &a.opponents {
        let o = &mut config.opponents;
        o.bots.clear();
        o.genomes.clear();
        o.hall_of_fame = 0;
        for item in list.iter().map(|s| s.trim()) {
            if item == "none" {
                continue;
            }
            if let Some(k) = item.strip_prefix("hall-of-fame:") {
                o.hall_of_fame = k.parse().map_err(|_| {
                    format!(
                        "--opponents {item}: expected hall-of-fame:K with K an integer in 0..=64"
                    )
                })?;
            } else if let Ok(bot) = sos_soccer::BotKind::from_name(item) {
                o.bots.push(bot);
            } else if item.ends_with(".json") || std::path::Path::new(item).exists() {
                o.genomes.push(item.into());
            } else {
                return Err(format!(
                    "--opponents {item}: expected a bot (still, random, chase, passing, positional), hall-of-fame:K, a genome file, or none"
                ));
            }
        }
    }
    if let Some(list) = &a.ladder {
        config.opponents.ladder = list
            .iter()
            .map(|s| s.trim())
            .filter(|s| *s != "none")
            .map(|item| {
                sos_soccer::BotKind::from_name(item).map_err(|_| {
                    format!(
                        "--ladder {item}: expected bots (still, random, chase, passing, positional) or none"
                    )
                })
            })
            .collect::<Result<_, _>>()?;
    }
    if let Some(v) = a.ladder_margin {
        config.opponents.ladder_margin = v;
    }
    if let Some(v) = a.opponent_games {
        config.opponents.games = v as usize;
    }
    if let Some(v) = a.swiss_weight {
        config.opponents.swiss_weight = v;
    }
    if let Some(v) = a.opponent_score {
        config.opponents.score = v;
    }
    if let Some(v) = a.benchmark_interval {
        config.benchmark.every = v;
    }
    if let Some(v) = a.population {
        config.population = v as usize;
    }
    if let Some(v) = a.generations {
        config.generations = v;
    }
    if let Some(v) = a.hidden {
        config.hidden = v as usize;
    }
    if let Some(v) = a.islands {
        config.ga.islands = v as usize;
    }
    if let Some(v) = a.recolonize_interval {
        config.ga.recolonize_interval = v;
    }
    if let Some(v) = a.restart_after {
        config.ga.restart_after = v;
    }
    if let Some(v) = a.restart_margin {
        config.ga.restart_margin = v;
    }
    if let Some(v) = a.restart_early_margin {
        config.ga.restart_early_margin = Some(v);
    }
    if let Some(v) = a.keep_best {
        config.ga.keep_best = v;
    }
    if let Some(v) = a.mutation_sigma {
        config.ga.mutation_sigma = v;
    }
    if let Some(v) = a.ranking {
        config.ranking = v;
    }
    if let Some(v) = a.strategy {
        config.strategy = v;
    }
    if let Some(v) = a.seed {
        config.seed = v;
    }
    if let Some(v) = a.threads {
        config.threads = v as usize;
    }
    if let Some(v) = &a.out {
        config.out_dir = v.clone();
    }
    if let Some(v) = a.hall_of_fame_interval {
        config.hall_of_fame_interval = v;
    }
    if let Some(v) = a.checkpoint_interval {
        config.checkpoint_interval = v;
    }
    if let Some(v) = a.playoff_games {
        config.playoff_games = v as usize;
    }
    if let Some(list) = &a.curriculum {
        config.curriculum.scenarios = list
            .iter()
            .map(|s| s.trim())
            .filter(|s| *s != "none")
            .map(|name| {
                sos_soccer::scenario::scenario(name)
                    .map(|_| name.to_string())
                    .map_err(|e| format!("--curriculum: {e}, or none"))
            })
            .collect::<Result<_, _>>()?;
    }
    if let Some(v) = a.curriculum_success {
        config.curriculum.success = v;
    }
    if let Some(v) = a.curriculum_games {
        config.curriculum.games = v as usize;
    }
    if let Some(v) = a.curriculum_patience {
        config.curriculum.patience = v;
    }
    Ok(config)
}

/// `program`: the command as invoked, for the hints printed at the end.
pub(super) fn train(a: TrainArgs, hooks: &dyn CliHooks, program: &str) -> Result<i32, Failure> {
    let choice = executor_choice(&a)?;
    let config = config_of(&a)?;
    if a.plot {
        hooks.check_plot()?;
    }
    let factory = hooks.executor(&choice)?;
    let ctrl_c = CtrlC::install();
    let options = RunOptions {
        force: a.force,
        stop_after: a.stop_after,
        time_budget_s: a.time_budget,
        stop: Some(STOP.as_ref()),
        progress: if a.quiet {
            Progress::Quiet
        } else {
            Progress::Auto
        },
        warnings: train::Warnings::Stderr,
    };
    let result = match &a.resume {
        Some(dir) => {
            // Everything but these must match the run being continued.
            let fixed = a.population.is_some()
                || a.hidden.is_some()
                || a.islands.is_some()
                || a.recolonize_interval.is_some()
                || a.restart_after.is_some()
                || a.restart_margin.is_some()
                || a.restart_early_margin.is_some()
                || a.keep_best.is_some()
                || a.mutation_sigma.is_some()
                || a.ranking.is_some()
                || a.strategy.is_some()
                || a.seed.is_some()
                || a.config.is_some()
                || a.preset.is_some()
                || a.scenario.is_some()
                || a.opponents.is_some()
                || a.opponent_games.is_some()
                || a.ladder.is_some()
                || a.ladder_margin.is_some()
                || a.swiss_weight.is_some()
                || a.opponent_score.is_some()
                || a.benchmark_interval.is_some()
                || a.curriculum.is_some()
                || a.curriculum_success.is_some()
                || a.curriculum_games.is_some()
                || a.curriculum_patience.is_some();
            let overrides = ResumeOverrides {
                generations: a.generations,
                threads: a.threads.map(|t| t as usize),
                hall_of_fame_interval: a.hall_of_fame_interval,
                checkpoint_interval: a.checkpoint_interval,
                playoff_games: a.playoff_games.map(|v| v as usize),
            };
            let asked = if fixed {
                Some(resumed_config_of(dir, &a)?)
            } else {
                None
            };
            train::resume_with(dir, &overrides, asked.as_ref(), options, factory.as_deref())
        }
        None => train::train_with(config, options, factory.as_deref()),
    };
    // The host's own Ctrl-C handling is back from here on (the plots included).
    drop(ctrl_c);
    let outcome = result.map_err(|e| e.to_string())?;
    print_outcome(&outcome, program);
    if outcome.stopped && TERMINATED.load(Ordering::SeqCst) {
        errln!("terminated (SIGTERM): stopped after the checkpoint above, exit {SIGTERM_EXIT}");
        return Ok(SIGTERM_EXIT);
    }
    if outcome.stopped && STOP.load(Ordering::SeqCst) {
        return Ok(130);
    }
    if a.plot {
        return plot_run(&outcome.run_dir, Origin::of(&outcome), hooks, program);
    }
    Ok(0)
}

/// "; 2 restarts; curriculum: 2 of 3 scenarios done; ladder climbed to
/// positional" (nothing without any of them).
fn restarts_note(o: &TrainOutcome) -> String {
    let mut note = match o.restarts {
        0 => String::new(),
        1 => "; 1 restart".into(),
        n => format!("; {n} restarts"),
    };
    if o.scenarios > 0 {
        note += &format!(
            "; curriculum: {} of {} scenarios done",
            o.scenarios_passed, o.scenarios
        );
    }
    if let Some(bot) = o.climbed.last() {
        note += &format!("; ladder climbed to {}", bot.name());
    }
    note
}

/// Where champion.json comes from, for the summary.
#[derive(Clone, Copy)]
enum Origin {
    Last,
    /// `ga.keep_best`: the generation the judgings kept it from.
    Kept(u64),
    /// `playoff_games`: the candidate's generation, and how many played.
    Playoff(Option<u64>, usize),
}

impl Origin {
    fn of(o: &TrainOutcome) -> Self {
        match (&o.playoff, o.kept_from) {
            (Some(p), _) => Origin::Playoff(p.generation, p.candidates),
            (None, Some(g)) => Origin::Kept(g),
            (None, None) => Origin::Last,
        }
    }
}

/// "champion:     PATH", naming the generation a kept or chosen champion comes from.
fn champion_line(champion: &Path, origin: Origin) -> String {
    let path = champion.display();
    match origin {
        Origin::Last => format!("champion:     {path}"),
        Origin::Kept(g) => {
            format!("champion:     {path} (kept from generation {g} by its judgings)")
        }
        Origin::Playoff(g, n) => {
            let of = g.map_or_else(String::new, |g| format!("generation {g}, "));
            let candidates = if n == 1 { "candidate" } else { "candidates" };
            format!(
                "champion:     {path} ({of}chosen by the playoff of {n} {candidates}: {})",
                champion.with_file_name(PLAYOFF_FILE).display()
            )
        }
    }
}

fn print_outcome(o: &TrainOutcome, program: &str) {
    let hof = train::hall_of_fame(&o.run_dir).map_or(0, |h| h.len());
    if o.stopped {
        outln!(
            "stopped after generation {} ({} games, {:.1} s); continue with: {program} train --resume {}",
            o.generations_done,
            o.games_total,
            o.wall_s,
            o.run_dir.display()
        );
    } else {
        outln!(
            "trained {} generations ({} games, {:.1} s{})",
            o.generations_done,
            o.games_total,
            o.wall_s,
            restarts_note(o)
        );
    }
    outln!("{}", champion_line(&o.champion_path(), Origin::of(o)));
    outln!("log:          {}", o.log_path().display());
    let champions = if hof == 1 { "champion" } else { "champions" };
    outln!(
        "hall of fame: {} ({hof} {champions}; rank them with: {program} tournament {})",
        o.hall_of_fame_dir().display(),
        o.run_dir.display()
    );
    outln!("checkpoint:   {}", o.checkpoint_path().display());
}

/// `train --plot`: the hall-of-fame tournament (the progress plot reads its
/// tournament.json), the plots, then where everything is.
fn plot_run(
    run: &Path,
    origin: Origin,
    hooks: &dyn CliHooks,
    program: &str,
) -> Result<i32, Failure> {
    let champions = train::hall_of_fame(run).map_or(0, |h| h.len());
    let ranked = if champions >= 2 {
        let code = tournament(&TournamentArgs {
            run_dir: run.to_path_buf(),
            json: false,
            seed: 0,
            threads: 0,
        })?;
        if code != 0 {
            return Ok(code);
        }
        true
    } else {
        outln!(
            "tournament: skipped ({champions} hall-of-fame champion; the progress plot needs 2: train for more generations)"
        );
        false
    };
    let code = hooks.plot(run, None)?;
    if code != 0 {
        return Ok(code);
    }
    let hof = run.join(HALL_OF_FAME_DIR);
    outln!();
    outln!("{}", champion_line(&run.join(CHAMPION_FILE), origin));
    outln!("log:          {}", run.join(LOG_FILE).display());
    if ranked {
        outln!(
            "hall of fame: {} (ranked in {})",
            hof.display(),
            run.join("tournament.json").display()
        );
    } else {
        outln!("hall of fame: {}", hof.display());
    }
    outln!("plots:        {}", run.join("plots").display());
    // The replay and the viewer go into the run directory, not the working one.
    let (replay, html) = (run.join("game.json.gz"), run.join("game.html"));
    outln!(
        "watch it:     {program} play {} {} --replay {} && {program} replay {} --html {}",
        run.join(CHAMPION_FILE).display(),
        hof.join(train::hall_of_fame_file(0)).display(),
        replay.display(),
        replay.display(),
        html.display()
    );
    Ok(0)
}
