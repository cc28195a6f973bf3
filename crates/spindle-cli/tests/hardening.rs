//! Hostile inputs to the `spindle` binary and the library: each class of problem gets
//! several inputs, and each must end in a short, clear error naming the input (or a
//! quiet exit for a closed pipe) — never a panic, an abort, a hang or a half-written
//! output folder.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use spindle_dynamics::catalogue::Catalogue;
use spindle_dynamics::simulate::{
    CaseSpec, OUTPUT_FILES, Response, RunOptions, WriteHook, recover_outputs, run_case, write_outputs,
    write_outputs_with,
};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn spindle(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_spindle")).current_dir(root()).args(args).output().expect("runs")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("spindle-hardening-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs and expects a clean failure: exit code 1, the needle in stderr, no panic, a
/// message under 400 bytes, within `secs` seconds.
fn refused(args: &[&str], needle: &str, secs: f64) {
    let t0 = Instant::now();
    let o = spindle(args);
    let took = t0.elapsed().as_secs_f64();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{args:?} should fail with code 1: {err}");
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    assert!(err.contains(needle), "{args:?}: expected `{needle}` in: {err}");
    // one line of error (warnings may precede it), short enough to read
    let line =
        err.lines().find(|l| l.starts_with("error:")).unwrap_or_else(|| panic!("{args:?}: no error line: {err}"));
    assert!(line.len() < 400, "{args:?}: message of {} bytes: {line}", line.len());
    assert!(took < secs, "{args:?} took {took:.1} s (limit {secs} s): refused too slowly");
}

/// The reference model with `from` replaced by `to` (asserted present), written to a
/// scratch file.
fn reference_with(dir: &Path, name: &str, from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(root().join("data/spindles/reference.toml")).unwrap();
    assert!(text.contains(from), "`{from}` not in reference.toml");
    let p = dir.join(name);
    std::fs::write(&p, text.replacen(from, to, 1)).unwrap();
    p.display().to_string()
}

// ---------------------------------------------------------------------------------------
// closed pipes
// ---------------------------------------------------------------------------------------

/// Spawns with stdout piped, reads `keep` bytes (0: closes the pipe at once), drops the
/// reader and checks the exit: 0 (or 141 for a shell-style SIGPIPE), no panic.
fn closed_pipe(args: &[&str], keep: usize) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_spindle"))
        .current_dir(root())
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawns");
    let mut out = child.stdout.take().unwrap();
    if keep > 0 {
        let mut buf = vec![0u8; keep];
        out.read_exact(&mut buf).unwrap_or_else(|e| panic!("{args:?}: fewer than {keep} bytes: {e}"));
    }
    drop(out);
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    assert!(matches!(o.status.code(), Some(0) | Some(141)), "{args:?}: exit {:?}, stderr {err}", o.status);
    assert!(err.is_empty() || !err.contains("error"), "{args:?}: the closed pipe is not an error: {err}");
}

#[test]
fn closed_pipe_ends_every_verb_quietly() {
    let lin = "data/spindles/reference-linear.toml";
    let sig = "data/real/mfpt_outer_race_1.f64";
    let cases: Vec<Vec<&str>> = vec![
        vec!["modal", lin],
        vec!["modal", lin, "--json"],
        vec!["campbell", "data/spindles/friswell-5.9.1.toml", "--speeds", "0:4000:3", "--modes", "4"],
        vec!["frf", lin, "--in", "shaft@0:y", "--out", "shaft@0:y", "--csv"],
        vec!["frf", lin, "--in", "shaft@0:y", "--out", "shaft@0:y", "--json"],
        vec!["bearing", "--type", "B7010C", "--axial-displacement", "1e-5"],
        vec!["bearing", "--type", "B7010C", "--axial-displacement", "1e-5", "--json"],
        vec!["spectrum", sig, "--csv"],
        vec!["envelope", sig, "--bearing", "MFPT", "--json"],
    ];
    for a in &cases {
        closed_pipe(a, 0);
    }
    // outputs longer than a pipe buffer (64 KiB), reader gone after a few bytes
    closed_pipe(&["frf", lin, "--in", "shaft@0:y", "--out", "shaft@0:y", "--points", "20000", "--csv"], 10);
    closed_pipe(&["spectrum", sig, "--csv"], 10);
    // simulate writes nothing on stdout: a closed stdout changes nothing
    let d = scratch("pipe-sim");
    let out = d.join("out").display().to_string();
    closed_pipe(&["simulate", "crates/spindle/tests/data/linear-short.toml", "--out", &out, "--quiet"], 0);
    assert!(Path::new(&out).join("summary.json").exists());
}

