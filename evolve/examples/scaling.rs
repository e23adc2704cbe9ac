//! How the cost grows with team size, hidden neurons and population (issue 6).
//!
//!     cargo run --release -p sos-evolve --example scaling [-- --quick] > scaling.json
//!
//! Prints one JSON object: full games per second on one thread by team size
//! (1..30 a side, hidden 6) and by hidden neurons (0..32, 11 a side), and the
//! wall time of one generation's ranking on all threads by population
//! (20..100), Swiss against round robin. Medians over repeats.

use std::time::Instant;

use rand::SeedableRng;
use sos_evolve::{GaConfig, Genome, LocalExecutor, Player, Ranking, RankingMethod, Shape};
use sos_soccer::MatchConfig;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}

fn teams(hidden: usize, count: usize, seed: u64) -> Vec<Genome> {
    let ga = GaConfig::default();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let shape = Shape::new(hidden).expect("hidden in 0..=64");
    (0..count)
        .map(|_| ga.random_genome(shape, &mut rng))
        .collect()
}

/// Full games per second on one thread.
fn games_per_second(players: usize, hidden: usize, games: usize, repeats: usize) -> f64 {
    let config = MatchConfig {
        players_per_team: players,
        ..Default::default()
    };
    let pool = teams(hidden, 8, 1);
    let mut player = Player::new(config).unwrap();
    let mut rates = vec![];
    for _ in 0..repeats {
        let t = Instant::now();
        for g in 0..games {
            player
                .play(&pool[g % 8], &pool[(g * 3 + 1) % 8], g as u64)
                .unwrap();
        }
        rates.push(games as f64 / t.elapsed().as_secs_f64());
    }
    median(rates)
}

/// Seconds for one generation's ranking on `threads` threads.
fn generation_seconds(population: usize, swiss: bool, threads: usize, repeats: usize) -> f64 {
    let pop = teams(6, population, 2);
    let executor = LocalExecutor::new(MatchConfig::default(), threads).unwrap();
    let mut times = vec![];
    for r in 0..repeats {
        let t = Instant::now();
        let ranking = if swiss {
            Ranking::Swiss
        } else {
            Ranking::RoundRobin
        };
        ranking.rank(&executor, &pop, 1, r as u64).unwrap();
        times.push(t.elapsed().as_secs_f64());
    }
    median(times)
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let (games, repeats) = if quick { (20, 3) } else { (100, 5) };
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut team_size = vec![];
    for players in [1usize, 2, 5, 11, 20, 30] {
        let rate = games_per_second(players, 6, games, repeats);
        eprintln!("team size {players:>2}: {rate:>8.0} games/s/core");
        team_size.push(format!(
            "{{\"players_per_team\": {players}, \"games_per_s\": {rate:.1}}}"
        ));
    }
    let mut hidden = vec![];
    for h in [0usize, 4, 6, 8, 16, 32] {
        let rate = games_per_second(11, h, games, repeats);
        eprintln!("hidden {h:>2}: {rate:>8.0} games/s/core");
        hidden.push(format!("{{\"hidden\": {h}, \"games_per_s\": {rate:.1}}}"));
    }
    let mut population = vec![];
    for n in [20usize, 50, 100] {
        let swiss = generation_seconds(n, true, threads, repeats.min(3));
        let rr = generation_seconds(n, false, threads, if quick { 1 } else { 2 });
        let (gs, gr) = (Ranking::Swiss.games(n), n * (n - 1) / 2);
        eprintln!("population {n:>3}: swiss {gs:>5} games {swiss:>7.3} s, round robin {gr:>5} games {rr:>7.3} s");
        population.push(format!(
            "{{\"population\": {n}, \"swiss_games\": {gs}, \"swiss_s\": {swiss:.4}, \"round_robin_games\": {gr}, \"round_robin_s\": {rr:.4}}}"
        ));
    }
    println!(
        "{{\"threads\": {threads}, \"games_per_repeat\": {games}, \"repeats\": {repeats},\n \"team_size\": [{}],\n \"hidden\": [{}],\n \"population\": [{}]}}",
        team_size.join(", "),
        hidden.join(", "),
        population.join(", ")
    );
}
