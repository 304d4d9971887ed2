//! RK4 steps of the single-track drift model for up to four independent vehicles at once,
//! one vehicle per SIMD lane (structure of arrays), bit-identical per lane to
//! [`super::integrate::rk4_std`].
//!
//! The scalar step is latency-bound: one vehicle's right-hand side is a long chain
//! `sin/cos -> atan -> atan -> atan -> sin/cos` whose batches hold only 8-12 independent
//! values. Here the same right-hand side ([`super::std_model`], [`super::tyre`]) and RK4
//! stages ([`super::integrate`]), written once over a lane type, run on [`F4`]: every
//! scalar quantity becomes a four-lane value (one AVX2 vector), so the four vehicles'
//! chains run side by side, every arithmetic operation serves four vehicles and the
//! transcendental batches of the four vehicles are evaluated together (12-element
//! `sin_cos`, 32- and 48-element `atan`, 24- and 32-element `sin`/`cos`). Why the lanes
//! give the scalar bits: [`super::simd`]; the tests (`x4/tests.rs`) compare the two bit
//! for bit.

use super::fastmath;
use super::integrate::rk4_std_stages;
use super::params::StdParams;
use super::simd::{gather, F4};
use super::std_model::{self, derivatives_body, Consts, NX};

// The right-hand side is one out-of-line function called four times rather than inlined
// into each stage: inlined four times the step is about 44 KB of code, more than the
// 32 KB instruction cache, and measured slower.

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline(never)]
unsafe fn derivatives_x4_avx2(x: &[F4; NX], u: [F4; 2], p: &StdParams, c: &Consts) -> [F4; NX] {
    derivatives_body(x, u, p, c)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn rk4_x4_avx2(x: &mut [F4; NX], u: [F4; 2], dt: F4, p: &StdParams, c: &Consts) {
    // SAFETY: this function only runs on CPUs with AVX2
    rk4_std_stages(x, dt, |y| unsafe { derivatives_x4_avx2(y, u, p, c) })
}

#[inline(never)]
fn derivatives_x4_portable(x: &[F4; NX], u: [F4; 2], p: &StdParams, c: &Consts) -> [F4; NX] {
    derivatives_body(x, u, p, c)
}

#[inline(never)]
fn rk4_x4_portable(x: &mut [F4; NX], u: [F4; 2], dt: F4, p: &StdParams, c: &Consts) {
    rk4_std_stages(x, dt, |y| derivatives_x4_portable(y, u, p, c))
}

/// One RK4 step of the STD model for each active lane `i`: the same bits as
/// `integrate::rk4_std(&mut x[i], u[i], h[i], p)` (first stage on the state as it is, wheel
/// speeds clamped after it, input constraints, low-speed blend, wheel-spin freeze; see
/// [`super::integrate::rk4_std`]). Inactive lanes are left untouched (and cost as much as
/// active ones). On x86-64 CPUs with AVX2 the step runs compiled for AVX2 (bit-identical
/// to the baseline build).
pub fn rk4_std_x4(x: &mut [[f64; NX]; 4], u: &[[f64; 2]; 4], h: &[f64; 4], active: [bool; 4], p: &StdParams) {
    let Some(first) = active.iter().position(|&a| a) else { return };
    // inactive lanes compute a copy of the first active one (finite values keep the
    // batched kernels on their fast path)
    let lane = |i: usize| if active[i] { i } else { first };
    let mut xs = gather(&std::array::from_fn(|i| x[lane(i)]));
    let us = gather(&std::array::from_fn(|i| u[lane(i)]));
    let dt = F4(std::array::from_fn(|i| h[lane(i)]));
    rk4_x4(&mut xs, us, dt, p, &Consts::new(p));
    for (i, xi) in x.iter_mut().enumerate() {
        if active[i] {
            *xi = std::array::from_fn(|j| xs[j].0[i]);
        }
    }
}

/// The four-lane step on structure-of-arrays states, with the AVX2 dispatch.
#[inline]
fn rk4_x4(x: &mut [F4; NX], u: [F4; 2], dt: F4, p: &StdParams, c: &Consts) {
    #[cfg(target_arch = "x86_64")]
    {
        if fastmath::has_avx2() {
            // SAFETY: the CPU supports AVX2 (checked at run time)
            unsafe { rk4_x4_avx2(x, u, dt, p, c) };
            return;
        }
    }
    rk4_x4_portable(x, u, dt, p, c)
}

/// [`std_model::stable_step_loaded`] of four vehicles from `sc[l]` = `[sin beta, cos beta,
/// sin delta, cos delta]` of lane `l` (the same bits per lane).
#[inline(always)]
pub(crate) fn stable_step_loaded_x4(
    x: &[[f64; NX]; 4],
    accel: [f64; 4],
    p: &StdParams,
    sc: [[f64; 4]; 4],
) -> [f64; 4] {
    std_model::stable_step_loaded_with(&gather(x), F4(accel), p, gather(&sc)).0
}

/// [`rk4_std_x4`] compiled for the x86-64 baseline whatever the CPU (for the tests).
#[cfg(test)]
pub(crate) fn rk4_std_x4_portable(x: &mut [[f64; NX]; 4], u: &[[f64; 2]; 4], h: &[f64; 4], p: &StdParams) {
    let mut xs = gather(x);
    rk4_x4_portable(&mut xs, gather(u), F4(*h), p, &Consts::new(p));
    for (i, xi) in x.iter_mut().enumerate() {
        *xi = std::array::from_fn(|j| xs[j].0[i]);
    }
}

#[cfg(test)]
mod tests;
