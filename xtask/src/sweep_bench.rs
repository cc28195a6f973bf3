//! `cargo xtask bench-sweep [--runs N] [--duration S] [--bin BIN] [--baseline BIN]`: the
//! scaling of `spindle sweep` (release binary, whole process) on two 16-case sweeps of
//! the paper's outer-race case: one at a single speed (16 defect lengths, one shared
//! preparation) and one over 16 speeds (a preparation per case). Each with `--jobs 1`
//! and `--jobs 2`, the median of N runs taken alternately, their ratio (target >= 1.8
//! on 2 cores), and the per-case overhead: the share of each case's wall time
//! (`rows/<id>.json`) that is not the time integration (`summary.json`'s `run_time_s`):
//! preparation, diagnosis and writing (target <= 5 %), as the mean over the cases (the
//! case that prepares a group of one speed carries that preparation: the amortised
//! figure) and as the median case's (one that uses a preparation made before it). `--baseline BIN` runs another
//! binary (an earlier revision) with `--jobs 1` back to back with this one, in the same
//! rounds, for an A/B comparison under the same load. `--bin BIN` skips the build.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use anyhow::{Context, Result, bail};

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) }
}

/// The two sweeps: (label, sweep text).
fn sweeps(root: &Path, duration: f64) -> Vec<(&'static str, String)> {
    let base = root.join("data/cases/outer-1mm.toml");
    let lengths: Vec<String> = (1..=16).map(|k| format!("{:e}", k as f64 * 0.125e-3)).collect();
    let speeds: Vec<String> = (0..16).map(|k| format!("{:.1}", 1000.0 + 100.0 * k as f64)).collect();
    vec![
        (
            "one speed, 16 defect lengths",
            format!(
                "name = \"bench: one speed\"\nbase = \"{}\"\nset = {{ duration = {duration} }}\n\
                 [[axes]]\nfield = \"defects[0].length\"\nvalues = [{}]\n",
                base.display(),
                lengths.join(", ")
            ),
        ),
        (
            "16 speeds",
            format!(
                "name = \"bench: 16 speeds\"\nbase = \"{}\"\nset = {{ duration = {duration} }}\n\
                 [[axes]]\nfield = \"speed_rpm\"\nvalues = [{}]\n",
                base.display(),
                speeds.join(", ")
            ),
        ),
    ]
}

/// One timed run into a fresh directory; returns the wall time (s) and the per-case
/// overhead fraction: its mean over the cases (the case that prepares a group carries
/// that preparation) and the median case's (a case that uses a preparation made before).
fn one_run(bin: &Path, sweep: &Path, out: &Path, jobs: usize) -> Result<(f64, (f64, f64))> {
    let _ = std::fs::remove_dir_all(out);
    let t0 = Instant::now();
    let st = Command::new(bin)
        .args(["sweep"])
        .arg(sweep)
        .arg("--out")
        .arg(out)
        .args(["--jobs", &jobs.to_string(), "--quiet"])
        .stdout(std::process::Stdio::null())
        .status()
        .with_context(|| format!("running {}", bin.display()))?;
    let wall = t0.elapsed().as_secs_f64();
    if !st.success() {
        bail!("{} sweep --jobs {jobs} failed ({st})", bin.display());
    }
    let mut fracs = Vec::new();
    for e in std::fs::read_dir(out.join("rows"))?.flatten() {
        let row: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(e.path())?)?;
        let id = row["id"].as_str().unwrap_or_default();
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("cases").join(id).join("summary.json"))?)?;
        let (case_s, run_s) = (row["wall_s"].as_f64().unwrap_or(0.0), summary["run_time_s"].as_f64().unwrap_or(0.0));
        if case_s > 0.0 {
            fracs.push((case_s - run_s) / case_s);
        }
    }
    let mean = fracs.iter().sum::<f64>() / fracs.len().max(1) as f64;
    Ok((wall, (mean, median(&mut fracs))))
}

