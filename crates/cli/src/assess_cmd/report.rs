//! Output files of `vru assess`: CSV summaries and a self-contained HTML report with inline
//! SVG plots (posterior avoidance curve, collision-speed regression, f(v) / f_new(v),
//! posterior of the KSI reduction, market penetration).

use crate::error::{write_error, CliResult};
use assessment::assess::{SpeedSource, UseCaseResult};
use assessment::stats::Summary;
use assessment::{Assessment, Case, TestRun};
use plot::{Band, Chart, Quantity as Q, Series, Style};
use std::fmt::Write as _;
use std::path::Path;

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// `use_cases.csv` (one row per use case + total) and `f_new.csv` (eq. 12 per speed bin).
pub fn write_csvs(a: &Assessment, out: &Path) -> CliResult {
    let mut t = String::from(
        "use_case,road_user,n_crashes,n_tests,p_avoid_mean,p_avoid_lo,p_avoid_hi,killed_base,ksi_base,\
         kill_reduction,kill_reduction_lo,kill_reduction_hi,ksi_reduction,ksi_reduction_lo,ksi_reduction_hi,ksi_avoided\n",
    );
    let row = |t: &mut String,
               name: &str,
               user: &str,
               n: usize,
               nt: usize,
               p: Option<&Summary>,
               b: &assessment::assess::Benefit| {
        let (pm, pl, ph) = p.map_or((f64::NAN, f64::NAN, f64::NAN), |p| (p.mean, p.ci[0], p.ci[1]));
        let _ = writeln!(
            t,
            "{name},{user},{n},{nt},{pm},{pl},{ph},{},{},{},{},{},{},{},{},{}",
            b.killed_base,
            b.ksi_base,
            b.kill_reduction.mean,
            b.kill_reduction.ci[0],
            b.kill_reduction.ci[1],
            b.ksi_reduction.mean,
            b.ksi_reduction.ci[0],
            b.ksi_reduction.ci[1],
            b.ksi_avoided.mean
        );
    };
    let n_tests = |u: &UseCaseResult| u.avoidance.as_ref().map_or(0, |m| m.n_tests);
    for u in &a.use_cases {
        row(&mut t, &u.use_case, &u.road_user, u.n_crashes, n_tests(u), Some(&u.p_avoid), &u.benefit);
    }
    let n: usize = a.use_cases.iter().map(|u| u.n_crashes).sum();
    let nt: usize = a.use_cases.iter().map(n_tests).sum();
    row(&mut t, "total", "all", n, nt, None, &a.total);
    let p = out.join("use_cases.csv");
    std::fs::write(&p, t.replace("NaN", "")).map_err(|e| write_error(&p, e))?;
    let mut f = String::from("use_case,v_kph,f_base,f_new_mean,f_new_lo,f_new_hi\n");
    for u in &a.use_cases {
        for (v, (b, s)) in u.f_base.iter().zip(&u.f_new).enumerate() {
            let _ = writeln!(f, "{},{v},{b},{},{},{}", u.use_case, s.mean, s.ci[0], s.ci[1]);
        }
    }
    let p = out.join("f_new.csv");
    std::fs::write(&p, f).map_err(|e| write_error(&p, e))
}

fn svg(chart: &Chart) -> String {
    match plot::svg_string(chart) {
        Ok(s) => format!("<div class=\"plot\">{s}</div>"),
        Err(e) => {
            format!("<p class=\"warn\">plot '{}' not drawn: {}</p>", esc(&chart.title), esc(&e.to_string()))
        }
    }
}

fn benefit_chart(u: &UseCaseResult) -> Chart {
    let x: Vec<f64> = (0..u.f_base.len()).map(|v| v as f64).collect();
    let mut c = Chart::new(
        format!("{}: weighted crashes per collision speed f(v), without and with the system", u.use_case),
        "collision speed v [km/h]",
        "weighted crashes per km/h",
    );
    c.bands.push(Band {
        label: "f_new credible interval".into(),
        x: x.clone(),
        lo: u.f_new.iter().map(|s| s.ci[0]).collect(),
        hi: u.f_new.iter().map(|s| s.ci[1]).collect(),
    });
    c.series.push(Series::line("baseline f(v)", x.clone(), u.f_base.clone()));
    c.series.push(Series::line("f_new(v), posterior mean", x, u.f_new.iter().map(|s| s.mean).collect()));
    c
}

