//! `crashkit solve` with `[restraints]`: the belted sled examples run, and bad restraint
//! references stop with exit code 2 and a message naming the entity.

use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn sled_model() -> String {
    std::fs::read_to_string(repo().join("examples/belted_sled_sota.toml")).unwrap()
}

fn sota() -> String {
    std::fs::read_to_string(repo().join("data/restraints/sota.toml")).unwrap()
}

/// Solve `model` (written next to `restraint`, if any, as `restraint.toml`); returns
/// (exit code, stdout, stderr, dir).
fn solve(model: &str, restraint: Option<&str>) -> (i32, String, String, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sled.toml");
    std::fs::write(&path, model).unwrap();
    if let Some(r) = restraint {
        std::fs::write(dir.path().join("restraint.toml"), r).unwrap();
    }
    let out = dir.path().join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_crashkit"))
        .args(["solve", path.to_str().unwrap(), "--out", out.to_str().unwrap(), "--json"])
        .output()
        .unwrap();
    let s = |b: &[u8]| String::from_utf8_lossy(b).into_owned();
    (o.status.code().unwrap_or(-1), s(&o.stdout), s(&o.stderr), dir)
}

/// The sled model using `file = "restraint.toml"` instead of the preset.
fn with_file(restraint: &str) -> (i32, String, String, tempfile::TempDir) {
    let m = sled_model().replace("preset = \"sota\"", "file = \"restraint.toml\"");
    solve(&m, Some(restraint))
}

#[test]
fn belted_sled_runs_with_restraint_channels() {
    let (code, out, err, dir) = solve(&sled_model(), None);
    assert_eq!(code, 0, "{err}");
    let j: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(j["status"], "completed");
    let header = std::fs::read_to_string(dir.path().join("out/history.csv")).unwrap();
    let header = header.lines().next().unwrap();
    for c in [
        "belt/three_point/upper_shoulder.force",
        "belt/three_point/lower_shoulder.force",
        "belt/three_point/outer_lap.force",
        "retractor/shoulder/payout",
        "retractor/shoulder/force",
        "pretensioner/retractor_pt/stroke",
        "airbag/driver/pressure",
        "airbag/driver/volume",
        "airbag/driver/vent_mass_flow",
        "seat/cushion/fx",
        "restraint/energy/load_limiter",
    ] {
        assert!(header.split(',').any(|h| h == c), "no column {c}");
    }
}

#[test]
fn restraint_file_is_read_relative_to_the_model() {
    let (code, _, err, _) = with_file(&sota());
    assert_eq!(code, 0, "{err}");
}

#[test]
fn belt_through_missing_slip_ring_is_an_input_error() {
    let r = sota()
        .replace("kind = \"slip_ring\"\nring = \"d_ring\"", "kind = \"slip_ring\"\nring = \"b_pillar\"");
    let (code, _, err, _) = with_file(&r);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("b_pillar") && err.contains("belt[0].route[1]"), "{err}");
    assert!(err.contains("restraint.toml"), "{err}");
}

#[test]
fn decreasing_load_limit_curve_is_an_input_error() {
    let r = sota().replace(
        "load_limiter = { kind = \"constant\", force_n = 4000.0 }",
        "load_limiter = { kind = \"curve\", force_payout = { points = [[0.0, 4000.0], [0.05, 3000.0]] } }",
    );
    let (code, _, err, _) = with_file(&r);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("retractor[0].load_limiter"), "{err}");
}

#[test]
fn airbag_without_inflator_is_an_input_error() {
    let r: String = sota().lines().filter(|l| !l.starts_with("inflator =")).collect::<Vec<_>>().join("\n");
    let (code, _, err, _) = with_file(&r);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("airbag[0].inflator") && err.contains("needs an inflator"), "{err}");
}

#[test]
fn unattached_body_node_is_an_input_error() {
    let m = sled_model().replacen("node = \"sternum\"\nbody = 1", "node = \"sternum\"\nbody = 9", 1);
    let (code, _, err, _) = solve(&m, None);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("sternum") && err.contains("rigid body id 9"), "{err}");
    let m = sled_model().replacen(
        "[[restraints.attach]]\nbelt = \"three_point\"\nnode = \"clavicle\"\nbody = 1\n",
        "",
        1,
    );
    let (code, _, err, _) = solve(&m, None);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("route node `clavicle`") && err.contains("attach"), "{err}");
}

