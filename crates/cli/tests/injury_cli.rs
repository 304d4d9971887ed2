//! Runs the built `crashkit` binary: `injury` commands on good and bad files. Bad input must
//! give exit code 2 and a message naming the file, the line/column and the problem.

use std::path::{Path, PathBuf};
use std::process::Command;

struct Out {
    code: i32,
    stdout: String,
    stderr: String,
}

fn crashkit(args: &[&str]) -> Out {
    let o = Command::new(env!("CARGO_BIN_EXE_crashkit")).args(args).output().expect("run crashkit");
    Out {
        code: o.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&o.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&o.stderr).into_owned(),
    }
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/channels")
}

/// A uniform 10 kHz resultant file of `n` samples.
fn resultant_csv(n: usize, f: impl Fn(f64) -> f64) -> String {
    let mut s = String::from("time_s,a_g\n");
    for i in 0..n {
        let t = i as f64 * 1e-4;
        s.push_str(&format!("{t},{}\n", f(t)));
    }
    s
}

fn expect_input_error(out: &Out, parts: &[&str]) {
    assert_eq!(out.code, 2, "exit code; stderr: {}", out.stderr);
    for p in parts {
        assert!(out.stderr.contains(p), "stderr lacks '{p}': {}", out.stderr);
    }
    assert!(!out.stderr.contains("panicked"), "{}", out.stderr);
}

#[test]
fn hic_bad_files_exit_2_with_file_line_column() {
    let d = tempfile::tempdir().unwrap();
    let dir = d.path();
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        ("missing.csv", "time_s,b_g\n0,1\n0.0001,2\n".into(), vec!["missing acceleration columns", "a_g"]),
        (
            "text.csv",
            "time_s,a_g\n0,1\n0.0001,abc\n".into(),
            vec!["line 3, column 'a_g'", "'abc' is not a number"],
        ),
        (
            "nan.csv",
            "time_s,a_g\n0,1\n0.0001,NaN\n".into(),
            vec!["line 3, column 'a_g'", "not a finite number"],
        ),
        (
            "time.csv",
            "# c\ntime_s,a_g\n0,1\n0.0001,2\n0.0001,3\n".into(),
            vec!["line 5, column 'time_s'", "increasing"],
        ),
        ("empty.csv", String::new(), vec!["empty file"]),
        ("header.csv", "time_s,a_g\n".into(), vec!["no data rows"]),
        ("short.csv", resultant_csv(100, |_| 30.0), vec!["record lasts 9.900 ms", "at least 15.000 ms"]),
        ("ragged.csv", "time_s,a_g\n0,1\n0.0001\n".into(), vec!["line 3", "expected 2"]),
        ("negative.csv", "time_s,a_g\n0,1\n0.0001,-2\n".into(), vec!["line 3, column 'a_g'", "negative"]),
        (
            "uneven.csv",
            "time_s,a_g\n0,1\n0.0001,1\n0.0003,1\n".into(),
            vec!["line 3", "uniform", "--rate-hz"],
        ),
    ];
    for (name, text, parts) in cases {
        let p = write(dir, name, &text);
        let out = crashkit(&["injury", "hic", "--input", p.to_str().unwrap()]);
        let mut parts = parts.clone();
        parts.push(name);
        expect_input_error(&out, &parts);
    }
    let out = crashkit(&["injury", "hic", "--input", dir.join("nope.csv").to_str().unwrap()]);
    expect_input_error(&out, &["nope.csv", "cannot read"]);
}

#[test]
fn bric_and_cfc_bad_files() {
    let d = tempfile::tempdir().unwrap();
    let p = write(d.path(), "w.csv", "time_s,wx_rad_s,wy_rad_s\n0,1,2\n0.0001,1,2\n");
    expect_input_error(
        &crashkit(&["injury", "bric", "--input", p.to_str().unwrap()]),
        &["w.csv", "missing column 'wz_rad_s'"],
    );
    let p = write(d.path(), "slow.csv", "time_s,x\n0,1\n0.01,2\n0.02,3\n");
    let o = d.path().join("o.csv");
    let out = crashkit(&[
        "injury",
        "cfc",
        "--input",
        p.to_str().unwrap(),
        "--class",
        "1000",
        "--output",
        o.to_str().unwrap(),
    ]);
    expect_input_error(&out, &["slow.csv", "too low"]);
    let out = crashkit(&["injury", "ribs", "--strains", "0.01,x", "--age", "50"]);
    expect_input_error(&out, &["--strains", "item 2 'x'"]);
    let out = crashkit(&["injury", "ribs", "--strains", "0.01", "--age", "300"]);
    expect_input_error(&out, &["age"]);
    let out = crashkit(&["injury", "lumbar", "--strain", "0.01", "--age", "50", "--sex", "other"]);
    assert_eq!(out.code, 2, "{}", out.stderr);
    let out = crashkit(&["injury", "vru", "--road-user", "pedestrian", "--speed-kph", "-5"]);
    expect_input_error(&out, &["--speed-kph"]);
}

