//! The `sos-evolve` command: train, tournament, play, games.
//!
//! [`run_cli`] is the whole command as a function, so the binary and a Python
//! console script (through the binding crate) run exactly the same code.

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Once;

use clap::{Args, Parser, Subcommand};
use serde::Serialize;
use sos_soccer::{GameResult, GuidelineCounts, MatchConfig};

use crate::cost::{grouped, paper_row, GameCounts};
use crate::evaluate::{Executor, GameSpec, LocalExecutor, Player};
use crate::genome::Genome;
use crate::round_robin;
use crate::seeds::{self, stream};
use crate::trainer::{
    self, Progress, Ranking, ResumeOverrides, RunOptions, TrainConfig, TrainError, TrainOutcome,
    MAX_POPULATION,
};

/// `println!` that ignores a closed stdout (`sos-evolve games ... | head`)
/// instead of panicking.
macro_rules! outln {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($t)*);
    }};
}

/// `eprintln!` that ignores a closed stderr.
macro_rules! errln {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($t)*);
    }};
}

#[derive(Parser, Debug)]
#[command(
    name = "sos-evolve",
    version,
    about = "Neuroevolution of sos-soccer teams with the paper's recurrent networks, genetic algorithm and Swiss-system ranking."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Evolve a team: rank every generation, breed the next, keep a hall of fame.
    Train(TrainArgs),
    /// The paper's progress check: a full round robin among a run's hall-of-fame champions, ranked by wins.
    Tournament(TournamentArgs),
    /// One game between two genome files (A home, B away): score, fitness and guideline counts.
    Play(PlayArgs),
    /// Games a run costs with the Swiss system and with a round robin, and the saving.
    Games(GamesArgs),
    /// The Swiss-claim experiment: the same evolution under several rankings and seeds, then ranking accuracy, cross-tournaments and progress curves.
    Experiment(crate::experiment::ExperimentArgs),
    /// Ranking accuracy on a run's saved populations: Swiss and random pairing against the round robin.
    Accuracy(crate::experiment::AccuracyArgs),
    /// Check a replay file (re-simulate it bit for bit) and write the web viewer.
    Replay(ReplayArgs),
    /// Training plots of a run (PNG, matplotlib): run through the pip-installed `sos-evolve`.
    Plot(PlotArgs),
}

#[derive(Args, Debug)]
struct ReplayArgs {
    /// A replay file (from `sos-evolve play --replay` or the Python RecordReplay wrapper).
    file: PathBuf,
    /// Write the self-contained HTML viewer here.
    #[arg(long, value_name = "OUT.html")]
    html: Option<PathBuf>,
}

#[derive(Args, Debug)]
struct PlotArgs {
    /// The run directory.
    run_dir: PathBuf,
    /// Where to write the PNGs (default RUN_DIR/plots).
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(Args, Debug)]
struct TrainArgs {
    /// A TOML config (keys as the flags, with `_`; tables [ga] and [match]); flags override it.
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Genomes per generation.
    #[arg(long, value_parser = clap::value_parser!(u64).range(2..=MAX_POPULATION as u64))]
    population: Option<u64>,
    /// Generations to rank.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    generations: Option<u64>,
    /// Hidden neurons (paper: 4, 6, 8).
    #[arg(long, value_parser = clap::value_parser!(u64).range(0..=64))]
    hidden: Option<u64>,
    /// Ranking of each generation.
    #[arg(long, value_enum)]
    ranking: Option<Ranking>,
    /// The run seed.
    #[arg(long)]
    seed: Option<u64>,
    /// Worker threads (0 = one per core); results do not depend on it.
    #[arg(long, value_parser = clap::value_parser!(u64).range(0..=1024))]
    threads: Option<u64>,
    /// The run directory.
    #[arg(long = "out", visible_alias = "out-dir", value_name = "DIR")]
    out: Option<PathBuf>,
    /// Keep every k-th generation's champion in the hall of fame.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    hall_of_fame_interval: Option<u64>,
    /// Write a checkpoint every k generations.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    checkpoint_interval: Option<u64>,
    /// Continue the run in DIR from its checkpoint (only --generations, --threads and the intervals may change).
    #[arg(long, value_name = "DIR", conflicts_with_all = ["out", "force"])]
    resume: Option<PathBuf>,
    /// Start over in a directory that already holds a run (deletes its log, checkpoint and hall of fame).
    #[arg(long)]
    force: bool,
    /// No progress output.
    #[arg(long, short)]
    quiet: bool,
    /// Stop with a checkpoint after this many generations (for tests of --resume).
    #[arg(long, hide = true)]
    stop_after: Option<u64>,
}

