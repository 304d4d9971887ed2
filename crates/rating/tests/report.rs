//! The validation report on synthetic model curves (the test references themselves, then
//! scaled and delayed copies): ratings, peak checks, the JSON shape and the written files.

use rating::report::{
    evaluate, synthetic_models, write_report, ModelCurve, NotRun, Picture, ReportError, ReportMeta,
};
use rating::validation::{default_root, load_all};
use rating::Params;

fn meta() -> ReportMeta {
    ReportMeta {
        title: "synthetic".into(),
        occupant: "M50".into(),
        model_version: "test".into(),
        parameter_hash: "0123abcd".into(),
        ..ReportMeta::default()
    }
}

#[test]
fn the_test_reference_as_model_rates_one_everywhere() {
    let cases = load_all(&default_root()).unwrap();
    let models: Vec<ModelCurve> = cases.iter().flat_map(|c| synthetic_models(c, 1.0, 0.0)).collect();
    let n_channels: usize = cases.iter().map(|c| c.channels.len()).sum();
    assert_eq!(models.len(), n_channels);
    let ev = evaluate(&cases, &models, &meta(), &Params::default()).unwrap();
    for r in &ev.summary.cases {
        assert!(r.error.is_none(), "{}/{}: {:?}", r.case, r.channel, r.error);
        assert!((r.iso18571.unwrap() - 1.0).abs() < 1e-12, "{}/{}: {:?}", r.case, r.channel, r.iso18571);
        assert_eq!(r.inside_corridor, Some(true));
        assert_eq!(r.peak_model, r.peak_test);
    }
    assert!((ev.summary.mean_iso18571 - 1.0).abs() < 1e-12);
}

#[test]
fn scaled_and_delayed_models_rate_lower_and_the_files_are_written() {
    let cases = load_all(&default_root()).unwrap();
    let mut models: Vec<ModelCurve> = cases.iter().flat_map(|c| synthetic_models(c, 1.25, 0.0)).collect();
    let dropped = models.remove(0); // one channel without a model curve
    let d = tempfile::tempdir().unwrap();
    let mut m = meta();
    m.kinematics = Some(Picture::Png { caption: "side view".into(), png: vec![0x89, b'P', b'N', b'G'] });
    let s = write_report(d.path(), &cases, &models, &m, &Params::default()).unwrap();

    let first = &s.cases[0];
    assert_eq!(
        (first.case.as_str(), first.channel.as_str()),
        (dropped.case.as_str(), dropped.channel.as_str())
    );
    assert!(first.iso18571.is_none() && first.error.as_deref() == Some("no model curve for this channel"));
    for r in &s.cases[1..] {
        let v = r.iso18571.unwrap_or_else(|| panic!("{}/{}: {:?}", r.case, r.channel, r.error));
        assert!(v > 0.3 && v < 0.99, "{}/{}: {v}", r.case, r.channel);
        // 25 % above the test: outside the 15 % band; inside only where the corridor is wide
        assert_eq!(r.peak_within_15pct, Some(false), "{}/{}", r.case, r.channel);
        let (pm, pt) = (r.peak_model.unwrap(), r.peak_test.unwrap());
        assert!((pm - 1.25 * pt).abs() <= 1e-9 * pt.abs().max(1.0), "{}/{}: {pm} vs {pt}", r.case, r.channel);
        if let Some([lo, hi]) = r.peak_corridor {
            assert_eq!(r.inside_corridor, Some(pm >= lo && pm <= hi));
        }
    }
    let means = |name: &str| s.case_means.iter().find(|c| c.case == name).unwrap().clone();
    assert_eq!((means("shaw2009").primary_channels, means("shaw2009").rated), (8, 8));
    let lumbar = means(&dropped.case);
    assert_eq!((lumbar.primary_channels, lumbar.rated), (8, 7));
    let rated: Vec<f64> =
        s.cases.iter().filter(|r| r.case == dropped.case).filter_map(|r| r.iso18571).collect();
    assert!(
        (lumbar.mean_iso18571 - rated.iter().sum::<f64>() / 8.0).abs() < 1e-12,
        "the unrated channel counts 0"
    );

    // the JSON has the shape
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.path().join("validation.json")).unwrap()).unwrap();
    assert!(json["mean_iso18571"].is_number());
    let row = &json["cases"][1];
    for k in [
        "case",
        "channel",
        "iso18571",
        "corridor",
        "phase",
        "magnitude",
        "slope",
        "peak_model",
        "peak_test",
        "inside_corridor",
    ] {
        assert!(!row[k].is_null(), "key {k}");
    }
    // a CSV per channel, the report with one chart per channel
    let csv = std::fs::read_to_string(d.path().join("curves/kent2004/hub.csv")).unwrap();
    assert!(csv.contains("x_m,model_N,test_N,test_lower_N,test_upper_N"));
    let html = std::fs::read_to_string(d.path().join("report.html")).unwrap();
    assert_eq!(html.matches("<svg").count(), s.cases.len());
    assert!(
        html.contains("parameter hash <code>0123abcd</code>")
            && html.contains("data:image/png;base64,iVBORw")
    );
    assert!(html.contains(">chest compression [mm]<") || html.contains("chest compression [mm]"));
    assert!(!html.contains("src=\"http") && !html.contains("href=\"http"), "self-contained");
}

