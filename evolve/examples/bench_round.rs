//! Throughput of one evaluation round on 1 and 2 threads (LocalExecutor).
//! `cargo run --release -p sos-evolve --example bench_round [GAMES]`
use std::time::Instant;

use rand::SeedableRng;
use sos_evolve::{Executor, GaConfig, GameSpec, Genome, LocalExecutor, Shape};
use sos_soccer::MatchConfig;

fn main() {
    let games: usize = std::env::args()
        .nth(1)
        .map_or(200, |a| a.parse().expect("GAMES is an integer"));
    let ga = GaConfig::default();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let teams: Vec<Genome> = (0..20)
        .map(|_| ga.random_genome(Shape::new(6).unwrap(), &mut rng))
        .collect();
    let specs: Vec<GameSpec> = (0..games)
        .map(|k| GameSpec::new(k % 20, (k * 7 + 3) % 20, k as u64))
        .collect();
    for threads in [1, 2] {
        let ex = LocalExecutor::new(MatchConfig::default(), threads).unwrap();
        for chunk in [10usize, specs.len()] {
            let mut rates = Vec::new();
            for _ in 0..5 {
                let t = Instant::now();
                for c in specs.chunks(chunk) {
                    ex.play_round(&teams, c).unwrap();
                }
                rates.push(games as f64 / t.elapsed().as_secs_f64());
            }
            rates.sort_by(|a, b| a.partial_cmp(b).unwrap());
            println!(
                "{threads} threads, rounds of {chunk}: median {:.0} games/s",
                rates[2]
            );
        }
    }
}
