//! Reading a replay file: streaming, bounded in size and in structure.
//!
//! A replay is parsed straight from the (decompressed) stream into its typed
//! parts, never into a whole-file buffer or a JSON tree, and every part is
//! bounded by what a replay of its own config can hold:
//! - at most [`MAX_HEADER_BYTES`] of JSON before `config` and `cycles` are
//!   known; after that at most [`max_bytes`] for its players and cycles (the
//!   largest compact file times [`WHITESPACE_FACTOR`], room for indentation);
//! - `actions`: at most `cycles` strings of players x 4 f32 each; `frames`: at
//!   most `cycles + 1` frames of players x 3 values; `events`: at most
//!   `cycles x (players + 1)` (each player kicks at most once a cycle, and one
//!   goal or out); without a config yet, the largest any config allows;
//! - any JSON string, number or word at most [`MAX_TOKEN_BYTES`] long; `meta`
//!   at most [`MAX_META_ENTRIES`] labels of [`MAX_META_BYTES`] in all.
//!
//! So a gzip bomb (a small file that inflates to gigabytes) is refused after
//! reading a little more than the largest replay its config allows, with a
//! [`ReplayError::TooLarge`] that says which limit it broke, and memory stays
//! proportional to that bound.

use std::cell::{Cell, RefCell};
use std::collections::BTreeMap;
use std::fmt;
use std::io::{self, BufRead, BufReader, Read};
use std::marker::PhantomData;