/// Runs the benchmark and prints its table.
pub fn run(root: &Path, args: &[String]) -> Result<()> {
    let mut runs = 5;
    let mut duration = 0.2;
    let (mut bin, mut baseline): (Option<PathBuf>, Option<PathBuf>) = (None, None);
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--runs" => runs = it.next().and_then(|v| v.parse().ok()).context("--runs N")?,
            "--duration" => duration = it.next().and_then(|v| v.parse().ok()).context("--duration S")?,
            "--bin" => bin = Some(it.next().context("--bin BIN")?.into()),
            "--baseline" => baseline = Some(it.next().context("--baseline BIN")?.into()),
            other => bail!("bench-sweep: unknown argument {other}"),
        }
    }
    let bin = match bin {
        Some(b) => b,
        None => {
            let st = Command::new(env!("CARGO"))
                .current_dir(root)
                .args(["build", "--release", "-p", "spindle-cli"])
                .status()?;
            if !st.success() {
                bail!("cargo build --release -p spindle-cli failed");
            }
            root.join("target/release/spindle")
        }
    };
    let dir = std::env::temp_dir().join(format!("xtask-bench-sweep-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    println!("spindle sweep, 16 cases of {duration} s (outer-race case), release, {cores} cores, median of {runs}");
    if let Some(b) = &baseline {
        println!("baseline: {} (--jobs 1, run back to back with {})", b.display(), bin.display());
    }
    println!("| sweep | measure | target | measured |");
    println!("|---|---|---|---|");
    for (k, (label, text)) in sweeps(root, duration).into_iter().enumerate() {
        let sweep = dir.join(format!("sweep{k}.toml"));
        std::fs::write(&sweep, text)?;
        let (mut t1, mut t2, mut ov, mut ovm, mut tb, mut ovb) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for _ in 0..runs {
            if let Some(b) = &baseline {
                let (t, f) = one_run(b, &sweep, &dir.join("base"), 1)?;
                tb.push(t);
                ovb.push(f.0);
            }
            let (a, f1) = one_run(&bin, &sweep, &dir.join("j1"), 1)?;
            let (b, _) = one_run(&bin, &sweep, &dir.join("j2"), 2)?;
            t1.push(a);
            t2.push(b);
            ov.push(f1.0);
            ovm.push(f1.1);
        }
        let identical = std::fs::read(dir.join("j1/manifest.csv"))? == std::fs::read(dir.join("j2/manifest.csv"))?;
        let (m1, m2, mo, mom) = (median(&mut t1), median(&mut t2), median(&mut ov), median(&mut ovm));
        println!("| {label} | --jobs 1 wall time | | {m1:.2} s |");
        println!("| {label} | --jobs 2 wall time | | {m2:.2} s |");
        println!("| {label} | speed-up --jobs 2 / --jobs 1 | >= 1.8 | {:.2} |", m1 / m2);
        println!(
            "| {label} | per-case overhead (preparation, diagnosis, writing), mean over the cases | <= 5 % | {:.1} % |",
            100.0 * mo
        );
        println!(
            "| {label} | per-case overhead of the median case (the group's preparation made before it) | | {:.1} % |",
            100.0 * mom
        );
        if baseline.is_some() {
            let (mb, mob) = (median(&mut tb), median(&mut ovb));
            println!("| {label} | baseline --jobs 1 wall time | | {mb:.2} s |");
            println!("| {label} | baseline per-case overhead | | {:.1} % |", 100.0 * mob);
            let same = std::fs::read(dir.join("base/manifest.csv"))? == std::fs::read(dir.join("j1/manifest.csv"))?;
            println!("| {label} | manifest identical to the baseline's | yes | {} |", if same { "yes" } else { "NO" });
        }
        println!("| {label} | manifests identical across --jobs | yes | {} |", if identical { "yes" } else { "NO" });
    }
    std::fs::remove_dir_all(&dir).ok();
    Ok(())
}
