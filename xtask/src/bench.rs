//! `cargo xtask bench [--no-criterion] [--runs N] [CRITERION ARGS...]`: runs the
//! criterion benchmarks behind the performance targets, times the whole `spindle
//! simulate` process of the paper's outer-race case (release binary, reduced and
//! `--full`, median of N runs), and prints the table: target, measured, ratio, with the
//! machine's core count and the git revision.
//!
//! Criterion's estimates are read from `target/criterion/**/new/estimates.json` (the
//! median, ns), matched by the benchmark's `full_id` in `benchmark.json` beside it.

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use std::time::Instant;

use anyhow::{Context, Result, anyhow, bail};

/// One row of the table: what, its target and its measurement (s).
struct Line {
    what: String,
    target_s: f64,
    measured_s: Option<f64>,
    note: String,
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) }
}

/// The median (s) of the criterion benchmark `full_id`, if it has been run.
fn criterion_median(root: &Path, full_id: &str) -> Result<Option<f64>> {
    let dir = root.join("target/criterion");
    let mut stack = vec![dir];
    while let Some(d) = stack.pop() {
        let Ok(rd) = std::fs::read_dir(&d) else { continue };
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.file_name().is_some_and(|n| n == "benchmark.json")
                && p.parent().is_some_and(|q| q.ends_with("new"))
            {
                let text = std::fs::read_to_string(&p).with_context(|| format!("reading {}", p.display()))?;
                let b: serde_json::Value = serde_json::from_str(&text)?;
                if b["full_id"].as_str() == Some(full_id) {
                    let est = p.with_file_name("estimates.json");
                    let e: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&est)?)?;
                    let ns = e["median"]["point_estimate"]
                        .as_f64()
                        .ok_or_else(|| anyhow!("{}: no median.point_estimate", est.display()))?;
                    return Ok(Some(ns * 1e-9));
                }
            }
        }
    }
    Ok(None)
}

/// Median wall time (s) of `runs` runs of the release `spindle simulate` on the
/// outer-race case for 0.2 s, with `extra` arguments.
fn process_time(root: &Path, runs: usize, extra: &[&str]) -> Result<f64> {
    let bin = root.join("target/release/spindle");
    let out = std::env::temp_dir().join(format!("xtask-bench-{}", std::process::id()));
    let mut times = Vec::with_capacity(runs);
    for _ in 0..runs {
        let t0 = Instant::now();
        let st = Command::new(&bin)
            .current_dir(root)
            .args(["simulate", "data/cases/outer-1mm.toml", "--duration", "0.2", "--quiet", "--out"])
            .arg(&out)
            .args(extra)
            .status()
            .with_context(|| format!("running {}", bin.display()))?;
        times.push(t0.elapsed().as_secs_f64());
        if !st.success() {
            bail!("spindle simulate {extra:?} failed ({st})");
        }
    }
    std::fs::remove_dir_all(&out).ok();
    Ok(median(&mut times))
}

