//! End-to-end checks of the VRU pipeline: scenario geometry, AEB profile and trigger,
//! occlusion, determinism.

use vru_pipeline::batch;
use vru_pipeline::collision::ImpactSide;
use vru_pipeline::config::{default_config_text, StudyConfig};
use vru_pipeline::sensor::detection::PerceptionModel;
use vru_pipeline::sim::{Arm, Maneuver, Study, TraceSample};
use vru_pipeline::systems::SystemKind;
use vru_pipeline::vehicle::control::PathMethod;
use vru_pipeline::vehicle::{PointMassParams, VehicleModel};

fn demo(d: u8) -> StudyConfig {
    StudyConfig::from_toml(default_config_text(d).unwrap(), "demo").unwrap()
}

fn no_system(mut c: StudyConfig) -> StudyConfig {
    c.baseline.system = SystemKind::None;
    c.baseline.sensors.clear();
    c.treatment = c.baseline.clone();
    c
}

fn check_intended(cfg: StudyConfig) -> usize {
    check_intended_within(cfg, 0.05, false)
}

/// Runs every case and checks those with an intended collision: contact within 1 ms of
/// the intended time, within 2 cm of the intended bumper point, the VuT's speed within
/// `speed_tol_kph` of its initial speed (and on the front when `front`). Returns the
/// number of cases checked.
fn check_intended_within(cfg: StudyConfig, speed_tol_kph: f64, front: bool) -> usize {
    let study = Study::new(cfg).unwrap();
    let cases = batch::build_cases(&study, &[]).unwrap();
    let mut checked = 0;
    for (i, c) in cases.iter().enumerate() {
        let o = study.run(c, i, false, None).unwrap();
        let Some(int) = c.intended else { continue };
        checked += 1;
        assert!(o.collision, "{}: no collision", c.id);
        assert!((o.t_coll_s - int.t_coll_s).abs() < 1e-3, "{}: t {} vs {}", c.id, o.t_coll_s, int.t_coll_s);
        // 2 cm on the bumper
        let tol = 2.0 / (c.vut_footprint.width_m * 100.0) * 100.0;
        assert!(
            (o.impact_point_pct - int.impact_point_pct).abs() < tol,
            "{}: impact {} vs {}",
            c.id,
            o.impact_point_pct,
            int.impact_point_pct
        );
        assert!((o.speed_kph - c.params.v_vut_kph).abs() < speed_tol_kph, "{}: speed {}", c.id, o.speed_kph);
        if front {
            assert_eq!(o.impact_side, ImpactSide::Front, "{}", c.id);
        }
    }
    checked
}

#[test]
fn crossing_cases_collide_at_intended_point_and_time_single_track() {
    let n = check_intended(no_system(demo(3)));
    assert!(n > 200, "{n}");
}

#[test]
fn crossing_cases_collide_at_intended_point_and_time_point_mass() {
    let mut c = no_system(demo(3));
    c.vehicle_model = VehicleModel::PointMass(PointMassParams::default());
    c.dt_s = 0.02;
    assert!(check_intended(c) > 200);
}

/// The turning use-cases (P/B-TurnL-SD) of a demo configuration, all grid points with
/// their weather and connectivity copies, with no system.
fn turning(d: u8) -> StudyConfig {
    let mut c = no_system(demo(d));
    c.use_cases.retain(|g| g.use_case.ends_with("TurnL-SD"));
    c
}

fn case_count(cfg: &StudyConfig) -> usize {
    batch::build_cases(&Study::new(cfg.clone()).unwrap(), &[]).unwrap().len()
}

#[test]
fn turning_cases_collide_at_intended_point_and_time_point_mass() {
    // Demos 2 and 4 drive the point mass: every generated turning case is checked
    // (Demo 2: its 8 weather conditions, the rainy ones synchronised on their wet road;
    // Demo 4: connected or not)
    for (d, n_cases) in [(2, 2 * 27 * 8), (4, 2 * 27 * 2)] {
        let c = turning(d);
        assert!(matches!(c.vehicle_model, VehicleModel::PointMass(_)));
        assert_eq!(case_count(&c), n_cases);
        assert_eq!(check_intended_within(c, 0.05, true), n_cases, "demo {d}");
    }
    // another step and path follower: the synchronisation uses the study's own
    let mut c = turning(4);
    c.dt_s = 0.02;
    c.path_follower = PathMethod::PurePursuit;
    assert_eq!(check_intended_within(c, 0.05, true), 108);
}

