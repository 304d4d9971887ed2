//! `crashkit matrix / sweep / merge / report` with the real solver-based test runner on a
//! small, coarse study (fast settings): a run killed by the test hook and run again equals
//! an uninterrupted run with every case computed once; bad input exits with code 2 naming
//! the key and loses nothing; the report in HTML and Markdown.

use std::path::Path;
use std::process::Command;

fn ck() -> Command {
    Command::new(env!("CARGO_BIN_EXE_crashkit"))
}

/// The shipped matrix reduced to M50, two configurations and two severities, coarse steps.
fn small_study(dir: &Path) -> std::path::PathBuf {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/demo1/matrix.toml"))
        .unwrap();
    let text = text
        .replace("delta_v_kph = [25, 40, 56, 75]", "delta_v_kph = [30, 60]")
        .replace("kind = \"hbm\"", "kind = \"sled_test\"")
        .replace("dt_s = 1.0e-5", "dt_s = 2.0e-5\nsettle_s = 0.0\nmax_t_end_s = 0.08")
        .replace("[occupants.F50]\nsex = \"female\"\nage_years = 50\n", "");
    let text = text.replace("occupants = [\"F50\", \"M50\"]", "occupants = [\"M50\"]");
    // keep the first comparison's two configurations only
    let keep = ["upright SOTA w/o AEB", "upright+lean SOTA w/ AEB"];
    let mut out = String::new();
    for block in text.split("\n[[") {
        let drop = (block.starts_with("configurations]]")
            && !keep.iter().any(|k| block.contains(&format!("name = \"{k}\""))))
            || (block.starts_with("comparisons]]") && !block.contains("name = \"upright SOTA w/o AEB vs"));
        if !drop {
            if !out.is_empty() {
                out.push_str("\n[[");
            }
            out.push_str(block);
        }
    }
    if !out.contains("[sweep]") {
        out.push_str("\n[sweep]\nconfiguration = \"upright+lean SOTA w/ AEB\"\noccupants = [\"M50\"]\n");
    }
    let p = dir.join("small.toml");
    std::fs::write(&p, out).unwrap();
    p
}

