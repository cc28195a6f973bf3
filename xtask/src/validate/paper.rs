//! The paper's study (Li, Cao, Chen 2015, section 5) on the representative reference
//! spindle: the six time-simulation cases of `data/cases/`, their nose acceleration,
//! envelope spectra (diagnosed by `diag`) and the front bearing's radial stiffness
//! history, with figures.

use std::path::PathBuf;

use anyhow::{Context, Result, anyhow};
use diag::{EnvelopeKind, Family, IdentifyOptions, Verdict, Window};
use spindle_dynamics::catalogue::Catalogue;
use spindle_dynamics::measurement::{NoiseSpec, SlipSpec};
use spindle_dynamics::simulate::{CaseSpec, Response, RunOptions, run_case};

use super::{Ctx, Row};
use spindle_plot::{Figure, Series, line_plot};

/// (case file, expected verdict, short name)
type Case = (&'static str, &'static [Verdict], &'static str);

/// The paper's six cases.
const CASES: &[Case] = &[
    ("healthy.toml", &[Verdict::Healthy], "healthy"),
    ("outer-1mm.toml", &[Verdict::OuterRace], "outer"),
    ("inner-1mm.toml", &[Verdict::InnerRace], "inner"),
    ("outer-2x72.toml", &[Verdict::OuterRace], "outer2"),
    ("inner-2x72.toml", &[Verdict::InnerRace], "inner2"),
    ("outer-inner.toml", &[Verdict::OuterRace, Verdict::InnerRace], "outer_inner"),
];

/// How a case is run: the time step, and whether the record is made to look measured:
/// an accelerometer noise floor of 1e-3 (m/s^2)/sqrt(Hz) (about 100 ug/sqrt(Hz), a
/// general-purpose IEPE accelerometer with its conditioning: 0.16 m/s^2 RMS at the
/// 50 kHz output rate, against 0.02 m/s^2 of the healthy and ~10 m/s^2 of the defective
/// spindles' nose acceleration), and a 1.5 % cage-speed jitter per ball-passage period (1.2 % on the passage
/// intervals) with a 1 % mean slip.
#[derive(Clone, Copy, PartialEq)]
struct Variant {
    tag: &'static str,
    dt: Option<f64>,
    measured: bool,
}

const PLAIN: Variant = Variant { tag: "dt 10 us", dt: None, measured: false };
const FINE: Variant = Variant { tag: "dt 5 us", dt: Some(5e-6), measured: false };
const MEASURED: Variant = Variant { tag: "accelerometer noise + slip 1.5 %", dt: None, measured: true };

struct Run {
    name: &'static str,
    expected: &'static [Verdict],
    variant: Variant,
    resp: Response,
}

/// The variants and the run duration (s): quick 0.2 s, full 1.0 s (every diagnosis
/// duration, 0.2, 0.5 and 1.0 s, is a prefix of the one run: same start, same dynamics).
fn plan(ctx: &Ctx) -> (Vec<Variant>, f64) {
    if ctx.quick { (vec![PLAIN, MEASURED], 0.2) } else { (vec![PLAIN, FINE, MEASURED], 1.0) }
}

fn run_all(ctx: &Ctx) -> Result<Vec<Run>> {
    let cat = Catalogue::builtin();
    let (variants, duration) = plan(ctx);
    let jobs: Vec<(&Case, Variant)> = variants.iter().flat_map(|v| CASES.iter().map(move |c| (c, *v))).collect();
    // the runs are independent and each one is sequential: a shared queue, one worker
    // per core (results are bit-identical whatever the order)
    let next = std::sync::atomic::AtomicUsize::new(0);
    let workers = std::thread::available_parallelism().map_or(2, |n| n.get()).min(jobs.len());
    let results: Vec<(usize, Result<Run>)> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..workers)
            .map(|_| {
                let (cat, jobs, next) = (&cat, &jobs, &next);
                s.spawn(move || {
                    let mut out = Vec::new();
                    loop {
                        let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        let Some(&((file, expected, name), variant)) = jobs.get(i) else { break };
                        out.push((i, run_one(ctx, cat, file, expected, name, variant, duration)));
                    }
                    out
                })
            })
            .collect();
        handles.into_iter().flat_map(|h| h.join().expect("case thread panicked")).collect()
    });
    let mut results = results;
    results.sort_by_key(|r| r.0);
    results.into_iter().map(|r| r.1).collect()
}

