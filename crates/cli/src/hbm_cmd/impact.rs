//! `crashkit hbm impact`: a rigid cylindrical impactor against the body.

use super::{hbm_err, simulate_until, stop_status};
use crate::error::{write_error, CliError, CliResult};
use crate::output::{print_json, print_table};
use crate::results;
use clap::Args;
use results_dir::{Clash, Status};
use serde::Serialize;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct ImpactArgs {
    /// Occupant: F50, M50, or the path of an occupant data file.
    #[arg(long)]
    pub occupant: String,
    /// Region hit: thorax, abdomen, pelvis or head.
    #[arg(long)]
    pub region: String,
    /// Impactor mass (kg), e.g. 23.4 for the Kroell thorax hub.
    #[arg(long)]
    pub mass_kg: f64,
    /// Impact speed (m/s), e.g. 4.3 or 6.7.
    #[arg(long)]
    pub speed_m_s: f64,
    /// Impactor face diameter (m), e.g. 0.152.
    #[arg(long)]
    pub diameter_m: f64,
    /// Impact point offset along z from the region's centre (m, down positive).
    #[arg(long, default_value_t = 0.0)]
    pub offset_m: f64,
    /// Direction from straight frontal (deg): 0 frontal, 90 from the occupant's right side.
    #[arg(long, default_value_t = 0.0)]
    pub angle_deg: f64,
    /// Seat the body in the SOTA seat (gravity-settled, no belt or airbag) instead of
    /// free-standing.
    #[arg(long)]
    pub seated: bool,
    /// Simulated time (ms).
    #[arg(long, default_value_t = 60.0)]
    pub t_end_ms: f64,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
    /// Print one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct ImpactOut {
    occupant: String,
    region: String,
    mass_kg: f64,
    speed_m_s: f64,
    diameter_m: f64,
    angle_deg: f64,
    peak_force_n: f64,
    peak_deflection_m: f64,
    t_peak_s: f64,
    status: &'static str,
    message: String,
    curve_csv: String,
}

pub fn run(a: ImpactArgs) -> CliResult {
    let occ = hbm::spec::occupant(&a.occupant).map_err(hbm_err)?;
    let region = hbm::impact::Region::parse(&a.region).ok_or_else(|| {
        CliError::input(format!(
            "--region: unknown region `{}` (expected thorax, abdomen, pelvis or head)",
            a.region
        ))
    })?;
    if !(a.t_end_ms > 0.0 && a.t_end_ms <= 500.0) {
        return Err(CliError::input(format!("--t-end-ms must be in (0, 500], got {}", a.t_end_ms)));
    }
    let spec = hbm::impact::ImpactSpec {
        region,
        mass_kg: a.mass_kg,
        speed_m_s: a.speed_m_s,
        diameter_m: a.diameter_m,
        offset_m: a.offset_m,
        angle_deg: a.angle_deg,
        t_end_s: a.t_end_ms * 1e-3,
        seated: a.seated,
    };
    let seat = hbm::spec::restraint("sota").map_err(hbm_err)?;
    let im = hbm::impact::assemble_impact(&occ, &spec, seat).map_err(hbm_err)?;
    let rd = results::open(&a.out, &Clash::new().folder("--out", &a.out, FILES))?;
    let head = serde_json::json!({ "occupant": occ.name, "region": a.region });
    rd.write_summary(Status::Running, &head)?;
    let model_path = rd.file("model.toml");
    let text = im.model.to_toml_string().map_err(|e| CliError::runtime(e.to_string()))?;
    std::fs::write(&model_path, text).map_err(|e| write_error(&model_path, e))?;
    let run = simulate_until(&im.model, &mut |_, _| {})?;
    let (status, message) = stop_status(&run.summary)?;
    let r = hbm::impact::evaluate_impact(&run.history, &im, a.mass_kg).map_err(hbm_err)?;
    let csv = rd.file("force_deflection.csv");
    let mut s = String::from("deflection_m,force_n\n");
    for (d, f) in &r.curve {
        s.push_str(&format!("{d},{f}\n"));
    }
    std::fs::write(&csv, s).map_err(|e| write_error(&csv, e))?;
    let out = ImpactOut {
        occupant: occ.name.clone(),
        region: a.region.clone(),
        mass_kg: a.mass_kg,
        speed_m_s: a.speed_m_s,
        diameter_m: a.diameter_m,
        angle_deg: a.angle_deg,
        peak_force_n: r.peak_force_n,
        peak_deflection_m: r.peak_deflection_m,
        t_peak_s: r.t_peak_s,
        status: status.as_str(),
        message: message.clone(),
        curve_csv: rd.final_path("force_deflection.csv").display().to_string(),
    };
    let fields =
        serde_json::to_value(&out).map_err(|e| CliError::runtime(format!("cannot encode JSON: {e}")))?;
    let finished = results::finish(rd, status, &fields);
    if a.json {
        print_json(&out)?;
    } else {
        let rows = [
            ("status", out.status.to_string(), ""),
            ("peak force", plot::Quantity::Measure.format(out.peak_force_n), "N"),
            ("peak deflection", plot::Quantity::Measure.format(out.peak_deflection_m * 1000.0), "mm"),
            ("time of peak force", plot::Quantity::Time.format(out.t_peak_s * 1000.0), "ms"),
            ("force-deflection", out.curve_csv.clone(), ""),
        ];
        print_table(
            &format!(
                "hbm impact {} {} {} kg at {} m/s",
                out.occupant, out.region, out.mass_kg, out.speed_m_s
            ),
            &rows,
        );
    }
    finished?;
    match status {
        Status::Unstable => Err(CliError::unstable(message)),
        _ => Ok(()),
    }
}

/// Top-level names `hbm impact` writes in its results folder (besides summary.json).
const FILES: [&str; 2] = ["model.toml", "force_deflection.csv"];
