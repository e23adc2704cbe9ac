//! The full round robin: every pair meets, n(n-1)/2 games. The paper's
//! baseline ranking, and its progress check among hall-of-fame champions
//! ("ranked according to the number of games won").

use serde::{Deserialize, Serialize};

use super::method::{play_round, RankedGeneration, RankingMethod};
use super::pairing::{DRAW, WIN};
use crate::evaluate::{EvalError, Executor, GameSpec, Outcome};
use crate::genome::Genome;
use crate::seeds;

/// Games of a round robin among n: n(n-1)/2.
pub fn games(n: usize) -> usize {
    n * n.saturating_sub(1) / 2
}

/// Every pair (i, j), i < j, in lexicographic order.
pub fn pairs(n: usize) -> Vec<(usize, usize)> {
    (0..n)
        .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
        .collect()
}

/// One player's record in a round robin.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Record {
    pub wins: u32,
    pub draws: u32,
    pub losses: u32,
}

impl Record {
    /// 2 a win, 1 a draw (as in the Swiss ranking).
    pub fn points(&self) -> u32 {
        WIN * self.wins + DRAW * self.draws
    }

    pub fn games(&self) -> u32 {
        self.wins + self.draws + self.losses
    }
}

/// Records of n players from games (first, second) and their outcomes.
pub fn records(n: usize, games: &[(usize, usize)], outcomes: &[Outcome]) -> Vec<Record> {
    let mut r = vec![Record::default(); n];
    for (&(a, b), &o) in games.iter().zip(outcomes) {
        match o {
            Outcome::FirstWins => {
                r[a].wins += 1;
                r[b].losses += 1;
            }
            Outcome::SecondWins => {
                r[b].wins += 1;
                r[a].losses += 1;
            }
            Outcome::Draw => {
                r[a].draws += 1;
                r[b].draws += 1;
            }
        }
    }
    r
}

/// Best first by points, then wins, then generation order (the GA's ranking).
pub fn order_by_points(records: &[Record]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..records.len()).collect();
    order.sort_by(|&a, &b| {
        (records[b].points(), records[b].wins)
            .cmp(&(records[a].points(), records[a].wins))
            .then(a.cmp(&b))
    });
    order
}

/// Best first by wins, then draws, then index (the paper's hall-of-fame check).
pub fn order_by_wins(records: &[Record]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..records.len()).collect();
    order.sort_by(|&a, &b| {
        (records[b].wins, records[b].draws)
            .cmp(&(records[a].wins, records[a].draws))
            .then(a.cmp(&b))
    });
    order
}

/// The full round robin of a generation, ranked by points then wins: one
/// executor call. Game k of [`pairs`] plays with the seed of round 0, game k.
#[derive(Clone, Copy, Debug, Default)]
pub struct RoundRobinRanking;

impl RankingMethod for RoundRobinRanking {
    fn games(&self, n: usize) -> usize {
        games(n)
    }

    fn rank(
        &self,
        executor: &dyn Executor,
        population: &[Genome],
        run_seed: u64,
        generation: u64,
    ) -> Result<RankedGeneration, EvalError> {
        let n = population.len();
        let pairs = pairs(n);
        let specs: Vec<GameSpec> = pairs
            .iter()
            .enumerate()
            .map(|(k, &(a, b))| {
                GameSpec::new(a, b, seeds::game_seed(run_seed, generation, 0, k as u64))
            })
            .collect();
        let (outcomes, played) = play_round(executor, population, specs)?;
        let records = records(n, &pairs, &outcomes);
        Ok(RankedGeneration {
            order: order_by_points(&records),
            games: played,
            keys: records
                .iter()
                .map(|r| [r.points().into(), r.wins.into(), 0])
                .collect(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_and_pairs() {
        assert_eq!(games(20), 190);
        assert_eq!(games(50), 1225);
        assert_eq!(games(1), 0);
        let p = pairs(4);
        assert_eq!(p, vec![(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)]);
        assert_eq!(pairs(50).len(), 1225);
    }

    #[test]
    fn orders() {
        let g = pairs(3);
        // (0,1): 0 wins; (0,2): 2 wins; (1,2): 1 wins -> a cycle, every one 1 win
        // and 1 loss: generation order.
        let o = [Outcome::FirstWins, Outcome::SecondWins, Outcome::FirstWins];
        let r = records(3, &g, &o);
        assert!(r.iter().all(|x| x.wins == 1 && x.losses == 1));
        assert_eq!(order_by_wins(&r), vec![0, 1, 2]);
        // (0,1): 0 wins; (0,2) and (1,2) draws: 0 has 3 points (1 win, 1 draw),
        // 2 has 2 (2 draws), 1 has 1 (1 draw): 0, 2, 1 by points and by wins
        // then draws alike.
        let o = [Outcome::FirstWins, Outcome::Draw, Outcome::Draw];
        let r = records(3, &g, &o);
        assert_eq!(
            r.iter().map(Record::points).collect::<Vec<_>>(),
            vec![3, 1, 2]
        );
        assert_eq!(order_by_points(&r), vec![0, 2, 1]);
        assert_eq!(order_by_wins(&r), vec![0, 2, 1]);
    }
}
