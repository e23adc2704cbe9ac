//! The checkpoint: its format, writing it (the one it replaces kept as
//! `checkpoint.prev.json`), and reading it back, falling back to the previous
//! one when it is missing or damaged.
//!
//! Since version 2 a checkpoint carries the SHA-256 of its content, so damage
//! that leaves every value valid (a changed gene digit, a changed
//! `next_generation`) is detected too. Version 1 checkpoints (older builds,
//! no checksum) are still read, with a warning on resume.

use std::cell::RefCell;
use std::io::Read;
use std::path::{Path, PathBuf};

use serde::de::{self, IgnoredAny, MapAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize};
use sha2::{Digest, Sha256};

use super::config::TrainConfig;
use super::error::{io_err, TrainError};
use super::report::err_line;
use super::report::Warnings;
use super::run_dir::{
    CHAMPION_FILE, CHECKPOINT_FILE, DAMAGED_CHECKPOINT_FILE, PREV_CHECKPOINT_FILE,
};
use crate::files::{atomic_write, bad_field, read_bounded, size, BoundedReadError};
use crate::ga::GaConfig;
use crate::genome::{max_genome_bytes, Genome};
use crate::opponents::OpponentsConfig;
use crate::strategy::{StrategyKind, StrategyState};

/// Format tag and version of `checkpoint.json`.
pub const CHECKPOINT_FORMAT: &str = "sos-evolve-checkpoint";
pub const CHECKPOINT_VERSION: u32 = 2;
/// The version older builds wrote: the same fields, no `checksum`.
const UNCHECKED_CHECKPOINT_VERSION: u32 = 1;
/// JSON bytes read before `config` and `next_generation` (which bound the
/// rest: see [`max_checkpoint_bytes`]); sos-evolve writes them first.
pub const MAX_CHECKPOINT_HEAD_BYTES: u64 = 1 << 20;

/// The saved state between generations.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Checkpoint {
    format: String,
    version: u32,
    config: TrainConfig,
    /// The generation `population` is (not yet ranked).
    next_generation: u64,
    population: Vec<serde_json::Value>,
    /// Champion of generation next_generation - 1 (with `ga.keep_best`, the
    /// kept one once a judging has kept it).
    champion: serde_json::Value,
    games_total: u64,
    round_robin_games_total: u64,
    wall_s: f64,
    /// Past champions the run's opponents are drawn from (only with `opponents.hall_of_fame`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    archive: Vec<serde_json::Value>,
    /// The search distribution of a strategy other than the GA (CMA-ES,
    /// OpenAI-ES), whole: with it `--resume` samples what the run would have.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    strategy: Option<StrategyState>,
    /// The SHA-256 of each `opponents.genomes` file as the run read it, so a
    /// resume with a changed opponent is refused (absent: none, or a checkpoint
    /// of an older build).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    opponent_files: Vec<OpponentFile>,
    /// The run's current start (`ga.restart_after`; absent: the first, not
    /// yet judged, or a checkpoint of an older build).
    #[serde(default, skip_serializing_if = "Attempt::is_first")]
    attempt: Attempt,
    /// With `ga.keep_best`, once a judging has kept `champion`: the ladder
    /// rungs its opponents had then.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    kept_rungs: Option<u64>,
    /// `sha256:` and the hex SHA-256 of [`content_bytes`] (version 2; written last).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    checksum: Option<String>,
}

/// The checkpoint's content as the checksum covers it: the document without
/// `checksum`, in serde_json's own layout of a parsed value. Reading a file
/// back gives the same bytes whatever its whitespace (numbers round-trip
/// exactly: the workspace enables `float_roundtrip`), and any changed value
/// gives others.
fn content_bytes(document: &serde_json::Value) -> Vec<u8> {
    let mut content = document.clone();
    if let Some(map) = content.as_object_mut() {
        map.remove("checksum");
    }
    serde_json::to_vec(&content).expect("a JSON value always serializes")
}

/// The `checksum` a checkpoint with this content carries.
pub(super) fn checksum_of(document: &serde_json::Value) -> String {
    format!("sha256:{:x}", Sha256::digest(content_bytes(document)))
}

/// An `opponents.genomes` file as a run read it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct OpponentFile {
    /// The path as the config names it.
    pub(crate) path: String,
    /// `sha256:` and the hex SHA-256 of the genome as read (its canonical
    /// JSON: a changed gene, shape or provenance changes it, new whitespace not).
    pub(crate) sha256: String,
}

