//! The interface every ranking implements, and the points they all count.

use sos_soccer::GameResult;

use crate::evaluate::{EvalError, Executor, GameSpec, Outcome};
use crate::genome::Genome;

/// Points for a win, a draw and a loss (a bye counts as a win).
pub const WIN: u32 = 2;
pub const DRAW: u32 = 1;
pub const LOSS: u32 = 0;

/// Games played, each with its result (home/away per [`GameSpec::sides`]).
pub type PlayedGames = Vec<(GameSpec, GameResult)>;

/// A ranked generation.
#[derive(Clone, Debug)]
pub struct RankedGeneration {
    /// Population indices, best first.
    pub order: Vec<usize>,
    /// Every game played, with its result.
    pub games: PlayedGames,
    /// Each player's score key, higher is better, compared lexicographically:
    /// what `order` sorts by before generation order breaks the remaining ties
    /// (Swiss: points, Buchholz, extended Buchholz; round robin: points,
    /// wins, 0; random pairing: points, 0, 0).
    pub keys: Vec<[i64; 3]>,
}

impl RankedGeneration {
    /// A generation before any game: generation order, no games, no points.
    pub fn unplayed(n: usize) -> Self {
        Self {
            order: (0..n).collect(),
            games: Vec::new(),
            keys: vec![[0; 3]; n],
        }
    }
}

/// A way to rank a generation from games.
pub trait RankingMethod: Sync {
    /// Games it plays to rank a population of n.
    fn games(&self, n: usize) -> usize;

    /// Ranks one generation, playing its games on `executor`. Game seeds come
    /// from (run seed, generation, round, game) alone, so a ranking is a pure
    /// function of the population and these numbers.
    fn rank(
        &self,
        executor: &dyn Executor,
        population: &[Genome],
        run_seed: u64,
        generation: u64,
    ) -> Result<RankedGeneration, EvalError>;
}

/// Plays one round on `executor`: each game's outcome for its pair (a, b),
/// and the games with their results.
pub fn play_round(
    executor: &dyn Executor,
    population: &[Genome],
    specs: Vec<GameSpec>,
) -> Result<(Vec<Outcome>, PlayedGames), EvalError> {
    let results = executor.play_round(population, &specs)?;
    let outcomes = specs
        .iter()
        .zip(&results)
        .map(|(s, r)| s.outcome(r))
        .collect();
    Ok((outcomes, specs.into_iter().zip(results).collect()))
}
