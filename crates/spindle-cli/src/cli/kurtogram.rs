//! `spindle kurtogram SIGNAL [--var V] [--fs HZ] [--json] [--plot FILE]`: Antoni's fast
//! kurtogram of a signal (the spectral kurtosis of every band of the 1/3-binary tree),
//! its best band, and the map as a figure.
//!
//! The signal is pre-whitened by its cepstrum first, as `spindle envelope` does before
//! choosing its band (`--no-prewhiten` keeps it as it is), so that the best band here is
//! the one `envelope` demodulates when it is given no bearing.

/// Writes a line to stdout; a closed pipe ends the command with an error, not a panic.
macro_rules! out {
    ($($t:tt)*) => {
        writeln!(std::io::stdout().lock(), $($t)*)?
    };
}

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Result, anyhow};
use diag::{Kurtogram, KurtogramCell, KurtogramOptions};
use serde::Serialize;

/// Arguments of `spindle kurtogram`.
#[derive(clap::Args)]
pub struct Args {
    /// The signal.
    #[command(flatten)]
    pub input: super::common::SignalArgs,
    /// Skip the cepstrum pre-whitening.
    #[arg(long)]
    pub no_prewhiten: bool,
    /// Deepest level K (the finest bands are fs / 2^(K+1) wide); default
    /// min(8, floor(log2 N) - 7).
    #[arg(long)]
    pub max_level: Option<usize>,
    /// Narrowest band considered for the best one (Hz), as in `spindle envelope`.
    #[arg(long, default_value_t = 0.0)]
    pub min_bandwidth: f64,
    /// Number of best cells listed.
    #[arg(long, default_value_t = 5)]
    pub top: usize,
    /// Print JSON (with the whole map) instead of text.
    #[arg(long)]
    pub json: bool,
    /// Draw the map with the best band outlined into this figure (.png or .svg).
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

/// What `spindle kurtogram --json` prints.
#[derive(Serialize, Debug, Clone)]
pub struct KurtogramReport {
    /// Where the samples came from.
    pub signal: String,
    /// Sampling rate (Hz).
    pub fs_hz: f64,
    /// Number of samples.
    pub n_samples: usize,
    /// Whether the cepstrum pre-whitening was applied.
    pub prewhiten: bool,
    /// The best cell of bandwidth >= `--min-bandwidth`.
    pub best: KurtogramCell,
    /// Its band (Hz): `[centre - bandwidth/2, centre + bandwidth/2]`.
    pub band_hz: [f64; 2],
    /// The `--top` best cells of bandwidth >= `--min-bandwidth`, by decreasing kurtosis.
    pub ranked: Vec<KurtogramCell>,
    /// The map: levels, each with its bandwidth (Hz) and the kurtosis of its bands.
    pub kurtogram: Kurtogram,
}

/// Computes the kurtogram.
pub fn report(args: &Args) -> Result<KurtogramReport> {
    let (sig, fs) = args.input.load()?;
    if !(args.min_bandwidth.is_finite() && args.min_bandwidth >= 0.0) {
        return Err(anyhow!("--min-bandwidth {}: must be finite and >= 0 (Hz)", args.min_bandwidth));
    }
    let prewhiten = !args.no_prewhiten;
    let x = if prewhiten { diag::cepstrum_prewhiten(&sig.samples)? } else { sig.samples.clone() };
    let opts = KurtogramOptions { max_level: args.max_level, ..Default::default() };
    let k = diag::fast_kurtogram(&x, fs, &opts).map_err(|e| match args.max_level {
        Some(l) => anyhow!("--max-level {l}: {e}"),
        None => anyhow!(e),
    })?;
    let ranked = k.ranked(args.min_bandwidth);
    let best = *ranked.first().ok_or_else(|| {
        anyhow!("--min-bandwidth {} Hz: no kurtogram cell is that wide (fs/2 = {} Hz)", args.min_bandwidth, 0.5 * fs)
    })?;
    Ok(KurtogramReport {
        signal: sig.source.clone(),
        fs_hz: fs,
        n_samples: sig.samples.len(),
        prewhiten,
        best,
        band_hz: [best.centre_hz - 0.5 * best.bandwidth_hz, best.centre_hz + 0.5 * best.bandwidth_hz],
        ranked: ranked.into_iter().take(args.top).collect(),
        kurtogram: k,
    })
}

/// Draws the map: one row per level from the top (label: the level, `k.6` for the
/// intermediate ones), frequency across, the best cell outlined.
pub fn plot(r: &KurtogramReport, path: &Path) -> Result<()> {
    let rows: Vec<(String, f64, Vec<f64>)> =
        r.kurtogram.levels.iter().map(|l| (format!("{:.1}", l.level), l.bandwidth_hz, l.kurtosis.clone())).collect();
    let row = r.kurtogram.levels.iter().position(|l| l.level == r.best.level).unwrap_or(0);
    let title = format!(
        "{}: fast kurtogram{}, fs = {} Hz",
        r.signal,
        if r.prewhiten { " of the pre-whitened signal" } else { "" },
        super::common::rounded(r.fs_hz)
    );
    let mark = format!("best {:.0}-{:.0} Hz, SK {:.2}", r.band_hz[0], r.band_hz[1], r.best.kurtosis);
    spindle_plot::heat_map_with(
        path,
        &spindle_plot::HeatMap {
            title: &title,
            x_label: "frequency (Hz)",
            y_label: "level k (bands fs/2^(k+1) wide)",
            value_label: "spectral kurtosis (-)",
            rows: &rows,
            mark: Some((row, r.band_hz[0], r.band_hz[1], mark)),
        },
    )?;
    Ok(())
}

/// Runs `spindle kurtogram`.
pub fn run(args: Args) -> Result<()> {
    if let Some(p) = &args.plot {
        spindle_plot::check_path(p)?;
    }
    let r = report(&args)?;
    if let Some(p) = &args.plot {
        plot(&r, p)?;
    }
    if args.json {
        out!("{}", serde_json::to_string_pretty(&r)?);
        return Ok(());
    }
    out!(
        "{}: {} samples at {} Hz, {} levels{}",
        r.signal,
        r.n_samples,
        super::common::rounded(r.fs_hz),
        r.kurtogram.levels.len(),
        if r.prewhiten { ", pre-whitened" } else { "" }
    );
    out!(
        "best band {:.1}-{:.1} Hz (level {:.1}, bandwidth {:.1} Hz), spectral kurtosis {:.3}",
        r.band_hz[0],
        r.band_hz[1],
        r.best.level,
        r.best.bandwidth_hz,
        r.best.kurtosis
    );
    out!("{:>6} {:>12} {:>14} {:>10}", "level", "centre (Hz)", "bandwidth (Hz)", "kurtosis");
    for c in &r.ranked {
        out!("{:>6.1} {:>12.1} {:>14.1} {:>10.3}", c.level, c.centre_hz, c.bandwidth_hz, c.kurtosis);
    }
    Ok(())
}
