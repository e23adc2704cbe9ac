//! Playing games: one round of a ranking is one call from a list of
//! (team A, team B, seed) to game results.
//!
//! [`Executor`] is that call; [`LocalExecutor`] runs it on a rayon pool of the
//! configured size; a cluster executor (the Python binding's Ray executor)
//! implements the same trait and plugs in through [`crate::train::train_with`].
//! Every game goes through the simulator's step API (`Match::reset` /
//! `Match::step`), exactly as the Python env drives it.
//!
//! Sides: team A plays home (attacks +x) when the top bit of the game's seed
//! is 0, away otherwise. The seed is derived from the run seed, generation,
//! round and game index, so the sides are as deterministic as the game itself
//! and balanced over many games.

use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sos_soccer::{
    Bot, BotKind, ConfigError, GameResult, Match, MatchConfig, PlayError, StepError, TeamPolicy,
};
use thiserror::Error;

use crate::genome::Genome;
use crate::network::{ShapeError, TeamController};

/// The result of one game, seen from its pair (first, second).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Outcome {
    FirstWins,
    SecondWins,
    Draw,
}

impl Outcome {
    /// From a game's winner (0 = first, 1 = second, None = draw).
    pub fn from_winner(winner: Option<usize>) -> Self {
        match winner {
            Some(0) => Outcome::FirstWins,
            Some(_) => Outcome::SecondWins,
            None => Outcome::Draw,
        }
    }
}

/// A game to play between teams `a` and `b` (indices into the round's team list).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct GameSpec {
    pub a: usize,
    pub b: usize,
    pub seed: u64,
}

impl GameSpec {
    pub fn new(a: usize, b: usize, seed: u64) -> Self {
        Self { a, b, seed }
    }

    /// A plays home when the seed's top bit is 0.
    pub fn a_is_home(&self) -> bool {
        self.seed >> 63 == 0
    }

    /// (home, away) team indices.
    pub fn sides(&self) -> (usize, usize) {
        if self.a_is_home() {
            (self.a, self.b)
        } else {
            (self.b, self.a)
        }
    }

    /// Index of A's side in the game result (0 home, 1 away).
    pub fn side_of_a(&self) -> usize {
        usize::from(!self.a_is_home())
    }

    /// The result seen from (A, B).
    pub fn outcome(&self, result: &GameResult) -> Outcome {
        match result.winner() {
            None => Outcome::Draw,
            Some(side) if side == self.side_of_a() => Outcome::FirstWins,
            Some(_) => Outcome::SecondWins,
        }
    }
}

