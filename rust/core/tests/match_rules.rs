//! Whole-match behaviour through the public step API.

use sos_soccer::{
    Ball, Body, Event, Match, MatchBatch, MatchConfig, MatchState, RewardMode, StepError, Vec2,
};

fn small(n: usize) -> MatchConfig {
    MatchConfig {
        players_per_team: n,
        ..Default::default()
    }
}

fn idle(m: &Match) -> Vec<f32> {
    vec![0.0; m.config().num_players() * 4]
}

fn with_ball(m: &mut Match, pos: Vec2, vel: Vec2) {
    let mut s = m.state().clone();
    s.ball = Ball { pos, vel };
    m.set_state(s).unwrap();
}

#[test]
fn goal_detected_when_the_ball_crosses_between_two_cycles() {
    let mut m = Match::new(small(1), 1).unwrap();
    // 52.0 -> 54.0 in one cycle: never on the line at a cycle boundary.
    with_ball(&mut m, Vec2::new(52.0, 1.0), Vec2::new(2.0, 0.0));
    m.step(&idle(&m)).unwrap();
    assert_eq!(m.result().score, [1, 0]);
    assert_eq!(
        m.state().ball,
        Ball::default(),
        "back to the centre at rest"
    );
    assert!(m.events().contains(&Event::Goal { cycle: 1, team: 0 }));
    assert!(
        (m.rewards()[0] - 1.0).abs() < 1e-6,
        "a goal is worth 1.0 in fitness mode"
    );
    assert_eq!(m.rewards()[1], 0.0);
    with_ball(&mut m, Vec2::new(-51.0, -6.0), Vec2::new(-2.5, 0.0));
    m.step(&idle(&m)).unwrap();
    assert_eq!(m.result().score, [1, 1]);
    assert_eq!(m.result().counts[1].goals, 1);
}

#[test]
fn ball_out_goes_to_the_centre_at_rest_and_halves_the_kick() {
    let cfg = small(1);
    let mut m = Match::new(cfg, 1).unwrap();
    // Home player next to the ball near the touch line, kicks it over the line.
    let mut s = m.state().clone();
    s.players[0] = Body {
        pos: Vec2::new(0.0, 32.0),
        vel: Vec2::ZERO,
        dir: 90.0,
    };
    s.ball = Ball {
        pos: Vec2::new(0.0, 32.5),
        vel: Vec2::ZERO,
    };
    m.set_state(s).unwrap();
    let mut a = idle(&m);
    a[2] = 100.0; // kick power
    m.step(&a).unwrap();
    let counts = m.result().counts[0];
    assert_eq!(counts.kicks, 1);
    // The kick of 2.7-ish m/cycle from y=32.5 is over y=34 after one cycle.
    assert_eq!(counts.out_kicks, 1);
    assert_eq!(counts.counted_out_kicks, 1);
    assert_eq!(m.state().ball, Ball::default());
    assert_eq!(
        m.result().fitness[0],
        10_000.0,
        "a kick out counts half of 20 000"
    );
    assert!(m.events().iter().any(|e| matches!(e, Event::Out { .. })));
}

#[test]
fn first_ten_kicks_count_in_a_real_game() {
    let mut m = Match::new(small(1), 1).unwrap();
    // Put the ball at the player's feet before each of 15 cycles: 15 kicks, only ten count.
    for _ in 0..15 {
        let mut s = m.state().clone();
        s.players[0] = Body {
            pos: Vec2::new(0.0, 0.0),
            vel: Vec2::ZERO,
            dir: 0.0,
        };
        s.ball = Ball {
            pos: Vec2::new(0.5, 0.0),
            vel: Vec2::ZERO,
        };
        m.set_state(s).unwrap();
        let mut a = idle(&m);
        a[2] = 10.0;
        m.step(&a).unwrap();
    }
    let c = m.result().counts[0];
    assert_eq!(c.kicks, 15);
    assert_eq!(
        m.result().fitness[0],
        10.0 * 20_000.0
            + 1_000.0 * c.near_ball as f64
            + c.coverage as f64
            + 250_000.0 * c.ball_towards_goal as f64
    );
    assert_eq!(c.counted_kicks, 10);
}

#[test]
fn rejected_step_changes_nothing() {
    let mut m = Match::new(small(2), 3).unwrap();
    let a = vec![50.0; 16];
    m.step(&a).unwrap();
    let before = (m.state().clone(), m.observations().to_vec(), m.result());
    let mut bad = a.clone();
    bad[13] = f32::NAN;
    match m.step(&bad) {
        Err(StepError::NotFinite { agent, index, .. }) => {
            assert_eq!(agent, "away_1");
            assert_eq!(index, 1);
        }
        other => panic!("{other:?}"),
    }
    let err = m.step(&a[..15]).unwrap_err();
    assert!(err.to_string().contains("expected 16"), "{err}");
    assert_eq!(
        (m.state().clone(), m.observations().to_vec(), m.result()),
        before
    );
    m.step(&a).unwrap();
    assert_eq!(m.cycle(), 2);
}

