//! sos-soccer: the robot soccer simulator of "Evolutionary Methods in
//! Self-organizing System Design" (Fehervari and Elmenreich).
//!
//! Two teams of 11 (1..=30) players on a 105 x 68 field, one rcssserver cycle
//! of physics per step, 13 egocentric inputs and 4 outputs per player, and the
//! paper's step-by-step fitness. [`Match`] is one game, [`MatchBatch`] many
//! games stepped together in contiguous buffers. Both are pure functions of
//! (config, seed, actions).
//!
//! ```
//! use sos_soccer::{Match, MatchConfig, ACTION_SIZE};
//! let mut game = Match::new(MatchConfig::default(), 7).unwrap();
//! let actions = vec![0.0; game.config().num_players() * ACTION_SIZE];
//! while !game.is_over() {
//!     game.step(&actions).unwrap();
//! }
//! assert_eq!(game.result().score, [0, 0]);
//! ```

pub mod atan2;
pub mod batch;
pub mod bots;
pub mod config;
pub mod fitness;
pub mod formation;
pub mod game;
pub mod geometry;
#[cfg(test)]
mod libm_oracle;
pub mod physics;
pub mod policy;
pub mod render;
pub mod replay;
pub mod rules;
pub mod scenario;
pub mod sensors;
pub mod shaping;
pub mod sincos;
pub mod snapshot;
pub mod state;
pub mod units;
pub mod viewer;

pub use batch::{Autoreset, AutoresetBuffers, BatchError, MatchBatch};
pub use bots::{Bot, BotKind, UnknownBot};
pub use config::{
    ConfigError, EpisodeConfig, FieldConfig, FitnessConfig, MatchConfig, PhysicsConfig, RewardMode,
    ShapingConfig, Side, StartConfig,
};
pub use fitness::GuidelineCounts;
pub use game::{EarlyEnd, Event, GameResult, Match, MatchState, StepError, AWAY, HOME};
pub use glam::Vec2;
pub use physics::{Ball, Body};
pub use policy::{play, play_observed, policy_seeds, Observer, PlayError, PolicyError, TeamPolicy};
pub use render::{render_rgb, render_rgb_vec, RenderError};
pub use replay::{Recorder, Replay, ReplayError, VerifyReport};
pub use scenario::{Scenario, UnknownScenario};
pub use snapshot::{BatchSnapshot, MatchSnapshot, RngState};
pub use units::{UnitsError, ACTION_NAMES, ACTION_SIZE, OBS_NAMES, OBS_SIZE, RAW_ACTION_BOUNDS};
