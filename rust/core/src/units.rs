//! The layout and units of a player's 13 inputs and 4 outputs (SPEC 2 and 3), written once.
//!
//! Raw units are the paper's: metres, degrees and a border count for the
//! inputs; dash and kick power in [-100, 100] and [0, 100], turn and kick
//! direction in degrees for the outputs. Normalized units are [0, 1] or
//! [-1, 1]. The sensors, the match, the binding and through it the Python
//! package all convert with the functions of this module.

use thiserror::Error;

/// Inputs per player.
pub const OBS_SIZE: usize = 13;

/// Outputs per player: dash, turn, kick power, kick direction.
pub const ACTION_SIZE: usize = 4;

/// Index of each input in a player's observation row.
pub mod index {
    pub const BALL_DISTANCE: usize = 0;
    pub const BALL_DIRECTION: usize = 1;
    pub const TEAMMATE_SECTOR_1: usize = 2;
    pub const TEAMMATE_SECTOR_2: usize = 3;
    pub const TEAMMATE_SECTOR_3: usize = 4;
    pub const OPPONENT_SECTOR_1: usize = 5;
    pub const OPPONENT_SECTOR_2: usize = 6;
    pub const OPPONENT_SECTOR_3: usize = 7;
    pub const BORDERS_SEEN: usize = 8;
    pub const BORDER_DISTANCE: usize = 9;
    pub const OWN_GOAL_DISTANCE: usize = 10;
    pub const OPPONENT_GOAL_DISTANCE: usize = 11;
    pub const OPPONENT_GOAL_DIRECTION: usize = 12;
}

/// Index of each output in a player's action row.
pub mod action {
    pub const DASH: usize = 0;
    pub const TURN: usize = 1;
    pub const KICK_POWER: usize = 2;
    pub const KICK_DIRECTION: usize = 3;
}

/// Names of the 13 inputs, in order (for docs, plots and Python).
pub const OBS_NAMES: [&str; OBS_SIZE] = [
    "ball_distance",
    "ball_direction",
    "teammate_sector_1",
    "teammate_sector_2",
    "teammate_sector_3",
    "opponent_sector_1",
    "opponent_sector_2",
    "opponent_sector_3",
    "borders_seen",
    "border_distance",
    "own_goal_distance",
    "opponent_goal_distance",
    "opponent_goal_direction",
];

/// Names of the 4 outputs, in order.
pub const ACTION_NAMES: [&str; ACTION_SIZE] = ["dash", "turn", "kick_power", "kick_direction"];

/// Which inputs are distances, angles or the border count (for normalization and bounds).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputKind {
    Distance,
    Angle,
    Borders,
}

pub const OBS_KINDS: [InputKind; OBS_SIZE] = {
    use InputKind::*;
    [
        Distance, Angle, Distance, Distance, Distance, Distance, Distance, Distance, Borders,
        Distance, Distance, Distance, Angle,
    ]
};

/// Raw action bounds: (low, high) of dash, turn, kick power, kick direction.
pub const RAW_ACTION_BOUNDS: [(f32, f32); ACTION_SIZE] = [
    (-100.0, 100.0),
    (-180.0, 180.0),
    (0.0, 100.0),
    (-180.0, 180.0),
];

/// Raw-unit bounds of each input: (low, high).
pub fn raw_bounds(max_distance: f32) -> [(f32, f32); OBS_SIZE] {
    OBS_KINDS.map(|k| match k {
        InputKind::Distance => (0.0, max_distance),
        InputKind::Angle => (-180.0, 180.0),
        InputKind::Borders => (0.0, 2.0),
    })
}

/// Bounds after `normalize`: distances [0,1], angles [-1,1], borders [0,1].
pub fn normalized_bounds() -> [(f32, f32); OBS_SIZE] {
    OBS_KINDS.map(|k| match k {
        InputKind::Angle => (-1.0, 1.0),
        _ => (0.0, 1.0),
    })
}

