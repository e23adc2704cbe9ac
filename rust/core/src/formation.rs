//! Start positions: a fixed formation in each half (SPEC 1).
//!
//! Home defends the -x goal, so its formation lies at x < 0; away gets the
//! same formation mirrored through the centre spot, (x, y) -> (-x, -y).
//! Player 0 keeps goal (from two players up); the others stand in lines of
//! at most four from the back, so eleven players make the classic 1-4-4-2.

use glam::Vec2;

use crate::config::FieldConfig;

/// Most players in one line of the formation.
const LINE_SIZE: usize = 4;

/// Home start positions for a team of `n`, in player order, on a field scaled from 105 x 68.
pub fn home_formation(n: usize, field: &FieldConfig) -> Vec<Vec2> {
    let sx = field.half_length() / 52.5;
    let sy = field.half_width() / 34.0;
    let mut spots = Vec::with_capacity(n);
    let outfield = if n >= 2 {
        spots.push(Vec2::new(-50.0, 0.0));
        n - 1
    } else {
        n
    };
    let lines = outfield.div_ceil(LINE_SIZE);
    for line in 0..lines {
        let in_line = (outfield - line * LINE_SIZE).min(LINE_SIZE);
        // Lines from x = -40 (defence) to x = -8 (attack); one line stands at -20.
        let x = if lines == 1 {
            -20.0
        } else {
            -40.0 + 32.0 * line as f32 / (lines - 1) as f32
        };
        for k in 0..in_line {
            let y = -28.0 + 56.0 * (k as f32 + 0.5) / in_line as f32;
            spots.push(Vec2::new(x, y));
        }
    }
    spots
        .iter()
        .map(|s| Vec2::new(s.x * sx, s.y * sy))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eleven_is_one_four_four_two() {
        let f = home_formation(11, &FieldConfig::default());
        assert_eq!(f.len(), 11);
        assert_eq!(f[0], Vec2::new(-50.0, 0.0));
        let mut xs: Vec<i32> = f[1..].iter().map(|p| p.x as i32).collect();
        xs.dedup();
        assert_eq!(xs, vec![-40, -24, -8]);
        assert_eq!(
            f[1..5].iter().map(|p| p.y).collect::<Vec<_>>(),
            vec![-21.0, -7.0, 7.0, 21.0]
        );
        assert_eq!(f[9].y, -14.0);
    }

    #[test]
    fn every_size_fits_in_own_half_without_overlap() {
        let field = FieldConfig::default();
        for n in 1..=30 {
            let f = home_formation(n, &field);
            assert_eq!(f.len(), n);
            for (i, a) in f.iter().enumerate() {
                assert!(a.x < 0.0 && a.x >= -52.5 && a.y.abs() < 34.0, "n={n} {a:?}");
                for b in &f[i + 1..] {
                    assert!(a.distance(*b) > 1.0, "n={n} overlap {a:?} {b:?}");
                }
            }
        }
    }
}