impl OpponentFile {
    pub(crate) fn of(path: &Path, genome: &Genome) -> Self {
        Self {
            path: path.display().to_string(),
            sha256: format!("sha256:{:x}", Sha256::digest(genome.to_json().as_bytes())),
        }
    }
}

/// A run's current start, for `ga.restart_after`: the generation it began at,
/// whether one of its islands has beaten every opponent at a judging since,
/// and how many starts came before it; the rungs of `opponents.ladder`
/// climbed so far, and the curriculum's stage (scenarios done with).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Attempt {
    pub(crate) start: u64,
    pub(crate) found: bool,
    pub(crate) restarts: u64,
    #[serde(default, skip_serializing_if = "is_zero")]
    pub(crate) rungs: u64,
    /// Scenarios of `curriculum.scenarios` passed: the stage played (all of
    /// them passed: the run's own game).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub(crate) stage: u64,
    /// The generation of the last stage change (`curriculum.patience`): the
    /// stage began then, or at `start` if that is later (after a restart).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub(crate) stage_start: u64,
}

fn is_zero(n: &u64) -> bool {
    *n == 0
}

impl Attempt {
    fn is_first(&self) -> bool {
        *self == Self::default()
    }

    /// The start after a judging of generation `g` whose island bests scored
    /// `weakest` against their weakest matchups: found once one reaches
    /// `ga.restart_margin`; restarted (a start at `g + 1`) when none has by
    /// `ga.restart_after` generations into it, or from half that when none
    /// reaches `ga.restart_early_margin` at this judging. Decided on the last
    /// generation too, so that a run resumed with more generations is the run
    /// started with them. A start that is not restarted climbs a rung of a
    /// ladder of `ladder` bots when one reaches `opponents.ladder_margin`.
    pub(crate) fn judged(
        self,
        weakest: &[f64],
        g: u64,
        ga: &GaConfig,
        opponents: &OpponentsConfig,
    ) -> Self {
        let found = self.found || weakest.iter().any(|&s| s >= ga.restart_margin);
        let age = (g + 1).saturating_sub(self.start);
        let behind = ga.restart_early_margin.is_some_and(|early| {
            age.saturating_mul(2) >= ga.restart_after && weakest.iter().all(|&s| s < early)
        });
        if ga.restart_after > 0 && !found && (age >= ga.restart_after || behind) {
            return Self {
                start: g + 1,
                found: false,
                restarts: self.restarts.saturating_add(1),
                // A fresh population starts at the foot of the ladder, and
                // of the curriculum.
                rungs: 0,
                stage: 0,
                // The first stage begins with the start.
                stage_start: 0,
            };
        }
        let climbs = (self.rungs as usize) < opponents.ladder.len()
            && weakest.iter().any(|&s| s >= opponents.ladder_margin);
        Self {
            found,
            rungs: self.rungs + u64::from(climbs),
            ..self
        }
    }
}

/// What a run carries from one generation to the next (and a checkpoint saves).
pub(crate) struct RunState {
    pub(crate) next_generation: u64,
    pub(crate) population: Vec<Genome>,
    pub(crate) champion: Genome,
    pub(crate) games_total: u64,
    pub(crate) round_robin_games_total: u64,
    /// Wall time of the run's earlier sessions.
    pub(crate) wall_before: f64,
    /// Past champions for the hall-of-fame opponents.
    pub(crate) archive: Vec<Genome>,
    /// The strategy's distribution (None for the GA, whose state is its population).
    pub(crate) strategy: Option<StrategyState>,
    /// The opponent genome files the run plays, as it first read them.
    pub(crate) opponent_files: Vec<OpponentFile>,
    pub(crate) attempt: Attempt,
    /// With `ga.keep_best`: `champion` is the kept one, judged against this
    /// many ladder rungs when it was kept (None before the first judging).
    pub(crate) kept_rungs: Option<u64>,
}

/// Whether a judging's best island's best (`challenger`, judged against
/// `rungs` ladder rungs) replaces the kept champion: `kept` is the rungs it
/// was kept against and its score in the same judging's games. The first
/// judging always keeps; after a restart (fewer rungs) the kept one stays
/// until a start has climbed as far.
pub(crate) fn replaces_kept(kept: Option<(u64, f64)>, rungs: u64, challenger: f64) -> bool {
    match kept {
        None => true,
        Some((kept_rungs, kept_score)) => rungs >= kept_rungs && challenger > kept_score,
    }
}

