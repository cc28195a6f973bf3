//! `spindle simulate CASE [--out DIR] [--duration S] [--dt S] [--full] [--quiet]
//! [--plot FILE]`.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use anyhow::{Result, anyhow};

use super::common::load_catalogue;
use bearing_jones::Race;
use serde::Serialize;
use spindle_dynamics::simulate::{CaseSpec, Response, RunOptions, Simulation, Summary, write_outputs};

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
    /// Draw the time traces, the orbit of the first output point and a bearing's
    /// stiffness history into this figure (.png or .svg).
    #[arg(long)]
    pub plot: Option<PathBuf>,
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
    if let Some(p) = &args.plot {
        check_plot_outside(p, &args.out)?;
        spindle_plot::check_path(p)?;
    }
    let case = CaseSpec::load(&args.case)?;
    if args.plot.is_some() {
        check_drawable(&case)?;
    }
    let cat = load_catalogue(args.catalogue.as_deref())?;
    let opts = RunOptions { duration: args.duration, dt: args.dt, full: args.full, ..Default::default() };
    let sim = Simulation::new(&case, &args.case, &cat, &opts)?;
    for w in sim.warnings() {
        eprintln!("warning: {w}");
    }
    let resp = sim.run(progress)?;
    let mut files = write_outputs(&resp, &args.out)?;
    if let Some(p) = &args.plot {
        plot(&resp, &case, p)?;
        files.push(p.clone());
    }
    Ok(SimulateReport { summary: resp.summary, files })
}

/// Refuses `--plot` for a case that records nothing it draws (no translational output,
/// no stiffness history), before the run.
fn check_drawable(case: &CaseSpec) -> Result<()> {
    use fe_core::Dof;
    let translational =
        case.outputs.iter().any(|o| o.directions.iter().any(|d| matches!(d, Dof::Ux | Dof::Uy | Dof::Uz)));
    if translational || !case.stiffness_history.is_empty() {
        Ok(())
    } else {
        Err(anyhow!(
            "--plot: the case records no translational output (`[[outputs]]` directions x, y, z) and no `stiffness_history`: nothing to draw"
        ))
    }
}

