//! `crashkit validate`: the cheap Kent 2004 case end to end (the hub run on the body model,
//! rated against the 15 subjects; the belt loadings listed as not run), and bad input.

use serde_json::Value;
use std::path::Path;
use std::process::Command;

fn crashkit(args: &[&str]) -> (i32, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_crashkit")).args(args).output().expect("run crashkit");
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn data() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/validation").display().to_string()
}

#[test]
fn kent_hub_runs_and_is_rated_the_belts_are_listed_as_not_run() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("v");
    let out_s = out.display().to_string();
    let (code, stdout, stderr) =
        crashkit(&["validate", "--case", "kent2004", "--data", &data(), "--out", &out_s, "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let j: Value = serde_json::from_str(&stdout).unwrap();
    let rows = j["cases"].as_array().unwrap();
    assert_eq!(rows.len(), 3, "hub, diagonal belt, crossed belts");
    let hub = rows.iter().find(|r| r["channel"] == "hub").unwrap();
    let iso = hub["iso18571"].as_f64().unwrap_or_else(|| panic!("hub not rated: {}", hub["error"]));
    assert!((0.0..=1.0).contains(&iso), "{iso}");
    for k in ["corridor", "phase", "magnitude", "slope", "peak_model", "peak_test", "inside_corridor"] {
        assert!(!hub[k].is_null(), "key {k}");
    }
    // a hub pushing 1.25 x the test's compression into a held spine: hundreds of N at least
    let peak = hub["peak_model"].as_f64().unwrap();
    assert!(peak > 100.0 && peak < 20_000.0, "peak hub force {peak} N");
    for ch in ["diagonal_belt", "x_belt"] {
        let r = rows.iter().find(|r| r["channel"] == ch).unwrap();
        assert!(r["iso18571"].is_null());
        let e = r["error"].as_str().unwrap();
        assert!(e.starts_with("not run: ") && e.contains("belt"), "{ch}: {e}");
    }
    assert_eq!(j["not_run"].as_array().unwrap().len(), 2);
    // the written files
    let v: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("validation.json")).unwrap()).unwrap();
    assert_eq!(v["cases"], j["cases"]);
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("not run: hbm has no table-top belt set-up"));
    let meta = &html[html.find("<h2>Metadata</h2>").expect("metadata block")..];
    for k in ["validation data", "kent2004", "crashkit version", env!("CARGO_PKG_VERSION"), "validate --case"]
    {
        assert!(meta.contains(k), "metadata block lacks '{k}'");
    }
    let csv = std::fs::read_to_string(out.join("curves/kent2004/hub.csv")).unwrap();
    assert!(csv.contains("x_m,model_N,test_N"));
}

#[test]
fn an_unknown_case_exits_2_naming_it() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("v").display().to_string();
    let (code, _, stderr) = crashkit(&["validate", "--case", "kent2005", "--data", &data(), "--out", &out]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("kent2005") && stderr.contains("kent2004"), "{stderr}");
}

#[test]
fn an_unknown_occupant_exits_2() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("v").display().to_string();
    let (code, _, stderr) = crashkit(&["validate", "--occupant", "M95", "--data", &data(), "--out", &out]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("M95"), "{stderr}");
}
