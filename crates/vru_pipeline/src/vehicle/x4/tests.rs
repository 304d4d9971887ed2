//! Bit identity of the four-lane STD step with the scalar one, and of `step_many` with
//! sequential `Vehicle::step` calls.

use super::*;
use crate::vehicle::integrate::{self, record_std_steps};
use crate::vehicle::simd::gather;
use crate::vehicle::std_model::V_MIN;
use crate::vehicle::{step_many, Demand, PointMassParams, SingleTrackConfig, Vehicle, VehicleModel};

/// splitmix64: a small deterministic generator of uniform numbers in `[0, 1)`.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
    fn pick<T: Copy>(&mut self, xs: &[T]) -> T {
        xs[((self.next() * xs.len() as f64) as usize).min(xs.len() - 1)]
    }
}

/// A state and input of one of the classes the lane step must reproduce: `kind` 0 the
/// low-speed blend (`w_std < 1`), 1 at or below `V_MIN` (incl. standstill and slight
/// reversing), 2 driving with large slips, 3 the steering angle limits, 4 above
/// `v_switch` (power-limited drive) and hard braking.
fn sample(r: &mut Rng, kind: u32, p: &StdParams) -> ([f64; NX], [f64; 2]) {
    let v = match kind {
        0 => r.range(0.0, 0.3),
        1 => {
            let w = r.range(-0.2, V_MIN);
            r.pick(&[0.0, -0.0, V_MIN, -0.05, w])
        }
        2 => r.range(0.3, 45.0),
        3 => r.range(0.0, 30.0),
        _ => r.range(p.longitudinal.v_switch, 60.0),
    };
    let roll = v / p.r_w;
    // wheel speeds: rolling, locked, spinning, negative
    let mut omega = || match (r.next() * 5.0) as u32 {
        0 => roll,
        1 => 0.0,
        2 => -r.range(0.0, 5.0),
        3 => roll * r.range(0.0, 3.0),
        _ => roll * (1.0 + r.range(-0.05, 0.05)),
    };
    let (wf, wr) = (omega(), omega());
    let slip_scale = if kind == 2 { 0.6 } else { 0.1 };
    let delta = match kind {
        3 => r.pick(&[p.steering.min, p.steering.max, p.steering.max * (1.0 + 1e-3), p.steering.min * 1.01]),
        _ => r.range(-0.6, 0.6),
    };
    let x = [
        r.range(-50.0, 50.0),
        r.range(-50.0, 50.0),
        delta,
        v,
        r.range(-7.0, 7.0),
        r.range(-1.5, 1.5) * slip_scale * 5.0,
        r.range(-1.0, 1.0) * slip_scale,
        wf,
        wr,
    ];
    let (r1, r2) = (r.range(-0.5, 0.5), r.range(-1.0, 1.0) * p.steering.v_max * 1.5);
    let rate = r.pick(&[0.0, r1, r2]);
    let (a1, a2, a3, a4) =
        (r.range(0.0, 15.0), r.range(-15.0, 0.0), r.range(-2.0, 2.0), r.range(-12.0, 12.0));
    let accel = match kind {
        4 => r.pick(&[a1, -p.longitudinal.a_max, a2, 0.0]),
        _ => r.pick(&[0.0, a4, a3]),
    };
    (x, [rate, accel])
}

#[test]
fn rk4_std_x4_is_bit_identical_to_rk4_std() {
    let mut r = Rng(7);
    let mut seen_blend = 0;
    for set in 1..=3 {
        for mu in [1.0, 0.6] {
            let mut p = StdParams::commonroad(set).unwrap();
            p.tire.lambda_mu = mu;
            for _ in 0..1500 {
                let mut x = [[0.0; NX]; 4];
                let mut u = [[0.0; 2]; 4];
                let mut h = [0.0; 4];
                for l in 0..4 {
                    let kind = (r.next() * 5.0) as u32;
                    (x[l], u[l]) = sample(&mut r, kind, &p);
                    let hr = r.range(1e-5, 5e-3);
                    h[l] = r.pick(&[5e-3, 1e-3, hr]);
                    seen_blend += (std_model::blend_weight(x[l][3]) < 1.0) as usize;
                }
                let active: [bool; 4] = std::array::from_fn(|_| r.next() < 0.8);
                let x0 = x;
                rk4_std_x4(&mut x, &u, &h, active, &p);
                let mut xp = x0;
                rk4_std_x4_portable(&mut xp, &u, &h, &p);
                for l in 0..4 {
                    let mut want = x0[l];
                    integrate::rk4_std(&mut want, u[l], h[l], &p);
                    let want = want.map(f64::to_bits);
                    let got = if active[l] { want } else { x0[l].map(f64::to_bits) };
                    assert_eq!(
                        x[l].map(f64::to_bits),
                        got,
                        "set {set}: lane {l}, x0 {:?}, u {:?}",
                        x0[l],
                        u[l]
                    );
                    assert_eq!(xp[l].map(f64::to_bits), want, "portable: x0 {:?}, u {:?}", x0[l], u[l]);
                }
            }
        }
    }
    assert!(seen_blend > 5000, "{seen_blend}");
}

