//! `crashkit vru assess` and `crashkit vru weights` end to end on the shipped example data.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_crashkit")).args(args).output().expect("run crashkit")
}

fn json(o: &Output) -> Value {
    assert!(o.status.success(), "stderr: {}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).expect("one JSON object on stdout")
}

fn ex(p: &str) -> String {
    root().join("examples/assessment").join(p).display().to_string()
}

const QUICK: [&str; 6] = ["--chains", "2", "--warmup", "200", "--draws", "200"];

#[test]
fn assess_example_with_tests_writes_json_csv_and_html() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let mut args = vec![
        "vru",
        "assess",
        &ex("results")[..],
        "--tests",
        &ex("tests.csv")[..],
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]
    .into_iter()
    .map(String::from)
    .collect::<Vec<_>>();
    args.extend(QUICK.iter().map(|s| s.to_string()));
    let a: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
    let v = json(&run(&a));
    let ucs = v["use_cases"].as_array().unwrap();
    assert_eq!(ucs.len(), 3);
    for u in ucs {
        let p = u["p_avoid_mean"].as_f64().unwrap();
        let ci = u["p_avoid_ci"].as_array().unwrap();
        assert!(ci[0].as_f64().unwrap() <= p && p <= ci[1].as_f64().unwrap());
        let r = u["ksi_reduction"].as_f64().unwrap();
        assert!(r.is_finite() && r <= 1.0);
        assert!(u["ksi_reduction_ci"].as_array().unwrap().len() == 2 && u["kill_reduction"].is_number());
    }
    let with_tests: Vec<&Value> = ucs.iter().filter(|u| u["n_tests"].as_u64() == Some(20)).collect();
    assert_eq!(with_tests.len(), 2);
    assert!(with_tests.iter().all(|u| u["method"] == "nuts" && u["rhat_max"].as_f64().unwrap() < 1.1));
    assert!(v["total"]["ksi_reduction"].is_number());
    let pen = v["penetration"].as_array().unwrap();
    let mps: Vec<f64> = pen.iter().map(|p| p["mp"].as_f64().unwrap()).collect();
    assert_eq!(mps, vec![0.096, 0.275, 1.0]);
    let total = v["total"]["ksi_reduction"].as_f64().unwrap();
    assert!((pen[0]["ksi_reduction"].as_f64().unwrap() - 0.096 * total).abs() < 1e-9);
    for f in ["assessment.json", "use_cases.csv", "f_new.csv", "report.html"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.matches("<svg").count() >= 10, "inline SVG plots");
    // Self-contained: no scripts, links or external resources (only the SVG namespace URI).
    assert!(!html.contains("<script") && !html.contains("<link") && !html.contains("src="));
    assert!(!html.replace("http://www.w3.org/2000/svg", "").contains("http"));
    let meta = &html[html.find("<h2>Metadata</h2>").expect("metadata block")..];
    for k in ["simulation results", "physical tests", "crashkit version", env!("CARGO_PKG_VERSION"), "seed"] {
        assert!(meta.contains(k), "metadata block lacks '{k}'");
    }
    let csv = std::fs::read_to_string(out.join("use_cases.csv")).unwrap();
    assert_eq!(csv.lines().count(), 5);
    // Table output too.
    let mut t = a.clone();
    t.retain(|s| *s != "--json");
    let o = run(&t);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stdout).contains("market penetration"));
}