// ---------------------------------------------------------------------------------------
// messages
// ---------------------------------------------------------------------------------------

#[test]
fn each_cause_is_printed_once() {
    for args in [
        vec!["envelope", "data/real/nope.f64", "--fs", "1000"],
        vec!["spectrum", "data/real/nope.csv", "--fs", "1000"],
        vec!["modal", "data/spindles/nope.toml"],
        vec!["simulate", "data/cases/nope.toml"],
    ] {
        let o = spindle(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}");
        assert_eq!(err.matches("No such file or directory").count(), 1, "{args:?}: {err}");
    }
}

#[test]
fn negative_numbers_are_values_refused_for_their_sign() {
    let lin = "data/spindles/reference-linear.toml";
    refused(&["modal", lin, "--speed", "-100"], "cannot be negative", 10.0);
    refused(&["frf", lin, "--in", "shaft@0:y", "--out", "shaft@0:y", "--speed", "-5"], "cannot be negative", 10.0);
    refused(&["frf", lin, "--in", "shaft@0:y", "--out", "shaft@0:y", "--fmax", "-5"], "--fmax -5", 10.0);
    refused(&["campbell", lin, "--speeds", "-100:1000:3"], "cannot be negative", 10.0);
    refused(&["campbell", lin, "--speeds", "0:1000:-3"], "COUNT cannot be negative", 10.0);
    let case = "crates/spindle/tests/data/linear-short.toml";
    refused(&["simulate", case, "--dt", "-1e-5", "--out", "/nonexistent/x"], "--dt = -0.00001", 10.0);
    refused(&["simulate", case, "--duration", "-1", "--out", "/nonexistent/x"], "--duration = -1", 10.0);
    refused(&["spectrum", "data/real/mfpt_outer_race_1.f64", "--fmax", "-10"], "--fmax -10", 10.0);
    // none of them was taken for a flag
    let o = spindle(&["modal", lin, "--speed", "-100"]);
    assert!(!String::from_utf8_lossy(&o.stderr).contains("unexpected argument"));
}

// ---------------------------------------------------------------------------------------
// model size and plausibility
// ---------------------------------------------------------------------------------------

#[test]
fn oversized_meshes_are_refused_at_once() {
    let d = scratch("mesh");
    let seg = "{ x0 = 0.357, x1 = 0.395, od = 0.030, id = 0.018, material = \"steel\" }";
    let cases = [
        reference_with(
            &d,
            "long.toml",
            seg,
            "{ x0 = 0.357, x1 = 1000.0, od = 0.030, id = 0.018, material = \"steel\" }",
        ),
        reference_with(&d, "h.toml", "max_element_length = 0.01\n", "max_element_length = 1e-5\n"),
        reference_with(&d, "h300.toml", "max_element_length = 0.01\n", "max_element_length = 1e-300\n"),
        reference_with(
            &d,
            "elements.toml",
            seg,
            "{ x0 = 0.357, x1 = 0.395, od = 0.030, id = 0.018, material = \"steel\", elements = 1000000000 }",
        ),
        reference_with(
            &d,
            "elements-max.toml",
            seg,
            "{ x0 = 0.357, x1 = 0.395, od = 0.030, id = 0.018, material = \"steel\", elements = 18446744073709551615 }",
        ),
    ];
    for m in &cases {
        refused(&["modal", m], "limit of 20000 nodes", 5.0);
        refused(&["frf", m, "--in", "shaft@0:y", "--out", "shaft@0:y"], "limit of 20000 nodes", 5.0);
    }
}

