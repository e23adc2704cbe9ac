//! Progress against fixed opponents: every k generations the champion plays
//! the bot ladder (both sides, fixed seeds, noise on), and the record goes
//! into `log.jsonl`. These games are not part of selection.
//!
//! The paper's progress check (the hall-of-fame round robin) compares the
//! run's champions with each other, which hides a run that goes round in
//! circles; a fixed benchmark does not move.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use sos_soccer::{BotKind, GuidelineCounts, MatchConfig};

use crate::evaluate::{EvalError, Executor, GameSpec};
use crate::genome::Genome;
use crate::seeds;

/// The `[benchmark]` table of a training config.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BenchmarkConfig {
    /// Benchmark the champion every k generations; 0 = never. (Not "after the
    /// last" too: a run extended with `--resume` must log what one long run logs.)
    pub every: u64,
    /// The opponents.
    pub bots: Vec<BotKind>,
    /// Seeds per opponent; each is played on both sides.
    pub seeds: u64,
    /// Start jitter of the benchmark games (m); noise is always on.
    pub start_jitter: f32,
}

impl Default for BenchmarkConfig {
    fn default() -> Self {
        Self {
            every: 10,
            bots: BotKind::ALL.to_vec(),
            seeds: 10,
            start_jitter: 1.0,
        }
    }
}

/// The benchmark's game seeds are the same for every run (so runs compare):
/// seed k of the benchmark is `derive(BENCHMARK_SEED, [k])`.
const BENCHMARK_SEED: u64 = 0x6265_6e63_686d_6172;

impl BenchmarkConfig {
    pub fn problem(&self) -> Option<(&'static str, String, &'static str)> {
        if self.seeds == 0 || self.seeds > 10_000 {
            return Some((
                "benchmark.seeds",
                self.seeds.to_string(),
                "an integer in 1..=10000",
            ));
        }
        if !(self.start_jitter.is_finite() && (0.0..=10.0).contains(&self.start_jitter)) {
            return Some((
                "benchmark.start_jitter",
                self.start_jitter.to_string(),
                "metres in [0, 10]",
            ));
        }
        None
    }

    /// Whether the champion of generation `g` (0-based) is benchmarked (not
    /// also after the last: a run extended by `--resume` logs what one long run logs).
    pub fn due(&self, g: u64) -> bool {
        self.every > 0 && !self.bots.is_empty() && (g + 1).is_multiple_of(self.every)
    }

    /// The benchmark's match: the run's, with noise on and the benchmark's jitter.
    pub fn match_config(&self, run: &MatchConfig) -> MatchConfig {
        MatchConfig {
            noise: true,
            start_jitter: self.start_jitter,
            ..run.clone()
        }
    }

    /// Games a benchmark plays.
    pub fn games(&self) -> u64 {
        self.bots.len() as u64 * self.seeds * 2
    }
}

/// A team's record against one opponent.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Record {
    pub games: u32,
    pub wins: u32,
    pub draws: u32,
    pub losses: u32,
    pub goals_for: u32,
    pub goals_against: u32,
    /// wins / games.
    pub win_rate: f64,
    /// The team's guideline counts summed over the games.
    pub counts: GuidelineCounts,
}

/// Plays `team` against every benchmark bot, both sides of every seed, on
/// `executor` (whose match config must be [`BenchmarkConfig::match_config`]).
pub fn run(
    config: &BenchmarkConfig,
    executor: &dyn Executor,
    team: &Genome,
) -> Result<BTreeMap<String, Record>, EvalError> {
    let mut games = Vec::new();
    for b in 0..config.bots.len() {
        for k in 0..config.seeds {
            let seed = seeds::derive(BENCHMARK_SEED, &[k]) & !(1 << 63);
            for side in [0u64, 1] {
                games.push(GameSpec::new(0, 1 + b, seed | (side << 63)));
            }
        }
    }
    let results = executor.play_games(std::slice::from_ref(team), &config.bots, &games)?;
    let mut records = BTreeMap::new();
    for (spec, result) in games.iter().zip(&results) {
        let bot = config.bots[spec.b - 1];
        let r: &mut Record = records.entry(bot.name().to_string()).or_default();
        let me = spec.side_of_a();
        r.games += 1;
        match result.winner() {
            None => r.draws += 1,
            Some(w) if w == me => r.wins += 1,
            Some(_) => r.losses += 1,
        }
        r.goals_for += result.score[me];
        r.goals_against += result.score[1 - me];
        r.counts.add(&result.counts[me]);
    }
    for r in records.values_mut() {
        r.win_rate = f64::from(r.wins) / f64::from(r.games.max(1));
    }
    Ok(records)
}

/// One line for the progress display: win rate and goals per opponent.
pub fn summary(records: &BTreeMap<String, Record>) -> String {
    records
        .iter()
        .map(|(name, r)| {
            format!(
                "{name} {:.0}% {}:{}",
                100.0 * r.win_rate,
                r.goals_for,
                r.goals_against
            )
        })
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evaluate::LocalExecutor;
    use crate::ga::GaConfig;
    use crate::network::Shape;
    use rand::SeedableRng;

    #[test]
    fn a_benchmark_plays_both_sides_of_every_seed_and_counts_by_hand() {
        let config = BenchmarkConfig {
            bots: vec![BotKind::Still, BotKind::Chase],
            seeds: 3,
            ..Default::default()
        };
        let game = config.match_config(&MatchConfig {
            max_cycles: 100,
            ..Default::default()
        });
        assert!(game.noise && game.start_jitter == 1.0);
        let ex = LocalExecutor::new(game.clone(), 2).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let team = GaConfig::default().random_genome(Shape::new(2).unwrap(), &mut rng);
        let records = run(&config, &ex, &team).unwrap();
        assert_eq!(records.len(), 2);
        for r in records.values() {
            assert_eq!(r.games, 6);
            assert_eq!(r.wins + r.draws + r.losses, 6);
            assert_eq!(r.win_rate, f64::from(r.wins) / 6.0);
        }
        // The still team never kicks, so it never scores.
        assert_eq!(records["still"].goals_against, 0);
        // The same games give the same record on one thread.
        let one = LocalExecutor::new(game, 1).unwrap();
        assert_eq!(run(&config, &one, &team).unwrap(), records);
        assert_eq!(config.games(), 12);
    }

    #[test]
    fn due_every_k_and_after_the_last() {
        let c = BenchmarkConfig {
            every: 10,
            ..Default::default()
        };
        let due: Vec<u64> = (0..25).filter(|&g| c.due(g)).collect();
        assert_eq!(due, vec![9, 19]);
        let off = BenchmarkConfig {
            every: 0,
            ..Default::default()
        };
        assert!(!(0..25).any(|g| off.due(g)));
    }
}
