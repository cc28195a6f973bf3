//! `spindle envelope`: squared-envelope spectrum of a signal, band chosen by the fast
//! kurtogram (or given), and with a bearing, the fault identification of `diag`.
//!
//! Bearing geometry: `--bearing NAME` (the catalogue) or
//! `--geometry N,D_BALL,D_PITCH,ANGLE` with the diameters in **mm** and the contact angle
//! in **degrees** (converted to SI here); or, for a signal with a JSON sidecar, the
//! sidecar's `bearing`. The shaft speed comes from `--shaft-hz`, `--rpm`, the file (MAT
//! `rate`) or the sidecar.
//!
//! Peak amplitudes are squared-envelope amplitudes: signal units^2, or whitened units^2
//! with the default cepstrum pre-whitening (`--no-prewhiten` keeps physical units).

/// Writes a line to stdout; a closed pipe ends the command with an error, not a panic.
macro_rules! out {
    ($($t:tt)*) => {
        writeln!(std::io::stdout().lock(), $($t)*)?
    };
}

use anyhow::{Context, anyhow, bail};
use bearing_kinematics::KinematicGeometry;
use diag::io::{ReadOptions, read_signal};
use diag::{Band, BandSource, Demodulator, EnvelopeKind, IdentifyOptions, KurtogramOptions, Window};
use serde_json::json;
use std::io::Write;
use std::path::PathBuf;

/// Arguments of `spindle envelope`.
#[derive(clap::Args)]
pub struct Args {
    /// Signal file: .f64 (raw little-endian), .csv, .npy, .wav or MATLAB v5 .mat.
    pub signal: PathBuf,
    /// Sampling rate (Hz), when the file and its sidecar do not give it.
    #[arg(long)]
    pub fs: Option<f64>,
    /// MAT variable or `struct.field` path; CSV column (index or name); WAV channel.
    #[arg(long)]
    pub var: Option<String>,
    /// Demodulation band LO:HI (Hz); default: the fast kurtogram's best band.
    #[arg(long, conflicts_with = "auto")]
    pub band: Option<String>,
    /// Choose the band with the fast kurtogram (the default).
    #[arg(long)]
    pub auto: bool,
    /// Bearing designation in the catalogue (e.g. MFPT, B7010C).
    #[arg(long, conflicts_with = "geometry")]
    pub bearing: Option<String>,
    /// Bearing geometry N,D_BALL,D_PITCH,ANGLE: number of balls, ball and pitch
    /// diameters in mm, contact angle in degrees.
    #[arg(long)]
    pub geometry: Option<String>,
    /// Shaft speed (Hz).
    #[arg(long, conflicts_with = "rpm")]
    pub shaft_hz: Option<f64>,
    /// Shaft speed (rpm).
    #[arg(long)]
    pub rpm: Option<f64>,
    /// Skip cepstrum pre-whitening (applied by default before the kurtogram).
    #[arg(long)]
    pub no_prewhiten: bool,
    /// Without a bearing: narrowest kurtogram cell considered (Hz); the envelope
    /// spectrum of a band reaches only up to its width. With a bearing the width needed
    /// follows from the fault frequencies.
    #[arg(long, default_value_t = 0.0)]
    pub min_bandwidth: f64,
    /// Number of envelope peaks reported.
    #[arg(long, default_value_t = 10)]
    pub peaks: usize,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// With --json: include the whole kurtogram map (levels x cells) for plotting.
    #[arg(long)]
    pub kurtogram_map: bool,
}

fn parse_band(s: &str) -> anyhow::Result<Band> {
    let (a, b) = s.split_once(':').ok_or_else(|| anyhow!("--band `{s}`: expected LO:HI in Hz, e.g. 2000:6000"))?;
    let lo: f64 = a.trim().parse().with_context(|| format!("--band: `{a}` is not a number (Hz)"))?;
    let hi: f64 = b.trim().parse().with_context(|| format!("--band: `{b}` is not a number (Hz)"))?;
    if !(lo >= 0.0 && hi > lo) {
        bail!("--band {s}: need 0 <= LO < HI (Hz)");
    }
    Ok(Band::new(lo, hi))
}

