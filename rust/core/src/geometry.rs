//! Angles in degrees and the few geometric queries the sensors need.

use glam::Vec2;

/// Wraps an angle in degrees into [-180, 180).
#[inline]
pub fn wrap_degrees(angle: f32) -> f32 {
    // Fast path for the sums and differences of two wrapped angles the simulator makes.
    if (-180.0..180.0).contains(&angle) {
        return angle;
    }
    if (-540.0..540.0).contains(&angle) {
        let shifted = if angle >= 180.0 {
            angle - 360.0
        } else {
            angle + 360.0
        };
        if (-180.0..180.0).contains(&shifted) {
            return shifted;
        }
    }
    let wrapped = (angle + 180.0).rem_euclid(360.0) - 180.0;
    // rem_euclid can return exactly 360 for tiny negative inputs; keep the half-open range.
    if wrapped >= 180.0 {
        wrapped - 360.0
    } else {
        wrapped
    }
}

/// [`wrap_degrees`] lane by lane, the same bits: the fast paths as selects
/// (every angle a match makes is within a turn and a half), the general
/// path only when some lane needs it (NaN, or beyond 540 degrees).
#[inline(always)]
pub fn wrap_degrees_lanes<const N: usize>(angles: &[f32; N]) -> [f32; N] {
    let mut out = [0.0; N];
    let mut general = false;
    for l in 0..N {
        let a = angles[l];
        // Within [-540, 540) the shifted angle is exact and in [-180, 180).
        let shifted = if a >= 180.0 { a - 360.0 } else { a + 360.0 };
        out[l] = if (-180.0..180.0).contains(&a) {
            a
        } else {
            shifted
        };
        general |= !(-540.0..540.0).contains(&a);
    }
    if general {
        for l in 0..N {
            out[l] = wrap_degrees(angles[l]);
        }
    }
    out
}

/// Unit vector of a direction in degrees (counter-clockwise from +x),
/// through the simulator's own sine and cosine ([`crate::sincos`]), the same
/// on every platform.
#[inline]
pub fn unit_from_degrees(angle: f32) -> Vec2 {
    let (s, c) = crate::sincos::sin_cos(angle.to_radians());
    Vec2::new(c, s)
}

/// [`unit_from_degrees`] of every angle into `out`, 8 at a time (the
/// players' headings, each cycle): the same bits, and on a CPU with AVX2 and
/// FMA compiled for them, chosen at run time.
pub fn units_from_degrees(angles: &[f32], out: &mut [Vec2]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
        // SAFETY: the CPU has just been checked to support AVX2 and FMA.
        unsafe { units_from_degrees_fma(angles, out) };
        return;
    }
    units_from_degrees_portable(angles, out);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn units_from_degrees_fma(angles: &[f32], out: &mut [Vec2]) {
    // SAFETY: this function runs only where AVX2 and FMA are.
    units_with(angles, out, |radians| unsafe {
        crate::sincos::sin_cos_8_fma(radians)
    });
}

fn units_from_degrees_portable(angles: &[f32], out: &mut [Vec2]) {
    units_with(angles, out, crate::sincos::sin_cos_lanes);
}

/// The loop of [`units_from_degrees`] around one 8-lane sine and cosine.
#[inline(always)]
fn units_with(
    angles: &[f32],
    out: &mut [Vec2],
    sin_cos_8: impl Fn(&[f32; 8]) -> ([f32; 8], [f32; 8]),
) {
    for (angles, out) in angles.chunks(8).zip(out.chunks_mut(8)) {
        let mut radians = [0.0f32; 8];
        for (r, a) in radians.iter_mut().zip(angles) {
            *r = a.to_radians();
        }
        let (sin, cos) = sin_cos_8(&radians);
        for (l, unit) in out.iter_mut().enumerate() {
            *unit = Vec2::new(cos[l], sin[l]);
        }
    }
}

/// Direction of a vector in degrees, in [-180, 180): through the
/// simulator's own arctangent ([`crate::atan2`]), the same on every platform.
#[inline]
pub fn degrees_of(v: Vec2) -> f32 {
    wrap_degrees(crate::atan2::atan2(v.y, v.x).to_degrees())
}

