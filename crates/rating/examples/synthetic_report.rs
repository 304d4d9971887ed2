//! Writes a validation report for synthetic "model" curves made from the shipped test data
//! (the test reference scaled and delayed), to look at the report before a body model exists:
//!
//!     cargo run -p rating --example synthetic_report -- out/synthetic_report [scale] [delay]
//!
//! `scale` (default 1.1) multiplies the test reference, `delay` (default 0.02) delays it by
//! that fraction of each channel's interval of evaluation. The numbers are no model results.
//! It also prints the time to rate all channels and to write the report (a benchmark when
//! built with `--release`).

use rating::report::{synthetic_models, write_report, ReportMeta};
use rating::validation::{default_root, load_all};
use rating::Params;
use std::path::PathBuf;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let out = PathBuf::from(args.first().map_or("out/synthetic_report", String::as_str));
    let num = |i: usize, d: f64| {
        args.get(i).map_or(Ok(d), |s| s.parse::<f64>()).unwrap_or_else(|e| {
            eprintln!("error: argument {}: {e}", i + 1);
            std::process::exit(2)
        })
    };
    let (scale, delay) = (num(1, 1.1), num(2, 0.02));
    let cases = load_all(&default_root()).unwrap_or_else(|e| {
        eprintln!("error: {e}");
        std::process::exit(2)
    });
    let models: Vec<_> = cases.iter().flat_map(|c| synthetic_models(c, scale, delay)).collect();
    let meta = ReportMeta {
        title: format!("Synthetic validation report (test reference x {scale}, delayed {:.0} %)", 100.0 * delay),
        occupant: "none (synthetic curves)".into(),
        model_version: "synthetic".into(),
        parameter_hash: "-".into(),
        notes: vec!["The 'model' curves are scaled and delayed copies of the test references: a check of the report, not a validation.".into()],
        kinematics: None,
        not_run: vec![],
        run: None,
    };
    let t0 = std::time::Instant::now();
    let ev = rating::report::evaluate(&cases, &models, &meta, &Params::default());
    let rated = t0.elapsed();
    drop(ev);
    let t1 = std::time::Instant::now();
    match write_report(&out, &cases, &models, &meta, &Params::default()) {
        Ok(s) => {
            println!(
                "{} channels rated in {:.1} ms; report (rating, charts, files) written in {:.1} ms",
                s.cases.len(),
                1e3 * rated.as_secs_f64(),
                1e3 * t1.elapsed().as_secs_f64()
            );
            println!("mean ISO/TS 18571 rating {:.3} over the primary channels", s.mean_iso18571);
            for m in &s.case_means {
                println!("  {:20} {:.3} ({} primary channels)", m.case, m.mean_iso18571, m.primary_channels);
            }
            println!("written: {}/{{validation.json,report.html,curves/}}", out.display());
        }
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1)
        }
    }
}
