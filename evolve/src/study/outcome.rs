//! Phase 3, the outcome (`OUT/outcome.json`): the cross-tournaments at equal
//! games played and at equal generations, and each run's progress curve: its
//! hall-of-fame champions against a fixed panel (the equal-games champions of
//! every arm), plus its log's champion statistics.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use super::config::{
    option, write_json, ExperimentConfig, ExperimentError, ExperimentOptions, OutcomeConfig,
    OUTCOME_FILE,
};
use super::cross_tournament::{analysis_seed, cross_tournament, score, CrossTournament, Entrant};
use super::runs::{hall_of_fame_champion, read_log};
use crate::evaluate::{Executor, GameSpec, Outcome};
use crate::genome::Genome;
use crate::ranking::Ranking;
use crate::train::LogLine;

/// One point of a progress curve.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CurvePoint {
    pub generation: u64,
    pub games_total: u64,
    pub wall_s: f64,
    /// Score of this generation's champion against the panel.
    pub panel_score: f64,
    pub panel_games: u32,
}

/// A downsampled log row.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct LogRow {
    pub generation: u64,
    pub games_total: u64,
    pub wall_s: f64,
    pub champion_mean_fitness: f64,
    pub champion_win_rate: f64,
    pub champion_coverage_per_game: f64,
    pub champion_near_ball_per_game: f64,
    pub champion_counted_kicks_per_game: f64,
    pub champion_ball_towards_goal_per_game: f64,
    pub champion_goals_per_game: f64,
    pub diversity: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RunCurve {
    pub ranking: String,
    pub seed: u64,
    pub curve: Vec<CurvePoint>,
    pub log: Vec<LogRow>,
}

/// The outcome phase's file.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct OutcomeReport {
    pub config: OutcomeConfig,
    pub equal_games: CrossTournament,
    pub equal_generations: CrossTournament,
    /// The panel of the progress curves: the equal-games champions.
    pub panel: Vec<String>,
    pub curves: Vec<RunCurve>,
}

fn log_row(l: &LogLine) -> LogRow {
    let c = &l.champion;
    let g = c.games.max(1) as f64;
    LogRow {
        generation: l.generation,
        games_total: l.games_total,
        wall_s: l.wall_s,
        champion_mean_fitness: c.mean_fitness,
        champion_win_rate: (c.wins as f64 + c.draws as f64 / 2.0) / g,
        champion_coverage_per_game: c.counts.coverage as f64 / g,
        champion_near_ball_per_game: c.counts.near_ball as f64 / g,
        champion_counted_kicks_per_game: c.counts.counted_kicks as f64 / g,
        champion_ball_towards_goal_per_game: c.counts.ball_towards_goal as f64 / g,
        champion_goals_per_game: c.counts.goals as f64 / g,
        diversity: l.diversity,
    }
}

/// `k` generations spread evenly over 0..len (first and last included).
fn spread(len: usize, k: usize) -> Vec<usize> {
    if len == 0 {
        return Vec::new();
    }
    let k = k.clamp(1, len);
    if k == 1 {
        return vec![len - 1];
    }
    let mut v: Vec<usize> = (0..k)
        .map(|i| ((i * (len - 1)) as f64 / (k - 1) as f64).round() as usize)
        .collect();
    v.dedup();
    v
}

