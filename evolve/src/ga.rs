//! The paper's genetic algorithm (SPEC 6).
//!
//! From a ranked population of n (best first) the next generation is, in this
//! order: the elite (15%) kept as they are; a random selection (12%) by
//! roulette wheel on rank, each pick the most different of 5 drawn
//! candidates; mutants (20%) of the survivors; crossover children (48%) of the
//! survivors; fresh random genomes (5%). The survivors are the elite plus the
//! selected. Counts are the largest-remainder rounding of n x percentage, with
//! at least one elite, so they add up to n exactly for every n >= 2.

use rand::Rng;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::genome::Genome;
use crate::network::Shape;

/// Settings of the GA. The fractions are the paper's percentages.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GaConfig {
    /// Best fraction kept unchanged (paper: 15%). At least one is always kept.
    pub elite: f64,
    /// Fraction picked by roulette wheel on rank with the diversity pick (12%).
    pub selected: f64,
    /// Fraction of mutated copies of survivors (20%).
    pub mutants: f64,
    /// Fraction of crossover children of survivors (48%).
    pub children: f64,
    /// Fraction of fresh random genomes (5%).
    pub fresh: f64,
    /// Roulette draws per selection pick; the one most different (L1 to the
    /// survivors so far) is taken (paper/SPEC: 5).
    pub selection_candidates: usize,
    /// Survivors drawn as father candidates; the most different from the mother wins.
    pub father_candidates: usize,
    /// Chance of each gene to be mutated in a mutant. 0.05 changes about 12 of
    /// the 240 genes of the default network: a local step that keeps most of
    /// the parent's behaviour. At least one gene is always changed.
    pub mutation_rate: f64,
    /// Standard deviation of the Gaussian added to a mutated weight. 0.3 is
    /// three times the initial weight range: one mutation can switch an input's
    /// influence on an output on or off, which is what the first guidelines
    /// (turn to the ball, run, kick) need.
    pub mutation_sigma: f64,
    /// Standard deviation of the Gaussian added to a mutated bias, in output
    /// units (dash -100..100, turn and kick direction -180..180).
    pub bias_mutation_sigma: f64,
    /// Fresh weights are uniform in [-weight_range, weight_range]. The inputs
    /// are raw distances and angles (tens of metres and degrees) and a neuron
    /// sums 13 of them, so 0.1 keeps a fresh network mostly unsaturated; with
    /// 1.0 nearly every output sits at +-180 and evolution starts much slower.
    /// 0 starts from the minimal network (every weight zero, only the biases
    /// drawn), so mutations switch single connections on one at a time: the
    /// `chase` preset uses it.
    pub weight_range: f64,
    /// Fresh biases are uniform in [-bias_range, bias_range]: 100 spans the
    /// whole dash and kick-power range, so a random player can stand, run or kick.
    pub bias_range: f64,
    /// Mutated biases stay in [-bias_limit, bias_limit]. A bias far past the
    /// output range (dash +-100, angles +-180) is saturated: it drifts without
    /// effect and a later mutation can no longer flip the output's sign (one
    /// run's dash bias drifted to -1 100). Default 1e6 (only
    /// overflow guarded); the `chase` preset uses 360.
    pub bias_limit: f64,
    /// Islands the population is bred in (1: one population, the paper's).
    /// The generation is still ranked as a whole; each island (a contiguous
    /// range of equal size) breeds only from its own members, so a run
    /// explores `islands` basins at once instead of all converging on the
    /// first one found (a team running backwards into the ball, say).
    pub islands: usize,
    /// Every k generations each island's best replaces the last genome of
    /// the next island (a ring); 0: never.
    pub migration_interval: u64,
    /// Every k generations each island's best plays `recolonize_games` games
    /// against the generation's opponents, and the worse half of the islands
    /// are replaced by copies of the best island's next generation (they then
    /// breed on with their own random streams); 0: never. An island that
    /// settled in a poor basin (a team running backwards into the ball) costs
    /// at most k generations, and the basin that works gets every island's
    /// games. Needs islands >= 2 and opponents (the games are against them).
    pub recolonize_interval: u64,
    /// Games each island's best plays against each opponent to judge its island
    /// (sides alternating; the same seeds for every island).
    pub recolonize_games: usize,
    /// Restart: at the first judging `restart_after` or more generations
    /// after the run (re)started, a run none of whose islands has reached a
    /// weakest-matchup score (an island best's mean margin in goals against
    /// the opponent it does worst against) of `restart_margin` at a judging
    /// since draws a fresh population and starts again; 0: never. A run
    /// settles in its basin within a few hundred generations, and one that
    /// beats every opponent shows it by then, so a failed start costs about
    /// `restart_after` generations instead of the whole run. Needs the GA and
    /// `recolonize_interval` (the judging games).
    pub restart_after: u64,
    /// The weakest-matchup score (goals a game) that keeps a start from a
    /// restart once an island reaches it at a judging. Default 1: a start
    /// whose best beats chase by a few tenths of a goal a game (it wins about
    /// half its games) is restarted too.
    pub restart_margin: f64,
    /// An earlier way out: from half of `restart_after` generations into a
    /// start, a judging at which no island's best reaches this
    /// weakest-matchup score (goals a game) restarts it then. The starts that
    /// end beating every opponent are rarely far behind at half time, and the
    /// ones that fail mostly are: a failed start cost about 260 generations
    /// instead of 400 on the starts measured (docs/sos-evolve.md).
    /// None (the default): no early restart; nor with `restart_after` 0.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub restart_early_margin: Option<f64>,
    /// The champion (`champion.json`) is the best team the judgings have
    /// seen, not the last generation's: at every judging the kept champion
    /// plays the islands' bests' games (the same seeds), and the best
    /// island's best replaces it when it scores higher, against at least as
    /// many rungs of `opponents.ladder`. Islands drift after their best
    /// judging, and on the games of one judging a lucky score does not stay
    /// kept. Changes nothing but the champion. Needs `recolonize_interval`.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub keep_best: bool,
}

