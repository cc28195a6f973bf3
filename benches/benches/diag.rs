//! Criterion benchmarks of `diag`: envelope analysis and fast kurtogram of a 2 s record
//! at 97656 Hz (the MFPT sampling rate), synthetic outer-race fault.
#![allow(missing_docs)]
use criterion::{Criterion, criterion_group, criterion_main};
use diag::synth::{ImpulseTrain, impulse_train};
use diag::testing;
use diag::*;
use std::hint::black_box;

fn record() -> Vec<f64> {
    // the synthetic outer-race case of `diag::testing` at the MFPT rate: 80.3 Hz impacts
    // ringing an 18 kHz resonance
    impulse_train(&ImpulseTrain { fs: 97_656.0, fault_hz: 80.3, resonance_hz: 18_000.0, ..testing::train(0.0, 1) })
}

fn bench(c: &mut Criterion) {
    let x = record();
    let fs = 97_656.0;
    let mut g = c.benchmark_group("diag_2s_97656Hz");
    g.sample_size(20);
    g.bench_function("fast_kurtogram", |b| {
        b.iter(|| fast_kurtogram(black_box(&x), fs, &KurtogramOptions::default()).unwrap())
    });
    g.bench_function("envelope_spectrum", |b| {
        b.iter(|| {
            envelope_spectrum(black_box(&x), fs, &Band::new(17_000.0, 19_000.0), EnvelopeKind::Squared, Window::Hann)
                .unwrap()
        })
    });
    g.bench_function("kurtogram_plus_envelope", |b| {
        b.iter(|| {
            let mut d = Demodulator::new(black_box(&x), fs).unwrap();
            let k = kurtogram::fast_kurtogram_with(&mut d, &KurtogramOptions::default()).unwrap();
            d.envelope_spectrum(&k.best.band(), EnvelopeKind::Squared, Window::Hann).unwrap()
        })
    });
    let geom = testing::mfpt_geometry();
    g.bench_function("identify", |b| {
        b.iter(|| identify(black_box(&x), fs, &geom, 25.0, &IdentifyOptions::default()).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
