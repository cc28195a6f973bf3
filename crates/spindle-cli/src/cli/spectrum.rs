//! `spindle spectrum`: amplitude-correct one-sided spectrum of a signal (whole record,
//! or Welch-averaged), as text, JSON or CSV.

/// Writes a line to stdout; a closed pipe ends the command with an error, not a panic.
macro_rules! out {
    ($($t:tt)*) => {
        writeln!(std::io::stdout().lock(), $($t)*)?
    };
}

use anyhow::bail;
use diag::{Peak, SpectrumKind, WelchOptions, Window};
use serde::Serialize;
use std::io::Write;

/// Arguments of `spindle spectrum`.
#[derive(clap::Args)]
pub struct Args {
    /// The signal.
    #[command(flatten)]
    pub input: super::common::SignalArgs,
    /// Window: hann, flattop (amplitude-true between bins) or rect.
    #[arg(long, default_value = "hann")]
    pub window: String,
    /// Welch averaging with segments of SEG samples (default: one FFT of the record).
    #[arg(long)]
    pub welch: Option<usize>,
    /// Welch overlap fraction in [0, 1).
    #[arg(long, default_value_t = 0.5)]
    pub overlap: f64,
    /// With --welch: power spectral density (units^2/Hz) instead of amplitude (units).
    #[arg(long)]
    pub psd: bool,
    /// Highest frequency written (Hz); default fs/2.
    #[arg(long)]
    pub fmax: Option<f64>,
    /// Number of peaks reported.
    #[arg(long, default_value_t = 10)]
    pub peaks: usize,
    /// Print JSON (peaks and the spectrum up to --fmax).
    #[arg(long, conflicts_with = "csv")]
    pub json: bool,
    /// Print CSV `frequency_hz,value` up to --fmax.
    #[arg(long)]
    pub csv: bool,
    /// Draw the spectrum up to --fmax (log scale, the five largest peaks marked) into
    /// this figure (.png or .svg).
    #[arg(long)]
    pub plot: Option<std::path::PathBuf>,
}

/// What `spindle spectrum --json` prints.
#[derive(Serialize, Debug, Clone)]
pub struct SpectrumReport {
    /// Where the samples came from.
    pub signal: String,
    /// Sampling rate (Hz).
    pub fs_hz: f64,
    /// Number of samples.
    pub n_samples: usize,
    /// Window.
    pub window: Window,
    /// Welch segment length (samples), if averaged.
    pub welch_segment: Option<usize>,
    /// Amplitude or PSD.
    pub kind: SpectrumKind,
    /// Unit of the values.
    pub units: &'static str,
    /// Frequency resolution (Hz).
    pub df_hz: f64,
    /// Largest peaks up to `--fmax`.
    pub peaks: Vec<Peak>,
    /// Frequencies (Hz) up to `--fmax`.
    pub frequency_hz: Vec<f64>,
    /// Values at those frequencies.
    pub values: Vec<f64>,
}

/// Computes the spectrum.
pub fn report(args: &Args) -> anyhow::Result<SpectrumReport> {
    let (sig, fs) = args.input.load()?;
    report_signal(args, &sig, fs)
}

/// [`report`] on a signal already read (`args.input` is not used), sampled at `fs` (Hz).
pub fn report_signal(args: &Args, sig: &diag::io::Signal, fs: f64) -> anyhow::Result<SpectrumReport> {
    let window = Window::parse(&args.window)?;
    if args.psd && args.welch.is_none() {
        bail!("--psd needs --welch SEG (the PSD is a Welch estimate)");
    }
    let s = match args.welch {
        Some(seg) => {
            let kind = if args.psd { SpectrumKind::Psd } else { SpectrumKind::Amplitude };
            diag::welch(&sig.samples, fs, &WelchOptions { segment: seg, overlap: args.overlap, window, kind })?
        }
        None => diag::amplitude_spectrum(&sig.samples, fs, window, true)?,
    };
    let fmax = args.fmax.unwrap_or(0.5 * fs);
    if !(fmax.is_finite() && fmax > 0.0) {
        bail!("--fmax {fmax}: must be finite and > 0 (Hz)");
    }
    let last = s.bin(fmax);
    let units = match s.kind {
        SpectrumKind::Amplitude => "peak amplitude, signal units",
        SpectrumKind::Psd => "one-sided PSD, signal units^2/Hz",
    };
    Ok(SpectrumReport {
        signal: sig.source.clone(),
        fs_hz: fs,
        n_samples: sig.samples.len(),
        window,
        welch_segment: args.welch,
        kind: s.kind,
        units,
        df_hz: s.df,
        peaks: s.peaks(args.peaks, s.df, fmax),
        frequency_hz: (0..=last).map(|k| s.frequency(k)).collect(),
        values: s.values[..=last].to_vec(),
    })
}

/// Runs `spindle spectrum`.
pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(p) = &args.plot {
        spindle_plot::check_path(p)?;
    }
    let r = report(&args)?;
    if let Some(p) = &args.plot {
        let what = match (r.kind, r.welch_segment) {
            (SpectrumKind::Psd, Some(n)) => format!("Welch PSD ({n}-sample segments)"),
            (SpectrumKind::Amplitude, Some(n)) => format!("Welch amplitude spectrum ({n}-sample segments)"),
            _ => "amplitude spectrum".to_string(),
        };
        let title = format!("{}: {what}, {:?} window, df = {:.3} Hz", r.signal, r.window, r.df_hz);
        // the DC bin holds the mean, not a line: from the first bin on
        let (x, y) = (&r.frequency_hz[1.min(r.frequency_hz.len())..], &r.values[1.min(r.values.len())..]);
        spindle_plot::line_plot(
            p,
            &spindle_plot::Figure {
                title: &title,
                x_label: "frequency (Hz)",
                y_label: r.units,
                series: vec![spindle_plot::Series { label: "spectrum", x, y }],
                markers: r.peaks.iter().take(5).map(|p| (p.hz, format!("{:.0} Hz", p.hz))).collect(),
                log_y: true,
                x_range: None,
            },
        )?;
    }
    if args.csv {
        let col = if r.kind == SpectrumKind::Psd { "psd" } else { "amplitude" };
        out!("frequency_hz,{col}");
        for (f, v) in r.frequency_hz.iter().zip(&r.values) {
            out!("{f},{v:e}");
        }
    } else if args.json {
        out!("{}", serde_json::to_string_pretty(&r)?);
    } else {
        out!(
            "{}: {} samples at {} Hz, {:?} window, resolution {:.4} Hz",
            r.signal,
            r.n_samples,
            super::common::rounded(r.fs_hz),
            r.window,
            r.df_hz
        );
        out!("values: {}", r.units);
        out!("peaks:");
        for p in &r.peaks {
            out!("  {:>10.3} Hz  {:.4e}", p.hz, p.amplitude);
        }
    }
    Ok(())
}
