//! Replay files: a whole game as (config, seed, actions) plus what it looked like.
//!
//! A replay is JSON (gzip-compressed when the file name ends in `.gz`; loading
//! detects gzip by its magic bytes, whatever the name), tagged
//! `"format": "sos-soccer-replay"` and `"version": 2`. It holds:
//! - `meta`: labels (team names, the program that wrote it),
//! - `config`, `seed`: enough to start the match again,
//! - `actions`: per cycle, the exact f32 actions given to `Match::step`
//!   (little-endian bytes in base64, so they survive the text format bit for bit),
//! - `frames`: per cycle (cycle 0 included) the positions and headings of all
//!   players and the ball, in centimetres and tenths of a degree, the score,
//!   and a 64-bit hash ([`frame_hash`]): of frame 0, the exact start state with
//!   the format, version, meta, config and seed; of every later frame, the exact
//!   state (velocities included) with the actions that led to it,
//! - `events` (kicks, goals, outs) and the final `result`.
//!
//! [`Replay::verify`] plays the actions again from (config, seed) and checks
//! every field against the re-simulation: each frame's positions, headings,
//! score and hash, every event and the whole result (score, fitness bit for
//! bit, guideline counts, cycles). The inputs (meta, config, seed, actions) are
//! covered by the hashes, so changing any one of them, even one that does not
//! change the game (`cycle_ms`, the seed of a game without noise, a label, a
//! kick out of reach), is caught; `cycles` and the frame scales are fixed by the
//! rest. A replay is a proof of what happened, not just a picture of it (it is
//! not a signature: whoever can run the simulator can write a consistent file).
//!
//! Reading never panics and never allocates without bound: a damaged, foreign
//! or oversized file (a gzip bomb) is a [`ReplayError`] that says what is wrong
//! (see [`read`] for the limits).

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};

use flate2::write::GzEncoder;
use glam::Vec2;
use serde::Serialize;
use thiserror::Error;

use crate::config::MatchConfig;
use crate::game::{Event, GameResult, Match, MatchState};
use crate::physics::{Ball, Body};
use crate::units::ACTION_SIZE;

pub mod read;

/// The format tag every replay file carries.
pub const FORMAT: &str = "sos-soccer-replay";
/// The version this build writes and reads. Version 1 files hashed the state
/// alone, so their config, seed, meta and actions could be changed unnoticed.
pub const VERSION: u32 = 2;
/// Positions are stored in centimetres, headings in tenths of a degree.
pub const POS_SCALE: f32 = 100.0;
pub const DIR_SCALE: f32 = 10.0;

/// Why a replay could not be written, read or reproduced.
#[derive(Debug, Error)]
pub enum ReplayError {
    #[error("cannot {action} replay file {path}: {source}")]
    Io {
        action: &'static str,
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("not a sos-soccer replay: {0}")]
    NotAReplay(String),
    #[error("foreign file: its format tag is {found}, a sos-soccer replay has \"{FORMAT}\"")]
    Foreign { found: String },
    #[error("replay format version {found} is not supported: this build reads version {VERSION}")]
    Version { found: String },
    #[error("damaged replay: {0}")]
    Damaged(String),
    /// The file is larger than any replay of its config can be (a gzip bomb, or junk).
    #[error("replay refused: {0}")]
    TooLarge(String),
    #[error("replay does not reproduce at cycle {cycle}: {detail}")]
    Diverged { cycle: u32, detail: String },
    #[error("cannot record: {0}")]
    Recording(String),
}

impl ReplayError {
    fn with_path(self, path: &Path) -> Self {
        let at = |m: String| format!("{}: {m}", path.display());
        match self {
            Self::NotAReplay(m) => Self::NotAReplay(at(m)),
            Self::Damaged(m) => Self::Damaged(at(m)),
            Self::TooLarge(m) => Self::TooLarge(at(m)),
            Self::Diverged { cycle, detail } => Self::Diverged {
                cycle,
                detail: format!("{detail} (in {})", path.display()),
            },
            other => other,
        }
    }
}

/// Per-cycle pictures of the game, quantized, plus the frame hashes.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Frames {
    /// Stored value = round(metres * pos_scale); always [`POS_SCALE`].
    pub pos_scale: f32,
    /// Stored value = round(degrees * dir_scale); always [`DIR_SCALE`].
    pub dir_scale: f32,
    /// Per frame: x, y, heading of each player (home first), quantized.
    pub players: Vec<Vec<i32>>,
    /// Per frame: ball x, y, quantized.
    pub ball: Vec<[i32; 2]>,
    /// Per frame: goals of home and away.
    pub score: Vec<[u32; 2]>,
    /// Per frame: [`frame_hash`], 16 lowercase hex digits.
    #[serde(with = "hex_hashes")]
    pub hashes: Vec<u64>,
}

