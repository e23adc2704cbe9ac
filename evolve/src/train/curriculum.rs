//! A curriculum of academy scenarios played before the run's own game
//! (`[curriculum]`, `--curriculum`; issue 40).
//!
//! Stage `k < scenarios.len()` plays scenario `k`'s game (its team sizes,
//! field, start and early ends; the run's `noise`) against its bot, every
//! candidate on the learner's side, ranked by those games alone (no Swiss
//! games), as `--scenario` does. After each ranked generation of a stage the
//! generation's champion plays `games` games of a check (seeds of their own);
//! when it succeeds in at least `success` of them (it leads on goals at the
//! end, as the academy counts a success) the run moves to the next stage.
//! After the last scenario comes the run's own game and opponents, for the
//! generations left. With `patience` a stage that is not passed within that
//! many generations is left anyway (the log says so).
//!
//! Restarts and the ladder belong to the run's own game: a start's clock
//! (`ga.restart_after`) begins when it reaches that game, and a restart
//! starts again at the first scenario, as it starts again at the foot of the
//! ladder. `ga.keep_best` keeps champions of the run's own game only.

use serde::{Deserialize, Serialize};

use crate::evaluate::GameSpec;
use crate::opponents::OpponentsConfig;
use sos_soccer::{GameResult, MatchConfig};

/// Most scenarios in a curriculum, and most games of its check.
pub const MAX_STAGES: usize = 64;
pub const MAX_CHECK_GAMES: usize = 1000;

/// `[curriculum]` of the config (empty `scenarios`: no curriculum).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CurriculumConfig {
    /// Academy scenarios (docs/academy.md), in the order they are played.
    pub scenarios: Vec<String>,
    /// Share of the check's games the champion must succeed in to move on, in (0, 1].
    pub success: f64,
    /// Games of the check after each generation of a stage.
    pub games: usize,
    /// Generations a stage may take: after that many the run moves on
    /// without passing it (0: no limit, a stage lasts until it is passed).
    pub patience: u64,
}

impl Default for CurriculumConfig {
    fn default() -> Self {
        Self {
            scenarios: vec![],
            success: 0.8,
            games: 20,
            patience: 0,
        }
    }
}

/// One stage before the run's own game: a scenario's game and opponents.
#[derive(Clone, Debug)]
pub(crate) struct Stage {
    pub(crate) name: String,
    pub(crate) game: MatchConfig,
    pub(crate) opponents: OpponentsConfig,
}

impl CurriculumConfig {
    /// The config of a run without a curriculum (not written to config.toml).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }

    /// What is wrong with it, if anything: (option, value, what is allowed).
    pub fn problem(&self) -> Option<(&'static str, String, String)> {
        if self.scenarios.len() > MAX_STAGES {
            return Some((
                "curriculum.scenarios",
                format!("{} scenarios", self.scenarios.len()),
                format!("at most {MAX_STAGES}"),
            ));
        }
        for name in &self.scenarios {
            if sos_soccer::scenario::scenario(name).is_err() {
                return Some((
                    "curriculum.scenarios",
                    format!("{name:?}"),
                    format!("scenarios of {}", sos_soccer::scenario::NAMES.join(", ")),
                ));
            }
        }
        if !(self.success > 0.0 && self.success <= 1.0) {
            return Some((
                "curriculum.success",
                self.success.to_string(),
                "a share in (0, 1]".into(),
            ));
        }
        if !(1..=MAX_CHECK_GAMES).contains(&self.games) {
            return Some((
                "curriculum.games",
                self.games.to_string(),
                format!("an integer in 1..={MAX_CHECK_GAMES}"),
            ));
        }
        None
    }

    /// The stages, for a run whose own game is `game` and whose candidates
    /// play `opponents` there (a valid config: the names are known).
    pub(crate) fn stages(&self, game: &MatchConfig, opponents: &OpponentsConfig) -> Vec<Stage> {
        self.scenarios
            .iter()
            .map(|name| {
                let s = sos_soccer::scenario::scenario(name).expect("checked by problem()");
                Stage {
                    name: name.clone(),
                    game: MatchConfig {
                        noise: game.noise,
                        ..s.config
                    },
                    opponents: OpponentsConfig {
                        bots: vec![s.opponent],
                        // The run's games a candidate (at least the default's
                        // 2), its scoring rule; no Swiss games, no ladder.
                        games: opponents.games.max(OpponentsConfig::default().games),
                        swiss_weight: 0.0,
                        score: opponents.score,
                        ..OpponentsConfig::default()
                    },
                }
            })
            .collect()
    }
}

