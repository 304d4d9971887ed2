//! Unit tests of the vehicle models: physical trends, limits, configuration.

use super::*;

fn run(veh: &mut Vehicle, d: Demand, dt: f64, t: f64) {
    let n = (t / dt).round() as usize;
    for _ in 0..n {
        veh.step(&d, dt);
    }
}

#[test]
fn config_parses_from_toml() {
    let m: VehicleModel = toml::from_str("kind = \"single_track\"\nparams = 3\n").unwrap();
    assert_eq!(m, VehicleModel::single_track(3));
    let m: VehicleModel = toml::from_str("kind = \"single_track\"\n").unwrap();
    assert_eq!(m, VehicleModel::single_track(2));
    let m: VehicleModel = toml::from_str("kind = \"point_mass\"\nmu = 0.5\n").unwrap();
    match m {
        VehicleModel::PointMass(p) => {
            assert_eq!(p.mu, 0.5);
            assert_eq!(p.wheelbase_m, PointMassParams::default().wheelbase_m);
        }
        _ => panic!("expected point mass"),
    }
    let m: VehicleModel =
        toml::from_str("kind = \"single_track\"\nparams = 1\n[overrides]\nm = 1500.0\n").unwrap();
    let VehicleModel::SingleTrack(c) = &m else { panic!() };
    assert_eq!(c.resolve().unwrap().m, 1500.0);
    assert!(toml::from_str::<VehicleModel>("kind = \"single_track\"\nparms = 3\n").is_err());
    assert!(toml::from_str::<VehicleModel>("kind = \"bicycle\"\n").is_err());
    let e = Vehicle::new(&VehicleModel::single_track(7), 0.0, 0.0, 0.0, 10.0).unwrap_err();
    assert_eq!(e, VehicleError::UnknownParamSet(7));
    let bad = VehicleModel::SingleTrack(SingleTrackConfig {
        overrides: StdOverrides { m: Some(-1.0), ..Default::default() },
        ..Default::default()
    });
    assert!(
        matches!(Vehicle::new(&bad, 0.0, 0.0, 0.0, 10.0), Err(VehicleError::BadParam(m)) if m.contains("'m'"))
    );
    assert!(Vehicle::new(&VehicleModel::default(), 0.0, 0.0, 0.0, -1.0).is_err());
    assert!(Vehicle::new(&VehicleModel::default(), f64::NAN, 0.0, 0.0, 1.0).is_err());
}

#[test]
fn std_straight_running_keeps_speed_and_track() {
    for id in 1..=3 {
        let mut v = Vehicle::new(&VehicleModel::single_track(id), 0.0, 0.0, 0.0, 50.0 / 3.6).unwrap();
        run(&mut v, Demand::default(), 0.01, 2.0);
        let p = v.pose();
        // rolling resistance-free tyres: speed and heading stay within small drifts
        assert!((p.v - 50.0 / 3.6).abs() < 0.01, "set {id}: v = {}", p.v);
        assert!(p.y.abs() < 0.05 && p.psi.abs() < 0.01, "set {id}: {p:?}");
        assert!((p.x - 2.0 * 50.0 / 3.6).abs() < 0.02);
    }
}

#[test]
fn std_braking_reaches_demand_and_stops_without_reversing() {
    for id in 1..=3 {
        let p = StdParams::commonroad(id).unwrap();
        // the torque m R_w a also spins down the two wheels: the car decelerates at
        // a m / (m + 2 I_w / R_w^2)
        let eff = p.m / (p.m + 2.0 * p.i_y_w / (p.r_w * p.r_w));
        let mut v = Vehicle::new(&VehicleModel::single_track(id), 0.0, 0.0, 0.0, 50.0 / 3.6).unwrap();
        let d = Demand { accel_m_s2: -4.0, steer_angle_rad: 0.0 };
        run(&mut v, d, 0.01, 1.0);
        assert!((v.pose().ax + 4.0 * eff).abs() < 0.01, "set {id}: ax = {}", v.pose().ax);
        run(&mut v, d, 0.01, 5.0);
        let pose = v.pose();
        assert_eq!(pose.v, 0.0, "set {id}");
        let x_stop = pose.x;
        let s = (50.0f64 / 3.6).powi(2) / (2.0 * 4.0 * eff);
        assert!((x_stop - s).abs() < 0.01 * s, "set {id}: stopped after {x_stop} m, expected about {s}");
        run(&mut v, d, 0.01, 1.0);
        assert_eq!(v.pose().x, x_stop);
        assert!(v.std_state().unwrap().iter().all(|c| c.is_finite()));
        // and it drives off again
        run(&mut v, Demand { accel_m_s2: 1.0, steer_angle_rad: 0.0 }, 0.01, 2.0);
        assert!((v.pose().v - 2.0 * eff).abs() < 0.02, "set {id}: v = {}", v.pose().v);
    }
}

