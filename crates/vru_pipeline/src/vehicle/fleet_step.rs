//! Steps of several independent vehicles integrated together: [`StepsInFlight`] holds up to
//! four [`Vehicle::step`]s in flight, one STD vehicle per SIMD lane of
//! [`super::x4::rk4_std_x4`], and advances them one substep at a time, so that a
//! lane whose step ends can take the next vehicle step while the others are still in
//! theirs (the lockstep executor, [`crate::lockstep`], keeps the lanes full this way).
//! [`step_many`] is the same for a slice of vehicles.

use super::integrate::{self, StdStepRecord};
use super::std_model::NX;
use super::{fastmath, std_substep, substep_split, x4, Demand, State, StdParams, Vehicle};

/// Up to four STD vehicle steps in flight, advanced together one substep at a time.
///
/// Protocol: [`StepsInFlight::start`] a vehicle's step in a free lane (if it returns `false`
/// the step was made at once: a point mass, an STD vehicle with other parameters than
/// those in flight, or an invalid `dt`); call [`StepsInFlight::substep`] until the lane is
/// reported done, then [`StepsInFlight::finish`] with the same vehicle, untouched meanwhile.
/// Each vehicle then has the state [`Vehicle::step`] gives it, bit for bit, including the
/// steps [`integrate::record_std_steps`] records (pushed when the step finishes).
#[derive(Debug, Default)]
pub struct StepsInFlight {
    busy: [bool; 4],
    x: [[f64; NX]; 4],
    u: [[f64; 2]; 4],
    left: [f64; 4],
    v_before: [f64; 4],
    dt: [f64; 4],
    logs: [Vec<StdStepRecord>; 4],
    recording: [bool; 4],
    /// The parameters of the vehicles in flight (all lanes share them).
    params: Option<Box<StdParams>>,
}

impl StepsInFlight {
    /// No step in flight.
    pub fn new() -> StepsInFlight {
        StepsInFlight::default()
    }

    /// Whether a step is in flight.
    pub fn is_busy(&self) -> bool {
        self.busy.iter().any(|&b| b)
    }

    /// Whether an STD `vehicle`'s step would join those in flight (none in flight, or the
    /// same parameters); `true` for other models (they are stepped at once).
    pub fn joins(&self, vehicle: &Vehicle) -> bool {
        match (&vehicle.state, &self.params) {
            (State::Std { p, .. }, Some(q)) => !self.is_busy() || **q == **p,
            _ => true,
        }
    }

    /// Starts `vehicle`'s step of `dt` \[s\] under `demand` in lane `lane` (0-3, free):
    /// `true` if it is in flight, `false` if it was made at once ([`Vehicle::step`]).
    pub fn start(&mut self, lane: usize, vehicle: &mut Vehicle, demand: &Demand, dt: f64) -> bool {
        let free = lane < 4 && !self.busy[lane];
        let State::Std { p, .. } = &vehicle.state else {
            vehicle.step(demand, dt);
            return false;
        };
        if !(free && dt.is_finite() && dt > 0.0) {
            vehicle.step(demand, dt);
            return false;
        }
        match &self.params {
            Some(q) if **q == **p => {}
            _ if !self.is_busy() => self.params = Some(p.clone()),
            _ => {
                vehicle.step(demand, dt);
                return false;
            }
        }
        let (d, accel, tau, v_before) = vehicle.begin_step(demand, dt);
        let State::Std { x, .. } = &vehicle.state else { unreachable!("checked above") };
        self.x[lane] = *x;
        self.u[lane] = [(d.steer_angle_rad - x[2]) / tau, accel];
        self.left[lane] = dt;
        self.v_before[lane] = v_before;
        self.dt[lane] = dt;
        self.recording[lane] = integrate::recording();
        self.busy[lane] = true;
        true
    }

    /// One substep (the substep loop of [`Vehicle::step`] with
    /// [`integrate::rk4_std_forward`]) in every lane in flight; returns the lanes whose
    /// step has ended.
    pub fn substep(&mut self) -> [bool; 4] {
        #[cfg(target_arch = "x86_64")]
        {
            if fastmath::has_avx2() {
                // SAFETY: the CPU supports AVX2 (checked at run time)
                return unsafe { self.substep_avx2() };
            }
        }
        self.substep_body()
    }

