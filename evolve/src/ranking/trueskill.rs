//! TrueSkill pairing: the Swiss system's game count, spent where a Bayesian
//! rating is least sure.
//!
//! Every player of a generation starts at TrueSkill's prior (mean 25,
//! uncertainty 25/3; Herbrich, Minka and Graepel 2006, with the defaults of
//! the `skillratings` crate: draw probability 0.1, beta 25/6, dynamics 25/300).
//! It plays ceil(log2 n) rounds of floor(n/2) games, exactly the Swiss count
//! ([`super::pairing::games`]). Round 1 pairs i against i + n/2 as the Swiss
//! system does (every pair is worth the same before any game). Each later
//! round pairs greedily by expected information: for each possible pair, the
//! expected drop in the differential entropy of the two ratings, averaged over
//! the outcome by the rating's own win probability, and the pairs taken best
//! first while both players are free (ties by lower indices). For odd n the
//! player left over sits the round out, which tells the rating nothing. After
//! each round the games update the ratings in game order (a deterministic
//! sequence of f64 operations, so the same on every machine and thread count).
//! Final order: rating mean, then the conservative rating (mean - 3
//! uncertainty), both in millionths, then generation order.
//!
//! This is active ranking in the spirit of Heckel et al. (2016): games go to
//! the pairs whose result is least predictable and whose players are least
//! known, instead of to players with equal points.

use skillratings::trueskill::{expected_score, trueskill, TrueSkillConfig, TrueSkillRating};
use skillratings::Outcomes;

use super::method::{RoundRanking, RoundTournament};
use super::pairing::{self, Pairing};
use crate::evaluate::{EvalError, Outcome};

/// Rounds for n players: ceil(log2 n), as in the Swiss system.
pub fn rounds(n: usize) -> usize {
    pairing::rounds(n)
}

/// Games for n players: ceil(log2 n) x floor(n/2), as in the Swiss system.
pub fn games(n: usize) -> usize {
    pairing::games(n)
}

/// The ratings of one generation's tournament.
#[derive(Clone, Debug)]
pub struct Ratings {
    ratings: Vec<TrueSkillRating>,
    config: TrueSkillConfig,
    rounds_played: usize,
}

impl Ratings {
    /// n players at the prior.
    pub fn new(n: usize) -> Self {
        Self {
            ratings: vec![TrueSkillRating::new(); n],
            config: TrueSkillConfig::new(),
            rounds_played: 0,
        }
    }

    pub fn players(&self) -> usize {
        self.ratings.len()
    }

    /// (mean, uncertainty) of player i.
    pub fn rating(&self, i: usize) -> (f64, f64) {
        (self.ratings[i].rating, self.ratings[i].uncertainty)
    }

    /// Expected information of a game between a and b, in nats: the drop in
    /// the entropy of the two ratings, 0.5 ln(s_a^2 s_b^2 / (s_a'^2 s_b'^2)),
    /// averaged over a win of either with TrueSkill's own probabilities
    /// (draws, rare under the paper's fitness rule, are left out).
    pub fn expected_information(&self, a: usize, b: usize) -> f64 {
        let (ra, rb) = (&self.ratings[a], &self.ratings[b]);
        let (p_a, p_b) = expected_score(ra, rb, &self.config);
        let gain = |outcome: Outcomes| {
            let (na, nb) = trueskill(ra, rb, &outcome, &self.config);
            (ra.uncertainty / na.uncertainty).ln() + (rb.uncertainty / nb.uncertainty).ln()
        };
        p_a * gain(Outcomes::WIN) + p_b * gain(Outcomes::LOSS)
    }

    /// The next round's pairing (see the module docs).
    pub fn pair_next_round(&self) -> Pairing {
        let n = self.players();
        if self.rounds_played == 0 {
            let half = n / 2;
            return Pairing {
                games: (0..half).map(|i| (i, i + half)).collect(),
                bye: (n % 2 == 1).then_some(n - 1),
            };
        }
        let mut pairs: Vec<(f64, usize, usize)> = (0..n)
            .flat_map(|a| (a + 1..n).map(move |b| (a, b)))
            .map(|(a, b)| (self.expected_information(a, b), a, b))
            .collect();
        // Most informative first; equal values by lower indices (a stable sort).
        pairs.sort_by(|x, y| y.0.total_cmp(&x.0));
        let mut free = vec![true; n];
        let mut games = Vec::with_capacity(n / 2);
        for (_, a, b) in pairs {
            if free[a] && free[b] {
                free[a] = false;
                free[b] = false;
                games.push((a, b));
            }
        }
        Pairing {
            games,
            bye: free.iter().position(|&f| f),
        }
    }

