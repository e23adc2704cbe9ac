//! The academy: named small games for quick experiments (docs/academy.md).
//!
//! A scenario is a [`MatchConfig`] (team sizes, field, start, length, early
//! ends, the learner's side) plus the opponent bot the learner meets. This
//! list is the one place they are defined; the envs, both trainers and the
//! docs' pictures read it. They run from the easiest, a ball on the penalty
//! spot before an empty goal, to the paper's full game, bit for bit.

use serde::{Deserialize, Serialize};

use crate::bots::BotKind;
use crate::config::{EpisodeConfig, FieldConfig, MatchConfig, Side, StartConfig};

/// One named game: the match and the opponent of the learner.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    pub name: String,
    /// One sentence: what the learner has to do.
    pub summary: String,
    /// The bot that plays the other side.
    pub opponent: BotKind,
    pub config: MatchConfig,
}

impl Scenario {
    /// The side the learner plays (`config.episode.learner`).
    pub fn learner(&self) -> Side {
        self.config.episode.learner
    }
}

/// A name that is not a scenario; the message lists the names.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown scenario {name:?}; the scenarios are {}", NAMES.join(", "))]
pub struct UnknownScenario {
    pub name: String,
}

/// The scenarios' names, easiest first.
pub const NAMES: [&str; 8] = [
    "penalty-empty-goal",
    "empty-goal",
    "run-to-score",
    "1v1-keeper",
    "3v1-keeper",
    "counterattack",
    "5v5-half",
    "full-game",
];

/// The end rules of the small scenarios: a goal, the ball out or the ball
/// lost ends the game; the learner plays home (attacking +x).
fn attack() -> EpisodeConfig {
    EpisodeConfig {
        learner: Side::Home,
        end_on_goal: true,
        end_on_out: true,
        end_on_lost: true,
    }
}

/// A game from the given start: `home` and `away` spots, the ball, jitters.
fn from_start(
    max_cycles: u32,
    home: &[[f32; 2]],
    away: &[[f32; 2]],
    ball: [f32; 2],
    jitter: [f32; 2],
) -> MatchConfig {
    MatchConfig {
        players_per_team: home.len(),
        away_players_per_team: (away.len() != home.len()).then_some(away.len()),
        max_cycles,
        start_jitter: jitter[0],
        start: Some(StartConfig {
            home: home.to_vec(),
            away: away.to_vec(),
            ball,
            ball_jitter: jitter[1],
        }),
        episode: attack(),
        ..MatchConfig::default()
    }
}

/// The scenario of `name`.
pub fn scenario(name: &str) -> Result<Scenario, UnknownScenario> {
    let (summary, opponent, config) = match name {
        "penalty-empty-goal" => (
            "Score from the penalty spot into an empty goal: one player just behind the \
             ball, 10 s.",
            BotKind::Still,
            // The one opponent stands still in the far corner of the learner's half.
            from_start(
                50,
                &[[38.5, 0.0]],
                &[[-50.0, -30.0]],
                [41.5, 0.0],
                [1.0, 0.5],
            ),
        ),
        "empty-goal" => (
            "Carry the ball from the centre spot 52.5 m into an empty goal, 30 s.",
            BotKind::Still,
            from_start(
                150,
                &[[-1.0, 0.0]],
                &[[-50.0, -30.0]],
                [0.0, 0.0],
                [2.0, 1.0],
            ),
        ),
        "run-to-score" => (
            "Score from the centre spot with a chasing defender 8 m behind, 30 s.",
            BotKind::Chase,
            from_start(150, &[[-1.0, 0.0]], &[[-9.0, 0.0]], [0.0, 0.0], [2.0, 1.0]),
        ),
        "1v1-keeper" => (
            "One attacker 20 m out against a keeper who rushes out at the ball, 20 s.",
            BotKind::Chase,
            from_start(100, &[[30.0, 0.0]], &[[51.0, 0.0]], [32.0, 0.0], [2.0, 1.0]),
        ),
        "3v1-keeper" => (
            "Three attackers at the edge of the box against a defender and a keeper \
             (positional), 30 s.",
            BotKind::Positional,
            from_start(
                150,
                &[[25.0, -12.0], [28.0, 0.0], [25.0, 12.0]],
                &[[51.0, 0.0], [40.0, 0.0]],
                [30.0, 0.0],
                [1.0, 1.0],
            ),
        ),
        "counterattack" => (
            "Four players break from their own half against a keeper and two defenders \
             caught upfield (positional), 50 s.",
            BotKind::Positional,
            from_start(
                250,
                &[[-10.0, 0.0], [-12.0, -18.0], [-12.0, 18.0], [-25.0, 0.0]],
                &[[51.0, 0.0], [-20.0, -10.0], [-20.0, 10.0]],
                [-8.0, 0.0],
                [1.0, 1.0],
            ),
        ),
        "5v5-half" => (
            "A whole game of 5 v 5 against chase on a field of half the area \
             (74.25 x 48 m), from the formation, 60 s.",
            BotKind::Chase,
            MatchConfig {
                players_per_team: 5,
                start_jitter: 1.0,
                field: FieldConfig {
                    length: 74.25,
                    width: 48.0,
                    ..FieldConfig::default()
                },
                ..MatchConfig::default()
            },
        ),
        "full-game" => (
            "The paper's game, 11 v 11 for 60 s, against chase.",
            BotKind::Chase,
            MatchConfig::default(),
        ),
        _ => {
            return Err(UnknownScenario {
                name: name.to_string(),
            })
        }
    };
    Ok(Scenario {
        name: name.to_string(),
        summary: summary.to_string(),
        opponent,
        config,
    })
}

