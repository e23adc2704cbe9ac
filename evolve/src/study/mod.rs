//! Studies of the method: the Swiss-claim experiment ([`experiment`]: the same
//! evolution under several rankings and seeds, then what the rankings cost
//! and what they bought) and ranking accuracy ([`accuracy`]: how close a cheap
//! ranking comes to the round robin of the same population).
//!
//! - [`config`]: the experiment's config, its checks and its files
//! - [`runs`]: phase 1, the training runs and their saved populations
//! - [`accuracy`]: ranking accuracy, and phase 2 that measures it
//! - [`cross_tournament`]: champions of every arm against each other
//! - [`outcome`]: phase 3, the cross-tournaments and the progress curves
//! - [`experiment`]: the three phases in order, and the summary

pub mod accuracy;
pub mod config;
pub mod cross_tournament;
pub mod experiment;
pub mod outcome;
pub mod runs;

pub use config::{
    AccuracyConfig, ExperimentConfig, ExperimentError, ExperimentOptions, OutcomeConfig,
    ACCURACY_FILE, EXPERIMENT_FILE, OUTCOME_FILE, SUMMARY_FILE,
};
pub use cross_tournament::{CrossTournament, Entrant, HeadToHead};
pub use experiment::{run, ExperimentSummary};
pub use outcome::{CurvePoint, LogRow, OutcomeReport, RunCurve};
pub use runs::{execute_run, read_log, RunRecord};
