//! Search strategies beyond the paper's GA: CMA-ES ([`cmaes`]) and OpenAI-ES
//! ([`openai_es`]), on the same networks, the same games and the same
//! checkpoints.
//!
//! A strategy is a search distribution over the genes. Each generation it
//! samples the population ([`StrategyState::ask`]), the trainer ranks that
//! population exactly as it ranks a GA's (Swiss games, opponent games, their
//! combined order: see [`crate::opponents`]), and the strategy updates its
//! distribution from the ranking ([`StrategyState::tell`]). Both strategies
//! use ranks only (CMA-ES weights by rank, OpenAI-ES by centered rank), so the
//! "fitness numbers" they need are each candidate's place in that order, tied
//! candidates (same Swiss key and same opponent score) sharing the mean
//! weight of their places: see [`Standing`].
//!
//! The steps a strategy takes are read back from the genomes that were played
//! (`(gene - mean) / (sigma * scale)`), so its state is only its distribution
//! (mean, step size, covariance or Adam moments) and the checkpoint holds it
//! whole ([`StrategyState`] is serde data): `--resume` is bit-identical.
//! Every sample is drawn from the stream `seeds::derive(run seed, [STRATEGY,
//! generation])`, independent of threads and executors.
//!
//! Search space: strategies search `y` with gene = `y * scale`, `scale` being
//! `weight_scale` for weights and `bias_scale` for biases: the network's
//! inputs and outputs are raw units (metres, degrees, dash power), so a useful
//! bias is a thousand times a useful weight, and an isotropic start needs
//! that ratio taken out. The defaults (0.1 and 100) are the GA's fresh-genome
//! ranges (`ga.weight_range`, `ga.bias_range`).

pub mod bounds;
pub mod cmaes;
#[cfg(test)]
pub(crate) mod fuzz;
pub mod openai_es;

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::genome::Genome;
use crate::network::Shape;

pub use cmaes::{CmaesConfig, CmaesState};
pub use openai_es::{OpenAiEsConfig, OpenAiEsState};

/// Which strategy breeds the next generation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum StrategyKind {
    /// The paper's genetic algorithm (`[ga]`).
    #[default]
    Ga,
    /// CMA-ES (Hansen): a Gaussian with a learned covariance (`[cmaes]`).
    Cmaes,
    /// OpenAI-ES (Salimans et al. 2017): antithetic Gaussian noise,
    /// centered ranks, Adam (`[openai_es]`).
    OpenaiEs,
}

impl StrategyKind {
    pub fn as_str(self) -> &'static str {
        match self {
            StrategyKind::Ga => "ga",
            StrategyKind::Cmaes => "cmaes",
            StrategyKind::OpenaiEs => "openai-es",
        }
    }
}

