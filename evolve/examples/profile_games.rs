//! Full games only (network against network, 11 v 11, hidden 6, 300 cycles):
//! the workload of a training round, for a sampling profiler.
//!
//! `perf record -e cpu-clock -F 2000 -g target/release/examples/profile_games [GAMES]`
//! then `perf report --no-children --sort symbol`.

use std::time::Instant;

use rand::SeedableRng;
use sos_evolve::{GaConfig, Genome, Player, Shape};
use sos_soccer::MatchConfig;

fn main() {
    let games: usize = std::env::args()
        .nth(1)
        .map_or(2000, |a| a.parse().expect("GAMES is an integer"));
    let ga = GaConfig::default();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let shape = Shape::new(6).expect("6 hidden neurons");
    let teams: Vec<Genome> = (0..16).map(|_| ga.random_genome(shape, &mut rng)).collect();
    let mut player = Player::new(MatchConfig::default()).expect("default config");
    let mut checksum = 0.0;
    let t = Instant::now();
    for g in 0..games {
        let res = player
            .play(&teams[g % 16], &teams[(g * 7 + 3) % 16], g as u64)
            .expect("a game between two genomes");
        checksum += res.fitness[0] - res.fitness[1];
    }
    let rate = games as f64 / t.elapsed().as_secs_f64();
    println!("{games} games, {rate:.0} games/s, checksum {checksum}");
}
