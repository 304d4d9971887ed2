//! `crashkit hbm run`: one occupant case end to end.

use super::{hbm_err, simulate_until, stop_status, Setup};
use crate::error::{write_error, CliError, CliResult};
use crate::output::{num, print_json, print_table};
use crate::results;
use clap::Args;
use plot::Quantity as Q;
use results_dir::{Clash, Status};
use serde::Serialize;
use std::path::{Path, PathBuf};

#[derive(Args, Debug)]
pub struct RunArgs {
    #[command(flatten)]
    pub setup: Setup,
    /// Crash pulse file: CSV (`time_s` + `accel_g` or `accel_m_s2`, vehicle deceleration) or
    /// ISO-MME; as written by `crashkit pulse generate`.
    #[arg(long, conflicts_with = "delta_v_kph")]
    pub pulse: Option<PathBuf>,
    /// Delta-v (km/h) of the eigenvector pulse at the specification's mean scores.
    #[arg(long)]
    pub delta_v_kph: Option<f64>,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
    /// Occupant age for the rib and lumbar risk curves (default: the data file's, 50).
    #[arg(long)]
    pub age_years: Option<f64>,
    /// Simulated time after the pulse starts (ms).
    #[arg(long, default_value_t = 150.0)]
    pub t_end_ms: f64,
    /// Skip the posture fitting (settling pre-compensation) and run the posture as generated.
    #[arg(long)]
    pub no_fit: bool,
    /// Print one JSON object on stdout (and no progress bar).
    #[arg(long)]
    pub json: bool,
}

/// The JSON of `crashkit hbm run`.
#[derive(Serialize)]
pub struct RunOut {
    pub occupant: String,
    pub posture: String,
    pub restraint: String,
    pub delta_v_kph: f64,
    pub hic15: f64,
    pub bric: f64,
    pub nfr3plus: f64,
    pub rib_strain_max: f64,
    pub lumbar_strain_max: f64,
    pub chest_deflection_m: f64,
    pub submarining: bool,
    pub submarining_t_s: Option<f64>,
    pub p_ais3plus: hbm::outcome::Risks,
    pub energy_ratio: f64,
    pub added_mass_kg: f64,
    pub cpu_s: f64,
    pub status: &'static str,
    pub message: String,
    pub settled_angles_deg: hbm::posture::Angles,
    pub target_angles_deg: hbm::posture::Targets,
    pub excursions_m: hbm::outcome::Excursions,
    pub belt_forces_n: Vec<(String, f64)>,
    pub out: String,
}

fn pulse_of(a: &RunArgs) -> CliResult<((Vec<f64>, f64), f64)> {
    match (&a.pulse, a.delta_v_kph) {
        (Some(p), _) => {
            let l = crate::pulse_cmd::io::read_pulse(p, None)?;
            let dv = pulses::m_s_to_kph(l.pulse.delta_v());
            if dv.is_nan() || dv <= 0.0 || l.pulse.accel.len() < 2 {
                return Err(CliError::input(format!(
                    "{}: not a crash pulse (its delta-v is {dv:.2} km/h; expected a vehicle deceleration, positive when slowing)",
                    p.display()
                )));
            }
            Ok(((l.pulse.accel, l.pulse.dt), dv))
        }
        (None, Some(v)) => Ok((hbm::spec::eigen_pulse(v, 0.15).map_err(hbm_err)?, v)),
        (None, None) => Err(CliError::input("give --pulse FILE or --delta-v-kph V")),
    }
}

fn write_json(path: &Path, v: &impl Serialize) -> CliResult {
    let t = serde_json::to_string_pretty(v).map_err(|e| write_error(path, e))?;
    std::fs::write(path, t + "\n").map_err(|e| write_error(path, e))
}

