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

/// The record of the champion `champ` (an index into the population) in a ranked generation.
pub fn champion_stats(ranked: &RankedGeneration, champ: usize) -> ChampionStats {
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
    /// On the generations the islands are judged (`ga.recolonize_interval`):
    /// each island best's mean fitness margin in goals against the opponents.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub islands: Option<Vec<f64>>,
    /// With `ga.restart_after` and a judging rule other than the weakest
    /// matchup: each island best's mean margin against the opponent it does
    /// worst against (what decides a restart).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub islands_weakest: Option<Vec<f64>>,
    /// After this generation the run starts again from a fresh population
    /// (`ga.restart_after`).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub restarted: bool,
    /// After this generation the next bot of `opponents.ladder` joins the
    /// opponents.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub climbed: bool,
    /// With `ga.keep_best`, at a judging after the first: the kept champion's
    /// score in this judging's games (the judging rule, as `islands`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kept_score: Option<f64>,
    /// With `ga.keep_best`: this generation's champion (the best island's
    /// best) is kept as the run's champion from here on.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub kept: bool,
    /// With a curriculum, while it lasts: the scenario this generation played.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stage: Option<String>,
    /// The share of the stage's check the champion succeeded in.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stage_success: Option<f64>,
    /// After this generation the run plays the curriculum's next stage.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub advanced: bool,
    /// It moved on without passing the stage (`curriculum.patience`).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub out_of_patience: bool,
}

/// What a resume keeps of `log.jsonl`, and what it had to drop.
#[derive(Debug, PartialEq)]
pub(crate) struct LogRepair {
    /// The lines of generations 0..next_generation, one each, in order.
    pub(crate) kept: String,
    /// Lines that were dropped although they were not past the checkpoint:
    /// garbage and repeated generations (1-based line numbers and why).
    pub(crate) dropped: Vec<String>,
}

/// Checks `log.jsonl` against the checkpoint a run resumes from (it ranks
/// `next_generation` next, with these game counters), and says what to keep.
///
/// - Lines of generations at or past `next_generation` are dropped: they will
///   be ranked again. So is a last line cut short (a kill during its write).
/// - Garbage lines and repeated generations are dropped and reported (the
///   caller warns and keeps the old log aside): the first line of each
///   generation counts.
/// - A missing generation, or game counters that do not add up to the
///   checkpoint's, is an error: the log and the checkpoint are not of one run
///   (two trainers wrote here, or a file was replaced), and no repair is right.
pub(crate) fn check_log(
    text: &str,
    next_generation: u64,
    games_total: u64,
    round_robin_games_total: u64,
) -> Result<LogRepair, String> {
    let mut kept = String::new();
    let mut dropped = Vec::new();
    let mut expected = 0u64;
    let (mut games, mut round_robin) = (0u64, 0u64);
    let raw: Vec<&str> = text.split_inclusive('\n').collect();
    for (i, raw_line) in raw.iter().enumerate() {
        let number = i + 1;
        let line = raw_line.trim_end_matches(['\n', '\r']);
        let cut_short = i + 1 == raw.len() && !raw_line.ends_with('\n');
        let parsed = serde_json::from_str::<LogLine>(line);
        let entry = match parsed {
            Ok(entry) => entry,
            Err(_) if cut_short => continue,
            Err(e) => {
                dropped.push(format!("line {number}: not a log line ({e})"));
                continue;
            }
        };
        let g = entry.generation;
        if g >= next_generation {
            continue;
        }
        if g < expected {
            dropped.push(format!("line {number}: generation {g} again"));
            continue;
        }
        if g > expected {
            return Err(missing(expected, g, next_generation));
        }
        // Each line's totals are the previous line's plus its own games.
        games += entry.games;
        round_robin = entry.round_robin_games_total;
        if entry.games_total != games {
            return Err(format!(
                "line {number} (generation {g}) says games_total {}, but the lines before it add up to {games}: the log is not of one run",
                entry.games_total
            ));
        }
        kept.push_str(line);
        kept.push('\n');
        expected += 1;
    }
    if expected < next_generation {
        return Err(missing(expected, next_generation, next_generation));
    }
    if (games, round_robin) != (games_total, round_robin_games_total) && next_generation > 0 {
        return Err(format!(
            "its generations 0..{next_generation} played {games} games (round robin: {round_robin}), the checkpoint says {games_total} ({round_robin_games_total}): they are not of one run"
        ));
    }
    Ok(LogRepair { kept, dropped })
}

