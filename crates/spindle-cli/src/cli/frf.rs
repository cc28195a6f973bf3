//! `spindle frf MODEL --in BEAM@X:DIR [--in ...] --out BEAM@X:DIR [--out ...] [--fmax HZ] [--points N] [--json|--csv]`.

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
    /// Excitation point and direction, BEAM@X:DIR (X in m; DIR x, y, z, ry, rz);
    /// repeat for several inputs.
    #[arg(long = "in", required = true)]
    pub input: Vec<String>,
    /// Response point and direction, BEAM@X:DIR; repeat for several outputs (every
    /// output is computed for every input).
    #[arg(long = "out", required = true)]
    pub output: Vec<String>,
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
    /// CSV output: frequency_hz, magnitude, phase_rad, real, imag (one pair); with
    /// several pairs those four columns per pair, named `OUT/IN magnitude` etc.
    #[arg(long)]
    pub csv: bool,
    /// Draw magnitude (log) over phase into this PNG file.
    #[arg(long)]
    pub plot: Option<std::path::PathBuf>,
}

/// The FRF document. The top-level `input`, `output`, `magnitude`, `phase_rad`, `real`,
/// `imag` and `peaks` are those of the first pair (first input, first output); `pairs`
/// holds every pair.
#[derive(Serialize)]
pub struct FrfReport {
    /// Model file.
    pub model: String,
    /// Input point and direction (of the first pair).
    pub input: String,
    /// Output point and direction (of the first pair).
    pub output: String,
    /// Speed (rpm).
    pub speed_rpm: f64,
    /// Frequency axis (Hz).
    pub frequency_hz: Vec<f64>,
    /// |H| (m/N for translations; rad/(N m) etc. for rotations).
    pub magnitude: Vec<f64>,
    /// Phase of H (rad).
    pub phase_rad: Vec<f64>,
    /// Real part of H.
    pub real: Vec<f64>,
    /// Imaginary part of H.
    pub imag: Vec<f64>,
    /// The largest magnitude peaks (local maxima), in decreasing magnitude: (Hz, |H|).
    pub peaks: Vec<(f64, f64)>,
    /// Every (input, output) pair, outputs varying fastest.
    pub pairs: Vec<FrfPair>,
}

/// The receptance of one output to one input.
#[derive(Serialize, Clone)]
pub struct FrfPair {
    /// Input point and direction.
    pub input: String,
    /// Output point and direction.
    pub output: String,
    /// |H|.
    pub magnitude: Vec<f64>,
    /// Phase of H (rad).
    pub phase_rad: Vec<f64>,
    /// Real part of H.
    pub real: Vec<f64>,
    /// Imaginary part of H.
    pub imag: Vec<f64>,
    /// The largest peaks: (Hz, |H|).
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
    let ins = args.input.iter().map(|p| parse_probe(spec, p, "--in")).collect::<Result<Vec<_>>>()?;
    let outs = args.output.iter().map(|p| parse_probe(spec, p, "--out")).collect::<Result<Vec<_>>>()?;
    let extra: Vec<_> = ins.iter().chain(&outs).map(|p| p.0).collect();
    let mut sys = SpindleSystem::build(spec, cat, &extra)?;
    sys.check_speed(rpm, field)?;
    let dofs = |v: &[(spindle_dynamics::model::Point, fe_core::Dof)]| -> Result<Vec<usize>> {
        v.iter().map(|(p, d)| Ok(sys.dof(p, *d)?)).collect()
    };
    let (i, o) = (dofs(&ins)?, dofs(&outs)?);
    let omega = sys.omega_from_rpm(rpm);
    let f: Vec<f64> =
        (0..args.points).map(|k| args.fmin + (args.fmax - args.fmin) * k as f64 / (args.points - 1) as f64).collect();
    let h = spindle_dynamics::analysis::receptances(&mut sys, omega, &i, &o, &f)?;
    let mut pairs = Vec::new();
    for (ii, input) in args.input.iter().enumerate() {
        for (oi, output) in args.output.iter().enumerate() {
            let h = &h[oi][ii];
            let magnitude: Vec<f64> = h.iter().map(|z| z.norm()).collect();
            if magnitude.iter().any(|v| !v.is_finite()) {
                bail!("the FRF {input} -> {output} is not finite (a resonance exactly on an undamped mode?)");
            }
            pairs.push(FrfPair {
                input: input.clone(),
                output: output.clone(),
                peaks: peaks(&f, &magnitude, 5),
                magnitude,
                phase_rad: h.iter().map(|z| z.im.atan2(z.re)).collect(),
                real: h.iter().map(|z| z.re).collect(),
                imag: h.iter().map(|z| z.im).collect(),
            });
        }
    }
    let first = pairs[0].clone();
    Ok(FrfReport {
        model: args.model.model.display().to_string(),
        input: first.input,
        output: first.output,
        speed_rpm: rpm,
        frequency_hz: f,
        magnitude: first.magnitude,
        phase_rad: first.phase_rad,
        real: first.real,
        imag: first.imag,
        peaks: first.peaks,
        pairs,
    })
}