/// Why a round could not be played.
#[derive(Debug, Error)]
pub enum EvalError {
    #[error("invalid match config: {0}")]
    Config(#[from] ConfigError),
    #[error("a team cannot play: {0}")]
    Shape(#[from] ShapeError),
    #[error("the simulator rejected a step: {0}")]
    Step(#[from] StepError),
    #[error("game {game} names team {team}, but the round has {teams} teams")]
    UnknownTeam {
        game: usize,
        team: usize,
        teams: usize,
    },
    #[error("cannot start {threads} worker threads: {message}")]
    Threads { threads: usize, message: String },
    /// An executor outside this process (a cluster's) failed.
    #[error("the executor failed: {0}")]
    Executor(String),
    /// A stop was requested (Ctrl-C, SIGTERM) before the games were all played.
    #[error("stopped before the games were all played")]
    Stopped,
}

impl From<PlayError> for EvalError {
    fn from(e: PlayError) -> Self {
        match e {
            PlayError::Step(s) => EvalError::Step(s),
            // Genomes and bots never fail to act; a policy error is an executor bug.
            PlayError::Policy { .. } | PlayError::Observer(_) => EvalError::Executor(e.to_string()),
        }
    }
}

/// Plays games: a result (home/away as in [`GameSpec::sides`]) per game, in order.
///
/// A game's team index `t` names `teams[t]` when `t < teams.len()` and the
/// scripted team `bots[t - teams.len()]` otherwise, so opponents from the bot
/// ladder play in the same call as the population.
pub trait Executor: Sync {
    fn play_games(
        &self,
        teams: &[Genome],
        bots: &[BotKind],
        games: &[GameSpec],
    ) -> Result<Vec<GameResult>, EvalError>;

    /// [`Self::play_games`], given up with [`EvalError::Stopped`] once `stop`
    /// is set. This default looks at it once, before the call (an executor
    /// elsewhere cannot be reached in the middle); [`LocalExecutor`] looks
    /// before every game, so a stop ends a round of any size within a game.
    fn play_games_until(
        &self,
        teams: &[Genome],
        bots: &[BotKind],
        games: &[GameSpec],
        stop: &AtomicBool,
    ) -> Result<Vec<GameResult>, EvalError> {
        if stop.load(Ordering::SeqCst) {
            return Err(EvalError::Stopped);
        }
        self.play_games(teams, bots, games)
    }

    /// One round among genomes only.
    fn play_round(
        &self,
        teams: &[Genome],
        games: &[GameSpec],
    ) -> Result<Vec<GameResult>, EvalError> {
        self.play_games(teams, &[], games)
    }
}

/// Checks that every game names a team of the round (genomes, then bots).
pub fn check_games(games: &[GameSpec], teams: usize) -> Result<(), EvalError> {
    for (game, g) in games.iter().enumerate() {
        for team in [g.a, g.b] {
            if team >= teams {
                return Err(EvalError::UnknownTeam { game, team, teams });
            }
        }
    }
    Ok(())
}

/// Plays games in this process on its own rayon pool. Each game is a pure
/// function of (config, genomes, seed), so any thread count gives the same bits.
pub struct LocalExecutor {
    config: MatchConfig,
    pool: rayon::ThreadPool,
    threads: usize,
}

impl LocalExecutor {
    /// `threads` = 0 means one per available core.
    pub fn new(config: MatchConfig, threads: usize) -> Result<Self, EvalError> {
        config.validate()?;
        let threads = if threads == 0 {
            std::thread::available_parallelism().map_or(1, |n| n.get())
        } else {
            threads
        };
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|i| format!("sos-evolve-{i}"))
            .build()
            .map_err(|e| EvalError::Threads {
                threads,
                message: e.to_string(),
            })?;
        Ok(Self {
            config,
            pool,
            threads,
        })
    }

    pub fn threads(&self) -> usize {
        self.threads
    }

    pub fn config(&self) -> &MatchConfig {
        &self.config
    }
}

impl LocalExecutor {
    /// The games, each skipped with [`EvalError::Stopped`] once `stop` is set
    /// (rayon then stops handing out games: the call ends within a game).
    fn play(
        &self,
        teams: &[Genome],
        bots: &[BotKind],
        games: &[GameSpec],
        stop: Option<&AtomicBool>,
    ) -> Result<Vec<GameResult>, EvalError> {
        check_games(games, teams.len() + bots.len())?;
        let config = &self.config;
        self.pool.install(|| {
            games
                .par_iter()
                .map_init(
                    || Player::new(config.clone()),
                    |player, g| {
                        if stop.is_some_and(|s| s.load(Ordering::Relaxed)) {
                            return Err(EvalError::Stopped);
                        }
                        let player = player.as_mut().map_err(|e| EvalError::Config(e.clone()))?;
                        let (home, away) = g.sides();
                        player.play_sides(side(teams, bots, home), side(teams, bots, away), g.seed)
                    },
                )
                .collect()
        })
    }
}

impl Executor for LocalExecutor {
    fn play_games(
        &self,
        teams: &[Genome],
        bots: &[BotKind],
        games: &[GameSpec],
    ) -> Result<Vec<GameResult>, EvalError> {
        self.play(teams, bots, games, None)
    }

    fn play_games_until(
        &self,
        teams: &[Genome],
        bots: &[BotKind],
        games: &[GameSpec],
        stop: &AtomicBool,
    ) -> Result<Vec<GameResult>, EvalError> {
        self.play(teams, bots, games, Some(stop))
    }
}

/// An executor whose every call gives up with [`EvalError::Stopped`] once a
/// stop is requested ([`Executor::play_games_until`]): what the trainer ranks
/// on, so a stop request ends a generation of any size in about a game's time.
pub struct Stoppable<'a> {
    inner: &'a dyn Executor,
    stop: Option<&'a AtomicBool>,
}

impl<'a> Stoppable<'a> {
    /// `inner`, stopped by `stop` (never, without one).
    pub fn new(inner: &'a dyn Executor, stop: Option<&'a AtomicBool>) -> Self {
        Self { inner, stop }
    }
}

impl Executor for Stoppable<'_> {
    fn play_games(
        &self,
        teams: &[Genome],
        bots: &[BotKind],
        games: &[GameSpec],
    ) -> Result<Vec<GameResult>, EvalError> {
        match self.stop {
            Some(stop) => self.inner.play_games_until(teams, bots, games, stop),
            None => self.inner.play_games(teams, bots, games),
        }
    }
}