fn json(out: &std::process::Output) -> serde_json::Value {
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn killed_matrix_resumes_to_the_uninterrupted_result() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = small_study(tmp.path());
    let a = tmp.path().join("a");
    let killed = ck()
        .args(["matrix", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&a)
        .args(["--json", "--threads", "1"])
        .env("CRASHKIT_TEST_ABORT_AFTER", "2")
        .output()
        .unwrap();
    assert!(!killed.status.success(), "the hook aborts the process");
    let log = std::fs::read_to_string(a.join("computed.log")).unwrap();
    assert_eq!(log.lines().count(), 2);
    let resumed = json(
        &ck().args(["matrix", "--config"]).arg(&cfg).arg("--out").arg(&a).arg("--json").output().unwrap(),
    );
    assert_eq!((resumed["computed"].as_u64(), resumed["reused"].as_u64()), (Some(2), Some(2)));
    let log = std::fs::read_to_string(a.join("computed.log")).unwrap();
    let mut ids: Vec<&str> = log.lines().map(|l| l.split(' ').next().unwrap()).collect();
    ids.sort_unstable();
    ids.dedup();
    assert_eq!(ids.len(), 4, "every case computed exactly once:\n{log}");
    let b = tmp.path().join("b");
    let whole = json(
        &ck().args(["matrix", "--config"]).arg(&cfg).arg("--out").arg(&b).arg("--json").output().unwrap(),
    );
    assert_eq!(resumed["cases"], whole["cases"]);
    assert_eq!(resumed["effectiveness"], whole["effectiveness"]);
    let c = &whole["cases"][0];
    for k in [
        "id",
        "occupant",
        "posture",
        "restraint",
        "aeb",
        "delta_v_kph",
        "hic15",
        "bric",
        "nfr3plus",
        "lumbar_strain",
        "submarining",
    ] {
        assert!(!c[k].is_null(), "{k}");
    }
    assert!(c["p_ais3plus"]["thorax"].is_number() && c["p_ais3plus"]["head_bric"].is_number());
    assert_eq!(whole["effectiveness"].as_array().unwrap().len(), 1);
    // the case folders hold the HDF5 histories and the kinematics image
    let dir = b.join("cases").join(format!("{}-{}", c["id"].as_str().unwrap(), c["hash"].as_str().unwrap()));
    for f in ["history.h5", "kinematics.svg", "result.json", "pulse.csv", "model.toml"] {
        assert!(dir.join(f).is_file(), "{f}");
    }
    assert_eq!(&std::fs::read(b.join("summary.parquet")).unwrap()[..4], b"PAR1");
    // report, HTML and Markdown
    let page = tmp.path().join("r/report.html");
    let r = ck().arg("report").arg(&b).arg("--out").arg(&page).output().unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(html.matches("<svg").count() >= 10 && html.contains("not from a human body model"));
    assert!(html.contains("Effectiveness E and its sensitivity to X") && html.contains("60 km/h"));
    // the metadata block: inputs, crashkit version, date and command line of the report
    let meta = &html[html.find("<h2>Metadata</h2>").expect("metadata block")..];
    for k in
        ["results folder", "crashkit version", env!("CARGO_PKG_VERSION"), "report date (UTC)", "command line"]
    {
        assert!(meta.contains(k), "metadata block lacks '{k}'");
    }
    assert!(meta.contains("report") && meta.contains("report.html"), "the report's own command line");
    let md = tmp.path().join("r/report.md");
    assert!(ck()
        .arg("report")
        .arg(&b)
        .arg("--out")
        .arg(&md)
        .args(["--format", "md"])
        .status()
        .unwrap()
        .success());
    assert!(tmp.path().join("r/report_files/fig01.svg").is_file());
    let md = std::fs::read_to_string(&md).unwrap();
    assert!(md.contains("## Metadata") && md.contains("| crashkit version | "), "markdown metadata block");
}

#[test]
fn bad_input_exits_2_naming_the_key_and_keeps_what_was_computed() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = small_study(tmp.path());
    let text = std::fs::read_to_string(&cfg).unwrap();
    let run = |t: &str, extra: &[&str]| {
        let p = tmp.path().join("bad.toml");
        std::fs::write(&p, t).unwrap();
        let o = ck()
            .args(["matrix", "--config"])
            .arg(&p)
            .arg("--out")
            .arg(tmp.path().join("o"))
            .args(extra)
            .output()
            .unwrap();
        (o.status.code(), String::from_utf8_lossy(&o.stderr).to_string())
    };
    let (code, e) = run(&text.replacen("posture = \"upright\"", "posture = \"sideways\"", 1), &[]);
    assert_eq!(code, Some(2));
    assert!(e.contains("configurations[0].posture") && e.contains("sideways"), "{e}");
    let (code, e) = run(&text.replace("delta_v_kph = [30, 60]", "delta_v_kph = [30, -5]"), &[]);
    assert_eq!(code, Some(2));
    assert!(e.contains("delta_v_kph[1]"), "{e}");
    let (code, e) = run(&text.replacen("restraint = \"sota\"", "restraint = \"sotb\"", 1), &[]);
    assert_eq!(code, Some(2));
    assert!(e.contains("missing restraint preset 'sotb'"), "{e}");
    let (code, e) = run(&text, &["--shard", "3/2"]);
    assert_eq!(code, Some(2));
    assert!(e.contains("--shard '3/2'"), "{e}");
    // a finished folder survives a bad re-run
    let o = tmp.path().join("keep");
    let first = ck()
        .args(["sweep", "--delta-v-kph", "40", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&o)
        .arg("--json")
        .output()
        .unwrap();
    let first = json(&first);
    let bad = ck()
        .args(["sweep", "--delta-v-kph", "0:10:5", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&o)
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    let again = json(
        &ck()
            .args(["sweep", "--delta-v-kph", "40", "--config"])
            .arg(&cfg)
            .arg("--out")
            .arg(&o)
            .arg("--json")
            .output()
            .unwrap(),
    );
    assert_eq!(again["computed"].as_u64(), Some(0));
    assert_eq!(again["cases"], first["cases"]);
    // merge refuses a folder that is not a results folder
    let m = ck().args(["merge"]).arg(tmp.path()).arg("--out").arg(tmp.path().join("m")).output().unwrap();
    assert_eq!(m.status.code(), Some(2));
}