/// One normalized unit of an input in raw units: D_MAX, 180 degrees or 2 borders.
#[inline]
fn input_scale(kind: InputKind, max_distance: f32) -> f32 {
    match kind {
        InputKind::Distance => max_distance,
        InputKind::Angle => 180.0,
        InputKind::Borders => 2.0,
    }
}

#[inline]
fn normalize_observation_row(row: &mut [f32], max_distance: f32) {
    for (value, kind) in row.iter_mut().zip(OBS_KINDS) {
        *value /= input_scale(kind, max_distance);
    }
}

#[inline]
fn denormalize_observation_row(row: &mut [f32], max_distance: f32) {
    for (value, kind) in row.iter_mut().zip(OBS_KINDS) {
        *value *= input_scale(kind, max_distance);
    }
}

/// Raw outputs to [-1, 1] each (the inverse of SPEC 3), clamped to [-1, 1].
#[inline]
fn normalize_action_row(a: &mut [f32]) {
    use action::*;
    a[DASH] = (a[DASH] / 100.0).clamp(-1.0, 1.0);
    a[TURN] = (a[TURN] / 180.0).clamp(-1.0, 1.0);
    a[KICK_POWER] = (a[KICK_POWER] / 50.0 - 1.0).clamp(-1.0, 1.0);
    a[KICK_DIRECTION] = (a[KICK_DIRECTION] / 180.0).clamp(-1.0, 1.0);
}

/// Normalized outputs (clamped to [-1, 1] first) to raw units, SPEC 3: dash*100,
/// turn*180, kick power (a+1)*50, kick direction*180.
#[inline]
fn denormalize_action_row(a: &mut [f32]) {
    use action::*;
    a[DASH] = a[DASH].clamp(-1.0, 1.0) * 100.0;
    a[TURN] = a[TURN].clamp(-1.0, 1.0) * 180.0;
    a[KICK_POWER] = (a[KICK_POWER].clamp(-1.0, 1.0) + 1.0) * 50.0;
    a[KICK_DIRECTION] = a[KICK_DIRECTION].clamp(-1.0, 1.0) * 180.0;
}

/// One raw observation row to [0,1] / [-1,1] in place: distances / D_MAX, angles / 180,
/// borders / 2 (SPEC 2).
#[inline]
pub fn normalize_observation(row: &mut [f32; OBS_SIZE], max_distance: f32) {
    normalize_observation_row(row, max_distance);
}

/// One normalized observation row back to raw units in place (inverse of
/// [`normalize_observation`]).
#[inline]
pub fn denormalize_observation(row: &mut [f32; OBS_SIZE], max_distance: f32) {
    denormalize_observation_row(row, max_distance);
}

/// One raw action to normalized units in place, each clamped to [-1, 1].
#[inline]
pub fn normalize_action(a: &mut [f32; ACTION_SIZE]) {
    normalize_action_row(a);
}

/// One normalized action to raw units in place; values outside [-1, 1] are clamped first.
#[inline]
pub fn denormalize_action(a: &mut [f32; ACTION_SIZE]) {
    denormalize_action_row(a);
}

/// Why a conversion of many rows was refused. A refused conversion changes nothing.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum UnitsError {
    #[error("{len} values are not whole rows of {row} ({what})")]
    NotWholeRows {
        len: usize,
        row: usize,
        what: &'static str,
    },
    #[error("max_distance is {0}, expected a finite number > 0 (D_MAX, default 140)")]
    MaxDistance(f32),
}

fn whole_rows(values: &[f32], row: usize, what: &'static str) -> Result<(), UnitsError> {
    if values.len().is_multiple_of(row) {
        Ok(())
    } else {
        Err(UnitsError::NotWholeRows {
            len: values.len(),
            row,
            what,
        })
    }
}

fn valid_max_distance(max_distance: f32) -> Result<(), UnitsError> {
    if max_distance.is_finite() && max_distance > 0.0 {
        Ok(())
    } else {
        Err(UnitsError::MaxDistance(max_distance))
    }
}

