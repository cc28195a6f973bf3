//! `spindle modal MODEL [--speed RPM] [--modes N] [--json]`.

use std::io::Write;

use anyhow::Result;
use serde::Serialize;

use super::common::speed_of;
use spindle_dynamics::system::SpindleSystem;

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
    /// Whirl direction of each mode: "forward", "backward" or "mixed".
    pub whirl: Vec<String>,
    /// Undamped natural frequencies (Hz) of the non-rotating system, same bearing state.
    pub undamped_frequencies_hz: Vec<f64>,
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
    let (rpm, field) = speed_of(args.speed, &spec)?;
    if args.modes == 0 {
        anyhow::bail!("--modes 0: ask for at least one mode");
    }
    let mut sys = SpindleSystem::build(&spec, &cat, &[])?;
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
    Ok(ModalReport {
        model: args.model.model.display().to_string(),
        speed_rpm: rpm,
        frequencies_hz: cm.frequencies_hz.clone(),
        damping_ratios: cm.damping_ratios.clone(),
        whirl: cm.whirl.iter().map(|w| super::common::whirl_name(w).to_string()).collect(),
        undamped_frequencies_hz: rm.frequencies_hz.clone(),
        n_dof: sys.n_dof(),
        bearings,
    })
}

/// Runs `spindle modal`.
pub fn run(args: Args) -> Result<()> {
    let r = report(&args)?;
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
    writeln!(o, "{:>4} {:>12} {:>10} {:>9} {:>14}", "mode", "f (Hz)", "zeta", "whirl", "f0 (Hz, undamped)")?;
    for i in 0..r.frequencies_hz.len() {
        let f0 = r.undamped_frequencies_hz.get(i).copied().unwrap_or(f64::NAN);
        writeln!(
            o,
            "{:>4} {:>12.2} {:>10.4} {:>9} {:>14.2}",
            i + 1,
            r.frequencies_hz[i],
            r.damping_ratios[i],
            r.whirl[i],
            f0
        )?;
    }
    o.flush()?;
    Ok(())
}
