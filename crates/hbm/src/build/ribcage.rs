//! The rib cage: 24 ribs as co-rotational beam chains of cortical-bone shell sections, the
//! costal cartilages (true ribs 1-7 to the sternum, false ribs 8-10 to the cartilage above,
//! 11-12 floating; each a chain of beams or, with `axial_only`, one pin-jointed axial
//! link), intercostal links, the thoracic viscera as Kelvin elements between the sternum
//! and the spine, and the chest surface the shoulder belt loads.
//!
//! A rib is a smooth curve (Catmull-Rom through five control points: costovertebral joint,
//! rib angle, lateral point, antero-lateral point, costochondral junction) in the frame of its
//! vertebra, resampled to equal element lengths. Its first node is fixed to the vertebra's
//! rigid body (the costovertebral joint as a clamp, a documented simplification). Rib nodes
//! carry, besides the bone the solver lumps from the beams, their share of the chest wall
//! (`wall_mass_fraction_of_thorax`) and a rotary inertia `m r^2` (rotary inertia scaling:
//! it raises the rib beams' stable step without adding translational mass).

use super::*;
use crate::data::{CartilageEnd, Rib};
use crate::skeleton::side;
use nalgebra::Point3;

/// A rib-cage node while it is built: id, position, lumped bone/cartilage mass, tributary
/// length, rib level, and the body it rides on (the costovertebral end).
type RibNode = (u64, V, f64, f64, u32, Option<u64>);

/// Fractions along the jugular-xiphoid line where cartilages 1..7 meet the sternum.
const STERNAL_FRACTIONS: [f64; 7] = [0.06, 0.28, 0.44, 0.58, 0.70, 0.82, 0.93];
/// Lateral distance of a cartilage's sternal end from the sternum midline (m).
const STERNUM_HALF_WIDTH: f64 = 0.016;

/// Catmull-Rom curve through `pts`, resampled to `n + 1` points at equal arc length.
pub fn resample(pts: &[V], n: usize) -> Vec<V> {
    let mut dense = Vec::new();
    let k = pts.len();
    let at = |i: isize| -> V {
        if i < 0 {
            2.0 * pts[0] - pts[1]
        } else if i as usize >= k {
            2.0 * pts[k - 1] - pts[k - 2]
        } else {
            pts[i as usize]
        }
    };
    for i in 0..k - 1 {
        let (p0, p1, p2, p3) = (at(i as isize - 1), at(i as isize), at(i as isize + 1), at(i as isize + 2));
        for s in 0..40 {
            let t = s as f64 / 40.0;
            let (t2, t3) = (t * t, t * t * t);
            dense.push(
                0.5 * (2.0 * p1
                    + (p2 - p0) * t
                    + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * t2
                    + (3.0 * p1 - p0 - 3.0 * p2 + p3) * t3),
            );
        }
    }
    dense.push(pts[k - 1]);
    let mut cum = vec![0.0];
    for w in dense.windows(2) {
        cum.push(cum.last().unwrap() + (w[1] - w[0]).norm());
    }
    let total = *cum.last().unwrap();
    (0..=n)
        .map(|j| {
            let s = total * j as f64 / n as f64;
            let i = cum.partition_point(|&c| c < s).clamp(1, dense.len() - 1);
            let t = (s - cum[i - 1]) / (cum[i] - cum[i - 1]).max(1e-15);
            dense[i - 1] + (dense[i] - dense[i - 1]) * t
        })
        .collect()
}

/// Control points of a rib in its vertebra's frame (right side).
fn control_points(rib: &Rib, cvj: [f64; 3]) -> Vec<V> {
    let (a, b, p, d) = (rib.anterior_reach_m, rib.half_breadth_m, rib.posterior_m, rib.drop_m);
    vec![
        V::from(cvj),
        V::new(-p, 0.40 * b, 0.08 * d),
        V::new(0.35 * a - 0.3 * p, b, 0.40 * d),
        V::new(0.80 * a, 0.5 * (b + rib.ccj_lateral_m), 0.75 * d),
        V::new(a, rib.ccj_lateral_m, d),
    ]
}

/// The sternum frame: origin at the mid-point of jugular and xiphoid, z down the sternum.
pub fn sternum_frame(sk: &Skeleton) -> (V, UnitQuaternion<f64>) {
    let z = (sk.xiphoid - sk.jugular).normalize();
    let x0 = V::x();
    let x = (x0 - z * x0.dot(&z)).normalize();
    let y = z.cross(&x);
    let r = nalgebra::Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
    (0.5 * (sk.jugular + sk.xiphoid), UnitQuaternion::from_rotation_matrix(&r))
}

