//! The interface every ranking implements, and the points they all count.

use sos_soccer::GameResult;

use super::pairing::Pairing;
use crate::evaluate::{round_specs, EvalError, Executor, GameSpec, Outcome};
use crate::genome::Genome;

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

    /// The ranking after each round of the tournament `rank` plays, for the
    /// rankings played in rounds whose pairings depend only on earlier rounds
    /// (Swiss, random pairing, TrueSkill): element r is the ranking a
    /// tournament cut after r + 1 rounds gives, with that round's games. The
    /// last element is `rank`'s ranking. Others return `rank` alone.
    fn rank_each_round(
        &self,
        executor: &dyn Executor,
        population: &[Genome],
        run_seed: u64,
        generation: u64,
    ) -> Result<Vec<RankedGeneration>, EvalError> {
        Ok(vec![self.rank(executor, population, run_seed, generation)?])
    }
}

/// A tournament played in rounds, each paired from the results so far.
pub trait RoundTournament {
    fn rounds(&self) -> usize;
    fn pair_next_round(&self) -> Pairing;
    fn record(&mut self, pairing: &Pairing, outcomes: &[Outcome]);
    /// The standings so far: the order (best first) and each player's score key.
    fn standings_and_keys(&self) -> (Vec<usize>, Vec<[i64; 3]>);
}

/// A ranking played in rounds at the Swiss game count: it names its
/// tournament, and [`RankingMethod`] follows (`rank` plays every round,
/// `rank_each_round` keeps the ranking after each).
pub trait RoundRanking: Sync {
    /// A fresh tournament of n players for this generation.
    fn tournament(&self, n: usize, run_seed: u64, generation: u64) -> Box<dyn RoundTournament>;
}

impl<R: RoundRanking> RankingMethod for R {
    fn games(&self, n: usize) -> usize {
        super::pairing::games(n)
    }

    fn rank(
        &self,
        executor: &dyn Executor,
        population: &[Genome],
        run_seed: u64,
        generation: u64,
    ) -> Result<RankedGeneration, EvalError> {
        let mut t = self.tournament(population.len(), run_seed, generation);
        let mut games = Vec::with_capacity(self.games(population.len()));
        for round in 0..t.rounds() {
            games.extend(play_next_round(
                t.as_mut(),
                executor,
                population,
                run_seed,
                generation,
                round,
            )?);
        }
        let (order, keys) = t.standings_and_keys();
        Ok(RankedGeneration { order, games, keys })
    }

    fn rank_each_round(
        &self,
        executor: &dyn Executor,
        population: &[Genome],
        run_seed: u64,
        generation: u64,
    ) -> Result<Vec<RankedGeneration>, EvalError> {
        let mut t = self.tournament(population.len(), run_seed, generation);
        play_rounds(t.as_mut(), executor, population, run_seed, generation)
    }
}

/// Plays round `round` of `tournament` on `executor` (one executor call; game
/// seeds from run seed, generation, round and game), records it, and returns
/// its games.
fn play_next_round(
    tournament: &mut dyn RoundTournament,
    executor: &dyn Executor,
    population: &[Genome],
    run_seed: u64,
    generation: u64,
    round: usize,
) -> Result<PlayedGames, EvalError> {
    let pairing = tournament.pair_next_round();
    let specs = round_specs(&pairing.games, run_seed, generation, round as u64);
    let (outcomes, games) = play_round(executor, population, specs)?;
    tournament.record(&pairing, &outcomes);
    Ok(games)
}