fn parse_geometry(s: &str) -> anyhow::Result<KinematicGeometry> {
    let v: Vec<&str> = s.split(',').map(str::trim).collect();
    if v.len() != 4 {
        bail!("--geometry `{s}`: expected N,D_BALL_MM,D_PITCH_MM,ANGLE_DEG (4 values)");
    }
    let n: usize = v[0].parse().with_context(|| format!("--geometry: number of balls `{}` is not an integer", v[0]))?;
    let num = |i: usize, what: &str| -> anyhow::Result<f64> {
        v[i].parse::<f64>().with_context(|| format!("--geometry: {what} `{}` is not a number", v[i]))
    };
    let g = KinematicGeometry {
        n_balls: n,
        ball_diameter: num(1, "ball diameter (mm)")? * 1e-3,
        pitch_diameter: num(2, "pitch diameter (mm)")? * 1e-3,
        contact_angle: num(3, "contact angle (deg)")?.to_radians(),
    };
    g.validate().map_err(|e| anyhow!("--geometry {s}: {e}"))?;
    Ok(g)
}

/// Runs `spindle envelope`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let sig = read_signal(&args.signal, &ReadOptions { var: args.var.clone() })?;
    let fs = args
        .fs
        .or(sig.fs)
        .ok_or_else(|| anyhow!("{}: no sampling rate in the file or a sidecar; give --fs HZ", args.signal.display()))?;
    if !(fs.is_finite() && fs > 0.0) {
        bail!("--fs {fs}: must be finite and > 0 (Hz)");
    }
    let user_band = args.band.as_deref().map(parse_band).transpose()?;
    let geometry = match (&args.bearing, &args.geometry) {
        (Some(name), _) => Some(spindle_dynamics::catalogue::Catalogue::builtin().get(name)?.kinematics()),
        (None, Some(g)) => Some(parse_geometry(g)?),
        (None, None) => sig.geometry,
    };
    let shaft_hz = args.shaft_hz.or(args.rpm.map(|r| r / 60.0)).or(sig.shaft_hz);
    if let Some(f) = shaft_hz
        && !(f.is_finite() && f > 0.0)
    {
        bail!("shaft speed {f} Hz: must be finite and > 0");
    }
    let prewhiten = !args.no_prewhiten;
    let n = sig.samples.len();
    let mut out = json!({
        "signal": sig.source,
        "fs_hz": fs,
        "n_samples": n,
        "duration_s": n as f64 / fs,
        "prewhiten": prewhiten,
        "amplitude_units": if prewhiten { "squared-envelope amplitude of the pre-whitened signal (whitened units^2)" } else { "squared-envelope amplitude, signal units^2" },
    });
    match (geometry, shaft_hz) {
        (Some(g), Some(fr)) => {
            let opts = IdentifyOptions { band: user_band, prewhiten, n_peaks: args.peaks, ..Default::default() };
            let d = diag::identify(&sig.samples, fs, &g, fr, &opts)?;
            let ff = d.fault_frequencies;
            out["shaft_hz"] = json!(fr);
            out["band_hz"] = json!([d.band.lo_hz, d.band.hi_hz]);
            out["band_source"] = json!(d.band_source);
            out["bands_tried"] = json!(d.bands_tried);
            out["kurtogram_best"] = json!(d.kurtogram_best);
            out["df_hz"] = json!(d.df_hz);
            out["peaks"] = json!(d.peaks);
            out["fault_frequencies_hz"] = json!({
                "shaft": ff.shaft, "ftf": ff.ftf, "bsf": ff.bsf, "2bsf": 2.0 * ff.bsf, "bpfo": ff.bpfo, "bpfi": ff.bpfi
            });
            out["verdict"] = json!(d.verdict);
            out["families"] = json!(d.families);
            out["notes"] = json!(d.notes);
            out["also_present"] = json!(d.also_present);
            if args.kurtogram_map {
                out["kurtogram"] = json!(d.kurtogram);
            }
            if args.json {
                out!("{}", serde_json::to_string_pretty(&out)?);
                return Ok(());
            }
            out!("{}: {} samples at {fs} Hz ({:.3} s), shaft {fr:.3} Hz", sig.source, n, n as f64 / fs);
            out!(
                "band {:.0}-{:.0} Hz ({}{}), resolution {:.3} Hz",
                d.band.lo_hz,
                d.band.hi_hz,
                source_name(d.band_source),
                if d.bands_tried > 1 { format!(", {} bands tried", d.bands_tried) } else { String::new() },
                d.df_hz
            );
            out!(
                "kinematic: fr {:.2}  FTF {:.2}  BSF {:.2}  BPFO {:.2}  BPFI {:.2} Hz",
                ff.shaft,
                ff.ftf,
                ff.bsf,
                ff.bpfo,
                ff.bpfi
            );
            out!("verdict: {}", d.verdict);
            for note in &d.notes {
                out!("  note: {note}");
            }
            for e in &d.families {
                out!(
                    "  {:<10} score {:>7.1}  speed factor {:.4}  {}",
                    format!("{:?}", e.family),
                    e.score,
                    e.speed_factor,
                    if e.present { "PRESENT" } else { "-" }
                );
                for l in e.lines.iter().filter(|l| l.significant) {
                    out!(
                        "      {:<14} expected {:>8.2} Hz  found {:>8.2} Hz  snr {:>5.1}  amplitude {:.3e}",
                        l.label,
                        l.expected_hz,
                        l.found_hz,
                        l.snr,
                        l.amplitude
                    );
                }
            }
            print_peaks(&d.peaks)?;
        }
        (g, f) => {
            if g.is_some() != f.is_some() {
                bail!(
                    "{}",
                    if g.is_some() {
                        "a bearing is known but no shaft speed: give --shaft-hz or --rpm"
                    } else {
                        "a shaft speed is known but no bearing: give --bearing NAME or --geometry N,D_BALL,D_PITCH,ANGLE"
                    }
                );
            }
            let x = if prewhiten { diag::cepstrum_prewhiten(&sig.samples)? } else { sig.samples.clone() };
            let mut dm = Demodulator::new(&x, fs)?;
            let (band, source, best) = match user_band {
                Some(b) => (b, BandSource::User, None),
                None => {
                    let k = diag::kurtogram::fast_kurtogram_with(&mut dm, &KurtogramOptions::default())?;
                    let cell = *k.ranked(args.min_bandwidth).first().ok_or_else(|| {
                        anyhow!(
                            "--min-bandwidth {} Hz: no kurtogram cell is that wide (fs/2 = {} Hz)",
                            args.min_bandwidth,
                            0.5 * fs
                        )
                    })?;
                    (cell.band(), BandSource::Kurtogram, Some(k))
                }
            };
            let s = dm.envelope_spectrum(&band, EnvelopeKind::Squared, Window::Hann)?;
            let peaks = s.peaks(args.peaks, s.df, s.frequency(s.values.len() - 1));
            out["band_hz"] = json!([band.lo_hz, band.hi_hz]);
            out["band_source"] = json!(source);
            out["kurtogram_best"] = json!(best.as_ref().map(|k| k.best));
            if args.kurtogram_map {
                out["kurtogram"] = json!(best);
            }
            out["df_hz"] = json!(s.df);
            out["peaks"] = json!(peaks);
            if args.json {
                out!("{}", serde_json::to_string_pretty(&out)?);
                return Ok(());
            }
            out!("{}: {} samples at {fs} Hz ({:.3} s)", sig.source, n, n as f64 / fs);
            out!("band {:.0}-{:.0} Hz ({}), resolution {:.3} Hz", band.lo_hz, band.hi_hz, source_name(source), s.df);
            out!("(no bearing given: peaks only)");
            print_peaks(&peaks)?;
        }
    }
    Ok(())
}

fn source_name(s: BandSource) -> &'static str {
    match s {
        BandSource::User => "user",
        BandSource::Kurtogram => "kurtogram",
        BandSource::Fallback => "fallback",
    }
}

fn print_peaks(p: &[diag::Peak]) -> std::io::Result<()> {
    out!("squared-envelope peaks (Hz, signal units^2):");
    for p in p {
        out!("  {:>9.2}  {:.4e}", p.hz, p.amplitude);
    }
    Ok(())
}
