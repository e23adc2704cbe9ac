//! Atomic file writes: a crash or Ctrl-C never leaves a half-written genome,
//! checkpoint or log behind, and a failed write leaves the old file intact.
//! And [`bad_field`], which names the field of a damaged file.

use std::fs;
use std::io::{self, Write};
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
            let fails = match probe.pointer_mut(&p) {
                Some(slot) => {
                    *slot = value.clone();
                    !ok(&probe)
                }
                None => true, // a key the good document lacks: unknown
            };
            if fails {
                let name = p.trim_start_matches('/').replace('/', ".");
                return walk(good, &p, value, ok).or(Some(name));
            }
        }
        None
    }
    walk(good, "", suspect, ok)
}

/// Removes the temp files that writes of other, killed processes left in
/// `dir` (`.NAME.tmp-PID-N`; this process's own are never left behind).
pub fn remove_stale_temps(dir: &Path) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    let own = format!(".tmp-{}-", std::process::id());
    for e in entries.flatten() {
        let name = e.file_name();
        let name = name.to_string_lossy();
        if name.starts_with('.') && name.contains(".tmp-") && !name.contains(&own) {
            let _ = fs::remove_file(e.path());
        }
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
        // A killed writer's temp file goes, other files stay.
        fs::write(dir.join(".a.json.tmp-999999999-0"), b"half").unwrap();
        remove_stale_temps(&dir);
        let names: Vec<_> = fs::read_dir(&dir).unwrap().collect();
        assert_eq!(names.len(), 1);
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
        assert_eq!(bad_field(&good, &good, &ok), None);
    }
}
