//! The arctangent of the simulator: fdlibm's single-precision `atan2f`,
//! computed over lanes without branches so that the compiler vectorizes it.
//!
//! The sensors take two directions a player every cycle (ball and opponent
//! goal), 44 arctangents a cycle at 11 v 11; through the C library they were
//! a fifth of a full game's time (issue 19). The algorithm and constants are
//! fdlibm's (`e_atan2f.c`, `s_atanf.c`: Copyright (C) 1993 by Sun
//! Microsystems, Inc.; "Permission to use, copy, modify, and distribute this
//! software is freely granted, provided that this notice is preserved"),
//! which is glibc's `atan2f` until glibc took CORE-MATH's correctly rounded
//! one in 2025 (thresholds below as glibc has them). Every branch of the C code
//! is computed in every lane and the lane's case picked by a select, with
//! the same float operations in the same order (Rust neither fuses nor
//! reorders them), so each lane gives the C function's bits exactly:
//! observations, replays and pinned results are what they were with glibc's,
//! and now the same on every platform and C library.

/// The C code's constants, written as it writes them: decimal doubles
/// rounded to float (its comments' hex words are off by one in places).
const fn single(v: f64) -> f32 {
    v as f32
}

const PI_O_4: f32 = single(7.8539818525e-01);
const PI_O_2: f32 = single(1.5707963705e+00);
const PI: f32 = single(3.1415927410e+00);
const PI_LO: f32 = single(-8.7422776573e-08);
/// Added to the exact special results to raise "inexact"; it never changes them.
const TINY: f32 = single(1.0e-30);

/// Exponents of y and x this far apart: the quotient would overflow or
/// vanish, and its arctangent is pi/2 (or 0) to float precision anyway.
const QUOTIENT_EXPONENT_LIMIT: i32 = 60;
/// From 2^25 on (bits 0x4c00_0000) `atanf` returns pi/2 in two parts without
/// its polynomial: glibc's `s_atanf.c` has 2^25 here where fdlibm's has 2^34
/// (and comparing the two on millions of random inputs agrees: 2^25 matches
/// every one, 2^24 and 2^26 do not).
const ATANF_LARGE: i32 = 0x4c00_0000;

/// atan of 0.5, 1, 1.5 and infinity, split into a high and a low part.
const ATAN_HI: [f32; 4] = [
    single(4.6364760399e-01),
    single(7.8539812565e-01),
    single(9.8279368877e-01),
    single(1.5707962513e+00),
];
const ATAN_LO: [f32; 4] = [
    single(5.0121582440e-09),
    single(3.7748947079e-08),
    single(3.4473217170e-08),
    single(7.5497894159e-08),
];
/// The odd polynomial of atan on [-7/16, 7/16].
const AT: [f32; 11] = [
    single(3.3333334327e-01),
    single(-2.0000000298e-01),
    single(1.4285714924e-01),
    single(-1.1111110449e-01),
    single(9.0908870101e-02),
    single(-7.6918758452e-02),
    single(6.6610731184e-02),
    single(-5.8335702866e-02),
    single(4.9768779427e-02),
    single(-3.6531571299e-02),
    single(1.6285819933e-02),
];

/// `atan2(y, x)` in radians, in [-pi, pi], lane by lane: bit for bit
/// fdlibm's `atan2f` for every input, NaN, zeros and infinities included.
#[inline(always)]
pub fn atan2_lanes<const N: usize>(y: &[f32; N], x: &[f32; N]) -> [f32; N] {
    let mut out = [0.0; N];
    for l in 0..N {
        out[l] = atan2_lane(y[l], x[l]);
    }
    out
}

/// One lane of [`atan2_lanes`]; scalar callers use this.
#[inline(always)]
pub fn atan2(y: f32, x: f32) -> f32 {
    atan2_lane(y, x)
}

/// Picks `a` where `c` holds: a select, never a branch, once inlined.
#[inline(always)]
fn pick(c: bool, a: f32, b: f32) -> f32 {
    if c {
        a
    } else {
        b
    }
}