    /// [`StepsInFlight::substep`] compiled for AVX2 (the batched sines and cosines round with
    /// one instruction instead of a libm `floor` call); callers check that the CPU has it.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn substep_avx2(&mut self) -> [bool; 4] {
        self.substep_body()
    }

    #[inline(always)]
    fn substep_body(&mut self) -> [bool; 4] {
        let Some(p) = self.params.as_deref() else { return [false; 4] };
        let mut h = [0.0; 4];
        let mut rk4 = [false; 4];
        // (a lane whose step ended waits for its finish)
        let run: [bool; 4] = std::array::from_fn(|l| self.busy[l] && self.left[l] > 0.0);
        // the stability limits' sines and cosines of all lanes at once (per element the
        // values of the scalar call, which the kernel gives while every argument is in its
        // range; else each lane makes the scalar call)
        let angles: [f64; 8] =
            std::array::from_fn(|i| if run[i / 2] { self.x[i / 2][[6, 2][i % 2]] } else { 0.0 });
        let (sn, cs) = fastmath::sin_cos_n_inline(angles);
        let batched = angles.iter().all(|a| a.abs() <= 1e5);
        let h_stable = if batched {
            let sc = std::array::from_fn(|l| [sn[2 * l], cs[2 * l], sn[2 * l + 1], cs[2 * l + 1]]);
            x4::stable_step_loaded_x4(&self.x, self.u.map(|u| u[1]), p, sc)
        } else {
            [0.0; 4]
        };
        for l in 0..4 {
            if !run[l] {
                continue;
            }
            let x = &mut self.x[l];
            let u = self.u[l];
            let (hl, rest) = if batched {
                substep_split(h_stable[l], self.left[l])
            } else {
                std_substep(x, u[1], self.left[l], p)
            };
            h[l] = hl;
            self.left[l] = rest;
            if self.recording[l] {
                self.logs[l].push(StdStepRecord { x0: *x, u, h: hl });
            }
            rk4[l] = !integrate::step_at_rest(x, u, hl, p);
        }
        // a four-lane step costs about 2.5-3 scalar ones: one or two lanes take the
        // scalar step (the same bits)
        if rk4.iter().filter(|&&r| r).count() >= 3 {
            x4::rk4_std_x4(&mut self.x, &self.u, &h, rk4, p);
        } else {
            for l in (0..4).filter(|&l| rk4[l]) {
                integrate::rk4_std(&mut self.x[l], self.u[l], h[l], p);
            }
        }
        let mut done = [false; 4];
        for l in 0..4 {
            if rk4[l] {
                integrate::stop_at_rest(&mut self.x[l], self.u[l]);
            }
            done[l] = self.busy[l] && self.left[l] <= 0.0;
        }
        done
    }

    /// Whether a step is in flight that has substeps left.
    pub fn is_running(&self) -> bool {
        (0..4).any(|l| self.busy[l] && self.left[l] > 0.0)
    }

    /// Ends the step of lane `lane` (reported done by [`StepsInFlight::substep`]) on the
    /// vehicle that started it; frees the lane. Does nothing if the lane is not done.
    pub fn finish(&mut self, lane: usize, vehicle: &mut Vehicle) {
        if !(lane < 4 && self.busy[lane] && self.left[lane] <= 0.0) {
            return;
        }
        if let State::Std { x, .. } = &mut vehicle.state {
            *x = self.x[lane];
        }
        vehicle.end_step(self.v_before[lane], self.dt[lane]);
        if self.recording[lane] {
            integrate::push_records(&self.logs[lane]);
            self.logs[lane].clear();
        }
        self.busy[lane] = false;
    }
}

/// Advances every vehicle by `dt` \[s\] under its demand: the same result, bit for bit, as
/// `for i in 0..n { vehicles[i].step(&demands[i], dt) }` with `n` the shorter of the two
/// lengths (the rest of the longer slice is left alone), including the steps
/// [`integrate::record_std_steps`] records (in the same order).
///
/// The vehicles go in consecutive groups of four through a [`StepsInFlight`]: the STD vehicles
/// whose parameters equal those of the group's first STD vehicle are integrated together,
/// each with its own substeps; the others take [`Vehicle::step`].
pub fn step_many(vehicles: &mut [Vehicle], demands: &[Demand], dt: f64) {
    let n = vehicles.len().min(demands.len());
    let mut steps = StepsInFlight::new();
    for (vs, ds) in vehicles[..n].chunks_mut(4).zip(demands[..n].chunks(4)) {
        // the steps in flight end, in vehicle order (so the step log is in the sequential
        // order), before a vehicle that can not join them is stepped
        let flush = |steps: &mut StepsInFlight, vs: &mut [Vehicle]| {
            while steps.is_running() {
                steps.substep();
            }
            for (l, v) in vs.iter_mut().enumerate() {
                steps.finish(l, v);
            }
        };
        for l in 0..vs.len() {
            if !steps.joins(&vs[l]) {
                flush(&mut steps, &mut vs[..l]);
            }
            steps.start(l, &mut vs[l], &ds[l], dt);
        }
        flush(&mut steps, vs);
    }
}
