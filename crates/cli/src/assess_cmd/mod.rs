//! `crashkit vru assess` and `crashkit vru weights`: safety-benefit assessment (SAFE-UP
//! D5.8 section 6) from `vru simulate` results, physical tests and weighting tables.

pub(crate) mod io;
mod report;
mod weights;

use crate::error::{write_error, CliError, CliResult};
use crate::output::{num, print_json};
use assessment::avoidance::Method;
use assessment::stats::Summary;
use assessment::{AssessConfig, Assessment};
use clap::{Args, ValueEnum};
use results_dir::{Clash, Status};
use serde_json::{json, Value};
use std::path::PathBuf;

pub use weights::{run_weights, WeightsArgs};

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum MethodArg {
    Nuts,
    Laplace,
}

#[derive(Args, Debug)]
pub struct AssessArgs {
    /// Folder with `vru simulate` results (`cases.csv`).
    pub results_dir: PathBuf,
    /// Physical tests: CSV with use_case, collision (0/1), collision_speed_kph and the
    /// predictor columns (see docs/assessment.md).
    #[arg(long)]
    pub tests: Option<PathBuf>,
    /// Case weights replacing the `weight` column: `case_id,weight` or cell variables +
    /// `weight` (as written by `vru weights --out`).
    #[arg(long)]
    pub weights: Option<PathBuf>,
    /// Output folder (assessment.json, use_cases.csv, f_new.csv, report.html).
    #[arg(long)]
    pub out: PathBuf,
    /// Print one JSON object instead of tables.
    #[arg(long)]
    pub json: bool,
    /// Predictors of the logistic regression of P(crash avoided by the system).
    #[arg(long, value_delimiter = ',', default_value = "v_vut_kph,v_vru_kph,p_vut_lat,p_vru_lat")]
    pub predictors: Vec<String>,
    /// Candidate covariates of the collision-speed regression (all subsets, lowest AIC).
    #[arg(long, value_delimiter = ',', default_value = "v_vut_kph,v_vru_kph,p_vut_lat,p_vru_lat")]
    pub speed_covariates: Vec<String>,
    /// Variance-inflation factor of the simulation prior (default: n_sim / n_tests per use case).
    #[arg(long)]
    pub vif: Option<f64>,
    /// Posterior of the test stage: NUTS sampling or Laplace approximation.
    #[arg(long, value_enum, default_value = "nuts")]
    pub method: MethodArg,
    /// Independent NUTS chains (Laplace: the draws in total are chains x draws).
    #[arg(long, default_value_t = 4)]
    pub chains: usize,
    /// NUTS warm-up (step-size and mass-matrix adaptation) iterations per chain, not kept.
    #[arg(long, default_value_t = 500)]
    pub warmup: usize,
    /// Posterior draws per chain (NUTS) or in total (Laplace: chains x draws).
    #[arg(long, default_value_t = 500)]
    pub draws: usize,
    /// Seed of the posterior sampler (the same seed gives the same draws).
    #[arg(long, default_value_t = 20240607)]
    pub seed: u64,
    /// Credible level of the intervals.
    #[arg(long, default_value_t = 0.95)]
    pub ci: f64,
    /// Market penetration rates (%) to report.
    #[arg(long, value_delimiter = ',', default_value = "9.6,27.5,100")]
    pub mp: Vec<f64>,
    /// Target KSI reduction (%) for the inverse penetration question.
    #[arg(long, default_value_t = 10.0)]
    pub target_reduction: f64,
    /// Exit 0 even when NUTS still diverges in more than 1 % of the draws after the
    /// retries (the warning stays in the JSON and report).
    #[arg(long)]
    pub allow_divergences: bool,
}

fn sj(s: &Summary) -> Value {
    json!({"mean": s.mean, "sd": s.sd, "ci": s.ci})
}

