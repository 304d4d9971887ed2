//! `crashkit report DIR --out report.html [--format html|md]`: one self-contained page for a
//! restraint engineer comparing the restraint settings of a matrix (or sweep) results
//! folder: pulses, side-view kinematics, belt forces, criteria and risks per body region
//! side by side, dose-response curves, E and its sensitivity to X, benefit under market
//! penetration, and the metadata of the run. Charts are inline SVG (text stays text); the
//! Markdown form writes them as SVG files next to the page.

use super::report_charts as charts;
use crate::error::{write_error, CliError, CliResult};
use clap::Args;
use occupant_study::benefit::Benefit;
use occupant_study::execute::{read_case, CaseRecord};
use occupant_study::manifest::Manifest;
use occupant_study::summary::{CaseRow, FailedRow, Summary, SweepPoint};
use plot::{Chart, Quantity as Q};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// `crashkit report`.
#[derive(Args, Debug)]
pub struct ReportArgs {
    /// Results folder of `crashkit matrix`, `sweep` or `merge`.
    dir: PathBuf,
    /// Output page (e.g. report.html, or report.md with --format md).
    #[arg(long)]
    out: PathBuf,
    /// `html` (self-contained) or `md` (charts as SVG files in `<out>_files/`).
    #[arg(long, default_value = "html")]
    format: String,
    /// Print one JSON object (page written, cases, failed cases, charts) instead of the
    /// summary line.
    #[arg(long)]
    json: bool,
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

fn read_json<T: serde::de::DeserializeOwned>(p: &Path) -> CliResult<T> {
    let t = std::fs::read_to_string(p).map_err(|e| CliError::input(format!("{}: {e}", p.display())))?;
    serde_json::from_str(&t).map_err(|e| CliError::input(format!("{}: {e}", p.display())))
}

/// A page under construction: HTML or Markdown, charts inline or as files.
struct Page {
    md: bool,
    body: String,
    files: Vec<(String, String)>,
    stem: String,
}

impl Page {
    fn h2(&mut self, t: &str) {
        if self.md {
            let _ = writeln!(self.body, "\n## {t}\n");
        } else {
            let _ = writeln!(self.body, "<h2>{}</h2>", esc(t));
        }
    }
    fn p(&mut self, t: &str) {
        if self.md {
            let _ = writeln!(self.body, "{t}\n");
        } else {
            let _ = writeln!(self.body, "<p>{}</p>", esc(t));
        }
    }
    fn chart(&mut self, c: &Chart) {
        match plot::svg_string(c) {
            Ok(svg) => self.svg(&svg, &c.title),
            Err(e) => self.p(&format!("chart '{}' not drawn: {e}", c.title)),
        }
    }
    fn svg(&mut self, svg: &str, title: &str) {
        if self.md {
            let name = format!("{}_files/fig{:02}.svg", self.stem, self.files.len() + 1);
            let _ = writeln!(self.body, "![{title}]({name})\n");
            self.files.push((name, svg.to_string()));
        } else {
            let _ = writeln!(self.body, "<figure class=\"plot\">{svg}</figure>");
        }
    }
    fn table(&mut self, head: &[String], rows: &[Vec<String>]) {
        if self.md {
            let _ = writeln!(self.body, "| {} |", head.join(" | "));
            let _ = writeln!(self.body, "|{}|", head.iter().map(|_| "---").collect::<Vec<_>>().join("|"));
            for r in rows {
                let _ = writeln!(self.body, "| {} |", r.join(" | "));
            }
            self.body.push('\n');
        } else {
            self.body.push_str("<table><thead><tr>");
            for h in head {
                let _ = write!(self.body, "<th>{}</th>", esc(h));
            }
            self.body.push_str("</tr></thead><tbody>");
            for r in rows {
                self.body.push_str("<tr>");
                for c in r {
                    let _ = write!(self.body, "<td>{}</td>", esc(c));
                }
                self.body.push_str("</tr>");
            }
            self.body.push_str("</tbody></table>\n");
        }
    }
}

/// The metadata block: the results folder and the run that wrote it (study, runner, the
/// run's version, date and command line), then this report's crashkit, date and command.
fn metadata(pg: &mut Page, m: &Manifest, dir: &Path, b: Option<&Benefit>) {
    let mut info = crate::run_info::run_info()
        .input("results folder", dir.display().to_string())
        .input("study file", m.study.source.clone())
        .input("study", m.study.title.clone())
        .input("kind", format!("{} (shard {})", m.kind, m.shard))
        .input("case runner", m.runner.clone())
        .input("run by crashkit version", m.crashkit_version.clone())
        .input("run date (UTC)", m.date_utc.clone())
        .input("run command line", m.command.join(" "))
        .input(
            "pulse basis and scores",
            format!("{} {:?}", m.study.pulses.basis.name, m.study.pulses.scores),
        );
    for (i, a) in b.map(|b| b.assumptions.clone()).unwrap_or_default().iter().enumerate() {
        info = info.input(format!("assumption {}", i + 1), a.clone());
    }
    let block = if pg.md { info.markdown() } else { info.html() };
    pg.body.push_str(&block);
}

fn criteria_table(pg: &mut Page, rows: &[CaseRow]) {
    let head: Vec<String> = [
        "configuration",
        "occupant",
        "dv [km/h]",
        "HIC15",
        "BrIC",
        "NFR3+",
        "lumbar strain",
        "chest [mm]",
        "upper shoulder [kN]",
        "lap [kN]",
        "submarining",
        "P skull",
        "P brain",
        "P thorax",
        "P lumbar",
        "P combined",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let body: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            vec![
                r.configuration.clone(),
                r.occupant.clone(),
                Q::Speed.format(r.delta_v_kph),
                Q::Criterion.format(r.hic15),
                Q::Criterion.format(r.bric),
                Q::Probability.format(r.nfr3plus),
                Q::Measure.format(r.lumbar_strain),
                Q::Measure.format(1e3 * r.chest_deflection_m),
                Q::Measure.format(r.belt_upper_shoulder_n / 1e3),
                Q::Measure.format(r.belt_lap_n / 1e3),
                match r.submarining_time_s {
                    Some(t) => format!("yes, {} ms", Q::Time.format(t * 1e3)),
                    None => "no".into(),
                },
                Q::Probability.format(r.p_ais3plus.head_hic),
                Q::Probability.format(r.p_ais3plus.head_bric),
                Q::Probability.format(r.p_ais3plus.thorax),
                Q::Probability.format(r.p_ais3plus.lumbar),
                Q::Probability.format(r.p_combined),
            ]
        })
        .collect();
    pg.table(&head, &body);
}

