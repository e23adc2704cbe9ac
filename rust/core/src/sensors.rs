//! The 13 egocentric inputs of the paper's Table 1 (SPEC 2).
//!
//! Everything is relative to the observing player's position and body
//! direction, so a team sees the same kind of world on either side and one
//! network can play home or away.

use glam::Vec2;

use crate::config::MatchConfig;
use crate::geometry::{border_crossings, degrees_of, wrap_degrees};
use crate::physics::{Ball, Body};
use crate::units::{self, index, OBS_SIZE};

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
    // Body axes (forward, left) of every player; at most 2 x 30 players.
    let mut axes = [(Vec2::ZERO, Vec2::ZERO); 2 * crate::config::MAX_PLAYERS_PER_TEAM];
    for (axis, b) in axes.iter_mut().zip(players) {
        let (s, c) = b.dir.to_radians().sin_cos();
        *axis = (Vec2::new(c, s), Vec2::new(-s, c));
    }
    for (i, (me, out_row)) in players
        .iter()
        .zip(out.chunks_exact_mut(OBS_SIZE))
        .enumerate()
    {
        let mut row = [0.0; OBS_SIZE];
        let home = i < n;
        let (fwd, left) = axes[i];
        let to_ball = ball.pos - me.pos;
        row[index::BALL_DISTANCE] = to_ball.length().min(d_max);
        row[index::BALL_DIRECTION] = relative_direction(to_ball, me.dir);

        // Nearest per sector by squared distance; one square root per sector at the end.
        let mut nearest2 = [f32::INFINITY; 6];
        for (j, other) in players.iter().enumerate() {
            if j == i {
                continue;
            }
            let r = other.pos - me.pos;
            if let Some(s) = sector_of(r.dot(fwd), r.dot(left)) {
                let slot = if (j < n) == home { s } else { 3 + s };
                nearest2[slot] = nearest2[slot].min(r.length_squared());
            }
        }
        for (value, d2) in row[index::TEAMMATE_SECTOR_1..=index::OPPONENT_SECTOR_3]
            .iter_mut()
            .zip(nearest2)
        {
            *value = d2.sqrt().min(d_max);
        }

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
            units::normalize_observation(&mut row, d_max);
        }
        out_row.copy_from_slice(&row);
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

#[cfg(test)]
mod tests {
    use super::index::*;
    use super::*;
    use crate::geometry::unit_from_degrees;

    fn config(n: usize) -> MatchConfig {
        MatchConfig {
            players_per_team: n,
            ..Default::default()
        }
    }

    fn body(x: f32, y: f32, dir: f32) -> Body {
        Body {
            pos: Vec2::new(x, y),
            vel: Vec2::ZERO,
            dir,
        }
    }

    fn observe(cfg: &MatchConfig, players: &[Body], ball: Vec2) -> Vec<f32> {
        let mut out = vec![0.0; players.len() * OBS_SIZE];
        observe_all(
            cfg,
            players,
            &Ball {
                pos: ball,
                vel: Vec2::ZERO,
            },
            &mut out,
        );
        out
    }

    #[test]
    fn ball_distance_and_direction() {
        let cfg = config(1);
        let players = [body(0.0, 0.0, 90.0), body(30.0, 0.0, 0.0)];
        let obs = observe(&cfg, &players, Vec2::new(0.0, -10.0));
        assert!((obs[BALL_DISTANCE] - 10.0).abs() < 1e-5);
        // Facing +y, the ball at -y is straight behind: -180 (the range is half-open).
        assert!((obs[BALL_DIRECTION] + 180.0).abs() < 1e-4);
        let obs = observe(&cfg, &players, Vec2::new(-5.0, 0.0));
        assert!(
            (obs[BALL_DIRECTION] - 90.0).abs() < 1e-4,
            "left of the body is positive"
        );
        // Corner to far corner beyond the margin: sqrt(109^2 + 72^2) = sqrt(17065), under D_MAX.
        let far = observe(
            &cfg,
            &[body(-52.0, -34.0, 0.0), body(0.0, 0.0, 0.0)],
            Vec2::new(57.0, 38.0),
        );
        assert!((far[BALL_DISTANCE] - 17065f32.sqrt()).abs() < 1e-3);
    }

