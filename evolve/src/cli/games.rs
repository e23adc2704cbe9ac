//! `sos-evolve games`: what a run costs in games with the Swiss system and
//! with a round robin, next to the paper's Table 2.

use serde::Serialize;

use super::args::GamesArgs;
use super::print::outln;
use crate::cost::{grouped, paper_row, GameCounts, PaperRow};

pub(super) fn games(a: &GamesArgs) -> i32 {
    let c = GameCounts::new(a.population as usize, a.generations);
    let paper = paper_row(c.population, c.generations);
    if a.json {
        #[derive(Serialize)]
        struct Out {
            #[serde(flatten)]
            counts: GameCounts,
            saving_percent: f64,
            paper_table_2: Option<PaperRow>,
        }
        let out = Out {
            counts: c,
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
