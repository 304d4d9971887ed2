//! `crashkit pulse info`: metrics of one pulse file.

use super::io::read_pulse;
use super::lib_err_in;
use crate::error::{CliError, CliResult};
use crate::output::{print_json, print_table};
use clap::Args;
use plot::Quantity as Q;
use pulses::{PulseMetrics, G0};
use serde::Serialize;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct InfoArgs {
    /// Pulse file: CSV (time_s + accel_g or accel_m_s2) or ISO-MME (.mme or its folder).
    file: PathBuf,
    /// Impact speed for the dynamic crush (default: the pulse's delta-v, i.e. no rebound).
    #[arg(long)]
    impact_speed_kph: Option<f64>,
    /// ISO-MME channel code to read (`?` wildcards); default: the vehicle X acceleration.
    #[arg(long)]
    channel: Option<String>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
pub struct InfoJson {
    pub file: String,
    pub format: String,
    pub channel: Option<String>,
    pub delta_v_kph: f64,
    pub delta_v_record_kph: f64,
    pub peak_g: f64,
    pub t_peak_s: f64,
    pub t_start_s: f64,
    pub t_end_s: f64,
    pub duration_s: f64,
    pub mean_decel_g: f64,
    pub impact_speed_kph: f64,
    pub max_crush_m: f64,
    pub t_max_crush_s: f64,
    pub olc_g: f64,
    pub olc_t1_s: f64,
    pub olc_t2_s: f64,
    pub samples: usize,
    pub dt_s: f64,
    pub t0_s: f64,
}

pub fn run(a: InfoArgs) -> CliResult {
    if let Some(v) = a.impact_speed_kph.filter(|v| !(v.is_finite() && *v > 0.0)) {
        return Err(CliError::input(format!("--impact-speed-kph {v}: expected a positive speed")));
    }
    let l = read_pulse(&a.file, a.channel.as_deref())?;
    let file = a.file.display().to_string();
    let m = PulseMetrics::compute(&l.pulse, a.impact_speed_kph.map(|v| v / 3.6))
        .map_err(|e| lib_err_in(&file, e))?;
    let j = InfoJson {
        file,
        format: l.format.to_string(),
        channel: l.channel,
        delta_v_kph: m.delta_v_m_s * 3.6,
        delta_v_record_kph: m.delta_v_record_m_s * 3.6,
        peak_g: m.peak_m_s2 / G0,
        t_peak_s: m.t_peak_s,
        t_start_s: m.t_start_s,
        t_end_s: m.t_end_s,
        duration_s: m.duration_s,
        mean_decel_g: m.mean_decel_m_s2 / G0,
        impact_speed_kph: m.impact_speed_m_s * 3.6,
        max_crush_m: m.max_crush_m,
        t_max_crush_s: m.t_max_crush_s,
        olc_g: m.olc_m_s2 / G0,
        olc_t1_s: m.olc_t1_s,
        olc_t2_s: m.olc_t2_s,
        samples: m.samples,
        dt_s: m.dt_s,
        t0_s: l.pulse.t0,
    };
    if a.json {
        return print_json(&j);
    }
    let ms = |s: f64| Q::Time.format(s * 1e3);
    let (kph, g) = (|v: f64| Q::Speed.format(v), |a: f64| Q::Acceleration.format(a));
    let mut title = format!("pulse {} ({}", j.file, j.format);
    if let Some(c) = &j.channel {
        title += &format!(", channel {c}");
    }
    title += ")";
    print_table(
        &title,
        &[
            ("delta-v", kph(j.delta_v_kph), "km/h"),
            ("delta-v over record", kph(j.delta_v_record_kph), "km/h"),
            ("peak deceleration", g(j.peak_g), "g"),
            ("time of peak", ms(j.t_peak_s), "ms"),
            ("start / end", format!("{} / {}", ms(j.t_start_s), ms(j.t_end_s)), "ms"),
            ("duration", ms(j.duration_s), "ms"),
            ("mean deceleration", g(j.mean_decel_g), "g"),
            ("impact speed (crush)", kph(j.impact_speed_kph), "km/h"),
            ("max dynamic crush", Q::Measure.format(j.max_crush_m), "m"),
            ("time of max crush", ms(j.t_max_crush_s), "ms"),
            ("OLC", g(j.olc_g), "g"),
            ("OLC t1 / t2", format!("{} / {}", ms(j.olc_t1_s), ms(j.olc_t2_s)), "ms"),
            ("samples", format!("{} at {} ms", j.samples, ms(j.dt_s)), ""),
        ],
    );
    Ok(())
}
