//! `crashkit solve` through the built binary: outputs, JSON summary, exit codes and
//! messages for bad models.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn crashkit(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_crashkit")).args(args).output().expect("run crashkit")
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

const SPRING: &str = r#"
[control]
t_end = 0.05
[[nodes]]
id = 1
position = [0, 0, 0]
fixed = "all"
[[nodes]]
id = 2
position = [1, 0, 0]
mass = 1.0
velocity = [0.1, 0, 0]
[[springs]]
id = 1
nodes = [1, 2]
stiffness = 1000.0
"#;

/// Run a model given as text; returns (exit code, stdout, stderr).
fn solve_text(name: &str, text: &str) -> (i32, String, String, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join(name);
    std::fs::write(&model, text).unwrap();
    let out = dir.path().join("out");
    let o = crashkit(&["solve", model.to_str().unwrap(), "--out", out.to_str().unwrap(), "--json"]);
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
        dir,
    )
}

fn bad(text: &str, expect: &[&str]) {
    let (code, _, err, _d) = solve_text("m.toml", text);
    assert_eq!(code, 2, "stderr: {err}");
    for e in expect {
        assert!(err.contains(e), "expected '{e}' in: {err}");
    }
}

#[test]
fn example_runs_and_writes_csv_hdf5_and_json_summary() {
    let dir = tempfile::tempdir().unwrap();
    let model = repo().join("examples/verify_spring_mass.toml");
    let out = dir.path().join("run");
    let o = crashkit(&["solve", model.to_str().unwrap(), "--out", out.to_str().unwrap(), "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("one JSON object");
    for k in ["steps", "dt_s", "t_end_s", "energy_ratio", "added_mass_kg", "wall_s"] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    assert_eq!(v["steps"], 198692);
    assert!((v["energy_ratio"].as_f64().unwrap() - 1.0).abs() < 1e-4);
    let csv = std::fs::read_to_string(out.join("history.csv")).unwrap();
    assert!(csv.starts_with("time,energy/kinetic,"));
    assert_eq!(csv.lines().count(), 1 + 19871);
    let h5 = std::fs::read(out.join("history.h5")).unwrap();
    assert_eq!(&h5[..8], b"\x89HDF\r\n\x1a\n");
    assert!(out.join("summary.json").exists());
    // The table form.
    let o = crashkit(&["solve", model.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stdout).contains("energy ratio"));
}

#[test]
fn json_model_files_are_read_too() {
    let m = solver::Model::from_toml_str(SPRING).unwrap();
    let (code, out, err, _d) = solve_text("m.json", &m.to_json_string().unwrap());
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("\"status\":\"completed\""));
}

#[test]
fn dangling_node_id_is_named() {
    bad(
        &SPRING.replace("nodes = [1, 2]", "nodes = [1, 99]"),
        &["springs id 1", "node id 99", "does not exist"],
    );
}

#[test]
fn zero_and_negative_mass_are_named() {
    bad(&SPRING.replace("mass = 1.0", "mass = 0.0"), &["nodes id 2", "no mass"]);
    bad(&SPRING.replace("mass = 1.0", "mass = -1.0"), &["nodes id 2", "mass must be >= 0"]);
    let body = "[control]\nt_end = 0.1\n[[rigid_bodies]]\nid = 7\nmass = 0.0\nposition = [0, 0, 0]\ninertia = [1, 1, 1]\n";
    bad(body, &["rigid_bodies id 7", "mass must be > 0"]);
}

#[test]
fn inverted_hexahedron_is_named() {
    let mut t = String::from(
        "[control]\nt_end = 0.001\n[[materials]]\nid = 1\ndensity = 1000.0\nyoung = 1e6\npoisson = 0.3\n",
    );
    // Top and bottom faces swapped: negative volume.
    let p = [[0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1], [0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]];
    for (i, x) in p.iter().enumerate() {
        t += &format!("[[nodes]]\nid = {}\nposition = [{}, {}, {}]\n", i + 1, x[0], x[1], x[2]);
    }
    t += "[[hexes]]\nid = 5\nnodes = [1, 2, 3, 4, 5, 6, 7, 8]\nmaterial = 1\n";
    bad(&t, &["hexes id 5", "inverted"]);
}

#[test]
fn curve_not_increasing_in_time_is_named() {
    let t = format!(
        "{SPRING}\n[[curves]]\nid = 3\nx = [0.0, 0.02, 0.01]\ny = [0.0, 1.0, 2.0]\n[[body_loads]]\ncurve = 3\ndirection = [1, 0, 0]\n"
    );
    bad(&t, &["curves id 3", "not strictly increasing", "point 3"]);
}

#[test]
fn syntax_and_unknown_keys_report_the_line() {
    bad(&SPRING.replace("stiffness = 1000.0", "stifness = 1000.0"), &["unknown field `stifness`", "line"]);
    bad("[control\n", &["line 1"]);
}

#[test]
fn unstable_run_exits_3_and_keeps_its_outputs() {
    let t = SPRING.replace("t_end = 0.05", "t_end = 2.0\ndt = 0.08\n[output]\nrate = 12.5");
    let (code, out, err, d) = solve_text("m.toml", &t);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("energy"), "{err}");
    assert!(out.contains("\"status\":\"unstable\""));
    let csv = std::fs::read_to_string(d.path().join("out/history.csv")).unwrap();
    assert!(csv.lines().count() >= 2);
    assert!(d.path().join("out/history.h5").exists());
}

#[test]
fn absurd_output_rate_or_step_count_is_refused() {
    let rate = SPRING.replace("t_end = 0.05", "t_end = 0.05\n[output]\nrate = 1e300");
    bad(&rate, &["output.rate", "samples"]);
    let dt = SPRING.replace("t_end = 0.05", "t_end = 100.0\ndt = 1e-12");
    bad(&dt, &["control.dt", "steps"]);
}

#[test]
fn output_set_naming_unknown_ids_is_named() {
    let set = "[[output.sets]]\nname = \"tip\"\nkind = \"nodes\"\nids = [2, 42]\n";
    bad(&format!("{SPRING}{set}"), &["output.sets", "tip", "node id 42", "does not exist"]);
}