impl Default for GaConfig {
    fn default() -> Self {
        Self {
            elite: 0.15,
            selected: 0.12,
            mutants: 0.20,
            children: 0.48,
            fresh: 0.05,
            selection_candidates: 5,
            father_candidates: 3,
            mutation_rate: 0.05,
            mutation_sigma: 0.3,
            bias_mutation_sigma: 300.0,
            weight_range: 0.1,
            bias_range: 100.0,
            bias_limit: 1e6,
            islands: 1,
            migration_interval: 50,
            recolonize_interval: 0,
            recolonize_games: 10,
            restart_after: 0,
            restart_margin: 1.0,
            restart_early_margin: None,
            keep_best: false,
        }
    }
}

/// A GA setting out of range.
#[derive(Clone, Debug, Error, PartialEq)]
#[error("invalid GA option `ga.{option}` = {value}: expected {allowed}")]
pub struct GaConfigError {
    pub option: &'static str,
    pub value: String,
    pub allowed: &'static str,
}

/// How many of each kind make the next generation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Counts {
    pub elite: usize,
    pub selected: usize,
    pub mutants: usize,
    pub children: usize,
    pub fresh: usize,
}

impl Counts {
    pub fn total(&self) -> usize {
        self.elite + self.selected + self.mutants + self.children + self.fresh
    }

    pub fn survivors(&self) -> usize {
        self.elite + self.selected
    }
}

/// Fractions are turned into integer parts per million so the rounding is exact.
const PARTS: u64 = 1_000_000;