#[test]
fn std_braking_is_friction_limited() {
    // a demand above the limit: the model clamps to a_max = 11.5, the tyres give less
    let mut v = Vehicle::new(&VehicleModel::single_track(2), 0.0, 0.0, 0.0, 20.0).unwrap();
    let v0 = v.pose().v;
    run(&mut v, Demand { accel_m_s2: -30.0, steer_angle_rad: 0.0 }, 0.01, 0.8);
    let mean = (v0 - v.pose().v) / 0.8;
    assert!(mean > 6.0 && mean < 11.5, "mean deceleration {mean}");
}

#[test]
fn std_steering_left_turns_left_and_matches_linear_bicycle_at_low_lateral_accel() {
    let id = 2;
    let p = StdParams::commonroad(id).unwrap();
    let delta = 0.01;
    let speed = 15.0;
    let mut v = Vehicle::new(&VehicleModel::single_track(id), 0.0, 0.0, 0.0, speed).unwrap();
    run(&mut v, Demand { accel_m_s2: 0.0, steer_angle_rad: delta }, 0.01, 4.0);
    let pose = v.pose();
    assert!(pose.yaw_rate > 0.0 && pose.y > 0.0);
    assert!((pose.delta - delta).abs() < 1e-15);
    // linear single-track steady state (Rajamani 2012, eq. 3.16-3.18): r = v delta / (L + K v^2),
    // K = m (b C_r - a C_f) / (L C_f C_r); cornering stiffness per axle from the tyres,
    // C = -p_ky1 F_z (the CommonRoad sign), evaluated at zero acceleration.
    let l = p.wheelbase();
    let fzf = p.m * 9.81 * p.b / l;
    let fzr = p.m * 9.81 * p.a / l;
    let (cf, cr) = (-p.tire.p_ky1 * fzf, -p.tire.p_ky1 * fzr);
    let k = p.m * (p.b * cr - p.a * cf) / (l * cf * cr);
    let r_lin = speed * delta / (l + k * speed * speed);
    let v_now = pose.v;
    let r_lin_now = v_now * delta / (l + k * v_now * v_now);
    assert!((pose.yaw_rate - r_lin_now).abs() < 0.03 * r_lin, "r = {}, linear {r_lin_now}", pose.yaw_rate);
}

#[test]
fn steering_actuator_is_rate_limited() {
    let mut v = Vehicle::new(&VehicleModel::single_track(1), 0.0, 0.0, 0.0, 10.0).unwrap();
    v.step(&Demand { accel_m_s2: 0.0, steer_angle_rad: 0.2 }, 0.1);
    // 0.4 rad/s limit of the parameter set
    assert!((v.pose().delta - 0.04).abs() < 1e-12, "{}", v.pose().delta);
    run(&mut v, Demand { accel_m_s2: 0.0, steer_angle_rad: 0.2 }, 0.1, 1.0);
    assert!((v.pose().delta - 0.2).abs() < 1e-12);
    // angle limit 0.91 rad of set 1
    run(&mut v, Demand { accel_m_s2: 0.0, steer_angle_rad: 2.0 }, 0.1, 5.0);
    assert!(v.pose().delta <= 0.91 + 0.04 + 1e-12);
}

