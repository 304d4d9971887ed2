//! Single-criterion commands: `hic`, `bric`, `cfc`, `ribs`, `lumbar`, `vru`.

use super::{cfc_label, channels, lib_err, parse_cfc, CfcChoice};
use crate::error::{CliError, CliResult};
use crate::output::{num, print_json, print_table};
use crate::table::{write_csv, Table};
use clap::Args;
use injury::lumbar::Sex;
use injury::occupant::{self, Channel};
use injury::vru::RoadUser;
use serde::Serialize;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct HicArgs {
    /// CSV with `time_s` and either `a_g` (resultant) or `ax_g,ay_g,az_g`, in g.
    #[arg(long)]
    pub input: PathBuf,
    /// Maximum HIC window in ms (15 for HIC15, 36 for HIC36).
    #[arg(long, default_value_t = 15.0)]
    pub window_ms: f64,
    /// CFC class applied to each axis (or to `a_g`) before HIC, or `none`.
    #[arg(long, default_value = "1000", value_parser = parse_cfc)]
    pub cfc: CfcChoice,
    /// Resample to this rate (Hz) first; needed when `time_s` is not uniform.
    #[arg(long)]
    pub rate_hz: Option<f64>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct HicOut {
    file: String,
    hic: f64,
    t1_s: f64,
    t2_s: f64,
    window_ms: f64,
    /// HIC15 the risks are computed from (equal to `hic` for a 15 ms window).
    hic15: f64,
    p_ais2plus: f64,
    p_ais3plus: f64,
    p_ais4plus: f64,
    clip3ms_g: f64,
    peak_g: f64,
    cfc: Option<f64>,
    samples: usize,
    dt_s: f64,
}

fn filt(path: &std::path::Path, x: &[f64], dt: f64, c: Option<f64>) -> CliResult<Vec<f64>> {
    match c {
        Some(c) => injury::cfc::filter(x, dt, c).map_err(|e| lib_err(path, e)),
        None => Ok(x.to_vec()),
    }
}

/// Reads a head acceleration file into its (filtered) resultant in g.
pub fn head_resultant(table: &Table, cfc: Option<f64>, rate_hz: Option<f64>) -> CliResult<Channel> {
    let path = table.path.as_path();
    if table.has("a_g") {
        channels::non_negative(table, "a_g")?;
        let c = channels::channel(table, "a_g", 1.0, rate_hz)?;
        let values = filt(path, &c.values, c.dt_s, cfc)?;
        Ok(Channel { values, ..c })
    } else if ["ax_g", "ay_g", "az_g"].iter().all(|n| table.has(n)) {
        let c = channels::channel3(table, ["ax_g", "ay_g", "az_g"], rate_hz)?;
        let (x, y, z) =
            (filt(path, &c.x, c.dt_s, cfc)?, filt(path, &c.y, c.dt_s, cfc)?, filt(path, &c.z, c.dt_s, cfc)?);
        let values = injury::signal::resultant(&x, &y, &z).map_err(|e| lib_err(path, e))?;
        Ok(Channel { t0_s: c.t0_s, dt_s: c.dt_s, values })
    } else {
        Err(CliError::input(format!(
            "{}: missing acceleration columns: expected 'a_g' or 'ax_g,ay_g,az_g' beside 'time_s' (columns present: {})",
            path.display(),
            table.headers.join(",")
        )))
    }
}

pub fn hic(a: HicArgs) -> CliResult {
    if !(a.window_ms.is_finite() && a.window_ms > 0.0) {
        return Err(CliError::input(format!(
            "--window-ms {}: expected a positive duration in ms",
            a.window_ms
        )));
    }
    let table = Table::read(&a.input)?;
    let path = a.input.as_path();
    let cfc = a.cfc.0;
    let r = head_resultant(&table, cfc, a.rate_hz)?;
    let h = injury::hic::hic(&r.values, r.dt_s, a.window_ms * 1e-3).map_err(|e| lib_err(path, e))?;
    let hic15 = if (a.window_ms - 15.0).abs() < 1e-12 {
        h.hic
    } else {
        injury::hic::hic(&r.values, r.dt_s, injury::hic::WINDOW_15).map_err(|e| lib_err(path, e))?.hic
    };
    let clip3ms_g = injury::hic::clip(&r.values, r.dt_s, 0.003).map_err(|e| lib_err(path, e))?;
    let out = HicOut {
        file: path.display().to_string(),
        hic: h.hic,
        t1_s: r.t0_s + h.t1_s,
        t2_s: r.t0_s + h.t2_s,
        window_ms: a.window_ms,
        hic15,
        p_ais2plus: injury::hic::p_ais2plus(hic15),
        p_ais3plus: injury::hic::p_ais3plus(hic15),
        p_ais4plus: injury::hic::p_ais4plus(hic15),
        clip3ms_g,
        peak_g: r.values.iter().copied().fold(0.0, f64::max),
        cfc,
        samples: r.values.len(),
        dt_s: r.dt_s,
    };
    if a.json {
        return print_json(&out);
    }
    let title = format!(
        "HIC of {} ({}, {} samples at {} Hz)",
        out.file,
        cfc_label(cfc),
        out.samples,
        num(1.0 / r.dt_s)
    );
    print_table(
        &title,
        &[
            (&format!("HIC (window {} ms)", num(a.window_ms)), num(out.hic), ""),
            ("t1", num(out.t1_s * 1e3), "ms"),
            ("t2", num(out.t2_s * 1e3), "ms"),
            ("HIC15", num(hic15), ""),
            ("P(AIS2+) skull fracture", num(out.p_ais2plus), ""),
            ("P(AIS3+) skull fracture", num(out.p_ais3plus), ""),
            ("P(AIS4+) skull fracture", num(out.p_ais4plus), ""),
            ("3 ms clip", num(clip3ms_g), "g"),
            ("peak resultant", num(out.peak_g), "g"),
        ],
    );
    Ok(())
}

#[derive(Args, Debug)]
pub struct BricArgs {
    /// CSV with `time_s,wx_rad_s,wy_rad_s,wz_rad_s`.
    #[arg(long)]
    pub input: PathBuf,
    /// CFC class applied to each axis first, or `none`.
    #[arg(long, default_value = "60", value_parser = parse_cfc)]
    pub cfc: CfcChoice,
    /// Resample to this rate (Hz) first; needed when `time_s` is not uniform.
    #[arg(long)]
    pub rate_hz: Option<f64>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct BricOut {
    file: String,
    bric: f64,
    p_ais3plus: f64,
    /// P(AIS1+) .. P(AIS5+).
    p_ais: [f64; 5],
    peak_rad_s: [f64; 3],
    cfc: Option<f64>,
}

pub fn bric(a: BricArgs) -> CliResult {
    let table = Table::read(&a.input)?;
    let w = channels::channel3(&table, ["wx_rad_s", "wy_rad_s", "wz_rad_s"], a.rate_hz)?;
    let r = occupant::head_rotation(&w, a.cfc.0).map_err(|e| lib_err(&a.input, e))?;
    let out = BricOut {
        file: a.input.display().to_string(),
        bric: r.bric,
        p_ais3plus: r.p_ais3plus,
        p_ais: r.p_ais,
        peak_rad_s: r.peak_rad_s,
        cfc: a.cfc.0,
    };
    if a.json {
        return print_json(&out);
    }
    let mut rows = vec![
        ("BrIC", num(r.bric), ""),
        ("peak |wx|", num(r.peak_rad_s[0]), "rad/s"),
        ("peak |wy|", num(r.peak_rad_s[1]), "rad/s"),
        ("peak |wz|", num(r.peak_rad_s[2]), "rad/s"),
    ];
    let names = ["P(AIS1+)", "P(AIS2+)", "P(AIS3+)", "P(AIS4+)", "P(AIS5+)"];
    for (n, p) in names.iter().zip(r.p_ais) {
        rows.push((n, num(p), ""));
    }
    print_table(&format!("BrIC of {} ({})", out.file, cfc_label(a.cfc.0)), &rows);
    Ok(())
}

#[derive(Args, Debug)]
pub struct CfcArgs {
    /// CSV with `time_s` and any number of channel columns.
    #[arg(long)]
    pub input: PathBuf,
    /// CFC class (60, 180, 600, 1000 or any positive value).
    #[arg(long)]
    pub class: f64,
    /// Output CSV (same columns).
    #[arg(long)]
    pub output: PathBuf,
    /// Resample to this rate (Hz) first; needed when `time_s` is not uniform.
    #[arg(long)]
    pub rate_hz: Option<f64>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct CfcOut {
    input: String,
    output: String,
    class: f64,
    columns: Vec<String>,
    samples: usize,
    dt_s: f64,
}

pub fn cfc(a: CfcArgs) -> CliResult {
    if !(a.class.is_finite() && a.class > 0.0) {
        return Err(CliError::input(format!("--class {}: expected a positive CFC class", a.class)));
    }
    results_dir::Clash::new().input("--input", &a.input).output("--output", &a.output).check()?;
    let table = Table::read(&a.input)?;
    let names: Vec<&str> = table.headers.iter().map(|s| s.as_str()).filter(|h| *h != "time_s").collect();
    if names.is_empty() {
        return Err(CliError::input(format!(
            "{}: no channel columns besides 'time_s' (columns present: {})",
            a.input.display(),
            table.headers.join(",")
        )));
    }
    let (base, cols) = channels::columns(&table, &names, a.rate_hz)?;
    let mut filtered = Vec::with_capacity(cols.len());
    for c in &cols {
        filtered.push(injury::cfc::filter(c, base.dt_s, a.class).map_err(|e| lib_err(&a.input, e))?);
    }
    let n = filtered[0].len();
    let t: Vec<f64> = (0..n).map(|i| base.t0_s + i as f64 * base.dt_s).collect();
    let mut headers = vec!["time_s"];
    headers.extend(names.iter().copied());
    let mut data: Vec<&[f64]> = vec![&t];
    data.extend(filtered.iter().map(|c| c.as_slice()));
    write_csv(&a.output, &headers, &data)?;
    let out = CfcOut {
        input: a.input.display().to_string(),
        output: a.output.display().to_string(),
        class: a.class,
        columns: names.iter().map(|s| s.to_string()).collect(),
        samples: n,
        dt_s: base.dt_s,
    };
    if a.json {
        return print_json(&out);
    }
    print_table(
        &format!("CFC {} filter", num(a.class)),
        &[
            ("input", out.input.clone(), ""),
            ("output", out.output.clone(), ""),
            ("columns", out.columns.join(","), ""),
            ("samples", out.samples.to_string(), ""),
            ("sample rate", num(1.0 / base.dt_s), "Hz"),
        ],
    );
    Ok(())
}

#[derive(Args, Debug)]
pub struct RibsArgs {
    /// Peak first principal strains of the ribs, comma separated (e.g. 0.012,0.02,...).
    #[arg(long, conflicts_with = "input", required_unless_present = "input", allow_hyphen_values = true)]
    pub strains: Option<String>,
    /// CSV of rib strains: one column per rib (optional `time_s`); the peak over rows is used.
    #[arg(long)]
    pub input: Option<PathBuf>,
    /// Occupant age in years.
    #[arg(long = "age-years", visible_alias = "age", value_name = "YEARS")]
    pub age: f64,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct RibsOut {
    age: f64,
    names: Vec<String>,
    peak_strain: Vec<f64>,
    p_rib: Vec<f64>,
    nfr_pmf: Vec<f64>,
    nfr2plus: f64,
    nfr3plus: f64,
}

fn parse_list(s: &str, opt: &str) -> CliResult<Vec<f64>> {
    let mut v = Vec::new();
    for (i, item) in s.split(',').enumerate() {
        let item = item.trim();
        match item.parse::<f64>() {
            Ok(x) if x.is_finite() => v.push(x),
            _ => {
                return Err(CliError::input(format!(
                    "{opt}: item {} '{item}' is not a finite number; expected comma-separated strains",
                    i + 1
                )))
            }
        }
    }
    Ok(v)
}

pub fn ribs(a: RibsArgs) -> CliResult {
    let (names, strains, source) = match (&a.strains, &a.input) {
        (Some(s), _) => {
            let v = parse_list(s, "--strains")?;
            ((1..=v.len()).map(|i| format!("rib{i}")).collect(), v, "--strains".to_string())
        }
        (None, Some(p)) => {
            let t = Table::read(p)?;
            let (n, v) = channels::peaks(&t)?;
            (n, v, p.display().to_string())
        }
        (None, None) => return Err(CliError::input("injury ribs: give --strains or --input")),
    };
    let r = occupant::ribs(names, strains, a.age).map_err(|e| CliError::input(format!("{source}: {e}")))?;
    let out = RibsOut {
        age: a.age,
        names: r.names.clone(),
        peak_strain: r.peak_strain.clone(),
        p_rib: r.nfr.p_rib.clone(),
        nfr_pmf: r.nfr.nfr_pmf.clone(),
        nfr2plus: r.nfr.nfr2plus,
        nfr3plus: r.nfr.nfr3plus,
    };
    if a.json {
        return print_json(&out);
    }
    outln!("Rib fracture risk, age {} years ({} ribs)", num(a.age), out.names.len());
    outln!("  {:<10} {:>12} {:>12}", "rib", "peak strain", "P(fracture)");
    for i in 0..out.names.len() {
        outln!("  {:<10} {:>12} {:>12}", out.names[i], num(out.peak_strain[i]), num(out.p_rib[i]));
    }
    let expected: f64 = out.p_rib.iter().sum();
    print_table(
        "Number of fractured ribs",
        &[
            ("expected NFR", num(expected), ""),
            ("P(NFR >= 1)", num(injury::ribs::p_at_least(&out.nfr_pmf, 1)), ""),
            ("P(NFR >= 2) (NFR2+)", num(out.nfr2plus), ""),
            ("P(NFR >= 3) (NFR3+ = thorax AIS3+)", num(out.nfr3plus), ""),
        ],
    );
    Ok(())
}

#[derive(Args, Debug)]
pub struct LumbarArgs {
    /// Peak compressive strain of the vertebra's trabecular bone (positive, e.g. 0.02).
    #[arg(long, allow_hyphen_values = true)]
    pub strain: f64,
    /// Occupant age in years.
    #[arg(long = "age-years", visible_alias = "age", value_name = "YEARS")]
    pub age: f64,
    /// Occupant sex: female or male.
    #[arg(long)]
    pub sex: Sex,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct LumbarOut {
    p_fracture: f64,
    strain: f64,
    age: f64,
    sex: Sex,
}

pub fn lumbar(a: LumbarArgs) -> CliResult {
    let p = injury::lumbar::p_fracture(a.strain, a.age, a.sex)
        .map_err(|e| CliError::input(format!("injury lumbar: {e}")))?;
    let out = LumbarOut { p_fracture: p, strain: a.strain, age: a.age, sex: a.sex };
    if a.json {
        return print_json(&out);
    }
    print_table(
        "Lumbar vertebra fracture risk",
        &[
            ("strain", num(a.strain), ""),
            ("age", num(a.age), "years"),
            ("sex", format!("{:?}", a.sex).to_lowercase(), ""),
            ("P(fracture) (= AIS3+ in D5.8)", num(p), ""),
        ],
    );
    Ok(())
}

#[derive(Args, Debug)]
pub struct VruArgs {
    /// Road user struck: pedestrian or cyclist.
    #[arg(long, value_parser = parse_user)]
    pub road_user: RoadUser,
    /// Impact speed in km/h.
    #[arg(long, allow_hyphen_values = true)]
    pub speed_kph: f64,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
}

fn parse_user(s: &str) -> Result<RoadUser, String> {
    match s.to_ascii_lowercase().as_str() {
        "pedestrian" => Ok(RoadUser::Pedestrian),
        "cyclist" => Ok(RoadUser::Cyclist),
        _ => Err(format!("'{s}': expected 'pedestrian' or 'cyclist'")),
    }
}

#[derive(Serialize)]
struct VruOut {
    p_k: f64,
    p_ksi: f64,
    road_user: RoadUser,
    speed_kph: f64,
}

pub fn vru(a: VruArgs) -> CliResult {
    if !(a.speed_kph.is_finite() && a.speed_kph >= 0.0) {
        return Err(CliError::input(format!(
            "--speed-kph {}: expected an impact speed >= 0 km/h",
            a.speed_kph
        )));
    }
    let out = VruOut {
        p_k: injury::vru::p_k(a.road_user, a.speed_kph),
        p_ksi: injury::vru::p_ksi(a.road_user, a.speed_kph),
        road_user: a.road_user,
        speed_kph: a.speed_kph,
    };
    if a.json {
        return print_json(&out);
    }
    let src = match a.road_user {
        RoadUser::Pedestrian => "pedestrian (Cuny et al. 2018)",
        RoadUser::Cyclist => "cyclist (Chajmowicz et al. 2019)",
    };
    print_table(
        &format!("Risk of a {src} struck at {} km/h", num(a.speed_kph)),
        &[("P(killed)", num(out.p_k), ""), ("P(killed or seriously injured)", num(out.p_ksi), "")],
    );
    Ok(())
}
