//! `spindle modal MODEL [--speed RPM] [--modes N] [--json]`.

use std::io::Write;

use anyhow::Result;
use serde::Serialize;

use super::common::speed_of;
use spindle_dynamics::catalogue::Catalogue;
use spindle_dynamics::model::Model;
use spindle_dynamics::system::{BeamShape, ModeKind, SpindleSystem};

/// Arguments of `spindle modal`.
#[derive(clap::Args)]
pub struct Args {
    /// Model file and catalogue.
    #[command(flatten)]
    pub model: super::common::ModelArgs,
    /// Spindle speed (rpm); default: the model's `speed_rpm`.
    #[arg(long)]
    pub speed: Option<f64>,
    /// Number of modes to report.
    #[arg(long, default_value_t = 10)]
    pub modes: usize,
    /// JSON output.
    #[arg(long)]
    pub json: bool,
    /// Add each undamped mode's shape along every beam (x, ux, uy, uz, ry, rz) to the
    /// table and the JSON.
    #[arg(long)]
    pub shapes: bool,
    /// Draw the first mode shapes along the rotating beams into this PNG file.
    #[arg(long)]
    pub plot: Option<std::path::PathBuf>,
}

/// The JSON document of `spindle modal`.
#[derive(Serialize)]
pub struct ModalReport {
    /// Model file.
    pub model: String,
    /// Speed (rpm).
    pub speed_rpm: f64,
    /// Damped natural frequencies (Hz) of the gyroscopic system at the speed.
    pub frequencies_hz: Vec<f64>,
    /// Modal damping ratios (-).
    pub damping_ratios: Vec<f64>,
    /// Whirl of each mode relative to the spin direction: "forward" (with the spin),
    /// "backward", "mixed" (no dominant sense; always for an axial mode), or "none" at 0 rpm.
    pub whirl: Vec<String>,
    /// What each damped mode mostly moves: "lateral", "axial" or "tilt".
    pub kinds: Vec<ModeKind>,
    /// Undamped natural frequencies (Hz) of the non-rotating system, same bearing state.
    pub undamped_frequencies_hz: Vec<f64>,
    /// What each undamped mode mostly moves.
    pub undamped_kinds: Vec<ModeKind>,
    /// With `--shapes`: each undamped mode along every beam, scaled so that its largest
    /// translation is 1 (dimensionless; rotations in rad per unit of that translation,
    /// per metre).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub shapes: Vec<Vec<BeamShape>>,
    /// Number of free DOFs.
    pub n_dof: usize,
    /// Bearing states at the static preloaded equilibrium (Jones bearings only).
    pub bearings: Vec<BearingReport>,
}

/// One bearing in a report.
#[derive(Serialize)]
pub struct BearingReport {
    /// Name.
    pub name: String,
    /// Catalogue type.
    pub r#type: String,
    /// Load on the bearing (N, N m): Fx, Fy, Fz, My, Mz.
    pub force: [f64; 5],
    /// Radial stiffness k_yy (N/m).
    pub k_radial_n_per_m: f64,
    /// Axial stiffness k_xx (N/m).
    pub k_axial_n_per_m: f64,
}

/// Computes the modal report.
pub fn report(args: &Args) -> Result<ModalReport> {
    let (spec, cat) = args.model.load()?;
    report_model(args, &spec, &cat)
}