#[test]
fn derivatives_x4_are_bit_identical_to_derivatives() {
    // the right-hand side, its tyre forces and input constraints on four lanes against
    // one vehicle at a time, over every class of state
    let mut r = Rng(0xd0d0_0004);
    for set in 1..=3 {
        for mu in [1.0, 0.55] {
            let mut p = StdParams::commonroad(set).unwrap();
            p.tire.lambda_mu = mu;
            let c = Consts::new(&p);
            for n in 0..3000 {
                let lanes: [([f64; NX], [f64; 2]); 4] =
                    std::array::from_fn(|l| sample(&mut r, (n + l) as u32 % 5, &p));
                let (x, u) = (lanes.map(|(x, _)| x), lanes.map(|(_, u)| u));
                let got = std_model::derivatives_body(&gather(&x), gather(&u), &p, &c);
                for l in 0..4 {
                    let want = std_model::derivatives(&x[l], u[l], &p).map(f64::to_bits);
                    assert_eq!(
                        got.map(|g| g.0[l].to_bits()),
                        want,
                        "set {set} lane {l}: {:?} {:?}",
                        x[l],
                        u[l]
                    );
                }
            }
        }
    }
}

#[test]
fn stable_step_x4_equals_the_scalar_limit() {
    let mut r = Rng(0x5eed_57ab);
    for set in 1..=3 {
        let p = StdParams::commonroad(set).unwrap();
        for n in 0..4000 {
            let lanes: [([f64; NX], [f64; 2]); 4] =
                std::array::from_fn(|l| sample(&mut r, (n + l) as u32 % 6, &p));
            let x = lanes.map(|(x, _)| x);
            let accel = lanes.map(|(_, u)| u[1]);
            let sc = x.map(|x| [x[6].sin(), x[6].cos(), x[2].sin(), x[2].cos()]);
            let got = super::stable_step_loaded_x4(&x, accel, &p, sc);
            for l in 0..4 {
                let want = std_model::stable_step_loaded_with(&x[l], accel[l], &p, sc[l]);
                assert_eq!(got[l].to_bits(), want.to_bits(), "set {set} sample {n} lane {l}: {x:?}");
            }
        }
    }
}

#[test]
fn rk4_std_x4_handles_non_finite_and_huge_states() {
    let p = StdParams::commonroad(2).unwrap();
    let base = std_model::initial_state([0.0, 0.0, 0.05, 12.0, 0.3, 0.1, 0.02], &p);
    let mut odd = [base; 4];
    odd[1][4] = 3e5; // yaw angle beyond the fast sine range (libm per element)
    odd[2][3] = f64::NAN;
    odd[3][7] = f64::INFINITY;
    let u = [[0.1, 1.0], [0.0, -3.0], [0.2, 0.0], [0.0, 2.0]];
    let h = [1e-3, 2e-3, 1e-3, 5e-4];
    let mut x = odd;
    rk4_std_x4(&mut x, &u, &h, [true; 4], &p);
    for l in 0..4 {
        let mut want = odd[l];
        integrate::rk4_std(&mut want, u[l], h[l], &p);
        assert_eq!(x[l].map(f64::to_bits), want.map(f64::to_bits), "lane {l}");
    }
    // nothing active: nothing changes
    let mut y = odd;
    rk4_std_x4(&mut y, &u, &h, [false; 4], &p);
    assert_eq!(format!("{y:?}"), format!("{odd:?}"));
}

fn assert_same(a: &Vehicle, b: &Vehicle, what: &str) {
    let (pa, pb) = (a.pose(), b.pose());
    let bits =
        |p: crate::vehicle::Pose| [p.x, p.y, p.psi, p.v, p.yaw_rate, p.beta, p.ax, p.delta].map(f64::to_bits);
    assert_eq!(bits(pa), bits(pb), "{what}: {pa:?} vs {pb:?}");
    assert_eq!(
        a.std_state().map(|x| x.map(f64::to_bits)),
        b.std_state().map(|x| x.map(f64::to_bits)),
        "{what}"
    );
    assert_eq!(a.time_s().to_bits(), b.time_s().to_bits(), "{what}");
    assert_eq!((a.accel_act.to_bits(), a.last), (b.accel_act.to_bits(), b.last), "{what}");
}

/// Closed-loop-ish demands of vehicle `i` at step `k`: brake to rest at different times,
/// drive off again, steer by different amounts (and a few non-finite demands).
fn demand(i: usize, k: usize) -> Demand {
    let brake_from = 30 + 40 * (i % 5);
    let accel = if k < brake_from {
        [0.5, 2.0, 3.0, -0.5, 0.0][i % 5]
    } else if k < brake_from + 120 {
        -[9.0, 4.0, 6.0, 2.5, 7.0][i % 5]
    } else {
        1.5
    };
    let steer = 0.02 * (i as f64 - 2.0) + 0.15 * ((k as f64) * 0.03 * (1.0 + i as f64 * 0.3)).sin();
    if k == 57 && i % 3 == 1 {
        return Demand { accel_m_s2: f64::NAN, steer_angle_rad: f64::INFINITY };
    }
    Demand { accel_m_s2: accel, steer_angle_rad: steer }
}

