//! The files of a run directory, and reading what a run left there.

use std::path::{Path, PathBuf};

use sos_soccer::MatchConfig;

use super::config::TrainConfig;
use super::error::{io_err, TrainError};
use crate::genome::Genome;

pub const CONFIG_FILE: &str = "config.toml";
pub const LOG_FILE: &str = "log.jsonl";
pub const CHAMPION_FILE: &str = "champion.json";
pub const HALL_OF_FAME_DIR: &str = "hall_of_fame";
pub const CHECKPOINT_FILE: &str = "checkpoint.json";
pub const PREV_CHECKPOINT_FILE: &str = "checkpoint.prev.json";
pub const DAMAGED_CHECKPOINT_FILE: &str = "checkpoint.damaged.json";

/// The file name of generation g's hall-of-fame champion.
pub fn hall_of_fame_file(generation: u64) -> String {
    format!("gen-{generation:06}.json")
}

/// The hall-of-fame genomes of a run, in generation order.
pub fn hall_of_fame(dir: &Path) -> Result<Vec<(PathBuf, Genome)>, TrainError> {
    let hof = dir.join(HALL_OF_FAME_DIR);
    let entries = std::fs::read_dir(&hof).map_err(|e| TrainError::Checkpoint {
        path: hof.clone(),
        message: format!("no hall of fame here ({e}); is this a run directory?"),
    })?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.extension().is_some_and(|x| x == "json")
                && p.file_name()
                    .is_some_and(|n| n.to_string_lossy().starts_with("gen-"))
        })
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|p| Genome::load(&p).map(|g| (p, g)).map_err(TrainError::from))
        .collect()
}

/// The match config a run used (its config.toml), or the default without one.
pub fn run_match_config(dir: &Path) -> Result<MatchConfig, TrainError> {
    let path = dir.join(CONFIG_FILE);
    if path.exists() {
        Ok(TrainConfig::from_toml_file(&path)?.game)
    } else {
        Ok(MatchConfig::default())
    }
}

/// The lock file of a run directory (held with an OS lock while a trainer runs).
pub const LOCK_FILE: &str = ".sos-evolve.lock";
/// `log.jsonl` as it was before a resume repaired it.
pub const DAMAGED_LOG_FILE: &str = "log.damaged.jsonl";
/// The playoff's record (`playoff_games`, see [`super::playoff`]).
pub const PLAYOFF_FILE: &str = "playoff.json";
/// Written by `sos-evolve tournament` into a run directory.
pub const TOURNAMENT_FILE: &str = "tournament.json";

/// Whether `name` is a hall-of-fame file the trainer writes: `gen-NNNNNN.json`.
pub fn is_hall_of_fame_file(name: &str) -> bool {
    hall_of_fame_digits(name).is_some()
}

/// The generation of a hall-of-fame file's name (`gen-NNNNNN.json` -> NNNNNN).
pub fn hall_of_fame_generation(name: &str) -> Option<u64> {
    hall_of_fame_digits(name)?.parse().ok()
}

fn hall_of_fame_digits(name: &str) -> Option<&str> {
    name.strip_prefix("gen-")
        .and_then(|r| r.strip_suffix(".json"))
        .filter(|d| d.len() >= 6 && d.bytes().all(|b| b.is_ascii_digit()))
}

/// Whether `name` (in the run directory, or in `hall_of_fame/` when
/// `in_hall_of_fame`) is a file sos-evolve writes there.
pub fn is_trainer_file(name: &str, in_hall_of_fame: bool) -> bool {
    if in_hall_of_fame {
        return is_hall_of_fame_file(name);
    }
    [
        CONFIG_FILE,
        LOG_FILE,
        DAMAGED_LOG_FILE,
        CHAMPION_FILE,
        CHECKPOINT_FILE,
        PREV_CHECKPOINT_FILE,
        DAMAGED_CHECKPOINT_FILE,
        TOURNAMENT_FILE,
        PLAYOFF_FILE,
    ]
    .contains(&name)
}

/// An exclusive OS lock (flock) on a run directory, held until dropped (or the
/// process dies: the OS releases it, so a killed trainer never leaves a stale lock).
/// On unix the directory itself is locked too: a lock on the lock file alone
/// is lost when the file is deleted (a second trainer creates and locks a new one).
#[derive(Debug)]
pub struct RunLock {
    _file: std::fs::File,
    #[cfg(unix)]
    _dir: std::fs::File,
}

