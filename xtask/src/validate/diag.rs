//! Validation rows of the `diag` group: spectra and envelope analysis against known
//! answers on synthetic signals, and the fault verdicts on every measured record of
//! `data/real` (MFPT), including the healthy baseline.
use super::{Ctx, Row};
use diag::io::{ReadOptions, read_signal};
use diag::synth::impulse_train;
use diag::testing::{self, mfpt_geometry as mfpt};
use diag::*;
use spindle_plot::{Figure, Series, heat_map, line_plot};
use std::f64::consts::PI;

fn synthetic(ctx: &Ctx, rows: &mut Vec<Row>) -> anyhow::Result<()> {
    // flat-top reads a tone's amplitude half a bin off-centre (ripple 0.01 dB = 0.12 %)
    let (n, fs) = (4096usize, 1024.0);
    let x: Vec<f64> = (0..n).map(|i| 2.0 * (2.0 * PI * 100.125 * i as f64 / fs).cos()).collect();
    let s = amplitude_spectrum(&x, fs, Window::FlatTop, true)?;
    let p = s.peaks(1, 50.0, 150.0)[0];
    rows.push(Row::rel("flat-top amplitude of a 2.0 tone half a bin off", p.amplitude, 2.0, 2e-3));
    let s = amplitude_spectrum(&x, fs, Window::Hann, true)?;
    let p = s.peaks(1, 50.0, 150.0)[0];
    rows.push(Row::rel("Hann peak frequency (parabolic), tone at 100.125 Hz", p.hz, 100.125, 0.1 * s.df / 100.125));

    let (fs, fr, slip) = (testing::FS, testing::SHAFT_HZ, testing::SLIP);
    // seeds 1..=5, one per case
    for (fault, seed) in testing::Fault::ALL.into_iter().zip(1..) {
        let (name, want) = (fault.name(), fault.verdict());
        let x = impulse_train(&fault.train(seed));
        if fault == testing::Fault::OuterRace {
            let k = fast_kurtogram(&x, fs, &KurtogramOptions::default())?;
            let b = k.best;
            rows.push(Row::check(
                "synthetic: kurtogram band holds the 7 kHz resonance",
                format!(
                    "centre {:.0} Hz, width {:.0} Hz, level {:.1}, SK {:.2}",
                    b.centre_hz, b.bandwidth_hz, b.level, b.kurtosis
                ),
                "abs(centre - 7000 Hz) <= width/2",
                (b.centre_hz - 7000.0).abs() <= 0.5 * b.bandwidth_hz,
            ));
        }
        let d = identify(&x, fs, &mfpt(), fr, &IdentifyOptions::default())?;
        rows.push(Row::check(
            format!("synthetic {name}: verdict"),
            format!("{} (band {:.0}-{:.0} Hz)", d.verdict, d.band.lo_hz, d.band.hi_hz),
            want.to_string(),
            d.verdict == want,
        ));
        if want == Verdict::OuterRace {
            let e = d.family(Family::OuterRace).map(|e| e.speed_factor).unwrap_or(f64::NAN);
            // the grid step of the joint fit is < 0.1 %
            rows.push(Row::rel("synthetic outer race: fitted speed factor (slip 1 %)", e, slip, 2e-3));
        }
    }
    let _ = ctx;
    Ok(())
}

struct Record {
    file: &'static str,
    want: Verdict,
    /// family and kinematic base line expected (Hz)
    line: Option<(Family, f64)>,
}

/// The rows and figures of one measured record.
fn record_rows(ctx: &Ctx, r: &Record, rows: &mut Vec<Row>) -> anyhow::Result<()> {
    let path = ctx.data(&format!("real/{}", r.file));
    let s = read_signal(&path, &ReadOptions::default())?;
    let fs = s.fs.ok_or_else(|| anyhow::anyhow!("{}: no sampling rate", r.file))?;
    let fr = s.shaft_hz.ok_or_else(|| anyhow::anyhow!("{}: no shaft speed", r.file))?;
    let g = s.geometry.unwrap_or_else(mfpt);
    let d = identify(&s.samples, fs, &g, fr, &IdentifyOptions::default())?;
    let evidence = match d
        .families
        .iter()
        .filter(|e| e.present && e.family != Family::Shaft)
        .max_by(|a, b| a.score.total_cmp(&b.score))
    {
        Some(e) => {
            let n = e.lines.iter().filter(|l| l.significant).count();
            format!("{:?} score {:.1}, {n} lines", e.family, e.score)
        }
        None => "no family present".to_string(),
    };
    rows.push(Row::check(
        format!("MFPT {}: verdict", r.file),
        format!("{} ({evidence}; band {:.0}-{:.0} Hz, {:?})", d.verdict, d.band.lo_hz, d.band.hi_hz, d.band_source),
        r.want.to_string(),
        d.verdict == r.want,
    ));
    if let Some((fam, nominal)) = r.line {
        let l = d.family(fam).map(|e| e.lines[0].found_hz).unwrap_or(f64::NAN);
        // measured lines sit 0.7-1 % below nominal (slip): 2 % bound (README)
        rows.push(Row::rel(format!("MFPT {}: fundamental line (Hz) vs kinematic", r.file), l, nominal, 0.02));
    }
    if r.want == Verdict::Healthy {
        false_alarm_row(&s, fs, &g, fr, r, rows)?;
    }
    envelope_figures(ctx, r, &d)
}

