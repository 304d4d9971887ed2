//! The isolated-rib fixture (`hbm::rib_fixture`) against a closed form: a semicircular arch of
//! radius R with pinned ends loaded along its chord deflects, by Castigliano's theorem with the
//! moment `M = P R sin(theta)`, by `delta = pi P R^3 / (2 E I)` (bending only; axial and shear
//! terms are of relative size `I / (A R^2)`, here 6e-4). So the fixture's chord stiffness must
//! be `2 E I / (pi R^3)`. And the fixture runs on a rib of the body model.

use hbm::rib_fixture::{assemble, evaluate, fixture, Chain, RibBending};
use hbm::skeleton::V;
use solver::model::{BeamDef, MaterialDef};

fn arch(radius: f64, r_section: f64, n: usize) -> Chain {
    let ids: Vec<u64> = (0..=n as u64).map(|k| 100 + k).collect();
    let points: Vec<V> = (0..=n)
        .map(|k| {
            let th = std::f64::consts::PI * k as f64 / n as f64;
            V::new(radius * (1.0 - th.cos()), 0.0, radius * th.sin())
        })
        .collect();
    let (area, i) =
        (std::f64::consts::PI * r_section.powi(2), std::f64::consts::PI * r_section.powi(4) / 4.0);
    let beams = (0..n)
        .map(|k| BeamDef {
            id: 1000 + k as u64,
            nodes: [ids[k], ids[k + 1]],
            material: 1,
            area,
            iyy: i,
            izz: i,
            j: 2.0 * i,
            orientation: [0.0, 1.0, 0.0],
            theory: "euler_bernoulli".into(),
            shear_factor: 0.9,
            fibre: [r_section, r_section],
            shape: "elliptical".into(),
        })
        .collect();
    let materials = vec![MaterialDef {
        id: 1,
        name: "bone".into(),
        density: 2000.0,
        young: 13.9e9,
        poisson: 0.3,
        ..Default::default()
    }];
    let inertia = vec![0.0; n + 1];
    Chain { ids, points, beams, materials, inertia }
}

fn run(model: &solver::Model) -> solver::output::History {
    let mut sys = solver::System::build(model).unwrap();
    let mut h = solver::output::History::default();
    let s = solver::run(&mut sys, &mut h, &mut |_, _| {}).unwrap();
    assert!(s.unstable.is_none(), "{:?}", s.unstable);
    h
}

#[test]
fn pinned_semicircular_arch_has_the_closed_form_chord_stiffness() {
    let (radius, r_section) = (0.1, 0.005);
    let chain = arch(radius, r_section, 24);
    // slow enough to be quasi-static: the arch's first mode is near 70 Hz
    let spec = RibBending { level: 0, side: 0, speed_m_s: 0.01, ramp_s: 0.02, t_end_s: 0.1 };
    let fx = fixture(&chain, &spec);
    let curve = evaluate(&run(&fx.model), &fx).unwrap();
    // least-squares slope through the origin over the constant-speed part
    let (sxy, sxx) =
        curve.iter().filter(|(d, _)| *d > 0.2e-3).fold((0.0, 0.0), |(a, b), (d, f)| (a + d * f, b + d * d));
    let k = sxy / sxx;
    let ei = 13.9e9 * std::f64::consts::PI * r_section.powi(4) / 4.0;
    let want = 2.0 * ei / (std::f64::consts::PI * radius.powi(3));
    let travel = curve.last().unwrap().0;
    eprintln!("arch chord stiffness {k:.1} N/m, closed form {want:.1} N/m, travel {travel:.2e} m");
    assert!(travel > 0.7e-3, "travel {travel}");
    assert!((k - want).abs() < 0.03 * want, "chord stiffness {k:.1} N/m, closed form {want:.1} N/m");
}

#[test]
fn a_rib_of_the_body_model_bends_in_the_fixture() {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/hbm/m50.toml");
    let a = hbm::Anthropometry::load(&p).unwrap();
    let spec = RibBending { level: 6, side: 1, speed_m_s: 1.0, ramp_s: 0.005, t_end_s: 0.03 };
    let fx = assemble(&a, &spec).unwrap();
    let curve = evaluate(&run(&fx.model), &fx).unwrap();
    let (d, f) = *curve.last().unwrap();
    // 27.5 mm of travel; the force rises with the displacement and stays of the order of
    // the PMHS ribs' tens of newtons
    assert!((0.025..0.03).contains(&d), "travel {d}");
    assert!(f > 10.0 && f < 500.0, "force {f} N at {d} m");
    let mid = curve.iter().find(|(x, _)| *x > 0.5 * d).unwrap().1;
    assert!(mid > 0.0 && mid < f, "force grows: {mid} then {f}");
    assert!(assemble(&a, &RibBending { level: 13, ..spec }).is_err());
}