/// The physical name and unit of a predictor column, for axis labels.
pub fn axis_name(name: &str) -> String {
    match name {
        "v_vut_kph" => "initial VuT speed v_VuT [km/h]".into(),
        "v_vru_kph" => "VRU speed v_VRU [km/h]".into(),
        "p_vut_lat" => "VuT lateral position in its lane p_VuT_lat [-]".into(),
        "p_vru_lat" => "lateral impact position on the VuT p_VRU_lat [-]".into(),
        n if n.ends_with("_kph") => format!("{} [km/h]", n.trim_end_matches("_kph").replace('_', " ")),
        n if n.ends_with("_m") => format!("{} [m]", n.trim_end_matches("_m").replace('_', " ")),
        n if n.ends_with("_s") => format!("{} [s]", n.trim_end_matches("_s").replace('_', " ")),
        n => n.replace('_', " "),
    }
}

/// At most `max` evenly spread elements (keeps plots small whatever the data).
fn thin<T: Clone>(v: &[T], max: usize) -> Vec<T> {
    if v.len() <= max {
        return v.to_vec();
    }
    (0..max).map(|i| v[i * v.len() / max].clone()).collect()
}

/// Posterior P(avoid) against the first predictor (others at their simulation mean).
fn avoidance_chart(u: &UseCaseResult, cases: &[&Case], tests: &[&TestRun]) -> Option<Chart> {
    let m = u.avoidance.as_ref()?;
    let name = m.predictors.first()?;
    let crashes: Vec<&&Case> = cases.iter().filter(|c| c.baseline_collision).collect();
    let xs: Vec<f64> = crashes.iter().filter_map(|c| c.value(name)).collect();
    let (lo, hi) = xs.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, v| (a.0.min(*v), a.1.max(*v)));
    if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    let grid: Vec<f64> = (0..=40).map(|i| lo + (hi - lo) * i as f64 / 40.0).collect();
    let mut mean = Vec::new();
    let (mut blo, mut bhi) = (Vec::new(), Vec::new());
    for g in &grid {
        let mut raw = m.scaler.mean.clone();
        raw[0] = *g;
        let p: Vec<f64> = (0..m.draws.len()).map(|s| m.p_avoid(&raw, s)).collect();
        let sm = assessment::stats::summarize(&p, 0.95);
        mean.push(sm.mean);
        blo.push(sm.ci[0]);
        bhi.push(sm.ci[1]);
    }
    let mut c = Chart::new(
        format!("{}: P(crash avoided) vs {name} (logistic regression)", u.use_case),
        axis_name(name),
        "P(crash avoided) [-]",
    );
    c.bands.push(Band { label: "95 % credible band".into(), x: grid.clone(), lo: blo, hi: bhi });
    c.series.push(Series::line("posterior mean (others at mean)", grid, mean));
    // Observed avoidance rate of the simulations in 10 bins.
    let (mut bx, mut by) = (Vec::new(), Vec::new());
    for b in 0..10 {
        let (a0, a1) = (lo + (hi - lo) * b as f64 / 10.0, lo + (hi - lo) * (b + 1) as f64 / 10.0);
        let sel: Vec<&&&Case> =
            crashes.iter().filter(|c| c.value(name).is_some_and(|v| v >= a0 && (v < a1 || b == 9))).collect();
        if !sel.is_empty() {
            bx.push(0.5 * (a0 + a1));
            by.push(sel.iter().filter(|c| !c.treatment_collision).count() as f64 / sel.len() as f64);
        }
    }
    c.series.push(Series::line("simulations (binned rate)", bx, by).with_style(Style::Points));
    let mut settings: std::collections::BTreeMap<i64, (usize, usize)> = Default::default();
    for t in tests {
        if let Some(v) = t.values.get(name) {
            let e = settings.entry((v * 1000.0).round() as i64).or_default();
            e.0 += 1;
            e.1 += (!t.collision) as usize;
        }
    }
    if !settings.is_empty() {
        let tx: Vec<f64> = settings.keys().map(|k| *k as f64 / 1000.0).collect();
        let ty: Vec<f64> = settings.values().map(|(n, a)| *a as f64 / *n as f64).collect();
        c.series.push(Series::line("tests (rate per setting)", tx, ty).with_style(Style::Points));
    }
    Some(c)
}

