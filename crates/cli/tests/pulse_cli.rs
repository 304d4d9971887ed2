//! Integration tests of `crashkit pulse ...` through the real binary.

use std::path::Path;
use std::process::{Command, Output};

fn crashkit(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_crashkit")).args(args).output().expect("run crashkit")
}

fn ok(args: &[&str]) -> String {
    let o = crashkit(args);
    assert!(o.status.success(), "{args:?} failed: {}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout).unwrap()
}

fn fails_with_input_error(args: &[&str], needle: &str) {
    let o = crashkit(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: expected exit 2, got {:?}: {err}", o.status.code());
    assert!(err.contains(needle), "{args:?}: message '{err}' lacks '{needle}'");
    assert!(!err.contains("panicked"), "{err}");
}

fn info(path: &Path) -> serde_json::Value {
    serde_json::from_str(&ok(&["pulse", "info", path.to_str().unwrap(), "--json"])).unwrap()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn demo1_one_liner_writes_one_pulse_per_delta_v_with_exact_delta_v() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("demo1");
    let j: serde_json::Value = serde_json::from_str(&ok(&[
        "pulse",
        "generate",
        "--delta-v-kph",
        "25,40,56,75",
        "--out",
        s(&out),
        "--json",
    ]))
    .unwrap();
    assert_eq!(j["pulses"].as_array().unwrap().len(), 4);
    for v in [25.0, 40.0, 56.0, 75.0] {
        let m = info(&out.join(format!("dv{v}kph.csv")));
        assert!((m["delta_v_kph"].as_f64().unwrap() - v).abs() < 1e-9 * 3.6, "{m}");
        for key in ["peak_g", "t_peak_s", "duration_s", "olc_g", "max_crush_m", "mean_decel_g"] {
            assert!(m[key].as_f64().unwrap() > 0.0, "{key}");
        }
    }
    assert!(out.join("pulses.json").exists());
    // higher severity: higher peak and OLC
    let a = info(&out.join("dv25kph.csv"));
    let b = info(&out.join("dv75kph.csv"));
    assert!(b["peak_g"].as_f64() > a["peak_g"].as_f64() && b["olc_g"].as_f64() > a["olc_g"].as_f64());
}

#[test]
fn same_seed_gives_same_files_and_explicit_scores_work() {
    let dir = tempfile::tempdir().unwrap();
    let run = |name: &str, seed: &str| {
        let out = dir.path().join(name);
        ok(&["pulse", "generate", "--delta-v-kph", "40", "--samples", "5", "--seed", seed, "--out", s(&out)]);
        (0..5).map(|i| std::fs::read(out.join(format!("dv40kph_s00{i}.csv"))).unwrap()).collect::<Vec<_>>()
    };
    let (a, b, c) = (run("a", "9"), run("b", "9"), run("c", "10"));
    assert_eq!(a, b);
    assert_ne!(a, c);
    let f = dir.path().join("x.csv");
    ok(&[
        "pulse",
        "generate",
        "--delta-v-kph",
        "50",
        "--scores",
        "-1,0.5,0",
        "--duration-ms",
        "100",
        "--out",
        s(&f),
    ]);
    let m = info(&f);
    assert!((m["duration_s"].as_f64().unwrap() - 0.1).abs() < 1e-9);
    assert!((m["delta_v_kph"].as_f64().unwrap() - 50.0).abs() < 1e-8);
}

#[test]
fn iso_mme_written_by_generate_reads_back_like_the_csv() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("p.csv");
    let mme = dir.path().join("T56").join("T56.mme");
    ok(&["pulse", "generate", "--delta-v-kph", "56", "--out", s(&csv)]);
    ok(&["pulse", "generate", "--delta-v-kph", "56", "--out", s(&mme)]);
    let (a, b) = (info(&csv), info(&mme));
    assert_eq!(b["channel"], "10VEHCCG0000ACX0");
    for key in ["delta_v_kph", "peak_g", "olc_g", "max_crush_m", "duration_s"] {
        let (x, y) = (a[key].as_f64().unwrap(), b[key].as_f64().unwrap());
        assert!((x - y).abs() <= 1e-12 * x.abs(), "{key}: {x} vs {y}");
    }
    // the folder works too
    assert_eq!(info(&dir.path().join("T56"))["delta_v_kph"], b["delta_v_kph"]);
}

#[test]
fn constant_deceleration_olc_matches_closed_form() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("c.csv");
    // 20 g for 150 ms at 1 kHz: OLC = a0 t2 / (t2 - t1), t1 = sqrt(2 0.065 / a0), t2 = 0.6 / (a0 t1)
    let mut text = String::from("time_s,accel_g\n");
    for k in 0..=150 {
        text += &format!("{},20\n", k as f64 * 1e-3);
    }
    std::fs::write(&f, text).unwrap();
    let m = info(&f);
    let a0 = 20.0 * 9.80665;
    let t1 = (2.0f64 * 0.065 / a0).sqrt();
    let t2 = 0.6 / (a0 * t1);
    let olc_g = a0 * t2 / (t2 - t1) / 9.80665;
    assert!((m["olc_g"].as_f64().unwrap() - olc_g).abs() < 1e-9, "{m}");
    let out = ok(&["pulse", "info", s(&f)]);
    assert!(out.contains("OLC") && out.contains("km/h"));
}

