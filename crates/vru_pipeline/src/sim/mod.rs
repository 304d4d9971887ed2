//! One closed-loop run of a case with one system variant.
//!
//! Each step of `dt_s`: (1) contact check of the footprints (first contact is refined by
//! bisection between the last two steps with linearly interpolated VuT pose and the exact
//! VRU motion, so the collision time is not quantised to the step); (2) perception: every
//! sensor looks at the scene as it was one latency ago (latencies rounded to whole steps),
//! V2X/RSU messages arrive; (3) the function decides (AEB, FCW, AEB+S, cyclist warning);
//! (4) the driver robot (PID speed control and path following, spec Section 4.1.2.4) or
//! the function's brake demand drives the VuT model one step.
//!
//! The VuT footprint is centred on the vehicle model's reference point (its centre of
//! gravity) and aligned with its yaw angle.

use crate::collision::{classify_side, ImpactSide, MinGap};
use crate::config::{Fusion, StudyConfig, Variant};
use crate::geom::{Polygon, Pose2, Vec2};
use crate::lockstep::{self, Stepper};
use crate::scenario::{bumper_pct, Case, RoadUser};
use crate::sensor::{Fov, SensorConfig};
use crate::systems::aeb::decel_demand;
use crate::systems::aes::{self, Choice};
use crate::systems::v2x::MessageStream;
use crate::systems::{ttc, ttc_turning, SystemKind, Track};
use crate::vehicle::control::{Path, PathFollower, PathFollowerParams, SpeedPid};
use crate::vehicle::{Demand, Vehicle, VehicleModel};
use crate::vru_motion::VruState;
use crate::weather::{effective_range, Weather};
use crate::VruError;
use predict::Predict;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

mod predict;

/// What the function did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Maneuver {
    None,
    /// Automatic emergency braking.
    Brake,
    EvadeLeft,
    EvadeRight,
    /// Warning, then driver braking.
    DriverBrake,
    /// Warning, then the cyclist brakes.
    VruBrake,
}

impl Maneuver {
    pub fn as_str(&self) -> &'static str {
        match self {
            Maneuver::None => "none",
            Maneuver::Brake => "brake",
            Maneuver::EvadeLeft => "evade_left",
            Maneuver::EvadeRight => "evade_right",
            Maneuver::DriverBrake => "driver_brake",
            Maneuver::VruBrake => "vru_brake",
        }
    }
}

/// Result of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    pub collision: bool,
    /// Time of first contact [s] (NaN without collision).
    pub t_coll_s: f64,
    /// VuT speed at first contact [km/h] (0 without collision).
    pub speed_kph: f64,
    /// Magnitude of the relative velocity at contact [km/h].
    pub rel_speed_kph: f64,
    /// Impact point on the bumper [%]: 0 right edge, 100 left edge (-1 without collision).
    pub impact_point_pct: f64,
    pub impact_side: ImpactSide,
    /// Smallest footprint distance over the run [m] (0 with collision).
    pub min_distance_m: f64,
    /// Time the function first knew of the VRU [s] (-1: never).
    pub first_detection_s: f64,
    /// Time of the trigger (brake, warning or evasion) [s] (-1: never).
    pub trigger_s: f64,
    /// Predicted TTC at the trigger [s] (-1: never triggered).
    pub ttc_trigger_s: f64,
    pub maneuver: Maneuver,
    /// Largest excursion of the VuT footprint beyond its lane markings [m].
    pub lane_exceedance_m: f64,
}

/// One sample of a trace (for OpenSCENARIO export).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraceSample {
    pub t: f64,
    pub vut: Pose2,
    pub vut_v: f64,
    pub vru: VruState,
}

/// Resolved, validated study: what every run needs.
#[derive(Debug, Clone)]
pub struct Study {
    pub cfg: StudyConfig,
    follower: PathFollowerParams,
    baseline_sensors: Vec<SensorConfig>,
    treatment_sensors: Vec<SensorConfig>,
}

