//! The 13 egocentric inputs of the paper's Table 1 (SPEC 2).
//!
//! Everything is relative to the observing player's position and body
//! direction, so a team sees the same kind of world on either side and one
//! network can play home or away.

use glam::Vec2;

use crate::atan2::atan2_lanes;
use crate::config::MatchConfig;
use crate::geometry::{border_crossings_lanes, units_from_degrees, wrap_degrees_lanes};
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

/// Observers computed together: 8 players a pass, a width the compiler turns
/// into SIMD lanes (two SSE registers, one AVX2 register).
const LANES: usize = 8;

/// The nearest player of a team in each of the three sectors of 8 observers
/// at once, by squared distance: `nearest[sector][lane]`, infinity for an
/// empty sector. The observers are the lanes (positions `at_x`, `at_y`, body
/// axes forward = (c, s), left = (-s, c)) and the team's players are taken
/// one after another, so no lane ever has to be folded into another. The
/// arithmetic is [`sector_of`]'s and `Vec2::dot`'s, operation for operation;
/// a minimum of numbers that are never NaN or -0 does not depend on the
/// order they come in, so the result is bit-identical to testing the pairs
/// one by one. An observer itself (relative position 0, not in front) is in
/// no sector.
#[inline(always)]
fn nearest_in_sectors(
    team: &[Body],
    at_x: &[f32; LANES],
    at_y: &[f32; LANES],
    c: &[f32; LANES],
    s: &[f32; LANES],
) -> [[f32; LANES]; 3] {
    let inf = f32::INFINITY;
    let mut nearest = [[inf; LANES]; 3];
    for other in team {
        for l in 0..LANES {
            let rx = other.pos.x - at_x[l];
            let ry = other.pos.y - at_y[l];
            let forward = rx * c[l] + ry * s[l];
            let left = rx * -s[l] + ry * c[l];
            let d2 = rx * rx + ry * ry;
            let side = left.abs();
            // sector_of: in the 90-degree cone, then centre, right of it, left of it.
            let cone = forward > 0.0 && side <= forward;
            let centre = side <= forward * TAN_15;
            let in_cone = if cone { d2 } else { inf };
            let outer = if centre { inf } else { in_cone };
            let [m1, m2, m3] = &mut nearest;
            m1[l] = smaller(if left < 0.0 { outer } else { inf }, m1[l]);
            m2[l] = smaller(if centre { in_cone } else { inf }, m2[l]);
            m3[l] = smaller(if left < 0.0 { inf } else { outer }, m3[l]);
        }
    }
    nearest
}

/// The smaller of two numbers that are never NaN (a hit's squared distance has
/// a finite forward component, so neither coordinate is NaN): what `f32::min`
/// gives them, in one `minps` instead of `min`'s NaN handling.
#[inline(always)]
fn smaller(a: f32, b: f32) -> f32 {
    if a < b {
        a
    } else {
        b
    }
}

/// Writes every player's observation into `out` (num_players x 13, match order).
/// Team of player i: home when i < players_per_team.
///
/// On a CPU with AVX2 the same code runs compiled for it (8 lanes to a
/// register instead of 4); Rust never fuses or reorders float operations, so
/// both builds give the same bits.
pub fn observe_all(config: &MatchConfig, players: &[Body], ball: &Ball, out: &mut [f32]) {
    let mut directions = [0.0f32; 2 * crate::config::MAX_PLAYERS_PER_TEAM];
    for (d, b) in directions.iter_mut().zip(players) {
        *d = b.dir;
    }
    let mut headings = [Vec2::ZERO; 2 * crate::config::MAX_PLAYERS_PER_TEAM];
    units_from_degrees(&directions[..players.len()], &mut headings[..players.len()]);
    observe_all_with_headings(config, players, &headings[..players.len()], ball, out);
}