/// The share of `played` games that candidate A leads on goals at the end,
/// whichever side it played.
pub(crate) fn success_rate(played: &[(GameSpec, GameResult)]) -> f64 {
    let won = played
        .iter()
        .filter(|(spec, r)| {
            let a = spec.side_of_a();
            r.score[a] > r.score[1 - a]
        })
        .count();
    won as f64 / played.len().max(1) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A game of A (home, or away) that ended `score` (home, away).
    fn game(a_away: bool, score: [u32; 2]) -> (GameSpec, GameResult) {
        let spec = GameSpec::new(0, 1, 12345 | (u64::from(a_away) << 63));
        let result = GameResult {
            score,
            fitness: [0.0, 0.0],
            counts: Default::default(),
            cycles: 1,
        };
        (spec, result)
    }

    #[test]
    fn a_success_is_a_lead_on_goals_on_the_side_a_played() {
        let home = [
            game(false, [1, 0]),
            game(false, [0, 0]),
            game(false, [2, 3]),
            game(false, [2, 1]),
        ];
        // Home leads in games 0 and 3; away in game 2.
        assert_eq!(success_rate(&home), 0.5);
        let away: Vec<_> = home.iter().map(|(_, r)| game(true, r.score)).collect();
        assert_eq!(success_rate(&away), 0.25);
        assert_eq!(success_rate(&[home[0].clone(), away[2].clone()]), 1.0);
    }

    #[test]
    fn settings_out_of_range_name_what_is_allowed() {
        let bad = |f: &dyn Fn(&mut CurriculumConfig)| {
            let mut c = CurriculumConfig {
                scenarios: vec!["empty-goal".into()],
                ..Default::default()
            };
            f(&mut c);
            c.problem().expect("refused")
        };
        let (option, value, allowed) = bad(&|c| c.scenarios.push("3v1".into()));
        assert_eq!(option, "curriculum.scenarios");
        assert_eq!(value, "\"3v1\"");
        assert!(allowed.contains("3v1-keeper"), "{allowed}");
        for success in [0.0, -0.5, 1.01, f64::NAN] {
            assert_eq!(bad(&|c| c.success = success).0, "curriculum.success");
        }
        for games in [0, MAX_CHECK_GAMES + 1] {
            let (option, _, allowed) = bad(&|c| c.games = games);
            assert_eq!(
                (option, allowed.as_str()),
                ("curriculum.games", "an integer in 1..=1000")
            );
        }
        let (option, ..) = bad(&|c| c.scenarios = vec!["empty-goal".into(); MAX_STAGES + 1]);
        assert_eq!(option, "curriculum.scenarios");
        assert!(CurriculumConfig::default().problem().is_none());
    }

    #[test]
    fn a_stage_is_the_scenarios_game_and_bot_with_the_runs_noise() {
        let c = CurriculumConfig {
            scenarios: vec!["3v1-keeper".into(), "empty-goal".into()],
            ..Default::default()
        };
        let noisy = MatchConfig {
            noise: true,
            ..Default::default()
        };
        let run_opponents = OpponentsConfig {
            games: 4,
            ..Default::default()
        };
        let stages = c.stages(&noisy, &run_opponents);
        let keeper = sos_soccer::scenario::scenario("3v1-keeper").unwrap();
        assert_eq!(stages[0].name, "3v1-keeper");
        assert_eq!(stages[0].opponents.bots, vec![keeper.opponent]);
        assert_eq!(stages[0].opponents.games, 4);
        assert_eq!(stages[0].opponents.swiss_weight, 0.0);
        assert!(stages[0].game.noise && !keeper.config.noise);
        assert_eq!(
            stages[0].game,
            MatchConfig {
                noise: true,
                ..keeper.config
            }
        );
        assert_eq!(stages[1].opponents.bots, vec![sos_soccer::BotKind::Still]);
        // A closed population (no opponent games) still plays 2 a stage.
        let closed = c.stages(
            &noisy,
            &OpponentsConfig {
                games: 0,
                ..Default::default()
            },
        );
        assert_eq!(closed[0].opponents.games, 2);
    }
}