impl Study {
    /// Validates the configuration and resolves the controllers' geometry.
    pub fn new(cfg: StudyConfig) -> Result<Study, VruError> {
        cfg.validate().map_err(VruError::Config)?;
        let (wb, b) = match &cfg.vehicle_model {
            VehicleModel::SingleTrack(c) => {
                let p = c.resolve().map_err(|e| VruError::config(format!("vehicle_model: {e}")))?;
                (p.wheelbase(), p.b)
            }
            VehicleModel::PointMass(p) => {
                p.validate().map_err(|e| VruError::config(format!("vehicle_model: {e}")))?;
                (p.wheelbase_m, 0.0)
            }
        };
        let follower = match cfg.path_follower {
            crate::vehicle::control::PathMethod::Stanley => PathFollowerParams::stanley(wb, b),
            crate::vehicle::control::PathMethod::PurePursuit => PathFollowerParams::pure_pursuit(wb, b),
        };
        let pick = |v: &Variant| -> Vec<SensorConfig> {
            v.sensors.iter().filter_map(|n| cfg.sensors.iter().find(|s| &s.name == n).cloned()).collect()
        };
        let baseline_sensors = pick(&cfg.baseline);
        let treatment_sensors = pick(&cfg.treatment);
        Ok(Study { cfg, follower, baseline_sensors, treatment_sensors })
    }

