//! Branch-free `atan`, `sin` and `cos` for the tyre model, written so that a loop over a
//! small array of independent arguments compiles to straight-line (and, where the target
//! allows, SIMD) code instead of one libm call per value. Relative error below 1e-15
//! (about 4 ulp) against the correctly rounded value (tests against libm); results are
//! identical on every x86-64 target (no fused multiply-add, no lookup tables).
//!
//! * `atan`: Cody & Waite style argument reduction (Cody & Waite, "Software Manual for the
//!   Elementary Functions", 1980, ch. 11): with `a = |x|` and the nearest multiple
//!   `theta_k = k pi/8` of `atan(a)` (`k` from the thresholds `tan((2k+1) pi/16)`),
//!   `atan(a) = theta_k + atan(t)`, `t = (a cos theta_k - sin theta_k) / (a sin theta_k +
//!   cos theta_k)` (the tangent subtraction formula; `k = 4` gives `t = -1/a`), so
//!   `|t| <= tan(pi/16) = 0.199`. Then the Maclaurin series `atan t = sum (-1)^n
//!   t^(2n+1)/(2n+1)` to `n = 10`: alternating, so the truncation error is below the first
//!   omitted term, `|t| z^11 / 23 < 1.7e-17 |t|` with `z = t^2 <= 0.0396`.
//! * `sin`/`cos`: reduction by the nearest multiple of `pi/2`, `r = x - k pi/2` with `pi/2`
//!   split in two parts (Cody & Waite, ch. 8) so that `k pi/2` is exact for `|k| <= 2^20`,
//!   then the Maclaurin series of `sin r` to `r^17` and of `cos r` to `r^18` on
//!   `|r| <= pi/4` (truncation below `(pi/4)^19/19! = 9e-20`), and the quadrant selects
//!   `+-sin r` or `+-cos r`. Arguments with `|x| > 1e5` (never reached by the tyre model,
//!   whose arguments are bounded by `C pi/2` plus small shifts) go to libm.
//! * The polynomials in `z` are evaluated by Estrin's scheme (Knuth, "The Art of Computer
//!   Programming" vol. 2, 3rd ed., Sec. 4.6.4): pairs `c_2i + c_2i+1 z`, combined with
//!   `z^2`, then `z^4`, `z^8`; about 4 multiply-add levels instead of Horner's 8-9, which
//!   matters because the tyre model chains four of these evaluations (measured worst
//!   relative error against libm 4.4e-16 for atan, 3.1e-16 for sin/cos away from their
//!   zeros).

use std::f64::consts::{FRAC_1_SQRT_2, FRAC_PI_2, FRAC_PI_4, FRAC_PI_8};

/// `cos(k pi/8)`, `sin(k pi/8)`, `k pi/8`, k = 0..4 (nearest doubles; `cos(pi/2)` = 0
/// exactly so that `t = -1/a`).
const COS_K: [f64; 5] = [1.0, 0.9238795325112867, FRAC_1_SQRT_2, 0.38268343236508984, 0.0];
// sin(pi/4) is the double below FRAC_1_SQRT_2 (both within half an ulp of 2^-1/2)
const SIN_K: [f64; 5] = [0.0, 0.3826834323650898, 0.7071067811865475, 0.9238795325112867, 1.0];
const THETA_K: [f64; 5] = [0.0, FRAC_PI_8, FRAC_PI_4, 1.1780972450961724, FRAC_PI_2];
/// `tan((2k+1) pi/16)`, k = 0..3: boundaries between the reduction intervals.
const TAN_MID: [f64; 4] = [0.198912367379658, 0.6681786379192989, 1.496605762665489, 5.027339492125846];
/// `(-1)^n / (2n+1)`, n = 1..10.
const ATAN_C: [f64; 10] = [
    -0.3333333333333333,
    0.2,
    -0.14285714285714285,
    0.1111111111111111,
    -0.09090909090909091,
    0.07692307692307693,
    -0.06666666666666667,
    0.058823529411764705,
    -0.05263157894736842,
    0.047619047619047616,
];

