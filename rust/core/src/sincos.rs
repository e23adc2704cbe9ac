//! The sine and cosine of the simulator: the single-precision `sincosf` of
//! Arm's optimized routines (the one glibc ships since 2.28, in the build it
//! picks on x86_64 CPUs with FMA and AVX2), computed over lanes.
//!
//! Every player's heading is a sine and a cosine each cycle (22 at 11 v 11),
//! a tenth of a full game's time through the C library (issue 19). The
//! algorithm and constants are Arm's (Copyright (c) 2018-2024, Arm Limited,
//! MIT OR Apache-2.0 WITH LLVM-exception): the float widened to a double, a
//! reduction by pi/2 and two short polynomials, each multiply-add fused as
//! the FMA build of the C code fuses it. `f64::mul_add` is correctly rounded
//! on every platform, so each lane gives the C function's bits exactly, the
//! same everywhere (and fast where the CPU has FMA: the hot path is compiled
//! for it when it does).

/// One entry of the C code's table: the cosine polynomial negated in the
/// second, for quadrants 2 and 3.
struct Polynomials {
    c0: f64,
    c1: f64,
    c2: f64,
    c3: f64,
    c4: f64,
    s1: f64,
    s2: f64,
    s3: f64,
}

/// The coefficients as the C code writes them (hex floats), as bits.
const COSINE: [u64; 5] = [
    0x3ff0_0000_0000_0000, // 1
    0xbfdf_ffff_fd0c_621c, // -0x1.ffffffd0c621cp-2
    0x3fa5_5553_e106_8f19, // 0x1.55553e1068f19p-5
    0xbf56_c087_e89a_359d, // -0x1.6c087e89a359dp-10
    0x3ef9_9343_027b_f8c3, // 0x1.99343027bf8c3p-16
];
const SINE: [u64; 3] = [
    0xbfc5_5554_5995_a603, // -0x1.555545995a603p-3
    0x3f81_1076_0523_0bc4, // 0x1.1107605230bc4p-7
    0xbf29_94eb_3774_cf24, // -0x1.994eb3774cf24p-13
];

const fn polynomials_of(negate_cosine: bool) -> Polynomials {
    let sign = if negate_cosine { 1 << 63 } else { 0 };
    Polynomials {
        c0: f64::from_bits(COSINE[0] ^ sign),
        c1: f64::from_bits(COSINE[1] ^ sign),
        c2: f64::from_bits(COSINE[2] ^ sign),
        c3: f64::from_bits(COSINE[3] ^ sign),
        c4: f64::from_bits(COSINE[4] ^ sign),
        s1: f64::from_bits(SINE[0]),
        s2: f64::from_bits(SINE[1]),
        s3: f64::from_bits(SINE[2]),
    }
}

const POLYNOMIALS: [Polynomials; 2] = [polynomials_of(false), polynomials_of(true)];

/// Sign of the sine in quadrants 0..3.
const SIGN: [f64; 4] = [1.0, -1.0, -1.0, 1.0];
/// 2 / pi, scaled by 2^24 so that the quadrant lands in bits 24..31.
const HALF_PI_INVERSE_SCALED: f64 = f64::from_bits(0x4164_5f30_6dc9_c883);
/// pi / 2.
const HALF_PI: f64 = f64::from_bits(0x3ff9_21fb_5444_2d18);
/// 2 pi * 2^-64, for the large-argument reduction.
const PI63: f64 = f64::from_bits(0x3c19_21fb_5444_2d18);
/// 4 / pi to 192 bits, 8 new bits an entry (the C code's table).
const INV_PIO4: [u32; 24] = [
    0xa2, 0xa2f9, 0xa2f983, 0xa2f9836e, 0xf9836e4e, 0x836e4e44, 0x6e4e4415, 0x4e441529, 0x441529fc,
    0x1529fc27, 0x29fc2757, 0xfc2757d1, 0x2757d1f5, 0x57d1f534, 0xd1f534dd, 0xf534ddc0, 0x34ddc0db,
    0xddc0db62, 0xc0db6295, 0xdb629599, 0x6295993c, 0x95993c43, 0x993c4390, 0x3c439041,
];

/// The top 12 bits of a float without its sign: the exponent and the
/// mantissa's first 4 bits, what the C code compares.
#[inline(always)]
fn abstop12(x: f32) -> u32 {
    (x.to_bits() >> 20) & 0x7ff
}

