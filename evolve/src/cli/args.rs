//! The command line of `sos-evolve`, declared once: every subcommand and
//! flag, with the checks of its numbers. The pip-installed script and the
//! binary parse with this same definition, so `--help` is the same in both.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

use crate::ranking::Ranking;
use crate::strategy::StrategyKind;
use crate::train::MAX_POPULATION;

/// Most worker threads a command accepts.
pub const MAX_THREADS: u64 = 1024;

#[derive(Parser, Debug)]
#[command(
    name = "sos-evolve",
    version,
    about = "Neuroevolution of sos-soccer teams with the paper's recurrent networks, genetic algorithm and Swiss-system ranking."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Evolve a team: rank every generation, breed the next, keep a hall of fame.
    ///
    /// Flags override the --config file; the defaults shown apply where neither sets a value.
    /// Ctrl-C or SIGTERM stops the games within seconds, checkpoints the last complete generation
    /// and exits with 130 or 143 (a second one quits at once); continue with --resume.
    Train(Box<TrainArgs>),
    /// The paper's progress check: a full round robin among a run's hall-of-fame champions, ranked by wins.
    Tournament(TournamentArgs),
    /// One game between two genome files (A home, B away): score, fitness and guideline counts.
    Play(PlayArgs),
    /// Games a run costs with the Swiss system and with a round robin, and the saving.
    Games(GamesArgs),
    /// The Swiss-claim experiment: the same evolution under several rankings and seeds, then ranking accuracy, cross-tournaments and progress curves.
    Experiment(ExperimentArgs),
    /// Ranking accuracy on a run's saved populations: Swiss and random pairing against the round robin.
    Accuracy(AccuracyArgs),
    /// Check a replay file (re-simulate it bit for bit) and write the web viewer.
    Replay(ReplayArgs),
    /// Training plots of a run (PNG): the hall-of-fame progress, the champion's guideline counts, the games a generation costs.
    ///
    /// Writes tournament.png (from RUN_DIR/tournament.json, written by `sos-evolve tournament RUN_DIR`), guidelines.png (from RUN_DIR/log.jsonl) and games.png.
    /// Drawn with matplotlib by the Python package: pip install '.[plots]' in the sos-soccer checkout.
    Plot(PlotArgs),
}

/// Where `train` plays its games.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ExecutorKind {
    /// The cores of this machine.
    Local,
    /// A Ray cluster (the pip-installed sos-evolve, with pip install '.[ray]' in the sos-soccer checkout).
    Ray,
}

/// A starting point for `train`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Preset {
    /// The paper's method: a closed population, the noiseless game (the defaults).
    Paper,
    /// A team that beats chase: ranked by 4 games a generation against chase, the minimal start, noise and 1 m jitter.
    Chase,
    /// The chase preset with games against still too, bred on 4 islands of 20 (mutation sigma 1), the worse two islands replaced by the best every 100 generations: a team that scores against still and beats chase on more seeds (6 of 10 fresh seeds measured).
    Islands,
    /// The islands preset ranked by each candidate's weakest matchup, for 2 400 generations, starting again from a fresh population when no island has beaten both bots by a goal a game at a judging within 400 generations of its start (or is within half a goal of even at 200); then a playoff of the hall of fame, 80 games against each bot, picks champion.json (10 of 10 fresh seeds beat chase measured).
    Restarts,
    /// The restarts preset for 3 000 generations with positional on the ladder: it joins chase and still once an island beats both by a goal a game; the best champion the judgings saw is kept (--keep-best), and the playoff plays positional too (3 of 3 fresh seeds beat positional measured).
    Strong,
}

