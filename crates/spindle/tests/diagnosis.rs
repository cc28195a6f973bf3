//! The paper's cases diagnosed from the simulated nose acceleration, on several record
//! lengths (prefixes of one run: same start, same dynamics), noise-free and made to look
//! measured (accelerometer noise and cage slip). `cargo xtask validate` runs the whole
//! matrix (six cases, 0.2/0.5/1.0 s, dt 10 and 5 us, with and without noise and slip);
//! these are the cases that exercise each rule of the identification: the combined
//! defects (two families, one peak per family), and noise with slip.

use std::path::{Path, PathBuf};

use diag::{Family, IdentifyOptions, Verdict};
use spindle_dynamics::catalogue::Catalogue;
use spindle_dynamics::measurement::{NoiseSpec, SlipSpec};
use spindle_dynamics::simulate::{CaseSpec, RunOptions, run_case};

fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data").join(rel)
}

/// Runs `file` for `duration` s and diagnoses the first `prefixes` seconds of the nose
/// y acceleration.
fn diagnose(file: &str, duration: f64, measured: bool, prefixes: &[f64]) -> Vec<diag::Diagnosis> {
    let path = data(&format!("cases/{file}"));
    let mut case = CaseSpec::load(&path).unwrap();
    if measured {
        case.noise = Some(NoiseSpec { snr_db: None, acc_density: Some(1e-3), seed: 7 });
        case.slip = Some(SlipSpec { jitter: 0.015, mean: 0.01, seed: 11 });
    }
    let cat = Catalogue::builtin();
    let r = run_case(&case, &path, &cat, RunOptions { duration: Some(duration), ..Default::default() }).unwrap();
    let acc = r.column("shaft@0.0:y:acc").unwrap();
    let fs = r.summary.sample_rate_hz;
    let geom = cat.get("B7010C").unwrap().kinematics();
    // noise-free: no slip to allow for, no pre-whitening (see xtask/src/validate/paper.rs);
    // measured-looking: the defaults used on measured records
    let opts = if measured {
        IdentifyOptions::default()
    } else {
        IdentifyOptions { prewhiten: false, speed_tolerance: 0.005, ..IdentifyOptions::default() }
    };
    prefixes
        .iter()
        .map(|&p| diag::identify(&acc[..(p * fs).round() as usize], fs, &geom, case.speed_rpm / 60.0, &opts).unwrap())
        .collect()
}

fn present(d: &diag::Diagnosis, f: Family) -> bool {
    d.has(f)
}

#[test]
fn combined_defects_show_both_families_and_nothing_else_at_0_2_and_0_5_s() {
    for (d, dur) in diagnose("outer-inner.toml", 0.5, false, &[0.2, 0.5]).iter().zip([0.2, 0.5]) {
        assert!(present(d, Family::OuterRace) && present(d, Family::InnerRace), "{dur} s: {:#?}", d.families);
        assert!(!present(d, Family::Ball), "{dur} s: {:#?}", d.families);
        assert!(matches!(d.verdict, Verdict::OuterRace | Verdict::InnerRace));
        // one peak counts once: no two significant lines share a frequency
        let f: Vec<f64> =
            d.families.iter().flat_map(|e| e.lines.iter().filter(|l| l.significant).map(|l| l.found_hz)).collect();
        for (i, a) in f.iter().enumerate() {
            assert!(f[i + 1..].iter().all(|b| (a - b).abs() > 0.5 * d.df_hz), "{dur} s: peak at {a} Hz counted twice");
        }
    }
}

#[test]
fn outer_race_with_noise_and_slip_is_found_at_0_2_and_0_5_s() {
    for (d, dur) in diagnose("outer-1mm.toml", 0.5, true, &[0.2, 0.5]).iter().zip([0.2, 0.5]) {
        assert_eq!(d.verdict, Verdict::OuterRace, "{dur} s: {:#?}", d.families);
        assert!(!present(d, Family::InnerRace) && !present(d, Family::Ball), "{dur} s: {:#?}", d.families);
        // the 1 % mean slip lowers BPFO: the fitted speed factor sees it where the
        // record resolves it (at 0.5 s, 3 BPFO moves by 4.7 Hz = 2.3 bins; at 0.2 s by
        // less than one bin, 5 Hz)
        let s = d.family(Family::OuterRace).unwrap().speed_factor;
        if dur >= 0.5 {
            assert!(s < 0.998 && s > 0.98, "{dur} s: speed factor {s}");
        }
    }
}