#[derive(Args, Debug)]
struct TournamentArgs {
    /// A run directory (with hall_of_fame/).
    run_dir: PathBuf,
    /// Print the standings as JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// Seed of the games.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Worker threads (0 = one per core).
    #[arg(long, default_value_t = 0)]
    threads: usize,
}

#[derive(Args, Debug)]
struct PlayArgs {
    /// Genome of the home team.
    a: PathBuf,
    /// Genome of the away team.
    b: PathBuf,
    /// Seed of the game (matters with noise or start jitter).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// A JSON MatchConfig (default: the paper's game).
    #[arg(long, value_name = "FILE")]
    match_config: Option<PathBuf>,
    /// Print the result as JSON.
    #[arg(long)]
    json: bool,
    /// Also record the game to this replay file (`.gz` compresses it).
    #[arg(long, value_name = "FILE")]
    replay: Option<PathBuf>,
}

#[derive(Args, Debug)]
struct GamesArgs {
    /// Population size.
    #[arg(long, value_parser = clap::value_parser!(u64).range(2..=MAX_POPULATION as u64))]
    population: u64,
    /// Generations.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    generations: u64,
    /// Print as JSON.
    #[arg(long)]
    json: bool,
}

/// Set by Ctrl-C while `train` runs.
static STOP: AtomicBool = AtomicBool::new(false);
static HANDLER: Once = Once::new();

fn install_ctrlc() {
    HANDLER.call_once(|| {
        let _ = ctrlc::set_handler(|| {
            if STOP.swap(true, Ordering::SeqCst) {
                errln!("\ninterrupted twice: exiting without a new checkpoint");
                std::process::exit(130);
            }
            errln!("\ninterrupted: finishing this generation, then writing a checkpoint (Ctrl-C again to quit now)");
        });
    });
}

/// Runs the command line `args` (program name first). Returns the exit code;
/// never exits the process or panics on bad input.
pub fn run_cli<I, T>(args: I) -> i32
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    run_cli_with(args, None)
}

/// [`run_cli`] with `train` playing its games on `executor`'s executor (the
/// Python binding's Ray executor); the other commands play locally.
pub fn run_cli_with<I, T>(args: I, executor: Option<&trainer::ExecutorFactory>) -> i32
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return e.exit_code();
        }
    };
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| dispatch(cli, executor))) {
        Ok(Ok(code)) => code,
        Ok(Err(message)) => {
            errln!("error: {message}");
            1
        }
        Err(_) => {
            errln!("error: internal error in sos-evolve (a bug: please report it)");
            101
        }
    }
}

fn dispatch(cli: Cli, executor: Option<&trainer::ExecutorFactory>) -> Result<i32, String> {
    match cli.command {
        Command::Train(a) => train(a, executor),
        Command::Tournament(a) => tournament(a),
        Command::Play(a) => play(a),
        Command::Games(a) => games(a),
        Command::Experiment(a) => crate::experiment::experiment_cmd(a),
        Command::Accuracy(a) => crate::experiment::accuracy_cmd(a),
        Command::Replay(a) => replay(a),
        Command::Plot(_) => Err("`sos-evolve plot` draws with matplotlib in Python: run the sos-evolve \
             that `pip install sos-soccer` puts on PATH, or `python -m sos_soccer_env.plots RUN_DIR`"
            .into()),
    }
}

