//! `crashkit pulse generate`: pulses from the eigenvector model.

use super::io::write_pulse_csv;
use super::{lib_err, lib_err_in};
use crate::error::{write_error, CliError, CliResult};
use crate::output::print_json;
use crate::{budget, interrupt, results};
use clap::{Args, ValueEnum};
use plot::Quantity as Q;
use pulses::{iso_mme, Basis, DurationModel, GenerateOptions, Generated, PulseMetrics, ScoreStat, G0};
use results_dir::{Clash, Status};
use serde::Serialize;
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    Csv,
    Mme,
}

#[derive(Args, Debug)]
pub struct GenerateArgs {
    /// Velocity change(s) in km/h, comma-separated (Demo 1: 25,40,56,75); one pulse (or one
    /// family of --samples) per value.
    #[arg(long, value_delimiter = ',', required = true, allow_hyphen_values = true)]
    delta_v_kph: Vec<f64>,
    /// Explicit eigenvector scores, comma-separated (default: the basis's score means).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, conflicts_with = "samples")]
    scores: Option<Vec<f64>>,
    /// Number of pulses drawn per delta-v from the score distributions.
    #[arg(long)]
    samples: Option<u64>,
    /// Seed of the draws (ChaCha20; draw k uses stream k, so it does not depend on N).
    #[arg(long, default_value_t = 0, requires = "samples")]
    seed: u64,
    /// Basis CSV (tau,mean,ev1,...); default: the shipped generic basis.
    #[arg(long)]
    basis: Option<PathBuf>,
    /// Score means overriding the basis's distributions (comma-separated).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    score_mean: Option<Vec<f64>>,
    /// Score standard deviations overriding the basis's distributions (comma-separated).
    #[arg(long, value_delimiter = ',')]
    score_sd: Option<Vec<f64>>,
    /// Pulse duration in ms (default: the T(delta-v) model of docs/pulses.md, 120 ms at
    /// 20 km/h to 70 ms at 80 km/h).
    #[arg(long)]
    duration_ms: Option<f64>,
    /// Sample step in ms.
    #[arg(long, default_value_t = 0.1)]
    dt_ms: f64,
    /// Record length in ms (zeros after the pulse); default: the pulse duration.
    #[arg(long)]
    record_ms: Option<f64>,
    /// Largest negative area of a raw shape that is clipped (fraction of delta-v); beyond it
    /// explicit scores are rejected and draws are repeated.
    #[arg(long, default_value_t = 0.1)]
    max_clip: f64,
    /// Output format (default: from --out's extension, csv for a folder).
    #[arg(long, value_enum)]
    format: Option<Format>,
    /// Output: FILE.csv or FILE.mme for one pulse, else a folder (one file per pulse plus
    /// pulses.json).
    #[arg(long)]
    out: PathBuf,
    /// Also plot the generated pulses to this PNG or SVG.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct Row {
    file: String,
    delta_v_kph: f64,
    duration_ms: f64,
    scores: Vec<f64>,
    sample: Option<u64>,
    clipped_area: f64,
    redraws: u32,
    peak_g: f64,
    t_peak_s: f64,
    olc_g: f64,
    max_crush_m: f64,
}

#[derive(Serialize)]
struct Report {
    basis: String,
    seed: Option<u64>,
    dt_s: f64,
    duration_model: DurationModel,
    pulses: Vec<Row>,
}

pub fn load_basis(path: Option<&Path>) -> CliResult<Basis> {
    match path {
        None => Ok(Basis::generic()),
        Some(p) => {
            let text = input_text::read(p)
                .map_err(|e| CliError::input(format!("cannot read basis: {}", e.message)))?;
            Basis::parse_csv(&text, &p.display().to_string()).map_err(lib_err)
        }
    }
}

fn kph_tag(v: f64) -> String {
    let s = format!("{}", (v * 1000.0).round() / 1000.0);
    format!("dv{}kph", s.replace('.', "p").replace('-', "m"))
}