#[derive(Args, Debug)]
pub struct TrainArgs {
    /// A TOML config (keys as the flags, with `_`; tables [ga], [cmaes], [openai_es], [match], [opponents], [benchmark] and [curriculum]); flags override it.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Start from a preset (the config file and the flags override it): `paper`, the paper's closed population in its noiseless game (the defaults); `chase`, 3 000 generations ranked by games against the chase bot alone (no Swiss games), from the minimal network (zero weights, mutation rate 0.01), in the noisy game with 1 m start jitter: a team that learns to beat chase on some seeds; `islands`, 800 generations of 4 games against chase and 4 against still a candidate, bred on 4 islands of 20 with mutation sigma 1, every 100 generations the worse two islands replaced by copies of the best (judged by 10 games against each bot): a team that scores against still and beats chase on more seeds than `chase` (6 of 10 fresh seeds measured); `restarts`, `islands` ranked by the weakest matchup for 2 400 generations, started again from a fresh population when no island has beaten both bots by a goal a game (judged by 10 games against each) within 400 generations of its start, or earlier when none is within half a goal of even 200 generations in, then champion.json picked from the hall of fame by a playoff of 80 games against each bot (10 of 10 fresh seeds beat chase measured); `strong`, `restarts` for 3 000 generations with `positional` joining the opponents once an island beats chase and still by a goal a game, and the best champion the judgings saw kept; its playoff plays positional too (3 of 3 fresh seeds beat positional measured).
    #[arg(long, value_enum)]
    pub preset: Option<Preset>,
    /// Train on an academy scenario (docs/academy.md): its game (team sizes, field, start, length, early ends) and its opponent bot, every candidate on the learner's side, ranked by those games alone (no Swiss games); the other flags override it. One of penalty-empty-goal, empty-goal, run-to-score, 1v1-keeper, 3v1-keeper, counterattack, 5v5-half, full-game.
    #[arg(long, value_name = "NAME")]
    pub scenario: Option<String>,
    /// Academy scenarios to play before the run's own game, comma-separated, easiest first (docs/academy.md): each against its bot, on the learner's side, with the run's noise; the run moves on once the generation's champion succeeds (leads on goals at the end) in --curriculum-success of --curriculum-games check games; a restart starts again at the first (TOML `curriculum.scenarios`) [default: none].
    #[arg(long, value_delimiter = ',', value_name = "NAMES")]
    pub curriculum: Option<Vec<String>>,
    /// The share of the check's games, in (0, 1], that moves the curriculum on (TOML `curriculum.success`) [default: 0.8].
    #[arg(long, allow_negative_numbers = true, value_name = "SHARE")]
    pub curriculum_success: Option<f64>,
    /// Games of the curriculum's check after each generation of a stage (TOML `curriculum.games`) [default: 20].
    #[arg(long, allow_negative_numbers = true, value_parser = int_in(1, crate::train::curriculum::MAX_CHECK_GAMES as u64))]
    pub curriculum_games: Option<u64>,
    /// Generations a stage of the curriculum may take: after that many the run moves on without passing it (TOML `curriculum.patience`; 0: no limit) [default: 0].
    #[arg(long, allow_negative_numbers = true, value_name = "GENERATIONS", value_parser = any_u64())]
    pub curriculum_patience: Option<u64>,
    /// Opponents every candidate also plays each generation, comma-separated: bot names (still, random, chase, passing, positional), `hall-of-fame:K` (K past champions drawn each generation), genome files; `none` for the paper's closed population.
    #[arg(long, value_delimiter = ',', value_name = "LIST")]
    pub opponents: Option<Vec<String>>,
    /// Bots that join the opponents one at a time, comma-separated, once an island's best beats every opponent of the time by --ladder-margin goals a game at a judging (TOML `opponents.ladder`; needs the GA and --recolonize-interval) [default: none].
    #[arg(long, value_delimiter = ',', value_name = "BOTS")]
    pub ladder: Option<Vec<String>>,
    /// The weakest-matchup score (goals a game) an island's best must reach at a judging to climb the ladder's next rung (TOML `opponents.ladder_margin`) [default: 1].
    #[arg(long, allow_negative_numbers = true, value_name = "GOALS")]
    pub ladder_margin: Option<f64>,
    /// Games against each opponent per candidate and generation, sides alternating [default: 2].
    #[arg(long, allow_negative_numbers = true, value_parser = int_in(1, 64))]
    pub opponent_games: Option<u64>,
    /// How a candidate's opponent games make its score (TOML `opponents.score`): `mean`, the mean fitness margin in goals over all of them; `worst`, its mean margin against the opponent it does worst against; `mixed`, the islands alternate (even islands `mean`, odd `worst`) and the judging goes by `worst` [default: mean].
    #[arg(long, value_enum, value_name = "RULE")]
    pub opponent_score: Option<crate::opponents::ScoreRule>,
    /// Weight of the Swiss place in the combined order, 0..=1 (1: Swiss alone) [default: 0.5].
    #[arg(long, allow_negative_numbers = true, value_name = "W")]
    pub swiss_weight: Option<f64>,
    /// Benchmark the champion against the bot ladder every k generations (0: never) [default: 10].
    #[arg(long, allow_negative_numbers = true, value_parser = any_u64())]
    pub benchmark_interval: Option<u64>,
    /// Genomes per generation [default: 20].
    #[arg(long, allow_negative_numbers = true, value_parser = int_in(2, MAX_POPULATION as u64))]
    pub population: Option<u64>,
    /// Generations to rank [default: 100].
    #[arg(long, allow_negative_numbers = true, value_parser = at_least(1))]
    pub generations: Option<u64>,
    /// Hidden neurons (paper: 4, 6, 8) [default: 6].
    #[arg(long, allow_negative_numbers = true, value_parser = int_in(0, 64))]
    pub hidden: Option<u64>,
    /// Islands the population is bred in (TOML `ga.islands`; a divisor of the population leaving 4 or more an island) [default: 1].
    #[arg(long, allow_negative_numbers = true, value_parser = int_in(1, 1024))]
    pub islands: Option<u64>,
    /// Every k generations each island's best plays the opponents and the worse half of the islands are replaced by copies of the best (TOML `ga.recolonize_interval`; 0: never; needs --islands 2 or more and opponents) [default: 0].
    #[arg(long, allow_negative_numbers = true, value_parser = any_u64())]
    pub recolonize_interval: Option<u64>,
    /// Start again from a fresh population at the first judging k or more generations after the run's (re)start when no island's best has beaten every opponent by --restart-margin goals a game (its weakest-matchup score) at a judging since (TOML `ga.restart_after`; 0: never; needs the GA and --recolonize-interval) [default: 0].
    #[arg(long, allow_negative_numbers = true, value_parser = any_u64())]
    pub restart_after: Option<u64>,
    /// The weakest-matchup score (goals a game, against the opponent it does worst against) an island's best must reach at a judging to keep its start from a restart (TOML `ga.restart_margin`) [default: 1].
    #[arg(long, allow_negative_numbers = true, value_name = "GOALS")]
    pub restart_margin: Option<f64>,
    /// From half of --restart-after generations into a start, restart it at a judging where no island's best reaches this weakest-matchup score (goals a game) (TOML `ga.restart_early_margin`; no effect with --restart-after 0) [default: none].
    #[arg(long, allow_negative_numbers = true, value_name = "GOALS")]
    pub restart_early_margin: Option<f64>,
    /// Write as champion.json the best team the judgings have seen, not the last generation's: the kept champion plays every judging's games beside the islands' bests and the best of them replaces it when it scores higher (TOML `ga.keep_best`; `--keep-best false` turns a preset's off; needs --recolonize-interval) [default: false].
    #[arg(long, value_name = "BOOL", num_args = 0..=1, default_missing_value = "true")]
    pub keep_best: Option<bool>,
    /// Standard deviation of the Gaussian added to a mutated weight (TOML `ga.mutation_sigma`) [default: 0.3].
    #[arg(long, allow_negative_numbers = true, value_name = "SIGMA")]
    pub mutation_sigma: Option<f64>,
    /// Ranking of each generation [default: swiss].
    #[arg(long, value_enum)]
    pub ranking: Option<Ranking>,
    /// What makes the next generation from the ranked one: `ga`, the paper's genetic algorithm; `cmaes`, CMA-ES (settings in the config's [cmaes] table; Hansen's population for the default network is 20); `openai-es`, OpenAI-ES with antithetic samples, centered ranks and Adam ([openai_es]; an even population) [default: ga].
    #[arg(long, value_enum)]
    pub strategy: Option<StrategyKind>,
    /// The run seed [default: 1].
    #[arg(long, allow_negative_numbers = true, value_parser = any_u64())]
    pub seed: Option<u64>,
    /// Worker threads (0 = one per core); results do not depend on it [default: 0].
    #[arg(long, allow_negative_numbers = true, value_parser = threads())]
    pub threads: Option<u64>,
    /// The run directory [default: runs/default].
    #[arg(long = "out", visible_alias = "out-dir", value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Keep every k-th generation's champion in the hall of fame [default: 10].
    #[arg(long, allow_negative_numbers = true, value_parser = at_least(1))]
    pub hall_of_fame_interval: Option<u64>,
    /// Write a checkpoint every k generations [default: 10].
    #[arg(long, allow_negative_numbers = true, value_parser = at_least(1))]
    pub checkpoint_interval: Option<u64>,
    /// Once the last generation is ranked, play the hall of fame and the champion N games against each opponent the run was set to beat (its bots, every ladder rung, its genome files) and write the best by the judging's rule as champion.json; every candidate's games go into playoff.json (TOML `playoff_games`; an even number; 0 = no playoff; changes no generation) [default: 0].
    #[arg(long, value_name = "N", allow_negative_numbers = true, value_parser = int_in(0, crate::train::config::MAX_PLAYOFF_GAMES as u64))]
    pub playoff_games: Option<u64>,
    /// Continue the run in DIR from its checkpoint (only --generations, --threads, the intervals and --playoff-games may change).
    #[arg(long, value_name = "DIR", conflicts_with_all = ["out", "force"])]
    pub resume: Option<PathBuf>,
    /// Start over in a directory that already holds a run (deletes its log, checkpoint and hall of fame).
    #[arg(long)]
    pub force: bool,
    /// No progress output.
    #[arg(long, short)]
    pub quiet: bool,
    /// At the end, rank the hall of fame (`sos-evolve tournament`) and draw the plots (`sos-evolve plot`).
    #[arg(long)]
    pub plot: bool,
    /// Where the games are played; every executor gives the same results.
    #[arg(long, value_enum, default_value_t = ExecutorKind::Local)]
    pub executor: ExecutorKind,
    /// The Ray cluster: auto, HOST:PORT or ray://HOST:PORT (default: RAY_ADDRESS, else a new local Ray). Needs --executor ray.
    #[arg(long, value_name = "ADDR")]
    pub address: Option<String>,
    /// Games in one Ray task (default: about 2 tasks per cluster CPU, at least 16). Needs --executor ray.
    #[arg(long, value_name = "N", allow_negative_numbers = true, value_parser = at_least(1))]
    pub games_per_task: Option<u64>,
    /// Stop with a checkpoint after the first generation at which the run's wall time, over all its sittings (log.jsonl's wall_s), reaches SECONDS; resume with the same flag to go on to the same total.
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true, value_parser = seconds)]
    pub time_budget: Option<f64>,
    /// Stop with a checkpoint after this many generations (for tests of --resume).
    #[arg(long, hide = true, allow_negative_numbers = true, value_parser = any_u64())]
    pub stop_after: Option<u64>,
}

