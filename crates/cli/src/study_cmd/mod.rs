//! `crashkit matrix`, `sweep`, `merge` and `report`: the Demo 1 occupant study (crate
//! `occupant_study`). The commands parse arguments, run the library and print; the results
//! folder layout is documented in docs/demo1.md.

mod progress;
mod report;
mod report_charts;

use crate::error::{CliError, CliResult};
use crate::output::print_json;
use clap::Args;
use occupant_study::case::{matrix_cases, parse_range, sweep_cases, CaseSpec, SweepOptions};
use occupant_study::execute::FailedCase;
use occupant_study::execute::{run_cases, RunOptions};
use occupant_study::manifest::Manifest;
use occupant_study::outputs::{mark_running, write_all, Written};
use occupant_study::shard::Shard;
use occupant_study::{runner_for, CaseError, Study, StudyError, RUNNER_KINDS};
use plot::Quantity as Q;
use results_dir::{FolderLock, Holder, LOCK_FILE};
use std::path::{Path, PathBuf};

pub use report::ReportArgs;

/// The default study file (also built into the binary).
pub const DEFAULT_CONFIG: &str = "data/demo1/matrix.toml";
const DEFAULT_CONFIG_TEXT: &str = include_str!("../../../../data/demo1/matrix.toml");

/// `crashkit matrix`.
#[derive(Args, Debug)]
pub struct MatrixArgs {
    /// Study file (default: data/demo1/matrix.toml, the Table 7 matrix).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Results folder (created; an existing one is resumed).
    #[arg(long)]
    out: PathBuf,
    /// Print one JSON object on stdout (no progress bar).
    #[arg(long)]
    json: bool,
    /// Worker threads (0: one per core).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Run the deterministic share K of N of the cases, given as K/N (1 <= K <= N).
    #[arg(long)]
    shard: Option<String>,
    /// Case runner: `hbm` (the human body models, default of the shipped study file) or
    /// `sled_test` (the solver-based test occupant); overrides `runner.kind` of the study file,
    /// with the parameters of its `[runner.KIND]` table (else the runner's defaults).
    #[arg(long)]
    runner: Option<String>,
}

/// `crashkit sweep`.
#[derive(Args, Debug)]
pub struct SweepArgs {
    /// Delta-v values, FROM:TO:STEP or a comma list (km/h).
    #[arg(long = "delta-v-kph", default_value = "20:80:5")]
    delta_v_kph: String,
    /// Sampled pulse shapes per delta-v (eigenvector scores drawn from their distributions;
    /// 0: the matrix scores only).
    #[arg(long, default_value_t = 0)]
    samples: u64,
    /// Seed of the score draws.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Study file (its [sweep] section names the configuration and occupants).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Results folder (created; an existing one is resumed).
    #[arg(long)]
    out: PathBuf,
    /// Print one JSON object on stdout (no progress bar).
    #[arg(long)]
    json: bool,
    /// Worker threads (0: one per core).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Run the deterministic share K of N of the cases, given as K/N (1 <= K <= N).
    #[arg(long)]
    shard: Option<String>,
    /// Case runner: `hbm` (the human body models, default of the shipped study file) or
    /// `sled_test` (the solver-based test occupant); overrides `runner.kind` of the study file,
    /// with the parameters of its `[runner.KIND]` table (else the runner's defaults).
    #[arg(long)]
    runner: Option<String>,
}

/// `crashkit merge`.
#[derive(Args, Debug)]
pub struct MergeArgs {
    /// Shard results folders.
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Merged results folder (created).
    #[arg(long)]
    out: PathBuf,
    /// Print one JSON object on stdout instead of the summary.
    #[arg(long)]
    json: bool,
}

fn study_err(e: StudyError) -> CliError {
    match e {
        StudyError::Input(m) => CliError::input(m),
        StudyError::Unstable(m) => CliError::unstable(m),
        StudyError::Runtime(m) => CliError::runtime(m),
    }
}

fn load(config: &Option<PathBuf>, runner: &Option<String>) -> CliResult<Study> {
    let study = match config {
        Some(p) => {
            // read like every other input (BOM, CRLF, UTF-8 positions, size limit)
            let text = input_text::read(p)?;
            Study::parse(&text, &p.display().to_string(), p.parent().unwrap_or(Path::new(".")))
                .map_err(study_err)?
        }
        None => Study::parse(DEFAULT_CONFIG_TEXT, DEFAULT_CONFIG, Path::new(".")).map_err(study_err)?,
    };
    match runner.as_deref() {
        None => Ok(study),
        Some(k) if RUNNER_KINDS.contains(&k) => Ok(study.with_runner(k)),
        Some(k) => Err(CliError::input(format!(
            "--runner {k}: unknown case runner; expected one of {}",
            RUNNER_KINDS.join(", ")
        ))),
    }
}