#[test]
fn weights_roundtrip_into_assess() {
    let dir = tempfile::tempdir().unwrap();
    // Regional counts over the cases' own location x light columns.
    let regional = dir.path().join("regional.csv");
    std::fs::write(&regional, "location,light,count\nurban,daylight,5000\nurban,darkness,2000\nrural,daylight,900\nrural,darkness,600\n").unwrap();
    let w = dir.path().join("w.csv");
    let cases = ex("results/cases.csv");
    let v = json(&run(&[
        "vru",
        "weights",
        "--indepth",
        &cases,
        "--regional",
        regional.to_str().unwrap(),
        "--vars",
        "location,light",
        "--out",
        w.to_str().unwrap(),
        "--json",
    ]));
    assert!((v["weighted_total"].as_f64().unwrap() - 8500.0).abs() < 1e-6);
    assert_eq!(v["empty_cells"].as_array().unwrap().len(), 0);
    let out = dir.path().join("o");
    let results = ex("results");
    let mut args = vec![
        "vru",
        "assess",
        &results[..],
        "--weights",
        w.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--json",
        "--method",
        "laplace",
    ];
    args.extend(QUICK);
    let a = json(&run(&args));
    let n: f64 = a["use_cases"].as_array().unwrap().iter().map(|u| u["ksi_base"].as_f64().unwrap()).sum();
    assert!(n > 0.0);
    // Weighted crashes total 8500 over 1200 cases: expected KSI scales up accordingly.
    let mut plain =
        vec!["vru", "assess", &results[..], "--out", out.to_str().unwrap(), "--json", "--method", "laplace"];
    plain.extend(QUICK);
    let b = json(&run(&plain));
    assert!(a["total"]["ksi_base"].as_f64().unwrap() > 5.0 * b["total"]["ksi_base"].as_f64().unwrap());
}

#[test]
fn weights_sensitivity_with_published_factors_and_regional() {
    let t17 = root().join("data/assessment/table17_factors.csv").display().to_string();
    let t19 = root().join("data/assessment/table19_factors.csv").display().to_string();
    let v = json(&run(&[
        "vru",
        "weights",
        "--indepth",
        &ex("weighting/indepth.csv"),
        "--regional",
        &ex("weighting/regional.csv"),
        "--vars",
        "location,severity",
        "--set",
        "location,light,severity",
        "--factors",
        &t17,
        "--factors",
        &t19,
        "--json",
    ]));
    let s = v["sensitivity"].as_array().unwrap();
    assert_eq!(s.len(), 4);
    for block in s {
        let rows = block["rows"].as_array().unwrap();
        assert_eq!(rows.len(), 7);
        let pct: f64 = rows.iter().map(|r| r["pct_original"].as_f64().unwrap()).sum();
        assert!((pct - 100.0).abs() < 1e-9);
        let red = block["total_reduction_pct"].as_f64().unwrap();
        assert!(red > 0.0 && red < 100.0);
    }
    // Hypercube weights reproduce the regional table.
    assert!((v["weighted_total"].as_f64().unwrap() - v["total_regional"].as_f64().unwrap()).abs() < 1e-6);
    let o = run(&["vru", "weights", "--indepth", &ex("weighting/indepth.csv"), "--factors", &t17]);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stdout).contains("4-Crossing pedestrians"));
}

