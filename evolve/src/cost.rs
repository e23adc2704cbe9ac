//! What a run costs in games: the Swiss ranking against the round robin it
//! replaces, and the paper's Table 2.

use serde::Serialize;

use crate::ranking::{round_robin, swiss};

/// Game counts of a run of `generations` generations of `population`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct GameCounts {
    pub population: usize,
    pub generations: u64,
    pub swiss_rounds: usize,
    pub swiss_per_generation: usize,
    pub round_robin_per_generation: usize,
    pub swiss_total: u64,
    pub round_robin_total: u64,
    /// 1 - swiss / round robin: the fraction of games the Swiss system saves.
    pub saving: f64,
}

impl GameCounts {
    pub fn new(population: usize, generations: u64) -> Self {
        let s = swiss::games(population);
        let r = round_robin::games(population);
        let swiss_total = s as u64 * generations;
        let round_robin_total = r as u64 * generations;
        Self {
            population,
            generations,
            swiss_rounds: swiss::rounds(population),
            swiss_per_generation: s,
            round_robin_per_generation: r,
            swiss_total,
            round_robin_total,
            saving: if round_robin_total == 0 {
                0.0
            } else {
                1.0 - swiss_total as f64 / round_robin_total as f64
            },
        }
    }
}

/// A row of the paper's Table 2: population, generations, total games, the
/// acceleration rate as printed (percent).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PaperRow {
    pub population: usize,
    pub generations: u64,
    pub games: u64,
    pub acceleration_percent: u32,
}

/// The paper's Table 2.
pub const TABLE_2: [PaperRow; 2] = [
    PaperRow {
        population: 20,
        generations: 5000,
        games: 250_000,
        acceleration_percent: 74,
    },
    PaperRow {
        population: 50,
        generations: 2000,
        games: 300_000,
        acceleration_percent: 87,
    },
];

/// The Table 2 row for this population and generation count, if the paper has one.
pub fn paper_row(population: usize, generations: u64) -> Option<PaperRow> {
    TABLE_2
        .into_iter()
        .find(|r| r.population == population && r.generations == generations)
}

/// 250000 -> "250 000" (the paper's digit grouping).
pub fn grouped(n: u64) -> String {
    let s = n.to_string();
    let mut out = String::new();
    for (i, c) in s.chars().enumerate() {
        if i > 0 && (s.len() - i).is_multiple_of(3) {
            out.push(' ');
        }
        out.push(c);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The paper's Table 2 comes out of the formulas: 250 000 games and 74%
    /// (73.7% rounded) for 20 x 5000; 300 000 games for 50 x 2000, where the
    /// formulas give 87.76% and the paper prints 87% (truncated, not rounded).
    #[test]
    fn table_2() {
        let a = GameCounts::new(20, 5000);
        assert_eq!(a.swiss_per_generation, 50);
        assert_eq!(a.swiss_total, 250_000);
        assert_eq!(a.round_robin_total, 950_000);
        assert_eq!((a.saving * 100.0).round(), 74.0);
        let b = GameCounts::new(50, 2000);
        assert_eq!(b.swiss_per_generation, 150);
        assert_eq!(b.round_robin_per_generation, 1225);
        assert_eq!(b.swiss_total, 300_000);
        assert_eq!(b.round_robin_total, 2_450_000);
        assert_eq!((b.saving * 100.0).floor(), 87.0);
        assert!((b.saving - 0.877_551).abs() < 1e-6);
        for row in TABLE_2 {
            let c = GameCounts::new(row.population, row.generations);
            assert_eq!(c.swiss_total, row.games);
            assert!((c.saving * 100.0 - row.acceleration_percent as f64).abs() < 1.0);
        }
        assert_eq!(grouped(250_000), "250 000");
        assert_eq!(grouped(2_450_000), "2 450 000");
        assert_eq!(grouped(50), "50");
    }
}