/// The cases without a result, with the runner's diagnosis.
fn failed_table(pg: &mut Page, rows: &[FailedRow]) {
    pg.h2(&format!("Failed cases ({})", rows.len()));
    pg.p("These cases have no result (none is made up): they are left out of the tables, charts and dose-response fits above and below. Unstable runs keep their folder (failed.json, model.toml, the history up to the stop).");
    let head: Vec<String> = ["case", "configuration", "occupant", "dv [km/h]", "kind", "diagnosis", "folder"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let body: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            vec![
                r.id.clone(),
                r.configuration.clone(),
                r.occupant.clone(),
                Q::Speed.format(r.delta_v_kph),
                r.kind.clone(),
                r.message.clone(),
                r.dir.clone().unwrap_or_else(|| "-".into()),
            ]
        })
        .collect();
    pg.table(&head, &body);
}

fn benefit_sections(pg: &mut Page, b: &Benefit) {
    pg.h2("Dose-response");
    pg.p("The risk of a body region in the crash population, P_BR(I), is the AIS3+ risk at each delta-v, P(AIS3+ | v), weighted by how often crashes of that delta-v occur, s(v), and summed (integrated) over delta-v. The injury criteria are fitted against delta-v by lines through the origin. AEB configurations use the exposure shifted to lower delta-v by the AEB speed reduction; the part of it that falls below 0 km/h counts as prevented crashes.");
    pg.chart(&charts::exposure(b));
    let head: Vec<String> = [
        "configuration",
        "occupant",
        "prevented by AEB",
        "P skull",
        "P brain",
        "P thorax",
        "P lumbar",
        "P measured (combined)",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let rows: Vec<Vec<String>> = b
        .systems
        .iter()
        .map(|s| {
            let p = |r| Q::Probability.format(s.risk.p(r));
            use assessment::occupant_benefit::Region::*;
            vec![
                s.configuration.clone(),
                s.occupant.clone(),
                Q::Probability.format(s.risk.prevented),
                p(HeadHic),
                p(HeadBric),
                p(Thorax),
                p(Lumbar),
                Q::Probability.format(s.risk.p_measured),
            ]
        })
        .collect();
    pg.table(&head, &rows);
    pg.h2("Effectiveness E and its sensitivity to X");
    let head: Vec<String> =
        ["comparison", "occupant", "X", "rule", "P combined (base)", "P combined (new)", "n", "E [%]"]
            .iter()
            .map(|s| s.to_string())
            .collect();
    let mut rows = Vec::new();
    for c in &b.comparisons {
        for e in &c.result.effects {
            rows.push(vec![
                c.result.name.clone(),
                c.occupant.clone(),
                Q::Probability.format(e.x),
                e.rule.name().into(),
                Q::Probability.format(e.p_combined),
                Q::Probability.format(e.p_new_combined),
                Q::Other.format(e.n),
                Q::Percent.format(100.0 * e.e),
            ]);
        }
    }
    pg.table(&head, &rows);
    let names: Vec<String> =
        b.comparisons.iter().map(|c| c.result.name.clone()).fold(Vec::new(), |mut v, n| {
            if !v.contains(&n) {
                v.push(n);
            }
            v
        });
    for n in &names {
        let occ = if b.comparisons.iter().any(|c| &c.result.name == n && c.occupant == "all") {
            "all"
        } else {
            "M50"
        };
        if let Some(c) = charts::e_vs_x(n, occ, b) {
            pg.chart(&c);
        }
    }
    pg.h2("Benefit under market penetration");
    pg.p("The safety benefit SB is the risk reduction per crash n times the market penetration mp (the share of the fleet with the system), for the conservative, ambitious and optimistic scenarios and the fleet penetrations of Table 21 (AEB-Pedestrian / AEB-Cyclist, 2016-2030, as examples of a system's uptake), from the A1 effect; n is per crash of the scenario.");
    let mut head = vec!["comparison".to_string(), "occupant".into()];
    let labels: Vec<String> = b
        .comparisons
        .first()
        .map(|c| {
            c.result
                .penetration
                .iter()
                .map(|r| format!("{} ({} %)", r.label, Q::Percent.format(100.0 * r.mp)))
                .collect()
        })
        .unwrap_or_default();
    head.extend(labels);
    let rows: Vec<Vec<String>> = b
        .comparisons
        .iter()
        .map(|c| {
            let mut r = vec![c.result.name.clone(), c.occupant.clone()];
            r.extend(c.result.penetration.iter().map(|p| Q::Measure.format(p.sb)));
            r
        })
        .collect();
    pg.table(&head, &rows);
    if !b.skipped.is_empty() {
        pg.p(&format!("Not evaluated: {}", b.skipped.join("; ")));
    }
}

fn kinematics(pg: &mut Page, dir: &Path, shown: &[&CaseRecord]) {
    pg.h2("Side-view kinematics");
    for r in shown {
        let Some(img) = &r.file.result.kinematics_image else { continue };
        match std::fs::read_to_string(dir.join(&r.dir).join(img)) {
            Ok(svg) if svg.trim_start().starts_with("<svg") => pg.svg(&svg, &r.file.spec.id),
            _ => pg.p(&format!("{}: no kinematics image", r.file.spec.id)),
        }
    }
}

const CSS: &str = "body{font-family:sans-serif;max-width:1400px;margin:auto;padding:1em;color:#222}\
table{border-collapse:collapse;margin:0.5em 0 1.5em;font-size:13px}td,th{border:1px solid #bbb;padding:3px 6px;text-align:right}\
th{background:#eee}td:first-child,td:nth-child(2){text-align:left}figure.plot{display:inline-block;margin:4px}\
figure.plot svg{max-width:680px;height:auto}.warn{background:#fff3cd;border:1px solid #e0c060;padding:0.6em}";

/// Builds the report.
pub fn run(a: ReportArgs) -> CliResult {
    let md = match a.format.as_str() {
        "html" => false,
        "md" => true,
        f => return Err(CliError::input(format!("--format {f}: expected html or md"))),
    };
    let m = Manifest::read(&a.dir).map_err(|e| CliError::input(e.to_string()))?;
    if crate::results::status_is(&a.dir, "running")? {
        return Err(CliError::input(format!(
            "'{}': summary.json says \"running\": a run is changing the folder (or was killed); \
             let it end, or run the same command again to finish it",
            a.dir.display()
        )));
    }
    let summary: Summary = read_json(&a.dir.join("summary.json"))?;
    let benefit: Option<Benefit> =
        a.dir.join("benefit.json").exists().then(|| read_json(&a.dir.join("benefit.json"))).transpose()?;
    let sweep: Vec<SweepPoint> = if a.dir.join("sweep_curves.json").exists() {
        read_json(&a.dir.join("sweep_curves.json"))?
    } else {
        Vec::new()
    };
    let mut records = Vec::new();
    for r in &summary.cases {
        let d = format!("cases/{}-{}", r.id, r.hash);
        let file = read_case(&a.dir.join(&d), &r.hash).ok_or_else(|| {
            CliError::input(format!("{}: case folder {d} missing or unreadable", a.dir.display()))
        })?;
        records.push(CaseRecord { file, dir: d, reused: true });
    }
    let stem = a.out.file_stem().and_then(|s| s.to_str()).unwrap_or("report").to_string();
    let mut pg = Page { md, body: String::new(), files: Vec::new(), stem };
    let title = format!("crashkit restraint comparison: {}", m.study.title);
    if m.runner.contains("not a human body model") {
        let w = "These results come from the solver-based TEST runner (a belted sled occupant with a beam rib cage), not from a human body model: they exercise the method, they are not injury predictions.";
        if md {
            let _ = writeln!(pg.body, "> **{w}**\n");
        } else {
            let _ = writeln!(pg.body, "<p class=\"warn\">{}</p>", esc(w));
        }
    }
    pg.p(&format!("{} cases; runner: {}.", records.len(), m.runner));
    if !summary.failed.is_empty() {
        let w = format!(
            "{} case(s) failed and have no result; see \"Failed cases\" below.",
            summary.failed.len()
        );
        if md {
            let _ = writeln!(pg.body, "> **{w}**\n");
        } else {
            let _ = writeln!(pg.body, "<p class=\"warn\">{}</p>", esc(&w));
        }
    }
    let matrix: Vec<&CaseRecord> = records.iter().filter(|r| r.file.spec.sample.is_none()).collect();
    pg.h2("Crash pulses");
    pg.chart(&charts::pulses(&matrix));
    // the case shown in time histories: 56 km/h where present, else the largest delta-v
    let dv_show = if matrix.iter().any(|r| r.file.spec.delta_v_kph == 56.0) {
        56.0
    } else {
        matrix.iter().map(|r| r.file.spec.delta_v_kph).fold(0.0, f64::max)
    };
    let occupants: Vec<String> = m.study.occupants.iter().map(|o| o.name.clone()).collect();
    pg.h2(&format!("Belt forces and chest deflection at {dv_show} km/h"));
    for o in &occupants {
        let sel: Vec<&CaseRecord> = matrix
            .iter()
            .copied()
            .filter(|r| r.file.spec.delta_v_kph == dv_show && &r.file.spec.occupant == o)
            .collect();
        if sel.is_empty() {
            continue;
        }
        pg.chart(&charts::belt(&sel, "upper", &format!("Upper shoulder belt force, {o}, {dv_show} km/h")));
        pg.chart(&charts::belt(&sel, "lap", &format!("Outer lap belt force, {o}, {dv_show} km/h")));
        pg.chart(&charts::chest(&sel, &format!("Chest deflection, {o}, {dv_show} km/h")));
    }
    let shown: Vec<&CaseRecord> =
        matrix.iter().copied().filter(|r| r.file.spec.delta_v_kph == dv_show).collect();
    kinematics(&mut pg, &a.dir, &shown);
    pg.h2("Criteria and AIS3+ risks per case");
    let rows: Vec<CaseRow> = summary.cases.clone();
    criteria_table(&mut pg, &rows);
    if !summary.failed.is_empty() {
        failed_table(&mut pg, &summary.failed);
    }
    pg.h2("Risk per body region against delta-v (SOTA vs AF, upright vs reclined, F50 vs M50)");
    for (region, t) in [
        ("head_bric", "Brain injury (BrIC)"),
        ("head_hic", "Skull fracture (HIC15)"),
        ("thorax", "Thorax (NFR3+)"),
        ("lumbar", "Lumbar spine"),
    ] {
        for o in &occupants {
            let recs: Vec<CaseRecord> = matrix.iter().map(|r| (*r).clone()).collect();
            pg.chart(&charts::region_risk(region, t, o, &recs, benefit.as_ref()));
        }
    }
    if let Some(b) = &benefit {
        benefit_sections(&mut pg, b);
    }
    if !sweep.is_empty() {
        pg.h2("Sweep: risk against delta-v with the spread over pulse shapes");
        for o in &occupants {
            if sweep.iter().any(|p| &p.occupant == o) {
                pg.chart(&charts::sweep(&sweep, o));
            }
        }
    }
    metadata(&mut pg, &m, &a.dir, benefit.as_ref());
    let page = if md {
        format!("# {title}\n\n{}", pg.body)
    } else {
        format!(
            "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title><style>{CSS}</style></head><body><h1>{}</h1>\n{}</body></html>\n",
            esc(&title),
            esc(&title),
            pg.body
        )
    };
    let out_dir = a.out.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let read = ["study.json", "summary.json", "failed.json", "benefit.json", "sweep_curves.json"];
    let mut clash =
        results_dir::Clash::new().inputs("DIR", read.map(|f| a.dir.join(f))).output("--out", &a.out);
    for (name, _) in &pg.files {
        clash = clash.output("--out (chart)", out_dir.join(name));
    }
    clash.check()?;
    std::fs::create_dir_all(out_dir).map_err(|e| write_error(out_dir, e))?;
    for (name, svg) in &pg.files {
        let p = out_dir.join(name);
        if let Some(d) = p.parent() {
            std::fs::create_dir_all(d).map_err(|e| write_error(d, e))?;
        }
        crate::results::write_file(&p, svg.as_bytes())?;
    }
    crate::results::write_file(&a.out, page.as_bytes())?;
    let n_svg = page.matches("<svg").count() + pg.files.len();
    if a.json {
        crate::output::print_json(
            &serde_json::json!({"out": a.out.display().to_string(), "format": a.format, "cases": records.len(), "failed": summary.failed.len(), "charts": n_svg}),
        )?;
    } else {
        outln!(
            "report: {} ({} cases, {} failed, {} charts)",
            a.out.display(),
            records.len(),
            summary.failed.len(),
            n_svg
        );
    }
    Ok(())
}