/// A strategy setting out of range: (option, value, what is allowed).
pub type SettingProblem = (&'static str, String, String);

/// Gene `i`'s scale: `weight` for a weight, `bias` for a bias.
pub fn gene_scales(shape: Shape, weight: f64, bias: f64) -> Vec<f64> {
    let len = shape.row_len();
    (0..shape.genes())
        .map(|i| if i % len == len - 1 { bias } else { weight })
        .collect()
}

/// Genes past this are clamped (as the GA's mutations: a weight past 1e6 is
/// saturated anyway), so a sampled genome is always finite.
const GENE_LIMIT: f64 = 1e6;

/// The genome at search point `x` (gene = x * scale, clamped).
pub(crate) fn genome_at(shape: Shape, x: impl Iterator<Item = f64>, scales: &[f64]) -> Genome {
    let genes = x
        .zip(scales)
        .map(|(v, s)| (v * s).clamp(-GENE_LIMIT, GENE_LIMIT) as f32)
        .collect();
    Genome::from_genes(shape, genes).expect("finite genes of the run's shape")
}

/// The search point of a genome (gene / scale), as it was played; within
/// +-[`bounds::MAX_POINT`] (a start genome's gene past the gene limit plays as
/// the limit anyway), so the strategies' arithmetic stays finite.
pub(crate) fn point_of(genome: &Genome, scales: &[f64]) -> Vec<f64> {
    genome
        .genes
        .iter()
        .zip(scales)
        .map(|(&g, s)| (f64::from(g) / s).clamp(-bounds::MAX_POINT, bounds::MAX_POINT))
        .collect()
}

/// A ranked generation as a strategy reads it: the order (best first) and
/// which candidates tie (same Swiss key and same opponent score: the order
/// put them apart only by their index).
#[derive(Clone, Debug, PartialEq)]
pub struct Standing {
    /// Candidates, best first.
    pub order: Vec<usize>,
    /// Each candidate's tie group (equal numbers: tied).
    pub group: Vec<usize>,
}

impl Standing {
    /// From an order and a tie test (`tied(a, b)`: a and b are equal).
    pub fn new(order: Vec<usize>, tied: impl Fn(usize, usize) -> bool) -> Self {
        let n = order.len();
        let mut group = vec![usize::MAX; n];
        let mut next = 0;
        for (i, &c) in order.iter().enumerate() {
            if group[c] != usize::MAX {
                continue;
            }
            for &d in &order[i..] {
                if group[d] == usize::MAX && (d == c || tied(c, d)) {
                    group[d] = next;
                }
            }
            next += 1;
        }
        Self { order, group }
    }

    /// An order without ties.
    pub fn strict(order: Vec<usize>) -> Self {
        Self::new(order, |_, _| false)
    }

    /// Each candidate's utility from the utility of each place (`per_place[0]`
    /// the best's): a tie group shares the mean over the places it holds, so
    /// a tie moves no distribution towards whichever candidate came first, and
    /// the sum over candidates stays the sum over places.
    pub fn utilities(&self, per_place: &[f64]) -> Vec<f64> {
        let n = self.order.len();
        let groups = self.group.iter().max().map_or(0, |g| g + 1);
        let mut sum = vec![0.0; groups];
        let mut count = vec![0usize; groups];
        for (place, &c) in self.order.iter().enumerate() {
            sum[self.group[c]] += per_place[place];
            count[self.group[c]] += 1;
        }
        (0..n)
            .map(|c| sum[self.group[c]] / count[self.group[c]] as f64)
            .collect()
    }
}

/// The state of a strategy that samples its population (not the GA, whose
/// state is its population).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum StrategyState {
    Cmaes(CmaesState),
    OpenaiEs(OpenAiEsState),
}

/// The settings of every strategy, as the run's config holds them.
#[derive(Clone, Copy, Debug)]
pub struct Settings<'a> {
    pub kind: StrategyKind,
    pub cmaes: &'a CmaesConfig,
    pub openai_es: &'a OpenAiEsConfig,
}

impl Settings<'_> {
    /// Why a strategy's settings are invalid: every table's ranges (as the
    /// `[ga]` table's are checked under any strategy), and what the chosen
    /// strategy needs of a population of `lambda`.
    pub fn problem(&self, lambda: usize) -> Option<SettingProblem> {
        let chosen = |kind: StrategyKind| (self.kind == kind).then_some(lambda);
        self.cmaes
            .problem(chosen(StrategyKind::Cmaes))
            .or_else(|| self.openai_es.problem(chosen(StrategyKind::OpenaiEs)))
    }

    /// The starting state around `start` (None for the GA).
    pub fn start(&self, start: &Genome) -> Option<StrategyState> {
        match self.kind {
            StrategyKind::Ga => None,
            StrategyKind::Cmaes => Some(StrategyState::Cmaes(CmaesState::new(self.cmaes, start))),
            StrategyKind::OpenaiEs => Some(StrategyState::OpenaiEs(OpenAiEsState::new(
                self.openai_es,
                start,
            ))),
        }
    }

    /// Most JSON bytes the state of the chosen strategy takes for `shape`.
    pub fn max_state_bytes(&self, shape: Shape) -> u64 {
        // A number is at most 24 bytes (sign, 17 digits, exponent) and a comma.
        const NUMBER: u64 = 32;
        let n = shape.genes() as u64;
        let numbers = match self.kind {
            StrategyKind::Ga => 0,
            // Mean, two paths, eigenvalues; covariance and eigenvectors.
            StrategyKind::Cmaes => 4 * n + 2 * n * n,
            // Mean and Adam's two moments.
            StrategyKind::OpenaiEs => 3 * n,
        };
        4096 + NUMBER * numbers
    }
}

impl StrategyState {
    pub fn kind(&self) -> StrategyKind {
        match self {
            StrategyState::Cmaes(_) => StrategyKind::Cmaes,
            StrategyState::OpenaiEs(_) => StrategyKind::OpenaiEs,
        }
    }

