//! The time integrator: central differences (leapfrog) with sampling, stability checks,
//! optional mass scaling and gravity pre-settling.
//!
//! `v(n+1/2) = v(n-1/2) + (dt(n-1/2) + dt(n+1/2))/2 a(n)`, `x(n+1) = x(n) + dt(n+1/2) v(n+1/2)`
//! (Belytschko, Liu & Moran 2000, box 6.1). Rigid bodies: the same for the centre of mass;
//! Euler's equations `I w' = T - w x I w` in the body frame for the spin, and
//! `q(n+1) = q(n) exp(w(n+1/2) dt / 2)` (body-frame increment). Beam-node rotations:
//! `q(n+1) = exp(w dt / 2) q(n)` with the global angular velocity.
//! Sampling ([`Sampling`]): by default steps end exactly on the sample times (the step is
//! `interval / ceil(interval / dt)`), so histories are uniformly sampled without
//! interpolation; with `sampling = "interpolate"` steps keep the stable length and samples
//! are interpolated linearly between the two steps around each sample time.

use crate::assembly::{evaluate, masked, Mode, NodeCache, Workspace};
use crate::energy::Energies;
use crate::loads::Subject;
use crate::mass_scaling::{mass_scale, ScaleReport};
use crate::model::Sampling;
use crate::output::record::Recorder;
use crate::output::{channels, sample_row, Sink};
use crate::system::{System, NO_BODY};
use crate::timestep::{estimate_hexes, estimate_static};
use std::sync::atomic::{AtomicBool, Ordering};

mod settle;
mod step;
mod stop;
mod stored;
pub use settle::{BodyResidual, NodeResidual, SettleReport};
use step::{advance, Stepper};
pub use stop::StopCause;
use stop::{check_added_mass, stop, stop_for};
pub use stored::{pretension_energy, Stored};

/// Why a run stopped early.
#[derive(Clone, Debug, PartialEq)]
pub struct Instability {
    /// Time of the stop (s).
    pub time: f64,
    pub message: String,
    /// What stopped it.
    pub cause: StopCause,
}

/// Result of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    pub steps: u64,
    /// Time step used (s) (the smallest one for a varying step).
    pub dt: f64,
    /// Stable step estimate before the safety factor (s) and what limits it (with
    /// restraints: the smallest estimate over the run).
    pub dt_stable: f64,
    pub dt_controlling: String,
    /// Time reached (s).
    pub t_end: f64,
    pub energy_ratio: f64,
    pub energies: Energies,
    pub added_mass: f64,
    /// What mass scaling added, per element family and part (with `dt_mass_scaling`).
    pub mass_scaling: Option<ScaleReport>,
    pub total_mass: f64,
    pub samples: u64,
    /// Pre-settling steps and time (s).
    pub settle_steps: u64,
    pub settle_time: f64,
    /// How pre-settling ended (with `[settle]`).
    pub settle: Option<SettleReport>,
    /// Energy stored in the model at t = 0 (J): pretensioned elements and the settled state.
    pub stored_energy: f64,
    /// Why the run stopped early (despite the name, also for bad input and interrupts:
    /// see [`Instability::cause`]).
    pub unstable: Option<Instability>,
    /// Things a user should know about the result (e.g. a large added mass).
    pub warnings: Vec<String>,
}

/// Progress callback: (time, end time).
pub type Progress<'a> = &'a mut dyn FnMut(f64, f64);

