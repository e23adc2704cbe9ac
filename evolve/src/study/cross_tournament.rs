//! Cross-tournaments: every entrant (a run's champion at some generation)
//! against every other, both sides, with each arm's score against the others.

use serde::{Deserialize, Serialize};

use super::config::ExperimentError;
use crate::evaluate::{EvalError, Executor, GameSpec, Outcome};
use crate::genome::Genome;
use crate::seeds::{self, stream};

/// A team in a cross-tournament: a run's champion at some generation.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Entrant {
    pub ranking: String,
    pub seed: u64,
    pub generation: u64,
    /// Games the run had played when this champion was ranked.
    pub games_total: u64,
    /// The comparison point was reached (false: the run ended before it).
    pub reached: bool,
    pub wins: u32,
    pub draws: u32,
    pub losses: u32,
    /// (wins + draws / 2) / games.
    pub score: f64,
}

/// One arm's champions against another's.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct HeadToHead {
    pub arm: String,
    pub opponent: String,
    pub games: u32,
    pub wins: u32,
    pub draws: u32,
    pub losses: u32,
    /// (wins + draws / 2) / games; 0.5 is parity.
    pub score: f64,
}

/// A cross-tournament: every entrant against every other, both sides, K games a side.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CrossTournament {
    pub label: String,
    pub at_games: Option<u64>,
    pub at_generation: Option<u64>,
    pub games: usize,
    pub entrants: Vec<Entrant>,
    /// Per arm, over its champions' games against other arms only.
    pub arms: Vec<HeadToHead>,
    /// Arm against arm.
    pub head_to_head: Vec<HeadToHead>,
}

pub(crate) fn score(w: u32, d: u32, games: u32) -> f64 {
    if games == 0 {
        f64::NAN
    } else {
        (w as f64 + d as f64 / 2.0) / games as f64
    }
}

/// Seeds of analysis games: `tag` names the tournament, the top bit the side.
pub(crate) fn analysis_seed(tag: &[u64], leg: u64) -> u64 {
    let mut path = vec![stream::EXPERIMENT, 2];
    path.extend_from_slice(tag);
    (seeds::derive(0, &path) >> 1) | (leg << 63)
}

/// Plays every pair of `teams` `per_side` times with each side at home.
/// Returns per team (wins, draws, losses) and the games as (a, b, outcome for a).
fn cross_games(
    executor: &dyn Executor,
    teams: &[Genome],
    per_side: u64,
    tag: u64,
) -> Result<Vec<(usize, usize, Outcome)>, EvalError> {
    let mut specs = Vec::new();
    for i in 0..teams.len() {
        for j in i + 1..teams.len() {
            for leg in 0..2u64 {
                for k in 0..per_side {
                    let s = analysis_seed(&[tag, i as u64, j as u64, k], leg);
                    specs.push(GameSpec::new(i, j, s));
                }
            }
        }
    }
    let results = executor.play_round(teams, &specs)?;
    Ok(specs
        .iter()
        .zip(&results)
        .map(|(s, r)| (s.a, s.b, s.outcome(r)))
        .collect())
}

fn tally(
    games: &[(usize, usize, Outcome)],
    who: &dyn Fn(usize) -> bool,
    against: &dyn Fn(usize) -> bool,
) -> (u32, u32, u32) {
    let (mut w, mut d, mut l) = (0, 0, 0);
    for &(a, b, o) in games {
        for (me, them, mine) in [(a, b, o), (b, a, flip(o))] {
            if who(me) && against(them) {
                match mine {
                    Outcome::FirstWins => w += 1,
                    Outcome::Draw => d += 1,
                    Outcome::SecondWins => l += 1,
                }
            }
        }
    }
    (w, d, l)
}

fn flip(o: Outcome) -> Outcome {
    match o {
        Outcome::FirstWins => Outcome::SecondWins,
        Outcome::SecondWins => Outcome::FirstWins,
        Outcome::Draw => Outcome::Draw,
    }
}

pub(crate) fn cross_tournament(
    executor: &dyn Executor,
    label: &str,
    entrants: Vec<(Entrant, Genome)>,
    at_games: Option<u64>,
    at_generation: Option<u64>,
    per_side: u64,
    tag: u64,
) -> Result<CrossTournament, ExperimentError> {
    let teams: Vec<Genome> = entrants.iter().map(|e| e.1.clone()).collect();
    let mut info: Vec<Entrant> = entrants.into_iter().map(|e| e.0).collect();
    let games = cross_games(executor, &teams, per_side, tag)?;
    for (i, e) in info.iter_mut().enumerate() {
        let (w, d, l) = tally(&games, &|x| x == i, &|_| true);
        e.wins = w;
        e.draws = d;
        e.losses = l;
        e.score = score(w, d, w + d + l);
    }
    let mut arms: Vec<String> = Vec::new();
    for e in &info {
        if !arms.contains(&e.ranking) {
            arms.push(e.ranking.clone());
        }
    }
    let arm_of: Vec<String> = info.iter().map(|e| e.ranking.clone()).collect();
    let h2h = |a: &str, b: Option<&str>| {
        let (w, d, l) = tally(&games, &|x| arm_of[x] == a, &|y| match b {
            Some(b) => arm_of[y] == b,
            None => arm_of[y] != a,
        });
        HeadToHead {
            arm: a.into(),
            opponent: b.unwrap_or("other arms").into(),
            games: w + d + l,
            wins: w,
            draws: d,
            losses: l,
            score: score(w, d, w + d + l),
        }
    };
    let summary = arms.iter().map(|a| h2h(a, None)).collect();
    let mut pairs = Vec::new();
    for a in &arms {
        for b in &arms {
            if a != b {
                pairs.push(h2h(a, Some(b)));
            }
        }
    }
    Ok(CrossTournament {
        label: label.into(),
        at_games,
        at_generation,
        games: games.len(),
        entrants: info,
        arms: summary,
        head_to_head: pairs,
    })
}