/// One recorded game. Frame `c` is the state after `c` cycles; `actions[c]`
/// leads from frame `c` to frame `c + 1`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Replay {
    pub format: String,
    pub version: u32,
    /// Free-form labels: team names, the program that wrote it, ... Covered by
    /// the hash of frame 0: change them with [`Replay::set_meta`].
    pub meta: BTreeMap<String, String>,
    pub config: MatchConfig,
    pub seed: u64,
    /// Cycles played (actions recorded); frames hold one more.
    pub cycles: u32,
    /// Per cycle, num_players x 4 actions exactly as given to `Match::step`.
    #[serde(with = "b64_actions")]
    pub actions: Vec<Vec<f32>>,
    pub frames: Frames,
    pub events: Vec<Event>,
    pub result: GameResult,
}

/// What [`Replay::verify`] checked.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VerifyReport {
    pub cycles: u32,
    pub score: [u32; 2],
    pub events: usize,
}

/// FNV-1a, 64 bits.
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }

    fn bytes(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }

    fn bits(&mut self, bits: u32) {
        self.bytes(&bits.to_le_bytes());
    }

    fn state(&mut self, state: &MatchState) {
        self.bits(state.cycle);
        self.bits(state.score[0]);
        self.bits(state.score[1]);
        for p in &state.players {
            for v in [p.pos.x, p.pos.y, p.vel.x, p.vel.y, p.dir] {
                self.bits(v.to_bits());
            }
        }
        let b = &state.ball;
        for v in [b.pos.x, b.pos.y, b.vel.x, b.vel.y] {
            self.bits(v.to_bits());
        }
    }
}

/// FNV-1a over the bits of the whole state: equal hashes mean (in practice) equal states.
pub fn state_hash(state: &MatchState) -> u64 {
    let mut h = Fnv::new();
    h.state(state);
    h.0
}

/// What frame 0's hash covers besides the start state: the inputs that are no
/// state (format, version, meta, config and seed), as their JSON.
fn header_json(meta: &BTreeMap<String, String>, config: &MatchConfig, seed: u64) -> String {
    serde_json::to_string(&(FORMAT, VERSION, meta, config, seed))
        .expect("a replay header always serializes")
}

/// The hash stored for a frame. Frame 0: the header (see [`Replay`]) and the
/// exact start state; frame `c > 0`: the bits of `actions[c - 1]` and the exact
/// state after cycle `c`.
pub fn frame_hash(header_or_actions: FrameInput<'_>, state: &MatchState) -> u64 {
    let mut h = Fnv::new();
    match header_or_actions {
        FrameInput::Start { meta, config, seed } => {
            h.bytes(header_json(meta, config, seed).as_bytes())
        }
        FrameInput::Step(actions) => {
            for a in actions {
                h.bits(a.to_bits());
            }
        }
    }
    h.state(state);
    h.0
}

/// What a frame hash covers besides the state (see [`frame_hash`]).
#[derive(Clone, Copy, Debug)]
pub enum FrameInput<'a> {
    Start {
        meta: &'a BTreeMap<String, String>,
        config: &'a MatchConfig,
        seed: u64,
    },
    Step(&'a [f32]),
}

#[inline]
fn quantize(v: f32, scale: f32) -> i32 {
    // `as` saturates and maps NaN to 0: never a panic.
    (v * scale).round() as i32
}

/// The quantized picture of a state: players (x, y, heading each) and ball.
fn picture(state: &MatchState) -> (Vec<i32>, [i32; 2]) {
    let mut row = Vec::with_capacity(state.players.len() * 3);
    for p in &state.players {
        row.push(quantize(p.pos.x, POS_SCALE));
        row.push(quantize(p.pos.y, POS_SCALE));
        row.push(quantize(p.dir, DIR_SCALE));
    }
    let ball = [
        quantize(state.ball.pos.x, POS_SCALE),
        quantize(state.ball.pos.y, POS_SCALE),
    ];
    (row, ball)
}

impl Frames {
    fn empty() -> Self {
        Self {
            pos_scale: POS_SCALE,
            dir_scale: DIR_SCALE,
            players: Vec::new(),
            ball: Vec::new(),
            score: Vec::new(),
            hashes: Vec::new(),
        }
    }

    fn push(&mut self, state: &MatchState, hash: u64) {
        let (row, ball) = picture(state);
        self.players.push(row);
        self.ball.push(ball);
        self.score.push(state.score);
        self.hashes.push(hash);
    }

