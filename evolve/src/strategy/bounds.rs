//! The ranges that keep a strategy's arithmetic finite, for its settings and
//! for its state (checked when a checkpoint is read, and after every update
//! before one is written).
//!
//! The chain of reasons, from the genes up (n <= 1024 genes, see
//! [`super::cmaes::MAX_CMAES_GENES`]; f64 overflows past 1.8e308):
//! - Genes are clamped to +-1e6 ([`super::GENE_LIMIT`]); with scales of at
//!   least [`MIN_SCALE`] every search point a genome is read back as lies
//!   within +-[`MAX_POINT`] = 1e12, and the means are kept there too.
//! - A step (x - mean) / sigma is then at most 2e12 / [`MIN_SIGMA`] = 2e24,
//!   its square 4e48: CMA-ES's covariance stays below [`MAX_COVARIANCE`], its
//!   paths below [`MAX_PATH_C`] and [`MAX_PATH_SIGMA`], OpenAI-ES's gradient
//!   below 1e25, so Adam's moments stay below [`MAX_ADAM_M`] and
//!   [`MAX_ADAM_V`]. Each bound is a fixed point of its update: a state within
//!   them stays within them, and every sum, square and norm of it is finite.
//! - CMA-ES divides by its axis lengths: at least [`MIN_AXIS`] keeps
//!   C^(-1/2) y below 1e131; they are square roots of the covariance's
//!   eigenvalues, so at most [`MAX_AXIS`]. Its eigenvectors are orthonormal:
//!   no entry past 1.

use super::GENE_LIMIT;

/// Smallest gene scale (`weight_scale`, `bias_scale`): genes of +-1e6 are
/// then search points within +-[`MAX_POINT`].
pub const MIN_SCALE: f64 = 1e-6;
/// Largest gene scale (and largest step size).
pub const MAX_SCALE: f64 = 1e6;
/// Largest search point a genome is read back as, and largest mean.
pub const MAX_POINT: f64 = GENE_LIMIT / MIN_SCALE;
/// Smallest step size: CMA-ES keeps sigma in [MIN_SIGMA, MAX_SCALE], and
/// OpenAI-ES's width must be at least this.
pub const MIN_SIGMA: f64 = 1e-12;
/// Smallest Adam step size and epsilon: below, Adam's step rounds to 0 (and
/// 0 times a huge ratio is NaN) or m / (sqrt(v) + epsilon) overflows.
pub const MIN_ADAM: f64 = 1e-12;
pub const MAX_COVARIANCE: f64 = 1e90;
pub const MAX_PATH_C: f64 = 1e40;
pub const MAX_PATH_SIGMA: f64 = 1e140;
pub const MIN_AXIS: f64 = 1e-100;
pub const MAX_AXIS: f64 = 1e50;
/// Largest eigenvector entry (1, and room for rounding).
pub const MAX_EIGENVECTOR: f64 = 1.0 + 1e-6;
pub const MAX_ADAM_M: f64 = 1e30;
pub const MAX_ADAM_V: f64 = 1e60;

/// A number as a message shows it: 1e308, not its 309 digits.
pub(crate) fn show(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-4..1e16).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        v.to_string()
    }
}

/// An end of a range: 1e6, 1e-12, 0, 1.000001.
fn end(v: f64) -> String {
    if v == 0.0 || (1e-3..1e3).contains(&v.abs()) {
        v.to_string()
    } else {
        format!("{v:e}")
    }
}

/// Why a setting is outside [low, high] (NaN included): the allowed range.
pub(crate) fn range_problem(v: f64, low: f64, high: f64, why: &str) -> Option<String> {
    (!(low..=high).contains(&v))
        .then(|| format!("a number in [{}, {}] ({why})", end(low), end(high)))
}

/// Why a vector of a state is not `len` numbers within [low, high].
pub(crate) fn bounded_problem(
    name: &str,
    v: &[f64],
    len: usize,
    low: f64,
    high: f64,
) -> Option<String> {
    if v.len() != len {
        return Some(format!("`{name}` has {} values, expected {len}", v.len()));
    }
    v.iter().position(|x| !(low..=high).contains(x)).map(|i| {
        format!(
            "`{name}`[{i}] is {}, expected a number in [{}, {}]",
            show(v[i]),
            end(low),
            end(high)
        )
    })
}

/// Why a number of a state is not within [low, high].
pub(crate) fn number_problem(name: &str, v: f64, low: f64, high: f64) -> Option<String> {
    (!(low..=high).contains(&v)).then(|| {
        format!(
            "`{name}` is {}, expected a number in [{}, {}]",
            show(v),
            end(low),
            end(high)
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn problems_name_the_field_the_value_and_the_range() {
        assert_eq!(
            bounded_problem("mean", &[0.0, 1e308], 2, -MAX_POINT, MAX_POINT).unwrap(),
            "`mean`[1] is 1e308, expected a number in [-1e12, 1e12]"
        );
        assert!(bounded_problem("v", &[f64::NAN], 1, 0.0, 1.0)
            .unwrap()
            .contains("NaN"));
        assert_eq!(
            bounded_problem("v", &[1.0], 2, 0.0, 1.0).unwrap(),
            "`v` has 1 values, expected 2"
        );
        assert_eq!(
            number_problem("sigma", 5e-324, MIN_SIGMA, MAX_SCALE).unwrap(),
            "`sigma` is 5e-324, expected a number in [1e-12, 1e6]"
        );
        assert!(number_problem("sigma", 1.0, MIN_SIGMA, MAX_SCALE).is_none());
        assert_eq!(
            range_problem(1e-310, MIN_SCALE, MAX_SCALE, "why").unwrap(),
            "a number in [1e-6, 1e6] (why)"
        );
    }
}
