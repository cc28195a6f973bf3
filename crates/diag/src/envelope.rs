//! Analytic signal, zero-phase band-pass, envelope and squared-envelope spectra.
//!
//! **Band-pass choice.** Demodulation uses an FFT-domain band-pass: the record's DFT is
//! multiplied by a real, non-negative gain `G(f)` that is 1 on `[lo, hi]` and falls to 0
//! with raised-cosine edges of width `t` outside it (`t = taper * (hi - lo)`, see
//! [`Band`]). A real gain is zero-phase by construction (no group delay, no
//! forward-backward pass needed), the edges are smooth so an impulse rings only
//! briefly, and the cost is one FFT of the record for any number of bands. The filter
//! is circular: the record is treated as one period, which is harmless for envelope
//! spectra of stationary records several fault periods long.
//!
//! **Analytic signal.** Keeping only the positive frequencies, doubled, gives the
//! analytic signal `z = x_bp + i H[x_bp]` (Hilbert transform by FFT). Because the
//! band-passed spectrum occupies `nb` bins only, `z` shifted to baseband is exactly
//! represented by `M >= nb` samples over the record duration `T`: the complex envelope
//! `c[m] = (1/N) sum_k 2 X[k] G[k] e^{2 pi i (k - k0) m / M}` (`|c| = |z|` at
//! `t_m = m T / M`). The envelope spectrum is then computed from `M` samples with the
//! record's resolution `df = 1/T`, at a fraction of the cost of a full-length inverse
//! FFT.
//!
//! **Envelope spectra.** Envelope `e = |z|`, squared envelope `e^2 = |z|^2`; their
//! one-sided amplitude spectra (mean removed, window coherent-gain corrected as in
//! [`crate::spectrum`]). An amplitude-modulated carrier
//! `A (1 + m cos 2 pi f_m t) cos 2 pi f_c t` has an envelope line of amplitude `m A` at
//! `f_m` and a squared-envelope line of `2 m A^2` (plus `m^2 A^2 / 2` at `2 f_m`).

use crate::error::{DiagError, Result, check_fs, check_signal};
use crate::spectrum::{Spectrum, SpectrumKind, Window, mean};
use rustfft::num_complex::Complex64;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::sync::Arc;

/// A frequency band (Hz) with the width of its smooth edges.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Band {
    /// Lower edge of the pass band (Hz), >= 0.
    pub lo_hz: f64,
    /// Upper edge of the pass band (Hz), > `lo_hz`.
    pub hi_hz: f64,
    /// Width of each raised-cosine edge as a fraction of the bandwidth (>= 0; the gain
    /// falls from 1 at `lo_hz` to 0 at `lo_hz - taper (hi - lo)`, likewise above).
    pub taper: f64,
}

impl Band {
    /// A band with the default edge width (1/8 of the bandwidth).
    pub fn new(lo_hz: f64, hi_hz: f64) -> Band {
        Band { lo_hz, hi_hz, taper: 0.125 }
    }

    /// Centre frequency (Hz).
    pub fn centre(&self) -> f64 {
        0.5 * (self.lo_hz + self.hi_hz)
    }

    /// Bandwidth (Hz).
    pub fn bandwidth(&self) -> f64 {
        self.hi_hz - self.lo_hz
    }

    fn check(&self, fs: f64) -> Result<()> {
        if !(self.lo_hz.is_finite() && self.lo_hz >= 0.0) {
            return Err(DiagError::arg("band.lo_hz", self.lo_hz, "finite and >= 0 (Hz)"));
        }
        if !(self.hi_hz.is_finite() && self.hi_hz > self.lo_hz && self.hi_hz <= 0.5 * fs * (1.0 + 1e-12)) {
            return Err(DiagError::arg("band.hi_hz", self.hi_hz, "finite, > lo_hz and <= fs/2 (Hz)"));
        }
        if !(self.taper.is_finite() && self.taper >= 0.0) {
            return Err(DiagError::arg("band.taper", self.taper, "finite and >= 0"));
        }
        Ok(())
    }

    /// Gain `G(f)` of the band-pass (see the module doc).
    pub fn gain(&self, f: f64) -> f64 {
        let t = self.taper * self.bandwidth();
        if f >= self.lo_hz && f <= self.hi_hz {
            1.0
        } else if t > 0.0 && f < self.lo_hz && f > self.lo_hz - t {
            0.5 * (1.0 + (PI * (self.lo_hz - f) / t).cos())
        } else if t > 0.0 && f > self.hi_hz && f < self.hi_hz + t {
            0.5 * (1.0 + (PI * (f - self.hi_hz) / t).cos())
        } else {
            0.0
        }
    }
}

