//! `spindle bearing` on impossible inputs: refused with an error naming the flag (or
//! the bearing-type field), the value and the admissible range, or flagged with a
//! warning; never a panic, never NaN, never confident numbers.

use std::path::{Path, PathBuf};
use std::process::Command;

use spindle_cli::cli::bearing::{Args, BearingReport, report};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn refused(args: &Args, needles: &[&str]) {
    match report(args) {
        Ok(r) => panic!("accepted: {:?}", r.forces),
        Err(e) => {
            let m = format!("{e:#}");
            for n in needles {
                assert!(m.contains(n), "expected `{n}` in: {m}");
            }
        }
    }
}

fn accepted(args: &Args) -> BearingReport {
    let r = report(args).unwrap_or_else(|e| panic!("{e:#}"));
    assert!(r.forces.iter().chain(r.stiffness.iter().flatten()).all(|v| v.is_finite()));
    r
}

fn at(ty: &str, ux: f64, rpm: f64) -> Args {
    Args { speed: rpm, ..Args::new(ty, ux) }
}

#[test]
fn displacements_beyond_the_geometry_are_refused() {
    // A0 = (f_i + f_o - 1) D = 0.3 mm for the B7010C, 0.26 mm for the B7007C
    for (ty, a0) in [("B7010C", 0.3e-3), ("B7007C", 0.26e-3)] {
        for ux in [1e-3, -1e-3, 0.5e-3, 1.01 * a0, -1.2 * a0, 1.0, f64::NAN, f64::INFINITY] {
            refused(&at(ty, ux, 0.0), &["--axial-displacement", "delta[0] (ux)"]);
        }
        for radial in [(1e-3, 0.0), (0.0, -2.0 * a0), (f64::NAN, 0.0)] {
            let a = Args { radial: Some(radial), ..at(ty, 10e-6, 1000.0) };
            refused(&a, &["--radial"]);
        }
        for ax in [1e-3, 1.5 * a0] {
            refused(&at(ty, ax, 0.0), &["admissible range", ty, "m"]);
        }
    }
}

#[test]
fn pulled_apart_rings_carry_nothing() {
    // pulled apart beyond the clearance 2 A0 sin(15 deg) = 0.16 mm: zero load (it was
    // -3.8 MN at 1 mm before); 1 mm is beyond the geometry (refused above)
    for ux in [-0.05e-3, -0.16e-3, -0.2e-3, -0.29e-3] {
        for rpm in [0.0, 1.0, 5000.0, 20000.0] {
            let r = accepted(&at("B7010C", ux, rpm));
            assert!(r.forces.iter().all(|&f| f == 0.0), "{ux} {rpm}: {:?}", r.forces);
            assert!(r.balls.iter().all(|b| b.q_inner == 0.0));
            assert_eq!(r.operating_contact_angle_rad, None);
        }
    }
}

#[test]
fn tilts_beyond_a_small_angle_are_refused() {
    // the limit: A0 / R = 9.2 mrad for a B7010C
    for tilt in [(100.0, 0.0), (0.0, -100.0), (1.0, 0.0), (0.01, 0.0), (0.0, -0.0095), (f64::INFINITY, 0.0)] {
        let a = Args { tilt: Some(tilt), ..at("B7010C", 10e-6, 1000.0) };
        refused(&a, &["--tilt", "rad"]);
    }
    let a = Args { tilt: Some((2e-4, -1e-4)), ..at("B7010C", 10e-6, 1000.0) };
    accepted(&a);
}

#[test]
fn speeds_negative_or_beyond_the_limit_are_refused() {
    // B7010C: limiting speed 2e6 / 65 = 30 769 rpm, refused above twice that
    for rpm in [-100.0, -1e-3, -20000.0, f64::NAN, 1e7, 1e6, 61600.0] {
        refused(&at("B7010C", 10e-6, rpm), &["--speed", "rpm"]);
    }
    refused(&at("B7010C", 10e-6, -100.0), &["--speed -100", ">= 0"]);
    refused(&at("B7010C", 10e-6, 1e7), &["--speed 10000000", "61538"]);
    // above the limiting speed but admissible: computed, with a warning
    let r = accepted(&at("B7010C", 10e-6, 40000.0));
    assert!(r.warnings.iter().any(|w| w.contains("limiting speed")), "{:?}", r.warnings);
    let r = accepted(&at("B7010C", 10e-6, 20000.0));
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
}