fn run_one(
    ctx: &Ctx,
    cat: &Catalogue,
    file: &str,
    expected: &'static [Verdict],
    name: &'static str,
    variant: Variant,
    duration: f64,
) -> Result<Run> {
    let path: PathBuf = ctx.data(&format!("cases/{file}"));
    let mut case = CaseSpec::load(&path)?;
    if variant.measured {
        case.noise = Some(NoiseSpec { snr_db: None, acc_density: Some(1e-3), seed: 7 });
        case.slip = Some(SlipSpec { jitter: 0.015, mean: 0.01, seed: 11 });
    }
    let opts = RunOptions { duration: Some(duration), dt: variant.dt, ..Default::default() };
    let resp = run_case(&case, &path, cat, opts).with_context(|| format!("case {file} ({})", variant.tag))?;
    Ok(Run { name, expected, variant, resp })
}

/// The diagnosis settings: a noise-free, slip-free record needs no speed tolerance
/// beyond the peak refinement (0.5 %) and no cepstral pre-whitening (on a noise-free
/// signal it lifts the round-off floor to the level of real lines); a record made to
/// look measured is diagnosed exactly as a measured one, with the defaults.
fn diagnosis_options(v: Variant) -> IdentifyOptions {
    if v.measured {
        IdentifyOptions::default()
    } else {
        IdentifyOptions { prewhiten: false, speed_tolerance: 0.005, ..IdentifyOptions::default() }
    }
}

/// Whether a diagnosis is right for a case: its verdict, and for the combined case both
/// families present; and no fault family present that the case does not contain.
fn diagnosis_ok(d: &diag::Diagnosis, expected: &[Verdict]) -> bool {
    let fam = |v: &Verdict| match v {
        Verdict::OuterRace => Some(Family::OuterRace),
        Verdict::InnerRace => Some(Family::InnerRace),
        Verdict::Ball => Some(Family::Ball),
        _ => None,
    };
    let wanted: Vec<Family> = expected.iter().filter_map(fam).collect();
    let verdict_ok = if expected.len() == 1 { d.verdict == expected[0] } else { expected.contains(&d.verdict) };
    let families_ok =
        [Family::OuterRace, Family::InnerRace, Family::Ball].iter().all(|f| d.has(*f) == wanted.contains(f));
    verdict_ok && families_ok
}

/// Times (s) at which `k` drops: it falls below `median - 0.25 (median - min)` after
/// having recovered above `median - 0.1 (median - min)` (hysteresis, so that the jagged
/// bottom of one drop is not counted twice). One per ball crossing a defect; the
/// discrete-ball ripple of a healthy bearing (< 1 % of k) stays above both levels when
/// the defect drops are ~10 % deep.
fn drop_times(t: &[f64], k: &[f64]) -> Vec<f64> {
    let mut s = k.to_vec();
    s.sort_by(f64::total_cmp);
    let med = s[s.len() / 2];
    let span = med - s[0];
    let (lo, hi) = (med - 0.25 * span, med - 0.1 * span);
    let mut armed = true;
    let mut out = Vec::new();
    for i in 0..k.len() {
        if armed && k[i] < lo {
            out.push(t[i]);
            armed = false;
        } else if !armed && k[i] > hi {
            armed = true;
        }
    }
    out
}

