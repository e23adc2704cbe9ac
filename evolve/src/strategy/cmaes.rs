//! CMA-ES: a Gaussian search distribution N(m, sigma^2 C) whose mean, step
//! size and covariance follow the ranked samples (Hansen, "The CMA Evolution
//! Strategy: A Tutorial", 2016: the (mu/mu_w, lambda)-CMA-ES with cumulative
//! step-size adaptation, rank-one and rank-mu updates, positive weights).
//!
//! Written here, with nalgebra for the eigendecomposition, rather than taken
//! from the `cmaes` crate (0.2.2): that crate evaluates each point with its
//! own `ObjectiveFunction` (no ask/tell), while a generation here is ranked as
//! a whole (Swiss games between the candidates, opponent games on any
//! executor, Ray included); its state and RNG are private and not serde, so a
//! checkpoint could not hold them and `--resume` could not be bit-identical.
//!
//! Hansen's defaults, for n genes and lambda = the population: mu =
//! floor(lambda / 2), weights w_i ~ ln((lambda + 1) / 2) - ln i, mu_eff =
//! 1 / sum w_i^2, c_c = (4 + mu_eff / n) / (n + 4 + 2 mu_eff / n), c_s =
//! (mu_eff + 2) / (n + mu_eff + 5), c_1 = 2 / ((n + 1.3)^2 + mu_eff), c_mu =
//! min(1 - c_1, 2 (mu_eff - 2 + 1 / mu_eff) / ((n + 2)^2 + mu_eff)), d_s =
//! 1 + 2 max(0, sqrt((mu_eff - 1) / (n + 1)) - 1) + c_s. His default population
//! 4 + floor(3 ln n) is 20 for the default network (n = 240): the trainer's
//! default population. The eigendecomposition is redone once more than
//! lambda / ((c_1 + c_mu) n 10) evaluations have passed since the last
//! (Hansen's lazy update, which counts evaluations: every 3rd generation at
//! n = 240), which keeps its cost a small part of a generation. Tied places
//! share their weights (`Standing::utilities`), and the paths are normalised
//! by the mu_eff of the weights actually used, so a tie does not shrink sigma.

use nalgebra::{DMatrix, DVector, SymmetricEigen};
use rand::Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use super::bounds::{self, range_problem, show};
use super::{gene_scales, genome_at, point_of, SettingProblem, Standing};
use crate::genome::Genome;
use crate::network::Shape;

/// Most genes CMA-ES searches: its covariance holds n^2 numbers (975 genes,
/// hidden 21, are 7.6 MB a matrix and a few seconds an eigendecomposition).
pub const MAX_CMAES_GENES: usize = 1024;

/// The `[cmaes]` table of a training config.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CmaesConfig {
    /// The initial step size sigma_0, in scaled units (gene / scale). Hansen:
    /// about a third of the range the optimum is expected in; 1 draws the
    /// first generation about the start like the GA's fresh genomes
    /// (weights +-0.1, biases +-100).
    pub sigma0: f64,
    /// Parents mu (the best mu of lambda set the mean); 0: Hansen's
    /// floor(lambda / 2).
    pub mu: usize,
    /// Scale of a weight gene (see [`crate::strategy`]): the GA's `weight_range`.
    pub weight_scale: f64,
    /// Scale of a bias gene: the GA's `bias_range`.
    pub bias_scale: f64,
}

impl Default for CmaesConfig {
    fn default() -> Self {
        Self {
            sigma0: 1.0,
            mu: 0,
            weight_scale: 0.1,
            bias_scale: 100.0,
        }
    }
}