    /// How frame `c` differs from the re-simulated `state` with its `hash`, or None.
    fn mismatch(
        &self,
        c: usize,
        state: &MatchState,
        hash: u64,
        config: &MatchConfig,
    ) -> Option<String> {
        let (row, ball) = picture(state);
        if state.score != self.score[c] {
            return Some(format!(
                "score recorded {:?}, re-simulated {:?}",
                self.score[c], state.score
            ));
        }
        if ball != self.ball[c] {
            return Some(format!(
                "ball recorded at {:?}, re-simulated at {:?} (x, y in 1/{POS_SCALE} m)",
                self.ball[c], ball
            ));
        }
        let rec = &self.players[c];
        if let Some(k) = (0..rec.len()).find(|&k| rec[k] != row[k]) {
            let i = k / 3;
            return Some(format!(
                "player {} recorded at {:?}, re-simulated at {:?} (x, y in 1/{POS_SCALE} m, \
                 heading in 1/{DIR_SCALE} degree)",
                config.agent_name(i),
                &rec[i * 3..i * 3 + 3],
                &row[i * 3..i * 3 + 3],
            ));
        }
        if hash != self.hashes[c] {
            let covers = if c == 0 {
                "the format, version, meta, config or seed differ from those the game was \
                 recorded with, or the exact start state does"
            } else {
                "the actions of this cycle or the exact state (velocities) differ from the \
                 recorded ones"
            };
            return Some(format!(
                "frame hash recorded {:016x}, re-simulated {hash:016x}: positions agree to \
                 the stored precision, but {covers}",
                self.hashes[c]
            ));
        }
        None
    }
}

/// Builds a [`Replay`] while a game is played: `Recorder::new(&game)` right
/// after `reset`, `record(&actions, &game)` after each successful `step`,
/// `finish()` at the end.
///
/// ```
/// use sos_soccer::{Match, MatchConfig, Recorder, ACTION_SIZE};
/// let mut game = Match::new(MatchConfig { max_cycles: 20, ..Default::default() }, 7).unwrap();
/// let mut rec = Recorder::new(&game).unwrap();
/// let actions = vec![50.0; game.config().num_players() * ACTION_SIZE];
/// while !game.is_over() {
///     game.step(&actions).unwrap();
///     rec.record(&actions, &game).unwrap();
/// }
/// let replay = rec.finish();
/// assert_eq!(replay.verify().unwrap().cycles, 20);
/// ```
#[derive(Clone, Debug)]
pub struct Recorder {
    replay: Replay,
    /// The exact start state, for frame 0's hash when the meta changes.
    start: MatchState,
}

impl Recorder {
    /// Starts recording a game that has just been reset (cycle 0).
    pub fn new(game: &Match) -> Result<Self, ReplayError> {
        if game.cycle() != 0 {
            return Err(ReplayError::Recording(format!(
                "the match is at cycle {}: start recording right after reset(seed), at cycle 0",
                game.cycle()
            )));
        }
        let mut meta = BTreeMap::new();
        meta.insert(
            "created_by".to_string(),
            format!("sos-soccer {}", env!("CARGO_PKG_VERSION")),
        );
        let mut rec = Self {
            replay: Replay {
                format: FORMAT.to_string(),
                version: VERSION,
                meta,
                config: game.config().clone(),
                seed: game.seed(),
                cycles: 0,
                actions: Vec::new(),
                frames: Frames::empty(),
                events: Vec::new(),
                result: game.result(),
            },
            start: game.state().clone(),
        };
        rec.replay.frames.push(&rec.start, 0);
        rec.seal();
        Ok(rec)
    }

    /// Frame 0's hash for the current meta.
    fn seal(&mut self) {
        let r = &mut self.replay;
        r.frames.hashes[0] = frame_hash(
            FrameInput::Start {
                meta: &r.meta,
                config: &r.config,
                seed: r.seed,
            },
            &self.start,
        );
    }

    /// Sets a label (e.g. "home" = "chase", "away" = "gen 120 champion").
    pub fn set_meta(&mut self, key: &str, value: &str) {
        self.replay.meta.insert(key.to_string(), value.to_string());
        self.seal();
    }

    /// Records the step just played with `actions`.
    pub fn record(&mut self, actions: &[f32], game: &Match) -> Result<(), ReplayError> {
        let r = &mut self.replay;
        let expected = r.config.num_players() * ACTION_SIZE;
        if actions.len() != expected {
            return Err(ReplayError::Recording(format!(
                "actions have {} values, expected {expected}",
                actions.len()
            )));
        }
        if game.seed() != r.seed || game.config() != &r.config {
            return Err(ReplayError::Recording(
                "this is not the match the recorder started with (other seed or config): \
                 start a new Recorder after each reset"
                    .to_string(),
            ));
        }
        if game.cycle() != r.cycles + 1 {
            return Err(ReplayError::Recording(format!(
                "the match is at cycle {} but {} cycles are recorded: call record once after each step",
                game.cycle(),
                r.cycles
            )));
        }
        r.actions.push(actions.to_vec());
        let hash = frame_hash(FrameInput::Step(actions), game.state());
        r.frames.push(game.state(), hash);
        r.events.extend_from_slice(game.events());
        r.cycles += 1;
        r.result = game.result();
        Ok(())
    }