#[test]
fn unknown_names_are_input_errors() {
    let m = sled_model().replace("preset = \"sota\"", "preset = \"premium\"");
    let (code, _, err, _) = solve(&m, None);
    assert_eq!(code, 2);
    assert!(err.contains("premium"), "{err}");
    let m = sled_model().replace("surface = \"cushion\"", "surface = \"sofa\"");
    let (code, _, err, _) = solve(&m, None);
    assert_eq!(code, 2);
    assert!(err.contains("sofa") && err.contains("cushion"), "{err}");
    let m = sled_model().replacen("belt = \"three_point\"", "belt = \"four_point\"", 1);
    let (code, _, err, _) = solve(&m, None);
    assert_eq!(code, 2);
    assert!(err.contains("four_point"), "{err}");
    let m = sled_model().replace("{ curve = 1, scale = 9.80665 }", "{ curve = 7, scale = 9.80665 }");
    let (code, _, err, _) = solve(&m, None);
    assert_eq!(code, 2);
    assert!(err.contains("vehicle_deceleration") && err.contains("7"), "{err}");
}

/// The sled model with its pulse curve (id 1) replaced by `curve` (TOML keys after `id`).
fn with_pulse(curve: &str) -> String {
    let m = sled_model();
    let start = m.find("[[curves]]\nid = 1\n").expect("the sled example has curve 1");
    let end = start + m[start..].find("x_scale = 0.001").unwrap();
    let end = end + m[end..].find('\n').unwrap();
    format!("{}[[curves]]\nid = 1\n{curve}{}", &m[..start], &m[end..])
}

/// A pulse written by `crashkit pulse generate` drives the belted sled through
/// `[[curves]] file = "pulse.csv"`, and gives the same belt loads as the same pulse pasted
/// inline: reading the file changes nothing but where the numbers come from.
#[test]
fn generated_pulse_csv_drives_the_belted_sled() {
    let dir = tempfile::tempdir().unwrap();
    let pulse = dir.path().join("pulse.csv");
    let o = Command::new(env!("CARGO_BIN_EXE_crashkit"))
        .args(["pulse", "generate", "--delta-v-kph", "40", "--record-ms", "200", "--out"])
        .arg(&pulse)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&pulse).unwrap();
    let mut rows = text.lines().filter(|l| !l.starts_with('#'));
    assert_eq!(rows.next(), Some("time_s,accel_m_s2,accel_g"));
    let (mut x, mut y) = (Vec::new(), Vec::new());
    for r in rows {
        let v: Vec<&str> = r.split(',').collect();
        x.push(v[0].to_string());
        y.push(v[2].to_string());
    }
    let peaks = |model: String| -> serde_json::Value {
        let d = tempfile::tempdir().unwrap();
        std::fs::copy(&pulse, d.path().join("pulse.csv")).unwrap();
        let path = d.path().join("sled.toml");
        std::fs::write(&path, model).unwrap();
        let out = d.path().join("out");
        let o = Command::new(env!("CARGO_BIN_EXE_crashkit"))
            .args(["solve", path.to_str().unwrap(), "--out", out.to_str().unwrap(), "--json"])
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
        let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(j["status"], "completed");
        j["restraint_peaks"].clone()
    };
    let from_file = peaks(with_pulse("name = \"40 km/h\"\nfile = \"pulse.csv\"\ny_column = \"accel_g\"\n"));
    let inline =
        peaks(with_pulse(&format!("name = \"40 km/h\"\nx = [{}]\ny = [{}]\n", x.join(", "), y.join(", "))));
    assert_eq!(from_file, inline, "a curve read from the file equals the same curve inline");
    let belts = from_file.to_string();
    assert!(belts.contains("upper_shoulder"), "belt peaks reported: {belts}");
}

#[test]
fn webbing_wrapping_a_missing_ellipsoid_is_named() {
    let m = std::fs::read_to_string(repo().join("examples/belted_sled_webbing_sota.toml")).unwrap();
    let m = m.replacen("ellipsoids = [1, 2, 3]", "ellipsoids = [1, 2, 7]", 1);
    let (code, _, err, _) = solve(&m, None);
    assert_eq!(code, 2, "{err}");
    for e in ["restraints.webbing[0].ellipsoids", "ellipsoid id 7", "does not exist"] {
        assert!(err.contains(e), "expected '{e}' in: {err}");
    }
}