/// [`observe_all`] with every player's heading already at hand:
/// `headings[i] = unit_from_degrees(players[i].dir)` (the cycle computes them
/// for the dash); one heading a player.
pub(crate) fn observe_all_with_headings(
    config: &MatchConfig,
    players: &[Body],
    headings: &[Vec2],
    ball: &Ball,
    out: &mut [f32],
) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has just been checked to support AVX2.
        unsafe { observe_all_avx2(config, players, headings, ball, out) };
        return;
    }
    observe_all_portable(config, players, headings, ball, out);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn observe_all_avx2(
    config: &MatchConfig,
    players: &[Body],
    headings: &[Vec2],
    ball: &Ball,
    out: &mut [f32],
) {
    observe_all_portable(config, players, headings, ball, out);
}

#[inline(always)]
fn observe_all_portable(
    config: &MatchConfig,
    players: &[Body],
    headings: &[Vec2],
    ball: &Ball,
    out: &mut [f32],
) {
    assert_eq!(players.len(), headings.len(), "one heading a player");
    // Fewer bodies than a team (a caller's slip, never a match): all are home, as before.
    let n = config.players_per_team.min(players.len());
    let count = players.len();
    let d_max = config.max_distance;
    let hl = config.field.half_length();
    let hw = config.field.half_width();

    // The inputs as columns, one slot a player. Padding slots are a player
    // at the centre facing +x, computed and never read.
    let mut columns = [[0.0f32; PLAYER_SLOTS]; OBS_SIZE];
    let mut pos_x = [0.0f32; PLAYER_SLOTS];
    let mut pos_y = [0.0f32; PLAYER_SLOTS];
    let mut head_x = [1.0f32; PLAYER_SLOTS];
    let mut head_y = [0.0f32; PLAYER_SLOTS];
    let mut body_dir = [0.0f32; PLAYER_SLOTS];
    // The x of each player's own and opponent goal (both on the centre line).
    let mut own_goal_x = [0.0f32; PLAYER_SLOTS];
    let mut opponent_goal_x = [0.0f32; PLAYER_SLOTS];
    for (i, (me, &fwd)) in players.iter().zip(headings).enumerate() {
        let home = i < n;
        pos_x[i] = me.pos.x;
        pos_y[i] = me.pos.y;
        head_x[i] = fwd.x;
        head_y[i] = fwd.y;
        body_dir[i] = me.dir;
        (own_goal_x[i], opponent_goal_x[i]) = if home { (-hl, hl) } else { (hl, -hl) };
    }

    // Everything else 8 players at a time: the square roots, the two
    // arctangents and the border ray (one at a time, the libm arctangent
    // alone was a fifth of a whole game).
    for k in 0..count.div_ceil(LANES) {
        let span = k * LANES..(k + 1) * LANES;
        let lane = |column: &[f32; PLAYER_SLOTS]| -> [f32; LANES] {
            column[span.clone()].try_into().expect("whole lanes")
        };
        let (px, py, dir) = (lane(&pos_x), lane(&pos_y), lane(&body_dir));
        let (own_x, opp_x) = (lane(&own_goal_x), lane(&opponent_goal_x));
        // Vec2 differences and glam's length(): (x * x + y * y).sqrt().
        let to_ball_x: [f32; LANES] = std::array::from_fn(|l| ball.pos.x - px[l]);
        let to_ball_y: [f32; LANES] = std::array::from_fn(|l| ball.pos.y - py[l]);
        let to_goal_x: [f32; LANES] = std::array::from_fn(|l| opp_x[l] - px[l]);
        let to_goal_y: [f32; LANES] = std::array::from_fn(|l| 0.0 - py[l]);
        let to_own_x: [f32; LANES] = std::array::from_fn(|l| own_x[l] - px[l]);
        let length = |x: &[f32; LANES], y: &[f32; LANES]| -> [f32; LANES] {
            std::array::from_fn(|l| (x[l] * x[l] + y[l] * y[l]).sqrt().min(d_max))
        };
        let ball_distance = length(&to_ball_x, &to_ball_y);
        let own_goal_distance = length(&to_own_x, &to_goal_y);
        let opponent_goal_distance = length(&to_goal_x, &to_goal_y);
        let ball_direction = relative_to_body(&to_ball_y, &to_ball_x, &dir);
        let goal_direction = relative_to_body(&to_goal_y, &to_goal_x, &dir);
        let (c, s) = (lane(&head_x), lane(&head_y));
        let (seen, far) = border_crossings_lanes(&px, &py, &c, &s, hl, hw);
        let border_distance: [f32; LANES] = std::array::from_fn(|l| far[l].min(d_max));
        // Nearest per sector by squared distance; one square root per sector at the end.
        let of_home = nearest_in_sectors(&players[..n], &px, &py, &c, &s);
        let of_away = nearest_in_sectors(&players[n..count], &px, &py, &c, &s);
        for sector in 0..3 {
            for l in 0..LANES {
                let home = k * LANES + l < n;
                let (mates, opponents) = if home {
                    (of_home[sector][l], of_away[sector][l])
                } else {
                    (of_away[sector][l], of_home[sector][l])
                };
                columns[index::TEAMMATE_SECTOR_1 + sector][k * LANES + l] = mates.sqrt().min(d_max);
                columns[index::OPPONENT_SECTOR_1 + sector][k * LANES + l] =
                    opponents.sqrt().min(d_max);
            }
        }
        for (input, values) in [
            (index::BALL_DISTANCE, ball_distance),
            (index::BALL_DIRECTION, ball_direction),
            (index::BORDERS_SEEN, seen),
            (index::BORDER_DISTANCE, border_distance),
            (index::OWN_GOAL_DISTANCE, own_goal_distance),
            (index::OPPONENT_GOAL_DISTANCE, opponent_goal_distance),
            (index::OPPONENT_GOAL_DIRECTION, goal_direction),
        ] {
            columns[input][span.clone()].copy_from_slice(&values);
        }
    }

    for (i, out_row) in out.chunks_exact_mut(OBS_SIZE).take(count).enumerate() {
        let mut row: [f32; OBS_SIZE] = std::array::from_fn(|input| columns[input][i]);
        if config.normalize {
            units::normalize_observation(&mut row, d_max);
        }
        out_row.copy_from_slice(&row);
    }
}