/// Fundamental rate (Hz) of a periodic pulse train in `k` (e.g. the stiffness drops),
/// by the harmonic sum `S(f0) = sum_{h=1..10} |X(h f0)|` of the detrended, Hann-windowed
/// signal, maximised over `f0` in `[fmin, fmax]`: first on a grid of df/4 (df = 1/T),
/// then refined on a grid of df/400 around the best point. With 10 harmonics the
/// estimate resolves f0 to about df/10.
fn pulse_rate(t: &[f64], k: &[f64], fmin: f64, fmax: f64) -> f64 {
    let n = k.len();
    let mean = k.iter().sum::<f64>() / n as f64;
    let x: Vec<f64> = (0..n)
        .map(|i| (k[i] - mean) * (0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / (n - 1) as f64).cos()))
        .collect();
    let dt = t[1] - t[0];
    let dft = |f: f64| -> f64 {
        // direct DFT at an arbitrary frequency, by a rotating phasor
        let (s, c) = (2.0 * std::f64::consts::PI * f * dt).sin_cos();
        let (mut re, mut im, mut pr, mut pi) = (0.0, 0.0, 1.0f64, 0.0f64);
        for &v in &x {
            re += v * pr;
            im -= v * pi;
            let npr = pr * c - pi * s;
            pi = pr * s + pi * c;
            pr = npr;
        }
        (re * re + im * im).sqrt()
    };
    let score = |f0: f64| (1..=10).map(|h| dft(h as f64 * f0)).sum::<f64>();
    let df = 1.0 / (n as f64 * dt);
    let mut best = (fmin, f64::NEG_INFINITY);
    let mut f0 = fmin;
    while f0 <= fmax {
        let v = score(f0);
        if v > best.1 {
            best = (f0, v);
        }
        f0 += 0.25 * df;
    }
    let centre = best.0;
    for i in -100..=100 {
        let f0 = centre + i as f64 * df / 400.0;
        let v = score(f0);
        if v > best.1 {
            best = (f0, v);
        }
    }
    best.0
}

/// Lengths of record (s) each run is diagnosed on (those not longer than the run).
const DIAGNOSIS_DURATIONS: [f64; 3] = [0.2, 0.5, 1.0];

/// The rows.
pub fn rows(ctx: &Ctx) -> Result<Vec<Row>> {
    let runs = run_all(ctx)?;
    let cat = Catalogue::builtin();
    let geom = cat.get("B7010C")?.kinematics();
    let mut rows = Vec::new();
    let mut table: Vec<String> = Vec::new();
    for run in &runs {
        let r = &run.resp;
        let s = &r.summary;
        let fs = s.sample_rate_hz;
        let t = r.column("t").ok_or_else(|| anyhow!("no t column"))?;
        let acc = r.column("shaft@0.0:y:acc").ok_or_else(|| anyhow!("no nose acceleration column"))?;
        let kyy = r.column("B1:kyy").ok_or_else(|| anyhow!("no B1 stiffness column"))?;
        let fr = s.speed_rpm / 60.0;
        let ff = geom.frequencies(fr);
        rows.push(Row::check(
            format!("{} [{}]: run", run.name, run.variant.tag),
            format!(
                "{} steps, {:.2} s wall, real-time factor {:.3}, Newton max {} it, max residual {:.1e} m",
                s.steps, s.run_time_s, s.real_time_factor, s.max_newton_iterations, s.max_residual
            ),
            "finite signals",
            acc.iter().chain(&kyy).all(|v| v.is_finite()),
        ));
        let d = diagnosis_rows(run, &acc, fs, &geom, fr, &mut rows)?;
        if run.variant != PLAIN {
            if run.variant.measured {
                measured_figures(ctx, run, &t, &acc, &d)?;
            }
            continue;
        }
        if run.name == "outer" || run.name == "inner" {
            table.extend(paper_lines(run.name, &d, &ff));
        }
        if run.name == "outer" {
            orbit(ctx, r)?;
        }
        stiffness_rows(run.name, &t, &acc, &kyy, fs, &ff, &mut rows)?;
        figures(ctx, run.name, &t, &acc, &kyy, fs, &d, &ff)?;
    }
    paper_table(ctx, &runs, &table);
    Ok(rows)
}