#[test]
fn final_whistle_after_max_cycles() {
    let mut m = Match::new(
        MatchConfig {
            max_cycles: 5,
            ..small(1)
        },
        0,
    )
    .unwrap();
    for _ in 0..5 {
        m.step(&idle(&m)).unwrap();
    }
    assert!(m.is_over());
    assert!(matches!(
        m.step(&idle(&m)),
        Err(StepError::GameOver { cycles: 5 })
    ));
    m.reset(0);
    assert!(!m.is_over());
}

fn play(cfg: MatchConfig, seed: u64) -> (Vec<f32>, Vec<f32>, sos_soccer::GameResult, MatchState) {
    let mut m = Match::new(cfg, seed).unwrap();
    let players = m.config().num_players();
    let mut all_obs = vec![];
    let mut all_rew = vec![];
    let mut t = 0.0f32;
    while !m.is_over() {
        let mut a = vec![0.0; players * 4];
        for (i, v) in a.chunks_mut(4).enumerate() {
            let o = &m.observations()[i * 13..];
            v[0] = 100.0;
            v[1] = o[1] * 0.5 + (t * 0.1).sin() * 10.0;
            v[2] = 100.0;
            v[3] = o[12];
        }
        t += 1.0;
        m.step(&a).unwrap();
        all_obs.extend_from_slice(m.observations());
        all_rew.extend_from_slice(m.rewards());
    }
    (all_obs, all_rew, m.result(), m.state().clone())
}

#[test]
fn deterministic_and_noise_depends_on_seed() {
    let cfg = MatchConfig {
        noise: true,
        ..Default::default()
    };
    let a = play(cfg.clone(), 11);
    let b = play(cfg.clone(), 11);
    assert_eq!(
        a.0.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        b.0.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
    );
    assert_eq!(a.1, b.1);
    assert_eq!(a.2, b.2);
    let c = play(cfg, 12);
    assert_ne!(a.3, c.3, "noise is drawn from the seed");
    // A chasing game actually plays: kicks, coverage, ball samples.
    let r = &a.2;
    assert!(r.counts[0].kicks + r.counts[1].kicks > 0);
    assert!(r.counts[0].coverage + r.counts[1].coverage <= 64 * 12);
}

#[test]
fn jitter_changes_the_start_per_seed() {
    let cfg = MatchConfig {
        start_jitter: 1.0,
        ..Default::default()
    };
    let a = Match::new(cfg.clone(), 1).unwrap();
    let b = Match::new(cfg.clone(), 1).unwrap();
    let c = Match::new(cfg, 2).unwrap();
    assert_eq!(a.state(), b.state());
    assert_ne!(a.state(), c.state());
    let fixed1 = Match::new(MatchConfig::default(), 1).unwrap();
    let fixed2 = Match::new(MatchConfig::default(), 2).unwrap();
    assert_eq!(
        fixed1.state(),
        fixed2.state(),
        "no jitter: the fixed formation"
    );
}

#[test]
fn start_formation_is_mirrored_and_faces_the_opponent_goal() {
    let m = Match::new(MatchConfig::default(), 0).unwrap();
    let s = m.state();
    for k in 0..11 {
        let (h, a) = (s.players[k], s.players[11 + k]);
        assert_eq!(a.pos, -h.pos);
        assert!(h.pos.x < 0.0);
        assert_eq!(h.dir, 0.0);
        assert_eq!(a.dir, -180.0);
    }
    // Same observation for mirrored twins at the start.
    let o = m.observations();
    for k in 0..11 * 13 {
        assert!(
            (o[k] - o[11 * 13 + k]).abs() < 1e-3,
            "input {k}: {} vs {}",
            o[k],
            o[11 * 13 + k]
        );
    }
}