    /// The population of the next generation: `lambda` samples.
    pub fn ask<R: Rng>(
        &self,
        settings: &Settings,
        shape: Shape,
        lambda: usize,
        rng: &mut R,
    ) -> Vec<Genome> {
        match self {
            StrategyState::Cmaes(s) => s.ask(settings.cmaes, shape, lambda, rng),
            StrategyState::OpenaiEs(s) => s.ask(settings.openai_es, shape, lambda, rng),
        }
    }

    /// The update from the ranked population.
    pub fn tell(&mut self, settings: &Settings, population: &[Genome], standing: &Standing) {
        match self {
            StrategyState::Cmaes(s) => s.tell(settings.cmaes, population, standing),
            StrategyState::OpenaiEs(s) => s.tell(settings.openai_es, population, standing),
        }
    }

    /// Why a loaded state cannot continue a run of `kind` with `genes` genes.
    pub fn problem(&self, kind: StrategyKind, genes: usize) -> Option<String> {
        if self.kind() != kind {
            return Some(format!(
                "the strategy state is {}, the run's strategy is {}",
                self.kind().as_str(),
                kind.as_str()
            ));
        }
        match self {
            StrategyState::Cmaes(s) => s.problem(genes),
            StrategyState::OpenaiEs(s) => s.problem(genes),
        }
    }
}

#[cfg(test)]
pub(crate) mod test_functions {
    //! Known functions with a known optimum (minimum 0 at the origin), to
    //! check that a strategy optimizes at all.

    use crate::genome::Genome;
    use crate::network::Shape;

    /// The sphere: sum of x^2.
    pub fn sphere(x: &[f64]) -> f64 {
        x.iter().map(|v| v * v).sum()
    }

    /// Rastrigin: 10 n + sum (x^2 - 10 cos(2 pi x)); minimum 0 at 0, a local
    /// minimum near every integer point.
    pub fn rastrigin(x: &[f64]) -> f64 {
        10.0 * x.len() as f64
            + x.iter()
                .map(|v| v * v - 10.0 * (std::f64::consts::TAU * v).cos())
                .sum::<f64>()
    }

    /// All genes `x0`, or (x0 < 0) uniform in Rastrigin's domain [-5.12, 5.12].
    pub fn start_point(shape: Shape, x0: f64) -> Genome {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let genes = (0..shape.genes())
            .map(|_| {
                if x0 < 0.0 {
                    rng.random_range(-5.12f32..=5.12)
                } else {
                    x0 as f32
                }
            })
            .collect();
        Genome::from_genes(shape, genes).unwrap()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ties_share_the_mean_utility_of_their_places() {
        // Order 2 0 3 1 with utilities 4 3 2 1 by place; 0 and 1 tie (places
        // 1 and 3: (3 + 1) / 2 each), 2 and 3 keep theirs.
        let s = Standing::new(vec![2, 0, 3, 1], |a, b| a + b == 1);
        assert_eq!(s.utilities(&[4.0, 3.0, 2.0, 1.0]), vec![2.0, 2.0, 4.0, 2.0]);
        // No ties: the utility of each one's place.
        let s = Standing::strict(vec![2, 0, 3, 1]);
        assert_eq!(s.utilities(&[4.0, 3.0, 2.0, 1.0]), vec![3.0, 1.0, 4.0, 2.0]);
        // All tied: everyone the mean.
        let s = Standing::new(vec![0, 1, 2, 3], |_, _| true);
        assert_eq!(s.utilities(&[4.0, 3.0, 2.0, 1.0]), vec![2.5; 4]);
    }

    #[test]
    fn scales_single_out_the_biases() {
        let shape = Shape::new(0).unwrap();
        let s = gene_scales(shape, 0.1, 100.0);
        // 4 output rows of 17 neurons + bias: every 18th gene is a bias.
        assert_eq!(s.len(), 72);
        assert_eq!(s.iter().filter(|&&v| v == 100.0).count(), 4);
        assert_eq!(s[17], 100.0);
        assert_eq!(s[16], 0.1);
        let g = genome_at(shape, (0..72).map(|i| i as f64), &s);
        assert_eq!(point_of(&g, &s)[17], 17.0);
    }
}
