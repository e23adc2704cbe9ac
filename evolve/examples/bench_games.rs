//! Full games per second on one core: 300 cycles, 22 network players (the
//! default 6 hidden neurons), fitness counted, through the simulator's step API.
//!
//! `cargo run --release -p sos-evolve --example bench_games [GAMES] [REPEATS] [HIDDEN]`
//! prints each repeat and the median. A baseline with zero actions (simulator
//! only) is printed too, so the network's share is visible.

use std::time::Instant;

use rand::SeedableRng;
use sos_evolve::{GaConfig, Genome, Player, Shape};
use sos_soccer::{Match, MatchConfig, ACTION_SIZE};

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
         networks alone: {nets:.0} games' worth/s; checksum {checksum:.0}"
    );
}
