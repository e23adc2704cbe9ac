//! Ranking a generation from games: the Swiss system of the paper
//! ([`swiss`]), the full round robin it replaces ([`round_robin`]) and random
//! pairing at the Swiss cost, a control ([`random_pairing`]), and TrueSkill
//! pairing at the same cost, games where a Bayesian rating is least sure
//! ([`trueskill`]).
//!
//! Every ranking implements one interface, [`RankingMethod`]: how many games
//! it plays for a population of n, and `rank`, which plays them on an
//! [`Executor`](crate::evaluate::Executor) and returns the
//! [`RankedGeneration`] (the order, best first, and every game with its
//! result). [`Ranking`] names them in configs and on the command line and
//! dispatches to them.

pub mod method;
pub mod pairing;
pub mod random_pairing;
pub mod round_robin;
pub mod swiss;
pub mod trueskill;

use serde::{Deserialize, Serialize};

use crate::evaluate::{EvalError, Executor};
use crate::genome::Genome;

pub use method::{RankedGeneration, RankingMethod, RoundTournament};
pub use pairing::{Pairing, DRAW, LOSS, WIN};
pub use random_pairing::RandomPairingRanking;
pub use round_robin::RoundRobinRanking;
pub use swiss::SwissRanking;
pub use trueskill::TrueSkillRanking;

/// How a generation is ranked.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Ranking {
    /// ceil(log2 n) rounds of floor(n/2) games (the paper's method).
    Swiss,
    /// All n(n-1)/2 games (the paper's baseline).
    RoundRobin,
    /// The Swiss game count on random pairings, ranked by points (a control).
    // Doc comments here are the `--ranking` help: see `random_pairing` for more.
    RandomPairing,
    /// The Swiss game count, paired by expected information under TrueSkill, ranked by rating.
    #[serde(rename = "trueskill")]
    #[value(name = "trueskill")]
    TrueSkill,
}

impl Ranking {
    pub fn as_str(self) -> &'static str {
        match self {
            Ranking::Swiss => "swiss",
            Ranking::RoundRobin => "round-robin",
            Ranking::RandomPairing => "random-pairing",
            Ranking::TrueSkill => "trueskill",
        }
    }

    /// The implementation this name stands for.
    pub fn method(self) -> &'static dyn RankingMethod {
        match self {
            Ranking::Swiss => &SwissRanking,
            Ranking::RoundRobin => &RoundRobinRanking,
            Ranking::RandomPairing => &RandomPairingRanking,
            Ranking::TrueSkill => &TrueSkillRanking,
        }
    }
}

impl RankingMethod for Ranking {
    fn games(&self, n: usize) -> usize {
        self.method().games(n)
    }

    fn rank(
        &self,
        executor: &dyn Executor,
        population: &[Genome],
        run_seed: u64,
        generation: u64,
    ) -> Result<RankedGeneration, EvalError> {
        self.method()
            .rank(executor, population, run_seed, generation)
    }

    fn rank_each_round(
        &self,
        executor: &dyn Executor,
        population: &[Genome],
        run_seed: u64,
        generation: u64,
    ) -> Result<Vec<RankedGeneration>, EvalError> {
        self.method()
            .rank_each_round(executor, population, run_seed, generation)
    }
}