#[test]
fn evaluate_bad_manifests() {
    let d = tempfile::tempdir().unwrap();
    let out = crashkit(&["injury", "evaluate", d.path().to_str().unwrap()]);
    expect_input_error(&out, &["no channels.toml"]);
    write(d.path(), "channels.toml", "[occupant]\nage_years = 50\nsex = \"male\"\nheight = 2\n");
    let out = crashkit(&["injury", "evaluate", d.path().to_str().unwrap()]);
    expect_input_error(&out, &["channels.toml", "height"]);
    let ribs = "[ribs]\nfile = \"r.csv\"\n";
    write(d.path(), "channels.toml", &format!("[occupant]\nage_years = 500\nsex = \"male\"\n{ribs}"));
    let out = crashkit(&["injury", "evaluate", d.path().to_str().unwrap()]);
    expect_input_error(&out, &["channels.toml", "[occupant] age (years) = 500"]);
    write(d.path(), "channels.toml", "[occupant]\nage_years = 50\nsex = \"robot\"\n");
    let out = crashkit(&["injury", "evaluate", d.path().to_str().unwrap()]);
    expect_input_error(&out, &["channels.toml", "robot"]);
    write(
        d.path(),
        "channels.toml",
        "[occupant]\nage_years = 50\nsex = \"male\"\n[head_acceleration]\nfile = \"h.csv\"\ncfc = \"fast\"\n",
    );
    let out = crashkit(&["injury", "evaluate", d.path().to_str().unwrap()]);
    expect_input_error(&out, &["channels.toml", "[head_acceleration] cfc"]);
    write(
        d.path(),
        "channels.toml",
        "[occupant]\nage_years = 50\nsex = \"male\"\n[ribs]\nfile = \"r.csv\"\n",
    );
    write(d.path(), "r.csv", "L1,L2\n0.01,zz\n");
    let out = crashkit(&["injury", "evaluate", d.path().to_str().unwrap()]);
    expect_input_error(&out, &["r.csv", "line 2, column 'L2'"]);
}

#[test]
fn hic_of_half_sine_and_json_fields() {
    let d = tempfile::tempdir().unwrap();
    let p = write(
        d.path(),
        "hs.csv",
        &resultant_csv(801, |t| 80.0 * (std::f64::consts::PI * t / 0.08).sin().max(0.0)),
    );
    let out = crashkit(&[
        "injury",
        "hic",
        "--input",
        p.to_str().unwrap(),
        "--cfc",
        "none",
        "--window-ms",
        "36",
        "--json",
    ]);
    assert_eq!(out.code, 0, "{}", out.stderr);
    let v: serde_json::Value = serde_json::from_str(out.stdout.trim()).unwrap();
    assert!((v["hic"].as_f64().unwrap() - 1667.46).abs() < 0.01, "{v}");
    for k in ["t1_s", "t2_s", "window_ms", "p_ais3plus", "p_ais2plus", "p_ais4plus", "clip3ms_g", "hic15"] {
        assert!(v[k].is_number(), "{k} in {v}");
    }
    let out = crashkit(&["injury", "vru", "--road-user", "cyclist", "--speed-kph", "40", "--json"]);
    let v: serde_json::Value = serde_json::from_str(out.stdout.trim()).unwrap();
    assert!(v["p_k"].as_f64().unwrap() < v["p_ksi"].as_f64().unwrap());
    let out = crashkit(&["injury", "ribs", "--strains", "0.01,0.02,0.03", "--age", "50", "--json"]);
    let v: serde_json::Value = serde_json::from_str(out.stdout.trim()).unwrap();
    assert_eq!(v["nfr_pmf"].as_array().unwrap().len(), 4);
    assert!(v["p_rib"].is_array() && v["nfr2plus"].is_number() && v["nfr3plus"].is_number());
    let out = crashkit(&["injury", "lumbar", "--strain", "0.02", "--age", "50", "--sex", "female", "--json"]);
    let v: serde_json::Value = serde_json::from_str(out.stdout.trim()).unwrap();
    assert!(v["p_fracture"].as_f64().unwrap() > 0.0);
}

#[test]
fn absurd_resampling_rate_exits_2() {
    // 1e300 Hz overflowed the sample count (exit 101), 1e13 Hz aborted on allocation (134)
    let d = tempfile::tempdir().unwrap();
    let p = write(d.path(), "short.csv", "time_s,a\n0,1\n0.001,2\n0.002,3\n");
    let o = d.path().join("o.csv");
    for rate in ["1e300", "1e13"] {
        let out = crashkit(&[
            "injury",
            "cfc",
            "--input",
            p.to_str().unwrap(),
            "--class",
            "60",
            "--output",
            o.to_str().unwrap(),
            "--rate-hz",
            rate,
        ]);
        expect_input_error(&out, &["short.csv", "resampling rate"]);
    }
}

