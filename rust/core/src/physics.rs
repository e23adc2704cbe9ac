//! One rcssserver cycle: turn, dash, kick, move, decay (SPEC 1).
//!
//! Plain data in, plain data out: these functions know nothing of teams,
//! fitness or sensors, so the unit tests can pin each rule on its own.

use glam::Vec2;

use crate::config::PhysicsConfig;
use crate::geometry::{degrees_of, unit_from_degrees, wrap_degrees};

/// A player's body: position, velocity (metres per cycle) and body direction (degrees).
#[derive(Clone, Copy, Debug, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Body {
    pub pos: Vec2,
    pub vel: Vec2,
    /// Heading in degrees, counter-clockwise from +x, in [-180, 180).
    pub dir: f32,
}

/// The ball: position and velocity (metres per cycle).
#[derive(Clone, Copy, Debug, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Ball {
    pub pos: Vec2,
    pub vel: Vec2,
}

/// Caps the length of a vector.
#[inline]
fn cap(v: Vec2, max: f32) -> Vec2 {
    let len2 = v.length_squared();
    if len2 > max * max {
        v * (max / len2.sqrt())
    } else {
        v
    }
}

/// Turns the body; a moving player turns less (rcssserver inertia).
#[inline]
pub fn turn(body: &mut Body, moment: f32, p: &PhysicsConfig) {
    let moment = moment.clamp(-p.max_moment, p.max_moment);
    let speed = body.vel.length();
    body.dir = wrap_degrees(body.dir + moment / (1.0 + p.inertia_moment * speed));
}

/// Accelerates along the body direction (negative power dashes backwards).
#[inline]
pub fn dash(body: &mut Body, power: f32, p: &PhysicsConfig) {
    let heading = unit_from_degrees(body.dir);
    dash_along(body, heading, power, p);
}

/// [`dash`] with the body direction's unit vector already at hand
/// (`unit_from_degrees(body.dir)`: the cycle computes it once for the dash and
/// the sensors).
#[inline]
pub fn dash_along(body: &mut Body, heading: Vec2, power: f32, p: &PhysicsConfig) {
    let power = power.clamp(-p.max_power, p.max_power);
    if power == 0.0 {
        return;
    }
    let accel = cap(heading * (power * p.dash_power_rate), p.player_accel_max);
    body.vel = cap(body.vel + accel, p.player_speed_max);
}

/// Distance between the surfaces of a player and the ball (may be negative when they overlap).
#[inline]
pub fn ball_gap(body: &Body, ball: &Ball, p: &PhysicsConfig) -> f32 {
    surface_gap((ball.pos - body.pos).length(), p)
}

/// The surface gap of a player and a ball whose centres are `distance` apart (the
/// scripted bots know only the distance they see).
#[inline]
pub fn surface_gap(distance: f32, p: &PhysicsConfig) -> f32 {
    distance - p.player_size - p.ball_size
}

/// rcssserver's share of a kick's power that reaches the ball: less when the ball is
/// `dir_diff` degrees (0..=180) off the body direction, and less when it is `gap` away.
#[inline]
pub fn kick_effectiveness(dir_diff: f32, gap: f32, p: &PhysicsConfig) -> f32 {
    1.0 - 0.25 * dir_diff / 180.0 - 0.25 * gap.max(0.0) / p.kickable_margin
}

/// Whether the ball is within kicking reach of a player.
#[inline]
pub fn is_kickable(body: &Body, ball: &Ball, p: &PhysicsConfig) -> bool {
    ball_gap(body, ball, p) <= p.kickable_margin
}

