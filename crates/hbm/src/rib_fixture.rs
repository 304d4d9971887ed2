//! One rib cut out of the body model and bent in the Kindig (2009) fixture: both ends
//! potted, the pots free to rotate about the normal of the rib's plane only, the posterior
//! pot held, the anterior pot driven towards it along the chord (A-P) at a constant speed
//! after a linear ramp.
//!
//! The rib is the bony part of one rib of the generated model (its beams, sections and
//! cortical bone, as they are in the rib cage) in a frame whose x axis is the chord from the
//! posterior (costovertebral) to the anterior (costochondral) end and whose y axis is the
//! normal of the rib's plane. The posterior end is pinned through a stiff load-cell spring
//! along x (its force is the reaction Kindig measured); the anterior end's x velocity is
//! prescribed. Simplifications: the pots are points (the test's potting cups hold a few
//! centimetres of each end; their offsets in the catalogue's set-up are not used), and the
//! rib carries only its bone mass (no chest-wall share), which at 1 m/s adds nothing.

use crate::build::{self, rib_id};
use crate::data::Anthropometry;
use crate::error::{HbmError, Result};
use crate::mass;
use crate::skeleton::{PostureParams, Skeleton, V};
use nalgebra::Matrix3;
use solver::model::{
    BeamDef, CurveDef, MaterialDef, Motion, NodeDef, PrescribedDef, SensorDef, SensorQuantity, SpringDef,
};
use solver::output::History;
use solver::Model;

/// Node id of the load cell's fixed end.
const ANCHOR: u64 = 1;
/// Curve id of the anterior pot's velocity.
const VELOCITY_CURVE: u64 = 1;
/// Load-cell stiffness (N/m): 100 N moves the posterior pot by 10 um.
const LOAD_CELL_N_PER_M: f64 = 1.0e7;

/// The fixture: which rib and how it is driven.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RibBending {
    /// Rib level (1-12).
    pub level: u32,
    /// 0 right, 1 left.
    pub side: usize,
    /// Drive speed of the anterior pot (m/s), reached after `ramp_s`.
    pub speed_m_s: f64,
    pub ramp_s: f64,
    pub t_end_s: f64,
}

/// The fixture model and what evaluating it needs.
pub struct RibFixture {
    pub model: Model,
    /// Load-cell spring id.
    pub cell: u64,
}

/// A beam chain to bend: node ids from the posterior to the anterior end, their positions
/// (global), the beams between them with their materials, and each node's rotary inertia.
#[derive(Clone, Debug)]
pub struct Chain {
    pub ids: Vec<u64>,
    pub points: Vec<V>,
    pub beams: Vec<BeamDef>,
    pub materials: Vec<MaterialDef>,
    pub inertia: Vec<f64>,
}

/// Build the fixture for `spec` from the occupant's generated rib cage.
pub fn assemble(a: &Anthropometry, spec: &RibBending) -> Result<RibFixture> {
    Ok(fixture(&rib_chain(a, spec.level, spec.side)?, spec))
}

/// The bony part of rib `level` on `side` (0 right, 1 left) of the generated model, with the
/// rotary inertia the generator gives its nodes (bone mass only).
pub fn rib_chain(a: &Anthropometry, level: u32, side: usize) -> Result<Chain> {
    if !(1..=12).contains(&level) || side > 1 {
        return Err(HbmError::Model {
            occupant: a.name.clone(),
            message: format!("no rib {level} on side {side}"),
        });
    }
    let p = PostureParams::standing(a);
    let sk = Skeleton::new(a, &p);
    let reference = mass::reference(a, &sk, sk.vertex, sk.navel());
    let (body, map) = build::build(a, &sk, &reference, &Default::default())?;
    let beams: Vec<BeamDef> = map.rib_beams[side * 12 + (level - 1) as usize]
        .iter()
        .filter_map(|b| body.beams.iter().find(|x| x.id == *b).cloned())
        .collect();
    let ids: Vec<u64> = (0..=beams.len() as u32).map(|k| rib_id(side, level, k)).collect();
    let pos = |id: u64| body.nodes.iter().find(|nd| nd.id == id).map(|nd| V::from(nd.position));
    let points = ids.iter().map(|&id| pos(id)).collect::<Option<Vec<V>>>().ok_or_else(|| {
        HbmError::Model { occupant: a.name.clone(), message: format!("rib {level} has a missing node") }
    })?;
    let materials = body.materials.iter().filter(|x| x.id == build::MAT_CORTICAL).cloned().collect();
    let r2 = a.ribcage.rotary_radius_m.powi(2);
    let rho = a.tissue.cortical_bone.density_kg_m3;
    // half of each beam's bone mass to each of its ends (beam k joins nodes k and k + 1)
    let mut inertia = vec![0.0; ids.len()];
    for (k, b) in beams.iter().enumerate() {
        let half = 0.5 * rho * b.area * (points[k + 1] - points[k]).norm() * r2;
        inertia[k] += half;
        inertia[k + 1] += half;
    }
    Ok(Chain { ids, points, beams, materials, inertia })
}