fn speed_chart(u: &UseCaseResult, cases: &[&Case]) -> Option<Chart> {
    let m = u.speed.as_ref()?;
    let coll: Vec<&&Case> = cases.iter().filter(|c| c.baseline_collision && c.treatment_collision).collect();
    let coll = thin(&coll, 800);
    let source = match &u.speed_source {
        SpeedSource::Pooled { road_user, n_pooled, .. } => {
            format!(" (pooled {road_user} model, {n_pooled} collisions)")
        }
        _ => String::new(),
    };
    let mut c = Chart::new(
        format!(
            "{}: collision speed{source}, covariates by AIC: {}",
            u.use_case,
            if m.covariates.is_empty() { "none".into() } else { m.covariates.join(", ") }
        ),
        axis_name("v_vut_kph"),
        "collision speed with the system [km/h]",
    );
    let x: Vec<f64> = coll.iter().map(|c| c.v_vut_kph).collect();
    let y: Vec<f64> = coll.iter().map(|c| c.treatment_speed_kph).collect();
    let fitted: Vec<f64> = coll
        .iter()
        .map(|c| {
            let cand: Vec<f64> = m.candidates.iter().map(|n| c.value(n).unwrap_or(0.0)).collect();
            m.predict_mean(&cand).clamp(0.0, c.v_vut_kph.max(0.0))
        })
        .collect();
    c.series.push(Series::line("simulated collisions", x.clone(), y).with_style(Style::Points));
    c.series.push(Series::line("posterior mean prediction", x, fitted).with_style(Style::Points));
    Some(c)
}

fn penetration_chart(a: &Assessment) -> Chart {
    let t = &a.total.ksi_reduction;
    let x: Vec<f64> = (0..=100).map(|i| i as f64).collect();
    let mut c = Chart::new(
        "Total KSI reduction vs market penetration: reduction at full fleet share times the share",
        "market penetration [%]",
        "KSI reduction [%]",
    );
    c.bands.push(Band {
        label: "credible interval".into(),
        x: x.clone(),
        lo: x.iter().map(|m| m * t.ci[0]).collect(),
        hi: x.iter().map(|m| m * t.ci[1]).collect(),
    });
    c.series.push(Series::line("posterior mean", x.clone(), x.iter().map(|m| m * t.mean).collect()));
    let sx: Vec<f64> = a.penetration.iter().map(|p| 100.0 * p.mp).collect();
    let sy: Vec<f64> = a.penetration.iter().map(|p| 100.0 * p.ksi_reduction.mean).collect();
    c.series.push(Series::line("scenarios", sx, sy).with_style(Style::Points));
    c
}

fn pct(s: &Summary) -> String {
    let p = |x: f64| Q::Percent.format(100.0 * x);
    format!("{} % [{}, {}]", p(s.mean), p(s.ci[0]), p(s.ci[1]))
}

