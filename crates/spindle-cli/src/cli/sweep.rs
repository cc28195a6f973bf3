//! `spindle sweep SWEEP.toml --out DIR [--jobs N] [--shard I/N] [--checkpoint-every S] [--yes] [--quiet]` and
//! `spindle sweep merge DIR... [--out DIR]`.

use std::io::{IsTerminal, Write};
use std::path::PathBuf;

use anyhow::{Result, bail};
use serde::Serialize;

use super::common::load_catalogue;
use spindle_dynamics::simulate::DEFAULT_CHECKPOINT_EVERY_S;
use spindle_dynamics::sweep::{Progress, RunConfig, Shard, Sweep, merge, run_sweep_checkpointed};

/// A sweep integrating more time steps than this needs `--yes` (2e7 steps: 100 cases
/// of 0.2 s at dt = 10 us, some tens of core-minutes).
pub const MAX_UNCONFIRMED_STEPS: u64 = 20_000_000;

/// Arguments of `spindle sweep`.
#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct Args {
    /// `merge`: join the manifests of shards.
    #[command(subcommand)]
    pub command: Option<SweepCommand>,
    /// Run a sweep.
    #[command(flatten)]
    pub run: RunArgs,
}

/// Subcommands of `spindle sweep`.
#[derive(clap::Subcommand)]
pub enum SweepCommand {
    /// Join the shard manifests (manifest-I-of-N.parquet) of DIRs into one manifest.
    Merge(MergeArgs),
}

