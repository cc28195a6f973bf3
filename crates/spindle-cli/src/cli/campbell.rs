//! `spindle campbell MODEL --speeds FROM:TO:COUNT [--modes N] [--orders 1,2] [--json] [--plot F.png]`.

use std::io::Write;

use anyhow::{Result, anyhow};
use serde::Serialize;

use super::common::{MAX_CAMPBELL_SPEEDS, check_rpm};
use spindle_dynamics::analysis::{self, Campbell, CriticalSpeed};
use spindle_dynamics::catalogue::Catalogue;
use spindle_dynamics::model::Model;
use spindle_dynamics::system::{ModeKind, SpindleSystem};

/// Arguments of `spindle campbell`.
#[derive(clap::Args)]
pub struct Args {
    /// Model file and catalogue.
    #[command(flatten)]
    pub model: super::common::ModelArgs,
    /// Speed range (rpm): FROM:TO:COUNT, COUNT >= 2 evenly spaced speeds.
    #[arg(long, allow_hyphen_values = true)]
    pub speeds: String,
    /// Number of modes tracked (by shape, from the lowest at the first speed).
    #[arg(long, default_value_t = 8)]
    pub modes: usize,
    /// Excitation orders whose crossings with the modes are tabulated and marked
    /// (comma-separated, e.g. 1,2; 1 = synchronous). `--orders none` for no table.
    #[arg(long, default_value = "1")]
    pub orders: String,
    /// JSON output.
    #[arg(long)]
    pub json: bool,
    /// Draw the diagram with the order lines and their crossings into this PNG file.
    #[arg(long)]
    pub plot: Option<std::path::PathBuf>,
}

/// The Campbell diagram: the tracked modes at each speed and their crossings with the
/// excitation orders.
#[derive(Serialize)]
pub struct CampbellReport {
    /// Model file.
    pub model: String,
    /// Speeds (rpm).
    pub speeds_rpm: Vec<f64>,
    /// `frequencies_hz[s][m]`: damped frequency (Hz) of tracked mode m at speed s (the
    /// modes followed by shape, MAC, not sorted by frequency).
    pub frequencies_hz: Vec<Vec<f64>>,
    /// Damping ratios (-), same layout.
    pub damping_ratios: Vec<Vec<f64>>,
    /// Whirl relative to the spin ("forward", "backward", "mixed", "none" at 0 rpm),
    /// same layout.
    pub whirl: Vec<Vec<String>>,
    /// Per tracked mode: what it moves ("lateral", "axial", "tilt"), its usual whirl,
    /// and the MAC with the previous speed at each speed.
    pub tracks: Vec<TrackSummary>,
    /// Excitation orders.
    pub orders: Vec<f64>,
    /// Crossings of the tracked (damped) modes with the orders, refined by Brent's
    /// method: speed (rpm), frequency (Hz), the grid interpolation for comparison.
    pub crossings: Vec<CriticalSpeed>,
}

