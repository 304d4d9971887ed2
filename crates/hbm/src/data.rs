//! The occupant data file (`data/hbm/f50.toml`, `data/hbm/m50.toml`): every number the body
//! model is built from, with its source. Plain serde data; [`Anthropometry::load`] reads and
//! validates a file, naming the key of any bad value.
//!
//! Frames: a segment's own frame in the standing reference posture is x anterior, y to the
//! right, z down (the vehicle frame of an occupant facing forward). Right-side landmarks are
//! given (y > 0) and mirrored for the left. Lengths in m, angles in deg (`*_deg`), masses as
//! fractions of the body mass where the key says `fraction`.

use crate::error::{HbmError, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// Sex of the occupant (enters the lumbar risk curve and picks the data file).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Sex {
    Female,
    Male,
}

/// A whole occupant data file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Anthropometry {
    pub name: String,
    pub description: String,
    pub sex: Sex,
    /// Default age for the age-dependent risk curves (ribs, lumbar spine).
    pub age_years: f64,
    pub mass_kg: f64,
    pub stature_m: f64,
    /// Citation keys used in the file and their full references.
    pub sources: BTreeMap<String, String>,
    pub reference_subject: ReferenceSubject,
    pub segments: Segments,
    pub head: Head,
    pub pelvis: Pelvis,
    pub abdomen: Abdomen,
    pub spine: Spine,
    pub ribcage: RibCage,
    pub limbs: Limbs,
    pub tissue: Tissue,
    pub joints: Joints,
    pub contact: Contact,
}

/// The sample the segment table refers to: lengths scale by `stature_m / stature_m(ref)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceSubject {
    pub stature_m: f64,
    pub mass_kg: f64,
    pub source: String,
}

/// Inertial data of one segment (de Leva 1996, Table 4 layout).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentData {
    /// The landmarks the length is measured between (first = origin of `com`).
    pub endpoints: [String; 2],
    /// Fraction of the body mass.
    pub mass_fraction: f64,
    /// Length for the reference subject (m).
    pub length_m: f64,
    /// Centre of mass from the first endpoint, as a fraction of the length.
    pub com_fraction: f64,
    /// Radii of gyration about the segment's x (fore-aft), y (lateral) and z (longitudinal)
    /// axes, as fractions of the length.
    pub gyration_fraction: [f64; 3],
}

/// The segment table. Arms and legs are per side.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Segments {
    pub head_neck: SegmentData,
    pub upper_trunk: SegmentData,
    pub mid_trunk: SegmentData,
    pub lower_trunk: SegmentData,
    pub upper_arm: SegmentData,
    pub forearm: SegmentData,
    pub hand: SegmentData,
    pub thigh: SegmentData,
    pub shank: SegmentData,
    pub foot: SegmentData,
}

impl Segments {
    /// (name, data, count) of every entry (arms and legs twice).
    pub fn all(&self) -> [(&'static str, &SegmentData, u32); 10] {
        [
            ("head_neck", &self.head_neck, 1),
            ("upper_trunk", &self.upper_trunk, 1),
            ("mid_trunk", &self.mid_trunk, 1),
            ("lower_trunk", &self.lower_trunk, 1),
            ("upper_arm", &self.upper_arm, 2),
            ("forearm", &self.forearm, 2),
            ("hand", &self.hand, 2),
            ("thigh", &self.thigh, 2),
            ("shank", &self.shank, 2),
            ("foot", &self.foot, 2),
        ]
    }
}

/// Head and neck split and landmarks (head frame: Frankfort plane horizontal).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Head {
    /// Share of the head-neck segment mass in the head (the rest is the neck).
    pub head_fraction: f64,
    /// Head centre of gravity from the occipital condyles (OC joint), head frame (m).
    pub cg_from_oc_m: [f64; 3],
    /// Top of the head (vertex) from the occipital condyles, head frame (m).
    pub vertex_from_oc_m: [f64; 3],
    /// Contact ellipsoid: centre from the CG (head frame) and semi-axes (m).
    pub ellipsoid_centre_m: [f64; 3],
    pub semi_axes_m: [f64; 3],
    /// Neck contact ellipsoid semi-axes (m), centred on the neck link.
    pub neck_semi_axes_m: [f64; 3],
}