use flate2::bufread::MultiGzDecoder;
use serde::de::{self, DeserializeSeed, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::Deserialize;

use super::{b64_actions, hex_hashes, Frames, Replay, ReplayError, FORMAT, VERSION};
use crate::config::{MatchConfig, MAX_CYCLES, MAX_PLAYERS_PER_TEAM};
use crate::fitness::GuidelineCounts;
use crate::game::{Event, GameResult};
use crate::units::ACTION_SIZE;

/// JSON bytes allowed before `config` and `cycles` (which bound the rest), and
/// for everything that does not grow with the game (format, meta, config, result).
pub const MAX_HEADER_BYTES: u64 = 1 << 20;
/// Longest JSON string, number or word: no field of a replay needs more (an
/// action string of 60 players is 1 280 characters).
pub const MAX_TOKEN_BYTES: usize = 64 << 10;
/// Most labels in `meta`.
pub const MAX_META_ENTRIES: usize = 256;
/// Most bytes of all `meta` keys and values together.
pub const MAX_META_BYTES: usize = 64 << 10;
/// Room for indentation and spaces over the compact JSON this crate writes.
pub const WHITESPACE_FACTOR: u64 = 4;

/// Most compact JSON bytes one cycle can take per player: 3 frame values of at
/// most 12 characters (an i32 and a comma), 22 base64 characters of actions,
/// and one kick event of at most 50 characters.
const BYTES_PER_PLAYER_CYCLE: u64 = 3 * 12 + 22 + 50;
/// And per cycle: the brackets of the frame row and the action string (10),
/// the ball (27), the score (25), the hash (19) and a goal or out event (50).
const BYTES_PER_CYCLE: u64 = 10 + 27 + 25 + 19 + 50;

/// The most JSON bytes a replay of `players` players (both teams) and `cycles`
/// cycles may hold.
pub fn max_bytes(players: usize, cycles: u32) -> u64 {
    let per_cycle = BYTES_PER_PLAYER_CYCLE * players as u64 + BYTES_PER_CYCLE;
    MAX_HEADER_BYTES + WHITESPACE_FACTOR * per_cycle * (cycles as u64 + 1)
}

/// Reads a replay (JSON or gzip-compressed JSON) from a stream and checks that
/// its parts fit together.
pub fn from_reader(reader: impl Read) -> Result<Replay, ReplayError> {
    let mut input = BufReader::new(reader);
    let head = input
        .fill_buf()
        .map_err(|e| ReplayError::Damaged(format!("cannot read the data: {e}")))?;
    if head.starts_with(&[0x1f, 0x8b]) {
        parse(MultiGzDecoder::new(input), true)
    } else {
        parse(input, false)
    }
}

/// What the stream guard and the parser share: the current byte limit, the
/// first error that stopped the parse, and where the parser is.
struct Shared {
    limit: Cell<u64>,
    why: RefCell<String>,
    error: RefCell<Option<ReplayError>>,
    gzip: bool,
    field: Cell<&'static str>,
    index: Cell<Option<usize>>,
}

impl Shared {
    /// Keeps `e` as the reason the parse stopped; the returned serde error only unwinds it.
    fn stop<E: de::Error>(&self, e: ReplayError) -> E {
        let mut slot = self.error.borrow_mut();
        if slot.is_none() {
            *slot = Some(e);
        }
        E::custom("stopped")
    }

    fn at(&self, field: &'static str) {
        self.field.set(field);
        self.index.set(None);
    }

    /// "field `frames.players[12]`: " or "".
    fn place(&self) -> String {
        match (self.field.get(), self.index.get()) {
            ("", _) => String::new(),
            (f, None) => format!("field `{f}`: "),
            (f, Some(i)) => format!("field `{f}[{i}]`: "),
        }
    }

    /// Narrows the byte limit once the config or the cycles are known.
    fn tighten(&self, config: Option<&MatchConfig>, cycles: Option<u32>) {
        let b = Bounds::of(config, cycles);
        self.limit.set(max_bytes(b.players, b.cycles as u32));
        *self.why.borrow_mut() = match (config, cycles) {
            (Some(_), Some(c)) => format!(
                "a replay of {} players and {c} cycles holds at most that many",
                b.players
            ),
            (Some(c), None) => format!(
                "a replay of {} players and at most {} cycles (max_cycles) holds at most that many",
                b.players, c.max_cycles
            ),
            _ => format!(
                "a replay of {} cycles and at most {} players holds at most that many",
                b.cycles, b.players
            ),
        };
    }
}

/// The largest counts the parts of a replay may have, from what is known so far.
#[derive(Clone, Copy, Debug)]
struct Bounds {
    /// Players of both teams.
    players: usize,
    /// Cycles played.
    cycles: usize,
    /// Where each bound comes from, for the errors.
    players_by: &'static str,
    cycles_by: &'static str,
}

impl Bounds {
    fn of(config: Option<&MatchConfig>, cycles: Option<u32>) -> Self {
        let most = config.map_or(MAX_CYCLES, |c| c.max_cycles);
        let (cycles, cycles_by) = match cycles {
            Some(c) if c <= most => (c, "`cycles`"),
            _ if config.is_some() => (most, "`config.max_cycles`"),
            _ => (MAX_CYCLES, "the longest game"),
        };
        Self {
            players: config.map_or(2 * MAX_PLAYERS_PER_TEAM, |c| c.num_players()),
            cycles: cycles as usize,
            players_by: if config.is_some() {
                "`config.players_per_team`"
            } else {
                "the largest teams"
            },
            cycles_by,
        }
    }

    /// "50 frames (cycles + 1, by `cycles`)"-style words for an error.
    fn words(&self, what: &str, by_players: bool) -> String {
        if by_players {
            format!("{what} ({} players by {})", self.players, self.players_by)
        } else {
            format!("{what} ({} cycles by {})", self.cycles, self.cycles_by)
        }
    }
}

/// Counts the bytes read against the limit, and the length of each JSON token
/// (a light lexer: strings with their escapes, and runs of other characters).
struct Guard<'a, R> {
    inner: R,
    shared: &'a Shared,
    read: u64,
    in_string: bool,
    escape: bool,
    token: usize,
}

