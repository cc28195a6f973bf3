//! `spindle unbalance MODEL --at BEAM@X --me KG_M [--phase DEG] --speeds FROM:TO:N --probe BEAM@X:DIR [--probe ...] [--json] [--csv F] [--plot F.png]`.

use std::io::Write;

use anyhow::{Result, anyhow};
use serde::Serialize;

use super::campbell::parse_speeds;
use super::common::{emit, parse_probe};
use spindle_dynamics::analysis::{self, Unbalance};
use spindle_dynamics::catalogue::Catalogue;
use spindle_dynamics::model::Model;
use spindle_dynamics::system::SpindleSystem;

/// The phase convention, printed in the help, the JSON and the README.
pub const PHASE_CONVENTION: &str = "the unbalance force m e w^2 turns with the shaft: F_y = F cos(s w t + phase), \
F_z = F sin(s w t + phase) (s the model's spin_direction, w = 2 pi rpm / 60, phase from +y towards +z at t = 0); \
each probe moves as u(t) = amplitude cos(w t + phase_deg): below the first critical speed a probe at the unbalance \
along y has the unbalance's phase (spinning about +x), along z 90 degrees less";

/// Arguments of `spindle unbalance`.
#[derive(clap::Args)]
#[command(after_help = "Phase convention: the unbalance force m e w^2 turns with the shaft, F_y = F cos(s w t + \
phase), F_z = F sin(s w t + phase) (s = spin_direction, phase from +y towards +z at t = 0). A probe moves as \
u(t) = amplitude cos(w t + phase_deg), w = 2 pi rpm / 60.")]
pub struct Args {
    /// Model file and catalogue.
    #[command(flatten)]
    pub model: super::common::ModelArgs,
    /// Where the unbalance is, BEAM@X (X in m) on a rotating beam.
    #[arg(long)]
    pub at: String,
    /// Unbalance m e (kg m): mass times eccentricity, e.g. 1e-5 for 10 g mm.
    #[arg(long)]
    pub me: f64,
    /// Angular position of the unbalance at t = 0 (degrees, from +y towards +z).
    #[arg(long, default_value_t = 0.0)]
    pub phase: f64,
    /// Speed range (rpm): FROM:TO:COUNT evenly spaced speeds.
    #[arg(long, allow_hyphen_values = true)]
    pub speeds: String,
    /// Response point and direction, BEAM@X:DIR (DIR x, y, z, ry, rz); repeat for more.
    #[arg(long, required = true)]
    pub probe: Vec<String>,
    /// JSON output.
    #[arg(long, conflicts_with = "csv")]
    pub json: bool,
    /// Write a CSV table to this file (speed_rpm, then per probe amplitude, phase_deg,
    /// real, imag).
    #[arg(long)]
    pub csv: Option<std::path::PathBuf>,
    /// Draw amplitude (log) over phase against speed into this PNG file.
    #[arg(long)]
    pub plot: Option<std::path::PathBuf>,
}

/// One probe's response.
#[derive(Serialize)]
pub struct ProbeReport {
    /// Point and direction, BEAM@X:DIR.
    pub probe: String,
    /// Amplitude (m, rad for a rotation) at each speed.
    pub amplitude: Vec<f64>,
    /// Phase (degrees, in (-180, 180]) at each speed, see `phase_convention`.
    pub phase_deg: Vec<f64>,
    /// Complex amplitude, real part (m or rad).
    pub re: Vec<f64>,
    /// Complex amplitude, imaginary part.
    pub im: Vec<f64>,
    /// The largest amplitude and its speed (rpm).
    pub peak: (f64, f64),
}

/// The unbalance response document.
#[derive(Serialize)]
pub struct UnbalanceReport {
    /// Model file.
    pub model: String,
    /// Unbalance point.
    pub at: String,
    /// Unbalance m e (kg m).
    pub me_kg_m: f64,
    /// Unbalance angle at t = 0 (degrees).
    pub phase_deg: f64,
    /// How the phases are defined.
    pub phase_convention: &'static str,
    /// Speeds (rpm).
    pub speeds_rpm: Vec<f64>,
    /// Per probe.
    pub probes: Vec<ProbeReport>,
}

/// Computes the unbalance response.
pub fn report(args: &Args) -> Result<UnbalanceReport> {
    let (spec, cat) = args.model.load()?;
    report_model(args, &spec, &cat)
}