/// Writes the checkpoint of `state` (keeping the one it replaces as
/// `checkpoint.prev.json`) and, once a generation is ranked, the champion.
pub(crate) fn write_checkpoint(
    config: &TrainConfig,
    state: &RunState,
    wall_s: f64,
) -> Result<(), TrainError> {
    // A checkpoint is read back only within these bounds: one outside them
    // (a diverged strategy) is never written, the last one stays.
    if let Some(why) = state
        .strategy
        .as_ref()
        .and_then(|s| s.problem(config.strategy, config.shape().genes()))
    {
        return Err(TrainError::Checkpoint {
            path: config.out_dir.join(CHECKPOINT_FILE),
            message: format!(
                "not written: its `strategy` state {why} (the checkpoint before it is kept)"
            ),
        });
    }
    let cp = Checkpoint {
        format: CHECKPOINT_FORMAT.into(),
        version: CHECKPOINT_VERSION,
        config: config.clone(),
        next_generation: state.next_generation,
        population: state.population.iter().map(Genome::to_value).collect(),
        champion: state.champion.to_value(),
        games_total: state.games_total,
        round_robin_games_total: state.round_robin_games_total,
        wall_s,
        archive: state.archive.iter().map(Genome::to_value).collect(),
        strategy: state.strategy.clone(),
        opponent_files: state.opponent_files.clone(),
        attempt: state.attempt,
        kept_rungs: state.kept_rungs,
        checksum: None,
    };
    // The checksum covers the document as it will be read back: parsed from
    // its text (f32 fields are written in their short form, which
    // `serde_json::to_value` would widen to f64 digits).
    let unsealed = serde_json::to_string(&cp).expect("a checkpoint always serializes");
    let checksum =
        checksum_of(&serde_json::from_str(&unsealed).expect("a written checkpoint parses back"));
    let cp = Checkpoint {
        checksum: Some(checksum),
        ..cp
    };
    let path = config.out_dir.join(CHECKPOINT_FILE);
    let text = serde_json::to_string(&cp).expect("a checkpoint always serializes");
    // Keep the one it replaces: resume falls back to it if this one is ever
    // damaged. Only a checkpoint that reads back whole may replace the
    // previous one; a damaged one (changed on disk since it was written) is
    // moved aside and the previous one stays.
    let prev = config.out_dir.join(PREV_CHECKPOINT_FILE);
    match read_checkpoint_bytes(&path).and_then(|old| parse_checkpoint(&old, &path).map(|_| old)) {
        Ok(old) => atomic_write(&prev, &old).map_err(io_err(&prev))?,
        Err(_) if !path.exists() => {}
        Err(why) => {
            let damaged = config.out_dir.join(DAMAGED_CHECKPOINT_FILE);
            std::fs::rename(&path, &damaged).map_err(io_err(&damaged))?;
            err_line(format_args!(
                "warning: {why}\nit was damaged since it was written: kept as {}; {} is not replaced by it",
                damaged.display(),
                prev.display()
            ));
        }
    }
    atomic_write(&path, text.as_bytes()).map_err(io_err(&path))?;
    // Before generation 0 is ranked there is no champion yet. A finished
    // run's playoff record says champion.json is the playoff's: kept.
    let playoff_chose = config.playoff_games > 0
        && state.next_generation >= config.generations
        && config.out_dir.join(super::run_dir::PLAYOFF_FILE).exists();
    if state.next_generation > 0 && !playoff_chose {
        state.champion.save(&config.out_dir.join(CHAMPION_FILE))?;
    }
    Ok(())
}

/// A checked checkpoint and the file it came from.
pub(crate) struct Loaded {
    pub(crate) path: PathBuf,
    /// Why `checkpoint.json` was not used, when this is `checkpoint.prev.json`.
    pub(crate) fallback: Option<TrainError>,
    /// A version 1 checkpoint: it has no checksum, so its content is unchecked.
    pub(crate) unchecked: bool,
    checkpoint: Checkpoint,
    population: Vec<Genome>,
    champion: Genome,
    archive: Vec<Genome>,
}

