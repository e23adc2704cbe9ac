//! What a strategy costs a generation (sampling the population, updating
//! from its ranking) next to what the generation's games cost, for the
//! default network (hidden 6: 240 genes) and population (20), on one thread:
//!
//!     cargo run --release -p sos-evolve --example strategy_cost
//!
//! The games are the `chase` preset's: each candidate plays chase 4 times
//! (80 games a generation). Times are medians over the generations (the mean
//! too where a rare step, CMA-ES's eigendecomposition, costs more).

use std::time::Instant;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sos_evolve::opponents::GenerationOpponents;
use sos_evolve::strategy::{Standing, StrategyKind};
use sos_evolve::{Executor, Genome, LocalExecutor, TrainConfig};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

fn ms(s: f64) -> String {
    format!("{:.3} ms", s * 1e3)
}

fn main() {
    let generations = 200;
    let mut config = TrainConfig::chase();
    let shape = config.shape();
    let lambda = config.population;
    // A fixed pseudo-ranking (by the first gene) stands in for the games: the
    // strategies' cost does not depend on who wins.
    let rank = |population: &[Genome]| {
        let mut order: Vec<usize> = (0..population.len()).collect();
        order.sort_by(|&a, &b| population[b].genes[0].total_cmp(&population[a].genes[0]));
        order
    };
    println!("| strategy | sample (median) | update (median) | update (mean) | update (max) |");
    println!("|---|---|---|---|---|");
    for kind in [
        StrategyKind::Ga,
        StrategyKind::Cmaes,
        StrategyKind::OpenaiEs,
    ] {
        config.strategy = kind;
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut population: Vec<Genome> = (0..lambda)
            .map(|_| config.ga.random_genome(shape, &mut rng))
            .collect();
        let settings = config.settings();
        let mut state = settings.start(&population[0]);
        let (mut sample, mut update) = (Vec::new(), Vec::new());
        for _ in 0..generations {
            let order = rank(&population);
            match &mut state {
                None => {
                    // The GA samples and updates in one step: breeding.
                    let t = Instant::now();
                    let ranked: Vec<&Genome> = order.iter().map(|&i| &population[i]).collect();
                    population = config.ga.next_generation(&ranked, &mut rng);
                    update.push(t.elapsed().as_secs_f64());
                    sample.push(0.0);
                }
                Some(es) => {
                    let t = Instant::now();
                    es.tell(&settings, &population, &Standing::strict(order));
                    update.push(t.elapsed().as_secs_f64());
                    let t = Instant::now();
                    population = es.ask(&settings, shape, lambda, &mut rng);
                    sample.push(t.elapsed().as_secs_f64());
                }
            }
        }
        let max = update.iter().copied().fold(0.0, f64::max);
        println!(
            "| {} | {} | {} | {} | {} |",
            kind.as_str(),
            if kind == StrategyKind::Ga {
                "(in the update)".to_string()
            } else {
                ms(median(sample))
            },
            ms(median(update.clone())),
            ms(mean(&update)),
            ms(max)
        );
    }
    // One generation's games: every candidate against chase, 4 games each.
    let executor = LocalExecutor::new(config.game.clone(), 1).expect("a valid match");
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let population: Vec<Genome> = (0..lambda)
        .map(|_| config.ga.random_genome(shape, &mut rng))
        .collect();
    let mut times = Vec::new();
    let mut games = 0;
    for g in 0..5 {
        let opponents = GenerationOpponents::draw(&config.opponents, &[], &[], 0, 1, g);
        let specs = opponents.games(lambda, config.opponents.games, 1, g);
        games = specs.len();
        let t = Instant::now();
        executor
            .play_games(&population, &opponents.bots, &specs)
            .expect("games play");
        times.push(t.elapsed().as_secs_f64());
    }
    println!(
        "\none generation's games ({games} against chase, 1 thread): {} (median of 5)",
        ms(median(times))
    );
}
