//! `spindle sweep` end to end: a killed sweep resumes to the manifest of an uninterrupted
//! one; clear errors for bad options and sweeps; the confirmation limit.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn spindle(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_spindle")).current_dir(root()).args(args).output().expect("runs")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("spindle-cli-sweep-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn write_sweep(dir: &Path, text: &str) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let p = dir.join("sweep.toml");
    std::fs::write(&p, text).unwrap();
    p
}

fn eight_cases() -> String {
    let base = root().join("data/cases/outer-1mm.toml");
    format!(
        r#"
name = "eight"
base = "{}"
set = {{ duration = 0.004 }}
[[axes]]
field = "speed_rpm"
values = [1000.0, 1200.0, 1400.0, 1600.0, 1800.0, 2000.0, 2200.0, 2400.0]
"#,
        base.display()
    )
}

fn fails_with(args: &[&str], needle: &str) {
    let o = spindle(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{args:?} should fail");
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    assert!(err.contains(needle), "{args:?}: expected `{needle}` in: {err}");
}

/// SIGKILL in the middle of a sweep, then a rerun: the same manifest, to the byte, as an
/// uninterrupted run.
#[test]
fn killed_sweep_resumes_to_the_same_manifest() {
    let dir = tmp("kill");
    let sweep = write_sweep(&dir, &eight_cases());
    let (clean, killed) = (dir.join("clean"), dir.join("killed"));
    let s = sweep.to_str().unwrap();
    let o = spindle(&["sweep", s, "--out", clean.to_str().unwrap(), "--jobs", "2", "--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    let mut child = Command::new(env!("CARGO_BIN_EXE_spindle"))
        .args(["sweep", s, "--out", killed.to_str().unwrap(), "--jobs", "1", "--quiet"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // kill once two cases are complete (their rows written) and the sweep is not done
    let t0 = Instant::now();
    let rows = killed.join("rows");
    loop {
        let n = std::fs::read_dir(&rows)
            .map(|d| d.filter_map(|e| e.ok()).filter(|e| e.path().extension().is_some_and(|x| x == "json")).count())
            .unwrap_or(0);
        if n >= 2 || child.try_wait().unwrap().is_some() || t0.elapsed() > Duration::from_secs(300) {
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let _ = child.kill();
    let _ = child.wait();
    assert!(!killed.join("manifest.csv").exists(), "killed before the end");
    let o = spindle(&["sweep", s, "--out", killed.to_str().unwrap(), "--jobs", "2", "--quiet", "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["skipped"].as_u64().unwrap() >= 2, "{v}");
    assert_eq!(v["ran"].as_u64().unwrap() + v["skipped"].as_u64().unwrap(), 8, "{v}");
    for f in ["manifest.csv", "manifest.parquet"] {
        assert_eq!(std::fs::read(clean.join(f)).unwrap(), std::fs::read(killed.join(f)).unwrap(), "{f}");
    }
    std::fs::remove_dir_all(dir).unwrap();
}

/// SIGKILL in the middle of a case (its checkpoint saved, `--checkpoint-every 0.05`),
/// then a rerun: the case resumes from its checkpoint, and the manifest and signals are
/// those of an uninterrupted run, to the byte; no checkpoint is left.
#[test]
fn killed_case_resumes_from_its_checkpoint() {
    let dir = tmp("kill-mid-case");
    let text = eight_cases().replace("duration = 0.004", "duration = 0.3").replace(
        "values = [1000.0, 1200.0, 1400.0, 1600.0, 1800.0, 2000.0, 2200.0, 2400.0]",
        "values = [1000.0, 1500.0]",
    );
    let sweep = write_sweep(&dir, &text);
    let (clean, killed) = (dir.join("clean"), dir.join("killed"));
    let s = sweep.to_str().unwrap();
    let o =
        spindle(&["sweep", s, "--out", clean.to_str().unwrap(), "--jobs", "1", "--quiet", "--checkpoint-every", "0"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    let mut child = Command::new(env!("CARGO_BIN_EXE_spindle"))
        .args(["sweep", s, "--out", killed.to_str().unwrap(), "--jobs", "1", "--quiet", "--checkpoint-every", "0.05"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // kill once a checkpoint of the first case is there and has been saved again after
    // it (the case is mid-way), before that case's row
    let t0 = Instant::now();
    let cks = killed.join("checkpoints");
    let bins = || -> Vec<PathBuf> {
        std::fs::read_dir(&cks)
            .map(|d| {
                d.filter_map(|e| e.ok())
                    .map(|e| e.path())
                    .filter(|p| p.extension().is_some_and(|x| x == "bin"))
                    .collect()
            })
            .unwrap_or_default()
    };
    let mut seen = None;
    loop {
        if let Some(b) = bins().first() {
            let m = std::fs::metadata(b).and_then(|m| m.modified()).ok();
            match seen {
                None => seen = m,
                Some(first) if m.is_some_and(|m| m > first) => break,
                _ => {}
            }
        }
        if child.try_wait().unwrap().is_some() || t0.elapsed() > Duration::from_secs(300) {
            break;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let _ = child.kill();
    let _ = child.wait();
    assert!(!killed.join("manifest.csv").exists(), "killed before the end");
    assert!(!bins().is_empty(), "a checkpoint is left by the kill");
    let o = spindle(&["sweep", s, "--out", killed.to_str().unwrap(), "--jobs", "1", "--quiet", "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["resumed"].as_u64().unwrap() >= 1, "{v}");
    assert!(v["warnings"].as_array().unwrap().is_empty(), "{v}");
    for f in ["manifest.csv", "manifest.parquet"] {
        assert_eq!(std::fs::read(clean.join(f)).unwrap(), std::fs::read(killed.join(f)).unwrap(), "{f}");
    }
    for e in std::fs::read_dir(clean.join("cases")).unwrap() {
        let id = e.unwrap().file_name();
        for f in ["signals.csv", "signals.npy"] {
            let (a, b) = (clean.join("cases").join(&id).join(f), killed.join("cases").join(&id).join(f));
            assert!(std::fs::read(a).unwrap() == std::fs::read(b).unwrap(), "{id:?}/{f}");
        }
    }
    assert!(bins().is_empty(), "no checkpoint is left once the cases are complete");
    std::fs::remove_dir_all(dir).unwrap();
}

/// A case of a sweep equals the same case run by `spindle simulate` on its
/// `inputs/<id>/case.toml`, byte for byte (the sweep shares the preparation of cases
/// at one speed).
#[test]
fn sweep_case_equals_spindle_simulate() {
    let dir = tmp("vs-simulate");
    let text = eight_cases().replace(
        "field = \"speed_rpm\"\nvalues = [1000.0, 1200.0, 1400.0, 1600.0, 1800.0, 2000.0, 2200.0, 2400.0]",
        "field = \"defects[0].length\"\nvalues = [0.5e-3, 1e-3, 2e-3]",
    );
    assert!(text.contains("defects[0].length"));
    let sweep = write_sweep(&dir, &text);
    let out = dir.join("out");
    let o = spindle(&["sweep", sweep.to_str().unwrap(), "--out", out.to_str().unwrap(), "--jobs", "2", "--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let ids: Vec<_> = std::fs::read_dir(out.join("cases")).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(ids.len(), 3);
    for id in ids {
        let alone = dir.join("alone").join(&id);
        let case = out.join("inputs").join(&id).join("case.toml");
        let o = spindle(&["simulate", case.to_str().unwrap(), "--out", alone.to_str().unwrap()]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        for f in ["signals.csv", "signals.npy"] {
            let a = std::fs::read(alone.join(f)).unwrap();
            assert!(a == std::fs::read(out.join("cases").join(&id).join(f)).unwrap(), "{id:?}/{f}");
        }
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn bad_options_and_sweeps_are_refused() {
    let dir = tmp("bad");
    let sweep = write_sweep(&dir, &eight_cases());
    let s = sweep.to_str().unwrap();
    let out = dir.join("out");
    let o = out.to_str().unwrap();
    fails_with(&["sweep", s, "--out", o, "--shard", "2/2"], "--shard 2/2");
    fails_with(&["sweep", s, "--out", o, "--shard", "x"], "I/N");
    fails_with(&["sweep", s, "--out", o, "--checkpoint-every=-1"], "--checkpoint-every -1");
    fails_with(&["sweep", s, "--out", o, "--checkpoint-every", "inf"], "--checkpoint-every inf");
    fails_with(&["sweep", "no/such/sweep.toml", "--out", o], "no/such/sweep.toml");
    fails_with(&["sweep", s], "--out");
    let long = write_sweep(&dir.join("long"), &eight_cases().replace("duration = 0.004", "duration = 30.0"));
    fails_with(&["sweep", long.to_str().unwrap(), "--out", o], "--yes");
    let typo = write_sweep(&dir.join("typo"), &eight_cases().replace("field = \"speed_rpm\"", "field = \"speed\""));
    fails_with(&["sweep", typo.to_str().unwrap(), "--out", o], "speed");
    assert!(!out.exists(), "nothing is written before the checks pass");
    fails_with(&["sweep", "merge", dir.to_str().unwrap()], "no shard manifest");
    std::fs::remove_dir_all(dir).unwrap();
}