impl GaConfig {
    pub fn validate(&self) -> Result<(), GaConfigError> {
        let fractions = [
            ("elite", self.elite),
            ("selected", self.selected),
            ("mutants", self.mutants),
            ("children", self.children),
            ("fresh", self.fresh),
        ];
        for (option, v) in fractions {
            if !(0.0..=1.0).contains(&v) {
                return Err(GaConfigError {
                    option,
                    value: v.to_string(),
                    allowed: "a fraction in [0, 1]",
                });
            }
        }
        let sum: f64 = fractions.iter().map(|f| f.1).sum();
        if (sum - 1.0).abs() > 1e-6 {
            return Err(GaConfigError {
                option: "elite + selected + mutants + children + fresh",
                value: sum.to_string(),
                allowed: "fractions that add up to 1 (paper: 0.15 + 0.12 + 0.20 + 0.48 + 0.05)",
            });
        }
        if self.selection_candidates == 0 {
            return Err(GaConfigError {
                option: "selection_candidates",
                value: "0".into(),
                allowed: "an integer >= 1",
            });
        }
        if self.father_candidates == 0 {
            return Err(GaConfigError {
                option: "father_candidates",
                value: "0".into(),
                allowed: "an integer >= 1",
            });
        }
        if !(0.0..=1.0).contains(&self.mutation_rate) {
            return Err(GaConfigError {
                option: "mutation_rate",
                value: self.mutation_rate.to_string(),
                allowed: "a probability in [0, 1]",
            });
        }
        // Zero fresh weights are allowed: the minimal network evolution grows from.
        if !(self.weight_range.is_finite() && (0.0..1e30).contains(&self.weight_range)) {
            return Err(GaConfigError {
                option: "weight_range",
                value: self.weight_range.to_string(),
                allowed: "a finite number >= 0",
            });
        }
        for (option, v) in [
            ("mutation_sigma", self.mutation_sigma),
            ("bias_mutation_sigma", self.bias_mutation_sigma),
            ("bias_range", self.bias_range),
            ("bias_limit", self.bias_limit),
        ] {
            if !(v.is_finite() && v > 0.0 && v < 1e30) {
                return Err(GaConfigError {
                    option,
                    value: v.to_string(),
                    allowed: "a finite number > 0",
                });
            }
        }
        if !(self.restart_margin.is_finite() && self.restart_margin.abs() < 1e6) {
            return Err(GaConfigError {
                option: "restart_margin",
                value: self.restart_margin.to_string(),
                allowed: "a finite number of goals, -1e6 < m < 1e6",
            });
        }
        if let Some(m) = self.restart_early_margin {
            if !(m.is_finite() && m.abs() < 1e6) {
                return Err(GaConfigError {
                    option: "restart_early_margin",
                    value: m.to_string(),
                    allowed: "a finite number of goals, -1e6 < m < 1e6",
                });
            }
        }
        if !(1..=1024).contains(&self.islands) {
            return Err(GaConfigError {
                option: "islands",
                value: self.islands.to_string(),
                allowed: "an integer in 1..=1024 that divides the population",
            });
        }
        if !(1..=64).contains(&self.recolonize_games) {
            return Err(GaConfigError {
                option: "recolonize_games",
                value: self.recolonize_games.to_string(),
                allowed: "an integer in 1..=64",
            });
        }
        if self.bias_limit < self.bias_range {
            return Err(GaConfigError {
                option: "bias_limit",
                value: self.bias_limit.to_string(),
                allowed: "a number >= ga.bias_range (fresh biases lie inside the limit)",
            });
        }
        Ok(())
    }

    /// The counts for a population of `n`: largest-remainder rounding of
    /// n x fraction (ties to the earlier kind), then at least one elite (taken
    /// from the largest other kind). They add up to n for every n >= 1.
    pub fn counts(&self, n: usize) -> Counts {
        let weights = [
            self.elite,
            self.selected,
            self.mutants,
            self.children,
            self.fresh,
        ]
        .map(|f| (f * PARTS as f64).round() as u64);
        let total: u64 = weights.iter().sum::<u64>().max(1);
        let n64 = n as u64;
        let mut c = weights.map(|w| (n64 * w / total) as usize);
        let rem = weights.map(|w| n64 * w % total);
        let mut left = n - c.iter().sum::<usize>();
        let mut order: Vec<usize> = (0..5).collect();
        order.sort_by(|&a, &b| rem[b].cmp(&rem[a]).then(a.cmp(&b)));
        for &k in order.iter().cycle() {
            if left == 0 {
                break;
            }
            c[k] += 1;
            left -= 1;
        }
        if c[0] == 0 && n > 0 {
            // Take from the largest of the others (ties: children, mutants, fresh, selected).
            let from = [3, 2, 4, 1]
                .into_iter()
                .max_by_key(|&k| (c[k], [0, 1, 3, 4, 2][k]))
                .expect("four kinds");
            c[from] -= 1;
            c[0] = 1;
        }
        Counts {
            elite: c[0],
            selected: c[1],
            mutants: c[2],
            children: c[3],
            fresh: c[4],
        }
    }

    /// A fresh random genome: weights uniform in +-weight_range, biases in +-bias_range.
    pub fn random_genome<R: Rng>(&self, shape: Shape, rng: &mut R) -> Genome {
        let n = shape.neurons();
        let (w, b) = (self.weight_range as f32, self.bias_range as f32);
        let mut genome = Genome::zeros(shape);
        for row in genome.genes.chunks_exact_mut(n + 1) {
            if w > 0.0 {
                for g in &mut row[..n] {
                    *g = rng.random_range(-w..=w);
                }
            }
            row[n] = rng.random_range(-b..=b);
        }
        genome
    }