/// Output failure while running (the sink could not write).
#[derive(Debug, thiserror::Error)]
#[error("writing output failed: {0}")]
pub struct OutputError(#[from] pub std::io::Error);

/// Run the model to its end time (or until a stability check stops it). Rows go to
/// `sink` at the sample rate; `progress` is called every few hundred steps.
pub fn run(sys: &mut System, sink: &mut dyn Sink, progress: Progress<'_>) -> Result<Summary, OutputError> {
    run_with(sys, sink, &mut Recorder::default(), progress)
}

/// [`run`], also recording the output sets and the animation of the model into `rec`
/// (made by [`Recorder::new`]).
pub fn run_with(
    sys: &mut System,
    sink: &mut dyn Sink,
    rec: &mut Recorder,
    progress: Progress<'_>,
) -> Result<Summary, OutputError> {
    run_until(sys, sink, rec, progress, &AtomicBool::new(false))
}

/// [`run_with`], stopping at the next step once `stop_flag` is set (e.g. by a signal
/// handler): the rows so far are in the sink and the summary's stop has
/// [`StopCause::Interrupted`].
pub fn run_until(
    sys: &mut System,
    sink: &mut dyn Sink,
    rec: &mut Recorder,
    progress: Progress<'_>,
    stop_flag: &AtomicBool,
) -> Result<Summary, OutputError> {
    let ctl = sys.control.clone();
    let before = sys.total_mass();
    let scaling = ctl.dt_mass_scaling.map(|target| mass_scale(sys, target / ctl.dt_safety));
    let added = scaling.as_ref().map_or(0.0, |s| s.added_mass_kg);
    let mut warnings = Vec::new();
    let mut refused = None;
    if let Some(target) = ctl.dt_mass_scaling {
        match check_added_mass(added, before, target, ctl.max_added_mass) {
            Ok(w) => warnings.extend(w),
            Err(m) => refused = Some(m),
        }
    }
    let st = estimate_static(sys);
    let mut summary = Summary {
        steps: 0,
        dt: 0.0,
        dt_stable: st.dt_crit,
        dt_controlling: st.controlling.clone(),
        t_end: 0.0,
        energy_ratio: 1.0,
        energies: Energies::default(),
        added_mass: added,
        mass_scaling: scaling,
        total_mass: sys.total_mass(),
        samples: 0,
        settle_steps: 0,
        settle_time: 0.0,
        settle: None,
        stored_energy: 0.0,
        unstable: None,
        warnings,
    };
    if let Some(m) = refused {
        return stop_for(summary, sink, 0.0, m, StopCause::Input);
    }
    let chans = channels(sys);
    sink.begin(&chans)?;
    let mut ws = match Workspace::new(sys) {
        Ok(w) => w,
        Err(m) => return stop(summary, sink, 0.0, m),
    };
    let stable_now = |sys: &System| -> Result<(f64, String), String> {
        let h = estimate_hexes(sys)?;
        Ok(if h.dt_crit < st.dt_crit {
            (h.dt_crit, h.controlling)
        } else {
            (st.dt_crit, st.controlling.clone())
        })
    };
    let (crit0, ctrl0) = match stable_now(sys) {
        Ok(v) => v,
        Err(m) => return stop(summary, sink, 0.0, m),
    };
    summary.dt_stable = crit0;
    summary.dt_controlling = ctrl0;
    let dt_base = ctl.dt.unwrap_or(ctl.dt_safety * crit0);
    if !(dt_base.is_finite() && dt_base > 0.0) {
        let m = "no stable time step: the model has no stiffness; give control.dt".to_string();
        return stop_for(summary, sink, 0.0, m, StopCause::Input);
    }
    let steps_needed = ctl.t_end / dt_base;
    if steps_needed > crate::timestep::MAX_RUN_STEPS {
        let m = format!(
            "the step {dt_base:.3e} s ({}) needs {steps_needed:.3e} steps to reach t_end = {} s; at most {:e} \
             are run (raise the step: mass scaling, control.dt, or a coarser mesh)",
            summary.dt_controlling,
            ctl.t_end,
            crate::timestep::MAX_RUN_STEPS
        );
        return stop_for(summary, sink, 0.0, m, StopCause::Input);
    }
    let interval = 1.0 / sys.output.rate;
    let mut e = Energies::default();

    // Strain energy of pretensioned elements in the initial state, plus what settling stores.
    let mut stored = Stored { internal: pretension_energy(sys), ..Stored::default() };
    if let Some(settle) = sys.settle.clone() {
        // The settling damping alpha m tightens the step: dt <= dt_c (sqrt(1 + z^2) - z) with
        // z = alpha dt_c / 4 (alpha = 2 zeta omega at omega = 2 / dt_c).
        let z = settle.damping * crit0 / 4.0;
        let dt_settle = dt_base.min(ctl.dt_safety * crit0 * ((1.0 + z * z).sqrt() - z));
        match settle::settle_phase(sys, &mut ws, dt_settle, &settle, stop_flag) {
            Ok((report, es)) => {
                summary.settle_steps = report.steps;
                summary.settle_time = report.time_s;
                summary.settle = Some(report);
                let s = Stored::from_energies(&es);
                stored = Stored { internal: stored.internal + s.internal, ..s };
            }
            Err(m) => return stop(summary, sink, 0.0, format!("during pre-settling: {m}")),
        }
    }
    summary.stored_energy = stored.total();

    // t = 0.
    let mut t = 0.0;
    if let Err(m) = evaluate(sys, &mut ws, t, 0.0, Mode::Run, &mut e) {
        return stop(summary, sink, t, m);
    }
    stored.start(&mut e, kinetic(sys, &ws.nodes, 0.0), summary.settle.is_none());
    let mut row = Vec::with_capacity(chans.len());
    sample_prescribed(sys, &e, t, 0.0, &mut row);
    sink.row(&row)?;
    rec.record(sys, t, 0.0, 0, false);
    summary.samples = 1;
    // Index of the last output sample (the first at or after t_end).
    let last_k = ((ctl.t_end / interval) - 1e-9).ceil().max(1.0) as usize;
    let mut s = Stepper { dt_prev: 0.0 };
    let mut next_sample = 1usize;
    // Interpolated sampling: the row at `prev_t` (the state before a step that crosses a
    // sample time) and the interpolated row.
    let interp = sys.output.sampling == Sampling::Interpolate;
    let (mut prev, mut out, mut prev_t) = (row.clone(), Vec::with_capacity(chans.len()), 0.0);
    let mut dt_min = f64::INFINITY;
    let collapse = ctl.dt_collapse_fraction * dt_base;
    let has_hexes = !sys.elements.hexes.is_empty();
    let has_restraints = !sys.modules.is_empty();
    let mut dt_rest = f64::INFINITY;
    let mut steps: u64 = 0;
    let mut dt_hex = (f64::INFINITY, String::new());
    let (fixed, mut shortened) = (ctl.dt.is_some(), false);
    loop {
        if stop_flag.load(Ordering::Relaxed) {
            e.kinetic = kinetic(sys, &ws.nodes, 0.5 * s.dt_prev);
            let m = format!("interrupted at t = {t:.6e} s (step {steps})");
            return stop_for(
                finish_summary(summary, sys, &e, t, steps, dt_min),
                sink,
                t,
                m,
                StopCause::Interrupted,
            );
        }
        let t_sample = (next_sample as f64 * interval).min(ctl.t_end);
        // Step length: the base step, shrunk for hexahedra, landing on the sample time.
        // Hexahedra: the step follows their current shape, re-evaluated every 8 steps with a
        // 5 % margin (over 8 steps a step shrinks by far less unless an element collapses,
        // which the collapse check then reports).
        // A fixed `control.dt` is kept while it is below the current estimate; where the
        // estimate falls under it (a collapsing hexahedron, a belt segment shortened at a
        // ring) the step follows the estimate times `dt_safety`, noted once in the warnings.
        let mut dt = dt_base;
        let limit = |dt: f64, crit: f64| if fixed && dt <= crit { dt } else { dt.min(ctl.dt_safety * crit) };
        if has_hexes {
            if steps % 8 == 0 {
                match estimate_hexes(sys) {
                    Ok(h) => dt_hex = (h.dt_crit * if steps == 0 { 1.0 } else { 0.95 }, h.controlling),
                    Err(m) => return stop(finish_summary(summary, sys, &e, t, steps, dt_min), sink, t, m),
                }
            }
            dt = limit(dt, dt_hex.0);
            if dt < collapse {
                let who = &dt_hex.1;
                let m = format!("time step collapse: {dt:.3e} s < {collapse:.3e} s, limited by {who}");
                return stop(finish_summary(summary, sys, &e, t, steps, dt_min), sink, t, m);
            }
        }
        // Restraints: belt lengths, seat forces and airbag pressures change the estimate
        // (timestep.rs), re-evaluated every 8 steps with a 5 % margin; the smallest is reported.
        if has_restraints {
            if steps % 8 == 0 {
                let r = estimate_static(sys);
                if r.dt_crit < summary.dt_stable {
                    summary.dt_stable = r.dt_crit;
                    summary.dt_controlling = r.controlling;
                }
                dt_rest = r.dt_crit * if steps == 0 { 1.0 } else { 0.95 };
            }
            dt = limit(dt, dt_rest);
        }
        if fixed && dt < dt_base && !shortened {
            shortened = true;
            summary.warnings.push(format!(
                "control.dt = {dt_base:.3e} s is above the stable step from t = {t:.4e} s (estimate {:.3e} s, {}): \
                 the step followed the estimate times dt_safety where it was below control.dt",
                dt / ctl.dt_safety,
                if dt_hex.0 < dt_rest { dt_hex.1.clone() } else { summary.dt_controlling.clone() }
            ));
        }
        if interp {
            // Stable steps; the last two shortened evenly to end on t_end.
            // (`dt_min` reports the regular steps, not this last one.)
            dt_min = dt_min.min(dt);
            let n_end = ((ctl.t_end - t) / dt - 1e-6).ceil().max(1.0);
            if n_end <= 2.0 {
                dt = (ctl.t_end - t) / n_end;
            }
            let crosses = t + dt >= t_sample - 1e-9 * dt;
            if crosses && prev_t != t {
                // The form of the step just taken: the change to `dt` is booked in `advance`.
                e.kinetic = kinetic(sys, &ws.nodes, 0.5 * s.dt_prev);
                sample_prescribed(sys, &e, t, 0.5 * s.dt_prev, &mut prev);
                prev_t = t;
            }
            if crosses && !rec.is_empty() {
                let k_hi = (((t + dt) / interval) * (1.0 + 1e-12)).floor() as usize;
                let k_hi = if t + dt >= ctl.t_end { last_k } else { k_hi.clamp(next_sample, last_k) };
                rec.before_step(sys, t, 0.5 * dt, next_sample..=k_hi, last_k);
            }
            if steps == 0 {
                e.initial -= start_correction(sys, &ws.nodes, 0.5 * dt);
            }
            advance(sys, &ws.nodes, &mut s, t, dt, &mut e);
            t = if n_end == 1.0 { ctl.t_end } else { t + dt };
            steps += 1;
            if let Err(m) = evaluate(sys, &mut ws, t, dt, Mode::Run, &mut e) {
                return stop(finish_summary(summary, sys, &e, t, steps, dt_min), sink, t, m);
            }
            if crosses || steps % 64 == 0 {
                e.kinetic = kinetic(sys, &ws.nodes, 0.5 * dt);
            }
            let failed = if (crosses || steps % 64 == 0) && steps >= 16 {
                e.check(ctl.energy_ratio_tolerance)
            } else {
                None
            };
            if crosses {
                sample_prescribed(sys, &e, t, 0.5 * dt, &mut row);
                // Every sample time in (prev_t, t], interpolated between the two states.
                let mut emitted = Vec::new();
                loop {
                    let ts = (next_sample as f64 * interval).min(ctl.t_end);
                    if ts > t + 1e-9 * dt {
                        break;
                    }
                    let w = ((ts - prev_t) / (t - prev_t)).clamp(0.0, 1.0);
                    lerp_row(&prev, &row, w, &mut out);
                    out[0] = ts;
                    sink.row(&out)?;
                    summary.samples += 1;
                    emitted.push((next_sample, ts));
                    next_sample += 1;
                    if ts >= ctl.t_end {
                        break;
                    }
                }
                if !rec.is_empty() {
                    rec.after_step(sys, t, 0.5 * dt, &emitted, last_k);
                }
                std::mem::swap(&mut prev, &mut row);
                prev_t = t;
                progress(t, ctl.t_end);
            }
            if let Some(what) = failed {
                let m = energy_message(sys, &e, &what);
                return stop(finish_summary(summary, sys, &e, t, steps, dt_min), sink, t, m);
            }
            if t >= ctl.t_end {
                break;
            }
            continue;
        }
        // Exact sampling: the steps of an interval divide it evenly (the last interval, up to
        // a t_end between sample times, is shorter).
        let remaining = t_sample - t;
        let n_sub = (remaining / dt - 1e-6).ceil().max(1.0);
        dt = remaining / n_sub;
        dt_min = dt_min.min(dt);
        if steps == 0 {
            e.initial -= start_correction(sys, &ws.nodes, 0.5 * dt);
        }
        advance(sys, &ws.nodes, &mut s, t, dt, &mut e);
        t = if n_sub == 1.0 { t_sample } else { t + dt };
        steps += 1;
        if let Err(m) = evaluate(sys, &mut ws, t, dt, Mode::Run, &mut e) {
            return stop(finish_summary(summary, sys, &e, t, steps, dt_min), sink, t, m);
        }
        let at_sample = n_sub == 1.0;
        if at_sample || steps % 64 == 0 {
            e.kinetic = kinetic(sys, &ws.nodes, 0.5 * dt);
        }
        if (at_sample || steps % 64 == 0) && steps >= 16 {
            if let Some(what) = e.check(ctl.energy_ratio_tolerance) {
                let m = energy_message(sys, &e, &what);
                if at_sample {
                    sample_prescribed(sys, &e, t, 0.5 * dt, &mut row);
                    sink.row(&row)?;
                    rec.record(sys, t, 0.5 * dt, next_sample, true);
                    summary.samples += 1;
                }
                return stop(finish_summary(summary, sys, &e, t, steps, dt_min), sink, t, m);
            }
        }
        if at_sample {
            sample_prescribed(sys, &e, t, 0.5 * dt, &mut row);
            sink.row(&row)?;
            rec.record(sys, t, 0.5 * dt, next_sample, t >= ctl.t_end);
            summary.samples += 1;
            next_sample += 1;
            progress(t, ctl.t_end);
            if t >= ctl.t_end {
                break;
            }
        }
    }
    sink.finish()?;
    Ok(finish_summary(summary, sys, &e, t, steps, dt_min))
}

/// The energy-balance stop message.
fn energy_message(sys: &System, e: &Energies, what: &str) -> String {
    format!(
        "{what}; kinetic {:.4e} J, internal {:.4e} J, external work {:.4e} J; fastest: {}",
        e.kinetic,
        e.internal,
        e.external_work,
        fastest(sys)
    )
}

/// `out = a + w (b - a)`, channel by channel.
fn lerp_row(a: &[f64], b: &[f64], w: f64, out: &mut Vec<f64>) {
    out.clear();
    out.extend(a.iter().zip(b).map(|(x, y)| x + w * (y - x)));
}

fn finish_summary(mut s: Summary, sys: &System, e: &Energies, t: f64, steps: u64, dt_min: f64) -> Summary {
    s.steps = steps;
    s.t_end = t;
    s.energies = *e;
    s.energy_ratio = e.ratio();
    s.dt = if dt_min.is_finite() { dt_min } else { 0.0 };
    s.total_mass = sys.total_mass();
    s
}

/// Kinetic energy at the current step, `1/2 m v(n-1/2) . v(n+1/2)` with
/// `v(n+1/2) = v(n-1/2) + dt a(n)` (`dt = 2 half`; at t = 0, `half = 0`: `1/2 m v0^2`). The
/// central-difference scheme conserves `E_kin + E_int` in this form exactly for linear
/// systems, at any stable step; the plain `1/2 m v(n)^2` would swing by a factor
/// `1/(1 - (w dt/2)^2)` near the stability limit and raise false alarms.
fn kinetic(sys: &System, c: &NodeCache, half: f64) -> f64 {
    let dt = 2.0 * half;
    let n = &sys.nodes;
    let mut e = 0.0;
    for &i in &c.free {
        let v = n.v[i];
        e += 0.5 * n.mass[i] * v.dot(v + n.a[i] * dt);
    }
    for &i in &sys.rot_nodes {
        let w = n.w[i];
        e += 0.5 * n.inertia[i] * w.dot(w + n.m[i] * (dt * c.inv_inertia[i]));
    }
    for b in &sys.bodies {
        let w1 = b.w + b.q.rotate_inv(b.alpha) * dt;
        e += 0.5 * b.mass * b.v.dot(b.v + b.a * dt) + 0.5 * b.w.dot(b.inertia.mul_v(w1));
    }
    e
}

/// `E_kin(0) - 1/2 m v(-1/2).v(1/2)` with `v(-+1/2) = v0 -+ h a0` (`h` = half the first step):
/// `sum 1/2 m h^2 |a0|^2` (and the rotational terms). The leapfrog conserves the kinetic
/// energy in the form of [`kinetic`], whose consistent start is `1/2 m (v0^2 - h^2 a0^2)`,
/// not `1/2 m v0^2`; without this, a model that starts with large accelerations (a kicked
/// or pre-loaded mesh) shows a constant balance error of exactly this amount.
fn start_correction(sys: &System, c: &NodeCache, h: f64) -> f64 {
    let n = &sys.nodes;
    let h2 = h * h;
    let mut e = 0.0;
    for &i in &c.free {
        e += 0.5 * n.mass[i] * h2 * n.a[i].norm2();
    }
    for &i in &sys.rot_nodes {
        let alpha = masked(n.m[i] * c.inv_inertia[i], c.rmask[i]);
        e += 0.5 * n.inertia[i] * h2 * alpha.norm2();
    }
    for b in &sys.bodies {
        let ab = b.q.rotate_inv(b.alpha);
        e += 0.5 * b.mass * h2 * b.a.norm2() + 0.5 * h2 * ab.dot(b.inertia.mul_v(ab));
    }
    e
}

/// The free node or body with the largest speed.
fn fastest(sys: &System) -> String {
    let n = &sys.nodes;
    let mut best = (0.0, String::from("none"));
    for i in 0..n.len() {
        let s = n.v[i].norm();
        if n.body[i] == NO_BODY && (s > best.0 || !s.is_finite()) {
            best = (s, format!("node {} at {s:.3e} m/s", n.ids[i]));
        }
    }
    for b in &sys.bodies {
        let s = b.v.norm();
        if s > best.0 || !s.is_finite() {
            best = (s, format!("rigid body {} at {s:.3e} m/s", b.id));
        }
    }
    best.1
}

/// Sample a row with the accelerations of prescribed DOFs set to the prescribed ones
/// (the stored accelerations of those DOFs are the free ones the reaction overrides).
fn sample_prescribed(sys: &mut System, e: &Energies, t: f64, half: f64, row: &mut Vec<f64>) {
    let saved: Vec<f64> = sys.loads.prescribed.iter().map(|p| dof_accel(sys, p.subject, p.dof)).collect();
    for k in 0..sys.loads.prescribed.len() {
        let p = &sys.loads.prescribed[k];
        let h = 1e-7_f64.max(half);
        let c = &sys.curves[p.curve];
        let a = p.scale
            * match p.motion {
                crate::model::Motion::Acceleration => c.eval(t),
                crate::model::Motion::Velocity => {
                    (c.eval(t + h) - c.eval((t - h).max(0.0))) / (t + h - (t - h).max(0.0))
                }
                crate::model::Motion::Displacement => {
                    let tm = (t - h).max(0.0);
                    let v1 = (c.eval(t + h) - c.eval(t)) / h;
                    let v0 = if t > tm { (c.eval(t) - c.eval(tm)) / (t - tm) } else { v1 };
                    (v1 - v0) / h
                }
            };
        set_dof_accel(sys, p.subject, p.dof, a);
    }
    sample_row(sys, e, t, half, row);
    for (k, a) in saved.into_iter().enumerate() {
        let p = &sys.loads.prescribed[k];
        set_dof_accel(sys, p.subject, p.dof, a);
    }
}

fn dof_accel(sys: &System, s: Subject, d: usize) -> f64 {
    match s {
        Subject::Node(n) if d < 3 => sys.nodes.a[n][d],
        Subject::Node(n) => sys.nodes.m[n][d - 3],
        Subject::Body(b) if d < 3 => sys.bodies[b].a[d],
        Subject::Body(b) => sys.bodies[b].alpha[d - 3],
    }
}

fn set_dof_accel(sys: &mut System, s: Subject, d: usize, a: f64) {
    match s {
        Subject::Node(n) if d < 3 => sys.nodes.a[n].0[d] = a,
        // Node moments are not read by sensors; leave them.
        Subject::Node(_) => {}
        Subject::Body(b) if d < 3 => sys.bodies[b].a.0[d] = a,
        Subject::Body(b) => sys.bodies[b].alpha.0[d - 3] = a,
    }
}
