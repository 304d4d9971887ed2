//! The run summary: printed as a table, written to `summary.json` and printed with `--json`.

use super::peaks::{excursions, restraint_peaks, ChannelPeak, Excursion, Peak};
use crate::output::{num, print_table};
use serde::Serialize;
use solver::mass_scaling::ScaleReport;
use solver::output::record::Recorder;
use solver::output::History;
use solver::run::SettleReport;
use solver::Summary;
use std::path::Path;

/// One output set as written.
#[derive(Serialize)]
pub struct SetOut {
    pub name: String,
    pub kind: &'static str,
    pub entities: usize,
    pub samples: usize,
    pub rate_hz: f64,
}

/// The run summary printed and written to `summary.json`.
#[derive(Serialize)]
pub struct SummaryOut {
    pub model: String,
    pub steps: u64,
    pub dt_s: f64,
    pub dt_stable_s: f64,
    pub dt_controlled_by: String,
    pub t_end_s: f64,
    pub energy_ratio: f64,
    pub added_mass_kg: f64,
    pub total_mass_kg: f64,
    pub samples: u64,
    pub settle_steps: u64,
    pub kinetic_j: f64,
    pub internal_j: f64,
    pub contact_j: f64,
    pub damping_j: f64,
    pub hourglass_j: f64,
    pub external_work_j: f64,
    /// Energy stored at t = 0 (pretensioned elements, the settled state).
    pub stored_energy_j: f64,
    pub wall_s: f64,
    pub status: &'static str,
    pub message: String,
    /// Things to know about the result (e.g. a large added mass).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
    pub csv: String,
    pub hdf5: String,
    /// `[settle]`: converged or not, residual kinetic energy and loads per body.
    pub settle: Option<SettleReport>,
    /// `dt_mass_scaling`: added mass and rotary inertia per element family and part.
    pub mass_scaling: Option<ScaleReport>,
    /// Peaks of the restraint channels.
    pub restraint_peaks: Vec<Peak>,
    /// Excursions of the position sensors.
    pub excursions: Vec<Excursion>,
    /// Peak, maximum and minimum (with their times) of every channel (also `peaks.json`).
    pub peaks: Vec<ChannelPeak>,
    pub sets: Vec<SetOut>,
    pub animation_frames: usize,
    pub channel_set: Option<String>,
    /// Every file written.
    pub files: Vec<String>,
    /// The injury report (`--evaluate`).
    pub injury: Option<serde_json::Value>,
    pub notes: Vec<String>,
}

/// Element channels per sample above which the summary suggests output sets.
const MANY_ELEMENT_CHANNELS: usize = 2000;

impl SummaryOut {
    pub fn new(
        model: &Path,
        out: &Path,
        s: &Summary,
        hist: &History,
        rec: &Recorder,
        wall: f64,
        message: String,
    ) -> SummaryOut {
        let e = &s.energies;
        let dir = |f: &str| out.join(f).display().to_string();
        let element_channels = hist
            .channels
            .iter()
            .filter(|c| ["spring/", "bar/", "cable/", "beam/", "hex/"].iter().any(|p| c.name.starts_with(p)))
            .count();
        let mut notes = Vec::new();
        if element_channels > MANY_ELEMENT_CHANNELS {
            notes.push(format!(
                "[output] elements = true wrote {element_channels} element channels per sample to history.csv; \
                 set elements = false and record what you need with [[output.sets]] (HDF5, compressed)"
            ));
        }
        if let Some(r) = &s.settle {
            if !r.settled {
                notes.push(format!("settling {}", r.reason));
            }
        }
        if let Some(m) = &s.mass_scaling {
            for u in &m.unreachable {
                notes.push(format!("mass scaling cannot raise the step of {u}"));
            }
        }
        SummaryOut {
            model: model.display().to_string(),
            steps: s.steps,
            dt_s: s.dt,
            dt_stable_s: s.dt_stable,
            dt_controlled_by: s.dt_controlling.clone(),
            t_end_s: s.t_end,
            energy_ratio: s.energy_ratio,
            added_mass_kg: s.added_mass,
            total_mass_kg: s.total_mass,
            samples: s.samples,
            settle_steps: s.settle_steps,
            kinetic_j: e.kinetic,
            internal_j: e.internal,
            contact_j: e.contact,
            damping_j: e.damping,
            hourglass_j: e.hourglass,
            external_work_j: e.external_work,
            stored_energy_j: s.stored_energy,
            wall_s: wall,
            status: if s.unstable.is_none() { "completed" } else { "unstable" },
            message,
            warnings: s.warnings.clone(),
            csv: dir("history.csv"),
            hdf5: dir("history.h5"),
            settle: s.settle.clone(),
            mass_scaling: s.mass_scaling.clone(),
            restraint_peaks: restraint_peaks(hist),
            excursions: excursions(hist),
            peaks: vec![],
            sets: rec
                .specs
                .iter()
                .zip(&rec.sets)
                .map(|(sp, r)| SetOut {
                    name: sp.name.clone(),
                    kind: sp.kind.keyword(),
                    entities: sp.idx.len(),
                    samples: r.len(),
                    rate_hz: sp.rate,
                })
                .collect(),
            animation_frames: rec.animation.as_ref().map_or(0, |a| a.1.len()),
            channel_set: None,
            files: vec![],
            injury: None,
            notes,
        }
    }
}

