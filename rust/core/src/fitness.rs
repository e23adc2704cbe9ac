//! The paper's step-by-step fitness: five guidelines, strictly weighted (SPEC 4).

use glam::Vec2;
use serde::{Deserialize, Serialize};

use crate::config::{FieldConfig, FitnessConfig};
use crate::physics::{Ball, Body};

/// How often a team achieved each guideline in one game. Part of every result,
/// so plots can show the achievements emerging one after another.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct GuidelineCounts {
    /// Checkpoints controlled, summed over the coverage samples.
    pub coverage: u32,
    /// Near-the-ball samples won.
    pub near_ball: u32,
    /// Every kick the team made (counted or not).
    pub kicks: u32,
    /// Kicks that earn points: the first `kick_cap`.
    pub counted_kicks: u32,
    /// Of the counted kicks, those that sent the ball out (they earn `out_kick_value`).
    pub counted_out_kicks: u32,
    /// Every kick of the team that sent the ball out.
    pub out_kicks: u32,
    /// Ball-towards-goal samples won.
    pub ball_towards_goal: u32,
    pub goals: u32,
}

impl GuidelineCounts {
    /// Adds another game's counts (totals over several games).
    pub fn add(&mut self, other: &GuidelineCounts) {
        self.coverage += other.coverage;
        self.near_ball += other.near_ball;
        self.kicks += other.kicks;
        self.counted_kicks += other.counted_kicks;
        self.counted_out_kicks += other.counted_out_kicks;
        self.out_kicks += other.out_kicks;
        self.ball_towards_goal += other.ball_towards_goal;
        self.goals += other.goals;
    }

    /// The weighted sum of the guidelines: the team's fitness.
    pub fn fitness(&self, w: &FitnessConfig) -> f64 {
        let kick_points =
            self.counted_kicks as f64 - (1.0 - w.out_kick_value) * self.counted_out_kicks as f64;
        w.coverage_weight * self.coverage as f64
            + w.near_ball_weight * self.near_ball as f64
            + w.kick_weight * kick_points
            + w.ball_towards_goal_weight * self.ball_towards_goal as f64
            + w.goal_weight * self.goals as f64
    }
}

/// The 8 x 8 (by default) checkpoints: cell centres of a grid over the field.
pub fn checkpoints(field: &FieldConfig, grid: u32) -> Vec<Vec2> {
    let g = grid as f32;
    let mut points = Vec::with_capacity((grid * grid) as usize);
    for i in 0..grid {
        for j in 0..grid {
            points.push(Vec2::new(
                -field.half_length() + field.length * (i as f32 + 0.5) / g,
                -field.half_width() + field.width * (j as f32 + 0.5) / g,
            ));
        }
    }
    points
}

fn nearest_distance2(players: &[Body], point: Vec2) -> f32 {
    players
        .iter()
        .map(|b| b.pos.distance_squared(point))
        .fold(f32::INFINITY, f32::min)
}

/// Checkpoints each team controls (has the nearest player to); ties count for nobody.
pub fn coverage(home: &[Body], away: &[Body], checkpoints: &[Vec2]) -> [u32; 2] {
    let mut points = [0u32; 2];
    let mut count = |h: f32, a: f32| {
        if h < a {
            points[0] += 1;
        } else if a < h {
            points[1] += 1;
        }
    };
    // 8 checkpoints at a time with the players one after another: each
    // checkpoint's minimum is taken in the same order as one at a time (so
    // the same bits), and the 8 run side by side in SIMD lanes.
    let mut lanes = checkpoints.chunks_exact(COVERAGE_LANES);
    for chunk in &mut lanes {
        let chunk: &[Vec2; COVERAGE_LANES] = chunk.try_into().expect("whole lanes");
        let h = nearest_distance2_lanes(home, chunk);
        let a = nearest_distance2_lanes(away, chunk);
        for l in 0..COVERAGE_LANES {
            count(h[l], a[l]);
        }
    }
    for &c in lanes.remainder() {
        count(nearest_distance2(home, c), nearest_distance2(away, c));
    }
    points
}

const COVERAGE_LANES: usize = 8;

/// [`nearest_distance2`] of each of 8 points.
#[inline(always)]
fn nearest_distance2_lanes(
    players: &[Body],
    points: &[Vec2; COVERAGE_LANES],
) -> [f32; COVERAGE_LANES] {
    let mut nearest = [f32::INFINITY; COVERAGE_LANES];
    for b in players {
        for (m, &point) in nearest.iter_mut().zip(points) {
            *m = m.min(b.pos.distance_squared(point));
        }
    }
    nearest
}