fn replay(a: ReplayArgs) -> Result<i32, String> {
    let replay = sos_soccer::Replay::load(&a.file).map_err(|e| e.to_string())?;
    let report = replay.verify().map_err(|e| e.to_string())?;
    outln!(
        "{}: {} cycles, score {} : {}, {} events; re-simulated bit for bit",
        a.file.display(),
        report.cycles,
        report.score[0],
        report.score[1],
        report.events
    );
    if let Some(out) = &a.html {
        sos_soccer::viewer::write_html(&replay, out).map_err(|e| e.to_string())?;
        outln!("viewer: {}", out.display());
    }
    Ok(0)
}

fn train(a: TrainArgs, executor: Option<&trainer::ExecutorFactory>) -> Result<i32, String> {
    let mut config = match &a.config {
        Some(p) => TrainConfig::from_toml_file(p).map_err(|e| e.to_string())?,
        None => TrainConfig::default(),
    };
    let explicit_config = a.config.is_some();
    if let Some(v) = a.population {
        config.population = v as usize;
    }
    if let Some(v) = a.generations {
        config.generations = v;
    }
    if let Some(v) = a.hidden {
        config.hidden = v as usize;
    }
    if let Some(v) = a.ranking {
        config.ranking = v;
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
    install_ctrlc();
    STOP.store(false, Ordering::SeqCst);
    let options = RunOptions {
        force: a.force,
        stop_after: a.stop_after,
        stop: Some(&STOP),
        progress: if a.quiet {
            Progress::Quiet
        } else {
            Progress::Auto
        },
    };
    let result = match &a.resume {
        Some(dir) => {
            // Everything but these must match the run being continued.
            let fixed = a.population.is_some()
                || a.hidden.is_some()
                || a.ranking.is_some()
                || a.seed.is_some()
                || explicit_config;
            let overrides = ResumeOverrides {
                generations: a.generations,
                threads: a.threads.map(|t| t as usize),
                hall_of_fame_interval: a.hall_of_fame_interval,
                checkpoint_interval: a.checkpoint_interval,
            };
            trainer::resume_with(dir, &overrides, fixed.then_some(&config), options, executor)
        }
        None => trainer::train_with(config, options, executor),
    };
    let outcome = result.map_err(|e| e.to_string())?;
    print_outcome(&outcome);
    Ok(if outcome.stopped && STOP.load(Ordering::SeqCst) {
        130
    } else {
        0
    })
}

fn print_outcome(o: &TrainOutcome) {
    let hof = trainer::hall_of_fame(&o.run_dir).map_or(0, |h| h.len());
    if o.stopped {
        outln!(
            "stopped after generation {} ({} games, {:.1} s); continue with: sos-evolve train --resume {}",
            o.generations_done,
            o.games_total,
            o.wall_s,
            o.run_dir.display()
        );
    } else {
        outln!(
            "trained {} generations ({} games, {:.1} s)",
            o.generations_done,
            o.games_total,
            o.wall_s
        );
    }
    outln!("champion:     {}", o.champion_path().display());
    outln!("log:          {}", o.log_path().display());
    outln!(
        "hall of fame: {} ({hof} champions; rank them with: sos-evolve tournament {})",
        o.hall_of_fame_dir().display(),
        o.run_dir.display()
    );
    outln!("checkpoint:   {}", o.checkpoint_path().display());
}

/// One hall-of-fame champion's tournament record.
#[derive(Serialize)]
struct TournamentRow {
    rank: usize,
    generation: Option<u64>,
    file: String,
    wins: u32,
    draws: u32,
    losses: u32,
    points: u32,
    goals_for: u32,
    goals_against: u32,
}

#[derive(Serialize)]
struct TournamentReport {
    run_dir: String,
    champions: usize,
    games: usize,
    games_per_pair: usize,
    standings: Vec<TournamentRow>,
}

fn tournament(a: TournamentArgs) -> Result<i32, String> {
    let err = |e: TrainError| e.to_string();
    let hof = trainer::hall_of_fame(&a.run_dir).map_err(err)?;
    if hof.len() < 2 {
        return Err(format!(
            "{} has {} hall-of-fame champion(s); a tournament needs at least 2 (train for more generations)",
            a.run_dir.display(),
            hof.len()
        ));
    }
    let config = trainer::run_match_config(&a.run_dir).map_err(err)?;
    let teams: Vec<Genome> = hof.iter().map(|(_, g)| g.clone()).collect();
    let executor = LocalExecutor::new(config, a.threads).map_err(|e| e.to_string())?;
    // Each pair twice, sides swapped: the seed's top bit picks the home team.
    let pairs = round_robin::pairs(teams.len());
    let mut specs = Vec::with_capacity(pairs.len() * 2);
    for (k, &(x, y)) in pairs.iter().enumerate() {
        for leg in 0..2u64 {
            let s = seeds::derive(a.seed, &[stream::TOURNAMENT, k as u64, leg]);
            specs.push(GameSpec::new(x, y, (s >> 1) | (leg << 63)));
        }
    }
    let results = executor
        .play_round(&teams, &specs)
        .map_err(|e| e.to_string())?;
    let games: Vec<(usize, usize)> = specs.iter().map(|s| (s.a, s.b)).collect();
    let outcomes: Vec<_> = specs
        .iter()
        .zip(&results)
        .map(|(s, r)| s.outcome(r))
        .collect();
    let records = round_robin::records(teams.len(), &games, &outcomes);
    let mut goals = vec![(0u32, 0u32); teams.len()];
    for (s, r) in specs.iter().zip(&results) {
        let sa = s.side_of_a();
        goals[s.a].0 += r.score[sa];
        goals[s.a].1 += r.score[1 - sa];
        goals[s.b].0 += r.score[1 - sa];
        goals[s.b].1 += r.score[sa];
    }
    let order = round_robin::order_by_wins(&records);
    let report = TournamentReport {
        run_dir: a.run_dir.display().to_string(),
        champions: teams.len(),
        games: specs.len(),
        games_per_pair: 2,
        standings: order
            .iter()
            .enumerate()
            .map(|(rank, &i)| TournamentRow {
                rank: rank + 1,
                generation: teams[i].provenance.generation,
                file: hof[i]
                    .0
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default(),
                wins: records[i].wins,
                draws: records[i].draws,
                losses: records[i].losses,
                points: records[i].points(),
                goals_for: goals[i].0,
                goals_against: goals[i].1,
            })
            .collect(),
    };
    let json = serde_json::to_string_pretty(&report).expect("a report always serializes");
    let path = a.run_dir.join("tournament.json");
    crate::files::atomic_write(&path, json.as_bytes())
        .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    if a.json {
        outln!("{json}");
        return Ok(0);
    }
    outln!(
        "hall-of-fame tournament of {}: {} champions, {} games (each pair twice, sides swapped)",
        a.run_dir.display(),
        report.champions,
        report.games
    );
    outln!(
        "{:>4}  {:>10}  {:>4}  {:>5}  {:>6}  {:>6}  {:>7}  file",
        "rank",
        "generation",
        "wins",
        "draws",
        "losses",
        "points",
        "goals"
    );
    for r in &report.standings {
        outln!(
            "{:>4}  {:>10}  {:>4}  {:>5}  {:>6}  {:>6}  {:>7}  {}",
            r.rank,
            r.generation.map_or("-".into(), |g| g.to_string()),
            r.wins,
            r.draws,
            r.losses,
            r.points,
            format!("{}:{}", r.goals_for, r.goals_against),
            r.file
        );
    }
    outln!("(also written to {})", path.display());
    Ok(0)
}

#[derive(Serialize)]
struct PlayReport<'a> {
    home: String,
    away: String,
    seed: u64,
    winner: Option<&'static str>,
    result: &'a GameResult,
}