/// Plays every round of `tournament` on `executor` and returns the ranking
/// after each round.
pub fn play_rounds(
    tournament: &mut dyn RoundTournament,
    executor: &dyn Executor,
    population: &[Genome],
    run_seed: u64,
    generation: u64,
) -> Result<Vec<RankedGeneration>, EvalError> {
    (0..tournament.rounds())
        .map(|round| {
            let games = play_next_round(
                tournament, executor, population, run_seed, generation, round,
            )?;
            let (order, keys) = tournament.standings_and_keys();
            Ok(RankedGeneration { order, games, keys })
        })
        .collect()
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evaluate::ScriptedGame;
    use crate::network::Shape;
    use crate::ranking::{
        random_pairing::RandomPairing, swiss::Swiss, trueskill::Ratings, Ranking,
    };

    /// A game decided by its seed alone: home wins, away wins or a draw.
    const SEED_GAME: ScriptedGame = ScriptedGame(|g| match (g.seed >> 7) % 5 {
        0 => [1.0, 1.0],
        1 | 2 => [2.0, 1.0],
        _ => [1.0, 2.0],
    });

    /// A tournament cut after `rounds` rounds, played by hand round by round.
    fn cut_after(
        t: &mut dyn RoundTournament,
        rounds: usize,
        population: &[Genome],
        seed: u64,
        generation: u64,
    ) -> (Vec<usize>, Vec<[i64; 3]>) {
        for round in 0..rounds {
            let pairing = t.pair_next_round();
            let specs = round_specs(&pairing.games, seed, generation, round as u64);
            let results = SEED_GAME.play_round(population, &specs).unwrap();
            let outcomes: Vec<Outcome> = specs
                .iter()
                .zip(&results)
                .map(|(s, r)| s.outcome(r))
                .collect();
            t.record(&pairing, &outcomes);
        }
        t.standings_and_keys()
    }

    #[test]
    fn each_round_is_the_tournament_cut_there_and_the_last_is_rank() {
        for n in [5, 8, 13] {
            let population = vec![Genome::zeros(Shape::new(1).unwrap()); n];
            let (seed, generation) = (41, 3);
            for ranking in [Ranking::Swiss, Ranking::RandomPairing, Ranking::TrueSkill] {
                let each = ranking
                    .rank_each_round(&SEED_GAME, &population, seed, generation)
                    .unwrap();
                assert_eq!(each.len(), crate::ranking::swiss::rounds(n));
                for (r, ranked) in each.iter().enumerate() {
                    assert_eq!(ranked.games.len(), n / 2, "{ranking:?} n {n} round {r}");
                    let mut fresh: Box<dyn RoundTournament> = match ranking {
                        Ranking::Swiss => Box::new(Swiss::new(n)),
                        Ranking::RandomPairing => Box::new(RandomPairing::new(n, seed, generation)),
                        _ => Box::new(Ratings::new(n)),
                    };
                    let (order, keys) =
                        cut_after(fresh.as_mut(), r + 1, &population, seed, generation);
                    assert_eq!(
                        (&ranked.order, &ranked.keys),
                        (&order, &keys),
                        "{ranking:?} n {n} round {r}"
                    );
                }
                let whole = ranking
                    .rank(&SEED_GAME, &population, seed, generation)
                    .unwrap();
                let last = each.last().unwrap();
                assert_eq!((&whole.order, &whole.keys), (&last.order, &last.keys));
                let games: Vec<_> = each
                    .iter()
                    .flat_map(|r| r.games.iter().map(|g| g.0))
                    .collect();
                assert_eq!(whole.games.iter().map(|g| g.0).collect::<Vec<_>>(), games);
            }
            // One player: no round, the tournament's initial standings (TrueSkill's prior).
            let one = vec![Genome::zeros(Shape::new(1).unwrap())];
            let alone = Ranking::TrueSkill
                .rank(&SEED_GAME, &one, seed, generation)
                .unwrap();
            assert_eq!(alone.order, vec![0]);
            assert!(alone.games.is_empty());
            assert_eq!(alone.keys, vec![Ratings::new(1).score_key(0)]);
            assert_ne!(alone.keys[0], [0, 0, 0]);
            // Orders that ignore rounds give one ranking.
            let rr = Ranking::RoundRobin
                .rank_each_round(&SEED_GAME, &population, seed, generation)
                .unwrap();
            assert_eq!(rr.len(), 1);
            assert_eq!(rr[0].games.len(), n * (n - 1) / 2);
        }
    }
}