#[derive(Args, Debug)]
pub struct TournamentArgs {
    /// A run directory (with hall_of_fame/).
    pub run_dir: PathBuf,
    /// Print the standings as JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Seed of the games.
    #[arg(long, default_value_t = 0, allow_negative_numbers = true, value_parser = any_u64())]
    pub seed: u64,
    /// Worker threads (0 = one per core).
    #[arg(long, default_value_t = 0, allow_negative_numbers = true, value_parser = threads())]
    pub threads: u64,
}

#[derive(Args, Debug)]
pub struct PlayArgs {
    /// Genome of the home team.
    pub a: PathBuf,
    /// Genome of the away team.
    pub b: PathBuf,
    /// Seed of the game (matters with noise or start jitter).
    #[arg(long, default_value_t = 0, allow_negative_numbers = true, value_parser = any_u64())]
    pub seed: u64,
    /// A JSON MatchConfig (default: the paper's game).
    #[arg(long, value_name = "FILE")]
    pub match_config: Option<PathBuf>,
    /// Print the result as JSON.
    #[arg(long)]
    pub json: bool,
    /// Also record the game to this replay file (`.gz` compresses it).
    #[arg(long, value_name = "FILE")]
    pub replay: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct GamesArgs {
    /// Population size.
    #[arg(long, allow_negative_numbers = true, value_parser = int_in(2, MAX_POPULATION as u64))]
    pub population: u64,
    /// Generations.
    #[arg(long, allow_negative_numbers = true, value_parser = at_least(1))]
    pub generations: u64,
    /// Opponents outside the population each candidate plays every generation.
    #[arg(long, default_value_t = 0, allow_negative_numbers = true, value_parser = int_in(0, 192))]
    pub opponents: u64,
    /// Games against each of them per candidate and generation.
    #[arg(long, default_value_t = 2, allow_negative_numbers = true, value_parser = int_in(1, 64))]
    pub opponent_games: u64,
    /// With opponents, 0 ranks by them alone and plays no Swiss games (as `train`).
    #[arg(
        long,
        default_value_t = 0.5,
        allow_negative_numbers = true,
        value_name = "W"
    )]
    pub swiss_weight: f64,
    /// Print as JSON.
    #[arg(long)]
    pub json: bool,
}

