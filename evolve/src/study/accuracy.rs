//! Ranking accuracy: how close a cheap ranking of a population (Swiss, random
//! pairing, TrueSkill pairing) comes to a long round robin of the same
//! population, and how that changes with the games it spends.
//!
//! The reference is `reference_round_robins` round robins of the population
//! pooled (points and wins summed), each with its own seed (none of them the
//! seed the measured rankings play with). Each cheap ranking is measured
//! after every round (after r rounds it is the ranking a tournament of r
//! rounds gives, since pairings depend only on earlier rounds), so one
//! tournament gives its accuracy at floor(n/2), 2 floor(n/2), ... games. A
//! single round robin with another seed, the paper's baseline, is measured
//! the same way: the top of the games axis.
//!
//! Measures, each against the reference:
//! - Kendall tau-b between the two rankings' score keys, ties kept as ties
//!   (Swiss: points, Buchholz, extended Buchholz; random pairing: points;
//!   TrueSkill: rating mean, conservative rating; round robin: points, wins).
//!   Generation order, the last tie-break of every ranking, is left out: it
//!   carries no information about play.
//! - Kendall tau between the final orders the GA sees (every tie broken).
//! - Champion agreement: both rankings put the same genome first.
//! - Elite overlap: |top-k ∩ top-k| / k for the GA's elite count k.
//! - The reference place of the cheap ranking's champion (0 = best).
//!
//! `sos-evolve accuracy RUN_DIR` measures a run's saved populations; the
//! experiment's accuracy phase ([`accuracy_phase`]) those of its runs.

use std::cmp::Ordering;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::config::{
    write_json, AccuracyConfig, ExperimentConfig, ExperimentError, ExperimentOptions, ACCURACY_FILE,
};
use crate::evaluate::{EvalError, Executor};
use crate::genome::Genome;
use crate::ranking::{Ranking, RankingMethod};
use crate::seeds::{self, stream};
use crate::train::{TrainConfig, TrainError, CHECKPOINT_FILE, CHECKPOINT_FORMAT};

/// Kendall tau-b of two score lists over the same items (higher = better in
/// both). Pairs tied in both lists count in neither numerator nor either tie
/// term's complement; `None` when one list ties everything (tau-b undefined).
pub fn kendall_tau_b<A: PartialOrd, B: PartialOrd>(x: &[A], y: &[B]) -> Option<f64> {
    assert_eq!(x.len(), y.len(), "tau-b needs two scores per item");
    let n = x.len();
    let (mut concordant, mut discordant) = (0i64, 0i64);
    let (mut untied_x, mut untied_y) = (0i64, 0i64);
    for i in 0..n {
        for j in i + 1..n {
            let dx = x[i].partial_cmp(&x[j]).unwrap_or(Ordering::Equal);
            let dy = y[i].partial_cmp(&y[j]).unwrap_or(Ordering::Equal);
            if dx != Ordering::Equal {
                untied_x += 1;
            }
            if dy != Ordering::Equal {
                untied_y += 1;
            }
            if dx != Ordering::Equal && dy != Ordering::Equal {
                if dx == dy {
                    concordant += 1;
                } else {
                    discordant += 1;
                }
            }
        }
    }
    if untied_x == 0 || untied_y == 0 {
        return None;
    }
    Some((concordant - discordant) as f64 / ((untied_x as f64) * (untied_y as f64)).sqrt())
}

/// Kendall tau of two total orders (lists of item indices, best first).
pub fn kendall_tau_orders(a: &[usize], b: &[usize]) -> Option<f64> {
    let score = |order: &[usize]| {
        let mut s = vec![0i64; order.len()];
        for (place, &i) in order.iter().enumerate() {
            s[i] = -(place as i64);
        }
        s
    };
    kendall_tau_b(&score(a), &score(b))
}

/// |top-k of a ∩ top-k of b| / k (orders best first; k clamped to the length).
pub fn top_k_overlap(a: &[usize], b: &[usize], k: usize) -> f64 {
    let k = k.min(a.len()).min(b.len());
    if k == 0 {
        return 1.0;
    }
    let common = a[..k].iter().filter(|i| b[..k].contains(i)).count();
    common as f64 / k as f64
}