#[test]
fn implausible_models_name_the_field() {
    let d = scratch("plausible");
    let e = "youngs_modulus = 210e9";
    for (name, from, to, needle) in [
        ("e300", e, "youngs_modulus = 1e300", "materials.steel.youngs_modulus = 1e300"),
        ("e1", e, "youngs_modulus = 1.0", "materials.steel.youngs_modulus = 1e0"),
        ("nu", "poisson_ratio = 0.3", "poisson_ratio = -0.9999999", "materials.steel.poisson_ratio = -0.9999999"),
        ("rho", "density = 7850.0", "density = 1e9", "materials.steel.density = 1e9"),
        ("pre", "offset = 10e-6", "offset = 0.01", "bearing_sets[0].preload.offset = 0.01"),
        ("sets", "[[bearing_sets]]\nname = \"front pair\"", "[[bearing_set]]\nname = \"x\"", "unknown field"),
        // a lumped part far beyond any spindle's: a unit mistake, named before the build
        ("disk", "thickness = 0.017", "thickness = 1e300", "disks[0].thickness = 1e300 is above 1e1 m"),
        ("mass", "mass = 0.13", "mass = 1e12", "mass = 1e12 is above 1e5 kg"),
    ] {
        let m = reference_with(&d, &format!("{name}.toml"), from, to);
        refused(&["modal", &m], needle, 10.0);
    }
    // no bearing set: no preload, unloaded Jones bearings have no stiffness
    let text = std::fs::read_to_string(root().join("data/spindles/reference.toml")).unwrap();
    let cut = text.find("[[bearing_sets]]").unwrap();
    let nosets = d.join("nosets.toml");
    std::fs::write(&nosets, &text[..cut]).unwrap();
    refused(&["modal", nosets.to_str().unwrap()], "no bearing is preloaded", 20.0);
    // no radial support: the springs of a rotor on springs made axial only
    let f = std::fs::read_to_string(root().join("data/spindles/friswell-5.9.1.toml")).unwrap();
    let free = d.join("free.toml");
    std::fs::write(
        &free,
        f.replace("[1e6, 1e6, 1e6, 0.0, 0.0]", "[1e6, 0.0, 0.0, 0.0, 0.0]")
            .replace("[0.0, 1e6, 1e6, 0.0, 0.0]", "[0.0, 0.0, 0.0, 0.0, 0.0]"),
    )
    .unwrap();
    refused(&["modal", free.to_str().unwrap()], "beams[0] (`shaft`) has no radial support", 10.0);
    refused(&["frf", free.to_str().unwrap(), "--in", "shaft@0:y", "--out", "shaft@0:y"], "no radial support", 10.0);
    let spring = reference_with(&d, "spring.toml", "force = 500.0", "force = 1e15");
    refused(&["modal", &spring], "bearing_sets[1].preload.force = 1e15 N", 10.0);
    // speeds beyond the bearings' limiting speed
    let r = "data/spindles/reference.toml";
    refused(&["modal", r, "--speed", "1e6"], "limiting speed of bearing `B1`", 10.0);
    refused(&["frf", r, "--in", "shaft@0:y", "--out", "shaft@0:y", "--speed", "1e6"], "limiting speed", 10.0);
    refused(&["campbell", r, "--speeds", "0:1e6:3"], "--speeds TO", 10.0);
    refused(&["modal", r, "--speed", "inf"], "finite", 10.0);
}

#[test]
fn counts_are_bounded() {
    let lin = "data/spindles/reference-linear.toml";
    refused(&["campbell", lin, "--speeds", "0:1000:1000000000"], "limit of 10000 speeds", 5.0);
    refused(&["campbell", lin, "--speeds", "0:1000:99999999999999999999999999"], "limit of 10000 speeds", 5.0);
    refused(&["frf", lin, "--in", "shaft@0:y", "--out", "shaft@0:y", "--points", "1000000000"], "--points", 5.0);
    refused(&["frf", lin, "--in", "shaft@0:y", "--out", "shaft@0:y", "--points", "1000001"], "--points", 5.0);
}

// ---------------------------------------------------------------------------------------
// simulate: impossible inputs
// ---------------------------------------------------------------------------------------

fn case_with(dir: &Path, name: &str, extra: &str) -> String {
    let text = std::fs::read_to_string(root().join("data/cases/outer-1mm.toml")).unwrap();
    let text = text.replace(
        "model = \"../spindles/reference.toml\"",
        &format!("model = {:?}", root().join("data/spindles/reference.toml")),
    );
    let p = dir.join(name);
    std::fs::write(&p, format!("{text}\n{extra}")).unwrap();
    p.display().to_string()
}