#[test]
fn fit_basis_and_plot() {
    let dir = tempfile::tempdir().unwrap();
    let fam = dir.path().join("fam");
    ok(&["pulse", "generate", "--delta-v-kph", "30,60", "--samples", "15", "--seed", "1", "--out", s(&fam)]);
    let basis = dir.path().join("fit.csv");
    let scores = dir.path().join("scores.csv");
    let j: serde_json::Value = serde_json::from_str(&ok(&[
        "pulse",
        "fit-basis",
        s(&fam),
        "--out",
        s(&basis),
        "--scores-out",
        s(&scores),
        "--json",
    ]))
    .unwrap();
    assert_eq!(j["pulses"], 30);
    assert!(j["explained_variance_kept"].as_f64().unwrap() > 0.99);
    assert_eq!(std::fs::read_to_string(&scores).unwrap().lines().count(), 31);
    // the fitted basis drives the generator (its own score distributions)
    let g = dir.path().join("g");
    ok(&["pulse", "generate", "--delta-v-kph", "45", "--samples", "3", "--basis", s(&basis), "--out", s(&g)]);
    let png = dir.path().join("fam.png");
    let files: Vec<String> =
        (0..15).map(|i| s(&fam.join(format!("dv30kph_s{i:03}.csv"))).to_string()).collect();
    let mut args = vec!["pulse", "plot"];
    args.extend(files.iter().map(|f| f.as_str()));
    args.extend(["--out", s(&png)]);
    ok(&args);
    assert_eq!(&std::fs::read(&png).unwrap()[1..4], b"PNG");
    let svg = dir.path().join("basis.svg");
    ok(&["pulse", "plot", "--basis", s(&basis), "--out", s(&svg)]);
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));
}

#[test]
fn absurd_step_or_record_exits_2() {
    // these panicked on capacity overflow (exit 101) or aborted on allocation (134)
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("p.csv");
    for extra in
        [["--dt-ms", "1e-300"], ["--dt-ms", "1e-9"], ["--record-ms", "1e300"], ["--duration-ms", "1e300"]]
    {
        let mut args = vec!["pulse", "generate", "--delta-v-kph", "40", "--out", s(&out)];
        args.extend(extra);
        fails_with_input_error(&args, "samples");
    }
}