/// One ranking of a population: its final order and score keys (higher = better).
#[derive(Clone, Debug, PartialEq)]
pub struct Ranked {
    pub order: Vec<usize>,
    pub keys: Vec<[i64; 3]>,
}

/// Ranks `population` with `ranking`, seeded exactly as the trainer seeds a
/// generation (`seed` in the place of the run seed), keeping the score keys.
pub fn rank_with_keys(
    ranking: Ranking,
    executor: &dyn Executor,
    population: &[Genome],
    seed: u64,
    generation: u64,
) -> Result<Ranked, EvalError> {
    let ranked = ranking.rank(executor, population, seed, generation)?;
    Ok(Ranked {
        order: ranked.order,
        keys: ranked.keys,
    })
}

/// One cheap ranking measured against the reference round robin.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Agreement {
    /// Tau-b of the score keys (ties kept); None if a ranking ties everyone.
    pub tau_b: Option<f64>,
    /// Tau of the final orders (all ties broken, as the GA uses them).
    pub tau_order: Option<f64>,
    pub champion_agrees: bool,
    pub elite_overlap: f64,
    /// Place of this ranking's champion in the reference (0 = its champion too).
    pub champion_reference_place: usize,
}

pub fn agreement(method: &Ranked, reference: &Ranked, elite: usize) -> Agreement {
    Agreement {
        tau_b: kendall_tau_b(&method.keys, &reference.keys),
        tau_order: kendall_tau_orders(&method.order, &reference.order),
        champion_agrees: method.order[0] == reference.order[0],
        elite_overlap: top_k_overlap(&method.order, &reference.order, elite),
        champion_reference_place: reference
            .order
            .iter()
            .position(|&i| i == method.order[0])
            .unwrap_or(0),
    }
}

/// The rankings played in rounds, measured after every round: at r rounds
/// each is the ranking a tournament of r rounds gives, so one tournament
/// gives the whole accuracy-per-game curve.
pub const ROUND_RANKINGS: [Ranking; 3] =
    [Ranking::Swiss, Ranking::RandomPairing, Ranking::TrueSkill];

/// The name of the single round robin measured against the reference (with
/// seeds the reference does not use): how far one round robin, the paper's
/// baseline, is from the reference, and the top of the curve.
pub const ROUND_ROBIN: &str = "round-robin";

/// One ranking at one cost, measured against the reference.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Measured {
    /// `swiss`, `random-pairing`, `trueskill` or `round-robin`.
    pub method: String,
    /// Rounds played (None for the round robin).
    pub rounds: Option<usize>,
    /// Games the ranking played.
    pub games: usize,
    #[serde(flatten)]
    pub agreement: Agreement,
}

/// Whether a measurement after `rounds` rounds (None: the round robin) is a
/// ranking of n at its full cost, every round it would play.
pub fn is_full_cost(rounds: Option<usize>, n: usize) -> bool {
    rounds.is_none_or(|r| r == crate::ranking::swiss::rounds(n))
}

/// Agreements of every method and cost on one population with one tournament seed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Trial {
    pub tournament_seed: u64,
    /// Games the reference played (`reference_round_robins` round robins).
    pub reference_games: usize,
    pub measured: Vec<Measured>,
}

impl Trial {
    /// The measurement of `method` at `rounds` (None: the round robin).
    pub fn get(&self, method: &str, rounds: Option<usize>) -> Option<&Measured> {
        self.measured
            .iter()
            .find(|m| m.method == method && m.rounds == rounds)
    }
}

/// The reference ranking: `seeds.len()` round robins of the same population
/// pooled (points and wins summed over them), best first, generation order
/// breaking the remaining ties.
pub fn pooled_round_robin(
    executor: &dyn Executor,
    population: &[Genome],
    seeds: &[u64],
    generation: u64,
) -> Result<Ranked, EvalError> {
    let n = population.len();
    let mut keys = vec![[0i64; 3]; n];
    for &seed in seeds {
        let r = rank_with_keys(Ranking::RoundRobin, executor, population, seed, generation)?;
        for (k, r) in keys.iter_mut().zip(&r.keys) {
            for (a, b) in k.iter_mut().zip(r) {
                *a += b;
            }
        }
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| keys[b].cmp(&keys[a]).then(a.cmp(&b)));
    Ok(Ranked { order, keys })
}