/// The diagnosis rows of one run, on every prefix of its record; returns the diagnosis
/// of the longest.
fn diagnosis_rows(
    run: &Run,
    acc: &[f64],
    fs: f64,
    geom: &bearing_kinematics::KinematicGeometry,
    fr: f64,
    rows: &mut Vec<Row>,
) -> Result<diag::Diagnosis> {
    let s = &run.resp.summary;
    // ---- diagnosis of the nose acceleration, on every prefix of the record -------
    let opts = diagnosis_options(run.variant);
    let mut d_full = None;
    for &dur in DIAGNOSIS_DURATIONS.iter().filter(|&&d| d <= s.duration + 0.5 / fs) {
        let n = ((dur * fs).round() as usize).min(acc.len());
        let d = diag::identify(&acc[..n], fs, geom, fr, &opts)?;
        // A measured-looking 0.2 s record of the combined case loses the inner race's
        // sidebands (fi - 2fr lies 1.1 bins from BPFO at df = 5 Hz, slip smears
        // fi + 2fr): it is found by its carrier comb beside the outer race (diag's
        // second-defect rule), and the row asks for both families like the others.
        let mut present: Vec<String> =
            d.families.iter().filter(|f| f.present).map(|f| format!("{:?} ({:.3e})", f.family, f.score)).collect();
        present.extend(
            d.also_present
                .iter()
                .map(|a| format!("{:?} ({:.3e}, band {:.0}-{:.0} Hz)", a.family, a.score, a.band.lo_hz, a.band.hi_hz)),
        );
        rows.push(Row::check(
            format!("{} [{}, {dur} s]: envelope diagnosis of the nose y acceleration", run.name, run.variant.tag),
            format!(
                "verdict {}, band {:.0}-{:.0} Hz ({:?}), families present: [{}]",
                d.verdict,
                d.band.lo_hz,
                d.band.hi_hz,
                d.band_source,
                present.join(", ")
            ),
            format!("{:?}, no other fault family", run.expected.iter().map(|v| v.to_string()).collect::<Vec<_>>()),
            diagnosis_ok(&d, run.expected),
        ));
        d_full = Some(d);
    }
    d_full.ok_or_else(|| anyhow!("{}: record shorter than 0.2 s", run.name))
}

/// The stiffness-history (and healthy-spectrum) rows of a plain run.
fn stiffness_rows(
    name: &str,
    t: &[f64],
    acc: &[f64],
    kyy: &[f64],
    fs: f64,
    ff: &bearing_kinematics::FaultFrequencies,
    rows: &mut Vec<Row>,
) -> Result<()> {
    let fr = ff.shaft;
    // ---- stiffness history ---------------------------------------------------------
    let (kmin, kmax) = kyy.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    let drops = drop_times(t, kyy);
    let period =
        if drops.len() > 2 { (drops[drops.len() - 1] - drops[0]) / (drops.len() - 1) as f64 } else { f64::NAN };
    match name {
        "outer" => {
            // one drop per ball over the defect: period 1/BPFO. Drop times are resolved
            // to one sample (20 us) over ~30 periods: 0.5 % is several times that.
            rows.push(
                Row::rel("outer: B1 stiffness drop rate from drop times (Hz) vs BPFO", 1.0 / period, ff.bpfo, 5e-3)
                    .consistency(),
            );
            // the harmonic-sum estimate resolves ~df/10 = 0.5 Hz at 0.2 s: 0.5 %
            let rate = pulse_rate(t, kyy, 50.0, 400.0);
            rows.push(
                Row::rel("outer: B1 stiffness pulse rate, harmonic sum (Hz) vs BPFO", rate, ff.bpfo, 5e-3)
                    .consistency(),
            );
            rows.push(Row::info(
                "outer: B1 radial stiffness range (N/m)",
                format!("{kmin:.3e} .. {kmax:.3e} (drop {:.1} %)", 100.0 * (1.0 - kmin / kmax)),
                "paper Fig. 10: 1.05e8 .. 1.25e8 (16 % drop); the Jones model at the paper's 10 um per bearing is ~2.7x stiffer (see ARCHITECTURE.md)",
            ));
        }
        "inner" => {
            // the drops are modulated by the defect's turning azimuth (k_yy sees a drop
            // at azimuth phi as cos^2 phi): counting misses the shallow ones, the
            // harmonic sum does not (resolution df/10 = 0.5 Hz at 0.2 s: 0.5 %)
            let rate = pulse_rate(t, kyy, 50.0, 400.0);
            rows.push(
                Row::rel("inner: B1 stiffness pulse rate, harmonic sum (Hz) vs BPFI", rate, ff.bpfi, 5e-3)
                    .consistency(),
            );
            // the drop depth changes with the defect's position in the rotating load
            let depths = drop_depths(t, kyy, &drops);
            let (dmin, dmax) = depths.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
            rows.push(Row::check(
                "inner: B1 stiffness drops vary with the rotating load",
                format!("drop depths {dmin:.3e} .. {dmax:.3e} N/m over {} drops", depths.len()),
                "not all the same (paper Fig. 13)",
                depths.len() > 3 && dmax > 1.05 * dmin,
            ));
        }
        "healthy" => {
            let spec = diag::amplitude_spectrum(acc, fs, Window::Hann, true)?;
            let peak = spec.peaks(1, 2.0, 0.5 * fs).first().copied();
            let f_peak = peak.map_or(f64::NAN, |p| p.hz);
            // the unbalance line dominates; resolution fs/N (2-5 Hz)
            rows.push(Row::check(
                "healthy: strongest line of the nose acceleration is the shaft rate",
                format!("{f_peak:.2} Hz"),
                format!("fr = {fr:.2} Hz +/- {:.1} Hz (resolution)", spec.df),
                (f_peak - fr).abs() <= spec.df,
            ));
            rows.push(Row::check(
                "healthy: B1 radial stiffness range (N/m)",
                format!(
                    "{kmin:.4e} .. {kmax:.4e} (ripple {:.2} % from the discrete balls)",
                    100.0 * (1.0 - kmin / kmax)
                ),
                "no defect drops (ripple < 2 %)",
                kmax > 0.0 && 1.0 - kmin / kmax < 0.02,
            ));
        }
        _ => {}
    }
    Ok(())
}

