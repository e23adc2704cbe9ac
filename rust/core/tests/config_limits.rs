//! Every accepted config plays whole games without a panic and with finite
//! observations, rewards and fitness (issue 15, item 1).
//!
//! Each case draws every numeric option of [`OPTION_RANGES`] inside its
//! accepted range (its ends, its default, uniform and log-uniform draws),
//! the booleans and the reward mode, and plays one whole game with random
//! actions: uniform in the action bounds and a bit beyond, extreme finite
//! values (up to f32::MAX), a chasing player that kicks (so kicks, goals and
//! outs happen) and a still one. After every step the observations must lie
//! in the observation space, the rewards and the whole state must be finite
//! and the players inside the margin; at the end the fitness must be finite.
//! Games of up to 100 cycles are also recorded, verified and read back.
//!
//! `SOS_CAMPAIGN_CASES=N` sets the number of games (CI: 160);
//! `SOS_CAMPAIGN_SEED=N` changes the otherwise fixed seed. Figures go to
//! stderr (`cargo test --release -p sos-soccer --test config_limits -- --nocapture`).

use std::cell::RefCell;

use proptest::prelude::*;
use proptest::test_runner::{Config, TestRng, TestRunner};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{json, Value};
use sos_soccer::config::{OptionKind, OptionRange, MAX_CYCLES, OPTION_RANGES};
use sos_soccer::units::{index, normalized_bounds, raw_bounds};
use sos_soccer::{
    Event, FitnessConfig, GuidelineCounts, Match, MatchConfig, Recorder, Replay, ACTION_SIZE,
    OBS_SIZE,
};