impl<R: Read> Guard<'_, R> {
    fn fail(&self, e: ReplayError) -> io::Error {
        let _: serde_json::Error = self.shared.stop(e);
        io::Error::other("replay limit")
    }

    fn inner_read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        loop {
            match self.inner.read(buf) {
                Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
                Err(e) => {
                    let what = if self.shared.gzip {
                        format!("gzip data: {e}")
                    } else {
                        format!("cannot read the data: {e}")
                    };
                    return Err(self.fail(ReplayError::Damaged(what)));
                }
                Ok(n) => return Ok(n),
            }
        }
    }

    fn scan(&mut self, bytes: &[u8]) -> io::Result<()> {
        for &b in bytes {
            if self.in_string {
                if self.escape {
                    self.escape = false;
                } else if b == b'\\' {
                    self.escape = true;
                } else if b == b'"' {
                    self.in_string = false;
                    self.token = 0;
                    continue;
                }
            } else if b == b'"' {
                self.in_string = true;
                self.token = 0;
                continue;
            } else if matches!(
                b,
                b'{' | b'}' | b'[' | b']' | b',' | b':' | b' ' | b'\n' | b'\r' | b'\t'
            ) {
                self.token = 0;
                continue;
            }
            self.token += 1;
            if self.token > MAX_TOKEN_BYTES {
                let what = if self.in_string {
                    "string"
                } else {
                    "number or word"
                };
                return Err(self.fail(ReplayError::TooLarge(format!(
                    "a JSON {what} of more than {MAX_TOKEN_BYTES} bytes (at byte {}): no part of \
                     a replay is that long",
                    self.read
                ))));
            }
        }
        Ok(())
    }
}

impl<R: Read> Read for Guard<'_, R> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        let limit = self.shared.limit.get();
        if self.read >= limit {
            // At the limit: fine if the data ends here.
            let mut one = [0u8; 1];
            if self.inner_read(&mut one)? == 0 {
                return Ok(0);
            }
            let what = if self.shared.gzip {
                "decompressed JSON"
            } else {
                "JSON"
            };
            return Err(self.fail(ReplayError::TooLarge(format!(
                "more than {limit} bytes of {what}: {}",
                self.shared.why.borrow()
            ))));
        }
        let room = usize::try_from(limit - self.read)
            .unwrap_or(usize::MAX)
            .min(buf.len());
        let n = self.inner_read(&mut buf[..room])?;
        self.scan(&buf[..n])?;
        self.read += n as u64;
        Ok(n)
    }
}

fn parse(reader: impl Read, gzip: bool) -> Result<Replay, ReplayError> {
    let shared = Shared {
        limit: Cell::new(MAX_HEADER_BYTES),
        why: RefCell::new(format!(
            "a replay holds at most {MAX_HEADER_BYTES} bytes before its `config` and `cycles`, \
             which bound the rest"
        )),
        error: RefCell::new(None),
        gzip,
        field: Cell::new(""),
        index: Cell::new(None),
    };
    let guard = Guard {
        inner: reader,
        shared: &shared,
        read: 0,
        in_string: false,
        escape: false,
        token: 0,
    };
    let mut text = BufReader::with_capacity(64 << 10, guard);
    if let Err(e) = first_byte(&mut text, gzip) {
        return Err(shared.error.take().unwrap_or(e));
    }
    let mut de = serde_json::Deserializer::from_reader(&mut text);
    let parsed = de
        .deserialize_map(Top { s: &shared })
        .and_then(|r| de.end().map(|()| r));
    drop(de);
    let replay = parsed.map_err(|e| {
        let stopped = shared.error.take();
        // A damaged gzip stream says so first, even where the JSON in it ended
        // early or made sense (its checksum comes after the data): read on to see.
        if gzip && !matches!(&stopped, Some(ReplayError::Damaged(m)) if m.starts_with("gzip")) {
            let mut sink = [0u8; 8192];
            while matches!(text.read(&mut sink), Ok(n) if n > 0) {}
            if let Some(ReplayError::Damaged(m)) = shared.error.take() {
                if m.starts_with("gzip") {
                    return ReplayError::Damaged(m);
                }
            }
        }
        stopped.unwrap_or_else(|| {
            use serde_json::error::Category;
            match e.classify() {
                Category::Eof if gzip => {
                    ReplayError::Damaged(format!("gzip data: the stream ends early ({e})"))
                }
                Category::Eof | Category::Syntax => ReplayError::Damaged(format!("JSON: {e}")),
                Category::Io => ReplayError::Damaged(format!("cannot read the data: {e}")),
                Category::Data => ReplayError::Damaged(format!("{}{e}", shared.place())),
            }
        })
    })?;
    replay.check()?;
    Ok(replay)
}

