//! [`step_many`]: [`Vehicle::step`] of several independent vehicles, the STD vehicles of
//! each group of four integrated together by [`super::lanes`] (one vehicle per SIMD lane).

use super::integrate::{self, StdStepRecord};
use super::std_model::{self, NX};
use super::{lanes, std_substep, Demand, State, StdParams, Vehicle};

/// Advances every vehicle by `dt` [s] under its demand: the same result, bit for bit, as
/// `for i in 0..n { vehicles[i].step(&demands[i], dt) }` with `n` the shorter of the two
/// lengths (the rest of the longer slice is left alone), including the steps
/// [`integrate::record_std_steps`] records (in the same order).
///
/// The vehicles go in consecutive groups of four; in each group the STD vehicles whose
/// parameters equal those of the group's first STD vehicle are integrated together, each
/// in one lane of [`lanes::rk4_std_lanes`], each with its own substeps (a lane whose step
/// is done waits, masked, while the others finish theirs). Point-mass vehicles and STD
/// vehicles with other parameters take [`Vehicle::step`].
pub fn step_many(vehicles: &mut [Vehicle], demands: &[Demand], dt: f64) {
    if !(dt.is_finite() && dt > 0.0) {
        return;
    }
    let n = vehicles.len().min(demands.len());
    for (vs, ds) in vehicles[..n].chunks_mut(4).zip(demands[..n].chunks(4)) {
        step_group(vs, ds, dt);
    }
}

/// [`step_many`] of at most four vehicles.
fn step_group(vs: &mut [Vehicle], ds: &[Demand], dt: f64) {
    // the lane of each vehicle in the batch (None: sequential step)
    let mut lane_of = [None; 4];
    let mut first = None;
    let mut n_lanes = 0;
    for (i, v) in vs.iter().enumerate() {
        if let State::Std { p: pv, .. } = &v.state {
            match first {
                None => first = Some(i),
                Some(f) if !matches!(&vs[f].state, State::Std { p, .. } if p == pv) => continue,
                Some(_) => {}
            }
            lane_of[i] = Some(n_lanes);
            n_lanes += 1;
        }
    }
    let first = match first {
        Some(f) if n_lanes > 1 => f,
        _ => {
            for (v, d) in vs.iter_mut().zip(ds) {
                v.step(d, dt);
            }
            return;
        }
    };

    let recording = integrate::recording();
    let mut logs: [Vec<StdStepRecord>; 4] = Default::default();
    let mut x = [[0.0; NX]; 4];
    let mut u = [[0.0; 2]; 4];
    let mut v_before = [0.0; 4];
    let mut left = [0.0; 4];
    for (i, (v, d)) in vs.iter_mut().zip(ds).enumerate() {
        let Some(l) = lane_of[i] else { continue };
        let (d, accel, tau, vb) = v.begin_step(d, dt);
        if let State::Std { x: xv, .. } = &v.state {
            x[l] = *xv;
        }
        u[l] = [(d.steer_angle_rad - x[l][2]) / tau, accel];
        v_before[l] = vb;
        left[l] = dt;
    }

    if let State::Std { p, .. } = &vs[first].state {
        substeps(&mut x, &u, &mut left, n_lanes, p, recording.then_some(&mut logs));
    }

    for (i, (v, d)) in vs.iter_mut().zip(ds).enumerate() {
        match lane_of[i] {
            Some(l) => {
                if let State::Std { x: xv, .. } = &mut v.state {
                    *xv = x[l];
                }
                v.end_step(v_before[l], dt);
                if recording {
                    integrate::push_records(&logs[l]);
                }
            }
            None => v.step(d, dt),
        }
    }
}

/// The substep loop of [`Vehicle::step`] with [`integrate::rk4_std_forward`] for lanes
/// `0..n_lanes` (states `x`, inputs `u`, time `left` of the step), recording each lane's
/// steps in `logs` if given.
fn substeps(
    x: &mut [[f64; NX]; 4],
    u: &[[f64; 2]; 4],
    left: &mut [f64; 4],
    n_lanes: usize,
    p: &StdParams,
    mut logs: Option<&mut [Vec<StdStepRecord>; 4]>,
) {
    loop {
        let mut h = [0.0; 4];
        let mut rk4 = [false; 4];
        let mut any = false;
        for l in 0..n_lanes {
            let running = left[l] > 0.0;
            if !running {
                continue;
            }
            any = true;
            let (hl, rest) = std_substep(&x[l], u[l][1], left[l], p);
            h[l] = hl;
            left[l] = rest;
            if let Some(logs) = logs.as_deref_mut() {
                logs[l].push(StdStepRecord { x0: x[l], u: u[l], h: hl });
            }
            if x[l][3] <= 0.0 && u[l][1] <= 0.0 {
                x[l][2] += std_model::steering_constraint(x[l][2], u[l][0], &p.steering) * hl;
                integrate::hold_at_rest(&mut x[l]);
            } else {
                rk4[l] = true;
            }
        }
        if !any {
            break;
        }
        // a four-lane step costs about 2.5-3 scalar ones: one or two lanes left (lanes
        // that need more substeps than the others) take the scalar step (the same bits)
        if rk4.iter().filter(|&&r| r).count() >= 3 {
            lanes::rk4_std_lanes(x, u, &h, rk4, p);
        } else {
            for l in (0..4).filter(|&l| rk4[l]) {
                integrate::rk4_std(&mut x[l], u[l], h[l], p);
            }
        }
        for l in 0..4 {
            if rk4[l] && x[l][3] <= 0.0 && u[l][1] <= 0.0 {
                integrate::hold_at_rest(&mut x[l]);
            }
        }
    }
}
