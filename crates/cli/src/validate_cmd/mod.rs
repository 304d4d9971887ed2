//! `crashkit validate [--case NAME] [--occupant M50|F50] --out DIR [--json]`: runs the set-ups
//! of the shipped PMHS validation cases that the body models can run (in parallel), rates the
//! model channels against the test data (ISO/TS 18571, `rating`) and writes
//! `DIR/validation.json`, `DIR/curves/<case>/<channel>.csv` and `DIR/report.html`. Channels
//! whose set-up the models cannot run yet are listed as `not run: <reason>`.

mod kent;
mod kindig;
mod plan;
mod shaw;

use crate::error::{CliError, CliResult};
use crate::hbm_cmd::hbm_err;
use crate::output::print_json;
use crate::{interrupt, results};
use clap::Args;
use plan::Job;
use rating::report::{write_report, ModelCurve, NotRun, Picture, ReportMeta, ValidationSummary};
use rating::validation::{find_case, load_all, Case};
use rating::Params;
use rayon::prelude::*;
use results_dir::{Clash, Status};
use serde::Serialize;
use std::path::{Path, PathBuf};

#[derive(Args, Debug)]
pub struct ValidateArgs {
    /// Run only this case (kent2004, shaw2009, kindig2009, demetropoulos1998).
    #[arg(long)]
    pub case: Option<String>,
    /// Body model: M50 or F50 (or the path of an occupant data file).
    #[arg(long, default_value = "M50")]
    pub occupant: String,
    /// Folder of the validation cases.
    #[arg(long, default_value = "data/validation")]
    pub data: PathBuf,
    /// Output folder (validation.json, curves/, report.html).
    #[arg(long)]
    pub out: PathBuf,
    /// Print the validation summary as JSON instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// What one set-up run gives.
pub struct JobOut {
    pub curves: Vec<ModelCurve>,
    pub notes: Vec<String>,
    pub picture: Option<Picture>,
    pub cpu_s: f64,
}

fn run_job(job: Job, occ: &hbm::Anthropometry, cases: &[Case], out: &Path) -> Result<JobOut, String> {
    let case = cases.iter().find(|c| c.info.name == job.case()).ok_or("case not loaded")?;
    if interrupt::requested() {
        return Err(format!("not run: interrupted by {}", interrupt::signal_name()));
    }
    let r = match job {
        Job::KentHub => kent::run(occ, case),
        Job::KindigRib(level) => kindig::run(occ, case, level),
        Job::ShawSled => shaw::run(occ, case, &out.join("shaw2009_kinematics.png")),
    };
    match r {
        // a run stopped by the signal is not a result
        _ if interrupt::requested() => Err(format!("stopped: interrupted by {}", interrupt::signal_name())),
        r => r,
    }
}

/// Top-level names `validate` writes in its results folder (besides summary.json).
const FILES: [&str; 4] = ["validation.json", "report.html", "curves", "shaw2009_kinematics.png"];

/// FNV-1a (64 bit) of the text, as 16 hex digits.
fn fnv1a(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// Hash of the parameter set: the occupant data as loaded.
fn parameter_hash(occ: &hbm::Anthropometry) -> String {
    fnv1a(&serde_json::to_string(occ).unwrap_or_default())
}

#[derive(Serialize)]
struct ValidateOut<'a> {
    #[serde(flatten)]
    summary: &'a ValidationSummary,
    out: String,
    cpu_s: f64,
}

pub fn run(a: ValidateArgs) -> CliResult {
    let occ = hbm::spec::occupant(&a.occupant).map_err(hbm_err)?;
    let input = |e: rating::validation::DataError| CliError::input(e.to_string());
    let cases = match &a.case {
        Some(n) => vec![find_case(&a.data, n).map_err(input)?],
        None => load_all(&a.data).map_err(input)?,
    };
    let clash = Clash::new().input("--data", &a.data).folder("--out", &a.out, FILES);
    let rd = results::open(&a.out, &clash)?;
    let head = serde_json::json!({ "command": "validate", "occupant": occ.name });
    rd.write_summary(Status::Running, &head)?;
    let (jobs, mut not_run) = plan::plan(&cases);
    let bar = crate::progress::count_bar(a.json, jobs.len(), "set-ups");
    let results: Vec<(Job, Result<JobOut, String>)> = jobs
        .par_iter()
        .map(|&j| {
            let r = run_job(j, &occ, &cases, rd.partial());
            if let Some(b) = &bar {
                b.set_message(j.name());
                b.inc(1);
            }
            (j, r)
        })
        .collect();
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let mut meta = ReportMeta {
        title: format!("crashkit body model {} against PMHS tests", occ.name),
        occupant: occ.name.clone(),
        model_version: format!("crashkit {} ({})", env!("CARGO_PKG_VERSION"), occ.name),
        parameter_hash: parameter_hash(&occ),
        notes: vec![format!(
            "Parameter hash: FNV-1a of the occupant data {} as loaded; no per-case tuning.",
            occ.name
        )],
        run: Some(
            crate::run_info::run_info()
                .input("validation data", a.data.display().to_string())
                .input("cases", a.case.clone().unwrap_or_else(|| "all".into()))
                .input("occupant", a.occupant.clone()),
        ),
        ..ReportMeta::default()
    };
    let (mut models, mut cpu_s) = (Vec::new(), 0.0);
    for (job, r) in results {
        match r {
            Ok(o) => {
                models.extend(o.curves);
                meta.notes.extend(o.notes);
                meta.kinematics = meta.kinematics.take().or(o.picture);
                cpu_s += o.cpu_s;
            }
            Err(e) => not_run.push(NotRun {
                case: job.case().into(),
                channel: None,
                reason: format!("{}: {e}", job.name()),
            }),
        }
    }
    meta.not_run = not_run;
    let summary = write_report(rd.partial(), &cases, &models, &meta, &Params::default())
        .map_err(|e| CliError::runtime(e.to_string()))?;
    let status = if interrupt::requested() { Status::Interrupted } else { Status::Completed };
    let out = ValidateOut { summary: &summary, out: a.out.display().to_string(), cpu_s };
    let fields =
        serde_json::to_value(&out).map_err(|e| CliError::runtime(format!("cannot encode JSON: {e}")))?;
    let finished = results::finish(rd, status, &fields);
    if a.json {
        print_json(&out)?;
    } else {
        print_summary(&summary, &a.out);
    }
    finished
}

fn print_summary(s: &ValidationSummary, out: &Path) {
    outln!("validation of {} -> {}", s.occupant, out.join("report.html").display());
    outln!("  {:<18} {:<22} {:>7} {:>7}  peak", "case", "channel", "ISO", "inside");
    for r in &s.cases {
        match (r.iso18571, &r.error) {
            (Some(v), _) => outln!(
                "  {:<18} {:<22} {:>7.3} {:>7}",
                r.case,
                r.channel,
                v,
                r.inside_corridor.map_or("-", |b| if b { "yes" } else { "no" })
            ),
            (None, e) => {
                outln!("  {:<18} {:<22} {}", r.case, r.channel, e.as_deref().unwrap_or("not rated"))
            }
        }
    }
    for c in &s.case_means {
        outln!(
            "  mean {:<18} {:.3} ({} of {} primary channels rated)",
            c.case,
            c.mean_iso18571,
            c.rated,
            c.primary_channels
        );
    }
    outln!("  mean over all primary channels: {:.3} (unrated count 0)", s.mean_iso18571);
}
