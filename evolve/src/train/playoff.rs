//! The playoff (`playoff_games`): once the last generation is ranked, the
//! hall of fame and the run's champion play `playoff_games` games against
//! each opponent the run was set to beat (its bots, every rung of its ladder,
//! its genome files), on seeds of their own, and `champion.json` becomes the
//! one with the best score by the judging's rule. `playoff.json` keeps every
//! candidate's games.
//!
//! Why: a generation's champion is chosen by a few games, and a team's games
//! against `positional` swing from generation to generation. Seeds 8003 and
//! 8005 of `--preset strong` ended with champions that lost on goals to
//! positional on fresh seeds (13:15 and 8:9); the playoff's picks from their
//! hall of fame won 27 and 26 of 40 of the same games (21:15 and 14:10).
//!
//! The playoff changes no generation: the run, its log and its hall of fame
//! are those of the same run without it.

use std::path::Path;

use serde::{Deserialize, Serialize};
use sos_soccer::GameResult;

use super::config::TrainConfig;
use super::error::TrainError;
use super::report::err_line;
use super::run_dir::{
    hall_of_fame, hall_of_fame_generation, CHAMPION_FILE, HALL_OF_FAME_DIR, PLAYOFF_FILE,
};
use crate::evaluate::{EvalError, Executor, GameSpec};
use crate::files::atomic_write;
use crate::genome::Genome;
use crate::opponents::{GenerationOpponents, ScoreRule};
use crate::seeds::stream;

/// Games a call of the playoff plays (about a generation of the presets').
const PLAYOFF_CALL_GAMES: usize = 1024;

/// One candidate's games against one opponent.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Tally {
    pub opponent: String,
    pub games: u32,
    /// By the paper's rule (the higher fitness wins).
    pub wins: u32,
    pub draws: u32,
    pub losses: u32,
    /// By goals.
    pub goal_wins: u32,
    pub goal_draws: u32,
    pub goal_losses: u32,
    pub goals_for: u32,
    pub goals_against: u32,
    /// The mean fitness margin in goals (the judging's unit).
    pub margin: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    /// Relative to the run directory: `hall_of_fame/gen-NNNNNN.json`, or
    /// `champion.json` for a champion not in the hall of fame.
    pub file: String,
    pub generation: Option<u64>,
    /// By the judging's rule (`opponents.score`): with `worst`, the lowest
    /// of its mean margins against each opponent.
    pub score: f64,
    pub against: Vec<Tally>,
}

/// `playoff.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// Games against each opponent (half on each side, or all on a
    /// scenario's learner side).
    pub games: usize,
    pub rule: ScoreRule,
    pub opponents: Vec<String>,
    /// Index into `candidates`.
    pub chosen: usize,
    pub candidates: Vec<Candidate>,
}

/// What the summary says of the playoff.
#[derive(Clone, Debug, PartialEq)]
pub struct Choice {
    pub generation: Option<u64>,
    pub candidates: usize,
}

