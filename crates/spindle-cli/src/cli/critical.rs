//! `spindle critical MODEL [--orders 1,2] [--max-rpm R] [--points N] [--modes N] [--json] [--plot F.png]`.

use std::io::Write;

use anyhow::{Result, anyhow};
use serde::Serialize;

use super::campbell::{LEGEND, parse_orders, plot_diagram, write_crossings};
use super::common::{MAX_CAMPBELL_SPEEDS, check_rpm};
use spindle_dynamics::analysis::{self, Campbell, CriticalSpeed};
use spindle_dynamics::catalogue::Catalogue;
use spindle_dynamics::model::Model;
use spindle_dynamics::system::SpindleSystem;

/// Arguments of `spindle critical`.
#[derive(clap::Args)]
pub struct Args {
    /// Model file and catalogue.
    #[command(flatten)]
    pub model: super::common::ModelArgs,
    /// Excitation orders (comma-separated; 1 = synchronous, e.g. unbalance).
    #[arg(long, default_value = "1")]
    pub orders: String,
    /// Highest speed searched (rpm); default the lowest limiting speed of the model's
    /// bearings (catalogue `limiting_speed_rpm`); required for a model without bearings.
    #[arg(long)]
    pub max_rpm: Option<f64>,
    /// Speeds of the search grid, evenly spaced from 0 to --max-rpm (each crossing is
    /// then refined between its two grid speeds).
    #[arg(long, default_value_t = 41)]
    pub points: usize,
    /// Number of modes tracked (by shape, from the lowest at 0 rpm).
    #[arg(long, default_value_t = 8)]
    pub modes: usize,
    /// JSON output.
    #[arg(long)]
    pub json: bool,
    /// Draw the undamped Campbell diagram with the order lines and the critical speeds
    /// into this PNG file.
    #[arg(long)]
    pub plot: Option<std::path::PathBuf>,
}

/// The critical speeds of a model.
#[derive(Serialize)]
pub struct CriticalReport {
    /// Model file.
    pub model: String,
    /// Excitation orders.
    pub orders: Vec<f64>,
    /// Highest speed searched (rpm).
    pub max_rpm: f64,
    /// Undamped critical speeds, ascending: where a tracked undamped mode's frequency
    /// equals `order x speed`, refined by Brent's method (rpm, Hz, whirl relative to
    /// the spin, kind, and the grid's linear interpolation for comparison).
    pub critical_speeds: Vec<CriticalSpeed>,
    /// The undamped Campbell diagram on the search grid (modes tracked by shape).
    pub campbell: Campbell,
}

/// The search range: `--max-rpm` or the bearings' lowest limiting speed.
fn max_rpm(args: &Args, sys: &SpindleSystem) -> Result<f64> {
    match args.max_rpm {
        Some(r) => {
            let r = check_rpm(r, "--max-rpm")?;
            if r == 0.0 {
                return Err(anyhow!("--max-rpm 0: give the highest speed to search (rpm, > 0)"));
            }
            sys.check_speed(r, "--max-rpm")?;
            Ok(r)
        }
        None => sys
            .bearings
            .iter()
            .map(|b| b.limiting_speed_rpm)
            .reduce(f64::min)
            .ok_or_else(|| anyhow!("the model has no bearings to take a limiting speed from: give --max-rpm RPM")),
    }
}

/// Computes the critical speeds.
pub fn report(args: &Args) -> Result<CriticalReport> {
    let (spec, cat) = args.model.load()?;
    report_model(args, &spec, &cat)
}

/// Computes the critical speeds of a loaded model (`args.model` names it in the report).
pub fn report_model(args: &Args, spec: &Model, cat: &Catalogue) -> Result<CriticalReport> {
    let orders = parse_orders(&args.orders)?;
    if orders.is_empty() {
        return Err(anyhow!("--orders {}: give at least one order, e.g. 1 or 1,2", args.orders));
    }
    if args.modes == 0 {
        anyhow::bail!("--modes 0: ask for at least one mode");
    }
    if !(3..=MAX_CAMPBELL_SPEEDS).contains(&args.points) {
        anyhow::bail!("--points {}: between 3 and {MAX_CAMPBELL_SPEEDS} grid speeds", args.points);
    }
    let mut sys = SpindleSystem::build(spec, cat, &[])?;
    let top = max_rpm(args, &sys)?;
    let grid: Vec<f64> = (0..args.points).map(|k| top * k as f64 / (args.points - 1) as f64).collect();
    let campbell = analysis::campbell_tracked(&mut sys, &grid, args.modes, false)?;
    let critical_speeds = analysis::crossings(&mut sys, &campbell, &orders)?;
    Ok(CriticalReport {
        model: args.model.model.display().to_string(),
        orders,
        max_rpm: top,
        critical_speeds,
        campbell,
    })
}

/// Draws the undamped diagram with the critical speeds marked.
pub fn plot(r: &CriticalReport, path: &std::path::Path) -> Result<()> {
    let title = format!("Undamped critical speeds of {} (modes tracked by shape)", r.model);
    plot_diagram(path, &title, &r.campbell, &r.orders, &r.critical_speeds)
}

/// Runs `spindle critical`.
pub fn run(args: Args) -> Result<()> {
    let r = report(&args)?;
    if let Some(p) = &args.plot {
        plot(&r, p)?;
    }
    let mut o = super::common::stdout();
    if args.json {
        writeln!(o, "{}", serde_json::to_string_pretty(&r)?)?;
        o.flush()?;
        return Ok(());
    }
    let ord: Vec<String> = r.orders.iter().map(|k| format!("{k}x")).collect();
    writeln!(
        o,
        "{}: undamped critical speeds for {} up to {:.0} rpm ({} modes tracked by shape over {} speeds, crossings refined by Brent's method)",
        r.model,
        ord.join(", "),
        r.max_rpm,
        r.campbell.tracks.len(),
        r.campbell.speeds_rpm.len()
    )?;
    if r.critical_speeds.is_empty() {
        writeln!(o, "  none in the speed range")?;
    } else {
        write_crossings(&mut o, &r.critical_speeds)?;
    }
    writeln!(o, "{LEGEND}")?;
    o.flush()?;
    Ok(())
}
