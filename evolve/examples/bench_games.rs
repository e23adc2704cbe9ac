//! Full games per second on one core: 300 cycles, 22 network players (the
//! default 6 hidden neurons), fitness counted, through the simulator's step API.
//!
//! `cargo run --release -p sos-evolve --example bench_games [GAMES] [REPEATS] [HIDDEN]`
//! prints each repeat and the median. A baseline with zero actions (simulator
//! only) is printed too, so the network's share is visible, and for each bot
//! of the ladder its own cost per team-cycle and the games/s of a network
//! against it (the opponent games of `train --opponents`).

use std::time::Instant;

use rand::SeedableRng;
use sos_evolve::{Executor, GaConfig, GameSpec, Genome, LocalExecutor, Player, Shape};
use sos_soccer::{Bot, BotKind, Match, MatchConfig, TeamPolicy, ACTION_SIZE};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("GAMES REPEATS HIDDEN are integers"))
        .collect();
    let games = args.first().copied().unwrap_or(200);
    let repeats = args.get(1).copied().unwrap_or(7);
    let hidden = args.get(2).copied().unwrap_or(6);
    let ga = GaConfig::default();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let shape = Shape::new(hidden).expect("hidden in 0..=64");
    let teams: Vec<Genome> = (0..16).map(|_| ga.random_genome(shape, &mut rng)).collect();
    let config = MatchConfig::default();

    let mut player = Player::new(config.clone()).unwrap();
    let mut rates = Vec::new();
    let mut checksum = 0.0;
    for r in 0..repeats {
        let t = Instant::now();
        for g in 0..games {
            let res = player
                .play(&teams[g % 16], &teams[(g * 7 + 3) % 16], g as u64)
                .unwrap();
            checksum += res.fitness[0] - res.fitness[1];
        }
        let rate = games as f64 / t.elapsed().as_secs_f64();
        println!("repeat {r}: {rate:.0} games/s");
        rates.push(rate);
    }
    let net = median(rates);

    let mut game = Match::new(config, 0).unwrap();
    let actions = vec![0.0f32; game.config().num_players() * ACTION_SIZE];
    let mut rates = Vec::new();
    for _ in 0..repeats {
        let t = Instant::now();
        for g in 0..games {
            game.reset(g as u64);
            while !game.is_over() {
                game.step(&actions).unwrap();
            }
            checksum += game.result().fitness[0];
        }
        rates.push(games as f64 / t.elapsed().as_secs_f64());
    }
    let sim = median(rates);

    // The networks alone: 600 controller cycles (2 teams x 300) per game.
    let obs: Vec<f32> = game.observations()[..11 * sos_soccer::OBS_SIZE].to_vec();
    let mut ctl = teams[0].controller(11).unwrap();
    let mut act = vec![0.0f32; 11 * ACTION_SIZE];
    let mut rates = Vec::new();
    for _ in 0..repeats {
        let t = Instant::now();
        for _ in 0..games * 600 {
            ctl.act(&obs, &mut act);
        }
        checksum += act[0] as f64;
        rates.push(games as f64 / t.elapsed().as_secs_f64());
    }
    let nets = median(rates);
    println!(
        "median: {net:.0} full games/s/core with networks (hidden {hidden}); \
         simulator alone (zero actions): {sim:.0} games/s; \
         networks alone: {nets:.0} games' worth/s"
    );

    // Each bot: its own cost per team-cycle (11 players, mid-game inputs of
    // both teams alternately, so `positional`'s localisation sees real
    // views), and full games of a network against it on one core (an
    // opponent game of `train --opponents BOT`).
    let both = game.observations().to_vec();
    let half = 11 * sos_soccer::OBS_SIZE;
    let executor = LocalExecutor::new(MatchConfig::default(), 1).unwrap();
    let specs: Vec<GameSpec> = (0..games as u64)
        .map(|k| GameSpec::new(k as usize % 16, 16, k | ((k % 2) << 63)))
        .collect();
    for kind in BotKind::ALL {
        let mut bot = Bot::new(kind, &MatchConfig::default());
        bot.reset(1);
        let mut rates = Vec::new();
        for _ in 0..repeats {
            let t = Instant::now();
            for c in 0..games * 300 {
                let o = &both[(c % 2) * half..(c % 2 + 1) * half];
                bot.act(o, &mut act).unwrap();
            }
            checksum += act[0] as f64;
            rates.push(t.elapsed().as_secs_f64() * 1e9 / (games * 300) as f64);
        }
        let ns = median(rates);
        let mut rates = Vec::new();
        for _ in 0..repeats {
            let t = Instant::now();
            let results = executor.play_games(&teams, &[kind], &specs).unwrap();
            checksum += results[0].fitness[0];
            rates.push(games as f64 / t.elapsed().as_secs_f64());
        }
        println!(
            "bot {:<10} {:>6.0} ns a team-cycle; network vs {}: {:.0} full games/s/core",
            kind.name(),
            ns,
            kind.name(),
            median(rates)
        );
    }
    println!("checksum {checksum:.0}");
}