#[test]
fn bad_input_gives_exit_code_2_with_clear_messages() {
    let dir = tempfile::tempdir().unwrap();
    let w = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let ragged = w("ragged.csv", "time_s,accel_g\n0,0\n0.001,5,3\n0.002,0\n");
    fails_with_input_error(&["pulse", "info", s(&ragged)], "line 3");
    let nonuni = w("nonuni.csv", "time_s,accel_g\n0,0\n0.001,5\n0.003,0\n");
    fails_with_input_error(&["pulse", "info", s(&nonuni)], "uniform");
    let units = w("units.csv", "time_s,accel_ft_s2\n0,0\n0.001,5\n0.002,0\n");
    fails_with_input_error(&["pulse", "info", s(&units)], "unknown units");
    let nounit = w("nounit.csv", "time_s,decel\n0,0\n0.001,5\n0.002,0\n");
    fails_with_input_error(&["pulse", "info", s(&nounit)], "accel_g");
    let basis = w("b.csv", "tau,mean,ev1\n0,0,0\n0.5,2,1\n1,0,0\n");
    fails_with_input_error(
        &[
            "pulse",
            "generate",
            "--delta-v-kph",
            "40",
            "--basis",
            s(&basis),
            "--out",
            s(&dir.path().join("o")),
        ],
        "ev1 integrates to",
    );
    fails_with_input_error(
        &["pulse", "generate", "--delta-v-kph", "40", "--scores", "1,2", "--out", s(&dir.path().join("o"))],
        "3 eigenvector",
    );
    fails_with_input_error(
        &["pulse", "generate", "--delta-v-kph", "40,50", "--out", s(&dir.path().join("one.csv"))],
        "give a folder",
    );
    fails_with_input_error(
        &["pulse", "generate", "--delta-v-kph", "-5", "--out", s(&dir.path().join("o"))],
        "positive",
    );
    fails_with_input_error(
        &[
            "pulse",
            "generate",
            "--delta-v-kph",
            "40",
            "--scores",
            "0,0,15",
            "--out",
            s(&dir.path().join("o")),
        ],
        "negative part",
    );
    fails_with_input_error(&["pulse", "info", s(&dir.path().join("missing.csv"))], "cannot read");
    // ISO-MME with an unknown unit
    let mme = dir.path().join("T").join("T.mme");
    ok(&["pulse", "generate", "--delta-v-kph", "30", "--out", s(&mme)]);
    let ch = dir.path().join("T").join("Channel").join("T.001");
    let text = std::fs::read_to_string(&ch).unwrap().replace(":g\n", ":km/h/s\n");
    std::fs::write(&ch, text).unwrap();
    fails_with_input_error(&["pulse", "info", s(&mme)], "unit 'km/h/s'");
    let empty = dir.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    fails_with_input_error(
        &["pulse", "fit-basis", s(&empty), "--out", s(&dir.path().join("f.csv"))],
        "no pulse",
    );
    fails_with_input_error(&["pulse", "plot", s(&ragged), "--out", s(&dir.path().join("p.jpg"))], "line 3");
}

#[test]
fn pulse_plot_json_names_the_picture_and_each_pulse_by_delta_v() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a.csv"), dir.path().join("b.csv"));
    ok(&["pulse", "generate", "--delta-v-kph", "25", "--out", s(&a)]);
    ok(&["pulse", "generate", "--delta-v-kph", "56", "--out", s(&b)]);
    let c = dir.path().join("c.csv");
    std::fs::copy(&b, &c).unwrap();
    let png = dir.path().join("p.png");
    let j: serde_json::Value =
        serde_json::from_str(&ok(&["pulse", "plot", s(&a), s(&b), s(&c), "--out", s(&png), "--json"]))
            .unwrap();
    assert_eq!(j["out"], s(&png));
    assert_eq!((j["kind"].as_str(), j["count"].as_u64()), (Some("pulses"), Some(3)));
    let p = j["pulses"].as_array().unwrap();
    let labels: Vec<&str> = p.iter().map(|x| x["label"].as_str().unwrap()).collect();
    assert_eq!(
        labels,
        ["25 km/h", "56 km/h (b)", "56 km/h (c)"],
        "physical names; file only to tell equal ones apart"
    );
    assert!((p[0]["delta_v_kph"].as_f64().unwrap() - 25.0).abs() < 0.5, "{}", p[0]);
    assert!(
        p[1]["peak_g"].as_f64().unwrap() > 10.0 && p[1]["duration_ms"].as_f64().unwrap() > 50.0,
        "{}",
        p[1]
    );
    assert_eq!(&std::fs::read(&png).unwrap()[1..4], b"PNG");
    // the basis form reports its files and eigenvectors
    let basis = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/pulses/generic_basis.csv");
    let svg = dir.path().join("basis.svg");
    let j: serde_json::Value =
        serde_json::from_str(&ok(&["pulse", "plot", "--basis", s(&basis), "--out", s(&svg), "--json"]))
            .unwrap();
    assert_eq!((j["kind"].as_str(), j["out"].as_str()), (Some("basis"), Some(s(&svg))));
    assert!(j["bases"][0]["eigenvectors"].as_u64().unwrap() >= 1, "{j}");
}
