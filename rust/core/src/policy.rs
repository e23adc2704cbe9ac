//! Who plays a team, and the one game loop.
//!
//! A [`TeamPolicy`] maps one team's observations (players x 13, in player
//! order) to its actions (players x 4). Evolved networks, the scripted bots of
//! [`crate::bots`] and (through the Python binding) any Python object with
//! `act` implement it, and [`play`] is the only loop that plays a whole game
//! between two of them: the trainer, the `sos-evolve` command, the league and
//! Python's `play_game` all call it.

use crate::game::{GameResult, Match, StepError};
use crate::units::{ACTION_SIZE, OBS_SIZE};

/// A team's controller.
pub trait TeamPolicy {
    /// Called before each game; `seed` seeds whatever randomness the policy has
    /// and clears any memory it keeps between cycles.
    fn reset(&mut self, seed: u64);

    /// `observations` holds the team's players' inputs in the match's units
    /// (raw unless the match normalizes), `players x OBS_SIZE`; write
    /// `players x ACTION_SIZE` actions in the same units.
    fn act(&mut self, observations: &[f32], actions: &mut [f32]) -> Result<(), PolicyError>;
}

/// A policy that could not act (an error raised by a Python policy, a wrong shape).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct PolicyError(pub String);

/// Why [`play`] stopped.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PlayError {
    #[error(transparent)]
    Step(#[from] StepError),
    #[error("the {side} team's policy failed: {source}")]
    Policy {
        side: &'static str,
        #[source]
        source: PolicyError,
    },
    #[error("{0}")]
    Observer(String),
}

/// The seeds the two policies of a game played from `seed` are reset with:
/// different streams for home and away, so two random teams do not mirror
/// each other, and both a pure function of the game's seed.
pub fn policy_seeds(seed: u64) -> [u64; 2] {
    [splitmix(seed ^ 0x686f_6d65), splitmix(seed ^ 0x6177_6179)]
}

fn splitmix(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Watches a game as [`play_observed`] plays it (a replay recorder, say).
pub trait Observer {
    /// After the reset, before the first cycle.
    fn started(&mut self, game: &Match) -> Result<(), String>;
    /// After every cycle, with the actions of that cycle.
    fn stepped(&mut self, game: &Match, actions: &[f32]) -> Result<(), String>;
}

/// Watches nothing.
struct Unobserved;

impl Observer for Unobserved {
    fn started(&mut self, _game: &Match) -> Result<(), String> {
        Ok(())
    }
    fn stepped(&mut self, _game: &Match, _actions: &[f32]) -> Result<(), String> {
        Ok(())
    }
}

/// Plays a whole game on `game` (reset with `seed`) between `home` and `away`.
pub fn play(
    game: &mut Match,
    home: &mut dyn TeamPolicy,
    away: &mut dyn TeamPolicy,
    seed: u64,
) -> Result<GameResult, PlayError> {
    play_observed(game, home, away, seed, &mut Unobserved)
}

/// [`play`], telling `observer` about the start and every cycle.
pub fn play_observed(
    game: &mut Match,
    home: &mut dyn TeamPolicy,
    away: &mut dyn TeamPolicy,
    seed: u64,
    observer: &mut dyn Observer,
) -> Result<GameResult, PlayError> {
    let p = game.config().players_per_team;
    let players = game.config().num_players();
    let [home_seed, away_seed] = policy_seeds(seed);
    home.reset(home_seed);
    away.reset(away_seed);
    game.reset(seed);
    observer.started(game).map_err(PlayError::Observer)?;
    let mut actions = vec![0.0f32; players * ACTION_SIZE];
    let (split_obs, split_act) = (p * OBS_SIZE, p * ACTION_SIZE);
    while !game.is_over() {
        let obs = game.observations();
        let (act_home, act_away) = actions.split_at_mut(split_act);
        home.act(&obs[..split_obs], act_home)
            .map_err(|source| PlayError::Policy {
                side: "home",
                source,
            })?;
        away.act(&obs[split_obs..], act_away)
            .map_err(|source| PlayError::Policy {
                side: "away",
                source,
            })?;
        game.step(&actions)?;
        observer
            .stepped(game, &actions)
            .map_err(PlayError::Observer)?;
    }
    Ok(game.result())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::MatchConfig;

    /// Dashes straight ahead at full power, never kicks.
    struct Runner;
    impl TeamPolicy for Runner {
        fn reset(&mut self, _seed: u64) {}
        fn act(&mut self, _obs: &[f32], actions: &mut [f32]) -> Result<(), PolicyError> {
            for a in actions.chunks_mut(ACTION_SIZE) {
                a.copy_from_slice(&[100.0, 0.0, 0.0, 0.0]);
            }
            Ok(())
        }
    }

    struct Failing;
    impl TeamPolicy for Failing {
        fn reset(&mut self, _seed: u64) {}
        fn act(&mut self, _obs: &[f32], _actions: &mut [f32]) -> Result<(), PolicyError> {
            Err(PolicyError("no".into()))
        }
    }

    #[test]
    fn a_game_is_played_to_the_whistle_with_the_team_s_actions() {
        let config = MatchConfig {
            max_cycles: 20,
            players_per_team: 2,
            ..Default::default()
        };
        let mut game = Match::new(config, 0).unwrap();
        struct Count(u32, u32);
        impl Observer for Count {
            fn started(&mut self, game: &Match) -> Result<(), String> {
                self.0 += 1;
                assert_eq!(game.cycle(), 0);
                Ok(())
            }
            fn stepped(&mut self, game: &Match, actions: &[f32]) -> Result<(), String> {
                self.1 += 1;
                assert_eq!((game.cycle(), actions[0]), (self.1, 100.0));
                Ok(())
            }
        }
        let mut count = Count(0, 0);
        let result = play_observed(&mut game, &mut Runner, &mut Runner, 3, &mut count).unwrap();
        assert_eq!((count.0, count.1, result.cycles), (1, 20, 20));
        // Full dashes from rest (accel 100 x 0.006 = 0.6, decay 0.4): cycle k
        // moves 1 - 0.4^k m, so 20 cycles move 20 - (0.4 - 0.4^21) / 0.6 =
        // 19.3333 m; home's keeper starts at x = -50 facing +x.
        let x = game.state().players[0].pos.x;
        assert!((x - (-50.0 + 19.3333)).abs() < 1e-3, "{x}");
    }

    #[test]
    fn a_failing_policy_names_its_side() {
        let mut game = Match::new(MatchConfig::default(), 0).unwrap();
        let e = play(&mut game, &mut Runner, &mut Failing, 1).unwrap_err();
        assert_eq!(e.to_string(), "the away team's policy failed: no");
    }

    #[test]
    fn home_and_away_get_different_seeds() {
        let [h, a] = policy_seeds(7);
        assert_ne!(h, a);
        assert_eq!(policy_seeds(7), [h, a]);
        assert_ne!(policy_seeds(8), [h, a]);
    }
}
