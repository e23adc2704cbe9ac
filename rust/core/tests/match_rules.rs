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

/// A chasing team that kicks towards the goal: it reads the observations, so any
/// difference between two games shows up in every later cycle.
fn chase(observations: &[f32], cycle: u32, actions: &mut [f32]) {
    let wobble = (cycle as f32 * 0.1).sin() * 10.0;
    for (a, o) in actions
        .chunks_exact_mut(4)
        .zip(observations.chunks_exact(13))
    {
        a[0] = 100.0;
        a[1] = o[1] * 0.5 + wobble;
        a[2] = 100.0;
        a[3] = o[12];
    }
}

/// Everything a game produced from some cycle on, observations as bits.
#[derive(Debug, PartialEq)]
struct Trace {
    observation_bits: Vec<u32>,
    rewards: Vec<f32>,
    result: sos_soccer::GameResult,
    state: MatchState,
}

/// Plays `m` to the final whistle with the chasing team on both sides.
fn play_out(m: &mut Match) -> Trace {
    let mut actions = idle(m);
    let (mut observation_bits, mut rewards) = (vec![], vec![]);
    while !m.is_over() {
        chase(m.observations(), m.cycle(), &mut actions);
        m.step(&actions).unwrap();
        observation_bits.extend(m.observations().iter().map(|x| x.to_bits()));
        rewards.extend_from_slice(m.rewards());
    }
    Trace {
        observation_bits,
        rewards,
        result: m.result(),
        state: m.state().clone(),
    }
}

fn noisy_jittered() -> MatchConfig {
    MatchConfig {
        noise: true,
        start_jitter: 0.5,
        ..Default::default()
    }
}

#[test]
fn same_game_from_every_construction_path() {
    let cfg = noisy_jittered();
    let reference = play_out(&mut Match::new(cfg.clone(), 11).unwrap());
    let r = &reference.result;
    assert!(
        r.counts[0].kicks + r.counts[1].kicks > 0,
        "the chasing game plays"
    );

    // A match built with another seed, half played, then reset(11): the reset reseeds
    // the noise, redraws the jitter and clears every count.
    let mut reused = Match::new(cfg.clone(), 5).unwrap();
    let mut actions = idle(&reused);
    for _ in 0..137 {
        chase(reused.observations(), reused.cycle(), &mut actions);
        reused.step(&actions).unwrap();
    }
    reused.reset(11);
    assert_eq!(play_out(&mut reused), reference, "reset(11) after a game");

    // Match 6 of a batch of 9 (3 rayon tasks), its neighbours playing other games.
    let seeds = [3u64, 4, 5, 6, 7, 8, 11, 12, 13];
    let mut batch = MatchBatch::new(cfg.clone(), &seeds).unwrap();
    let (per_obs, per_act) = (22 * 13, 22 * 4);
    let mut actions = vec![0.0; seeds.len() * per_act];
    let mut bits = vec![];
    while !batch.matches()[6].is_over() {
        let cycle = batch.matches()[0].cycle();
        for (obs, act) in batch
            .observations()
            .chunks_exact(per_obs)
            .zip(actions.chunks_exact_mut(per_act))
        {
            chase(obs, cycle, act);
        }
        batch.step(&actions).unwrap();
        bits.extend(
            batch.observations()[6 * per_obs..7 * per_obs]
                .iter()
                .map(|x| x.to_bits()),
        );
    }
    assert_eq!(bits, reference.observation_bits, "in a batch");
    assert_eq!(batch.matches()[6].result(), reference.result);
    assert_eq!(batch.matches()[6].state(), &reference.state);

    // A copy taken after 100 cycles and finished on another thread.
    let mut original = Match::new(cfg, 11).unwrap();
    let mut actions = idle(&original);
    for _ in 0..100 {
        chase(original.observations(), original.cycle(), &mut actions);
        original.step(&actions).unwrap();
    }
    let mut copy = original.clone();
    let tail = std::thread::spawn(move || play_out(&mut copy))
        .join()
        .unwrap();
    assert_eq!(
        tail.observation_bits[..],
        reference.observation_bits[100 * per_obs..]
    );
    assert_eq!(tail.rewards[..], reference.rewards[100 * 22..]);
    assert_eq!(tail.result, reference.result);
}