fn fleet(models: &[VehicleModel]) -> Vec<Vehicle> {
    models
        .iter()
        .enumerate()
        .map(|(i, m)| {
            Vehicle::new(
                m,
                i as f64,
                -2.0 * i as f64,
                0.1 * i as f64,
                [0.0, 2.0, 8.0, 14.0, 0.15, 25.0][i % 6],
            )
            .unwrap()
        })
        .collect()
}

/// Steps two copies of a fleet sequentially and with `step_many` (every other step with
/// the step log recorded) and compares them bit for bit; returns how many vehicles came
/// to rest and drove off again.
fn check_fleet(models: &[VehicleModel], steps: usize, dt: f64, what: &str) -> usize {
    let mut seq = fleet(models);
    let mut many = fleet(models);
    let mut rested = vec![false; models.len()];
    let mut restarted = vec![false; models.len()];
    for k in 0..steps {
        let demands: Vec<Demand> = (0..models.len()).map(|i| demand(i, k)).collect();
        if k % 2 == 1 {
            for (v, d) in seq.iter_mut().zip(&demands) {
                v.step(d, dt);
            }
            step_many(&mut many, &demands, dt);
        } else {
            let (_, log_seq) = record_std_steps(|| {
                for (v, d) in seq.iter_mut().zip(&demands) {
                    v.step(d, dt);
                }
            });
            let (_, log_many) = record_std_steps(|| step_many(&mut many, &demands, dt));
            assert_eq!(log_seq.len(), log_many.len(), "{what}: step {k}");
            for (a, b) in log_seq.iter().zip(&log_many) {
                assert_eq!(
                    (a.x0.map(f64::to_bits), a.u.map(f64::to_bits), a.h.to_bits()),
                    (b.x0.map(f64::to_bits), b.u.map(f64::to_bits), b.h.to_bits()),
                    "{what}: step {k}"
                );
            }
        }
        for (i, (a, b)) in seq.iter().zip(&many).enumerate() {
            assert_same(a, b, &format!("{what}: vehicle {i}, step {k}"));
            let v = a.pose().v;
            restarted[i] |= rested[i] && v > 0.0;
            rested[i] |= v == 0.0 && k > 0;
        }
    }
    restarted.iter().filter(|&&r| r).count()
}

#[test]
fn step_many_is_bit_identical_to_sequential_steps() {
    let std2 = VehicleModel::single_track(2);
    let lagged = VehicleModel::SingleTrack(SingleTrackConfig {
        steer_tau_s: 0.05,
        accel_tau_s: 0.1,
        ..SingleTrackConfig::default()
    });
    let wet = VehicleModel::SingleTrack(SingleTrackConfig { mu_scale: 0.5, ..SingleTrackConfig::default() });
    let pm = VehicleModel::PointMass(PointMassParams::default());
    // (vehicles braking to rest at different times and driving off again)
    assert!(check_fleet(&[std2.clone(), std2.clone(), std2.clone(), std2.clone()], 300, 0.01, "4 std") >= 2);
    check_fleet(&[lagged.clone(), lagged.clone(), lagged.clone(), lagged.clone()], 300, 0.01, "4 lagged");
    check_fleet(std::slice::from_ref(&std2), 300, 0.01, "1 std");
    check_fleet(&[std2.clone(), pm.clone(), std2.clone()], 300, 0.01, "std, point mass, std");
    check_fleet(
        &[std2.clone(), wet.clone(), std2.clone(), VehicleModel::single_track(3), std2.clone()],
        300,
        0.01,
        "5 mixed sets",
    );
    check_fleet(
        &[pm.clone(), pm.clone(), std2.clone(), std2.clone(), std2.clone(), pm],
        200,
        0.02,
        "6 with point masses",
    );
    let six: Vec<VehicleModel> = (0..6).map(|_| std2.clone()).collect();
    check_fleet(&six, 150, 0.003, "6 std, 3 ms");
}

#[test]
fn step_many_ignores_bad_steps_and_extra_vehicles() {
    let m = VehicleModel::single_track(2);
    let mut vs = fleet(&[m.clone(), m.clone(), m]);
    let before: Vec<_> = vs.iter().map(|v| v.pose()).collect();
    let d = [Demand { accel_m_s2: 1.0, steer_angle_rad: 0.1 }; 3];
    for dt in [0.0, -0.01, f64::NAN, f64::INFINITY] {
        step_many(&mut vs, &d, dt);
    }
    assert_eq!(vs.iter().map(|v| v.pose()).collect::<Vec<_>>(), before);
    step_many(&mut vs, &d[..2], 0.01);
    assert!(vs[0].time_s() > 0.0 && vs[1].time_s() > 0.0);
    assert_eq!(vs[2].time_s(), 0.0);
    step_many(&mut [], &d, 0.01);
}
