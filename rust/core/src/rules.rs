//! Goals and the ball leaving the field (SPEC 1).

use glam::Vec2;

use crate::config::FieldConfig;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Exit {
    /// Still in play.
    None,
    /// A goal for this team (0 home, attacking +x; 1 away, attacking -x).
    Goal(usize),
    /// Out anywhere else.
    Out,
}

/// Decides where a ball that moved from `from` to `to` this cycle went. A goal
/// needs the ball to cross a goal line inside the mouth, found by intersecting
/// the cycle's path with the line, so a fast ball cannot skip over it.
pub fn ball_exit(from: Vec2, to: Vec2, field: &FieldConfig) -> Exit {
    let hl = field.half_length();
    let hw = field.half_width();
    if to.x.abs() > hl {
        let line = hl.copysign(to.x);
        let dx = to.x - from.x;
        let t = if dx == 0.0 {
            1.0
        } else {
            ((line - from.x) / dx).clamp(0.0, 1.0)
        };
        let y = from.y + t * (to.y - from.y);
        // Inside the mouth and not out over a touch line before reaching the goal line.
        if y.abs() <= field.goal_half_width && from.x.abs() <= hl {
            return Exit::Goal(if to.x > 0.0 { 0 } else { 1 });
        }
        return Exit::Out;
    }
    if to.y.abs() > hw {
        return Exit::Out;
    }
    Exit::None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn goal_when_crossing_the_line_between_cycles() {
        let f = FieldConfig::default();
        // From 51 m to 54 m: crossed x = 52.5 at y = 3: a goal for home.
        assert_eq!(
            ball_exit(Vec2::new(51.0, 2.0), Vec2::new(54.0, 5.0), &f),
            Exit::Goal(0)
        );
        assert_eq!(
            ball_exit(Vec2::new(-51.0, 0.0), Vec2::new(-53.5, 1.0), &f),
            Exit::Goal(1)
        );
        // Crossing at y = 7.0 is inside the 7.01 mouth, though it ends outside it.
        assert_eq!(
            ball_exit(Vec2::new(50.5, 5.0), Vec2::new(54.5, 9.0), &f),
            Exit::Goal(0)
        );
        // Crossing beside the post is out.
        assert_eq!(
            ball_exit(Vec2::new(51.0, 6.0), Vec2::new(54.0, 9.0), &f),
            Exit::Out
        );
        // On the line is still in.
        assert_eq!(
            ball_exit(Vec2::new(51.0, 0.0), Vec2::new(52.5, 0.0), &f),
            Exit::None
        );
        assert_eq!(
            ball_exit(Vec2::new(0.0, 33.0), Vec2::new(0.0, 34.5), &f),
            Exit::Out
        );
        assert_eq!(
            ball_exit(Vec2::new(0.0, 0.0), Vec2::new(1.0, 1.0), &f),
            Exit::None
        );
    }
}
