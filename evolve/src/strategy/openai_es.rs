//! OpenAI-ES (Salimans, Ho, Chen, Sidor and Sutskever, "Evolution Strategies
//! as a Scalable Alternative to Reinforcement Learning", 2017): a Gaussian of
//! fixed width sigma about a mean theta, moved by Adam along the gradient
//! estimated from antithetic samples theta +- sigma eps, each weighted by
//! its centered rank.
//!
//! As the paper's reference code (openai/evolution-strategies-starter): the
//! utilities are the centered ranks (best +0.5, worst -0.5), the gradient is
//! sum_i u_i eps_i / lambda (Adam makes its scale irrelevant), the L2 penalty
//! `weight_decay * theta` is added to the step Adam takes, and Adam is
//! Kingma and Ba's with the bias correction folded into the step size.
//! The paper's settings: sigma 0.02, Adam step 0.01, L2 coefficient 0.005,
//! beta1 0.9, beta2 0.999, epsilon 1e-8; its parameters are a network's own,
//! whose spread is about 1, while here theta is in scaled units (gene /
//! scale, see [`crate::strategy`]), whose spread is 1 too.
//! No crate has it (evosax and EvoTorch are Python); it is a few lines.

use rand::Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use super::bounds::{self, range_problem, show};
use super::{gene_scales, genome_at, point_of, SettingProblem, Standing};
use crate::genome::Genome;
use crate::network::Shape;

/// The `[openai_es]` table of a training config.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OpenAiEsConfig {
    /// Width of the noise, in scaled units (Salimans et al.: 0.02).
    pub sigma: f64,
    /// Adam's step size (Salimans et al.: 0.01).
    pub learning_rate: f64,
    /// Adam's first-moment decay (0.9).
    pub beta1: f64,
    /// Adam's second-moment decay (0.999).
    pub beta2: f64,
    /// Adam's epsilon (1e-8).
    pub epsilon: f64,
    /// L2 penalty on theta (Salimans et al.: 0.005).
    pub weight_decay: f64,
    /// Scale of a weight gene (see [`crate::strategy`]): the GA's `weight_range`.
    pub weight_scale: f64,
    /// Scale of a bias gene: the GA's `bias_range`.
    pub bias_scale: f64,
}

impl Default for OpenAiEsConfig {
    fn default() -> Self {
        Self {
            sigma: 0.02,
            learning_rate: 0.01,
            beta1: 0.9,
            beta2: 0.999,
            epsilon: 1e-8,
            weight_decay: 0.005,
            weight_scale: 0.1,
            bias_scale: 100.0,
        }
    }
}

impl OpenAiEsConfig {
    /// Why the table is invalid: its ranges, and with `lambda` (the run's
    /// strategy is OpenAI-ES) what a population of `lambda` needs.
    pub fn problem(&self, lambda: Option<usize>) -> Option<SettingProblem> {
        // Ranges that keep the arithmetic finite (see `strategy::bounds`).
        let reach = "a smaller scale puts the genes out of the search's reach";
        let checks = [
            (
                "openai_es.sigma",
                self.sigma,
                bounds::MIN_SIGMA,
                "a narrower noise makes the gradient (x - mean) / sigma overflow",
            ),
            (
                "openai_es.learning_rate",
                self.learning_rate,
                bounds::MIN_ADAM,
                "a smaller one rounds Adam's step to 0",
            ),
            (
                "openai_es.epsilon",
                self.epsilon,
                bounds::MIN_ADAM,
                "a smaller one lets Adam's step overflow",
            ),
            (
                "openai_es.weight_scale",
                self.weight_scale,
                bounds::MIN_SCALE,
                reach,
            ),
            (
                "openai_es.bias_scale",
                self.bias_scale,
                bounds::MIN_SCALE,
                reach,
            ),
        ];
        for (option, v, low, why) in checks {
            if let Some(allowed) = range_problem(v, low, bounds::MAX_SCALE, why) {
                return Some((option, show(v), allowed));
            }
        }
        for (option, v) in [
            ("openai_es.beta1", self.beta1),
            ("openai_es.beta2", self.beta2),
        ] {
            if !(0.0..1.0).contains(&v) {
                return Some((option, v.to_string(), "a number in [0, 1)".into()));
            }
        }
        if !(0.0..=1.0).contains(&self.weight_decay) {
            return Some((
                "openai_es.weight_decay",
                self.weight_decay.to_string(),
                "a number in [0, 1]".into(),
            ));
        }
        let lambda = lambda?;
        if !lambda.is_multiple_of(2) {
            return Some((
                "population",
                lambda.to_string(),
                "an even number with strategy = \"openai-es\" (antithetic pairs)".into(),
            ));
        }
        None
    }
}