/// The report's side-by-side table of the paper's lines.
fn paper_table(ctx: &Ctx, runs: &[Run], table: &[String]) {
    if !table.is_empty() {
        let dur = runs.iter().find(|r| r.variant == PLAIN).map_or(0.0, |r| r.resp.summary.duration);
        ctx.section(
            "paper",
            format!(
                "### The paper's envelope lines, side by side\n\n\
             Each line the paper names in section 5, at the frequency it prints, at the frequency its own \
             Table 1 gives (the B7010C at 1000 rpm, nominal contact angle), and the local maximum of the \
             simulated squared-envelope spectrum nearest to the Table 1 value ({dur} s record, dt 10 us, \
             the band the diagnosis chose; amplitude relative to the strongest line below 700 Hz). The \
             printed 152/198 Hz are not reproduced by Table 1's own data; the simulation sits on Table 1.\n\n\
             | line | case | paper (Hz) | Table 1 (Hz) | simulation (Hz) | relative amplitude |\n\
             |---|---|---|---|---|---|\n{}\n\n\
             The front bearing's radial stiffness: the paper's Fig. 10 spans 1.05-1.25e8 N/m. With Jones' \
             model and the 10 um per bearing reading of the preload, B1 is about 2.7 times stiffer \
             (the rows above, and ARCHITECTURE.md, 'Known deviations'); a lone B7010C reaches 1.15e8 N/m \
             at about 2 um (bearing group). The defect signatures (drops at BPFO, BPFI modulated by the \
             defect's azimuth) do not depend on that level.",
                table.join("\n")
            ),
        );
    }
}

