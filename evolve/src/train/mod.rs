//! Training: rank the population (see [`crate::ranking`]), log it, keep the
//! hall of fame, breed the next generation (the GA, or a strategy's update
//! and samples: [`crate::strategy`]), checkpoint.
//!
//! - [`config`]: what defines a run ([`TrainConfig`], its checks, its TOML file)
//! - [`curriculum`]: academy scenarios played before the run's own game
//! - [`run`]: starting and resuming a run, and the generation loop
//! - [`checkpoint`]: the checkpoint format, its rotation and its fallback
//! - [`log`]: one line of `log.jsonl` per generation
//! - [`playoff`]: champion.json chosen from the hall of fame at the end
//! - [`report`]: the progress display
//! - [`run_dir`]: the files of a run directory
//!
//! Run directory:
//! - `config.toml`: the resolved config of the run
//! - `log.jsonl`: one JSON line per generation
//! - `champion.json`: the champion of the last ranked generation (with
//!   `ga.keep_best`, the one the judgings kept; with `playoff_games`, the
//!   playoff's pick once the run is finished)
//! - `playoff.json`: with `playoff_games`, every candidate's playoff games
//!   and the one chosen (see [`playoff`])
//! - `hall_of_fame/gen-NNNNNN.json`: the champion of every k-th generation
//! - `checkpoint.json`: everything needed to continue bit for bit (written
//!   before generation 0 too, so a run killed at any moment can `--resume`)
//! - `checkpoint.prev.json`: the checkpoint before it; `--resume` falls back to
//!   it when `checkpoint.json` is damaged (moved aside to `checkpoint.damaged.json`)
//! - `.sos-evolve.lock`: held with an OS lock while a trainer runs here (the
//!   directory itself too, so deleting the file frees nothing), so a second
//!   one on the same directory is refused
//! - `log.damaged.jsonl`: the log as it was before a resume dropped damaged or
//!   repeated lines from it
//!
//! `--resume` checks the log against the checkpoint (one line per generation
//! done, counters that add up); `--force` deletes only these files (and the
//! hall of fame's `gen-NNNNNN.json`), never through a symlink.
//!
//! Every random stream is derived from the run seed and the generation (see
//! [`crate::seeds`]), so a checkpoint holds the population and counters (and
//! a strategy's distribution) but no RNG state, and `--resume` reaches the
//! same champion as an uninterrupted run.

pub mod checkpoint;
pub mod config;
pub mod curriculum;
#[cfg(test)]
mod curriculum_runs;
pub mod error;
#[cfg(test)]
mod guarded_runs;
pub mod log;
pub mod playoff;
#[cfg(test)]
mod playoff_runs;
pub mod report;
pub mod run;
pub mod run_dir;
#[cfg(test)]
mod strategy_runs;

pub use checkpoint::{checkpoint_generation, CHECKPOINT_FORMAT, CHECKPOINT_VERSION};
pub use config::{TrainConfig, MAX_POPULATION};
pub use error::TrainError;
pub use log::{champion_stats, diversity, ChampionStats, LogLine};
pub use report::{Progress, Warnings};
pub use run::{
    resume, resume_with, train, train_with, ExecutorFactory, ResumeOverrides, RunOptions,
    TrainOutcome,
};
pub use run_dir::{
    hall_of_fame, hall_of_fame_file, run_match_config, CHAMPION_FILE, CHECKPOINT_FILE, CONFIG_FILE,
    DAMAGED_CHECKPOINT_FILE, HALL_OF_FAME_DIR, LOG_FILE, PLAYOFF_FILE, PREV_CHECKPOINT_FILE,
};