/// The false-alarm trap of a healthy record: the 120 Hz line demodulated from the whole
/// band must not read as an inner-race fault.
fn false_alarm_row(
    s: &diag::io::Signal,
    fs: f64,
    g: &bearing_kinematics::KinematicGeometry,
    fr: f64,
    r: &Record,
    rows: &mut Vec<Row>,
) -> anyhow::Result<()> {
    // the false-alarm trap: the 120 Hz line demodulated from the whole band
    let opts =
        IdentifyOptions { band: Some(Band::new(1000.0, 0.5 * fs - 1000.0)), prewhiten: false, ..Default::default() };
    let d2 = identify(&s.samples, fs, g, fr, &opts)?;
    let e = d2.family(Family::InnerRace);
    let l = e.map(|e| e.lines[0].clone());
    rows.push(Row::check(
        format!("MFPT {}: line near BPFI without sidebands is not inner race", r.file),
        match &l {
            Some(l) => format!(
                "{} (1xBPFI at {:.2} Hz, snr {:.1}; inner family present: {})",
                d2.verdict,
                l.found_hz,
                l.snr,
                e.is_some_and(|e| e.present)
            ),
            None => d2.verdict.to_string(),
        },
        "healthy",
        d2.verdict == Verdict::Healthy,
    ));
    Ok(())
}

/// The squared-envelope figure of a record (and the kurtogram map of the outer-race one).
fn envelope_figures(ctx: &Ctx, r: &Record, d: &Diagnosis) -> anyhow::Result<()> {
    // figure: squared-envelope spectrum up to 500 Hz with the kinematic lines
    let es = &d.envelope_spectrum;
    let kmax = es.bin(500.0);
    let fx: Vec<f64> = (0..=kmax).map(|k| es.frequency(k)).collect();
    // normalised by the median over the plotted range (pre-whitened records have
    // no physical unit): the y axis reads directly as a signal-to-floor ratio
    let mut sorted = es.values[1..=kmax].to_vec();
    sorted.sort_by(f64::total_cmp);
    let med = sorted[sorted.len() / 2].max(f64::MIN_POSITIVE);
    let fy: Vec<f64> = es.values[..=kmax].iter().map(|v| v / med).collect();
    let ff = d.fault_frequencies;
    let png = ctx.out_dir.join(format!("diag_{}.png", r.file.replace('.', "_")));
    line_plot(
        &png,
        &Figure {
            title: &format!(
                "{}: squared envelope, band {:.0}-{:.0} Hz, verdict {}",
                r.file, d.band.lo_hz, d.band.hi_hz, d.verdict
            ),
            x_label: "frequency (Hz)",
            y_label: "squared-envelope amplitude / median",
            series: vec![Series { label: "SES", x: &fx, y: &fy }],
            markers: vec![
                (ff.shaft, "fr".into()),
                (ff.bpfo, "BPFO".into()),
                (ff.bpfi, "BPFI".into()),
                (2.0 * ff.bsf, "2BSF".into()),
            ],
            log_y: false,
            // from two bins up: the DC bin is the squared envelope's mean
            x_range: Some((2.0 * es.df, 500.0)),
        },
    )?;
    if r.file == "mfpt_outer_race_1.f64"
        && let Some(k) = &d.kurtogram
    {
        let rows: Vec<(String, f64, Vec<f64>)> =
            k.levels.iter().map(|l| (format!("{:.1}", l.level), l.bandwidth_hz, l.kurtosis.clone())).collect();
        heat_map(
            &ctx.out_dir.join("diag_kurtogram_mfpt_outer_race_1.png"),
            &format!(
                "{}: fast kurtogram (spectral kurtosis), best {:.0}-{:.0} Hz",
                r.file,
                k.best.centre_hz - 0.5 * k.best.bandwidth_hz,
                k.best.centre_hz + 0.5 * k.best.bandwidth_hz
            ),
            "frequency (Hz)",
            &rows,
        )?;
    }
    Ok(())
}

fn measured(ctx: &Ctx, rows: &mut Vec<Row>) -> anyhow::Result<()> {
    let f = mfpt().frequencies(25.0);
    let recs = [
        Record { file: "mfpt_baseline_1.f64", want: Verdict::Healthy, line: None },
        Record { file: "mfpt_outer_race_1.f64", want: Verdict::OuterRace, line: Some((Family::OuterRace, f.bpfo)) },
        Record {
            file: "mfpt_inner_race_vload_1.f64",
            want: Verdict::InnerRace,
            line: Some((Family::InnerRace, f.bpfi)),
        },
        Record {
            file: "mfpt_inner_race_vload_4.f64",
            want: Verdict::InnerRace,
            line: Some((Family::InnerRace, f.bpfi)),
        },
        Record {
            file: "InnerRaceFault_vload_1.mat",
            want: Verdict::InnerRace,
            line: Some((Family::InnerRace, f.bpfi)),
        },
    ];
    for r in &recs {
        record_rows(ctx, r, rows)?;
    }
    // readers reject a truncated copy
    let src = std::fs::read(ctx.data("real/mfpt_outer_race_1.f64"))?;
    let tmp = ctx.out_dir.join("truncated.f64");
    std::fs::write(&tmp, &src[..src.len() - 3])?;
    let e = diag::io::read_f64(&tmp);
    rows.push(Row::check(
        "reader: truncated .f64 is rejected",
        match &e {
            Ok(_) => "accepted".to_string(),
            Err(e) => e.to_string().rsplit(": ").next().unwrap_or("").to_string(),
        },
        "error",
        e.is_err(),
    ));
    let _ = std::fs::remove_file(&tmp);
    Ok(())
}

/// The rows of this group.
pub fn rows(ctx: &Ctx) -> anyhow::Result<Vec<Row>> {
    let mut rows = Vec::new();
    synthetic(ctx, &mut rows)?;
    measured(ctx, &mut rows)?;
    Ok(rows)
}
