//! `sos-evolve tournament RUN_DIR`: the paper's progress check, a full round
//! robin among a run's hall-of-fame champions, ranked by wins.

use serde::Serialize;

use super::args::TournamentArgs;
use super::print::outln;
use crate::evaluate::{Executor, GameSpec, LocalExecutor};
use crate::genome::Genome;
use crate::ranking::round_robin;
use crate::seeds::{self, stream};
use crate::train::{self, TrainError};

/// One hall-of-fame champion's tournament record.
#[derive(Serialize)]
struct TournamentRow {
    rank: usize,
    generation: Option<u64>,
    file: String,
    wins: u32,
    draws: u32,
    losses: u32,
    points: u32,
    goals_for: u32,
    goals_against: u32,
}

#[derive(Serialize)]
struct TournamentReport {
    run_dir: String,
    champions: usize,
    games: usize,
    games_per_pair: usize,
    standings: Vec<TournamentRow>,
}

pub(super) fn tournament(a: &TournamentArgs) -> Result<i32, String> {
    let err = |e: TrainError| e.to_string();
    let hof = train::hall_of_fame(&a.run_dir).map_err(err)?;
    if hof.len() < 2 {
        return Err(format!(
            "{} has {} hall-of-fame champion(s); a tournament needs at least 2 (train for more generations)",
            a.run_dir.display(),
            hof.len()
        ));
    }
    let config = train::run_match_config(&a.run_dir).map_err(err)?;
    let teams: Vec<Genome> = hof.iter().map(|(_, g)| g.clone()).collect();
    let executor = LocalExecutor::new(config, a.threads as usize).map_err(|e| e.to_string())?;
    // Each pair twice, sides swapped: the seed's top bit picks the home team.
    let pairs = round_robin::pairs(teams.len());
    let mut specs = Vec::with_capacity(pairs.len() * 2);
    for (k, &(x, y)) in pairs.iter().enumerate() {
        for leg in 0..2u64 {
            let s = seeds::derive(a.seed, &[stream::TOURNAMENT, k as u64, leg]);
            specs.push(GameSpec::new(x, y, (s >> 1) | (leg << 63)));
        }
    }
    let results = executor
        .play_round(&teams, &specs)
        .map_err(|e| e.to_string())?;
    let games: Vec<(usize, usize)> = specs.iter().map(|s| (s.a, s.b)).collect();
    let outcomes: Vec<_> = specs
        .iter()
        .zip(&results)
        .map(|(s, r)| s.outcome(r))
        .collect();
    let records = round_robin::records(teams.len(), &games, &outcomes);
    let mut goals = vec![(0u32, 0u32); teams.len()];
    for (s, r) in specs.iter().zip(&results) {
        let sa = s.side_of_a();
        goals[s.a].0 += r.score[sa];
        goals[s.a].1 += r.score[1 - sa];
        goals[s.b].0 += r.score[1 - sa];
        goals[s.b].1 += r.score[sa];
    }
    let order = round_robin::order_by_wins(&records);
    let report = TournamentReport {
        run_dir: a.run_dir.display().to_string(),
        champions: teams.len(),
        games: specs.len(),
        games_per_pair: 2,
        standings: order
            .iter()
            .enumerate()
            .map(|(rank, &i)| TournamentRow {
                rank: rank + 1,
                generation: teams[i].provenance.generation,
                file: hof[i]
                    .0
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default(),
                wins: records[i].wins,
                draws: records[i].draws,
                losses: records[i].losses,
                points: records[i].points(),
                goals_for: goals[i].0,
                goals_against: goals[i].1,
            })
            .collect(),
    };
    let json = serde_json::to_string_pretty(&report).expect("a report always serializes");
    let path = a.run_dir.join("tournament.json");
    crate::files::atomic_write(&path, json.as_bytes())
        .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    if a.json {
        outln!("{json}");
        return Ok(0);
    }
    outln!(
        "hall-of-fame tournament of {}: {} champions, {} games (each pair twice, sides swapped)",
        a.run_dir.display(),
        report.champions,
        report.games
    );
    outln!(
        "{:>4}  {:>10}  {:>4}  {:>5}  {:>6}  {:>6}  {:>7}  file",
        "rank",
        "generation",
        "wins",
        "draws",
        "losses",
        "points",
        "goals"
    );
    for r in &report.standings {
        outln!(
            "{:>4}  {:>10}  {:>4}  {:>5}  {:>6}  {:>6}  {:>7}  {}",
            r.rank,
            r.generation.map_or("-".into(), |g| g.to_string()),
            r.wins,
            r.draws,
            r.losses,
            r.points,
            format!("{}:{}", r.goals_for, r.goals_against),
            r.file
        );
    }
    outln!("(also written to {})", path.display());
    Ok(0)
}