/// The acceleration a kick gives the ball, or `None` when the player cannot kick
/// (ball out of reach or no power). rcssserver's effective power: less when the
/// ball is to the side or behind, and less when it is far.
#[inline]
pub fn kick_accel(
    body: &Body,
    ball: &Ball,
    power: f32,
    direction: f32,
    p: &PhysicsConfig,
) -> Option<Vec2> {
    let power = power.clamp(0.0, p.max_power);
    if power <= 0.0 {
        return None;
    }
    let gap = ball_gap(body, ball, p);
    if gap > p.kickable_margin {
        return None;
    }
    let to_ball = ball.pos - body.pos;
    let dir_diff = if to_ball == Vec2::ZERO {
        0.0
    } else {
        wrap_degrees(degrees_of(to_ball) - body.dir).abs()
    };
    let effective = power * p.kick_power_rate * kick_effectiveness(dir_diff, gap, p);
    let direction = direction.clamp(-p.max_moment, p.max_moment);
    Some(unit_from_degrees(body.dir + direction) * effective)
}

/// Adds the summed kicks of one cycle to the ball, capping acceleration and speed.
#[inline]
pub fn accelerate_ball(ball: &mut Ball, total_accel: Vec2, p: &PhysicsConfig) {
    if total_accel == Vec2::ZERO {
        return;
    }
    let accel = cap(total_accel, p.ball_accel_max);
    ball.vel = cap(ball.vel + accel, p.ball_speed_max);
}