impl CmaesConfig {
    /// Why the table is invalid: its ranges, and with `lambda` (the run's
    /// strategy is CMA-ES) what a population of `lambda` needs.
    pub fn problem(&self, lambda: Option<usize>) -> Option<SettingProblem> {
        // Ranges that keep the arithmetic finite (see `strategy::bounds`).
        let checks = [
            (
                "cmaes.sigma0",
                self.sigma0,
                bounds::MIN_SIGMA,
                "the range CMA-ES keeps its step size in",
            ),
            (
                "cmaes.weight_scale",
                self.weight_scale,
                bounds::MIN_SCALE,
                "a smaller scale puts the genes out of the search's reach",
            ),
            (
                "cmaes.bias_scale",
                self.bias_scale,
                bounds::MIN_SCALE,
                "a smaller scale puts the genes out of the search's reach",
            ),
        ];
        for (option, v, low, why) in checks {
            if let Some(allowed) = range_problem(v, low, bounds::MAX_SCALE, why) {
                return Some((option, show(v), allowed));
            }
        }
        let lambda = lambda?;
        if self.mu > lambda {
            return Some((
                "cmaes.mu",
                self.mu.to_string(),
                format!("0 (floor(population / 2)) or an integer in 1..={lambda} (the population)"),
            ));
        }
        None
    }

    fn mu(&self, lambda: usize) -> usize {
        if self.mu == 0 {
            (lambda / 2).max(1)
        } else {
            self.mu
        }
    }
}

/// The constants of the update for n genes and lambda samples (Hansen's defaults).
#[derive(Clone, Debug)]
struct Constants {
    /// Recombination weight of each place (0 past mu), summing to 1.
    weights: Vec<f64>,
    cc: f64,
    cs: f64,
    c1: f64,
    cmu: f64,
    damps: f64,
    /// E||N(0, I)||.
    chi_n: f64,
}

