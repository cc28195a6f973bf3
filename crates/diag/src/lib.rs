//! Vibration diagnosis of rolling-element bearings: amplitude-correct spectra, envelope
//! analysis, spectral kurtosis and the fast kurtogram, bearing-fault identification,
//! and readers for measured signals.
//!
//! **Architecture invariant:** `diag` knows nothing of the finite-element model. It
//! takes a sampled signal (any units), a sampling rate, and, for identification, a
//! [`bearing_kinematics::KinematicGeometry`] and a shaft speed; the fault frequencies
//! come from `bearing-kinematics`, their single definition in the workspace.
//!
//! # Pipeline and algorithms
//!
//! 1. **Spectra** ([`spectrum`]): one-sided amplitude spectra with coherent-gain
//!    correction (a tone of amplitude `A` at a bin centre reads `A` with any window;
//!    flat-top reads `A` within 0.01 dB anywhere), Welch averaging as PSD (units^2/Hz)
//!    or RMS-averaged amplitude (units).
//! 2. **Pre-whitening** ([`cepstrum_prewhiten`]): `x_w = IFFT(X/|X|)`, Borghesani et al.
//!    (2013, MSSP 36); it removes discrete lines and equalises resonances so that
//!    impulsive content dominates. Used by default in [`identify()`], as in the benchmark
//!    of Smith & Randall (2015, "Rolling element bearing diagnostics using the Case
//!    Western Reserve University data: a benchmark study", MSSP 64-65).
//! 3. **Band selection** ([`kurtogram`]): spectral kurtosis (Antoni 2006, MSSP 20) and
//!    the fast kurtogram on Antoni's 1/3-binary tree (Antoni 2007, "Fast computation of
//!    the kurtogram for the detection of transient faults", MSSP 21), cells computed by
//!    FFT-domain band-pass of one FFT of the record.
//! 4. **Demodulation** ([`envelope`](mod@envelope)): zero-phase FFT-domain band-pass with
//!    raised-cosine edges, analytic signal (FFT Hilbert transform), envelope and
//!    squared-envelope spectra (Randall & Antoni 2011, "Rolling element bearing
//!    diagnostics — a tutorial", MSSP 25), at the record's full resolution `fs/N`.
//! 5. **Identification** ([`identify()`](identify::identify)): harmonic families of BPFO,
//!    BPFI (with `+-fr` sidebands) and 2BSF (with `+-FTF` sidebands), a joint
//!    speed-factor fit per family (slip), line significance against a local median
//!    floor with a Rayleigh false-alarm model, structure rules for each verdict, and
//!    fallback bands with a Bonferroni-corrected threshold.
//!
//! # Readers
//!
//! `io` (Cargo feature `io`, on by default; without it `diag` has no file-format
//! dependencies) reads raw `.f64`, `.csv`, `.npy`, `.wav` and MATLAB v5 `.mat` (including
//! compressed elements and struct fields such as `bearing.gs`), with JSON sidecars
//! for the sampling rate, shaft speed and bearing geometry; malformed files give
//! short errors naming the file, the field and the value. Sizes declared inside a file
//! are checked against the bytes present and against `io::Limits` before anything is
//! allocated, and MAT decompression is bounded. `io::write_npy` writes NumPy tables.
//!
//! # Examples
//!
//! The squared-envelope spectrum of a synthetic outer-race fault (impacts 1 % below
//! the BPFO of the MFPT rig's bearing, ringing a 7 kHz resonance in noise) shows its
//! line at the fault rate:
//!
//! ```
//! use diag::testing::{Fault, FS, SHAFT_HZ, SLIP, mfpt_geometry};
//! use diag::{Band, EnvelopeKind, Window, envelope_spectrum};
//! let x = diag::synth::impulse_train(&Fault::OuterRace.train(1));
//! let bpfo = mfpt_geometry().frequencies(SHAFT_HZ).bpfo; // 81.1 Hz
//! // demodulate the band around the resonance
//! let s = envelope_spectrum(&x, FS, &Band::new(6_000.0, 8_000.0), EnvelopeKind::Squared, Window::Hann).unwrap();
//! let line = s.peaks(1, 20.0, 200.0)[0];
//! // the strongest line is the fault rate, within one bin (df = 0.5 Hz for 2 s)
//! assert!((line.hz - SLIP * bpfo).abs() < s.df, "{} Hz", line.hz);
//! ```
//!
//! The same record, identified from scratch (band chosen by the kurtogram, slip
//! fitted):
//!
//! ```
//! use diag::synth::{impulse_train, ImpulseTrain};
//! use diag::{identify, IdentifyOptions, Verdict};
//! use bearing_kinematics::KinematicGeometry;
//!
//! let g = KinematicGeometry { n_balls: 8, ball_diameter: 5.969e-3, pitch_diameter: 31.623e-3, contact_angle: 0.0 };
//! let bpfo = g.frequencies(25.0).bpfo;
//! let x = impulse_train(&ImpulseTrain {
//!     fs: 25_600.0, duration: 2.0, fault_hz: 0.99 * bpfo, resonance_hz: 7_000.0, damping: 0.02,
//!     amplitude: 1.0, modulation_hz: 0.0, modulation_depth: 0.0, jitter: 0.005, noise_std: 0.4, seed: 1,
//! });
//! let d = identify(&x, 25_600.0, &g, 25.0, &IdentifyOptions::default()).unwrap();
//! assert_eq!(d.verdict, Verdict::OuterRace);
//! ```
#![warn(missing_docs)]

pub mod envelope;
mod error;
pub mod identify;
#[cfg(feature = "io")]
pub mod io;
pub mod kurtogram;
mod plans;
pub mod spectrum;
pub mod synth;
pub mod testing;

pub use envelope::{Band, Demodulator, EnvelopeKind, analytic_signal, cepstrum_prewhiten, envelope, envelope_spectrum};
pub use error::{DiagError, Result};
pub use identify::{
    BandFamily, BandSource, Diagnosis, Family, FamilyEvidence, IdentifyOptions, MatchedLine, Verdict, identify,
};
pub use kurtogram::{Kurtogram, KurtogramCell, KurtogramOptions, fast_kurtogram, spectral_kurtosis};
pub use spectrum::{Peak, Spectrum, SpectrumKind, WelchOptions, Window, amplitude_spectrum, welch};