/// Pelvis landmarks, pelvis frame: origin at the mid-point of the hip joint centres (HJC),
/// standing orientation (anterior pelvic plane vertical).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pelvis {
    pub hip_joint_spacing_m: f64,
    /// Right anterior superior iliac spine (ASIS).
    pub asis_m: [f64; 3],
    pub pubic_symphysis_m: [f64; 3],
    /// Centre of the L5/S1 disc.
    pub l5s1_m: [f64; 3],
    /// Angle of the sacral endplate from horizontal, standing (deg).
    pub sacral_slope_deg: f64,
    /// Share of the lower-trunk segment mass carried by the pelvis body (the rest goes to the
    /// lumbar spine and the abdomen).
    pub mass_fraction_of_lower_trunk: f64,
    /// Buttock contact ellipsoid (right; mirrored): centre and semi-axes (m).
    pub buttock_centre_m: [f64; 3],
    pub buttock_semi_axes_m: [f64; 3],
    /// Anterior pelvis (lap-belt) ellipsoid below the ASIS: centre and semi-axes (m).
    pub anterior_centre_m: [f64; 3],
    pub anterior_semi_axes_m: [f64; 3],
    /// Semi-axes of the small ellipsoid modelling the iliac spine at each ASIS (m).
    pub asis_semi_axes_m: [f64; 3],
}

/// The abdominal contents (a rigid body hung from the pelvis and T12 by Kelvin elements).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Abdomen {
    /// Share of the mid-trunk mass in the abdomen (the lower-trunk remainder after pelvis
    /// and lumbar tissue goes there too).
    pub mass_fraction_of_mid_trunk: f64,
    /// Centre in the L3 vertebra frame (m) and contact ellipsoid semi-axes (m).
    pub centre_m: [f64; 3],
    pub semi_axes_m: [f64; 3],
    /// Kelvin elements to the pelvis and to T12 (each of four): stiffness (N/m), damping
    /// (N s/m).
    pub stiffness_n_per_m: f64,
    pub damping_n_s_per_m: f64,
}

/// One lumbar vertebra (body dimensions) and the disc below it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LumbarLevel {
    pub name: String,
    pub body_height_m: f64,
    /// Endplate width (lateral) and depth (antero-posterior) (m).
    pub width_m: f64,
    pub depth_m: f64,
    /// Height of the disc below this vertebra (m).
    pub disc_below_height_m: f64,
    /// Lumped soft-tissue mass carried by the vertebra (posterior muscles, share of the
    /// abdominal wall) (kg); taken from the lower-trunk segment.
    pub tissue_mass_fraction_of_lower_trunk: f64,
}

/// Spine geometry in the standing reference posture.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spine {
    /// L1 to L5.
    pub lumbar: Vec<LumbarLevel>,
    /// Height of the T12/L1 disc (m).
    pub t12_l1_disc_height_m: f64,
    /// Standing intervertebral flexion (deg, negative = extension = lordosis) of the joints
    /// T12/L1, L1/L2, L2/L3, L3/L4, L4/L5, L5/S1.
    pub lumbar_standing_flexion_deg: Vec<f64>,
    /// Posterior distance of the facet / posterior-element node from the body centre (m).
    pub posterior_element_m: f64,
    /// Height of each thoracic level T1..T12 (vertebral body plus the disc above) (m).
    pub thoracic_heights_m: Vec<f64>,
    /// Standing flexion of the joints T1/T2 .. T11/T12 (deg; positive = kyphosis).
    pub thoracic_standing_flexion_deg: Vec<f64>,
    /// C7/T1 joint to occipital condyles (m).
    pub neck_length_m: f64,
    /// Standing flexion of the neck link relative to T1 (deg; negative = lordosis).
    pub neck_standing_flexion_deg: f64,
}

/// Cross-section of a rib or cartilage: an elliptical section of outer height (superior-
/// inferior), thickness (inner-outer, in the rib plane) and cortical shell thickness
/// (absent = solid).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Section {
    pub height_m: f64,
    pub thickness_m: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cortical_m: Option<f64>,
}

/// Where a costal cartilage ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CartilageEnd {
    /// At the sternum (true ribs 1-7).
    Sternum,
    /// At the cartilage of the rib above (false ribs 8-10, the costal margin).
    CartilageAbove,
}