/// One slot a player, whole lanes of them.
const PLAYER_SLOTS: usize = (2 * crate::config::MAX_PLAYERS_PER_TEAM).div_ceil(LANES) * LANES;

/// The direction of (x, y) relative to the body, in degrees in [-180, 180),
/// lane by lane; 0 for a zero vector (the body's own place).
#[inline(always)]
fn relative_to_body(y: &[f32; LANES], x: &[f32; LANES], body_dir: &[f32; LANES]) -> [f32; LANES] {
    let radians = atan2_lanes(y, x);
    let absolute = wrap_degrees_lanes::<LANES>(&std::array::from_fn(|l| radians[l].to_degrees()));
    let relative = wrap_degrees_lanes::<LANES>(&std::array::from_fn(|l| absolute[l] - body_dir[l]));
    std::array::from_fn(|l| {
        if x[l] == 0.0 && y[l] == 0.0 {
            0.0
        } else {
            relative[l]
        }
    })
}

/// The sensors as they were before the structure-of-arrays rewrite (issue 19):
/// one player at a time, a branch per pair. Kept as the oracle the new code
/// must match bit for bit. Its arctangent, sine and cosine are the
/// simulator's own ([`crate::atan2`], [`crate::sincos`]), which are checked
/// against the C library's separately, where that is the ported code.
#[cfg(test)]
pub(crate) mod reference {
    use super::*;

    use crate::geometry::{border_crossings, degrees_of, wrap_degrees};