/// Creates `dir` if needed and locks it, or [`TrainError::Busy`] when another
/// trainer holds it.
pub fn lock_run_dir(dir: &Path) -> Result<RunLock, TrainError> {
    std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    let path = dir.join(LOCK_FILE);
    // The directory first: its lock cannot be deleted away while the run lives
    // (a busy one is reported as the lock file, the lock users see).
    #[cfg(unix)]
    let dir_lock = {
        let handle = std::fs::File::open(dir).map_err(io_err(dir))?;
        try_lock(&handle, dir, &path)?;
        handle
    };
    let file = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&path)
        // A read-only directory that already has one: a shared fd locks too.
        .or_else(|e| std::fs::File::open(&path).map_err(|_| e))
        .map_err(io_err(&path))?;
    try_lock(&file, dir, &path)?;
    Ok(RunLock {
        _file: file,
        #[cfg(unix)]
        _dir: dir_lock,
    })
}

/// Takes the exclusive lock on `handle` (the run directory `dir` or its lock
/// file `lock`), or [`TrainError::Busy`] naming `lock` when another process holds it.
fn try_lock(handle: &std::fs::File, dir: &Path, lock: &Path) -> Result<(), TrainError> {
    // Called as a trait function: std's File::try_lock (Rust 1.89) is newer
    // than this crate's rust-version (1.87).
    match fs4::FileExt::try_lock(handle) {
        Ok(()) => Ok(()),
        Err(fs4::TryLockError::WouldBlock) => Err(TrainError::Busy {
            path: dir.to_path_buf(),
            lock: lock.to_path_buf(),
        }),
        Err(fs4::TryLockError::Error(source)) => Err(TrainError::Io {
            path: lock.to_path_buf(),
            source,
        }),
    }
}

/// The trainer's files in `dir` that a new run would overwrite or leave
/// inconsistent (its hall-of-fame genomes as `hall_of_fame/gen-...`).
pub fn trainer_files(dir: &Path) -> Vec<String> {
    let names = |d: &Path| -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .map(|r| {
                r.flatten()
                    .map(|e| e.file_name().to_string_lossy().into_owned())
                    .collect()
            })
            .unwrap_or_default();
        v.sort();
        v
    };
    let mut found: Vec<String> = names(dir)
        .into_iter()
        .filter(|n| is_trainer_file(n, false))
        .collect();
    found.extend(
        names(&dir.join(HALL_OF_FAME_DIR))
            .into_iter()
            .filter(|n| is_hall_of_fame_file(n))
            .map(|n| format!("{HALL_OF_FAME_DIR}/{n}")),
    );
    found
}

/// `--force`: deletes the files sos-evolve wrote in `dir` and nothing else:
/// not a user's other files, not other files in `hall_of_fame/`, and never
/// through a `hall_of_fame` symlink (the link itself goes, its target stays).
pub fn remove_trainer_files(dir: &Path) -> Result<(), TrainError> {
    let remove = |p: &Path| match std::fs::remove_file(p) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(io_err(p)(e)),
    };
    let hof = dir.join(HALL_OF_FAME_DIR);
    match std::fs::symlink_metadata(&hof) {
        Ok(m) if m.file_type().is_symlink() => remove(&hof)?,
        Ok(m) if m.is_dir() => {
            for e in std::fs::read_dir(&hof).map_err(io_err(&hof))?.flatten() {
                let name = e.file_name().to_string_lossy().into_owned();
                let own = is_hall_of_fame_file(&name)
                    || crate::files::temp_target(&name).is_some_and(is_hall_of_fame_file);
                if own && e.file_type().is_ok_and(|t| t.is_file()) {
                    remove(&e.path())?;
                }
            }
            // Empty now unless it holds the user's files.
            let _ = std::fs::remove_dir(&hof);
        }
        _ => {}
    }
    for e in std::fs::read_dir(dir).map_err(io_err(dir))?.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let own = is_trainer_file(&name, false)
            || crate::files::temp_target(&name).is_some_and(|t| is_trainer_file(t, false));
        if own && e.file_type().is_ok_and(|t| t.is_file()) {
            remove(&e.path())?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_hall_of_fame_name_is_gen_six_or_more_digits_and_gives_its_generation() {
        assert_eq!(hall_of_fame_generation("gen-000120.json"), Some(120));
        assert_eq!(hall_of_fame_generation("gen-1234567.json"), Some(1_234_567));
        assert_eq!(hall_of_fame_file(120), "gen-000120.json");
        for other in [
            "gen-12.json",
            "gen-0001x0.json",
            "gen-+00120.json",
            "gen-000120.json.tmp",
            "champion.json",
        ] {
            assert!(
                !is_hall_of_fame_file(other) && hall_of_fame_generation(other).is_none(),
                "{other}"
            );
        }
        // Written by the trainer, but past u64: a file of no generation.
        let huge = format!("gen-{}.json", "9".repeat(25));
        assert!(is_hall_of_fame_file(&huge) && hall_of_fame_generation(&huge).is_none());
    }
}