/// Reads a run's checkpoint, or the previous one when it is missing or damaged.
pub(crate) fn load_checkpoint(dir: &Path) -> Result<Loaded, TrainError> {
    let path = dir.join(CHECKPOINT_FILE);
    let why = match load_checkpoint_file(&path) {
        Ok(x) => return Ok(Loaded::new(path, None, x)),
        Err(e) => e,
    };
    let prev = dir.join(PREV_CHECKPOINT_FILE);
    match load_checkpoint_file(&prev) {
        Ok(x) => Ok(Loaded::new(prev, Some(why), x)),
        // Report what is wrong with the newest one.
        Err(_) => Err(why),
    }
}

impl Loaded {
    fn new(
        path: PathBuf,
        fallback: Option<TrainError>,
        (checkpoint, population, champion, archive): (Checkpoint, Vec<Genome>, Genome, Vec<Genome>),
    ) -> Self {
        Self {
            unchecked: checkpoint.version == UNCHECKED_CHECKPOINT_VERSION,
            path,
            fallback,
            checkpoint,
            population,
            champion,
            archive,
        }
    }

    /// The generation the checkpoint ranks next.
    pub(crate) fn next_generation(&self) -> u64 {
        self.checkpoint.next_generation
    }

    /// The run's config as it was saved, and the state to go on from.
    /// The config the run was started with.
    pub(crate) fn config(&self) -> &TrainConfig {
        &self.checkpoint.config
    }

    pub(crate) fn into_run(self) -> (TrainConfig, RunState) {
        let cp = self.checkpoint;
        let state = RunState {
            next_generation: cp.next_generation,
            population: self.population,
            champion: self.champion,
            games_total: cp.games_total,
            round_robin_games_total: cp.round_robin_games_total,
            wall_before: cp.wall_s,
            archive: self.archive,
            strategy: cp.strategy,
            opponent_files: cp.opponent_files,
            attempt: cp.attempt,
            kept_rungs: cp.kept_rungs,
        };
        (cp.config, state)
    }
}

/// The checkpoint `--resume` would continue from and its next generation
/// (reads and checks it all; changes nothing).
pub fn checkpoint_generation(dir: &Path) -> Result<(PathBuf, u64), TrainError> {
    load_checkpoint(dir).map(|l| (l.path.clone(), l.next_generation()))
}

/// Most JSON bytes a checkpoint of `config` at `next_generation` may hold:
/// the head, the population and the champion, and the hall-of-fame archive
/// (at most one champion a ranked generation, and only with hall-of-fame
/// opponents), each genome with generous whitespace.
pub fn max_checkpoint_bytes(config: &TrainConfig, next_generation: u64) -> u64 {
    let archive = if config.opponents.hall_of_fame > 0 {
        next_generation
    } else {
        0
    };
    let genomes = (config.population as u64 + 1).saturating_add(archive);
    MAX_CHECKPOINT_HEAD_BYTES
        .saturating_add(genomes.saturating_mul(max_genome_bytes(config.shape())))
        .saturating_add(config.settings().max_state_bytes(config.shape()))
}

/// Reads one checkpoint file: its config, the population to rank next and the counters.
fn load_checkpoint_file(
    path: &Path,
) -> Result<(Checkpoint, Vec<Genome>, Genome, Vec<Genome>), TrainError> {
    let bytes = read_checkpoint_bytes(path)?;
    parse_checkpoint(&bytes, path)
}

/// The bytes of a checkpoint file, bounded by what a checkpoint of its own
/// config can hold: a file past its first [`MAX_CHECKPOINT_HEAD_BYTES`] is read
/// only once its `config` and `next_generation` say how large it may be, so a
/// huge file is refused (memory stays proportional to the bound), never an abort.
fn read_checkpoint_bytes(path: &Path) -> Result<Vec<u8>, TrainError> {
    let cannot_read = |e: std::io::Error| TrainError::Checkpoint {
        path: path.to_path_buf(),
        message: format!("cannot read the checkpoint ({e}); is this a run directory?"),
    };
    let damaged = |message: String| TrainError::Checkpoint {
        path: path.to_path_buf(),
        message: format!("damaged checkpoint: {message}"),
    };
    let mut head = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(MAX_CHECKPOINT_HEAD_BYTES + 1).read_to_end(&mut head))
        .map_err(cannot_read)?;
    let limit = if head.len() as u64 <= MAX_CHECKPOINT_HEAD_BYTES {
        MAX_CHECKPOINT_HEAD_BYTES
    } else {
        head.truncate(MAX_CHECKPOINT_HEAD_BYTES as usize);
        let (config, next_generation) = checkpoint_head(&head).map_err(damaged)?;
        config
            .validate()
            .map_err(|e| damaged(format!("its config has {e}")))?;
        max_checkpoint_bytes(&config, next_generation)
    };
    read_bounded(path, limit).map_err(|e| match e {
        BoundedReadError::Io(e) => cannot_read(e),
        BoundedReadError::TooLarge { limit } => damaged(format!(
            "{} is more than any checkpoint of its run can hold ({} at most); is it a checkpoint?",
            std::fs::metadata(path).map_or("the file".into(), |m| size(m.len())),
            size(limit)
        )),
    })
}