fn git_revision(root: &Path) -> String {
    Command::new("git")
        .current_dir(root)
        .args(["describe", "--always", "--dirty"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map_or_else(|| "unknown".into(), |o| String::from_utf8_lossy(&o.stdout).trim().to_string())
}

fn fmt_time(s: f64) -> String {
    if s >= 1.0 {
        format!("{s:.2} s")
    } else if s >= 1e-3 {
        format!("{:.1} ms", s * 1e3)
    } else if s >= 1e-6 {
        format!("{:.2} us", s * 1e6)
    } else {
        format!("{:.0} ns", s * 1e9)
    }
}

/// Runs the benchmarks and prints the table.
pub fn run(root: PathBuf, args: &[String]) -> ExitCode {
    match run_inner(&root, args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run_inner(root: &Path, args: &[String]) -> Result<()> {
    let mut criterion = true;
    let mut runs = 5usize;
    let mut pass = Vec::new();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--no-criterion" => criterion = false,
            "--runs" => {
                let v = it.next().ok_or_else(|| anyhow!("--runs needs a number"))?;
                runs = v.parse().map_err(|_| anyhow!("--runs = {v} must be a positive integer"))?;
                if runs == 0 {
                    bail!("--runs = 0 must be >= 1");
                }
            }
            _ => pass.push(a.clone()),
        }
    }
    let cargo = env!("CARGO");
    if criterion {
        for bench in ["spindle", "bearing", "fe", "modal"] {
            let st = Command::new(cargo)
                .current_dir(root)
                .args(["bench", "-p", "spindle-benches", "--bench", bench, "--"])
                .args(&pass)
                .status()
                .context("running cargo bench")?;
            if !st.success() {
                bail!("cargo bench --bench {bench} failed ({st})");
            }
        }
    }
    let st = Command::new(cargo)
        .current_dir(root)
        .args(["build", "--release", "-p", "spindle-cli"])
        .status()
        .context("building the release binary")?;
    if !st.success() {
        bail!("cargo build --release -p spindle-cli failed ({st})");
    }
    let reduced = process_time(root, runs, &[])?;
    let full = process_time(root, runs, &["--full"])?;
    let crit = |id: &str| criterion_median(root, id);
    let step_red = crit("simulate/outer_1mm_step_dt10us")?;
    let step_full = crit("simulate/outer_1mm_step_dt10us_full")?;
    let step_map = crit("simulate/outer_1mm_step_dt10us_step_map")?;
    let modal_run = crit("linear/spindle_200dof_20000_steps_modal")?;
    let modal_prep = crit("linear/spindle_200dof_modal_prepare")?;
    let lines = vec![
        Line {
            what: "outer-race case, 0.2 s, whole `spindle simulate` process (reduced)".into(),
            target_s: 0.2,
            measured_s: Some(reduced),
            note: format!("median of {runs} runs"),
        },
        Line {
            what: "outer-race case, 0.2 s, whole process, --full".into(),
            target_s: 0.2,
            measured_s: Some(full),
            note: format!("median of {runs} runs"),
        },
        Line {
            what: "outer-race case, one step (reduced, modal recurrence)".into(),
            target_s: 10e-6,
            measured_s: step_red,
            note: "criterion simulate/outer_1mm_step_dt10us".into(),
        },
        Line {
            what: "outer-race case, one step (reduced, dense step map)".into(),
            target_s: 10e-6,
            measured_s: step_map,
            note: "criterion simulate/outer_1mm_step_dt10us_step_map".into(),
        },
        Line {
            what: "outer-race case, one step (--full)".into(),
            target_s: 10e-6,
            measured_s: step_full,
            note: "criterion simulate/outer_1mm_step_dt10us_full".into(),
        },
        Line {
            what: "linear 200-DOF spindle, 20 000 steps".into(),
            target_s: 25e-3,
            measured_s: crit("linear/spindle_200dof_20000_steps")?,
            note: "criterion linear/spindle_200dof_20000_steps (sparse integrator)".into(),
        },
        Line {
            what: "linear 200-DOF spindle, 20 000 steps, diagonalised recurrence, stepping alone".into(),
            target_s: 25e-3,
            measured_s: modal_run,
            note: "criterion linear/spindle_200dof_20000_steps_modal".into(),
        },
        Line {
            // the honest total of the modal path: its eigen-decomposition is paid once per
            // model and speed, so it counts against the target as well
            what: "linear 200-DOF spindle, 20 000 steps, diagonalised recurrence with its preparation".into(),
            target_s: 25e-3,
            measured_s: modal_run.zip(modal_prep).map(|(r, p)| r + p),
            note: "sum of linear/spindle_200dof_20000_steps_modal and linear/spindle_200dof_modal_prepare".into(),
        },
        Line {
            what: "bearing state, B7010C (21 balls) warm-started".into(),
            target_s: 2e-6,
            measured_s: crit("state/B7010C 12000 rpm warm, healthy")?,
            note: "criterion state/B7010C 12000 rpm warm, healthy (CPU time)".into(),
        },
        Line {
            what: "modal analysis, reference spindle at 10 000 rpm, 10 modes".into(),
            target_s: 20e-3,
            measured_s: crit("modal/reference_10000rpm_10_modes")?,
            note: "criterion modal/reference_10000rpm_10_modes".into(),
        },
    ];
    let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
    println!("\nrevision {}, {cores} cores\n", git_revision(root));
    println!("| benchmark | target | measured | ratio | source |");
    println!("|---|---|---|---|---|");
    for l in &lines {
        let (m, r) = match l.measured_s {
            Some(m) => (fmt_time(m), format!("{:.2}", m / l.target_s)),
            None => ("not run".into(), "-".into()),
        };
        println!("| {} | {} | {m} | {r} | {} |", l.what, fmt_time(l.target_s), l.note);
    }
    Ok(())
}