/// Envelope or squared envelope.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum EnvelopeKind {
    /// `|z|`: line amplitudes in signal units.
    Envelope,
    /// `|z|^2`: line amplitudes in signal units^2; the usual choice for bearing
    /// diagnosis (Antoni & Randall), it weights impulsive content more.
    #[default]
    Squared,
}

/// The DFT of a record, kept so that many bands can be demodulated from one FFT.
pub struct Demodulator {
    n: usize,
    fs: f64,
    spec: Vec<Complex64>,
}

impl std::fmt::Debug for Demodulator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Demodulator").field("n", &self.n).field("fs", &self.fs).finish()
    }
}

impl Demodulator {
    /// Takes the DFT of `x` (mean removed) sampled at `fs` (Hz).
    pub fn new(x: &[f64], fs: f64) -> Result<Demodulator> {
        check_fs(fs)?;
        check_signal(x, 16)?;
        let n = x.len();
        let m = mean(x);
        let fft = crate::plans::real_forward(n);
        let mut buf: Vec<f64> = x.iter().map(|v| v - m).collect();
        let mut spec = fft.make_output_vec();
        fft.process(&mut buf, &mut spec).map_err(|e| DiagError::InvalidSignal(e.to_string()))?;
        Ok(Demodulator { n, fs, spec })
    }

    /// Record length (samples).
    pub fn len(&self) -> usize {
        self.n
    }

    /// Always false (a record has at least 16 samples).
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Sampling rate (Hz).
    pub fn fs(&self) -> f64 {
        self.fs
    }

    /// Frequency resolution `fs / N` (Hz).
    pub fn df(&self) -> f64 {
        self.fs / self.n as f64
    }

    /// The one-sided DFT bins `X[k]`, `k = 0..=N/2` (mean removed, unscaled).
    pub fn dft(&self) -> &[Complex64] {
        &self.spec
    }

    /// Complex envelope of `band` (see the module doc), with at least
    /// `oversample * nb` samples over the record (`nb`: bins in the band and its edges).
    /// Returns the samples and their sampling rate (Hz). The modulus is the envelope of
    /// the band-passed signal in signal units.
    pub fn complex_envelope(&mut self, band: &Band, oversample: usize) -> Result<(Vec<Complex64>, f64)> {
        band.check(self.fs)?;
        let df = self.df();
        let t = band.taper * band.bandwidth();
        let kmax = self.spec.len() - 1;
        let k0 = (((band.lo_hz - t) / df).floor().max(0.0) as usize).min(kmax);
        let k1 = (((band.hi_hz + t) / df).ceil().max(0.0) as usize).min(kmax);
        let nb = k1 - k0 + 1;
        // any M >= nb represents the band exactly: round up to a 5-smooth length, whose
        // FFT plan is fast and shared between cells
        let m = fast_len((oversample.max(1) * nb).max(8));
        let mut buf = vec![Complex64::new(0.0, 0.0); m];
        let inv_n = 1.0 / self.n as f64;
        for k in k0..=k1 {
            let g = band.gain(k as f64 * df);
            if g == 0.0 {
                continue;
            }
            let edge = k == 0 || (self.n.is_multiple_of(2) && k == self.n / 2);
            let c = if edge { 1.0 } else { 2.0 };
            buf[k - k0] = self.spec[k] * (c * g * inv_n);
        }
        let ifft: Arc<dyn rustfft::Fft<f64>> = crate::plans::inverse(m);
        ifft.process(&mut buf);
        let fs_dec = m as f64 * df;
        Ok((buf, fs_dec))
    }

    /// Envelope (or squared-envelope) spectrum of `band`: one-sided amplitude spectrum
    /// of `|z|` (or `|z|^2`), mean removed, with `window`, resolution `fs / N`, up to the
    /// bandwidth of the band (plus edges) or `fs/2`, whichever is lower.
    pub fn envelope_spectrum(&mut self, band: &Band, kind: EnvelopeKind, window: Window) -> Result<Spectrum> {
        // |z| is not band-limited: oversample 4x so that its aliasing is negligible;
        // |z|^2 is band-limited to the band's width: 2x suffices.
        let os = match kind {
            EnvelopeKind::Envelope => 4,
            EnvelopeKind::Squared => 2,
        };
        let (c, fs_dec) = self.complex_envelope(band, os)?;
        let e: Vec<f64> = match kind {
            EnvelopeKind::Envelope => c.iter().map(|v| v.norm()).collect(),
            EnvelopeKind::Squared => c.iter().map(|v| v.norm_sqr()).collect(),
        };
        let mut s = crate::spectrum::amplitude_spectrum(&e, fs_dec, window, true)?;
        // keep the lines that the band can carry (and that the record resolves)
        let keep = (s.values.len()).min(self.spec.len());
        s.values.truncate(keep);
        s.kind = SpectrumKind::Amplitude;
        Ok(s)
    }