const OBS_WHAT: &str = "a player's 13 inputs";
const ACTION_WHAT: &str = "a player's 4 outputs: dash, turn, kick_power, kick_direction";

/// [`normalize_observation`] on every row of `values` (rows x 13, in place).
pub fn normalize_observations(values: &mut [f32], max_distance: f32) -> Result<(), UnitsError> {
    whole_rows(values, OBS_SIZE, OBS_WHAT)?;
    valid_max_distance(max_distance)?;
    for row in values.chunks_exact_mut(OBS_SIZE) {
        normalize_observation_row(row, max_distance);
    }
    Ok(())
}

/// [`denormalize_observation`] on every row of `values` (rows x 13, in place).
pub fn denormalize_observations(values: &mut [f32], max_distance: f32) -> Result<(), UnitsError> {
    whole_rows(values, OBS_SIZE, OBS_WHAT)?;
    valid_max_distance(max_distance)?;
    for row in values.chunks_exact_mut(OBS_SIZE) {
        denormalize_observation_row(row, max_distance);
    }
    Ok(())
}

/// [`normalize_action`] on every row of `values` (rows x 4, in place).
pub fn normalize_actions(values: &mut [f32]) -> Result<(), UnitsError> {
    whole_rows(values, ACTION_SIZE, ACTION_WHAT)?;
    for a in values.chunks_exact_mut(ACTION_SIZE) {
        normalize_action_row(a);
    }
    Ok(())
}

