//! Random pairing: the control ranking at the Swiss system's cost.
//!
//! ceil(log2 n) rounds of floor(n/2) games, exactly the Swiss game count
//! ([`super::pairing::games`]), but each round pairs a fresh uniformly random
//! permutation of the population: (p0, p1), (p2, p3), ... For odd n the last
//! player of the permutation sits the round out and scores as for a win (as a
//! Swiss bye does). Pairings ignore earlier rounds: rematches are allowed and
//! a player may sit out more than once, so the only information used is the
//! points. Final order: points (win 2, draw 1, loss 0), then generation order
//! (no Buchholz: the pairings carry no signal to break ties with).
//!
//! It answers "is the Swiss pairing better than spending the same games on
//! random opponents?". The permutation of round r of generation g comes from
//! the run seed, g and r alone ([`crate::seeds::stream::RANDOM_PAIRING`]).

use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::method::{RoundRanking, RoundTournament};
use super::pairing::{self, Pairing, DRAW, WIN};
use crate::evaluate::Outcome;
use crate::seeds::{self, stream};

/// Rounds for n players: ceil(log2 n), as in the Swiss system.
pub fn rounds(n: usize) -> usize {
    pairing::rounds(n)
}

/// Games for n players: ceil(log2 n) x floor(n/2), as in the Swiss system.
pub fn games(n: usize) -> usize {
    pairing::games(n)
}

/// The pairing of one round: a random permutation cut into consecutive pairs.
pub fn pair_round(n: usize, run_seed: u64, generation: u64, round: u64) -> Pairing {
    let mut rng = ChaCha8Rng::seed_from_u64(seeds::derive(
        run_seed,
        &[stream::RANDOM_PAIRING, generation, round],
    ));
    let mut perm: Vec<usize> = (0..n).collect();
    perm.shuffle(&mut rng);
    Pairing {
        games: perm.chunks_exact(2).map(|c| (c[0], c[1])).collect(),
        bye: (n % 2 == 1).then(|| perm[n - 1]),
    }
}

/// Points after recording games and byes (win 2, draw 1, bye 2).
pub fn points(n: usize, rounds: &[(Pairing, Vec<Outcome>)]) -> Vec<u32> {
    let mut p = vec![0u32; n];
    for (pairing, outcomes) in rounds {
        for (&(a, b), &o) in pairing.games.iter().zip(outcomes) {
            match o {
                Outcome::FirstWins => p[a] += WIN,
                Outcome::SecondWins => p[b] += WIN,
                Outcome::Draw => {
                    p[a] += DRAW;
                    p[b] += DRAW;
                }
            }
        }
        if let Some(b) = pairing.bye {
            p[b] += WIN;
        }
    }
    p
}

/// Best first by points, then generation order.
pub fn order_by_points(points: &[u32]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&a, &b| points[b].cmp(&points[a]).then(a.cmp(&b)));
    order
}

/// One generation's random-pairing tournament: the rounds recorded so far.
#[derive(Clone, Debug)]
pub struct RandomPairing {
    n: usize,
    run_seed: u64,
    generation: u64,
    record: Vec<(Pairing, Vec<Outcome>)>,
}

impl RandomPairing {
    pub fn new(n: usize, run_seed: u64, generation: u64) -> Self {
        Self {
            n,
            run_seed,
            generation,
            record: Vec::with_capacity(rounds(n)),
        }
    }
}

impl RoundTournament for RandomPairing {
    fn rounds(&self) -> usize {
        rounds(self.n)
    }

    fn pair_next_round(&self) -> Pairing {
        pair_round(
            self.n,
            self.run_seed,
            self.generation,
            self.record.len() as u64,
        )
    }

    fn record(&mut self, pairing: &Pairing, outcomes: &[Outcome]) {
        self.record.push((pairing.clone(), outcomes.to_vec()));
    }

    fn standings_and_keys(&self) -> (Vec<usize>, Vec<[i64; 3]>) {
        let p = points(self.n, &self.record);
        (
            order_by_points(&p),
            p.iter().map(|&x| [x.into(), 0, 0]).collect(),
        )
    }
}

/// Random pairing of a generation, ranked by points: a round is one executor call.
#[derive(Clone, Copy, Debug, Default)]
pub struct RandomPairingRanking;

impl RoundRanking for RandomPairingRanking {
    fn tournament(&self, n: usize, run_seed: u64, generation: u64) -> Box<dyn RoundTournament> {
        Box::new(RandomPairing::new(n, run_seed, generation))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;

    #[test]
    fn same_game_count_as_swiss() {
        for n in 2..=130 {
            let total: usize = (0..rounds(n))
                .map(|r| pair_round(n, 3, 7, r as u64).games.len())
                .sum();
            assert_eq!(total, pairing::games(n), "n {n}");
        }
        assert_eq!(games(20), 50);
        assert_eq!(games(50), 150);
    }

    #[test]
    fn every_round_seats_everyone_once_and_is_deterministic() {
        for n in [2, 3, 7, 20, 21, 50] {
            for r in 0..rounds(n) as u64 {
                let p = pair_round(n, 11, 4, r);
                assert_eq!(p, pair_round(n, 11, 4, r));
                let mut seen = vec![0; n];
                for &(a, b) in &p.games {
                    seen[a] += 1;
                    seen[b] += 1;
                }
                if let Some(b) = p.bye {
                    seen[b] += 1;
                }
                assert!(seen.iter().all(|&s| s == 1), "n {n}: {seen:?}");
                assert_eq!(p.bye.is_some(), n % 2 == 1);
            }
        }
        assert_ne!(pair_round(20, 11, 4, 0), pair_round(20, 11, 4, 1));
        assert_ne!(pair_round(20, 11, 4, 0), pair_round(20, 12, 4, 0));
    }

    /// No-rematch is *not* required: over many generations of n = 4 (3 pairs
    /// possible, 2 rounds), some generation must repeat a pair, which the
    /// Swiss system never does.
    #[test]
    fn rematches_are_allowed() {
        let rematch = (0..200u64).any(|g| {
            let mut met = HashSet::new();
            (0..rounds(4) as u64).any(|r| {
                pair_round(4, 1, g, r)
                    .games
                    .iter()
                    .any(|&(a, b)| !met.insert((a.min(b), a.max(b))))
            })
        });
        assert!(rematch);
    }

    #[test]
    fn points_and_order() {
        // n = 3: round 1 (0 beats 1, bye 2), round 2 (2 draws 1, bye 0).
        let rounds = vec![
            (
                Pairing {
                    games: vec![(0, 1)],
                    bye: Some(2),
                },
                vec![Outcome::FirstWins],
            ),
            (
                Pairing {
                    games: vec![(2, 1)],
                    bye: Some(0),
                },
                vec![Outcome::Draw],
            ),
        ];
        let p = points(3, &rounds);
        assert_eq!(p, vec![4, 1, 3]);
        assert_eq!(order_by_points(&p), vec![0, 2, 1]);
        // Ties keep generation order.
        assert_eq!(order_by_points(&[2, 4, 2, 4]), vec![1, 3, 0, 2]);
    }
}
