//! Fixed-step classical Runge-Kutta (RK4) integration with the input held over the step.

use super::params::StdParams;
use super::simd::{Real, Scalar};
use super::std_model::{self, NX};
use std::cell::{Cell, RefCell};

/// One call of [`rk4_std_forward`]: the state it started from, the (unconstrained) input
/// and the step. Recorded by [`record_std_steps`] so another implementation (the Python
/// benchmark `tests/fixtures/commonroad/bench_case.py`) can integrate exactly the steps a
/// simulated case made.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StdStepRecord {
    pub x0: [f64; NX],
    pub u: [f64; 2],
    pub h: f64,
}

thread_local! {
    static RECORDING: Cell<bool> = const { Cell::new(false) };
    static STEP_LOG: RefCell<Vec<StdStepRecord>> = const { RefCell::new(Vec::new()) };
}

/// Runs `f` and returns its result with every STD step [`rk4_std_forward`] made on this
/// thread meanwhile (a diagnostic for benchmarks; costs one thread-local flag test per
/// step when not recording). Not reentrant: a nested call records into the outer log.
pub fn record_std_steps<R>(f: impl FnOnce() -> R) -> (R, Vec<StdStepRecord>) {
    let was = RECORDING.with(|r| r.replace(true));
    let out = f();
    RECORDING.with(|r| r.set(was));
    let log = if was { Vec::new() } else { STEP_LOG.with(|l| std::mem::take(&mut *l.borrow_mut())) };
    (out, log)
}

/// Whether [`record_std_steps`] is recording on this thread.
#[inline]
pub(crate) fn recording() -> bool {
    RECORDING.with(|r| r.get())
}

/// Appends steps to the log of [`record_std_steps`] (callers check [`recording`]).
pub(crate) fn push_records(steps: &[StdStepRecord]) {
    STEP_LOG.with(|l| l.borrow_mut().extend_from_slice(steps));
}

/// One classical RK4 step of `f` from `x` over `dt` (Butcher tableau 1/2, 1/2, 1;
/// weights 1/6, 1/3, 1/3, 1/6).
pub fn rk4<const N: usize>(x: &[f64; N], dt: f64, f: impl Fn(&[f64; N]) -> [f64; N]) -> [f64; N] {
    let k1 = f(x);
    let mut y = [0.0; N];
    for i in 0..N {
        y[i] = x[i] + 0.5 * dt * k1[i];
    }
    let k2 = f(&y);
    for i in 0..N {
        y[i] = x[i] + 0.5 * dt * k2[i];
    }
    let k3 = f(&y);
    for i in 0..N {
        y[i] = x[i] + dt * k3[i];
    }
    let k4 = f(&y);
    let mut out = [0.0; N];
    for i in 0..N {
        out[i] = x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    out
}

/// One RK4 step of the STD model under constant input `u`, reproducing a Python RK4
/// loop that passes its state list to `vehicle_dynamics_std`: the first stage sees the
/// state as it is, after which the wheel speeds of the state are clamped to `>= 0` (the
/// Python function does that to its argument in place), and the remaining stages and the
/// update start from the clamped state (see [`std_model`]).
///
/// The parameter-only terms are formed once per step and, on x86-64 CPUs with AVX2, the
/// step runs compiled for AVX2 with one feature check per step (the same values as four
/// [`std_model::derivatives`] calls, bit for bit).
pub fn rk4_std(x: &mut [f64; NX], u: [f64; 2], dt: f64, p: &StdParams) {
    let c = std_model::Consts::new(p);
    #[cfg(target_arch = "x86_64")]
    {
        if super::fastmath::has_avx2() {
            // SAFETY: the CPU supports AVX2 (checked at run time)
            unsafe { rk4_std_avx2(x, u, dt, p, &c) };
            return;
        }
    }
    rk4_std_stages(x, dt, |s| std_model::derivatives_with(s, u, p, &c));
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn rk4_std_avx2(x: &mut [f64; NX], u: [f64; 2], dt: f64, p: &StdParams, c: &std_model::Consts) {
    // SAFETY: this function only runs on CPUs with AVX2
    rk4_std_stages(x, dt, |s| unsafe { std_model::derivatives_avx2(s, u, p, c) });
}

/// The four RK4 stages of [`rk4_std`] for one vehicle (`R = f64`) or four
/// ([`F4`](super::simd::F4), each lane with its own step `dt`), right-hand side `f`.
#[inline(always)]
pub(crate) fn rk4_std_stages<R: Real>(x: &mut [R; NX], dt: R, f: impl Fn(&[R; NX]) -> [R; NX])
where
    f64: Scalar<R>,
{
    let k1 = f(x);
    std_model::clamp_wheel_speeds(x);
    let mut y = *x;
    for i in 0..NX {
        y[i] = x[i] + 0.5 * dt * k1[i];
    }
    let k2 = f(&y);
    for i in 0..NX {
        y[i] = x[i] + 0.5 * dt * k2[i];
    }
    let k3 = f(&y);
    for i in 0..NX {
        y[i] = x[i] + dt * k3[i];
    }
    let k4 = f(&y);
    for i in 0..NX {
        x[i] = x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
}

/// One STD step for a car that drives forward only: if the car is at rest (`v <= 0`) and
/// the acceleration input brakes (`<= 0`), only the steering moves; if a step under
/// braking ends at `v <= 0`, the car is put at rest (speed, yaw rate, slip and wheel spin
/// zero). Otherwise [`rk4_std`].
pub fn rk4_std_forward(x: &mut [f64; NX], u: [f64; 2], dt: f64, p: &StdParams) {
    if RECORDING.with(|r| r.get()) {
        STEP_LOG.with(|l| l.borrow_mut().push(StdStepRecord { x0: *x, u, h: dt }));
    }
    if step_at_rest(x, u, dt, p) {
        return;
    }
    rk4_std(x, u, dt, p);
    stop_at_rest(x, u);
}

/// The standstill branch of [`rk4_std_forward`]: if the car is at rest and the input
/// brakes, moves only the steering and returns `true`; else returns `false` (the step is
/// an RK4 step, to be followed by [`stop_at_rest`]).
#[inline]
pub(crate) fn step_at_rest(x: &mut [f64; NX], u: [f64; 2], dt: f64, p: &StdParams) -> bool {
    if x[3] <= 0.0 && u[1] <= 0.0 {
        x[2] += std_model::steering_constraint(x[2], u[0], &p.steering) * dt;
        hold_at_rest(x);
        true
    } else {
        false
    }
}

/// After an RK4 step of [`rk4_std_forward`]: a braking step that ends at `v <= 0` puts the
/// car at rest.
#[inline]
pub fn stop_at_rest(x: &mut [f64; NX], u: [f64; 2]) {
    if x[3] <= 0.0 && u[1] <= 0.0 {
        hold_at_rest(x);
    }
}

/// Standstill: no speed, yaw rate, slip or wheel spin.
pub(crate) fn hold_at_rest(x: &mut [f64; NX]) {
    x[3] = 0.0;
    x[5] = 0.0;
    x[6] = 0.0;
    x[7] = 0.0;
    x[8] = 0.0;
}
