//! The Swiss-system ranking of the paper (SPEC 7, paper 4.3).
//!
//! ceil(log2 n) rounds of floor(n/2) games; a win is worth 2 points, a draw 1,
//! a loss 0. Round 1 pairs i against i + n/2 in generation order, so the
//! elite of the last generation do not meet early. Later rounds pair inside
//! score groups (best first), the top half of a group against its bottom half,
//! the odd one floating down to the next group, never a rematch. When that
//! greedy pairing finds no opponent for someone, an exhaustive backtracking
//! search (preferring equal scores, then the nearest lower score group) finds
//! a valid pairing. For odd n the lowest-ranked player without a bye sits out
//! one round and scores as for a win. Final order: points, Buchholz (sum of the
//! opponents' points), Buchholz plus the points of the opponents beaten, then
//! generation order.
//!
//! [`Swiss`] only pairs and ranks; [`SwissRanking`] plays its rounds on an
//! executor.

use std::cmp::Ordering;

use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::method::{RoundRanking, RoundTournament};
// The schedule every round ranking shares lives below both `method` and `swiss`.
pub use super::pairing::{games, rounds, Pairing};
use super::pairing::{DRAW, LOSS, WIN};
use crate::evaluate::Outcome;

/// A round that cannot be recorded.
#[derive(Clone, Debug, Error, PartialEq, Eq)]
pub enum SwissError {
    #[error("{outcomes} outcomes for {games} games")]
    OutcomeCount { games: usize, outcomes: usize },
    #[error("player {player} is not in 0..{n}")]
    UnknownPlayer { player: usize, n: usize },
    #[error("player {player} appears twice in one round")]
    Twice { player: usize },
}

/// The state of a Swiss tournament among n players (indices in generation order).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Swiss {
    n: usize,
    points: Vec<u32>,
    opponents: Vec<Vec<usize>>,
    beaten: Vec<Vec<usize>>,
    had_bye: Vec<bool>,
    rounds_played: usize,
}

impl Swiss {
    pub fn new(n: usize) -> Self {
        Self {
            n,
            points: vec![0; n],
            opponents: vec![Vec::new(); n],
            beaten: vec![Vec::new(); n],
            had_bye: vec![false; n],
            rounds_played: 0,
        }
    }

    pub fn players(&self) -> usize {
        self.n
    }

    pub fn rounds_played(&self) -> usize {
        self.rounds_played
    }

    /// All ceil(log2 n) rounds are recorded.
    pub fn is_finished(&self) -> bool {
        self.rounds_played >= rounds(self.n)
    }

    pub fn points(&self, i: usize) -> u32 {
        self.points[i]
    }

    pub fn opponents(&self, i: usize) -> &[usize] {
        &self.opponents[i]
    }

    pub fn had_bye(&self, i: usize) -> bool {
        self.had_bye[i]
    }

    /// Sum of the opponents' points (a bye adds nothing).
    pub fn buchholz(&self, i: usize) -> u32 {
        self.opponents[i].iter().map(|&o| self.points[o]).sum()
    }

    /// Buchholz plus the points of the opponents this player beat.
    pub fn extended_buchholz(&self, i: usize) -> u32 {
        self.buchholz(i) + self.beaten[i].iter().map(|&o| self.points[o]).sum::<u32>()
    }

    fn have_played(&self, a: usize, b: usize) -> bool {
        self.opponents[a].contains(&b)
    }

    /// What the standings sort by, best highest: points, Buchholz, extended Buchholz.
    pub fn score_key(&self, i: usize) -> [i64; 3] {
        [
            self.points[i].into(),
            self.buchholz(i).into(),
            self.extended_buchholz(i).into(),
        ]
    }

    /// The order of finish (or of the standings so far), best first.
    pub fn standings(&self) -> Vec<usize> {
        let key: Vec<[i64; 3]> = (0..self.n).map(|i| self.score_key(i)).collect();
        let mut order: Vec<usize> = (0..self.n).collect();
        order.sort_by(|&a, &b| key[b].cmp(&key[a]).then(a.cmp(&b)));
        order
    }

