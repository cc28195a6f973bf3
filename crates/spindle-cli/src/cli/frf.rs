//! `spindle frf MODEL --in BEAM@X:DIR --out BEAM@X:DIR [--fmax HZ] [--points N] [--json|--csv]`.

use std::io::Write;

use anyhow::{Result, bail};
use serde::Serialize;

use super::common::{MAX_FRF_POINTS, parse_probe, speed_of};
use spindle_dynamics::catalogue::Catalogue;
use spindle_dynamics::model::Model;
use spindle_dynamics::system::SpindleSystem;

/// Arguments of `spindle frf`.
#[derive(clap::Args)]
pub struct Args {
    /// Model file and catalogue.
    #[command(flatten)]
    pub model: super::common::ModelArgs,
    /// Excitation point and direction, BEAM@X:DIR (X in m; DIR x, y, z, ry, rz).
    #[arg(long = "in")]
    pub input: String,
    /// Response point and direction, BEAM@X:DIR.
    #[arg(long = "out")]
    pub output: String,
    /// Highest frequency (Hz).
    #[arg(long, default_value_t = 3000.0)]
    pub fmax: f64,
    /// Lowest frequency (Hz).
    #[arg(long, default_value_t = 1.0)]
    pub fmin: f64,
    /// Number of frequency points (evenly spaced).
    #[arg(long, default_value_t = 1500)]
    pub points: usize,
    /// Spindle speed (rpm); default: the model's `speed_rpm`.
    #[arg(long)]
    pub speed: Option<f64>,
    /// JSON output.
    #[arg(long, conflicts_with = "csv")]
    pub json: bool,
    /// CSV output (frequency_hz, magnitude, phase_rad, real, imag).
    #[arg(long)]
    pub csv: bool,
    /// Draw magnitude (log) over phase into this PNG file.
    #[arg(long)]
    pub plot: Option<std::path::PathBuf>,
}

/// The FRF document.
#[derive(Serialize)]
pub struct FrfReport {
    /// Model file.
    pub model: String,
    /// Input point and direction.
    pub input: String,
    /// Output point and direction.
    pub output: String,
    /// Speed (rpm).
    pub speed_rpm: f64,
    /// Frequency axis (Hz).
    pub frequency_hz: Vec<f64>,
    /// |H| (m/N for translations; rad/(N m) etc. for rotations).
    pub magnitude: Vec<f64>,
    /// Phase of H (rad).
    pub phase_rad: Vec<f64>,
    /// The largest magnitude peaks (local maxima), in decreasing magnitude: (Hz, |H|).
    pub peaks: Vec<(f64, f64)>,
}

/// Local maxima of `mag`, largest first.
pub fn peaks(f: &[f64], mag: &[f64], n: usize) -> Vec<(f64, f64)> {
    let mut p: Vec<(f64, f64)> = (1..mag.len().saturating_sub(1))
        .filter(|&i| mag[i] > mag[i - 1] && mag[i] >= mag[i + 1])
        .map(|i| (f[i], mag[i]))
        .collect();
    p.sort_by(|a, b| b.1.total_cmp(&a.1));
    p.truncate(n);
    p
}

/// Computes the FRF.
pub fn report(args: &Args) -> Result<FrfReport> {
    let (spec, cat) = args.model.load()?;
    report_model(args, &spec, &cat)
}