/// Which team (0 home, 1 away) has its nearest player nearer the ball; None on a tie.
pub fn near_ball(home: &[Body], away: &[Body], ball: &Ball) -> Option<usize> {
    let h = nearest_distance2(home, ball.pos);
    let a = nearest_distance2(away, ball.pos);
    if h < a {
        Some(0)
    } else if a < h {
        Some(1)
    } else {
        None
    }
}

/// Which team has the ball nearer the goal it attacks than the goal it defends; None on a tie.
/// Home attacks the +x goal, so this is the side of the halfway line the ball is on.
pub fn ball_towards_goal(ball: &Ball, field: &FieldConfig) -> Option<usize> {
    let plus = Vec2::new(field.half_length(), 0.0);
    let minus = -plus;
    let to_plus = ball.pos.distance_squared(plus);
    let to_minus = ball.pos.distance_squared(minus);
    if to_plus < to_minus {
        Some(0)
    } else if to_minus < to_plus {
        Some(1)
    } else {
        None
    }
}

/// Running counts of both teams, with the bookkeeping for the kick cap and out kicks.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FitnessTracker {
    pub counts: [GuidelineCounts; 2],
    /// Kicks of the most recent cycle in which anyone kicked: (team, was it counted).
    /// When the ball next goes out of the field, these are the kicks that sent it out.
    last_kicks: Vec<(usize, bool)>,
}

impl FitnessTracker {
    /// Every recorded kick names team 0 or 1 (a snapshot from outside is checked with this).
    pub fn is_consistent(&self) -> bool {
        self.last_kicks.iter().all(|&(team, _)| team < 2)
    }

    pub fn fitness(&self, w: &FitnessConfig) -> [f64; 2] {
        [self.counts[0].fitness(w), self.counts[1].fitness(w)]
    }

    /// Records the kicks of one cycle (team of each kicker, in player order).
    pub fn record_kicks(&mut self, teams: &[usize], w: &FitnessConfig) {
        if teams.is_empty() {
            return;
        }
        self.last_kicks.clear();
        for &team in teams {
            let c = &mut self.counts[team];
            c.kicks += 1;
            let counted = c.counted_kicks < w.kick_cap;
            if counted {
                c.counted_kicks += 1;
            }
            self.last_kicks.push((team, counted));
        }
    }

    /// The ball went out of the field (not a goal): the last kick counts as an out kick.
    pub fn record_out(&mut self) {
        for (team, counted) in self.last_kicks.drain(..) {
            let c = &mut self.counts[team];
            c.out_kicks += 1;
            if counted {
                c.counted_out_kicks += 1;
            }
        }
    }

    pub fn record_goal(&mut self, team: usize) {
        self.counts[team].goals += 1;
        self.last_kicks.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(x: f32, y: f32) -> Body {
        Body {
            pos: Vec2::new(x, y),
            ..Default::default()
        }
    }

    #[test]
    fn checkpoints_are_cell_centres() {
        let c = checkpoints(&FieldConfig::default(), 8);
        assert_eq!(c.len(), 64);
        assert_eq!(c[0], Vec2::new(-52.5 + 105.0 / 16.0, -34.0 + 68.0 / 16.0));
        assert_eq!(c[63], Vec2::new(52.5 - 105.0 / 16.0, 34.0 - 68.0 / 16.0));
    }

    #[test]
    fn coverage_in_lanes_counts_as_one_checkpoint_at_a_time() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(25);
        let field = FieldConfig::default();
        for round in 0..300usize {
            let grid = 1 + round as u32 % 12;
            let c = checkpoints(&field, grid);
            let team = |rng: &mut rand_chacha::ChaCha8Rng, size: usize| -> Vec<Body> {
                (0..size)
                    .map(|_| at(rng.random_range(-60.0..60.0), rng.random_range(-40.0..40.0)))
                    .collect()
            };
            let (h, a) = (
                team(&mut rng, 1 + round % 11),
                team(&mut rng, 1 + round % 7),
            );
            let mut expected = [0u32; 2];
            for &point in &c {
                let (dh, da) = (nearest_distance2(&h, point), nearest_distance2(&a, point));
                if dh < da {
                    expected[0] += 1;
                } else if da < dh {
                    expected[1] += 1;
                }
            }
            assert_eq!(coverage(&h, &a, &c), expected, "grid {grid}");
        }
    }

