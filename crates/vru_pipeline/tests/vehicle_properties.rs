//! Property tests of the vehicle models and controllers (proptest).

use proptest::prelude::*;
use vru_pipeline::vehicle::control::Path;
use vru_pipeline::vehicle::{
    point_mass, std_model, Demand, PointMassParams, StdParams, Vehicle, VehicleModel,
};

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// The STD right-hand side is finite over the whole physical state space, including the
    /// low-speed blend, reversing and wheel lock.
    #[test]
    fn std_derivatives_are_finite(
        id in 1u32..=3,
        delta in -1.2f64..1.2, v in -10.0f64..50.0, psi in -7.0f64..7.0, r in -3.0f64..3.0,
        beta in -1.0f64..1.0, wf in -10.0f64..200.0, wr in -10.0f64..200.0,
        u0 in -2.0f64..2.0, u1 in -30.0f64..30.0,
    ) {
        let p = StdParams::commonroad(id).unwrap();
        let f = std_model::derivatives(&[1.0, 2.0, delta, v, psi, r, beta, wf, wr], [u0, u1], &p);
        prop_assert!(f.iter().all(|c| c.is_finite()), "{f:?}");
        // kinematic rows: exact up to the cosine kernel (vehicle::fastmath, < 1e-15 of |v|)
        prop_assert!((f[0] - v * (beta + psi).cos()).abs() <= 1e-15 * v.abs(), "{} vs {}", f[0], v * (beta + psi).cos());
        prop_assert_eq!(f[2], std_model::steering_constraint(delta, u0, &p.steering));
    }

    /// The point mass never uses more than the friction circle.
    #[test]
    fn point_mass_respects_the_friction_circle(
        v in 0.0f64..50.0, delta in -1.0f64..1.0, a in -30.0f64..30.0, mu in 0.1f64..1.2,
    ) {
        let p = PointMassParams { mu, ..PointMassParams::default() };
        let (ax, ay, scale) = point_mass::accelerations(v, delta, a, &p);
        prop_assert!(ax.hypot(ay) <= mu * point_mass::G * (1.0 + 1e-12));
        prop_assert!(scale > 0.0 && scale <= 1.0);
        prop_assert!(ax >= -p.a_brake_max_m_s2 && ax <= p.a_drive_max_m_s2);
    }

    /// The projection onto a path is the closest point: no vertex is nearer, and the signed
    /// offset's magnitude is the distance to the projected point.
    #[test]
    fn path_projection_is_the_closest_point(
        ys in proptest::collection::vec(-5.0f64..5.0, 3..12),
        px in 1.0f64..20.0, py in -8.0f64..8.0,
    ) {
        let pts: Vec<[f64; 2]> = ys.iter().enumerate().map(|(i, &y)| [2.0 * i as f64, y]).collect();
        let path = Path::new(pts.clone()).unwrap();
        let px = px.min(path.points().last().unwrap()[0] - 0.5);
        let (_, s, off) = path.project([px, py]);
        let (q, _) = path.at(s);
        let d = (q[0] - px).hypot(q[1] - py);
        prop_assert!((d - off.abs()).abs() < 1e-9);
        for v in &pts {
            prop_assert!(d <= (v[0] - px).hypot(v[1] - py) + 1e-9);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Whatever the demands, the vehicle stays finite, never reverses and keeps its
    /// steering within the limits.
    #[test]
    fn vehicle_stays_physical_under_random_demands(
        id in 1u32..=3,
        v0 in 0.0f64..30.0,
        demands in proptest::collection::vec((-15.0f64..5.0, -1.5f64..1.5), 1..40),
    ) {
        let mut veh = Vehicle::new(&VehicleModel::single_track(id), 0.0, 0.0, 0.0, v0).unwrap();
        let lim = StdParams::commonroad(id).unwrap().steering.max;
        for (a, s) in demands {
            for _ in 0..5 {
                veh.step(&Demand { accel_m_s2: a, steer_angle_rad: s }, 0.02);
            }
            let p = veh.pose();
            prop_assert!(veh.std_state().unwrap().iter().all(|c| c.is_finite()), "{p:?}");
            prop_assert!(p.v >= 0.0 && p.v < 60.0, "{p:?}");
            prop_assert!(p.delta.abs() <= lim + 0.4 * 0.02 + 1e-12, "{p:?}");
        }
    }
}
