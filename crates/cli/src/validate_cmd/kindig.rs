//! Kindig (2009) isolated-rib A-P bending on the body model: each left rib 2-10 of the
//! generated rib cage in the `hbm::rib_fixture` (pots pinned about the rib-plane normal, the
//! posterior pot on a load cell, the anterior one driven towards it at 1 m/s after a 5 ms
//! ramp, as the test and the case's loading curve). Displacement is the anterior pot's
//! travel, force the posterior reaction.

use super::kent::loading_branch;
use super::JobOut;
use hbm::rib_fixture::{assemble, evaluate, RibBending};
use hbm::Anthropometry;
use rating::report::ModelCurve;
use rating::validation::Case;

/// Drive speed and ramp of the anterior pot (case.toml, set-up "rib_bending").
pub const SPEED_M_S: f64 = 1.0;
pub const RAMP_S: f64 = 0.005;

/// Bend rib `level` (left side, as the catalogue's set-up) over the channel's interval.
pub fn run(occ: &Anthropometry, case: &Case, level: u32) -> Result<JobOut, String> {
    let name = format!("rib{level}");
    let ch = case.channel(&name).ok_or_else(|| format!("kindig2009 has no channel '{name}'"))?;
    // travel: the channel's interval with 25 % margin, after the ramp's half-speed lag
    let t_end_s = 0.5 * RAMP_S + 1.25 * ch.interval.1 / SPEED_M_S;
    let spec = RibBending { level, side: 1, speed_m_s: SPEED_M_S, ramp_s: RAMP_S, t_end_s };
    let mut fx = assemble(occ, &spec).map_err(|e| e.to_string())?;
    fx.model.title = format!("{} Kindig 2009 rib {level} A-P bending", occ.name);
    let run = crate::hbm_cmd::simulate_until(&fx.model, &mut |_, _| {}).map_err(|e| e.message)?;
    if let Some(u) = &run.summary.unstable {
        return Err(format!("unstable at t = {:.4} s: {}", u.time, u.message));
    }
    let curve = evaluate(&run.history, &fx).map_err(|e| e.to_string())?;
    let (x, y) = loading_branch(&curve);
    if x.len() < 2 {
        return Err(format!("rib {level} never loaded the load cell"));
    }
    let peak = y.iter().copied().fold(0.0_f64, f64::max);
    let notes = vec![format!(
        "kindig2009/{name}: peak {peak:.0} N over {:.1} mm; {:.2} s CPU",
        x.last().copied().unwrap_or(0.0) * 1e3,
        run.cpu_s
    )];
    Ok(JobOut {
        curves: vec![ModelCurve { case: "kindig2009".into(), channel: name, x, y }],
        notes,
        picture: None,
        cpu_s: run.cpu_s,
    })
}