/// The simulation block of the report: what produced the results, and the paired
/// statistics, from the results folder's summary.json.
fn simulation_html(h: &mut String, sim: Option<&serde_json::Value>) {
    h.push_str("<h2>Simulations</h2>");
    let Some(s) = sim else {
        h.push_str("<p class=\"warn\">The results folder has no summary.json: the perception model, weather, light and connectivity of these simulations are not known to this report.</p>");
        return;
    };
    let c = &s["conditions"];
    let txt = |v: &serde_json::Value| {
        esc(&match v {
            serde_json::Value::String(x) => x.clone(),
            serde_json::Value::Null => "-".to_string(),
            other => other.to_string(),
        })
    };
    let list = |v: &serde_json::Value| -> String {
        v.as_array().map_or("-".to_string(), |a| {
            a.iter()
                .map(|w| match (w.get("rain_mm_h"), w.get("condition")) {
                    (Some(r), _) => {
                        let share = w
                            .get("share")
                            .and_then(|x| x.as_f64())
                            .map_or(String::new(), |x| format!(", share {x}"));
                        format!("rain {r} mm/h, fog {} m{share}", w["fog_visibility_m"])
                    }
                    (_, Some(l)) => {
                        let share = w
                            .get("share")
                            .and_then(|x| x.as_f64())
                            .map_or(String::new(), |x| format!(", share {x}"));
                        format!("{}{share}", l.as_str().unwrap_or(""))
                    }
                    _ => w.to_string(),
                })
                .collect::<Vec<_>>()
                .join("; ")
        })
    };
    let variant = |v: &serde_json::Value| -> String {
        if v.is_null() {
            return "-".into();
        }
        let sensors: Vec<String> = v["sensors"]
            .as_array()
            .map_or(Vec::new(), |a| a.iter().map(|x| x.as_str().unwrap_or("").to_string()).collect());
        format!(
            "{} (sensors: {}; fusion {}; weather-affected {}; V2X {}; RSU {})",
            v["system"].as_str().unwrap_or("?"),
            if sensors.is_empty() { "none".into() } else { sensors.join("; ") },
            v["fusion"].as_str().unwrap_or("?"),
            v["weather_affected"],
            v["v2x"],
            v["rsu"]
        )
    };
    let _ = write!(
        h,
        "<table><tr><th>perception model</th><td style=\"text-align:left\">{}</td></tr><tr><th>baseline</th><td style=\"text-align:left\">{}</td></tr><tr><th>treatment</th><td style=\"text-align:left\">{}</td></tr><tr><th>comparison</th><td style=\"text-align:left\">{}</td></tr><tr><th>weather</th><td style=\"text-align:left\">{}</td></tr><tr><th>light</th><td style=\"text-align:left\">{}</td></tr><tr><th>VRU connected (V2X)</th><td style=\"text-align:left\">{}</td></tr><tr><th>road</th><td style=\"text-align:left\">{}</td></tr><tr><th>vehicle model</th><td style=\"text-align:left\">{}</td></tr></table>",
        txt(&c["perception"]),
        esc(&variant(&c["baseline"])),
        esc(&variant(&c["treatment"])),
        esc(&variant(&c["comparison"])),
        esc(&list(&c["weather"])),
        esc(&list(&c["light"])),
        txt(&c["connected"]),
        txt(&c["road"]),
        txt(&c["vehicle_model"]),
    );
    let p = &s["paired"];
    let f = |v: &serde_json::Value| v.as_f64().map_or("-".to_string(), |x| Q::Speed.format(x));
    let pc = |v: &serde_json::Value| v.as_f64().map_or("-".to_string(), self::pc);
    let _ = write!(
        h,
        "<p>{} simulated cases, {} baseline collisions, {} with the treatment; avoidance rate {} (weighted {}). <b>Paired</b> (the {} cases colliding with and without the system): mean collision speed {} &rarr; {} km/h. Unpaired (each run over its own collisions, different cases): {} and {} km/h.</p>",
        s["cases"], s["baseline_collisions"], s["treatment_collisions"], pc(&s["avoidance_rate"]), pc(&s["weighted_avoidance_rate"]),
        p["cases"], f(&p["mean_baseline_kph"]), f(&p["mean_treatment_kph"]),
        f(&s["mean_collision_speed_kph"]["baseline"]), f(&s["mean_collision_speed_kph"]["treatment"]),
    );
    let cmp = &s["comparison"];
    if !cmp.is_null() {
        let _ = write!(
            h,
            "<p>Against the comparison ({}): its avoidance rate {}; the treatment's gain {} points (weighted {}); {} baseline crashes only the treatment avoids, {} only the comparison.</p>",
            txt(&cmp["system"]), pc(&cmp["avoidance_rate"]),
            cmp["gain_avoidance_rate"].as_f64().map_or("-".into(), |g| format!("{:+.1}", 100.0 * g)),
            cmp["weighted_gain_avoidance_rate"].as_f64().map_or("-".into(), |g| format!("{:+.1}", 100.0 * g)),
            cmp["treatment_only_avoids"], cmp["comparison_only_avoids"],
        );
    }
    if let Some(m) = s["maneuvers"].as_object() {
        let v: Vec<String> = m.iter().map(|(k, n)| format!("{k} {n}")).collect();
        let _ = write!(h, "<p>Treatment manoeuvres (cases): {}.</p>", esc(&v.join(", ")));
    }
    if let Some(ps) = s["published"].as_array() {
        for p in ps {
            let _ = write!(
                h,
                "<p>Published: {} &mdash; {} ({}); this study: {}.</p>",
                txt(&p["label"]),
                pc(&p["reduction"]),
                txt(&p["source"]),
                pc(&p["simulated"]),
            );
        }
    }
}