/// Draws the FRFs: magnitude (log) over phase (degrees), one curve per pair, the
/// largest peaks of the first pair marked.
pub fn plot(r: &FrfReport, path: &std::path::Path) -> Result<()> {
    use spindle_plot::{Figure, Series};
    let what =
        if r.pairs.len() == 1 { format!("{} -> {}", r.input, r.output) } else { format!("{} pairs", r.pairs.len()) };
    let title = format!("Receptance {what} at {} rpm: magnitude", r.speed_rpm);
    let title_p = format!("Receptance {what} at {} rpm: phase", r.speed_rpm);
    // phase unwrapped (continuous through +-180 degrees), in degrees
    let unwrap = |ph: &[f64]| -> Vec<f64> {
        let mut out = Vec::with_capacity(ph.len());
        let mut shift = 0.0;
        for (k, p) in ph.iter().enumerate() {
            if k > 0 {
                let d = p - ph[k - 1];
                if d > std::f64::consts::PI {
                    shift -= 2.0 * std::f64::consts::PI;
                } else if d < -std::f64::consts::PI {
                    shift += 2.0 * std::f64::consts::PI;
                }
            }
            out.push((p + shift).to_degrees());
        }
        out
    };
    let phases: Vec<Vec<f64>> = r.pairs.iter().map(|p| unwrap(&p.phase_rad)).collect();
    // peak labels at least 8 % of the axis apart, so that they do not overlap
    let span = r.frequency_hz.last().copied().unwrap_or(1.0) - r.frequency_hz.first().copied().unwrap_or(0.0);
    let mut marks: Vec<(f64, String)> = Vec::new();
    for p in &r.peaks {
        if marks.len() < 4 && marks.iter().all(|m| (m.0 - p.0).abs() > 0.08 * span) {
            marks.push((p.0, format!("{:.0} Hz", p.0)));
        }
    }
    let labels: Vec<String> = r.pairs.iter().map(|p| format!("{} / {}", p.output, p.input)).collect();
    let rot = |s: &str| s.ends_with(":ry") || s.ends_with(":rz");
    let unit =
        if r.pairs.iter().any(|p| rot(&p.input) || rot(&p.output)) { "|H| (m/N, rad/N, m/(N m))" } else { "|H| (m/N)" };
    spindle_plot::stacked_plot(
        path,
        &[
            Figure {
                title: &title,
                x_label: "frequency (Hz)",
                y_label: unit,
                series: r
                    .pairs
                    .iter()
                    .zip(&labels)
                    .map(|(p, l)| Series { label: l, x: &r.frequency_hz, y: &p.magnitude })
                    .collect(),
                markers: marks,
                log_y: true,
                x_range: None,
            },
            Figure {
                title: &title_p,
                x_label: "frequency (Hz)",
                y_label: "phase of H (degrees, unwrapped)",
                series: phases
                    .iter()
                    .zip(&labels)
                    .map(|(p, l)| Series { label: l, x: &r.frequency_hz, y: p })
                    .collect(),
                markers: Vec::new(),
                log_y: false,
                x_range: None,
            },
        ],
    )?;
    Ok(())
}

/// The CSV table: one pair as `frequency_hz,magnitude,phase_rad,real,imag`; several
/// with those four columns per pair, named `OUT/IN magnitude` and so on.
pub fn csv(r: &FrfReport) -> String {
    let mut s = String::from("frequency_hz");
    for p in &r.pairs {
        let pre = if r.pairs.len() == 1 { String::new() } else { format!("{}/{} ", p.output, p.input) };
        for c in ["magnitude", "phase_rad", "real", "imag"] {
            s.push_str(&format!(",{pre}{c}"));
        }
    }
    s.push('\n');
    for k in 0..r.frequency_hz.len() {
        s.push_str(&format!("{}", r.frequency_hz[k]));
        for p in &r.pairs {
            s.push_str(&format!(",{:e},{},{:e},{:e}", p.magnitude[k], p.phase_rad[k], p.real[k], p.imag[k]));
        }
        s.push('\n');
    }
    s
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
        write!(o, "{}", csv(&r))?;
    } else {
        writeln!(
            o,
            "receptances at {} rpm, {} points ({} to {} Hz)",
            r.speed_rpm,
            r.frequency_hz.len(),
            args.fmin,
            args.fmax
        )?;
        for p in &r.pairs {
            writeln!(o, "{} -> {}: largest peaks", p.input, p.output)?;
            for (f, m) in &p.peaks {
                writeln!(o, "  {f:9.1} Hz  {m:.4e}")?;
            }
        }
    }
    o.flush()?;
    Ok(())
}