/// Computes the unbalance response of a loaded model (`args.model` names it in the
/// report).
pub fn report_model(args: &Args, spec: &Model, cat: &Catalogue) -> Result<UnbalanceReport> {
    let speeds = parse_speeds(&args.speeds)?;
    if !(args.me.is_finite() && args.me > 0.0) {
        return Err(anyhow!("--me {}: the unbalance m e must be finite and > 0 (kg m)", args.me));
    }
    if !args.phase.is_finite() {
        return Err(anyhow!("--phase {}: must be finite (degrees)", args.phase));
    }
    if args.probe.is_empty() {
        return Err(anyhow!("--probe: give at least one response point, BEAM@X:DIR (DIR x, y, z, ry, rz)"));
    }
    let at = spec.point(&args.at, "--at").map_err(|e| anyhow!(e))?;
    if !spec.rotating(at.beam) {
        return Err(anyhow!(
            "--at {}: beam `{}` does not rotate; an unbalance sits on a rotating beam",
            args.at,
            spec.beam_name(at.beam)
        ));
    }
    let probes = (args.probe.iter()).map(|p| parse_probe(spec, p, "--probe")).collect::<Result<Vec<_>>>()?;
    let mut extra: Vec<_> = probes.iter().map(|p| p.0).collect();
    extra.push(at);
    let mut sys = SpindleSystem::build(spec, cat, &extra)?;
    sys.check_speed(*speeds.last().unwrap_or(&0.0), "--speeds TO")?;
    let unb = Unbalance { at, me: args.me, phase: args.phase.to_radians() };
    let r = analysis::unbalance_response(&mut sys, &[unb], &speeds, &probes)?;
    let probes = (r.probes.into_iter().zip(&args.probe))
        .map(|(p, name)| {
            let k = (0..p.amplitude.len()).max_by(|&a, &b| p.amplitude[a].total_cmp(&p.amplitude[b])).unwrap_or(0);
            ProbeReport {
                probe: name.clone(),
                peak: (p.amplitude.get(k).copied().unwrap_or(0.0), speeds.get(k).copied().unwrap_or(0.0)),
                amplitude: p.amplitude,
                phase_deg: p.phase_deg,
                re: p.re,
                im: p.im,
            }
        })
        .collect();
    Ok(UnbalanceReport {
        model: args.model.model.display().to_string(),
        at: args.at.clone(),
        me_kg_m: args.me,
        phase_deg: args.phase,
        phase_convention: PHASE_CONVENTION,
        speeds_rpm: speeds,
        probes,
    })
}

/// Whether a probe is a rotation (its amplitude in rad).
fn is_rotation(p: &str) -> bool {
    p.ends_with(":ry") || p.ends_with(":rz")
}

/// Draws the Bode plot: amplitude (log) over phase against speed, one curve per probe.
pub fn plot(r: &UnbalanceReport, path: &std::path::Path) -> Result<()> {
    use spindle_plot::{Figure, Series};
    let title = format!("Unbalance response of {}: {} kg m at {} (amplitude)", r.model, r.me_kg_m, r.at);
    let title_p = format!("Unbalance response: phase of u = A cos(w t + phase), unbalance at {} deg", r.phase_deg);
    let unit = if r.probes.iter().any(|p| is_rotation(&p.probe)) { "amplitude (m or rad)" } else { "amplitude (m)" };
    spindle_plot::stacked_plot(
        path,
        &[
            Figure {
                title: &title,
                x_label: "speed (rpm)",
                y_label: unit,
                series: r
                    .probes
                    .iter()
                    .map(|p| Series { label: &p.probe, x: &r.speeds_rpm, y: &p.amplitude })
                    .collect(),
                markers: Vec::new(),
                log_y: true,
                x_range: None,
            },
            Figure {
                title: &title_p,
                x_label: "speed (rpm)",
                y_label: "phase (degrees)",
                series: r
                    .probes
                    .iter()
                    .map(|p| Series { label: &p.probe, x: &r.speeds_rpm, y: &p.phase_deg })
                    .collect(),
                markers: Vec::new(),
                log_y: false,
                x_range: None,
            },
        ],
    )?;
    Ok(())
}

/// The CSV table: `speed_rpm`, then per probe `PROBE amplitude`, `PROBE phase_deg`,
/// `PROBE re`, `PROBE im`.
pub fn csv(r: &UnbalanceReport) -> String {
    let mut s = String::from("speed_rpm");
    for p in &r.probes {
        for c in ["amplitude", "phase_deg", "re", "im"] {
            s.push_str(&format!(",{} {c}", p.probe));
        }
    }
    s.push('\n');
    for (k, n) in r.speeds_rpm.iter().enumerate() {
        s.push_str(&format!("{n}"));
        for p in &r.probes {
            s.push_str(&format!(",{:e},{},{:e},{:e}", p.amplitude[k], p.phase_deg[k], p.re[k], p.im[k]));
        }
        s.push('\n');
    }
    s
}

/// Runs `spindle unbalance`.
pub fn run(args: Args) -> Result<()> {
    let r = report(&args)?;
    if let Some(p) = &args.plot {
        plot(&r, p)?;
    }
    if let Some(p) = &args.csv {
        emit(&csv(&r), Some(p))?;
    }
    let mut o = super::common::stdout();
    if args.json {
        writeln!(o, "{}", serde_json::to_string_pretty(&r)?)?;
        o.flush()?;
        return Ok(());
    }
    writeln!(
        o,
        "{}: unbalance {} kg m at {}, {} deg; steady-state linear response about the static preloaded state",
        r.model, r.me_kg_m, r.at, r.phase_deg
    )?;
    let head: Vec<String> = r.probes.iter().map(|p| format!("{:>28}", format!("{} (m, deg)", p.probe))).collect();
    writeln!(o, "{:>11} {}", "speed (rpm)", head.join(" "))?;
    for (k, n) in r.speeds_rpm.iter().enumerate() {
        let cells: Vec<String> =
            r.probes.iter().map(|p| format!("{:>19.4e} {:>8.2}", p.amplitude[k], p.phase_deg[k])).collect();
        writeln!(o, "{n:>11.1} {}", cells.join(" "))?;
    }
    for p in &r.probes {
        writeln!(o, "largest amplitude at {}: {:.4e} at {:.1} rpm", p.probe, p.peak.0, p.peak.1)?;
    }
    writeln!(o, "phase: {PHASE_CONVENTION}")?;
    o.flush()?;
    Ok(())
}
