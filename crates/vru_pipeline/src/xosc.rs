//! OpenSCENARIO 1.0 export of one simulated case, for replay in esmini or any other
//! OpenSCENARIO player: both parties follow their simulated trajectories as timed
//! polylines (`FollowTrajectoryAction`, absolute timing, `followingMode="position"`), so
//! the replay shows exactly what crashkit computed (including the system's braking or
//! evasion). There is no road network (`RoadNetwork` is empty: world coordinates only);
//! sight obstructions are exported as `MiscObject`s of category `obstacle`.
//!
//! Entity reference points are the centres of the bounding boxes (`BoundingBox/Center` at
//! x = y = 0), as in crashkit's ground frame (spec Section 1.3.1).

use crate::scenario::{Case, RoadUser};
use crate::sim::TraceSample;
use std::fmt::Write;

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

fn world(x: f64, y: f64, h: f64) -> String {
    format!("<WorldPosition x=\"{x:.4}\" y=\"{y:.4}\" z=\"0\" h=\"{h:.6}\" p=\"0\" r=\"0\"/>")
}

fn bbox(l: f64, w: f64, h: f64) -> String {
    format!(
        "<BoundingBox><Center x=\"0\" y=\"0\" z=\"{:.3}\"/><Dimensions width=\"{w:.3}\" length=\"{l:.3}\" height=\"{h:.3}\"/></BoundingBox>",
        h / 2.0
    )
}

fn trajectory_action(name: &str, pts: &[(f64, f64, f64, f64)]) -> String {
    let mut s = String::new();
    let _ = write!(
        s,
        "<PrivateAction><RoutingAction><FollowTrajectoryAction><Trajectory name=\"{name}\" closed=\"false\"><ParameterDeclarations/><Shape><Polyline>"
    );
    for (t, x, y, h) in pts {
        let _ = write!(s, "<Vertex time=\"{t:.4}\"><Position>{}</Position></Vertex>", world(*x, *y, *h));
    }
    s.push_str(
        "</Polyline></Shape></Trajectory><TimeReference><Timing domainAbsoluteRelative=\"absolute\" scale=\"1\" offset=\"0\"/></TimeReference>\
         <TrajectoryFollowingMode followingMode=\"position\"/></FollowTrajectoryAction></RoutingAction></PrivateAction>",
    );
    s
}

const START: &str = "<StartTrigger><ConditionGroup><Condition name=\"start\" delay=\"0\" conditionEdge=\"none\"><ByValueCondition><SimulationTimeCondition value=\"0\" rule=\"greaterThan\"/></ByValueCondition></Condition></ConditionGroup></StartTrigger>";

