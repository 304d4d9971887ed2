//! Vehicle motion models for the vehicle under test (VuT): the CommonRoad single-track
//! drift model (STD) with Pacejka tyres, a kinematic point mass with a friction circle,
//! and the controllers that drive them (PID speed control, path following).
//!
//! # Interface used by the scenario pipeline
//!
//! ```text
//! VehicleModel            serde config: { kind = "single_track", params = 2 }
//!                                       { kind = "point_mass", mu = 0.8, ... }
//! Vehicle::new(&model, x, y, psi, v) -> Result<Vehicle, VehicleError>   straight running at v
//! Vehicle::step(&mut self, &Demand, dt)   one fixed RK4 step of dt [s]
//! Vehicle::pose() -> Pose                 x, y, psi, v, yaw_rate, beta, ax, delta
//! SpeedPid::update(v_target, v, dt) -> accel demand [m/s^2]
//! PathFollower::steer(&pose) -> front wheel angle target [rad]
//! ```
//!
//! * [`Demand`]: `accel_m_s2` is a signed longitudinal acceleration request (negative =
//!   braking); in the STD model it becomes a drive or brake torque split front/rear by the
//!   parameter set's `t_se`/`t_sb` (CommonRoad's brake/drive split). `steer_angle_rad` is a
//!   front wheel angle target, tracked by a rate-limited steering actuator (rate limit of
//!   the parameter set, optional first-order time constant `steer_tau_s`).
//! * [`Pose`] refers to the centre of gravity in the ground frame (right-handed, z up,
//!   `psi` counter-clockwise from +x; positive `delta` steers left).
//! * [`Vehicle`] drives forward only: a braking demand stops the car at `v = 0` and holds
//!   it there (the raw CommonRoad model would reverse). The raw models are in
//!   [`std_model`] and [`point_mass`] for open-loop use (CLI `crashkit vru vehicle`).
//!
//! Sources: Althoff & Würsching (2020), "CommonRoad: Vehicle Models" (STD, parameter
//! sets); package `commonroad-vehicle-models` 3.0.2 (reference implementation the STD is
//! tested against, fixtures in `tests/fixtures/commonroad/`); Pacejka (2012) (tyres);
//! Rajamani (2012) (kinematic models). See `docs/vehicle_models.md`.

pub mod control;
pub mod fastmath;
mod fleet_step;
pub mod integrate;
pub mod open_loop;
pub mod params;
pub mod path;
pub mod point_mass;
pub mod simd;
pub mod std_model;
pub mod tyre;
pub mod x4;

pub use control::{PathFollower, PathFollowerParams, SpeedPid, SpeedPidParams};
pub use fleet_step::{step_many, StepsInFlight};
pub use params::StdParams;
pub use point_mass::PointMassParams;

use serde::{Deserialize, Serialize};

/// Errors of the vehicle models (bad configuration).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VehicleError {
    /// Unknown CommonRoad parameter set.
    #[error(
        "unknown CommonRoad parameter set {0}: expected 1 (Ford Escort), 2 (BMW 320i) or 3 (VW Vanagon)"
    )]
    UnknownParamSet(u32),
    /// A parameter is out of range; the message names it.
    #[error("vehicle parameter {0}")]
    BadParam(String),
    /// An initial condition is out of range.
    #[error("initial state: {0}")]
    BadInitialState(String),
}

/// Optional overrides of a CommonRoad parameter set (e.g. to fit a test vehicle's
/// geometry). Names and units as in [`StdParams`].
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct StdOverrides {
    pub l: Option<f64>,
    pub w: Option<f64>,
    pub m: Option<f64>,
    pub a: Option<f64>,
    pub b: Option<f64>,
    pub i_z: Option<f64>,
    pub h_s: Option<f64>,
    pub r_w: Option<f64>,
    pub t_sb: Option<f64>,
    pub t_se: Option<f64>,
}

fn default_param_set() -> u32 {
    2
}

/// Configuration of the single-track drift model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SingleTrackConfig {
    /// CommonRoad parameter set: 1 = Ford Escort, 2 = BMW 320i (default), 3 = VW Vanagon.
    #[serde(default = "default_param_set")]
    pub params: u32,
    /// Values replacing those of the set.
    #[serde(default)]
    pub overrides: StdOverrides,
    /// Steering actuator time constant \[s\] (0: reaches the target as fast as the rate
    /// limit allows).
    #[serde(default)]
    pub steer_tau_s: f64,
    /// First-order lag of the acceleration actuator \[s\] (0: immediate).
    #[serde(default)]
    pub accel_tau_s: f64,
    /// Road friction relative to the tyre data's (Pacejka `lambda_mu`; 1 = dry test road,
    /// e.g. about 0.5-0.7 on wet asphalt).
    #[serde(default = "default_mu_scale")]
    pub mu_scale: f64,
}