#[test]
fn the_seed_acts_only_through_noise_and_jitter() {
    let plain = MatchConfig::default();
    let a = play_out(&mut Match::new(plain.clone(), 11).unwrap());
    let b = play_out(&mut Match::new(plain, 12).unwrap());
    assert_eq!(
        a, b,
        "the paper's game (no noise, no jitter) ignores the seed"
    );
    let noisy = MatchConfig {
        noise: true,
        ..Default::default()
    };
    let a = play_out(&mut Match::new(noisy.clone(), 11).unwrap());
    let c = play_out(&mut Match::new(noisy, 12).unwrap());
    assert_ne!(a.state, c.state, "noise is drawn from the seed");
}

#[test]
fn whole_game_fitness_of_a_constructed_placement() {
    // One player each, standing still for 100 cycles: home at the centre, away at
    // (40, 0), the ball at rest at (10, 0). By hand (SPEC 4 and the 8 x 8 cell centres):
    // - coverage at cycles 25, 50, 75, 100: the bisector x = 20 gives away the columns
    //   x = 32.8 and 45.9 (16 cells), home the other 48;
    // - near the ball at 20, 40, 60, 80, 100: home 10 m, away 30 m: home, 5 times;
    // - ball towards goal at 10, 20, ..., 100: x = 10 is nearer the +x goal: home, 10 times.
    let mut m = Match::new(
        MatchConfig {
            max_cycles: 100,
            ..small(1)
        },
        1,
    )
    .unwrap();
    let mut s = m.state().clone();
    s.players[0] = Body {
        pos: Vec2::new(0.0, 0.0),
        vel: Vec2::ZERO,
        dir: 0.0,
    };
    s.players[1] = Body {
        pos: Vec2::new(40.0, 0.0),
        vel: Vec2::ZERO,
        dir: -180.0,
    };
    s.ball = Ball {
        pos: Vec2::new(10.0, 0.0),
        vel: Vec2::ZERO,
    };
    m.set_state(s).unwrap();
    let mut home_rewards = 0.0f64;
    while !m.is_over() {
        m.step(&idle(&m)).unwrap();
        home_rewards += m.rewards()[0] as f64;
    }
    let r = m.result();
    let home = r.counts[0];
    let away = r.counts[1];
    assert_eq!(
        (home.coverage, home.near_ball, home.ball_towards_goal),
        (4 * 48, 5, 10)
    );
    assert_eq!(
        (away.coverage, away.near_ball, away.ball_towards_goal),
        (4 * 16, 0, 0)
    );
    assert_eq!(home.kicks + away.kicks + home.goals + away.goals, 0);
    assert_eq!(r.fitness, [192.0 + 5_000.0 + 2_500_000.0, 64.0]);
    assert_eq!(r.winner(), Some(sos_soccer::HOME));
    assert!((home_rewards - 2_505_192.0 / 1e7).abs() < 1e-6);
}

/// One cycle from a constructed state: `bodies` (pos, vel, dir) for the players, the
/// ball at `ball`, and one action row per player.
fn one_cycle(n: usize, bodies: &[Body], ball: Vec2, actions: &[[f32; 4]]) -> Match {
    let mut m = Match::new(small(n), 1).unwrap();
    let mut s = m.state().clone();
    s.players.copy_from_slice(bodies);
    s.ball = Ball {
        pos: ball,
        vel: Vec2::ZERO,
    };
    m.set_state(s).unwrap();
    m.step(&actions.concat()).unwrap();
    m
}

fn body(x: f32, y: f32, vx: f32, vy: f32, dir: f32) -> Body {
    Body {
        pos: Vec2::new(x, y),
        vel: Vec2::new(vx, vy),
        dir,
    }
}

fn assert_near(got: Vec2, expected: (f32, f32), what: &str) {
    assert!(
        (got.x - expected.0).abs() < 1e-5 && (got.y - expected.1).abs() < 1e-5,
        "{what}: {got:?}, expected {expected:?}"
    );
}