/// Arguments of `spindle sweep merge`.
#[derive(clap::Args)]
pub struct MergeArgs {
    /// Directories holding the shards' manifests (one shared directory, or one per shard).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Where to write manifest.parquet and manifest.csv (default: the first DIR).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Arguments of a sweep run.
#[derive(clap::Args)]
pub struct RunArgs {
    /// Sweep file (TOML; see data/sweeps/FORMAT.md).
    #[arg(required = true)]
    pub sweep: Option<PathBuf>,
    /// Output directory (cases/, inputs/, rows/, manifest.parquet, manifest.csv).
    #[arg(long, required = true)]
    pub out: Option<PathBuf>,
    /// Cases run at once (default: all cores).
    #[arg(long, default_value_t = 0)]
    pub jobs: usize,
    /// Run only every N-th case from the I-th (0-based), for batch schedulers.
    #[arg(long, default_value = "0/1")]
    pub shard: String,
    /// Run a sweep larger than the confirmation limit (2e7 time steps in all).
    #[arg(long)]
    pub yes: bool,
    /// Integrate the full FE model instead of the reduced-order model.
    #[arg(long)]
    pub full: bool,
    /// Wall time between two checkpoints of a running case (s; 0: none), in
    /// DIR/checkpoints/<id>.bin: a killed sweep resumes its cases where they were.
    #[arg(long, value_name = "SECONDS", default_value_t = DEFAULT_CHECKPOINT_EVERY_S)]
    pub checkpoint_every: f64,
    /// Extra bearing catalogue (TOML).
    #[arg(long)]
    pub catalogue: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Print the outcome as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// What a sweep run reports.
#[derive(Serialize, Debug, Clone)]
pub struct SweepReport {
    /// Sweep name.
    pub sweep: String,
    /// Cases in the whole sweep.
    pub cases: usize,
    /// This run's shard, `I/N`.
    pub shard: String,
    /// Cases of the shard.
    pub shard_cases: usize,
    /// Run now.
    pub ran: usize,
    /// Skipped (complete before).
    pub skipped: usize,
    /// Failed.
    pub failed: usize,
    /// Resumed from a checkpoint.
    pub resumed: usize,
    /// Warnings (checkpoints not used).
    pub warnings: Vec<String>,
    /// The failed cases: id and error.
    pub failures: Vec<(String, String)>,
    /// Manifest files.
    pub manifest: Vec<PathBuf>,
}

/// Runs the sweep without a progress display.
pub fn report(args: &RunArgs) -> Result<SweepReport> {
    execute(args, &|_| {})
}

fn execute(args: &RunArgs, progress: &(dyn Fn(Progress) + Sync)) -> Result<SweepReport> {
    let (Some(path), Some(out)) = (&args.sweep, &args.out) else { bail!("give the sweep file and --out DIR") };
    let shard: Shard = args.shard.parse().map_err(anyhow::Error::msg)?;
    let every = args.checkpoint_every;
    if !(every.is_finite() && every >= 0.0) {
        bail!("--checkpoint-every {every}: give a number of seconds >= 0 (0: no checkpoints)");
    }
    let sweep = Sweep::load(path)?;
    let steps = sweep.total_steps();
    if steps > MAX_UNCONFIRMED_STEPS && !args.yes {
        bail!(
            "{}: {} cases integrate {steps} time steps in all (limit {MAX_UNCONFIRMED_STEPS} without --yes); \
             check the durations and time steps, then add --yes",
            path.display(),
            sweep.cases.len()
        );
    }
    let cat = load_catalogue(args.catalogue.as_deref())?;
    let cfg = RunConfig { jobs: args.jobs, shard, full: args.full };
    let o = run_sweep_checkpointed(&sweep, out, &cat, &cfg, every, progress)?;
    let failures = (o.rows.iter().filter(|r| r.error.is_some()))
        .map(|r| (r.id.clone(), r.error.clone().unwrap_or_default()))
        .collect();
    Ok(SweepReport {
        sweep: sweep.name.clone(),
        cases: sweep.cases.len(),
        shard: format!("{}/{}", shard.index, shard.count),
        shard_cases: o.rows.len(),
        ran: o.ran,
        skipped: o.skipped,
        failed: o.failed,
        resumed: o.resumed,
        warnings: o.warnings,
        failures,
        manifest: o.manifest,
    })
}

fn progress_bar(quiet: bool) -> Option<indicatif::ProgressBar> {
    if quiet || !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = indicatif::ProgressBar::new(0);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:30} {pos}/{len} cases {msg} eta {eta}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    Some(bar)
}

/// Runs `spindle sweep`.
pub fn run(args: Args) -> Result<()> {
    if let Some(SweepCommand::Merge(m)) = args.command {
        let out = m.out.clone().unwrap_or_else(|| m.dirs[0].clone());
        let files = merge(&m.dirs, &out)?;
        let mut w = super::common::stdout();
        for f in files {
            writeln!(w, "wrote {}", f.display())?;
        }
        return Ok(());
    }
    let args = args.run;
    let bar = progress_bar(args.quiet);
    let start = std::time::Instant::now();
    let show = |p: Progress| {
        if let Some(b) = &bar {
            b.set_length(p.total as u64);
            b.set_position(p.finished as u64);
            let rate = p.finished as f64 / start.elapsed().as_secs_f64().max(1e-9);
            b.set_message(format!("({} failed, {} skipped, {rate:.2}/s)", p.failed, p.skipped));
        }
    };
    let r = execute(&args, &show)?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    for w in &r.warnings {
        eprintln!("warning: {w}");
    }
    let mut w = super::common::stdout();
    if args.json {
        writeln!(w, "{}", serde_json::to_string_pretty(&r)?)?;
        return Ok(());
    }
    writeln!(
        w,
        "{}: {} of {} cases (shard {}): {} run ({} resumed from a checkpoint), {} complete before, {} failed",
        if r.sweep.is_empty() { "sweep" } else { &r.sweep },
        r.shard_cases,
        r.cases,
        r.shard,
        r.ran,
        r.resumed,
        r.skipped,
        r.failed
    )?;
    for (id, e) in &r.failures {
        writeln!(w, "failed {id}: {e}")?;
    }
    for f in &r.manifest {
        writeln!(w, "wrote {}", f.display())?;
    }
    Ok(())
}
