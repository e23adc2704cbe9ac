//! Why a run could not start or go on.

use std::path::{Path, PathBuf};

use thiserror::Error;

use crate::evaluate::EvalError;
use crate::ga::GaConfigError;
use crate::genome::GenomeError;

/// Why a run could not start or go on.
#[derive(Debug, Error)]
pub enum TrainError {
    #[error("invalid option `{option}` = {value}: expected {allowed}")]
    Option {
        option: String,
        value: String,
        allowed: String,
    },
    #[error(transparent)]
    Ga(#[from] GaConfigError),
    #[error("invalid match config: {0}")]
    Match(#[from] sos_soccer::ConfigError),
    #[error("cannot read config file {path}: {message}")]
    ConfigFile { path: PathBuf, message: String },
    #[error("{path} already holds a run; continue it with `--resume {path}`, start over with `--force`, or choose another `--out`")]
    RunExists { path: PathBuf },
    #[error("{path}: {message}")]
    Checkpoint { path: PathBuf, message: String },
    #[error("another sos-evolve is using {path} (it holds the lock on {lock}); wait for it to finish, or choose another `--out`")]
    Busy { path: PathBuf, lock: PathBuf },
    #[error("{path} holds files but no run ({}): a new run would overwrite them; start over with `--force` (it deletes only the files sos-evolve writes), or choose another `--out`", files.join(", "))]
    NotARun { path: PathBuf, files: Vec<String> },
    #[error("{path}: {message}")]
    Log { path: PathBuf, message: String },
    #[error(
        "`{option}` cannot change when resuming: the run was started with {was}, asked for {now}"
    )]
    ResumeChange {
        option: &'static str,
        was: String,
        now: String,
    },
    #[error("cannot write {path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("opponent genome {path} changed since the run read it ({was} then, {now} now): put the original back to resume the run as it was, or start over with `--force`")]
    OpponentChanged {
        path: PathBuf,
        was: String,
        now: String,
    },
    #[error("the {strategy} state after generation {generation} left the range that keeps its arithmetic finite: {why}; it is not checkpointed (the last checkpoint stays), and these settings cannot go on from there")]
    Diverged {
        strategy: &'static str,
        generation: u64,
        why: String,
    },
    #[error(transparent)]
    Genome(#[from] GenomeError),
    #[error(transparent)]
    Eval(#[from] EvalError),
}

/// Maps an I/O error on `path` to [`TrainError::Io`].
pub(crate) fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> TrainError + '_ {
    move |source| TrainError::Io {
        path: path.to_path_buf(),
        source,
    }
}