/// Global position of the sternal end of cartilage `rib` (1..7) on side `s`.
fn sternal_point(sk: &Skeleton, rib: u32, s: usize) -> V {
    let f = STERNAL_FRACTIONS[(rib - 1) as usize];
    let y = if s == 0 { STERNUM_HALF_WIDTH } else { -STERNUM_HALF_WIDTH };
    let (_, q) = sternum_frame(sk);
    sk.jugular + (sk.xiphoid - sk.jugular) * f + q * V::new(0.0, y, 0.0)
}

/// Unit normal of the plane of a polyline (least-squares via the widest cross product),
/// oriented towards -z (superior).
fn plane_normal(p: &[V]) -> V {
    let (a, b, c) = (p[0], p[p.len() / 2], p[p.len() - 1]);
    let n = (b - a).cross(&(c - a)).normalize();
    if n.z > 0.0 {
        -n
    } else {
        n
    }
}

fn segment_of(rib: u32) -> &'static str {
    if rib <= 6 {
        "upper_trunk"
    } else {
        "mid_trunk"
    }
}

pub(super) fn build(b: &mut Builder<'_>) -> Result<()> {
    let a = b.a;
    let sk = b.sk;
    let rc = &a.ribcage;
    let rho = a.tissue.cortical_bone.density_kg_m3;
    let rho_c = a.tissue.costal_cartilage.density_kg_m3;
    // node id -> (position, bone/cartilage mass lumped, tributary length, rib, free)
    let mut nodes: Vec<RibNode> = Vec::new();
    let add_node = |nodes: &mut Vec<RibNode>, id, p, rib, body| {
        if !nodes.iter().any(|n| n.0 == id) {
            nodes.push((id, p, 0.0, 0.0, rib, body));
        }
    };
    let mut beams: Vec<(u64, [u64; 2], u64, BeamSection, V, f64)> = Vec::new();
    let mut cart_nodes: Vec<Vec<Vec<u64>>> = vec![vec![Vec::new(); 13]; 2];
    // far end of each cartilage (a false rib joins it when the cartilage above has no inner
    // node), and the axial links (nodes, k, mass)
    let mut cart_ends: Vec<Vec<Option<u64>>> = vec![vec![None; 13]; 2];
    let mut links: Vec<([u64; 2], f64, f64)> = Vec::new();
    let mut rib_lines: Vec<Vec<Vec<u64>>> = vec![vec![Vec::new(); 13]; 2];
    let mut positions = std::collections::HashMap::new();
    b.map.rib_beams = vec![Vec::new(); 24];
    for s in 0..2 {
        let right = s == 0;
        for rib in &rc.ribs {
            let r = rib.level;
            let t = sk.thoracic[(r - 1) as usize];
            let cps: Vec<V> = control_points(rib, rc.costovertebral_m)
                .into_iter()
                .map(|c| (t * Point3::from(side(c.into(), right))).coords)
                .collect();
            let n = rib.elements as usize;
            let pts = resample(&cps, n);
            let normal = plane_normal(&pts);
            let sec = rib_section(&rib.section);
            let body = THORACIC + u64::from(r) - 1;
            for (k, p) in pts.iter().enumerate() {
                let id = rib_id(s, r, k as u32);
                add_node(&mut nodes, id, *p, r, if k == 0 { Some(body) } else { None });
                positions.insert(id, *p);
                rib_lines[s][r as usize].push(id);
            }
            for k in 0..n {
                let (i, j) = (rib_id(s, r, k as u32), rib_id(s, r, k as u32 + 1));
                let len = (pts[k + 1] - pts[k]).norm();
                beams.push((i, [i, j], MAT_CORTICAL, sec, normal, rho * sec.area * len));
                b.map.rib_beams[s * 12 + (r - 1) as usize].push(i);
            }
        }
        // Cartilages, top down (false ribs join the cartilage above, built before them).
        for rib in &rc.ribs {
            let Some(cart) = &rib.cartilage else { continue };
            let r = rib.level;
            let n_rib = rib.elements;
            let start = positions[&rib_id(s, r, n_rib)];
            let (end_id, end, end_body) = match cart.to {
                CartilageEnd::Sternum => {
                    (STERNUM_NODE + u64::from(r) * 2 + s as u64, sternal_point(sk, r, s), Some(STERNUM))
                }
                CartilageEnd::CartilageAbove => {
                    let above = &cart_nodes[s][(r - 1) as usize];
                    let far = &cart_ends[s][(r - 1) as usize];
                    let id = *above.get(above.len() / 2).or(far.as_ref()).ok_or_else(|| HbmError::Model {
                        occupant: a.name.clone(),
                        message: format!(
                            "rib {r} cartilage joins the cartilage of rib {} which has none",
                            r - 1
                        ),
                    })?;
                    (id, positions[&id], None)
                }
            };
            let sec = cartilage_section(&cart.section);
            if cart.axial_only {
                add_node(&mut nodes, end_id, end, r, end_body);
                positions.insert(end_id, end);
                let len = (end - start).norm();
                let k = a.tissue.costal_cartilage.young_pa * sec.area / len;
                links.push(([rib_id(s, r, n_rib), end_id], k, rho_c * sec.area * len));
                cart_ends[s][r as usize] = Some(end_id);
                continue;
            }
            let m = cart.elements as usize;
            let mut ids = vec![rib_id(s, r, n_rib)];
            for k in 1..m {
                let p = start + (end - start) * (k as f64 / m as f64);
                let id = rib_id(s, r, n_rib + k as u32);
                add_node(&mut nodes, id, p, r, None);
                positions.insert(id, p);
                ids.push(id);
            }
            add_node(&mut nodes, end_id, end, r, end_body);
            positions.insert(end_id, end);
            ids.push(end_id);
            let normal = plane_normal(&[positions[&rib_id(s, r, 0)], start, end]);
            for w in ids.windows(2) {
                let len = (positions[&w[1]] - positions[&w[0]]).norm();
                let id = rib_id(s, r, 30 + (w[0] % 50) as u32);
                beams.push((id, [w[0], w[1]], MAT_CARTILAGE, sec, normal, rho_c * sec.area * len));
            }
            cart_nodes[s][r as usize] = ids[1..ids.len() - 1].to_vec();
            cart_ends[s][r as usize] = Some(end_id);
        }
    }
    // Lumped element masses (half a beam's mass to each of its nodes) and tributary lengths.
    let lumped =
        beams.iter().map(|(_, nd, _, _, _, m)| (nd, m)).chain(links.iter().map(|(nd, _, m)| (nd, m)));
    for ([i, j], mass) in lumped {
        let len = (positions[j] - positions[i]).norm();
        for id in [i, j] {
            let n = nodes.iter_mut().find(|n| n.0 == *id).unwrap();
            n.2 += 0.5 * mass;
            n.3 += 0.5 * len;
        }
    }
    let thorax_mass = a.mass_kg * (a.segments.upper_trunk.mass_fraction + a.segments.mid_trunk.mass_fraction);
    let wall = rc.wall_mass_fraction_of_thorax * thorax_mass;
    let free_len: f64 = nodes.iter().filter(|n| n.5.is_none()).map(|n| n.3).sum();
    for &(id, p, lumped, trib, rib, body) in &nodes {
        let extra = if body.is_none() { wall * trib / free_len } else { 0.0 };
        let rot = (lumped + extra) * rc.rotary_radius_m.powi(2);
        b.node(id, p, extra, if body.is_none() { rot } else { 0.0 }, body);
        b.book(segment_of(rib), MassPoint::point(lumped + extra, p));
    }
    for (id, nd, mat, sec, normal, _) in beams {
        b.beam(id, nd, mat, &sec, normal);
    }
    for (nd, k, _) in links {
        b.spring(nd, k, 0.0, None);
    }
    intercostals(b, &rib_lines, &positions);
    viscera(b)?;
    chest_surface(b, &rib_lines, &cart_nodes);
    Ok(())
}