#[test]
fn non_finite_inputs_do_not_corrupt_the_state() {
    let mut v = Vehicle::new(&VehicleModel::single_track(2), 0.0, 0.0, 0.0, 10.0).unwrap();
    v.step(&Demand { accel_m_s2: f64::NAN, steer_angle_rad: f64::INFINITY }, 0.01);
    v.step(&Demand::default(), f64::NAN);
    v.step(&Demand::default(), -1.0);
    assert!(v.std_state().unwrap().iter().all(|c| c.is_finite()));
    assert!((v.time_s() - 0.01).abs() < 1e-15);
}

#[test]
fn point_mass_braking_distance_and_turn_radius() {
    let pm = PointMassParams::default();
    let mut v = Vehicle::new(&VehicleModel::PointMass(pm), 0.0, 0.0, 0.0, 20.0).unwrap();
    run(&mut v, Demand { accel_m_s2: -8.0, steer_angle_rad: 0.0 }, 0.01, 4.0);
    let p = v.pose();
    assert_eq!(p.v, 0.0);
    // v^2 / (2 a) = 25 m; RK4 is exact for constant deceleration, the last step overshoots
    // into v < 0 by at most one step
    assert!((p.x - 25.0).abs() < 20.0 * 0.01, "x = {}", p.x);
    // beyond the friction circle the demand is scaled down
    let mut v = Vehicle::new(&VehicleModel::PointMass(pm), 0.0, 0.0, 0.0, 20.0).unwrap();
    run(&mut v, Demand { accel_m_s2: -30.0, steer_angle_rad: 0.0 }, 0.01, 0.5);
    let a_lim = pm.a_brake_max_m_s2.min(pm.mu * 9.81);
    assert!((v.pose().v - (20.0 - 0.5 * a_lim)).abs() < 1e-9, "{}", v.pose().v);
    // turn: radius L / tan(delta) at low lateral acceleration
    let delta = 0.1;
    let mut v = Vehicle::new(&VehicleModel::PointMass(pm), 0.0, 0.0, 0.0, 5.0).unwrap();
    run(&mut v, Demand { accel_m_s2: 0.0, steer_angle_rad: delta }, 0.01, 0.5);
    let r_expected = pm.wheelbase_m / delta.tan();
    let yr = v.pose().yaw_rate;
    assert!((5.0 / yr - r_expected).abs() < 1e-9 * r_expected);
    // friction circle: at 25 m/s the same wheel angle would need v^2 tan(d)/L > mu g
    let (ax, ay, scale) = point_mass::accelerations(25.0, delta, -5.0, &pm);
    assert!(scale < 1.0 && (ax.hypot(ay) - pm.mu * 9.81).abs() < 1e-9);
}

#[test]
fn constraint_functions_match_commonroad_rules() {
    let p = StdParams::commonroad(1).unwrap();
    assert_eq!(std_model::steering_constraint(0.91, 0.1, &p.steering), 0.0);
    assert_eq!(std_model::steering_constraint(0.91, -0.1, &p.steering), -0.1);
    assert_eq!(std_model::steering_constraint(0.0, 1.0, &p.steering), 0.4);
    assert_eq!(std_model::steering_constraint(0.0, -1.0, &p.steering), -0.4);
    let l = &p.longitudinal;
    assert_eq!(std_model::acceleration_constraint(10.0, -20.0, l), -11.5);
    assert_eq!(std_model::acceleration_constraint(10.0, 20.0, l), 11.5 * 4.755 / 10.0);
    assert_eq!(std_model::acceleration_constraint(2.0, 20.0, l), 11.5);
    assert_eq!(std_model::acceleration_constraint(45.8, 1.0, l), 0.0);
    assert_eq!(std_model::acceleration_constraint(-13.9, -1.0, l), 0.0);
}

#[test]
fn stable_step_shrinks_towards_standstill() {
    let p = StdParams::commonroad(2).unwrap();
    let x = |v: f64| std_model::initial_state([0.0, 0.0, 0.0, v, 0.0, 0.0, 0.0], &p);
    let h14 = std_model::stable_step(&x(14.0), &p);
    let h1 = std_model::stable_step(&x(1.0), &p);
    assert!(h14 > 1e-3 && h14 < 3e-3, "{h14}");
    assert!(h1 < h14 / 10.0);
    assert!(std_model::stable_step(&x(0.0), &p) > h1 / 5.0);
}