/// Measures one population over `trials` tournament seeds. Seeds derive from
/// `key` (e.g. run seed and generation), so every population gets its own.
/// The cheap rankings play with the trial's seed; the reference pools
/// `reference_round_robins` round robins and the single round robin measured
/// plays one more, each with its own seed derived from the trial's, so no
/// design shares its game seeds with the reference.
pub fn measure_population(
    executor: &dyn Executor,
    population: &[Genome],
    elite: usize,
    key: &[u64],
    generation: u64,
    trials: u64,
    reference_round_robins: u64,
) -> Result<Vec<Trial>, EvalError> {
    let n = population.len();
    (0..trials)
        .map(|t| {
            let mut path = vec![stream::EXPERIMENT, 1];
            path.extend_from_slice(key);
            path.push(t);
            let seed = seeds::derive(0, &path);
            let again = seeds::derive(seed, &[1]);
            let reference_seeds: Vec<u64> = (0..reference_round_robins)
                .map(|k| seeds::derive(seed, &[2, k]))
                .collect();
            let reference = pooled_round_robin(executor, population, &reference_seeds, generation)?;
            let mut measured = Vec::new();
            for ranking in ROUND_RANKINGS {
                let mut games = 0;
                for (r, ranked) in ranking
                    .rank_each_round(executor, population, seed, generation)?
                    .into_iter()
                    .enumerate()
                {
                    games += ranked.games.len();
                    let ranked = Ranked {
                        order: ranked.order,
                        keys: ranked.keys,
                    };
                    measured.push(Measured {
                        method: ranking.as_str().into(),
                        rounds: Some(r + 1),
                        games,
                        agreement: agreement(&ranked, &reference, elite),
                    });
                }
            }
            let rr = rank_with_keys(Ranking::RoundRobin, executor, population, again, generation)?;
            measured.push(Measured {
                method: ROUND_ROBIN.into(),
                rounds: None,
                games: Ranking::RoundRobin.games(n),
                agreement: agreement(&rr, &reference, elite),
            });
            Ok(Trial {
                tournament_seed: seed,
                reference_games: reference_seeds.len() * Ranking::RoundRobin.games(n),
                measured,
            })
        })
        .collect()
}

/// Mean and sample standard deviation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stat {
    pub mean: f64,
    pub sd: f64,
    pub n: usize,
}

impl Stat {
    pub fn of(values: &[f64]) -> Stat {
        let n = values.len();
        if n == 0 {
            return Stat {
                mean: f64::NAN,
                sd: f64::NAN,
                n,
            };
        }
        let mean = values.iter().sum::<f64>() / n as f64;
        let sd = if n < 2 {
            0.0
        } else {
            (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
        };
        Stat { mean, sd, n }
    }
}

/// A method's agreement with the reference over many trials, at one cost.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub method: String,
    /// Rounds played (None for the round robin).
    pub rounds: Option<usize>,
    pub games_per_ranking: usize,
    pub tau_b: Stat,
    pub tau_order: Stat,
    pub champion_agreement: Stat,
    pub elite_overlap: Stat,
    pub champion_reference_place: Stat,
}

/// One summary per (method, rounds), in the order the trials list them.
pub fn summarize(trials: &[&Trial]) -> Vec<Summary> {
    let mut costs: Vec<(String, Option<usize>, usize)> = Vec::new();
    for m in trials.iter().flat_map(|t| &t.measured) {
        if !costs.iter().any(|c| c.0 == m.method && c.1 == m.rounds) {
            costs.push((m.method.clone(), m.rounds, m.games));
        }
    }
    costs
        .into_iter()
        .map(|(method, rounds, games)| {
            let a: Vec<&Agreement> = trials
                .iter()
                .filter_map(|t| t.get(&method, rounds))
                .map(|m| &m.agreement)
                .collect();
            let f = |g: &dyn Fn(&Agreement) -> Option<f64>| -> Stat {
                Stat::of(&a.iter().filter_map(|x| g(x)).collect::<Vec<_>>())
            };
            Summary {
                method,
                rounds,
                games_per_ranking: games,
                tau_b: f(&|x| x.tau_b),
                tau_order: f(&|x| x.tau_order),
                champion_agreement: f(&|x| Some(f64::from(u8::from(x.champion_agrees)))),
                elite_overlap: f(&|x| Some(x.elite_overlap)),
                champion_reference_place: f(&|x| Some(x.champion_reference_place as f64)),
            }
        })
        .collect()
}