/// A replay is a JSON object: say what else the data is.
fn first_byte(text: &mut impl BufRead, gzip: bool) -> Result<(), ReplayError> {
    loop {
        let buf = match text.fill_buf() {
            Ok(b) => b,
            Err(e) => return Err(ReplayError::Damaged(format!("cannot read the data: {e}"))),
        };
        let Some(&b) = buf.first() else {
            return Err(if gzip {
                ReplayError::Damaged("gzip data: it holds nothing".into())
            } else {
                ReplayError::NotAReplay("the file is empty".into())
            });
        };
        if b.is_ascii_whitespace() {
            text.consume(1);
            continue;
        }
        return match b {
            b'{' => Ok(()),
            b'[' | b'"' | b'-' | b'0'..=b'9' | b't' | b'f' | b'n' => {
                Err(ReplayError::NotAReplay("the JSON is not an object".into()))
            }
            _ => Err(ReplayError::NotAReplay(format!(
                "neither gzip nor JSON (it starts with byte 0x{b:02x}); a replay is written by \
                 Replay::save or sos_soccer_env's replay recorder"
            ))),
        };
    }
}

const FIELDS: &[&str] = &[
    "format", "version", "meta", "config", "seed", "cycles", "actions", "frames", "events",
    "result",
];

/// The whole replay object, in any key order.
struct Top<'a> {
    s: &'a Shared,
}

/// Stores a field once; a second one is an error.
fn once<T, E: de::Error>(slot: &mut Option<T>, value: T, name: &'static str) -> Result<(), E> {
    if slot.is_some() {
        return Err(E::duplicate_field(name));
    }
    *slot = Some(value);
    Ok(())
}

