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
use diag::{
    Band, BandFamily, BandSource, Demodulator, EnvelopeKind, FamilyEvidence, IdentifyOptions, Kurtogram, KurtogramCell,
    KurtogramOptions, Peak, Verdict, Window,
};
use serde::Serialize;
use std::io::Write;

/// Arguments of `spindle envelope`.
#[derive(clap::Args)]
pub struct Args {
    /// The signal.
    #[command(flatten)]
    pub input: super::common::SignalArgs,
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
    /// Draw the envelope spectrum (fault-frequency markers and harmonics, the verdict in
    /// the title) into this figure (.png or .svg).
    #[arg(long)]
    pub plot: Option<std::path::PathBuf>,
}

/// Kinematic fault frequencies in a report (Hz).
#[derive(Serialize, Debug, Clone, Copy)]
pub struct FaultLines {
    /// Shaft frequency.
    pub shaft: f64,
    /// Cage (fundamental train) frequency.
    pub ftf: f64,
    /// Ball spin frequency.
    pub bsf: f64,
    /// Twice the ball spin frequency (a spall on a ball hits both races).
    #[serde(rename = "2bsf")]
    pub two_bsf: f64,
    /// Ball-pass frequency of the outer race.
    pub bpfo: f64,
    /// Ball-pass frequency of the inner race.
    pub bpfi: f64,
}

/// The envelope spectrum of the band used, up to the band's width (the envelope's
/// bandwidth), for plotting.
#[derive(Serialize, Debug, Clone)]
pub struct EnvelopeCurve {
    /// Frequencies (Hz).
    pub frequency_hz: Vec<f64>,
    /// Squared-envelope amplitudes (see `amplitude_units`).
    pub amplitude: Vec<f64>,
}