    /// A mutated copy: each gene with `mutation_rate` (at least one gene)
    /// gets Gaussian noise of `mutation_sigma` (`bias_mutation_sigma` for biases).
    pub fn mutate<R: Rng>(&self, parent: &Genome, rng: &mut R) -> Genome {
        let mut child = parent.clone();
        let len = child.shape.row_len();
        let mut changed = false;
        for i in 0..child.genes.len() {
            if rng.random::<f64>() < self.mutation_rate {
                self.perturb(&mut child.genes[i], i % len == len - 1, rng);
                changed = true;
            }
        }
        if !changed {
            let i = rng.random_range(0..child.genes.len());
            self.perturb(&mut child.genes[i], i % len == len - 1, rng);
        }
        child
    }

    fn perturb<R: Rng>(&self, gene: &mut f32, is_bias: bool, rng: &mut R) {
        let sigma = if is_bias {
            self.bias_mutation_sigma
        } else {
            self.mutation_sigma
        };
        let v = *gene as f64 + sigma * gaussian(rng);
        // Keep genes finite and far from overflow (a weight past 1e6 is saturated anyway).
        let limit = if is_bias {
            self.bias_limit.min(1e6)
        } else {
            1e6
        };
        *gene = v.clamp(-limit, limit) as f32;
    }

    /// Neuron-block crossover: every non-input neuron's row (incoming weights
    /// and bias) comes whole from the mother or the father, 50:50.
    pub fn crossover<R: Rng>(&self, mother: &Genome, father: &Genome, rng: &mut R) -> Genome {
        let mut child = mother.clone();
        let len = child.shape.row_len();
        for (row, from) in child
            .genes
            .chunks_exact_mut(len)
            .zip(father.genes.chunks_exact(len))
        {
            if rng.random::<bool>() {
                row.copy_from_slice(from);
            }
        }
        child
    }

    /// The next generation from `ranked` (best first), ordered elite,
    /// selected, mutants, children, fresh. Provenance is cleared.
    /// The next population bred in islands, one random stream each (`rngs`,
    /// as many as `islands`): island i is `population[i*m..(i+1)*m]`, bred by
    /// [`Self::next_generation`] from its members in the generation's order
    /// (`order`: indices, best first) into the same range; then, if
    /// `generation + 1` is a multiple of `migration_interval`, each island's
    /// best (its first elite) replaces the last genome of island i+1 (mod
    /// islands).
    pub fn next_generation_islands<R: Rng>(
        &self,
        population: &[Genome],
        order: &[usize],
        generation: u64,
        rngs: &mut [R],
    ) -> Vec<Genome> {
        let islands = rngs.len();
        let m = population.len() / islands;
        assert_eq!(
            m * islands,
            population.len(),
            "islands must divide the population"
        );
        let mut next = Vec::with_capacity(population.len());
        for (island, rng) in rngs.iter_mut().enumerate() {
            let members = island * m..(island + 1) * m;
            let ranked: Vec<&Genome> = order
                .iter()
                .filter(|i| members.contains(i))
                .map(|&i| &population[i])
                .collect();
            next.extend(self.next_generation(&ranked, rng));
        }
        if self.migration_interval > 0 && (generation + 1).is_multiple_of(self.migration_interval) {
            let bests: Vec<Genome> = (0..islands).map(|i| next[i * m].clone()).collect();
            for (i, best) in bests.into_iter().enumerate() {
                next[((i + 1) % islands) * m + m - 1] = best;
            }
        }
        next
    }

    /// Whether the islands are judged and the worse half recolonized after
    /// ranking generation `generation` (0-based).
    pub fn recolonizes(&self, generation: u64) -> bool {
        self.islands >= 2
            && self.recolonize_interval > 0
            && (generation + 1).is_multiple_of(self.recolonize_interval)
    }

