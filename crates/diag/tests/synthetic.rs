//! Known-answer tests on synthetic bearing-fault signals (the cases of
//! `diag::testing`).
use diag::synth::{ImpulseTrain, impulse_train};
use diag::testing::{FS, Fault, SHAFT_HZ as FR, SLIP, mfpt_geometry as mfpt, train as base};
use diag::*;

#[test]
fn kurtogram_finds_the_resonance_band() {
    let x = impulse_train(&Fault::OuterRace.train(1));
    let k = fast_kurtogram(&x, FS, &KurtogramOptions::default()).unwrap();
    let b = k.best;
    // the best cell must contain the resonance (7 kHz) ...
    assert!((b.centre_hz - 7000.0).abs() <= 0.5 * b.bandwidth_hz, "{b:?}");
    // ... and be clearly impulsive: the kurtosis estimate of Gaussian noise has a
    // standard deviation of about sqrt(20/M) < 0.1 for the M >= 2000 samples of a
    // cell 1 kHz wide or more; 1.0 is > 10 sigma.
    assert!(b.kurtosis > 1.0, "{b:?}");
    // the map holds every level 0, 1, 1.6, 2, ...: level k has 2^k cells
    assert_eq!(k.levels[0].kurtosis.len(), 1);
    assert_eq!(k.levels[1].kurtosis.len(), 2);
    assert_eq!(k.levels[2].kurtosis.len(), 3);
    assert_eq!(k.levels[3].kurtosis.len(), 4);
}

#[test]
fn kurtogram_of_white_noise_is_flat() {
    let mut p = base(0.0, 3);
    p.noise_std = 1.0;
    let x = impulse_train(&p);
    let k = fast_kurtogram(&x, FS, &KurtogramOptions::default()).unwrap();
    for l in &k.levels {
        // M = 51200 / 2^level samples per cell: std sqrt(20/M); the finest level (8)
        // has M = 200, std 0.32, over 256 cells: the max stays below ~4 std.
        for &v in &l.kurtosis {
            assert!(v.abs() < 1.3, "level {} kurtosis {v}", l.level);
        }
    }
}

#[test]
fn envelope_spectrum_recovers_the_fault_rate() {
    let f = mfpt().frequencies(FR);
    let rate = f.bpfi * SLIP;
    let x = impulse_train(&Fault::InnerRace.train(2));
    let k = fast_kurtogram(&x, FS, &KurtogramOptions::default()).unwrap();
    let cell = k.ranked(800.0)[0];
    let s = envelope_spectrum(&x, FS, &cell.band(), EnvelopeKind::Squared, Window::Hann).unwrap();
    let peaks = s.peaks(5, 50.0, 400.0);
    // the largest line is the fault rate, within the 0.5 Hz resolution
    assert!((peaks[0].hz - rate).abs() < s.df, "{peaks:?}");
    // and the modulation gives +-fr sidebands among the strongest lines
    let sb = peaks.iter().any(|p| (p.hz - (rate + FR * SLIP)).abs() < s.df || (p.hz - (rate - FR * SLIP)).abs() < s.df);
    assert!(sb, "{peaks:?}");
}

fn verdict(x: &[f64]) -> Diagnosis {
    identify(x, FS, &mfpt(), FR, &IdentifyOptions::default()).unwrap()
}

#[test]
fn outer_race_verdict() {
    let f = mfpt().frequencies(FR);
    let d = verdict(&impulse_train(&Fault::OuterRace.train(11)));
    assert_eq!(d.verdict, Fault::OuterRace.verdict(), "{:#?}", d.families);
    let e = d.family(Family::OuterRace).unwrap();
    // the fitted speed factor recovers the slip within the grid step (< 0.2 %)
    assert!((e.speed_factor - SLIP).abs() < 2e-3, "{}", e.speed_factor);
    assert!((e.lines[0].found_hz - f.bpfo * SLIP).abs() < d.df_hz);
    assert_eq!(d.band_source, BandSource::Kurtogram);
    assert!(d.band.lo_hz < 7000.0 && d.band.hi_hz > 7000.0, "{:?}", d.band);
}

#[test]
fn inner_race_verdict() {
    let d = verdict(&impulse_train(&Fault::InnerRace.train(12)));
    assert_eq!(d.verdict, Fault::InnerRace.verdict(), "{:#?}", d.families);
    let e = d.family(Family::InnerRace).unwrap();
    assert!(e.lines.iter().any(|l| l.label.contains("fr") && l.significant));
}

#[test]
fn ball_verdict() {
    let d = verdict(&impulse_train(&Fault::Ball.train(13)));
    assert_eq!(d.verdict, Fault::Ball.verdict(), "{:#?}", d.families);
}

#[test]
fn lone_line_near_bpfi_without_sidebands_is_healthy() {
    // Unmodulated impacts at 120.0 Hz (0.95 % above BPFI = 118.88 Hz): a strong
    // harmonic series near BPFI but no shaft-rate sidebands, as in `mfpt_baseline_1`.
    let d = verdict(&impulse_train(&Fault::LineNearBpfi.train(14)));
    let e = d.family(Family::InnerRace).unwrap();
    assert!(e.lines[0].significant, "the line itself is found: {e:#?}");
    assert_eq!(d.verdict, Verdict::Healthy, "{:#?}", d.families);
}