    /// Real band-passed record of full length `N` (zero-phase, see the module doc).
    pub fn bandpass(&mut self, band: &Band) -> Result<Vec<f64>> {
        band.check(self.fs)?;
        let df = self.df();
        let ifft = crate::plans::real_inverse(self.n);
        let mut sp: Vec<Complex64> =
            self.spec.iter().enumerate().map(|(k, v)| v * (band.gain(k as f64 * df) / self.n as f64)).collect();
        sp[0].im = 0.0;
        if let Some(last) = sp.last_mut()
            && self.n.is_multiple_of(2)
        {
            last.im = 0.0;
        }
        let mut out = ifft.make_output_vec();
        ifft.process(&mut sp, &mut out).map_err(|e| DiagError::InvalidSignal(e.to_string()))?;
        Ok(out)
    }
}

/// Smallest `2^a 3^b 5^c >= n`.
fn fast_len(n: usize) -> usize {
    let mut m = n.max(1);
    loop {
        let mut r = m;
        for p in [2, 3, 5] {
            while r.is_multiple_of(p) {
                r /= p;
            }
        }
        if r == 1 {
            return m;
        }
        m += 1;
    }
}

/// Analytic signal `x + i H[x]` of a real record (FFT Hilbert transform, full length,
/// mean kept).
pub fn analytic_signal(x: &[f64]) -> Result<Vec<Complex64>> {
    check_signal(x, 2)?;
    let n = x.len();
    let mut buf: Vec<Complex64> = x.iter().map(|&v| Complex64::new(v, 0.0)).collect();
    crate::plans::forward(n).process(&mut buf);
    let inv = 1.0 / n as f64;
    for (k, v) in buf.iter_mut().enumerate() {
        let g = if k == 0 || (n.is_multiple_of(2) && k == n / 2) {
            1.0
        } else if k < n.div_ceil(2) {
            2.0
        } else {
            0.0
        };
        *v *= g * inv;
    }
    crate::plans::inverse(n).process(&mut buf);
    Ok(buf)
}

/// Envelope `|x + i H[x]|` of a real record (mean removed first).
pub fn envelope(x: &[f64]) -> Result<Vec<f64>> {
    check_signal(x, 2)?;
    let m = mean(x);
    let y: Vec<f64> = x.iter().map(|v| v - m).collect();
    Ok(analytic_signal(&y)?.iter().map(|v| v.norm()).collect())
}

/// Envelope spectrum of `x` (fs in Hz) after the zero-phase band-pass `band`.
pub fn envelope_spectrum(x: &[f64], fs: f64, band: &Band, kind: EnvelopeKind, window: Window) -> Result<Spectrum> {
    Demodulator::new(x, fs)?.envelope_spectrum(band, kind, window)
}