/// Computes the FRF of a loaded model (`args.model` names it in the report).
pub fn report_model(args: &Args, spec: &Model, cat: &Catalogue) -> Result<FrfReport> {
    let (rpm, field) = speed_of(args.speed, spec)?;
    if !(args.fmax.is_finite() && args.fmin.is_finite() && args.fmin >= 0.0 && args.fmax > args.fmin) {
        bail!("--fmin {} --fmax {}: need finite 0 <= fmin < fmax (Hz)", args.fmin, args.fmax);
    }
    if args.points < 2 {
        bail!("--points {}: need at least 2", args.points);
    }
    if args.points > MAX_FRF_POINTS {
        bail!("--points {}: at most {MAX_FRF_POINTS} frequency points", args.points);
    }
    let (pi, di) = parse_probe(spec, &args.input, "--in")?;
    let (po, do_) = parse_probe(spec, &args.output, "--out")?;
    let mut sys = SpindleSystem::build(spec, cat, &[pi, po])?;
    sys.check_speed(rpm, field)?;
    let (i, o) = (sys.dof(&pi, di)?, sys.dof(&po, do_)?);
    let omega = sys.omega_from_rpm(rpm);
    let f: Vec<f64> =
        (0..args.points).map(|k| args.fmin + (args.fmax - args.fmin) * k as f64 / (args.points - 1) as f64).collect();
    let h = sys.receptance(omega, i, o, &f)?;
    let magnitude: Vec<f64> = h.iter().map(|z| z.norm()).collect();
    let phase_rad: Vec<f64> = h.iter().map(|z| z.im.atan2(z.re)).collect();
    if magnitude.iter().any(|v| !v.is_finite()) {
        bail!("the FRF is not finite (a resonance exactly on an undamped mode?)");
    }
    Ok(FrfReport {
        model: args.model.model.display().to_string(),
        input: args.input.clone(),
        output: args.output.clone(),
        speed_rpm: rpm,
        peaks: peaks(&f, &magnitude, 5),
        frequency_hz: f,
        magnitude,
        phase_rad,
    })
}

/// Draws the FRF: magnitude (log) over phase (degrees), the largest peaks marked.
pub fn plot(r: &FrfReport, path: &std::path::Path) -> Result<()> {
    use spindle_plot::{Figure, Series};
    let title = format!("Receptance {} -> {} at {} rpm: magnitude", r.input, r.output, r.speed_rpm);
    let title_p = format!("Receptance {} -> {} at {} rpm: phase", r.input, r.output, r.speed_rpm);
    let phase: Vec<f64> = r.phase_rad.iter().map(|p| p.to_degrees()).collect();
    let unit = if r.input.ends_with(":ry") || r.input.ends_with(":rz") { "|H| (SI)" } else { "|H| (m/N)" };
    spindle_plot::stacked_plot(
        path,
        &[
            Figure {
                title: &title,
                x_label: "frequency (Hz)",
                y_label: unit,
                series: vec![Series { label: "|H|", x: &r.frequency_hz, y: &r.magnitude }],
                markers: r.peaks.iter().take(4).map(|p| (p.0, format!("{:.0} Hz", p.0))).collect(),
                log_y: true,
                x_range: None,
            },
            Figure {
                title: &title_p,
                x_label: "frequency (Hz)",
                y_label: "phase of H (degrees)",
                series: vec![Series { label: "phase", x: &r.frequency_hz, y: &phase }],
                markers: Vec::new(),
                log_y: false,
                x_range: None,
            },
        ],
    )?;
    Ok(())
}

/// Runs `spindle frf`.
pub fn run(args: Args) -> Result<()> {
    let r = report(&args)?;
    if let Some(p) = &args.plot {
        plot(&r, p)?;
    }
    let mut o = super::common::stdout();
    if args.json {
        writeln!(o, "{}", serde_json::to_string_pretty(&r)?)?;
    } else if args.csv {
        let mut s = String::from("frequency_hz,magnitude,phase_rad,real,imag\n");
        for k in 0..r.frequency_hz.len() {
            let (re, im) = (r.magnitude[k] * r.phase_rad[k].cos(), r.magnitude[k] * r.phase_rad[k].sin());
            s.push_str(&format!("{},{:e},{},{re:e},{im:e}\n", r.frequency_hz[k], r.magnitude[k], r.phase_rad[k]));
        }
        write!(o, "{s}")?;
    } else {
        writeln!(o, "receptance {} -> {} at {} rpm, {} points", r.input, r.output, r.speed_rpm, r.frequency_hz.len())?;
        writeln!(o, "largest peaks:")?;
        for (f, m) in &r.peaks {
            writeln!(o, "  {f:9.1} Hz  {m:.4e}")?;
        }
    }
    o.flush()?;
    Ok(())
}
