//! `cargo xtask bench-sweep [--runs N] [--duration S]`: the scaling of `spindle sweep`
//! (release binary, whole process): a 16-case grid on the paper's outer-race case (four
//! speeds x four defect lengths) with `--jobs 1` and with `--jobs 2`, each the median
//! of N runs taken alternately, their ratio (target >= 1.8 on 2 cores), and the per-case
//! overhead: the share of each case's wall time (`rows/<id>.json`) that is not the time
//! integration (`summary.json`'s `run_time_s`): preparation, diagnosis and writing
//! (target <= 5 %).

use std::path::Path;
use std::process::Command;
use std::time::Instant;

use anyhow::{Context, Result, bail};

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) }
}

fn sweep_text(root: &Path, duration: f64) -> String {
    format!(
        "name = \"bench: 16 cases\"\nbase = \"{}\"\nset = {{ duration = {duration} }}\n\
         [[axes]]\nfield = \"speed_rpm\"\nvalues = [1000.0, 1500.0, 2000.0, 2500.0]\n\
         [[axes]]\nfield = \"defects[0].length\"\nvalues = [0.5e-3, 1.0e-3, 1.5e-3, 2.0e-3]\n",
        root.join("data/cases/outer-1mm.toml").display()
    )
}

/// One timed run into a fresh directory; returns the wall time (s) and the mean
/// per-case overhead fraction.
fn one_run(bin: &Path, sweep: &Path, out: &Path, jobs: usize) -> Result<(f64, f64)> {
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
        bail!("spindle sweep --jobs {jobs} failed ({st})");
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
    Ok((wall, fracs.iter().sum::<f64>() / fracs.len().max(1) as f64))
}

/// Runs the benchmark and prints its table.
pub fn run(root: &Path, args: &[String]) -> Result<()> {
    let mut runs = 3;
    let mut duration = 0.2;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--runs" => runs = it.next().and_then(|v| v.parse().ok()).context("--runs N")?,
            "--duration" => duration = it.next().and_then(|v| v.parse().ok()).context("--duration S")?,
            other => bail!("bench-sweep: unknown argument {other}"),
        }
    }
    let st =
        Command::new(env!("CARGO")).current_dir(root).args(["build", "--release", "-p", "spindle-cli"]).status()?;
    if !st.success() {
        bail!("cargo build --release -p spindle-cli failed");
    }
    let bin = root.join("target/release/spindle");
    let dir = std::env::temp_dir().join(format!("xtask-bench-sweep-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let sweep = dir.join("sweep.toml");
    std::fs::write(&sweep, sweep_text(root, duration))?;
    let (mut t1, mut t2, mut ov) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..runs {
        let (a, f1) = one_run(&bin, &sweep, &dir.join("j1"), 1)?;
        let (b, _) = one_run(&bin, &sweep, &dir.join("j2"), 2)?;
        t1.push(a);
        t2.push(b);
        ov.push(f1);
    }
    let identical = std::fs::read(dir.join("j1/manifest.csv"))? == std::fs::read(dir.join("j2/manifest.csv"))?;
    let (m1, m2, mo) = (median(&mut t1), median(&mut t2), median(&mut ov));
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    println!("spindle sweep, 16 cases of {duration} s (outer-race case), release, {cores} cores, median of {runs}");
    println!("| measure | target | measured |");
    println!("|---|---|---|");
    println!("| --jobs 1 wall time | | {m1:.2} s |");
    println!("| --jobs 2 wall time | | {m2:.2} s |");
    println!("| speed-up --jobs 2 / --jobs 1 | >= 1.8 | {:.2} |", m1 / m2);
    println!("| per-case overhead (preparation, diagnosis, writing) | <= 5 % | {:.1} % |", 100.0 * mo);
    println!("| manifests identical across --jobs | yes | {} |", if identical { "yes" } else { "NO" });
    std::fs::remove_dir_all(&dir).ok();
    Ok(())
}