fn load_match_config(path: &Path) -> Result<MatchConfig, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read match config {}: {e}", path.display()))?;
    MatchConfig::from_json(&text).map_err(|e| format!("{}: {e}", path.display()))
}

fn play(a: PlayArgs) -> Result<i32, String> {
    let home = Genome::load(&a.a).map_err(|e| e.to_string())?;
    let away = Genome::load(&a.b).map_err(|e| e.to_string())?;
    let config = match &a.match_config {
        Some(p) => load_match_config(p)?,
        None => MatchConfig::default(),
    };
    if config.normalize {
        return Err("match config `normalize` = true: the paper's networks play in raw units (set it to false)".into());
    }
    let r = match &a.replay {
        None => {
            let mut player = Player::new(config).map_err(|e| e.to_string())?;
            player
                .play(&home, &away, a.seed)
                .map_err(|e| e.to_string())?
        }
        Some(path) => {
            // The same game, recorded: the two controllers act on each cycle's observations.
            let p = config.players_per_team;
            let mut h = home.controller(p).map_err(|e| e.to_string())?;
            let mut w = away.controller(p).map_err(|e| e.to_string())?;
            let (split_obs, split_act) = (p * sos_soccer::OBS_SIZE, p * sos_soccer::ACTION_SIZE);
            let mut replay = sos_soccer::Replay::play(config, a.seed, |game, actions| {
                let obs = game.observations();
                let (act_home, act_away) = actions.split_at_mut(split_act);
                h.act(&obs[..split_obs], act_home);
                w.act(&obs[split_obs..], act_away);
            })
            .map_err(|e| e.to_string())?;
            // set_meta: the labels are covered by the replay's hash.
            for (side, file) in [("home", &a.a), ("away", &a.b)] {
                replay
                    .set_meta(side, &file.display().to_string())
                    .map_err(|e| e.to_string())?;
            }
            replay.save(path).map_err(|e| e.to_string())?;
            errln!("replay: {}", path.display());
            replay.result
        }
    };
    let winner = r.winner().map(|w| if w == 0 { "home" } else { "away" });
    if a.json {
        let report = PlayReport {
            home: a.a.display().to_string(),
            away: a.b.display().to_string(),
            seed: a.seed,
            winner,
            result: &r,
        };
        outln!(
            "{}",
            serde_json::to_string_pretty(&report).expect("a result always serializes")
        );
        return Ok(0);
    }
    outln!(
        "home {}  vs  away {}  (seed {}, {} cycles)",
        a.a.display(),
        a.b.display(),
        a.seed,
        r.cycles
    );
    outln!("score             {:>12} : {:<12}", r.score[0], r.score[1]);
    outln!(
        "fitness           {:>12} : {:<12}",
        r.fitness[0],
        r.fitness[1]
    );
    type Row = (&'static str, fn(&GuidelineCounts) -> u32);
    let rows: [Row; 7] = [
        ("coverage", |c| c.coverage),
        ("near ball", |c| c.near_ball),
        ("kicks", |c| c.kicks),
        ("counted kicks", |c| c.counted_kicks),
        ("out kicks", |c| c.out_kicks),
        ("ball to goal", |c| c.ball_towards_goal),
        ("goals", |c| c.goals),
    ];
    for (name, f) in rows {
        outln!(
            "{name:<17} {:>12} : {:<12}",
            f(&r.counts[0]),
            f(&r.counts[1])
        );
    }
    outln!(
        "winner: {}",
        match r.winner() {
            Some(0) => format!("home ({})", a.a.display()),
            Some(_) => format!("away ({})", a.b.display()),
            None => "draw (equal fitness)".into(),
        }
    );
    Ok(0)
}

fn games(a: GamesArgs) -> Result<i32, String> {
    let c = GameCounts::new(a.population as usize, a.generations);
    let paper = paper_row(c.population, c.generations);
    if a.json {
        #[derive(Serialize)]
        struct Out {
            #[serde(flatten)]
            counts: GameCounts,
            saving_percent: f64,
            paper_table_2: Option<crate::cost::PaperRow>,
        }
        let out = Out {
            counts: c,
            saving_percent: (c.saving * 1000.0).round() / 10.0,
            paper_table_2: paper,
        };
        outln!(
            "{}",
            serde_json::to_string_pretty(&out).expect("counts always serialize")
        );
        return Ok(0);
    }
    outln!(
        "population {}, {} generations",
        c.population,
        grouped(c.generations)
    );
    outln!(
        "Swiss system: {} rounds x {} games = {} games a generation, {} games in all",
        c.swiss_rounds,
        c.population / 2,
        c.swiss_per_generation,
        grouped(c.swiss_total)
    );
    outln!(
        "round robin:  {} games a generation, {} games in all",
        c.round_robin_per_generation,
        grouped(c.round_robin_total)
    );
    outln!(
        "saving: {:.0}% fewer games ({:.2}% = 1 - {} / {})",
        c.saving * 100.0,
        c.saving * 100.0,
        grouped(c.swiss_total),
        grouped(c.round_robin_total)
    );
    if let Some(p) = paper {
        let note = if (c.saving * 100.0).round() as u32 == p.acceleration_percent {
            "the same figure, rounded"
        } else {
            "the paper truncates where these figures round"
        };
        outln!(
            "paper, Table 2: {} games, acceleration rate {}% ({note})",
            grouped(p.games),
            p.acceleration_percent
        );
    }
    Ok(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(args: &[&str]) -> i32 {
        run_cli(std::iter::once("sos-evolve").chain(args.iter().copied()))
    }

    #[test]
    fn bad_input_gives_a_nonzero_code_not_a_panic() {
        assert_eq!(
            run(&["games", "--population", "1", "--generations", "5"]),
            2
        );
        assert_eq!(run(&["train", "--ranking", "knockout"]), 2);
        assert_eq!(run(&["train", "--hidden", "65"]), 2);
        assert_eq!(run(&["frobnicate"]), 2);
        assert_eq!(
            run(&["play", "/nonexistent/a.json", "/nonexistent/b.json"]),
            1
        );
        assert_eq!(run(&["tournament", "/nonexistent/run"]), 1);
        assert_eq!(run(&["train", "--config", "/nonexistent/c.toml"]), 1);
        assert_eq!(run(&["train", "--resume", "/nonexistent/run"]), 1);
        assert_eq!(run(&["--help"]), 0);
    }

    #[test]
    fn games_prints_table_2() {
        assert_eq!(
            run(&["games", "--population", "20", "--generations", "5000"]),
            0
        );
        assert_eq!(
            run(&[
                "games",
                "--population",
                "50",
                "--generations",
                "2000",
                "--json"
            ]),
            0
        );
    }

    #[test]
    fn train_tournament_and_play_end_to_end() {
        let dir = std::env::temp_dir().join(format!("sos-cli-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let cfg = dir.with_extension("toml");
        std::fs::write(
            &cfg,
            "population = 6\ngenerations = 4\nhidden = 1\nhall_of_fame_interval = 1\n[match]\nmax_cycles = 40\nplayers_per_team = 3\n",
        )
        .unwrap();
        let d = dir.to_str().unwrap();
        let c = cfg.to_str().unwrap();
        assert_eq!(
            run(&[
                "train",
                "--config",
                c,
                "--out",
                d,
                "--quiet",
                "--threads",
                "2"
            ]),
            0
        );
        // A second start in the same directory is refused.
        assert_eq!(run(&["train", "--config", c, "--out", d, "--quiet"]), 1);
        assert_eq!(
            run(&["train", "--resume", d, "--generations", "5", "--quiet"]),
            0
        );
        assert_eq!(run(&["train", "--resume", d, "--seed", "9", "--quiet"]), 1);
        assert_eq!(run(&["tournament", d]), 0);
        assert_eq!(run(&["tournament", d, "--json"]), 0);
        let t: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("tournament.json")).unwrap())
                .unwrap();
        assert_eq!(t["champions"], 5);
        assert_eq!(t["games"], 20);
        let champ = dir.join("champion.json");
        let first = dir.join("hall_of_fame").join("gen-000000.json");
        // `play` uses the paper's default game; the genomes play any team size.
        assert_eq!(
            run(&[
                "play",
                champ.to_str().unwrap(),
                first.to_str().unwrap(),
                "--seed",
                "3"
            ]),
            0
        );
        // A damaged genome file is a clear error.
        std::fs::write(
            dir.join("bad.json"),
            "{\"format\": \"sos-evolve-genome\", \"version\": 1",
        )
        .unwrap();
        assert_eq!(
            run(&[
                "play",
                dir.join("bad.json").to_str().unwrap(),
                first.to_str().unwrap()
            ]),
            1
        );
        std::fs::remove_dir_all(&dir).unwrap();
        std::fs::remove_file(&cfg).unwrap();
    }
}