fn default_mu_scale() -> f64 {
    1.0
}

impl Default for SingleTrackConfig {
    fn default() -> Self {
        SingleTrackConfig {
            params: 2,
            overrides: StdOverrides::default(),
            steer_tau_s: 0.0,
            accel_tau_s: 0.0,
            mu_scale: 1.0,
        }
    }
}

impl SingleTrackConfig {
    /// The parameter set with the overrides applied, validated.
    pub fn resolve(&self) -> Result<StdParams, VehicleError> {
        let mut p = StdParams::commonroad(self.params).ok_or(VehicleError::UnknownParamSet(self.params))?;
        let o = &self.overrides;
        for (dst, src) in [
            (&mut p.l, o.l),
            (&mut p.w, o.w),
            (&mut p.m, o.m),
            (&mut p.a, o.a),
            (&mut p.b, o.b),
            (&mut p.i_z, o.i_z),
            (&mut p.h_s, o.h_s),
            (&mut p.r_w, o.r_w),
            (&mut p.t_sb, o.t_sb),
            (&mut p.t_se, o.t_se),
        ] {
            if let Some(v) = src {
                *dst = v;
            }
        }
        p.tire.lambda_mu = self.mu_scale;
        p.validate().map_err(VehicleError::BadParam)?;
        Ok(p)
    }
}

/// A vehicle model and its parameters (serde: internally tagged by `kind`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum VehicleModel {
    /// Kinematic point mass with friction circle ([`point_mass`]).
    PointMass(PointMassParams),
    /// CommonRoad single-track drift model ([`std_model`]).
    SingleTrack(SingleTrackConfig),
}

impl Default for VehicleModel {
    fn default() -> Self {
        VehicleModel::SingleTrack(SingleTrackConfig::default())
    }
}

impl VehicleModel {
    /// The STD model with CommonRoad parameter set `id` (1-3) and ideal actuators.
    pub fn single_track(id: u32) -> VehicleModel {
        VehicleModel::SingleTrack(SingleTrackConfig { params: id, ..SingleTrackConfig::default() })
    }
}

/// What the driver or a controller asks of the vehicle for the next step.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Demand {
    /// Signed longitudinal acceleration request [m/s^2]; negative = braking.
    pub accel_m_s2: f64,
    /// Front wheel angle target \[rad\]; positive steers left.
    pub steer_angle_rad: f64,
}

/// Kinematic state of the vehicle's centre of gravity.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Position \[m\].
    pub x: f64,
    /// Position \[m\].
    pub y: f64,
    /// Yaw angle \[rad\], counter-clockwise from +x.
    pub psi: f64,
    /// Speed of the centre of gravity [m/s].
    pub v: f64,
    /// Yaw rate [rad/s].
    pub yaw_rate: f64,
    /// Body slip angle \[rad\] (velocity direction = `psi + beta`; 0 for the point mass).
    pub beta: f64,
    /// Rate of change of speed over the last step [m/s^2] (0 before the first step).
    pub ax: f64,
    /// Front wheel angle \[rad\].
    pub delta: f64,
}

impl Pose {
    /// Velocity vector `(vx, vy)` of the centre of gravity [m/s].
    pub fn velocity(&self) -> (f64, f64) {
        let c = self.psi + self.beta;
        (self.v * c.cos(), self.v * c.sin())
    }
}

#[derive(Debug, Clone)]
enum State {
    Std { p: Box<StdParams>, x: [f64; std_model::NX] },
    PointMass { p: PointMassParams, x: [f64; point_mass::NX] },
}

/// Longest RK4 substep of the STD model inside [`Vehicle::step`] \[s\].
pub const MAX_SUBSTEP_S: f64 = 0.005;

/// The next STD substep of [`Vehicle::step`] with `left` [s] of the step to go: `(h, time
/// left after it)`, `h` inside [`std_model::stable_step_loaded`] and [`MAX_SUBSTEP_S`]
/// (the rest of the step split into equal parts).
#[inline]
fn std_substep(x: &[f64; std_model::NX], accel: f64, left: f64, p: &StdParams) -> (f64, f64) {
    substep_split(std_model::stable_step_loaded(x, accel, p), left)
}

