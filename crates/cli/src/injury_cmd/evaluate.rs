//! `crashkit injury evaluate DIR`: every criterion and AIS3+ risk of one occupant channel
//! set (a folder with a `channels.toml` manifest and CSV channels; see docs/injury.md).

use super::{cfc_label, channels, criteria, lib_err};
use crate::error::{write_error, CliError, CliResult};
use crate::output::{num, print_json};
use crate::results;
use crate::table::Table;
use clap::Args;
use injury::lumbar::Sex;
use injury::occupant::{self, Report};
use plot::Quantity;
use results_dir::{Clash, Status};
use serde::Deserialize;
use std::path::{Path, PathBuf};

#[derive(Args, Debug)]
pub struct EvaluateArgs {
    /// Channel set folder holding `channels.toml` (or the manifest file itself), a
    /// `crashkit solve` results folder (its `channels/` set, or any channels with --map), or
    /// an ISO-MME test (`.mme` file or its folder, with --map).
    pub dir: PathBuf,
    /// Mapping file (TOML) from criteria inputs to the channels of a solver results folder
    /// or an ISO-MME test (docs/injury.md, "Mapping file").
    #[arg(long)]
    pub map: Option<PathBuf>,
    /// Print one JSON object instead of tables.
    #[arg(long)]
    pub json: bool,
    /// Write `injury.json` and `head_resultant.png` (HIC window shaded) into this folder.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct Manifest {
    #[serde(default)]
    pub(crate) description: Option<String>,
    pub(crate) occupant: OccupantSpec,
    pub(crate) head_acceleration: Option<ChannelSpec>,
    pub(crate) head_angular_velocity: Option<ChannelSpec>,
    pub(crate) chest_deflection: Option<ChannelSpec>,
    pub(crate) ribs: Option<StrainSpec>,
    pub(crate) lumbar: Option<StrainSpec>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct OccupantSpec {
    #[serde(default)]
    pub(crate) label: String,
    pub(crate) age_years: f64,
    pub(crate) sex: Sex,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(untagged)]
pub(crate) enum CfcSpec {
    Class(f64),
    Word(String),
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct ChannelSpec {
    pub(crate) file: String,
    #[serde(default)]
    pub(crate) cfc: Option<CfcSpec>,
    #[serde(default)]
    pub(crate) rate_hz: Option<f64>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct StrainSpec {
    pub(crate) file: String,
}

fn cfc_of(spec: &ChannelSpec, default: f64, manifest: &Path, section: &str) -> CliResult<Option<f64>> {
    match &spec.cfc {
        None => Ok(Some(default)),
        Some(CfcSpec::Class(c)) if c.is_finite() && *c > 0.0 => Ok(Some(*c)),
        Some(CfcSpec::Word(w)) if w.eq_ignore_ascii_case("none") => Ok(None),
        Some(other) => Err(CliError::input(format!(
            "{}: [{section}] cfc = {other:?}: expected a positive CFC class or \"none\"",
            manifest.display()
        ))),
    }
}

/// Parses and checks a `channels.toml` manifest (`path` names it in messages).
pub(crate) fn parse_manifest(text: &str, path: &Path) -> CliResult<Manifest> {
    let m: Manifest = toml::from_str(&input_text::normalize(text))
        .map_err(|e| CliError::input(format!("{}: {e}", path.display())))?;
    let specs = [
        (&m.head_acceleration, injury::cfc::HEAD_ACCEL, "head_acceleration"),
        (&m.head_angular_velocity, injury::cfc::HEAD_ANGULAR_VELOCITY, "head_angular_velocity"),
        (&m.chest_deflection, injury::cfc::CHEST_DEFLECTION, "chest_deflection"),
    ];
    for (spec, default, section) in specs {
        if let Some(s) = spec {
            cfc_of(s, default, path, section)?;
        }
    }
    Ok(m)
}

/// Finds the manifest: `DIR/channels.toml`, `DIR/channels/channels.toml` (a `crashkit solve`
/// results folder), or DIR itself when it is a file.
fn manifest_path(dir: &Path) -> CliResult<(PathBuf, PathBuf)> {
    if dir.is_file() {
        let base = dir.parent().map(Path::to_path_buf).unwrap_or_default();
        return Ok((dir.to_path_buf(), base));
    }
    let m = dir.join("channels.toml");
    if m.is_file() {
        return Ok((m, dir.to_path_buf()));
    }
    let sub = dir.join("channels");
    if sub.join("channels.toml").is_file() {
        return Ok((sub.join("channels.toml"), sub));
    }
    let hint = if dir.join("summary.json").is_file() {
        "; this is a solver results folder without a channel set (the model has no [injury] \
         section): give --map MAP.toml naming its channels"
    } else {
        ""
    };
    Err(CliError::input(format!(
        "'{}': no channels.toml manifest there; expected a channel set folder (see docs/injury.md){hint}",
        dir.display()
    )))
}

/// Reads and evaluates the channel set of `dir` (a channel set or a solver results folder).
pub(crate) fn evaluate_dir(dir: &Path) -> CliResult<(Report, Option<String>)> {
    let (mpath, base) = manifest_path(dir)?;
    let text = input_text::read(&mpath)?;
    let m = parse_manifest(&text, &mpath)?;
    let label = dir.display().to_string();
    evaluate(&m, &mpath, &label, &mut |file| Table::read(&base.join(file)))
}

/// The files the evaluation of the channel set `dir` reads: its manifest and every table it
/// names (for the check that no output overwrites them).
fn channel_set_files(dir: &Path) -> CliResult<Vec<PathBuf>> {
    let (mpath, base) = manifest_path(dir)?;
    let m = parse_manifest(&input_text::read(&mpath)?, &mpath)?;
    let mut read = vec![mpath.clone()];
    for f in [&m.head_acceleration, &m.head_angular_velocity, &m.chest_deflection].into_iter().flatten() {
        read.push(base.join(&f.file));
    }
    for f in [&m.ribs, &m.lumbar].into_iter().flatten() {
        read.push(base.join(&f.file));
    }
    Ok(read)
}

/// Evaluates a manifest whose channel tables come from `load` (given each section's `file`);
/// `mpath` names the manifest in messages, `label` is the default occupant label.
pub(crate) fn evaluate(
    m: &Manifest,
    mpath: &Path,
    label: &str,
    load: &mut dyn FnMut(&str) -> CliResult<Table>,
) -> CliResult<(Report, Option<String>)> {
    let mpath = mpath.to_path_buf();
    let age = m.occupant.age_years;
    let sex = m.occupant.sex;
    // The age range of the rib and lumbar curves, checked here so the message names the manifest.
    injury::ribs::scale(age).map_err(|e| CliError::input(format!("{}: [occupant] {e}", mpath.display())))?;
    let head_acceleration = match &m.head_acceleration {
        Some(s) => {
            let class = cfc_of(s, injury::cfc::HEAD_ACCEL, &mpath, "head_acceleration")?;
            let table = load(&s.file)?;
            let path = table.path.clone();
            let r = criteria::head_resultant(&table, class, s.rate_hz)?;
            Some(occupant::from_resultant(r, class).map_err(|e| lib_err(&path, e))?)
        }
        None => None,
    };
    let head_rotation = match &m.head_angular_velocity {
        Some(s) => {
            let class = cfc_of(s, injury::cfc::HEAD_ANGULAR_VELOCITY, &mpath, "head_angular_velocity")?;
            let table = load(&s.file)?;
            let path = table.path.clone();
            let w = channels::channel3(&table, ["wx_rad_s", "wy_rad_s", "wz_rad_s"], s.rate_hz)?;
            Some(occupant::head_rotation(&w, class).map_err(|e| lib_err(&path, e))?)
        }
        None => None,
    };
    let chest = match &m.chest_deflection {
        Some(s) => {
            let class = cfc_of(s, injury::cfc::CHEST_DEFLECTION, &mpath, "chest_deflection")?;
            let table = load(&s.file)?;
            let path = table.path.clone();
            let d = channels::channel(&table, "deflection_mm", 1e-3, s.rate_hz)?;
            Some(occupant::chest_deflection(&d, class).map_err(|e| lib_err(&path, e))?)
        }
        None => None,
    };
    let ribs = match &m.ribs {
        Some(s) => {
            let table = load(&s.file)?;
            let path = table.path.clone();
            let (names, peaks) = channels::peaks(&table)?;
            Some(occupant::ribs(names, peaks, age).map_err(|e| lib_err(&path, e))?)
        }
        None => None,
    };
    let lumbar = match &m.lumbar {
        Some(s) => {
            let table = load(&s.file)?;
            let path = table.path.clone();
            let (names, peaks) = channels::peaks(&table)?;
            Some(occupant::lumbar(names, peaks, age, sex).map_err(|e| lib_err(&path, e))?)
        }
        None => None,
    };
    let label = if m.occupant.label.is_empty() { label.to_string() } else { m.occupant.label.clone() };
    let report = occupant::combine(label, age, sex, head_acceleration, head_rotation, chest, ribs, lumbar);
    Ok((report, m.description.clone()))
}

pub(crate) fn print_report(r: &Report, description: Option<&str>) {
    outln!(
        "Occupant: {} (age {} years, {})",
        r.label,
        num(r.age_years),
        format!("{:?}", r.sex).to_lowercase()
    );
    if let Some(d) = description {
        outln!("  {}", d.trim());
    }
    outln!();
    outln!("  {:<44} {:>12} {:<8}", "criterion", "value", "unit");
    let row = |name: &str, v: String, unit: &str| outln!("  {name:<44} {v:>12} {unit:<8}");
    if let Some(h) = &r.head_acceleration {
        row(&format!("head resultant peak ({})", cfc_label(h.cfc)), num(h.peak_g), "g");
        row("HIC15", num(h.hic15), "");
        let ms = |t: f64| Quantity::Time.format(t * 1e3);
        row("  HIC15 window t1 .. t2", format!("{}..{}", ms(h.t1_s), ms(h.t2_s)), "ms");
        if let Some(h36) = h.hic36 {
            row("HIC36", num(h36), "");
        }
        row("head 3 ms clip", num(h.clip3ms_g), "g");
    }
    if let Some(b) = &r.head_rotation {
        row(&format!("BrIC ({})", cfc_label(b.cfc)), num(b.bric), "");
        row(
            "  peak |wx|, |wy|, |wz|",
            b.peak_rad_s.map(|w| Quantity::Acceleration.format(w)).join(", "),
            "rad/s",
        );
    }
    if let Some(c) = &r.chest {
        row(&format!("chest deflection peak ({})", cfc_label(c.cfc)), num(c.peak_deflection_m * 1e3), "mm");
        row("  at", num(c.t_peak_s * 1e3), "ms");
    }
    if let Some(rb) = &r.ribs {
        let (k, e) =
            rb.peak_strain
                .iter()
                .enumerate()
                .fold((0, f64::NEG_INFINITY), |b, (i, &v)| if v > b.1 { (i, v) } else { b });
        row(&format!("max rib strain ({})", rb.names.get(k).map(String::as_str).unwrap_or("")), num(e), "");
        row("expected number of fractured ribs", num(rb.nfr.p_rib.iter().sum()), "");
        row("NFR2+", num(rb.nfr.nfr2plus), "");
    }
    if let Some(l) = &r.lumbar {
        let e = l.peak_strain.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        row(&format!("max lumbar compressive strain ({})", l.critical), num(e), "");
    }
    if let Some(h) = &r.head_acceleration {
        row("P(AIS2+) skull fracture (HIC15)", num(h.p_ais2plus), "");
        row("P(AIS4+) skull fracture (HIC15)", num(h.p_ais4plus), "");
    }
    outln!();
    outln!("  {:<44} {:>12}", "AIS3+ risk", "P");
    for a in &r.ais3plus {
        outln!("  {:<44} {:>12}", format!("{} ({})", a.mechanism, a.criterion), num(a.p));
    }
    outln!("  {:<44} {:>12}", "combined 1 - prod(1 - p)", num(r.combined_ais3plus));
}

fn plot_head(r: &Report, path: &Path) -> CliResult {
    let Some(h) = &r.head_acceleration else { return Ok(()) };
    let Some(res) = &h.resultant else { return Ok(()) };
    let t_ms: Vec<f64> = (0..res.values.len()).map(|i| (res.t0_s + i as f64 * res.dt_s) * 1e3).collect();
    let mut chart = plot::Chart::new(
        format!("{}: head resultant acceleration, HIC15 = {:.1}", r.label, h.hic15),
        "time [ms]",
        "resultant acceleration [g]",
    );
    let top = h.peak_g * 1.05;
    chart.bands.push(plot::Band {
        label: format!("HIC15 window {}..{} ms", num(h.t1_s * 1e3), num(h.t2_s * 1e3)),
        x: vec![h.t1_s * 1e3, h.t2_s * 1e3],
        lo: vec![0.0, 0.0],
        hi: vec![top, top],
    });
    chart.series.push(plot::Series::line(
        format!("resultant ({})", cfc_label(h.cfc)),
        t_ms,
        res.values.clone(),
    ));
    plot::render(&chart, path).map_err(|e| write_error(path, e))
}

/// Files of an evaluation in its results folder (besides summary.json).
const FILES: [&str; 2] = ["injury.json", "head_resultant.png"];

pub fn run(a: EvaluateArgs) -> CliResult {
    let (report, description) = match &a.map {
        None => evaluate_dir(&a.dir)?,
        Some(map) => super::mapping::evaluate_mapped(&a.dir, map)?,
    };
    let read = match &a.map {
        None => channel_set_files(&a.dir)?,
        Some(map) => vec![map.clone(), a.dir.clone(), a.dir.join("history.h5")],
    };
    if let Some(out) = &a.out {
        let clash = Clash::new().inputs("the channel set", &read).folder("--out", out, FILES);
        let rd = results::open(out, &clash)?;
        let json = serde_json::to_string_pretty(&report)
            .map_err(|e| CliError::runtime(format!("cannot encode JSON: {e}")))?;
        let jp = rd.file("injury.json");
        std::fs::write(&jp, json + "\n").map_err(|e| write_error(&jp, e))?;
        plot_head(&report, &rd.file("head_resultant.png"))?;
        let fields =
            serde_json::json!({ "command": "injury evaluate", "channel_set": a.dir.display().to_string() });
        results::finish(rd, Status::Completed, &fields)?;
    }
    if a.json {
        return print_json(&report);
    }
    print_report(&report, description.as_deref());
    if let Some(out) = &a.out {
        outln!();
        outln!("wrote {}", out.join("injury.json").display());
        if report.head_acceleration.is_some() {
            outln!("wrote {}", out.join("head_resultant.png").display());
        }
    }
    Ok(())
}
