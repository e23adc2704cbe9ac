//! One line of `log.jsonl` a generation: its games, the champion's record
//! and guideline counts, and the diversity of the population.

use serde::{Deserialize, Serialize};
use sos_soccer::GuidelineCounts;

use crate::genome::Genome;
use crate::ranking::RankedGeneration;

/// How the champion did in its generation's games.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ChampionStats {
    pub games: u32,
    pub wins: u32,
    pub draws: u32,
    pub losses: u32,
    /// Guideline counts summed over its games.
    pub counts: GuidelineCounts,
    /// Mean fitness per game.
    pub mean_fitness: f64,
}

/// The champion's record in a ranked generation.
pub fn champion_stats(ranked: &RankedGeneration) -> ChampionStats {
    let champ = ranked.order[0];
    let mut s = ChampionStats::default();
    let mut fitness = 0.0;
    for (spec, result) in &ranked.games {
        let side = if spec.a == champ {
            spec.side_of_a()
        } else if spec.b == champ {
            1 - spec.side_of_a()
        } else {
            continue;
        };
        s.games += 1;
        match result.winner() {
            None => s.draws += 1,
            Some(w) if w == side => s.wins += 1,
            Some(_) => s.losses += 1,
        }
        s.counts.add(&result.counts[side]);
        fitness += result.fitness[side];
    }
    if s.games > 0 {
        s.mean_fitness = fitness / s.games as f64;
    }
    s
}

/// Mean pairwise L1 distance between genomes, per gene.
pub fn diversity(population: &[Genome]) -> f64 {
    let n = population.len();
    if n < 2 {
        return 0.0;
    }
    let mut sum = 0.0;
    for i in 0..n {
        for j in i + 1..n {
            sum += population[i].l1_distance(&population[j]);
        }
    }
    let genes = population[0].genes.len().max(1);
    sum / ((n * (n - 1) / 2) as f64 * genes as f64)
}

/// One line of `log.jsonl`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LogLine {
    pub generation: u64,
    /// Games played to rank this generation.
    pub games: u64,
    pub games_total: u64,
    /// What a round robin of every generation so far would have played.
    pub round_robin_games_total: u64,
    /// 1 - games_total / round_robin_games_total.
    pub saving: f64,
    /// Seconds since the run started (over all sessions of a resumed run).
    pub wall_s: f64,
    pub generation_s: f64,
    pub champion: ChampionStats,
    /// Mean pairwise L1 distance per gene of the ranked population.
    pub diversity: f64,
    /// Of `games`, those against opponents outside the population.
    #[serde(default)]
    pub opponent_games: u64,
    /// The opponents of this generation (bots, drawn hall-of-fame entries, files).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub opponents: Vec<String>,
    /// The champion against the fixed benchmark, on the generations it is due.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub benchmark: Option<std::collections::BTreeMap<String, crate::benchmark::Record>>,
}