/// Phase 3 of the experiment (see the module docs), unless `OUT/outcome.json` is
/// there for this config.
pub(crate) fn outcome_phase(
    config: &ExperimentConfig,
    executor: &dyn Executor,
    options: &ExperimentOptions,
) -> Result<OutcomeReport, ExperimentError> {
    let path = config.out_dir.join(OUTCOME_FILE);
    if !options.redo_analysis {
        if let Ok(text) = std::fs::read_to_string(&path) {
            if let Ok(r) = serde_json::from_str::<OutcomeReport>(&text) {
                if r.config == config.outcome {
                    options.say(format_args!("outcome: {} is there", path.display()));
                    return Ok(r);
                }
            }
        }
    }
    let mut runs: Vec<(Ranking, u64, PathBuf, Vec<LogLine>)> = Vec::new();
    for &r in &config.rankings {
        for &s in &config.seeds {
            let dir = config.run_dir(r, s);
            let log = read_log(&dir)?;
            if log.is_empty() {
                return Err(option(
                    "generations",
                    format!("{} ranked nothing", dir.display()),
                ));
            }
            runs.push((r, s, dir, log));
        }
    }
    let at_games = config
        .outcome
        .at_games
        .or(config.budget)
        .unwrap_or_else(|| {
            runs.iter()
                .map(|r| r.3.last().map_or(0, |l| l.games_total))
                .min()
                .unwrap_or(0)
        });
    let at_generation = config
        .outcome
        .at_generation
        .unwrap_or_else(|| runs.iter().map(|r| r.3.len() as u64 - 1).min().unwrap_or(0));
    let entrant = |r: &(Ranking, u64, PathBuf, Vec<LogLine>), line: &LogLine, reached: bool| {
        Ok::<_, ExperimentError>((
            Entrant {
                ranking: r.0.as_str().into(),
                seed: r.1,
                generation: line.generation,
                games_total: line.games_total,
                reached,
                wins: 0,
                draws: 0,
                losses: 0,
                score: f64::NAN,
            },
            hall_of_fame_champion(&r.2, line.generation)?,
        ))
    };
    let mut by_games = Vec::new();
    let mut by_gen = Vec::new();
    for r in &runs {
        let log = &r.3;
        let (line, reached) = match log.iter().find(|l| l.games_total >= at_games) {
            Some(l) => (l, true),
            None => (log.last().expect("not empty"), false),
        };
        by_games.push(entrant(r, line, reached)?);
        let (line, reached) = match log.iter().find(|l| l.generation == at_generation) {
            Some(l) => (l, true),
            None => (log.last().expect("not empty"), false),
        };
        by_gen.push(entrant(r, line, reached)?);
    }
    let panel: Vec<Genome> = by_games.iter().map(|e| e.1.clone()).collect();
    let panel_names: Vec<String> = by_games
        .iter()
        .map(|e| format!("{} seed {} gen {}", e.0.ranking, e.0.seed, e.0.generation))
        .collect();
    let t = std::time::Instant::now();
    let per_side = config.outcome.games_per_side;
    let equal_games = cross_tournament(
        executor,
        "equal games played",
        by_games,
        Some(at_games),
        None,
        per_side,
        1,
    )?;
    let equal_generations = cross_tournament(
        executor,
        "equal generations",
        by_gen,
        None,
        Some(at_generation),
        per_side,
        2,
    )?;
    options.say(format_args!(
        "outcome: cross-tournaments ({} + {} games), {:.1} s",
        equal_games.games,
        equal_generations.games,
        t.elapsed().as_secs_f64()
    ));
    // Progress curves: each sampled champion against the whole panel, both sides.
    let mut curves = Vec::new();
    let t = std::time::Instant::now();
    let k = config.outcome.curve_games_per_side;
    for (ri, r) in runs.iter().enumerate() {
        let log = &r.3;
        let picks = spread(log.len(), config.outcome.curve_points);
        let mut teams = panel.clone();
        let mut specs = Vec::new();
        for (pi, &g) in picks.iter().enumerate() {
            teams.push(hall_of_fame_champion(&r.2, log[g].generation)?);
            let me = panel.len() + pi;
            for p in 0..panel.len() {
                for leg in 0..2u64 {
                    for rep in 0..k {
                        let s = analysis_seed(&[3, ri as u64, g as u64, p as u64, rep], leg);
                        specs.push(GameSpec::new(me, p, s));
                    }
                }
            }
        }
        let results = executor.play_round(&teams, &specs)?;
        let mut points = Vec::new();
        for (pi, &g) in picks.iter().enumerate() {
            let me = panel.len() + pi;
            let (mut w, mut d, mut l) = (0, 0, 0);
            for (s, res) in specs.iter().zip(&results) {
                if s.a == me {
                    match s.outcome(res) {
                        Outcome::FirstWins => w += 1,
                        Outcome::Draw => d += 1,
                        Outcome::SecondWins => l += 1,
                    }
                }
            }
            points.push(CurvePoint {
                generation: log[g].generation,
                games_total: log[g].games_total,
                wall_s: log[g].wall_s,
                panel_score: score(w, d, w + d + l),
                panel_games: w + d + l,
            });
        }
        let step = log.len().div_ceil(100).max(1);
        let mut rows: Vec<LogRow> = log.iter().step_by(step).map(log_row).collect();
        if (log.len() - 1) % step != 0 {
            rows.push(log_row(log.last().expect("not empty")));
        }
        curves.push(RunCurve {
            ranking: r.0.as_str().into(),
            seed: r.1,
            curve: points,
            log: rows,
        });
    }
    options.say(format_args!(
        "outcome: progress curves, {:.1} s",
        t.elapsed().as_secs_f64()
    ));
    let report = OutcomeReport {
        config: config.outcome.clone(),
        equal_games,
        equal_generations,
        panel: panel_names,
        curves,
    };
    write_json(&path, &report)?;
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spread_covers_first_and_last() {
        assert_eq!(spread(10, 4), vec![0, 3, 6, 9]);
        assert_eq!(spread(3, 16), vec![0, 1, 2]);
        assert_eq!(spread(5, 1), vec![4]);
        assert!(spread(0, 3).is_empty());
    }
}