/// The stdout JSON (the shape agreed in the issue, plus more fields).
fn summary_json(a: &Assessment, out: &std::path::Path, sim: Option<&Value>) -> Value {
    let ucs: Vec<Value> = a
        .use_cases
        .iter()
        .map(|u| {
            let b = &u.benefit;
            let m = u.avoidance.as_ref();
            let conv = m.and_then(|m| m.convergence.as_ref());
            json!({
                "use_case": u.use_case, "road_user": u.road_user, "status": u.status, "n_cases": u.n_cases, "n_crashes": u.n_crashes,
                "n_tests": m.map_or(0, |m| m.n_tests), "method": m.map(|m| m.method.clone()), "vif": m.map(|m| m.vif),
                "p_avoid_mean": u.p_avoid.mean, "p_avoid_ci": u.p_avoid.ci,
                "kill_reduction": b.kill_reduction.mean, "kill_reduction_ci": b.kill_reduction.ci,
                "ksi_reduction": b.ksi_reduction.mean, "ksi_reduction_ci": b.ksi_reduction.ci,
                "killed_base": b.killed_base, "ksi_base": b.ksi_base,
                "killed_avoided": sj(&b.killed_avoided), "ksi_avoided": sj(&b.ksi_avoided),
                "sim_ksi_reduction": b.sim_ksi_reduction,
                "speed_covariates": u.speed.as_ref().map(|s| s.covariates.clone()),
                "speed_source": u.speed_source,
                "test_settings": u.test_settings,
                "tests_outside_range": u.tests_outside_range,
                "divergence_rate": conv.map(|c| c.divergence_rate),
                "nuts_attempts": conv.map(|c| c.attempts.len()),
                "rhat_max": conv.map(|c| c.rhat.iter().cloned().fold(1.0, f64::max)),
                "ess_min": conv.map(|c| c.ess.iter().cloned().fold(f64::INFINITY, f64::min)),
            })
        })
        .collect();
    let total = |b: &assessment::assess::Benefit| {
        json!({
            "kill_reduction": b.kill_reduction.mean, "kill_reduction_ci": b.kill_reduction.ci,
            "ksi_reduction": b.ksi_reduction.mean, "ksi_reduction_ci": b.ksi_reduction.ci,
            "killed_base": b.killed_base, "ksi_base": b.ksi_base,
            "killed_avoided": sj(&b.killed_avoided), "ksi_avoided": sj(&b.ksi_avoided),
        })
    };
    let by_user: serde_json::Map<String, Value> =
        a.by_road_user.iter().map(|(k, b)| (k.clone(), total(b))).collect();
    let pen: Vec<Value> = a
        .penetration
        .iter()
        .map(|p| {
            json!({"mp": p.mp, "label": p.label, "ksi_reduction": p.ksi_reduction.mean, "ksi_reduction_ci": p.ksi_reduction.ci,
                   "kill_reduction": p.kill_reduction.mean, "ksi_avoided": p.ksi_avoided.mean, "killed_avoided": p.killed_avoided.mean})
        })
        .collect();
    json!({
        "use_cases": ucs, "total": total(&a.total), "by_road_user": by_user, "penetration": pen,
        "inverse": a.inverse, "n_draws": a.n_draws, "ci_level": a.ci_level, "warnings": a.warnings,
        "simulation": sim.cloned(), "out": out.display().to_string(),
    })
}

fn pct(x: f64) -> String {
    format!("{:.1} %", 100.0 * x)
}

fn pct_ci(s: &Summary) -> String {
    format!("{} [{}, {}]", pct(s.mean), pct(s.ci[0]), pct(s.ci[1]))
}

fn print_tables(a: &Assessment, out: &std::path::Path) {
    outln!("use case      road user    crashes tests  P(avoid) [CI]               KSI reduction [CI]        killed reduction");
    for u in &a.use_cases {
        let Some(m) = &u.avoidance else {
            outln!("{:<13} {:<12} {:>7}        {}", u.use_case, u.road_user, 0, u.status);
            continue;
        };
        outln!(
            "{:<13} {:<12} {:>7} {:>5}  {:<28} {:<25} {}",
            u.use_case,
            u.road_user,
            u.n_crashes,
            m.n_tests,
            pct_ci(&u.p_avoid),
            pct_ci(&u.benefit.ksi_reduction),
            pct(u.benefit.kill_reduction.mean)
        );
    }
    let t = &a.total;
    outln!(
        "total: KSI {} -> reduction {}, killed {} -> reduction {}",
        num(t.ksi_base),
        pct_ci(&t.ksi_reduction),
        num(t.killed_base),
        pct_ci(&t.kill_reduction)
    );
    outln!("market penetration:");
    for p in &a.penetration {
        outln!(
            "  mp {:>6}  {:<12} KSI reduction {}  KSI avoided {}",
            pct(p.mp),
            p.label,
            pct_ci(&p.ksi_reduction),
            num(p.ksi_avoided.mean)
        );
    }
    if let Some(inv) = &a.inverse {
        match inv.mp_needed {
            Some(m) => outln!(
                "target KSI reduction {} needs mp {} (P(reachable at 100 %) = {:.2})",
                pct(inv.target_ksi_reduction),
                pct(m),
                inv.p_reachable
            ),
            None => outln!(
                "target KSI reduction {} is not reached even at 100 % penetration",
                pct(inv.target_ksi_reduction)
            ),
        }
    }
    for w in &a.warnings {
        outln!("warning: {w}");
    }
    outln!("written: {}/{{assessment.json,use_cases.csv,f_new.csv,report.html}}", out.display());
}