/// The whole state of an OpenAI-ES run (what a checkpoint holds), in scaled units.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OpenAiEsState {
    /// The mean theta.
    pub mean: Vec<f64>,
    /// Adam's first moment.
    pub adam_m: Vec<f64>,
    /// Adam's second moment.
    pub adam_v: Vec<f64>,
    /// Adam steps taken (generations told).
    pub steps: u64,
}

impl OpenAiEsState {
    /// The start: theta at `start`, Adam's moments zero.
    pub fn new(config: &OpenAiEsConfig, start: &Genome) -> Self {
        let scales = gene_scales(start.shape, config.weight_scale, config.bias_scale);
        let n = scales.len();
        Self {
            mean: point_of(start, &scales),
            adam_m: vec![0.0; n],
            adam_v: vec![0.0; n],
            steps: 0,
        }
    }

    /// `lambda` samples in antithetic pairs: theta + sigma eps, theta - sigma eps.
    pub fn ask<R: Rng>(
        &self,
        config: &OpenAiEsConfig,
        shape: Shape,
        lambda: usize,
        rng: &mut R,
    ) -> Vec<Genome> {
        let scales = gene_scales(shape, config.weight_scale, config.bias_scale);
        let mut population = Vec::with_capacity(lambda);
        for _ in 0..lambda / 2 {
            let eps: Vec<f64> = (0..self.mean.len())
                .map(|_| rng.sample::<f64, _>(StandardNormal))
                .collect();
            for sign in [1.0, -1.0] {
                let x = self
                    .mean
                    .iter()
                    .zip(&eps)
                    .map(|(m, e)| m + sign * config.sigma * e);
                population.push(genome_at(shape, x, &scales));
            }
        }
        population
    }

    /// One Adam step along the centered-rank gradient of the ranked `population`.
    pub fn tell(&mut self, config: &OpenAiEsConfig, population: &[Genome], standing: &Standing) {
        let lambda = population.len();
        let scales = gene_scales(population[0].shape, config.weight_scale, config.bias_scale);
        // Centered ranks: +0.5 for the best place down to -0.5 for the worst.
        let per_place: Vec<f64> = (0..lambda)
            .map(|p| 0.5 - p as f64 / (lambda.max(2) - 1) as f64)
            .collect();
        let u = standing.utilities(&per_place);
        let n = self.mean.len();
        let mut gradient = vec![0.0; n];
        for (g, &uc) in population.iter().zip(&u) {
            if uc == 0.0 {
                continue;
            }
            for ((acc, x), m) in gradient
                .iter_mut()
                .zip(point_of(g, &scales))
                .zip(&self.mean)
            {
                // eps = (x - theta) / sigma, as played.
                *acc += uc * (x - m) / config.sigma;
            }
        }
        // Saturating: a forged `steps` of u64::MAX goes on (t is capped below).
        self.steps = self.steps.saturating_add(1);
        let t = self.steps.min(1 << 20) as i32;
        let a = config.learning_rate * (1.0 - config.beta2.powi(t)).sqrt()
            / (1.0 - config.beta1.powi(t));
        for (i, ascent) in gradient.iter().enumerate() {
            // Adam minimizes: the negative ascent direction plus the L2 term.
            let g = -ascent / lambda as f64 + config.weight_decay * self.mean[i];
            self.adam_m[i] = config.beta1 * self.adam_m[i] + (1.0 - config.beta1) * g;
            self.adam_v[i] = config.beta2 * self.adam_v[i] + (1.0 - config.beta2) * g * g;
            let step = a * self.adam_m[i] / (self.adam_v[i].sqrt() + config.epsilon);
            // Past the bound every genome is at the gene limit anyway; kept there
            // so the next gradient stays finite.
            self.mean[i] = (self.mean[i] - step).clamp(-bounds::MAX_POINT, bounds::MAX_POINT);
        }
    }