fn cases(default: u32) -> u32 {
    std::env::var("SOS_CAMPAIGN_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

fn runner(default_cases: u32) -> TestRunner {
    let mut seed = [7u8; 32];
    if let Some(s) = std::env::var("SOS_CAMPAIGN_SEED")
        .ok()
        .and_then(|s| s.parse::<u64>().ok())
    {
        seed[..8].copy_from_slice(&s.to_le_bytes());
    }
    let config = Config {
        cases: cases(default_cases),
        failure_persistence: None,
        ..Config::default()
    };
    TestRunner::new_with_rng(
        config,
        TestRng::from_seed(proptest::test_runner::RngAlgorithm::ChaCha, &seed),
    )
}

/// The default of an option, read from the default config's JSON.
fn default_of(option: &str) -> f64 {
    let v = serde_json::to_value(MatchConfig::default()).unwrap();
    v.pointer(&format!("/{}", option.replace('.', "/")))
        .and_then(Value::as_f64)
        .unwrap()
}

/// The smallest accepted value of a range.
fn lowest(r: &OptionRange) -> f64 {
    match (r.min_exclusive, r.kind) {
        (false, _) => r.min,
        (true, OptionKind::F32) => f32::from_bits(1) as f64, // every open range starts at 0
        (true, _) => f64::from_bits(1),
    }
}

/// A value inside `r`: its ends, its default, or a uniform or log-uniform draw.
fn value_in(r: &'static OptionRange) -> BoxedStrategy<f64> {
    let lo = lowest(r);
    let hi = r.max;
    let log_lo = lo.max(match r.kind {
        OptionKind::Integer => 1.0,
        _ => 1e-30,
    });
    let default = default_of(r.option);
    let draw = prop_oneof![
        2 => Just(lo),
        2 => Just(hi),
        1 => Just(default),
        3 => (0.0..=1.0f64).prop_map(move |t| lo + t * (hi - lo)),
        3 => (0.0..=1.0f64).prop_map(move |t| (log_lo.ln() + t * (hi.ln() - log_lo.ln())).exp()),
    ];
    match r.kind {
        OptionKind::Integer => draw.prop_map(move |v| v.round().clamp(lo, hi)).boxed(),
        OptionKind::F32 => draw
            .prop_map(move |v| {
                let f = v as f32 as f64;
                // Rounding to f32 may step just outside; stay inside.
                if r.contains(f) {
                    f
                } else {
                    lo
                }
            })
            .boxed(),
        OptionKind::F64 => draw.prop_map(move |v| v.clamp(lo, hi)).boxed(),
    }
}

/// Game length: mostly short (the time goes into the many other options), sometimes
/// anywhere in the range, and now and then the longest game of all. The CI run
/// keeps games to 2 000 cycles (a 100 000-cycle game takes seconds); the campaign
/// (`SOS_CAMPAIGN_CASES` set) draws from the whole range. What only long games
/// could break, the growing counts and fitness, is bounded in
/// `the_largest_fitness_and_reward_of_any_accepted_config_are_finite`.
fn max_cycles() -> BoxedStrategy<f64> {
    let campaign = std::env::var_os("SOS_CAMPAIGN_CASES").is_some();
    let top = if campaign { MAX_CYCLES } else { 2_000 };
    prop_oneof![
        95 => 1u32..=400,
        4 => (0.0..=1.0f64).prop_map(move |t| (t * (top as f64).ln()).exp().round() as u32),
        1 => Just(top),
    ]
    .prop_map(|c| c.clamp(1, MAX_CYCLES) as f64)
    .boxed()
}

#[derive(Clone, Debug)]
struct Case {
    /// Every numeric option, in the order of OPTION_RANGES.
    values: Vec<f64>,
    /// In one case of four only these options take their drawn values, the others
    /// their defaults: near-default games score goals, wild ones rarely do.
    only: Option<Vec<prop::sample::Index>>,
    noise: bool,
    normalize: bool,
    reward_mode: &'static str,
    seed: u64,
    /// Seeds the action draws.
    actions_seed: u64,
}

fn case() -> impl Strategy<Value = Case> {
    let values: Vec<BoxedStrategy<f64>> = OPTION_RANGES
        .iter()
        .map(|r| {
            if r.option == "max_cycles" {
                max_cycles()
            } else {
                value_in(r)
            }
        })
        .collect();
    (
        values,
        prop::option::weighted(
            0.25,
            prop::collection::vec(any::<prop::sample::Index>(), 1..=3),
        ),
        any::<bool>(),
        any::<bool>(),
        prop::sample::select(vec!["fitness", "zero_sum", "goals"]),
        any::<u64>(),
        any::<u64>(),
    )
        .prop_map(
            |(values, only, noise, normalize, reward_mode, seed, actions_seed)| Case {
                values,
                only,
                noise,
                normalize,
                reward_mode,
                seed,
                actions_seed,
            },
        )
}

impl Case {
    /// The value of each option in this case's game.
    fn values(&self) -> Vec<f64> {
        match &self.only {
            None => self.values.clone(),
            Some(picked) => {
                let keep: Vec<usize> = picked
                    .iter()
                    .map(|i| i.index(OPTION_RANGES.len()))
                    .collect();
                OPTION_RANGES
                    .iter()
                    .enumerate()
                    .map(|(k, r)| {
                        if keep.contains(&k) {
                            self.values[k]
                        } else {
                            default_of(r.option)
                        }
                    })
                    .collect()
            }
        }
    }
}

/// The config JSON of a case. A goal mouth wider than half the field (its range depends
/// on the width) is scaled from (0, 500] to (0, width / 2].
fn config_json(c: &Case) -> Value {
    let mut v = serde_json::to_value(MatchConfig::default()).unwrap();
    for (r, &x) in OPTION_RANGES.iter().zip(&c.values()) {
        let slot = v
            .pointer_mut(&format!("/{}", r.option.replace('.', "/")))
            .unwrap();
        *slot = match r.kind {
            OptionKind::Integer => json!(x as u64),
            _ => json!(x),
        };
    }
    let width = v["field"]["width"].as_f64().unwrap() as f32;
    let mouth = v["field"]["goal_half_width"].as_f64().unwrap() as f32;
    if mouth > width * 0.5 {
        let scaled = (mouth / 500.0 * (width * 0.5)).clamp(f32::from_bits(1), width * 0.5);
        v["field"]["goal_half_width"] = json!(scaled as f64);
    }
    v["noise"] = json!(c.noise);
    v["normalize"] = json!(c.normalize);
    v["reward_mode"] = json!(c.reward_mode);
    v
}

const EXTREMES: [f32; 12] = [
    f32::MAX,
    -f32::MAX,
    1e30,
    -1e30,
    1e-40,
    -1e-40,
    0.0,
    -0.0,
    100.0,
    -100.0,
    180.0,
    -180.0,
];

/// One player's action this cycle, by the style the player got for the game.
fn act(style: u8, obs: &[f32], normalize: bool, rng: &mut ChaCha8Rng, out: &mut [f32]) {
    match style {
        // Uniform in the action bounds and 50% beyond (clamped by the simulator).
        0 => {
            let (d, t) = if normalize {
                (1.5, 1.5)
            } else {
                (150.0, 270.0)
            };
            out[0] = rng.random_range(-d..=d);
            out[1] = rng.random_range(-t..=t);
            out[2] = rng.random_range(-d..=d);
            out[3] = rng.random_range(-t..=t);
        }
        // Extreme but finite values.
        1 => {
            for a in out.iter_mut() {
                *a = EXTREMES[rng.random_range(0..EXTREMES.len())];
            }
        }
        // Chase the ball and kick it at the goal: kicks, goals and outs.
        2 => {
            let scale = if normalize { 180.0 } else { 1.0 };
            let ball = obs[index::BALL_DIRECTION] * scale;
            let goal = obs[index::OPPONENT_GOAL_DIRECTION] * scale;
            if normalize {
                out.copy_from_slice(&[1.0, ball / 180.0, 1.0, goal / 180.0]);
            } else {
                out.copy_from_slice(&[100.0, ball, 100.0, goal]);
            }
        }
        // Still (a normalized kick power of -1 is no kick).
        _ => out.copy_from_slice(&[0.0, 0.0, if normalize { -1.0 } else { 0.0 }, 0.0]),
    }
}

#[derive(Default)]
struct Figures {
    games: u64,
    cycles: u64,
    longest: u32,
    players: u64,
    kicks: u64,
    goals: u64,
    outs: u64,
    verified: u64,
    noise: u64,
    normalize: u64,
    at_min: Vec<u64>,
    at_max: Vec<u64>,
}

/// Plays the case's whole game; an Err says what broke.
fn play(c: &Case, figures: &mut Figures) -> Result<(), TestCaseError> {
    let json = config_json(c);
    let config = MatchConfig::from_json(&json.to_string())
        .map_err(|e| TestCaseError::fail(format!("a config in range was refused: {e}")))?;
    let mut game = Match::new(config.clone(), c.seed).expect("validated");
    let n = config.num_players();
    let mut rng = ChaCha8Rng::seed_from_u64(c.actions_seed);
    let styles: Vec<u8> = (0..n).map(|_| rng.random_range(0..4)).collect();
    let bounds = if config.normalize {
        normalized_bounds()
    } else {
        raw_bounds(config.max_distance)
    };
    let record = config.max_cycles <= 100;
    let mut recorder = record.then(|| Recorder::new(&game).unwrap());
    let mut actions = vec![0.0f32; n * ACTION_SIZE];
    let hx = config.field.half_length() + config.field.player_margin;
    let hy = config.field.half_width() + config.field.player_margin;
    let check_obs = |game: &Match| -> Result<(), TestCaseError> {
        for (k, (&o, &(lo, hi))) in game
            .observations()
            .iter()
            .zip(bounds.iter().cycle())
            .enumerate()
        {
            prop_assert!(
                o.is_finite() && o >= lo && o <= hi,
                "cycle {}: observation {} of player {} is {}, outside [{}, {}]",
                game.cycle(),
                k % OBS_SIZE,
                k / OBS_SIZE,
                o,
                lo,
                hi
            );
        }
        Ok(())
    };
    check_obs(&game)?;
    while !game.is_over() {
        for (i, a) in actions.chunks_exact_mut(ACTION_SIZE).enumerate() {
            let obs = &game.observations()[i * OBS_SIZE..(i + 1) * OBS_SIZE];
            act(styles[i], obs, config.normalize, &mut rng, a);
        }
        game.step(&actions)
            .map_err(|e| TestCaseError::fail(format!("a finite step was refused: {e}")))?;
        check_obs(&game)?;
        let cycle = game.cycle();
        if let Some(k) = game.rewards().iter().position(|r| !r.is_finite()) {
            return Err(TestCaseError::fail(format!(
                "cycle {cycle}: reward of player {k} is {}",
                game.rewards()[k]
            )));
        }
        let s = game.state();
        for (i, p) in s.players.iter().enumerate() {
            let v = [p.pos.x, p.pos.y, p.vel.x, p.vel.y, p.dir];
            prop_assert!(
                v.iter().all(|x| x.is_finite()),
                "cycle {}: player {} state {:?}",
                cycle,
                i,
                v
            );
            prop_assert!(
                p.pos.x.abs() <= hx && p.pos.y.abs() <= hy,
                "cycle {}: player {} at {:?} outside the margin",
                cycle,
                i,
                p.pos
            );
        }
        let b = [s.ball.pos.x, s.ball.pos.y, s.ball.vel.x, s.ball.vel.y];
        prop_assert!(
            b.iter().all(|x| x.is_finite()),
            "cycle {}: ball {:?}",
            cycle,
            b
        );
        for e in game.events() {
            match e {
                Event::Kick { .. } => figures.kicks += 1,
                Event::Goal { .. } => figures.goals += 1,
                Event::Out { .. } => figures.outs += 1,
            }
        }
        if let Some(r) = recorder.as_mut() {
            r.record(&actions, &game).unwrap();
        }
    }
    let result = game.result();
    prop_assert!(
        result.fitness.iter().all(|f| f.is_finite() && *f >= 0.0),
        "fitness {:?}",
        result.fitness
    );
    if let Some(r) = recorder {
        let replay = r.finish();
        replay
            .verify()
            .map_err(|e| TestCaseError::fail(format!("the game's replay: {e}")))?;
        let back = Replay::from_bytes(&replay.to_bytes(true))
            .map_err(|e| TestCaseError::fail(format!("the game's replay read back: {e}")))?;
        prop_assert_eq!(&back, &replay);
        figures.verified += 1;
    }
    figures.games += 1;
    figures.cycles += u64::from(game.cycle());
    figures.longest = figures.longest.max(game.cycle());
    figures.players += n as u64;
    figures.noise += u64::from(c.noise);
    figures.normalize += u64::from(c.normalize);
    for (k, (r, &x)) in OPTION_RANGES.iter().zip(&c.values()).enumerate() {
        figures.at_min[k] += u64::from(x == lowest(r));
        figures.at_max[k] += u64::from(x == r.max);
    }
    Ok(())
}

#[test]
fn every_accepted_config_plays_whole_games_finitely() {
    let figures = RefCell::new(Figures {
        at_min: vec![0; OPTION_RANGES.len()],
        at_max: vec![0; OPTION_RANGES.len()],
        ..Figures::default()
    });
    let start = std::time::Instant::now();
    runner(160)
        .run(&case(), |c| play(&c, &mut figures.borrow_mut()))
        .unwrap();
    let f = figures.borrow();
    eprintln!(
        "config campaign: {} games, {} cycles (longest {}), {:.1} players on average, \
         {} kicks, {} goals, {} outs, {} with noise, {} normalized, {} replays verified, {:.1} s",
        f.games,
        f.cycles,
        f.longest,
        f.players as f64 / f.games.max(1) as f64,
        f.kicks,
        f.goals,
        f.outs,
        f.noise,
        f.normalize,
        f.verified,
        start.elapsed().as_secs_f64()
    );
    for (k, r) in OPTION_RANGES.iter().enumerate() {
        eprintln!(
            "  {:34} at its lowest {:5}, at its highest {:5}",
            r.option, f.at_min[k], f.at_max[k]
        );
    }
    // Each end of each range was played at least once (with the CI count already).
    for (k, r) in OPTION_RANGES.iter().enumerate() {
        if r.option != "max_cycles" {
            assert!(f.at_min[k] > 0 && f.at_max[k] > 0, "{}", r.option);
        }
    }
}

/// The largest fitness any accepted config can reach, and the largest reward of one
/// cycle, worked out from the ranges: both finite with a wide margin.
#[test]
fn the_largest_fitness_and_reward_of_any_accepted_config_are_finite() {
    let range = |name: &str| OPTION_RANGES.iter().find(|r| r.option == name).unwrap();
    let top = |name: &str| range(name).max;
    let w = FitnessConfig {
        coverage_weight: top("fitness.coverage_weight"),
        near_ball_weight: top("fitness.near_ball_weight"),
        kick_weight: top("fitness.kick_weight"),
        ball_towards_goal_weight: top("fitness.ball_towards_goal_weight"),
        goal_weight: top("fitness.goal_weight"),
        coverage_every: 1,
        near_ball_every: 1,
        ball_towards_goal_every: 1,
        coverage_grid: top("fitness.coverage_grid") as u32,
        kick_cap: u32::MAX,
        out_kick_value: 1.0,
    };
    let cycles = top("max_cycles") as u32;
    let players = top("players_per_team") as u32;
    let grid = w.coverage_grid * w.coverage_grid;
    // Every sample won, every player kicking every cycle, a goal every cycle:
    // each count fits a u32 (checked_mul panics otherwise).
    let most = GuidelineCounts {
        coverage: grid.checked_mul(cycles).unwrap(),
        near_ball: cycles,
        kicks: (2 * players).checked_mul(cycles).unwrap(),
        counted_kicks: (2 * players).checked_mul(cycles).unwrap(),
        counted_out_kicks: 0,
        out_kicks: 0,
        ball_towards_goal: cycles,
        goals: cycles,
    };
    let fitness = most.fitness(&w);
    assert!(fitness.is_finite() && fitness < 1e22, "{fitness}");
    // One cycle's gain, divided by the smallest goal weight, as the f32 reward.
    let one = GuidelineCounts {
        coverage: grid,
        near_ball: 1,
        kicks: 2 * players,
        counted_kicks: 2 * players,
        ball_towards_goal: 1,
        goals: 1,
        ..Default::default()
    };
    let smallest_goal = range("fitness.goal_weight").min;
    let reward = (one.fitness(&w) / smallest_goal) as f32;
    // Zero-sum rewards are a difference of two such gains.
    assert!(reward.is_finite() && (2.0 * reward).is_finite(), "{reward}");
    assert!(reward < 1e22, "{reward}");
}

/// The configs of issue 15 that passed validation and then broke the simulator
/// (a panic in reset, `cannot sample empty range`, non-finite observations, an
/// infinite reward) are refused, each error naming the option.
#[test]
fn the_configs_that_broke_the_simulator_are_refused() {
    for (json, option) in [
        (r#"{"start_jitter": 3e38}"#, "start_jitter"),
        (
            r#"{"physics": {"dash_power_rate": 3e38}, "noise": true}"#,
            "physics.dash_power_rate",
        ),
        (
            r#"{"physics": {"dash_power_rate": 3e38}}"#,
            "physics.dash_power_rate",
        ),
        (
            r#"{"fitness": {"goal_weight": 1e-38}}"#,
            "fitness.goal_weight",
        ),
        (r#"{"max_distance": 3e38}"#, "max_distance"),
        (r#"{"field": {"length": 3e38}}"#, "field.length"),
        (
            r#"{"fitness": {"kick_weight": 1e308}}"#,
            "fitness.kick_weight",
        ),
    ] {
        let err = MatchConfig::from_json(json).expect_err(json);
        assert_eq!(err.option, option, "{json}");
        let message = err.to_string();
        assert!(
            message.contains(option) && message.contains("expected"),
            "{message}"
        );
    }
}

/// The ranges table of docs/configuration.md (the README's page for
/// configuration) is the table the code enforces.
#[test]
fn the_readme_documents_every_range() {
    let readme = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../docs/configuration.md"
    ))
    .expect("docs/configuration.md in the repository");
    let mut missing = Vec::new();
    for r in OPTION_RANGES {
        let default = default_of(r.option);
        let default = match r.kind {
            OptionKind::F32 => format!("{}", default as f32),
            _ => sos_soccer::config::format_number(default),
        };
        let line = format!("| `{}` | {} | {} |", r.option, default, r.describe());
        if !readme.lines().any(|l| l.trim() == line) {
            missing.push(line);
        }
    }
    assert!(
        missing.is_empty(),
        "docs/configuration.md lacks these rows of the ranges table:\n{}",
        missing.join("\n")
    );
}