/// Files of an assessment in its results folder (besides summary.json).
const FILES: [&str; 4] = ["assessment.json", "use_cases.csv", "f_new.csv", "report.html"];

pub fn run_assess(a: AssessArgs) -> CliResult {
    let cases_path = a.results_dir.join("cases.csv");
    if !cases_path.is_file() {
        return Err(CliError::input(format!(
            "'{}' not found: RESULTS_DIR must hold the cases.csv written by `crashkit vru simulate --out`",
            cases_path.display()
        )));
    }
    crate::results::require_completed(&a.results_dir, "RESULTS_DIR")?;
    let clash = Clash::new()
        .input("RESULTS_DIR", &cases_path)
        .input("RESULTS_DIR", a.results_dir.join("summary.json"))
        .inputs("--tests", a.tests.iter())
        .inputs("--weights", a.weights.iter())
        .folder("--out", &a.out, FILES);
    clash.check()?;
    let (mut cases, cells) = io::read_cases(&cases_path)?;
    if let Some(w) = &a.weights {
        io::apply_weights(w, &mut cases, &cells)?;
    }
    let tests = match &a.tests {
        Some(p) => io::read_tests(p)?,
        None => Vec::new(),
    };
    if a.chains == 0 || a.draws < 2 {
        return Err(CliError::input("--chains must be >= 1 and --draws >= 2"));
    }
    check_budget(&a, &cases)?;
    if let Some(bad) = a.mp.iter().find(|m| !(0.0..=100.0).contains(*m)) {
        return Err(CliError::input(format!("--mp {bad}: penetration must be a percentage in 0..100")));
    }
    if let Some(v) = a.vif {
        if !(v.is_finite() && v >= 1.0) {
            return Err(CliError::input(format!(
                "--vif {v}: the variance-inflation factor must be a number >= 1"
            )));
        }
    }
    if !(a.target_reduction > 0.0 && a.target_reduction <= 100.0) {
        return Err(CliError::input("--target-reduction must be a percentage in (0, 100]"));
    }
    let mut cfg = AssessConfig {
        predictors: a.predictors.clone(),
        speed_covariates: a.speed_covariates.clone(),
        ci_level: a.ci,
        penetration: a.mp.iter().map(|m| m / 100.0).collect(),
        target_reduction: Some(a.target_reduction / 100.0),
        ..Default::default()
    };
    cfg.avoidance.vif = a.vif;
    cfg.avoidance.method = match a.method {
        MethodArg::Nuts => Method::Nuts,
        MethodArg::Laplace => Method::Laplace,
    };
    cfg.avoidance.nuts.chains = a.chains;
    cfg.avoidance.nuts.warmup = a.warmup;
    cfg.avoidance.nuts.draws = a.draws;
    cfg.avoidance.nuts.seed = a.seed;
    cfg.avoidance.laplace_draws = a.chains * a.draws;
    let rd = crate::results::open(&a.out, &clash)?;
    let head = json!({ "command": "vru assess", "results_dir": a.results_dir.display().to_string() });
    rd.write_summary(Status::Running, &head)?;
    let Some((result, cases, tests)) = assess_interruptible(cases, tests, cfg)? else {
        // stopped by a signal: nothing but the record that it was
        return crate::results::finish(rd, Status::Interrupted, &head);
    };
    // what produced the simulations (perception, weather, light, connectivity, road,
    // paired statistics), from the results folder's summary.json when there is one
    let sim = io::read_simulation_summary(&a.results_dir);
    let mut full =
        serde_json::to_value(&result).map_err(|e| CliError::runtime(format!("cannot encode JSON: {e}")))?;
    if let Some(o) = full.as_object_mut() {
        o.insert("simulation".into(), sim.clone().unwrap_or(Value::Null));
    }
    let text = serde_json::to_string_pretty(&full)
        .map_err(|e| CliError::runtime(format!("cannot encode JSON: {e}")))?;
    let p = rd.file("assessment.json");
    std::fs::write(&p, text).map_err(|e| write_error(&p, e))?;
    report::write_csvs(&result, rd.partial())?;
    report::write_html(&result, &cases, &tests, sim.as_ref(), &report_info(&a), rd.partial())?;
    let mut fields = summary_json(&result, &a.out, sim.as_ref());
    fields["command"] = "vru assess".into();
    fields["results_dir"] = a.results_dir.display().to_string().into();
    crate::results::finish(rd, Status::Completed, &fields)?;
    if a.json {
        print_json(&summary_json(&result, &a.out, sim.as_ref()))?;
    } else {
        print_tables(&result, &a.out);
    }
    divergence_check(&result, a.allow_divergences)
}