fn missing(from: u64, to: u64, next_generation: u64) -> String {
    let which = if to - from == 1 {
        format!("generation {from}")
    } else {
        format!("generations {from}..{}", to - 1)
    };
    format!(
        "it has no line for {which}, but the checkpoint has done {next_generation} generations: the log and the checkpoint are not of one run (two trainers on one directory, or a file replaced or cut)"
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(g: u64, games: u64, total: u64) -> String {
        let l = LogLine {
            generation: g,
            games,
            games_total: total,
            round_robin_games_total: 10 * (g + 1),
            saving: 0.0,
            wall_s: 0.0,
            generation_s: 0.0,
            champion: ChampionStats::default(),
            diversity: 0.0,
            opponent_games: 0,
            opponents: vec![],
            benchmark: None,
            islands: None,
            islands_weakest: None,
            restarted: false,
            climbed: false,
            kept_score: None,
            kept: false,
            stage: None,
            stage_success: None,
            advanced: false,
            out_of_patience: false,
        };
        serde_json::to_string(&l).unwrap() + "\n"
    }

    /// Generations 0..n with 3 games each.
    fn log(n: u64) -> Vec<String> {
        (0..n).map(|g| line(g, 3, 3 * (g + 1))).collect()
    }

    #[test]
    fn a_clean_log_is_kept_and_lines_past_the_checkpoint_go() {
        let all = log(5).concat();
        let r = check_log(&all, 5, 15, 50).unwrap();
        assert_eq!((r.kept.as_str(), r.dropped.len()), (all.as_str(), 0));
        // Resuming from generation 3: lines 3 and 4 are ranked again.
        let r = check_log(&all, 3, 9, 30).unwrap();
        assert_eq!(r.kept, log(3).concat());
        assert!(r.dropped.is_empty());
        // A last line cut by a kill is no damage.
        let cut = log(3).concat() + &line(3, 3, 12)[..20];
        assert_eq!(check_log(&cut, 3, 9, 30).unwrap().dropped.len(), 0);
        assert_eq!(check_log("", 0, 0, 0).unwrap().kept, "");
    }

    #[test]
    fn garbage_and_repeats_are_dropped_and_reported() {
        let l = log(3);
        let text = [l[0].as_str(), "garbage\n", &l[1], &l[1], "\n", &l[2]].concat();
        let r = check_log(&text, 3, 9, 30).unwrap();
        assert_eq!(r.kept, l.concat());
        assert_eq!(r.dropped.len(), 3, "{:?}", r.dropped);
        assert!(r.dropped[0].starts_with("line 2: not a log line"));
        assert_eq!(r.dropped[1], "line 4: generation 1 again");
        assert!(r.dropped[2].starts_with("line 5: not a log line"));
    }

    #[test]
    fn missing_lines_or_other_counters_are_errors() {
        let l = log(4);
        let gap = [l[0].as_str(), &l[2], &l[3]].concat();
        let e = check_log(&gap, 4, 12, 40).unwrap_err();
        assert!(e.contains("no line for generation 1,"), "{e}");
        let short = log(2).concat();
        let e = check_log(&short, 4, 12, 40).unwrap_err();
        assert!(e.contains("generations 2..3"), "{e}");
        // The checkpoint of another run (more games than the log played).
        let e = check_log(&l.concat(), 4, 99, 40).unwrap_err();
        assert!(e.contains("checkpoint says 99"), "{e}");
        // A line whose totals do not follow from the ones before it.
        let odd = [l[0].as_str(), &line(1, 3, 7)].concat();
        let e = check_log(&odd, 2, 7, 20).unwrap_err();
        assert!(e.contains("add up to 6"), "{e}");
        // The 10^18 checkpoint: no log can back it.
        assert!(check_log(&l.concat(), 1_000_000_000_000_000_000, 12, 40).is_err());
    }
}