/// Team `t` of a round of `teams` then `bots`.
fn side<'a>(teams: &'a [Genome], bots: &[BotKind], t: usize) -> Side<'a> {
    match teams.get(t) {
        Some(genome) => Side::Evolved(genome),
        None => Side::Bot(bots[t - teams.len()]),
    }
}

/// One side of a game: an evolved genome or a scripted team.
#[derive(Clone, Copy, Debug)]
pub enum Side<'a> {
    Evolved(&'a Genome),
    Bot(BotKind),
}

/// The games of one round of a generation: pair k plays with the seed of
/// (seed, generation, round, k), so every ranking seeds its games alike.
pub fn round_specs(
    pairs: &[(usize, usize)],
    seed: u64,
    generation: u64,
    round: u64,
) -> Vec<GameSpec> {
    pairs
        .iter()
        .enumerate()
        .map(|(k, &(a, b))| {
            GameSpec::new(
                a,
                b,
                crate::seeds::game_seed(seed, generation, round, k as u64),
            )
        })
        .collect()
}

/// Plays whole games on one reusable match, through the simulator's one game
/// loop ([`sos_soccer::play`]).
pub struct Player {
    game: Match,
}

impl Player {
    pub fn new(config: MatchConfig) -> Result<Self, ConfigError> {
        Ok(Self {
            game: Match::new(config, 0)?,
        })
    }

    /// One game of `home` against `away` from `seed` to the final whistle.
    pub fn play(
        &mut self,
        home: &Genome,
        away: &Genome,
        seed: u64,
    ) -> Result<GameResult, EvalError> {
        self.play_sides(Side::Evolved(home), Side::Evolved(away), seed)
    }

    /// One game between two sides, each a genome or a bot.
    pub fn play_sides(
        &mut self,
        home: Side<'_>,
        away: Side<'_>,
        seed: u64,
    ) -> Result<GameResult, EvalError> {
        let mut home = self.policy(home, 0)?;
        let mut away = self.policy(away, 1)?;
        Ok(sos_soccer::play(
            &mut self.game,
            home.as_mut(),
            away.as_mut(),
            seed,
        )?)
    }

    /// The policy of `side` playing team `team` (0 home, 1 away; the sizes may differ).
    fn policy(&self, side: Side<'_>, team: usize) -> Result<Box<dyn TeamPolicy>, EvalError> {
        let config = self.game.config();
        Ok(match side {
            Side::Evolved(g) => Box::new(g.controller(config.team_sizes()[team])?),
            Side::Bot(kind) => Box::new(Bot::for_team(kind, config, team)),
        })
    }

    /// One game between two controllers, e.g. from Python.
    pub fn play_controllers(
        &mut self,
        home: &mut TeamController,
        away: &mut TeamController,
        seed: u64,
    ) -> Result<GameResult, EvalError> {
        let sizes = self.game.config().team_sizes();
        for (c, p) in [&*home, &*away].into_iter().zip(sizes) {
            if c.players() != p {
                return Err(EvalError::Shape(ShapeError::Players(c.players())));
            }
        }
        Ok(sos_soccer::play(&mut self.game, home, away, seed)?)
    }
}

/// One game with the default-free API: a fresh match of `config`.
pub fn play_game(
    config: &MatchConfig,
    home: &Genome,
    away: &Genome,
    seed: u64,
) -> Result<GameResult, EvalError> {
    Player::new(config.clone())?.play(home, away, seed)
}

/// A game decided by a rule on its spec alone (the home and away fitness),
/// for tests of the rankings without simulating soccer.
#[cfg(test)]
pub(crate) struct ScriptedGame(pub fn(&GameSpec) -> [f64; 2]);