/// abstop12 of pi/4 (as a float, 0x1.921fb6p-1), 2^-12 and 120.
const TOP_PIO4: u32 = 0x3f4;
const TOP_TINY: u32 = 0x398;
const TOP_120: u32 = 0x42f;

/// `(sin, cos)` of an angle in radians, lane by lane: bit for bit the C
/// `sincosf` for every input (NaN and infinities give NaN).
#[inline(always)]
pub fn sin_cos_lanes<const N: usize>(angles: &[f32; N]) -> ([f32; N], [f32; N]) {
    let mut sin = [0.0; N];
    let mut cos = [0.0; N];
    for l in 0..N {
        let y = angles[l];
        // Below pi/4 no reduction (quadrant 0); up to 120 the fast one,
        // computed for every lane and picked.
        let x = y as f64;
        let r = x * HALF_PI_INVERSE_SCALED;
        let n = ((r as i32).wrapping_add(0x80_0000)) >> 24;
        let reduced = (-(n as f64)).mul_add(HALF_PI, x);
        let small = abstop12(y) < TOP_PIO4;
        let n = if small { 0 } else { n };
        // SIGN[n & 3] as a select: -1 in quadrants 1 and 2 (x * -1 is -x).
        let negative = (n ^ (n >> 1)) & 1 != 0;
        let t = if small {
            x
        } else if negative {
            -reduced
        } else {
            reduced
        };
        let (s, c) = polynomials(t, t * t, n);
        let tiny = abstop12(y) < TOP_TINY;
        sin[l] = if tiny { y } else { s };
        cos[l] = if tiny { 1.0 } else { c };
    }
    redo_large_lanes(angles, &mut sin, &mut cos);
    (sin, cos)
}

/// The lanes at or beyond 120 (or not finite), which the fast reduction
/// cannot take, again through the exact one; a branch never taken by a
/// heading (at most pi).
#[inline(always)]
fn redo_large_lanes<const N: usize>(angles: &[f32; N], sin: &mut [f32; N], cos: &mut [f32; N]) {
    if angles.iter().any(|&y| abstop12(y) >= TOP_120) {
        for l in 0..N {
            if abstop12(angles[l]) >= TOP_120 {
                (sin[l], cos[l]) = sin_cos_large(angles[l]);
            }
        }
    }
}

