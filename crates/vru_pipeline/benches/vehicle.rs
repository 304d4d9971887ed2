//! Vehicle model throughput: STD RK4 steps per second (one core) on the `steer_sine`
//! reference manoeuvre (CommonRoad vehicle 2, 50 km/h, dt = 0.5 ms, 4 s = 8000 steps),
//! the same case `tests/fixtures/commonroad/bench_python.py` times in the Python package;
//! plus `Vehicle::step` at 10 ms (with its stability substeps) and the point mass.
//!
//! Run: `cargo bench -p vru_pipeline --bench vehicle`.

use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};
use vru_pipeline::vehicle::open_loop::{integrate_controls, ControlRow, OpenLoopModel, OpenLoopOptions};
use vru_pipeline::vehicle::{
    integrate, std_model, step_many, x4, Demand, PointMassParams, StdParams, Vehicle, VehicleModel,
};

fn steer_sine() -> Vec<ControlRow> {
    [(0.0, 0.0), (0.5, 0.2), (1.0, -0.2), (2.0, 0.2), (2.5, 0.0)]
        .iter()
        .map(|&(t, r)| ControlRow { time_s: t, steering_rate_rad_s: r, accel_m_s2: 0.0 })
        .collect()
}

fn bench(c: &mut Criterion) {
    let p = StdParams::commonroad(2).unwrap();
    let controls = steer_sine();
    let opts = OpenLoopOptions { dt: 5e-4, t_end: Some(4.0), stop_at_standstill: false };
    let model = OpenLoopModel::Std(Box::new(p.clone()));

    let mut g = c.benchmark_group("std");
    g.throughput(Throughput::Elements(8000));
    g.bench_function("rk4_steer_sine_8000_steps", |b| {
        b.iter(|| integrate_controls(&model, black_box(50.0 / 3.6), &controls, &opts).unwrap())
    });
    g.finish();

    let x = std_model::initial_state([0.0, 0.0, 0.02, 15.0, 0.1, 0.1, 0.01], &p);
    c.bench_function("std/derivatives", |b| {
        b.iter(|| std_model::derivatives(black_box(&x), [0.1, -2.0], &p))
    });
    // one RK4 step (4 right-hand sides) as `Vehicle::step` and the Demo 3 runs make them
    c.bench_function("std/rk4_step", |b| {
        b.iter(|| {
            let mut y = *black_box(&x);
            integrate::rk4_std(&mut y, [0.1, -2.0], 5e-4, &p);
            y
        })
    });

    // four vehicles in one call, one per SIMD lane (bit-identical to four rk4_std calls)
    let xs4: [[f64; std_model::NX]; 4] = std::array::from_fn(|i| {
        std_model::initial_state([0.0, 0.0, 0.02 * i as f64, 15.0 - 3.0 * i as f64, 0.1, 0.1, 0.01], &p)
    });
    let u4 = [[0.1, -2.0], [0.0, 1.0], [-0.1, -4.0], [0.05, 0.5]];
    c.bench_function("std/rk4_step_4_lanes", |b| {
        b.iter(|| {
            let mut y = *black_box(&xs4);
            x4::rk4_std_x4(&mut y, &u4, &[5e-4; 4], [true; 4], &p);
            y
        })
    });
    c.bench_function("std/rk4_step_4_sequential", |b| {
        b.iter(|| {
            let mut y = *black_box(&xs4);
            for i in 0..4 {
                integrate::rk4_std(&mut y[i], u4[i], 5e-4, &p);
            }
            y
        })
    });

    // one 10 ms step of four vehicles at different speeds (30-60 km/h, braking, steering)
    let model = VehicleModel::single_track(2);
    let fleet: Vec<Vehicle> = (0..4)
        .map(|i| Vehicle::new(&model, 0.0, 3.0 * i as f64, 0.0, (30.0 + 10.0 * i as f64) / 3.6).unwrap())
        .collect();
    let demands: Vec<Demand> = (0..4)
        .map(|i| Demand { accel_m_s2: -1.0 + 0.5 * i as f64, steer_angle_rad: 0.01 * i as f64 })
        .collect();
    let mut g = c.benchmark_group("vehicle");
    g.throughput(Throughput::Elements(4));
    g.bench_function("step_many_4", |b| {
        b.iter_batched_ref(
            || fleet.clone(),
            |vs| step_many(vs, black_box(&demands), 0.01),
            criterion::BatchSize::SmallInput,
        )
    });
    g.bench_function("step_4_sequential", |b| {
        b.iter_batched_ref(
            || fleet.clone(),
            |vs| {
                for (v, d) in vs.iter_mut().zip(black_box(&demands)) {
                    v.step(d, 0.01);
                }
            },
            criterion::BatchSize::SmallInput,
        )
    });
    g.finish();

    let mut g = c.benchmark_group("vehicle_step_10ms");
    g.throughput(Throughput::Elements(500));
    for (name, model) in [
        ("std", VehicleModel::single_track(2)),
        ("point_mass", VehicleModel::PointMass(PointMassParams::default())),
    ] {
        g.bench_function(format!("{name}_5s_at_50kph"), |b| {
            b.iter(|| {
                let mut v = Vehicle::new(&model, 0.0, 0.0, 0.0, 50.0 / 3.6).unwrap();
                for k in 0..500 {
                    let steer = if k < 100 { 0.0 } else { 0.02 };
                    v.step(&Demand { accel_m_s2: -1.0, steer_angle_rad: steer }, 0.01);
                }
                black_box(v.pose())
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