/// Most pulses one run writes (one file each).
const MAX_PULSES: f64 = 1e6;

/// One pulse to make: (file stem, delta-v in km/h, sample index).
type Job = (String, f64, Option<u64>);

fn jobs(a: &GenerateArgs) -> Vec<Job> {
    let mut v = Vec::new();
    for &dv in &a.delta_v_kph {
        match a.samples {
            Some(n) => {
                let width = (n.max(1) - 1).to_string().len().max(3);
                v.extend((0..n).map(|i| (format!("{}_s{:0width$}", kph_tag(dv), i), dv, Some(i))));
            }
            None => v.push((kph_tag(dv), dv, None)),
        }
    }
    v
}

pub fn run(a: GenerateArgs) -> CliResult {
    // a single output file against the inputs before anything is read (the folder's files
    // are checked once their names are known)
    if a.out.extension().is_some() {
        let mut c = Clash::new().inputs("--basis", a.basis.iter()).output("--out", &a.out);
        if let Some(p) = &a.plot {
            c = c.output("--plot", p);
        }
        c.check()?;
    }
    let basis = load_basis(a.basis.as_deref())?;
    let k = basis.n_modes();
    if let Some(v) = a.delta_v_kph.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
        return Err(CliError::input(format!("--delta-v-kph {v}: expected positive speeds in km/h")));
    }
    if !(a.dt_ms.is_finite() && a.dt_ms > 0.0) {
        return Err(CliError::input(format!("--dt-ms {}: expected a positive step", a.dt_ms)));
    }
    if let Some(d) = a.duration_ms.filter(|d| !(d.is_finite() && *d > 0.0)) {
        return Err(CliError::input(format!("--duration-ms {d}: expected a positive duration")));
    }
    if let Some(r) = a.record_ms.filter(|r| !(r.is_finite() && *r > 0.0)) {
        return Err(CliError::input(format!("--record-ms {r}: expected a positive length")));
    }
    if a.samples == Some(0) {
        return Err(CliError::input("--samples 0: expected at least one pulse per delta-v"));
    }
    let model = match a.duration_ms {
        Some(t_ms) => DurationModel::Fixed { t_ms },
        None => DurationModel::default(),
    };
    let opts =
        GenerateOptions { dt: a.dt_ms * 1e-3, record_s: a.record_ms.map(|r| r * 1e-3), max_clip: a.max_clip };
    let len_check = |name: &str, v: &Option<Vec<f64>>| -> CliResult {
        match v {
            Some(v) if v.len() != k => Err(CliError::input(format!(
                "--{name} has {} value(s); basis '{}' has {k} eigenvector(s)",
                v.len(),
                basis.name
            ))),
            _ => Ok(()),
        }
    };
    len_check("scores", &a.scores)?;
    len_check("score-mean", &a.score_mean)?;
    len_check("score-sd", &a.score_sd)?;
    // score distributions: basis metadata, overridden per option
    let stats: Option<Vec<ScoreStat>> = {
        let means = a.score_mean.clone().or_else(|| basis.score_means());
        let sds = a.score_sd.clone().or_else(|| basis.score_sds());
        match (means, sds) {
            (Some(m), Some(s)) => Some(
                m.iter()
                    .zip(&s)
                    .map(|(&mean, &sd)| ScoreStat { mean, sd, explained_variance: None })
                    .collect(),
            ),
            _ => None,
        }
    };
    if a.samples.is_some() && stats.is_none() {
        return Err(CliError::input(format!(
            "basis '{}' has no score distributions: add '# ev1: score_mean=.. score_sd=..' \
             lines or pass --score-mean and --score-sd",
            basis.name
        )));
    }
    let fmt_from_ext =
        match a.out.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase()).as_deref() {
            Some("csv") => Some(Format::Csv),
            Some("mme") => Some(Format::Mme),
            _ => None,
        };
    let single_file = fmt_from_ext.is_some();
    let n_pulses = a.delta_v_kph.len() as f64 * a.samples.map_or(1.0, |n| n as f64);
    if single_file && n_pulses > 1.0 {
        return Err(CliError::input(format!(
            "{n_pulses} pulses requested but --out '{}' is one file; give a folder",
            a.out.display()
        )));
    }
    let format = a.format.or(fmt_from_ext).unwrap_or(Format::Csv);
    if single_file && a.format.is_some() && a.format != fmt_from_ext {
        return Err(CliError::input(format!(
            "--format disagrees with the extension of --out '{}'",
            a.out.display()
        )));
    }
    check_budget(&a, &model, &opts, n_pulses)?;
    let jobs = jobs(&a);
    let mut clash = Clash::new().inputs("--basis", a.basis.iter());
    if let Some(p) = &a.plot {
        clash = clash.output("--plot", p);
    }
    let report_head = Report {
        basis: basis.name.clone(),
        seed: a.samples.map(|_| a.seed),
        dt_s: opts.dt,
        duration_model: model,
        pulses: Vec::new(),
    };
    let make = |job: &Job| -> CliResult<Generated> {
        let (_, v, sample) = job;
        let dv = v / 3.6;
        let t = model.duration_s(dv);
        match (sample, &stats) {
            (Some(i), Some(st)) => pulses::sample(&basis, st, dv, t, a.seed, *i, &opts).map_err(lib_err),
            _ => {
                let scores = a
                    .scores
                    .clone()
                    .or_else(|| stats.as_ref().map(|s| s.iter().map(|x| x.mean).collect()))
                    .unwrap_or_else(|| vec![0.0; k]);
                pulses::generate(&basis, dv, t, &scores, &opts)
                    .map_err(|e| lib_err_in(&format!("{v} km/h"), e))
            }
        }
    };
    let comments = |g: &Generated, sample: Option<u64>| {
        vec![
            format!("crashkit pulse generate: basis {}", basis.name),
            format!(
                "delta_v_kph={} duration_ms={} scores={:?} clipped_area={} sample={} seed={}",
                g.delta_v * 3.6,
                g.duration_s * 1e3,
                g.scores,
                g.clipped_area,
                sample.map_or("none".into(), |s| s.to_string()),
                if a.samples.is_some() { a.seed.to_string() } else { "none".into() }
            ),
            "deceleration positive when the vehicle slows down".to_string(),
        ]
    };
    if single_file {
        clash.output("--out", &a.out).check()?;
        let g = make(&jobs[0])?;
        let c = comments(&g, None);
        match format {
            Format::Csv => write_pulse_csv(&a.out, &g.pulse, &c, true)?,
            Format::Mme => {
                iso_mme::write_pulse(&a.out, &g.pulse, &format!("crashkit generic pulse {}", jobs[0].0), &c)
                    .map_err(lib_err)?
            }
        }
        let row = row_of(&a.out, &g, None)?;
        if let Some(p) = &a.plot {
            super::plot::plot_pulses(&[(label_of(&g, None), g.pulse.clone())], p, "Generated crash pulses")?;
        }
        let report = Report { pulses: vec![row], ..report_head };
        return print_report(&a, &report, &a.out);
    }
    let file_of = |name: &str| match format {
        Format::Csv => format!("{name}.csv"),
        Format::Mme => name.to_string(),
    };
    let mut names: Vec<String> = jobs.iter().map(|j| file_of(&j.0)).collect();
    names.push("pulses.json".into());
    let clash = clash.folder("--out", &a.out, &names);
    drop(names);
    let rd = results::open(&a.out, &clash)?;
    let head =
        serde_json::json!({ "command": "pulse generate", "pulses_planned": jobs.len(), "basis": basis.name });
    rd.write_summary(Status::Running, &head)?;
    let json_path = rd.file("pulses.json");
    let mut json = PulsesJson::create(&json_path, &report_head)?;
    let keep_for_plot = a.plot.is_some();
    let mut plotted: Vec<(String, pulses::Pulse)> = Vec::new();
    let mut shown: Vec<Row> = Vec::new();
    let mut done = 0usize;
    let mut status = Status::Completed;
    for job in &jobs {
        if interrupt::requested() {
            status = Status::Interrupted;
            break;
        }
        let g = make(job)?;
        let name = &job.0;
        let (path, final_path) = match format {
            Format::Csv => (rd.file(&format!("{name}.csv")), rd.final_path(&format!("{name}.csv"))),
            Format::Mme => {
                let rel = format!("{name}/{name}.mme");
                let dir = rd.file(name);
                std::fs::create_dir_all(&dir).map_err(|e| write_error(&dir, e))?;
                (rd.file(&rel), rd.final_path(&rel))
            }
        };
        let c = comments(&g, job.2);
        match format {
            Format::Csv => write_pulse_csv(&path, &g.pulse, &c, false)?,
            Format::Mme => {
                iso_mme::write_pulse(&path, &g.pulse, &format!("crashkit generic pulse {name}"), &c)
                    .map_err(lib_err)?
            }
        }
        let row = row_of(&final_path, &g, job.2)?;
        json.row(&row)?;
        if shown.len() < SHOWN {
            shown.push(row);
        }
        if keep_for_plot {
            plotted.push((label_of(&g, job.2), g.pulse));
        }
        done += 1;
    }
    json.finish()?;
    if let Some(p) = &a.plot {
        super::plot::plot_pulses(&plotted, p, "Generated crash pulses")?;
    }
    let tail = serde_json::json!({
        "command": "pulse generate", "pulses_planned": jobs.len(), "pulses": done, "basis": basis.name,
        "report": "pulses.json",
    });
    let pulses_json = rd.final_path("pulses.json");
    let finished = results::finish(rd, status, &tail);
    if a.json {
        // the report is on disk, streamed; copy it rather than holding every row
        let text = input_text::read(&pulses_json).map_err(|e| CliError::runtime(e.message))?;
        outln!("{}", text.trim_end());
    } else {
        let report = Report { pulses: shown, ..report_head };
        print_table_of(&report, &a.out, done);
    }
    finished
}

