//! `crashkit vru plot-case`: a bird's-eye view of one case with its runs (baseline,
//! treatment, comparison): the VuT's outline every `--every-s` seconds and its centre
//! path, the VRU's path and outline, the lane markings and the sight obstructions, as PNG
//! or SVG. The case is regenerated from the study (`--demo`, `--config` or `--results`)
//! and simulated again, so the picture is the run of the results.

use super::export_xosc::Which;
use super::study_input::{input_err, load_cases, load_config};
use crate::error::{write_error, CliError, CliResult};
use crate::output::{print_json, print_table};
use clap::Args;
use plot::{Chart, Series, Style};
use std::path::PathBuf;
use vru_pipeline::batch;
use vru_pipeline::geom::{Polygon, Pose2, Vec2};
use vru_pipeline::sim::{Study, TraceSample};

#[derive(Args, Debug)]
pub struct PlotCaseArgs {
    /// Case id, e.g. P-CRwSO-000012.
    #[arg(long)]
    pub case: String,
    /// Take the study from this Demo's built-in configuration (2, 3 or 4).
    #[arg(long)]
    pub demo: Option<u8>,
    /// Take the study from this configuration file (TOML, the layout of `vru simulate
    /// --config`).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Results folder of `vru simulate` (its summary.json gives the configuration).
    #[arg(long)]
    pub results: Option<PathBuf>,
    /// Reconstructed cases (when the case comes from such a file).
    #[arg(long)]
    pub cases: Option<PathBuf>,
    /// Runs to draw (default: baseline, treatment and the comparison if the study has one).
    #[arg(long, value_enum, value_delimiter = ',')]
    pub runs: Vec<Which>,
    /// Interval between the drawn VuT outlines (s).
    #[arg(long, default_value_t = 0.25)]
    pub every_s: f64,
    /// Time drawn before the end of each run (contact or stop) (s).
    #[arg(long, default_value_t = 3.0)]
    pub last_s: f64,
    /// Output file (.png or .svg).
    #[arg(long)]
    pub out: PathBuf,
    /// Print one JSON object (picture written, runs drawn and their outcome) instead of the
    /// summary.
    #[arg(long)]
    pub json: bool,
}

/// A closed polygon as a line series (points then the first again, NaN to lift the pen).
fn push_outline(x: &mut Vec<f64>, y: &mut Vec<f64>, p: &Polygon) {
    for q in p.pts.iter().chain(p.pts.first()) {
        x.push(q.x);
        y.push(q.y);
    }
    x.push(f64::NAN);
    y.push(f64::NAN);
}