#[test]
fn noise_is_healthy_for_many_seeds() {
    // Gaussian noise: with p_line = 1e-3 and two-line structure rules, a false alarm
    // over 8 records would be a > 1e-2-probability event even counting all bands.
    for seed in 100..108 {
        let d = verdict(&impulse_train(&Fault::Noise.train(seed)));
        assert_eq!(d.verdict, Verdict::Healthy, "seed {seed}: {:#?}", d.families);
    }
}

#[test]
fn user_band_is_used() {
    let x = impulse_train(&Fault::OuterRace.train(21));
    let opts = IdentifyOptions { band: Some(Band::new(6000.0, 8000.0)), ..Default::default() };
    let d = identify(&x, FS, &mfpt(), FR, &opts).unwrap();
    assert_eq!(d.band_source, BandSource::User);
    assert_eq!(d.verdict, Verdict::OuterRace);
    // a band without the resonance shows nothing
    let opts = IdentifyOptions { band: Some(Band::new(1000.0, 2500.0)), ..Default::default() };
    assert_eq!(identify(&x, FS, &mfpt(), FR, &opts).unwrap().verdict, Verdict::Healthy);
}

#[test]
fn bad_arguments_name_the_field() {
    let x = vec![0.0; 1000];
    let e = identify(&x, FS, &mfpt(), -1.0, &IdentifyOptions::default()).unwrap_err().to_string();
    assert!(e.contains("shaft_hz"), "{e}");
    let e = identify(&x, 0.0, &mfpt(), 25.0, &IdentifyOptions::default()).unwrap_err().to_string();
    assert!(e.contains("fs"), "{e}");
}

#[test]
fn short_record_is_inconclusive_with_the_length_needed() {
    // 20 ms at fr = 25 Hz: df = 50 Hz > fr/2, no family can be told from its sidebands
    let x = impulse_train(&ImpulseTrain { duration: 0.02, ..Fault::OuterRace.train(31) });
    let d = verdict(&x);
    assert_eq!(d.verdict, Verdict::Inconclusive, "{:#?}", d.families);
    assert!(d.families.iter().all(|e| !e.present && !e.resolved));
    let note = d.notes.join(" ");
    assert!(note.contains("at least") && note.contains("8.000e-2 s"), "{note}");
    // the same train over 1 s is resolved and called
    assert_eq!(verdict(&impulse_train(&Fault::OuterRace.train(31))).verdict, Verdict::OuterRace);
}

#[test]
fn absurd_shaft_speeds_and_rates_are_named() {
    let x = impulse_train(&Fault::OuterRace.train(32));
    // far too slow a shaft for the record: inconclusive, not a confident verdict
    let d = identify(&x, FS, &mfpt(), 1e-9, &IdentifyOptions::default()).unwrap();
    assert_eq!(d.verdict, Verdict::Inconclusive);
    // far too fast a shaft: the lines lie above fs/2
    let e = identify(&x, FS, &mfpt(), 1e9, &IdentifyOptions::default()).unwrap_err().to_string();
    assert!(e.contains("fs"), "{e}");
    for fs in [1e300, f64::INFINITY, -1.0] {
        let e = identify(&x, fs, &mfpt(), FR, &IdentifyOptions::default()).unwrap_err().to_string();
        assert!(e.contains("`fs`"), "{e}");
    }
}

#[test]
fn a_band_too_narrow_for_the_lines_is_refused() {
    let x = impulse_train(&Fault::OuterRace.train(33));
    let opts = IdentifyOptions { band: Some(Band::new(6900.0, 7100.0)), ..Default::default() };
    let e = identify(&x, FS, &mfpt(), FR, &opts).unwrap_err().to_string();
    assert!(e.contains("`band`") && e.contains("needed"), "{e}");
}

/// A second defect shown only by its carrier comb: an unmodulated impulse train at BPFI
/// (no shaft-rate sidebands) is not an inner-race fault on its own, but beside an
/// established outer-race fault on the same bearing its comb 1-3x BPFI is reported.
#[test]
fn a_carrier_comb_counts_only_beside_an_established_fault() {
    let f = mfpt().frequencies(FR);
    let inner_only = ImpulseTrain { noise_std: 0.2, ..base(f.bpfi * SLIP, 3) };
    let d = identify(&impulse_train(&inner_only), FS, &mfpt(), FR, &IdentifyOptions::default()).unwrap();
    assert!(!d.has(Family::InnerRace), "a lone comb is not an inner-race fault: {:?}", d.verdict);
    // the two trains ring the same resonance; the inner one at 0.6 of the outer's
    // amplitude (above the 0.2 secondary ratio in squared-envelope terms: 0.36)
    let outer = impulse_train(&ImpulseTrain { noise_std: 0.2, ..base(f.bpfo * SLIP, 4) });
    let inner = impulse_train(&ImpulseTrain { noise_std: 0.0, amplitude: 0.6, ..base(f.bpfi * SLIP, 5) });
    let x: Vec<f64> = outer.iter().zip(&inner).map(|(a, b)| a + b).collect();
    let d = identify(&x, FS, &mfpt(), FR, &IdentifyOptions::default()).unwrap();
    assert_eq!(d.verdict, Verdict::OuterRace);
    assert!(d.has(Family::InnerRace), "comb beside the outer-race fault: {:?}", d.notes);
    assert!(!d.has(Family::Ball));
}