#[inline(always)]
fn atan2_lane(y: f32, x: f32) -> f32 {
    let hx = x.to_bits() as i32;
    let hy = y.to_bits() as i32;
    let ix = hx & 0x7fff_ffff;
    let iy = hy & 0x7fff_ffff;
    let x_negative = hx < 0;
    let y_negative = hy < 0;

    // The general case: the arctangent of |y/x|, then its quadrant.
    let k = (iy - ix) >> 23;
    let ratio = atan_of_non_negative((y / x).abs());
    let z = pick(
        k > QUOTIENT_EXPONENT_LIMIT,
        PI_O_2 + 0.5 * PI_LO,
        pick(x_negative && k < -QUOTIENT_EXPONENT_LIMIT, 0.0, ratio),
    );
    let z_past_half_turn = z - PI_LO;
    let general = pick(
        x_negative,
        pick(y_negative, z_past_half_turn - PI, PI - z_past_half_turn),
        pick(y_negative, -z, z),
    );

    // The special cases, last to first so that the first that holds wins.
    let half_turn = pick(y_negative, -PI - TINY, PI + TINY);
    let quarter_turn = pick(y_negative, -PI_O_2 - TINY, PI_O_2 + TINY);
    let both_infinite = pick(
        x_negative,
        pick(y_negative, -3.0 * PI_O_4 - TINY, 3.0 * PI_O_4 + TINY),
        pick(y_negative, -PI_O_4 - TINY, PI_O_4 + TINY),
    );
    let x_infinite = pick(
        iy == 0x7f80_0000,
        both_infinite,
        pick(x_negative, half_turn, pick(y_negative, -0.0, 0.0)),
    );
    let mut r = general;
    r = pick(iy == 0x7f80_0000, quarter_turn, r);
    r = pick(ix == 0x7f80_0000, x_infinite, r);
    r = pick(ix == 0, quarter_turn, r);
    r = pick(iy == 0, pick(x_negative, half_turn, y), r);
    // x = 1 goes straight to atanf(y) in the C code: the same bits as the
    // general case (atanf is odd, and its own large-argument result equals
    // the k > 60 one), so it needs no case of its own.
    pick(ix > 0x7f80_0000 || iy > 0x7f80_0000, x + y, r)
}