/// The fixture model of `chain` (first node posterior, last anterior).
pub fn fixture(chain: &Chain, spec: &RibBending) -> RibFixture {
    let n = chain.ids.len() - 1;
    let p0 = chain.points[0];
    let frame = rib_frame(p0, chain.points[n / 2], chain.points[n]);
    let local = |p: V| -> [f64; 3] { (frame.transpose() * (p - p0)).into() };
    let mut m = Model { title: format!("rib {} A-P bending", spec.level), ..Default::default() };
    m.materials = chain.materials.clone();
    for (k, (&id, &p)) in chain.ids.iter().zip(&chain.points).enumerate() {
        // the pots: pinned about the rib-plane normal (y), the posterior one on the load cell
        // along x, the anterior one driven along x
        let fixed = if k == 0 || k == n { "y z rx rz" } else { "" };
        m.nodes.push(NodeDef {
            id,
            position: local(p),
            mass: 0.0,
            inertia: chain.inertia[k],
            velocity: [0.0; 3],
            fixed: fixed.into(),
            rigid_body: None,
        });
    }
    for b in &chain.beams {
        let mut b = b.clone();
        b.orientation = (frame.transpose() * V::from(b.orientation)).into();
        m.beams.push(b);
    }
    let cell_len = 0.01;
    m.nodes.push(NodeDef {
        id: ANCHOR,
        position: [-cell_len, 0.0, 0.0],
        fixed: "all".into(),
        ..m.nodes[0].clone()
    });
    let cell = 1;
    m.springs.push(SpringDef {
        id: cell,
        nodes: [ANCHOR, chain.ids[0]],
        stiffness: LOAD_CELL_N_PER_M,
        ..Default::default()
    });
    drive(&mut m, spec, chain.ids[n]);
    RibFixture { model: m, cell }
}

/// Columns: x along the chord (posterior to anterior), y the rib-plane normal, z = x cross y.
fn rib_frame(p0: V, mid: V, pn: V) -> Matrix3<f64> {
    let x = (pn - p0).normalize();
    let y = (mid - p0).cross(&(pn - p0)).normalize();
    let z = x.cross(&y);
    Matrix3::from_columns(&[x, y, z])
}

/// The anterior pot: x velocity ramped to `-speed` (towards the posterior pot), a sensor on it,
/// the run's end time and output.
fn drive(m: &mut Model, spec: &RibBending, anterior: u64) {
    m.curves.push(CurveDef {
        id: VELOCITY_CURVE,
        name: "anterior pot velocity".into(),
        ..CurveDef::inline(
            VELOCITY_CURVE,
            vec![0.0, spec.ramp_s, spec.t_end_s.max(spec.ramp_s) + 1.0],
            vec![0.0, -spec.speed_m_s, -spec.speed_m_s],
        )
    });
    m.prescribed.push(PrescribedDef {
        node: Some(anterior),
        body: None,
        dof: "x".into(),
        motion: Motion::Velocity,
        curve: VELOCITY_CURVE,
        scale: 1.0,
    });
    m.sensors.push(SensorDef {
        name: "anterior".into(),
        node: Some(anterior),
        body: None,
        offset: [0.0; 3],
        quantity: SensorQuantity::Position,
        frame: None,
    });
    m.control.t_end = spec.t_end_s;
    m.output.rate = 10_000.0;
    m.output.elements = true;
}

/// End-to-end displacement (m, positive as the ends approach) and the posterior reaction (N,
/// positive in compression of the chord) of a fixture run.
pub fn evaluate(h: &History, fx: &RibFixture) -> Result<Vec<(f64, f64)>> {
    let col = |n: &str| h.column(n).ok_or_else(|| HbmError::Run(format!("no channel {n}")));
    let x = col("sensor/anterior/x")?;
    let f = col(&format!("spring/{}/force", fx.cell))?;
    let x0 = x.first().copied().unwrap_or(0.0);
    // the cell spring is in compression (negative force) when the rib pushes the posterior
    // pot back
    Ok(x.iter().zip(f).map(|(&xi, &fi)| (x0 - xi, -fi)).collect())
}