/// A population saved from a run: its config and the genomes of `generation`.
pub struct SavedPopulation {
    pub path: PathBuf,
    pub config: TrainConfig,
    pub generation: u64,
    pub population: Vec<Genome>,
}

/// Reads a checkpoint file (a run's `checkpoint.json` or a saved copy of one).
pub fn load_population(path: &Path) -> Result<SavedPopulation, TrainError> {
    let bad = |message: String| TrainError::Checkpoint {
        path: path.to_path_buf(),
        message,
    };
    let text = std::fs::read_to_string(path)
        .map_err(|e| bad(format!("cannot read the checkpoint ({e})")))?;
    let v: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| bad(format!("damaged checkpoint (not valid JSON: {e})")))?;
    if v.get("format").and_then(|f| f.as_str()) != Some(CHECKPOINT_FORMAT) {
        return Err(bad("not a sos-evolve checkpoint".into()));
    }
    let config: TrainConfig = serde_json::from_value(v["config"].clone())
        .map_err(|e| bad(format!("damaged checkpoint config: {e}")))?;
    let generation = v["next_generation"]
        .as_u64()
        .ok_or_else(|| bad("no next_generation".into()))?;
    let population = v["population"]
        .as_array()
        .ok_or_else(|| bad("no population".into()))?
        .iter()
        .map(|g| Genome::from_value(g.clone(), path))
        .collect::<Result<Vec<_>, _>>()?;
    if population.len() < 2 {
        return Err(bad(format!(
            "{} genomes: nothing to rank",
            population.len()
        )));
    }
    Ok(SavedPopulation {
        path: path.to_path_buf(),
        config,
        generation,
        population,
    })
}

/// The saved populations of a run directory: `populations/gen-*.json` (the
/// experiment's snapshots) and `checkpoint.json`, by generation, without duplicates.
pub fn run_populations(dir: &Path) -> Result<Vec<PathBuf>, TrainError> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir.join(POPULATIONS_DIR))
        .map(|rd| {
            rd.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "json"))
                .collect()
        })
        .unwrap_or_default();
    files.sort();
    let cp = dir.join(CHECKPOINT_FILE);
    if cp.exists() {
        files.push(cp);
    }
    if files.is_empty() {
        return Err(TrainError::Checkpoint {
            path: dir.to_path_buf(),
            message: "no checkpoint.json or populations/: is this a run directory?".into(),
        });
    }
    Ok(files)
}

/// Where the experiment keeps the populations it saves from a run.
pub const POPULATIONS_DIR: &str = "populations";

/// The file of generation g's saved population.
pub fn population_file(generation: u64) -> String {
    format!("gen-{generation:06}.json")
}

/// Accuracy of the cheap rankings on one saved population.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PopulationAccuracy {
    pub file: String,
    pub ranking_of_run: String,
    pub run_seed: u64,
    pub generation: u64,
    pub population: usize,
    pub elite: usize,
    pub trials: Vec<Trial>,
}

/// Measures the saved populations in `files` (skipping repeated generations).
pub fn measure_files(
    executor: &dyn Executor,
    files: &[PathBuf],
    generations: Option<&[u64]>,
    trials: u64,
    reference_round_robins: u64,
) -> Result<Vec<PopulationAccuracy>, TrainError> {
    let mut out: Vec<PopulationAccuracy> = Vec::new();
    for f in files {
        let saved = load_population(f)?;
        if generations.is_some_and(|g| !g.contains(&saved.generation))
            || out.iter().any(|o| o.generation == saved.generation)
        {
            continue;
        }
        let n = saved.population.len();
        let elite = saved.config.ga.counts(n).elite;
        let key = [saved.config.seed, saved.generation];
        let t = measure_population(
            executor,
            &saved.population,
            elite,
            &key,
            saved.generation,
            trials,
            reference_round_robins,
        )?;
        out.push(PopulationAccuracy {
            file: f.display().to_string(),
            ranking_of_run: saved.config.ranking.as_str().into(),
            run_seed: saved.config.seed,
            generation: saved.generation,
            population: n,
            elite,
            trials: t,
        });
    }
    out.sort_by_key(|o| o.generation);
    Ok(out)
}