#[test]
fn substepping_converges_with_the_outer_step() {
    // braking in a turn into standstill: 10 ms outer steps (stability substeps inside)
    // against 1 ms outer steps; the steering ramp is rate-limited in both
    for id in 1..=3 {
        let d = Demand { accel_m_s2: -3.0, steer_angle_rad: 0.05 };
        let mut coarse = Vehicle::new(&VehicleModel::single_track(id), 0.0, 0.0, 0.0, 15.0).unwrap();
        let mut fine = coarse.clone();
        for _ in 0..600 {
            coarse.step(&d, 0.01);
            for _ in 0..10 {
                fine.step(&d, 0.001);
            }
            let (a, b) = (coarse.pose(), fine.pose());
            assert!((a.x - b.x).hypot(a.y - b.y) < 2e-3, "set {id} t = {}: {a:?} vs {b:?}", coarse.time_s());
            assert!((a.v - b.v).abs() < 1e-3 && (a.psi - b.psi).abs() < 1e-3);
        }
        assert_eq!(coarse.pose().v, 0.0);
    }
}

#[test]
fn low_friction_road_scales_the_braking_limit() {
    // full braking demand; the tyres' peak friction decides
    let mean_decel = |mu_scale: f64| {
        let m = VehicleModel::SingleTrack(SingleTrackConfig { params: 2, mu_scale, ..Default::default() });
        let mut v = Vehicle::new(&m, 0.0, 0.0, 0.0, 20.0).unwrap();
        run(&mut v, Demand { accel_m_s2: -30.0, steer_angle_rad: 0.0 }, 0.01, 1.0);
        20.0 - v.pose().v
    };
    let (dry, wet) = (mean_decel(1.0), mean_decel(0.5));
    assert!(wet < 0.65 * dry && wet > 0.35 * dry, "dry {dry}, wet {wet} m/s^2");
    // a moderate demand is still met on the wet road
    let m = VehicleModel::SingleTrack(SingleTrackConfig { mu_scale: 0.5, ..Default::default() });
    let mut v = Vehicle::new(&m, 0.0, 0.0, 0.0, 20.0).unwrap();
    run(&mut v, Demand { accel_m_s2: -2.0, steer_angle_rad: 0.0 }, 0.01, 1.0);
    assert!((v.pose().ax + 2.0).abs() < 0.1, "{}", v.pose().ax);
    let bad = VehicleModel::SingleTrack(SingleTrackConfig { mu_scale: 0.0, ..Default::default() });
    assert!(
        matches!(Vehicle::new(&bad, 0.0, 0.0, 0.0, 1.0), Err(VehicleError::BadParam(m)) if m.contains("lambda_mu"))
    );
    let m: VehicleModel = toml::from_str("kind = \"single_track\"\nmu_scale = 0.6\n").unwrap();
    let VehicleModel::SingleTrack(c) = m else { panic!() };
    assert_eq!(c.resolve().unwrap().tire.lambda_mu, 0.6);
}