/// [`sin_cos_lanes`] of 8 angles in AVX2 and FMA registers, 4 doubles at a
/// time: the same operations lane for lane (the compiler does not vectorize
/// the mixed integer and double lanes of the portable code by itself).
///
/// # Safety
/// The CPU must support AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
pub(crate) unsafe fn sin_cos_8_fma(angles: &[f32; 8]) -> ([f32; 8], [f32; 8]) {
    use std::arch::x86_64::*;
    let mut sin = [0.0f32; 8];
    let mut cos = [0.0f32; 8];
    for half in 0..2 {
        let at = half * 4;
        // SAFETY (all the loads and stores): 4 floats from offset 0 or 4 of 8.
        let y = _mm_loadu_ps(angles.as_ptr().add(at));
        let x = _mm256_cvtps_pd(y);
        let r = _mm256_mul_pd(x, _mm256_set1_pd(HALF_PI_INVERSE_SCALED));
        // (r as i32 + 0x80_0000) >> 24: truncation, then the quadrant.
        let n = _mm_srai_epi32::<24>(_mm_add_epi32(
            _mm256_cvttpd_epi32(r),
            _mm_set1_epi32(0x80_0000),
        ));
        let top = _mm_and_si128(
            _mm_srli_epi32::<20>(_mm_castps_si128(y)),
            _mm_set1_epi32(0x7ff),
        );
        let small = _mm_cmplt_epi32(top, _mm_set1_epi32(TOP_PIO4 as i32));
        let tiny = _mm_cmplt_epi32(top, _mm_set1_epi32(TOP_TINY as i32));
        let n = _mm_andnot_si128(small, n);
        let reduced = _mm256_fnmadd_pd(_mm256_cvtepi32_pd(n), _mm256_set1_pd(HALF_PI), x);
        // Masks of 64-bit lanes from the 32-bit ones.
        let wide = |m: __m128i| _mm256_castsi256_pd(_mm256_cvtepi32_epi64(m));
        let one = _mm_set1_epi32(1);
        let negative = _mm_cmpeq_epi32(
            _mm_and_si128(_mm_xor_si128(n, _mm_srai_epi32::<1>(n)), one),
            one,
        );
        let negated = _mm_cmpeq_epi32(_mm_and_si128(n, _mm_set1_epi32(2)), _mm_set1_epi32(2));
        let swapped = _mm_cmpeq_epi32(_mm_and_si128(n, one), one);
        let minus_reduced = _mm256_xor_pd(reduced, _mm256_set1_pd(-0.0));
        let t = _mm256_blendv_pd(reduced, minus_reduced, wide(negative));
        let t = _mm256_blendv_pd(t, x, wide(small));
        let pick =
            |a: f64, b: f64| _mm256_blendv_pd(_mm256_set1_pd(a), _mm256_set1_pd(b), wide(negated));
        let [p, q] = &POLYNOMIALS;
        let (c0, c1, c2, c3, c4) = (
            pick(p.c0, q.c0),
            pick(p.c1, q.c1),
            pick(p.c2, q.c2),
            pick(p.c3, q.c3),
            pick(p.c4, q.c4),
        );
        let (s1, s2, s3) = (
            _mm256_set1_pd(p.s1),
            _mm256_set1_pd(p.s2),
            _mm256_set1_pd(p.s3),
        );
        let x2 = _mm256_mul_pd(t, t);
        let x4 = _mm256_mul_pd(x2, x2);
        let x3 = _mm256_mul_pd(x2, t);
        let c2b = _mm256_fmadd_pd(x2, c4, c3);
        let s1b = _mm256_fmadd_pd(x2, s3, s2);
        let c1b = _mm256_fmadd_pd(x2, c1, c0);
        let x5 = _mm256_mul_pd(x3, x2);
        let x6 = _mm256_mul_pd(x4, x2);
        let sv = _mm256_fmadd_pd(x3, s1, t);
        let cv = _mm256_fmadd_pd(x4, c2, c1b);
        let sine = _mm256_cvtpd_ps(_mm256_fmadd_pd(x5, s1b, sv));
        let cosine = _mm256_cvtpd_ps(_mm256_fmadd_pd(x6, c2b, cv));
        let swapped = _mm_castsi128_ps(swapped);
        let tiny = _mm_castsi128_ps(tiny);
        let sin_out = _mm_blendv_ps(_mm_blendv_ps(sine, cosine, swapped), y, tiny);
        let cos_out = _mm_blendv_ps(_mm_blendv_ps(cosine, sine, swapped), _mm_set1_ps(1.0), tiny);
        _mm_storeu_ps(sin.as_mut_ptr().add(at), sin_out);
        _mm_storeu_ps(cos.as_mut_ptr().add(at), cos_out);
    }
    redo_large_lanes(angles, &mut sin, &mut cos);
    (sin, cos)
}

/// One lane of [`sin_cos_lanes`]; scalar callers use this (on a CPU with
/// FMA its multiply-adds are single instructions, not calls).
#[inline]
pub fn sin_cos(angle: f32) -> (f32, f32) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("fma") {
        // SAFETY: the CPU has just been checked to support FMA.
        return unsafe { sin_cos_one_fma(angle) };
    }
    let (s, c) = sin_cos_lanes(&[angle]);
    (s[0], c[0])
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "fma")]
fn sin_cos_one_fma(angle: f32) -> (f32, f32) {
    let (s, c) = sin_cos_lanes(&[angle]);
    (s[0], c[0])
}

/// The two polynomials on the reduced argument `x` (|x| <= pi/4), with
/// the quadrant `n` choosing the signs and whether sine and cosine swap.
#[inline(always)]
fn polynomials(x: f64, x2: f64, n: i32) -> (f32, f32) {
    let negated = n & 2 != 0;
    let pick = |a: f64, b: f64| if negated { b } else { a };
    let [p, q] = &POLYNOMIALS;
    let (c0, c1, c2, c3, c4) = (
        pick(p.c0, q.c0),
        pick(p.c1, q.c1),
        pick(p.c2, q.c2),
        pick(p.c3, q.c3),
        pick(p.c4, q.c4),
    );
    let (s1, s2, s3) = (p.s1, p.s2, p.s3);
    let x4 = x2 * x2;
    let x3 = x2 * x;
    let c2b = x2.mul_add(c4, c3);
    let s1b = x2.mul_add(s3, s2);
    let c1b = x2.mul_add(c1, c0);
    let x5 = x3 * x2;
    let x6 = x4 * x2;
    let s = x3.mul_add(s1, x);
    let c = x4.mul_add(c2, c1b);
    let sine = x5.mul_add(s1b, s) as f32;
    let cosine = x6.mul_add(c2b, c) as f32;
    if n & 1 != 0 {
        (cosine, sine)
    } else {
        (sine, cosine)
    }
}