/// Arctangent \[rad\], relative error < 1e-15; `atan(+-inf) = +-pi/2`, NaN stays NaN.
#[inline(always)]
pub fn atan(x: f64) -> f64 {
    let a = x.abs();
    // beyond 1e300, atan(a) rounds to pi/2; capping keeps inf * 0 out (NaN stays NaN)
    let a = if a > 1e300 { 1e300 } else { a };
    // reduction interval by a chain of selects (no table lookup, no branches)
    let (mut c, mut s, mut th) = (COS_K[0], SIN_K[0], THETA_K[0]);
    for k in 0..4 {
        let up = a > TAN_MID[k];
        c = if up { COS_K[k + 1] } else { c };
        s = if up { SIN_K[k + 1] } else { s };
        th = if up { THETA_K[k + 1] } else { th };
    }
    let t = (a * c - s) / (a * s + c);
    let z = t * t;
    let p = atan_poly(z);
    let r = th + (t + t * z * p);
    r.copysign(x)
}

/// `pi/2` in two parts: 33 significant bits (so `k * PIO2_HI` is exact for `|k| < 2^20`)
/// and the rest.
const PIO2_HI: f64 = 1.570_796_326_734_125_6;
const PIO2_LO: f64 = 6.077_100_506_506_192e-11;
const TWO_OVER_PI: f64 = std::f64::consts::FRAC_2_PI;
/// `(-1)^n / (2n+1)!`, n = 1..8.
const SIN_C: [f64; 8] = [
    -0.16666666666666666,
    0.008333333333333333,
    -0.0001984126984126984,
    2.7557319223985893e-06,
    -2.505210838544172e-08,
    1.6059043836821613e-10,
    -7.647163731819816e-13,
    2.8114572543455206e-15,
];
/// `(-1)^n / (2n)!`, n = 1..9.
const COS_C: [f64; 9] = [
    -0.5,
    0.041666666666666664,
    -0.001388888888888889,
    2.48015873015873e-05,
    -2.755731922398589e-07,
    2.08767569878681e-09,
    -1.1470745597729725e-11,
    4.779477332387385e-14,
    -1.5619206968586225e-16,
];

#[inline(always)]
fn sin_cos_reduced(r: f64) -> (f64, f64) {
    let z = r * r;
    let (z2, z4) = (z * z, (z * z) * (z * z));
    let c = &SIN_C;
    let ps = ((c[0] + c[1] * z) + (c[2] + c[3] * z) * z2) + ((c[4] + c[5] * z) + (c[6] + c[7] * z) * z2) * z4;
    let c = &COS_C;
    let pc = (((c[0] + c[1] * z) + (c[2] + c[3] * z) * z2)
        + ((c[4] + c[5] * z) + (c[6] + c[7] * z) * z2) * z4)
        + c[8] * (z4 * z4);
    (r + r * z * ps, 1.0 + z * pc)
}

/// `sum ATAN_C[i] z^i`, i = 0..9, by Estrin's scheme.
#[inline(always)]
fn atan_poly(z: f64) -> f64 {
    let c = &ATAN_C;
    let (z2, z4) = (z * z, (z * z) * (z * z));
    (((c[0] + c[1] * z) + (c[2] + c[3] * z) * z2) + ((c[4] + c[5] * z) + (c[6] + c[7] * z) * z2) * z4)
        + (c[8] + c[9] * z) * (z4 * z4)
}

/// `sin(x + q pi/2)` for `q` = 0 (sine) or 1 (cosine).
#[inline(always)]
fn sin_quadrant(x: f64, q: i64) -> f64 {
    let in_range = x.abs() <= 1e5; // false for NaN
    if !in_range {
        // huge or NaN: libm (never taken by the tyre model)
        return if q == 0 { x.sin() } else { x.cos() };
    }
    trig_lane(x, q as f64)
}

/// Sine, relative error < 1e-15 away from its zeros (absolute < 2e-16 near them).
#[inline(always)]
pub fn sin(x: f64) -> f64 {
    sin_quadrant(x, 0)
}

/// Cosine, relative error < 1e-15 away from its zeros (absolute < 2e-16 near them).
#[inline(always)]
pub fn cos(x: f64) -> f64 {
    sin_quadrant(x, 1)
}

/// [`atan`] of every element (independent evaluations the compiler can interleave; on
/// x86-64 with AVX2 four at a time, with bit-identical results since the same IEEE
/// operations run in the same order).
#[inline(always)]
pub fn atan_n<const N: usize>(x: [f64; N]) -> [f64; N] {
    #[cfg(target_arch = "x86_64")]
    {
        if has_avx2() {
            // SAFETY: the CPU supports AVX2 (checked at run time)
            return unsafe { atan_n_avx2(x) };
        }
    }
    x.map(atan)
}