#[cfg(test)]
impl Executor for ScriptedGame {
    fn play_games(
        &self,
        _teams: &[Genome],
        _bots: &[BotKind],
        games: &[GameSpec],
    ) -> Result<Vec<GameResult>, EvalError> {
        Ok(games
            .iter()
            .map(|g| GameResult {
                score: [0, 0],
                fitness: (self.0)(g),
                counts: Default::default(),
                cycles: 0,
            })
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ga::GaConfig;
    use crate::network::Shape;
    use rand::SeedableRng;

    fn teams(n: usize) -> Vec<Genome> {
        let ga = GaConfig::default();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        (0..n)
            .map(|_| ga.random_genome(Shape::new(6).unwrap(), &mut rng))
            .collect()
    }

    #[test]
    fn one_and_two_threads_give_the_same_bits() {
        let t = teams(6);
        let games: Vec<GameSpec> = (0..6)
            .flat_map(|i| (i + 1..6).map(move |j| (i, j)))
            .enumerate()
            .map(|(k, (a, b))| GameSpec::new(a, b, crate::seeds::game_seed(9, 0, 0, k as u64)))
            .collect();
        let one = LocalExecutor::new(MatchConfig::default(), 1).unwrap();
        let two = LocalExecutor::new(MatchConfig::default(), 2).unwrap();
        let r1 = one.play_round(&t, &games).unwrap();
        let r2 = two.play_round(&t, &games).unwrap();
        assert_eq!(r1, r2);
        // And the same as a single game played alone.
        let (h, a) = games[3].sides();
        assert_eq!(
            play_game(&MatchConfig::default(), &t[h], &t[a], games[3].seed).unwrap(),
            r1[3]
        );
    }

    #[test]
    fn a_stop_ends_a_round_between_games_and_an_unset_one_changes_nothing() {
        let t = teams(2);
        // 400 games on one thread take seconds; the stop comes after 50 ms.
        let games: Vec<GameSpec> = (0..400)
            .map(|k| GameSpec::new(0, 1, crate::seeds::game_seed(3, 0, 0, k)))
            .collect();
        let one = LocalExecutor::new(MatchConfig::default(), 1).unwrap();
        let stop = AtomicBool::new(false);
        let result = std::thread::scope(|s| {
            s.spawn(|| {
                std::thread::sleep(std::time::Duration::from_millis(50));
                stop.store(true, Ordering::SeqCst);
            });
            one.play_games_until(&t, &[], &games, &stop)
        });
        assert!(matches!(result, Err(EvalError::Stopped)), "{result:?}");
        // Set before: nothing is played, on any executor.
        let scripted = ScriptedGame(|_| [1.0, 0.0]);
        for executor in [&one as &dyn Executor, &scripted] {
            let stopped = Stoppable::new(executor, Some(&stop));
            assert!(matches!(
                stopped.play_round(&t, &games[..4]),
                Err(EvalError::Stopped)
            ));
        }
        // Unset, or no flag: the same results as the executor itself.
        let unset = AtomicBool::new(false);
        let plain = one.play_round(&t, &games[..4]).unwrap();
        assert_eq!(
            Stoppable::new(&one, Some(&unset))
                .play_round(&t, &games[..4])
                .unwrap(),
            plain
        );
        assert_eq!(
            Stoppable::new(&one, None)
                .play_round(&t, &games[..4])
                .unwrap(),
            plain
        );
    }

    #[test]
    fn sides_follow_the_seed_bit() {
        let g = GameSpec::new(1, 2, 5);
        assert_eq!(g.sides(), (1, 2));
        let g = GameSpec::new(1, 2, 1 << 63);
        assert_eq!(g.sides(), (2, 1));
        assert_eq!(g.side_of_a(), 1);
    }

    #[test]
    fn unknown_team_is_an_error() {
        let t = teams(2);
        let ex = LocalExecutor::new(MatchConfig::default(), 1).unwrap();
        let e = ex.play_round(&t, &[GameSpec::new(0, 5, 1)]).unwrap_err();
        assert!(e.to_string().contains("team 5"), "{e}");
    }
}