/// Refuses a figure inside the output directory: `simulate` replaces that directory as
/// a whole and refuses one holding other files, so the next run would fail.
fn check_plot_outside(plot: &Path, out: &Path) -> Result<()> {
    let norm = |p: &Path| -> PathBuf {
        let a = std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
        a.components().filter(|c| !matches!(c, std::path::Component::CurDir)).collect()
    };
    let dir = plot.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    if norm(dir).starts_with(norm(out)) {
        return Err(anyhow!(
            "--plot {}: inside the output directory --out {}, which simulate replaces as a whole; write the figure elsewhere",
            plot.display(),
            out.display()
        ));
    }
    Ok(())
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

/// Most curves in a time-trace panel.
const MAX_TRACES: usize = 4;
/// Most periods of the marked defect frequency shown in the stiffness panel: a longer
/// record shows its last ones, so that single passages stay visible.
const MAX_PERIODS: f64 = 15.0;

/// A column name `POINT:DIR:KIND` split into its point, direction and kind.
fn split_column(c: &str) -> Option<(&str, &str, &str)> {
    let mut it = c.rsplitn(3, ':');
    let (kind, dir, point) = (it.next()?, it.next()?, it.next()?);
    Some((point, dir, kind))
}

/// The translational output columns of one kind (`disp`, `acc`), at most [`MAX_TRACES`],
/// each scaled by `scale`.
fn traces(resp: &Response, kind: &str, scale: f64) -> Vec<(String, Vec<f64>)> {
    resp.columns
        .iter()
        .filter(|c| split_column(c).is_some_and(|(_, d, k)| k == kind && matches!(d, "x" | "y" | "z")))
        .take(MAX_TRACES)
        .filter_map(|c| Some((c.clone(), resp.column(c)?.iter().map(|v| v * scale).collect())))
        .collect()
}

/// The time (s) of a minimum of the component of `k(t)` at `f` (Hz): with
/// `A e^{i theta} = sum (k - mean) e^{i 2 pi f t}`, that component is
/// `|A| cos(2 pi f t - theta)`, smallest at `t = (theta + pi) / (2 pi f)`; returned in
/// `[t_0, t_0 + 1/f)`. A dip repeating at period `1/f` lies on these minima.
pub fn dip_phase(t: &[f64], k: &[f64], f: f64) -> f64 {
    let mean = k.iter().sum::<f64>() / k.len().max(1) as f64;
    let w = 2.0 * std::f64::consts::PI * f;
    let (re, im) = t.iter().zip(k).fold((0.0, 0.0), |(re, im), (t, k)| {
        let (s, c) = (w * t).sin_cos();
        (re + (k - mean) * c, im + (k - mean) * s)
    });
    let t0 = t.first().copied().unwrap_or(0.0);
    let tmin = (im.atan2(re) + std::f64::consts::PI) / w;
    t0 + (tmin - t0).rem_euclid(1.0 / f)
}

/// The stiffness panels' data: the first `BEARING:kyy` column (N/um), and one panel per
/// defect family of that bearing, BPFO (an outer-race defect, or no defect: the balls'
/// passage) and BPFI (an inner-race defect), each showing at most [`MAX_PERIODS`] of its
/// periods (the last ones) with a marker line every period, on the minima of the
/// stiffness's component at that frequency.
fn stiffness_panels(resp: &Response, case: &CaseSpec, t: &[f64]) -> Vec<StiffnessPanel> {
    let Some(col) = resp.columns.iter().find(|c| c.ends_with(":kyy")) else { return Vec::new() };
    let bearing = col.trim_end_matches(":kyy").to_string();
    let Some(k) = resp.column(col).map(|k| k.iter().map(|v| v * 1e-6).collect::<Vec<f64>>()) else {
        return Vec::new();
    };
    let Some(ff) = resp.summary.bearing_frequencies_hz.iter().find(|(n, _)| *n == bearing).map(|(_, f)| *f) else {
        return Vec::new();
    };
    let races: Vec<Race> = case.defects.iter().filter(|d| d.bearing == bearing).map(|d| d.race).collect();
    let mut families = Vec::new();
    if races.is_empty() || races.contains(&Race::Outer) {
        families.push(("BPFO", ff.bpfo));
    }
    if races.contains(&Race::Inner) {
        families.push(("BPFI", ff.bpfi));
    }
    let (Some(&t0), Some(&t1)) = (t.first(), t.last()) else { return Vec::new() };
    let mut out = Vec::new();
    for (name, f) in families.into_iter().filter(|f| f.1 > 0.0 && f.1.is_finite()) {
        let from = (t1 - MAX_PERIODS / f).max(t0);
        let i0 = t.partition_point(|&v| v < from);
        let first = dip_phase(&t[i0..], &k[i0..], f);
        let n = ((t1 - first) * f).floor().max(0.0) as usize;
        let markers = (0..=n)
            .map(|j| {
                (first + j as f64 / f, if j == 0 { format!("1/{name} = {:.2} ms", 1e3 / f) } else { String::new() })
            })
            .collect();
        let title = format!(
            "{bearing}: radial stiffness k_yy{}, a line every 1/{name}",
            if from > t0 { format!(", last {MAX_PERIODS:.0} periods") } else { String::new() },
        );
        out.push(StiffnessPanel { title, label: format!("{bearing} k_yy"), k: k.clone(), window: (from, t1), markers });
    }
    out
}

/// What [`stiffness_panels`] gives.
struct StiffnessPanel {
    title: String,
    label: String,
    /// Stiffness (N/um).
    k: Vec<f64>,
    /// Shown time window (s).
    window: (f64, f64),
    markers: Vec<(f64, String)>,
}

/// Draws the run into `path`: the translational accelerations (m/s^2) and displacements
/// (um) of the output points against time, the orbit (z against y, um, equal scales) of
/// the first point with both, and the first recorded bearing stiffness with the periods
/// of its defect frequencies marked, a panel per frequency.
pub fn plot(resp: &Response, case: &CaseSpec, path: &Path) -> Result<()> {
    use spindle_plot::{Figure, Panel, Series};
    let t = resp.column("t").ok_or_else(|| anyhow!("the signal table has no `t` column"))?;
    let acc = traces(resp, "acc", 1.0);
    let disp = traces(resp, "disp", 1e6);
    let name = if case.name.is_empty() { case.model.clone() } else { case.name.clone() };
    let titles = [format!("{name}: accelerations"), format!("{name}: displacements")];
    let mut panels: Vec<Panel> = Vec::new();
    for ((cols, title), y_label) in
        [&acc, &disp].into_iter().zip(&titles).zip(["acceleration (m/s^2)", "displacement (um)"])
    {
        if cols.is_empty() {
            continue;
        }
        let series = cols.iter().map(|(l, v)| Series { label: l, x: &t, y: v }).collect();
        panels.push(Panel::Lines(Figure::new(title, "time (s)", y_label, series)));
    }
    let orbit = disp.iter().find_map(|(c, y)| {
        let (p, d, _) = split_column(c)?;
        let z = disp.iter().find(|(c2, _)| split_column(c2).is_some_and(|(p2, d2, _)| p2 == p && d2 == "z"))?;
        (d == "y").then(|| (format!("{name}: orbit of {p}, viewed from +x"), y, &z.1))
    });
    if let Some((title, y, z)) = &orbit {
        let series = vec![Series { label: "orbit", x: y, y: z }];
        panels.push(Panel::Orbit(Figure::new(title, "y displacement (um)", "z displacement (um)", series)));
    }
    let stiff = stiffness_panels(resp, case, &t);
    for s in &stiff {
        let series = vec![Series { label: &s.label, x: &t, y: &s.k }];
        panels.push(Panel::Lines(Figure {
            markers: s.markers.clone(),
            x_range: Some(s.window),
            ..Figure::new(&s.title, "time (s)", "stiffness (N/um)", series)
        }));
    }
    if panels.is_empty() {
        return Err(anyhow!("--plot: the case records no translational output and no stiffness history"));
    }
    spindle_plot::grid_plot(path, &panels, 2)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dip_phase_finds_a_periodic_dip() {
        // narrow dips (one sample wide) every 1/f from t = 3.3 ms, f = 150 Hz, sampled at
        // 50 kHz: the fundamental's minimum lies on them to within the half-sample step
        // of the dip position (10 us)
        let (fs, f, t0) = (50_000.0, 150.0, 3.3e-3);
        let t: Vec<f64> = (0..5000).map(|i| i as f64 / fs).collect();
        let k: Vec<f64> = t
            .iter()
            .map(|&t| {
                let ph = ((t - t0) * f).rem_euclid(1.0);
                if ph.min(1.0 - ph) * fs / f < 0.5 { 0.5 } else { 1.0 }
            })
            .collect();
        let d = dip_phase(&t, &k, f);
        assert!((d - t0).abs() < 1.5 / fs, "{d} vs {t0}");
    }
}
