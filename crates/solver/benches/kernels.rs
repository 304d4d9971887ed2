//! Kernel throughput (single core): beam, hexahedron and contact updates per second.
//! Run: `cargo bench -p solver --bench kernels` (plain timing loop, prints a table; no
//! criterion so that it runs in seconds).

use nalgebra::{UnitQuaternion, Vector3};
use solver::contact::{
    contact_force, ellipsoid_ellipsoid, ellipsoid_ellipsoid_from, ellipsoid_plane, point_triangle,
    ContactPoint, Damping, Ellipsoid, FrictionState, PenaltyLaw, Stiffness, SurfaceGrid,
};
use solver::elements::beam::{
    internal_forces, internal_forces_core, internal_forces_damped, BeamConsts, BeamRates, BeamRef,
    BeamSection, SectionShape,
};
use solver::elements::beam_set::{BeamOut, BeamSet};
use solver::elements::hex::{forces, forces_core, HexMaterial, HexState, Hourglass};
use solver::math::{na, V3};
use std::hint::black_box;
use std::time::Instant;

struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }
    fn vec(&mut self, s: f64) -> Vector3<f64> {
        Vector3::new(self.next(), self.next(), self.next()) * s
    }
}

/// CPU time of this thread (ns) from /proc/thread-self/schedstat (Linux), if available:
/// figures stay meaningful when other processes share the cores.
fn thread_cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

/// Runs `f` (which performs `per_call` updates) for ~`secs` of wall time; returns updates per
/// second of thread CPU time (wall time where unavailable).
fn measure(secs: f64, per_call: usize, mut f: impl FnMut()) -> f64 {
    f(); // warm-up
    let t0 = Instant::now();
    let c0 = thread_cpu_ns();
    let mut calls = 0usize;
    while t0.elapsed().as_secs_f64() < secs {
        f();
        calls += 1;
    }
    let wall = t0.elapsed().as_secs_f64();
    let cpu = match (c0, thread_cpu_ns()) {
        (Some(a), Some(b)) if b > a => (b - a) as f64 * 1e-9,
        _ => wall,
    };
    (calls * per_call) as f64 / cpu
}

fn report(name: &str, rate: f64) {
    println!("{name:<44} {:>10.1} ns/update {:>12.3e} updates/s", 1e9 / rate, rate);
}