    #[test]
    fn coverage_on_a_constructed_position_set() {
        // The 8 x 8 cell centres, by hand: x = -52.5 + 13.125 (i + 0.5), i.e.
        // +-6.5625, +-19.6875, +-32.8125, +-45.9375; y = -34 + 8.5 (j + 0.5), i.e.
        // +-4.25, +-12.75, +-21.25, +-29.75.
        let c = checkpoints(&FieldConfig::default(), 8);
        // One home player deep in the -x half, one away player deep in the +x half:
        // each controls exactly its half of the grid (32 checkpoints).
        assert_eq!(coverage(&[at(-30.0, 0.0)], &[at(30.0, 0.0)], &c), [32, 32]);
        // Home at the centre, away at (40, 0): the bisector is x = 20, so away holds the
        // two columns at x = 32.8 and 45.9 (16 cells), home the other six (48).
        assert_eq!(coverage(&[at(0.0, 0.0)], &[at(40.0, 0.0)], &c), [48, 16]);
        // Away at (39.375, 0): the bisector is x = 19.6875, exactly the sixth column,
        // so its 8 cells are ties and count for nobody.
        assert_eq!(coverage(&[at(0.0, 0.0)], &[at(39.375, 0.0)], &c), [40, 16]);
        // Home at the centre, away near the corner (52, 33): away holds a cell when
        // 52 x + 33 y > (52^2 + 33^2) / 2 = 1896.5, i.e. at x = 45.9 when y > -14.9
        // (6 cells), at x = 32.8 when y > 5.8 (3), at x = 19.7 when y > 26.5 (1): 10 cells.
        assert_eq!(coverage(&[at(0.0, 0.0)], &[at(52.0, 33.0)], &c), [54, 10]);
        // The nearest player of a team counts: with a second home player at (46, 0) away
        // also needs 6 x + 33 y > (52^2 + 33^2 - 46^2) / 2 = 838.5, which of its 10 cells
        // leaves y > 17.1 at x = 45.9 (2), y > 19.4 at x = 32.8 (2), y > 21.8 at x = 19.7 (1).
        assert_eq!(
            coverage(&[at(0.0, 0.0), at(46.0, 0.0)], &[at(52.0, 33.0)], &c),
            [59, 5]
        );
        // Mirror positions: every checkpoint is tied with its mirror, so the points are equal.
        let h = [at(-10.0, 5.0), at(-20.0, -12.0)];
        let a = [at(10.0, -5.0), at(20.0, 12.0)];
        let got = coverage(&h, &a, &c);
        assert_eq!(got[0], got[1]);
        // Both teams on the same spot: every checkpoint is a tie, nobody scores.
        assert_eq!(coverage(&[at(1.0, 1.0)], &[at(1.0, 1.0)], &c), [0, 0]);
    }

    #[test]
    fn near_ball_and_towards_goal_ties_give_nothing() {
        let ball = Ball {
            pos: Vec2::new(0.0, 0.0),
            ..Default::default()
        };
        assert_eq!(near_ball(&[at(1.0, 0.0)], &[at(2.0, 0.0)], &ball), Some(0));
        assert_eq!(near_ball(&[at(3.0, 0.0)], &[at(0.0, 2.0)], &ball), Some(1));
        assert_eq!(near_ball(&[at(1.0, 0.0)], &[at(-1.0, 0.0)], &ball), None);
        let f = FieldConfig::default();
        assert_eq!(ball_towards_goal(&ball, &f), None);
        let ball = Ball {
            pos: Vec2::new(0.1, 30.0),
            ..Default::default()
        };
        assert_eq!(ball_towards_goal(&ball, &f), Some(0));
        let ball = Ball {
            pos: Vec2::new(-0.1, -30.0),
            ..Default::default()
        };
        assert_eq!(ball_towards_goal(&ball, &f), Some(1));
    }

    #[test]
    fn first_ten_kicks_cap_and_half_point_for_kick_out() {
        let w = FitnessConfig::default();
        let mut t = FitnessTracker::default();
        for _ in 0..12 {
            t.record_kicks(&[0], &w);
        }
        assert_eq!(t.counts[0].kicks, 12);
        assert_eq!(t.counts[0].counted_kicks, 10);
        assert_eq!(t.fitness(&w)[0], 10.0 * 20_000.0);
        // The 12th kick was not counted, so it going out costs nothing.
        t.record_out();
        assert_eq!(t.counts[0].out_kicks, 1);
        assert_eq!(t.fitness(&w)[0], 200_000.0);

        let mut t = FitnessTracker::default();
        t.record_kicks(&[1], &w);
        t.record_kicks(&[1, 0], &w);
        t.record_out();
        // Away: one full kick and one half kick; home: one half kick.
        assert_eq!(t.fitness(&w), [10_000.0, 30_000.0]);
        // An out without a new kick does not count twice.
        t.record_out();
        assert_eq!(t.fitness(&w), [10_000.0, 30_000.0]);
        // A goal clears the last kick, so a later out does not touch it.
        t.record_kicks(&[0], &w);
        t.record_goal(0);
        t.record_out();
        assert_eq!(t.fitness(&w)[0], 10_000.0 + 20_000.0 + 1e7);
    }
}