#[test]
fn bad_input_exits_2_with_clear_messages() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let o = run(&["vru", "assess", dir.path().to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("cases.csv"));
    // Tests of a use case without simulations.
    let tests = dir.path().join("t.csv");
    std::fs::write(&tests, "use_case,v_vut_kph,v_vru_kph,p_vut_lat,p_vru_lat,collision,collision_speed_kph\nP-XX,50,6,0,4,1,20\n").unwrap();
    let o = run(&[
        "vru",
        "assess",
        &ex("results"),
        "--tests",
        tests.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("P-XX") && e.contains("line 2") && e.contains("no simulated cases"), "{e}");
    // A bad number in cases.csv names file, line and column.
    let res = dir.path().join("r");
    std::fs::create_dir_all(&res).unwrap();
    let text = std::fs::read_to_string(ex("results/cases.csv")).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    lines[3] = lines[3].replacen(",1,1,", ",1,x,", 1);
    std::fs::write(res.join("cases.csv"), lines.join("\n")).unwrap();
    let o = run(&["vru", "assess", res.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("line 4") && e.contains("baseline_collision"), "{e}");
    // Empty weighting cell with --empty error.
    let ind = dir.path().join("i.csv");
    let reg = dir.path().join("g.csv");
    std::fs::write(&ind, "location,severity\nurban,fatal\nurban,slight\n").unwrap();
    std::fs::write(&reg, "location,severity,count\nurban,fatal,10\nurban,slight,50\nrural,fatal,7\n")
        .unwrap();
    let o = run(&[
        "vru",
        "weights",
        "--indepth",
        ind.to_str().unwrap(),
        "--regional",
        reg.to_str().unwrap(),
        "--vars",
        "location,severity",
        "--empty",
        "error",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("rural/fatal"));
    // Collapse reports the empty cell and still reproduces the total.
    let v = json(&run(&[
        "vru",
        "weights",
        "--indepth",
        ind.to_str().unwrap(),
        "--regional",
        reg.to_str().unwrap(),
        "--vars",
        "location,severity",
        "--json",
    ]));
    assert_eq!(v["empty_cells"].as_array().unwrap().len(), 1);
    assert!((v["weighted_total"].as_f64().unwrap() - 67.0).abs() < 1e-9);
    assert!(v["warnings"].as_array().unwrap().iter().any(|w| w.as_str().unwrap().contains("rural/fatal")));
}

/// Demo 4 on its defaults, simulated then assessed (issue 19: it used to exit 2 on a use
/// case without baseline crashes): every use case is reported, collision speeds stay
/// within the simulated initial speeds, the JSON and report state the simulation's
/// assumptions, and NUTS divergences stay under the 1 % limit (else exit 3).
#[test]
fn demo4_simulate_then_assess_end_to_end() {
    let dir = tempfile::tempdir().unwrap();
    let sim = dir.path().join("d4");
    let o = run(&["vru", "simulate", "--demo", "4", "--out", sim.to_str().unwrap(), "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = dir.path().join("a");
    let mut args = vec!["vru", "assess", sim.to_str().unwrap(), "--out", out.to_str().unwrap(), "--json"];
    args.extend(QUICK);
    let v = json(&run(&args));
    let ucs = v["use_cases"].as_array().unwrap();
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(sim.join("summary.json")).unwrap()).unwrap();
    assert_eq!(ucs.len(), summary["per_use_case"].as_object().unwrap().len());
    for u in ucs {
        let name = u["use_case"].as_str().unwrap();
        if u["n_crashes"] == 0 {
            assert!(u["status"].as_str().unwrap().contains("0 crashes to reduce"), "{u}");
            continue;
        }
        let (lo, hi) =
            (u["ksi_reduction_ci"][0].as_f64().unwrap(), u["ksi_reduction_ci"][1].as_f64().unwrap());
        assert!((-1e-9..=1.0 + 1e-9).contains(&lo) && hi <= 1.0 + 1e-9 && lo <= hi, "{name}: {u}");
        if let Some(r) = u["divergence_rate"].as_f64() {
            assert!(r <= 0.01, "{name}: {r}");
        }
    }
    // f(v) axes bounded by the initial speeds (no 160,000 km/h axis)
    let top = summary["config"]["use_cases"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|g| {
            let v = &g["v_vut_kph"];
            v.as_array().cloned().unwrap_or_else(|| vec![v["max"].clone()])
        })
        .filter_map(|x| x.as_f64())
        .fold(0.0, f64::max);
    let fnew = std::fs::read_to_string(out.join("f_new.csv")).unwrap();
    let vmax =
        fnew.lines().skip(1).filter_map(|l| l.split(',').nth(1)?.parse::<f64>().ok()).fold(0.0, f64::max);
    assert!(top > 0.0 && vmax <= top.ceil() + 1.0, "f_new up to {vmax} km/h, initial speeds up to {top}");
    // what produced the simulations, in the JSON and the report
    let c = &v["simulation"]["conditions"];
    for k in ["perception", "weather", "light", "connected", "road"] {
        assert!(!c[k].is_null(), "simulation.conditions.{k} missing: {c}");
    }
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    for k in ["perception model", "latency", "weather", "VRU connected", "Paired"] {
        assert!(html.contains(k), "report.html lacks '{k}'");
    }
    assert!(html.len() < 5_000_000, "report.html is {} bytes", html.len());
}