fn main() {
    let secs = std::env::args().filter_map(|a| a.parse::<f64>().ok()).next().unwrap_or(1.0);
    let mut rng = Lcg(7);
    let n = 4096;
    println!("kernel throughput per core (thread CPU time), {n} elements per batch");

    // --- beams: rib-like section, random orientation, slightly deformed
    let s = BeamSection {
        youngs_pa: 10e9,
        shear_modulus_pa: 4e9,
        area_m2: 3e-5,
        iy_m4: 2e-11,
        iz_m4: 6e-11,
        j_m4: 5e-11,
        fibre_y_m: 0.006,
        fibre_z_m: 0.0025,
        shape: SectionShape::Elliptical,
        timoshenko_shear_area_factor: Some(0.9),
        density_kg_m3: 2000.0,
    };
    let mut beams = Vec::with_capacity(n);
    for _ in 0..n {
        let x1 = rng.vec(1.0);
        let x2 = x1 + Vector3::new(0.01, 0.0, 0.0) + rng.vec(0.004);
        let q1 = UnitQuaternion::from_scaled_axis(rng.vec(3.0));
        let q2 = UnitQuaternion::from_scaled_axis(rng.vec(3.0));
        let r = BeamRef::new(x1, x2, q1, q2, Vector3::new(0.1, 1.0, 0.3)).unwrap();
        let x = [x1 + rng.vec(1e-5), x2 + rng.vec(1e-5)];
        let q = [
            UnitQuaternion::from_scaled_axis(rng.vec(0.01)) * q1,
            UnitQuaternion::from_scaled_axis(rng.vec(0.01)) * q2,
        ];
        let rates = BeamRates { v: [rng.vec(1.0), rng.vec(1.0)], w: [rng.vec(10.0), rng.vec(10.0)] };
        beams.push((r, x, q, rates));
    }
    let rate = measure(secs, n, || {
        for (r, x, q, _) in &beams {
            black_box(internal_forces(r, &s, x, q).ok());
        }
    });
    report("beam internal_forces", rate);
    let rate = measure(secs, n, || {
        for (r, x, q, v) in &beams {
            black_box(internal_forces_damped(r, &s, x, q, v, 1e-5).ok());
        }
    });
    report("beam internal_forces_damped", rate);
    // The solver's per-step path: constants cached per element, strains only at samples.
    let consts: Vec<BeamConsts> = beams.iter().map(|(r, ..)| BeamConsts::new(&s, r.length_m)).collect();
    let rate = measure(secs, n, || {
        for ((r, x, q, _), k) in beams.iter().zip(&consts) {
            black_box(internal_forces_core(r, k, x, q, None).ok());
        }
    });
    report("beam internal_forces_core (solver path)", rate);
    // The solver's element loop: the same beams as a `BeamSet` (four per evaluation, AVX2
    // where the CPU has it), forces and moments scattered into node arrays.
    let mut set = BeamSet::default();
    let (mut xs, mut qs) = (Vec::new(), Vec::new());
    for (i, (r, x, q, _)) in beams.iter().enumerate() {
        set.ids.push(i as u64);
        set.a.push(2 * i);
        set.b.push(2 * i + 1);
        set.refs.push(*r);
        set.sections.push(s);
        set.out.push(BeamOut::default());
        for k in 0..2 {
            xs.push(na::from_v(&x[k]));
            qs.push(na::from_q(&q[k]));
        }
    }
    let (mut fs, mut ms) = (vec![V3::ZERO; xs.len()], vec![V3::ZERO; xs.len()]);
    let rate = measure(secs, n, || {
        black_box(set.assemble(&xs, &qs, &mut fs, &mut ms).ok());
    });
    report("beam BeamSet::assemble (solver element loop, with scatter)", rate);

    // --- hexahedra
    let mats = [
        (
            "hex elastic, viscous hourglass",
            HexMaterial::Elastic { density_kg_m3: 1000.0, youngs_pa: 1e6, poisson: 0.45 },
            Hourglass::Viscous { coefficient: 0.1 },
        ),
        (
            "hex elastic, stiffness hourglass",
            HexMaterial::Elastic { density_kg_m3: 1000.0, youngs_pa: 1e6, poisson: 0.45 },
            Hourglass::Stiffness { coefficient: 0.05 },
        ),
        (
            "hex elastic-plastic, stiffness hourglass",
            HexMaterial::ElasticPlastic {
                density_kg_m3: 1800.0,
                youngs_pa: 0.3e9,
                poisson: 0.3,
                yield_pa: 2e6,
                tangent_modulus_pa: 30e6,
            },
            Hourglass::Stiffness { coefficient: 0.05 },
        ),
    ];
    let h = 0.005;
    let cube = [
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(h, 0.0, 0.0),
        Vector3::new(h, h, 0.0),
        Vector3::new(0.0, h, 0.0),
        Vector3::new(0.0, 0.0, h),
        Vector3::new(h, 0.0, h),
        Vector3::new(h, h, h),
        Vector3::new(0.0, h, h),
    ];
    for (name, mat, hg) in mats {
        let mut hexes = Vec::with_capacity(n);
        for _ in 0..n {
            let x0 = cube.map(|p| p + rng.vec(0.1 * h));
            let st = HexState::new(&x0).unwrap();
            let x = x0.map(|p| p + rng.vec(0.05 * h));
            let v = x0.map(|_| rng.vec(1.0));
            hexes.push((x, v, st));
        }
        let rate = measure(secs, n, || {
            for (x, v, st) in hexes.iter_mut() {
                black_box(forces(x, v, st, &mat, &hg, 1e-6).ok());
            }
        });
        report(name, rate);
        let rate = measure(secs, n, || {
            for (x, v, st) in hexes.iter_mut() {
                black_box(forces_core(x, v, st, &mat, &hg, 1e-6).ok());
            }
        });
        report(&format!("{name}, forces_core (solver path)"), rate);
    }

    // --- contacts
    let ells: Vec<Ellipsoid> = (0..n)
        .map(|_| Ellipsoid {
            center: rng.vec(0.05),
            orientation: UnitQuaternion::from_scaled_axis(rng.vec(3.0)),
            semi_axes: Vector3::new(0.1, 0.07, 0.05) + rng.vec(0.02),
        })
        .collect();
    let base = Ellipsoid {
        center: Vector3::zeros(),
        orientation: UnitQuaternion::identity(),
        semi_axes: Vector3::new(0.2, 0.15, 0.05),
    };
    let rate = measure(secs, n, || {
        for e in &ells {
            black_box(ellipsoid_plane(e, &Vector3::new(0.0, 0.0, -0.04), &Vector3::z()));
        }
    });
    report("ellipsoid_plane", rate);
    let rate = measure(secs, n, || {
        for e in &ells {
            black_box(ellipsoid_ellipsoid(e, &base));
        }
    });
    report("ellipsoid_ellipsoid (cold start)", rate);
    let warm: Vec<Option<Vector3<f64>>> =
        ells.iter().map(|e| ellipsoid_ellipsoid(e, &base).map(|c| c.normal)).collect();
    let rate = measure(secs, n, || {
        for (e, w) in ells.iter().zip(&warm) {
            black_box(ellipsoid_ellipsoid_from(e, &base, *w));
        }
    });
    report("ellipsoid_ellipsoid (warm start)", rate);
    let tri = [Vector3::zeros(), Vector3::x(), Vector3::y()];
    let pts: Vec<Vector3<f64>> = (0..n).map(|_| rng.vec(3.0)).collect();
    let rate = measure(secs, n, || {
        for p in &pts {
            black_box(point_triangle(p, &tri));
        }
    });
    report("point_triangle", rate);
    let m = 64;
    let mut verts = Vec::new();
    for j in 0..=m {
        for i in 0..=m {
            let (x, y) = (i as f64 / m as f64, j as f64 / m as f64);
            verts.push(Vector3::new(x, y, 0.02 * (6.0 * x).sin() * (4.0 * y).cos()));
        }
    }
    let mut tris = Vec::new();
    for j in 0..m {
        for i in 0..m {
            let a = j * (m + 1) + i;
            tris.push([a, a + 1, a + m + 2]);
            tris.push([a, a + m + 2, a + m + 1]);
        }
    }
    let grid = SurfaceGrid::build(&verts, &tris, 0.02, 0.0).unwrap();
    let nodes: Vec<Vector3<f64>> =
        (0..n).map(|_| Vector3::new(rng.next() + 0.5, rng.next() + 0.5, rng.next() * 0.06)).collect();
    let rate = measure(secs, n, || {
        for p in &nodes {
            black_box(grid.closest(p, &verts, &tris, 0.01));
        }
    });
    report(&format!("node-to-surface grid query ({} tris)", tris.len()), rate);
    let law = PenaltyLaw {
        stiffness: Stiffness::Linear { n_per_m: 1e5 },
        damping: Damping::Ratio { ratio: 0.2, effective_mass_kg: 1.0 },
        mu_static: 0.5,
        mu_dynamic: 0.3,
        stick_velocity_m_s: 1e-3,
        tangential_stiffness_n_per_m: None,
    };
    let cps: Vec<(ContactPoint, Vector3<f64>)> = (0..n)
        .map(|_| {
            let normal = rng.vec(1.0).normalize();
            (ContactPoint { point: rng.vec(1.0), normal, depth: 1e-3 * (rng.next() + 0.6) }, rng.vec(0.5))
        })
        .collect();
    let mut states = vec![FrictionState::default(); n];
    let rate = measure(secs, n, || {
        for ((cp, v), st) in cps.iter().zip(states.iter_mut()) {
            black_box(contact_force(cp, v, &law, st, 1e-6));
        }
    });
    report("contact_force (penalty + friction)", rate);
}