    /// Cycles recorded so far.
    pub fn cycles(&self) -> u32 {
        self.replay.cycles
    }

    /// The replay so far (a game may be cut short: its replay is still valid).
    pub fn replay(&self) -> &Replay {
        &self.replay
    }

    pub fn finish(self) -> Replay {
        self.replay
    }
}

impl Replay {
    /// Plays a whole game from (config, seed), asking `policy` for each cycle's
    /// actions (num_players x 4, home first), and records it.
    pub fn play(
        config: MatchConfig,
        seed: u64,
        mut policy: impl FnMut(&Match, &mut [f32]),
    ) -> Result<Replay, ReplayError> {
        let mut game =
            Match::new(config, seed).map_err(|e| ReplayError::Recording(e.to_string()))?;
        let mut rec = Recorder::new(&game)?;
        let mut actions = vec![0.0f32; game.config().num_players() * ACTION_SIZE];
        while !game.is_over() {
            policy(&game, &mut actions);
            game.step(&actions)
                .map_err(|e| ReplayError::Recording(format!("cycle {}: {e}", game.cycle() + 1)))?;
            rec.record(&actions, &game)?;
        }
        Ok(rec.finish())
    }

    /// Sets a label and updates frame 0's hash, which covers the labels. (Changing
    /// `meta` directly leaves a replay that no longer verifies.)
    pub fn set_meta(&mut self, key: &str, value: &str) -> Result<(), ReplayError> {
        let start = Match::new(self.config.clone(), self.seed)
            .map_err(|e| ReplayError::Damaged(format!("config: {e}")))?;
        self.meta.insert(key.to_string(), value.to_string());
        if let Some(h) = self.frames.hashes.first_mut() {
            *h = frame_hash(
                FrameInput::Start {
                    meta: &self.meta,
                    config: &self.config,
                    seed: self.seed,
                },
                start.state(),
            );
        }
        Ok(())
    }

    /// Number of frames (cycles + 1).
    pub fn num_frames(&self) -> usize {
        self.frames.players.len()
    }

    /// The state of frame `cycle` as stored (quantized positions, zero velocities),
    /// for drawing. None past the end.
    pub fn state_at(&self, cycle: usize) -> Option<MatchState> {
        let row = self.frames.players.get(cycle)?;
        let (ps, ds) = (self.frames.pos_scale, self.frames.dir_scale);
        let players = row
            .chunks_exact(3)
            .map(|p| Body {
                pos: Vec2::new(p[0] as f32 / ps, p[1] as f32 / ps),
                vel: Vec2::ZERO,
                dir: p[2] as f32 / ds,
            })
            .collect();
        let b = self.frames.ball.get(cycle)?;
        Some(MatchState {
            players,
            ball: Ball {
                pos: Vec2::new(b[0] as f32 / ps, b[1] as f32 / ps),
                vel: Vec2::ZERO,
            },
            cycle: cycle as u32,
            score: *self.frames.score.get(cycle)?,
        })
    }