impl<'de> Visitor<'de> for Top<'_> {
    type Value = Replay;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a sos-soccer replay object")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Replay, A::Error> {
        let s = self.s;
        let mut format = None;
        let mut version: Option<Tag> = None;
        let mut meta = None;
        let mut config: Option<MatchConfig> = None;
        let mut seed = None;
        let mut cycles: Option<u32> = None;
        let mut actions = None;
        let mut frames = None;
        let mut events = None;
        let mut result = None;
        let check_version = |v: &Tag| match v {
            Tag::Number(n) if *n == VERSION as u64 => Ok(()),
            other => Err(ReplayError::Version {
                found: other.to_string(),
            }),
        };
        while let Some(key) = map.next_key::<String>()? {
            let Some(&name) = FIELDS.iter().find(|f| **f == key) else {
                if format.is_none() {
                    // Not even our tag first: some other JSON file.
                    return Err(s.stop(ReplayError::Foreign {
                        found: "missing".into(),
                    }));
                }
                return Err(de::Error::unknown_field(&key, FIELDS));
            };
            s.at(name);
            match name {
                "format" => {
                    let tag = map.next_value_seed(TagSeed(s))?;
                    if tag != Tag::Text(FORMAT.to_string()) {
                        return Err(s.stop(ReplayError::Foreign {
                            found: tag.to_string(),
                        }));
                    }
                    once(&mut format, FORMAT.to_string(), name)?;
                    if let Some(v) = &version {
                        check_version(v).map_err(|e| s.stop(e))?;
                    }
                }
                "version" => {
                    let tag = map.next_value_seed(TagSeed(s))?;
                    if format.is_some() {
                        check_version(&tag).map_err(|e| s.stop(e))?;
                    }
                    once(&mut version, tag, name)?;
                }
                "meta" => {
                    let m = map.next_value_seed(MetaSeed(s))?;
                    once(&mut meta, m, name)?;
                }
                "config" => {
                    let c: MatchConfig = map.next_value()?;
                    c.validate()
                        .map_err(|e| s.stop(ReplayError::Damaged(format!("config: {e}"))))?;
                    once(&mut config, c, name)?;
                    s.tighten(config.as_ref(), cycles);
                }
                "seed" => {
                    let v: u64 = map.next_value()?;
                    once(&mut seed, v, name)?;
                }
                "cycles" => {
                    let v: u32 = map.next_value()?;
                    if v > MAX_CYCLES {
                        return Err(s.stop(ReplayError::Damaged(format!(
                            "cycles is {v}, but no game is longer than {MAX_CYCLES} cycles"
                        ))));
                    }
                    once(&mut cycles, v, name)?;
                    s.tighten(config.as_ref(), cycles);
                }
                "actions" => {
                    let b = Bounds::of(config.as_ref(), cycles);
                    let chars = 4 * (b.players * ACTION_SIZE * 4).div_ceil(3);
                    let seed = SeqOf {
                        s,
                        what: b.words("cycles of actions", false),
                        max: b.cycles,
                        track: true,
                        elem: ActionSeed { chars },
                    };
                    let v = map.next_value_seed(seed)?;
                    once(&mut actions, v, name)?;
                }
                "frames" => {
                    let b = Bounds::of(config.as_ref(), cycles);
                    let v = map.next_value_seed(FramesSeed { s, b })?;
                    once(&mut frames, v, name)?;
                }
                "events" => {
                    let b = Bounds::of(config.as_ref(), cycles);
                    let seed = SeqOf {
                        s,
                        what: format!(
                            "events: one kick per player and one goal or out a cycle, for {} \
                             players (by {}) and {} cycles (by {})",
                            b.players, b.players_by, b.cycles, b.cycles_by
                        ),
                        max: b.cycles.saturating_mul(b.players + 1),
                        track: true,
                        elem: EventSeed,
                    };
                    let v = map.next_value_seed(seed)?;
                    once(&mut events, v, name)?;
                }
                _ => {
                    let r: ResultFile = map.next_value()?;
                    once(&mut result, r.into(), name)?;
                }
            }
        }
        s.at("");
        if format.is_none() {
            return Err(s.stop(ReplayError::Foreign {
                found: "missing".into(),
            }));
        }
        if version.is_none() {
            return Err(s.stop(ReplayError::Damaged(
                "the `version` field is missing".into(),
            )));
        }
        let missing = de::Error::missing_field;
        Ok(Replay {
            format: FORMAT.to_string(),
            version: VERSION,
            meta: meta.unwrap_or_default(),
            config: config.ok_or_else(|| missing("config"))?,
            seed: seed.ok_or_else(|| missing("seed"))?,
            cycles: cycles.ok_or_else(|| missing("cycles"))?,
            actions: actions.ok_or_else(|| missing("actions"))?,
            frames: frames.ok_or_else(|| missing("frames"))?,
            events: events.ok_or_else(|| missing("events"))?,
            result: result.ok_or_else(|| missing("result"))?,
        })
    }
}

/// The value of `format` or `version`: anything else than a string or a number
/// is a foreign file, read no further.
#[derive(Clone, Debug, PartialEq)]
enum Tag {
    Text(String),
    Number(u64),
    Other(String),
}

impl fmt::Display for Tag {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match self {
            Tag::Text(t) => write!(f, "{t:?}"),
            Tag::Number(n) => write!(f, "{n}"),
            Tag::Other(o) => f.write_str(o),
        }
    }
}

struct TagSeed<'a>(&'a Shared);