    /// Updates the ratings with a round's results, game by game.
    pub fn record(&mut self, pairing: &Pairing, outcomes: &[Outcome]) {
        for (&(a, b), o) in pairing.games.iter().zip(outcomes) {
            let outcome = match o {
                Outcome::FirstWins => Outcomes::WIN,
                Outcome::SecondWins => Outcomes::LOSS,
                Outcome::Draw => Outcomes::DRAW,
            };
            let (na, nb) = trueskill(&self.ratings[a], &self.ratings[b], &outcome, &self.config);
            self.ratings[a] = na;
            self.ratings[b] = nb;
        }
        self.rounds_played += 1;
    }

    /// Each player's key: mean and conservative rating in millionths, then 0.
    pub fn score_key(&self, i: usize) -> [i64; 3] {
        let (mean, sd) = self.rating(i);
        let micro = |x: f64| (x * 1e6).round() as i64;
        [micro(mean), micro(mean - 3.0 * sd), 0]
    }

    /// Best first by [`Ratings::score_key`], then generation order.
    pub fn standings(&self) -> Vec<usize> {
        let keys: Vec<[i64; 3]> = (0..self.players()).map(|i| self.score_key(i)).collect();
        let mut order: Vec<usize> = (0..self.players()).collect();
        order.sort_by(|&a, &b| keys[b].cmp(&keys[a]).then(a.cmp(&b)));
        order
    }
}

/// Ranks n players by TrueSkill pairing, with `play` giving each round's
/// outcomes: the whole tournament without an executor (the tests use it).
pub fn run(
    n: usize,
    mut play: impl FnMut(usize, &Pairing) -> Result<Vec<Outcome>, EvalError>,
) -> Result<Ratings, EvalError> {
    let mut ratings = Ratings::new(n);
    for round in 0..rounds(n) {
        let pairing = ratings.pair_next_round();
        let outcomes = play(round, &pairing)?;
        ratings.record(&pairing, &outcomes);
    }
    Ok(ratings)
}

/// TrueSkill pairing of a generation: a round is one executor call.
#[derive(Clone, Copy, Debug, Default)]
pub struct TrueSkillRanking;

impl RoundTournament for Ratings {
    fn rounds(&self) -> usize {
        rounds(self.players())
    }

    fn pair_next_round(&self) -> Pairing {
        Ratings::pair_next_round(self)
    }

    fn record(&mut self, pairing: &Pairing, outcomes: &[Outcome]) {
        Ratings::record(self, pairing, outcomes)
    }

    fn standings_and_keys(&self) -> (Vec<usize>, Vec<[i64; 3]>) {
        (
            self.standings(),
            (0..self.players()).map(|i| self.score_key(i)).collect(),
        )
    }
}

