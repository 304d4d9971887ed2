//! The charts of the restraint comparison report (plotters through crate `plot`): axis
//! names with units, legends with physical names (`56 km/h`, `SOTA upright+lean`).

use occupant_study::benefit::Benefit;
use occupant_study::execute::CaseRecord;
use occupant_study::summary::SweepPoint;
use plot::{Band, Chart, Series, Style};

/// Short label of a configuration for legends.
pub fn label(r: &CaseRecord) -> String {
    format!("{} {}", r.file.spec.configuration, r.file.spec.occupant)
}

/// Matrix pulses (deceleration in g against time in ms), one series per delta-v.
pub fn pulses(records: &[&CaseRecord]) -> Chart {
    let mut c = Chart::new(
        "Crash pulses (eigenvector model, matrix scores)",
        "time [ms]",
        "vehicle deceleration [g]",
    );
    let mut seen: Vec<f64> = Vec::new();
    for r in records {
        let v = r.file.spec.delta_v_kph;
        if seen.contains(&v) {
            continue;
        }
        seen.push(v);
        let t = &r.file.result.traces;
        c.series.push(Series::line(
            format!("{v} km/h"),
            t.t_s.iter().map(|x| x * 1e3).collect(),
            t.pulse_m_s2.iter().map(|a| a / pulses::G0).collect(),
        ));
    }
    c
}

/// One belt gauge's force against time for several cases.
pub fn belt(records: &[&CaseRecord], gauge: &str, title: &str) -> Chart {
    let mut c = Chart::new(title, "time [ms]", "belt force [kN]");
    for r in records {
        let t = &r.file.result.traces;
        let y = match gauge {
            "upper" => &t.upper_shoulder_n,
            "lower" => &t.lower_shoulder_n,
            _ => &t.lap_n,
        };
        c.series.push(Series::line(
            label(r),
            t.t_s.iter().map(|x| x * 1e3).collect(),
            y.iter().map(|f| f / 1e3).collect(),
        ));
    }
    c
}

/// Chest deflection against time.
pub fn chest(records: &[&CaseRecord], title: &str) -> Chart {
    let mut c = Chart::new(title, "time [ms]", "chest deflection [mm]");
    for r in records {
        let t = &r.file.result.traces;
        c.series.push(Series::line(
            label(r),
            t.t_s.iter().map(|x| x * 1e3).collect(),
            t.chest_deflection_m.iter().map(|d| d * 1e3).collect(),
        ));
    }
    c
}

/// P(AIS3+) of a region against delta-v: the simulated cases (points) and the fitted
/// dose-response curve P(I | v) (lines) of each configuration, for one occupant.
pub fn region_risk(
    region: &str,
    title: &str,
    occupant: &str,
    records: &[CaseRecord],
    benefit: Option<&Benefit>,
) -> Chart {
    let mut c = Chart::new(format!("{title}, {occupant}"), "delta-v [km/h]", "P(AIS3+) [-]");
    let mut cfgs: Vec<String> = Vec::new();
    for r in records.iter().filter(|r| r.file.spec.occupant == occupant && r.file.spec.sample.is_none()) {
        if !cfgs.contains(&r.file.spec.configuration) {
            cfgs.push(r.file.spec.configuration.clone());
        }
    }
    for cfg in &cfgs {
        let pts: Vec<&CaseRecord> = records
            .iter()
            .filter(|r| &r.file.spec.configuration == cfg && r.file.spec.occupant == occupant)
            .collect();
        let p = |r: &CaseRecord| {
            let a = r.file.result.p_ais3plus;
            match region {
                "head_hic" => a.head_hic,
                "head_bric" => a.head_bric,
                "thorax" => a.thorax,
                _ => a.lumbar,
            }
        };
        c.series.push(
            Series::line(
                format!("{cfg} (simulated)"),
                pts.iter().map(|r| r.file.spec.delta_v_kph).collect(),
                pts.iter().map(|r| p(r)).collect(),
            )
            .with_style(Style::Points),
        );
        if let Some(s) =
            benefit.and_then(|b| b.systems.iter().find(|s| &s.configuration == cfg && s.occupant == occupant))
        {
            if let Some((_, y)) = s.curves.iter().find(|(n, _)| n == region) {
                c.series.push(Series::line(
                    format!("{cfg} (dose-response fit)"),
                    benefit.map(|b| b.grid_kph.clone()).unwrap_or_default(),
                    y.clone(),
                ));
            }
        }
    }
    c
}

/// The exposure density s(v) and the AEB-shifted one.
pub fn exposure(b: &Benefit) -> Chart {
    let mut c =
        Chart::new("Crash severity exposure s(v)", "delta-v [km/h]", "probability density [1/(km/h)]");
    let d = b.exposure.dist;
    let v: Vec<f64> = (0..=200).map(|i| i as f64 * 0.5).collect();
    c.series.push(Series::line("without AEB", v.clone(), v.iter().map(|&x| d.pdf(x)).collect()));
    c.series.push(Series::line(
        format!("with AEB (shifted by {} km/h)", b.aeb_shift_kph),
        v.clone(),
        v.iter().map(|&x| d.pdf(x + b.aeb_shift_kph)).collect(),
    ));
    c
}

/// E against X for the three X rules of one comparison.
pub fn e_vs_x(name: &str, occupant: &str, b: &Benefit) -> Option<Chart> {
    let cmp = b.comparisons.iter().find(|c| c.result.name == name && c.occupant == occupant)?;
    let mut c = Chart::new(
        format!("{name} ({occupant}): E vs X"),
        "other injuries X [share of crashes]",
        "effectiveness E [%]",
    );
    for rule in assessment::occupant_benefit::X_RULES {
        let pts: Vec<_> = cmp.result.x_sweep.iter().filter(|e| e.rule == rule).collect();
        c.series.push(Series::line(
            rule.name(),
            pts.iter().map(|e| e.x).collect(),
            pts.iter().map(|e| 100.0 * e.e).collect(),
        ));
    }
    Some(c)
}

/// Sweep: P(AIS3+) against delta-v, mean with the 5-95 % band over the pulse-shape samples.
pub fn sweep(points: &[SweepPoint], occupant: &str) -> Chart {
    let mut c =
        Chart::new(format!("Sweep: P(AIS3+) vs delta-v, {occupant}"), "delta-v [km/h]", "P(AIS3+) [-]");
    for region in ["head_bric", "thorax", "lumbar", "combined"] {
        let p: Vec<&SweepPoint> =
            points.iter().filter(|p| p.occupant == occupant && p.region == region).collect();
        let x: Vec<f64> = p.iter().map(|p| p.delta_v_kph).collect();
        if p.iter().any(|p| p.n > 1) {
            c.bands.push(Band {
                label: format!("{region} 5-95 %"),
                x: x.clone(),
                lo: p.iter().map(|p| p.q05).collect(),
                hi: p.iter().map(|p| p.q95).collect(),
            });
        }
        c.series.push(Series::line(format!("{region} mean"), x, p.iter().map(|p| p.mean).collect()));
    }
    c
}