    /// Plays the recorded actions again from (config, seed) and checks every
    /// field against the re-simulation: each frame (positions, headings, score
    /// and its hash, which covers the state bit for bit and the inputs), the
    /// events and the whole result.
    pub fn verify(&self) -> Result<VerifyReport, ReplayError> {
        self.check()?;
        let mut game = Match::new(self.config.clone(), self.seed)
            .map_err(|e| ReplayError::Damaged(format!("config: {e}")))?;
        let diverged = |cycle: u32, detail: String| ReplayError::Diverged { cycle, detail };
        let start = FrameInput::Start {
            meta: &self.meta,
            config: &self.config,
            seed: self.seed,
        };
        let hash = frame_hash(start, game.state());
        if let Some(d) = self.frames.mismatch(0, game.state(), hash, &self.config) {
            return Err(diverged(0, format!("the start differs: {d}")));
        }
        let mut events = Vec::with_capacity(self.events.len());
        for (c, actions) in self.actions.iter().enumerate() {
            let cycle = c as u32 + 1;
            game.step(actions)
                .map_err(|e| diverged(cycle, format!("the recorded actions were rejected: {e}")))?;
            let hash = frame_hash(FrameInput::Step(actions), game.state());
            if let Some(d) = self
                .frames
                .mismatch(c + 1, game.state(), hash, &self.config)
            {
                return Err(diverged(cycle, d));
            }
            events.extend_from_slice(game.events());
        }
        if events != self.events {
            let k = events
                .iter()
                .zip(&self.events)
                .position(|(a, b)| a != b)
                .unwrap_or(events.len().min(self.events.len()));
            return Err(diverged(
                self.cycles,
                format!(
                    "events differ from event {k}: recorded {:?}, re-simulated {:?}",
                    self.events.get(k),
                    events.get(k)
                ),
            ));
        }
        let result = game.result();
        let (rec, sim) = (&self.result, &result);
        let differs = if rec.score != sim.score {
            Some(format!(
                "score {:?}, re-simulated {:?}",
                rec.score, sim.score
            ))
        } else if rec.counts != sim.counts {
            Some(format!(
                "guideline counts {:?}, re-simulated {:?}",
                rec.counts, sim.counts
            ))
        } else if rec.fitness.map(f64::to_bits) != sim.fitness.map(f64::to_bits) {
            Some(format!(
                "fitness {:?}, re-simulated {:?}",
                rec.fitness, sim.fitness
            ))
        } else if rec.cycles != sim.cycles {
            Some(format!(
                "cycles {}, re-simulated {}",
                rec.cycles, sim.cycles
            ))
        } else {
            None
        };
        if let Some(d) = differs {
            return Err(diverged(self.cycles, format!("result: recorded {d}")));
        }
        Ok(VerifyReport {
            cycles: self.cycles,
            score: result.score,
            events: events.len(),
        })
    }

    /// Checks that the parts fit together (lengths, ranges, the fixed scales);
    /// reading runs it. [`Replay::verify`] checks the contents.
    pub fn check(&self) -> Result<(), ReplayError> {
        let bad = |m: String| Err(ReplayError::Damaged(m));
        if self.format != FORMAT {
            return Err(ReplayError::Foreign {
                found: format!("{:?}", self.format),
            });
        }
        if self.version != VERSION {
            return Err(ReplayError::Version {
                found: self.version.to_string(),
            });
        }
        self.config
            .validate()
            .map_err(|e| ReplayError::Damaged(format!("config: {e}")))?;
        let players = self.config.num_players();
        let cycles = self.cycles as usize;
        if self.cycles > self.config.max_cycles {
            return bad(format!(
                "`cycles` is {} but the config's max_cycles is {}",
                self.cycles, self.config.max_cycles
            ));
        }
        if self.actions.len() != cycles {
            return bad(format!(
                "`actions` holds {} cycles, expected {cycles} (the `cycles` field)",
                self.actions.len()
            ));
        }
        for (c, a) in self.actions.iter().enumerate() {
            if a.len() != players * ACTION_SIZE {
                return bad(format!(
                    "actions[{c}] has {} values, expected {} ({players} players x 4, by \
                     `config.players_per_team`)",
                    a.len(),
                    players * ACTION_SIZE
                ));
            }
            if let Some(k) = a.iter().position(|v| !v.is_finite()) {
                return bad(format!(
                    "actions[{c}][{k}] is {}, not a finite number",
                    a[k]
                ));
            }
        }
        let f = &self.frames;
        // The scales are part of the format: a replay with other scales could
        // hide any positions (a scale of 1e-9 rounds every position to 0).
        for (name, s, fixed) in [
            ("pos_scale", f.pos_scale, POS_SCALE),
            ("dir_scale", f.dir_scale, DIR_SCALE),
        ] {
            if s.to_bits() != fixed.to_bits() {
                return bad(format!(
                    "frames.{name} is {s}, but version {VERSION} replays store {fixed} (fixed)"
                ));
            }
        }
        for (name, len) in [
            ("players", f.players.len()),
            ("ball", f.ball.len()),
            ("score", f.score.len()),
            ("hashes", f.hashes.len()),
        ] {
            if len != cycles + 1 {
                return bad(format!(
                    "frames.{name} has {len} frames, expected {} (`cycles` + 1)",
                    cycles + 1
                ));
            }
        }
        if let Some((c, row)) = f
            .players
            .iter()
            .enumerate()
            .find(|(_, r)| r.len() != players * 3)
        {
            return bad(format!(
                "frames.players[{c}] has {} values, expected {} ({players} players x (x, y, \
                 heading), by `config.players_per_team`)",
                row.len(),
                players * 3
            ));
        }
        let mut last = 0;
        for (k, e) in self.events.iter().enumerate() {
            let (cycle, ok) = match *e {
                Event::Kick { cycle, player } => (cycle, player < players),
                Event::Goal { cycle, team } => (cycle, team < 2),
                Event::Out { cycle } => (cycle, true),
            };
            if !ok || cycle < 1 || cycle > self.cycles || cycle < last {
                return bad(format!(
                    "events[{k}] ({e:?}) does not fit a game of {players} players \
                     (`config.players_per_team`) and {cycles} cycles (`cycles`), in order"
                ));
            }
            last = cycle;
        }
        if self.result.cycles != self.cycles || Some(&self.result.score) != f.score.last() {
            return bad(format!(
                "result (cycles {}, score {:?}) does not match the frames (cycles {}, last score {:?})",
                self.result.cycles,
                self.result.score,
                self.cycles,
                f.score.last()
            ));
        }
        Ok(())
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a replay always serializes")
    }