/// One rib (right; mirrored). Positions in the frame of its thoracic vertebra (origin at the
/// body centre), standing.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rib {
    pub level: u32,
    /// Largest lateral extent (m).
    pub half_breadth_m: f64,
    /// Fore-aft position of the costochondral junction (m).
    pub anterior_reach_m: f64,
    /// Lateral position of the costochondral junction (m).
    pub ccj_lateral_m: f64,
    /// Drop of the costochondral junction below the costovertebral joint (m).
    pub drop_m: f64,
    /// Posterior extent of the rib angle behind the vertebral body centre (m).
    pub posterior_m: f64,
    /// Beam elements along the bony rib.
    pub elements: u32,
    pub section: Section,
    /// Costal cartilage (absent for the floating ribs 11-12).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cartilage: Option<Cartilage>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cartilage {
    pub to: CartilageEnd,
    pub elements: u32,
    pub section: Section,
    /// `true`: the cartilage is one pin-jointed axial link (stiffness `E A / L`, no bending)
    /// instead of a chain of `elements` beams. A false rib joins the middle inner node of the
    /// cartilage above, or its far end when it has none (one beam or an axial link).
    #[serde(default)]
    pub axial_only: bool,
}

/// The sternum (a rigid body) in the frame of T1..T12 as placed in the thorax.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sternum {
    /// Thoracic level (1-12) whose height the jugular notch is at.
    pub jugular_level: f64,
    /// Distance of the jugular notch anterior of that vertebral body centre (m).
    pub jugular_anterior_m: f64,
    /// Jugular notch to xiphoid (m).
    pub length_m: f64,
    /// Angle of the sternum (jugular notch to xiphoid, xiphoid forward) to the mean axis of
    /// the thoracic vertebrae it spans (deg): the sternum angle of the standing posture when
    /// that axis is vertical.
    pub inclination_deg: f64,
    /// Mass of sternum plus the anterior chest wall carried by it (fraction of upper trunk).
    pub mass_fraction_of_upper_trunk: f64,
    /// Contact ellipsoid semi-axes (m) (airbag, steering wheel), centred half its thickness
    /// in front of the sternum mid-point.
    pub semi_axes_m: [f64; 3],
}

/// The rib cage: ribs, sternum, soft tissue carried by the rib nodes, intercostal links and
/// the thoracic viscera.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RibCage {
    pub ribs: Vec<Rib>,
    pub sternum: Sternum,
    /// Costovertebral joint offset from the vertebral body centre (right side) (m).
    pub costovertebral_m: [f64; 3],
    /// Share of the upper- plus mid-trunk mass carried by the rib and cartilage nodes
    /// (chest-wall muscle, fat, skin, part of the lungs).
    pub wall_mass_fraction_of_thorax: f64,
    /// Rotary inertia added per rib node as `m r^2` with this radius (m), for the stable step
    /// of the rib beams (rotary inertia scaling).
    pub rotary_radius_m: f64,
    /// Intercostal links between neighbouring ribs: axial stiffness (N/m) and damping (N s/m).
    pub intercostal_stiffness_n_per_m: f64,
    pub intercostal_damping_n_s_per_m: f64,
    /// Thoracic viscera as Kelvin elements between the sternum and the spine: total stiffness
    /// (N/m) and damping (N s/m) over `viscera_links` parallel elements.
    pub viscera_stiffness_n_per_m: f64,
    pub viscera_damping_n_s_per_m: f64,
    pub viscera_links: u32,
}

/// Limb and shoulder landmarks and the seated limb posture.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Limbs {
    /// Right shoulder joint centre in the T1 frame (m).
    pub shoulder_m: [f64; 3],
    /// Right sterno-clavicular joint (medial end of the shoulder girdle) in the T1 frame (m).
    pub sternoclavicular_m: [f64; 3],
    /// Shoulder girdle (clavicle, scapula, shoulder muscles) mass per side, fraction of the
    /// upper trunk.
    pub girdle_mass_fraction_of_upper_trunk: f64,
    /// Clavicle / shoulder contact ellipsoid semi-axes (m), centred between the two joints.
    pub girdle_semi_axes_m: [f64; 3],
    /// Seated arm posture: upper arm flexion from the torso axis and elbow flexion (deg).
    pub upper_arm_flexion_deg: f64,
    pub elbow_flexion_deg: f64,
    /// Heel (the foot segment's first endpoint) relative to the ankle joint, foot frame (m).
    pub heel_from_ankle_m: [f64; 3],
    /// Segment contact ellipsoids: semi-axes as fractions of the segment length (x, y) and
    /// half the length (z).
    pub limb_radius_fraction: f64,
}

