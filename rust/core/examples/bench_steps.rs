//! Env-steps per second of one match and of a batch of matches, constant actions.
//!
//!     cargo run --release -p sos-soccer --example bench_steps [-- --repeats 7]
//!
//! Prints the median over repeats. One env-step = one cycle of one match (22 players).

use std::time::Instant;

use sos_soccer::{Match, MatchBatch, MatchConfig, ACTION_SIZE};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}

/// Constant actions that keep the game busy: dash, turn a little, kick hard.
fn actions(players: usize) -> Vec<f32> {
    (0..players)
        .flat_map(|_| [60.0, 10.0, 100.0, 0.0])
        .collect::<Vec<f32>>()
}

fn single(config: &MatchConfig, steps: usize) -> f64 {
    let mut m = Match::new(config.clone(), 1).unwrap();
    let a = actions(config.num_players());
    let start = Instant::now();
    for _ in 0..steps {
        if m.is_over() {
            m.reset(1);
        }
        m.step(&a).unwrap();
    }
    steps as f64 / start.elapsed().as_secs_f64()
}

fn batch(config: &MatchConfig, matches: usize, steps: usize) -> f64 {
    let seeds: Vec<u64> = (0..matches as u64).collect();
    let mut b = MatchBatch::new(config.clone(), &seeds).unwrap();
    let a: Vec<f32> = (0..matches)
        .flat_map(|_| actions(config.num_players()))
        .collect();
    assert_eq!(a.len(), matches * config.num_players() * ACTION_SIZE);
    let start = Instant::now();
    for _ in 0..steps {
        if b.over()[0] {
            b.reset(&seeds).unwrap();
        }
        b.step(&a).unwrap();
    }
    (steps * matches) as f64 / start.elapsed().as_secs_f64()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let repeats = args
        .iter()
        .position(|a| a == "--repeats")
        .and_then(|i| args.get(i + 1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(7usize);
    let config = MatchConfig::default();
    let threads = rayon::current_num_threads();
    single(&config, 3_000);
    let one = median((0..repeats).map(|_| single(&config, 30_000)).collect());
    let many = median((0..repeats).map(|_| batch(&config, 64, 600)).collect());
    println!("sos-soccer Rust step benchmark (11 v 11, constant actions, median of {repeats})");
    println!(
        "  one match:            {:>12.0} env-steps/s  ({:>10.0} agent-steps/s)",
        one,
        one * 22.0
    );
    println!(
        "  batch of 64 matches:  {:>12.0} env-steps/s  ({:>10.0} agent-steps/s) on {threads} threads",
        many,
        many * 22.0
    );
    println!("  batch / one ratio:    {:>12.2}", many / one);
}