/// Computes the modal report of a loaded model (`args.model` names it in the report).
pub fn report_model(args: &Args, spec: &Model, cat: &Catalogue) -> Result<ModalReport> {
    let (rpm, field) = speed_of(args.speed, spec)?;
    if args.modes == 0 {
        anyhow::bail!("--modes 0: ask for at least one mode");
    }
    let mut sys = SpindleSystem::build(spec, cat, &[])?;
    sys.check_speed(rpm, field)?;
    let omega = sys.omega_from_rpm(rpm);
    let st = sys.linearise(omega)?;
    let bearings = match &st {
        Some(st) => sys
            .bearings
            .iter()
            .enumerate()
            .map(|(i, b)| BearingReport {
                name: b.name.clone(),
                r#type: b.type_name.clone(),
                force: st.forces[i],
                k_radial_n_per_m: st.stiffness[i][1][1],
                k_axial_n_per_m: st.stiffness[i][0][0],
            })
            .collect(),
        None => Vec::new(),
    };
    let cm = sys.complex_modes(omega, args.modes)?;
    let rm = sys.natural_modes(omega, args.modes)?;
    let n = sys.n_dof();
    let real_col = |k: usize| -> Vec<f64> { (0..n).map(|i| rm.shapes[(i, k)]).collect() };
    let kinds: Vec<ModeKind> = (0..cm.frequencies_hz.len())
        .map(|k| sys.mode_kind(&(0..n).map(|i| cm.shapes[(i, k)].norm()).collect::<Vec<f64>>()))
        .collect();
    let undamped_kinds = (0..rm.frequencies_hz.len()).map(|k| sys.mode_kind(&real_col(k))).collect();
    let shapes = if args.shapes || args.plot.is_some() {
        (0..rm.frequencies_hz.len()).map(|k| normalised(sys.shape_along_beams(&real_col(k)))).collect()
    } else {
        Vec::new()
    };
    let spin = spec.spec.spin_direction.sign();
    Ok(ModalReport {
        model: args.model.model.display().to_string(),
        speed_rpm: rpm,
        frequencies_hz: cm.frequencies_hz.clone(),
        damping_ratios: cm.damping_ratios.clone(),
        whirl: (cm.whirl.iter().zip(&kinds))
            .map(|(w, k)| spindle_dynamics::analysis::whirl_label(*w, *k, spin, rpm).to_string())
            .collect(),
        kinds,
        undamped_frequencies_hz: rm.frequencies_hz.clone(),
        undamped_kinds,
        shapes,
        n_dof: n,
        bearings,
    })
}

/// A shape scaled so that its largest translation over all beams is 1 and its sign
/// makes that translation positive.
fn normalised(mut b: Vec<BeamShape>) -> Vec<BeamShape> {
    let mut peak = 0.0f64;
    for s in &b {
        for v in s.ux.iter().chain(&s.uy).chain(&s.uz) {
            if v.abs() > peak.abs() {
                peak = *v;
            }
        }
    }
    if peak != 0.0 {
        for s in &mut b {
            for c in [&mut s.ux, &mut s.uy, &mut s.uz, &mut s.ry, &mut s.rz] {
                c.iter_mut().for_each(|v| *v /= peak);
            }
        }
    }
    b
}

/// One displacement component of a beam shape.
type Component = fn(&BeamShape) -> &Vec<f64>;

/// Draws the first (up to five distinct) undamped mode shapes along the shaft: the
/// dominant translation (uy, uz or ux, whichever moves most) against x, each scaled to
/// a largest value of 1 on the shaft. Of a pair of equal frequencies (the y and z
/// planes of a lateral mode) one is drawn, marked "pair".
pub fn plot(r: &ModalReport, path: &std::path::Path) -> Result<()> {
    let mut curves: Vec<(String, Vec<f64>, Vec<f64>)> = Vec::new();
    let f_of = |k: usize| r.undamped_frequencies_hz.get(k).copied().unwrap_or(f64::NAN);
    for (k, shape) in r.shapes.iter().enumerate() {
        // 1e-4: the two planes of a lateral mode agree to round-off in an isotropic
        // model; distinct modes of a spindle are percent apart
        if k > 0 && (f_of(k) - f_of(k - 1)).abs() <= 1e-4 * f_of(k) || curves.len() == 5 {
            continue;
        }
        let pair = (f_of(k + 1) - f_of(k)).abs() <= 1e-4 * f_of(k);
        let (mut x, mut y) = (Vec::new(), Vec::new());
        // the component with the largest excursion over all beams
        let amp =
            |f: fn(&BeamShape) -> &Vec<f64>| shape.iter().flat_map(|b| f(b).iter()).fold(0.0f64, |a, v| a.max(v.abs()));
        let comps: [(Component, &str); 3] = [(|b| &b.uy, "uy"), (|b| &b.uz, "uz"), (|b| &b.ux, "ux")];
        let (pick, name) = comps.iter().copied().max_by(|a, b| amp(a.0).total_cmp(&amp(b.0))).unwrap_or(comps[0]);
        for b in shape.iter().filter(|b| b.beam == "shaft" || shape.len() == 1) {
            x.extend(b.x.iter().map(|v| v * 1e3));
            y.extend(pick(b).iter().copied());
        }
        let peak = y.iter().fold(0.0f64, |a, v| if v.abs() > a.abs() { *v } else { a });
        if peak != 0.0 {
            y.iter_mut().for_each(|v| *v /= peak);
        }
        let f = f_of(k);
        let kind = r.undamped_kinds.get(k).map_or("", |k| match k {
            ModeKind::Lateral => "lateral",
            ModeKind::Axial => "axial",
            ModeKind::Tilt => "tilt",
        });
        let pair = if pair { ", pair" } else { "" };
        curves.push((format!("mode {}: {f:.1} Hz, {kind} ({name}{pair})", k + 1), x, y));
    }
    let title = format!("Undamped mode shapes along the shaft, {} at {} rpm bearing state", r.model, r.speed_rpm);
    spindle_plot::line_plot(
        path,
        &spindle_plot::Figure {
            title: &title,
            x_label: "x along the shaft (mm)",
            y_label: "displacement (normalised)",
            series: curves.iter().map(|(l, x, y)| spindle_plot::Series { label: l, x, y }).collect(),
            markers: Vec::new(),
            log_y: false,
            x_range: None,
        },
    )?;
    Ok(())
}