/// [`std_substep`] from the stability limit `h_stable` of the state.
#[inline]
fn substep_split(h_stable: f64, left: f64) -> (f64, f64) {
    let h_max = h_stable.min(MAX_SUBSTEP_S);
    let n = (left / h_max * (1.0 - 1e-9)).ceil().max(1.0);
    if n <= 1.0 {
        (left, 0.0)
    } else {
        let h = left / n;
        (h, left - h)
    }
}

/// A simulated vehicle: model, state and actuators.
#[derive(Debug, Clone)]
pub struct Vehicle {
    state: State,
    steer_tau_s: f64,
    accel_tau_s: f64,
    /// Acceleration actuator output [m/s^2] (lagged demand).
    accel_act: f64,
    /// Last valid demand (used if a demand is not finite).
    last: Demand,
    ax: f64,
    time_s: f64,
}

fn check_finite(name: &str, v: f64) -> Result<(), VehicleError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(VehicleError::BadInitialState(format!("{name} = {v}: expected a finite number")))
    }
}

impl Vehicle {
    /// A vehicle in straight running (zero steering, yaw rate and slip; wheels rolling) at
    /// position `(x, y)`, heading `psi` \[rad\] and speed `v` [m/s] (`v >= 0`).
    pub fn new(model: &VehicleModel, x: f64, y: f64, psi: f64, v: f64) -> Result<Vehicle, VehicleError> {
        for (n, val) in [("x", x), ("y", y), ("psi", psi), ("v", v)] {
            check_finite(n, val)?;
        }
        if v < 0.0 {
            return Err(VehicleError::BadInitialState(format!("v = {v}: expected a speed >= 0")));
        }
        let (state, steer_tau_s, accel_tau_s) = match model {
            VehicleModel::SingleTrack(c) => {
                let p = c.resolve()?;
                if v > p.longitudinal.v_max {
                    return Err(VehicleError::BadInitialState(format!(
                        "v = {v} m/s is above the model's top speed {} m/s",
                        p.longitudinal.v_max
                    )));
                }
                let x0 = std_model::initial_state([x, y, 0.0, v, psi, 0.0, 0.0], &p);
                (State::Std { p: Box::new(p), x: x0 }, c.steer_tau_s, c.accel_tau_s)
            }
            VehicleModel::PointMass(p) => {
                p.validate().map_err(VehicleError::BadParam)?;
                (State::PointMass { p: *p, x: [x, y, psi, v, 0.0] }, 0.0, 0.0)
            }
        };
        for (n, t) in [("steer_tau_s", steer_tau_s), ("accel_tau_s", accel_tau_s)] {
            if !(t.is_finite() && t >= 0.0) {
                return Err(VehicleError::BadParam(format!("'{n}' = {t}: expected a time constant >= 0")));
            }
        }
        Ok(Vehicle {
            state,
            steer_tau_s,
            accel_tau_s,
            accel_act: 0.0,
            last: Demand::default(),
            ax: 0.0,
            time_s: 0.0,
        })
    }

    /// Advances by `dt` \[s\], the demand held over the step.
    ///
    /// The STD model is integrated with classical RK4 in equal substeps no longer than
    /// [`MAX_SUBSTEP_S`] and inside the stability limit of its stiff wheel-spin modes at
    /// the start of the step ([`std_model::stable_step_loaded`]: about 3.9 ms at 50 km/h
    /// in steady driving, much shorter near standstill where the slip denominators are
    /// small); the point mass takes one RK4 step of `dt`.
    ///
    /// The steering actuator commands the rate `(target - delta) / max(dt, steer_tau_s)`,
    /// limited by the model's steering rate and angle limits. The acceleration demand
    /// passes a first-order lag `accel_tau_s` (exact discretisation) and then the model's
    /// own limits. A braking demand at or below zero speed holds the car at rest.
    /// A non-positive or non-finite `dt` leaves the vehicle unchanged; a non-finite demand
    /// component is replaced by the last finite one.
    pub fn step(&mut self, demand: &Demand, dt: f64) {
        if !(dt.is_finite() && dt > 0.0) {
            return;
        }
        let (d, accel, tau, v_before) = self.begin_step(demand, dt);
        match &mut self.state {
            State::Std { p, x } => {
                let rate = (d.steer_angle_rad - x[2]) / tau;
                // substeps inside the RK4 stability limit of the stiff wheel-spin modes,
                // re-evaluated before each substep (the limit grows as the car slows),
                // the rest of the step split into equal parts
                let mut left = dt;
                while left > 0.0 {
                    let (h, rest) = std_substep(x, accel, left, p);
                    integrate::rk4_std_forward(x, [rate, accel], h, p);
                    left = rest;
                }
            }
            State::PointMass { p, x } => {
                let rate = (d.steer_angle_rad - x[4]) / tau;
                *x = integrate::rk4(x, dt, |s| point_mass::derivatives(s, [rate, accel], p));
                x[3] = x[3].max(0.0);
                x[4] = x[4].clamp(-p.steer_max_rad, p.steer_max_rad);
            }
        }
        self.end_step(v_before, dt);
    }