/// `sos-evolve experiment CONFIG.toml`.
#[derive(Args, Debug)]
pub struct ExperimentArgs {
    /// The experiment config (TOML; see the `study` module docs).
    pub config: PathBuf,
    /// Override the config's out_dir.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Worker threads (0 = one per core); results do not depend on it.
    #[arg(long, allow_negative_numbers = true, value_parser = threads())]
    pub threads: Option<u64>,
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
#[derive(Args, Debug)]
pub struct AccuracyArgs {
    /// A run directory (its populations/ snapshots and checkpoint.json are measured).
    pub run_dir: PathBuf,
    /// Only these generations (comma-separated).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true, value_parser = any_u64())]
    pub generations: Option<Vec<u64>>,
    /// Tournament seeds per population.
    #[arg(long, default_value_t = 5, allow_negative_numbers = true, value_parser = at_least(1))]
    pub trials: u64,
    /// Round robins pooled into the reference ranking (more = a less noisy reference).
    #[arg(long, default_value_t = 1, allow_negative_numbers = true, value_parser = at_least(1))]
    pub reference_round_robins: u64,
    /// Worker threads (0 = one per core).
    #[arg(long, default_value_t = 0, allow_negative_numbers = true, value_parser = threads())]
    pub threads: u64,
    /// Print the results as JSON.
    #[arg(long)]
    pub json: bool,
}

#[derive(Args, Debug)]
pub struct ReplayArgs {
    /// A replay file (from `sos-evolve play --replay` or the Python RecordReplay wrapper).
    pub file: PathBuf,
    /// Write the self-contained HTML viewer here.
    #[arg(long, value_name = "OUT.html")]
    pub html: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct PlotArgs {
    /// The run directory (of `sos-evolve train`).
    pub run_dir: PathBuf,
    /// Where to write the PNGs [default: RUN_DIR/plots].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// A value parser of integers in `min..=max` whose error says what is
/// allowed (`-5`, `1.5`, `abc` and `0` alike), named by `allowed`.
fn integer(
    min: u64,
    max: u64,
    allowed: String,
) -> impl Fn(&str) -> Result<u64, String> + Clone + Send + Sync + 'static {
    move |text: &str| {
        text.trim()
            .parse::<i128>()
            .ok()
            .filter(|&v| (i128::from(min)..=i128::from(max)).contains(&v))
            .map(|v| v as u64)
            .ok_or_else(|| format!("expected {allowed}"))
    }
}

/// A positive, finite number of seconds.
fn seconds(text: &str) -> Result<f64, String> {
    text.trim()
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite() && *v > 0.0)
        .ok_or_else(|| "expected a number of seconds > 0".to_string())
}

/// An integer >= `min`.
fn at_least(min: u64) -> impl Fn(&str) -> Result<u64, String> + Clone + Send + Sync + 'static {
    integer(min, u64::MAX, format!("an integer >= {min}"))
}

/// An integer in `min..=max`.
fn int_in(
    min: u64,
    max: u64,
) -> impl Fn(&str) -> Result<u64, String> + Clone + Send + Sync + 'static {
    integer(min, max, format!("an integer in {min}..={max}"))
}

/// Any 64-bit unsigned integer (a seed).
fn any_u64() -> impl Fn(&str) -> Result<u64, String> + Clone + Send + Sync + 'static {
    integer(0, u64::MAX, format!("an integer in 0..={}", u64::MAX))
}

/// A thread count: 0 (one per core) or 1..=MAX_THREADS.
fn threads() -> impl Fn(&str) -> Result<u64, String> + Clone + Send + Sync + 'static {
    integer(
        0,
        MAX_THREADS,
        format!("0 (one per core) or an integer in 1..={MAX_THREADS}"),
    )
}