/// Runs `spindle modal`.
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
    writeln!(o, "{} at {} rpm ({} DOFs)", r.model, r.speed_rpm, r.n_dof)?;
    for b in &r.bearings {
        writeln!(
            o,
            "  bearing {} ({}): Fx = {:.1} N, k_radial = {:.3e} N/m, k_axial = {:.3e} N/m",
            b.name, b.r#type, b.force[0], b.k_radial_n_per_m, b.k_axial_n_per_m
        )?;
    }
    writeln!(
        o,
        "{:>4} {:>12} {:>10} {:>9} {:>8} {:>18} {:>8}",
        "mode", "f (Hz)", "zeta", "whirl", "kind", "f0 (Hz, undamped)", "kind0"
    )?;
    let name = |k: Option<&ModeKind>| match k {
        Some(ModeKind::Lateral) => "lateral",
        Some(ModeKind::Axial) => "axial",
        Some(ModeKind::Tilt) => "tilt",
        None => "-",
    };
    for i in 0..r.frequencies_hz.len() {
        let f0 = r.undamped_frequencies_hz.get(i).copied().unwrap_or(f64::NAN);
        writeln!(
            o,
            "{:>4} {:>12.2} {:>10.4} {:>9} {:>8} {:>18.2} {:>8}",
            i + 1,
            r.frequencies_hz[i],
            // below the printed resolution: 0, not -0.0000 (round-off of an undamped mode)
            if r.damping_ratios[i].abs() < 5e-5 { 0.0 } else { r.damping_ratios[i] },
            r.whirl[i],
            name(r.kinds.get(i)),
            f0,
            name(r.undamped_kinds.get(i))
        )?;
    }
    writeln!(o, "whirl relative to the spin: forward = with it, backward = against it; none at 0 rpm")?;
    for (k, shape) in r.shapes.iter().enumerate().filter(|_| args.shapes) {
        writeln!(
            o,
            "mode {} shape (undamped, {:.2} Hz; largest translation = 1):",
            k + 1,
            r.undamped_frequencies_hz[k]
        )?;
        for b in shape {
            writeln!(
                o,
                "  {:<10} {:>9} {:>9} {:>9} {:>9} {:>11} {:>11}",
                b.beam, "x (m)", "ux", "uy", "uz", "ry (1/m)", "rz (1/m)"
            )?;
            for j in 0..b.x.len() {
                writeln!(
                    o,
                    "  {:<10} {:>9.4} {:>9.4} {:>9.4} {:>9.4} {:>11.4} {:>11.4}",
                    "", b.x[j], b.ux[j], b.uy[j], b.uz[j], b.ry[j], b.rz[j]
                )?;
            }
        }
    }
    o.flush()?;
    Ok(())
}