/// Fails loudly (exit 3) when a use case's NUTS run used still has more than 1 % divergent
/// draws after the retries of `assessment::nuts_control`, unless `allow` is set; the files
/// are written first so that the diagnosis can be read.
/// The report's metadata block: the inputs and the posterior settings of this run.
fn report_info(a: &AssessArgs) -> plot::RunInfo {
    let path = |p: &Option<PathBuf>| p.as_ref().map_or("-".to_string(), |p| p.display().to_string());
    crate::run_info::run_info()
        .input("simulation results", a.results_dir.display().to_string())
        .input("physical tests", path(&a.tests))
        .input("case weights", path(&a.weights))
        .input("avoidance predictors", a.predictors.join(", "))
        .input("speed covariates", a.speed_covariates.join(", "))
        .input("posterior", posterior_settings(a))
}

/// How the test-stage posterior was drawn, in words.
fn posterior_settings(a: &AssessArgs) -> String {
    match a.method {
        MethodArg::Nuts => format!(
            "NUTS, {} chains of {} warm-up and {} kept draws, seed {}",
            a.chains, a.warmup, a.draws, a.seed
        ),
        MethodArg::Laplace => format!("Laplace approximation, {} draws, seed {}", a.chains * a.draws, a.seed),
    }
}

fn divergence_check(a: &Assessment, allow: bool) -> CliResult {
    let limit = assessment::nuts_control::MAX_DIVERGENCE_RATE;
    let bad: Vec<String> = a
        .use_cases
        .iter()
        .filter_map(|u| {
            let c = u.avoidance.as_ref()?.convergence.as_ref()?;
            (c.divergence_rate > limit).then(|| {
                format!(
                    "{} ({:.2} % after {} run(s))",
                    u.use_case,
                    100.0 * c.divergence_rate,
                    c.attempts.len()
                )
            })
        })
        .collect();
    if bad.is_empty() || allow {
        return Ok(());
    }
    Err(CliError::unstable(format!(
        "NUTS diverged in more than {} % of the draws in {}: the posterior was not explored faithfully (see assessment.json 'convergence.attempts'); try --method laplace, more --warmup, or --allow-divergences to keep the result",
        100.0 * limit,
        bad.join(", ")
    )))
}

/// The result of the assessment with its inputs back.
type Assessed = (Assessment, Vec<assessment::Case>, Vec<assessment::TestRun>);

/// Runs the assessment on a worker thread while this one watches for SIGINT / SIGTERM
/// (the sampler has no step the command could stop at): `None` when a stop was requested
/// first (the worker is left to the process's end).
fn assess_interruptible(
    cases: Vec<assessment::Case>,
    tests: Vec<assessment::TestRun>,
    cfg: AssessConfig,
) -> CliResult<Option<Assessed>> {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::Builder::new()
        .name("assess".into())
        .spawn(move || {
            let r = assessment::assess(&cases, &tests, &cfg);
            let _ = tx.send(r.map(|a| (a, cases, tests)));
        })
        .map_err(|e| CliError::runtime(format!("cannot start the assessment thread: {e}")))?;
    loop {
        match rx.recv_timeout(std::time::Duration::from_millis(50)) {
            Ok(r) => {
                return r.map(Some).map_err(|e| match e {
                    assessment::AssessError::Numerical(m) => CliError::runtime(m),
                    other => CliError::input(other.to_string()),
                })
            }
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) if crate::interrupt::requested() => {
                return Ok(None)
            }
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {}
            Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                return Err(CliError::runtime("the assessment thread ended without a result"))
            }
        }
    }
}

/// Draws and sampler iterations against the memory and step budget.
fn check_budget(a: &AssessArgs, cases: &[assessment::Case]) -> CliResult {
    let use_cases =
        cases.iter().map(|c| c.use_case.as_str()).collect::<std::collections::BTreeSet<_>>().len();
    let params = a.predictors.len() as f64 + 1.0;
    let draws = (a.chains * a.draws) as f64 * use_cases as f64;
    crate::budget::memory(
        &format!("{use_cases} use case(s) x {} chain(s) x {} draws", a.chains, a.draws),
        draws * (params + 16.0) * 8.0 * 4.0,
    )?;
    crate::budget::count(
        "sampler iterations (use cases x chains x (warmup + draws))",
        use_cases as f64 * a.chains as f64 * (a.warmup as f64 + a.draws as f64),
        MAX_ITERATIONS,
        "lower --chains, --warmup or --draws",
    )
}

/// Most NUTS iterations of one assessment (each up to 2^10 gradients: days of CPU).
const MAX_ITERATIONS: f64 = 1e8;