/// Every scenario, easiest first.
pub fn all() -> Vec<Scenario> {
    NAMES
        .iter()
        .map(|n| scenario(n).expect("every listed name is a scenario"))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bots::Bot;
    use crate::game::{EarlyEnd, Event, Match};
    use crate::policy::play;
    use crate::policy::TeamPolicy;
    use crate::units::{ACTION_SIZE, OBS_SIZE};

    #[test]
    fn every_scenario_is_valid_and_named_once() {
        let all = all();
        assert!(all.len() >= 8);
        for s in &all {
            s.config
                .validate()
                .unwrap_or_else(|e| panic!("{}: {e}", s.name));
            assert_eq!(scenario(&s.name).unwrap(), *s);
            // Serde data both ways (what Python reads).
            let json = serde_json::to_string(s).unwrap();
            assert_eq!(serde_json::from_str::<Scenario>(&json).unwrap(), *s);
        }
        let err = scenario("3v1").unwrap_err().to_string();
        assert!(err.contains("\"3v1\"") && err.contains("3v1-keeper, counterattack"));
    }

    #[test]
    fn the_full_game_is_the_paper_game() {
        let s = scenario("full-game").unwrap();
        assert_eq!(s.config, MatchConfig::default());
        assert_eq!(s.config.to_json(), MatchConfig::default().to_json());
    }

    #[test]
    fn team_sizes_follow_the_start() {
        let s = scenario("3v1-keeper").unwrap();
        assert_eq!(s.config.team_sizes(), [3, 2]);
        assert_eq!(s.config.num_players(), 5);
        let game = Match::new(s.config.clone(), 1).unwrap();
        assert_eq!(game.observations().len(), 5 * OBS_SIZE);
        assert_eq!(s.config.agent_name(2), "home_2");
        assert_eq!(s.config.agent_name(3), "away_0");
        assert_eq!(s.config.agent_name(4), "away_1");
    }

    #[test]
    fn a_goal_by_the_learner_ends_the_penalty_early_as_a_success() {
        // The ball lies 3 m ahead of the player, 11 m from the goal's centre:
        // chase kicks it at full power (a 45 m roll) straight into the mouth.
        let s = scenario("penalty-empty-goal").unwrap();
        let mut game = Match::new(s.config.clone(), 5).unwrap();
        let mut chase = Bot::for_team(BotKind::Chase, &s.config, 0);
        let mut still = Bot::for_team(BotKind::Still, &s.config, 1);
        let result = play(&mut game, &mut chase, &mut still, 5).unwrap();
        assert_eq!(result.score, [1, 0]);
        assert_eq!(game.early_end(), Some(EarlyEnd::Goal));
        assert!(game.success());
        assert!(result.cycles < s.config.max_cycles, "{}", result.cycles);
        assert!(game.is_over());
        // A step after the early end is refused, like one after the whistle.
        let actions = vec![0.0; s.config.num_players() * ACTION_SIZE];
        assert!(game.step(&actions).is_err());
        // A reset starts over.
        game.reset(6);
        assert_eq!(game.early_end(), None);
        assert!(!game.is_over() && !game.success());
    }

    #[test]
    fn standing_still_is_no_success_at_the_whistle() {
        let s = scenario("penalty-empty-goal").unwrap();
        let mut game = Match::new(s.config.clone(), 5).unwrap();
        let (mut a, mut b) = (
            Bot::for_team(BotKind::Still, &s.config, 0),
            Bot::for_team(BotKind::Still, &s.config, 1),
        );
        let result = play(&mut game, &mut a, &mut b, 5).unwrap();
        assert_eq!(result.cycles, 50);
        assert_eq!(game.early_end(), None);
        assert!(!game.success());
    }

    #[test]
    fn the_keeper_touching_the_ball_ends_it_as_lost() {
        // 1 v 1 with a keeper who chases, against a learner that never moves:
        // the keeper reaches the ball and kicks it: the ball is lost.
        let s = scenario("1v1-keeper").unwrap();
        let mut game = Match::new(s.config.clone(), 9).unwrap();
        let mut learner = Bot::for_team(BotKind::Still, &s.config, 0);
        let mut keeper = Bot::for_team(BotKind::Chase, &s.config, 1);
        play(&mut game, &mut learner, &mut keeper, 9).unwrap();
        assert_eq!(game.early_end(), Some(EarlyEnd::Lost));
        assert!(!game.success());
        // The last cycle's events hold the keeper's (player 1's) kick.
        assert!(game
            .events()
            .iter()
            .any(|e| matches!(e, Event::Kick { player: 1, .. })));
    }

    #[test]
    fn jitter_keeps_every_start_on_the_field_and_is_seeded() {
        for s in all() {
            let (hl, hw) = (s.config.field.half_length(), s.config.field.half_width());
            // Far more jitter than any scenario uses, where a start is given:
            // the clamp must hold. (The formation's jitter is the paper's rule,
            // unclamped; a scenario's own jitter keeps it on the field.)
            let mut config = s.config.clone();
            if let Some(start) = &mut config.start {
                config.start_jitter = 40.0;
                start.ball_jitter = 40.0;
            }
            for seed in 0..20 {
                let game = Match::new(config.clone(), seed).unwrap();
                let st = game.state();
                for b in &st.players {
                    assert!(b.pos.x.abs() <= hl && b.pos.y.abs() <= hw, "{}", s.name);
                }
                assert!(st.ball.pos.x.abs() <= hl && st.ball.pos.y.abs() <= hw);
                let again = Match::new(config.clone(), seed).unwrap();
                assert_eq!(again.state(), st);
            }
            // The scenario's own jitter moves the start from seed to seed.
            let a = Match::new(s.config.clone(), 1).unwrap();
            let b = Match::new(s.config.clone(), 2).unwrap();
            assert_eq!(
                a.state() != b.state(),
                s.config.start_jitter > 0.0,
                "{}",
                s.name
            );
        }
    }

    #[test]
    fn a_start_is_used_exactly_without_jitter() {
        let mut s = scenario("3v1-keeper").unwrap();
        s.config.start_jitter = 0.0;
        s.config.start.as_mut().unwrap().ball_jitter = 0.0;
        let game = Match::new(s.config.clone(), 3).unwrap();
        let st = game.state();
        let start = s.config.start.as_ref().unwrap();
        for (b, p) in st.players.iter().zip(start.home.iter().chain(&start.away)) {
            assert_eq!([b.pos.x, b.pos.y], *p);
        }
        let dirs: Vec<f32> = st.players.iter().map(|b| b.dir).collect();
        assert_eq!(dirs, [0.0, 0.0, 0.0, -180.0, -180.0]);
        assert_eq!([st.ball.pos.x, st.ball.pos.y], start.ball);
    }

    #[test]
    fn an_away_learner_loses_the_ball_to_a_home_kick_and_batches_reset_early() {
        // 2 v 5 from the formation, the learner away: home's chase kicks the
        // ball (from the centre, where chase runs) and so ends the game for away.
        let config = MatchConfig {
            players_per_team: 2,
            away_players_per_team: Some(5),
            max_cycles: 200,
            episode: EpisodeConfig {
                learner: Side::Away,
                end_on_lost: true,
                ..EpisodeConfig::default()
            },
            ..MatchConfig::default()
        };
        let mut game = Match::new(config.clone(), 2).unwrap();
        assert_eq!(game.state().players.len(), 7);
        // The away formation is the 5-player one, mirrored.
        let five = crate::formation::home_formation(5, &config.field);
        assert_eq!(game.state().players[2].pos, -five[0]);
        let mut home = Bot::for_team(BotKind::Chase, &config, 0);
        let mut away = Bot::for_team(BotKind::Still, &config, 1);
        let result = play(&mut game, &mut home, &mut away, 2).unwrap();
        assert_eq!(game.early_end(), Some(EarlyEnd::Lost));
        let first_home_kick = result.cycles;
        assert!(first_home_kick < 200);
        // A batch of the same game reports it over at that cycle and autoresets.
        let mut batch = crate::MatchBatch::new(config.clone(), &[2]).unwrap();
        let players = config.num_players();
        let mut obs = vec![0.0; players * OBS_SIZE];
        let mut rewards = vec![0.0; players];
        let mut actions = vec![0.0; players * ACTION_SIZE];
        let mut probe = Match::new(config.clone(), 2).unwrap();
        home.reset(crate::policy_seeds(2)[0]);
        for cycle in 1..=first_home_kick {
            let o = probe.observations().to_vec();
            home.act(&o[..2 * OBS_SIZE], &mut actions[..2 * ACTION_SIZE])
                .unwrap();
            probe.step(&actions).unwrap();
            let (mut term, mut reset) = ([false], [false]);
            let mut finals = vec![0.0; players * OBS_SIZE];
            batch
                .step_autoreset_into(
                    &actions,
                    crate::Autoreset::SameStep,
                    crate::AutoresetBuffers {
                        observations: &mut obs,
                        rewards: &mut rewards,
                        terminated: &mut term,
                        reset: &mut reset,
                        final_observations: &mut finals,
                    },
                )
                .unwrap();
            assert_eq!(term[0], cycle == first_home_kick, "cycle {cycle}");
        }
        assert_eq!(batch.matches()[0].cycle(), 0);
    }

    #[test]
    fn the_inputs_of_a_3_v_2_start_are_the_hand_computed_ones() {
        // 3v1-keeper without jitter. SPEC 2: an empty sector reads D_MAX (140).
        use crate::units::index::*;
        let mut s = scenario("3v1-keeper").unwrap();
        s.config.start_jitter = 0.0;
        s.config.start.as_mut().unwrap().ball_jitter = 0.0;
        let game = Match::new(s.config.clone(), 0).unwrap();
        let obs = game.observations();
        let row = |i: usize| &obs[i * OBS_SIZE..(i + 1) * OBS_SIZE];
        let near = |got: f32, want: f32| (got - want).abs() < 1e-4;
        let wing = (26.0f32 * 26.0 + 12.0 * 12.0).sqrt(); // (25, +-12) from (51, 0)
                                                          // home_1 at (28, 0) facing +x: the ball 2 m ahead, both defenders straight
                                                          // ahead (the nearer 12 m), its two teammates behind it (outside every sector).
        let h = row(1);
        let want = [
            (BALL_DISTANCE, 2.0),
            (BALL_DIRECTION, 0.0),
            (TEAMMATE_SECTOR_1, 140.0),
            (TEAMMATE_SECTOR_2, 140.0),
            (TEAMMATE_SECTOR_3, 140.0),
            (OPPONENT_SECTOR_1, 140.0),
            (OPPONENT_SECTOR_2, 12.0),
            (OPPONENT_SECTOR_3, 140.0),
            (BORDERS_SEEN, 1.0),
            (BORDER_DISTANCE, 24.5),
            (OWN_GOAL_DISTANCE, 80.5),
            (OPPONENT_GOAL_DISTANCE, 24.5),
            (OPPONENT_GOAL_DIRECTION, 0.0),
        ];
        for (k, v) in want {
            assert!(near(h[k], v), "home_1 input {k}: {} vs {v}", h[k]);
        }
        // away_0, the keeper at (51, 0) facing -x: its defender 11 m ahead, the
        // attackers on the wings 24.8 degrees to each side, home_1 23 m ahead.
        let k = row(3);
        let want = [
            (BALL_DISTANCE, 21.0),
            (BALL_DIRECTION, 0.0),
            (TEAMMATE_SECTOR_2, 11.0),
            (TEAMMATE_SECTOR_1, 140.0),
            (OPPONENT_SECTOR_1, wing),
            (OPPONENT_SECTOR_2, 23.0),
            (OPPONENT_SECTOR_3, wing),
            (BORDERS_SEEN, 1.0),
            (BORDER_DISTANCE, 103.5),
            (OWN_GOAL_DISTANCE, 1.5),
            (OPPONENT_GOAL_DISTANCE, 103.5),
            (OPPONENT_GOAL_DIRECTION, 0.0),
        ];
        for (i, v) in want {
            assert!(near(k[i], v), "away_0 input {i}: {} vs {v}", k[i]);
        }
        // The one-player team of penalty-empty-goal sees no teammate anywhere.
        let mut p = scenario("penalty-empty-goal").unwrap();
        p.config.start_jitter = 0.0;
        let game = Match::new(p.config, 0).unwrap();
        let o = &game.observations()[..OBS_SIZE];
        assert_eq!(o[TEAMMATE_SECTOR_1..=OPPONENT_SECTOR_3], [140.0; 6]);
        assert!(near(o[OPPONENT_GOAL_DISTANCE], 14.0));
    }
}