    #[test]
    fn distances_beyond_max_distance_read_the_cap() {
        // Home observer at the origin facing +x. True distances, by hand:
        // ball (30, 40): 50; teammate (60, 0) in sector 2: 60; opponent (40, 30) at
        // atan(30/40) = 36.9 degrees, sector 3: 50; own goal (-52.5, 0) and opponent goal
        // (52.5, 0): 52.5; the border straight ahead at x = 52.5: 52.5.
        let players = [
            body(0.0, 0.0, 0.0),
            body(60.0, 0.0, 0.0),
            body(40.0, 30.0, 0.0),
            body(-40.0, -30.0, 0.0),
        ];
        let read = |max_distance: f32, normalize: bool| {
            let cfg = MatchConfig {
                max_distance,
                normalize,
                ..config(2)
            };
            observe(&cfg, &players, Vec2::new(30.0, 40.0))[..OBS_SIZE].to_vec()
        };
        let distances = [
            BALL_DISTANCE,
            TEAMMATE_SECTOR_2,
            OPPONENT_SECTOR_3,
            BORDER_DISTANCE,
            OWN_GOAL_DISTANCE,
            OPPONENT_GOAL_DISTANCE,
        ];
        let true_values = [50.0, 60.0, 50.0, 52.5, 52.5, 52.5];
        let empty_sectors = [
            TEAMMATE_SECTOR_1,
            TEAMMATE_SECTOR_3,
            OPPONENT_SECTOR_1,
            OPPONENT_SECTOR_2,
        ];

        // Just above every true distance: each reads its true value; empty sectors read the cap.
        let below = read(60.5, false);
        for (k, expected) in distances.iter().zip(true_values) {
            assert!(
                (below[*k] - expected).abs() < 1e-4,
                "input {k}: {}",
                below[*k]
            );
        }
        for k in empty_sectors {
            assert_eq!(below[k], 60.5, "empty sector {k}");
        }
        // Cap 50.25: the two 50 m distances are just below it, the others are cut to it.
        let tight = read(50.25, false);
        for (k, true_value) in distances.iter().zip(true_values) {
            let expected = if true_value < 50.25 {
                true_value
            } else {
                50.25
            };
            assert!(
                (tight[*k] - expected).abs() < 1e-4,
                "input {k}: {}",
                tight[*k]
            );
        }
        // Cap 20: everything reads 20, and 1.0 once normalized (20 / 20).
        let capped = read(20.0, false);
        for k in distances.iter().chain(&empty_sectors) {
            assert_eq!(capped[*k], 20.0, "input {k}");
        }
        let normalized = read(20.0, true);
        for k in distances.iter().chain(&empty_sectors) {
            assert_eq!(normalized[*k], 1.0, "normalized input {k}");
        }
        // The default D_MAX of 140 cuts a ball 200 m away (a placement no game reaches).
        let far = observe(
            &config(1),
            &[body(-100.0, 0.0, 0.0), body(0.0, 30.0, 0.0)],
            Vec2::new(100.0, 0.0),
        );
        assert_eq!(far[BALL_DISTANCE], 140.0);
    }

    #[test]
    fn three_sector_boundaries() {
        // Observer at the origin facing +x; one teammate placed at a given angle, 10 m away.
        let cfg = config(2);
        let read = |angle: f32| {
            let at = unit_from_degrees(angle) * 10.0;
            let players = [
                body(0.0, 0.0, 0.0),
                body(at.x, at.y, 0.0),
                body(40.0, 30.0, 0.0),
                body(40.0, -30.0, 0.0),
            ];
            let obs = observe(&cfg, &players, Vec2::new(0.0, -20.0));
            [
                obs[TEAMMATE_SECTOR_1],
                obs[TEAMMATE_SECTOR_2],
                obs[TEAMMATE_SECTOR_3],
            ]
        };
        let d = 140.0;
        let e = 0.01;
        assert_eq!(read(-45.0 - e), [d, d, d], "beyond -45: unseen");
        assert!(
            (read(-45.0 + e)[0] - 10.0).abs() < 1e-4,
            "just inside -45: sector 1"
        );
        assert!(
            (read(-15.0 - e)[0] - 10.0).abs() < 1e-4,
            "below -15: sector 1"
        );
        assert!(
            (read(-15.0 + e)[1] - 10.0).abs() < 1e-4,
            "above -15: sector 2"
        );
        assert!((read(0.0)[1] - 10.0).abs() < 1e-4);
        assert!(
            (read(15.0 - e)[1] - 10.0).abs() < 1e-4,
            "below 15: sector 2"
        );
        assert!(
            (read(15.0 + e)[2] - 10.0).abs() < 1e-4,
            "above 15: sector 3"
        );
        assert!(
            (read(45.0 - e)[2] - 10.0).abs() < 1e-4,
            "just inside 45: sector 3"
        );
        assert_eq!(read(45.0 + e), [d, d, d], "beyond 45: unseen");
        assert_eq!(read(180.0 - 1.0), [d, d, d], "behind: unseen");
        // The nearest of several counts, teammates and opponents apart.
        let players = [
            body(0.0, 0.0, 0.0),
            body(20.0, 0.0, 0.0),
            body(8.0, 0.5, 0.0),
            body(5.0, 0.0, 0.0),
        ];
        let obs = observe(&cfg, &players, Vec2::ZERO);
        assert!((obs[TEAMMATE_SECTOR_2] - 20.0).abs() < 1e-4);
        assert!((obs[OPPONENT_SECTOR_2] - 5.0).abs() < 1e-4);
        assert_eq!(obs[OPPONENT_SECTOR_1], 140.0);
    }