pub fn run(a: PlotCaseArgs) -> CliResult {
    for (k, v) in [("--every-s", a.every_s), ("--last-s", a.last_s)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(CliError::input(format!("{k} {v}: expected > 0")));
        }
    }
    let cfg = load_config(a.demo, a.config.as_ref(), a.results.as_ref())?;
    let recon = load_cases(a.cases.as_ref())?;
    let study = Study::new(cfg).map_err(input_err)?;
    let cases = batch::build_cases(&study, &recon).map_err(input_err)?;
    let Some(index) = cases.iter().position(|c| c.id == a.case) else {
        return Err(CliError::input(format!(
            "--case {}: no such case in this study ({} cases)",
            a.case,
            cases.len()
        )));
    };
    let case = &cases[index];
    let mut runs = a.runs.clone();
    if runs.is_empty() {
        runs = vec![Which::Baseline, Which::Treatment];
        if study.cfg.comparison.is_some() {
            runs.push(Which::Comparison);
        }
    }
    if runs.contains(&Which::Comparison) && study.cfg.comparison.is_none() {
        return Err(CliError::input("--runs comparison: the study has no [comparison] variant"));
    }
    let veh = case.vut_footprint.polygon().map_err(|e| CliError::input(format!("vehicle outline: {e}")))?;
    let vru = case.vru_footprint.polygon().map_err(|e| CliError::input(format!("VRU outline: {e}")))?;
    let mut chart = Chart::new(
        format!("{}: bird's-eye view, VuT outline every {} s (y exaggerated)", case.id, a.every_s),
        "x along the road [m]",
        "y to the left [m]",
    );
    chart.legend = plot::LegendAt::LowerLeft;
    let (mut xmin, mut xmax) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut outcomes = Vec::new();
    let mut vru_trace: Vec<TraceSample> = Vec::new();
    for w in &runs {
        let mut trace = Vec::new();
        let o = study.run_arm(case, index, w.arm(), Some(&mut trace)).map_err(input_err)?;
        // the last `last_s` before the end of the run (contact or stop)
        let t_end = trace.last().map_or(0.0, |s| s.t);
        let shown: Vec<&TraceSample> = trace.iter().filter(|s| s.t >= t_end - a.last_s).collect();
        let (mut ox, mut oy) = (Vec::new(), Vec::new());
        let mut next = shown.first().map_or(0.0, |s| s.t);
        for s in &shown {
            if s.t + 1e-9 >= next || std::ptr::eq(*s, *shown.last().unwrap_or(s)) {
                push_outline(&mut ox, &mut oy, &veh.transformed(&s.vut));
                next = s.t + a.every_s;
            }
            xmin = xmin.min(s.vut.pos.x);
            xmax = xmax.max(s.vut.pos.x);
        }
        let what = if o.collision {
            format!("collision at {:.1} km/h", o.speed_kph)
        } else {
            format!("no collision, {:.2} m clearance", o.min_distance_m)
        };
        chart.series.push(
            Series::line(format!("{} ({}, {what})", w.label(), o.maneuver.as_str()), ox, oy)
                .with_style(Style::Thin),
        );
        let (cx, cy): (Vec<f64>, Vec<f64>) = shown.iter().map(|s| (s.vut.pos.x, s.vut.pos.y)).unzip();
        chart.series.push(Series::line("", cx, cy));
        outcomes.push(serde_json::json!({
            "run": w.label(), "collision": o.collision, "collision_speed_kph": o.speed_kph,
            "maneuver": o.maneuver.as_str(), "min_distance_m": o.min_distance_m, "trigger_s": o.trigger_s,
            "ttc_trigger_s": o.ttc_trigger_s, "lane_exceedance_m": o.lane_exceedance_m,
        }));
        if vru_trace.is_empty() || trace.len() > vru_trace.len() {
            vru_trace = trace;
        }
    }
    let t_end = vru_trace.last().map_or(0.0, |s| s.t);
    let vru_pts: Vec<&TraceSample> = vru_trace.iter().filter(|s| s.t >= t_end - a.last_s).collect();
    let (vx, vy): (Vec<f64>, Vec<f64>) = vru_pts.iter().map(|s| (s.vru.x, s.vru.y)).unzip();
    chart.series.push(Series::line("VRU path", vx, vy));
    if let Some(s) = vru_pts.last() {
        let (mut ox, mut oy) = (Vec::new(), Vec::new());
        push_outline(
            &mut ox,
            &mut oy,
            &vru.transformed(&Pose2 { pos: Vec2::new(s.vru.x, s.vru.y), heading: s.vru.heading }),
        );
        chart.series.push(Series::line("VRU at the end of the longest run", ox, oy));
    }
    if let Some(l) = case.lane {
        let (x0, x1) = (xmin - 2.0, xmax + 2.0);
        chart.series.push(Series::line(
            "lane markings",
            vec![x0, x1, f64::NAN, x0, x1],
            vec![l.y_left, l.y_left, f64::NAN, l.y_right, l.y_right],
        ));
    }
    if !case.obstructions.is_empty() {
        let (mut ox, mut oy) = (Vec::new(), Vec::new());
        for p in &case.obstructions {
            push_outline(&mut ox, &mut oy, p);
        }
        chart.series.push(Series::line("sight obstructions", ox, oy));
    }
    results_dir::Clash::new()
        .inputs("--config", a.config.iter())
        .inputs("--results", a.results.iter().map(|r| r.join("cases.csv")))
        .inputs("--cases", a.cases.iter())
        .output("--out", &a.out)
        .check()?;
    plot::render(&chart, &a.out).map_err(|e| write_error(&a.out, e))?;
    if a.json {
        return print_json(
            &serde_json::json!({"case_id": case.id, "out": a.out.display().to_string(), "runs": outcomes}),
        );
    }
    let rows: Vec<(String, String)> = outcomes
        .iter()
        .map(|o| {
            (o["run"].as_str().unwrap_or("").to_string(), format!("{} {}", o["maneuver"], o["collision"]))
        })
        .collect();
    let rows: Vec<(&str, String, &str)> = rows.iter().map(|(k, v)| (k.as_str(), v.clone(), "")).collect();
    print_table(&format!("vru plot-case {} -> {}", case.id, a.out.display()), &rows);
    Ok(())
}