/// Plays the playoff of the finished run in `config.out_dir` (hall-of-fame
/// entries of generations before `next_generation`, then `champion` unless
/// it is one of them). Ties go to the later candidate. `Ok(None)`: a stop
/// request ended it, nothing was written. `announce`: say on stderr what it
/// plays (it can take minutes).
pub(crate) fn play(
    config: &TrainConfig,
    champion: &Genome,
    next_generation: u64,
    fixed: &[Genome],
    executor: &dyn Executor,
    announce: bool,
) -> Result<Option<(Genome, Record)>, TrainError> {
    let dir = &config.out_dir;
    let mut files = Vec::new();
    let mut teams = Vec::new();
    for (path, genome) in hall_of_fame(dir)? {
        let Some(generation) = hall_of_fame_generation(&file_name(&path)) else {
            continue;
        };
        // Only this run's champions of the generations it has done (a file
        // copied in from another run, or one past the checkpoint, is not).
        let own = genome.provenance.run_seed == Some(config.seed)
            && genome.provenance.generation == Some(generation);
        if generation >= next_generation || !own {
            continue;
        }
        if genome.shape != config.shape() {
            return Err(TrainError::Checkpoint {
                path,
                message: format!(
                    "a hall-of-fame genome of hidden {} in a run of hidden {}: the playoff \
                     plays only the run's own champions (move the file away, or skip the \
                     playoff with --playoff-games 0)",
                    genome.shape.hidden, config.hidden
                ),
            });
        }
        files.push(format!("{HALL_OF_FAME_DIR}/{}", file_name(&path)));
        teams.push(genome);
    }
    if !teams.iter().any(|g| g.genes == champion.genes) {
        files.push(CHAMPION_FILE.to_string());
        teams.push(champion.clone());
    }
    let n = teams.len();
    // Every rung: the playoff asks for the team the run was set to make.
    let mut opponents = GenerationOpponents::draw(
        &config.opponents,
        &[],
        fixed,
        config.opponents.ladder.len(),
        config.seed,
        next_generation,
    );
    opponents.learner_team = config.game.learner_side().map(|s| s.team());
    let specs = opponents.games_of(stream::PLAYOFF, n, config.playoff_games, config.seed, 0);
    if announce {
        err_line(format_args!(
            "playoff: {n} candidates, {} games against each of {} ({} games)",
            config.playoff_games,
            opponents.names.join(", "),
            specs.len()
        ));
    }
    let mut all = teams.clone();
    all.extend(opponents.genomes.iter().cloned());
    // In calls of a generation's size: an executor elsewhere (a cluster's)
    // sees a stop request between them, not only after all of them.
    let mut results = Vec::with_capacity(specs.len());
    for chunk in specs.chunks(PLAYOFF_CALL_GAMES) {
        match executor.play_games(&all, &opponents.bots, chunk) {
            Ok(r) => results.extend(r),
            Err(EvalError::Stopped) => return Ok(None),
            Err(e) => return Err(e.into()),
        }
    }
    let played: Vec<(GameSpec, GameResult)> = specs.into_iter().zip(results).collect();
    let rule = config.opponents.score.judge();
    let goal_weight = config.game.fitness.goal_weight;
    let scores = crate::opponents::scores_by(rule, n, n, &played, goal_weight);
    let mut tallies: Vec<Vec<Tally>> = (0..n)
        .map(|_| {
            opponents
                .names
                .iter()
                .map(|name| Tally {
                    opponent: name.clone(),
                    ..Tally::default()
                })
                .collect()
        })
        .collect();
    for (spec, result) in &played {
        let t = &mut tallies[spec.a][spec.b - n];
        let (me, them) = (spec.side_of_a(), 1 - spec.side_of_a());
        t.games += 1;
        let margin = result.fitness[me] - result.fitness[them];
        t.margin += margin / goal_weight;
        match margin.partial_cmp(&0.0) {
            Some(std::cmp::Ordering::Greater) => t.wins += 1,
            Some(std::cmp::Ordering::Less) => t.losses += 1,
            _ => t.draws += 1,
        }
        let (gf, ga) = (result.score[me], result.score[them]);
        t.goals_for += gf;
        t.goals_against += ga;
        match gf.cmp(&ga) {
            std::cmp::Ordering::Greater => t.goal_wins += 1,
            std::cmp::Ordering::Less => t.goal_losses += 1,
            std::cmp::Ordering::Equal => t.goal_draws += 1,
        }
    }
    for t in tallies.iter_mut().flatten() {
        t.margin /= f64::from(t.games.max(1));
    }
    // `max_by` keeps the last of equal maxima: ties go to the later candidate.
    let chosen = (0..n)
        .max_by(|&a, &b| scores[a].total_cmp(&scores[b]))
        .expect("the champion is a candidate");
    let candidates = files
        .into_iter()
        .zip(&teams)
        .zip(scores)
        .zip(tallies)
        .map(|(((file, genome), score), against)| Candidate {
            file,
            generation: genome.provenance.generation,
            score,
            against,
        })
        .collect();
    let record = Record {
        games: config.playoff_games,
        rule,
        opponents: opponents.names.clone(),
        chosen,
        candidates,
    };
    Ok(Some((teams.swap_remove(chosen), record)))
}

/// Writes `champion.json` and then `playoff.json` (each atomically: a kill
/// leaves the old file or the new one, and a resume plays the playoff again).
pub(crate) fn save(dir: &Path, champion: &Genome, record: &Record) -> Result<(), TrainError> {
    champion.save(&dir.join(CHAMPION_FILE))?;
    let path = dir.join(PLAYOFF_FILE);
    let text = serde_json::to_string_pretty(record).expect("a playoff record serializes");
    atomic_write(&path, text.as_bytes()).map_err(|e| TrainError::Checkpoint {
        path: path.clone(),
        message: format!("cannot write: {e}"),
    })
}

/// The pick of an earlier playoff, while `playoff.json` says champion.json
/// is it (a stopped replay leaves both as they were).
pub(crate) fn earlier(dir: &Path) -> Option<(Genome, Choice)> {
    let text = std::fs::read(dir.join(PLAYOFF_FILE)).ok()?;
    let record: Record = serde_json::from_slice(&text).ok()?;
    let champion = Genome::load(&dir.join(CHAMPION_FILE)).ok()?;
    let choice = Choice {
        generation: champion.provenance.generation,
        candidates: record.candidates.len(),
    };
    Some((champion, choice))
}

/// Removes a `playoff.json` that no longer describes `champion.json`.
pub(crate) fn forget(dir: &Path) -> Result<(), TrainError> {
    let path = dir.join(PLAYOFF_FILE);
    match std::fs::remove_file(&path) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(TrainError::Checkpoint {
            path: path.clone(),
            message: format!("cannot remove the old playoff record: {e}"),
        }),
    }
}

fn file_name(path: &Path) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}
