//! Mutations of valid files for the fuzz tests (proptest strategies), shared
//! by `rust/core/tests/fuzz_files.rs` and `evolve/tests/fuzz_files.rs`:
//! byte-level damage (bit flips, truncation, inserted, deleted, overwritten
//! and duplicated bytes, nasty tokens) and JSON-level damage (random values
//! in fields: wrong types, huge numbers, "NaN" strings, deep nesting, huge
//! arrays; removed and unknown keys), and for TOML random literals in values.
//!
//! cargo-fuzz needs a nightly compiler; these run on stable in `cargo test`.
//! `SOS_FUZZ_CASES` sets the cases per property (default: each test's own).

#![allow(dead_code)]

use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::{Config, TestRunner};
use serde_json::Value;

/// Cases per property: `SOS_FUZZ_CASES`, or `default`.
pub fn cases(default: u32) -> u32 {
    std::env::var("SOS_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

/// A runner with a fixed seed per property (reproducible), no persistence files.
pub fn runner(default_cases: u32, seed: u64) -> TestRunner {
    let config = Config {
        cases: cases(default_cases),
        failure_persistence: None,
        max_shrink_iters: 2000,
        ..Config::default()
    };
    let mut bytes = [0u8; 32];
    bytes[..8].copy_from_slice(&seed.to_le_bytes());
    let seed_from_env = std::env::var("SOS_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse::<u64>().ok());
    if let Some(s) = seed_from_env {
        bytes[8..16].copy_from_slice(&s.to_le_bytes());
    }
    TestRunner::new_with_rng(
        config,
        proptest::test_runner::TestRng::from_seed(
            proptest::test_runner::RngAlgorithm::ChaCha,
            &bytes,
        ),
    )
}

/// Text that parsers find hard.
pub const TOKENS: &[&str] = &[
    "NaN",
    "\"NaN\"",
    "nan",
    "inf",
    "-inf",
    "Infinity",
    "1e999",
    "-1e999",
    "1e-400",
    "18446744073709551616",
    "-9223372036854775809",
    "340282366920938463463374607431768211456",
    "-0",
    "0x1f",
    "01",
    "null",
    "true",
    "\"",
    "\\",
    "\\u0000",
    "\\ud800",
    "{",
    "}",
    "[",
    "]",
    ",",
    ":",
    "=",
    "[[",
    "]]",
    "'''",
    "\"\"\"",
    "#",
    "\n",
    "\r\n",
    "\u{feff}",
    "\u{10ffff}",
    "1979-05-27T07:32:00Z",
];

/// One byte-level change; positions are taken modulo the length.
#[derive(Clone, Debug)]
pub enum ByteOp {
    Flip(Index, u8),
    Truncate(Index),
    Insert(Index, Vec<u8>),
    Delete(Index, usize),
    Overwrite(Index, Vec<u8>),
    Duplicate(Index, usize),
    Token(Index, Index),
}

pub fn byte_op() -> impl Strategy<Value = ByteOp> {
    prop_oneof![
        3 => (any::<Index>(), 0u8..8).prop_map(|(i, b)| ByteOp::Flip(i, b)),
        2 => any::<Index>().prop_map(ByteOp::Truncate),
        2 => (any::<Index>(), prop::collection::vec(any::<u8>(), 1..16))
            .prop_map(|(i, v)| ByteOp::Insert(i, v)),
        1 => (any::<Index>(), 1usize..64).prop_map(|(i, n)| ByteOp::Delete(i, n)),
        1 => (any::<Index>(), prop::collection::vec(any::<u8>(), 1..8))
            .prop_map(|(i, v)| ByteOp::Overwrite(i, v)),
        1 => (any::<Index>(), 1usize..256).prop_map(|(i, n)| ByteOp::Duplicate(i, n)),
        3 => (any::<Index>(), any::<Index>()).prop_map(|(i, t)| ByteOp::Token(i, t)),
    ]
}

pub fn apply_bytes(bytes: &mut Vec<u8>, op: &ByteOp) {
    let at = |i: &Index, len: usize| if len == 0 { 0 } else { i.index(len + 1) };
    match op {
        ByteOp::Flip(i, bit) => {
            if !bytes.is_empty() {
                let k = i.index(bytes.len());
                bytes[k] ^= 1 << bit;
            }
        }
        ByteOp::Truncate(i) => {
            let k = at(i, bytes.len());
            bytes.truncate(k);
        }
        ByteOp::Insert(i, v) => {
            let k = at(i, bytes.len());
            bytes.splice(k..k, v.iter().copied());
        }
        ByteOp::Delete(i, n) => {
            let k = at(i, bytes.len());
            let end = (k + n).min(bytes.len());
            bytes.drain(k..end);
        }
        ByteOp::Overwrite(i, v) => {
            let k = at(i, bytes.len());
            for (j, b) in v.iter().enumerate() {
                if let Some(x) = bytes.get_mut(k + j) {
                    *x = *b;
                }
            }
        }
        ByteOp::Duplicate(i, n) => {
            let k = at(i, bytes.len());
            let end = (k + n).min(bytes.len());
            let copy: Vec<u8> = bytes[k..end].to_vec();
            bytes.splice(k..k, copy);
        }
        ByteOp::Token(i, t) => {
            let k = at(i, bytes.len());
            let tok = TOKENS[t.index(TOKENS.len())].as_bytes();
            bytes.splice(k..k, tok.iter().copied());
        }
    }
}

/// A value that does not belong where it is put.
#[derive(Clone, Debug)]
pub enum Nasty {
    Null,
    Bool(bool),
    Str(&'static str),
    LongStr(usize),
    Int(i64),
    U64Max,
    Float(f64),
    EmptyArray,
    EmptyObject,
    /// `[[[...]]]`, this deep.
    Deep(usize),
    /// An array of this many zeros.
    BigArray(usize),
    /// The number as a string ("0.5" where 0.5 belongs).
    Stringified,
    /// The value wrapped in an array.
    Wrapped,
}

pub fn nasty() -> impl Strategy<Value = Nasty> {
    prop_oneof![
        Just(Nasty::Null),
        any::<bool>().prop_map(Nasty::Bool),
        prop::sample::select(vec![
            "NaN",
            "nan",
            "inf",
            "-Infinity",
            "",
            "1e999",
            "0",
            "swiss",
            "\u{0}"
        ])
        .prop_map(Nasty::Str),
        (1usize..100_000).prop_map(Nasty::LongStr),
        prop_oneof![
            Just(0i64),
            Just(-1i64),
            Just(1i64),
            Just(i64::MIN),
            Just(i64::MAX),
            Just(u32::MAX as i64 + 1),
            any::<i64>()
        ]
        .prop_map(Nasty::Int),
        Just(Nasty::U64Max),
        prop_oneof![
            Just(1e308),
            Just(-1e308),
            Just(f64::MIN_POSITIVE),
            Just(-0.0),
            Just(0.5),
            Just(1.8446744073709552e19),
            Just(3.5e38),
            any::<f64>().prop_filter("finite", |f| f.is_finite())
        ]
        .prop_map(Nasty::Float),
        Just(Nasty::EmptyArray),
        Just(Nasty::EmptyObject),
        (1usize..400).prop_map(Nasty::Deep),
        (1usize..20_000).prop_map(Nasty::BigArray),
        Just(Nasty::Stringified),
        Just(Nasty::Wrapped),
    ]
}

impl Nasty {
    fn value(&self, old: &Value) -> Value {
        match self {
            Nasty::Null => Value::Null,
            Nasty::Bool(b) => Value::Bool(*b),
            Nasty::Str(s) => Value::String(s.to_string()),
            Nasty::LongStr(n) => Value::String("x".repeat(*n)),
            Nasty::Int(i) => Value::from(*i),
            Nasty::U64Max => Value::from(u64::MAX),
            Nasty::Float(f) => serde_json::Number::from_f64(*f).map_or(Value::Null, Value::Number),
            Nasty::EmptyArray => Value::Array(vec![]),
            Nasty::EmptyObject => Value::Object(Default::default()),
            Nasty::Deep(n) => {
                let mut v = Value::Array(vec![]);
                for _ in 0..*n {
                    v = Value::Array(vec![v]);
                }
                v
            }
            Nasty::BigArray(n) => Value::Array(vec![Value::from(0); *n]),
            Nasty::Stringified => Value::String(match old {
                Value::String(s) => s.clone(),
                other => other.to_string(),
            }),
            Nasty::Wrapped => Value::Array(vec![old.clone()]),
        }
    }
}

/// One JSON-level change at a node picked from the document (optionally
/// only among its structure: not inside arrays of numbers, where most of a
/// genome's or a checkpoint's nodes are).
#[derive(Clone, Debug)]
pub enum JsonOp {
    Replace(Index, bool, Nasty),
    Remove(Index, bool),
    AddKey(Index, bool, Nasty),
}

pub fn json_op() -> impl Strategy<Value = JsonOp> {
    prop_oneof![
        6 => (any::<Index>(), any::<bool>(), nasty()).prop_map(|(i, s, n)| JsonOp::Replace(i, s, n)),
        2 => (any::<Index>(), any::<bool>()).prop_map(|(i, s)| JsonOp::Remove(i, s)),
        1 => (any::<Index>(), any::<bool>(), nasty()).prop_map(|(i, s, n)| JsonOp::AddKey(i, s, n)),
    ]
}

/// JSON pointers of every node but the root; `structure` leaves out the
/// elements of arrays of numbers.
pub fn nodes(v: &Value, structure: bool) -> Vec<(String, Option<String>)> {
    fn walk(
        v: &Value,
        ptr: &str,
        key: Option<&str>,
        structure: bool,
        out: &mut Vec<(String, Option<String>)>,
    ) {
        match v {
            Value::Object(m) => {
                for (k, x) in m {
                    let p = format!("{ptr}/{}", k.replace('~', "~0").replace('/', "~1"));
                    out.push((p.clone(), Some(k.clone())));
                    walk(x, &p, Some(k), structure, out);
                }
            }
            Value::Array(a) => {
                let numbers = a.iter().all(Value::is_number);
                for (i, x) in a.iter().enumerate() {
                    let p = format!("{ptr}/{i}");
                    if !(structure && numbers && i > 0) {
                        out.push((p.clone(), key.map(str::to_string)));
                    }
                    walk(x, &p, key, structure, out);
                }
            }
            _ => {}
        }
    }
    let mut out = Vec::new();
    walk(v, "", None, structure, &mut out);
    out
}

/// Applies `op`; returns the name of the field it touched (the nearest key).
pub fn apply_json(v: &mut Value, op: &JsonOp) -> Option<String> {
    let (index, structure) = match op {
        JsonOp::Replace(i, s, _) | JsonOp::Remove(i, s) | JsonOp::AddKey(i, s, _) => (i, *s),
    };
    let all = nodes(v, structure);
    if all.is_empty() {
        return None;
    }
    let (ptr, key) = all[index.index(all.len())].clone();
    match op {
        JsonOp::Replace(_, _, n) => {
            let node = v.pointer_mut(&ptr)?;
            *node = n.value(node);
        }
        JsonOp::Remove(_, _) => {
            let (parent, last) = ptr.rsplit_once('/')?;
            match v.pointer_mut(parent)? {
                Value::Object(m) => {
                    m.remove(&last.replace("~1", "/").replace("~0", "~"));
                }
                Value::Array(a) => {
                    let i: usize = last.parse().ok()?;
                    if i < a.len() {
                        a.remove(i);
                    }
                }
                _ => {}
            }
        }
        JsonOp::AddKey(_, _, n) => match v.pointer_mut(&ptr)? {
            Value::Object(m) => {
                m.insert("unknown_field".into(), n.value(&Value::Null));
                return Some("unknown_field".into());
            }
            other => *other = n.value(other),
        },
    }
    key
}

/// A whole mutation of a JSON file: JSON-level ops, then byte-level ops.
#[derive(Clone, Debug)]
pub struct JsonCase {
    pub json_ops: Vec<JsonOp>,
    pub byte_ops: Vec<ByteOp>,
    pub pretty: bool,
}

pub fn json_case() -> impl Strategy<Value = JsonCase> {
    prop_oneof![
        // Only values changed: the file is still JSON.
        (prop::collection::vec(json_op(), 1..4), any::<bool>()).prop_map(|(j, p)| JsonCase {
            json_ops: j,
            byte_ops: vec![],
            pretty: p
        }),
        // Only bytes changed.
        (prop::collection::vec(byte_op(), 1..5), any::<bool>()).prop_map(|(b, p)| JsonCase {
            json_ops: vec![],
            byte_ops: b,
            pretty: p
        }),
        // Both.
        (
            prop::collection::vec(json_op(), 1..3),
            prop::collection::vec(byte_op(), 1..3),
            any::<bool>()
        )
            .prop_map(|(j, b, p)| JsonCase {
                json_ops: j,
                byte_ops: b,
                pretty: p
            }),
    ]
}

/// The mutated file and the fields the JSON ops touched.
pub fn apply_json_case(valid: &Value, case: &JsonCase) -> (Vec<u8>, Vec<String>) {
    let mut v = valid.clone();
    let touched: Vec<String> = case
        .json_ops
        .iter()
        .filter_map(|op| apply_json(&mut v, op))
        .collect();
    let mut bytes = if case.pretty {
        serde_json::to_vec_pretty(&v).unwrap()
    } else {
        serde_json::to_vec(&v).unwrap()
    };
    for op in &case.byte_ops {
        apply_bytes(&mut bytes, op);
    }
    (bytes, touched)
}

/// TOML literals for values.
pub const TOML_LITERALS: &[&str] = &[
    "nan",
    "+nan",
    "-nan",
    "inf",
    "-inf",
    "1e400",
    "-1e400",
    "9223372036854775807",
    "9223372036854775808",
    "-9223372036854775808",
    "-1",
    "0",
    "0.0",
    "1",
    "0.5",
    "1e30",
    "true",
    "\"\"",
    "\"nan\"",
    "\"swiss\"",
    "\"round-robin\"",
    "[]",
    "[1, 2]",
    "{}",
    "{ a = 1 }",
    "1979-05-27T07:32:00Z",
    "0x7fffffff",
    "0o777",
    "1_000",
    "'''x'''",
];

/// A whole mutation of a TOML file: literal swaps on `key = value` lines, then bytes.
#[derive(Clone, Debug)]
pub struct TomlCase {
    pub literals: Vec<(Index, Index)>,
    pub deep: Option<usize>,
    pub byte_ops: Vec<ByteOp>,
}

pub fn toml_case() -> impl Strategy<Value = TomlCase> {
    (
        prop::collection::vec((any::<Index>(), any::<Index>()), 0..4),
        prop::option::weighted(0.05, 1usize..5000),
        prop::collection::vec(byte_op(), 0..4),
    )
        .prop_map(|(literals, deep, byte_ops)| TomlCase {
            literals,
            deep,
            byte_ops,
        })
}

/// The mutated TOML and the keys whose values were swapped.
pub fn apply_toml_case(valid: &str, case: &TomlCase) -> (Vec<u8>, Vec<String>) {
    let mut lines: Vec<String> = valid.lines().map(str::to_string).collect();
    let value_lines: Vec<usize> = (0..lines.len())
        .filter(|&i| lines[i].contains(" = "))
        .collect();
    let mut touched = Vec::new();
    for (line, lit) in &case.literals {
        if value_lines.is_empty() {
            break;
        }
        let i = value_lines[line.index(value_lines.len())];
        let key = lines[i].split(" = ").next().unwrap().to_string();
        lines[i] = format!("{key} = {}", TOML_LITERALS[lit.index(TOML_LITERALS.len())]);
        touched.push(key.trim().to_string());
    }
    if let Some(n) = case.deep {
        lines.push(format!("deep = {}{}", "[".repeat(n), "]".repeat(n)));
    }
    let mut bytes = (lines.join("\n") + "\n").into_bytes();
    for op in &case.byte_ops {
        apply_bytes(&mut bytes, op);
    }
    (bytes, touched)
}

/// Tallies of one property.
#[derive(Default, Debug)]
pub struct Tally {
    pub cases: u64,
    pub accepted: u64,
    pub rejected: u64,
    /// Rejections whose message names a field the JSON/TOML ops touched.
    pub named_field: u64,
    /// Rejections of value-only mutations that name no touched field, only a position.
    pub named_position_only: u64,
    /// Rejections of value-only mutations that name neither (allowed only where
    /// the test says so, and reported).
    pub unnamed: u64,
}

impl Tally {
    pub fn report(&self, what: &str) {
        eprintln!(
            "fuzz {what}: {} cases, {} accepted, {} rejected with an error ({} naming the touched field, \
             {} only an option or a line/column, {} of the value-only mutations naming neither)",
            self.cases,
            self.accepted,
            self.rejected,
            self.named_field,
            self.named_position_only,
            self.unnamed
        );
    }
}

/// Counts a rejection and checks its message: not empty, and for value-only
/// mutations it names a touched field (or its stem: `weights` as "weight
/// rows"), an option in backticks, or a line and column.
pub fn check_message(
    tally: &mut Tally,
    message: &str,
    touched: &[String],
    value_only: bool,
) -> Result<(), TestCaseError> {
    check_message_or_count(tally, message, touched, value_only, true)
}

/// [`check_message`], but with `strict` false a message naming neither the
/// field nor a position is only counted (`Tally::unnamed`).
pub fn check_message_or_count(
    tally: &mut Tally,
    message: &str,
    touched: &[String],
    value_only: bool,
    strict: bool,
) -> Result<(), TestCaseError> {
    tally.rejected += 1;
    prop_assert!(!message.trim().is_empty(), "an empty error message");
    let names = |k: &String| {
        let stem = k.trim_end_matches("es").trim_end_matches('s');
        message.contains(k.as_str()) || (stem.len() >= 3 && message.contains(stem))
    };
    if touched.iter().any(names) {
        tally.named_field += 1;
    } else if value_only && !strict {
        let positional =
            message.contains("line") || message.contains("column") || message.contains('`');
        if positional {
            tally.named_position_only += 1;
        } else {
            tally.unnamed += 1;
        }
    } else if value_only {
        prop_assert!(
            message.contains("line") || message.contains("column") || message.contains('`'),
            "the error names neither the field ({:?}) nor a position: {}",
            touched,
            message
        );
        tally.named_position_only += 1;
    }
    Ok(())
}