    /// Replaces the worse half of the islands of `next` (islands contiguous,
    /// of equal size) by copies of the best island, judged by `scores` (one
    /// per island, higher is better; ties go to the lower island index).
    /// Returns the island order, best first.
    pub fn recolonize(next: &mut [Genome], scores: &[f64]) -> Vec<usize> {
        let islands = scores.len();
        let m = next.len() / islands;
        assert_eq!(
            m * islands,
            next.len(),
            "islands must divide the population"
        );
        let mut order: Vec<usize> = (0..islands).collect();
        order.sort_by(|&a, &b| scores[b].total_cmp(&scores[a]).then(a.cmp(&b)));
        let best = order[0];
        let source: Vec<Genome> = next[best * m..(best + 1) * m].to_vec();
        for &worse in &order[islands - islands / 2..] {
            next[worse * m..(worse + 1) * m].clone_from_slice(&source);
        }
        order
    }

    pub fn next_generation<R: Rng>(&self, ranked: &[&Genome], rng: &mut R) -> Vec<Genome> {
        let n = ranked.len();
        assert!(n >= 1, "an empty population");
        let shape = ranked[0].shape;
        let c = self.counts(n);
        let mut chosen = vec![false; n];
        let mut survivors: Vec<Genome> = Vec::with_capacity(c.survivors());
        for (i, g) in ranked.iter().take(c.elite).enumerate() {
            chosen[i] = true;
            survivors.push((*g).clone());
        }
        // Random selection: roulette on rank weight n - rank among those not
        // yet chosen; of `selection_candidates` draws the one whose smallest L1
        // distance to the survivors is largest (earliest draw on ties).
        for _ in 0..c.selected {
            let mut best: Option<(usize, f64)> = None;
            for _ in 0..self.selection_candidates {
                let i = roulette(&chosen, rng);
                let d = survivors
                    .iter()
                    .map(|s| s.l1_distance(ranked[i]))
                    .fold(f64::INFINITY, f64::min);
                if best.is_none_or(|(_, bd)| d > bd) {
                    best = Some((i, d));
                }
            }
            let (i, _) = best.expect("at least one candidate");
            chosen[i] = true;
            survivors.push(ranked[i].clone());
        }
        let mut next = survivors.clone();
        for _ in 0..c.mutants {
            let parent = &survivors[rng.random_range(0..survivors.len())];
            next.push(self.mutate(parent, rng));
        }
        for _ in 0..c.children {
            let m = rng.random_range(0..survivors.len());
            let mut father: Option<(usize, f64)> = None;
            for _ in 0..self.father_candidates {
                let f = if survivors.len() > 1 {
                    // Any survivor but the mother.
                    let k = rng.random_range(0..survivors.len() - 1);
                    if k >= m {
                        k + 1
                    } else {
                        k
                    }
                } else {
                    m
                };
                let d = survivors[m].l1_distance(&survivors[f]);
                if father.is_none_or(|(_, bd)| d > bd) {
                    father = Some((f, d));
                }
            }
            let (f, _) = father.expect("at least one candidate");
            next.push(self.crossover(&survivors[m], &survivors[f], rng));
        }
        for _ in 0..c.fresh {
            next.push(self.random_genome(shape, rng));
        }
        for g in &mut next {
            g.provenance = Default::default();
        }
        debug_assert_eq!(next.len(), n);
        next
    }
}

/// A rank index drawn with weight n - rank among the ones not yet chosen
/// (from all of them when every one is chosen).
fn roulette<R: Rng>(chosen: &[bool], rng: &mut R) -> usize {
    let n = chosen.len();
    let all = chosen.iter().all(|&c| c);
    let weight = |i: usize| if all || !chosen[i] { (n - i) as u64 } else { 0 };
    let total: u64 = (0..n).map(weight).sum();
    let mut x = rng.random_range(0..total);
    for i in 0..n {
        let w = weight(i);
        if x < w {
            return i;
        }
        x -= w;
    }
    unreachable!("x < total")
}