/// Rows of the table printed (all are in pulses.json).
const SHOWN: usize = 40;

fn label_of(g: &Generated, sample: Option<u64>) -> String {
    match sample {
        Some(i) => format!("{} km/h #{i}", Q::Speed.format(g.delta_v * 3.6)),
        None => format!("{} km/h", Q::Speed.format(g.delta_v * 3.6)),
    }
}

fn row_of(path: &Path, g: &Generated, sample: Option<u64>) -> CliResult<Row> {
    let m = PulseMetrics::compute(&g.pulse, None).map_err(lib_err)?;
    Ok(Row {
        file: path.display().to_string(),
        delta_v_kph: g.delta_v * 3.6,
        duration_ms: g.duration_s * 1e3,
        scores: g.scores.clone(),
        sample,
        clipped_area: g.clipped_area,
        redraws: g.redraws,
        peak_g: m.peak_m_s2 / G0,
        t_peak_s: m.t_peak_s,
        olc_g: m.olc_m_s2 / G0,
        max_crush_m: m.max_crush_m,
    })
}

/// Pulse count, memory (the pulse being made, and every pulse when they are plotted) and
/// disk space (about 60 bytes per CSV sample), before anything is made.
fn check_budget(a: &GenerateArgs, model: &DurationModel, opts: &GenerateOptions, n_pulses: f64) -> CliResult {
    budget::count(
        "pulses (delta-v values x --samples)",
        n_pulses,
        MAX_PULSES,
        "split the family over several runs (draw k of a seed does not depend on the number of draws)",
    )?;
    let longest = a
        .delta_v_kph
        .iter()
        .map(|v| model.duration_s(v / 3.6))
        .fold(0.0f64, f64::max)
        .max(opts.record_s.unwrap_or(0.0));
    let points = longest / opts.dt + 1.0;
    let kept = if a.plot.is_some() { n_pulses } else { 1.0 };
    budget::memory(
        &format!("{n_pulses} pulse(s) of up to {points:.3e} samples (--dt-ms {})", a.dt_ms),
        points * 8.0 * (4.0 + 2.0 * kept),
    )?;
    let dir = if a.out.extension().is_some() { a.out.parent().unwrap_or(Path::new(".")) } else { &a.out };
    budget::disk("the pulse files", dir, n_pulses * points * 60.0)
}