/// The accuracy phase's file.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct AccuracyReport {
    pub config: AccuracyConfig,
    pub population: usize,
    pub populations: Vec<PopulationAccuracy>,
    /// Over every population and trial.
    pub overall: Vec<Summary>,
    pub by_generation: Vec<GroupSummary>,
    pub by_arm: Vec<GroupSummary>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct GroupSummary {
    pub group: String,
    pub summaries: Vec<Summary>,
}

/// Summaries of a set of measured populations, overall and grouped.
pub fn summarize_accuracy(
    pops: &[PopulationAccuracy],
) -> (Vec<Summary>, Vec<GroupSummary>, Vec<GroupSummary>) {
    let all: Vec<&Trial> = pops.iter().flat_map(|p| &p.trials).collect();
    let group = |key: &dyn Fn(&PopulationAccuracy) -> String| -> Vec<GroupSummary> {
        let mut keys: Vec<String> = Vec::new();
        for p in pops {
            let k = key(p);
            if !keys.contains(&k) {
                keys.push(k);
            }
        }
        keys.into_iter()
            .map(|k| {
                let t: Vec<&Trial> = pops
                    .iter()
                    .filter(|p| key(p) == k)
                    .flat_map(|p| &p.trials)
                    .collect();
                GroupSummary {
                    group: k,
                    summaries: summarize(&t),
                }
            })
            .collect()
    };
    let mut by_gen = group(&|p| format!("generation {}", p.generation));
    by_gen.sort_by_key(|g| {
        g.group
            .trim_start_matches("generation ")
            .parse::<u64>()
            .unwrap_or(0)
    });
    (
        summarize(&all),
        by_gen,
        group(&|p| p.ranking_of_run.clone()),
    )
}