/// Where a ray from `origin` along `dir` crosses the border of the rectangle
/// |x| <= half_x, |y| <= half_y: (number of crossings, distance to the farthest).
///
/// From inside there is exactly one crossing (the exit). From outside there are
/// two when the ray passes through the field and none otherwise; a ray that only
/// grazes a corner counts as none.
pub fn border_crossings(origin: Vec2, dir: Vec2, half_x: f32, half_y: f32) -> (u32, f32) {
    let inside = origin.x.abs() <= half_x && origin.y.abs() <= half_y;
    // Slab method: the ray is inside the box for t in [t_near, t_far].
    let mut t_near = f32::NEG_INFINITY;
    let mut t_far = f32::INFINITY;
    for (o, d, h) in [(origin.x, dir.x, half_x), (origin.y, dir.y, half_y)] {
        if d.abs() < 1e-12 {
            if o.abs() > h {
                return (0, 0.0);
            }
        } else {
            let t1 = (-h - o) / d;
            let t2 = (h - o) / d;
            let (lo, hi) = if t1 < t2 { (t1, t2) } else { (t2, t1) };
            t_near = t_near.max(lo);
            t_far = t_far.min(hi);
        }
    }
    if inside {
        return (1, t_far.max(0.0));
    }
    if t_far > t_near && t_near > 0.0 {
        (2, t_far)
    } else {
        (0, 0.0)
    }
}