pub fn print(s: &SummaryOut) {
    let mut rows: Vec<(String, String, &str)> = vec![
        ("status".into(), s.status.to_string(), ""),
        ("steps".into(), s.steps.to_string(), ""),
        ("time step".into(), num(s.dt_s), "s"),
        ("stable step (critical)".into(), num(s.dt_stable_s), "s"),
        ("step limited by".into(), s.dt_controlled_by.clone(), ""),
        ("end time".into(), num(s.t_end_s), "s"),
        // 5 digits: a drift of 1e-4 matters here
        ("energy ratio".into(), plot::sig(s.energy_ratio, 5), ""),
        ("added mass".into(), num(s.added_mass_kg), "kg"),
        ("total mass".into(), num(s.total_mass_kg), "kg"),
    ];
    if let Some(m) = &s.mass_scaling {
        rows.push(("added rotary inertia".into(), num(m.added_inertia_kg_m2), "kg m^2"));
        for g in &m.groups {
            let who = match &g.part {
                Some(p) => format!("  {} part {p}", g.family),
                None => format!("  {}", g.family),
            };
            rows.push((
                who,
                format!("+{} kg on {} nodes (+{} kg m^2)", num(g.mass_kg), g.nodes, num(g.inertia_kg_m2)),
                "",
            ));
        }
    }
    if let Some(r) = &s.settle {
        rows.push(("settled".into(), if r.settled { "yes".into() } else { "NO".into() }, ""));
        rows.push(("  settling time".into(), format!("{} of {}", num(r.time_s), num(r.duration_s)), "s"));
        rows.push((
            "  residual kinetic energy".into(),
            format!("{} ({} of peak)", num(r.kinetic_j), num(r.kinetic_ratio)),
            "J",
        ));
        for b in &r.bodies {
            let ratio = b.force_ratio.map_or(String::new(), |x| format!(" ({} % of weight)", num(100.0 * x)));
            rows.push((
                format!("  residual force, body {} {}", b.id, b.name),
                format!("{}{ratio}", num(b.force_n)),
                "N",
            ));
        }
    }
    for (label, v, u) in [
        ("kinetic energy", s.kinetic_j, "J"),
        ("internal energy", s.internal_j, "J"),
        ("contact energy", s.contact_j, "J"),
        ("damping energy", s.damping_j, "J"),
        ("hourglass energy", s.hourglass_j, "J"),
        ("external work", s.external_work_j, "J"),
        ("stored at t = 0", s.stored_energy_j, "J"),
    ] {
        rows.push((label.into(), num(v), u));
    }
    for p in &s.restraint_peaks {
        rows.push((
            format!("peak {}", p.channel),
            format!("{} at {} ms", num(p.peak), num(p.time_s * 1e3)),
            unit_of(&p.unit),
        ));
    }
    for e in &s.excursions {
        let [x, y, z] = e.peak_xyz_m;
        rows.push((
            format!("excursion {}", e.sensor),
            format!(
                "{} (x {}, y {}, z {}) at {} ms",
                num(e.peak_m),
                num(x),
                num(y),
                num(z),
                num(e.time_s * 1e3)
            ),
            "m",
        ));
    }
    rows.push(("samples".into(), s.samples.to_string(), ""));
    for set in &s.sets {
        rows.push((
            format!("set {}", set.name),
            format!("{} {} x {} samples at {} Hz", set.entities, set.kind, set.samples, num(set.rate_hz)),
            "",
        ));
    }
    if s.animation_frames > 0 {
        rows.push(("animation frames".into(), s.animation_frames.to_string(), ""));
    }
    rows.push(("wall time".into(), num(s.wall_s), "s"));
    for f in &s.files {
        rows.push(("wrote".into(), f.clone(), ""));
    }
    let rows: Vec<(&str, String, &str)> = rows.iter().map(|(a, b, c)| (a.as_str(), b.clone(), *c)).collect();
    print_table(&format!("solve {}", s.model), &rows);
    if !s.message.is_empty() {
        outln!("  {}", s.message);
    }
    for w in &s.warnings {
        outln!("  warning: {w}");
    }
    for n in &s.notes {
        outln!("  note: {n}");
    }
}

fn unit_of(u: &str) -> &'static str {
    match u {
        "N" => "N",
        "m" => "m",
        "Pa" => "Pa",
        _ => "",
    }
}