/// Cepstrum pre-whitening (Borghesani, Pennacchi, Randall, Sawalhi, Ricci 2013,
/// "Application of cepstrum pre-whitening for the diagnosis of bearing faults under
/// variable speed conditions", MSSP 36): `x_w = IFFT(X / |X|)`. Setting the whole real
/// cepstrum but quefrency 0 to zero flattens the magnitude spectrum and keeps the phase:
/// discrete lines (gears, shaft harmonics) and resonances are equalised, so impulses
/// stand out. Bins with `|X|` below 1e-12 of the largest are set to zero.
pub fn cepstrum_prewhiten(x: &[f64]) -> Result<Vec<f64>> {
    check_signal(x, 2)?;
    let n = x.len();
    let m = mean(x);
    let fwd = crate::plans::real_forward(n);
    let inv = crate::plans::real_inverse(n);
    let mut buf: Vec<f64> = x.iter().map(|v| v - m).collect();
    let mut sp = fwd.make_output_vec();
    fwd.process(&mut buf, &mut sp).map_err(|e| DiagError::InvalidSignal(e.to_string()))?;
    let big = sp.iter().map(|v| v.norm()).fold(0.0, f64::max);
    if big == 0.0 {
        return Err(DiagError::InvalidSignal("the record is constant".into()));
    }
    for v in sp.iter_mut() {
        let a = v.norm();
        *v = if a > 1e-12 * big { *v / a } else { Complex64::new(0.0, 0.0) };
    }
    sp[0] = Complex64::new(0.0, 0.0);
    if n.is_multiple_of(2)
        && let Some(l) = sp.last_mut()
    {
        l.im = 0.0;
    }
    let mut out = inv.make_output_vec();
    inv.process(&mut sp, &mut out).map_err(|e| DiagError::InvalidSignal(e.to_string()))?;
    let s = 1.0 / n as f64;
    out.iter_mut().for_each(|v| *v *= s);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hilbert_of_cosine_is_sine() {
        let n = 1000;
        let x: Vec<f64> = (0..n).map(|i| (2.0 * PI * 50.0 * i as f64 / n as f64).cos()).collect();
        let z = analytic_signal(&x).unwrap();
        for (i, v) in z.iter().enumerate() {
            let s = (2.0 * PI * 50.0 * i as f64 / n as f64).sin();
            // exact for a periodic tone up to FFT round-off
            assert!((v.im - s).abs() < 1e-10 && (v.re - x[i]).abs() < 1e-10);
        }
        let e = envelope(&x).unwrap();
        assert!(e.iter().all(|v| (v - 1.0).abs() < 1e-10));
    }

    #[test]
    fn am_carrier_envelope_lines() {
        // A (1 + m cos 2 pi fm t) cos 2 pi fc t; fs = 8192, 2 s: fm = 37 Hz, fc = 2000 Hz.
        let (fs, n, a, mdep, fm, fc) = (8192.0, 16384, 1.5, 0.4, 37.0, 2000.0);
        let x: Vec<f64> = (0..n)
            .map(|i| {
                let t = i as f64 / fs;
                a * (1.0 + mdep * (2.0 * PI * fm * t).cos()) * (2.0 * PI * fc * t).cos()
            })
            .collect();
        let mut d = Demodulator::new(&x, fs).unwrap();
        let band = Band::new(1800.0, 2200.0);
        let env = d.envelope_spectrum(&band, EnvelopeKind::Envelope, Window::Rectangular).unwrap();
        // Lines sit on bins (0.5 Hz grid) and the filter passes the carrier and both
        // sidebands with unit gain: exact up to round-off.
        assert!((env.values[env.bin(fm)] - mdep * a).abs() < 1e-9, "{}", env.values[env.bin(fm)]);
        let ses = d.envelope_spectrum(&band, EnvelopeKind::Squared, Window::Rectangular).unwrap();
        assert!((ses.values[ses.bin(fm)] - 2.0 * mdep * a * a).abs() < 1e-9);
        assert!((ses.values[ses.bin(2.0 * fm)] - 0.5 * mdep * mdep * a * a).abs() < 1e-9);
        // a band off the carrier sees nothing
        let off = d.envelope_spectrum(&Band::new(500.0, 900.0), EnvelopeKind::Squared, Window::Rectangular).unwrap();
        assert!(off.values.iter().all(|v| *v < 1e-12));
    }

    #[test]
    fn bandpass_is_zero_phase() {
        // A tone in the pass band comes out unchanged (no delay), one outside is removed.
        let (fs, n) = (1000.0, 2000);
        let x: Vec<f64> = (0..n)
            .map(|i| {
                let t = i as f64 / fs;
                (2.0 * PI * 100.0 * t + 0.3).cos() + (2.0 * PI * 300.0 * t).cos()
            })
            .collect();
        let y = Demodulator::new(&x, fs).unwrap().bandpass(&Band::new(80.0, 120.0)).unwrap();
        for i in 0..n {
            let t = i as f64 / fs;
            assert!((y[i] - (2.0 * PI * 100.0 * t + 0.3).cos()).abs() < 1e-9);
        }
    }

    #[test]
    fn prewhitening_flattens_spectrum() {
        let x: Vec<f64> = (0..1024).map(|i| (i as f64 * 0.1).sin() * 5.0 + (i as f64 * 1.3).cos()).collect();
        let w = cepstrum_prewhiten(&x).unwrap();
        let s = crate::spectrum::amplitude_spectrum(&w, 1.0, Window::Rectangular, false).unwrap();
        // Every interior bin has magnitude 2/N after whitening (round-off level error).
        for v in &s.values[1..s.values.len() - 1] {
            assert!((v - 2.0 / 1024.0).abs() < 1e-12);
        }
    }

    #[test]
    fn bad_band_is_rejected() {
        let mut d =
            Demodulator::new(&[0.0, 1.0, 0.5, 0.2, 0.1, 0.3, 0.9, 0.4, 0.0, 1.0, 0.5, 0.2, 0.1, 0.3, 0.9, 0.4], 100.0)
                .unwrap();
        let e = d.complex_envelope(&Band::new(30.0, 70.0), 1).unwrap_err().to_string();
        assert!(e.contains("hi_hz"), "{e}");
        assert!(d.complex_envelope(&Band::new(-1.0, 20.0), 1).is_err());
    }
}