#[test]
fn reward_modes() {
    for (mode, expect_home, expect_away) in [
        (RewardMode::Fitness, 1.0, 0.0),
        (RewardMode::ZeroSum, 1.0, -1.0),
        (RewardMode::Goals, 1.0, -1.0),
    ] {
        let mut m = Match::new(
            MatchConfig {
                reward_mode: mode,
                ..small(1)
            },
            1,
        )
        .unwrap();
        with_ball(&mut m, Vec2::new(52.0, 0.0), Vec2::new(2.0, 0.0));
        m.step(&idle(&m)).unwrap();
        assert!((m.rewards()[0] - expect_home).abs() < 1e-6, "{mode:?}");
        assert!((m.rewards()[1] - expect_away).abs() < 1e-6, "{mode:?}");
    }
    // A whole game's fitness rewards add up to the final fitness / goal weight.
    let mut m = Match::new(MatchConfig::default(), 1).unwrap();
    let mut total = [0.0f64; 2];
    while !m.is_over() {
        m.step(&vec![30.0; 22 * 4]).unwrap();
        total[0] += m.rewards()[0] as f64;
        total[1] += m.rewards()[11] as f64;
    }
    let f = m.result().fitness;
    assert!((total[0] - f[0] / 1e7).abs() < 1e-5 && (total[1] - f[1] / 1e7).abs() < 1e-5);
}

#[test]
fn batch_equals_single_matches_and_rejects_whole_step() {
    let cfg = MatchConfig {
        noise: true,
        ..small(3)
    };
    let seeds = [5u64, 6, 7, 8, 9, 10, 11, 12, 13];
    let mut batch = MatchBatch::new(cfg.clone(), &seeds).unwrap();
    let mut singles: Vec<Match> = seeds
        .iter()
        .map(|&s| Match::new(cfg.clone(), s).unwrap())
        .collect();
    let per = 6 * 4;
    for t in 0..50 {
        let actions: Vec<f32> = (0..seeds.len() * per)
            .map(|k| ((k * 7 + t) % 200) as f32 - 100.0)
            .collect();
        batch.step(&actions).unwrap();
        for (i, m) in singles.iter_mut().enumerate() {
            m.step(&actions[i * per..(i + 1) * per]).unwrap();
            assert_eq!(
                &batch.observations()[i * 6 * 13..(i + 1) * 6 * 13],
                m.observations()
            );
            assert_eq!(&batch.rewards()[i * 6..(i + 1) * 6], m.rewards());
        }
    }
    let before = batch.observations().to_vec();
    let mut bad = vec![0.0; seeds.len() * per];
    bad[per * 4 + 2] = f32::INFINITY;
    let err = batch.step(&bad).unwrap_err();
    assert!(err.to_string().contains("match 4"), "{err}");
    assert_eq!(batch.observations(), &before[..]);
    assert_eq!(batch.matches()[0].cycle(), 50);
}

#[test]
fn autoreset_next_step_and_same_step() {
    use sos_soccer::batch::next_seed;
    use sos_soccer::{Autoreset, AutoresetBuffers};
    let cfg = MatchConfig {
        max_cycles: 3,
        noise: true,
        start_jitter: 0.5,
        ..small(2)
    };
    for mode in [Autoreset::NextStep, Autoreset::SameStep] {
        let mut batch = MatchBatch::new(cfg.clone(), &[1, 2]).unwrap();
        let (mut obs, mut fin) = (vec![0.0; 2 * 4 * 13], vec![0.0; 2 * 4 * 13]);
        let mut rew = vec![0.0; 8];
        let (mut term, mut reset) = (vec![false; 2], vec![false; 2]);
        let actions = vec![40.0; 2 * 4 * 4];
        let mut log = vec![];
        for _ in 0..5 {
            batch
                .step_autoreset_into(
                    &actions,
                    mode,
                    AutoresetBuffers {
                        observations: &mut obs,
                        rewards: &mut rew,
                        terminated: &mut term,
                        reset: &mut reset,
                        final_observations: &mut fin,
                    },
                )
                .unwrap();
            log.push((term[0], reset[0], batch.matches()[0].cycle()));
        }
        let expected_first_obs = Match::new(cfg.clone(), next_seed(1))
            .unwrap()
            .observations()
            .to_vec();
        match mode {
            Autoreset::NextStep => {
                assert_eq!(
                    log,
                    vec![
                        (false, false, 1),
                        (false, false, 2),
                        (true, false, 3),
                        (false, true, 0),
                        (false, false, 1)
                    ]
                );
            }
            Autoreset::SameStep => {
                assert_eq!(
                    log,
                    vec![
                        (false, false, 1),
                        (false, false, 2),
                        (true, true, 0),
                        (false, false, 1),
                        (false, false, 2)
                    ]
                );
            }
        }
        assert_eq!(batch.matches()[0].seed(), next_seed(1));
        // The reset game is the one a fresh match with the next seed plays.
        let mut fresh = Match::new(cfg.clone(), next_seed(1)).unwrap();
        assert_eq!(fresh.observations(), &expected_first_obs[..]);
        let steps = batch.matches()[0].cycle();
        for _ in 0..steps {
            fresh.step(&actions[..16]).unwrap();
        }
        assert_eq!(&obs[..4 * 13], fresh.observations());
    }
}
