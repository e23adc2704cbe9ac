//! The files of a run directory, and reading what a run left there.

use std::path::{Path, PathBuf};

use sos_soccer::MatchConfig;

use super::config::TrainConfig;
use super::error::TrainError;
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