/// The paper's named lines for the outer (fo, 2fo, 3fo, fr) or inner (fi, fi +- 2fr,
/// 2fr) case: printed frequency, Table 1 frequency, and the simulated spectrum's local
/// maximum nearest to the latter (within 3 bins), as markdown table rows.
fn paper_lines(case: &str, d: &diag::Diagnosis, ff: &bearing_kinematics::FaultFrequencies) -> Vec<String> {
    let (fo, fi, fr) = (ff.bpfo, ff.bpfi, ff.shaft);
    let lines: Vec<(&str, f64, f64)> = if case == "outer" {
        vec![("fo", 152.0, fo), ("2fo", 304.0, 2.0 * fo), ("3fo", 456.0, 3.0 * fo), ("fr", 16.7, fr)]
    } else {
        vec![
            ("fi", 198.0, fi),
            ("fi - 2fr", 198.0 - 33.3, fi - 2.0 * fr),
            ("fi + 2fr", 198.0 + 33.3, fi + 2.0 * fr),
            ("2fr", 33.3, 2.0 * fr),
        ]
    };
    let es = &d.envelope_spectrum;
    let top = es.peaks(1, es.df, 700.0).first().map_or(f64::NAN, |p| p.amplitude);
    lines
        .into_iter()
        .map(|(name, printed, table)| {
            let hw = 3.0 * es.df;
            let found = es
                .peaks(20, table - hw, table + hw)
                .into_iter()
                .min_by(|a, b| (a.hz - table).abs().total_cmp(&(b.hz - table).abs()));
            let (f, a) = found.map_or(("none".to_string(), "-".to_string()), |p| {
                (format!("{:.2}", p.hz), format!("{:.3}", p.amplitude / top))
            });
            format!("| {name} | {case} | {printed:.1} | {table:.2} | {f} | {a} |")
        })
        .collect()
}

/// Depth of each stiffness drop: median level minus the minimum within half a period.
fn drop_depths(t: &[f64], k: &[f64], drops: &[f64]) -> Vec<f64> {
    let mut s = k.to_vec();
    s.sort_by(f64::total_cmp);
    let med = s[s.len() / 2];
    let dt = t[1] - t[0];
    let half = if drops.len() > 1 { 0.5 * (drops[1] - drops[0]) } else { 0.0 };
    drops
        .iter()
        .map(|&td| {
            let i0 = ((td - t[0]) / dt) as usize;
            let i1 = (i0 + (half / dt) as usize).min(k.len());
            med - k[i0..i1].iter().copied().fold(f64::INFINITY, f64::min)
        })
        .collect()
}

#[allow(clippy::too_many_arguments)]
fn figures(
    ctx: &Ctx,
    name: &str,
    t: &[f64],
    acc: &[f64],
    kyy: &[f64],
    fs: f64,
    d: &diag::Diagnosis,
    ff: &bearing_kinematics::FaultFrequencies,
) -> Result<()> {
    let band = &d.band;
    let n = t.iter().position(|&v| v > 0.2).unwrap_or(t.len());
    line_plot(
        &ctx.out_dir.join(format!("paper_{name}_acceleration.png")),
        &Figure {
            title: &format!("{name}: nose acceleration, y"),
            x_label: "time (s)",
            y_label: "acceleration (m/s^2)",
            series: vec![Series { label: "a_y", x: &t[..n], y: &acc[..n] }],
            markers: vec![],
            log_y: false,
            x_range: None,
        },
    )?;
    line_plot(
        &ctx.out_dir.join(format!("paper_{name}_stiffness.png")),
        &Figure {
            title: &format!("{name}: radial stiffness k_yy of bearing B1"),
            x_label: "time (s)",
            y_label: "stiffness (N/m)",
            series: vec![Series { label: "k_yy", x: &t[..n], y: &kyy[..n] }],
            markers: vec![],
            log_y: false,
            x_range: None,
        },
    )?;
    let es = diag::envelope_spectrum(acc, fs, band, EnvelopeKind::Envelope, Window::Hann)?;
    let f: Vec<f64> = (0..es.values.len()).map(|k| es.frequency(k)).collect();
    let markers = paper_markers(name, ff);
    line_plot(
        &ctx.out_dir.join(format!("paper_{name}_envelope.png")),
        &Figure {
            title: &format!(
                "{name}: envelope spectrum, band {:.0}-{:.0} Hz, verdict {}",
                band.lo_hz, band.hi_hz, d.verdict
            ),
            x_label: "frequency (Hz)",
            y_label: "amplitude (m/s^2)",
            series: vec![Series { label: "envelope", x: &f, y: &es.values }],
            markers,
            log_y: false,
            // from three bins up: the envelope's DC (its mean) would flatten the lines
            x_range: Some((3.0 * es.df, 600.0)),
        },
    )?;
    Ok(())
}

