//! `crashkit solve MODEL --out DIR`: run an explicit-dynamics model.
//!
//! Writes `DIR/history.csv` (the scalar channels, streamed row by row, readable during the
//! run), `DIR/history.h5` (the scalar channels, the output sets and the animation; at the
//! end, and also when the run stops unstable), `DIR/summary.json`, and as the model asks
//! `DIR/sets/NAME.csv`, `DIR/vtk/frame_NNNNN.vtu` with `DIR/animation.pvd`, and the channel
//! set `DIR/channels/` (with `[injury]`; `--evaluate` evaluates it into `DIR/injury.json`),
//! and `DIR/peaks.json` (peak, maximum and minimum of every channel, with their times).
//!
//! The files go through a results folder (crate `results_dir`): while the run goes on they
//! are in `DIR/.partial/` (`tail -f DIR/.partial/history.csv` follows it), with the
//! summary's `status` at `running`; they replace the earlier run's files when the run ends
//! (`history.h5` has `complete` = 0 when it stopped early). Exit code 2 for a bad model
//! (nothing is written), 3 when a stability check stopped the run, 130 / 143 on SIGINT /
//! SIGTERM (both keep what was computed, marked in the summary).

mod outputs;
mod peaks;
mod summary;

use crate::error::{write_error, CliError, CliResult};
use crate::output::{num, print_json};
use crate::{budget, interrupt, results};
use clap::Args;
use results_dir::{Clash, Status};
use solver::output::csv::CsvSink;
use solver::output::record::Recorder;
use solver::output::{History, Sink, Tee};
use solver::StopCause;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::time::Instant;
use summary::SummaryOut;

#[derive(Args, Debug)]
pub struct SolveArgs {
    /// Model file (TOML, or JSON when it ends in .json).
    pub model: PathBuf,
    /// Output folder (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// Print a JSON summary on stdout (and no progress bar).
    #[arg(long)]
    pub json: bool,
    /// Worker threads for the element loops (overrides control.threads; results do not
    /// depend on it).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Evaluate the injury criteria of the model's `[injury]` channels at the end: writes
    /// DIR/injury.json and prints HIC, BrIC, NFR, lumbar and the AIS3+ risks.
    #[arg(long)]
    pub evaluate: bool,
}

