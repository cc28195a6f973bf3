//! `spindle campbell MODEL --speeds FROM:TO:COUNT [--modes N] [--json]`.

use std::io::Write;

use anyhow::{Result, anyhow};
use serde::Serialize;

use super::common::{MAX_CAMPBELL_SPEEDS, check_rpm};
use spindle_dynamics::catalogue::Catalogue;
use spindle_dynamics::model::Model;
use spindle_dynamics::system::SpindleSystem;

/// Arguments of `spindle campbell`.
#[derive(clap::Args)]
pub struct Args {
    /// Model file and catalogue.
    #[command(flatten)]
    pub model: super::common::ModelArgs,
    /// Speed range (rpm): FROM:TO:COUNT, COUNT >= 2 evenly spaced speeds.
    #[arg(long, allow_hyphen_values = true)]
    pub speeds: String,
    /// Number of modes per speed.
    #[arg(long, default_value_t = 8)]
    pub modes: usize,
    /// JSON output.
    #[arg(long)]
    pub json: bool,
    /// Draw the diagram with the 1x line and its crossings into this PNG file.
    #[arg(long)]
    pub plot: Option<std::path::PathBuf>,
}

/// The Campbell diagram: modes at each speed.
#[derive(Serialize)]
pub struct CampbellReport {
    /// Model file.
    pub model: String,
    /// Speeds (rpm).
    pub speeds_rpm: Vec<f64>,
    /// `frequencies_hz[s][m]`: frequency (Hz) of mode m at speed s.
    pub frequencies_hz: Vec<Vec<f64>>,
    /// Damping ratios, same layout.
    pub damping_ratios: Vec<Vec<f64>>,
    /// Whirl labels, same layout.
    pub whirl: Vec<Vec<String>>,
}

/// Parses FROM:TO:COUNT.
pub fn parse_speeds(s: &str) -> Result<Vec<f64>> {
    let parts: Vec<&str> = s.split(':').collect();
    let bad = || anyhow!("--speeds {s}: expected FROM:TO:COUNT in rpm, e.g. 0:20000:21");
    if parts.len() != 3 {
        return Err(bad());
    }
    let a = check_rpm(parts[0].trim().parse().map_err(|_| bad())?, "--speeds FROM")?;
    let b = check_rpm(parts[1].trim().parse().map_err(|_| bad())?, "--speeds TO")?;
    let count = parts[2].trim();
    let n: usize = match count.parse() {
        Ok(n) => n,
        Err(_) if count.starts_with('-') => return Err(anyhow!("--speeds {s}: COUNT cannot be negative")),
        // all digits but too long for an integer: far above the limit anyway
        Err(_) if !count.is_empty() && count.bytes().all(|c| c.is_ascii_digit()) => usize::MAX,
        Err(_) => return Err(bad()),
    };
    if n < 2 || b <= a {
        return Err(anyhow!("--speeds {s}: need TO > FROM and COUNT >= 2"));
    }
    if n > MAX_CAMPBELL_SPEEDS {
        return Err(anyhow!("--speeds {s}: COUNT = {count} is above the limit of {MAX_CAMPBELL_SPEEDS} speeds"));
    }
    Ok((0..n).map(|i| a + (b - a) * i as f64 / (n - 1) as f64).collect())
}

/// Computes the Campbell diagram.
pub fn report(args: &Args) -> Result<CampbellReport> {
    let (spec, cat) = args.model.load()?;
    report_model(args, &spec, &cat)
}

/// Computes the Campbell diagram of a loaded model (`args.model` names it in the report).
pub fn report_model(args: &Args, spec: &Model, cat: &Catalogue) -> Result<CampbellReport> {
    let speeds = parse_speeds(&args.speeds)?;
    if args.modes == 0 {
        anyhow::bail!("--modes 0: ask for at least one mode");
    }
    let mut sys = SpindleSystem::build(spec, cat, &[])?;
    sys.check_speed(*speeds.last().unwrap_or(&0.0), "--speeds TO")?;
    let mut r = CampbellReport {
        model: args.model.model.display().to_string(),
        speeds_rpm: speeds.clone(),
        frequencies_hz: Vec::new(),
        damping_ratios: Vec::new(),
        whirl: Vec::new(),
    };
    for &rpm in &speeds {
        let omega = sys.omega_from_rpm(rpm);
        let cm = sys.complex_modes(omega, args.modes)?;
        r.frequencies_hz.push(cm.frequencies_hz.clone());
        r.damping_ratios.push(cm.damping_ratios.clone());
        let spin = spec.spec.spin_direction.sign();
        r.whirl.push(cm.whirl.iter().map(|w| super::common::whirl_relative(w, spin, rpm).to_string()).collect());
    }
    Ok(r)
}

/// The speeds (rpm) where curve `f` (Hz, one per speed) crosses the 1x line, by linear
/// interpolation between grid speeds.
pub fn crossings(speeds: &[f64], f: &[f64]) -> Vec<f64> {
    let g: Vec<f64> = speeds.iter().zip(f).map(|(n, f)| f - n / 60.0).collect();
    (1..g.len())
        .filter(|&i| g[i - 1] * g[i] <= 0.0 && g[i - 1] != g[i])
        .map(|i| speeds[i - 1] + (speeds[i] - speeds[i - 1]) * g[i - 1] / (g[i - 1] - g[i]))
        .collect()
}

/// Draws the diagram: one curve per mode index (sorted by frequency at each speed), the
/// 1x line, and markers at the crossings.
pub fn plot(r: &CampbellReport, path: &std::path::Path) -> Result<()> {
    use spindle_plot::{Figure, Series};
    let nm = r.frequencies_hz.iter().map(|f| f.len()).min().unwrap_or(0);
    let curves: Vec<Vec<f64>> = (0..nm).map(|m| r.frequencies_hz.iter().map(|f| f[m]).collect()).collect();
    let one_x: Vec<f64> = r.speeds_rpm.iter().map(|n| n / 60.0).collect();
    let labels: Vec<String> = (0..nm).map(|m| format!("mode {}", m + 1)).collect();
    let mut series: Vec<Series> =
        curves.iter().zip(&labels).map(|(c, l)| Series { label: l, x: &r.speeds_rpm, y: c }).collect();
    series.push(Series { label: "1x", x: &r.speeds_rpm, y: &one_x });
    let markers = curves.iter().flat_map(|c| crossings(&r.speeds_rpm, c)).map(|n| (n, format!("{n:.0} rpm"))).collect();
    let title = format!("Campbell diagram of {} (damped modes sorted by frequency), with 1x", r.model);
    spindle_plot::line_plot(
        path,
        &Figure {
            title: &title,
            x_label: "speed (rpm)",
            y_label: "frequency (Hz)",
            series,
            markers,
            log_y: false,
            x_range: None,
        },
    )?;
    Ok(())
}

/// Runs `spindle campbell`.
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
    writeln!(
        o,
        "{} ({} modes per speed, sorted by frequency)",
        r.model,
        r.frequencies_hz.first().map_or(0, |f| f.len())
    )?;
    writeln!(
        o,
        "speed: damped frequency (Hz) and whirl relative to the spin: F forward, B backward, M mixed, N none (0 rpm)"
    )?;
    for (i, rpm) in r.speeds_rpm.iter().enumerate() {
        let cells: Vec<String> = r.frequencies_hz[i]
            .iter()
            .zip(&r.whirl[i])
            .map(|(f, w)| format!("{f:9.2} {}", &w[..1].to_uppercase()))
            .collect();
        writeln!(o, "{rpm:>9.0} rpm: {}", cells.join(" "))?;
    }
    o.flush()?;
    Ok(())
}
