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

#[test]
fn bad_options_and_sweeps_are_refused() {
    let dir = tmp("bad");
    let sweep = write_sweep(&dir, &eight_cases());
    let s = sweep.to_str().unwrap();
    let out = dir.join("out");
    let o = out.to_str().unwrap();
    fails_with(&["sweep", s, "--out", o, "--shard", "2/2"], "--shard 2/2");
    fails_with(&["sweep", s, "--out", o, "--shard", "x"], "I/N");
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