/// Rib section: local y = rib-plane normal (section height), local z = in-plane (thickness).
fn rib_section(s: &crate::data::Section) -> BeamSection {
    BeamSection::ellipse(0.5 * s.height_m, 0.5 * s.thickness_m, s.cortical_m)
}

fn cartilage_section(s: &crate::data::Section) -> BeamSection {
    BeamSection::ellipse(0.5 * s.height_m, 0.5 * s.thickness_m, s.cortical_m)
}

/// Springs between matching stations of neighbouring ribs (same side).
fn intercostals(b: &mut Builder<'_>, lines: &[Vec<Vec<u64>>], pos: &std::collections::HashMap<u64, V>) {
    let rc = &b.a.ribcage;
    for line in lines {
        for r in 1..12 {
            let (up, lo) = (&line[r], &line[r + 1]);
            for (k, &i) in up.iter().enumerate().skip(1) {
                let f = k as f64 / (up.len() - 1) as f64;
                let kk = ((f * (lo.len() - 1) as f64).round() as usize).clamp(1, lo.len() - 1);
                let j = lo[kk];
                if (pos[&i] - pos[&j]).norm() > 1e-3 {
                    b.spring(
                        [i, j],
                        rc.intercostal_stiffness_n_per_m,
                        rc.intercostal_damping_n_s_per_m,
                        None,
                    );
                }
            }
        }
    }
}