/// `config` and `next_generation` from the start of a checkpoint (they come
/// first in the files sos-evolve writes).
fn checkpoint_head(head: &[u8]) -> Result<(TrainConfig, u64), String> {
    const FOUND: &str = "sos-evolve: checkpoint head found";
    struct Head<'a>(&'a RefCell<Option<(TrainConfig, u64)>>);
    impl<'de> Visitor<'de> for Head<'_> {
        type Value = ();
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a checkpoint (a JSON object)")
        }
        fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<(), A::Error> {
            let (mut config, mut next) = (None, None);
            while let Some(key) = map.next_key::<String>()? {
                match key.as_str() {
                    "config" => config = Some(map.next_value::<TrainConfig>()?),
                    "next_generation" => next = Some(map.next_value::<u64>()?),
                    _ => {
                        map.next_value::<IgnoredAny>()?;
                    }
                }
                if let (Some(c), Some(n)) = (&config, next) {
                    *self.0.borrow_mut() = Some((c.clone(), n));
                    // Stop here: the rest is bounded by what was found.
                    return Err(de::Error::custom(FOUND));
                }
            }
            Ok(())
        }
    }
    let found = RefCell::new(None);
    let result = serde_json::Deserializer::from_slice(head).deserialize_map(Head(&found));
    if let Some(head) = found.into_inner() {
        return Ok(head);
    }
    Err(match result {
        Err(e) if e.is_eof() => format!(
            "its `config` and `next_generation` are not within its first {} (sos-evolve writes them first)",
            size(MAX_CHECKPOINT_HEAD_BYTES)
        ),
        Err(e) => format!("not valid JSON: {e}"),
        Ok(()) => "no `config` or `next_generation`".into(),
    })
}