    /// The pairing of the next round (see the module docs).
    pub fn pair_next_round(&self) -> Pairing {
        let n = self.n;
        if self.rounds_played == 0 {
            let half = n / 2;
            return Pairing {
                games: (0..half).map(|i| (i, i + half)).collect(),
                bye: (n % 2 == 1).then_some(n - 1),
            };
        }
        let order = self.standings();
        if n.is_multiple_of(2) {
            if let Some(games) = self.pair(&order) {
                return Pairing { games, bye: None };
            }
        } else {
            // Lowest-ranked without a bye first; the next one up only if the
            // rest cannot be paired without a rematch.
            for &bye in order.iter().rev().filter(|&&i| !self.had_bye[i]) {
                let rest: Vec<usize> = order.iter().copied().filter(|&i| i != bye).collect();
                if let Some(games) = self.pair(&rest) {
                    return Pairing {
                        games,
                        bye: Some(bye),
                    };
                }
            }
        }
        // Unreachable within ceil(log2 n) rounds (the tests check every n up
        // to 128); past them, a rematch beats leaving players out.
        let bye = (n % 2 == 1).then(|| {
            *order
                .iter()
                .rev()
                .find(|&&i| !self.had_bye[i])
                .unwrap_or(&order[n - 1])
        });
        let rest: Vec<usize> = order.into_iter().filter(|&i| Some(i) != bye).collect();
        Pairing {
            games: rest.chunks_exact(2).map(|c| (c[0], c[1])).collect(),
            bye,
        }
    }

    /// Pairs an even list of players in standings order: greedy score groups,
    /// then backtracking.
    fn pair(&self, order: &[usize]) -> Option<Vec<(usize, usize)>> {
        self.pair_greedy(order)
            .or_else(|| self.pair_backtracking(order))
    }

    /// Score groups top half against bottom half, odd one floating down; for
    /// a rematch the next free player of the bottom half is taken instead.
    fn pair_greedy(&self, order: &[usize]) -> Option<Vec<(usize, usize)>> {
        let mut games = Vec::with_capacity(order.len() / 2);
        let mut group: Vec<usize> = Vec::new();
        let mut i = 0;
        while i < order.len() {
            let score = self.points[order[i]];
            while i < order.len() && self.points[order[i]] == score {
                group.push(order[i]);
                i += 1;
            }
            let floater = if group.len() % 2 == 1 {
                group.pop()
            } else {
                None
            };
            let half = group.len() / 2;
            let (top, bottom) = group.split_at(half);
            let mut used = vec![false; half];
            for (t, &a) in top.iter().enumerate() {
                let j = (t..half)
                    .chain(0..t)
                    .find(|&j| !used[j] && !self.have_played(a, bottom[j]))?;
                used[j] = true;
                games.push((a, bottom[j]));
            }
            group.clear();
            group.extend(floater);
        }
        // The list is even, so the last group has no floater left.
        group.is_empty().then_some(games)
    }

    /// Exhaustive search: the best unpaired player takes the most suitable
    /// free opponent, backtracking when the rest cannot be paired.
    fn pair_backtracking(&self, order: &[usize]) -> Option<Vec<(usize, usize)>> {
        let mut free = vec![true; order.len()];
        let mut games = Vec::with_capacity(order.len() / 2);
        self.search(order, &mut free, &mut games).then_some(games)
    }

    fn search(&self, order: &[usize], free: &mut [bool], games: &mut Vec<(usize, usize)>) -> bool {
        let Some(first) = free.iter().position(|&f| f) else {
            return true;
        };
        // Prune: someone free with no possible partner left.
        for (x, &fx) in free.iter().enumerate() {
            if fx
                && !free
                    .iter()
                    .enumerate()
                    .any(|(y, &fy)| fy && y != x && !self.have_played(order[x], order[y]))
            {
                return false;
            }
        }
        let a = order[first];
        free[first] = false;
        for y in self.preference(order, free, first) {
            let b = order[y];
            if self.have_played(a, b) {
                continue;
            }
            free[y] = false;
            games.push((a, b));
            if self.search(order, free, games) {
                return true;
            }
            games.pop();
            free[y] = true;
        }
        free[first] = true;
        false
    }

