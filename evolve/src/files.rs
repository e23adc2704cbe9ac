//! Atomic file writes: a crash or Ctrl-C never leaves a half-written genome,
//! checkpoint or log behind, and a failed write leaves the old file intact.
//! And [`bad_field`], which names the field of a damaged file.

use std::fs;
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Distinguishes temp files of concurrent writers inside one process.
static COUNTER: AtomicU64 = AtomicU64::new(0);

/// Writes `bytes` to a temp file beside `path`, syncs it, then renames it over `path`.
pub fn atomic_write(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "path has no file name"))?
        .to_string_lossy()
        .into_owned();
    let tmp = dir.join(format!(
        ".{name}.tmp-{}-{}",
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    let result = (|| {
        let mut file = fs::File::create(&tmp)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        drop(file);
        fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// The dotted name of the first field of `suspect` (a JSON object) that
/// makes `ok` fail, found by putting each field, one at a time, into a known
/// good document `good` (narrowed down inside objects): serde's errors from a
/// `Value` say "invalid type: string, expected f32" but not where.
pub fn bad_field(
    good: &serde_json::Value,
    suspect: &serde_json::Value,
    ok: &dyn Fn(&serde_json::Value) -> bool,
) -> Option<String> {
    fn walk(
        good: &serde_json::Value,
        ptr: &str,
        suspect: &serde_json::Value,
        ok: &dyn Fn(&serde_json::Value) -> bool,
    ) -> Option<String> {
        let serde_json::Value::Object(fields) = suspect else {
            return None;
        };
        for (key, value) in fields {
            let p = format!("{ptr}/{key}");
            let mut probe = good.clone();
            let (fails, known) = match probe.pointer_mut(&p) {
                Some(slot) => {
                    *slot = value.clone();
                    (!ok(&probe), true)
                }
                // A key the good document lacks (an optional field it leaves
                // out, or an unknown one): added to it, it must still read.
                None => match probe.pointer_mut(ptr).and_then(|v| v.as_object_mut()) {
                    Some(parent) => {
                        parent.insert(key.clone(), value.clone());
                        (!ok(&probe), false)
                    }
                    None => (true, false),
                },
            };
            if fails {
                let name = p.trim_start_matches('/').replace('/', ".");
                // Inside a field the good document lacks there is nothing to compare with.
                let inner = if known {
                    walk(good, &p, value, ok)
                } else {
                    None
                };
                return inner.or(Some(name));
            }
        }
        None
    }
    walk(good, "", suspect, ok)
}

/// The file a temp file of [`atomic_write`] was for: `.NAME.tmp-PID-N` gives
/// `NAME`; any other name gives None.
pub fn temp_target(temp_name: &str) -> Option<&str> {
    let rest = temp_name.strip_prefix('.')?;
    let (target, tail) = rest.rsplit_once(".tmp-")?;
    let (pid, n) = tail.split_once('-')?;
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    (digits(pid) && digits(n) && !target.is_empty()).then_some(target)
}

/// Removes the temp files that writes of other, killed processes left in
/// `dir` (this process's own are never left behind): only those of
/// [`atomic_write`]'s pattern whose target `owned` says is one of the caller's
/// files, so a user's own `.x.tmp-1` stays.
pub fn remove_stale_temps(dir: &Path, owned: &dyn Fn(&str) -> bool) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    let own = format!(".tmp-{}-", std::process::id());
    for e in entries.flatten() {
        let name = e.file_name();
        let name = name.to_string_lossy();
        let stale = temp_target(&name).is_some_and(owned) && !name.contains(&own);
        if stale && e.file_type().is_ok_and(|t| t.is_file()) {
            let _ = fs::remove_file(e.path());
        }
    }
}

/// Why [`read_bounded`] gave no bytes.
#[derive(Debug)]
pub enum BoundedReadError {
    Io(io::Error),
    /// The file holds more than `limit` bytes.
    TooLarge {
        limit: u64,
    },
}

/// The bytes of `path`, or [`BoundedReadError::TooLarge`] once more than
/// `limit` are read: a huge file (or one that grows) costs at most `limit`
/// bytes of memory, and is refused before it is parsed.
pub fn read_bounded(path: &Path, limit: u64) -> Result<Vec<u8>, BoundedReadError> {
    let file = fs::File::open(path).map_err(BoundedReadError::Io)?;
    if file
        .metadata()
        .is_ok_and(|m| m.is_file() && m.len() > limit)
    {
        return Err(BoundedReadError::TooLarge { limit });
    }
    let mut bytes = Vec::new();
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(BoundedReadError::Io)?;
    if bytes.len() as u64 > limit {
        return Err(BoundedReadError::TooLarge { limit });
    }
    Ok(bytes)
}

/// Most bytes of a config file (a trainer TOML, a match-config JSON): a
/// config of every option with generous comments is a few KiB.
pub const MAX_CONFIG_FILE_BYTES: u64 = 1 << 20;

/// The text of a config file, read only up to [`MAX_CONFIG_FILE_BYTES`], so a
/// huge file (or a device) is a clear error, never an allocation failure.
pub fn read_config_text(path: &Path) -> Result<String, String> {
    let bytes = read_bounded(path, MAX_CONFIG_FILE_BYTES).map_err(|e| match e {
        BoundedReadError::Io(e) => e.to_string(),
        BoundedReadError::TooLarge { limit } => format!(
            "{} is more than a config file holds ({} at most)",
            fs::metadata(path).map_or("the file".into(), |m| size(m.len())),
            size(limit)
        ),
    })?;
    String::from_utf8(bytes).map_err(|_| "stream did not contain valid UTF-8".to_string())
}

/// A byte count for messages: 1.5 MiB, 3 GiB.
pub fn size(bytes: u64) -> String {
    const UNITS: [&str; 4] = ["bytes", "KiB", "MiB", "GiB"];
    let mut value = bytes as f64;
    let mut unit = 0;
    while value >= 1024.0 && unit + 1 < UNITS.len() {
        value /= 1024.0;
        unit += 1;
    }
    if unit == 0 {
        format!("{bytes} bytes")
    } else {
        format!("{value:.1} {}", UNITS[unit])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replaces_whole_file_and_leaves_no_temp() {
        let dir = std::env::temp_dir().join(format!("sos-files-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.json");
        atomic_write(&p, b"first").unwrap();
        atomic_write(&p, b"second").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"second");
        let names: Vec<_> = fs::read_dir(&dir).unwrap().collect();
        assert_eq!(names.len(), 1);
        // A write into a missing folder fails and creates nothing.
        assert!(atomic_write(&dir.join("missing/b.json"), b"x").is_err());
        // A killed writer's temp file goes; a user's look-alike and a
        // temp of a file the caller does not own stay.
        fs::write(dir.join(".a.json.tmp-999999999-0"), b"half").unwrap();
        fs::write(dir.join(".x.tmp-1"), b"user").unwrap();
        fs::write(dir.join(".b.json.tmp-999999999-0"), b"not ours").unwrap();
        remove_stale_temps(&dir, &|target| target == "a.json");
        let mut names: Vec<String> = fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        assert_eq!(names, [".b.json.tmp-999999999-0", ".x.tmp-1", "a.json"]);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn temp_names_and_bounded_reads() {
        assert_eq!(
            temp_target(".gen-000004.json.tmp-12-3"),
            Some("gen-000004.json")
        );
        for other in [
            ".x.tmp-1",
            "a.json.tmp-1-2",
            ".a.tmp-1-x",
            "..tmp-1-2",
            ".a.tmp--2",
        ] {
            assert_eq!(temp_target(other), None, "{other}");
        }
        let dir = std::env::temp_dir().join(format!("sos-bounded-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let p = dir.join("f");
        fs::write(&p, [7u8; 100]).unwrap();
        assert_eq!(read_bounded(&p, 100).unwrap().len(), 100);
        assert!(matches!(
            read_bounded(&p, 99),
            Err(BoundedReadError::TooLarge { limit: 99 })
        ));
        assert!(matches!(
            read_bounded(&dir.join("missing"), 9),
            Err(BoundedReadError::Io(_))
        ));
        assert_eq!(size(512), "512 bytes");
        assert_eq!(size(3 << 29), "1.5 GiB");
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn bad_field_names_the_nested_field() {
        #[derive(serde::Deserialize)]
        #[allow(dead_code)]
        struct Inner {
            x: f32,
            y: u32,
        }
        #[derive(serde::Deserialize)]
        #[allow(dead_code)]
        struct Outer {
            a: u32,
            inner: Inner,
        }
        let good = serde_json::json!({"a": 1, "inner": {"x": 0.5, "y": 2}});
        let ok = |v: &serde_json::Value| serde_json::from_value::<Outer>(v.clone()).is_ok();
        let bad = serde_json::json!({"a": 1, "inner": {"x": 0.5, "y": "NaN"}});
        assert_eq!(bad_field(&good, &bad, &ok).as_deref(), Some("inner.y"));
        let bad = serde_json::json!({"a": -1, "inner": {"x": 0.5, "y": 2}});
        assert_eq!(bad_field(&good, &bad, &ok).as_deref(), Some("a"));
        // A valid optional field the good document leaves out is not the culprit
        // (it sorts first: `checksum` was named for a bad `strategy`).
        #[derive(serde::Deserialize)]
        #[allow(dead_code)]
        #[serde(deny_unknown_fields)]
        struct Optional {
            a: u32,
            #[serde(default)]
            b: Option<String>,
            #[serde(default)]
            c: Option<u32>,
        }
        let ok = |v: &serde_json::Value| serde_json::from_value::<Optional>(v.clone()).is_ok();
        let good = serde_json::json!({"a": 1});
        let bad = serde_json::json!({"a": 1, "b": "fine", "c": null, "d": 1});
        assert_eq!(bad_field(&good, &bad, &ok).as_deref(), Some("d"));
        let bad = serde_json::json!({"a": 1, "b": "fine", "c": "x"});
        assert_eq!(bad_field(&good, &bad, &ok).as_deref(), Some("c"));
        assert_eq!(bad_field(&good, &good, &ok), None);
    }
}