/// The derived wheel-spin stability limit is the real one: the eigenvalue behind
/// `stable_step_loaded` equals the largest eigenvalue of the finite-difference Jacobian of
/// `(v, omega_f, omega_r)` within 3 %, and RK4 at the returned step shrinks a small
/// wheel-speed disturbance while 20 % beyond RK4's real-axis limit it grows (steady
/// driving). Steady driving and braking, several speeds, all three parameter sets.
#[test]
fn loaded_stable_step_is_the_wheel_spin_stability_limit() {
    for set in 1..=3 {
        let p = StdParams::commonroad(set).unwrap();
        for (v, accel) in [(13.9, 0.0), (5.0, 0.0), (13.9, -6.0), (2.0, -6.0), (20.0, 1.0)] {
            let x = std_model::initial_state([0.0, 0.0, 0.0, v, 0.0, 0.0, 0.0], &p);
            let h = std_model::stable_step_loaded(&x, accel, &p);
            assert!(h > std_model::stable_step(&x, &p) * 0.99, "set {set} v {v}: {h}");
            let lambda = 2.6 / h;
            // finite-difference Jacobian of (v, omega_f, omega_r), largest eigenvalue of
            // -J by power iteration (its eigenvalues are real and >= 0)
            let idx = [3usize, 7, 8];
            let f0 = std_model::derivatives(&x, [0.0, accel], &p);
            let mut jac = [[0.0; 3]; 3];
            for (c, &j) in idx.iter().enumerate() {
                let mut y = x;
                let eps = 1e-7 * x[j].abs().max(1.0);
                y[j] += eps;
                let f = std_model::derivatives(&y, [0.0, accel], &p);
                for (r, &i) in idx.iter().enumerate() {
                    jac[r][c] = -(f[i] - f0[i]) / eps;
                }
            }
            let mut e = [0.3, 1.0, -0.7];
            let mut lam = 0.0;
            for _ in 0..200 {
                let n: [f64; 3] = std::array::from_fn(|r| (0..3).map(|c| jac[r][c] * e[c]).sum());
                let norm = n.iter().map(|a| a * a).sum::<f64>().sqrt();
                lam = norm / e.iter().map(|a| a * a).sum::<f64>().sqrt();
                e = n.map(|a| a / norm);
            }
            assert!((lam - lambda).abs() < 0.03 * lam, "set {set} v {v} a {accel}: {lambda} vs {lam}");
            // RK4 on a small disturbance along the fast mode
            let grow = |step: f64| {
                let (mut a, mut b) = (x, x);
                b[3] += 1e-7 * e[0];
                b[7] += 1e-7 * e[1];
                b[8] += 1e-7 * e[2];
                let mut worst: f64 = 0.0;
                for _ in 0..3 {
                    integrate::rk4_std(&mut a, [0.0, accel], step, &p);
                    integrate::rk4_std(&mut b, [0.0, accel], step, &p);
                    let d = ((b[7] - a[7]).powi(2) + (b[8] - a[8]).powi(2)).sqrt() / 1e-7;
                    worst = worst.max(d);
                }
                worst
            };
            let ok = grow(h);
            assert!(ok < 1.0, "set {set} v {v} a {accel}: disturbance x{ok} at the stable step");
            if accel == 0.0 {
                // (under braking the wheels leave zero slip within a few steps, where the
                // tyre is softer, so the limit is conservative there)
                let bad = grow(1.2 * std_model::RK4_REAL_LIMIT / lambda);
                assert!(bad > 1.0, "set {set} v {v} a {accel}: x{bad} beyond the limit");
            }
        }
    }
}

/// The STD right-hand side and RK4 step compiled for AVX2 (run-time dispatch, where the
/// CPU has it) give the same bits as the same code compiled for the x86-64 baseline
/// (inlined here), over states covering the low-speed blend, reversing, negative wheel
/// spin, wheel lock, drive and brake inputs and the limits.
#[test]
fn std_avx2_and_baseline_paths_are_bit_identical() {
    for set in 1..=3 {
        let p = StdParams::commonroad(set).unwrap();
        let c = std_model::Consts::new(&p);
        for i in 0..3000 {
            let h = |k: usize| ((i * 11 + k) as f64 * 0.618_033_988_75).fract() - 0.5;
            let v = if i % 3 == 0 { 1.6 * h(1) } else { 60.0 * h(1) };
            let x = [
                10.0 * h(2),
                10.0 * h(3),
                2.4 * h(4),
                v,
                7.0 * h(5),
                3.0 * h(6),
                0.8 * h(7),
                (v / p.r_w) * (1.0 + 2.5 * h(8)),
                (v / p.r_w) * (1.0 + 2.5 * h(9)),
            ];
            let u = [1.0 * h(10), 30.0 * h(11)];
            let f = std_model::derivatives(&x, u, &p);
            let f0 = std_model::derivatives_body(&x, u, &p, &c);
            assert_eq!(f.map(f64::to_bits), f0.map(f64::to_bits), "set {set}: x = {x:?}, u = {u:?}");
            let (mut y, mut y0) = (x, x);
            integrate::rk4_std(&mut y, u, 1e-3, &p);
            integrate::rk4_std_stages(&mut y0, 1e-3, |s| std_model::derivatives_body(s, u, &p, &c));
            assert_eq!(y.map(f64::to_bits), y0.map(f64::to_bits), "set {set}: x = {x:?}, u = {u:?}");
        }
    }
}