/// `pulses.json` written row by row: the report's fields, then `"pulses": [` one row per
/// line `]}`; the rows are never all in memory.
struct PulsesJson {
    file: std::io::BufWriter<std::fs::File>,
    path: PathBuf,
    rows: usize,
}

impl PulsesJson {
    fn create(path: &Path, head: &Report) -> CliResult<PulsesJson> {
        use std::io::Write;
        let f = std::fs::File::create(path).map_err(|e| write_error(path, e))?;
        let mut file = std::io::BufWriter::new(f);
        let head = serde_json::to_string(head).map_err(|e| CliError::runtime(e.to_string()))?;
        // `{"basis":...,"pulses":[]}` opened before its final `]}`
        let open = head.strip_suffix("[]}").ok_or_else(|| CliError::runtime("internal: report layout"))?;
        file.write_all(open.as_bytes())
            .and_then(|_| file.write_all(b"[\n"))
            .map_err(|e| write_error(path, e))?;
        Ok(PulsesJson { file, path: path.to_path_buf(), rows: 0 })
    }
    fn row(&mut self, r: &Row) -> CliResult {
        use std::io::Write;
        let s = serde_json::to_string(r).map_err(|e| CliError::runtime(e.to_string()))?;
        let sep: &[u8] = if self.rows == 0 { b"" } else { b",\n" };
        self.rows += 1;
        self.file
            .write_all(sep)
            .and_then(|_| self.file.write_all(s.as_bytes()))
            .map_err(|e| write_error(&self.path, e))
    }
    fn finish(mut self) -> CliResult {
        use std::io::Write;
        self.file.write_all(b"\n]}\n").and_then(|_| self.file.flush()).map_err(|e| write_error(&self.path, e))
    }
}