pub fn run(a: RunArgs) -> CliResult {
    let occ = a.setup.occupant()?;
    let posture = a.setup.posture()?;
    let restraint = hbm::spec::restraint(&a.setup.restraint).map_err(hbm_err)?;
    let (pulse, dv_kph) = pulse_of(&a)?;
    if !(a.t_end_ms > 0.0 && a.t_end_ms <= 1000.0) {
        return Err(CliError::input(format!("--t-end-ms must be in (0, 1000], got {}", a.t_end_ms)));
    }
    let age = a.age_years.unwrap_or(occ.age_years);
    if !(16.0..=100.0).contains(&age) {
        return Err(CliError::input(format!("--age-years must be in [16, 100], got {age}")));
    }
    let name = occ.name.clone();
    let rname = restraint.1.clone();
    let mut input = hbm::spec::case_input(occ.clone(), posture, restraint, pulse);
    input.t_end_s = a.t_end_ms * 1e-3;
    input.options.muscle_tone = !a.setup.pmhs;
    let clash = Clash::new().inputs("--pulse", a.pulse.iter()).folder("--out", &a.out, FILES);
    let rd = results::open(&a.out, &clash)?;
    let head = serde_json::json!({ "occupant": name, "restraint": rname, "delta_v_kph": dv_kph });
    rd.write_summary(Status::Running, &head)?;
    let cpu0 = hbm::run::cpu_time();
    let settled = if a.no_fit {
        None
    } else {
        let (fitted, s) = hbm::run::fit_posture(&input, 0.5, 4).map_err(hbm_err)?;
        input = fitted;
        Some(s)
    };
    let asm = hbm::case::assemble(&input).map_err(hbm_err)?;
    let model_path = rd.file("model.toml");
    std::fs::write(&model_path, asm.model.to_toml_string().map_err(|e| CliError::runtime(e.to_string()))?)
        .map_err(|e| write_error(&model_path, e))?;
    let bar = crate::progress::sim_time_bar(a.json, input.t_end_s);
    let run = {
        let mut progress = |t: f64, _e: f64| {
            if let Some(b) = &bar {
                b.set_position(crate::progress::sim_ms(t));
            }
        };
        simulate_until(&asm.model, &mut progress)?
    };
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let (status, message) = stop_status(&run.summary)?;
    let meta = solver::output::hdf5::Meta {
        title: asm.model.title.clone(),
        sample_rate_hz: asm.model.output.rate,
        complete: run.summary.unstable.is_none(),
        message: message.clone(),
    };
    let h5 = rd.file("history.h5");
    let bytes = solver::output::hdf5::to_bytes(&run.history, &meta).map_err(|e| write_error(&h5, e))?;
    std::fs::write(&h5, bytes).map_err(|e| write_error(&h5, e))?;
    let label = format!("{name} {} {rname} {dv_kph:.1} km/h", posture.name());
    let evaluated = (|| -> CliResult<hbm::outcome::Outcome> {
        hbm::channels::write_set(&rd.file("channels"), &run.history, &asm.map, &occ, age, &label)
            .map_err(hbm_err)?;
        let pic = rd.file("kinematics.png");
        if let Err(e) = hbm::picture::render(&asm.model, &run.history, &[0.0, 0.04, 0.08, 0.12], &label, &pic)
        {
            errln!("warning: {}: no kinematics picture: {e}", pic.display());
        }
        let outcome = hbm::outcome::evaluate(&run.history, &asm.map, &occ, age).map_err(hbm_err)?;
        write_json(&rd.file("injury.json"), &outcome.report)?;
        write_belt_asis(&rd.file("channels").join("belt_asis.csv"), &outcome.submarining)?;
        Ok(outcome)
    })();
    let outcome = match evaluated {
        Ok(o) => o,
        // interrupted before the criteria can be evaluated: keep the model and history
        Err(e) if status == Status::Interrupted => {
            let mut fields = head;
            fields["message"] = message.into();
            fields["not_evaluated"] = e.message.into();
            return results::finish(rd, status, &fields);
        }
        Err(e) => return Err(e),
    };
    let out = RunOut {
        occupant: name,
        posture: posture.name().into(),
        restraint: rname,
        delta_v_kph: dv_kph,
        hic15: outcome.hic15,
        bric: outcome.bric,
        nfr3plus: outcome.nfr3plus,
        rib_strain_max: outcome.rib_strain_max,
        lumbar_strain_max: outcome.lumbar_strain_max,
        chest_deflection_m: outcome.chest_deflection_m,
        submarining: outcome.submarining.detected,
        submarining_t_s: outcome.submarining.t_s,
        p_ais3plus: outcome.p_ais3plus,
        energy_ratio: run.summary.energy_ratio,
        added_mass_kg: run.summary.added_mass,
        cpu_s: hbm::run::cpu_time() - cpu0,
        status: status.as_str(),
        message: message.clone(),
        settled_angles_deg: settled.as_ref().map(|s| s.angles).unwrap_or(asm.design),
        target_angles_deg: asm.targets,
        excursions_m: outcome.excursions,
        belt_forces_n: outcome.belt_forces_n.clone(),
        out: a.out.display().to_string(),
    };
    let fields =
        serde_json::to_value(&out).map_err(|e| CliError::runtime(format!("cannot encode JSON: {e}")))?;
    let finished = results::finish(rd, status, &fields);
    if a.json {
        print_json(&out)?;
    } else {
        print_run(&out);
    }
    finished?;
    match status {
        Status::Unstable => Err(CliError::unstable(format!("{label}: {message}"))),
        _ => Ok(()),
    }
}