/// fdlibm's `atanf` for a >= 0 (or NaN, whose lane the caller overrides).
#[inline(always)]
fn atan_of_non_negative(a: f32) -> f32 {
    let ia = a.to_bits() as i32;
    // Argument reduction: atan(a) = atan(c) + atan((a - c) / (1 + a c)) for
    // c = 0.5, 1, 1.5 and infinity; below 7/16 no reduction (id -1).
    // Every lane computes every candidate and picks its own (selects, so
    // that the compiler keeps the lanes in one register).
    let below_7_16 = ia < 0x3ee0_0000;
    let below_11_16 = ia < 0x3f30_0000;
    let below_19_16 = ia < 0x3f98_0000;
    let below_39_16 = ia < 0x401c_0000;
    let by_interval = |unreduced: f32, half: f32, one: f32, one_and_half: f32, infinite: f32| {
        pick(
            below_7_16,
            unreduced,
            pick(
                below_11_16,
                half,
                pick(below_19_16, one, pick(below_39_16, one_and_half, infinite)),
            ),
        )
    };
    let numerator = by_interval(a, 2.0 * a - 1.0, a - 1.0, a - 1.5, -1.0);
    let denominator = by_interval(1.0, 2.0 + a, a + 1.0, 1.0 + 1.5 * a, a);
    let atan_hi = by_interval(0.0, ATAN_HI[0], ATAN_HI[1], ATAN_HI[2], ATAN_HI[3]);
    let atan_lo = by_interval(0.0, ATAN_LO[0], ATAN_LO[1], ATAN_LO[2], ATAN_LO[3]);
    // a / 1 is a, exactly, so the unreduced lane divides too.
    let t = numerator / denominator;
    let z = t * t;
    let w = z * z;
    let s1 = z * (AT[0] + w * (AT[2] + w * (AT[4] + w * (AT[6] + w * (AT[8] + w * AT[10])))));
    let s2 = w * (AT[1] + w * (AT[3] + w * (AT[5] + w * (AT[7] + w * AT[9]))));
    let unreduced = t - t * (s1 + s2);
    let reduced = atan_hi - ((t * (s1 + s2) - atan_lo) - t);
    let result = pick(below_7_16, unreduced, reduced);
    // Below 2^-29 atan(a) is a; from 2^25 on it is pi/2 in two parts.
    let result = pick(ia < 0x3100_0000, a, result);
    pick(ia >= ATANF_LARGE, ATAN_HI[3] + ATAN_LO[3], result)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    use crate::libm_oracle::{same, x86_64_glibc_version};

    /// Whether this binary's `f32::atan2` is glibc's fdlibm `atan2f` (glibc
    /// 2.40 and before, on x86_64): then it is an oracle for every input.
    fn libm_is_fdlibm() -> bool {
        x86_64_glibc_version().is_some_and(|v| v <= (2, 40))
    }

    /// `atan2f(y, x)` of glibc 2.36 on x86_64 (Debian 12), written down as
    /// bits [y, x, result]: the oracle on machines whose C library has
    /// another `atan2f`.
    #[rustfmt::skip]
    const GLIBC_2_36: [[u32; 3]; 74] = [
        [0x00000000, 0x00000000, 0x00000000], // atan2(0e0, 0e0)
        [0x00000000, 0x80000000, 0x40490fdb], // atan2(0e0, -0e0)
        [0x00000000, 0x3f800000, 0x00000000], // atan2(0e0, 1e0)
        [0x00000000, 0xbf800000, 0x40490fdb], // atan2(0e0, -1e0)
        [0x00000000, 0xc2520000, 0x40490fdb], // atan2(0e0, -5.25e1)
        [0x00000000, 0xff800000, 0x40490fdb], // atan2(0e0, -inf)
        [0x80000000, 0x00000000, 0x80000000], // atan2(-0e0, 0e0)
        [0x80000000, 0x80000000, 0xc0490fdb], // atan2(-0e0, -0e0)
        [0x80000000, 0x3f800000, 0x80000000], // atan2(-0e0, 1e0)
        [0x80000000, 0xbf800000, 0xc0490fdb], // atan2(-0e0, -1e0)
        [0x80000000, 0x3f000000, 0x80000000], // atan2(-0e0, 5e-1)
        [0x80000000, 0x42053333, 0x80000000], // atan2(-0e0, 3.33e1)
        [0x3f800000, 0x00000000, 0x3fc90fdb], // atan2(1e0, 0e0)
        [0x3f800000, 0x80000000, 0x3fc90fdb], // atan2(1e0, -0e0)
        [0x3f800000, 0x3f800000, 0x3f490fdb], // atan2(1e0, 1e0)
        [0x3f800000, 0xba83126f, 0x3fc9309f], // atan2(1e0, -1e-3)
        [0x3f800000, 0xc2b40000, 0x404859d1], // atan2(1e0, -9e1)
        [0xc0600000, 0x00000000, 0xbfc90fdb], // atan2(-3.5e0, 0e0)
        [0xc0600000, 0x80000000, 0xbfc90fdb], // atan2(-3.5e0, -0e0)
        [0xc0600000, 0xbf800000, 0xbfecaf2d], // atan2(-3.5e0, -1e0)
        [0xc0600000, 0x60ad78ec, 0x9f254867], // atan2(-3.5e0, 1e20)
        [0xc0600000, 0x3fc00000, 0xbf953c5c], // atan2(-3.5e0, 1.5e0)
        [0x42520000, 0x40000000, 0x3fc43027], // atan2(5.25e1, 2e0)
        [0x42520000, 0x9e3ce508, 0x3fc90fda], // atan2(5.25e1, -1e-20)
        [0xbe99999a, 0x00000000, 0xbfc90fdb], // atan2(-3e-1, 0e0)
        [0xbe99999a, 0xc2520000, 0xc048b23b], // atan2(-3e-1, -5.25e1)
        [0xbe99999a, 0xff800000, 0xc0490fdb], // atan2(-3e-1, -inf)
        [0x3a83126f, 0x80000000, 0x3fc90fdb], // atan2(1e-3, -0e0)
        [0x3a83126f, 0x3f000000, 0x3b031264], // atan2(1e-3, 5e-1)
        [0x3a83126f, 0x42053333, 0x37fbe901], // atan2(1e-3, 3.33e1)
        [0x40e00000, 0x3f800000, 0x3fb6e62c], // atan2(7e0, 1e0)
        [0x40e00000, 0xba83126f, 0x3fc91489], // atan2(7e0, -1e-3)
        [0x40e00000, 0xc2b40000, 0x4044181a], // atan2(7e0, -9e1)
        [0x4e800000, 0xbf800000, 0x3fc90fda], // atan2(1.0737418e9, -1e0)
        [0x4e800000, 0x60ad78ec, 0x2d3ce508], // atan2(1.0737418e9, 1e20)
        [0x4e800000, 0x3fc00000, 0x3fc90fdb], // atan2(1.0737418e9, 1.5e0)
        [0x0da24260, 0x40000000, 0x0d224260], // atan2(1e-30, 2e0)
        [0x0da24260, 0x9e3ce508, 0x40490fdb], // atan2(1e-30, -1e-20)
        [0x7f800000, 0x00000000, 0x3fc90fdb], // atan2(inf, 0e0)
        [0x7f800000, 0xc2520000, 0x3fc90fdb], // atan2(inf, -5.25e1)
        [0x7f800000, 0xff800000, 0x4016cbe4], // atan2(inf, -inf)
        [0x7fc00000, 0x80000000, 0x7fc00000], // atan2(NaN, -0e0)
        [0x7fc00000, 0x3f000000, 0x7fc00000], // atan2(NaN, 5e-1)
        [0x7fc00000, 0x42053333, 0x7fc00000], // atan2(NaN, 3.33e1)
        [0x42b40000, 0x3f800000, 0x3fc7a3c8], // atan2(9e1, 1e0)
        [0x42b40000, 0xba83126f, 0x3fc91038], // atan2(9e1, -1e-3)
        [0x42b40000, 0xc2b40000, 0x4016cbe4], // atan2(9e1, -9e1)
        [0xc2080000, 0xbf800000, 0xbfccd357], // atan2(-3.4e1, -1e0)
        [0xc2080000, 0x60ad78ec, 0xa0c8b359], // atan2(-3.4e1, 1e20)
        [0xc2080000, 0x3fc00000, 0xbfc36b25], // atan2(-3.4e1, 1.5e0)
        [0x3edc28f6, 0x40000000, 0x3e58dbda], // atan2(4.3e-1, 2e0)
        [0x3edc28f6, 0x9e3ce508, 0x3fc90fda], // atan2(4.3e-1, -1e-20)
        [0x3f30a3d7, 0x00000000, 0x3fc90fdb], // atan2(6.9e-1, 0e0)
        [0x3f30a3d7, 0xc2520000, 0x40483889], // atan2(6.9e-1, -5.25e1)
        [0x3f30a3d7, 0xff800000, 0x40490fdb], // atan2(6.9e-1, -inf)
        [0x3f9851ec, 0x80000000, 0x3fc90fdb], // atan2(1.19e0, -0e0)
        [0x3f9851ec, 0x3f000000, 0x3f9625b3], // atan2(1.19e0, 5e-1)
        [0x3f9851ec, 0x42053333, 0x3d124fb3], // atan2(1.19e0, 3.33e1)
        [0x401c28f6, 0x3f800000, 0x3f974684], // atan2(2.44e0, 1e0)
        [0x401c28f6, 0xba83126f, 0x3fc91d48], // atan2(2.44e0, -1e-3)
        [0x401c28f6, 0xc2b40000, 0x404753c6], // atan2(2.44e0, -9e1)
        // |y/x| in [7/16, 11/16) (the reduction by atan(1/2)), and either side of
        // 2^25, where atanf stops using its polynomial (fdlibm's 2^34 differs).
        [0x3f800000, 0x40000000, 0x3eed6338], // atan2(1.0, 2.0), |y/x| = 0.5
        [0x40400000, 0x40a00000, 0x3f0a58ef], // atan2(3.0, 5.0), |y/x| = 0.6
        [0xbf0ccccd, 0x3f8ccccd, 0xbeed6338], // atan2(-0.550000011920929, 1.100000023841858), |y/x| = 0.5
        [0x400ccccd, 0xc0800000, 0x4028e146], // atan2(2.200000047683716, -4.0), |y/x| = 0.55
        [0xc1500000, 0xc1c80000, 0xc02a5f69], // atan2(-13.0, -25.0), |y/x| = 0.52
        [0x4be4e1c0, 0x3fc00000, 0x3fc90fda], // atan2(30000000.0, 1.5), |y/x| = 2e+07
        [0xcc3ebc20, 0x40000000, 0xbfc90fda], // atan2(-50000000.0, 2.0), |y/x| = 2.5e+07
        [0x4d6e6b28, 0xc1200000, 0x3fc90fdb], // atan2(250000000.0, -10.0), |y/x| = 2.5e+07
        [0xce26e49c, 0xc1f00000, 0xbfc90fdb], // atan2(-700000000.0, -30.0), |y/x| = 2.333e+07
        [0x4b895440, 0x3f800000, 0x3fc90fda], // atan2(18000000.0, 1.0), |y/x| = 1.8e+07
        [0x4c189680, 0x3fa00000, 0x3fc90fda], // atan2(40000000.0, 1.25), |y/x| = 3.2e+07
        [0x4cbebc20, 0x40000000, 0x3fc90fdb], // atan2(100000000.0, 2.0), |y/x| = 5e+07
        [0xcd64e1c0, 0xc0a00000, 0xbfc90fda], // atan2(-240000000.0, -5.0), |y/x| = 4.8e+07
    ];

    #[test]
    fn matches_glibc_values_written_down() {
        for [y, x, expected] in GLIBC_2_36 {
            let (y, x) = (f32::from_bits(y), f32::from_bits(x));
            let got = atan2(y, x);
            assert!(
                same(got, f32::from_bits(expected)),
                "atan2({y:e}, {x:e}) = {got:e}"
            );
        }
    }

    #[test]
    fn matches_the_c_library_bit_for_bit() {
        if !libm_is_fdlibm() {
            eprintln!("skipped: this C library's atan2f is not fdlibm's");
            return;
        }
        let specials = [
            0.0f32,
            -0.0,
            1.0,
            -1.0,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            f32::MIN_POSITIVE,
            1e-45,
            f32::MAX,
            0.4375,
            0.6875,
            1.1875,
            2.4375,
            7.0 / 16.0,
            2f32.powi(34),
            2f32.powi(25),
            2f32.powi(24),
            2f32.powi(-29),
            2f32.powi(61),
            2f32.powi(-61),
        ];
        for &y in &specials {
            for &x in &specials {
                for (y, x) in [(y, x), (-y, x), (y, -x), (-y, -x)] {
                    assert!(same(atan2(y, x), y.atan2(x)), "atan2({y:e}, {x:e})");
                }
            }
        }
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(19);
        // Any bit patterns, then the field's scale (what the sensors see).
        let draws = 200_000;
        for _ in 0..draws {
            let (y, x) = (f32::from_bits(rng.random()), f32::from_bits(rng.random()));
            assert!(same(atan2(y, x), y.atan2(x)), "atan2({y:e}, {x:e})");
        }
        for _ in 0..draws {
            let y: f32 = rng.random_range(-120.0..120.0);
            let x: f32 = rng.random_range(-120.0..120.0);
            let ys = [y; 8];
            let xs = [x, -x, 1.0, y, -y, x * 1e-3, 0.0, x.round()];
            let lanes = atan2_lanes(&ys, &xs);
            for l in 0..8 {
                assert!(
                    same(lanes[l], ys[l].atan2(xs[l])),
                    "atan2({y:e}, {:e})",
                    xs[l]
                );
            }
        }
    }

    #[test]
    fn is_within_two_units_in_the_last_place_of_the_true_angle() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for _ in 0..200_000 {
            let y: f32 = rng.random_range(-200.0..200.0);
            let x: f32 = rng.random_range(-200.0..200.0);
            let exact = (y as f64).atan2(x as f64);
            let got = atan2(y, x) as f64;
            let ulp = (exact.abs() as f32).max(f32::MIN_POSITIVE);
            let ulp = (f32::from_bits(ulp.to_bits() + 1) - ulp) as f64;
            assert!(
                (got - exact).abs() <= 2.0 * ulp,
                "atan2({y}, {x}) = {got}, exact {exact}"
            );
        }
        assert_eq!(atan2(0.0, -1.0), PI);
        assert_eq!(atan2(-0.0, -1.0), -PI);
        assert_eq!(atan2(1.0, 0.0), PI_O_2);
        assert_eq!(atan2(-0.0, 1.0).to_bits(), (-0.0f32).to_bits());
        assert!(atan2(f32::NAN, 1.0).is_nan());
    }
}