/// [`atan`] of every element without dispatch, for callers that are themselves compiled
/// for AVX2 (see `std_model::derivatives`).
#[inline(always)]
pub fn atan_n_inline<const N: usize>(x: [f64; N]) -> [f64; N] {
    let mut out = [0.0; N];
    for i in 0..N {
        out[i] = atan(x[i]);
    }
    out
}

/// [`atan_n_inline`] in place on a slice (the four-lane batches of `vehicle::simd`; the
/// array forms serve one vehicle's small batches, whose loops unroll completely).
#[inline(always)]
pub fn atan_slice(x: &mut [f64]) {
    for v in x.iter_mut() {
        *v = atan(*v);
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn atan_n_avx2<const N: usize>(x: [f64; N]) -> [f64; N] {
    atan_n_inline(x)
}

/// `sin(x_i + q_i pi/2)` for every element, `q_i` = 0 (sine) or 1 (cosine); the same
/// values as [`sin`] / [`cos`] (bit for bit).
#[inline(always)]
pub fn trig_n<const N: usize>(x: [f64; N], q: [f64; N]) -> [f64; N] {
    #[cfg(target_arch = "x86_64")]
    {
        if has_avx2() {
            // SAFETY: the CPU supports AVX2 (checked at run time)
            return unsafe { trig_n_avx2(x, q) };
        }
    }
    trig_n_inline(x, q)
}

/// [`trig_n`] without dispatch (for callers compiled for AVX2).
#[inline(always)]
pub fn trig_n_inline<const N: usize>(x: [f64; N], q: [f64; N]) -> [f64; N] {
    if !x.iter().all(|v| v.abs() <= 1e5) {
        let mut out = x;
        trig_slice_libm(&mut out, |i| q[i] != 0.0);
        return out;
    }
    trig_n_plain(x, q)
}

/// The batched sines and cosines for batches with a huge or NaN element (never taken by
/// the tyre model; out of line so that the batches stay in registers on the fast path):
/// element `i` in place, its cosine where `is_cos(i)`.
#[cold]
#[inline(never)]
fn trig_slice_libm(x: &mut [f64], is_cos: impl Fn(usize) -> bool) {
    for (i, v) in x.iter_mut().enumerate() {
        *v = sin_quadrant(*v, is_cos(i) as i64);
    }
}

/// [`trig_n_inline`] with the quadrant selector as a compile-time bit mask (bit `i` set:
/// cosine of element `i`), so that no selector array is formed at run time.
#[inline(always)]
pub fn trig_n_mask<const N: usize, const COS: u64>(x: [f64; N]) -> [f64; N] {
    if !x.iter().all(|v| v.abs() <= 1e5) {
        let mut out = x;
        trig_slice_libm(&mut out, |i| (COS >> i) & 1 == 1);
        return out;
    }
    let mut out = [0.0; N];
    for i in 0..N {
        out[i] = trig_lane(x[i], ((COS >> i) & 1) as f64);
    }
    out
}

/// [`trig_n_mask`] in place on groups of `G` elements: element `i` belongs to group
/// `i / G`, whose cosine is taken where bit `i / G` of `COS` is set, else its sine (`G =
/// 4`: four lanes of each of a lane type's values, `vehicle::simd`).
#[inline(always)]
pub fn trig_slice_mask<const COS: u64, const G: usize>(x: &mut [f64]) {
    let is_cos = |i: usize| (COS >> (i / G)) & 1 == 1;
    if !x.iter().all(|v| v.abs() <= 1e5) {
        return trig_slice_libm(x, is_cos);
    }
    for (i, v) in x.iter_mut().enumerate() {
        *v = trig_lane(*v, is_cos(i) as u8 as f64);
    }
}

/// Branch-free body of [`sin_quadrant`] for `|x| <= 1e5` (float arithmetic only, so it
/// vectorises).
#[inline(always)]
fn trig_lane(x: f64, q: f64) -> f64 {
    let (kf, s, c) = reduce(x);
    quadrant(kf + q, s, c)
}

/// `(k, sin r, cos r)` with `r = x - k pi/2`, `k` the nearest integer to `x 2/pi`.
#[inline(always)]
fn reduce(x: f64) -> (f64, f64, f64) {
    let kf = (x * TWO_OVER_PI).round_ties_even();
    let r = (x - kf * PIO2_HI) - kf * PIO2_LO;
    let (s, c) = sin_cos_reduced(r);
    (kf, s, c)
}

/// `sin(r + quad pi/2)` from `s = sin r`, `c = cos r`: quadrant `m = quad mod 4` as a
/// float.
#[inline(always)]
fn quadrant(quad: f64, s: f64, c: f64) -> f64 {
    let m = quad - 4.0 * (quad * 0.25).floor();
    let v = if m == 1.0 || m == 3.0 { c } else { s };
    if m >= 2.0 {
        -v
    } else {
        v
    }
}

/// `(sin x_i, cos x_i)` of every element from one argument reduction and one pair of
/// polynomials per element (the same values as [`sin`] / [`cos`], bit for bit), without
/// dispatch (for callers compiled for AVX2 or not).
#[inline(always)]
pub fn sin_cos_n_inline<const N: usize>(x: [f64; N]) -> ([f64; N], [f64; N]) {
    if !x.iter().all(|v| v.abs() <= 1e5) {
        let (mut sn, mut cs) = (x, x);
        trig_slice_libm(&mut sn, |_| false);
        trig_slice_libm(&mut cs, |_| true);
        return (sn, cs);
    }
    let mut sn = [0.0; N];
    let mut cs = [0.0; N];
    let mut kf = [0.0; N];
    let mut s = [0.0; N];
    let mut c = [0.0; N];
    for i in 0..N {
        (kf[i], s[i], c[i]) = reduce(x[i]);
    }
    for i in 0..N {
        sn[i] = quadrant(kf[i], s[i], c[i]);
    }
    for i in 0..N {
        cs[i] = quadrant(kf[i] + 1.0, s[i], c[i]);
    }
    (sn, cs)
}

/// [`sin_cos_n_inline`] on slices (`sn`, `cs` as long as `x`; the four-lane batches of
/// `vehicle::simd`).
#[inline(always)]
pub fn sin_cos_slice(x: &[f64], sn: &mut [f64], cs: &mut [f64]) {
    let (sn, cs) = (&mut sn[..x.len()], &mut cs[..x.len()]);
    if !x.iter().all(|v| v.abs() <= 1e5) {
        sn.copy_from_slice(x);
        cs.copy_from_slice(x);
        trig_slice_libm(sn, |_| false);
        trig_slice_libm(cs, |_| true);
        return;
    }
    for i in 0..x.len() {
        let (kf, s, c) = reduce(x[i]);
        sn[i] = quadrant(kf, s, c);
        cs[i] = quadrant(kf + 1.0, s, c);
    }
}

#[inline(always)]
fn trig_n_plain<const N: usize>(x: [f64; N], q: [f64; N]) -> [f64; N] {
    let mut out = [0.0; N];
    for i in 0..N {
        out[i] = trig_lane(x[i], q[i]);
    }
    out
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn trig_n_avx2<const N: usize>(x: [f64; N], q: [f64; N]) -> [f64; N] {
    trig_n_inline(x, q)
}

/// Whether the CPU has AVX2 (detected once).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub fn has_avx2() -> bool {
    use std::sync::atomic::{AtomicU8, Ordering};
    static CACHE: AtomicU8 = AtomicU8::new(0); // 0 unknown, 1 no, 2 yes
    match CACHE.load(Ordering::Relaxed) {
        0 => {
            let yes = std::arch::is_x86_feature_detected!("avx2");
            CACHE.store(1 + yes as u8, Ordering::Relaxed);
            yes
        }
        c => c == 2,
    }
}

/// `ln 2` in two parts (Cody & Waite; fdlibm's `ln2_hi`, whose 21 low bits are zero, so
/// `k LN2_HI` is exact for `|k| < 2^21`) and the rest.
const LN2_HI: f64 = 0.693_147_180_369_123_8;
const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
/// `1.5 * 2^52`: adding and subtracting it rounds a double below `2^51` to the nearest
/// integer (ties to even), and the sum's bit pattern holds that integer in its low bits.
const ROUND_MAGIC: f64 = 6_755_399_441_055_744.0;
/// `1 / n!`, n = 2..13.
const EXP_C: [f64; 12] = [
    0.5,
    0.16666666666666666,
    0.041666666666666664,
    0.008333333333333333,
    0.001388888888888889,
    0.0001984126984126984,
    2.48015873015873e-05,
    2.7557319223985893e-06,
    2.755731922398589e-07,
    2.505210838544172e-08,
    2.08767569878681e-09,
    1.6059043836821613e-10,
];

/// `exp(x) - 1` for `|x| <= 700` by Cody & Waite reduction `x = k ln 2 + r`, `|r| <=
/// ln 2 / 2`, the Maclaurin series of `expm1 r` to `r^13` (truncation below `(ln 2/2)^14
/// / 14! = 4.3e-18`, Estrin's scheme) and `expm1 x = 2^k expm1 r + (2^k - 1)`, which keeps
/// the relative accuracy near 0 (k = 0 gives `expm1 r` itself). `2^k` is assembled from
/// the bits of `k` (no libm call, no table: vectorisable).
#[inline(always)]
fn expm1_reduced(x: f64) -> f64 {
    let t = x * std::f64::consts::LOG2_E + ROUND_MAGIC;
    let kf = t - ROUND_MAGIC;
    let k = (t.to_bits() as i64).wrapping_sub(ROUND_MAGIC.to_bits() as i64);
    let two_k = f64::from_bits((k.wrapping_add(1023) as u64) << 52);
    let r = (x - kf * LN2_HI) - kf * LN2_LO;
    let c = &EXP_C;
    let (r2, r4) = (r * r, (r * r) * (r * r));
    let p = (((c[0] + c[1] * r) + (c[2] + c[3] * r) * r2)
        + ((c[4] + c[5] * r) + (c[6] + c[7] * r) * r2) * r4)
        + ((c[8] + c[9] * r) + (c[10] + c[11] * r) * r2) * (r4 * r4);
    let em = r + r2 * p;
    two_k * em + (two_k - 1.0)
}

/// Hyperbolic tangent, relative error below 1e-15 (tests against libm): `tanh x = e / (e
/// + 2)` with `e = expm1(2|x|)`, the sign restored; `+-1` for `|x| >= 19.1`, where the
/// quotient rounds to 1 anyway (`2 / (e + 2) < 2^-54`); NaN stays NaN.
#[inline(always)]
pub fn tanh(x: f64) -> f64 {
    let a = x.abs();
    let t = if a >= 19.1 {
        1.0
    } else {
        let e = expm1_reduced(2.0 * a);
        e / (e + 2.0)
    };
    t.copysign(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args() -> Vec<f64> {
        let mut v = vec![0.0, -0.0, 1.0, -1.0, 1e-300, 5e-324, 1e300, f64::MAX];
        v.extend(TAN_MID);
        v.extend(TAN_MID.map(|t| t * (1.0 + 1e-15)));
        let mut x = 1e-12;
        while x < 1e12 {
            v.push(x);
            v.push(-x * 1.37);
            x *= 1.0007;
        }
        v
    }

    #[test]
    fn atan_matches_libm_to_1e_15() {
        let mut worst: f64 = 0.0;
        for x in args() {
            let (a, b) = (atan(x), x.atan());
            let rel = if b == 0.0 { (a - b).abs() } else { ((a - b) / b).abs() };
            worst = worst.max(rel);
            assert!(rel <= 1e-15, "atan({x:e}) = {a:e} vs {b:e}: {rel:e}");
            assert_eq!(a.is_sign_negative(), b.is_sign_negative(), "{x}");
        }
        assert!(worst > 0.0); // the kernel is not libm
        assert_eq!(atan(f64::INFINITY), std::f64::consts::FRAC_PI_2);
        assert_eq!(atan(f64::NEG_INFINITY), -std::f64::consts::FRAC_PI_2);
        assert!(atan(f64::NAN).is_nan());
        // the batched (AVX2 where available) path is bit-identical to the scalar one
        let v = args();
        for w in v.chunks_exact(8) {
            let x: [f64; 8] = w.try_into().unwrap();
            assert_eq!(atan_n(x).map(f64::to_bits), x.map(|y| atan(y).to_bits()));
        }
    }

    #[test]
    fn sin_cos_match_libm() {
        let mut x = -40.0;
        while x < 40.0 {
            for (a, b) in [(sin(x), x.sin()), (cos(x), x.cos())] {
                let err = (a - b).abs();
                assert!(err <= 1e-15 * b.abs() || err <= 2e-16, "x = {x}: {a:e} vs {b:e}");
            }
            x += 0.000_731;
        }
        // near the zeros of cos (pi/2) the reduction keeps the relative accuracy
        let h = std::f64::consts::FRAC_PI_2;
        let (a, b) = (cos(h), h.cos());
        assert!(((a - b) / b).abs() < 1e-9, "{a:e} vs {b:e}");
        for x in [1e6, -3e7, f64::NAN, f64::INFINITY] {
            assert_eq!(sin(x).to_bits(), x.sin().to_bits());
        }
        assert_eq!(sin(0.0), 0.0);
        assert_eq!(cos(0.0), 1.0);
        // batched = scalar, bit for bit (incl. a batch with an out-of-range element)
        let mut x = -9.0;
        while x < 9.0 {
            let xs: [f64; 6] = std::array::from_fn(|i| x + 0.37 * i as f64);
            let q = [0.0, 1.0, 0.0, 1.0, 1.0, 0.0];
            let want: [u64; 6] =
                std::array::from_fn(|i| if q[i] == 0.0 { sin(xs[i]) } else { cos(xs[i]) }.to_bits());
            assert_eq!(trig_n(xs, q).map(f64::to_bits), want);
            x += 0.0123;
        }
        let xs = [0.5, 2e6, -1.0];
        assert_eq!(trig_n(xs, [0.0, 1.0, 1.0]), [sin(0.5), 2e6f64.cos(), cos(-1.0)]);
        // the compile-time selector gives the same bits
        let mut x = -9.0;
        while x < 9.0 {
            let xs: [f64; 8] = std::array::from_fn(|i| x + 0.37 * i as f64);
            let want: [u64; 8] =
                std::array::from_fn(|i| if i % 3 == 1 { cos(xs[i]) } else { sin(xs[i]) }.to_bits());
            assert_eq!(trig_n_mask::<8, 0b1001_0010>(xs).map(f64::to_bits), want);
            x += 0.0123;
        }
        assert_eq!(trig_n_mask::<3, 0b010>(xs), [sin(0.5), 2e6f64.cos(), sin(-1.0)]);
        // sine and cosine from one reduction: the same bits
        let mut x = -9.0;
        while x < 9.0 {
            let xs: [f64; 4] = std::array::from_fn(|i| x + 0.37 * i as f64 - 1e-3 * (i / 3) as f64);
            let (sn, cs) = sin_cos_n_inline(xs);
            assert_eq!(sn.map(f64::to_bits), xs.map(|y| sin(y).to_bits()));
            assert_eq!(cs.map(f64::to_bits), xs.map(|y| cos(y).to_bits()));
            x += 0.0123;
        }
        let (sn, cs) = sin_cos_n_inline([-0.0, 2e6, f64::NAN]);
        assert_eq!((sn[0].to_bits(), cs[0]), (sin(-0.0).to_bits(), 1.0));
        assert_eq!((sn[1], cs[1]), (2e6f64.sin(), 2e6f64.cos()));
        assert!(sn[2].is_nan() && cs[2].is_nan());
    }

    #[test]
    fn tanh_matches_libm_to_1e_15() {
        let mut worst: f64 = 0.0;
        let mut x = 1e-300;
        while x < 50.0 {
            for y in [x, -x] {
                let (a, b) = (tanh(y), y.tanh());
                let rel = ((a - b) / b).abs();
                worst = worst.max(rel);
                assert!(rel <= 1e-15, "tanh({y:e}) = {a:e} vs {b:e}: {rel:e}");
            }
            x *= if x < 1e-3 { 1.5 } else { 1.0001 };
        }
        // the blend's whole range, finely
        for i in 0..=200_000 {
            let z = -5.0 + 25.0 * i as f64 / 200_000.0;
            assert!((tanh(z) - z.tanh()).abs() <= 1e-15 * z.tanh().abs().max(1e-300), "{z}");
        }
        assert!(worst < 1e-15, "{worst:e}");
        assert_eq!(tanh(0.0).to_bits(), 0.0f64.to_bits());
        assert_eq!(tanh(-0.0).to_bits(), (-0.0f64).to_bits());
        assert!(tanh(f64::NAN).is_nan());
        assert_eq!((tanh(f64::INFINITY), tanh(f64::NEG_INFINITY)), (1.0, -1.0));
    }

    #[test]
    fn tanh_is_one_where_the_blend_skips_it() {
        let mut z = 19.1;
        while z < 2000.0 {
            assert_eq!(f64::tanh(z), 1.0, "{z}");
            z += 0.0137;
        }
        assert!(f64::tanh(18.0) < 1.0);
    }
}