/// The files a run writes into OUT (never an input).
const OUTPUTS: [&str; 9] = [
    "study.json",
    "summary.json",
    "failed.json",
    "summary.csv",
    "summary.parquet",
    "benefit.json",
    "sweep_curves.json",
    "sweep_curves.csv",
    "computed.log",
];

fn check_out(out: &Path, config: &Option<PathBuf>) -> CliResult {
    if out.is_file() {
        return Err(CliError::input(format!(
            "--out {}: is a file; expected a results folder",
            out.display()
        )));
    }
    if let (Some(c), Ok(o)) = (config.as_ref().and_then(|c| c.canonicalize().ok()), out.canonicalize()) {
        if OUTPUTS.iter().any(|f| o.join(f) == c) || c.starts_with(o.join("cases")) {
            return Err(CliError::input(format!(
                "--config {}: lies in the results folder and would be overwritten; copy the study file elsewhere",
                c.display()
            )));
        }
    }
    Ok(())
}

/// UTC date and time of now, ISO 8601 (the results folders' clock).
pub use results_dir::now_utc;

#[allow(clippy::too_many_arguments)]
fn run_study(
    study: Study,
    kind: &str,
    all: Vec<CaseSpec>,
    sweep: Option<SweepOptions>,
    shard: &Option<String>,
    out: &Path,
    json: bool,
    threads: usize,
) -> CliResult {
    let shard = match shard {
        Some(s) => Shard::parse(s).map_err(CliError::input)?,
        None => Shard::ALL,
    };
    let runner = runner_for(&study).map_err(study_err)?;
    let runner_id = runner.id();
    let mut all_cases = Vec::with_capacity(all.len());
    for c in &all {
        let p = c.pulse(&study).map_err(study_err)?;
        all_cases.push((c.id.clone(), c.hash(&p, &runner_id)));
    }
    let cases = shard.select(&all);
    let manifest = Manifest {
        crashkit_version: env!("CARGO_PKG_VERSION").into(),
        kind: kind.into(),
        runner: runner_id,
        shard,
        sweep,
        all_cases,
        cases: cases.iter().map(|c| c.id.clone()).collect(),
        command: std::env::args().collect(),
        date_utc: now_utc(),
        study,
    };
    let lock = lock_folder(out)?;
    crate::interrupt::install();
    manifest.write(out).map_err(study_err)?;
    mark_running(out).map_err(study_err)?;
    let abort_after = std::env::var("CRASHKIT_TEST_ABORT_AFTER").ok().and_then(|s| s.parse().ok());
    let bar = progress::Bar::new(!json);
    let t0 = std::time::Instant::now();
    let opts = RunOptions { threads, abort_after, stop: Some(crate::interrupt::flag()) };
    let rep = run_cases(&manifest.study, &cases, runner.as_ref(), out, &opts, &bar).map_err(study_err)?;
    bar.finish();
    let wall = t0.elapsed().as_secs_f64();
    let w = write_all(out, &manifest, &rep.records, &rep.failed).map_err(study_err)?;
    lock.release();
    if json {
        print_json(&json_out(&w, &rep, out, wall))?;
    } else {
        print_table(kind, &manifest, &w, &rep, out, wall);
    }
    if rep.not_run > 0 {
        return Err(CliError::interrupted(format!(
            "interrupted by {}: {} case(s) not run; the finished ones are in '{}' (summary.json status \"interrupted\"); run the same command again to resume",
            crate::interrupt::signal_name(),
            rep.not_run,
            out.display()
        )));
    }
    failures(&rep.failed)
}

/// Takes the results-folder lock of `out` (crate `results_dir`, the lock every command
/// that writes a folder takes) for the whole command, so that a second matrix, sweep or
/// merge into the folder, or any other command, is refused naming the holder.
fn lock_folder(out: &Path) -> CliResult<FolderLock> {
    std::fs::create_dir_all(out).map_err(|e| crate::error::write_error(out, e))?;
    let me = Holder::me(&crate::results::command_line());
    let (lock, stale) = FolderLock::acquire(&out.join(LOCK_FILE), &me)?;
    if let Some(h) = stale {
        errln!(
            "note: '{}': taking over the lock left by {}: that process is gone",
            out.display(),
            h.describe()
        );
    }
    Ok(lock)
}

#[derive(serde::Serialize)]
struct JsonOut<'a> {
    cases: &'a [occupant_study::summary::CaseRow],
    effectiveness: &'a [occupant_study::summary::EffectRow],
    computed: usize,
    reused: usize,
    failed: Vec<(String, String)>,
    superseded: &'a [String],
    wall_s: f64,
    out: String,
}