#[test]
fn a_delayed_model_loses_phase_score() {
    let cases = load_all(&default_root()).unwrap();
    let models: Vec<ModelCurve> = cases.iter().flat_map(|c| synthetic_models(c, 1.0, 0.03)).collect();
    let ev = evaluate(&cases, &models, &meta(), &Params::default()).unwrap();
    for r in &ev.summary.cases {
        let p = r.phase.unwrap();
        // a 3 % delay of a 20 % allowance: E_P about 0.85 (the best-correlating shift may differ a little)
        assert!(p < 0.95 && p > 0.7, "{}/{}: phase {p}, shift {:?}", r.case, r.channel, r.shift);
        assert!(r.shift.unwrap() > 0.0, "{}/{}: the model lags", r.case, r.channel);
    }
}

#[test]
fn a_curve_for_an_unknown_channel_is_refused() {
    let cases = load_all(&default_root()).unwrap();
    let bad =
        ModelCurve { case: "kent2004".into(), channel: "lap".into(), x: vec![0.0, 1.0], y: vec![0.0, 1.0] };
    let e = evaluate(&cases, &[bad], &meta(), &Params::default()).unwrap_err();
    assert!(matches!(e, ReportError::UnknownChannel { .. }), "{e}");
}

#[test]
fn channels_not_run_carry_their_reason() {
    let cases = load_all(&default_root()).unwrap();
    let models: Vec<ModelCurve> = cases
        .iter()
        .filter(|c| c.info.name == "kent2004")
        .flat_map(|c| synthetic_models(c, 1.0, 0.0))
        .collect();
    let mut m = meta();
    m.not_run = vec![
        NotRun { case: "kindig2009".into(), channel: None, reason: "no rib fixture".into() },
        NotRun { case: "shaw2009".into(), channel: Some("lap_belt".into()), reason: "no lap gauge".into() },
        NotRun { case: "shaw2009".into(), channel: None, reason: "no sled".into() },
    ];
    let ev = evaluate(&cases, &models, &m, &Params::default()).unwrap();
    let err = |case: &str, ch: &str| {
        ev.summary.cases.iter().find(|r| r.case == case && r.channel == ch).unwrap().error.clone()
    };
    assert_eq!(err("kent2004", "hub"), None);
    assert_eq!(err("kindig2009", "rib5").as_deref(), Some("not run: no rib fixture"));
    assert_eq!(err("shaw2009", "lap_belt").as_deref(), Some("not run: no lap gauge"), "channel first");
    assert_eq!(err("shaw2009", "head_x").as_deref(), Some("not run: no sled"));
    assert_eq!(err("demetropoulos1998", "flexion").as_deref(), Some("no model curve for this channel"));
    assert_eq!(ev.summary.not_run.len(), 3);
}

#[test]
fn the_report_carries_the_metadata_block_it_is_given() {
    let cases = load_all(&default_root()).unwrap();
    let models: Vec<ModelCurve> = cases.iter().flat_map(|c| synthetic_models(c, 1.0, 0.0)).collect();
    let (d0, d1) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    write_report(d0.path(), &cases, &models, &meta(), &Params::default()).unwrap();
    let without = std::fs::read_to_string(d0.path().join("report.html")).unwrap();
    assert!(!without.contains("<h2>Metadata</h2>"), "no block without run information");
    let mut m = meta();
    m.run = Some(
        plot::RunInfo {
            version: "9.9.9".into(),
            git_hash: Some("feedc0ffee12".into()),
            date_utc: "2026-12-18T12:00:00Z".into(),
            command_line: "crashkit validate --out x".into(),
            inputs: Vec::new(),
        }
        .input("validation data", "data/validation"),
    );
    write_report(d1.path(), &cases, &models, &m, &Params::default()).unwrap();
    let html = std::fs::read_to_string(d1.path().join("report.html")).unwrap();
    let block = &html[html.find("<h2>Metadata</h2>").expect("metadata block")..];
    for part in
        ["data/validation", "9.9.9", "feedc0ffee12", "2026-12-18T12:00:00Z", "crashkit validate --out x"]
    {
        assert!(block.contains(part), "{part} missing from {block}");
    }
}