#[test]
fn turning_cases_collide_at_intended_point_and_time_single_track() {
    // the Demo 2/4 turning grids driven by the Demo 3 vehicle (STD, parameter set 2,
    // Stanley); the STD car is up to 0.13 km/h slower after the 30 km/h turn (cornering
    // losses the speed PID's small integral gain recovers slowly), hence 0.2 km/h
    let mut c = turning(4);
    let d3 = demo(3);
    c.vehicle_model = d3.vehicle_model;
    c.path_follower = d3.path_follower;
    c.vehicle_substeps = d3.vehicle_substeps;
    assert_eq!(check_intended_within(c, 0.2, true), 108);
}

fn single_case(uc: &str, v_vut: f64, v_vru: f64, p_vru: f64) -> StudyConfig {
    let mut c = demo(4);
    c.connected = vec![false];
    let mut g = c.use_cases[0].clone();
    g.use_case = uc.into();
    c.use_cases = vec![g];
    let g = &mut c.use_cases[0];
    use vru_pipeline::scenario::grid::Values;
    g.v_vut_kph = Values::List(vec![v_vut]);
    g.v_vru_kph = Values::List(vec![v_vru]);
    g.p_vru_lat = Values::List(vec![p_vru]);
    c
}

fn trace_of(study: &Study, treatment: bool) -> (vru_pipeline::sim::Outcome, Vec<TraceSample>) {
    let cases = batch::build_cases(study, &[]).unwrap();
    assert_eq!(cases.len(), 1);
    let mut tr = Vec::new();
    let o = study.run(&cases[0], 0, treatment, Some(&mut tr)).unwrap();
    (o, tr)
}

#[test]
fn aeb_deceleration_profile_and_trigger_ttc() {
    for v_vut in [10.0, 35.0, 60.0] {
        let mut c = single_case("P-CRwoSO", v_vut, 5.0, 0.5);
        c.dt_s = 0.001;
        c.perception.model = PerceptionModel::Ideal;
        c.sensors[0].kind = vru_pipeline::weather::SensorKind::Ideal;
        c.sensors[0].latency_s = 0.0;
        c.sensors[0].fov_deg = 180.0;
        c.treatment = c.baseline.clone();
        let study = Study::new(c).unwrap();
        let (o, tr) = trace_of(&study, false);
        assert!(o.trigger_s > 0.0, "{v_vut}: no trigger");
        // trigger TTC: the first step at or below 1.0 s + 0.3 s (v - 10)/50
        let thr = 1.0 + 0.3 * ((v_vut - 10.0) / 50.0);
        assert!(
            o.ttc_trigger_s <= thr + 1e-12 && o.ttc_trigger_s > thr - 0.003,
            "{v_vut}: {} vs {thr}",
            o.ttc_trigger_s
        );
        // deceleration: ramp at 24.5 m/s^3, plateau 9 m/s^2
        let dt = 0.001;
        let k0 = (o.trigger_s / dt).round() as usize;
        let decel = |k: usize| (tr[k - 1].vut_v - tr[k + 1].vut_v) / (2.0 * dt);
        for (tau, expect) in [(0.1, 2.45), (0.2, 4.9), (0.3, 7.35), (0.5, 9.0)] {
            let k = k0 + (tau / dt) as usize;
            if k + 1 >= tr.len() || tr[k + 1].vut_v <= 0.0 {
                continue;
            }
            assert!((decel(k) - expect).abs() < 0.05, "{v_vut} km/h, tau {tau}: {} vs {expect}", decel(k));
        }
    }
}