/// An isotropic material (Pa, kg/m^3).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    pub young_pa: f64,
    pub poisson: f64,
    pub density_kg_m3: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tissue {
    pub cortical_bone: Material,
    pub costal_cartilage: Material,
    pub trabecular_bone: Material,
    pub intervertebral_disc: Material,
    /// Posterior elements (pedicles) as stiff bars: area (m^2) in cortical bone.
    pub pedicle_area_m2: f64,
    /// Facet contact (compression between the posterior nodes of neighbouring vertebrae) and
    /// posterior ligaments (tension): stiffness (N/m) and the slack of the ligaments (m).
    pub facet_stiffness_n_per_m: f64,
    pub ligament_stiffness_n_per_m: f64,
    pub ligament_slack_m: f64,
}

/// Characteristic of one rotational axis of a joint: linear stiffness (N m/rad), damping
/// (N m s/rad) and range limits (deg).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointAxis {
    pub stiffness_nm_per_rad: f64,
    pub damping_nm_s_per_rad: f64,
    /// [min, max] (deg) about the axis, relative to the positioned posture.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limits_deg: Option<[f64; 2]>,
    /// Flexion/extension characteristic `[[angle_deg, moment_nm], ...]` (flexion positive,
    /// extension negative; increasing angles, through (0, 0), non-decreasing moments). With
    /// it the joint becomes a per-axis (Cardan) joint in the parent segment's frame: this
    /// curve on flexion/extension, `stiffness_nm_per_rad` on lateral bending and axial
    /// rotation, `limits_deg` as flexion/extension stops.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flexion_curve: Option<Vec<[f64; 2]>>,
}

/// Joint characteristics.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Joints {
    /// Translational penalty stiffness holding joint points together (N/m).
    pub penalty_stiffness_n_per_m: f64,
    pub penalty_damping_n_s_per_m: f64,
    pub head_neck: JointAxis,
    pub neck_t1: JointAxis,
    pub thoracic: JointAxis,
    pub girdle: JointAxis,
    pub shoulder: JointAxis,
    pub elbow: JointAxis,
    pub hip: JointAxis,
    pub knee: JointAxis,
    pub ankle: JointAxis,
    /// Postural muscle tone between T12 and the pelvis (holds the seated posture).
    pub trunk_tone: JointAxis,
}

/// A force-penetration law of a flesh contact (N vs m, piecewise linear) with damping.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FleshLaw {
    pub points: Vec<[f64; 2]>,
    pub damping_ratio: f64,
    pub friction: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Contact {
    /// Back contact ellipsoids on T3, T7 and T11: centre behind the vertebral body centre
    /// (m) and semi-axes (m).
    pub back_offset_m: f64,
    pub back_semi_axes_m: [f64; 3],
    /// Knee ellipsoid semi-axes (m), at the knee joint on the shank.
    pub knee_semi_axes_m: [f64; 3],
    /// Thickness of the flesh over the rib cage where the belt loads it (m).
    pub chest_flesh_m: f64,
    pub chest: FleshLaw,
    pub pelvis: FleshLaw,
    pub head: FleshLaw,
}

impl Anthropometry {
    /// Read and validate a data file.
    pub fn load(path: &Path) -> Result<Anthropometry> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| HbmError::Parse { file: file.clone(), message: format!("cannot read: {e}") })?;
        Anthropometry::from_toml_str(&text, &file)
    }

    /// Parse and validate; `file` names the source in messages.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Anthropometry> {
        let a: Anthropometry = toml::from_str(text)
            .map_err(|e| HbmError::Parse { file: file.to_string(), message: e.to_string() })?;
        crate::validate::check(&a, file)?;
        Ok(a)
    }

    /// Length scale of the segment table: stature / reference stature.
    pub fn length_scale(&self) -> f64 {
        self.stature_m / self.reference_subject.stature_m
    }
}