/// `report.html`: self-contained (inline CSS and SVG, no external resources).
pub fn write_html(
    a: &Assessment,
    cases: &[Case],
    tests: &[TestRun],
    sim: Option<&serde_json::Value>,
    info: &plot::RunInfo,
    out: &Path,
) -> CliResult {
    let mut h = String::new();
    h.push_str("<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>crashkit safety-benefit assessment</title><style>");
    h.push_str("body{font-family:sans-serif;max-width:1000px;margin:2em auto;color:#222}table{border-collapse:collapse;margin:1em 0}");
    h.push_str("td,th{border:1px solid #ccc;padding:3px 8px;text-align:right}th{background:#eee}.warn{color:#a40}.plot svg{max-width:100%;height:auto}");
    h.push_str("</style></head><body><h1>Safety-benefit assessment (SAFE-UP D5.8 section 6)</h1>");
    let _ = write!(
        h,
        "<p>{} use case(s), {} posterior draws, {:.0} % credible intervals. Total KSI reduction {}; killed reduction {}.</p>",
        a.use_cases.len(),
        a.n_draws,
        100.0 * a.ci_level,
        pct(&a.total.ksi_reduction),
        pct(&a.total.kill_reduction)
    );
    simulation_html(&mut h, sim);
    h.push_str("<h2>Use cases</h2><table><tr><th>use case</th><th>road user</th><th>crashes</th><th>tests</th><th>method</th><th>VIF</th><th>P(avoid)</th><th>KSI reduction</th><th>killed reduction</th><th>KSI base</th><th>KSI avoided</th><th>sim-only KSI red.</th></tr>");
    for u in &a.use_cases {
        let Some(m) = &u.avoidance else {
            let _ = write!(
                h,
                "<tr><td>{}</td><td>{}</td><td>0</td><td colspan=\"9\" style=\"text-align:left\">{}</td></tr>",
                esc(&u.use_case),
                u.road_user,
                esc(&u.status)
            );
            continue;
        };
        let _ = write!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            esc(&u.use_case),
            u.road_user,
            u.n_crashes,
            m.n_tests,
            esc(&m.method),
            q(m.vif),
            pct(&u.p_avoid),
            pct(&u.benefit.ksi_reduction),
            pct(&u.benefit.kill_reduction),
            q(u.benefit.ksi_base),
            q(u.benefit.ksi_avoided.mean),
            pc(u.benefit.sim_ksi_reduction)
        );
    }
    let _ = write!(h, "<tr><th>total</th><td></td><td></td><td></td><td></td><td></td><td></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr></table>",
        pct(&a.total.ksi_reduction), pct(&a.total.kill_reduction), q(a.total.ksi_base), q(a.total.ksi_avoided.mean), pc(a.total.sim_ksi_reduction));
    h.push_str("<h2>Market penetration (section 6.4)</h2><table><tr><th>mp</th><th>scenario</th><th>KSI reduction</th><th>killed reduction</th><th>KSI avoided</th></tr>");
    for p in &a.penetration {
        let _ = write!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            pc(p.mp),
            p.label,
            pct(&p.ksi_reduction),
            pct(&p.kill_reduction),
            q(p.ksi_avoided.mean)
        );
    }
    h.push_str("</table>");
    if let Some(inv) = &a.inverse {
        let _ = write!(h, "<p>Target KSI reduction {}: ", pc(inv.target_ksi_reduction));
        match inv.mp_needed {
            Some(m) => {
                let _ = write!(
                    h,
                    "needs market penetration {} (posterior mean); reachable at 100 % with probability {}.",
                    pc(m),
                    Q::Probability.format(inv.p_reachable)
                );
                if let Some(y) = inv.year_pedestrian {
                    let _ = write!(h, " Table 21 AEB-Pedestrian reaches it in {y:.1}.");
                }
                if let Some(y) = inv.year_cyclist {
                    let _ = write!(h, " AEB-Cyclist in {y:.1}.");
                }
            }
            None => h.push_str("not reached at 100 % penetration."),
        }
        h.push_str("</p>");
    }
    h.push_str(&svg(&penetration_chart(a)));
    for u in &a.use_cases {
        let uc_cases: Vec<&Case> = cases.iter().filter(|c| c.use_case == u.use_case).collect();
        let uc_tests: Vec<&TestRun> = tests.iter().filter(|t| t.use_case == u.use_case).collect();
        let _ = write!(h, "<h2>{}</h2>", esc(&u.use_case));
        let Some(m) = &u.avoidance else {
            let _ = write!(h, "<p>{}.</p>", esc(&u.status));
            for w in &u.warnings {
                let _ = write!(h, "<p class=\"warn\">warning: {}</p>", esc(w));
            }
            continue;
        };
        h.push_str("<h3>Crash-avoidance model (6.1.1)</h3><table><tr><th>coefficient</th><th>posterior mean</th><th>sd</th><th>95 % interval</th><th>R-hat</th><th>ESS</th></tr>");
        let names: Vec<String> =
            std::iter::once("intercept".to_string()).chain(m.predictors.iter().cloned()).collect();
        for (j, (n, s)) in names.iter().zip(&m.coef).enumerate() {
            let (r, e) = m.convergence.as_ref().map_or((String::from("-"), String::from("-")), |c| {
                (q(c.rhat[j]), format!("{:.0}", c.ess[j]))
            });
            let _ = write!(
                h,
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>[{}, {}]</td><td>{r}</td><td>{e}</td></tr>",
                esc(n),
                q(s.mean),
                q(s.sd),
                q(s.ci[0]),
                q(s.ci[1])
            );
        }
        let _ = write!(h, "</table><p>{} simulated crashes ({} avoided), {} tests ({} avoided); method {}, VIF {}. Coefficients on the raw predictor scale.</p>",
            m.n_sim, m.n_sim_avoided, m.n_tests, m.n_tests_avoided, esc(&m.method), q(m.vif));
        if let Some(c) = &m.convergence {
            let att: Vec<String> = c
                .attempts
                .iter()
                .map(|x| {
                    format!(
                        "target acceptance {}{}: {} divergences of {} draws",
                        x.target_accept,
                        if x.whitened { ", whitened" } else { "" },
                        x.divergences,
                        x.draws
                    )
                })
                .collect();
            let _ = write!(
                h,
                "<p>NUTS: {} of the draws used diverged ({}).</p>",
                pc(c.divergence_rate),
                esc(&att.join("; "))
            );
        }
        if !u.tests_outside_range.is_empty() {
            h.push_str("<p class=\"warn\">Tests outside the simulated crashes' range (the models extrapolate):</p><table><tr><th>test</th><th>field</th><th>value</th><th>simulated range</th></tr>");
            for o in thin(&u.tests_outside_range, 50) {
                let _ = write!(
                    h,
                    "<tr><td>{}</td><td>{}</td><td>{}</td><td>[{}, {}]</td></tr>",
                    esc(&o.origin),
                    esc(&o.field),
                    o.value,
                    o.min,
                    o.max
                );
            }
            h.push_str("</table>");
        }
        if !u.test_settings.is_empty() {
            h.push_str("<table><tr><th>test setting</th><th>runs</th><th>avoided</th><th>P(avoid), simulations only</th><th>P(avoid), posterior with tests</th></tr>");
            for ts in &u.test_settings {
                let v: Vec<String> = ts.values.iter().map(|(k, x)| format!("{k}={x}")).collect();
                let _ = write!(
                    h,
                    "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                    esc(&v.join(", ")),
                    ts.n,
                    ts.avoided,
                    Q::Probability.format(ts.p_avoid_simulations),
                    pct(&ts.p_avoid)
                );
            }
            h.push_str("</table>");
        }
        if let Some(c) = avoidance_chart(u, &uc_cases, &uc_tests) {
            h.push_str(&svg(&c));
        }
        h.push_str("<h3>Collision-speed model (6.1.2)</h3>");
        match &u.speed {
            Some(s) => {
                if let SpeedSource::Pooled { road_user, n_use_case, n_pooled } = &u.speed_source {
                    let _ = write!(h, "<p class=\"warn\">Only {n_use_case} simulated collision(s) in this use case: the regression pooled over the {n_pooled} collisions of all {} use cases is used. Predictions are bounded to [0, initial speed].</p>", esc(road_user));
                }
                let _ = write!(h, "<p>Chosen covariates (lowest AIC of {} subsets with at least 3 residual degrees of freedom): {}; posterior residual sd {} km/h.</p><table><tr><th>subset</th><th>AIC</th></tr>",
                    s.subsets.len(), esc(&if s.covariates.is_empty() { "intercept only".into() } else { s.covariates.join(", ") }), Q::Speed.format(s.sigma.mean));
                let mut subs = s.subsets.clone();
                subs.sort_by(|a, b| a.aic.total_cmp(&b.aic));
                for sf in subs.iter().take(5) {
                    let _ = write!(
                        h,
                        "<tr><td>{}</td><td>{}</td></tr>",
                        esc(&sf.covariates.join(", ")),
                        q(sf.aic)
                    );
                }
                h.push_str("</table>");
                if let Some(c) = speed_chart(u, &uc_cases) {
                    h.push_str(&svg(&c));
                }
            }
            None => {
                let why = match &u.speed_source {
                    SpeedSource::NotEstimable { reason } => format!("Collision-speed model not estimable: {reason}"),
                    SpeedSource::Constant { speed_kph, n, pooled } => format!(
                        "All {n} simulated collisions{} at {speed_kph} km/h: that speed (at most the initial speed) is used, no regression",
                        if *pooled { " of the road user's use cases" } else { "" }
                    ),
                    _ => "No collision-speed model".to_string(),
                };
                let _ = write!(h, "<p>{}.</p>", esc(&why));
            }
        }
        h.push_str("<h3>Benefit (6.1.5)</h3>");
        let _ = write!(
            h,
            "<p>Expected KSI {} &rarr; {} ; killed {} &rarr; {}.</p>",
            q(u.benefit.ksi_base),
            pct_abs(&u.benefit.ksi_new),
            q(u.benefit.killed_base),
            pct_abs(&u.benefit.killed_new)
        );
        h.push_str(&svg(&benefit_chart(u)));
        for w in &u.warnings {
            let _ = write!(h, "<p class=\"warn\">warning: {}</p>", esc(w));
        }
    }
    h.push_str(&info.html());
    h.push_str("</body></html>\n");
    let p = out.join("report.html");
    std::fs::write(&p, h).map_err(|e| write_error(&p, e))
}

fn pct_abs(s: &Summary) -> String {
    format!("{} [{}, {}]", q(s.mean), q(s.ci[0]), q(s.ci[1]))
}

/// A count or model number (expected KSI, coefficients, AIC) with 4 significant digits.
fn q(x: f64) -> String {
    Q::Other.format(x)
}

/// A share in [0, 1] as a percentage with 3 significant digits.
fn pc(x: f64) -> String {
    format!("{} %", Q::Percent.format(100.0 * x))
}