    /// The file contents: JSON, gzip-compressed when `gzip`.
    pub fn to_bytes(&self, gzip: bool) -> Vec<u8> {
        let json = self.to_json();
        if !gzip {
            return json.into_bytes();
        }
        let mut enc = GzEncoder::new(Vec::new(), flate2::Compression::default());
        enc.write_all(json.as_bytes())
            .and_then(|_| enc.finish())
            .expect("writing to memory cannot fail")
    }

    /// Reads a replay from file contents (JSON or gzip-compressed JSON) and
    /// checks that its parts fit together (see [`read`] for the limits).
    pub fn from_bytes(bytes: &[u8]) -> Result<Replay, ReplayError> {
        read::from_reader(bytes)
    }

    /// Reads a replay from a stream (JSON or gzip-compressed JSON), bounded
    /// in size and structure by its own config (see [`read`]).
    pub fn from_reader(reader: impl std::io::Read) -> Result<Replay, ReplayError> {
        read::from_reader(reader)
    }

    /// Reads and checks a replay file.
    pub fn load(path: impl AsRef<Path>) -> Result<Replay, ReplayError> {
        let path = path.as_ref();
        let file = std::fs::File::open(path).map_err(|source| ReplayError::Io {
            action: "read",
            path: path.to_path_buf(),
            source,
        })?;
        read::from_reader(file).map_err(|e| e.with_path(path))
    }

    /// Reads a replay file and re-simulates it ([`Replay::verify`]): what a
    /// viewer should use, so that a file that does not reproduce is never shown.
    pub fn load_verified(path: impl AsRef<Path>) -> Result<(Replay, VerifyReport), ReplayError> {
        let path = path.as_ref();
        let replay = Self::load(path)?;
        let report = replay.verify().map_err(|e| e.with_path(path))?;
        Ok((replay, report))
    }

    /// Writes the replay, gzip-compressed when the name ends in `.gz`. The file
    /// is replaced atomically: on error an existing file is left as it was.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), ReplayError> {
        let path = path.as_ref();
        let gzip = path.extension().is_some_and(|e| e == "gz");
        write_atomic(path, &self.to_bytes(gzip))
    }
}

