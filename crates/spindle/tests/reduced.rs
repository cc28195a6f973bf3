//! The reduced-order time integration (Craig-Bampton model of the structure, the
//! default) against the full FE model on the paper's cases: the front bearing's
//! stiffness history, the nose acceleration, the envelope lines and the verdicts; and its
//! convergence to the full model as fixed-interface modes are added.

use std::path::{Path, PathBuf};

use diag::{EnvelopeKind, IdentifyOptions, Window};
use spindle_dynamics::catalogue::Catalogue;
use spindle_dynamics::simulate::{CaseSpec, ReducedStep, Response, RunOptions, run_case};

fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data").join(rel)
}

fn run(file: &str, duration: f64, full: bool, modes: Option<usize>) -> Response {
    let path = data(&format!("cases/{file}"));
    let case = CaseSpec::load(&path).unwrap();
    let opts = RunOptions { duration: Some(duration), full, reduced_modes: modes, ..Default::default() };
    run_case(&case, &path, &Catalogue::builtin(), opts).unwrap()
}

/// The differences of a reduced run against the full one.
#[derive(Debug, Clone, Copy)]
struct Errors {
    /// Largest |k_red - k_full| of B1's k_yy over the full run's first value (the static
    /// state plus one step).
    kyy: f64,
    /// RMS of the nose y acceleration difference over the full run's RMS.
    acc_rms: f64,
}

fn errors(red: &Response, full: &Response) -> Errors {
    let k_r = red.column("B1:kyy").unwrap();
    let k_f = full.column("B1:kyy").unwrap();
    let a_r = red.column("shaft@0.0:y:acc").unwrap();
    let a_f = full.column("shaft@0.0:y:acc").unwrap();
    assert_eq!(k_r.len(), k_f.len());
    let kyy = k_r.iter().zip(&k_f).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / k_f[0];
    let rms = |v: &mut dyn Iterator<Item = f64>| {
        let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x * x, n + 1));
        (s / n as f64).sqrt()
    };
    let acc_rms = rms(&mut a_r.iter().zip(&a_f).map(|(a, b)| a - b)) / rms(&mut a_f.iter().copied());
    Errors { kyy, acc_rms }
}

/// Amplitude of the squared-envelope line nearest `hz` (within 3 bins) in `band`.
fn line(acc: &[f64], fs: f64, band: &diag::Band, hz: f64) -> f64 {
    let es = diag::envelope_spectrum(acc, fs, band, EnvelopeKind::Squared, Window::Hann).unwrap();
    let hw = 3.0 * es.df;
    es.peaks(20, hz - hw, hz + hw)
        .into_iter()
        .min_by(|a, b| (a.hz - hz).abs().total_cmp(&(b.hz - hz).abs()))
        .map_or(f64::NAN, |p| p.amplitude)
}

/// The six paper cases, reduced against full over the paper's 0.2 s record. The
/// tolerances are the acceptance criteria of the reduced model: B1's k_yy within 0.5 % of
/// its static value (the stiffness drops at the defect are 5-15 %), the nose
/// acceleration within 1 % RMS, the envelope lines the diagnosis rests on (fo and 2fo
/// for an outer-race defect, fi for an inner-race one) within 2 % in the band the full
/// model's diagnosis chose (12.5-25 kHz for the defect cases), and the same verdict and
/// families. Measured with the cutoff rule (159 modes below 31.8 kHz and 37 residual
/// vectors, 234 coordinates at dt = 10 us): k_yy 2e-9, acceleration 1e-4 .. 3e-4 RMS,
/// lines below 3e-4: the tolerances leave a wide margin, and a reduction without the
/// residual vectors at a 30 kHz cutoff fails the line check (6.6 %).
#[test]
fn reduced_model_matches_the_full_model_on_the_paper_cases() {
    let cat = Catalogue::builtin();
    let geom = cat.get("B7010C").unwrap().kinematics();
    let opts = IdentifyOptions { prewhiten: false, speed_tolerance: 0.005, ..IdentifyOptions::default() };
    let cases: [(&str, &[&str]); 6] = [
        ("healthy.toml", &[]),
        ("outer-1mm.toml", &["fo", "2fo"]),
        ("inner-1mm.toml", &["fi"]),
        ("outer-2x72.toml", &["fo", "2fo"]),
        ("inner-2x72.toml", &["fi"]),
        ("outer-inner.toml", &["fo", "2fo", "fi"]),
    ];
    let dur = 0.2;
    for (file, lines) in cases {
        let full = run(file, dur, true, None);
        let red = run(file, dur, false, None);
        let basis = red.summary.reduced_basis.clone().expect("the default is the reduced model");
        assert!(full.summary.reduced_basis.is_none());
        let e = errors(&red, &full);
        let fs = full.summary.sample_rate_hz;
        let fr = full.summary.speed_rpm / 60.0;
        let ff = geom.frequencies(fr);
        let a_f = full.column("shaft@0.0:y:acc").unwrap();
        let a_r = red.column("shaft@0.0:y:acc").unwrap();
        let d_f = diag::identify(&a_f, fs, &geom, fr, &opts).unwrap();
        let d_r = diag::identify(&a_r, fs, &geom, fr, &opts).unwrap();
        let mut worst_line = 0.0f64;
        for name in lines {
            let hz = match *name {
                "fo" => ff.bpfo,
                "2fo" => 2.0 * ff.bpfo,
                _ => ff.bpfi,
            };
            let (l_f, l_r) = (line(&a_f, fs, &d_f.band, hz), line(&a_r, fs, &d_f.band, hz));
            assert!(l_f > 0.0, "{file}: no {name} line in the full model's envelope spectrum");
            let rel = (l_r - l_f).abs() / l_f;
            worst_line = worst_line.max(rel);
            assert!(rel <= 0.02, "{file}: {name} line {l_r:e} against {l_f:e} ({rel:.2e})");
        }
        eprintln!(
            "{file}: {} coordinates ({} modes): k_yy {:.1e}, acc RMS {:.1e}, lines {worst_line:.1e}, verdict {} / {}",
            basis.coordinates, basis.modes, e.kyy, e.acc_rms, d_r.verdict, d_f.verdict
        );
        assert!(e.kyy <= 5e-3, "{file}: k_yy {:e}", e.kyy);
        assert!(e.acc_rms <= 0.01, "{file}: acceleration RMS {:e}", e.acc_rms);
        assert_eq!(d_r.verdict, d_f.verdict, "{file}");
        for f in [diag::Family::OuterRace, diag::Family::InnerRace, diag::Family::Ball] {
            assert_eq!(d_r.has(f), d_f.has(f), "{file}: {f:?}");
        }
    }
}