    /// Free opponents for `order[first]`: its own score group first, starting
    /// half-way down it (top half meets bottom half), then the groups by score
    /// distance, lower groups before higher ones on equal distance.
    fn preference(&self, order: &[usize], free: &[bool], first: usize) -> Vec<usize> {
        let pa = self.points[order[first]] as i64;
        let mut same: Vec<usize> = Vec::new();
        let mut other: Vec<usize> = Vec::new();
        for (y, &f) in free.iter().enumerate() {
            if f {
                if self.points[order[y]] as i64 == pa {
                    same.push(y);
                } else {
                    other.push(y);
                }
            }
        }
        let k = same.len();
        let mut prefs: Vec<usize> = same[(k.saturating_sub(1)) / 2..]
            .iter()
            .chain(&same[..k.saturating_sub(1) / 2])
            .copied()
            .collect();
        other.sort_by(|&x, &y| {
            let dx = self.points[order[x]] as i64 - pa;
            let dy = self.points[order[y]] as i64 - pa;
            dx.abs()
                .cmp(&dy.abs())
                .then_with(|| {
                    if dx < dy {
                        Ordering::Less
                    } else if dx > dy {
                        Ordering::Greater
                    } else {
                        Ordering::Equal
                    }
                })
                .then(x.cmp(&y))
        });
        prefs.extend(other);
        prefs
    }

    /// Records a round's outcomes (one per game of `pairing`, in order) and the bye.
    pub fn record(&mut self, pairing: &Pairing, outcomes: &[Outcome]) -> Result<(), SwissError> {
        if outcomes.len() != pairing.games.len() {
            return Err(SwissError::OutcomeCount {
                games: pairing.games.len(),
                outcomes: outcomes.len(),
            });
        }
        let mut seen = vec![false; self.n];
        let players = pairing
            .games
            .iter()
            .flat_map(|&(a, b)| [a, b])
            .chain(pairing.bye);
        for p in players {
            if p >= self.n {
                return Err(SwissError::UnknownPlayer {
                    player: p,
                    n: self.n,
                });
            }
            if std::mem::replace(&mut seen[p], true) {
                return Err(SwissError::Twice { player: p });
            }
        }
        for (&(a, b), &o) in pairing.games.iter().zip(outcomes) {
            self.opponents[a].push(b);
            self.opponents[b].push(a);
            match o {
                Outcome::FirstWins => {
                    self.points[a] += WIN;
                    self.points[b] += LOSS;
                    self.beaten[a].push(b);
                }
                Outcome::SecondWins => {
                    self.points[b] += WIN;
                    self.points[a] += LOSS;
                    self.beaten[b].push(a);
                }
                Outcome::Draw => {
                    self.points[a] += DRAW;
                    self.points[b] += DRAW;
                }
            }
        }
        if let Some(b) = pairing.bye {
            self.points[b] += WIN;
            self.had_bye[b] = true;
        }
        self.rounds_played += 1;
        Ok(())
    }
}

/// Runs a whole Swiss ranking: `play(round, pairing)` returns the outcomes of
/// the round's games. Returns the finished tournament.
pub fn run<E>(
    n: usize,
    mut play: impl FnMut(usize, &Pairing) -> Result<Vec<Outcome>, E>,
) -> Result<Swiss, E> {
    let mut swiss = Swiss::new(n);
    for round in 0..rounds(n) {
        let pairing = swiss.pair_next_round();
        let outcomes = play(round, &pairing)?;
        swiss
            .record(&pairing, &outcomes)
            .expect("the pairing comes from this tournament and play returns one outcome a game");
    }
    Ok(swiss)
}

/// The paper's ranking of a generation: a round is one executor call.
#[derive(Clone, Copy, Debug, Default)]
pub struct SwissRanking;

impl RoundTournament for Swiss {
    fn rounds(&self) -> usize {
        rounds(self.n)
    }

    fn pair_next_round(&self) -> Pairing {
        Swiss::pair_next_round(self)
    }

    fn record(&mut self, pairing: &Pairing, outcomes: &[Outcome]) {
        Swiss::record(self, pairing, outcomes)
            .expect("the pairing comes from this tournament and play returns one outcome a game");
    }

    fn standings_and_keys(&self) -> (Vec<usize>, Vec<[i64; 3]>) {
        (
            self.standings(),
            (0..self.n).map(|i| self.score_key(i)).collect(),
        )
    }
}