fn print_report(a: &GenerateArgs, report: &Report, out: &Path) -> CliResult {
    if a.json {
        return print_json(report);
    }
    print_table_of(report, out, report.pulses.len());
    Ok(())
}

fn print_table_of(report: &Report, out: &Path, total: usize) {
    outln!("{total} pulse(s) from basis {} -> {}", report.basis, out.display());
    outln!(
        "  {:>10} {:>9} {:>8} {:>8} {:>9} {:>8}  scores",
        "dv [km/h]",
        "T [ms]",
        "peak [g]",
        "OLC [g]",
        "crush [m]",
        "clip"
    );
    for r in report.pulses.iter().take(SHOWN) {
        outln!(
            "  {:>10} {:>9} {:>8} {:>8} {:>9} {:>8}  {}",
            Q::Speed.format(r.delta_v_kph),
            Q::Time.format(r.duration_ms),
            Q::Acceleration.format(r.peak_g),
            Q::Acceleration.format(r.olc_g),
            Q::Measure.format(r.max_crush_m),
            Q::Measure.format(r.clipped_area),
            r.scores.iter().map(|s| Q::Other.format(*s)).collect::<Vec<_>>().join(",")
        );
    }
    if total > SHOWN.min(report.pulses.len()) {
        outln!("  ... {} more (see pulses.json)", total - SHOWN.min(report.pulses.len()));
    }
}
