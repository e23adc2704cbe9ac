//! Every constant of the match, as serde defaults (SPEC sections 1 to 4).
//!
//! A config is plain data: build one with `MatchConfig::default()`, change
//! fields, and call [`MatchConfig::validate`] (the match constructors do it
//! for you). Unknown keys in a serialized config are an error, so a typo never
//! silently falls back to a default.

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Largest team the simulator accepts (SPEC 1: team size 1..=30).
pub const MAX_PLAYERS_PER_TEAM: usize = 30;

/// Field geometry in metres (SPEC 1). Origin at the centre spot, x along the length.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FieldConfig {
    /// Length of the field along x (goal line to goal line).
    pub length: f32,
    /// Width of the field along y (touch line to touch line).
    pub width: f32,
    /// Half the width of a goal mouth: a goal needs |y| <= this on the goal line.
    pub goal_half_width: f32,
    /// Players may leave the field but are held inside this margin around it.
    pub player_margin: f32,
}

impl Default for FieldConfig {
    fn default() -> Self {
        Self {
            length: 105.0,
            width: 68.0,
            goal_half_width: 7.01,
            player_margin: 5.0,
        }
    }
}

impl FieldConfig {
    pub fn half_length(&self) -> f32 {
        self.length * 0.5
    }
    pub fn half_width(&self) -> f32 {
        self.width * 0.5
    }
}

/// One rcssserver cycle with its default constants (SPEC 1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PhysicsConfig {
    pub player_size: f32,
    pub ball_size: f32,
    pub player_decay: f32,
    pub ball_decay: f32,
    pub player_speed_max: f32,
    pub player_accel_max: f32,
    pub dash_power_rate: f32,
    pub inertia_moment: f32,
    pub kick_power_rate: f32,
    pub kickable_margin: f32,
    pub ball_accel_max: f32,
    pub ball_speed_max: f32,
    /// Largest |dash| and kick power (rcssserver maxpower).
    pub max_power: f32,
    /// Largest |turn| and |kick direction| in degrees (rcssserver maxmoment).
    pub max_moment: f32,
    /// Movement noise of players when `noise` is on (rcssserver player_rand).
    pub player_rand: f32,
    /// Movement noise of the ball when `noise` is on (rcssserver ball_rand).
    pub ball_rand: f32,
}

impl Default for PhysicsConfig {
    fn default() -> Self {
        Self {
            player_size: 0.3,
            ball_size: 0.085,
            player_decay: 0.4,
            ball_decay: 0.94,
            player_speed_max: 1.05,
            player_accel_max: 1.0,
            dash_power_rate: 0.006,
            inertia_moment: 5.0,
            kick_power_rate: 0.027,
            kickable_margin: 0.7,
            ball_accel_max: 2.7,
            ball_speed_max: 3.0,
            max_power: 100.0,
            max_moment: 180.0,
            player_rand: 0.1,
            ball_rand: 0.05,
        }
    }
}

/// Weights and sampling of the paper's step-by-step guidelines (SPEC 4).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FitnessConfig {
    /// Points per controlled checkpoint per coverage sample.
    pub coverage_weight: f64,
    /// Points per near-the-ball sample won.
    pub near_ball_weight: f64,
    /// Points per counted kick (a kick that sends the ball out earns `out_kick_value` of it).
    pub kick_weight: f64,
    /// Points per ball-towards-goal sample won.
    pub ball_towards_goal_weight: f64,
    /// Points per goal.
    pub goal_weight: f64,
    /// Cycles between coverage samples (25 cycles = 5 s: 12 samples a game).
    pub coverage_every: u32,
    /// Cycles between near-the-ball samples (20 cycles = 4 s: 15 samples).
    pub near_ball_every: u32,
    /// Cycles between ball-towards-goal samples (10 cycles = 2 s: 30 samples).
    pub ball_towards_goal_every: u32,
    /// Checkpoints are the cell centres of a grid of this many cells per side.
    pub coverage_grid: u32,
    /// Only a team's first this-many kicks earn points.
    pub kick_cap: u32,
    /// Fraction of a kick's point kept when the kick sent the ball out.
    pub out_kick_value: f64,
}

impl Default for FitnessConfig {
    fn default() -> Self {
        Self {
            coverage_weight: 1.0,
            near_ball_weight: 1_000.0,
            kick_weight: 20_000.0,
            ball_towards_goal_weight: 250_000.0,
            goal_weight: 10_000_000.0,
            coverage_every: 25,
            near_ball_every: 20,
            ball_towards_goal_every: 10,
            coverage_grid: 8,
            kick_cap: 10,
            out_kick_value: 0.5,
        }
    }
}

/// What each agent is rewarded with each cycle (SPEC 4).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RewardMode {
    /// The team's fitness increment of the cycle divided by the goal weight (a goal is 1.0).
    #[default]
    Fitness,
    /// Own fitness increment minus the opponent's, divided by the goal weight.
    ZeroSum,
    /// +1 when the own team scores, -1 when it concedes, 0 otherwise.
    Goals,
}

