//! `sos-evolve games`: what a run costs in games with the Swiss system and
//! with a round robin, next to the paper's Table 2.

use serde::Serialize;

use super::args::GamesArgs;
use super::print::outln;
use crate::cost::{grouped, paper_row, GameCounts, PaperRow};

pub(super) fn games(a: &GamesArgs) -> i32 {
    let c = GameCounts::new(a.population as usize, a.generations);
    let paper = paper_row(c.population, c.generations);
    // Games against opponents outside the population: the same for either ranking.
    let opponent_per_generation = a.population * a.opponents * a.opponent_games;
    let opponent_total = opponent_per_generation * a.generations;
    if !(0.0..=1.0).contains(&a.swiss_weight) {
        super::print::errln!(
            "error: invalid value '{}' for '--swiss-weight <W>': expected a number in [0, 1]",
            a.swiss_weight
        );
        return 2;
    }
    // As in `train`: with opponents and weight 0 the Swiss games are not played.
    let swiss_total = if a.opponents > 0 && a.swiss_weight == 0.0 {
        0
    } else {
        c.swiss_total
    };
    if a.json {
        #[derive(Serialize)]
        struct Out {
            #[serde(flatten)]
            counts: GameCounts,
            saving_percent: f64,
            opponent_games_per_generation: u64,
            opponent_games_total: u64,
            total_with_swiss: u64,
            total_with_round_robin: u64,
            paper_table_2: Option<PaperRow>,
        }
        let out = Out {
            counts: c,
            opponent_games_per_generation: opponent_per_generation,
            opponent_games_total: opponent_total,
            total_with_swiss: swiss_total + opponent_total,
            total_with_round_robin: c.round_robin_total + opponent_total,
            saving_percent: (c.saving * 1000.0).round() / 10.0,
            paper_table_2: paper,
        };
        outln!(
            "{}",
            serde_json::to_string_pretty(&out).expect("counts always serialize")
        );
        return 0;
    }
    outln!(
        "population {}, {} generations",
        c.population,
        grouped(c.generations)
    );
    outln!(
        "Swiss system: {} rounds x {} games = {} games a generation, {} games in all",
        c.swiss_rounds,
        c.population / 2,
        c.swiss_per_generation,
        grouped(c.swiss_total)
    );
    outln!(
        "round robin:  {} games a generation, {} games in all",
        c.round_robin_per_generation,
        grouped(c.round_robin_total)
    );
    outln!(
        "saving: {:.0}% fewer games ({:.2}% = 1 - {} / {})",
        c.saving * 100.0,
        c.saving * 100.0,
        grouped(c.swiss_total),
        grouped(c.round_robin_total)
    );
    if a.opponents > 0 {
        outln!(
            "opponents:    {} x {} opponents x {} games = {} games a generation, {} in all; with them, {} games (Swiss) against {} (round robin), {:.1}% fewer",
            a.population,
            a.opponents,
            a.opponent_games,
            opponent_per_generation,
            grouped(opponent_total),
            grouped(swiss_total + opponent_total),
            grouped(c.round_robin_total + opponent_total),
            100.0 * (1.0 - (swiss_total + opponent_total) as f64 / (c.round_robin_total + opponent_total).max(1) as f64)
        );
    }
    if let Some(p) = paper {
        let note = if (c.saving * 100.0).round() as u32 == p.acceleration_percent {
            "the same figure, rounded"
        } else {
            "the paper truncates where these figures round"
        };
        outln!(
            "paper, Table 2: {} games, acceleration rate {}% ({note})",
            grouped(p.games),
            p.acceleration_percent
        );
    }
    0
}