#[test]
fn hic_resamples_non_uniform_time_with_rate() {
    let d = tempfile::tempdir().unwrap();
    let mut s = String::from("time_s,a_g\n");
    for i in 0..=800 {
        let t = i as f64 * 1e-4 + if i % 2 == 1 && i < 800 { 3e-5 } else { 0.0 };
        s.push_str(&format!("{t},{}\n", 80.0 * (std::f64::consts::PI * t / 0.08).sin().max(0.0)));
    }
    let p = write(d.path(), "jitter.csv", &s);
    let path = p.to_str().unwrap();
    let out = crashkit(&["injury", "hic", "--input", path, "--cfc", "none", "--window-ms", "36", "--json"]);
    expect_input_error(&out, &["jitter.csv", "uniform", "--rate-hz"]);
    let out = crashkit(&[
        "injury",
        "hic",
        "--input",
        path,
        "--cfc",
        "none",
        "--window-ms",
        "36",
        "--rate-hz",
        "10000",
        "--json",
    ]);
    assert_eq!(out.code, 0, "{}", out.stderr);
    let v: serde_json::Value = serde_json::from_str(out.stdout.trim()).unwrap();
    assert!((v["hic"].as_f64().unwrap() - 1667.46).abs() < 0.002 * 1667.46, "{v}");
}

#[test]
fn cfc_command_keeps_columns() {
    let d = tempfile::tempdir().unwrap();
    let mut s = String::from("time_s,a,b\n");
    for i in 0..500 {
        s.push_str(&format!("{},{},{}\n", i as f64 * 1e-4, (i % 7) as f64, 2.0));
    }
    let p = write(d.path(), "in.csv", &s);
    let o = d.path().join("out.csv");
    let out = crashkit(&[
        "injury",
        "cfc",
        "--input",
        p.to_str().unwrap(),
        "--class",
        "180",
        "--output",
        o.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(out.code, 0, "{}", out.stderr);
    let text = std::fs::read_to_string(&o).unwrap();
    assert!(text.starts_with("time_s,a,b\n"));
    assert_eq!(text.lines().count(), 501);
    let last: Vec<f64> = text.lines().nth(250).unwrap().split(',').map(|c| c.parse().unwrap()).collect();
    assert!((last[2] - 2.0).abs() < 1e-9 && (last[1] - 3.0).abs() < 0.5, "{last:?}");
}

#[test]
fn evaluate_example_channel_set() {
    let ex = examples();
    let out = crashkit(&["injury", "evaluate", ex.to_str().unwrap()]);
    assert_eq!(out.code, 0, "{}", out.stderr);
    assert!(out.stdout.contains("HIC15") && out.stdout.contains("combined"), "{}", out.stdout);
    let out = crashkit(&["injury", "evaluate", ex.to_str().unwrap(), "--json"]);
    assert_eq!(out.code, 0, "{}", out.stderr);
    let v: serde_json::Value = serde_json::from_str(out.stdout.trim()).unwrap();
    let c = v["combined_ais3plus"].as_f64().unwrap();
    assert!(c > 0.0 && c < 1.0, "{v}");
    assert_eq!(v["ais3plus"].as_array().unwrap().len(), 4);
    let hic = v["head_acceleration"]["hic15"].as_f64().unwrap();
    assert!(hic > 100.0 && hic < 1000.0, "{hic}");
    let d = tempfile::tempdir().unwrap();
    let out = crashkit(&["injury", "evaluate", ex.to_str().unwrap(), "--out", d.path().to_str().unwrap()]);
    assert_eq!(out.code, 0, "{}", out.stderr);
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.path().join("injury.json")).unwrap()).unwrap();
    assert_eq!(j["combined_ais3plus"].as_f64().unwrap(), c);
    let png = std::fs::read(d.path().join("head_resultant.png")).unwrap();
    assert_eq!(&png[..4], b"\x89PNG");
}

#[test]
fn age_years_is_the_age_option_and_age_its_old_alias() {
    for sub in
        [&["ribs", "--strains", "0.01,0.02,0.03"][..], &["lumbar", "--strain", "0.02", "--sex", "male"][..]]
    {
        let run = |flag: &str| {
            let mut args = vec!["injury"];
            args.extend_from_slice(sub);
            args.extend([flag, "60", "--json"]);
            let out = crashkit(&args);
            assert_eq!(out.code, 0, "{args:?}: {}", out.stderr);
            serde_json::from_str::<serde_json::Value>(out.stdout.trim()).unwrap()
        };
        let (new, old) = (run("--age-years"), run("--age"));
        assert_eq!(new, old, "{sub:?}");
        assert_eq!(new["age"], 60.0, "the JSON key stays `age`");
    }
    let help = crashkit(&["injury", "ribs", "--help"]);
    assert!(
        help.stdout.contains("--age-years <YEARS>") && help.stdout.contains("alias: --age"),
        "{}",
        help.stdout
    );
}