    /// The direction of `v` relative to the body, one arctangent at a time
    /// (the same function the lanes compute, [`crate::atan2`]).
    fn relative_direction(v: Vec2, body_dir: f32) -> f32 {
        if v == Vec2::ZERO {
            0.0
        } else {
            wrap_degrees(degrees_of(v) - body_dir)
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
            let (s, c) = crate::sincos::sin_cos(b.dir.to_radians());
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

    /// Both implementations on one state, compared bit for bit.
    fn assert_same_as_reference(cfg: &MatchConfig, players: &[Body], ball: Vec2) {
        let ball = Ball {
            pos: ball,
            vel: Vec2::ZERO,
        };
        let mut new = vec![0.0; players.len() * OBS_SIZE];
        let mut old = vec![0.0; players.len() * OBS_SIZE];
        observe_all(cfg, players, &ball, &mut new);
        reference::observe_all(cfg, players, &ball, &mut old);
        // The portable build too (observe_all may have taken the AVX2 one).
        let mut portable = vec![0.0; players.len() * OBS_SIZE];
        let headings: Vec<Vec2> = players.iter().map(|b| unit_from_degrees(b.dir)).collect();
        observe_all_portable(cfg, players, &headings, &ball, &mut portable);
        assert_eq!(
            portable.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            old.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            "portable build"
        );
        for (k, (a, b)) in new.iter().zip(&old).enumerate() {
            assert_eq!(
                a.to_bits(),
                b.to_bits(),
                "player {} input {}: new {a} old {b}",
                k / OBS_SIZE,
                k % OBS_SIZE
            );
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(2000))]

        /// Random states of every team size, inside and beyond the field.
        #[test]
        fn structure_of_arrays_sensors_match_the_reference_bit_for_bit(
            n in 1usize..=30,
            seed in proptest::prelude::any::<u64>(),
            normalize in proptest::prelude::any::<bool>(),
            max_distance in 5.0f32..200.0,
        ) {
            use rand::{Rng, SeedableRng};
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let cfg = MatchConfig { normalize, max_distance, ..config(n) };
            let players: Vec<Body> = (0..2 * n)
                .map(|_| body(
                    rng.random_range(-60.0..60.0),
                    rng.random_range(-40.0..40.0),
                    rng.random_range(-180.0..180.0),
                ))
                .collect();
            let ball = Vec2::new(rng.random_range(-60.0..60.0), rng.random_range(-40.0..40.0));
            assert_same_as_reference(&cfg, &players, ball);
        }
    }

    #[test]
    fn sensors_match_the_reference_on_sector_edges_and_shared_spots() {
        // A lattice with headings in steps of 15 degrees: many players lie exactly
        // on a sector edge (0, +-15, +-45 degrees), straight behind, or on the
        // observer's own spot.
        for n in [1usize, 4, 8, 9, 11, 16, 30] {
            for turn in 0..24 {
                let players: Vec<Body> = (0..2 * n)
                    .map(|k| {
                        let (a, b) = ((k % 5) as f32, (k / 5 % 4) as f32);
                        body(
                            10.0 * a - 20.0,
                            10.0 * b - 15.0,
                            (15 * ((k + turn) % 24)) as f32 - 180.0,
                        )
                    })
                    .collect();
                assert_same_as_reference(&config(n), &players, Vec2::new(0.0, 5.0));
            }
        }
        // Non-finite positions (set_state does not refuse them): the same bits too.
        let odd = [
            body(f32::NAN, 0.0, 0.0),
            body(1.0, f32::INFINITY, 30.0),
            body(f32::NEG_INFINITY, f32::INFINITY, -90.0),
            body(5.0, 0.0, 179.0),
            body(0.0, 0.0, 0.0),
            body(3.0, 1.0, 45.0),
        ];
        assert_same_as_reference(&config(3), &odd, Vec2::new(1.0, 1.0));
    }

    #[test]
    fn sensors_match_the_reference_through_whole_games() {
        // Real trajectories: players dash, turn and kick; every cycle compared.
        use crate::game::Match;
        for seed in 0..4u64 {
            let cfg = MatchConfig {
                noise: true,
                start_jitter: 2.0,
                ..config(11)
            };
            let mut m = Match::new(cfg.clone(), seed).unwrap();
            let mut cycle = 0;
            while !m.is_over() {
                let actions: Vec<f32> = (0..22)
                    .flat_map(|i| {
                        let t = (cycle * 7 + i * 13 + seed as usize) % 97;
                        [
                            100.0 - t as f32,
                            t as f32 * 3.7 - 180.0,
                            100.0,
                            t as f32 - 50.0,
                        ]
                    })
                    .collect();
                m.step(&actions).unwrap();
                assert_same_as_reference(&cfg, &m.state().players, m.state().ball.pos);
                cycle += 1;
            }
        }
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