/// What `spindle envelope --json` prints.
#[derive(Serialize, Debug, Clone)]
pub struct EnvelopeReport {
    /// Where the samples came from.
    pub signal: String,
    /// Sampling rate (Hz).
    pub fs_hz: f64,
    /// Number of samples.
    pub n_samples: usize,
    /// Record length (s).
    pub duration_s: f64,
    /// Whether the cepstrum pre-whitening was applied.
    pub prewhiten: bool,
    /// Unit of the amplitudes.
    pub amplitude_units: &'static str,
    /// Shaft speed (Hz), with a bearing.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shaft_hz: Option<f64>,
    /// Demodulation band (Hz).
    pub band_hz: [f64; 2],
    /// Where the band came from.
    pub band_source: BandSource,
    /// Number of candidate bands evaluated, with a bearing.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bands_tried: Option<usize>,
    /// The kurtogram's best cell, when it was computed.
    pub kurtogram_best: Option<KurtogramCell>,
    /// Frequency resolution of the envelope spectrum (Hz).
    pub df_hz: f64,
    /// Largest envelope peaks.
    pub peaks: Vec<Peak>,
    /// Kinematic fault frequencies, with a bearing.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fault_frequencies_hz: Option<FaultLines>,
    /// The verdict, with a bearing.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub verdict: Option<Verdict>,
    /// Evidence per fault family, with a bearing.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub families: Option<Vec<FamilyEvidence>>,
    /// Notes of the identification, with a bearing.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub notes: Option<Vec<String>>,
    /// Families found in other bands, with a bearing.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub also_present: Option<Vec<BandFamily>>,
    /// The envelope spectrum of the band used.
    pub envelope_spectrum: EnvelopeCurve,
    /// The kurtogram map, with `--kurtogram-map`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kurtogram: Option<Kurtogram>,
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

/// The bearing geometry and shaft speed (Hz) of the analysis, from the options or the
/// signal's file and sidecar.
fn bearing_of(args: &Args, sig: &diag::io::Signal) -> anyhow::Result<(Option<KinematicGeometry>, Option<f64>)> {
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
    match (geometry.is_some(), shaft_hz.is_some()) {
        (true, false) => bail!("a bearing is known but no shaft speed: give --shaft-hz or --rpm"),
        (false, true) => {
            bail!("a shaft speed is known but no bearing: give --bearing NAME or --geometry N,D_BALL,D_PITCH,ANGLE")
        }
        _ => Ok((geometry, shaft_hz)),
    }
}

/// The envelope spectrum up to the band's width.
fn curve(s: &diag::Spectrum, band: &Band) -> EnvelopeCurve {
    let last = s.bin(band.hi_hz - band.lo_hz).min(s.values.len().saturating_sub(1));
    EnvelopeCurve { frequency_hz: (0..=last).map(|k| s.frequency(k)).collect(), amplitude: s.values[..=last].to_vec() }
}

/// Computes the envelope analysis (and with a bearing, the diagnosis).
pub fn report(args: &Args) -> anyhow::Result<EnvelopeReport> {
    let (sig, fs) = args.input.load()?;
    report_signal(args, &sig, fs)
}

/// [`report`] on a signal already read (`args.input` is not used), sampled at `fs` (Hz).
pub fn report_signal(args: &Args, sig: &diag::io::Signal, fs: f64) -> anyhow::Result<EnvelopeReport> {
    let user_band = args.band.as_deref().map(parse_band).transpose()?;
    let (geometry, shaft_hz) = bearing_of(args, sig)?;
    let prewhiten = !args.no_prewhiten;
    let n = sig.samples.len();
    let mut r = EnvelopeReport {
        signal: sig.source.clone(),
        fs_hz: fs,
        n_samples: n,
        duration_s: n as f64 / fs,
        prewhiten,
        amplitude_units: if prewhiten {
            "squared-envelope amplitude of the pre-whitened signal (whitened units^2)"
        } else {
            "squared-envelope amplitude, signal units^2"
        },
        shaft_hz,
        band_hz: [0.0; 2],
        band_source: BandSource::User,
        bands_tried: None,
        kurtogram_best: None,
        df_hz: 0.0,
        peaks: Vec::new(),
        fault_frequencies_hz: None,
        verdict: None,
        families: None,
        notes: None,
        also_present: None,
        envelope_spectrum: EnvelopeCurve { frequency_hz: Vec::new(), amplitude: Vec::new() },
        kurtogram: None,
    };
    if let (Some(g), Some(fr)) = (geometry, shaft_hz) {
        let opts = IdentifyOptions { band: user_band, prewhiten, n_peaks: args.peaks, ..Default::default() };
        let d = diag::identify(&sig.samples, fs, &g, fr, &opts)?;
        let ff = d.fault_frequencies;
        r.band_hz = [d.band.lo_hz, d.band.hi_hz];
        r.band_source = d.band_source;
        r.bands_tried = Some(d.bands_tried);
        r.kurtogram_best = d.kurtogram_best;
        r.df_hz = d.df_hz;
        r.envelope_spectrum = curve(&d.envelope_spectrum, &d.band);
        r.peaks = d.peaks;
        r.fault_frequencies_hz = Some(FaultLines {
            shaft: ff.shaft,
            ftf: ff.ftf,
            bsf: ff.bsf,
            two_bsf: 2.0 * ff.bsf,
            bpfo: ff.bpfo,
            bpfi: ff.bpfi,
        });
        r.verdict = Some(d.verdict);
        r.families = Some(d.families);
        r.notes = Some(d.notes);
        r.also_present = Some(d.also_present);
        r.kurtogram = if args.kurtogram_map { d.kurtogram } else { None };
        return Ok(r);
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
    r.peaks = s.peaks(args.peaks, s.df, s.frequency(s.values.len() - 1));
    r.band_hz = [band.lo_hz, band.hi_hz];
    r.band_source = source;
    r.kurtogram_best = best.as_ref().map(|k| k.best);
    r.df_hz = s.df;
    r.envelope_spectrum = curve(&s, &band);
    r.kurtogram = if args.kurtogram_map { best } else { None };
    Ok(r)
}

/// Runs `spindle envelope`.
pub fn run(args: Args) -> anyhow::Result<()> {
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
    let (n, fs) = (r.n_samples, super::common::rounded(r.fs_hz));
    match (&r.fault_frequencies_hz, r.shaft_hz) {
        (Some(ff), Some(fr)) => {
            out!("{}: {} samples at {fs} Hz ({:.3} s), shaft {fr:.3} Hz", r.signal, n, r.duration_s);
            let tried = r.bands_tried.unwrap_or(1);
            out!(
                "band {:.0}-{:.0} Hz ({}{}), resolution {:.3} Hz",
                r.band_hz[0],
                r.band_hz[1],
                source_name(r.band_source),
                if tried > 1 { format!(", {tried} bands tried") } else { String::new() },
                r.df_hz
            );
            out!(
                "kinematic: fr {:.2}  FTF {:.2}  BSF {:.2}  BPFO {:.2}  BPFI {:.2} Hz",
                ff.shaft,
                ff.ftf,
                ff.bsf,
                ff.bpfo,
                ff.bpfi
            );
            if let Some(v) = &r.verdict {
                out!("verdict: {v}");
            }
            for note in r.notes.iter().flatten() {
                out!("  note: {note}");
            }
            print_families(r.families.as_deref().unwrap_or(&[]))?;
        }
        _ => {
            out!("{}: {} samples at {fs} Hz ({:.3} s)", r.signal, n, r.duration_s);
            out!(
                "band {:.0}-{:.0} Hz ({}), resolution {:.3} Hz",
                r.band_hz[0],
                r.band_hz[1],
                source_name(r.band_source),
                r.df_hz
            );
            out!("(no bearing given: peaks only)");
        }
    }
    print_peaks(&r.peaks)?;
    Ok(())
}

/// Draws the envelope spectrum from two bins up (the DC bin is the squared envelope's
/// mean), up to 3.5 BPFI with a bearing (up to the band's width without), with FTF,
/// the shaft rate, 1-3x BPFO, 1-3x BPFI and 2BSF marked and the verdict in the title.
pub fn plot(r: &EnvelopeReport, path: &std::path::Path) -> anyhow::Result<()> {
    let c = &r.envelope_spectrum;
    let fmax = r.fault_frequencies_hz.map_or(f64::INFINITY, |f| 3.5 * f.bpfi);
    let fmax = fmax.min(c.frequency_hz.last().copied().unwrap_or(0.0));
    let mut markers = Vec::new();
    if let Some(f) = r.fault_frequencies_hz {
        markers.push((f.ftf, "FTF".to_string()));
        markers.push((f.shaft, "fr".to_string()));
        for k in 1..=3 {
            let n = if k == 1 { String::new() } else { k.to_string() };
            markers.push((k as f64 * f.bpfo, format!("{n}BPFO")));
            markers.push((k as f64 * f.bpfi, format!("{n}BPFI")));
        }
        markers.push((f.two_bsf, "2BSF".to_string()));
        markers.retain(|m| m.0 <= fmax);
    }
    let verdict = r.verdict.map_or("no bearing given".to_string(), |v| format!("verdict {v}"));
    let title = format!("{}: squared envelope, band {:.0}-{:.0} Hz, {verdict}", r.signal, r.band_hz[0], r.band_hz[1]);
    spindle_plot::line_plot(
        path,
        &spindle_plot::Figure {
            title: &title,
            x_label: "frequency (Hz)",
            y_label: if r.prewhiten {
                "squared envelope (whitened units^2)"
            } else {
                "squared envelope (signal units^2)"
            },
            series: vec![spindle_plot::Series { label: "SES", x: &c.frequency_hz, y: &c.amplitude }],
            markers,
            log_y: false,
            x_range: Some((2.0 * r.df_hz, fmax)),
        },
    )?;
    Ok(())
}

fn print_families(families: &[FamilyEvidence]) -> std::io::Result<()> {
    for e in families {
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