#[test]
fn impossible_simulations_are_refused() {
    let d = scratch("sim");
    let out = d.join("out").display().to_string();
    let c = "data/cases/outer-1mm.toml";
    refused(&["simulate", c, "--out", &out, "--duration", "1e9"], "steps, above the limit", 10.0);
    refused(&["simulate", c, "--out", &out, "--duration", "1e300", "--dt", "1e-300"], "too small", 10.0);
    refused(&["simulate", c, "--out", &out, "--dt", "1e-300"], "too small to be numerically meaningful", 10.0);
    refused(&["simulate", c, "--out", &out, "--dt", "1e-12"], "--dt = 1e-12", 10.0);
    refused(&["simulate", c, "--out", &out, "--duration", "inf"], "finite", 10.0);
    let dec = case_with(&d, "dec.toml", "");
    let text = std::fs::read_to_string(&dec).unwrap().replace("decimation = 2", "decimation = 1000000000");
    std::fs::write(&dec, text).unwrap();
    refused(&["simulate", &dec, "--out", &out], "decimation = 1000000000", 10.0);
    let dec2 = case_with(&d, "dec2.toml", "");
    let text = std::fs::read_to_string(&dec2).unwrap().replace("decimation = 2", "decimation = 0");
    std::fs::write(&dec2, text).unwrap();
    refused(&["simulate", &dec2, "--out", &out], "decimation = 0", 10.0);
    // defects longer than the ball spacing (9.7 mm on the B7010C's outer race) or deeper
    // than a ball's radius
    let long = case_with(&d, "long.toml", "");
    let text = std::fs::read_to_string(&long).unwrap().replace("length = 1e-3", "length = 10e-3");
    std::fs::write(&long, text).unwrap();
    refused(
        &["simulate", &long, "--out", &out],
        "defects[0].length = 0.01 m is not shorter than the ball spacing",
        10.0,
    );
    let deep = case_with(&d, "deep.toml", "depth = 5e-3\n");
    refused(&["simulate", &deep, "--out", &out], "defects[0].depth = 0.005 m is deeper than the ball radius", 10.0);
    let fast = case_with(&d, "fast.toml", "");
    let text = std::fs::read_to_string(&fast).unwrap().replace("speed_rpm = 1000.0", "speed_rpm = 1e6");
    std::fs::write(&fast, text).unwrap();
    refused(&["simulate", &fast, "--out", &out], "speed_rpm = 1000000 rpm is above 2 times the limiting speed", 10.0);
    // nothing was written by any refused run
    assert!(!Path::new(&out).exists());
}

