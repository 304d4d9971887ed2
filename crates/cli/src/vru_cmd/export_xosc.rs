//! `crashkit vru export-xosc`: one case of a study as OpenSCENARIO 1.0. The case is named
//! by its id (the `case_id` column of `cases.csv`) within the study given by `--demo`,
//! `--config` or `--results DIR` (whose summary.json holds the configuration); cases are
//! regenerated deterministically, so the exported run is the one in the results.

use super::study_input::{input_err, load_cases, load_config};
use crate::error::{CliError, CliResult};
use crate::output::{print_json, print_table};
use crate::{budget, results};
use clap::{Args, ValueEnum};
use results_dir::Clash;
use std::path::PathBuf;
use vru_pipeline::sim::{Arm, Study};
use vru_pipeline::{batch, xosc};

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Which {
    /// The run without the system.
    Baseline,
    /// The run with the system (the study's treatment).
    Treatment,
    /// The study's `[comparison]` variant.
    Comparison,
}

impl Which {
    pub fn arm(self) -> Arm {
        match self {
            Which::Baseline => Arm::Baseline,
            Which::Treatment => Arm::Treatment,
            Which::Comparison => Arm::Comparison,
        }
    }

    pub fn label(self) -> &'static str {
        match self {
            Which::Baseline => "baseline",
            Which::Treatment => "treatment",
            Which::Comparison => "comparison",
        }
    }
}

#[derive(Args, Debug)]
pub struct ExportArgs {
    /// Case id, e.g. P-CRwSO-000012.
    #[arg(long)]
    pub case: String,
    /// Take the study from this Demo's built-in configuration (2, 3 or 4) instead of
    /// --config or --results.
    #[arg(long, conflicts_with_all = ["config", "results"])]
    pub demo: Option<u8>,
    /// Take the study from this configuration file (TOML, the layout of `vru simulate
    /// --config`) instead of --demo or --results.
    #[arg(long, conflicts_with = "results")]
    pub config: Option<PathBuf>,
    /// Results folder of `vru simulate` (its summary.json gives the configuration).
    #[arg(long)]
    pub results: Option<PathBuf>,
    /// Reconstructed cases (when the case comes from such a file).
    #[arg(long)]
    pub cases: Option<PathBuf>,
    /// Which run to replay.
    #[arg(long, value_enum, default_value = "treatment")]
    pub run: Which,
    /// Trajectory sampling interval (s).
    #[arg(long, default_value_t = 0.05)]
    pub sample_s: f64,
    /// Output file (.xosc).
    #[arg(long)]
    pub out: PathBuf,
    /// Print one JSON object (file written, collision, collision speed, duration) instead
    /// of the table.
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: ExportArgs) -> CliResult {
    if !(a.sample_s.is_finite() && a.sample_s > 0.0) {
        return Err(CliError::input(format!("--sample-s {}: expected > 0", a.sample_s)));
    }
    Clash::new()
        .inputs("--config", a.config.iter())
        .inputs("--cases", a.cases.iter())
        .inputs("--results", a.results.iter().map(|d| d.join("summary.json")))
        .output("--out", &a.out)
        .check()?;
    let cfg = load_config(a.demo, a.config.as_ref(), a.results.as_ref())?;
    let recon = load_cases(a.cases.as_ref())?;
    let study = Study::new(cfg).map_err(input_err)?;
    let cases = batch::build_cases(&study, &recon).map_err(input_err)?;
    let Some(index) = cases.iter().position(|c| c.id == a.case) else {
        let ex: Vec<&str> = cases.iter().take(3).map(|c| c.id.as_str()).collect();
        return Err(CliError::input(format!(
            "--case {}: no such case in this study ({} cases, e.g. {})",
            a.case,
            cases.len(),
            ex.join(", ")
        )));
    };
    let case = &cases[index];
    let steps = case.t_end_s / study.cfg.dt_s + 2.0;
    budget::memory(
        &format!("the trace of case {} ({steps:.3e} steps at dt_s = {:e} s)", case.id, study.cfg.dt_s),
        steps * 96.0 + (case.t_end_s / a.sample_s) * 600.0,
    )?;
    let mut trace = Vec::new();
    let o = study.run_arm(case, index, a.run.arm(), Some(&mut trace)).map_err(input_err)?;
    let label = a.run.label();
    let doc = xosc::export(case, &trace, a.sample_s, label, &results_dir::now_utc());
    results::write_file(&a.out, doc.as_bytes())?;
    let speed = if o.collision { o.speed_kph } else { 0.0 };
    if a.json {
        return print_json(&serde_json::json!({
            "case_id": case.id, "run": label, "out": a.out.display().to_string(),
            "collision": o.collision, "collision_speed_kph": speed, "duration_s": trace.last().map_or(0.0, |s| s.t),
        }));
    }
    print_table(
        &format!("vru export-xosc {} ({label})", case.id),
        &[
            ("file", a.out.display().to_string(), ""),
            ("collision", o.collision.to_string(), ""),
            ("collision speed", plot::Quantity::Speed.format(speed), "km/h"),
        ],
    );
    Ok(())
}