impl RewardMode {
    pub const ALL: [&'static str; 3] = ["fitness", "zero_sum", "goals"];

    pub fn parse(name: &str) -> Result<Self, ConfigError> {
        match name {
            "fitness" => Ok(Self::Fitness),
            "zero_sum" => Ok(Self::ZeroSum),
            "goals" => Ok(Self::Goals),
            _ => Err(ConfigError::new(
                "reward_mode",
                format!("{name:?}"),
                "one of \"fitness\", \"zero_sum\", \"goals\"",
            )),
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            Self::Fitness => "fitness",
            Self::ZeroSum => "zero_sum",
            Self::Goals => "goals",
        }
    }
}

/// Potential-based shaping added to every cycle's reward (`shaping.rs`; Ng, Harada
/// and Russell 1999). All weights 0 (the default): no shaping, the paper's rewards.
/// Both potentials are zero-sum; the fitness and the game result never see them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ShapingConfig {
    /// Weight of the ball's progress towards the opponent goal: a ball carried
    /// from the centre spot to the opponent goal earns this much.
    pub ball_progress: f64,
    /// Weight of being nearer the ball than the opponents (nearest players'
    /// distances, divided by the field length).
    pub ball_approach: f64,
    /// Weight of each player's own distance to the ball (over the field length),
    /// paid to that player alone: every player learns to go to the ball. Per-player
    /// potentials keep the Nash equilibria of the game (Devlin and Kudenko 2011) but
    /// are not zero-sum.
    pub player_approach: f64,
    /// The discount in `gamma * phi(s') - phi(s)`: the learner's own discount
    /// keeps its optimal policy exactly.
    pub gamma: f64,
}

impl Default for ShapingConfig {
    fn default() -> Self {
        Self {
            ball_progress: 0.0,
            ball_approach: 0.0,
            player_approach: 0.0,
            gamma: 0.99,
        }
    }
}

impl ShapingConfig {
    /// No shaping term at all.
    pub fn is_off(&self) -> bool {
        self.ball_progress == 0.0 && self.ball_approach == 0.0 && self.player_approach == 0.0
    }
}

/// A team by the side it plays: home attacks +x, away attacks -x.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    #[default]
    Home,
    Away,
}

impl Side {
    /// The team index of results and events: 0 home, 1 away.
    pub fn team(self) -> usize {
        match self {
            Side::Home => 0,
            Side::Away => 1,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Side::Home => "home",
            Side::Away => "away",
        }
    }

    /// The other side.
    pub fn other(self) -> Side {
        match self {
            Side::Home => Side::Away,
            Side::Away => Side::Home,
        }
    }
}

/// Where a game starts instead of the formation (a scenario's start). Home
/// players face +x, away players -x, as in the formation; `start_jitter`
/// moves each player and `ball_jitter` the ball, both kept on the field.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartConfig {
    /// One (x, y) per home player, in player order.
    pub home: Vec<[f32; 2]>,
    /// One (x, y) per away player, in player order.
    pub away: Vec<[f32; 2]>,
    /// The ball's (x, y), at rest.
    #[serde(default)]
    pub ball: [f32; 2],
    /// Uniform jitter in metres added to the ball's start.
    #[serde(default)]
    pub ball_jitter: f32,
}

/// When a game ends before the whistle, and whose success it is (scenarios).
/// All off, the default: only the whistle ends a game, as in the paper.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EpisodeConfig {
    /// The side the learner plays; success is the learner leading on goals at the end.
    pub learner: Side,
    /// A goal of either team ends the game.
    pub end_on_goal: bool,
    /// The ball going out (not a goal) ends the game.
    pub end_on_out: bool,
    /// A kick by the learner's opponent (the ball lost) ends the game.
    pub end_on_lost: bool,
}

impl EpisodeConfig {
    /// The paper's rule: the whistle only, the learner at home.
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }

    /// Some rule ends a game before the whistle.
    pub fn ends_early(&self) -> bool {
        self.end_on_goal || self.end_on_out || self.end_on_lost
    }
}

/// Everything that defines a match. Same config, seed and actions: same game.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MatchConfig {
    /// Players in each team, 1..=30. Every numeric option's range is in [`OPTION_RANGES`].
    pub players_per_team: usize,
    /// Cycles in a game (300 cycles of 200 ms = 60 s).
    pub max_cycles: u32,
    /// Real-time length of one cycle, used for the clock and render fps only.
    pub cycle_ms: u32,
    pub field: FieldConfig,
    pub physics: PhysicsConfig,
    pub fitness: FitnessConfig,
    /// rcssserver-style movement noise, drawn from the match's seeded RNG.
    pub noise: bool,
    /// Uniform jitter in metres added to each start position (0 = the fixed formation).
    pub start_jitter: f32,
    /// Distances in the observation are capped here (D_MAX); an empty sector reads this.
    pub max_distance: f32,
    /// Observations in [0,1]/[-1,1] and actions in [-1,1] instead of the paper's raw units.
    pub normalize: bool,
    pub reward_mode: RewardMode,
    /// Shaping added to the rewards (not to the fitness); off by default.
    pub shaping: ShapingConfig,
    /// Players of the away team when it differs from home's (`players_per_team`);
    /// None, the default, is the paper's equal teams. Absent from the JSON when None.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub away_players_per_team: Option<usize>,
    /// Start positions instead of the formation (None: the formation, ball at the centre).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub start: Option<StartConfig>,
    /// Early ends and the learner's side (default: the whistle only).
    #[serde(skip_serializing_if = "EpisodeConfig::is_default")]
    pub episode: EpisodeConfig,
}