/// [`border_crossings`] for N rays at once, as a structure of arrays:
/// (crossings as a float, distance to the farthest) per lane. Every branch
/// of the scalar code is computed in every lane and picked by a select, with
/// the same operations in the same order, so each lane has the scalar
/// function's bits (NaN and zero directions included).
#[inline(always)]
pub fn border_crossings_lanes<const N: usize>(
    origin_x: &[f32; N],
    origin_y: &[f32; N],
    dir_x: &[f32; N],
    dir_y: &[f32; N],
    half_x: f32,
    half_y: f32,
) -> ([f32; N], [f32; N]) {
    let mut counts = [0.0; N];
    let mut far = [0.0; N];
    for l in 0..N {
        let (ox, oy, dx, dy) = (origin_x[l], origin_y[l], dir_x[l], dir_y[l]);
        let inside = ox.abs() <= half_x && oy.abs() <= half_y;
        let mut t_near = f32::NEG_INFINITY;
        let mut t_far = f32::INFINITY;
        let mut missed = false;
        for (o, d, h) in [(ox, dx, half_x), (oy, dy, half_y)] {
            let parallel = d.abs() < 1e-12;
            missed |= parallel & (o.abs() > h);
            let t1 = (-h - o) / d;
            let t2 = (h - o) / d;
            let ordered = t1 < t2;
            let lo = if ordered { t1 } else { t2 };
            let hi = if ordered { t2 } else { t1 };
            t_near = if parallel { t_near } else { t_near.max(lo) };
            t_far = if parallel { t_far } else { t_far.min(hi) };
        }
        let through = t_far > t_near && t_near > 0.0;
        let (count, distance) = if inside {
            (1.0, t_far.max(0.0))
        } else if through {
            (2.0, t_far)
        } else {
            (0.0, 0.0)
        };
        counts[l] = if missed { 0.0 } else { count };
        far[l] = if missed { 0.0 } else { distance };
    }
    (counts, far)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_over_lanes_match_one_angle_at_a_time_bit_for_bit() {
        let angles: Vec<f32> = (0..7_003).map(|k| k as f32 * 0.0517 - 181.0).collect();
        let mut units = vec![Vec2::ZERO; angles.len()];
        units_from_degrees(&angles, &mut units);
        for (a, u) in angles.iter().zip(&units) {
            let one = unit_from_degrees(*a);
            assert_eq!(
                (one.x.to_bits(), one.y.to_bits()),
                (u.x.to_bits(), u.y.to_bits()),
                "{a}"
            );
        }
    }

    #[test]
    fn wrapping_over_lanes_matches_one_angle_at_a_time_bit_for_bit() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let special = [
            180.0f32,
            -180.0,
            540.0,
            -540.0,
            539.99994,
            -0.0,
            f32::NAN,
            1e9,
            -360.0,
        ];
        // Mostly batches within a turn and a half (the selects), a quarter
        // with lanes that need the general path.
        for round in 0..40_000 {
            let angles: [f32; 8] = std::array::from_fn(|_| {
                if round % 4 == 0 && rng.random_bool(0.2) {
                    special[rng.random_range(0..special.len())]
                } else {
                    rng.random_range(-540.0..540.0)
                }
            });
            let lanes = wrap_degrees_lanes(&angles);
            for l in 0..8 {
                let one = wrap_degrees(angles[l]);
                assert!(one.to_bits() == lanes[l].to_bits() || (one.is_nan() && lanes[l].is_nan()));
            }
        }
    }

    #[test]
    fn border_crossings_over_lanes_match_one_ray_at_a_time_bit_for_bit() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(19);
        let (hx, hy) = (52.5, 34.0);
        // Positions on and off the lines, directions along the axes, zero, NaN.
        let special = [
            0.0f32,
            -0.0,
            hx,
            -hx,
            hy,
            -hy,
            1e-13,
            f32::NAN,
            f32::INFINITY,
            60.0,
        ];
        for _ in 0..20_000 {
            let mut draw = |scale: f32| {
                if rng.random_bool(0.25) {
                    special[rng.random_range(0..special.len())]
                } else {
                    rng.random_range(-scale..scale)
                }
            };
            let ox: [f32; 8] = std::array::from_fn(|_| draw(70.0));
            let oy: [f32; 8] = std::array::from_fn(|_| draw(50.0));
            let dx: [f32; 8] = std::array::from_fn(|_| draw(1.0));
            let dy: [f32; 8] = std::array::from_fn(|_| draw(1.0));
            let (counts, far) = border_crossings_lanes(&ox, &oy, &dx, &dy, hx, hy);
            for l in 0..8 {
                let (count, distance) =
                    border_crossings(Vec2::new(ox[l], oy[l]), Vec2::new(dx[l], dy[l]), hx, hy);
                let lane = (counts[l], far[l]);
                assert_eq!(count as f32, lane.0, "{:?}", (ox[l], oy[l], dx[l], dy[l]));
                let same = distance.to_bits() == lane.1.to_bits();
                assert!(
                    same || (distance.is_nan() && lane.1.is_nan()),
                    "{distance} {lane:?}"
                );
            }
        }
    }

    #[test]
    fn wrap_is_half_open() {
        assert_eq!(wrap_degrees(180.0), -180.0);
        assert_eq!(wrap_degrees(-180.0), -180.0);
        assert_eq!(wrap_degrees(190.0), -170.0);
        assert_eq!(wrap_degrees(-190.0), 170.0);
        assert_eq!(wrap_degrees(720.0 + 45.0), 45.0);
        assert!(wrap_degrees(-1e-9) < 180.0);
        assert_eq!(wrap_degrees(539.0), 179.0);
        assert_eq!(wrap_degrees(-540.0), -180.0);
        assert_eq!(wrap_degrees(-181.0), 179.0);
        assert!(wrap_degrees(f32::NAN).is_nan());
        // Fast and slow paths agree on a sweep of angles.
        for k in -4000..4000 {
            let a = k as f32 * 0.37;
            let slow = {
                let w = (a + 180.0).rem_euclid(360.0) - 180.0;
                if w >= 180.0 {
                    w - 360.0
                } else {
                    w
                }
            };
            assert!((wrap_degrees(a) - slow).abs() < 1e-3, "{a}");
        }
    }

    #[test]
    fn directions() {
        assert!((degrees_of(Vec2::new(0.0, 1.0)) - 90.0).abs() < 1e-5);
        assert!((degrees_of(Vec2::new(-1.0, 0.0)) + 180.0).abs() < 1e-5);
        let u = unit_from_degrees(90.0);
        assert!(u.x.abs() < 1e-6 && (u.y - 1.0).abs() < 1e-6);
    }
}