/// Moves by the velocity, then decays it (one cycle of rcssserver movement).
#[inline]
pub fn move_and_decay(pos: &mut Vec2, vel: &mut Vec2, decay: f32) {
    *pos += *vel;
    *vel *= decay;
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p() -> PhysicsConfig {
        PhysicsConfig::default()
    }

    #[test]
    fn top_dash_speed_and_decay() {
        // Full dash every cycle: v = 0.4 v + 0.6 converges to 1.0 m/cycle (5 m/s), under the 1.05 cap.
        let mut b = Body::default();
        let mut moved = 0.0;
        for _ in 0..50 {
            dash(&mut b, 100.0, &p());
            let before = b.pos.x;
            move_and_decay(&mut b.pos, &mut b.vel, p().player_decay);
            moved = b.pos.x - before;
        }
        assert!((moved - 1.0).abs() < 1e-5, "top speed {moved}");
        assert!(
            (b.vel.x - 0.4).abs() < 1e-5,
            "decayed to 0.4 after the move"
        );
        // First cycle from rest: 0.6 m, then the velocity decays to 0.24.
        let mut b = Body::default();
        dash(&mut b, 100.0, &p());
        move_and_decay(&mut b.pos, &mut b.vel, p().player_decay);
        assert!((b.pos.x - 0.6).abs() < 1e-6 && (b.vel.x - 0.24).abs() < 1e-6);
        // Without dashing the speed decays geometrically by 0.4.
        move_and_decay(&mut b.pos, &mut b.vel, p().player_decay);
        assert!((b.vel.x - 0.096).abs() < 1e-6);
        // Dash power is clamped to +-100.
        let mut b = Body::default();
        dash(&mut b, 1e6, &p());
        assert!((b.vel.x - 0.6).abs() < 1e-6);
        let mut b = Body::default();
        dash(&mut b, -1e6, &p());
        assert!((b.vel.x + 0.6).abs() < 1e-6);
    }

    #[test]
    fn speed_cap() {
        let mut cfg = p();
        cfg.dash_power_rate = 0.02; // 2.0 per cycle, capped at 1.0 accel, then 1.05 speed
        let mut b = Body::default();
        dash(&mut b, 100.0, &cfg);
        assert!((b.vel.length() - 1.0).abs() < 1e-6);
        dash(&mut b, 100.0, &cfg);
        assert!((b.vel.length() - 1.05).abs() < 1e-6);
    }

    #[test]
    fn turn_inertia() {
        let mut b = Body::default();
        turn(&mut b, 90.0, &p());
        assert!((b.dir - 90.0).abs() < 1e-5);
        // Moving at 1 m/cycle: 90 / (1 + 5 * 1) = 15 degrees.
        let mut b = Body {
            vel: Vec2::new(1.0, 0.0),
            ..Default::default()
        };
        turn(&mut b, 90.0, &p());
        assert!((b.dir - 15.0).abs() < 1e-5);
        let mut b = Body::default();
        turn(&mut b, 1000.0, &p());
        assert_eq!(b.dir, -180.0, "clamped to 180 and wrapped into [-180, 180)");
    }

    #[test]
    fn ball_decay_and_full_power_kick_distance() {
        let cfg = p();
        let body = Body::default();
        let mut ball = Ball {
            pos: Vec2::new(cfg.player_size + cfg.ball_size, 0.0),
            ..Default::default()
        };
        let acc = kick_accel(&body, &ball, 100.0, 0.0, &cfg).unwrap();
        assert!(
            (acc.x - 2.7).abs() < 1e-5,
            "full power, touching, straight: 2.7"
        );
        accelerate_ball(&mut ball, acc, &cfg);
        let start = ball.pos.x;
        let mut speeds = vec![];
        for _ in 0..2000 {
            speeds.push(ball.vel.x);
            move_and_decay(&mut ball.pos, &mut ball.vel, cfg.ball_decay);
        }
        assert!((speeds[1] / speeds[0] - 0.94).abs() < 1e-6);
        // Rolling distance: 2.7 / (1 - 0.94) = 45 m.
        assert!(
            (ball.pos.x - start - 45.0).abs() < 1e-3,
            "rolled {}",
            ball.pos.x - start
        );
    }

    #[test]
    fn kick_effective_power_at_distance_and_angle() {
        let cfg = p();
        let body = Body::default();
        let radii = cfg.player_size + cfg.ball_size;
        // Half the kickable margin away, straight ahead: 1 - 0.25 * 0.5 = 0.875.
        let ball = Ball {
            pos: Vec2::new(radii + 0.35, 0.0),
            ..Default::default()
        };
        let acc = kick_accel(&body, &ball, 100.0, 0.0, &cfg).unwrap();
        assert!((acc.length() - 2.7 * 0.875).abs() < 1e-4);
        // Touching, at 90 degrees to the left: 1 - 0.25 * 0.5 = 0.875; kicked towards 30 degrees.
        let ball = Ball {
            pos: Vec2::new(0.0, radii),
            ..Default::default()
        };
        let acc = kick_accel(&body, &ball, 50.0, 30.0, &cfg).unwrap();
        assert!((acc.length() - 50.0 * 0.027 * 0.875).abs() < 1e-4);
        assert!((degrees_of(acc) - 30.0).abs() < 1e-3);
        // Directly behind, nearly at the edge of reach: 1 - 0.25 - 0.25 * 0.699 / 0.7.
        let ball = Ball {
            pos: Vec2::new(-(radii + 0.699), 0.0),
            ..Default::default()
        };
        let acc = kick_accel(&body, &ball, 100.0, 0.0, &cfg).unwrap();
        assert!((acc.length() - 2.7 * (0.75 - 0.25 * 0.699 / 0.7)).abs() < 1e-3);
        // Just beyond reach, or no power: no kick.
        let ball = Ball {
            pos: Vec2::new(radii + 0.701, 0.0),
            ..Default::default()
        };
        assert!(kick_accel(&body, &ball, 100.0, 0.0, &cfg).is_none());
        let ball = Ball {
            pos: Vec2::new(radii, 0.0),
            ..Default::default()
        };
        assert!(kick_accel(&body, &ball, 0.0, 0.0, &cfg).is_none());
        assert!(kick_accel(&body, &ball, -50.0, 0.0, &cfg).is_none());
    }

    #[test]
    fn kicks_add_up_and_are_capped() {
        let cfg = p();
        let mut ball = Ball::default();
        accelerate_ball(&mut ball, Vec2::new(2.0, 0.0) + Vec2::new(2.0, 0.0), &cfg);
        assert!((ball.vel.x - 2.7).abs() < 1e-6, "accel capped at 2.7");
        accelerate_ball(&mut ball, Vec2::new(2.0, 0.0), &cfg);
        assert!((ball.vel.x - 3.0).abs() < 1e-6, "speed capped at 3.0");
    }
}