impl Default for MatchConfig {
    fn default() -> Self {
        Self {
            players_per_team: 11,
            max_cycles: 300,
            cycle_ms: 200,
            field: FieldConfig::default(),
            physics: PhysicsConfig::default(),
            fitness: FitnessConfig::default(),
            noise: false,
            start_jitter: 0.0,
            max_distance: 140.0,
            normalize: false,
            reward_mode: RewardMode::Fitness,
            shaping: ShapingConfig::default(),
            away_players_per_team: None,
            start: None,
            episode: EpisodeConfig::default(),
        }
    }
}

/// A config value outside what is allowed. Names the option, the value and the range.
#[derive(Clone, Debug, Error, PartialEq)]
#[error("invalid config option `{option}` = {value}: expected {allowed}")]
pub struct ConfigError {
    pub option: String,
    pub value: String,
    pub allowed: String,
}

impl ConfigError {
    pub fn new(option: &str, value: String, allowed: &str) -> Self {
        Self {
            option: option.to_string(),
            value,
            allowed: allowed.to_string(),
        }
    }
}

/// Longest game in cycles (100 000 cycles of 200 ms are 5.6 hours). The bound
/// keeps every guideline count inside a u32 and bounds the size of a replay.
pub const MAX_CYCLES: u32 = 100_000;

/// How an option is stored, which decides how its range is checked.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OptionKind {
    /// A whole number (usize or u32).
    Integer,
    /// An f32: the bounds are compared in f32 (they are all exactly representable).
    F32,
    /// An f64.
    F64,
}

/// The accepted range of one numeric option: what [`MatchConfig::validate`]
/// enforces, what the README's config table documents and what the property
/// tests sample. Inside these ranges no game can panic or produce a
/// non-finite observation, reward or fitness (`tests/config_limits.rs`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OptionRange {
    /// Dotted name, as in JSON and in errors: `physics.dash_power_rate`.
    pub option: &'static str,
    pub kind: OptionKind,
    pub min: f64,
    /// The minimum itself is not allowed (`> min` instead of `>= min`).
    pub min_exclusive: bool,
    pub max: f64,
    /// Unit of the value, empty for plain numbers.
    pub unit: &'static str,
}

const fn int(option: &'static str, min: f64, max: f64, unit: &'static str) -> OptionRange {
    OptionRange {
        option,
        kind: OptionKind::Integer,
        min,
        min_exclusive: false,
        max,
        unit,
    }
}

/// An f32 in [min, max], or in (min, max] when `open`.
const fn real(
    option: &'static str,
    min: f64,
    open: bool,
    max: f64,
    unit: &'static str,
) -> OptionRange {
    OptionRange {
        option,
        kind: OptionKind::F32,
        min,
        min_exclusive: open,
        max,
        unit,
    }
}

/// An f64 in the closed range [min, max].
const fn float(option: &'static str, min: f64, max: f64, unit: &'static str) -> OptionRange {
    OptionRange {
        option,
        kind: OptionKind::F64,
        min,
        min_exclusive: false,
        max,
        unit,
    }
}

/// A fitness weight, in points.
const fn weight(option: &'static str, min: f64, max: f64) -> OptionRange {
    float(option, min, max, "points")
}

const U32_MAX: f64 = u32::MAX as f64;