/// Parses and checks a checkpoint's bytes (`path` names it in errors).
fn parse_checkpoint(
    bytes: &[u8],
    path: &Path,
) -> Result<(Checkpoint, Vec<Genome>, Genome, Vec<Genome>), TrainError> {
    let path = path.to_path_buf();
    let value: serde_json::Value =
        serde_json::from_slice(bytes).map_err(|e| TrainError::Checkpoint {
            path: path.clone(),
            message: format!("damaged checkpoint (not valid JSON: {e})"),
        })?;
    if value.get("format").and_then(|v| v.as_str()) != Some(CHECKPOINT_FORMAT) {
        return Err(TrainError::Checkpoint {
            path,
            message: format!(
                "not a sos-evolve checkpoint (expected \"format\": \"{CHECKPOINT_FORMAT}\")"
            ),
        });
    }
    let version = value.get("version").and_then(|v| v.as_u64());
    if version != Some(CHECKPOINT_VERSION.into())
        && version != Some(UNCHECKED_CHECKPOINT_VERSION.into())
    {
        return Err(TrainError::Checkpoint {
            path,
            message: format!(
                "checkpoint version {:?}; this build reads versions \
                 {UNCHECKED_CHECKPOINT_VERSION} and {CHECKPOINT_VERSION}",
                value.get("version")
            ),
        });
    }
    let cp: Checkpoint = serde_json::from_value(value.clone()).map_err(|e| {
        let good = serde_json::to_value(Checkpoint {
            format: CHECKPOINT_FORMAT.into(),
            version: CHECKPOINT_VERSION,
            config: TrainConfig::default(),
            next_generation: 0,
            population: vec![],
            champion: serde_json::Value::Null,
            games_total: 0,
            round_robin_games_total: 0,
            wall_s: 0.0,
            archive: vec![],
            strategy: None,
            opponent_files: vec![],
            attempt: Attempt::default(),
            kept_rungs: None,
            checksum: None,
        })
        .expect("a checkpoint always serializes");
        let ok = |v: &serde_json::Value| serde_json::from_value::<Checkpoint>(v.clone()).is_ok();
        TrainError::Checkpoint {
            path: path.clone(),
            message: match bad_field(&good, &value, &ok) {
                Some(field) if field == "strategy" => {
                    match value.get("strategy").and_then(not_a_number) {
                        // serde's "invalid type: null, expected f64" says not where.
                        Some((at, found)) => format!(
                            "damaged checkpoint: field `strategy.{at}` is {found}, not a number \
                         (a non-finite value is written as null)"
                        ),
                        None => format!("damaged checkpoint: field `{field}`: {e}"),
                    }
                }
                Some(field) => format!("damaged checkpoint: field `{field}`: {e}"),
                None => format!("damaged checkpoint: {e}"),
            },
        }
    })?;
    check_checksum(&cp, &value).map_err(|message| TrainError::Checkpoint {
        path: path.clone(),
        message: format!("damaged checkpoint: {message}"),
    })?;
    cp.config.validate().map_err(|e| TrainError::Checkpoint {
        path: path.clone(),
        message: format!("damaged checkpoint: its config has {e}"),
    })?;
    // The trainer never goes past its generations (a resume that lowers
    // them is refused), so more is damage, not a finished run.
    if cp.next_generation > cp.config.generations {
        return Err(TrainError::Checkpoint {
            path: path.clone(),
            message: format!(
                "damaged checkpoint: next_generation {} is past the run's {} generations",
                cp.next_generation, cp.config.generations
            ),
        });
    }
    // A start begins at a generation already bred, and each restart is one.
    if cp.attempt.start > cp.next_generation || cp.attempt.restarts > cp.attempt.start {
        return Err(TrainError::Checkpoint {
            path: path.clone(),
            message: format!(
                "damaged checkpoint: `attempt` starts at generation {} after {} restarts, at \
                 next_generation {} (a start is at most next_generation, restarts at most its start)",
                cp.attempt.start, cp.attempt.restarts, cp.next_generation
            ),
        });
    }
    if cp.attempt.rungs as usize > cp.config.opponents.ladder.len() {
        return Err(TrainError::Checkpoint {
            path: path.clone(),
            message: format!(
                "damaged checkpoint: `attempt` has climbed {} rungs of a ladder of {}",
                cp.attempt.rungs,
                cp.config.opponents.ladder.len()
            ),
        });
    }
    if cp.attempt.stage_start > cp.next_generation {
        return Err(TrainError::Checkpoint {
            path: path.clone(),
            message: format!(
                "damaged checkpoint: `attempt` has a stage that began at generation {}, after \
                 next_generation {}",
                cp.attempt.stage_start, cp.next_generation
            ),
        });
    }
    if cp.attempt.stage as usize > cp.config.curriculum.scenarios.len() {
        return Err(TrainError::Checkpoint {
            path: path.clone(),
            message: format!(
                "damaged checkpoint: `attempt` has passed {} scenarios of a curriculum of {}",
                cp.attempt.stage,
                cp.config.curriculum.scenarios.len()
            ),
        });
    }
    // A champion is kept from the first judging of the run's own game on, and
    // only then: with a curriculum that game begins at the start (`attempt.start`)
    // once every scenario is passed, and a restart comes only after such a judging.
    let interval = cp.config.ga.recolonize_interval.max(1);
    let own_game = cp.attempt.stage as usize >= cp.config.curriculum.scenarios.len();
    let judged = cp.attempt.restarts > 0
        || (own_game && cp.next_generation >= (cp.attempt.start + 1).div_ceil(interval) * interval);
    let kept_right = match cp.kept_rungs {
        None => !(cp.config.ga.keep_best && judged),
        Some(rungs) => {
            cp.config.ga.keep_best
                && judged
                && rungs as usize <= cp.config.opponents.ladder.len()
                && (rungs <= cp.attempt.rungs || cp.attempt.restarts > 0)
        }
    };
    if !kept_right {
        return Err(TrainError::Checkpoint {
            path: path.clone(),
            message: format!(
                "damaged checkpoint: `kept_rungs` is {} at next_generation {} (with ga.keep_best \
                 it is set from the first judging of the run's own game on, at most the \
                 ladder's {} rungs, and at most the rungs climbed unless the run restarted; \
                 without it, absent)",
                cp.kept_rungs
                    .map_or_else(|| "absent".to_string(), |r| r.to_string()),
                cp.next_generation,
                cp.config.opponents.ladder.len()
            ),
        });
    }
    let shape = cp.config.shape();
    let strategy_problem = match (&cp.strategy, cp.config.strategy) {
        (None, StrategyKind::Ga) => None,
        (Some(_), StrategyKind::Ga) => {
            Some("a `strategy` state, but its config's strategy is ga".into())
        }
        (None, kind) => Some(format!(
            "no `strategy` state, but its config's strategy is {}",
            kind.as_str()
        )),
        (Some(state), kind) => state
            .problem(kind, shape.genes())
            .map(|why| format!("its `strategy` state: {why}")),
    };
    if let Some(why) = strategy_problem {
        return Err(TrainError::Checkpoint {
            path: path.clone(),
            message: format!("damaged checkpoint: {why}"),
        });
    }
    // Errors name the genome inside the file: `checkpoint.json#population[3]`.
    let inside = |what: String| PathBuf::from(format!("{}#{what}", path.display()));
    let mut population = Vec::with_capacity(cp.population.len());
    for (i, g) in cp.population.iter().enumerate() {
        let at = inside(format!("population[{i}]"));
        let genome = Genome::from_value(g.clone(), &at)?;
        if genome.shape != shape {
            // Name both sides: the genome or the config may be the damaged one.
            return Err(TrainError::Checkpoint {
                path: path.clone(),
                message: format!(
                    "damaged checkpoint: population[{i}] has the shape {}, but its config \
                     (hidden = {}) expects {shape}",
                    genome.shape, cp.config.hidden
                ),
            });
        }
        population.push(genome);
    }
    if population.len() != cp.config.population {
        return Err(TrainError::Checkpoint {
            path,
            message: format!(
                "{} genomes for a population of {}",
                population.len(),
                cp.config.population
            ),
        });
    }
    let champion = Genome::from_value(cp.champion.clone(), &inside("champion".into()))?;
    let mut archive = Vec::with_capacity(cp.archive.len());
    for (i, g) in cp.archive.iter().enumerate() {
        archive.push(Genome::from_value(
            g.clone(),
            &inside(format!("archive[{i}]")),
        )?);
    }
    Ok((cp, population, champion, archive))
}