/// The squared-envelope spectrum that a record made to look measured was diagnosed on,
/// with the verdict in the title.
fn measured_figures(ctx: &Ctx, run: &Run, t: &[f64], acc: &[f64], d: &diag::Diagnosis) -> Result<()> {
    let es = &d.envelope_spectrum;
    let f: Vec<f64> = (0..es.values.len()).map(|k| es.frequency(k)).collect();
    let ff = &d.fault_frequencies;
    let markers = paper_markers(run.name, ff);
    line_plot(
        &ctx.out_dir.join(format!("paper_{}_measured_envelope.png", run.name)),
        &Figure {
            title: &format!(
                "{} with accelerometer noise (1e-3 (m/s^2)/sqrt(Hz)) and slip (1.5 %): squared envelope, band {:.0}-{:.0} Hz, verdict {}",
                run.name, d.band.lo_hz, d.band.hi_hz, d.verdict
            ),
            x_label: "frequency (Hz)",
            y_label: "squared-envelope amplitude (whitened units^2)",
            series: vec![Series { label: "squared envelope", x: &f, y: &es.values }],
            markers,
            log_y: false,
            x_range: Some((2.0 * es.df, 600.0)),
        },
    )?;
    let n = t.iter().position(|&v| v > 0.2).unwrap_or(t.len());
    Ok(line_plot(
        &ctx.out_dir.join(format!("paper_{}_measured_acceleration.png", run.name)),
        &Figure {
            title: &format!(
                "{} with accelerometer noise (1e-3 (m/s^2)/sqrt(Hz)) and slip (1.5 %): nose acceleration, y",
                run.name
            ),
            x_label: "time (s)",
            y_label: "acceleration (m/s^2)",
            series: vec![Series { label: "a_y", x: &t[..n], y: &acc[..n] }],
            markers: vec![],
            log_y: false,
            x_range: None,
        },
    )?)
}

/// The nose orbit (z against y displacement) of the outer-race case, in um.
fn orbit(ctx: &Ctx, r: &Response) -> Result<()> {
    let um = |c: &str| -> Result<Vec<f64>> {
        Ok(r.column(c).ok_or_else(|| anyhow!("no column {c}"))?.iter().map(|v| v * 1e6).collect())
    };
    let (y, z) = (um("shaft@0.0:y:disp")?, um("shaft@0.0:z:disp")?);
    // the static deflection sits at the centre of the orbit: show the dynamic part
    let (my, mz) = (y.iter().sum::<f64>() / y.len() as f64, z.iter().sum::<f64>() / z.len() as f64);
    let y: Vec<f64> = y.iter().map(|v| v - my).collect();
    let z: Vec<f64> = z.iter().map(|v| v - mz).collect();
    Ok(line_plot(
        &ctx.out_dir.join("paper_outer_orbit.png"),
        &Figure {
            title: &format!("outer: nose orbit about its mean ({my:.2}, {mz:.2}) um"),
            x_label: "y displacement (um)",
            y_label: "z displacement (um)",
            series: vec![Series { label: "orbit", x: &y, y: &z }],
            markers: vec![],
            log_y: false,
            x_range: None,
        },
    )?)
}

/// The lines the paper names for a case, as figure markers: fr, and fo, 2fo, 3fo for an
/// outer-race defect, fi and fi +- 2fr for an inner-race one.
fn paper_markers(case: &str, ff: &bearing_kinematics::FaultFrequencies) -> Vec<(f64, String)> {
    let mut markers = vec![(ff.shaft, "fr".to_string())];
    if case.contains("outer") {
        markers.extend((1..=3).map(|k| (k as f64 * ff.bpfo, format!("{k}fo"))));
    }
    if case.contains("inner") {
        markers.extend([
            (ff.bpfi, "fi".to_string()),
            (ff.bpfi - 2.0 * ff.shaft, "fi-2fr".into()),
            (ff.bpfi + 2.0 * ff.shaft, "fi+2fr".into()),
        ]);
    }
    markers
}
