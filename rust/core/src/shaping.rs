//! Potential-based reward shaping for learners (Ng, Harada and Russell 1999).
//!
//! The paper's fitness is the evaluation; a gradient learner that does not yet
//! score sees almost none of it. A shaping term `F = gamma * phi(s') - phi(s)`
//! added to every cycle's reward leaves the optimal policy unchanged (for the
//! learner's own discount `gamma`), so it can guide without changing what is
//! learned. The final whistle is a time limit the players cannot see (no
//! input tells the time), so the potential is not zeroed there: a zero would
//! pay every player a last-cycle jolt of `-phi` that no critic can foresee.
//! With `gamma = 1` the shaping of a whole game is then `phi(end) - phi(start)`.
//!
//! The team potentials (ball progress, ball approach) are zero-sum: home's is
//! the negative of away's, so the shaping of one team is exactly the other's
//! loss. The player potential (each player's distance to the ball) is paid to
//! each player alone.

use glam::Vec2;

use crate::config::{FieldConfig, ShapingConfig};
use crate::physics::{Ball, Body};

/// Home's potential of a state (away's is its negative), in reward units.
///
/// - ball progress: `(d(ball, home goal) - d(ball, away goal)) / length`, -1 on
///   home's goal line centre, +1 on away's, 0 on the halfway line's centre;
/// - ball approach: `(nearest away player - nearest home player) / length`,
///   distances to the ball.
pub fn home_potential(
    w: &ShapingConfig,
    field: &FieldConfig,
    home: &[Body],
    away: &[Body],
    ball: &Ball,
) -> f64 {
    if w.is_off() {
        return 0.0;
    }
    let length = field.length as f64;
    let away_goal = Vec2::new(field.half_length(), 0.0);
    let home_goal = -away_goal;
    let progress =
        (ball.pos.distance(home_goal) as f64 - ball.pos.distance(away_goal) as f64) / length;
    let approach = if w.ball_approach == 0.0 {
        0.0
    } else {
        (nearest(away, ball.pos) - nearest(home, ball.pos)) / length
    };
    w.ball_progress * progress + w.ball_approach * approach
}

/// The shaping reward of one cycle: `gamma * phi(after) - phi(before)`.
pub fn shaping_term(w: &ShapingConfig, before: f64, after: f64) -> f64 {
    w.gamma * after - before
}

/// Each player's own potential, `-(distance to the ball) / length`, into `out`
/// (all zero without `player_approach`).
pub fn player_potentials(
    w: &ShapingConfig,
    field: &FieldConfig,
    players: &[Body],
    ball: &Ball,
    out: &mut Vec<f64>,
) {
    out.clear();
    let scale = w.player_approach / field.length as f64;
    out.extend(
        players
            .iter()
            .map(|b| -scale * b.pos.distance(ball.pos) as f64),
    );
}

fn nearest(team: &[Body], to: Vec2) -> f64 {
    team.iter()
        .map(|b| b.pos.distance(to) as f64)
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ball_at(x: f32, y: f32) -> Ball {
        Ball {
            pos: Vec2::new(x, y),
            ..Ball::default()
        }
    }

    fn body_at(x: f32, y: f32) -> Body {
        Body {
            pos: Vec2::new(x, y),
            ..Body::default()
        }
    }

    fn progress_only() -> ShapingConfig {
        ShapingConfig {
            ball_progress: 1.0,
            ball_approach: 0.0,
            player_approach: 0.0,
            gamma: 1.0,
        }
    }

    #[test]
    fn progress_potential_by_hand() {
        let field = FieldConfig::default(); // 105 x 68
        let w = progress_only();
        let phi = |x, y| home_potential(&w, &field, &[], &[], &ball_at(x, y));
        assert_eq!(phi(0.0, 0.0), 0.0);
        assert!((phi(52.5, 0.0) - 1.0).abs() < 1e-9);
        assert!((phi(-52.5, 0.0) + 1.0).abs() < 1e-9);
        // (x = 10.5, y = 0): (63 - 42) / 105 = 0.2
        assert!((phi(10.5, 0.0) - 0.2).abs() < 1e-6);
        // On the wing at x = 0 the two goals are equally far.
        assert_eq!(phi(0.0, 30.0), 0.0);
    }

    #[test]
    fn approach_potential_by_hand() {
        let field = FieldConfig::default();
        let w = ShapingConfig {
            ball_progress: 0.0,
            ball_approach: 2.0,
            player_approach: 0.0,
            gamma: 1.0,
        };
        let home = [body_at(3.0, 4.0), body_at(-20.0, 0.0)]; // nearest: 5 m
        let away = [body_at(0.0, 26.0)]; // 26 m
        let phi = home_potential(&w, &field, &home, &away, &ball_at(0.0, 0.0));
        assert!((phi - 2.0 * 21.0 / 105.0).abs() < 1e-6, "{phi}");
    }

    #[test]
    fn there_and_back_sums_to_nothing_with_gamma_one() {
        let field = FieldConfig::default();
        let w = progress_only();
        let path = [0.0, 5.0, 12.0, 30.0, 12.0, 5.0, 0.0];
        let phi: Vec<f64> = path
            .iter()
            .map(|&x| home_potential(&w, &field, &[], &[], &ball_at(x, 3.0)))
            .collect();
        let forward: f64 = (0..3).map(|i| shaping_term(&w, phi[i], phi[i + 1])).sum();
        let back: f64 = (3..6).map(|i| shaping_term(&w, phi[i], phi[i + 1])).sum();
        assert!(forward > 0.2, "towards the away goal earns: {forward}");
        assert!((forward + back).abs() < 1e-9, "the way back gives it back");
    }

    #[test]
    fn gamma_discounts_the_next_potential() {
        let w = ShapingConfig {
            ball_progress: 1.0,
            ball_approach: 0.0,
            player_approach: 0.0,
            gamma: 0.9,
        };
        assert!((shaping_term(&w, 0.5, 0.7) - (0.63 - 0.5)).abs() < 1e-12);
    }

    #[test]
    fn player_potentials_by_hand() {
        let field = FieldConfig::default();
        let w = ShapingConfig {
            player_approach: 0.5,
            ..ShapingConfig::default()
        };
        let mut out = vec![9.0];
        let players = [body_at(3.0, 4.0), body_at(-21.0, 0.0)];
        player_potentials(&w, &field, &players, &ball_at(0.0, 0.0), &mut out);
        assert_eq!(out.len(), 2);
        assert!((out[0] + 0.5 * 5.0 / 105.0).abs() < 1e-9);
        assert!((out[1] + 0.5 * 21.0 / 105.0).abs() < 1e-9);
    }

    #[test]
    fn off_is_zero() {
        let field = FieldConfig::default();
        let off = ShapingConfig::default();
        assert!(off.is_off());
        let phi = home_potential(&off, &field, &[body_at(1.0, 1.0)], &[], &ball_at(40.0, 0.0));
        assert_eq!(phi, 0.0);
    }
}
