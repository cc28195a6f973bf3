//! `spindle static MODEL [--rpm R] [--json] [--plot F.png]`.

use std::io::Write;

use anyhow::Result;
use serde::Serialize;

use super::common::check_rpm;
use spindle_dynamics::analysis::{self, StaticDeflection};
use spindle_dynamics::system::SpindleSystem;

/// Arguments of `spindle static`.
#[derive(clap::Args)]
pub struct Args {
    /// Model file and catalogue.
    #[command(flatten)]
    pub model: super::common::ModelArgs,
    /// Speed (rpm; the Jones bearings' centrifugal ball loads depend on it); default
    /// the model's `speed_rpm`.
    #[arg(long)]
    pub rpm: Option<f64>,
    /// JSON output.
    #[arg(long)]
    pub json: bool,
    /// Draw the displacements along the beams (ux, uy, uz in um) into this PNG file.
    #[arg(long)]
    pub plot: Option<std::path::PathBuf>,
}

/// The static state document.
#[derive(Serialize)]
pub struct StaticReport {
    /// Model file.
    pub model: String,
    /// The loads of the state.
    pub loads: &'static str,
    /// Number of free DOFs.
    pub n_dof: usize,
    /// Shapes along every beam (m, rad) and bearing reactions (N, N m).
    #[serde(flatten)]
    pub state: StaticDeflection,
}

/// What loads the static state.
pub const LOADS: &str = "the preloads (rigid offsets and preload springs), for Jones bearings the speed's \
centrifugal and gyroscopic ball loads, and the weight of every mass under the model's `gravity` (if given)";

/// Computes the static state.
pub fn report(args: &Args) -> Result<StaticReport> {
    let (spec, cat) = args.model.load()?;
    let (rpm, field) = match args.rpm {
        Some(r) => (check_rpm(r, "--rpm")?, "--rpm"),
        None => (check_rpm(spec.spec.speed_rpm, "speed_rpm (model file)")?, "speed_rpm (model file)"),
    };
    let mut sys = SpindleSystem::build(&spec, &cat, &[])?;
    sys.check_speed(rpm, field)?;
    let state = analysis::static_deflection(&mut sys, rpm)?;
    Ok(StaticReport { model: args.model.model.display().to_string(), loads: LOADS, n_dof: sys.n_dof(), state })
}

/// Draws ux, uy, uz (um) along every beam against x (mm), the bearings marked.
pub fn plot(r: &StaticReport, path: &std::path::Path) -> Result<()> {
    use spindle_plot::{Figure, Series};
    let um = |v: &[f64]| v.iter().map(|u| u * 1e6).collect::<Vec<f64>>();
    let mut curves: Vec<(String, Vec<f64>, Vec<f64>)> = Vec::new();
    let peak = |v: &[f64]| v.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    let top = r.state.shapes.iter().map(|b| peak(&b.ux).max(peak(&b.uy)).max(peak(&b.uz))).fold(0.0, f64::max);
    for b in &r.state.shapes {
        let x: Vec<f64> = b.x.iter().map(|v| v * 1e3).collect();
        for (name, v) in [("ux", &b.ux), ("uy", &b.uy), ("uz", &b.uz)] {
            // components that stay at round-off of the largest are left out
            if peak(v) > 1e-9 * top || top == 0.0 {
                curves.push((format!("{} {name}", b.beam), x.clone(), um(v)));
            }
        }
    }
    let title = format!("Static deflection of {} at {} rpm (zero components not drawn)", r.model, r.state.speed_rpm);
    spindle_plot::line_plot(
        path,
        &Figure {
            title: &title,
            x_label: "x along the beam (mm)",
            y_label: "displacement (um)",
            series: curves.iter().map(|(l, x, y)| Series { label: l, x, y }).collect(),
            markers: Vec::new(),
            log_y: false,
            x_range: None,
        },
    )?;
    Ok(())
}

/// Runs `spindle static`.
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
    let s = &r.state;
    writeln!(
        o,
        "{}: static state at {} rpm ({} DOFs, {} Newton iterations)",
        r.model, s.speed_rpm, r.n_dof, s.iterations
    )?;
    writeln!(o, "loads: {}", r.loads)?;
    if s.bearings.is_empty() {
        writeln!(o, "no bearings (the model is held by springs)")?;
    } else {
        write_bearings(&mut o, s)?;
    }
    write_shapes(&mut o, s)
}

/// The bearing table of the text report.
fn write_bearings(o: &mut impl Write, s: &StaticDeflection) -> Result<()> {
    writeln!(o, "bearings (load the inner ring puts on the bearing; the reaction on the shaft is its opposite):")?;
    writeln!(
        o,
        "{:>8} {:>8} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>12} {:>12}",
        "bearing", "type", "Fx (N)", "Fy (N)", "Fz (N)", "My (N m)", "Mz (N m)", "dx (um)", "k_ax (N/m)", "k_rad (N/m)"
    )?;
    for b in &s.bearings {
        let f = b.force.map(|v| v + 0.0);
        writeln!(
            o,
            "{:>8} {:>8} {:>10.2} {:>10.3} {:>10.3} {:>10.4} {:>10.4} {:>10.3} {:>12.4e} {:>12.4e}",
            b.name,
            b.r#type,
            f[0],
            f[1],
            f[2],
            f[3],
            f[4],
            b.delta[0] * 1e6,
            b.k_axial_n_per_m,
            b.k_radial_n_per_m
        )?;
    }
    Ok(())
}

/// The largest displacements along every beam (the end of the text report).
fn write_shapes(o: &mut impl Write, s: &StaticDeflection) -> Result<()> {
    writeln!(o, "largest displacements along the beams:")?;
    for b in &s.shapes {
        let max = |v: &[f64]| v.iter().fold(0.0f64, |a, x| if x.abs() > a.abs() { *x } else { a });
        writeln!(
            o,
            "  {:<10} ux {:>10.4} um, uy {:>10.4} um, uz {:>10.4} um",
            b.beam,
            max(&b.ux) * 1e6,
            max(&b.uy) * 1e6,
            max(&b.uz) * 1e6
        )?;
    }
    o.flush()?;
    Ok(())
}
