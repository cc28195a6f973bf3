//! `spindle simulate CASE [--out DIR] [--duration S] [--dt S] [--full] [--quiet]`.

use std::io::IsTerminal;
use std::path::PathBuf;

use anyhow::Result;

use super::common::load_catalogue;
use serde::Serialize;
use spindle_dynamics::simulate::{CaseSpec, RunOptions, Simulation, Summary, write_outputs};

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
    /// Integrate the full FE model instead of the reduced-order (Craig-Bampton) model.
    #[arg(long)]
    pub full: bool,
    /// Extra bearing catalogue (TOML).
    #[arg(long)]
    pub catalogue: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Print the run's summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// What `spindle simulate --json` prints: the run's summary (as in `summary.json`) and
/// the files written.
#[derive(Serialize, Debug, Clone)]
pub struct SimulateReport {
    /// The summary.
    pub summary: Summary,
    /// The files written.
    pub files: Vec<PathBuf>,
}

/// Runs the case and writes its outputs, without a progress bar.
pub fn report(args: &Args) -> Result<SimulateReport> {
    execute(args, None)
}

/// Runs the case with an optional progress callback and writes its outputs; prints
/// the input warnings on stderr.
fn execute(args: &Args, progress: Option<Box<dyn FnMut(f64)>>) -> Result<SimulateReport> {
    let case = CaseSpec::load(&args.case)?;
    let cat = load_catalogue(args.catalogue.as_deref())?;
    let opts = RunOptions { duration: args.duration, dt: args.dt, full: args.full, ..Default::default() };
    let sim = Simulation::new(&case, &args.case, &cat, &opts)?;
    for w in sim.warnings() {
        eprintln!("warning: {w}");
    }
    let resp = sim.run(progress)?;
    let files = write_outputs(&resp, &args.out)?;
    Ok(SimulateReport { summary: resp.summary, files })
}

/// Runs `spindle simulate`.
pub fn run(args: Args) -> Result<()> {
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
    let r = execute(&args, progress)?;
    if args.json {
        use std::io::Write;
        let mut o = super::common::stdout();
        writeln!(o, "{}", serde_json::to_string_pretty(&r)?)?;
        o.flush()?;
    }
    let s = &r.summary;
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
        for f in &r.files {
            eprintln!("  wrote {}", f.display());
        }
    }
    Ok(())
}
