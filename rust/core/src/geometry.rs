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

/// Unit vector of a direction in degrees (counter-clockwise from +x).
#[inline]
pub fn unit_from_degrees(angle: f32) -> Vec2 {
    let (s, c) = angle.to_radians().sin_cos();
    Vec2::new(c, s)
}

/// Direction of a vector in degrees, in [-180, 180).
#[inline]
pub fn degrees_of(v: Vec2) -> f32 {
    wrap_degrees(v.y.atan2(v.x).to_degrees())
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

#[cfg(test)]
mod tests {
    use super::*;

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