impl RoundRanking for TrueSkillRanking {
    fn tournament(&self, n: usize, _run_seed: u64, _generation: u64) -> Box<dyn RoundTournament> {
        Box::new(Ratings::new(n))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ranking::random_pairing;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn no_games(_: usize, p: &Pairing) -> Result<Vec<Outcome>, EvalError> {
        Ok(vec![Outcome::Draw; p.games.len()])
    }

    #[test]
    fn same_game_count_as_swiss_and_everyone_at_most_once_a_round() {
        for n in 2..=70 {
            let mut total = 0;
            run(n, |_, p| {
                let mut seen = vec![0; n];
                for &(a, b) in &p.games {
                    assert_ne!(a, b);
                    seen[a] += 1;
                    seen[b] += 1;
                }
                if let Some(b) = p.bye {
                    seen[b] += 1;
                }
                assert!(seen.iter().all(|&s| s == 1), "n {n}: {seen:?}");
                assert_eq!(p.bye.is_some(), n % 2 == 1, "n {n}");
                total += p.games.len();
                no_games(0, p)
            })
            .unwrap();
            assert_eq!(total, pairing::games(n), "n {n}");
        }
        assert_eq!(games(20), 50);
    }

    /// After 0 beats 2 and 1 beats 3 in round 1 (n = 4), a rematch tells
    /// little (the winners are now rated well above the losers), so round 2
    /// pairs the two winners and the two losers, the pairs whose results are
    /// least predictable, as a Swiss score group would.
    #[test]
    fn round_two_pairs_the_least_predictable_games() {
        let mut r = Ratings::new(4);
        let first = r.pair_next_round();
        assert_eq!(first.games, vec![(0, 2), (1, 3)]);
        r.record(&first, &[Outcome::FirstWins, Outcome::FirstWins]);
        let (winner, _) = r.rating(0);
        let (loser, _) = r.rating(2);
        assert!(winner > 25.0 && loser < 25.0, "{winner} {loser}");
        assert!(r.expected_information(0, 1) > r.expected_information(0, 2));
        assert_eq!(r.pair_next_round().games, vec![(0, 1), (2, 3)]);
    }

    /// A player who has played is known better than one who has not: a game
    /// between two fresh players is worth more than one of a rated player.
    #[test]
    fn uncertain_players_are_worth_more() {
        let mut r = Ratings::new(4);
        r.record(
            &Pairing {
                games: vec![(0, 1)],
                bye: None,
            },
            &[Outcome::Draw],
        );
        let (_, sd_played) = r.rating(0);
        assert!(sd_played < 25.0 / 3.0);
        assert!(r.expected_information(2, 3) > r.expected_information(0, 1));
        assert!(r.expected_information(2, 3) > r.expected_information(0, 2));
    }

    #[test]
    fn order_is_by_mean_then_generation_order() {
        let mut r = Ratings::new(3);
        // 2 beats 0; 1 sits out: 2 above the untouched 1 above 0.
        r.record(
            &Pairing {
                games: vec![(2, 0)],
                bye: Some(1),
            },
            &[Outcome::FirstWins],
        );
        assert_eq!(r.standings(), vec![2, 1, 0]);
        assert_eq!(Ratings::new(3).standings(), vec![0, 1, 2]);
        assert_eq!(r.score_key(1), [25_000_000, 0, 0]);
    }

    /// Kendall tau-a of an order against the true order 0, 1, ..., n - 1.
    fn tau_against_truth(order: &[usize]) -> f64 {
        let n = order.len();
        let mut place = vec![0; n];
        for (p, &i) in order.iter().enumerate() {
            place[i] = p;
        }
        let mut s = 0i64;
        for a in 0..n {
            for b in a + 1..n {
                s += if place[a] < place[b] { 1 } else { -1 };
            }
        }
        s as f64 / (n * (n - 1) / 2) as f64
    }

    /// On synthetic players with known strengths (player i beats j with
    /// probability 1 / (1 + exp(-(j - i) / 3)): lower index stronger), the
    /// ratings recover the true order better than points on random pairings
    /// at the same game count, over 300 tournaments of 20 (measured: tau-a
    /// 0.671 against 0.604; the Swiss system reaches 0.689 on the same games).
    #[test]
    fn recovers_known_strengths_better_than_random_pairing() {
        let n = 20;
        let outcome = |rng: &mut ChaCha8Rng, a: usize, b: usize| {
            let p = 1.0 / (1.0 + (-(b as f64 - a as f64) / 3.0).exp());
            if rng.random::<f64>() < p {
                Outcome::FirstWins
            } else {
                Outcome::SecondWins
            }
        };
        let (mut rated, mut random, mut swiss_tau) = (0.0, 0.0, 0.0);
        let trials = 300;
        for t in 0..trials {
            // Players in a shuffled generation order, so round 1 is no hint.
            let mut rng = ChaCha8Rng::seed_from_u64(t);
            let mut strength: Vec<usize> = (0..n).collect();
            rand::seq::SliceRandom::shuffle(&mut strength[..], &mut rng);
            let ratings = run(n, |_, p| {
                Ok(p.games
                    .iter()
                    .map(|&(a, b)| outcome(&mut rng, strength[a], strength[b]))
                    .collect())
            })
            .unwrap();
            let by_strength = |order: Vec<usize>| -> Vec<usize> {
                order.into_iter().map(|i| strength[i]).collect()
            };
            rated += tau_against_truth(&by_strength(ratings.standings()));
            let record: Vec<_> = (0..rounds(n))
                .map(|r| {
                    let p = random_pairing::pair_round(n, t, 0, r as u64);
                    let o = p
                        .games
                        .iter()
                        .map(|&(a, b)| outcome(&mut rng, strength[a], strength[b]))
                        .collect();
                    (p, o)
                })
                .collect();
            let points = random_pairing::points(n, &record);
            random += tau_against_truth(&by_strength(random_pairing::order_by_points(&points)));
            let mut s = crate::ranking::swiss::Swiss::new(n);
            while !s.is_finished() {
                let p = s.pair_next_round();
                let o: Vec<_> = p
                    .games
                    .iter()
                    .map(|&(a, b)| outcome(&mut rng, strength[a], strength[b]))
                    .collect();
                s.record(&p, &o).unwrap();
            }
            swiss_tau += tau_against_truth(&by_strength(s.standings()));
        }
        let (rated, random) = (rated / trials as f64, random / trials as f64);
        // Printed for docs/swiss-claim.md (cargo test ... -- --nocapture); only the
        // comparison with random pairing is a claim of this design.
        let swiss_tau = swiss_tau / trials as f64;
        eprintln!("tau-a against the true order: TrueSkill {rated:.3}, random pairing {random:.3}, Swiss {swiss_tau:.3}");
        assert!(
            rated > random + 0.02,
            "tau: TrueSkill {rated:.3}, random {random:.3}"
        );
    }
}