/// The first entry of a strategy state's number lists that is not a number
/// (`adam_v[3]`, and what it is).
fn not_a_number(state: &serde_json::Value) -> Option<(String, String)> {
    state.as_object()?.iter().find_map(|(key, v)| {
        let items = v.as_array()?;
        let i = items.iter().position(|x| !x.is_number())?;
        Some((format!("{key}[{i}]"), items[i].to_string()))
    })
}

/// A version 2 checkpoint's `checksum` must be there and match its content;
/// a version 1 checkpoint has none.
fn check_checksum(cp: &Checkpoint, document: &serde_json::Value) -> Result<(), String> {
    match (cp.version, &cp.checksum) {
        (CHECKPOINT_VERSION, Some(stored)) => {
            let actual = checksum_of(document);
            if *stored == actual {
                Ok(())
            } else {
                Err(format!(
                    "its content does not match its `checksum` (stored {stored}, content \
                     {actual}): a value was changed since it was written"
                ))
            }
        }
        (CHECKPOINT_VERSION, None) => Err(format!(
            "no `checksum` (version {CHECKPOINT_VERSION} checkpoints carry one)"
        )),
        (_, Some(_)) => Err(format!(
            "a `checksum` in a version {UNCHECKED_CHECKPOINT_VERSION} checkpoint \
             (only version {CHECKPOINT_VERSION} carries one)"
        )),
        (_, None) => Ok(()),
    }
}