    /// Seed of case number `index` for a variant (0 baseline, 1 treatment): independent of
    /// the thread that runs it.
    pub fn case_seed(&self, index: usize, variant: u64) -> u64 {
        let mut z = self.cfg.seed ^ (index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ (variant << 61);
        // splitmix64 finaliser
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Runs `case` with the baseline (`treatment = false`) or treatment variant.
    pub fn run(
        &self,
        case: &Case,
        index: usize,
        treatment: bool,
        trace: Option<&mut Vec<TraceSample>>,
    ) -> Result<Outcome, VruError> {
        lockstep::block_on(self.run_with(case, index, treatment, trace, Stepper::Direct))
    }

    /// [`Study::run`] as a future whose vehicle steps go through `stepper` (for
    /// [`lockstep::run`]; the outcome is the same, bit for bit).
    pub async fn run_with(
        &self,
        case: &Case,
        index: usize,
        treatment: bool,
        trace: Option<&mut Vec<TraceSample>>,
        stepper: Stepper<'_>,
    ) -> Result<Outcome, VruError> {
        let (variant, sensors) = if treatment {
            (&self.cfg.treatment, &self.treatment_sensors)
        } else {
            (&self.cfg.baseline, &self.baseline_sensors)
        };
        simulate(self, case, variant, sensors, self.case_seed(index, treatment as u64), trace, stepper).await
    }

    /// Whether batched runs should share vehicle steps ([`lockstep::run`]): the STD model,
    /// whose steps [`crate::vehicle::step_many`] integrates several at a time.
    pub fn batches_steps(&self) -> bool {
        matches!(self.cfg.vehicle_model, VehicleModel::SingleTrack(_))
    }
}

struct SensorRt {
    mount: Vec2,
    yaw: f64,
    range: f64,
    fov: f64,
    lat_steps: usize,
    occluded: bool,
}

fn vru_pose(s: &VruState) -> Pose2 {
    Pose2 { pos: Vec2::new(s.x, s.y), heading: s.heading }
}

async fn simulate(
    study: &Study,
    case: &Case,
    variant: &Variant,
    sensors: &[SensorConfig],
    seed: u64,
    mut trace: Option<&mut Vec<TraceSample>>,
    stepper: Stepper<'_>,
) -> Result<Outcome, VruError> {
    let cfg = &study.cfg;
    let id = case.id.as_str();
    let dt = cfg.dt_s;
    let veh_poly = case.vut_footprint.polygon().map_err(|e| VruError::case(id, "vehicle.contour", e))?;
    let vru_poly = case.vru_footprint.polygon().map_err(|e| VruError::case(id, "vru footprint", e))?;
    let veh_half = case.vut_footprint.half();
    // bounding radii for quick rejects
    let radius = |p: &Polygon| p.pts.iter().map(|q| q.norm()).fold(0.0, f64::max);
    let (r_veh, r_vru) = (radius(&veh_poly), radius(&vru_poly));
    let vru_half = case.vru_footprint.half();
    let s0 = case.vut_start;
    let mut vehicle = Vehicle::new(&cfg.vehicle_model, s0.pos.x, s0.pos.y, s0.heading, case.vut_v0)
        .map_err(|e| VruError::case(id, "v_vut_kph", e.to_string()))?;
    let mut pid = SpeedPid::new(cfg.speed_pid).map_err(VruError::Config)?;
    let mut follower = PathFollower::new(case.vut_path.clone(), study.follower).map_err(VruError::Config)?;
    let mut vru = case.vru.clone();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let weather =
        Weather { rain_mm_h: case.params.rain_mm_h, fog_visibility_m: case.params.fog_visibility_m };
    let sens: Vec<SensorRt> = sensors
        .iter()
        .map(|s| SensorRt {
            mount: Vec2::new(s.mount_x_m.unwrap_or(veh_half.0), s.mount_y_m),
            yaw: s.yaw_deg.to_radians(),
            range: if variant.weather_affected {
                effective_range(s.kind, s.range_m, &weather, &cfg.weather_model)
            } else {
                s.range_m
            },
            fov: s.fov_deg.to_radians(),
            lat_steps: (s.latency_s / dt).round() as usize,
            occluded: s.occluded,
        })
        .collect();
    let system = variant.system;
    let is_warning = system == SystemKind::CyclistWarning;
    let connected = case.params.connected;
    let mut v2x = (variant.v2x && connected && !is_warning)
        .then(|| MessageStream::new(cfg.v2x.rate_hz, cfg.v2x.latency_s, cfg.v2x.pos_sigma_m, &mut rng));
    let mut rsu = variant
        .rsu
        .then(|| MessageStream::new(cfg.rsu.rate_hz, cfg.rsu.latency_s, cfg.rsu.pos_sigma_m, &mut rng));
    let rsu_pos = case.conflict_point.plus(Vec2::new(cfg.rsu.offset_x_m, cfg.rsu.offset_y_m));
    let rsu_fov = Fov {
        origin: rsu_pos,
        heading: cfg.rsu.yaw_deg.to_radians(),
        range_m: cfg.rsu.range_m,
        half_angle: cfg.rsu.fov_deg.to_radians() / 2.0,
    };
    let warn_lat_steps = (cfg.v2x.latency_s / dt).round() as usize;
    // the turning-TTC search only needs to reach the largest trigger threshold in use
    let max_ttc = |c: &crate::systems::TtcCurve| c.ttc_low_s.max(c.ttc_high_s);
    let turn_horizon = 0.2
        + match system {
            SystemKind::Aeb => max_ttc(&cfg.aeb.trigger),
            SystemKind::Fcw => max_ttc(&cfg.fcw.trigger),
            SystemKind::AebS => max_ttc(&cfg.aes.trigger),
            _ => 0.0,
        };

    // capacity is only a hint: saturate and cap it so a huge geometry.t_coll_s (finite, valid)
    // neither overflows `+ 2` nor reserves gigabytes up front
    let mut hist: Vec<(Pose2, f64)> =
        Vec::with_capacity(((case.t_end_s / dt) as usize).saturating_add(2).min(1 << 20));
    let mut out = Outcome {
        collision: false,
        t_coll_s: f64::NAN,
        speed_kph: 0.0,
        rel_speed_kph: 0.0,
        impact_point_pct: -1.0,
        impact_side: ImpactSide::None,
        min_distance_m: f64::INFINITY,
        first_detection_s: -1.0,
        trigger_s: -1.0,
        ttc_trigger_s: -1.0,
        maneuver: Maneuver::None,
        lane_exceedance_m: 0.0,
    };
    let mut track: Option<Track> = None;
    // VRU acceleration estimated from successive measurements (AEB+S prediction)
    let mut vru_accel = Vec2::default();
    let mut accel_ref: Option<Track> = None;
    let v_cap = match case.road_user {
        RoadUser::Pedestrian => cfg.aes.ped_speed_cap_kph,
        RoadUser::Cyclist => cfg.aes.cyc_speed_cap_kph,
    } / 3.6;
    let mut brake: Option<(f64, f64, f64)> = None; // (start, jerk, decel)
    let (mut a, mut b) = (Polygon::default(), Polygon::default());
    let mut min_gap = MinGap::new(&vru_poly);
    let mut k = 0usize;
    loop {
        let t = k as f64 * dt;
        let pose = vehicle.pose();
        let vp = Pose2::new(pose.x, pose.y, pose.psi);
        hist.push((vp, pose.v));
        let vs = vru.state(t);
        if let Some(tr) = trace.as_deref_mut() {
            tr.push(TraceSample { t, vut: vp, vut_v: pose.v, vru: vs });
        }
        veh_poly.transform_into(&vp, &mut a);
        vru_poly.transform_into(&vru_pose(&vs), &mut b);
        let gap_bound = vp.pos.minus(Vec2::new(vs.x, vs.y)).norm() - r_veh - r_vru;
        if gap_bound <= 0.0 && a.overlaps(&b) {
            let (tc, vpc, vc) = if k == 0 {
                (t, vp, pose.v)
            } else {
                refine(&veh_poly, &vru_poly, &vru, hist[k - 1], (vp, pose.v), t - dt, dt)
            };
            let vsc = vru.state(tc);
            let local = vpc.to_local(Vec2::new(vsc.x, vsc.y));
            let (vx, vy) = vsc.velocity();
            let rel = Vec2::new(vc * vpc.heading.cos() - vx, vc * vpc.heading.sin() - vy).norm();
            out.collision = true;
            out.t_coll_s = tc;
            out.speed_kph = vc * 3.6;
            out.rel_speed_kph = rel * 3.6;
            out.impact_point_pct = bumper_pct(local.y, case.vut_footprint.width_m);
            out.impact_side = classify_side(local, veh_half);
            out.min_distance_m = 0.0;
            break;
        }
        // no overlap here: either the bounds are apart or the test above failed
        min_gap.record(&a, vp, vs, gap_bound);
        if let Some(l) = case.lane {
            let (_, _, y0, y1) = a.bounds();
            out.lane_exceedance_m = out.lane_exceedance_m.max(y1 - l.y_left).max(l.y_right - y0);
        }
        if t >= case.t_end_s - 1e-9 || (brake.is_some_and(|b| t > b.0) && pose.v <= 1e-3) {
            break;
        }
        // the VRU is behind the VuT's rear: no further contact is possible (the VuT only
        // drives forward and the VRU is slower)
        if vp.to_local(Vec2::new(vs.x, vs.y)).x < -(veh_half.0 + r_vru + 0.5) && pose.v > vs.v {
            break;
        }

        // perception
        if system != SystemKind::None && !is_warning {
            let mut newest: Option<Track> = None;
            let offer = |tr: Track, newest: &mut Option<Track>| {
                if newest.is_none_or(|n| tr.t_meas > n.t_meas) {
                    *newest = Some(tr);
                }
            };
            let mut fused: Option<Track> = None;
            let mut all_see = !sens.is_empty();
            for s in &sens {
                if k < s.lat_steps {
                    all_see = false;
                    continue;
                }
                let j = k - s.lat_steps;
                let tj = j as f64 * dt;
                let vj = vru.state(tj);
                let fov = Fov::mounted(&hist[j].0, s.mount, s.yaw, s.range, s.fov);
                vru_poly.transform_into(&vru_pose(&vj), &mut b);
                let obs: &[Polygon] = if s.occluded { &case.obstructions } else { &[] };
                if fov.sees(&b, obs) {
                    let (vx, vy) = vj.velocity();
                    let m = Track {
                        t_meas: tj,
                        pos: Vec2::new(vj.x, vj.y),
                        vel: Vec2::new(vx, vy),
                        heading: vj.heading,
                    };
                    match variant.fusion {
                        Fusion::Any => offer(m, &mut newest),
                        Fusion::All => {
                            if fused.is_none_or(|f| m.t_meas < f.t_meas) {
                                fused = Some(m);
                            }
                        }
                    }
                } else {
                    all_see = false;
                }
            }
            if variant.fusion == Fusion::All && all_see {
                if let Some(m) = fused {
                    offer(m, &mut newest);
                }
            }
            let observe = |ts: f64| {
                let s = vru.state(ts);
                let (vx, vy) = s.velocity();
                Track { t_meas: ts, pos: Vec2::new(s.x, s.y), vel: Vec2::new(vx, vy), heading: s.heading }
            };
            if let Some(st) = v2x.as_mut() {
                let range = cfg.v2x.range_m;
                if let Some(m) = st.poll(t, &mut rng, |ts| {
                    let o = observe(ts);
                    (o.pos.minus(vp.pos).norm() <= range).then_some(o)
                }) {
                    offer(m, &mut newest);
                }
            }
            if let Some(st) = rsu.as_mut() {
                let mut poly = Polygon::default();
                if let Some(m) = st.poll(t, &mut rng, |ts| {
                    let s = vru.state(ts);
                    vru_poly.transform_into(&vru_pose(&s), &mut poly);
                    rsu_fov.sees(&poly, &case.obstructions).then(|| observe(ts))
                }) {
                    offer(m, &mut newest);
                }
            }
            if let Some(n) = newest {
                if track.is_none_or(|tr| n.t_meas > tr.t_meas) {
                    match accel_ref {
                        Some(r) if n.t_meas - r.t_meas >= 0.05 - 1e-9 => {
                            vru_accel = n.vel.minus(r.vel).scale(1.0 / (n.t_meas - r.t_meas));
                            accel_ref = Some(n);
                        }
                        None => accel_ref = Some(n),
                        _ => {}
                    }
                    track = Some(n);
                }
            }
            if track.is_some() && out.first_detection_s < 0.0 {
                out.first_detection_s = t;
            }
        }

        // decision
        if out.trigger_s < 0.0 {
            if let Some(tr) = track.filter(|_| !is_warning) {
                let p = tr.predict(t);
                // a turning VuT is predicted on its arc (constant yaw rate), else straight
                let r = if pose.yaw_rate.abs() > 0.02 {
                    ttc_turning(
                        &vp,
                        pose.v,
                        pose.yaw_rate,
                        veh_half,
                        p,
                        tr.vel,
                        tr.heading,
                        vru_half,
                        turn_horizon,
                        dt,
                    )
                } else {
                    ttc(&vp, pose.v, veh_half, p, tr.vel, tr.heading, vru_half)
                };
                let vk = r.closing_m_s * 3.6;
                if r.closing_m_s > 0.0 && r.ttc_s.is_finite() {
                    match system {
                        SystemKind::Aeb if r.ttc_s <= cfg.aeb.trigger.at(vk) => {
                            brake = Some((t, cfg.aeb.jerk_m_s3, cfg.aeb.decel_max_m_s2));
                            out.maneuver = Maneuver::Brake;
                        }
                        SystemKind::Fcw if r.ttc_s <= cfg.fcw.trigger.at(vk) => {
                            brake = Some((
                                t + cfg.fcw.reaction_s,
                                cfg.fcw.driver_jerk_m_s3,
                                cfg.fcw.driver_decel_m_s2,
                            ));
                            out.maneuver = Maneuver::DriverBrake;
                        }
                        SystemKind::AebS if r.ttc_s <= cfg.aes.trigger.at(vk) => {
                            let tr_now = Track { t_meas: t, pos: p, ..tr };
                            let (_, _, y0, y1) = a.bounds();
                            // predict each option with a copy of the vehicle model and its
                            // controllers, so the prediction is the manoeuvre as executed
                            // predict each option with a copy of the vehicle model and its
                            // controllers, so the prediction is the manoeuvre as executed
                            let pred = Predict {
                                study,
                                vehicle: &vehicle,
                                pid: &pid,
                                follower: &follower,
                                vp,
                                v: pose.v,
                                track: tr_now,
                                vru_accel,
                                v_cap,
                                veh_poly: &veh_poly,
                                vru_poly: &vru_poly,
                            };
                            let choice = if !pred.outcome(Choice::Brake, stepper).await.0 {
                                Choice::Brake
                            } else {
                                let mut best = aes::Best::default();
                                for c in aes::evasions(case.lane, (y0, y1), &cfg.aes).into_iter().flatten() {
                                    let (hit, clearance) = pred.outcome(c, stepper).await;
                                    best.offer(c, hit, clearance, &cfg.aes);
                                }
                                best.choice()
                            };
                            match choice {
                                Choice::Brake => {
                                    brake = Some((t, cfg.aeb.jerk_m_s3, cfg.aeb.decel_max_m_s2));
                                    out.maneuver = Maneuver::Brake;
                                }
                                Choice::Evade { offset, duration } => {
                                    let pts = aes::evasive_path(&vp, pose.v, offset, duration);
                                    let path =
                                        Path::new(pts).map_err(|e| VruError::case(id, "evasive path", e))?;
                                    follower =
                                        PathFollower::new(path, study.follower).map_err(VruError::Config)?;
                                    out.maneuver =
                                        if offset > 0.0 { Maneuver::EvadeLeft } else { Maneuver::EvadeRight };
                                }
                            }
                        }
                        _ => {}
                    }
                    if out.maneuver != Maneuver::None {
                        out.trigger_s = t;
                        out.ttc_trigger_s = r.ttc_s;
                    }
                }
            }
            if is_warning && connected && case.road_user == RoadUser::Cyclist && k >= warn_lat_steps {
                // the cyclist's device sees the VuT's state one V2X latency ago
                let j = k - warn_lat_steps;
                let (vpj, vj) = hist[j];
                let sj = vru.state(j as f64 * dt);
                let (vx, vy) = sj.velocity();
                let r =
                    ttc(&vpj, vj, veh_half, Vec2::new(sj.x, sj.y), Vec2::new(vx, vy), sj.heading, vru_half);
                if r.ttc_s.is_finite() && r.ttc_s <= cfg.cyclist_warning.ttc_warn_s {
                    vru.brake_from(t + cfg.cyclist_warning.reaction_s, cfg.cyclist_warning.decel_m_s2);
                    out.maneuver = Maneuver::VruBrake;
                    out.trigger_s = t;
                    out.ttc_trigger_s = r.ttc_s;
                    out.first_detection_s = t;
                }
            }
        }

        // actuation
        let accel = match brake {
            Some((tb, j, amax)) if t >= tb - 1e-12 => -decel_demand(t - tb + 0.5 * dt, j, amax),
            _ => pid.update(case.vut_speed.at(t), pose.v, dt),
        };
        let steer = follower.steer(&pose);
        let demand = Demand { accel_m_s2: accel, steer_angle_rad: steer };
        let sub = cfg.vehicle_substeps;
        for _ in 0..sub {
            stepper.step(&mut vehicle, &demand, dt / sub as f64).await;
        }
        k += 1;
    }
    if !out.collision {
        out.min_distance_m = min_gap.resolve(|vut, vru_s| {
            veh_poly.transform_into(vut, &mut a);
            vru_poly.transform_into(&vru_pose(vru_s), &mut b);
            a.distance_disjoint(&b)
        });
        if !out.min_distance_m.is_finite() {
            out.min_distance_m = -1.0;
        }
    }
    Ok(out)
}

/// First contact between `t0` (no contact) and `t0 + dt` (contact) by bisection.
fn refine(
    veh_poly: &Polygon,
    vru_poly: &Polygon,
    vru: &crate::vru_motion::VruTrajectory,
    p0: (Pose2, f64),
    p1: (Pose2, f64),
    t0: f64,
    dt: f64,
) -> (f64, Pose2, f64) {
    let (mut lo, mut hi) = (0.0, 1.0);
    let (mut a, mut b) = (Polygon::default(), Polygon::default());
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        veh_poly.transform_into(&p0.0.lerp(&p1.0, mid), &mut a);
        vru_poly.transform_into(&vru_pose(&vru.state(t0 + mid * dt)), &mut b);
        if a.overlaps(&b) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    (t0 + hi * dt, p0.0.lerp(&p1.0, hi), p0.1 + (p1.1 - p0.1) * hi)
}