pub fn run(args: SolveArgs) -> CliResult {
    let text = input_text::read(&args.model)
        .map_err(|e| CliError::input(format!("cannot read model: {}", e.message)))?;
    let model = solver::Model::from_str_for_path(&text, &args.model)
        .map_err(|e| CliError::input(format!("{}: {e}", args.model.display())))?;
    let mut sys = solver::System::build(&model)
        .map_err(|e| CliError::input(format!("{}: {e}", args.model.display())))?;
    if let Some(t) = args.threads {
        if t == 0 {
            return Err(CliError::input("--threads must be at least 1"));
        }
        sys.control.threads = t;
    }
    if args.evaluate && sys.injury.is_none() {
        return Err(CliError::input(format!(
            "{}: --evaluate needs an [injury] section naming the injury channels (docs/solver.md)",
            args.model.display()
        )));
    }
    let clash = Clash::new()
        .input("MODEL", &args.model)
        .inputs("restraints.file", model.restraints.as_ref().and_then(|r| r.loaded_from.clone()))
        .inputs("curves.file", curve_files(&model, &args.model))
        .folder("--out", &args.out, FILES);
    check_memory(&sys)?;
    let rd = results::open(&args.out, &clash)?;
    let running =
        serde_json::json!({ "model": args.model.display().to_string(), "t_end_s": sys.control.t_end });
    rd.write_summary(Status::Running, &running)?;
    let csv_path = rd.file("history.csv");
    let file = std::fs::File::create(&csv_path).map_err(|e| write_error(&csv_path, e))?;
    let mut csv = CsvSink::new(BufWriter::new(file));
    let mut hist = History::default();
    let mut rec = Recorder::new(&sys);
    let bar = crate::progress::sim_time_bar(args.json, sys.control.t_end);
    let start = Instant::now();
    let result = {
        let mut tee = Tee(vec![&mut csv as &mut dyn Sink, &mut hist]);
        let mut progress = |t: f64, _end: f64| {
            if let Some(b) = &bar {
                b.set_position(crate::progress::sim_ms(t));
            }
        };
        solver::run_until(&mut sys, &mut tee, &mut rec, &mut progress, interrupt::flag())
    };
    let wall = start.elapsed().as_secs_f64();
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let summary = result.map_err(|e| write_error(&csv_path, e))?;
    let (status, message) = match &summary.unstable {
        None => (Status::Completed, String::new()),
        Some(u) if u.cause == StopCause::Input => {
            // found before the first step: nothing to keep (the folder is left as it was)
            rd.abandon();
            return Err(CliError::input(format!("{}: {}", args.model.display(), u.message)));
        }
        Some(u) if u.cause == StopCause::Interrupted => (Status::Interrupted, u.message.clone()),
        Some(u) => (Status::Unstable, format!("stopped at t = {:.6e} s: {}", u.time, u.message)),
    };
    for w in &summary.warnings {
        errln!("warning: {w}");
    }
    let written = outputs::write_all(rd.partial(), &sys, &hist, &rec, &summary, &message)?;
    let fin = |p: &Path| rd.final_path(&p.strip_prefix(rd.partial()).unwrap_or(p).display().to_string());
    let mut out = SummaryOut::new(&args.model, &args.out, &summary, &hist, &rec, wall, message.clone());
    out.status = status.as_str();
    out.files = written.files.iter().map(|p| fin(p).display().to_string()).collect();
    out.channel_set = written.channel_set.as_ref().map(|p| fin(p).display().to_string());
    out.peaks = peaks::channel_peaks(&hist);
    drop(hist);
    peaks::write(&rd.file("peaks.json"), &args.model, &out.peaks)?;
    out.files.push(rd.final_path("peaks.json").display().to_string());
    let mut injury_report = None;
    if args.evaluate && status == Status::Completed {
        if let Some(dir) = &written.channel_set {
            let (report, description) = crate::injury_cmd::evaluate::evaluate_dir(dir)?;
            let jp = rd.file("injury.json");
            let json = serde_json::to_string_pretty(&report)
                .map_err(|e| CliError::runtime(format!("cannot encode JSON: {e}")))?;
            std::fs::write(&jp, json + "\n").map_err(|e| write_error(&jp, e))?;
            out.files.push(rd.final_path("injury.json").display().to_string());
            out.injury = serde_json::to_value(&report).ok();
            injury_report = Some((report, description));
        }
    }
    let fields =
        serde_json::to_value(&out).map_err(|e| CliError::runtime(format!("cannot encode JSON: {e}")))?;
    let finished = results::finish(rd, status, &fields);
    if args.json {
        print_json(&out)?;
    } else {
        summary::print(&out);
        if let Some((r, d)) = &injury_report {
            outln!();
            crate::injury_cmd::evaluate::print_report(r, d.as_deref());
        }
    }
    finished?;
    match status {
        Status::Unstable => Err(CliError::unstable(format!("{}: {message}", args.model.display()))),
        _ => Ok(()),
    }
}

/// Top-level names a solve writes in its results folder (besides summary.json).
const FILES: [&str; 8] =
    ["history.csv", "history.h5", "peaks.json", "injury.json", "sets", "vtk", "animation.pvd", "channels"];

/// The curve files the model reads (relative to the model's folder).
fn curve_files(model: &solver::Model, path: &Path) -> Vec<PathBuf> {
    let base = path.parent().unwrap_or(Path::new(""));
    model
        .curves
        .iter()
        .filter_map(|c| c.file.as_deref())
        .map(|f| solver::curve_file::resolve(base, f))
        .collect()
}

/// The time histories are kept in memory for history.h5 (columns, then the file image):
/// refused before the run when they would not fit.
fn check_memory(sys: &solver::System) -> CliResult {
    let channels = solver::output::channels(sys).len() as f64;
    let samples = sys.control.t_end * sys.output.rate + 2.0;
    budget::memory(
        &format!(
            "the time histories for history.h5 ({channels} channels x {samples:.3e} samples at {} Hz)",
            num(sys.output.rate)
        ),
        channels * samples * 8.0 * 2.0,
    )
}