#[test]
fn occlusion_delays_first_detection_by_line_of_sight_geometry() {
    let mut c = single_case("P-CRwSO", 40.0, 5.0, 0.5);
    c.dt_s = 0.001;
    c.perception.model = PerceptionModel::Ideal;
    c.sensors[0].kind = vru_pipeline::weather::SensorKind::Ideal;
    c.sensors[0].latency_s = 0.0;
    c.sensors[0].fov_deg = 179.0;
    c.treatment = c.baseline.clone();
    let study = Study::new(c).unwrap();
    let cases = batch::build_cases(&study, &[]).unwrap();
    let case = &cases[0];
    let o = study.run(case, 0, false, None).unwrap();
    // independent: the VRU outline point with the largest x and y, (x_VRU + w/2, y + l/2),
    // becomes visible when it rises above the line from the sensor
    // through the obstruction's corner nearest to the VuT's path (x = -D_x, y = inner edge)
    let (_, cx, _, cy) = case.obstructions[0].bounds();
    let v = 40.0 / 3.6;
    let s0 = case.vut_start;
    let f = |t: f64| {
        let (sx, sy) = (s0.pos.x + v * t + 2.3, s0.pos.y);
        let p = case.vru.state(t);
        let (px, py) = (p.x + 0.3, p.y + 0.17);
        py - (cy + (px - cx) * (cy - sy) / (cx - sx))
    };
    // (until the sensor is 1 m before the corner, where the construction stays valid)
    let (mut lo, mut hi) = (0.0, (cx - 1.0 - s0.pos.x - 2.3) / v);
    assert!(f(lo) < 0.0 && f(hi) > 0.0);
    for _ in 0..60 {
        let m = 0.5 * (lo + hi);
        if f(m) > 0.0 {
            hi = m
        } else {
            lo = m
        }
    }
    assert!((o.first_detection_s - hi).abs() <= 0.001 + 1e-9, "{} vs {hi}", o.first_detection_s);
    // without the obstruction the pedestrian is in view from the start
    let study2 = Study::new({
        let mut c3 = single_case("P-CRwoSO", 40.0, 5.0, 0.5);
        c3.dt_s = 0.001;
        c3.perception.model = PerceptionModel::Ideal;
        c3.sensors[0].kind = vru_pipeline::weather::SensorKind::Ideal;
        c3.sensors[0].latency_s = 0.0;
        c3.sensors[0].fov_deg = 179.0;
        c3
    })
    .unwrap();
    let (o3, _) = trace_of(&study2, false);
    assert_eq!(o3.first_detection_s, 0.0);
    assert!(o.first_detection_s > 1.0);
}

#[test]
fn results_do_not_depend_on_thread_count() {
    let study = Study::new(demo(4)).unwrap();
    let cases = batch::build_cases(&study, &[]).unwrap();
    let run = |n: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(n).build().unwrap();
        let r = pool.install(|| batch::run(&study, &cases, &|_, _| {})).unwrap();
        let mut buf = Vec::new();
        vru_pipeline::results::write_cases_csv(&mut buf, &r).unwrap();
        buf
    };
    let a = run(1);
    assert_eq!(a, run(3));
    let text = String::from_utf8(a).unwrap();
    assert!(text.starts_with(&vru_pipeline::results::REQUIRED_COLUMNS.join(",")));
}

#[test]
fn lockstep_batches_equal_separate_runs() {
    // Demo 3 (STD model, AEB+S with its predictions): the batch runner integrates the
    // runs of each task in lockstep slots; every outcome must equal that of its run alone
    let study = Study::new(demo(3)).unwrap();
    assert!(study.batches_steps());
    let all = batch::build_cases(&study, &[]).unwrap();
    let cases: Vec<_> = all.iter().step_by(19).cloned().collect();
    let res = batch::run(&study, &cases, &|_, _| {}).unwrap();
    assert_eq!(res.len(), cases.len());
    let (mut triggered, mut collided) = (0, 0);
    for (i, (c, r)) in cases.iter().zip(&res).enumerate() {
        assert_eq!(r.case_id, c.id);
        // (Debug text: equal bit for bit, NaN for no collision time included)
        let alone = |a: Arm| format!("{:?}", study.run_arm(c, i, a, None).unwrap());
        assert_eq!(format!("{:?}", r.baseline), alone(Arm::Baseline), "{} baseline", c.id);
        assert_eq!(format!("{:?}", r.treatment), alone(Arm::Treatment), "{} treatment", c.id);
        assert_eq!(format!("{:?}", r.comparison.unwrap()), alone(Arm::Comparison), "{} comparison", c.id);
        triggered += (r.treatment.maneuver != Maneuver::None) as usize;
        collided += r.treatment.collision as usize;
    }
    // the sample holds triggers (the braking prediction ran) and treatment collisions (so
    // braking was predicted to collide, and the evasions were predicted too)
    assert!(triggered > 0 && collided > 0, "{triggered} {collided}");
}