/// Every numeric option and its range. The bounds are generous (10 to 1000
/// times the rcssserver defaults) but finite, so positions, speeds and their
/// squares stay far inside f32, and the largest fitness gain of one cycle
/// divided by the smallest goal weight (the reward) stays below about 1e22.
/// `field.goal_half_width` must also be at most half of `field.width`.
pub const OPTION_RANGES: [OptionRange; 40] = [
    int(
        "players_per_team",
        1.0,
        MAX_PLAYERS_PER_TEAM as f64,
        "players",
    ),
    int("max_cycles", 1.0, MAX_CYCLES as f64, "cycles"),
    int("cycle_ms", 1.0, 60_000.0, "ms"),
    real("start_jitter", 0.0, false, 1_000.0, "m"),
    real("max_distance", 0.0, true, 10_000.0, "m"),
    real("field.length", 1.0, false, 1_000.0, "m"),
    real("field.width", 1.0, false, 1_000.0, "m"),
    real("field.goal_half_width", 0.0, true, 500.0, "m"),
    real("field.player_margin", 0.0, false, 1_000.0, "m"),
    real("physics.player_size", 0.0, true, 10.0, "m"),
    real("physics.ball_size", 0.0, true, 10.0, "m"),
    real("physics.player_decay", 0.0, false, 1.0, "per cycle"),
    real("physics.ball_decay", 0.0, false, 1.0, "per cycle"),
    real("physics.player_speed_max", 0.0, true, 100.0, "m/cycle"),
    real("physics.player_accel_max", 0.0, true, 100.0, "m/cycle^2"),
    real(
        "physics.dash_power_rate",
        0.0,
        true,
        10.0,
        "m/cycle^2 per power",
    ),
    real("physics.inertia_moment", 0.0, false, 1_000.0, ""),
    real(
        "physics.kick_power_rate",
        0.0,
        true,
        10.0,
        "m/cycle^2 per power",
    ),
    real("physics.kickable_margin", 0.0, true, 10.0, "m"),
    real("physics.ball_accel_max", 0.0, true, 100.0, "m/cycle^2"),
    real("physics.ball_speed_max", 0.0, true, 100.0, "m/cycle"),
    real("physics.max_power", 0.0, true, 1_000.0, "power"),
    real("physics.max_moment", 0.0, true, 180.0, "degrees"),
    real("physics.player_rand", 0.0, false, 1.0, ""),
    real("physics.ball_rand", 0.0, false, 1.0, ""),
    weight("fitness.coverage_weight", 0.0, 1e12),
    weight("fitness.near_ball_weight", 0.0, 1e12),
    weight("fitness.kick_weight", 0.0, 1e12),
    weight("fitness.ball_towards_goal_weight", 0.0, 1e12),
    weight("fitness.goal_weight", 1e-6, 1e12),
    int("fitness.coverage_every", 1.0, U32_MAX, "cycles"),
    int("fitness.near_ball_every", 1.0, U32_MAX, "cycles"),
    int("fitness.ball_towards_goal_every", 1.0, U32_MAX, "cycles"),
    int("fitness.coverage_grid", 1.0, 64.0, "cells per side"),
    int("fitness.kick_cap", 0.0, U32_MAX, "kicks"),
    OptionRange {
        option: "fitness.out_kick_value",
        kind: OptionKind::F64,
        min: 0.0,
        min_exclusive: false,
        max: 1.0,
        unit: "",
    },
    float("shaping.ball_progress", -1e3, 1e3, "reward"),
    float("shaping.ball_approach", -1e3, 1e3, "reward"),
    float("shaping.player_approach", -1e3, 1e3, "reward"),
    float("shaping.gamma", 0.0, 1.0, ""),
];

/// A bound as a person writes it: 100000, 0.5, 1e12, 1e-6.
pub fn format_number(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e6).contains(&a) || !v.is_finite() {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

impl OptionRange {
    /// The range of `option` (a dotted name), if it is a numeric option.
    pub fn of(option: &str) -> Option<&'static OptionRange> {
        OPTION_RANGES.iter().find(|r| r.option == option)
    }

    /// The allowed values in words, as errors and the README give them.
    pub fn describe(&self) -> String {
        let unit = if self.unit.is_empty() {
            String::new()
        } else {
            format!(" ({})", self.unit)
        };
        match self.kind {
            OptionKind::Integer => format!(
                "an integer in {}..={}{unit}",
                format_number(self.min),
                // u32::MAX written out: 4294967295 is what a user types.
                if self.max == U32_MAX {
                    u32::MAX.to_string()
                } else {
                    format_number(self.max)
                }
            ),
            _ => format!(
                "a number in {}{}, {}]{unit}",
                if self.min_exclusive { "(" } else { "[" },
                format_number(self.min),
                format_number(self.max)
            ),
        }
    }

    /// Whether `value` lies in the range. NaN never does.
    pub fn contains(&self, value: f64) -> bool {
        let (v, lo, hi) = match self.kind {
            // Compared in f32 so that an f32 field can hold its bounds exactly.
            OptionKind::F32 => (
                value as f32 as f64,
                self.min as f32 as f64,
                self.max as f32 as f64,
            ),
            _ => (value, self.min, self.max),
        };
        let above = if self.min_exclusive { v > lo } else { v >= lo };
        above && v <= hi
    }
}

fn range_of(option: &str) -> &'static OptionRange {
    OptionRange::of(option)
        .unwrap_or_else(|| panic!("option {option} has no entry in OPTION_RANGES"))
}

/// The first numeric option of a parsed JSON config that is out of its range.
fn range_error_in(v: &serde_json::Value) -> Option<ConfigError> {
    OPTION_RANGES.iter().find_map(|r| {
        let n = v.pointer(&format!("/{}", r.option.replace('.', "/")))?;
        let x = n.as_f64()?;
        (!r.contains(x)).then(|| ConfigError::new(r.option, format_number(x), &r.describe()))
    })
}