/// Puts the previous checkpoint back in place of a missing or damaged
/// `checkpoint.json` (kept as `checkpoint.damaged.json`), so that the next
/// checkpoint write cannot rotate a damaged file over the good one.
pub(crate) fn restore_previous_checkpoint(
    dir: &Path,
    why: &TrainError,
    generation: u64,
    warnings: &Warnings,
) -> Result<(), TrainError> {
    let path = dir.join(CHECKPOINT_FILE);
    let prev = dir.join(PREV_CHECKPOINT_FILE);
    let damaged = dir.join(DAMAGED_CHECKPOINT_FILE);
    if path.exists() {
        std::fs::rename(&path, &damaged).map_err(io_err(&damaged))?;
    }
    let bytes = std::fs::read(&prev).map_err(io_err(&prev))?;
    atomic_write(&path, &bytes).map_err(io_err(&path))?;
    warnings.warn(format!(
        "{why}\nresuming from the previous checkpoint {} (generation {generation}); {}",
        prev.display(),
        if damaged.exists() {
            format!("the damaged one is kept as {}", damaged.display())
        } else {
            "checkpoint.json was missing".to_string()
        }
    ));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn attempt(start: u64, found: bool, restarts: u64) -> Attempt {
        Attempt {
            start,
            found,
            restarts,
            rungs: 0,
            stage: 0,
            stage_start: 0,
        }
    }

    #[test]
    fn a_start_is_restarted_at_its_age_limit_or_early_when_far_behind() {
        // The restarts preset's numbers with an early margin of -0.5: judged
        // every 100 generations, so generation 199 is 200 into a start at 0.
        let ga = GaConfig {
            restart_after: 400,
            restart_margin: 1.0,
            restart_early_margin: Some(-0.5),
            ..GaConfig::default()
        };
        let none = OpponentsConfig::default();
        let first = Attempt::default();
        // 100 generations in: too young for either check.
        assert_eq!(first.judged(&[-2.0, -3.0], 99, &ga, &none), first);
        // 200 in (half of 400): every island below -0.5, restarted at 200.
        assert_eq!(
            first.judged(&[-0.6, -0.51], 199, &ga, &none),
            attempt(200, false, 1)
        );
        // One island at -0.5 is not behind; 300 in, -0.7 everywhere is.
        assert_eq!(first.judged(&[-0.9, -0.5], 199, &ga, &none), first);
        assert_eq!(
            first.judged(&[-0.7], 299, &ga, &none),
            attempt(300, false, 1)
        );
        // 400 in, above the early margin but short of 1: the age limit.
        assert_eq!(
            first.judged(&[0.99], 399, &ga, &none),
            attempt(400, false, 1)
        );
        // A start that reached 1 once is kept whatever comes after.
        let found = first.judged(&[1.0, -4.0], 199, &ga, &none);
        assert_eq!(found, attempt(0, true, 0));
        assert_eq!(found.judged(&[-4.0], 999, &ga, &none), found);
        // A later start counts from its own first generation: 1 200 + 200.
        let later = attempt(1200, false, 3);
        assert_eq!(later.judged(&[-1.0], 1299, &ga, &none), later);
        assert_eq!(
            later.judged(&[-1.0], 1399, &ga, &none),
            attempt(1400, false, 4)
        );
        // No early margin: only the age limit.
        let plain = GaConfig {
            restart_early_margin: None,
            ..ga
        };
        assert_eq!(first.judged(&[-9.0], 299, &plain, &none), first);
        assert_eq!(
            first.judged(&[-9.0], 399, &plain, &none),
            attempt(400, false, 1)
        );
    }

    #[test]
    fn a_rung_is_climbed_at_each_judging_that_beats_every_opponent_by_the_margin() {
        let ga = GaConfig {
            restart_after: 400,
            ..GaConfig::default()
        };
        let ladder = OpponentsConfig {
            ladder: vec![
                sos_soccer::BotKind::Passing,
                sos_soccer::BotKind::Positional,
            ],
            ladder_margin: 1.5,
            ..OpponentsConfig::default()
        };
        let at = |rungs, found| Attempt {
            rungs,
            ..attempt(0, found, 0)
        };
        // 1.2 finds the start (restart margin 1) but is short of the rung's 1.5.
        let one = Attempt::default().judged(&[1.2, 0.0], 99, &ga, &ladder);
        assert_eq!(one, at(0, true));
        let two = one.judged(&[-1.0, 1.5], 199, &ga, &ladder);
        assert_eq!(two, at(1, true));
        // Against the new rung too, one more; then the ladder's top holds.
        let three = two.judged(&[2.0], 299, &ga, &ladder);
        assert_eq!(three, at(2, true));
        assert_eq!(three.judged(&[9.0], 399, &ga, &ladder), three);
        // A start that climbed without being found (a rung's margin below the
        // restart's) and is restarted begins at the foot of the ladder.
        let low = OpponentsConfig {
            ladder_margin: 0.5,
            ..ladder
        };
        let climbed = Attempt::default().judged(&[0.6], 99, &ga, &low);
        assert_eq!(climbed, at(1, false));
        assert_eq!(
            climbed.judged(&[0.0], 399, &ga, &low),
            attempt(400, false, 1)
        );
        // Without restarts (restart_after 0) nothing is ever restarted.
        let plain = GaConfig::default();
        assert_eq!(
            Attempt::default().judged(&[-9.0], 999, &plain, &low),
            Attempt::default()
        );
    }
}
