//! `crashkit pulse plot`: deceleration and velocity change of pulses, or a basis.

use super::generate::load_basis;
use super::io::{label_of, read_pulse};
use crate::error::{CliError, CliResult};
use crate::output::print_json;
use clap::Args;
use plot::{Band, Chart, Quantity, Series, Style};
use pulses::{Pulse, PulseMetrics, G0};
use serde::Serialize;
use std::path::{Path, PathBuf};

#[derive(Args, Debug)]
pub struct PlotArgs {
    /// Pulse files (CSV or ISO-MME), or basis CSVs with --basis.
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// Output picture: .png or .svg.
    #[arg(long)]
    out: PathBuf,
    /// Treat the files as basis CSVs and plot mean shape and eigenvectors.
    #[arg(long)]
    basis: bool,
    /// Title of the pulse charts.
    #[arg(long)]
    title: Option<String>,
    /// ISO-MME channel code to read (`?` wildcards); default: the vehicle X acceleration.
    #[arg(long)]
    channel: Option<String>,
    /// Print one JSON object (the picture written, each pulse's legend, delta-v and peak)
    /// instead of the summary line.
    #[arg(long)]
    json: bool,
}

/// What `pulse plot --json` reports of one plotted pulse.
#[derive(Serialize)]
struct Plotted {
    file: String,
    label: String,
    /// `None` when the pulse has no metrics (e.g. no deceleration phase).
    delta_v_kph: Option<f64>,
    peak_g: Option<f64>,
    duration_ms: Option<f64>,
}

pub fn run(a: PlotArgs) -> CliResult {
    results_dir::Clash::new().inputs("FILES", &a.files).output("--out", &a.out).check()?;
    if a.basis {
        return plot_bases(&a.files, &a.out, a.json);
    }
    let mut pulses = Vec::new();
    let mut rows = Vec::new();
    for f in &a.files {
        let l = read_pulse(f, a.channel.as_deref())?;
        let m = PulseMetrics::compute(&l.pulse, None).ok();
        rows.push(Plotted {
            file: f.display().to_string(),
            label: String::new(),
            delta_v_kph: m.as_ref().map(|m| m.delta_v_m_s * 3.6),
            peak_g: m.as_ref().map(|m| m.peak_m_s2 / G0),
            duration_ms: m.as_ref().map(|m| m.duration_s * 1e3),
        });
        pulses.push(l.pulse);
    }
    legends(&mut rows);
    let named: Vec<(String, Pulse)> = rows.iter().map(|r| r.label.clone()).zip(pulses).collect();
    plot_pulses(&named, &a.out, a.title.as_deref().unwrap_or("Crash pulses"))?;
    if a.json {
        return print_json(&serde_json::json!({
            "out": a.out.display().to_string(), "kind": "pulses", "count": rows.len(), "pulses": rows,
        }));
    }
    outln!("plotted {} pulse(s) -> {}", rows.len(), a.out.display());
    Ok(())
}

/// Legends by physical name: the delta-v (`56 km/h`); pulses that share it also get their
/// file name (`56 km/h (dv56_s2)`), a pulse without metrics only its file name.
fn legends(rows: &mut [Plotted]) {
    let dv: Vec<Option<String>> =
        rows.iter().map(|r| r.delta_v_kph.map(|v| format!("{} km/h", Quantity::Speed.format(v)))).collect();
    for (i, r) in rows.iter_mut().enumerate() {
        let file = label_of(Path::new(&r.file));
        r.label = match &dv[i] {
            Some(d) if dv.iter().filter(|x| x.as_ref() == Some(d)).count() > 1 => format!("{d} ({file})"),
            Some(d) => d.clone(),
            None => file,
        };
    }
}

fn render(charts: &[Chart], out: &Path) -> CliResult {
    plot::render_grid(charts, 2, out).map_err(|e| match e {
        plot::PlotError::Extension(_) | plot::PlotError::Empty { .. } | plot::PlotError::Length { .. } => {
            CliError::input(e.to_string())
        }
        plot::PlotError::Draw { .. } => CliError::runtime(e.to_string()),
    })
}

/// Most families are drawn as thin lines with their mean and range; up to this many
/// pulses each gets its own labelled line.
const LABELLED: usize = 12;