#[test]
fn players_are_held_inside_the_margin() {
    // |x| <= 52.5 + 5 = 57.5 and |y| <= 34 + 5 = 39 (SPEC 1); a full dash from rest
    // gives 100 x 0.006 = 0.6 m/cycle along the body, decayed by 0.4 after the move.
    let m = one_cycle(
        2,
        &[
            // 57.0 + 0.6 = 57.6: stopped at 57.5, x velocity zeroed.
            body(57.0, 0.0, 0.0, 0.0, 0.0),
            // (-57.3, -38.9) + (-0.4243, -0.4243) is beyond both walls: held in the corner.
            body(-57.3, -38.9, 0.0, 0.0, -135.0),
            // At 60 degrees: (0.3, 0.5196); y 38.8 + 0.5196 is beyond 39, x moves on.
            body(10.0, 38.8, 0.0, 0.0, 60.0),
            // Half a dash: 57.0 + 0.3 = 57.3 stays inside, nothing held.
            body(57.0, 0.0, 0.0, 0.0, 0.0),
        ],
        Vec2::new(0.0, -20.0),
        &[
            [100.0, 0.0, 0.0, 0.0],
            [100.0, 0.0, 0.0, 0.0],
            [100.0, 0.0, 0.0, 0.0],
            [50.0, 0.0, 0.0, 0.0],
        ],
    );
    let p = &m.state().players;
    assert_near(p[0].pos, (57.5, 0.0), "x wall: position");
    assert_near(p[0].vel, (0.0, 0.0), "x wall: velocity");
    assert_near(p[1].pos, (-57.5, -39.0), "corner: position");
    assert_near(p[1].vel, (0.0, 0.0), "corner: velocity");
    assert_near(p[2].pos, (10.3, 39.0), "y wall: position");
    assert_near(p[2].vel, (0.3 * 0.4, 0.0), "y wall: only vy zeroed");
    assert_near(p[3].pos, (57.3, 0.0), "inside: position");
    assert_near(p[3].vel, (0.3 * 0.4, 0.0), "inside: velocity decays");
}

#[test]
fn turn_then_dash_then_kick_within_one_cycle() {
    let away_far = body(-40.0, 20.0, 0.0, 0.0, -180.0);
    // Moving at 0.2 m/cycle, turn 90 and dash 100. Turn first, with the speed before the
    // dash: 90 / (1 + 5 x 0.2) = 45 degrees; then the dash along 45: 0.6 (0.7071, 0.7071)
    // added to (0.2, 0) gives (0.6243, 0.4243); the move takes that, the decay leaves 0.4 of it.
    // (Dash first would turn only 90 / (1 + 5 x 0.8) = 18 degrees and move along +x.)
    let m = one_cycle(
        1,
        &[body(0.0, 0.0, 0.2, 0.0, 0.0), away_far],
        Vec2::new(0.0, -20.0),
        &[[100.0, 90.0, 0.0, 0.0], [0.0; 4]],
    );
    let p = m.state().players[0];
    assert!((p.dir - 45.0).abs() < 1e-4, "{}", p.dir);
    let c = 0.6 * std::f32::consts::FRAC_1_SQRT_2;
    assert_near(p.pos, (0.2 + c, c), "moved along the new heading");
    assert_near(p.vel, (0.4 * (0.2 + c), 0.4 * c), "then decayed");

    // From rest, touching the ball straight ahead (0.3 + 0.085 = 0.385 m): turn 90, dash
    // 100, kick 100 at 0 relative. The kick sees the new heading: the ball is now 90
    // degrees to the side, effective power 100 x 0.027 x (1 - 0.25 x 90/180) = 2.3625,
    // along 90 + 0 = +y; and it sees the start-of-cycle positions (gap 0).
    let m = one_cycle(
        1,
        &[body(0.0, 0.0, 0.0, 0.0, 0.0), away_far],
        Vec2::new(0.385, 0.0),
        &[[100.0, 90.0, 100.0, 0.0], [0.0; 4]],
    );
    let (p, ball) = (m.state().players[0], m.state().ball);
    assert!((p.dir - 90.0).abs() < 1e-4, "{}", p.dir);
    assert_near(p.pos, (0.0, 0.6), "dashed along the new heading");
    assert_near(ball.pos, (0.385, 2.3625), "kicked along the new heading");
    assert_near(ball.vel, (0.0, 2.3625 * 0.94), "then decayed");
    assert_eq!(
        m.events(),
        &[Event::Kick {
            cycle: 1,
            player: 0
        }]
    );
    assert_eq!(m.result().counts[0].kicks, 1);

    // The kick direction is relative to the turned body: 90 - 90 = 0, along +x.
    let m = one_cycle(
        1,
        &[body(0.0, 0.0, 0.0, 0.0, 0.0), away_far],
        Vec2::new(0.385, 0.0),
        &[[0.0, 90.0, 100.0, -90.0], [0.0; 4]],
    );
    assert_near(m.state().ball.pos, (0.385 + 2.3625, 0.0), "kicked along +x");
    assert_near(m.state().players[0].pos, (0.0, 0.0), "no dash: no move");
}