/// |angle| >= 120 or not finite: the C code's exact reduction by 4/pi in
/// integers, or NaN.
#[cold]
fn sin_cos_large(y: f32) -> (f32, f32) {
    if abstop12(y) >= 0x7f8 {
        // The C code's y - y: NaN, with a NaN input's payload.
        #[allow(clippy::eq_op)]
        let nan = y - y;
        return (nan, nan);
    }
    let bits = y.to_bits();
    let sign = (bits >> 31) as i32;
    let table = &INV_PIO4[((bits >> 26) & 15) as usize..];
    let shift = (bits >> 23) & 7;
    let xi = ((bits & 0xff_ffff) | 0x80_0000) << shift;
    let res0 = xi.wrapping_mul(table[0]) as u64;
    let res1 = xi as u64 * table[4] as u64;
    let res2 = xi as u64 * table[8] as u64;
    let mut res = (res2 >> 32) | (res0 << 32);
    res = res.wrapping_add(res1);
    let n = res.wrapping_add(1 << 61) >> 62;
    res = res.wrapping_sub(n << 62);
    let x = (res as i64) as f64 * PI63;
    let n = n as i32;
    let quadrant = n.wrapping_add(sign);
    let t = x * SIGN[(quadrant & 3) as usize];
    // The signs follow n + sign, the swap n alone, as in the C code.
    polynomials(t, t * t, (quadrant & 2) | (n & 1))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    use crate::libm_oracle::{same, x86_64_glibc_version};

    /// Whether this binary's `f32::sin_cos` is the ported code: glibc 2.28 or
    /// later on x86_64, in the build glibc picks with FMA and AVX2 (the SSE2
    /// build does not fuse). Then it is an oracle for every input.
    fn libm_is_arm_sincosf() -> bool {
        #[cfg(target_arch = "x86_64")]
        let fused = std::arch::is_x86_feature_detected!("fma")
            && std::arch::is_x86_feature_detected!("avx2");
        #[cfg(not(target_arch = "x86_64"))]
        let fused = false;
        fused && x86_64_glibc_version().is_some_and(|v| v >= (2, 28))
    }

    /// `sinf(x)` and `cosf(x)` of glibc 2.36 on x86_64 with FMA and AVX2
    /// (Debian 12), written down as bits [x, sin, cos]: the oracle on
    /// machines whose C library has another `sincosf`.
    #[rustfmt::skip]
    const GLIBC_2_36: [[u32; 3]; 26] = [
        [0x00000000, 0x00000000, 0x3f800000], // 0.0
        [0x80000000, 0x80000000, 0x3f800000], // -0.0
        [0x3727c5ac, 0x3727c5ac, 0x3f800000], // 9.999999747378752e-06
        [0x39000000, 0x39000000, 0x3f800000], // 0.0001220703125
        [0x3f000000, 0x3ef57744, 0x3f60a940], // 0.5
        [0xbf000000, 0xbef57744, 0x3f60a940], // -0.5
        [0x3f490fda, 0x3f3504f3, 0x3f3504f4], // 0.7853981256484985
        [0x3f490fdb, 0x3f3504f3, 0x3f3504f3], // 0.7853981852531433
        [0xbf490fdb, 0xbf3504f3, 0x3f3504f3], // -0.7853981852531433
        [0x3f800000, 0x3f576aa4, 0x3f0a5140], // 1.0
        [0x40000000, 0x3f68c7b7, 0xbed51133], // 2.0
        [0x40490fdb, 0xb3bbbd2e, 0xbf800000], // 3.1415927410125732
        [0xc0400000, 0xbe1081c3, 0xbf7d7026], // -3.0
        [0x4096cbe4, 0xbf800000, 0x324cde2e], // 4.71238899230957
        [0x41200000, 0xbf0b44f8, 0xbf56cd64], // 10.0
        [0xc2053333, 0xbf738a4c, 0xbe9dc967], // -33.29999923706055
        [0x42c80000, 0xbf01a12e, 0x3f5cc0ee], // 100.0
        [0x42efcccd, 0x3efe2bff, 0x3f5e3a4d], // 119.9000015258789
        [0x42f10000, 0x3f665e1a, 0x3edf4f36], // 120.5
        [0xc47a0000, 0xbf53ae61, 0x3f0ff813], // -1000.0
        [0x49742400, 0xbeb33259, 0x3f6fcefd], // 1000000.0
        [0x60ad78ec, 0x3f281569, 0x3f411723], // 1.0000000200408773e+20
        [0xf149f2ca, 0x3f4a89b0, 0xbf1c9222], // -1.0000000150474662e+30
        [0x3f278d36, 0x3f1bd7ca, 0x3f4b1934], // 0.6544984579086304
        [0xc04067b4, 0xbe0a1663, 0xbf7da963], // -3.0063295364379883
        [0x40490cff, 0x3936e888, 0xbf800000], // 3.141418218612671
    ];

    #[test]
    fn matches_glibc_values_written_down() {
        for [x, sin, cos] in GLIBC_2_36 {
            let x = f32::from_bits(x);
            let (s, c) = sin_cos(x);
            assert_eq!((s.to_bits(), c.to_bits()), (sin, cos), "sin_cos({x:e})");
            let (ls, lc) = sin_cos_lanes(&[x; 8]);
            assert!(ls
                .iter()
                .zip(lc)
                .all(|(&a, b)| a.to_bits() == sin && b.to_bits() == cos));
        }
    }

    #[test]
    fn matches_the_c_library_bit_for_bit() {
        if !libm_is_arm_sincosf() {
            eprintln!("skipped: this C library's sincosf is not the one ported");
            return;
        }
        let check = |y: f32| {
            let (s, c) = sin_cos(y);
            assert!(
                same(s, y.sin()) && same(c, y.cos()),
                "sin_cos({y:e}) = {s:e}, {c:e}"
            );
        };
        for y in [
            0.0f32,
            -0.0,
            1.0,
            -1.0,
            f32::INFINITY,
            f32::NAN,
            120.0,
            -120.0,
            1e-40,
            1e30,
        ] {
            check(y);
        }
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(19);
        let draws = 200_000;
        for _ in 0..draws {
            check(f32::from_bits(rng.random()));
        }
        // Headings: every angle of a degree range, as radians.
        for _ in 0..draws {
            let degrees: f32 = rng.random_range(-200.0..200.0);
            check(degrees.to_radians());
        }
        for k in -3600..=3600 {
            check((k as f32 * 0.05).to_radians());
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn the_fma_registers_give_the_portable_bits() {
        if !(std::arch::is_x86_feature_detected!("avx2")
            && std::arch::is_x86_feature_detected!("fma"))
        {
            eprintln!("skipped: no AVX2 and FMA on this CPU");
            return;
        }
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(8);
        let specials = [
            0.0f32,
            -0.0,
            1e-5,
            -1e-5,
            0.785,
            -0.786,
            119.9,
            120.0,
            -3e5,
            f32::NAN,
        ];
        for _ in 0..200_000 {
            let angles: [f32; 8] = std::array::from_fn(|_| match rng.random_range(0..4) {
                0 => specials[rng.random_range(0..specials.len())],
                1 => f32::from_bits(rng.random()),
                _ => rng.random_range(-4.0..4.0),
            });
            // SAFETY: checked above.
            let (s, c) = unsafe { sin_cos_8_fma(&angles) };
            let (ps, pc) = sin_cos_lanes(&angles);
            for l in 0..8 {
                assert!(same(s[l], ps[l]) && same(c[l], pc[l]), "{:e}", angles[l]);
            }
        }
    }

    #[test]
    fn is_within_an_ulp_of_the_true_values() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for _ in 0..200_000 {
            let y: f32 = rng.random_range(-500.0..500.0);
            let (s, c) = sin_cos(y);
            for (got, exact) in [(s, (y as f64).sin()), (c, (y as f64).cos())] {
                let ulp = (exact.abs() as f32).max(f32::MIN_POSITIVE);
                let ulp = (f32::from_bits(ulp.to_bits() + 1) - ulp) as f64;
                assert!(
                    (got as f64 - exact).abs() <= ulp,
                    "sin_cos({y}) = {got}, exact {exact}"
                );
            }
        }
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert!(sin_cos(f32::INFINITY).0.is_nan());
    }
}
