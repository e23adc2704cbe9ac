//! `sos-evolve play A B`: one game between two genome files.

use std::path::Path;

use serde::Serialize;
use sos_soccer::{GameResult, GuidelineCounts, MatchConfig};

use super::args::PlayArgs;
use super::print::{errln, outln};
use crate::evaluate::Player;
use crate::genome::Genome;

#[derive(Serialize)]
struct PlayReport<'a> {
    home: String,
    away: String,
    seed: u64,
    winner: Option<&'static str>,
    result: &'a GameResult,
}

fn load_match_config(path: &Path) -> Result<MatchConfig, String> {
    let text = crate::files::read_config_text(path)
        .map_err(|e| format!("cannot read match config {}: {e}", path.display()))?;
    MatchConfig::from_json(&text).map_err(|e| format!("{}: {e}", path.display()))
}

pub(super) fn play(a: PlayArgs) -> Result<i32, String> {
    let home = Genome::load(&a.a).map_err(|e| e.to_string())?;
    let away = Genome::load(&a.b).map_err(|e| e.to_string())?;
    let config = match &a.match_config {
        Some(p) => load_match_config(p)?,
        None => MatchConfig::default(),
    };
    if config.normalize {
        return Err("match config `normalize` = true: the paper's networks play in raw units (set it to false)".into());
    }
    let r = match &a.replay {
        None => {
            let mut player = Player::new(config).map_err(|e| e.to_string())?;
            player
                .play(&home, &away, a.seed)
                .map_err(|e| e.to_string())?
        }
        Some(path) => {
            // The same game through the same loop, recorded cycle by cycle.
            let [p, q] = config.team_sizes();
            let mut h = home.controller(p).map_err(|e| e.to_string())?;
            let mut w = away.controller(q).map_err(|e| e.to_string())?;
            let mut game = sos_soccer::Match::new(config, a.seed).map_err(|e| e.to_string())?;
            let mut recording = Recording(None);
            let result =
                sos_soccer::play_observed(&mut game, &mut h, &mut w, a.seed, &mut recording)
                    .map_err(|e| e.to_string())?;
            let mut replay = recording.0.ok_or("no game was recorded")?.finish();
            // set_meta: the labels are covered by the replay's hash.
            for (side, file) in [("home", &a.a), ("away", &a.b)] {
                replay
                    .set_meta(side, &file.display().to_string())
                    .map_err(|e| e.to_string())?;
            }
            replay.save(path).map_err(|e| e.to_string())?;
            errln!("replay: {}", path.display());
            result
        }
    };
    let winner = r.winner().map(|w| if w == 0 { "home" } else { "away" });
    if a.json {
        let report = PlayReport {
            home: a.a.display().to_string(),
            away: a.b.display().to_string(),
            seed: a.seed,
            winner,
            result: &r,
        };
        outln!(
            "{}",
            serde_json::to_string_pretty(&report).expect("a result always serializes")
        );
        return Ok(0);
    }
    outln!(
        "home {}  vs  away {}  (seed {}, {} cycles)",
        a.a.display(),
        a.b.display(),
        a.seed,
        r.cycles
    );
    outln!("score             {:>12} : {:<12}", r.score[0], r.score[1]);
    outln!(
        "fitness           {:>12} : {:<12}",
        r.fitness[0],
        r.fitness[1]
    );
    type Row = (&'static str, fn(&GuidelineCounts) -> u32);
    let rows: [Row; 7] = [
        ("coverage", |c| c.coverage),
        ("near ball", |c| c.near_ball),
        ("kicks", |c| c.kicks),
        ("counted kicks", |c| c.counted_kicks),
        ("out kicks", |c| c.out_kicks),
        ("ball to goal", |c| c.ball_towards_goal),
        ("goals", |c| c.goals),
    ];
    for (name, f) in rows {
        outln!(
            "{name:<17} {:>12} : {:<12}",
            f(&r.counts[0]),
            f(&r.counts[1])
        );
    }
    outln!(
        "winner: {}",
        match r.winner() {
            Some(0) => format!("home ({})", a.a.display()),
            Some(_) => format!("away ({})", a.b.display()),
            None => "draw (equal fitness)".into(),
        }
    );
    Ok(0)
}

/// Records a game into a replay as [`sos_soccer::play_observed`] plays it.
struct Recording(Option<sos_soccer::Recorder>);

impl sos_soccer::Observer for Recording {
    fn started(&mut self, game: &sos_soccer::Match) -> Result<(), String> {
        self.0 = Some(sos_soccer::Recorder::new(game).map_err(|e| e.to_string())?);
        Ok(())
    }
    fn stepped(&mut self, game: &sos_soccer::Match, actions: &[f32]) -> Result<(), String> {
        match &mut self.0 {
            Some(rec) => rec.record(actions, game).map_err(|e| e.to_string()),
            None => Err("a cycle before the start".into()),
        }
    }
}