    #[test]
    fn border_crossings_zero_one_two_and_farthest_distance() {
        let cfg = config(1);
        let row = |x: f32, y: f32, dir: f32| {
            let obs = observe(&cfg, &[body(x, y, dir), body(0.0, 30.0, 0.0)], Vec2::ZERO);
            (obs[BORDERS_SEEN], obs[BORDER_DISTANCE])
        };
        // Inside: one crossing, the distance to the border straight ahead.
        let (c, d) = row(0.0, 0.0, 0.0);
        assert_eq!(c, 1.0);
        assert!((d - 52.5).abs() < 1e-4);
        let (c, d) = row(10.0, 0.0, 90.0);
        assert_eq!(c, 1.0);
        assert!((d - 34.0).abs() < 1e-4);
        // Out behind the +x goal line looking away: none, distance 0.
        assert_eq!(row(55.0, 0.0, 0.0), (0.0, 0.0));
        // Out looking in: two crossings, the farthest is the far goal line.
        let (c, d) = row(55.0, 0.0, -180.0);
        assert_eq!(c, 2.0);
        assert!((d - 107.5).abs() < 1e-3);
        // Out beside the field looking across it at 45 degrees: enters at y=-34, leaves at x=52.5.
        let (c, d) = row(0.0, -36.0, 45.0);
        assert_eq!(c, 2.0);
        assert!((d - 52.5 * 2f32.sqrt()).abs() < 1e-3);
        // Out looking past the field: none.
        assert_eq!(row(0.0, -36.0, 0.0), (0.0, 0.0));
    }

    #[test]
    fn goal_distances_and_directions_for_both_teams() {
        let cfg = config(1);
        let players = [body(-40.0, 10.0, 0.0), body(40.0, -10.0, -180.0)];
        let obs = observe(&cfg, &players, Vec2::ZERO);
        let (home, away) = obs.split_at(OBS_SIZE);
        assert!((home[OWN_GOAL_DISTANCE] - (12.5f32.powi(2) + 100.0).sqrt()).abs() < 1e-4);
        assert!((home[OPPONENT_GOAL_DISTANCE] - (92.5f32.powi(2) + 100.0).sqrt()).abs() < 1e-4);
        let expected = (-10.0f32).atan2(92.5).to_degrees();
        assert!((home[OPPONENT_GOAL_DIRECTION] - expected).abs() < 1e-3);
        // Away sees the mirrored situation exactly as home sees its own.
        for k in 0..OBS_SIZE {
            assert!(
                (home[k] - away[k]).abs() < 1e-3,
                "input {k}: home {} away {}",
                home[k],
                away[k]
            );
        }
    }

    #[test]
    fn egocentric_symmetry_of_a_whole_mirrored_field() {
        // Any situation mirrored through the centre spot, (x,y) -> (-x,-y), heading + 180,
        // with the teams swapped, gives every away player the observation of its home twin.
        let n = 5;
        let cfg = config(n);
        let mut players = Vec::new();
        for k in 0..n {
            let f = k as f32;
            players.push(body(-30.0 + 11.0 * f, -20.0 + 7.3 * f, -150.0 + 61.0 * f));
        }
        for k in 0..n {
            let h = players[k];
            players.push(body(
                -h.pos.x,
                -h.pos.y,
                crate::geometry::wrap_degrees(h.dir + 180.0),
            ));
        }
        // With the ball on the centre spot the field is its own mirror: twins see the same.
        let centred = observe(&cfg, &players, Vec2::ZERO);
        for k in 0..n * OBS_SIZE {
            assert!(
                (centred[k] - centred[n * OBS_SIZE + k]).abs() < 2e-3,
                "home/away twin differ at {k}"
            );
        }
        let obs = observe(&cfg, &players, Vec2::new(7.0, -3.0));
        let mirrored = {
            let mut swapped: Vec<Body> = players[n..].to_vec();
            swapped.extend_from_slice(&players[..n]);
            for b in &mut swapped {
                b.pos = -b.pos;
                b.dir = crate::geometry::wrap_degrees(b.dir + 180.0);
            }
            observe(&cfg, &swapped, Vec2::new(-7.0, 3.0))
        };
        // The mirrored, team-swapped field: the away players (now first) see what home saw.
        for (k, value) in obs.iter().enumerate() {
            let twin = (k + n * OBS_SIZE) % (2 * n * OBS_SIZE);
            assert!(
                (value - mirrored[twin]).abs() < 2e-3,
                "mirror differs at {k}"
            );
        }
    }

    #[test]
    fn normalized_inputs_stay_in_bounds() {
        let mut cfg = config(3);
        cfg.normalize = true;
        let players: Vec<Body> = (0..6)
            .map(|k| {
                body(
                    -56.0 + 22.0 * k as f32,
                    38.0 - 15.0 * k as f32,
                    70.0 * k as f32 - 180.0,
                )
            })
            .collect();
        let obs = observe(&cfg, &players, Vec2::new(52.0, -33.0));
        let bounds = units::normalized_bounds();
        for row in obs.chunks(OBS_SIZE) {
            for (v, (lo, hi)) in row.iter().zip(bounds) {
                assert!(*v >= lo && *v <= hi, "{v} outside [{lo}, {hi}]");
            }
        }
    }
}