impl Constants {
    fn new(n: usize, lambda: usize, mu: usize) -> Self {
        let nf = n as f64;
        let raw: Vec<f64> = (1..=lambda)
            .map(|i| {
                if i <= mu {
                    ((lambda as f64 + 1.0) / 2.0).ln() - (i as f64).ln()
                } else {
                    0.0
                }
            })
            // With mu > lambda / 2 the last parents' raw weights are <= 0: keep them positive.
            .map(|w| w.max(0.0))
            .collect();
        let total: f64 = raw.iter().sum();
        let weights: Vec<f64> = if total > 0.0 {
            raw.iter().map(|w| w / total).collect()
        } else {
            // mu = 1 of lambda = 1 or 2: ln(1.5) - ln 1 > 0, so only lambda = 1 gets here.
            (0..lambda)
                .map(|i| if i == 0 { 1.0 } else { 0.0 })
                .collect()
        };
        let mu_eff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();
        let cc = (4.0 + mu_eff / nf) / (nf + 4.0 + 2.0 * mu_eff / nf);
        let cs = (mu_eff + 2.0) / (nf + mu_eff + 5.0);
        let c1 = 2.0 / ((nf + 1.3).powi(2) + mu_eff);
        let cmu =
            (1.0 - c1).min(2.0 * (mu_eff - 2.0 + 1.0 / mu_eff) / ((nf + 2.0).powi(2) + mu_eff));
        let damps = 1.0 + 2.0 * (((mu_eff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + cs;
        let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        Self {
            weights,
            cc,
            cs,
            c1,
            cmu: cmu.max(0.0),
            damps,
            chi_n,
        }
    }

    /// Whether C is decomposed again `elapsed` generations after the last
    /// time: Hansen's lazy update counts evaluations (the tutorial's
    /// `counteval - eigeneval > lambda / (c1 + cmu) / n / 10`), lambda a
    /// generation, so it is due once `elapsed * lambda` passes that, every
    /// 3rd generation at n = 240 and lambda = 20 (47.7 evaluations).
    fn eigen_due(&self, elapsed: u64, n: usize, lambda: usize) -> bool {
        let evaluations = lambda as f64 / ((self.c1 + self.cmu) * n as f64 * 10.0);
        elapsed as f64 * lambda as f64 > evaluations
    }
}

/// The whole state of a CMA-ES run (what a checkpoint holds), in scaled units.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CmaesState {
    /// The mean m.
    pub mean: Vec<f64>,
    /// The step size sigma.
    pub sigma: f64,
    /// The covariance C, n x n (symmetric; column-major).
    pub covariance: Vec<f64>,
    /// The evolution path of C, p_c.
    pub path_c: Vec<f64>,
    /// The evolution path of sigma, p_sigma.
    pub path_sigma: Vec<f64>,
    /// B of C = B D^2 B^T at the last eigendecomposition (column-major).
    pub eigenvectors: Vec<f64>,
    /// D: the square roots of C's eigenvalues then.
    pub axis_lengths: Vec<f64>,
    /// Updates done (generations told).
    pub updates: u64,
    /// `updates` at the last eigendecomposition.
    pub decomposed_at: u64,
}

impl CmaesState {
    /// The start: mean at `start`, sigma_0, C = I.
    pub fn new(config: &CmaesConfig, start: &Genome) -> Self {
        let scales = gene_scales(start.shape, config.weight_scale, config.bias_scale);
        let n = scales.len();
        let identity = DMatrix::<f64>::identity(n, n);
        Self {
            mean: point_of(start, &scales),
            sigma: config.sigma0,
            covariance: identity.as_slice().to_vec(),
            path_c: vec![0.0; n],
            path_sigma: vec![0.0; n],
            eigenvectors: identity.as_slice().to_vec(),
            axis_lengths: vec![1.0; n],
            updates: 0,
            decomposed_at: 0,
        }
    }

    fn n(&self) -> usize {
        self.mean.len()
    }

    /// `lambda` samples m + sigma B D z, z ~ N(0, I).
    pub fn ask<R: Rng>(
        &self,
        config: &CmaesConfig,
        shape: Shape,
        lambda: usize,
        rng: &mut R,
    ) -> Vec<Genome> {
        let n = self.n();
        let scales = gene_scales(shape, config.weight_scale, config.bias_scale);
        let b = DMatrix::from_column_slice(n, n, &self.eigenvectors);
        let d = DVector::from_column_slice(&self.axis_lengths);
        let m = DVector::from_column_slice(&self.mean);
        (0..lambda)
            .map(|_| {
                let z = DVector::from_fn(n, |_, _| rng.sample::<f64, _>(StandardNormal));
                let x = &m + (&b * d.component_mul(&z)) * self.sigma;
                genome_at(shape, x.iter().copied(), &scales)
            })
            .collect()
    }

    /// The update from the ranked `population` (the samples of [`Self::ask`]
    /// as they were played).
    pub fn tell(&mut self, config: &CmaesConfig, population: &[Genome], standing: &Standing) {
        let n = self.n();
        let lambda = population.len();
        let k = Constants::new(n, lambda, config.mu(lambda));
        let scales = gene_scales(population[0].shape, config.weight_scale, config.bias_scale);
        let m = DVector::from_column_slice(&self.mean);
        // Each candidate's step y = (x - m) / sigma, as played (f32 genes).
        let steps: Vec<DVector<f64>> = population
            .iter()
            .map(|g| (DVector::from_vec(point_of(g, &scales)) - &m) / self.sigma)
            .collect();
        let w = standing.utilities(&k.weights);
        // Tied places share their weights, which spreads them: the paths'
        // normalisation takes the variance effective number of the weights
        // used (1 / sum w^2, lambda when all tie), so y_w scaled by it is
        // N(0, C) under random selection and a tie moves sigma by nothing
        // systematic. The untied mu_eff kept the scale of fewer, larger
        // weights and shrank sigma whenever the ranking tied.
        let mu_eff = 1.0 / w.iter().map(|x| x * x).sum::<f64>();
        let mut y_w = DVector::<f64>::zeros(n);
        for (y, &wc) in steps.iter().zip(&w) {
            if wc != 0.0 {
                y_w.axpy(wc, y, 1.0);
            }
        }
        let mean = &m + &y_w * self.sigma;
        // C^(-1/2) y_w = B D^-1 B^T y_w.
        let b = DMatrix::from_column_slice(n, n, &self.eigenvectors);
        let d = DVector::from_column_slice(&self.axis_lengths);
        let inv_sqrt_c_y = &b * (b.tr_mul(&y_w).component_div(&d));
        let mut ps = DVector::from_column_slice(&self.path_sigma);
        ps = ps * (1.0 - k.cs) + inv_sqrt_c_y * (k.cs * (2.0 - k.cs) * mu_eff).sqrt();
        // Saturating: a forged `updates` of u64::MAX goes on (t is capped below).
        self.updates = self.updates.saturating_add(1);
        let ps_norm = ps.norm();
        let h_sigma = ps_norm
            / (1.0 - (1.0 - k.cs).powi(2 * self.updates.min(1 << 20) as i32)).sqrt()
            / k.chi_n
            < 1.4 + 2.0 / (n as f64 + 1.0);
        let h = if h_sigma { 1.0 } else { 0.0 };
        let mut pc = DVector::from_column_slice(&self.path_c);
        pc = pc * (1.0 - k.cc) + &y_w * (h * (k.cc * (2.0 - k.cc) * mu_eff).sqrt());
        let mut c = DMatrix::from_column_slice(n, n, &self.covariance);
        let keep = 1.0 - k.c1 - k.cmu + (1.0 - h) * k.c1 * k.cc * (2.0 - k.cc);
        c *= keep;
        c.ger(k.c1, &pc, &pc, 1.0);
        for (y, &wc) in steps.iter().zip(&w) {
            if wc != 0.0 {
                c.ger(k.cmu * wc, y, y, 1.0);
            }
        }
        self.sigma *= ((k.cs / k.damps) * (ps_norm / k.chi_n - 1.0)).exp();
        // A step size past these is a diverged or collapsed search; keep it finite.
        self.sigma = self.sigma.clamp(1e-12, 1e6);
        // A weighted mean of points within the bound, but for rounding: kept there.
        self.mean = mean
            .iter()
            .map(|m| m.clamp(-bounds::MAX_POINT, bounds::MAX_POINT))
            .collect();
        self.path_sigma = ps.as_slice().to_vec();
        self.path_c = pc.as_slice().to_vec();
        if k.eigen_due(self.updates - self.decomposed_at, n, lambda) {
            // Symmetric by construction; make it exactly so for the solver.
            let c = (&c + c.transpose()) * 0.5;
            let eigen = SymmetricEigen::new(c.clone());
            let largest = eigen.eigenvalues.max().max(f64::MIN_POSITIVE);
            // Round-off can leave a tiny eigenvalue <= 0: floor it.
            self.axis_lengths = eigen
                .eigenvalues
                .iter()
                .map(|&e| e.max(largest * 1e-20).sqrt())
                .collect();
            self.eigenvectors = eigen.eigenvectors.as_slice().to_vec();
            self.covariance = c.as_slice().to_vec();
            self.decomposed_at = self.updates;
        } else {
            self.covariance = c.as_slice().to_vec();
        }
    }

    /// Why a loaded state cannot go on with `genes` genes: a value outside
    /// the bounds that keep every later update finite (`strategy::bounds`).
    pub fn problem(&self, genes: usize) -> Option<String> {
        use bounds::*;
        let nn = genes * genes;
        bounded_problem("mean", &self.mean, genes, -MAX_POINT, MAX_POINT)
            .or_else(|| number_problem("sigma", self.sigma, MIN_SIGMA, MAX_SCALE))
            .or_else(|| {
                let c = MAX_COVARIANCE;
                bounded_problem("covariance", &self.covariance, nn, -c, c)
            })
            .or_else(|| bounded_problem("path_c", &self.path_c, genes, -MAX_PATH_C, MAX_PATH_C))
            .or_else(|| {
                let p = MAX_PATH_SIGMA;
                bounded_problem("path_sigma", &self.path_sigma, genes, -p, p)
            })
            .or_else(|| {
                let e = MAX_EIGENVECTOR;
                bounded_problem("eigenvectors", &self.eigenvectors, nn, -e, e)
            })
            .or_else(|| {
                bounded_problem(
                    "axis_lengths",
                    &self.axis_lengths,
                    genes,
                    MIN_AXIS,
                    MAX_AXIS,
                )
            })
            .or_else(|| {
                (self.decomposed_at > self.updates).then(|| {
                    format!(
                        "`decomposed_at` {} is past `updates` {}",
                        self.decomposed_at, self.updates
                    )
                })
            })
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_functions::{rastrigin, sphere, start_point};
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// Minimizes `f` for `generations` from `start` (unit scales): the best
    /// value of the last generation.
    fn minimize(
        f: fn(&[f64]) -> f64,
        start: f64,
        sigma0: f64,
        generations: u64,
    ) -> (f64, CmaesState) {
        let shape = Shape::new(6).unwrap();
        let config = CmaesConfig {
            sigma0,
            weight_scale: 1.0,
            bias_scale: 1.0,
            ..Default::default()
        };
        let start = start_point(shape, start);
        let mut state = CmaesState::new(&config, &start);
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut best = f64::INFINITY;
        for _ in 0..generations {
            let population = state.ask(&config, shape, 20, &mut rng);
            let values: Vec<f64> = population
                .iter()
                .map(|g| f(&point_of(g, &[1.0; 240])))
                .collect();
            let mut order: Vec<usize> = (0..values.len()).collect();
            order.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
            best = values[order[0]];
            state.tell(&config, &population, &Standing::strict(order));
        }
        (best, state)
    }

    #[test]
    fn hansen_s_constants_for_the_default_network() {
        // n = 240, lambda = 20 (4 + floor(3 ln 240)), mu = 10, by hand.
        assert_eq!(4 + (3.0 * 240f64.ln()).floor() as usize, 20);
        let k = Constants::new(240, 20, 10);
        assert_eq!(k.weights.iter().filter(|&&w| w > 0.0).count(), 10);
        assert!((k.weights.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        // w_i ~ ln(10.5) - ln i: w_1 / w_10 = ln 10.5 / ln 1.05.
        assert!((k.weights[0] / k.weights[9] - 10.5f64.ln() / 1.05f64.ln()).abs() < 1e-9);
        let mu_eff = 1.0 / k.weights.iter().map(|w| w * w).sum::<f64>();
        assert!((mu_eff - 5.9388).abs() < 1e-4, "{mu_eff}");
        assert!((k.cs - (mu_eff + 2.0) / (245.0 + mu_eff)).abs() < 1e-15);
        assert!((k.c1 - 2.0 / (241.3f64.powi(2) + mu_eff)).abs() < 1e-15);
        assert!((k.chi_n - 15.4758).abs() < 1e-4, "{}", k.chi_n);
        // The eigendecomposition by evaluations: lambda / (c1 + cmu) / n / 10 =
        // 20 / (1.7459e-4 * 2400) = 47.7 evaluations, so after 3 generations
        // of 20 (60 > 47.7), not 2 (40).
        assert!((k.c1 + k.cmu - 1.74595e-4).abs() < 1e-8, "{}", k.c1 + k.cmu);
        assert!(!k.eigen_due(2, 240, 20) && k.eigen_due(3, 240, 20));
    }

    #[test]
    fn the_state_round_trips_through_json_across_eigendecompositions() {
        // Hidden 0 (72 genes) and lambda 10: an eigendecomposition every 2nd
        // generation (10 / (c1 + cmu) / 720 = 15.2 evaluations). A copy read
        // back from JSON after generation 15 goes on bit for bit with the original.
        let shape = Shape::new(0).unwrap();
        let config = CmaesConfig {
            weight_scale: 1.0,
            bias_scale: 1.0,
            sigma0: 0.3,
            ..Default::default()
        };
        let start = Genome::from_genes(shape, vec![1.0; shape.genes()]).unwrap();
        let step = |state: &mut CmaesState, g: u64| {
            let mut rng = ChaCha8Rng::seed_from_u64(g);
            let population = state.ask(&config, shape, 10, &mut rng);
            let values: Vec<f64> = population
                .iter()
                .map(|x| sphere(&point_of(x, &[1.0; 72])))
                .collect();
            let mut order: Vec<usize> = (0..10).collect();
            order.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
            state.tell(&config, &population, &Standing::strict(order));
        };
        let mut state = CmaesState::new(&config, &start);
        for g in 0..15 {
            step(&mut state, g);
        }
        let text = serde_json::to_string(&state).unwrap();
        let mut copy: CmaesState = serde_json::from_str(&text).unwrap();
        assert_eq!(copy, state);
        let mut decompositions = 0;
        for g in 15..60 {
            let before = state.decomposed_at;
            step(&mut state, g);
            step(&mut copy, g);
            decompositions += usize::from(state.decomposed_at != before);
        }
        assert!(decompositions >= 3, "{decompositions}");
        assert_eq!(copy, state);
        assert!(state.problem(72).is_none());
    }

    #[test]
    fn a_ranking_that_ties_everyone_leaves_sigma_where_it_was() {
        // All 20 tied for 300 generations: the ranking says nothing, so sigma
        // should wander without a trend (log sigma a random walk of mean about
        // 0). With the untied mu_eff (5.94) scaling weights that the tie spread
        // over all 20, ||p_s|| ran short of E||N(0, I)|| and sigma fell by
        // about 50x (issue 36 item 6: "sigma x 0.02 over 300 generations").
        let shape = Shape::new(6).unwrap();
        let config = CmaesConfig::default();
        let start = Genome::from_genes(shape, vec![0.0; shape.genes()]).unwrap();
        let mut state = CmaesState::new(&config, &start);
        let sigma0 = state.sigma;
        for g in 0..300 {
            let mut rng = ChaCha8Rng::seed_from_u64(1000 + g);
            let population = state.ask(&config, shape, 20, &mut rng);
            let all_tied = Standing::new((0..20).collect(), |_, _| true);
            state.tell(&config, &population, &all_tied);
        }
        let ratio = state.sigma / sigma0;
        assert!((0.5..2.0).contains(&ratio), "sigma x {ratio}");
    }

    #[test]
    fn cmaes_solves_the_240_dimensional_sphere() {
        // From all ones (f = 240) to within 1e-3 of the optimum 0 in 600
        // generations of 20 (random search of that budget stays near 240).
        let (best, state) = minimize(sphere, 1.0, 0.5, 600);
        assert!(best < 1e-3 * 240.0, "best {best}");
        assert!(state.sigma < 0.05, "sigma {}", state.sigma);
    }

    #[test]
    fn cmaes_improves_the_240_dimensional_rastrigin() {
        // From a point drawn uniformly in the usual domain [-5.12, 5.12]^240
        // (f about 240 (E x^2 + 10) = 4 500) to below 70% of its value in 600
        // generations of 20, sigma_0 = 2 (Hansen: a fifth of the domain).
        let start = rastrigin(&point_of(
            &start_point(Shape::new(6).unwrap(), -1.0),
            &[1.0; 240],
        ));
        assert!((4000.0..5000.0).contains(&start), "{start}");
        let (best, _) = minimize(rastrigin, -1.0, 2.0, 600);
        assert!(best < 0.7 * start, "best {best} of {start}");
    }
}