#[test]
fn noise_is_uniform_within_rand_times_speed() {
    // Each cycle: every body gets a known velocity, nobody acts, so the move is
    // velocity + noise, and noise / (rand x speed) should be uniform on [-1, 1] (SPEC 1,
    // rcssserver: player_rand 0.1, ball_rand 0.05), each component on its own.
    let cycles = 1000;
    let cfg = MatchConfig {
        noise: true,
        max_cycles: cycles,
        ..Default::default()
    };
    let plain = MatchConfig {
        noise: false,
        ..cfg.clone()
    };
    let (player_rand, ball_rand) = (cfg.physics.player_rand, cfg.physics.ball_rand);
    let mut noisy = Match::new(cfg, 7).unwrap();
    let mut quiet = Match::new(plain, 7).unwrap();
    let mut state = noisy.state().clone();
    // Speeds 0.2 .. 1.0 m/cycle in all directions, players near the centre (no margin).
    for (k, b) in state.players.iter_mut().enumerate() {
        let speed = 0.2 + 0.8 * k as f32 / 21.0;
        let heading = (37.0 * k as f32).to_radians();
        b.pos = Vec2::new(-10.0 + (k % 6) as f32 * 4.0, -8.0 + (k / 6) as f32 * 5.0);
        b.vel = Vec2::new(heading.cos(), heading.sin()) * speed;
    }
    state.ball = Ball {
        pos: Vec2::ZERO,
        vel: Vec2::new(1.2, -1.6), // speed 2: ball noise up to 0.05 x 2 = 0.1
    };
    let mut scaled = vec![]; // noise / (rand x speed), per component
    let mut pairs = 0.0f64; // sum of x * y of the scaled components
    for _ in 0..cycles {
        noisy.set_state(state.clone()).unwrap();
        noisy.step(&idle(&noisy)).unwrap();
        let after = noisy.state();
        let bodies = state
            .players
            .iter()
            .zip(&after.players)
            .map(|(b, a)| (b.pos, b.vel, a.pos, player_rand))
            .chain([(state.ball.pos, state.ball.vel, after.ball.pos, ball_rand)]);
        for (pos, vel, moved_to, rand) in bodies {
            let noise = (moved_to - pos) - vel;
            let u = noise / (rand * vel.length());
            scaled.extend([u.x as f64, u.y as f64]);
            pairs += (u.x * u.y) as f64;
        }
    }
    let n = scaled.len() as f64;
    assert_eq!(n as u32, cycles * 23 * 2);
    let largest = scaled.iter().fold(0.0f64, |m, u| m.max(u.abs()));
    assert!(
        largest <= 1.001,
        "a component beyond rand x speed: {largest}"
    );
    assert!(
        largest > 0.99,
        "the noise never comes near rand x speed: {largest}"
    );
    // Uniform on [-1, 1]: mean 0, variance 1/3, a tenth in each of 10 equal bins,
    // x and y independent (mean of x y is 0). Standard errors: 0.003, 0.0014, 0.0014, 0.002.
    let mean = scaled.iter().sum::<f64>() / n;
    let variance = scaled.iter().map(|u| u * u).sum::<f64>() / n - mean * mean;
    assert!(mean.abs() < 0.015, "mean {mean}");
    assert!((variance - 1.0 / 3.0).abs() < 0.01, "variance {variance}");
    let mut bins = [0u32; 10];
    for u in &scaled {
        bins[(((u + 1.0) * 5.0) as usize).min(9)] += 1;
    }
    for (k, count) in bins.iter().enumerate() {
        let share = *count as f64 / n;
        assert!((share - 0.1).abs() < 0.008, "bin {k}: {share}");
    }
    let correlation = pairs / (n / 2.0) / (1.0 / 3.0);
    assert!(
        correlation.abs() < 0.03,
        "x and y noise correlated: {correlation}"
    );

    // Without noise the same cycle moves exactly by the velocity.
    quiet.set_state(state.clone()).unwrap();
    quiet.step(&idle(&quiet)).unwrap();
    for (b, a) in state.players.iter().zip(&quiet.state().players) {
        assert_near(a.pos - b.pos, (b.vel.x, b.vel.y), "no noise");
    }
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

/// Potential-based shaping at match level (Ng et al. 1999): a ball rolling towards
/// the away goal earns home the potential difference, hand-computed from the ball's
/// known path; the way back gives it back; it is zero-sum; the fitness never sees it.
#[test]
fn shaping_rewards_ball_progress_and_gives_it_back() {
    use sos_soccer::ShapingConfig;
    let cfg = MatchConfig {
        reward_mode: RewardMode::Goals,
        shaping: ShapingConfig {
            ball_progress: 1.0,
            ball_approach: 0.0,
            player_approach: 0.0,
            gamma: 1.0,
        },
        ..small(1)
    };
    // Players far off the ball's line (y = 20) so nobody kicks it.
    let players = [
        body(-40.0, 30.0, 0.0, 0.0, 0.0),
        body(40.0, 30.0, 0.0, 0.0, 180.0),
    ];
    let start = |vel: Vec2| {
        let mut m = Match::new(cfg.clone(), 1).unwrap();
        let mut s = m.state().clone();
        s.players.copy_from_slice(&players);
        s.ball = Ball {
            pos: Vec2::new(0.0, 20.0),
            vel,
        };
        m.set_state(s).unwrap();
        m
    };
    // phi = (|ball - (-52.5, 0)| - |ball - (52.5, 0)|) / 105 for home.
    let phi = |p: Vec2| {
        ((p - Vec2::new(-52.5, 0.0)).length() - (p - Vec2::new(52.5, 0.0)).length()) / 105.0
    };
    // The ball rolls +x at 2 m/cycle, decaying by 0.94 (noise off): after one cycle at x = 2.
    let mut m = start(Vec2::new(2.0, 0.0));
    m.step(&idle(&m)).unwrap();
    let expect = phi(Vec2::new(2.0, 20.0)) - phi(Vec2::new(0.0, 20.0));
    assert!(expect > 0.01);
    assert!(
        (m.rewards()[0] - expect).abs() < 1e-6,
        "{} vs {expect}",
        m.rewards()[0]
    );
    assert_eq!(m.rewards()[1], -m.rewards()[0], "zero-sum");
    // Three cycles out, then the same speed back: the sum of home's shaping is the
    // potential difference of the ball's net displacement.
    let mut total = 0.0f64;
    for _ in 0..3 {
        m.step(&idle(&m)).unwrap();
        total += m.rewards()[0] as f64;
    }
    let out_at = m.state().ball.pos;
    let mut s = m.state().clone();
    s.ball.vel = -s.ball.vel;
    m.set_state(s).unwrap();
    for _ in 0..3 {
        m.step(&idle(&m)).unwrap();
        total += m.rewards()[0] as f64;
    }
    let back_at = m.state().ball.pos;
    let expect = (phi(back_at) - phi(Vec2::new(2.0, 20.0))) as f64;
    assert!(out_at.x > back_at.x + 1.0);
    assert!((total - expect).abs() < 1e-5, "{total} vs {expect}");
    // The fitness is the paper's: no goal, no kick, so a shaped and an unshaped game
    // with the same moves have the same fitness.
    let mut plain = Match::new(small(1), 1).unwrap();
    let mut s = plain.state().clone();
    s.players.copy_from_slice(&players);
    s.ball = Ball {
        pos: Vec2::new(0.0, 20.0),
        vel: Vec2::new(2.0, 0.0),
    };
    plain.set_state(s).unwrap();
    let mut shaped = start(Vec2::new(2.0, 0.0));
    for _ in 0..30 {
        plain.step(&idle(&plain)).unwrap();
        shaped.step(&idle(&shaped)).unwrap();
    }
    assert_eq!(plain.result().fitness, shaped.result().fitness);
}

/// With gamma = 1 a whole game's shaping adds up to the end state's potential
/// minus the start's, whatever is played in between (goals included).
#[test]
fn shaping_over_a_whole_game_is_the_end_minus_the_start_potential() {
    use sos_soccer::ShapingConfig;
    let cfg = MatchConfig {
        reward_mode: RewardMode::Goals,
        shaping: ShapingConfig {
            ball_progress: 0.7,
            ball_approach: 0.3,
            player_approach: 0.0,
            gamma: 1.0,
        },
        noise: true,
        start_jitter: 1.0,
        ..MatchConfig::default()
    };
    for seed in [1, 2, 3] {
        let mut m = Match::new(cfg.clone(), seed).unwrap();
        // phi = 0.7 * progress + 0.3 * (nearest away - nearest home) / 105, by hand.
        let phi = |s: &MatchState| {
            let (home, away) = s.players.split_at(11);
            let nearest = |team: &[Body]| {
                team.iter()
                    .map(|b| b.pos.distance(s.ball.pos) as f64)
                    .fold(f64::INFINITY, f64::min)
            };
            let b = s.ball.pos;
            let progress = (b.distance(Vec2::new(-52.5, 0.0)) as f64
                - b.distance(Vec2::new(52.5, 0.0)) as f64)
                / 105.0;
            0.7 * progress + 0.3 * (nearest(away) - nearest(home)) / 105.0
        };
        let phi0 = phi(m.state());
        let mut total = 0.0f64;
        let mut goals = 0.0f64;
        let mut cycle = 0;
        while !m.is_over() {
            // Everybody dashes and kicks forward: the ball moves, goals can happen.
            let score_before = m.state().score;
            m.step(&[100.0f32, 0.0, 100.0, 0.0].repeat(22)).unwrap();
            let scored = m.state().score[0] as f64
                - score_before[0] as f64
                - (m.state().score[1] as f64 - score_before[1] as f64);
            goals += scored;
            total += m.rewards()[0] as f64;
            cycle += 1;
        }
        assert_eq!(cycle, 300);
        let expect = goals + phi(m.state()) - phi0;
        assert!(
            (total - expect).abs() < 1e-3,
            "seed {seed}: {total} vs {expect}"
        );
    }
}

/// Each player's own approach term: a player dashing straight at the ball earns
/// `w * (distance before - distance after) / length`, a player standing still earns
/// nothing, and the team terms stay off.
#[test]
fn player_approach_pays_each_player_for_its_own_distance() {
    use sos_soccer::ShapingConfig;
    let cfg = MatchConfig {
        reward_mode: RewardMode::Goals,
        shaping: ShapingConfig {
            player_approach: 0.5,
            gamma: 1.0,
            ..ShapingConfig::default()
        },
        ..small(2)
    };
    let mut m = Match::new(cfg, 1).unwrap();
    let mut s = m.state().clone();
    // home_0 at (-20, 0) facing the ball at the centre; the others still and far.
    s.players[0] = body(-20.0, 0.0, 0.0, 0.0, 0.0);
    s.players[1] = body(-30.0, 20.0, 0.0, 0.0, 0.0);
    s.players[2] = body(30.0, 20.0, 0.0, 0.0, 180.0);
    s.players[3] = body(30.0, -20.0, 0.0, 0.0, 180.0);
    m.set_state(s).unwrap();
    let mut actions = idle(&m);
    actions[0] = 100.0; // home_0 dashes at full power
    m.step(&actions).unwrap();
    let moved = m.state().players[0].pos.x + 20.0;
    assert!(moved > 0.5, "dashed {moved} m");
    assert!(
        (m.rewards()[0] - 0.5 * moved / 105.0).abs() < 1e-6,
        "{}",
        m.rewards()[0]
    );
    for i in 1..4 {
        assert_eq!(m.rewards()[i], 0.0, "player {i} did not move");
    }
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
    // SplitMix64's first output from state 1, computed outside this crate (Python:
    // z = 1 + 0x9E3779B97F4A7C15, then the two xor-shift-multiply rounds).
    const SECOND_SEED: u64 = 0x910a_2dec_8902_5cc1;
    assert_eq!(next_seed(1), SECOND_SEED);
    let cfg = MatchConfig {
        max_cycles: 3,
        noise: true,
        start_jitter: 0.5,
        ..small(2)
    };
    let actions = vec![40.0; 2 * 4 * 4];
    let obs_len = 4 * 13;
    // What match 0 of the batch must show, from single matches: its first game (seed 1,
    // three cycles), then a second game started with SECOND_SEED.
    let mut first = Match::new(cfg.clone(), 1).unwrap();
    let first_start = first.observations().to_vec();
    let mut first_game = vec![];
    for _ in 0..3 {
        first.step(&actions[..16]).unwrap();
        first_game.push(first.observations().to_vec());
    }
    let mut second = Match::new(cfg.clone(), SECOND_SEED).unwrap();
    let mut second_game = vec![second.observations().to_vec()];
    for _ in 0..2 {
        second.step(&actions[..16]).unwrap();
        second_game.push(second.observations().to_vec());
    }
    assert_ne!(second_game[0], first_start, "the jitter of a new seed");

    for mode in [Autoreset::NextStep, Autoreset::SameStep] {
        let mut batch = MatchBatch::new(cfg.clone(), &[1, 2]).unwrap();
        let (mut obs, mut fin) = (vec![0.0; 2 * obs_len], vec![0.0; 2 * obs_len]);
        let mut rew = vec![0.0; 8];
        let (mut term, mut reset) = (vec![false; 2], vec![false; 2]);
        let mut log = vec![];
        let mut seen = vec![];
        for _ in 0..5 {
            fin.fill(f32::NAN);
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
            seen.push((obs[..obs_len].to_vec(), fin[..obs_len].to_vec(), rew[0]));
        }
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
                let expected = [
                    &first_game[0],
                    &first_game[1],
                    &first_game[2],
                    &second_game[0],
                    &second_game[1],
                ];
                for (k, (got, want)) in seen.iter().zip(expected).enumerate() {
                    assert_eq!(&got.0, want, "NextStep call {k}");
                }
                assert_eq!(seen[3].2, 0.0, "the reset call has no reward");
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
                let expected = [
                    &first_game[0],
                    &first_game[1],
                    &second_game[0],
                    &second_game[1],
                    &second_game[2],
                ];
                for (k, (got, want)) in seen.iter().zip(expected).enumerate() {
                    assert_eq!(&got.0, want, "SameStep call {k}");
                }
                assert_eq!(&seen[2].1, &first_game[2], "the final observation");
            }
        }
        assert_eq!(batch.matches()[0].seed(), SECOND_SEED);
        assert_eq!(batch.last_result(0), Some(&first.result()));
    }
}

#[test]
fn a_non_finite_state_is_refused_and_changes_nothing() {
    let mut m = Match::new(small(2), 1).unwrap();
    m.step(&idle(&m)).unwrap();
    let before = (m.state().clone(), m.observations().to_vec());
    let broken: [fn(&mut sos_soccer::MatchState); 4] = [
        |s| s.players[0].dir = f32::NAN,
        |s| s.players[3].pos.x = f32::INFINITY,
        |s| s.players[1].vel.y = f32::NAN,
        |s| s.ball.pos.y = f32::NEG_INFINITY,
    ];
    for breaking in broken {
        let mut s = m.state().clone();
        breaking(&mut s);
        let err = m.set_state(s).unwrap_err().to_string();
        assert!(
            err.contains("non-finite") && err.contains("finite positions"),
            "{err}"
        );
        assert_eq!(m.state(), &before.0);
        assert_eq!(m.observations(), &before.1[..]);
    }
}