    /// The actuator part of [`Vehicle::step`] (`dt` valid): sanitises the demand, updates
    /// the acceleration lag; returns the demand, the acceleration input, the steering
    /// time constant and the speed before the step.
    #[inline]
    fn begin_step(&mut self, demand: &Demand, dt: f64) -> (Demand, f64, f64, f64) {
        let d = Demand {
            accel_m_s2: if demand.accel_m_s2.is_finite() { demand.accel_m_s2 } else { self.last.accel_m_s2 },
            steer_angle_rad: if demand.steer_angle_rad.is_finite() {
                demand.steer_angle_rad
            } else {
                self.last.steer_angle_rad
            },
        };
        self.last = d;
        self.accel_act = if self.accel_tau_s > 0.0 {
            self.accel_act + (d.accel_m_s2 - self.accel_act) * (1.0 - (-dt / self.accel_tau_s).exp())
        } else {
            d.accel_m_s2
        };
        (d, self.accel_act, self.steer_tau_s.max(dt), self.speed())
    }

    /// The bookkeeping at the end of [`Vehicle::step`].
    #[inline]
    fn end_step(&mut self, v_before: f64, dt: f64) {
        self.ax = (self.speed() - v_before) / dt;
        self.time_s += dt;
    }

    /// The current speed of the centre of gravity [m/s] (that of [`Vehicle::pose`]).
    pub fn speed(&self) -> f64 {
        match &self.state {
            State::Std { x, .. } => x[3],
            State::PointMass { x, .. } => x[3],
        }
    }

    /// The current pose of the centre of gravity.
    pub fn pose(&self) -> Pose {
        match &self.state {
            State::Std { x, .. } => Pose {
                x: x[0],
                y: x[1],
                psi: x[4],
                v: x[3],
                yaw_rate: x[5],
                beta: x[6],
                ax: self.ax,
                delta: x[2],
            },
            State::PointMass { p, x } => {
                let tan_delta = point_mass::tan(x[4]);
                let (_, _, scale) = point_mass::accelerations_tan(x[3], tan_delta, self.accel_act, p);
                Pose {
                    x: x[0],
                    y: x[1],
                    psi: x[2],
                    v: x[3],
                    yaw_rate: scale * x[3] * tan_delta / p.wheelbase_m,
                    beta: 0.0,
                    ax: self.ax,
                    delta: x[4],
                }
            }
        }
    }

    /// Simulated time since creation \[s\].
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Outline `(length, width)` \[m\]; CommonRoad places this rectangle centred on the
    /// reference point (the centre of gravity) aligned with `psi`.
    pub fn outline(&self) -> (f64, f64) {
        match &self.state {
            State::Std { p, .. } => (p.l, p.w),
            State::PointMass { p, .. } => (p.length_m, p.width_m),
        }
    }

    /// Wheelbase \[m\].
    pub fn wheelbase(&self) -> f64 {
        match &self.state {
            State::Std { p, .. } => p.wheelbase(),
            State::PointMass { p, .. } => p.wheelbase_m,
        }
    }

    /// Distance from the pose's reference point back to the rear axle \[m\]: `b` of the STD
    /// parameter set; 0 for the point mass, whose path curvature `tan(delta) / l_wb` is
    /// that of a rear axle.
    pub fn cog_to_rear_axle(&self) -> f64 {
        match &self.state {
            State::Std { p, .. } => p.b,
            State::PointMass { .. } => 0.0,
        }
    }

    /// The full STD state `[sx, sy, delta, v, psi, psi_dot, beta, omega_f, omega_r]`, or
    /// `None` for the point mass.
    pub fn std_state(&self) -> Option<[f64; std_model::NX]> {
        match &self.state {
            State::Std { x, .. } => Some(*x),
            State::PointMass { .. } => None,
        }
    }
}

#[cfg(test)]
mod tests;