/// Checks an f64 `value` against the range of `option` in [`OPTION_RANGES`].
fn check(option: &str, value: f64) -> Result<(), ConfigError> {
    let range = range_of(option);
    if range.contains(value) {
        Ok(())
    } else {
        Err(ConfigError::new(
            option,
            format_number(value),
            &range.describe(),
        ))
    }
}

/// Checks an f32 `value`; the error shows it as the f32 it is (3e38, not 3.0000000054977558e38).
fn check_f32(option: &str, value: f32) -> Result<(), ConfigError> {
    let range = range_of(option);
    if range.contains(value as f64) {
        Ok(())
    } else {
        Err(ConfigError::new(option, show_f32(value), &range.describe()))
    }
}

/// An f32 in its shortest form, in the style of [`format_number`].
fn show_f32(v: f32) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e6).contains(&a) || !v.is_finite() {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// Checks a whole-number `value`; the error shows it in full.
fn check_int(option: &str, value: u64) -> Result<(), ConfigError> {
    let range = range_of(option);
    if range.contains(value as f64) {
        Ok(())
    } else {
        Err(ConfigError::new(
            option,
            value.to_string(),
            &range.describe(),
        ))
    }
}

impl MatchConfig {
    /// Parses a JSON config; missing keys take their defaults, unknown keys are an error.
    pub fn from_json(text: &str) -> Result<Self, ConfigError> {
        let not_config =
            |what: String| ConfigError::new("config", what, "a JSON object of MatchConfig fields");
        // serde reads a struct from a JSON array too (`[5]` would set players_per_team).
        if !text.trim_start().starts_with('{') {
            let what = match serde_json::from_str::<serde_json::Value>(text) {
                Ok(serde_json::Value::Array(_)) => "a JSON array".to_string(),
                Ok(other) => format!("the JSON value {other:.40}"),
                Err(e) => e.to_string(),
            };
            return Err(not_config(what));
        }
        let config: Self = serde_json::from_str(text).map_err(|e| {
            // A number too large for its f32 field fails in the parser, which names
            // no field: look for the option out of range.
            serde_json::from_str::<serde_json::Value>(text)
                .ok()
                .and_then(|v| range_error_in(&v))
                .unwrap_or_else(|| not_config(e.to_string()))
        })?;
        config.validate()?;
        Ok(config)
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a MatchConfig always serializes")
    }

    /// Checks every value against its range in [`OPTION_RANGES`] (and the
    /// goal mouth against the field width). The error names the first option
    /// out of range, its value and the allowed range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_int("players_per_team", self.players_per_team as u64)?;
        check_int("max_cycles", self.max_cycles as u64)?;
        check_int("cycle_ms", self.cycle_ms as u64)?;
        check_f32("start_jitter", self.start_jitter)?;
        check_f32("max_distance", self.max_distance)?;
        let f = &self.field;
        for (name, value) in [
            ("field.length", f.length),
            ("field.width", f.width),
            ("field.goal_half_width", f.goal_half_width),
            ("field.player_margin", f.player_margin),
        ] {
            check_f32(name, value)?;
        }
        if f.goal_half_width > f.half_width() {
            return Err(ConfigError::new(
                "field.goal_half_width",
                show_f32(f.goal_half_width),
                &format!(
                    "at most half the field width ({})",
                    show_f32(f.half_width())
                ),
            ));
        }
        let p = &self.physics;
        for (name, value) in [
            ("physics.player_size", p.player_size),
            ("physics.ball_size", p.ball_size),
            ("physics.player_decay", p.player_decay),
            ("physics.ball_decay", p.ball_decay),
            ("physics.player_speed_max", p.player_speed_max),
            ("physics.player_accel_max", p.player_accel_max),
            ("physics.dash_power_rate", p.dash_power_rate),
            ("physics.inertia_moment", p.inertia_moment),
            ("physics.kick_power_rate", p.kick_power_rate),
            ("physics.kickable_margin", p.kickable_margin),
            ("physics.ball_accel_max", p.ball_accel_max),
            ("physics.ball_speed_max", p.ball_speed_max),
            ("physics.max_power", p.max_power),
            ("physics.max_moment", p.max_moment),
            ("physics.player_rand", p.player_rand),
            ("physics.ball_rand", p.ball_rand),
        ] {
            check_f32(name, value)?;
        }
        let w = &self.fitness;
        for (name, value) in [
            ("fitness.coverage_weight", w.coverage_weight),
            ("fitness.near_ball_weight", w.near_ball_weight),
            ("fitness.kick_weight", w.kick_weight),
            (
                "fitness.ball_towards_goal_weight",
                w.ball_towards_goal_weight,
            ),
            ("fitness.goal_weight", w.goal_weight),
            ("fitness.out_kick_value", w.out_kick_value),
            ("shaping.ball_progress", self.shaping.ball_progress),
            ("shaping.ball_approach", self.shaping.ball_approach),
            ("shaping.player_approach", self.shaping.player_approach),
            ("shaping.gamma", self.shaping.gamma),
        ] {
            check(name, value)?;
        }
        for (name, value) in [
            ("fitness.coverage_every", w.coverage_every),
            ("fitness.near_ball_every", w.near_ball_every),
            ("fitness.ball_towards_goal_every", w.ball_towards_goal_every),
            ("fitness.coverage_grid", w.coverage_grid),
            ("fitness.kick_cap", w.kick_cap),
        ] {
            check_int(name, value as u64)?;
        }
        self.validate_scenario_parts()
    }

    /// The away team's size, the start positions and the episode rules.
    fn validate_scenario_parts(&self) -> Result<(), ConfigError> {
        if let Some(away) = self.away_players_per_team {
            if !(1..=MAX_PLAYERS_PER_TEAM).contains(&away) {
                return Err(ConfigError::new(
                    "away_players_per_team",
                    away.to_string(),
                    &format!(
                        "an integer in 1..={MAX_PLAYERS_PER_TEAM} (players), or null for \
                         as many as players_per_team"
                    ),
                ));
            }
        }
        let Some(start) = &self.start else {
            return Ok(());
        };
        let (hl, hw) = (self.field.half_length(), self.field.half_width());
        let on_field = format!(
            "a point (x, y) on the field: |x| <= {} and |y| <= {}",
            show_f32(hl),
            show_f32(hw)
        );
        let inside = |p: &[f32; 2]| {
            p[0].is_finite() && p[1].is_finite() && p[0].abs() <= hl && p[1].abs() <= hw
        };
        let sizes = self.team_sizes();
        for (name, spots, size, by) in [
            ("start.home", &start.home, sizes[0], "players_per_team"),
            ("start.away", &start.away, sizes[1], "away_players_per_team"),
        ] {
            if spots.len() != size {
                return Err(ConfigError::new(
                    name,
                    format!("{} positions", spots.len()),
                    &format!("one (x, y) per player: {size} (`{by}`)"),
                ));
            }
            if let Some(k) = spots.iter().position(|p| !inside(p)) {
                let p = spots[k];
                return Err(ConfigError::new(
                    &format!("{name}[{k}]"),
                    format!("({}, {})", show_f32(p[0]), show_f32(p[1])),
                    &on_field,
                ));
            }
        }
        if !inside(&start.ball) {
            let p = start.ball;
            return Err(ConfigError::new(
                "start.ball",
                format!("({}, {})", show_f32(p[0]), show_f32(p[1])),
                &on_field,
            ));
        }
        let jitter = start.ball_jitter;
        if !(jitter.is_finite() && (0.0..=1_000.0).contains(&jitter)) {
            return Err(ConfigError::new(
                "start.ball_jitter",
                show_f32(jitter),
                "a number in [0, 1000] (m)",
            ));
        }
        Ok(())
    }

    /// The side a learner always plays: `episode.learner` once the episode
    /// rules are not the paper's (a scenario); None in the paper's game, where
    /// trainers alternate the sides.
    pub fn learner_side(&self) -> Option<Side> {
        (!self.episode.is_default()).then_some(self.episode.learner)
    }

    /// Players of home and away: `players_per_team` each unless
    /// `away_players_per_team` gives away another size.
    pub fn team_sizes(&self) -> [usize; 2] {
        [
            self.players_per_team,
            self.away_players_per_team.unwrap_or(self.players_per_team),
        ]
    }

    /// Number of players on the field (both teams): home's come first, so
    /// player i is home exactly when i < `players_per_team`.
    pub fn num_players(&self) -> usize {
        let [home, away] = self.team_sizes();
        home + away
    }

    /// Name of player `index` in match order: `home_0..`, then `away_0..`.
    pub fn agent_name(&self, index: usize) -> String {
        let n = self.players_per_team;
        if index < n {
            format!("home_{index}")
        } else {
            format!("away_{}", index - n)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_spec() {
        let c = MatchConfig::default();
        c.validate().unwrap();
        assert_eq!(c.players_per_team, 11);
        assert_eq!(c.max_cycles, 300);
        assert_eq!(c.field.half_length(), 52.5);
        assert_eq!(c.field.half_width(), 34.0);
        assert_eq!(c.physics.kick_power_rate, 0.027);
        assert_eq!(c.fitness.goal_weight, 1e7);
    }

    #[test]
    fn strict_hierarchy_of_default_weights() {
        // Each weight exceeds the most that all lower guidelines can earn in a default game.
        let f = FitnessConfig::default();
        let cycles = 300u32;
        let grid = (f.coverage_grid * f.coverage_grid) as f64;
        let coverage = grid * (cycles / f.coverage_every) as f64 * f.coverage_weight;
        let near = (cycles / f.near_ball_every) as f64 * f.near_ball_weight;
        let kicks = f.kick_cap as f64 * f.kick_weight;
        let towards = (cycles / f.ball_towards_goal_every) as f64 * f.ball_towards_goal_weight;
        assert!(f.near_ball_weight > coverage);
        assert!(f.kick_weight > coverage + near);
        assert!(f.ball_towards_goal_weight > coverage + near + kicks);
        assert!(f.goal_weight > coverage + near + kicks + towards);
    }

    #[test]
    fn json_unknown_keys_and_ranges_rejected() {
        let err = MatchConfig::from_json(r#"{"players_per_tem": 3}"#).unwrap_err();
        assert!(err.to_string().contains("players_per_tem"), "{err}");
        let err = MatchConfig::from_json(r#"{"players_per_team": 31}"#).unwrap_err();
        assert_eq!(err.option, "players_per_team");
        let c = MatchConfig::from_json(r#"{"players_per_team": 3, "reward_mode": "zero_sum"}"#)
            .unwrap();
        assert_eq!(c.players_per_team, 3);
        assert_eq!(c.reward_mode, RewardMode::ZeroSum);
        assert_eq!(MatchConfig::from_json(&c.to_json()).unwrap(), c);
    }

    /// The JSON config with one dotted option set to `value`.
    fn with(option: &str, value: serde_json::Value) -> String {
        let mut v = serde_json::to_value(MatchConfig::default()).unwrap();
        *v.pointer_mut(&format!("/{}", option.replace('.', "/")))
            .unwrap_or_else(|| panic!("{option} is not a config field")) = value;
        v.to_string()
    }

    #[test]
    fn every_numeric_option_has_a_range() {
        // Walk the default config's JSON: each number is an option with a range, and back.
        fn leaves(prefix: &str, v: &serde_json::Value, out: &mut Vec<String>) {
            for (k, x) in v.as_object().unwrap() {
                let name = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                match x {
                    serde_json::Value::Object(_) => leaves(&name, x, out),
                    serde_json::Value::Number(_) => out.push(name),
                    _ => {}
                }
            }
        }
        let mut numeric = Vec::new();
        leaves(
            "",
            &serde_json::to_value(MatchConfig::default()).unwrap(),
            &mut numeric,
        );
        numeric.sort();
        let mut ranged: Vec<String> = OPTION_RANGES.iter().map(|r| r.option.to_string()).collect();
        ranged.sort();
        assert_eq!(numeric, ranged);
        // The defaults lie inside their ranges.
        MatchConfig::default().validate().unwrap();
    }

    #[test]
    fn the_attack_configs_are_refused_with_option_value_and_range() {
        // The configs of issue 15 that broke the simulator, with the whole message.
        let cases = [
            (
                "start_jitter",
                serde_json::json!(3e38),
                "invalid config option `start_jitter` = 3e38: expected a number in [0, 1000] (m)",
            ),
            (
                "physics.dash_power_rate",
                serde_json::json!(3e38),
                "invalid config option `physics.dash_power_rate` = 3e38: expected a number in (0, 10] (m/cycle^2 per power)",
            ),
            (
                "fitness.goal_weight",
                serde_json::json!(1e-38),
                "invalid config option `fitness.goal_weight` = 1e-38: expected a number in [1e-6, 1e12] (points)",
            ),
            (
                "max_cycles",
                serde_json::json!(100_001),
                "invalid config option `max_cycles` = 100001: expected an integer in 1..=100000 (cycles)",
            ),
            (
                "fitness.coverage_every",
                serde_json::json!(0),
                "invalid config option `fitness.coverage_every` = 0: expected an integer in 1..=4294967295 (cycles)",
            ),
        ];
        for (option, value, message) in cases {
            let err = MatchConfig::from_json(&with(option, value)).unwrap_err();
            assert_eq!(err.to_string(), message);
            assert_eq!(err.option, option);
        }
        // Too large for an f32: the parser refuses it, the error still names the option.
        let err = MatchConfig::from_json(r#"{"physics": {"ball_rand": 1e39}}"#).unwrap_err();
        assert_eq!(
            err.to_string(),
            "invalid config option `physics.ball_rand` = 1e39: expected a number in [0, 1]"
        );
        // A JSON array is not a config (serde would read `[5]` as players_per_team = 5).
        let err = MatchConfig::from_json("[5]").unwrap_err();
        assert_eq!(
            err.to_string(),
            "invalid config option `config` = a JSON array: expected a JSON object of MatchConfig fields"
        );
        let err = MatchConfig::from_json(&with("field.goal_half_width", serde_json::json!(40.0)))
            .unwrap_err();
        assert_eq!(
            err.to_string(),
            "invalid config option `field.goal_half_width` = 40: expected at most half the field width (34)"
        );
    }

    #[test]
    fn each_range_accepts_its_ends_and_refuses_just_outside() {
        for r in OPTION_RANGES {
            let json = |v: f64| match r.kind {
                OptionKind::Integer => serde_json::json!(v as u64),
                _ => serde_json::json!(v),
            };
            let ok = |v: f64| {
                let mut cfg: serde_json::Value =
                    serde_json::from_str(&with(r.option, json(v))).unwrap();
                // The goal mouth is also checked against the width: keep the two apart.
                match r.option {
                    "field.goal_half_width" => cfg["field"]["width"] = serde_json::json!(1000.0),
                    "field.width" => cfg["field"]["goal_half_width"] = serde_json::json!(0.25),
                    _ => {}
                }
                MatchConfig::from_json(&cfg.to_string())
            };
            let lowest = if r.min_exclusive {
                match r.kind {
                    OptionKind::F32 => f32::from_bits(1) as f64, // smallest positive f32
                    _ => f64::from_bits(1),
                }
            } else {
                r.min
            };
            for v in [lowest, r.max] {
                ok(v).unwrap_or_else(|e| panic!("{} = {v} refused: {e}", r.option));
            }
            let mut outside = vec![r.max * 2.0 + 1.0];
            if r.min_exclusive {
                outside.push(r.min);
            } else if r.min > 0.0 || r.kind != OptionKind::Integer {
                outside.push(r.min - 1.0);
            }
            if r.kind != OptionKind::Integer {
                outside.push(-1e300);
            }
            for v in outside {
                if r.kind == OptionKind::Integer && (v < 0.0 || v > u32::MAX as f64) {
                    // Not representable in a u32: the JSON parser refuses it (tested in fuzz_files).
                    continue;
                }
                let err = ok(v).expect_err(&format!("{} = {v} accepted", r.option));
                assert_eq!(err.option, r.option);
                assert_eq!(err.allowed, r.describe(), "{}", r.option);
            }
        }
        // NaN and infinity never pass a range (they cannot come through JSON, only from code).
        for v in [f32::NAN, f32::INFINITY] {
            let c = MatchConfig {
                start_jitter: v,
                ..Default::default()
            };
            assert_eq!(c.validate().unwrap_err().option, "start_jitter");
        }
    }

    #[test]
    fn the_default_json_has_no_scenario_keys() {
        // The paper's config serializes exactly as before the scenarios existed.
        let v: serde_json::Value = serde_json::from_str(&MatchConfig::default().to_json()).unwrap();
        let keys: Vec<&String> = v.as_object().unwrap().keys().collect();
        assert_eq!(keys.len(), 12, "{keys:?}");
        for k in ["away_players_per_team", "start", "episode"] {
            assert!(v.get(k).is_none(), "{k}");
        }
    }

    #[test]
    fn scenario_parts_are_checked_with_what_is_allowed() {
        let c = MatchConfig::from_json(r#"{"players_per_team": 3, "away_players_per_team": 1}"#)
            .unwrap();
        assert_eq!(c.team_sizes(), [3, 1]);
        assert_eq!(c.num_players(), 4);
        assert_eq!(MatchConfig::from_json(&c.to_json()).unwrap(), c);
        let cases = [
            (
                r#"{"away_players_per_team": 0}"#,
                "invalid config option `away_players_per_team` = 0: expected an integer in 1..=30 (players), or null for as many as players_per_team",
            ),
            (
                r#"{"players_per_team": 2, "start": {"home": [[0, 0]], "away": [[1, 1], [2, 2]]}}"#,
                "invalid config option `start.home` = 1 positions: expected one (x, y) per player: 2 (`players_per_team`)",
            ),
            (
                r#"{"players_per_team": 1, "start": {"home": [[60, 0]], "away": [[1, 1]]}}"#,
                "invalid config option `start.home[0]` = (60, 0): expected a point (x, y) on the field: |x| <= 52.5 and |y| <= 34",
            ),
            (
                r#"{"players_per_team": 1, "start": {"home": [[0, 0]], "away": [[1, 1]], "ball": [0, -35]}}"#,
                "invalid config option `start.ball` = (0, -35): expected a point (x, y) on the field: |x| <= 52.5 and |y| <= 34",
            ),
            (
                r#"{"players_per_team": 1, "start": {"home": [[0, 0]], "away": [[1, 1]], "ball_jitter": -1}}"#,
                "invalid config option `start.ball_jitter` = -1: expected a number in [0, 1000] (m)",
            ),
        ];
        for (json, message) in cases {
            assert_eq!(
                MatchConfig::from_json(json).unwrap_err().to_string(),
                message
            );
        }
        // A typo inside the new sections is refused too.
        let err = MatchConfig::from_json(r#"{"episode": {"end_on_gaol": true}}"#).unwrap_err();
        assert!(err.to_string().contains("end_on_gaol"), "{err}");
        let err = MatchConfig::from_json(r#"{"episode": {"learner": "left"}}"#).unwrap_err();
        assert!(
            err.to_string().contains("home") && err.to_string().contains("away"),
            "{err}"
        );
    }
}
