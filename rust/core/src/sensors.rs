//! The 13 egocentric inputs of the paper's Table 1 (SPEC 2).
//!
//! Everything is relative to the observing player's position and body
//! direction, so a team sees the same kind of world on either side and one
//! network can play home or away.

use glam::Vec2;

use crate::config::MatchConfig;
use crate::geometry::{border_crossings, degrees_of, wrap_degrees};
use crate::physics::{Ball, Body};

/// Inputs per player.
pub const OBS_SIZE: usize = 13;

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

/// tan(15 deg): the edge between the side sectors and the centre sector.
const TAN_15: f32 = 0.267_949_2;

/// Which of the three sectors a relative position (in the body frame: forward,
/// left) lies in: sector 1 is [-45,-15), 2 is [-15,15], 3 is (15,45]; None outside.
#[inline]
pub fn sector_of(forward: f32, left: f32) -> Option<usize> {
    if forward <= 0.0 || left.abs() > forward {
        return None;
    }
    if left.abs() <= forward * TAN_15 {
        Some(1)
    } else if left < 0.0 {
        Some(0)
    } else {
        Some(2)
    }
}

/// Writes every player's observation into `out` (num_players x 13, match order).
/// Team of player i: home when i < players_per_team.
pub fn observe_all(config: &MatchConfig, players: &[Body], ball: &Ball, out: &mut [f32]) {
    let n = config.players_per_team;
    let d_max = config.max_distance;
    let hl = config.field.half_length();
    let hw = config.field.half_width();
    let axes: Vec<(Vec2, Vec2)> = players
        .iter()
        .map(|b| {
            let (s, c) = b.dir.to_radians().sin_cos();
            (Vec2::new(c, s), Vec2::new(-s, c))
        })
        .collect();
    for (i, (me, row)) in players
        .iter()
        .zip(out.chunks_exact_mut(OBS_SIZE))
        .enumerate()
    {
        let home = i < n;
        let (fwd, left) = axes[i];
        let to_ball = ball.pos - me.pos;
        row[index::BALL_DISTANCE] = to_ball.length().min(d_max);
        row[index::BALL_DIRECTION] = relative_direction(to_ball, me.dir);

        let mut sectors = [d_max; 6];
        for (j, other) in players.iter().enumerate() {
            if j == i {
                continue;
            }
            let r = other.pos - me.pos;
            if let Some(s) = sector_of(r.dot(fwd), r.dot(left)) {
                let slot = if (j < n) == home { s } else { 3 + s };
                let d = r.length();
                if d < sectors[slot] {
                    sectors[slot] = d;
                }
            }
        }
        row[index::TEAMMATE_SECTOR_1..=index::OPPONENT_SECTOR_3].copy_from_slice(&sectors);

        let (count, far) = border_crossings(me.pos, fwd, hl, hw);
        row[index::BORDERS_SEEN] = count as f32;
        row[index::BORDER_DISTANCE] = far.min(d_max);

        let (own_goal, opp_goal) = if home {
            (Vec2::new(-hl, 0.0), Vec2::new(hl, 0.0))
        } else {
            (Vec2::new(hl, 0.0), Vec2::new(-hl, 0.0))
        };
        row[index::OWN_GOAL_DISTANCE] = (own_goal - me.pos).length().min(d_max);
        let to_goal = opp_goal - me.pos;
        row[index::OPPONENT_GOAL_DISTANCE] = to_goal.length().min(d_max);
        row[index::OPPONENT_GOAL_DIRECTION] = relative_direction(to_goal, me.dir);

        if config.normalize {
            normalize_row(row, d_max);
        }
    }
}

#[inline]
fn relative_direction(v: Vec2, body_dir: f32) -> f32 {
    if v == Vec2::ZERO {
        0.0
    } else {
        wrap_degrees(degrees_of(v) - body_dir)
    }
}

/// Maps one raw observation row to [0,1] / [-1,1] in place.
pub fn normalize_row(row: &mut [f32], max_distance: f32) {
    for (value, kind) in row.iter_mut().zip(OBS_KINDS) {
        *value = match kind {
            InputKind::Distance => *value / max_distance,
            InputKind::Angle => *value / 180.0,
            InputKind::Borders => *value / 2.0,
        };
    }
}