impl<'de> DeserializeSeed<'de> for TagSeed<'_> {
    type Value = Tag;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Tag, D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for TagSeed<'_> {
    type Value = Tag;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a string or a number")
    }
    fn visit_str<E: de::Error>(self, v: &str) -> Result<Tag, E> {
        Ok(Tag::Text(v.to_string()))
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Tag, E> {
        Ok(Tag::Number(v))
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<Tag, E> {
        Ok(Tag::Other(v.to_string()))
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Tag, E> {
        Ok(Tag::Other(v.to_string()))
    }
    fn visit_bool<E: de::Error>(self, v: bool) -> Result<Tag, E> {
        Ok(Tag::Other(v.to_string()))
    }
    fn visit_unit<E: de::Error>(self) -> Result<Tag, E> {
        Ok(Tag::Other("null".into()))
    }
    fn visit_seq<A: SeqAccess<'de>>(self, _: A) -> Result<Tag, A::Error> {
        Err(self.0.stop(ReplayError::Foreign {
            found: "an array".into(),
        }))
    }
    fn visit_map<A: MapAccess<'de>>(self, _: A) -> Result<Tag, A::Error> {
        Err(self.0.stop(ReplayError::Foreign {
            found: "an object".into(),
        }))
    }
}

/// `meta`: string labels, bounded in number and size, no key twice.
struct MetaSeed<'a>(&'a Shared);

impl<'de> DeserializeSeed<'de> for MetaSeed<'_> {
    type Value = BTreeMap<String, String>;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_map(self)
    }
}

impl<'de> Visitor<'de> for MetaSeed<'_> {
    type Value = BTreeMap<String, String>;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("an object of string labels")
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
        let mut out = BTreeMap::new();
        let mut bytes = 0usize;
        while let Some(key) = map.next_key::<String>()? {
            let value: String = map.next_value()?;
            bytes += key.len() + value.len();
            if out.len() == MAX_META_ENTRIES || bytes > MAX_META_BYTES {
                return Err(self.0.stop(ReplayError::TooLarge(format!(
                    "`meta` holds more than {MAX_META_ENTRIES} labels or {MAX_META_BYTES} bytes"
                ))));
            }
            if out.insert(key.clone(), value).is_some() {
                return Err(de::Error::custom(format!(
                    "the label {key:?} appears twice"
                )));
            }
        }
        Ok(out)
    }
}

/// A JSON array of at most `max` elements, each read with `elem`.
#[derive(Clone)]
struct SeqOf<'a, S> {
    s: &'a Shared,
    /// What the elements are and where the bound comes from, for the error.
    what: String,
    max: usize,
    /// Whether errors name the element's index (the outermost array of a field).
    track: bool,
    elem: S,
}

impl<'de, S: DeserializeSeed<'de> + Clone> DeserializeSeed<'de> for SeqOf<'_, S> {
    type Value = Vec<S::Value>;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_seq(self)
    }
}

impl<'de, S: DeserializeSeed<'de> + Clone> Visitor<'de> for SeqOf<'_, S> {
    type Value = Vec<S::Value>;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "an array of at most {} {}", self.max, self.what)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
        let mut out = Vec::new();
        loop {
            if self.track {
                self.s.index.set(Some(out.len()));
            }
            let Some(x) = seq.next_element_seed(self.elem.clone())? else {
                break;
            };
            if out.len() == self.max {
                let field = self.s.field.get();
                return Err(self.s.stop(ReplayError::Damaged(format!(
                    "`{field}` holds more than {} {}",
                    self.max, self.what
                ))));
            }
            out.push(x);
        }
        if self.track {
            self.s.index.set(None);
        }
        Ok(out)
    }
}

/// One element read with its own `Deserialize`.
struct Plain<T>(PhantomData<T>);

impl<T> Clone for Plain<T> {
    fn clone(&self) -> Self {
        Plain(PhantomData)
    }
}

impl<'de, T: Deserialize<'de>> DeserializeSeed<'de> for Plain<T> {
    type Value = T;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<T, D::Error> {
        T::deserialize(d)
    }
}

/// One cycle's actions: base64 of little-endian f32, at most `chars` characters.
#[derive(Clone)]
struct ActionSeed {
    chars: usize,
}

impl<'de> DeserializeSeed<'de> for ActionSeed {
    type Value = Vec<f32>;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Vec<f32>, D::Error> {
        d.deserialize_str(self)
    }
}