/// The OpenSCENARIO document of `case` replaying `trace`, sampled every `sample_dt` \[s\];
/// `label` goes into the file header's description (e.g. "treatment"), `date` into its
/// `date` attribute (an ISO 8601 date-time, e.g. `2026-12-18T17:34:51Z`: when the file
/// was written).
pub fn export(case: &Case, trace: &[TraceSample], sample_dt: f64, label: &str, date: &str) -> String {
    let mut picked: Vec<&TraceSample> = Vec::new();
    let mut next = f64::NEG_INFINITY;
    for (i, s) in trace.iter().enumerate() {
        if s.t >= next - 1e-9 || i + 1 == trace.len() {
            picked.push(s);
            next = s.t + sample_dt;
        }
    }
    let vut: Vec<_> = picked.iter().map(|s| (s.t, s.vut.pos.x, s.vut.pos.y, s.vut.heading)).collect();
    let vru: Vec<_> = picked.iter().map(|s| (s.t, s.vru.x, s.vru.y, s.vru.heading)).collect();
    let t_end = picked.last().map_or(0.0, |s| s.t);
    let (vl, vw) = (case.vut_footprint.length_m, case.vut_footprint.width_m);
    let (rl, rw) = (case.vru_footprint.length_m, case.vru_footprint.width_m);
    let mut x = String::new();
    x.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<OpenSCENARIO>\n");
    let _ = writeln!(
        x,
        "<FileHeader revMajor=\"1\" revMinor=\"0\" date=\"{}\" description=\"crashkit case {} ({}, {})\" author=\"crashkit\"/>",
        esc(date),
        esc(&case.id),
        esc(&case.use_case),
        esc(label)
    );
    x.push_str("<ParameterDeclarations/>\n<CatalogLocations/>\n<RoadNetwork/>\n<Entities>\n");
    let _ = writeln!(
        x,
        "<ScenarioObject name=\"Ego\"><Vehicle name=\"VuT\" vehicleCategory=\"car\"><ParameterDeclarations/>{}\
         <Performance maxSpeed=\"70\" maxAcceleration=\"10\" maxDeceleration=\"10\"/><Axles>\
         <FrontAxle maxSteering=\"0.6\" wheelDiameter=\"0.7\" trackWidth=\"1.6\" positionX=\"{:.3}\" positionZ=\"0.35\"/>\
         <RearAxle maxSteering=\"0\" wheelDiameter=\"0.7\" trackWidth=\"1.6\" positionX=\"{:.3}\" positionZ=\"0.35\"/></Axles>\
         <Properties/></Vehicle></ScenarioObject>",
        bbox(vl, vw, 1.72),
        0.3 * vl,
        -0.25 * vl
    );
    match case.road_user {
        RoadUser::Pedestrian => {
            let _ = writeln!(
                x,
                "<ScenarioObject name=\"VRU\"><Pedestrian name=\"pedestrian\" model=\"EPTa\" mass=\"75\" pedestrianCategory=\"pedestrian\">\
                 <ParameterDeclarations/>{}<Properties/></Pedestrian></ScenarioObject>",
                bbox(rl, rw, 1.80)
            );
        }
        RoadUser::Cyclist => {
            let _ = writeln!(
                x,
                "<ScenarioObject name=\"VRU\"><Vehicle name=\"cyclist\" vehicleCategory=\"bicycle\"><ParameterDeclarations/>{}\
                 <Performance maxSpeed=\"15\" maxAcceleration=\"5\" maxDeceleration=\"8\"/><Axles>\
                 <FrontAxle maxSteering=\"0.5\" wheelDiameter=\"0.7\" trackWidth=\"0.1\" positionX=\"0.55\" positionZ=\"0.35\"/>\
                 <RearAxle maxSteering=\"0\" wheelDiameter=\"0.7\" trackWidth=\"0.1\" positionX=\"-0.55\" positionZ=\"0.35\"/></Axles>\
                 <Properties/></Vehicle></ScenarioObject>",
                bbox(rl, rw, 1.75)
            );
        }
    }
    let mut obstacles = Vec::new();
    for (i, o) in case.obstructions.iter().enumerate() {
        let (x0, x1, y0, y1) = o.bounds();
        let name = format!("SO{i}");
        let _ = writeln!(
            x,
            "<ScenarioObject name=\"{name}\"><MiscObject name=\"sight_obstruction\" miscObjectCategory=\"obstacle\" mass=\"1000\">\
             <ParameterDeclarations/>{}<Properties/></MiscObject></ScenarioObject>",
            bbox(x1 - x0, y1 - y0, 2.0)
        );
        obstacles.push((name, 0.5 * (x0 + x1), 0.5 * (y0 + y1)));
    }
    x.push_str("</Entities>\n<Storyboard>\n<Init><Actions>\n");
    let first = |v: &[(f64, f64, f64, f64)]| v.first().copied().unwrap_or((0.0, 0.0, 0.0, 0.0));
    for (name, v) in [("Ego", &vut), ("VRU", &vru)] {
        let p = first(v);
        let _ = writeln!(
            x,
            "<Private entityRef=\"{name}\"><PrivateAction><TeleportAction><Position>{}</Position></TeleportAction></PrivateAction></Private>",
            world(p.1, p.2, p.3)
        );
    }
    for (name, cx, cy) in &obstacles {
        let _ = writeln!(
            x,
            "<Private entityRef=\"{name}\"><PrivateAction><TeleportAction><Position>{}</Position></TeleportAction></PrivateAction></Private>",
            world(*cx, *cy, 0.0)
        );
    }
    x.push_str("</Actions></Init>\n<Story name=\"crashkit_case\"><Act name=\"replay\">\n");
    for (name, v) in [("Ego", &vut), ("VRU", &vru)] {
        let _ = writeln!(
            x,
            "<ManeuverGroup maximumExecutionCount=\"1\" name=\"{name}_group\"><Actors selectTriggeringEntities=\"false\"><EntityRef entityRef=\"{name}\"/></Actors>\
             <Maneuver name=\"{name}_maneuver\"><Event name=\"{name}_event\" priority=\"overwrite\"><Action name=\"{name}_trajectory\">{}</Action>{START}</Event></Maneuver></ManeuverGroup>",
            trajectory_action(&format!("{name}_path"), v)
        );
    }
    let _ = writeln!(x, "{START}</Act></Story>");
    let _ = writeln!(
        x,
        "<StopTrigger><ConditionGroup><Condition name=\"end\" delay=\"0\" conditionEdge=\"rising\"><ByValueCondition>\
         <SimulationTimeCondition value=\"{:.3}\" rule=\"greaterThan\"/></ByValueCondition></Condition></ConditionGroup></StopTrigger>",
        t_end + 0.5
    );
    x.push_str("</Storyboard>\n</OpenSCENARIO>\n");
    x
}
