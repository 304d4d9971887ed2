//! The built body's mass, centre of mass and principal inertias equal those of its data
//! file's segment table (de Leva 1996, placed on the standing skeleton) within 2 %, for both
//! occupants. The totals of the model are taken from the solver's runtime system (bodies with
//! their attached nodes, free nodes with the element masses the solver lumps), so the test
//! checks the whole mass bookkeeping of the generator and not the generator's own sums.

use hbm::mass::{principal, total, MassPoint};
use hbm::skeleton::{PostureParams, Skeleton, V};
use hbm::Anthropometry;
use nalgebra::Matrix3;

fn data(name: &str) -> Anthropometry {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/hbm").join(name);
    Anthropometry::load(&p).unwrap()
}

/// Mass, centre and inertia of the solver system.
fn system_totals(model: &solver::Model) -> MassPoint {
    let mut model = model.clone();
    model.control.t_end = 0.01;
    let sys = solver::System::build(&model).unwrap();
    let mut parts = Vec::new();
    for b in &sys.bodies {
        let r = b.q.matrix();
        let r = Matrix3::from_fn(|i, j| r.0[i][j]);
        let i = Matrix3::from_fn(|i, j| b.inertia.0[i][j]);
        parts.push(MassPoint { mass: b.mass, com: V::from(b.x.0), inertia: r * i * r.transpose() });
    }
    let n = &sys.nodes;
    for k in 0..n.len() {
        if n.body[k] == solver::system::NO_BODY {
            parts.push(MassPoint::point(n.mass[k], V::from(n.x[k].0)));
        }
    }
    total(&parts)
}

fn check(name: &str, mass_kg: f64) {
    let a = data(name);
    let p = PostureParams::standing(&a);
    let sk = Skeleton::new(&a, &p);
    let reference = hbm::mass::reference(&a, &sk, sk.vertex, sk.navel());
    let want = total(&reference.iter().map(|(_, m)| *m).collect::<Vec<_>>());
    let (model, _) = hbm::build::build(&a, &sk, &reference, &Default::default()).unwrap();
    let got = system_totals(&model);
    assert!((want.mass - mass_kg).abs() < 0.01 * mass_kg, "{name}: table mass {}", want.mass);
    assert!((got.mass - want.mass).abs() < 0.02 * want.mass, "{name}: mass {} vs {}", got.mass, want.mass);
    let d = (got.com - want.com).norm();
    // centre within 2 % of the stature
    assert!(d < 0.02 * a.stature_m, "{name}: centre of mass off by {d} m ({:?} vs {:?})", got.com, want.com);
    let (pg, pw) = (principal(&got.inertia), principal(&want.inertia));
    for k in 0..3 {
        assert!(
            (pg[k] - pw[k]).abs() < 0.02 * pw[k],
            "{name}: principal inertia {k}: {} vs {}",
            pg[k],
            pw[k]
        );
    }
    eprintln!("{name}: mass {:.2} kg, com {:?}, principal {:?} (reference {:?})", got.mass, got.com, pg, pw);
}

#[test]
fn m50_mass_centre_and_inertia_match_the_segment_table() {
    check("m50.toml", 77.0);
}

#[test]
fn f50_mass_centre_and_inertia_match_the_segment_table() {
    check("f50.toml", 62.0);
}

/// Cartilages built as single axial links (`axial_only`): no cartilage beam is left, each
/// of the 20 cartilages is one spring of stiffness `E A / L`, false ribs join the far end of
/// the link above, and the mass bookkeeping still matches the segment table.
#[test]
fn axial_only_cartilages_are_links_and_keep_the_mass() {
    let mut a = data("m50.toml");
    for rib in &mut a.ribcage.ribs {
        if let Some(c) = &mut rib.cartilage {
            c.axial_only = true;
        }
    }
    let p = PostureParams::standing(&a);
    let sk = Skeleton::new(&a, &p);
    let reference = hbm::mass::reference(&a, &sk, sk.vertex, sk.navel());
    let want = total(&reference.iter().map(|(_, m)| *m).collect::<Vec<_>>());
    let (model, _) = hbm::build::build(&a, &sk, &reference, &Default::default()).unwrap();
    let cartilage = model.materials.iter().find(|m| m.name.contains("cartilage")).unwrap().id;
    assert_eq!(model.beams.iter().filter(|b| b.material == cartilage).count(), 0);
    let pos = |id: u64| V::from(model.nodes.iter().find(|n| n.id == id).unwrap().position);
    let e = a.tissue.costal_cartilage.young_pa;
    let mut links = 0;
    for s in &model.springs {
        let (p, q) = (pos(s.nodes[0]), pos(s.nodes[1]));
        // a cartilage link starts at a rib's last bone node: k L / E is a section area of
        // the data file's cartilages (4e-5 .. 1.5e-4 m^2)
        let area = s.stiffness * (q - p).norm() / e;
        if s.damping == 0.0 && (3e-5..2e-4).contains(&area) {
            links += 1;
        }
    }
    assert_eq!(links, 20, "one axial link per cartilage (ribs 1-10, both sides)");
    let got = system_totals(&model);
    assert!((got.mass - want.mass).abs() < 0.02 * want.mass, "mass {} vs {}", got.mass, want.mass);
}

/// A false rib whose cartilage above is a single beam (no inner node) joins that beam's far
/// end, the sternal end of rib 7, and the model keeps its mass.
#[test]
fn false_rib_joins_the_far_end_of_a_single_beam_cartilage() {
    let mut a = data("m50.toml");
    for rib in &mut a.ribcage.ribs {
        if let Some(c) = &mut rib.cartilage {
            if rib.level <= 9 {
                c.elements = 1;
            }
        }
    }
    let p = PostureParams::standing(&a);
    let sk = Skeleton::new(&a, &p);
    let reference = hbm::mass::reference(&a, &sk, sk.vertex, sk.navel());
    let want = total(&reference.iter().map(|(_, m)| *m).collect::<Vec<_>>());
    let (model, _) = hbm::build::build(&a, &sk, &reference, &Default::default()).unwrap();
    // rib 8's cartilage (one beam, right side) ends on the node where rib 7's cartilage
    // meets the sternum
    let rib7_sternal = hbm::build::STERNUM_NODE + 7 * 2;
    let rib8_end = hbm::build::rib_id(0, 8, a.ribcage.ribs[7].elements);
    assert!(
        model.beams.iter().any(|b| b.nodes == [rib8_end, rib7_sternal]),
        "rib 8's cartilage joins the sternal end of rib 7"
    );
    let got = system_totals(&model);
    assert!((got.mass - want.mass).abs() < 0.02 * want.mass, "mass {} vs {}", got.mass, want.mass);
}
