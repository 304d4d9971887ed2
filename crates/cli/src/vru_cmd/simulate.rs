//! `crashkit vru simulate`: baseline and treatment on every case of a study; writes
//! `OUT/cases.csv`, the same table as `OUT/cases.parquet`, and `OUT/summary.json` (format in
//! docs/vru.md) through a results folder (crate `results_dir`: lock, staging in
//! `OUT/.partial`, `status` in the summary). SIGINT / SIGTERM stop it after the running
//! tasks: the cases finished so far are written, marked `interrupted`.

use super::study_input::{input_err, load_cases, load_config};
use crate::error::{write_error, CliError, CliResult};
use crate::output::{num, print_json, print_table};
use crate::{budget, interrupt, results};
use clap::Args;
use results_dir::{Clash, Status};
use std::path::PathBuf;
use std::time::Instant;
use vru_pipeline::{batch, results as vru_results, sim::Study};

#[derive(Args, Debug)]
pub struct SimulateArgs {
    /// Demo whose built-in configuration to use (2, 3 or 4).
    #[arg(long, conflicts_with = "config")]
    pub demo: Option<u8>,
    /// Study configuration (TOML) instead of the built-in one.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Reconstructed cases (baseline approach B) to add: .json or .csv (docs/vru.md).
    #[arg(long)]
    pub cases: Option<PathBuf>,
    /// Run only the reconstructed cases of --cases, not the configuration's grid.
    #[arg(long)]
    pub only_cases: bool,
    /// Output folder (created).
    #[arg(long)]
    pub out: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Files of a simulate run in its results folder (besides summary.json).
const FILES: [&str; 2] = ["cases.csv", "cases.parquet"];

pub fn run(a: SimulateArgs) -> CliResult {
    let mut cfg = load_config(a.demo, a.config.as_ref(), None)?;
    if a.only_cases {
        if a.cases.is_none() {
            return Err(CliError::input("--only-cases needs --cases FILE"));
        }
        cfg.use_cases.clear();
    }
    let recon = load_cases(a.cases.as_ref())?;
    let clash = Clash::new()
        .inputs("--config", a.config.iter())
        .inputs("--cases", a.cases.iter())
        .folder("--out", &a.out, FILES);
    clash.check()?;
    check_cases(&cfg, recon.len())?;
    let study = Study::new(cfg).map_err(input_err)?;
    let t_gen = Instant::now();
    let cases = batch::build_cases(&study, &recon).map_err(input_err)?;
    let generate_s = t_gen.elapsed().as_secs_f64();
    if cases.is_empty() {
        return Err(CliError::input("the study has no cases (empty use_cases and no --cases)"));
    }
    let pool = match a.threads {
        Some(0) => return Err(CliError::input("--threads 0: expected >= 1")),
        Some(n) => rayon::ThreadPoolBuilder::new().num_threads(n).build(),
        None => rayon::ThreadPoolBuilder::new().build(),
    }
    .map_err(|e| CliError::runtime(format!("cannot start worker threads: {e}")))?;
    check_steps(&study, &cases, pool.current_num_threads())?;
    let rd = results::open(&a.out, &clash)?;
    rd.write_summary(Status::Running, &serde_json::json!({ "cases_planned": cases.len(), "demo": a.demo }))?;
    let bar = crate::progress::count_bar(a.json, cases.len(), "cases");
    // called with the cases done so far after each task (of up to 32 cases)
    let tick = |done: usize, _total: usize| {
        if let Some(b) = &bar {
            b.set_position(done as u64);
        }
    };
    let t0 = Instant::now();
    let res =
        pool.install(|| batch::run_until(&study, &cases, &tick, interrupt::flag())).map_err(input_err)?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let elapsed = t0.elapsed().as_secs_f64();
    let status = if res.len() < cases.len() { Status::Interrupted } else { Status::Completed };
    let t_write = Instant::now();

    let csv_path = rd.file("cases.csv");
    let f = std::fs::File::create(&csv_path).map_err(|e| write_error(&csv_path, e))?;
    vru_results::write_cases_csv(std::io::BufWriter::new(f), &res).map_err(|e| write_error(&csv_path, e))?;
    let pq_path = rd.file("cases.parquet");
    let f = std::fs::File::create(&pq_path).map_err(|e| write_error(&pq_path, e))?;
    vru_pipeline::columnar::write_cases_parquet(std::io::BufWriter::new(f), &res)
        .map_err(|e| write_error(&pq_path, e))?;
    let cfg_json = serde_json::to_value(&study.cfg)
        .map_err(|e| CliError::runtime(format!("cannot encode config: {e}")))?;
    let summary = vru_results::summarize(&res, a.demo, &study.cfg, cfg_json);
    let mut fields = serde_json::to_value(&summary).map_err(|e| CliError::runtime(e.to_string()))?;
    fields["cases_planned"] = cases.len().into();
    // an interrupted run ends here with its exit code (the table is for complete runs)
    results::finish(rd, status, &fields)?;
    let write_s = t_write.elapsed().as_secs_f64();

    if a.json {
        let mut v = serde_json::to_value(&summary).map_err(|e| CliError::runtime(e.to_string()))?;
        if let Some(o) = v.as_object_mut() {
            o.remove("config");
            o.insert("out".into(), a.out.display().to_string().into());
            // wall times: case generation, simulation (`elapsed_s`), writing the results
            o.insert("generate_s".into(), generate_s.into());
            o.insert("elapsed_s".into(), elapsed.into());
            o.insert("write_s".into(), write_s.into());
            o.insert("cases_per_s".into(), (res.len() as f64 / elapsed.max(1e-9)).into());
        }
        return print_json(&v);
    }
    let pct = |r: Option<f64>| r.map_or("n/a".to_string(), |r| format!("{:.1} %", 100.0 * r));
    let c = &summary.conditions;
    let p = &summary.paired;
    let mut rows = vec![
        ("perception", c.perception.clone(), ""),
        ("baseline system", c.baseline.system.clone(), ""),
        ("treatment system", c.treatment.system.clone(), ""),
        ("cases", summary.cases.to_string(), ""),
        ("baseline collisions", summary.baseline_collisions.to_string(), ""),
        ("treatment collisions", summary.treatment_collisions.to_string(), ""),
        ("avoided", summary.avoided.to_string(), ""),
        ("new collisions", summary.new_collisions.to_string(), ""),
        ("avoidance rate", pct(summary.avoidance_rate), ""),
        ("weighted avoidance rate", pct(summary.weighted_avoidance_rate), ""),
        (
            "paired collision speed (both collide)",
            format!("{} cases: {} -> {}", p.cases, num(p.mean_baseline_kph), num(p.mean_treatment_kph)),
            "km/h",
        ),
        (
            "mean collision speed, baseline (its own crashes)",
            num(summary.mean_collision_speed_kph.baseline),
            "km/h",
        ),
        (
            "mean collision speed, treatment (its own crashes)",
            num(summary.mean_collision_speed_kph.treatment),
            "km/h",
        ),
    ];
    if let Some(cmp) = &summary.comparison {
        rows.push((
            "comparison",
            format!(
                "{}: avoidance rate {}, treatment gain {} ({} crashes only the treatment avoids, {} only the comparison)",
                cmp.system,
                pct(cmp.avoidance_rate),
                cmp.gain_avoidance_rate.map_or("n/a".into(), |g| format!("{:+.1} points", 100.0 * g)),
                cmp.treatment_only_avoids,
                cmp.comparison_only_avoids
            ),
            "",
        ));
    }
    for pb in &summary.published {
        rows.push((
            "published",
            format!(
                "{}: {} ({}) vs simulated {}",
                pb.published.label,
                pct(Some(pb.published.reduction)),
                pb.published.source,
                pct(pb.simulated)
            ),
            "",
        ));
    }
    rows.extend([
        ("case generation", num(generate_s), "s"),
        ("simulation", num(elapsed), "s"),
        ("writing results", num(write_s), "s"),
    ]);
    let uc_rows: Vec<(String, String)> = summary
        .per_use_case
        .iter()
        .map(|(k, c)| {
            (
                format!("  {k}"),
                format!(
                    "{} cases, {} -> {} collisions",
                    c.cases, c.baseline_collisions, c.treatment_collisions
                ),
            )
        })
        .collect();
    for (k, v) in &uc_rows {
        rows.push((k.as_str(), v.clone(), ""));
    }
    print_table(&format!("vru simulate -> {}", a.out.display()), &rows);
    Ok(())
}

/// The number of cases the configuration makes, against the memory they take (the cases,
/// their results and the table rows), before any is built.
fn check_cases(cfg: &vru_pipeline::config::StudyConfig, recon: usize) -> CliResult {
    let per_combo = (cfg.weather.len() * cfg.connected.len()) as f64;
    let mut n = recon as f64;
    for (i, g) in cfg.use_cases.iter().enumerate() {
        let size = vru_pipeline::scenario::grid::grid_size(g)
            .map_err(|e| CliError::input(format!("use_cases[{i}] ({}): {e}", g.use_case)))?;
        n += size as f64 * per_combo;
    }
    let per_case = (std::mem::size_of::<vru_pipeline::scenario::Case>()
        + std::mem::size_of::<batch::CaseResult>()
        + 1024) as f64;
    budget::memory(&format!("the study's {n:.0} cases"), n * per_case)
}

/// Simulation steps (two runs per case) against the step budget, and the memory of the runs
/// in flight (each keeps its vehicle's past poses for the sensor latencies).
fn check_steps(study: &Study, cases: &[vru_pipeline::scenario::Case], threads: usize) -> CliResult {
    let dt = study.cfg.dt_s;
    let per_case = |c: &vru_pipeline::scenario::Case| c.t_end_s / dt + 2.0;
    let total: f64 = cases.iter().map(|c| 2.0 * per_case(c) * study.cfg.vehicle_substeps as f64).sum();
    budget::count(
        &format!("vehicle steps of the {} cases (dt_s = {dt:e} s)", cases.len()),
        total,
        MAX_STEPS,
        "raise dt_s or run fewer cases",
    )?;
    let longest = cases.iter().map(per_case).fold(0.0, f64::max);
    // a task runs its cases' baseline and treatment runs together (batch::run_until)
    let in_flight = (threads * 2 * 32).min(2 * cases.len()) as f64;
    budget::memory(
        &format!("{in_flight} runs in flight of up to {longest:.3e} steps (dt_s = {dt:e} s)"),
        in_flight * longest * 48.0,
    )
}

/// Most vehicle steps of one `vru simulate` (about a day of CPU at 1 us per step).
const MAX_STEPS: f64 = 1e11;