impl RoundRanking for SwissRanking {
    fn tournament(&self, n: usize, _run_seed: u64, _generation: u64) -> Box<dyn RoundTournament> {
        Box::new(Swiss::new(n))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use std::collections::HashSet;

    #[test]
    fn game_counts_of_the_paper() {
        assert_eq!(rounds(2), 1);
        assert_eq!(rounds(3), 2);
        assert_eq!(rounds(4), 2);
        assert_eq!(rounds(5), 3);
        assert_eq!(rounds(20), 5);
        assert_eq!(rounds(50), 6);
        assert_eq!(rounds(64), 6);
        assert_eq!(rounds(65), 7);
        assert_eq!(games(20), 50);
        assert_eq!(games(50), 150);
    }

    fn check(n: usize, draw_chance: f64, seed: u64) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut met: HashSet<(usize, usize)> = HashSet::new();
        let mut byes = vec![0u32; n];
        let mut games_total = 0;
        let swiss = run::<()>(n, |round, p| {
            assert_eq!(p.games.len(), n / 2, "n {n} round {round}");
            if round == 0 {
                let half = n / 2;
                assert_eq!(
                    p.games,
                    (0..half).map(|i| (i, i + half)).collect::<Vec<_>>()
                );
            }
            let mut seen = vec![0u32; n];
            for &(a, b) in &p.games {
                assert_ne!(a, b);
                seen[a] += 1;
                seen[b] += 1;
                assert!(met.insert((a.min(b), a.max(b))), "n {n}: rematch {a}-{b}");
            }
            match p.bye {
                Some(b) => {
                    assert_eq!(n % 2, 1);
                    seen[b] += 1;
                    byes[b] += 1;
                    assert!(byes[b] <= 1, "n {n}: second bye for {b}");
                }
                None => assert_eq!(n % 2, 0),
            }
            assert!(seen.iter().all(|&s| s == 1), "n {n}: {seen:?}");
            games_total += p.games.len();
            Ok(p.games
                .iter()
                .map(|_| {
                    if rng.random::<f64>() < draw_chance {
                        Outcome::Draw
                    } else if rng.random::<bool>() {
                        Outcome::FirstWins
                    } else {
                        Outcome::SecondWins
                    }
                })
                .collect())
        })
        .unwrap();
        assert_eq!(swiss.rounds_played(), rounds(n));
        assert_eq!(games_total, games(n));
        let total: u32 = (0..n).map(|i| swiss.points(i)).sum();
        assert_eq!(total as usize, 2 * games(n) + 2 * (n % 2) * rounds(n));
        let mut order = swiss.standings();
        order.sort();
        assert_eq!(order, (0..n).collect::<Vec<_>>());
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(12))]
        #[test]
        fn invariants_for_every_n_up_to_128(seed in any::<u64>(), draws in 0.0f64..0.6) {
            for n in 2..=128 {
                check(n, draws, seed ^ n as u64);
            }
        }
    }

    #[test]
    fn invariants_without_draws_and_with_only_draws() {
        for n in 2..=128 {
            check(n, 0.0, 7);
            check(n, 1.0, 7);
        }
    }

    #[test]
    fn buchholz_breaks_a_points_tie() {
        // n = 4. Round 1: 0-2 (0 wins), 1-3 (3 wins). Standings 0, 3, 1, 2.
        // Round 2 pairs the 2-point group 0-3 (draw) and the 0-point group 1-2 (2 wins).
        // Points 0:3, 3:3, 2:2, 1:0. Buchholz 0: 2+3 = 5, 3: 0+3 = 3.
        let mut s = Swiss::new(4);
        let p = s.pair_next_round();
        assert_eq!(p.games, vec![(0, 2), (1, 3)]);
        s.record(&p, &[Outcome::FirstWins, Outcome::SecondWins])
            .unwrap();
        assert_eq!(s.standings(), vec![0, 3, 1, 2]);
        let p = s.pair_next_round();
        assert_eq!(p.games, vec![(0, 3), (1, 2)]);
        s.record(&p, &[Outcome::Draw, Outcome::SecondWins]).unwrap();
        assert_eq!((s.buchholz(0), s.buchholz(3)), (5, 3));
        assert_eq!(s.standings(), vec![0, 3, 2, 1]);
        assert!(s.is_finished());
    }

    #[test]
    fn beaten_opponents_break_a_buchholz_tie() {
        // Players 0 and 1 both win one, draw one and draw each other, against
        // the same opponents 2 and 3; 1 beat the stronger one (2).
        // 1-2 (1 wins), 0-3 (0 wins) | 1-3 draw, 0-2 draw | 0-1 draw, 2-3 (2 wins).
        // Points 0:4, 1:4, 2:3, 3:1. Buchholz 0: 1+3+4 = 8, 1: 3+1+4 = 8.
        // Extended 0: 8+1 = 9, 1: 8+3 = 11: 1 ahead of 0 despite generation order.
        let mut s = Swiss::new(4);
        let rounds = [
            (
                vec![(1, 2), (0, 3)],
                [Outcome::FirstWins, Outcome::FirstWins],
            ),
            (vec![(1, 3), (0, 2)], [Outcome::Draw, Outcome::Draw]),
            (vec![(0, 1), (2, 3)], [Outcome::Draw, Outcome::FirstWins]),
        ];
        for (games, outcomes) in rounds {
            s.record(&Pairing { games, bye: None }, &outcomes).unwrap();
        }
        assert_eq!(
            (s.points(0), s.points(1), s.points(2), s.points(3)),
            (4, 4, 3, 1)
        );
        assert_eq!((s.buchholz(0), s.buchholz(1)), (8, 8));
        assert_eq!((s.extended_buchholz(0), s.extended_buchholz(1)), (9, 11));
        assert_eq!(s.standings(), vec![1, 0, 2, 3]);
    }

    #[test]
    fn generation_order_breaks_full_ties_and_bye_goes_lowest() {
        // n = 3, all draws. Round 1: 0-1 draw, bye 2 (2 points).
        // Round 2 standings 2 (2 pts), 0, 1 (1 pt, B 1, ext 1; generation order):
        // the bye goes to 1, the lowest without one; 2-0 play (draw).
        let mut s = Swiss::new(3);
        let p = s.pair_next_round();
        assert_eq!(p.games, vec![(0, 1)]);
        assert_eq!(p.bye, Some(2));
        s.record(&p, &[Outcome::Draw]).unwrap();
        assert_eq!(s.standings(), vec![2, 0, 1]);
        let p = s.pair_next_round();
        assert_eq!(p.bye, Some(1));
        assert_eq!(p.games, vec![(2, 0)]);
        s.record(&p, &[Outcome::Draw]).unwrap();
        // Points 0: 1 + 1 = 2, 1: 1 + 2 (bye) = 3, 2: 2 (bye) + 1 = 3.
        // Buchholz (byes add nothing) 0: 1's 3 + 2's 3 = 6, 1: 0's 2, 2: 0's 2;
        // nobody beat anyone, so extended = Buchholz: 1 and 2 tie fully.
        assert_eq!(
            (0..3).map(|i| s.score_key(i)).collect::<Vec<_>>(),
            vec![[2, 6, 6], [3, 2, 2], [3, 2, 2]]
        );
        assert_eq!(s.standings(), vec![1, 2, 0]);
        assert!(s.is_finished());
    }

    #[test]
    fn greedy_failure_falls_back_to_a_valid_pairing() {
        // Two drawn rounds (0-2, 1-3, then 0-3, 1-2) leave all four in one score
        // group, standings 0, 1, 2, 3: greedy (top half 0, 1 against bottom half
        // 2, 3) finds no new opponent for 0; backtracking pairs 0-1, 2-3.
        let mut s = Swiss::new(4);
        s.record(
            &Pairing {
                games: vec![(0, 2), (1, 3)],
                bye: None,
            },
            &[Outcome::Draw, Outcome::Draw],
        )
        .unwrap();
        s.record(
            &Pairing {
                games: vec![(0, 3), (1, 2)],
                bye: None,
            },
            &[Outcome::Draw, Outcome::Draw],
        )
        .unwrap();
        let p = s.pair_next_round();
        assert_eq!(p.games, vec![(0, 1), (2, 3)]);
    }

    #[test]
    fn bad_records_are_rejected() {
        let mut s = Swiss::new(4);
        let p = Pairing {
            games: vec![(0, 1), (1, 2)],
            bye: None,
        };
        assert_eq!(
            s.record(&p, &[Outcome::Draw, Outcome::Draw]),
            Err(SwissError::Twice { player: 1 })
        );
        let p = Pairing {
            games: vec![(0, 9)],
            bye: None,
        };
        assert!(s.record(&p, &[Outcome::Draw]).is_err());
        assert!(s.record(&p, &[]).is_err());
        assert_eq!(s.rounds_played(), 0);
    }
}
