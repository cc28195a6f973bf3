//! `spindle simulate CASE [--out DIR] [--duration S] [--dt S] [--quiet]`.

use std::io::IsTerminal;
use std::path::PathBuf;

use anyhow::Result;

use super::common::load_catalogue;
use crate::simulate::{CaseSpec, RunOptions, Simulation, write_outputs};

/// Arguments of `spindle simulate`.
#[derive(clap::Args)]
pub struct Args {
    /// Case file (TOML; see data/cases/).
    pub case: PathBuf,
    /// Output directory (signals.csv, signals.npy, summary.json).
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Override the case's duration (s).
    #[arg(long)]
    pub duration: Option<f64>,
    /// Override the case's time step (s).
    #[arg(long)]
    pub dt: Option<f64>,
    /// Extra bearing catalogue (TOML).
    #[arg(long)]
    pub catalogue: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Runs `spindle simulate`.
pub fn run(args: Args) -> Result<()> {
    let case = CaseSpec::load(&args.case)?;
    let cat = load_catalogue(args.catalogue.as_deref())?;
    let show = !args.quiet && std::io::stderr().is_terminal();
    let progress: Option<Box<dyn FnMut(f64)>> = if show {
        let bar = indicatif::ProgressBar::new(1000);
        bar.set_style(
            indicatif::ProgressStyle::with_template("{spinner} [{elapsed_precise}] {bar:40} {percent}% eta {eta}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        Some(Box::new(move |f: f64| {
            bar.set_position((f * 1000.0) as u64);
            if f >= 1.0 {
                bar.finish_and_clear();
            }
        }))
    } else {
        None
    };
    let opts = RunOptions { duration: args.duration, dt: args.dt, progress: None };
    let sim = Simulation::new(&case, &args.case, &cat, &opts)?;
    for w in sim.warnings() {
        eprintln!("warning: {w}");
    }
    let resp = sim.run(progress)?;
    let files = write_outputs(&resp, &args.out)?;
    let s = &resp.summary;
    if !args.quiet {
        eprintln!(
            "{}: {} steps of {:.2e} s in {:.2} s (real-time factor {:.3}), {} Newton iterations (max {} per step)",
            if s.case.is_empty() { args.case.display().to_string() } else { s.case.clone() },
            s.steps,
            s.dt,
            s.run_time_s,
            s.real_time_factor,
            s.newton_iterations,
            s.max_newton_iterations
        );
        for f in files {
            eprintln!("  wrote {}", f.display());
        }
    }
    Ok(())
}