/// A tracked mode's labels.
#[derive(Serialize)]
pub struct TrackSummary {
    /// What the mode mostly moves.
    pub kind: ModeKind,
    /// The whirl at most speeds above 0 rpm.
    pub whirl: String,
    /// MAC with the previous speed's shape, per speed (1 at the first).
    pub mac: Vec<f64>,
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

/// Parses `--orders`: comma-separated excitation orders, each finite, > 0 and <= 100;
/// `none` (or an empty string) for none.
pub fn parse_orders(s: &str) -> Result<Vec<f64>> {
    let t = s.trim();
    if t.is_empty() || t == "none" {
        return Ok(Vec::new());
    }
    t.split(',')
        .map(|p| {
            let v: f64 = p.trim().parse().map_err(|_| anyhow!("--orders {s}: `{}` is not a number", p.trim()))?;
            if !(v.is_finite() && v > 0.0 && v <= 100.0) {
                return Err(anyhow!("--orders {s}: order {v} must be in (0, 100]"));
            }
            Ok(v)
        })
        .collect()
}

/// Computes the Campbell diagram.
pub fn report(args: &Args) -> Result<CampbellReport> {
    let (spec, cat) = args.model.load()?;
    report_model(args, &spec, &cat)
}

/// Computes the Campbell diagram of a loaded model (`args.model` names it in the report).
pub fn report_model(args: &Args, spec: &Model, cat: &Catalogue) -> Result<CampbellReport> {
    let speeds = parse_speeds(&args.speeds)?;
    let orders = parse_orders(&args.orders)?;
    if args.modes == 0 {
        anyhow::bail!("--modes 0: ask for at least one mode");
    }
    let mut sys = SpindleSystem::build(spec, cat, &[])?;
    sys.check_speed(*speeds.last().unwrap_or(&0.0), "--speeds TO")?;
    let camp = analysis::campbell_tracked(&mut sys, &speeds, args.modes, true)?;
    let crossings = analysis::crossings(&mut sys, &camp, &orders)?;
    let per_speed = |f: &dyn Fn(&analysis::Track, usize) -> f64| -> Vec<Vec<f64>> {
        (0..speeds.len()).map(|s| camp.tracks.iter().map(|t| f(t, s)).collect()).collect()
    };
    Ok(CampbellReport {
        model: args.model.model.display().to_string(),
        frequencies_hz: per_speed(&|t, s| t.frequencies_hz[s]),
        damping_ratios: per_speed(&|t, s| t.damping_ratios[s]),
        whirl: (0..speeds.len()).map(|s| camp.tracks.iter().map(|t| t.whirl[s].clone()).collect()).collect(),
        tracks: camp
            .tracks
            .iter()
            .map(|t| TrackSummary { kind: t.kind, whirl: t.whirl_summary.clone(), mac: t.mac.clone() })
            .collect(),
        speeds_rpm: speeds,
        orders,
        crossings,
    })
}

/// One letter for a whirl label: F, B, M, N.
pub fn whirl_letter(w: &str) -> &'static str {
    match w {
        "forward" => "F",
        "backward" => "B",
        "none" => "N",
        _ => "M",
    }
}

/// The name of a mode kind.
pub fn kind_name(k: ModeKind) -> &'static str {
    match k {
        ModeKind::Lateral => "lateral",
        ModeKind::Axial => "axial",
        ModeKind::Tilt => "tilt",
    }
}

/// The legend printed under the tables of `campbell` and `critical`.
pub const LEGEND: &str = "whirl relative to the spin: F forward (with it), B backward (against it), M mixed (no \
dominant sense: axial modes, straight-line orbits), N none (0 rpm); kind: lateral (bending), axial, tilt (rocking \
with little translation)";

