//! The `spindle` binary end to end: JSON keys of each subcommand, and clear errors (with
//! a non-zero exit code, no panic) on bad input.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn spindle(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_spindle")).current_dir(root()).args(args).output().expect("runs")
}

fn json(args: &[&str]) -> serde_json::Value {
    let o = spindle(args);
    assert!(o.status.success(), "{args:?} failed: {}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{args:?}: not JSON ({e})"))
}

fn fails_with(args: &[&str], needle: &str) {
    let o = spindle(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{args:?} should fail");
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    assert!(err.contains(needle), "{args:?}: expected `{needle}` in: {err}");
}

#[test]
fn modal_json() {
    let v = json(&["modal", "data/spindles/reference-linear.toml", "--modes", "6", "--json"]);
    for k in ["frequencies_hz", "damping_ratios", "whirl"] {
        assert_eq!(v[k].as_array().map(|a| a.len()), Some(6), "{k}: {v}");
    }
    // 3 % modal damping in the model
    let z = v["damping_ratios"][0].as_f64().unwrap();
    assert!((z - 0.03).abs() < 1e-3, "{z}");
}

#[test]
fn frf_json_and_csv() {
    let v = json(&[
        "frf",
        "data/spindles/reference-linear.toml",
        "--in",
        "shaft@0:y",
        "--out",
        "shaft@0:y",
        "--fmax",
        "2000",
        "--points",
        "400",
        "--json",
    ]);
    let f = v["frequency_hz"].as_array().unwrap();
    assert_eq!(f.len(), 400);
    assert_eq!(v["magnitude"].as_array().unwrap().len(), 400);
    assert_eq!(v["phase_rad"].as_array().unwrap().len(), 400);
    let o = spindle(&[
        "frf",
        "data/spindles/reference-linear.toml",
        "--in",
        "shaft@0:y",
        "--out",
        "shaft@0.2:z",
        "--points",
        "10",
        "--csv",
    ]);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(text.lines().count(), 11);
    assert!(text.starts_with("frequency_hz,magnitude,phase_rad"));
}

#[test]
fn campbell_json() {
    let v = json(&["campbell", "data/spindles/friswell-5.9.1.toml", "--speeds", "0:4000:3", "--modes", "4", "--json"]);
    assert_eq!(v["speeds_rpm"].as_array().unwrap().len(), 3);
    assert_eq!(v["frequencies_hz"][2].as_array().unwrap().len(), 4);
}

#[test]
fn bearing_json() {
    let v = json(&["bearing", "--type", "B7010C", "--speed", "1000", "--axial-displacement", "10e-6", "--json"]);
    assert!(v["axial_force_n"].as_f64().unwrap() > 0.0);
    assert_eq!(v["forces"].as_array().unwrap().len(), 5);
    assert_eq!(v["stiffness"].as_array().unwrap().len(), 5);
    assert_eq!(v["balls"].as_array().unwrap().len(), 21);
    assert!(v["frequencies_hz"]["bpfo"].as_f64().unwrap() > 100.0);
}

#[test]
fn envelope_of_a_measured_record() {
    let v = json(&["envelope", "data/real/mfpt_outer_race_1.f64", "--bearing", "MFPT", "--json"]);
    assert_eq!(v["verdict"], "outer_race", "{v}");
    assert_eq!(v["band_hz"].as_array().unwrap().len(), 2);
}

#[test]
fn bad_inputs_are_clear_errors() {
    fails_with(&["modal", "data/spindles/nope.toml"], "cannot read");
    fails_with(
        &["frf", "data/spindles/reference-linear.toml", "--in", "shaft@2:y", "--out", "shaft@0:y"],
        "off beam `shaft`",
    );
    fails_with(
        &["frf", "data/spindles/reference-linear.toml", "--in", "shaft@0:w", "--out", "shaft@0:y"],
        "direction `w`",
    );
    fails_with(&["campbell", "data/spindles/reference-linear.toml", "--speeds", "100:0:3"], "--speeds");
    fails_with(&["modal", "data/spindles/reference-linear.toml", "--speed=-5"], "--speed -5");
    fails_with(&["bearing", "--type", "B7099X", "--axial-displacement", "1e-5"], "unknown bearing `B7099X`");
    fails_with(&["simulate", "data/cases/nope.toml"], "nope.toml");
}