/// Phase 2 of the experiment (`OUT/accuracy.json`): the saved populations of
/// the `accuracy.arms` runs measured, unless the file is there for this config.
pub(crate) fn accuracy_phase(
    config: &ExperimentConfig,
    executor: &dyn Executor,
    options: &ExperimentOptions,
) -> Result<Option<AccuracyReport>, ExperimentError> {
    let path = config.out_dir.join(ACCURACY_FILE);
    if config.accuracy.arms.is_empty() {
        return Ok(None);
    }
    if !options.redo_analysis {
        if let Ok(text) = std::fs::read_to_string(&path) {
            if let Ok(r) = serde_json::from_str::<AccuracyReport>(&text) {
                if r.config == config.accuracy {
                    options.say(format_args!("accuracy: {} is there", path.display()));
                    return Ok(Some(r));
                }
            }
        }
    }
    let mut pops = Vec::new();
    for &arm in &config.accuracy.arms {
        for &seed in &config.seeds {
            let dir = config.run_dir(arm, seed).join(POPULATIONS_DIR);
            let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
                .map_err(|e| ExperimentError::Io {
                    path: dir.clone(),
                    message: e.to_string(),
                })?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "json"))
                .collect();
            files.sort();
            let t = std::time::Instant::now();
            let measured = measure_files(
                executor,
                &files,
                None,
                config.accuracy.trials,
                config.accuracy.reference_round_robins,
            )?;
            options.say(format_args!(
                "accuracy: {} seed {seed}: {} populations, {:.1} s",
                arm.as_str(),
                measured.len(),
                t.elapsed().as_secs_f64()
            ));
            pops.extend(measured);
        }
    }
    let (overall, by_generation, by_arm) = summarize_accuracy(&pops);
    let report = AccuracyReport {
        config: config.accuracy.clone(),
        population: config.population,
        populations: pops,
        overall,
        by_generation,
        by_arm,
    };
    write_json(&path, &report)?;
    Ok(Some(report))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evaluate::ScriptedGame;
    use crate::network::Shape;

    /// A noiseless, transitive game: the lower population index always wins,
    /// whatever the side or seed.
    const INDEX_ORDER_GAME: ScriptedGame = ScriptedGame(|g| {
        let (home, away) = if g.a_is_home() {
            (g.a, g.b)
        } else {
            (g.b, g.a)
        };
        if home < away {
            [1.0, 0.0]
        } else {
            [0.0, 1.0]
        }
    });

    fn genomes(n: usize) -> Vec<Genome> {
        vec![Genome::zeros(Shape::new(1).unwrap()); n]
    }

    #[test]
    fn pooled_reference_sums_the_round_robins() {
        // n = 6: player i beats the 5 - i players after it in every round
        // robin, so 3 pooled give 3 x (2 points x (5 - i)) points and 3 x (5 - i) wins.
        let r = pooled_round_robin(&INDEX_ORDER_GAME, &genomes(6), &[1, 2, 3], 0).unwrap();
        assert_eq!(r.order, vec![0, 1, 2, 3, 4, 5]);
        for i in 0..6 {
            let left = 5 - i as i64;
            assert_eq!(r.keys[i], [6 * left, 3 * left, 0], "player {i}");
        }
    }

    #[test]
    fn every_round_count_is_measured_and_a_transitive_game_is_ranked_exactly() {
        let n = 8;
        let trials =
            measure_population(&INDEX_ORDER_GAME, &genomes(n), 2, &[7, 1], 1, 2, 3).unwrap();
        assert_eq!(trials.len(), 2);
        assert_ne!(trials[0].tournament_seed, trials[1].tournament_seed);
        for t in &trials {
            assert_eq!(t.reference_games, 3 * 28);
            // 3 rankings x 3 rounds of 4 games, then the round robin (28 games).
            let costs: Vec<(&str, Option<usize>, usize)> = t
                .measured
                .iter()
                .map(|m| (m.method.as_str(), m.rounds, m.games))
                .collect();
            let mut expected = Vec::new();
            for m in ["swiss", "random-pairing", "trueskill"] {
                for r in 1..=3 {
                    expected.push((m, Some(r), 4 * r));
                }
            }
            expected.push(("round-robin", None, 28));
            assert_eq!(costs, expected);
            // Without noise a round robin is the truth; after log2(8) rounds
            // the Swiss system's only unbeaten player is the best one.
            let rr = t.get("round-robin", None).unwrap();
            assert_eq!(rr.agreement.tau_b, Some(1.0));
            assert!(rr.agreement.champion_agrees);
            assert!(t.get("swiss", Some(3)).unwrap().agreement.champion_agrees);
            assert!(is_full_cost(t.get("swiss", Some(3)).unwrap().rounds, n));
            assert!(!is_full_cost(t.get("swiss", Some(2)).unwrap().rounds, n));
            assert!(is_full_cost(t.get("round-robin", None).unwrap().rounds, n));
            for m in &t.measured {
                let tau = m.agreement.tau_b.unwrap();
                assert!(
                    tau > 0.0 && tau <= 1.0,
                    "{} {:?}: {tau}",
                    m.method,
                    m.rounds
                );
            }
        }
    }

    fn close(a: Option<f64>, b: f64) -> bool {
        a.is_some_and(|a| (a - b).abs() < 1e-12)
    }

    #[test]
    fn tau_b_hand_worked() {
        // Identical and reversed.
        assert!(close(kendall_tau_b(&[4, 3, 2, 1], &[4, 3, 2, 1]), 1.0));
        assert!(close(kendall_tau_b(&[4, 3, 2, 1], &[1, 2, 3, 4]), -1.0));
        // One swapped neighbour of 4: 6 pairs, 5 concordant, 1 discordant: 4/6.
        assert!(close(
            kendall_tau_b(&[4, 3, 2, 1], &[4, 2, 3, 1]),
            4.0 / 6.0
        ));
        // Ties: x = [1, 2, 2, 3], y = [1, 2, 3, 4]. Pairs (i<j):
        // 01 C, 02 C, 03 C, 12 tie in x, 13 C, 23 C: C = 5, D = 0.
        // untied x = 5, untied y = 6: 5 / sqrt(30).
        assert!(close(
            kendall_tau_b(&[1, 2, 2, 3], &[1, 2, 3, 4]),
            5.0 / 30f64.sqrt()
        ));
        // Ties in both, one pair tied in both: x = [1, 1, 2], y = [1, 1, 3].
        // 01 tie/tie, 02 C, 12 C: C = 2, untied 2 and 2: 2 / 2 = 1.
        assert!(close(kendall_tau_b(&[1, 1, 2], &[1, 1, 3]), 1.0));
        // Ties in different places: x = [1, 1, 2, 3], y = [1, 2, 2, 3].
        // 01 tied in x, 12 tied in y, the other 4 pairs concordant:
        // C = 4, D = 0, untied x = 5, untied y = 5: 4/5.
        assert!(close(kendall_tau_b(&[1, 1, 2, 3], &[1, 2, 2, 3]), 0.8));
        // x = [1, 1, 2, 2], y = [1, 2, 1, 2]: 01 and 23 tied in x, 02 and 13
        // in y, 03 concordant, 12 discordant: (1 - 1) / sqrt(4 x 4) = 0.
        assert!(close(kendall_tau_b(&[1, 1, 2, 2], &[1, 2, 1, 2]), 0.0));
        // All tied: undefined.
        assert_eq!(kendall_tau_b(&[3, 3, 3], &[1, 2, 3]), None);
        // Lexicographic keys work as scores: [2,5] > [2,3] > [0,9].
        assert!(close(
            kendall_tau_b(&[[2, 5], [2, 3], [0, 9]], &[3, 2, 1]),
            1.0
        ));
    }

    #[test]
    fn tau_of_orders_and_overlap() {
        assert!(close(kendall_tau_orders(&[0, 1, 2, 3], &[0, 1, 2, 3]), 1.0));
        assert!(close(
            kendall_tau_orders(&[0, 1, 2, 3], &[3, 2, 1, 0]),
            -1.0
        ));
        // Orders 0,1,2,3 and 1,0,2,3: one discordant pair of 6.
        assert!(close(
            kendall_tau_orders(&[0, 1, 2, 3], &[1, 0, 2, 3]),
            4.0 / 6.0
        ));
        // Top 3 of 0,1,2,3,4 and 2,4,0,1,3: {0,1,2} ∩ {2,4,0} = {0,2}.
        assert!((top_k_overlap(&[0, 1, 2, 3, 4], &[2, 4, 0, 1, 3], 3) - 2.0 / 3.0).abs() < 1e-12);
        assert_eq!(top_k_overlap(&[0, 1, 2], &[2, 1, 0], 1), 0.0);
        assert_eq!(top_k_overlap(&[0, 1, 2], &[2, 1, 0], 3), 1.0);
        assert_eq!(top_k_overlap(&[0, 1], &[1, 0], 5), 1.0);
    }

    #[test]
    fn agreement_fields() {
        let reference = Ranked {
            order: vec![2, 0, 1, 3],
            keys: vec![[4, 0, 0], [2, 0, 0], [6, 0, 0], [0, 0, 0]],
        };
        let method = Ranked {
            order: vec![0, 2, 1, 3],
            keys: vec![[4, 0, 0], [2, 0, 0], [4, 0, 0], [0, 0, 0]],
        };
        let a = agreement(&method, &reference, 2);
        assert!(!a.champion_agrees);
        assert_eq!(a.champion_reference_place, 1);
        assert_eq!(a.elite_overlap, 1.0);
        // Keys: method ties 0 and 2, otherwise concordant: C = 5, untied 5 and 6.
        assert!(close(a.tau_b, 5.0 / 30f64.sqrt()));
        assert!(close(a.tau_order, 4.0 / 6.0));
        let s = Stat::of(&[1.0, 2.0, 3.0]);
        assert_eq!((s.mean, s.sd, s.n), (2.0, 1.0, 3));
    }
}