/// Plots named pulses: deceleration `[g]` and velocity change `[km/h]` against time `[ms]`.
pub fn plot_pulses(pulses: &[(String, Pulse)], out: &Path, title: &str) -> CliResult {
    let mut acc = Chart::new(format!("{title}: deceleration"), "time [ms]", "deceleration [g]");
    let mut vel = Chart::new(format!("{title}: velocity change"), "time [ms]", "velocity change [km/h]");
    let family = pulses.len() > LABELLED;
    for (name, p) in pulses.iter().take(400) {
        let t: Vec<f64> = p.times().iter().map(|t| t * 1e3).collect();
        let dv: Vec<f64> = p.velocity_change().iter().map(|v| v * 3.6).collect();
        let (label, style) = if family { (String::new(), Style::Thin) } else { (name.clone(), Style::Line) };
        acc.series.push(Series::line(label.clone(), t.clone(), p.accel_g()).with_style(style));
        vel.series.push(Series::line(label, t, dv).with_style(style));
    }
    if family {
        // common grid: finest step over the union of the records
        let dt = pulses.iter().map(|(_, p)| p.dt).fold(f64::INFINITY, f64::min);
        let t0 = pulses.iter().map(|(_, p)| p.t0).fold(f64::INFINITY, f64::min);
        let t1 = pulses.iter().map(|(_, p)| p.t_end()).fold(f64::NEG_INFINITY, f64::max);
        let n = (((t1 - t0) / dt).ceil() as usize + 1).min(20_000);
        let step = (t1 - t0) / (n - 1).max(1) as f64;
        let grid: Vec<f64> = (0..n).map(|k| t0 + k as f64 * step).collect();
        let sample = |p: &Pulse, v: &[f64], t: f64, after: f64| -> f64 {
            let x = (t - p.t0) / p.dt;
            if x < 0.0 {
                return 0.0;
            }
            let k = x.floor() as usize;
            if k + 1 >= v.len() {
                return after;
            }
            let f = x - k as f64;
            v[k] * (1.0 - f) + v[k + 1] * f
        };
        let mut bands =
            [(vec![f64::INFINITY; n], vec![f64::NEG_INFINITY; n], vec![0.0; n]), Default::default()];
        bands[1] = bands[0].clone();
        for (_, p) in pulses {
            let a = p.accel_g();
            let dv: Vec<f64> = p.velocity_change().iter().map(|v| v * 3.6).collect();
            let last_dv = dv.last().copied().unwrap_or(0.0);
            for (k, &t) in grid.iter().enumerate() {
                for (b, val) in [(0, sample(p, &a, t, 0.0)), (1, sample(p, &dv, t, last_dv))] {
                    bands[b].0[k] = bands[b].0[k].min(val);
                    bands[b].1[k] = bands[b].1[k].max(val);
                    bands[b].2[k] += val / pulses.len() as f64;
                }
            }
        }
        let tm: Vec<f64> = grid.iter().map(|t| t * 1e3).collect();
        for (chart, (lo, hi, mean)) in [&mut acc, &mut vel].into_iter().zip(bands) {
            chart.bands.push(Band {
                label: format!("range of {} pulses", pulses.len()),
                x: tm.clone(),
                lo,
                hi,
            });
            // the mean goes first: it takes the palette's first colour and stays legible
            chart.series.insert(0, Series::line(format!("mean of {}", pulses.len()), tm.clone(), mean));
        }
    }
    render(&[acc, vel], out)
}

fn plot_bases(files: &[PathBuf], out: &Path, json: bool) -> CliResult {
    let mut mean = Chart::new("Basis: mean shape m(tau)", "normalised time tau = t/T [-]", "g(tau) [-]");
    let mut modes = Chart::new("Basis: eigenvectors", "normalised time tau = t/T [-]", "ev_i(tau) [-]");
    let mut eigenvectors = Vec::new();
    for f in files {
        let b = load_basis(Some(f))?;
        let tag = if files.len() > 1 { format!("{} ", label_of(f)) } else { String::new() };
        mean.series.push(Series::line(format!("{tag}mean"), b.tau.clone(), b.mean.clone()));
        for (i, m) in b.modes.iter().enumerate() {
            modes.series.push(Series::line(format!("{tag}ev{}", i + 1), b.tau.clone(), m.clone()));
        }
        eigenvectors
            .push(serde_json::json!({"file": f.display().to_string(), "eigenvectors": b.modes.len()}));
    }
    render(&[mean, modes], out)?;
    if json {
        return print_json(&serde_json::json!({
            "out": out.display().to_string(), "kind": "basis", "count": files.len(), "bases": eigenvectors,
        }));
    }
    outln!("plotted {} basis file(s) -> {}", files.len(), out.display());
    Ok(())
}