/// Draws a diagram: one curve per tracked mode (labelled with its whirl, kind and
/// crossings: order, whirl letter, rpm), the order lines, and a vertical line at every
/// crossing.
pub fn plot_diagram(
    path: &std::path::Path,
    title: &str,
    camp: &Campbell,
    orders: &[f64],
    crossings: &[CriticalSpeed],
) -> Result<()> {
    use spindle_plot::{Figure, Series};
    let n = &camp.speeds_rpm;
    let lines: Vec<Vec<f64>> = orders.iter().map(|k| n.iter().map(|r| k * r / 60.0).collect()).collect();
    // modes far above every order line cross none and would squash the others: drawn
    // only up to twice the highest order line (all of them without orders)
    let top = lines.iter().flatten().fold(0.0f64, |a, v| a.max(*v));
    let low =
        |t: &&analysis::Track| top == 0.0 || t.frequencies_hz.iter().fold(f64::INFINITY, |a, v| a.min(*v)) <= 2.0 * top;
    let shown: Vec<(usize, &analysis::Track)> = camp.tracks.iter().enumerate().filter(|(_, t)| low(t)).collect();
    // the crossings go into the legend (marker labels would collide with it)
    let crossed = |m: usize| -> String {
        let c: Vec<String> = (crossings.iter().filter(|c| c.track == m))
            .map(|c| format!("{}x{} {:.0}", c.order, whirl_letter(&c.whirl), c.rpm))
            .collect();
        if c.is_empty() { String::new() } else { format!(": {} rpm", c.join(", ")) }
    };
    let mut labels: Vec<String> = (shown.iter())
        .map(|(m, t)| {
            format!("mode {} ({} {}){}", m + 1, whirl_letter(&t.whirl_summary), kind_name(t.kind), crossed(*m))
        })
        .collect();
    labels.extend(orders.iter().map(|k| format!("{k}x")));
    let curves = shown.iter().map(|(_, t)| &t.frequencies_hz).chain(&lines);
    let series: Vec<Series> = curves.zip(&labels).map(|(c, l)| Series { label: l, x: n, y: c }).collect();
    let markers = crossings.iter().map(|c| (c.rpm, String::new())).collect();
    spindle_plot::line_plot(
        path,
        &Figure {
            title,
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

/// Draws the Campbell diagram of a report.
pub fn plot(r: &CampbellReport, path: &std::path::Path) -> Result<()> {
    let camp = Campbell {
        speeds_rpm: r.speeds_rpm.clone(),
        damped: true,
        tracks: (0..r.tracks.len())
            .map(|m| analysis::Track {
                frequencies_hz: r.frequencies_hz.iter().map(|f| f[m]).collect(),
                damping_ratios: Vec::new(),
                whirl: Vec::new(),
                mac: Vec::new(),
                kind: r.tracks[m].kind,
                whirl_summary: r.tracks[m].whirl.clone(),
                shapes: Vec::new(),
            })
            .collect(),
        n_candidates: 0,
    };
    let title = format!("Campbell diagram of {} (damped modes tracked by shape)", r.model);
    plot_diagram(path, &title, &camp, &r.orders, &r.crossings)
}

/// Writes the crossing table (shared with `spindle critical`).
pub fn write_crossings(o: &mut impl Write, crossings: &[CriticalSpeed]) -> Result<()> {
    writeln!(
        o,
        "{:>6} {:>6} {:>5} {:>8} {:>14} {:>14} {:>16}",
        "order", "mode", "whirl", "kind", "speed (rpm)", "freq (Hz)", "grid interp (rpm)"
    )?;
    for c in crossings {
        writeln!(
            o,
            "{:>5}x {:>6} {:>5} {:>8} {:>14.2} {:>14.3} {:>16.2}",
            c.order,
            c.track + 1,
            whirl_letter(&c.whirl),
            kind_name(c.kind),
            c.rpm,
            c.frequency_hz,
            c.interpolated_rpm
        )?;
    }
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
        "{}: Campbell diagram, {} modes tracked by shape (MAC) over {} speeds",
        r.model,
        r.tracks.len(),
        r.speeds_rpm.len()
    )?;
    writeln!(o, "each cell: damped frequency (Hz) and whirl letter")?;
    let head: Vec<String> = (r.tracks.iter().enumerate())
        .map(|(m, t)| format!("{:>11}", format!("{}:{}{}", m + 1, whirl_letter(&t.whirl), &kind_name(t.kind)[..3])))
        .collect();
    writeln!(o, "{:>11} {}", "speed (rpm)", head.join(" "))?;
    for (i, rpm) in r.speeds_rpm.iter().enumerate() {
        let cells: Vec<String> = (r.frequencies_hz[i].iter().zip(&r.whirl[i]))
            .map(|(f, w)| format!("{f:>9.2} {}", whirl_letter(w)))
            .collect();
        writeln!(o, "{rpm:>11.0} {}", cells.join(" "))?;
    }
    writeln!(o, "header: mode number, usual whirl letter, kind (lat, axi, til)")?;
    writeln!(o, "{LEGEND}")?;
    if !r.orders.is_empty() {
        let ord: Vec<String> = r.orders.iter().map(|k| format!("{k}x")).collect();
        writeln!(
            o,
            "\ncrossings with {} (damped modes; `spindle critical` for the undamped critical speeds):",
            ord.join(", ")
        )?;
        if r.crossings.is_empty() {
            writeln!(o, "  none in the speed range")?;
        } else {
            write_crossings(&mut o, &r.crossings)?;
        }
    }
    o.flush()?;
    Ok(())
}