    /// Why a loaded state cannot go on with `genes` genes: a value outside
    /// the bounds that keep every later update finite (`strategy::bounds`).
    pub fn problem(&self, genes: usize) -> Option<String> {
        use bounds::*;
        bounded_problem("mean", &self.mean, genes, -MAX_POINT, MAX_POINT)
            .or_else(|| bounded_problem("adam_m", &self.adam_m, genes, -MAX_ADAM_M, MAX_ADAM_M))
            .or_else(|| bounded_problem("adam_v", &self.adam_v, genes, 0.0, MAX_ADAM_V))
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_functions::{rastrigin, sphere, start_point};
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn minimize(
        f: fn(&[f64]) -> f64,
        config: &OpenAiEsConfig,
        start: f64,
        generations: u64,
    ) -> (f64, OpenAiEsState) {
        let shape = Shape::new(6).unwrap();
        let start = start_point(shape, start);
        let mut state = OpenAiEsState::new(config, &start);
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for _ in 0..generations {
            let population = state.ask(config, shape, 20, &mut rng);
            let values: Vec<f64> = population
                .iter()
                .map(|g| f(&point_of(g, &[1.0; 240])))
                .collect();
            let mut order: Vec<usize> = (0..values.len()).collect();
            order.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
            state.tell(config, &population, &Standing::strict(order));
        }
        (f(&state.mean), state)
    }

    fn unit(sigma: f64, learning_rate: f64) -> OpenAiEsConfig {
        OpenAiEsConfig {
            sigma,
            learning_rate,
            weight_decay: 0.0,
            weight_scale: 1.0,
            bias_scale: 1.0,
            ..Default::default()
        }
    }

    #[test]
    fn samples_come_in_antithetic_pairs() {
        let shape = Shape::new(1).unwrap();
        let config = unit(0.5, 0.01);
        let start = Genome::from_genes(shape, vec![1.0; shape.genes()]).unwrap();
        let state = OpenAiEsState::new(&config, &start);
        let p = state.ask(&config, shape, 6, &mut ChaCha8Rng::seed_from_u64(1));
        assert_eq!(p.len(), 6);
        for pair in p.chunks(2) {
            for (a, b) in pair[0].genes.iter().zip(&pair[1].genes) {
                assert!((a + b - 2.0).abs() < 1e-5, "{a} {b}");
            }
            assert_ne!(pair[0].genes, pair[1].genes);
        }
    }

    #[test]
    fn one_step_moves_the_mean_towards_the_better_sample_by_adam_s_step() {
        // One pair: x+ ranked first. The centered ranks are +-0.5, the gradient
        // (0.5 eps + 0.5 eps) / 2 = eps / 2; Adam's first step is
        // lr * sign(gradient) per gene (up to epsilon).
        let shape = Shape::new(0).unwrap();
        let config = unit(0.1, 0.01);
        let start = Genome::zeros(shape);
        let mut state = OpenAiEsState::new(&config, &start);
        let p = state.ask(&config, shape, 2, &mut ChaCha8Rng::seed_from_u64(3));
        state.tell(&config, &p, &Standing::strict(vec![0, 1]));
        for (m, x) in state.mean.iter().zip(&p[0].genes) {
            assert!((m - 0.01 * f64::from(*x).signum()).abs() < 1e-6, "{m} {x}");
        }
        // A tie moves nothing.
        let mut tied = OpenAiEsState::new(&config, &start);
        tied.tell(&config, &p, &Standing::new(vec![0, 1], |_, _| true));
        assert!(tied.mean.iter().all(|&m| m == 0.0));
    }

    #[test]
    fn openai_es_solves_the_240_dimensional_sphere() {
        // From all ones (f = 240) to below 1% of the way in 400 generations of 20.
        let (f, _) = minimize(sphere, &unit(0.05, 0.02), 1.0, 400);
        assert!(f < 0.01 * 240.0, "f {f}");
    }

    #[test]
    fn openai_es_improves_the_240_dimensional_rastrigin() {
        // From a point drawn uniformly in [-5.12, 5.12]^240 (f about 4 500)
        // to below 70% of its value: a wide sigma (1) smooths the ripples away.
        let start = rastrigin(&point_of(
            &start_point(Shape::new(6).unwrap(), -1.0),
            &[1.0; 240],
        ));
        assert!((4000.0..5000.0).contains(&start), "{start}");
        let (f, _) = minimize(rastrigin, &unit(1.0, 0.1), -1.0, 400);
        assert!(f < 0.7 * start, "f {f} of {start}");
    }
}