#[test]
fn contact_stress_is_flagged_or_refused() {
    // B7010C pushed axially: 10 um ~ 1.1 GPa, 120 um ~ 4.6 GPa (above ISO 76's 4.2 GPa:
    // warning), 200 um ~ 6.5 GPa and 250 um ~ 7.5 GPa (destructive: refused)
    let r = accepted(&at("B7010C", 10e-6, 0.0));
    assert!(r.warnings.is_empty() && r.max_contact_pressure_pa < 4.2e9);
    for ux in [110e-6, 120e-6, 150e-6] {
        let r = accepted(&at("B7010C", ux, 1000.0));
        assert!(r.max_contact_pressure_pa > 4.2e9, "{ux}");
        assert!(r.warnings.iter().any(|w| w.contains("ISO 76") && w.contains("Pa")), "{:?}", r.warnings);
    }
    for ux in [200e-6, 250e-6, 290e-6] {
        refused(&at("B7010C", ux, 1000.0), &["--axial-displacement", "Pa", "destructive"]);
    }
    // the same through --axial-force: 40 kN flagged, 200 kN refused, 1 MN beyond the
    // geometry
    let f = |n: f64| Args { axial_displacement: None, axial_force: Some(n), ..Args::new("B7010C", 0.0) };
    let r = accepted(&f(40e3));
    assert!(!r.warnings.is_empty());
    refused(&f(200e3), &["--axial-force 200000", "Pa"]);
    refused(&f(1e6), &["--axial-force 1000000", "largest admissible axial displacement"]);
    for n in [-5.0, 0.0, f64::NAN] {
        refused(&f(n), &["--axial-force", "> 0"]);
    }
}

#[test]
fn impossible_catalogue_entries_are_refused() {
    let dir = std::env::temp_dir().join(format!("spindle-bearing-inputs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let entry = |name: &str, field: &str| {
        let base = [
            ("n_balls", "21"),
            ("ball_diameter", "7.5e-3"),
            ("pitch_diameter", "65.0e-3"),
            ("contact_angle_deg", "15.0"),
            ("f_inner", "0.52"),
            ("f_outer", "0.52"),
        ];
        let mut s = format!("[[bearing]]\nname = \"{name}\"\n");
        for (k, v) in base {
            let line = field.split_once('=').filter(|(f, _)| f.trim() == k).map(|(_, v)| v.trim().to_string());
            s += &format!("{k} = {}\n", line.unwrap_or(v.to_string()));
        }
        s += "ball = { youngs_modulus = 320.0e9, poisson_ratio = 0.26, density = 3200.0 }\n";
        s += "race = { youngs_modulus = 210.0e9, poisson_ratio = 0.3, density = 7800.0 }\n";
        s
    };
    // a contact angle of 3 rad (171.9 deg), negative, 90 deg; balls that do not fit;
    // a groove tighter than the ball
    let cases = [
        ("contact_angle_deg = 171.887", "contact_angle"),
        ("contact_angle_deg = -10.0", "contact_angle"),
        ("contact_angle_deg = 90.0", "contact_angle"),
        ("n_balls = 40", "n_balls"),
        ("f_inner = 0.49", "f_inner"),
    ];
    for (i, (field, needle)) in cases.iter().enumerate() {
        let path = dir.join(format!("cat{i}.toml"));
        std::fs::write(&path, entry("X1", field)).unwrap();
        let a = Args { catalogue: Some(path), ..Args::new("X1", 10e-6) };
        refused(&a, &[needle]);
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn command_line_negative_numbers_reach_the_checks() {
    // clap must parse `--speed -100` as a value, so that the error is about the sign
    let run =
        |args: &[&str]| Command::new(env!("CARGO_BIN_EXE_spindle")).current_dir(root()).args(args).output().unwrap();
    for (args, needle) in [
        (&["bearing", "--type", "B7010C", "--axial-displacement", "10e-6", "--speed", "-100"][..], "--speed -100"),
        (&["bearing", "--type", "B7010C", "--axial-force", "-5"][..], "--axial-force -5"),
        (&["bearing", "--type", "B7010C", "--axial-displacement", "-1e-3"][..], "--axial-displacement -0.001"),
        (&["bearing", "--type", "B7010C", "--axial-displacement", "10e-6", "--tilt", "100,0"][..], "--tilt 100,0"),
        (&["bearing", "--type", "B7010C", "--axial-displacement", "10e-6", "--speed", "1e7"][..], "--speed 10000000"),
    ] {
        let o = run(args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{args:?} accepted");
        assert!(!err.contains("panicked"), "{err}");
        assert!(err.contains(needle), "{args:?}: expected `{needle}` in {err}");
    }
    // warnings: on stderr and in the JSON
    let o = run(&["bearing", "--type", "B7010C", "--axial-displacement", "120e-6", "--json"]);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("warning: "));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["warnings"].as_array().map(|w| w.len()), Some(1), "{v}");
    let o = run(&["bearing", "--type", "B7010C", "--axial-displacement", "10e-6", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["warnings"].as_array().map(|w| w.len()), Some(0), "{v}");
}