/// Top-level names `hbm run` writes in its results folder (besides summary.json).
const FILES: [&str; 5] = ["model.toml", "history.h5", "channels", "kinematics.png", "injury.json"];

/// The lap belt's height above the ASIS line over time (the submarining rule's input).
fn write_belt_asis(path: &std::path::Path, s: &hbm::submarining::Submarining) -> Result<(), CliError> {
    let mut text = String::from("time_s,belt_above_asis_mm\n");
    for (t, h) in s.t.iter().zip(&s.belt_above_asis_m) {
        text.push_str(&format!("{t},{}\n", h * 1e3));
    }
    std::fs::write(path, text).map_err(|e| write_error(path, e))
}

fn print_run(o: &RunOut) {
    let p = &o.p_ais3plus;
    let rows = [
        ("status", o.status.to_string(), ""),
        ("HIC15", Q::Criterion.format(o.hic15), ""),
        ("BrIC", Q::Criterion.format(o.bric), ""),
        ("peak rib strain", Q::Percent.format(o.rib_strain_max * 100.0), "%"),
        ("NFR3+", Q::Probability.format(o.nfr3plus), ""),
        ("peak lumbar strain", Q::Percent.format(o.lumbar_strain_max * 100.0), "%"),
        ("chest deflection", Q::Measure.format(o.chest_deflection_m * 1000.0), "mm"),
        (
            "submarining",
            match o.submarining_t_s {
                Some(t) => format!("yes, at {}", Q::Time.format(t * 1e3)),
                None => "no".into(),
            },
            if o.submarining { "ms" } else { "" },
        ),
        ("head excursion", Q::Measure.format(o.excursions_m.head_m * 1000.0), "mm"),
        ("P(AIS3+) skull (HIC15)", Q::Probability.format(p.head_hic), ""),
        ("P(AIS3+) brain (BrIC)", Q::Probability.format(p.head_bric), ""),
        ("P(AIS3+) thorax (NFR3+)", Q::Probability.format(p.thorax), ""),
        ("P(AIS3+) lumbar", Q::Probability.format(p.lumbar), ""),
        ("energy ratio", format!("{:.4}", o.energy_ratio), ""),
        ("added mass", num(o.added_mass_kg), "kg"),
        ("CPU time", Q::Time.format(o.cpu_s), "s"),
    ];
    print_table(
        &format!(
            "hbm run {} {} {} {:.0} km/h -> {}",
            o.occupant, o.posture, o.restraint, o.delta_v_kph, o.out
        ),
        &rows,
    );
    if !o.message.is_empty() {
        outln!("  {}", o.message);
    }
}
