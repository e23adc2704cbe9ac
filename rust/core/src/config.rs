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

/// Everything that defines a match. Same config, seed and actions: same game.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MatchConfig {
    /// Players in each team, 1..=30.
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

fn positive(option: &str, value: f32) -> Result<(), ConfigError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ConfigError::new(
            option,
            value.to_string(),
            "a finite number > 0",
        ))
    }
}

fn non_negative(option: &str, value: f64) -> Result<(), ConfigError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(ConfigError::new(
            option,
            value.to_string(),
            "a finite number >= 0",
        ))
    }
}

fn unit_interval(option: &str, value: f32) -> Result<(), ConfigError> {
    if (0.0..=1.0).contains(&value) {
        Ok(())
    } else {
        Err(ConfigError::new(
            option,
            value.to_string(),
            "a number in [0, 1]",
        ))
    }
}

fn at_least_one(option: &str, value: u32) -> Result<(), ConfigError> {
    if value >= 1 {
        Ok(())
    } else {
        Err(ConfigError::new(
            option,
            value.to_string(),
            "an integer >= 1",
        ))
    }
}

impl MatchConfig {
    /// Parses a JSON config; missing keys take their defaults, unknown keys are an error.
    pub fn from_json(text: &str) -> Result<Self, ConfigError> {
        let config: Self = serde_json::from_str(text).map_err(|e| {
            ConfigError::new(
                "config",
                e.to_string(),
                "a JSON object of MatchConfig fields",
            )
        })?;
        config.validate()?;
        Ok(config)
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a MatchConfig always serializes")
    }

    /// Checks every value against its allowed range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if !(1..=MAX_PLAYERS_PER_TEAM).contains(&self.players_per_team) {
            return Err(ConfigError::new(
                "players_per_team",
                self.players_per_team.to_string(),
                "an integer in 1..=30",
            ));
        }
        at_least_one("max_cycles", self.max_cycles)?;
        at_least_one("cycle_ms", self.cycle_ms)?;
        let f = &self.field;
        positive("field.length", f.length)?;
        positive("field.width", f.width)?;
        positive("field.goal_half_width", f.goal_half_width)?;
        if f.goal_half_width > f.half_width() {
            return Err(ConfigError::new(
                "field.goal_half_width",
                f.goal_half_width.to_string(),
                "at most half the field width",
            ));
        }
        non_negative("field.player_margin", f.player_margin as f64)?;
        let p = &self.physics;
        for (name, value) in [
            ("physics.player_size", p.player_size),
            ("physics.ball_size", p.ball_size),
            ("physics.player_speed_max", p.player_speed_max),
            ("physics.player_accel_max", p.player_accel_max),
            ("physics.dash_power_rate", p.dash_power_rate),
            ("physics.kick_power_rate", p.kick_power_rate),
            ("physics.kickable_margin", p.kickable_margin),
            ("physics.ball_accel_max", p.ball_accel_max),
            ("physics.ball_speed_max", p.ball_speed_max),
            ("physics.max_power", p.max_power),
            ("physics.max_moment", p.max_moment),
        ] {
            positive(name, value)?;
        }
        unit_interval("physics.player_decay", p.player_decay)?;
        unit_interval("physics.ball_decay", p.ball_decay)?;
        non_negative("physics.inertia_moment", p.inertia_moment as f64)?;
        unit_interval("physics.player_rand", p.player_rand)?;
        unit_interval("physics.ball_rand", p.ball_rand)?;
        let w = &self.fitness;
        for (name, value) in [
            ("fitness.coverage_weight", w.coverage_weight),
            ("fitness.near_ball_weight", w.near_ball_weight),
            ("fitness.kick_weight", w.kick_weight),
            (
                "fitness.ball_towards_goal_weight",
                w.ball_towards_goal_weight,
            ),
        ] {
            non_negative(name, value)?;
        }
        if !(w.goal_weight.is_finite() && w.goal_weight > 0.0) {
            return Err(ConfigError::new(
                "fitness.goal_weight",
                w.goal_weight.to_string(),
                "a finite number > 0 (rewards are scaled by it)",
            ));
        }
        at_least_one("fitness.coverage_every", w.coverage_every)?;
        at_least_one("fitness.near_ball_every", w.near_ball_every)?;
        at_least_one("fitness.ball_towards_goal_every", w.ball_towards_goal_every)?;
        if !(1..=64).contains(&w.coverage_grid) {
            return Err(ConfigError::new(
                "fitness.coverage_grid",
                w.coverage_grid.to_string(),
                "an integer in 1..=64",
            ));
        }
        if !(0.0..=1.0).contains(&w.out_kick_value) {
            return Err(ConfigError::new(
                "fitness.out_kick_value",
                w.out_kick_value.to_string(),
                "a number in [0, 1]",
            ));
        }
        if !(self.start_jitter.is_finite() && self.start_jitter >= 0.0) {
            return Err(ConfigError::new(
                "start_jitter",
                self.start_jitter.to_string(),
                "a finite number of metres >= 0",
            ));
        }
        positive("max_distance", self.max_distance)?;
        Ok(())
    }

    /// Number of players on the field (both teams).
    pub fn num_players(&self) -> usize {
        2 * self.players_per_team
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
}