#[test]
fn coarse_time_steps_are_warned_about() {
    let d = scratch("warn");
    let out = d.join("out");
    let o = spindle(&[
        "simulate",
        "data/cases/outer-1mm.toml",
        "--out",
        out.to_str().unwrap(),
        "--dt",
        "1e-3",
        "--duration",
        "0.01",
        "--quiet",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("warning: --dt = 1e-3 s gives"), "{err}");
    assert!(err.contains("defects[0]: a ball crosses the 0.001 m defect"), "{err}");
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    let w = v["warnings"].as_array().unwrap();
    // steps per mode period, output sampling rate, defect passage
    assert_eq!(w.len(), 3, "{w:?}");
    // the shipped step resolves everything: no warning
    let o = spindle(&["simulate", "data/cases/outer-1mm.toml", "--out", out.to_str().unwrap(), "--duration", "0.002"]);
    assert!(o.status.success());
    assert!(!String::from_utf8_lossy(&o.stderr).contains("warning"));
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(v["warnings"].as_array().map(|a| a.len()), Some(0));
}

// ---------------------------------------------------------------------------------------
// output sets
// ---------------------------------------------------------------------------------------

fn short_response(duration: f64) -> Response {
    let path = root().join("crates/spindle/tests/data/linear-short.toml");
    let case = CaseSpec::load(&path).unwrap();
    run_case(&case, &path, &Catalogue::builtin(), RunOptions { duration: Some(duration), ..Default::default() })
        .unwrap()
}

/// The number of rows of the set in `dir` if it is complete and consistent (CSV rows,
/// NPY shape and size, summary samples agree), else `None`.
fn complete_set(dir: &Path) -> Option<usize> {
    let csv = std::fs::read_to_string(dir.join(OUTPUT_FILES[0])).ok()?;
    let npy = std::fs::read(dir.join(OUTPUT_FILES[1])).ok()?;
    let sum: serde_json::Value = serde_json::from_slice(&std::fs::read(dir.join(OUTPUT_FILES[2])).ok()?).ok()?;
    let rows = sum["samples"].as_u64()? as usize;
    let cols = sum["columns"].as_array()?.len();
    let csv_rows = csv.lines().count().checked_sub(1)?;
    let hlen = u16::from_le_bytes([*npy.get(8)?, *npy.get(9)?]) as usize;
    let header = std::str::from_utf8(npy.get(10..10 + hlen)?).ok()?;
    let shape_ok = header.contains(&format!("'shape': ({rows}, {cols})"));
    (csv_rows == rows && shape_ok && npy.len() == 10 + hlen + 8 * rows * cols && csv.ends_with('\n')).then_some(rows)
}

#[test]
fn interrupted_writes_leave_a_complete_set() {
    let old = short_response(0.001);
    let new = short_response(0.002);
    let (old_rows, new_rows) = (old.rows(), new.rows());
    assert_ne!(old_rows, new_rows);
    let base = scratch("atomic");
    let dir = base.join("out");
    for mode in [WriteHook::Fail, WriteHook::Kill] {
        let mut k = 0;
        loop {
            let _ = std::fs::remove_dir_all(&dir);
            write_outputs(&old, &dir).unwrap();
            assert_eq!(complete_set(&dir), Some(old_rows));
            let mut calls = 0;
            let r = write_outputs_with(&new, &dir, &mut || {
                calls += 1;
                if calls > k { mode } else { WriteHook::Continue }
            });
            if r.is_ok() {
                assert_eq!(complete_set(&dir), Some(new_rows));
                break;
            }
            match mode {
                // an error: the old set stays, the temporary is gone
                WriteHook::Fail => {
                    assert_eq!(complete_set(&dir), Some(old_rows), "fail at point {k}");
                    let left: Vec<_> = std::fs::read_dir(&base).unwrap().filter_map(|e| e.ok()).collect();
                    assert_eq!(left.len(), 1, "fail at point {k}: leftovers {left:?}");
                }
                // killed: old or new set, or (between the two renames) no dir and the
                // old set aside, which the next run's recovery restores
                _ => {
                    let state = complete_set(&dir);
                    assert!(
                        state == Some(old_rows) || state == Some(new_rows) || !dir.exists(),
                        "killed at point {k}: {state:?}"
                    );
                    // the next run recovers as if from a dead process (our own pid is
                    // treated as gone)
                    recover_outputs(&base, "out", &dir).unwrap();
                    let state = complete_set(&dir);
                    assert!(
                        state == Some(old_rows) || state == Some(new_rows),
                        "killed at point {k}, recovered: {state:?}"
                    );
                    let left: Vec<_> = std::fs::read_dir(&base).unwrap().filter_map(|e| e.ok()).collect();
                    assert_eq!(left.len(), 1, "killed at point {k}: leftovers {left:?}");
                }
            }
            k += 1;
        }
        // the CSV alone has a point per row: every stage was visited
        assert!(k > old_rows.min(new_rows), "{mode:?}: only {k} interruption points");
    }
}

#[test]
fn killed_processes_leave_a_complete_set() {
    // SIGKILL the binary at varying delays while it simulates and writes
    let base = scratch("kill");
    let dir = base.join("out");
    let case = root().join("crates/spindle/tests/data/linear-short.toml");
    let run = |extra: &[&str], kill_after: Option<Duration>| {
        let mut child = Command::new(env!("CARGO_BIN_EXE_spindle"))
            .args(["simulate", case.to_str().unwrap(), "--out", dir.to_str().unwrap(), "--quiet"])
            .args(extra)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        match kill_after {
            Some(d) => {
                std::thread::sleep(d);
                let _ = child.kill();
                child.wait().unwrap();
            }
            None => assert!(child.wait().unwrap().success()),
        }
    };
    run(&["--duration", "0.001"], None);
    let old_rows = complete_set(&dir).unwrap();
    let mut seen_new = false;
    for ms in (0..30).map(|i| 20 * i) {
        run(&["--duration", "0.002"], Some(Duration::from_millis(ms)));
        // what a reader sees right after the kill (the instant between two renames
        // aside), and after the next run's recovery
        let now = complete_set(&dir);
        assert!(now.is_some() || !dir.exists(), "killed after {ms} ms: incomplete set");
        run(&["--duration", "0.001"], None);
        assert_eq!(complete_set(&dir), Some(old_rows), "after the run following the kill at {ms} ms");
        seen_new |= now.is_some_and(|r| r != old_rows);
        let left: Vec<_> = std::fs::read_dir(&base).unwrap().filter_map(|e| e.ok()).collect();
        assert_eq!(left.len(), 1, "leftovers after the run following the kill at {ms} ms: {left:?}");
    }
    // the delays spanned the whole run: some runs finished before the kill
    assert!(seen_new, "no run completed within 600 ms");
    // a directory with other files is not replaced
    std::fs::write(dir.join("notes.txt"), "mine").unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_spindle"))
        .args(["simulate", case.to_str().unwrap(), "--out", dir.to_str().unwrap(), "--quiet"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("holds other files (notes.txt)"));
    assert!(dir.join("notes.txt").exists());
}