impl<'de> Visitor<'de> for ActionSeed {
    type Value = Vec<f32>;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a base64 string of f32 actions")
    }
    fn visit_str<E: de::Error>(self, v: &str) -> Result<Vec<f32>, E> {
        if v.len() > self.chars {
            return Err(E::custom(format!(
                "{} base64 characters, more than the {} of one cycle's actions",
                v.len(),
                self.chars
            )));
        }
        let bytes = b64_actions::decode(v).map_err(E::custom)?;
        if !bytes.len().is_multiple_of(4) {
            return Err(E::custom(format!(
                "{} bytes, not whole f32 values",
                bytes.len()
            )));
        }
        Ok(bytes
            .chunks_exact(4)
            .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .collect())
    }
}

/// A frame hash: exactly 16 lowercase hex digits.
#[derive(Clone)]
struct HashSeed;

impl<'de> DeserializeSeed<'de> for HashSeed {
    type Value = u64;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<u64, D::Error> {
        d.deserialize_str(self)
    }
}

impl<'de> Visitor<'de> for HashSeed {
    type Value = u64;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("16 lowercase hex digits")
    }
    fn visit_str<E: de::Error>(self, v: &str) -> Result<u64, E> {
        hex_hashes::parse(v).ok_or_else(|| {
            E::custom(format!(
                "{:?} is not 16 lowercase hex digits",
                v.chars().take(40).collect::<String>()
            ))
        })
    }
}

/// `frames`, its arrays bounded by the players and cycles.
struct FramesSeed<'a> {
    s: &'a Shared,
    b: Bounds,
}

impl<'de> DeserializeSeed<'de> for FramesSeed<'_> {
    type Value = Frames;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Frames, D::Error> {
        d.deserialize_map(self)
    }
}

const FRAME_FIELDS: &[&str] = &[
    "pos_scale",
    "dir_scale",
    "players",
    "ball",
    "score",
    "hashes",
];

impl<'de> Visitor<'de> for FramesSeed<'_> {
    type Value = Frames;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("the frames object")
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Frames, A::Error> {
        let (s, frames) = (self.s, self.b.cycles + 1);
        let mut pos_scale = None;
        let mut dir_scale = None;
        let mut players = None;
        let mut ball = None;
        let mut score = None;
        let mut hashes = None;
        while let Some(key) = map.next_key::<String>()? {
            let Some(&name) = FRAME_FIELDS.iter().find(|f| **f == key) else {
                return Err(de::Error::unknown_field(&key, FRAME_FIELDS));
            };
            let seq = |field: &'static str| {
                s.at(field);
                (s, frames)
            };
            match name {
                "pos_scale" => {
                    s.at("frames.pos_scale");
                    once(&mut pos_scale, map.next_value::<f32>()?, name)?
                }
                "dir_scale" => {
                    s.at("frames.dir_scale");
                    once(&mut dir_scale, map.next_value::<f32>()?, name)?
                }
                "players" => {
                    let (s, max) = seq("frames.players");
                    let row = SeqOf {
                        s,
                        what: self.b.words("values: x, y, heading of each player", true),
                        max: 3 * self.b.players,
                        track: false,
                        elem: Plain::<i32>(PhantomData),
                    };
                    let v = map.next_value_seed(SeqOf {
                        s,
                        what: self.b.words("frames: cycles + 1", false),
                        max,
                        track: true,
                        elem: row,
                    })?;
                    once(&mut players, v, name)?
                }
                "ball" => {
                    let (s, max) = seq("frames.ball");
                    let v = map.next_value_seed(SeqOf {
                        s,
                        what: self.b.words("frames: cycles + 1", false),
                        max,
                        track: true,
                        elem: Plain::<[i32; 2]>(PhantomData),
                    })?;
                    once(&mut ball, v, name)?
                }
                "score" => {
                    let (s, max) = seq("frames.score");
                    let v = map.next_value_seed(SeqOf {
                        s,
                        what: self.b.words("frames: cycles + 1", false),
                        max,
                        track: true,
                        elem: Plain::<[u32; 2]>(PhantomData),
                    })?;
                    once(&mut score, v, name)?
                }
                _ => {
                    let (s, max) = seq("frames.hashes");
                    let v = map.next_value_seed(SeqOf {
                        s,
                        what: self.b.words("frames: cycles + 1", false),
                        max,
                        track: true,
                        elem: HashSeed,
                    })?;
                    once(&mut hashes, v, name)?
                }
            }
        }
        s.at("frames");
        let missing = de::Error::missing_field;
        Ok(Frames {
            pos_scale: pos_scale.ok_or_else(|| missing("pos_scale"))?,
            dir_scale: dir_scale.ok_or_else(|| missing("dir_scale"))?,
            players: players.ok_or_else(|| missing("players"))?,
            ball: ball.ok_or_else(|| missing("ball"))?,
            score: score.ok_or_else(|| missing("score"))?,
            hashes: hashes.ok_or_else(|| missing("hashes"))?,
        })
    }
}