/// A standard normal value (Box-Muller; rand 0.9 has no normal distribution without rand_distr).
fn gaussian<R: Rng>(rng: &mut R) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn counts_add_up_for_every_n() {
        let ga = GaConfig::default();
        for n in 2..=200 {
            let c = ga.counts(n);
            assert_eq!(c.total(), n, "n = {n}: {c:?}");
            assert!(c.elite >= 1, "n = {n}: {c:?}");
            // Each count is within one of its exact share (except the forced elite).
            for (count, f) in [
                (c.selected, ga.selected),
                (c.mutants, ga.mutants),
                (c.children, ga.children),
                (c.fresh, ga.fresh),
            ] {
                assert!(
                    (count as f64 - n as f64 * f).abs() < 1.0 + 1e-9,
                    "n = {n}: {c:?}"
                );
            }
        }
    }

    #[test]
    fn recolonize_copies_the_best_island_over_the_worse_half() {
        let shape = Shape::new(0).unwrap();
        // Four islands of two genomes; genome k has every gene equal to k.
        let mut next: Vec<Genome> = (0..8)
            .map(|k| {
                let mut g = Genome::zeros(shape);
                g.genes.iter_mut().for_each(|x| *x = k as f32);
                g
            })
            .collect();
        // Island 2 is best, then 0, then 3 and 1 tie: the lower index is better.
        let order = GaConfig::recolonize(&mut next, &[0.5, -1.0, 0.9, -1.0]);
        assert_eq!(order, vec![2, 0, 1, 3]);
        let first: Vec<f32> = next.iter().map(|g| g.genes[0]).collect();
        // Islands 1 and 3 (the worse half) now hold island 2's genomes 4 and 5.
        assert_eq!(first, vec![0.0, 1.0, 4.0, 5.0, 4.0, 5.0, 4.0, 5.0]);
        // With three islands the worse half is the one worst island.
        let mut three: Vec<Genome> = next[..6].to_vec();
        three
            .iter_mut()
            .enumerate()
            .for_each(|(k, g)| g.genes[0] = k as f32);
        let order = GaConfig::recolonize(&mut three, &[0.0, 1.0, -1.0]);
        assert_eq!(order, vec![1, 0, 2]);
        let first: Vec<f32> = three.iter().map(|g| g.genes[0]).collect();
        assert_eq!(first, vec![0.0, 1.0, 2.0, 3.0, 2.0, 3.0]);
        let ga = GaConfig {
            islands: 4,
            recolonize_interval: 50,
            ..Default::default()
        };
        assert!(!ga.recolonizes(48) && ga.recolonizes(49) && ga.recolonizes(99));
        assert!(!GaConfig::default().recolonizes(49));
        let bad = GaConfig {
            recolonize_games: 0,
            ..Default::default()
        };
        assert_eq!(bad.validate().unwrap_err().option, "recolonize_games");
    }

    #[test]
    fn paper_counts() {
        let ga = GaConfig::default();
        let c = ga.counts(100);
        assert_eq!(
            (c.elite, c.selected, c.mutants, c.children, c.fresh),
            (15, 12, 20, 48, 5)
        );
        let c = ga.counts(20);
        assert_eq!(
            (c.elite, c.selected, c.mutants, c.children, c.fresh),
            (3, 2, 4, 10, 1)
        );
        let c = ga.counts(2);
        assert_eq!(c.elite, 1);
        assert_eq!(c.total(), 2);
    }

    #[test]
    fn bad_fractions_are_rejected() {
        let ga = GaConfig {
            elite: 0.5,
            ..Default::default()
        };
        let e = ga.validate().unwrap_err();
        assert!(e.to_string().contains("add up to 1"), "{e}");
        let ga = GaConfig {
            mutation_sigma: -1.0,
            ..Default::default()
        };
        assert!(ga
            .validate()
            .unwrap_err()
            .to_string()
            .contains("mutation_sigma"));
    }

    #[test]
    fn next_generation_is_ordered_and_sized() {
        let ga = GaConfig::default();
        let shape = Shape::new(3).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for n in [2usize, 3, 7, 20, 50] {
            let pop: Vec<Genome> = (0..n).map(|_| ga.random_genome(shape, &mut rng)).collect();
            let ranked: Vec<&Genome> = pop.iter().collect();
            let next = ga.next_generation(&ranked, &mut rng);
            assert_eq!(next.len(), n);
            let c = ga.counts(n);
            // The elite are the best, unchanged and in order.
            for i in 0..c.elite {
                assert_eq!(next[i].genes, pop[i].genes);
            }
            // Selected are distinct members of the old population, not elite.
            for s in &next[c.elite..c.survivors()] {
                let idx = pop.iter().position(|p| p.genes == s.genes).unwrap();
                assert!(idx >= c.elite);
            }
            // Mutants differ from every survivor.
            for m in &next[c.survivors()..c.survivors() + c.mutants] {
                assert!(next[..c.survivors()].iter().all(|s| s.genes != m.genes));
            }
            // Children are made of whole rows of survivors.
            let len = shape.row_len();
            for ch in &next[c.survivors() + c.mutants..n - c.fresh] {
                for (r, row) in ch.genes.chunks_exact(len).enumerate() {
                    assert!(next[..c.survivors()].iter().any(|s| s.row(r) == row));
                }
            }
        }
    }

    #[test]
    fn islands_breed_from_their_own_members_and_migrate_in_a_ring() {
        let ga = GaConfig {
            islands: 2,
            migration_interval: 5,
            ..GaConfig::default()
        };
        ga.validate().unwrap();
        let shape = Shape::new(1).unwrap();
        // Island 0 holds genomes whose every gene is 1, island 1 genomes of -1:
        // breeding inside an island (crossover, selection, elites) keeps the
        // sign of every unmutated gene, and mutation changes only a few.
        let population: Vec<Genome> = (0..20)
            .map(|i| {
                let v = if i < 10 { 1.0 } else { -1.0 };
                Genome::from_genes(shape, vec![v; shape.genes()]).unwrap()
            })
            .collect();
        // The generation's order interleaves the islands: 19, 0, 18, 1, ...
        let order: Vec<usize> = (0..10).flat_map(|i| [19 - i, i]).collect();
        let sign = |g: &Genome| g.genes.iter().map(|&x| x.signum()).sum::<f32>();
        let mut rngs = [ChaCha8Rng::seed_from_u64(1), ChaCha8Rng::seed_from_u64(2)];
        // Not a migration generation (3 + 1 is not a multiple of 5).
        let next = ga.next_generation_islands(&population, &order, 3, &mut rngs);
        assert_eq!(next.len(), 20);
        let genes = shape.genes() as f32;
        // Fresh genomes (the last one of each island) are random: skip them.
        for (i, g) in next.iter().enumerate().filter(|(i, _)| i % 10 != 9) {
            let expected = if i < 10 { 1.0 } else { -1.0 };
            assert!(
                sign(g) * expected > 0.5 * genes,
                "genome {i}: {:?}",
                g.genes
            );
        }
        // Island 1's elite is its best in the order: genome 19 (all -1).
        assert!(next[10].genes.iter().all(|&x| x == -1.0));
        // A migration generation: island 0's best lands last in island 1 and back.
        let mut rngs = [ChaCha8Rng::seed_from_u64(1), ChaCha8Rng::seed_from_u64(2)];
        let migrated = ga.next_generation_islands(&population, &order, 4, &mut rngs);
        assert_eq!(migrated[19].genes, migrated[0].genes);
        assert_eq!(migrated[9].genes, migrated[10].genes);
        assert!(migrated[19].genes.iter().all(|&x| x == 1.0));
        // Otherwise the same streams breed the same islands.
        assert_eq!(migrated[..9], next[..9]);
    }

    #[test]
    fn a_zero_weight_range_starts_from_the_minimal_network() {
        let ga = GaConfig {
            weight_range: 0.0,
            ..GaConfig::default()
        };
        ga.validate().unwrap();
        let shape = Shape::new(6).unwrap();
        let g = ga.random_genome(shape, &mut ChaCha8Rng::seed_from_u64(1));
        let n = shape.neurons();
        for row in g.genes.chunks_exact(n + 1) {
            // Every weight exactly +0.0 (no -0.0 in the files), every bias drawn.
            assert!(row[..n].iter().all(|w| w.to_bits() == 0));
            assert!(row[n] != 0.0 && row[n].abs() <= 100.0);
        }
        let negative = GaConfig {
            weight_range: -0.1,
            ..GaConfig::default()
        };
        let err = negative.validate().unwrap_err().to_string();
        assert!(
            err.contains("ga.weight_range") && err.contains(">= 0"),
            "{err}"
        );
    }

    #[test]
    fn random_genomes_respect_ranges() {
        let ga = GaConfig::default();
        let shape = Shape::new(6).unwrap();
        let g = ga.random_genome(shape, &mut ChaCha8Rng::seed_from_u64(1));
        let n = shape.neurons();
        for row in g.genes.chunks_exact(n + 1) {
            assert!(row[..n].iter().all(|w| w.abs() <= 0.1));
            assert!(row[n].abs() <= 100.0);
        }
    }
}