fn json_out<'a>(
    w: &'a Written,
    rep: &'a occupant_study::execute::RunReport,
    out: &Path,
    wall: f64,
) -> JsonOut<'a> {
    JsonOut {
        cases: &w.summary.cases,
        effectiveness: &w.summary.effectiveness,
        computed: rep.computed,
        reused: rep.reused,
        failed: rep.failed.iter().map(|f| (f.spec.id.clone(), f.error.to_string())).collect(),
        superseded: &rep.superseded,
        wall_s: wall,
        out: out.display().to_string(),
    }
}

fn failures(failed: &[FailedCase]) -> CliResult {
    let Some(f) = failed.first() else { return Ok(()) };
    let msg = format!(
        "{} case(s) failed (recorded in failed.json; the others are kept); first: {}: {}",
        failed.len(),
        f.spec.id,
        f.error
    );
    Err(match &f.error {
        CaseError::Input(_) => CliError::input(msg),
        CaseError::Unstable(_) => CliError::unstable(msg),
        CaseError::Runtime(_) => CliError::runtime(msg),
    })
}

fn print_table(
    kind: &str,
    m: &Manifest,
    w: &Written,
    rep: &occupant_study::execute::RunReport,
    out: &Path,
    wall: f64,
) {
    outln!(
        "{kind} {}: {} case(s) ({} computed, {} kept from an earlier run) in {:.1} s -> {}",
        m.shard,
        w.summary.cases.len(),
        rep.computed,
        rep.reused,
        wall,
        out.display()
    );
    outln!("runner: {}", m.runner);
    outln!(
        "  {:<44} {:>9} {:>8} {:>6} {:>6} {:>8} {:>10} {:>7}",
        "case",
        "dv [km/h]",
        "HIC15",
        "BrIC",
        "NFR3+",
        "lumbar",
        "chest [mm]",
        "P comb"
    );
    for c in &w.summary.cases {
        outln!(
            "  {:<44} {:>9} {:>8} {:>6} {:>6} {:>8} {:>10} {:>7}",
            c.id,
            Q::Speed.format(c.delta_v_kph),
            Q::Criterion.format(c.hic15),
            Q::Criterion.format(c.bric),
            Q::Probability.format(c.nfr3plus),
            Q::Measure.format(c.lumbar_strain),
            Q::Measure.format(c.chest_deflection_m * 1000.0),
            Q::Probability.format(c.p_combined)
        );
    }
    if !w.summary.effectiveness.is_empty() {
        outln!("effectiveness (A1, X = {}):", w.summary.effectiveness[0].x);
        for e in &w.summary.effectiveness {
            outln!(
                "  {:<52} {:<4} E = {:>6} %  n = {}",
                e.comparison,
                e.occupant,
                Q::Percent.format(100.0 * e.e),
                Q::Other.format(e.n)
            );
        }
    }
    for f in &rep.failed {
        let kept = if f.reused { " (kept from an earlier run)" } else { "" };
        outln!("  FAILED {}{kept}: {}", f.spec.id, f.error);
    }
    if !rep.superseded.is_empty() {
        outln!("{} folder(s) of earlier inputs kept in {}/cases", rep.superseded.len(), out.display());
    }
}

/// `crashkit matrix`.
pub fn matrix(a: MatrixArgs) -> CliResult {
    check_out(&a.out, &a.config)?;
    let study = load(&a.config, &a.runner)?;
    let all = matrix_cases(&study).map_err(study_err)?;
    run_study(study, "matrix", all, None, &a.shard, &a.out, a.json, a.threads)
}

/// `crashkit sweep`.
pub fn sweep(a: SweepArgs) -> CliResult {
    check_out(&a.out, &a.config)?;
    let study = load(&a.config, &a.runner)?;
    let dv = parse_range(&a.delta_v_kph).map_err(|m| CliError::input(format!("--delta-v-kph: {m}")))?;
    let opts = SweepOptions { delta_v_kph: dv, samples: a.samples, seed: a.seed };
    let all = sweep_cases(&study, &opts).map_err(study_err)?;
    run_study(study, "sweep", all, Some(opts), &a.shard, &a.out, a.json, a.threads)
}

/// `crashkit merge`.
pub fn merge(a: MergeArgs) -> CliResult {
    if a.out.is_file() {
        return Err(CliError::input(format!("--out {}: is a file; expected a folder", a.out.display())));
    }
    let lock = lock_folder(&a.out)?;
    let (m, records, failed) = occupant_study::merge::merge(&a.dirs, &a.out).map_err(study_err)?;
    mark_running(&a.out).map_err(study_err)?;
    let w = write_all(&a.out, &m, &records, &failed).map_err(study_err)?;
    lock.release();
    let rep = occupant_study::execute::RunReport { reused: records.len(), failed, ..Default::default() };
    if a.json {
        print_json(&json_out(&w, &rep, &a.out, 0.0))?;
    } else {
        print_table("merge", &m, &w, &rep, &a.out, 0.0);
    }
    Ok(())
}

/// `crashkit report`.
pub fn report(a: ReportArgs) -> CliResult {
    report::run(a)
}