#[test]
fn aeb_s_evades_a_standing_pedestrian_inside_the_lane() {
    use vru_pipeline::scenario::grid::Values;
    use vru_pipeline::vehicle::control::Path;
    use vru_pipeline::vru_motion::{SpeedProfile, VruTrajectory};
    for model in [VehicleModel::single_track(2), VehicleModel::PointMass(PointMassParams::default())] {
        let mut c = demo(3);
        c.vehicle_model = model;
        // an ideal short-range sensor: the pedestrian is seen too late for braking alone
        c.perception.model = PerceptionModel::Ideal;
        c.sensors[0].kind = vru_pipeline::weather::SensorKind::Ideal;
        c.sensors[0].latency_s = 0.0;
        c.sensors[0].range_m = 9.0;
        c.vehicle = vru_pipeline::footprint::Footprint::car_table9();
        c.pedestrian = vru_pipeline::footprint::Footprint::pedestrian_table9();
        let mut g = c.use_cases[0].clone();
        g.p_vut_lat = Values::List(vec![0.5]);
        g.v_vut_kph = Values::List(vec![50.0]);
        g.v_vru_kph = Values::List(vec![5.0]);
        g.p_vru_lat = Values::List(vec![0.5]);
        g.lane_width_m = Values::List(vec![3.75]);
        c.use_cases = vec![g];
        let study = Study::new(c.clone()).unwrap();
        let mut case = batch::build_cases(&study, &[]).unwrap().remove(0);
        // a pedestrian standing 0.22 m inside the VuT's right corner
        let path = Path::new(vec![[0.3, -1.08], [0.3, 10.0]]).unwrap();
        case.vru = VruTrajectory::new(path, SpeedProfile::Constant { s0: 0.0, v: 0.0 });
        let o = study.run(&case, 0, true, None).unwrap();
        assert_eq!(o.maneuver, vru_pipeline::sim::Maneuver::EvadeLeft, "{o:?}");
        assert!(!o.collision, "{o:?}");
        assert!(o.lane_exceedance_m <= 0.0, "{o:?}");
        assert!(o.min_distance_m > 0.0);
        // plain AEB on the same case cannot stop in time
        let mut c2 = c;
        c2.treatment.system = SystemKind::Aeb;
        let o2 = Study::new(c2).unwrap().run(&case, 0, true, None).unwrap();
        assert!(o2.collision && o2.maneuver == vru_pipeline::sim::Maneuver::Brake, "{o2:?}");
    }
}

#[test]
fn euro_ncap_targets_selectable_by_name() {
    let text = format!("pedestrian = \"epta\"\ncyclist = \"ebt\"\n{}", default_config_text(4).unwrap());
    let study = Study::new(StudyConfig::from_toml(&text, "demo4+targets").unwrap()).unwrap();
    let cases = batch::build_cases(&study, &[]).unwrap();
    let (mut n_ped, mut n_cyc) = (0, 0);
    for c in &cases {
        let fp = &c.vru_footprint;
        match c.road_user {
            vru_pipeline::scenario::RoadUser::Pedestrian => {
                assert_eq!(*fp, vru_pipeline::footprint::Footprint::euro_ncap_epta());
                n_ped += 1;
            }
            vru_pipeline::scenario::RoadUser::Cyclist => {
                assert_eq!(*fp, vru_pipeline::footprint::Footprint::euro_ncap_ebt());
                n_cyc += 1;
            }
        }
    }
    assert!(n_ped > 0 && n_cyc > 0);
    // the no-system crossing cases (Demo 3 grid) still collide at the intended point and
    // time with the narrower EPTa and the longer EBT outlines
    // (Demo 3 names them in its default)
    let mut d3 = StudyConfig::from_toml(default_config_text(3).unwrap(), "d3").unwrap();
    d3.vehicle_model = VehicleModel::PointMass(PointMassParams::default());
    assert_eq!(d3.pedestrian, vru_pipeline::footprint::Footprint::euro_ncap_epta());
    assert!(check_intended(no_system(d3)) > 200);
    let e = StudyConfig::from_toml("pedestrian = \"ept\"\n", "bad.toml").unwrap_err().to_string();
    assert!(e.contains("unknown footprint 'ept'"), "{e}");
}

#[test]
fn bad_light_and_friction_inputs_name_the_field() {
    // a light condition that does not exist: the message lists the four names
    let text = format!("light = [\"dusk\"]\n{}", default_config_text(2).unwrap());
    let e = StudyConfig::from_toml(&text, "bad.toml").unwrap_err().to_string();
    assert!(e.contains("bad.toml") && e.contains("light condition 'dusk' does not exist"), "{e}");
    assert!(e.contains("daylight, twilight, darkness_lit, darkness_unlit"), "{e}");
    // a friction law with a negative value
    let text = format!(
        "{}\n[road]\nfriction = {{ film_mm = [0.0, 1.0], mu = [1.0, -0.2] }}\n",
        default_config_text(2).unwrap()
    );
    let e = StudyConfig::from_toml(&text, "bad.toml").unwrap_err().to_string();
    assert!(e.contains("bad.toml") && e.contains("road.friction.mu[1] = -0.2"), "{e}");
}