/// Writes `bytes` to a temporary file beside `path`, then renames it over `path`.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ReplayError> {
    let io = |source| ReplayError::Io {
        action: "write",
        path: path.to_path_buf(),
        source,
    };
    let name = path
        .file_name()
        .ok_or_else(|| io(std::io::Error::other("the path has no file name")))?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".{}.tmp", std::process::id()));
    let tmp = path.with_file_name(tmp_name);
    let result = std::fs::File::create(&tmp)
        .and_then(|mut f| f.write_all(bytes).and_then(|_| f.sync_all()))
        .and_then(|_| std::fs::rename(&tmp, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(io)
}

/// Actions as base64 of little-endian f32 bytes, one string per cycle.
pub(crate) mod b64_actions {
    use serde::Serializer;

    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

    pub fn encode(bytes: &[u8]) -> String {
        let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
        for chunk in bytes.chunks(3) {
            let b = [
                chunk[0],
                *chunk.get(1).unwrap_or(&0),
                *chunk.get(2).unwrap_or(&0),
            ];
            let n = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
            for k in 0..4 {
                if k <= chunk.len() {
                    out.push(ALPHABET[(n >> (18 - 6 * k) & 63) as usize] as char);
                } else {
                    out.push('=');
                }
            }
        }
        out
    }

    pub fn decode(text: &str) -> Result<Vec<u8>, String> {
        let t = text.as_bytes();
        if !t.len().is_multiple_of(4) {
            return Err(format!("{} characters, not a multiple of 4", t.len()));
        }
        let mut out = Vec::with_capacity(t.len() / 4 * 3);
        for (q, quad) in t.chunks_exact(4).enumerate() {
            let last = q + 1 == t.len() / 4;
            let pad = quad.iter().rev().take_while(|&&c| c == b'=').count();
            if pad > 2 || (pad > 0 && !last) {
                return Err("misplaced '=' padding".into());
            }
            let mut n = 0u32;
            for &c in &quad[..4 - pad] {
                let v = ALPHABET
                    .iter()
                    .position(|&a| a == c)
                    .ok_or_else(|| format!("invalid character {:?}", c as char))?;
                n = n << 6 | v as u32;
            }
            n <<= 6 * pad as u32;
            // The bits below the last byte must be 0: otherwise "TWF=" would read as "TWE=".
            if n & ((1 << (8 * pad as u32)) - 1) != 0 {
                return Err("non-canonical base64 (nonzero bits in the padding)".into());
            }
            let bytes = [(n >> 16) as u8, (n >> 8) as u8, n as u8];
            out.extend_from_slice(&bytes[..3 - pad]);
        }
        Ok(out)
    }

    pub fn serialize<S: Serializer>(actions: &[Vec<f32>], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(actions.iter().map(|a| {
            let bytes: Vec<u8> = a.iter().flat_map(|v| v.to_le_bytes()).collect();
            encode(&bytes)
        }))
    }
}

/// Hashes as 16 lowercase hex digits (JSON numbers above 2^53 would not survive JavaScript).
pub(crate) mod hex_hashes {
    use serde::Serializer;

    pub fn serialize<S: Serializer>(hashes: &[u64], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(hashes.iter().map(|h| format!("{h:016x}")))
    }

    /// Exactly 16 lowercase hex digits (the one spelling `serialize` writes).
    pub fn parse(text: &str) -> Option<u64> {
        let ok = text.len() == 16 && text.bytes().all(|b| matches!(b, b'0'..=b'9' | b'a'..=b'f'));
        if ok {
            u64::from_str_radix(text, 16).ok()
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A busy little game: everyone runs at the ball and kicks hard, so there are kicks and outs.
    fn game(cycles: u32, seed: u64) -> Replay {
        let config = MatchConfig {
            max_cycles: cycles,
            noise: true,
            players_per_team: 3,
            ..MatchConfig::default()
        };
        Replay::play(config, seed, |g, actions| {
            for (i, a) in actions.chunks_exact_mut(ACTION_SIZE).enumerate() {
                let o = &g.observations()[i * crate::OBS_SIZE..];
                a.copy_from_slice(&[100.0, o[1], 100.0, o[12] + (i as f32 * 37.0) % 90.0]);
            }
        })
        .unwrap()
    }

    impl Replay {
        fn to_bytes_of(json: &[u8]) -> Vec<u8> {
            let mut enc = GzEncoder::new(Vec::new(), flate2::Compression::default());
            enc.write_all(json).unwrap();
            enc.finish().unwrap()
        }
    }

    #[test]
    fn a_recorded_game_verifies_and_survives_the_file_round_trip() {
        let r = game(200, 3);
        assert_eq!(r.num_frames(), 201);
        assert!(r.events.iter().any(|e| matches!(e, Event::Kick { .. })));
        assert_eq!(r.verify().unwrap().cycles, 200);
        for gzip in [false, true] {
            let back = Replay::from_bytes(&r.to_bytes(gzip)).unwrap();
            assert_eq!(back, r);
            back.verify().unwrap();
        }
        assert!(r.to_bytes(true).len() * 2 < r.to_bytes(false).len());
    }

    #[test]
    fn state_at_gives_the_quantized_positions() {
        let config = MatchConfig {
            max_cycles: 30,
            ..MatchConfig::default()
        };
        let mut g = Match::new(config, 9).unwrap();
        let mut rec = Recorder::new(&g).unwrap();
        let actions = vec![60.0; g.config().num_players() * ACTION_SIZE];
        for _ in 0..10 {
            g.step(&actions).unwrap();
            rec.record(&actions, &g).unwrap();
        }
        let r = rec.finish();
        let s = r.state_at(10).unwrap();
        for (a, b) in s.players.iter().zip(&g.state().players) {
            assert!((a.pos - b.pos).abs().max_element() <= 0.005 + 1e-6);
            assert!((a.dir - b.dir).abs() <= 0.05 + 1e-4);
        }
        assert!(r.state_at(11).is_none());
    }

    #[test]
    fn an_edited_action_is_caught_at_its_cycle() {
        let mut r = game(60, 4);
        r.actions[20][0] = -100.0;
        match r.verify() {
            Err(ReplayError::Diverged { cycle, detail }) => {
                assert_eq!(cycle, 21, "{detail}");
                assert!(
                    detail.contains("home_0") || detail.contains("hash"),
                    "{detail}"
                );
            }
            other => panic!("expected a divergence, got {other:?}"),
        }
    }

    #[test]
    fn an_edited_seed_is_caught() {
        let mut r = game(40, 4);
        r.seed += 1;
        assert!(matches!(r.verify(), Err(ReplayError::Diverged { .. })));
    }

    #[test]
    fn recorder_refuses_out_of_step_use() {
        let mut g = Match::new(MatchConfig::default(), 1).unwrap();
        let actions = vec![0.0; g.config().num_players() * ACTION_SIZE];
        let mut rec = Recorder::new(&g).unwrap();
        assert!(rec.record(&actions, &g).is_err(), "nothing was stepped");
        g.step(&actions).unwrap();
        assert!(Recorder::new(&g).is_err(), "not at cycle 0");
        assert!(rec.record(&actions[1..], &g).is_err(), "wrong length");
        rec.record(&actions, &g).unwrap();
        g.reset(2);
        g.step(&actions).unwrap();
        g.step(&actions).unwrap();
        let err = rec.record(&actions, &g).unwrap_err().to_string();
        assert!(err.contains("not the match"), "{err}");
    }

    #[test]
    fn damaged_and_foreign_files_are_clear_errors() {
        let r = game(30, 5);
        let good = r.to_json();
        let gz = r.to_bytes(true);
        let cases: Vec<(Vec<u8>, &str)> = vec![
            (b"hello world".to_vec(), "not a sos-soccer replay"),
            (b"".to_vec(), "not a sos-soccer replay"),
            (b"[1, 2]".to_vec(), "not a sos-soccer replay"),
            (
                br#"{"format": "gif", "version": 1}"#.to_vec(),
                "foreign file",
            ),
            (br#"{"version": 1}"#.to_vec(), "foreign file"),
            (
                good.replace("\"version\":2", "\"version\":7").into_bytes(),
                "version 7",
            ),
            (
                good.as_bytes()[..good.len() / 2].to_vec(),
                "damaged replay: JSON",
            ),
            (gz[..gz.len() / 2].to_vec(), "damaged replay: gzip"),
            // Whole JSON inside, but the gzip checksum cut off: the gzip damage is named.
            (
                {
                    let small = Replay::to_bytes_of(b"{}");
                    small[..small.len() - 6].to_vec()
                },
                "damaged replay: gzip",
            ),
            (
                good.replace("\"cycles\":30,", "\"cycles\":29,")
                    .into_bytes(),
                "damaged replay",
            ),
            (
                good.replace("\"seed\":", "\"seeed\":").into_bytes(),
                "damaged replay",
            ),
            (
                good.replace("\"players_per_team\":3", "\"players_per_team\":0")
                    .into_bytes(),
                "config",
            ),
        ];
        for (bytes, want) in cases {
            let err = Replay::from_bytes(&bytes).unwrap_err().to_string();
            assert!(err.contains(want), "expected {want:?} in {err:?}");
        }
        let mut bad_b64 = r.clone();
        bad_b64.actions[3].pop();
        let err = Replay::from_bytes(bad_b64.to_json().as_bytes())
            .unwrap_err()
            .to_string();
        assert!(err.contains("actions[3]"), "{err}");
        let text = good.replacen("\"actions\":[\"", "\"actions\":[\"!", 1);
        let err = Replay::from_bytes(text.as_bytes()).unwrap_err().to_string();
        assert!(err.contains("actions[0]"), "{err}");
    }

    #[test]
    fn base64_round_trips_every_length() {
        for n in 0..20u8 {
            let bytes: Vec<u8> = (0..n).map(|k| k.wrapping_mul(97).wrapping_add(n)).collect();
            let text = b64_actions::encode(&bytes);
            assert_eq!(b64_actions::decode(&text).unwrap(), bytes);
        }
        assert_eq!(b64_actions::encode(b"Man"), "TWFu");
        assert_eq!(b64_actions::encode(b"Ma"), "TWE=");
        assert!(b64_actions::decode("TW=u").is_err());
    }

    #[test]
    fn save_replaces_atomically_and_load_names_the_file() {
        let dir = std::env::temp_dir().join(format!("sos-replay-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("game.json.gz");
        let r = game(20, 6);
        r.save(&path).unwrap();
        assert_eq!(Replay::load(&path).unwrap(), r);
        let missing = dir.join("nope.json");
        let err = Replay::load(&missing).unwrap_err().to_string();
        assert!(err.contains("nope.json"), "{err}");
        let junk = dir.join("junk.json");
        std::fs::write(
            &junk,
            b"{\"format\": \"sos-soccer-replay\", \"version\": 2}",
        )
        .unwrap();
        let err = Replay::load(&junk).unwrap_err().to_string();
        assert!(
            err.contains("junk.json") && err.contains("damaged"),
            "{err}"
        );
        // Saving into a missing folder fails and leaves nothing behind.
        assert!(r.save(dir.join("no/such/dir/x.json")).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