/// The reduced model converges to the full one as fixed-interface modes are added
/// (nested Ritz bases: the interior dynamics it omits shrinks), on the outer-race case
/// over 20 ms (two ball passages over the defect). Measured (with the residual vectors):
/// acceleration RMS error 1.9e-2, 2.2e-3, 2.6e-4 and k_yy error 1.8e-5, 5.8e-7, 1.9e-9
/// with 10, 40, 160 modes; each step must at least halve both, and the count the cutoff
/// rule picks must meet the acceptance tolerances (1 % and 0.5 %) with a margin of 2.
#[test]
fn reduced_model_converges_with_the_number_of_modes() {
    let dur = 0.02;
    let full = run("outer-1mm.toml", dur, true, None);
    let mut prev: Option<Errors> = None;
    for m in [10, 40, 160] {
        let red = run("outer-1mm.toml", dur, false, Some(m));
        let b = red.summary.reduced_basis.clone().unwrap();
        assert_eq!((b.modes, b.cutoff_hz), (m, None));
        let e = errors(&red, &full);
        eprintln!("{m} modes (up to {:.0} Hz): {e:?}", b.highest_mode_hz.unwrap());
        if let Some(p) = prev {
            assert!(e.acc_rms < 0.5 * p.acc_rms && e.kyy < 0.5 * p.kyy, "{m} modes: {e:?} after {p:?}");
        }
        prev = Some(e);
    }
    let red = run("outer-1mm.toml", dur, false, None);
    let b = red.summary.reduced_basis.clone().unwrap();
    // the rule at dt = 10 us, decimation 2: CUTOFF_FACTOR x the 31.8 kHz image of 25 kHz
    let cutoff = b.cutoff_hz.unwrap();
    let expected = spindle_dynamics::simulate::reduced::cutoff_hz(1e-5, 2);
    assert!((cutoff - expected).abs() < 1e-9 * cutoff, "{b:?}");
    assert!(b.highest_mode_hz.unwrap() < cutoff, "{b:?}");
    let e = errors(&red, &full);
    assert!(e.acc_rms < 0.005 && e.kyy < 2.5e-3, "{e:?}");
}

/// The reduced model's two steppers, the modal (diagonalised) recurrence (the default)
/// and the dense step map, on the outer-race case over 20 ms: the same recurrence in
/// other coordinates, so the columns agree to the round-off the modal coordinates carry,
/// each step's amplified by the condition number of the eigenvectors and accumulating at
/// most linearly: `10 kappa eps N` of each quantity's largest value over the probe's
/// directions (measured: 2e-11 of the displacement, 2e-9 of the acceleration, against a
/// bound of 5e-8), while any error of the
/// modal matrices would show at the level of the response itself.
#[test]
fn modal_recurrence_matches_the_dense_step_map() {
    let dur = 0.02;
    let path = data("cases/outer-1mm.toml");
    let case = CaseSpec::load(&path).unwrap();
    let go = |reduced_step: ReducedStep| {
        let opts = RunOptions { duration: Some(dur), reduced_step, ..Default::default() };
        run_case(&case, &path, &Catalogue::builtin(), opts).unwrap()
    };
    let (modal, dense) = (go(ReducedStep::Modal), go(ReducedStep::StepMap));
    let b = modal.summary.reduced_basis.clone().unwrap();
    assert_eq!((b.step, dense.summary.reduced_basis.clone().unwrap().step), ("modal", "step map"));
    let kappa = b.modal_condition.unwrap();
    let bound = 10.0 * kappa * f64::EPSILON * modal.summary.steps as f64;
    for q in ["disp", "vel", "acc", "kyy"] {
        let names: Vec<&String> = modal.columns.iter().filter(|c| c.ends_with(q)).collect();
        let col = |r: &Response, c: &str| r.column(c).unwrap();
        let scale = names.iter().flat_map(|c| col(&dense, c)).fold(0.0f64, |m, v| m.max(v.abs()));
        let diff = (names.iter())
            .flat_map(|c| col(&dense, c).into_iter().zip(col(&modal, c)).map(|(a, b)| (a - b).abs()))
            .fold(0.0f64, f64::max);
        eprintln!("{q}: {:.1e} of {scale:.2e} (bound {bound:.1e}, condition {kappa:.1e})", diff / scale);
        assert!(diff <= bound * scale, "{q}: {diff:e} of {scale:e}");
    }
}
