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

/// A team's record against one opponent: wins, draws and losses by the
/// paper's rule (the higher fitness wins) and by goals.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Record {
    pub games: u32,
    pub wins: u32,
    pub draws: u32,
    pub losses: u32,
    /// Games with more goals than the opponent (logs before 2026-12-24 lack these three).
    #[serde(default)]
    pub goal_wins: u32,
    /// Games with as many goals as the opponent.
    #[serde(default)]
    pub goal_draws: u32,
    /// Games with fewer goals than the opponent.
    #[serde(default)]
    pub goal_losses: u32,
    pub goals_for: u32,
    pub goals_against: u32,
    /// wins / games.
    pub win_rate: f64,
    /// The team's guideline counts summed over the games.
    pub counts: GuidelineCounts,
}

/// Plays `team` against every benchmark bot, both sides of every seed (or
/// on `learner_team`'s side only, a scenario's learner, from two seeds: the
/// same number of games), on `executor` (whose match config must be [`BenchmarkConfig::match_config`]).
pub fn run(
    config: &BenchmarkConfig,
    executor: &dyn Executor,
    team: &Genome,
    learner_team: Option<usize>,
) -> Result<BTreeMap<String, Record>, EvalError> {
    let mut games = Vec::new();
    for b in 0..config.bots.len() {
        for k in 0..config.seeds {
            let seed = seeds::derive(BENCHMARK_SEED, &[k]) & !(1 << 63);
            for side in [0u64, 1] {
                let spec = match learner_team {
                    None => seed | (side << 63),
                    // Two seeds on the one side (the same seed would replay the same game).
                    Some(t) => {
                        (seeds::derive(BENCHMARK_SEED, &[k, side]) & !(1 << 63))
                            | ((t as u64) << 63)
                    }
                };
                games.push(GameSpec::new(0, 1 + b, spec));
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
        let (scored, conceded) = (result.score[me], result.score[1 - me]);
        match scored.cmp(&conceded) {
            std::cmp::Ordering::Greater => r.goal_wins += 1,
            std::cmp::Ordering::Equal => r.goal_draws += 1,
            std::cmp::Ordering::Less => r.goal_losses += 1,
        }
        r.goals_for += scored;
        r.goals_against += conceded;
        r.counts.add(&result.counts[me]);
    }
    for r in records.values_mut() {
        r.win_rate = f64::from(r.wins) / f64::from(r.games.max(1));
    }
    Ok(records)
}

/// One line for the progress display, strongest bot first: per opponent the
/// win rate by the paper's rule, then wins-draws-losses by goals and the goals,
/// e.g. `positional 10% 1-3-16 2:30`. Short names keep five bots in 80 columns.
pub fn summary(records: &BTreeMap<String, Record>) -> String {
    let short = |name: &str| {
        match name {
            "positional" => "pos",
            "passing" => "pass",
            "random" => "rand",
            other => other,
        }
        .to_string()
    };
    // The ladder, strongest first (README's calibration); other names after, by name.
    const STRONGEST_FIRST: [&str; 5] = ["positional", "passing", "chase", "random", "still"];
    let mut names: Vec<&String> = records.keys().collect();
    names.sort_by_key(|n| {
        let place = STRONGEST_FIRST.iter().position(|s| s == n);
        (place.unwrap_or(STRONGEST_FIRST.len()), n.to_string())
    });
    names
        .into_iter()
        .map(|name| {
            let r = &records[name];
            format!(
                "{} {:.0}% {}-{}-{} {}:{}",
                short(name),
                100.0 * r.win_rate,
                r.goal_wins,
                r.goal_draws,
                r.goal_losses,
                r.goals_for,
                r.goals_against
            )
        })
        .collect::<Vec<_>>()
        .join(" | ")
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
        let records = run(&config, &ex, &team, None).unwrap();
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
        assert_eq!(run(&config, &one, &team, None).unwrap(), records);
        assert_eq!(config.games(), 12);
        // By goals, game by game: against still a team can only win or draw.
        for r in records.values() {
            assert_eq!(r.goal_wins + r.goal_draws + r.goal_losses, 6);
        }
        assert_eq!(records["still"].goal_losses, 0);
    }

    #[test]
    fn the_summary_puts_the_strongest_bot_first_with_goals_beside_the_rule() {
        let rec = |wins, goal: [u32; 3], gf, ga| Record {
            games: 20,
            wins,
            goal_wins: goal[0],
            goal_draws: goal[1],
            goal_losses: goal[2],
            goals_for: gf,
            goals_against: ga,
            win_rate: f64::from(wins) / 20.0,
            ..Default::default()
        };
        let mut records = BTreeMap::new();
        records.insert("chase".to_string(), rec(11, [6, 12, 2], 9, 3));
        records.insert("positional".to_string(), rec(2, [1, 3, 16], 2, 30));
        records.insert("still".to_string(), rec(20, [20, 0, 0], 41, 0));
        records.insert("random".to_string(), rec(20, [20, 0, 0], 40, 0));
        records.insert("passing".to_string(), rec(9, [5, 6, 9], 7, 12));
        let line = summary(&records);
        assert_eq!(
            line,
            "pos 10% 1-3-16 2:30 | pass 45% 5-6-9 7:12 | chase 55% 6-12-2 9:3 | \
             rand 100% 20-0-0 40:0 | still 100% 20-0-0 41:0"
        );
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
