//! Champions against the bot ladder on fresh seeds: the check a user makes.
//!
//! `cargo run --release -p sos-evolve --example fresh_games -- FIRST_SEED SEEDS BOTS CHAMPION...`
//! plays every champion file against each bot (comma-separated, e.g.
//! `still,chase,positional`) on game seeds FIRST_SEED.. (SEEDS of them), each
//! on both sides, with noise on and 1 m start jitter, and prints one line per
//! champion and bot: wins, draws and losses by the paper's rule (higher
//! fitness) and by goals, and the goals. Seeds in 50 000.. were never used by
//! a training run (runs derive their game seeds from the run seed by hashing).

use sos_evolve::{Executor, GameSpec, Genome, LocalExecutor};
use sos_soccer::{BotKind, MatchConfig};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 4 {
        eprintln!("usage: fresh_games FIRST_SEED SEEDS BOTS CHAMPION...");
        std::process::exit(2);
    }
    let first: u64 = args[0].parse().expect("FIRST_SEED is an integer");
    let seeds: u64 = args[1].parse().expect("SEEDS is an integer");
    let bots: Vec<BotKind> = args[2]
        .split(',')
        .map(|name| {
            BotKind::ALL
                .into_iter()
                .find(|b| b.name() == name)
                .unwrap_or_else(|| panic!("unknown bot {name}"))
        })
        .collect();
    let config = MatchConfig {
        noise: true,
        start_jitter: 1.0,
        ..Default::default()
    };
    let executor = LocalExecutor::new(config, 0).expect("a valid match");
    for path in &args[3..] {
        let team = Genome::load(std::path::Path::new(path)).expect("a genome file");
        let mut line = format!("{path}:");
        for (b, bot) in bots.iter().enumerate() {
            let games: Vec<GameSpec> = (first..first + seeds)
                .flat_map(|k| [k, k | (1 << 63)])
                .map(|seed| GameSpec::new(0, 1 + b, seed))
                .collect();
            let results = executor
                .play_games(std::slice::from_ref(&team), &bots, &games)
                .expect("games play");
            let (mut fit, mut goal, mut gf, mut ga) = ([0u32; 3], [0u32; 3], 0, 0);
            for (spec, r) in games.iter().zip(&results) {
                let me = spec.side_of_a();
                let by_fitness = match r.winner() {
                    Some(w) if w == me => 0,
                    None => 1,
                    Some(_) => 2,
                };
                fit[by_fitness] += 1;
                let (f, a) = (r.score[me], r.score[1 - me]);
                goal[if f > a {
                    0
                } else if f == a {
                    1
                } else {
                    2
                }] += 1;
                gf += f;
                ga += a;
            }
            line += &format!(
                " {} fit {}-{}-{} goals {}-{}-{} {}:{} |",
                bot.name(),
                fit[0],
                fit[1],
                fit[2],
                goal[0],
                goal[1],
                goal[2],
                gf,
                ga
            );
        }
        println!("{line}");
    }
}