/// Kelvin elements between the sternum and the vertebral bodies behind it.
fn viscera(b: &mut Builder<'_>) -> Result<()> {
    let rc = &b.a.ribcage;
    let n = rc.viscera_links as usize;
    let (k, c) = (rc.viscera_stiffness_n_per_m / n as f64, rc.viscera_damping_n_s_per_m / n as f64);
    for i in 0..n {
        let f = (i as f64 + 1.0) / (n as f64 + 1.0);
        let p = b.sk.jugular + (b.sk.xiphoid - b.sk.jugular) * f;
        // the thoracic level nearest in height, at the anterior face of its body
        let (lvl, t) =
            b.sk.thoracic
                .iter()
                .enumerate()
                .min_by(|x, y| (x.1.translation.z - p.z).abs().total_cmp(&(y.1.translation.z - p.z).abs()))
                .map(|(i, t)| (i, *t))
                .unwrap();
        let q = (t * Point3::new(0.02, 0.0, 0.0)).coords;
        let (ns, nv) = (STERNUM_NODE + 100 + i as u64, SPINE_NODE + i as u64);
        b.node(ns, p, 0.0, 0.0, Some(STERNUM));
        b.node(nv, q, 0.0, 0.0, Some(THORACIC + lvl as u64));
        b.spring([ns, nv], k, c, None);
    }
    Ok(())
}

/// Triangles over the anterior rib cage (right and left strips between neighbouring ribs 2-10
/// from mid-rib to the cartilage end, and the sternal strip), outward normals.
fn chest_surface(b: &mut Builder<'_>, lines: &[Vec<Vec<u64>>], cart: &[Vec<Vec<u64>>]) {
    let pos: std::collections::HashMap<u64, V> =
        b.m.nodes.iter().map(|n| (n.id, V::from(n.position))).collect();
    let mut tris: Vec<[u64; 3]> = Vec::new();
    let row = |s: usize, r: usize| -> Vec<u64> {
        let l = &lines[s][r];
        let mut v: Vec<u64> = l[l.len() / 2..].to_vec();
        v.extend(cart[s][r].iter());
        // the sternal end of a true rib
        if r <= 7 {
            v.push(STERNUM_NODE + r as u64 * 2 + s as u64);
        }
        v
    };
    let mut nodes_used = std::collections::BTreeSet::new();
    for s in 0..2 {
        for r in 2..10 {
            let (u, l) = (row(s, r), row(s, r + 1));
            strip(&u, &l, &mut tris);
            nodes_used.extend(u.iter().chain(l.iter()));
        }
    }
    // sternal strip: right and left sternal ends of ribs 2..7
    for r in 2..7u64 {
        let q = [
            STERNUM_NODE + r * 2,
            STERNUM_NODE + r * 2 + 1,
            STERNUM_NODE + (r + 1) * 2 + 1,
            STERNUM_NODE + (r + 1) * 2,
        ];
        tris.push([q[0], q[1], q[2]]);
        tris.push([q[0], q[2], q[3]]);
    }
    // orient outward (anterior: +x component of the normal)
    for t in &mut tris {
        let (p0, p1, p2) = (pos[&t[0]], pos[&t[1]], pos[&t[2]]);
        let centroid = (p0 + p1 + p2) / 3.0;
        let n = (p1 - p0).cross(&(p2 - p0));
        // outward: away from the thorax axis (the spine is behind, at smaller x)
        let out = V::new(1.0, 0.4 * centroid.y.signum(), 0.0);
        if n.dot(&out) < 0.0 {
            t.swap(1, 2);
        }
    }
    b.surface(CHEST_SURFACE, tris);
    b.map.chest_surface = CHEST_SURFACE;
    b.map.chest_nodes = nodes_used.into_iter().collect();
}

/// Triangulate the strip between polylines `u` and `l` by advancing along the shorter gap.
fn strip(u: &[u64], l: &[u64], tris: &mut Vec<[u64; 3]>) {
    let (mut i, mut j) = (0usize, 0usize);
    while i + 1 < u.len() || j + 1 < l.len() {
        let fu = (i + 1) as f64 / u.len() as f64;
        let fl = (j + 1) as f64 / l.len() as f64;
        if j + 1 >= l.len() || (i + 1 < u.len() && fu <= fl) {
            tris.push([u[i], u[i + 1], l[j]]);
            i += 1;
        } else {
            tris.push([u[i], l[j + 1], l[j]]);
            j += 1;
        }
    }
}