/// [`denormalize_action`] on every row of `values` (rows x 4, in place).
pub fn denormalize_actions(values: &mut [f32]) -> Result<(), UnitsError> {
    whole_rows(values, ACTION_SIZE, ACTION_WHAT)?;
    for a in values.chunks_exact_mut(ACTION_SIZE) {
        denormalize_action_row(a);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::index::*;
    use super::*;

    // Expected values are SPEC 2 and 3 worked by hand, not this module's formulas.

    #[test]
    fn actions_denormalize_as_spec_3_says() {
        // dash*100, turn*180, kick_power (a+1)*50, kick_direction*180.
        let mut a = [0.5, -0.25, 0.0, 1.0];
        denormalize_action(&mut a);
        assert_eq!(a, [50.0, -45.0, 50.0, 180.0]);
        let mut a = [-1.0, 1.0, -1.0, -0.5];
        denormalize_action(&mut a);
        assert_eq!(a, [-100.0, 180.0, 0.0, -90.0]);
        let mut a = [0.1, 0.0, 1.0, 0.0];
        denormalize_action(&mut a);
        assert_eq!(a, [10.0, 0.0, 100.0, 0.0]);
        // Outside [-1, 1]: clamped first, so the raw bounds are the extremes.
        let mut a = [3.0, -7.0, 2.0, -1.5];
        denormalize_action(&mut a);
        assert_eq!(a, [100.0, -180.0, 100.0, -180.0]);
    }

    #[test]
    fn actions_normalize_to_the_inverse_and_clamp() {
        let mut a = [50.0, -45.0, 50.0, 180.0];
        normalize_action(&mut a);
        assert_eq!(a, [0.5, -0.25, 0.0, 1.0]);
        let mut a = [-100.0, 90.0, 0.0, -36.0];
        normalize_action(&mut a);
        assert_eq!(a, [-1.0, 0.5, -1.0, -0.2]);
        // Beyond the raw bounds: clamped to [-1, 1].
        let mut a = [250.0, -400.0, 150.0, 200.0];
        normalize_action(&mut a);
        assert_eq!(a, [1.0, -1.0, 1.0, 1.0]);
    }

    #[test]
    fn observations_normalize_as_spec_2_says() {
        // Distances / D_MAX, angles (1 and 12) / 180, borders (8) / 2.
        let mut row = [0.0; OBS_SIZE];
        row[BALL_DISTANCE] = 70.0;
        row[BALL_DIRECTION] = -90.0;
        row[TEAMMATE_SECTOR_1..=OPPONENT_SECTOR_3].fill(140.0);
        row[BORDERS_SEEN] = 1.0;
        row[BORDER_DISTANCE] = 35.0;
        row[OWN_GOAL_DISTANCE] = 14.0;
        row[OPPONENT_GOAL_DISTANCE] = 105.0;
        row[OPPONENT_GOAL_DIRECTION] = 45.0;
        let raw = row;
        normalize_observation(&mut row, 140.0);
        let want = [
            0.5, -0.5, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.5, 0.25, 0.1, 0.75, 0.25,
        ];
        for (k, (got, want)) in row.iter().zip(want).enumerate() {
            assert!((got - want).abs() < 1e-6, "input {k}: {got} != {want}");
        }
        denormalize_observation(&mut row, 140.0);
        for (k, (got, want)) in row.iter().zip(raw).enumerate() {
            assert!((got - want).abs() < 1e-4, "input {k}: {got} != {want}");
        }
        // Another D_MAX scales the distances only.
        let mut row = raw;
        normalize_observation(&mut row, 70.0);
        assert_eq!(row[BALL_DISTANCE], 1.0);
        assert_eq!(row[BALL_DIRECTION], -0.5);
        assert_eq!(row[BORDERS_SEEN], 0.5);
    }

    #[test]
    fn the_kinds_name_the_angles_and_the_border_count() {
        let angles: Vec<usize> = (0..OBS_SIZE)
            .filter(|&k| OBS_KINDS[k] == InputKind::Angle)
            .collect();
        assert_eq!(angles, [BALL_DIRECTION, OPPONENT_GOAL_DIRECTION]);
        let borders: Vec<usize> = (0..OBS_SIZE)
            .filter(|&k| OBS_KINDS[k] == InputKind::Borders)
            .collect();
        assert_eq!(borders, [BORDERS_SEEN]);
        assert_eq!(OBS_NAMES[BORDERS_SEEN], "borders_seen");
        assert_eq!(ACTION_NAMES[action::KICK_POWER], "kick_power");
    }

    #[test]
    fn many_rows_convert_each_and_bad_input_changes_nothing() {
        let mut acts = [0.5, -0.25, 0.0, 1.0, -1.0, 1.0, -1.0, -0.5];
        denormalize_actions(&mut acts).unwrap();
        assert_eq!(acts, [50.0, -45.0, 50.0, 180.0, -100.0, 180.0, 0.0, -90.0]);
        normalize_actions(&mut acts).unwrap();
        assert_eq!(acts, [0.5, -0.25, 0.0, 1.0, -1.0, 1.0, -1.0, -0.5]);

        let mut five = [1.0; 5];
        let err = denormalize_actions(&mut five).unwrap_err();
        assert!(err.to_string().contains("5 values are not whole rows of 4"));
        assert_eq!(five, [1.0; 5]);
        let mut obs = [140.0; 2 * OBS_SIZE];
        assert!(normalize_observations(&mut obs[..OBS_SIZE + 1], 140.0).is_err());
        for bad in [0.0, -1.0, f32::NAN, f32::INFINITY] {
            let err = normalize_observations(&mut obs, bad).unwrap_err();
            assert!(err.to_string().contains("max_distance"), "{err}");
            assert!(denormalize_observations(&mut obs, bad).is_err());
        }
        assert_eq!(obs, [140.0; 2 * OBS_SIZE]);
        normalize_observations(&mut obs, 140.0).unwrap();
        assert_eq!(obs[OBS_SIZE + BALL_DIRECTION], 140.0 / 180.0);
        assert_eq!(obs[OBS_SIZE + BORDERS_SEEN], 70.0);
        denormalize_observations(&mut obs, 140.0).unwrap();
        assert_eq!(obs[OBS_SIZE + BORDERS_SEEN], 140.0);
    }
}
