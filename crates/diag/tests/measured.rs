//! Verdicts on the measured MFPT records of `data/real` (see its README).
use diag::io::{ReadOptions, read_signal};
use diag::*;
use std::path::PathBuf;

fn load(name: &str) -> (Vec<f64>, f64, bearing_kinematics::KinematicGeometry, f64) {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../data/real").join(name);
    let s = read_signal(&p, &ReadOptions::default()).unwrap();
    // the .mat has no sidecar: MFPT rig bearing from the README
    let g = s.geometry.unwrap_or_else(diag::testing::mfpt_geometry);
    (s.samples, s.fs.unwrap(), g, s.shaft_hz.unwrap())
}

fn diagnose(name: &str, opts: &IdentifyOptions) -> Diagnosis {
    let (x, fs, g, fr) = load(name);
    identify(&x, fs, &g, fr, opts).unwrap()
}

#[test]
fn outer_race_record() {
    let d = diagnose("mfpt_outer_race_1.f64", &IdentifyOptions::default());
    assert_eq!(d.verdict, Verdict::OuterRace, "{:#?}", d.families);
    let l = &d.family(Family::OuterRace).unwrap().lines[0];
    // BPFO 81.12 Hz nominal, measured ~1 % low (README): within 2 %
    assert!((l.found_hz / 81.1245 - 1.0).abs() < 0.02, "{l:?}");
}

#[test]
fn inner_race_records() {
    for name in ["mfpt_inner_race_vload_1.f64", "mfpt_inner_race_vload_4.f64", "InnerRaceFault_vload_1.mat"] {
        let d = diagnose(name, &IdentifyOptions::default());
        assert_eq!(d.verdict, Verdict::InnerRace, "{name}: {:#?}", d.families);
        let e = d.family(Family::InnerRace).unwrap();
        assert!((e.lines[0].found_hz / 118.8755 - 1.0).abs() < 0.02, "{name}: {:?}", e.lines[0]);
    }
}

#[test]
fn baseline_is_healthy_with_and_without_prewhitening() {
    for prewhiten in [true, false] {
        let d = diagnose("mfpt_baseline_1.f64", &IdentifyOptions { prewhiten, ..Default::default() });
        assert_eq!(d.verdict, Verdict::Healthy, "prewhiten {prewhiten}: {:#?}", d.families);
    }
}

#[test]
fn baseline_120_hz_line_is_not_an_inner_race_fault() {
    // Demodulating the whole band above 1 kHz shows the 120.0 Hz line (README: 0.95 %
    // from BPFI, no shaft-rate sidebands). Whatever its strength, without sidebands it
    // must not make an inner-race verdict.
    let (x, fs, g, fr) = load("mfpt_baseline_1.f64");
    for prewhiten in [false, true] {
        let opts =
            IdentifyOptions { band: Some(Band::new(1000.0, 0.5 * fs - 1000.0)), prewhiten, ..Default::default() };
        let d = identify(&x, fs, &g, fr, &opts).unwrap();
        let e = d.family(Family::InnerRace).unwrap();
        assert!(!e.present, "{e:#?}");
        assert_eq!(d.verdict, Verdict::Healthy, "{:#?}", d.families);
    }
}

#[test]
fn verdicts_do_not_hinge_on_the_tuning() {
    // The same verdicts for neighbouring settings: speed tolerance 1.5 % / 3 %, four
    // harmonics, a ten times stricter line threshold.
    let variants = [
        IdentifyOptions { speed_tolerance: 0.015, ..Default::default() },
        IdentifyOptions { speed_tolerance: 0.03, ..Default::default() },
        IdentifyOptions { harmonics: 4, ..Default::default() },
        IdentifyOptions { p_line: 1e-4, ..Default::default() },
    ];
    let records = [
        ("mfpt_baseline_1.f64", Verdict::Healthy),
        ("mfpt_outer_race_1.f64", Verdict::OuterRace),
        ("mfpt_inner_race_vload_1.f64", Verdict::InnerRace),
        ("mfpt_inner_race_vload_4.f64", Verdict::InnerRace),
        ("InnerRaceFault_vload_1.mat", Verdict::InnerRace),
    ];
    for (name, want) in records {
        let (x, fs, g, fr) = load(name);
        for o in &variants {
            let d = identify(&x, fs, &g, fr, o).unwrap();
            assert_eq!(d.verdict, want, "{name} with {o:?}");
        }
    }
}