/// One event, `{"kind": "kick", "cycle": 3, "player": 5}`, read without buffering.
#[derive(Clone)]
struct EventSeed;

impl<'de> DeserializeSeed<'de> for EventSeed {
    type Value = Event;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Event, D::Error> {
        d.deserialize_map(self)
    }
}

impl<'de> Visitor<'de> for EventSeed {
    type Value = Event;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("an event object (kind kick, goal or out)")
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Event, A::Error> {
        const KEYS: &[&str] = &["kind", "cycle", "player", "team"];
        let mut kind: Option<String> = None;
        let mut cycle: Option<u32> = None;
        let mut player: Option<usize> = None;
        let mut team: Option<usize> = None;
        while let Some(key) = map.next_key::<String>()? {
            match key.as_str() {
                "kind" => once(&mut kind, map.next_value()?, "kind")?,
                "cycle" => once(&mut cycle, map.next_value()?, "cycle")?,
                "player" => once(&mut player, map.next_value()?, "player")?,
                "team" => once(&mut team, map.next_value()?, "team")?,
                other => return Err(de::Error::unknown_field(other, KEYS)),
            }
        }
        let cycle = cycle.ok_or_else(|| de::Error::missing_field("cycle"))?;
        let extra = |name: &'static str| de::Error::unknown_field(name, KEYS);
        match kind.as_deref() {
            Some("kick") if team.is_none() => Ok(Event::Kick {
                cycle,
                player: player.ok_or_else(|| de::Error::missing_field("player"))?,
            }),
            Some("goal") if player.is_none() => Ok(Event::Goal {
                cycle,
                team: team.ok_or_else(|| de::Error::missing_field("team"))?,
            }),
            Some("out") if player.is_none() && team.is_none() => Ok(Event::Out { cycle }),
            Some("kick") => Err(extra("team")),
            Some("goal") | Some("out") => {
                Err(extra(if player.is_some() { "player" } else { "team" }))
            }
            Some(other) => Err(de::Error::unknown_variant(other, &["kick", "goal", "out"])),
            None => Err(de::Error::missing_field("kind")),
        }
    }
}

/// `result` as written, every key required and no other.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ResultFile {
    score: [u32; 2],
    fitness: [f64; 2],
    counts: [CountsFile; 2],
    cycles: u32,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CountsFile {
    coverage: u32,
    near_ball: u32,
    kicks: u32,
    counted_kicks: u32,
    counted_out_kicks: u32,
    out_kicks: u32,
    ball_towards_goal: u32,
    goals: u32,
}

impl From<CountsFile> for GuidelineCounts {
    fn from(c: CountsFile) -> Self {
        GuidelineCounts {
            coverage: c.coverage,
            near_ball: c.near_ball,
            kicks: c.kicks,
            counted_kicks: c.counted_kicks,
            counted_out_kicks: c.counted_out_kicks,
            out_kicks: c.out_kicks,
            ball_towards_goal: c.ball_towards_goal,
            goals: c.goals,
        }
    }
}

impl From<ResultFile> for GameResult {
    fn from(r: ResultFile) -> Self {
        let [a, b] = r.counts;
        GameResult {
            score: r.score,
            fitness: r.fitness,
            counts: [a.into(), b.into()],
            cycles: r.cycles,
        }
    }
}
