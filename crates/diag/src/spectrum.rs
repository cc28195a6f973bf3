//! Amplitude-correct one-sided spectra and Welch averaging.
//!
//! For a record `x[n]`, `n = 0..N`, and a window `w[n]`, the one-sided amplitude spectrum
//! is `A[k] = c_k |sum_n w[n] x[n] e^{-2 pi i k n / N}| / sum_n w[n]` with `c_0 = 1`,
//! `c_{N/2} = 1` (N even) and `c_k = 2` otherwise, at frequencies `f_k = k fs / N`.
//! Dividing by the window sum is the coherent-gain correction: a tone
//! `A cos(2 pi f_k t + phi)` reads exactly `A` at bin `k` for every window; between bins
//! the Hann window reads down to 0.64 A (scalloping loss 1.42 dB) and the flat-top window
//! reads `A` within 0.01 dB anywhere.
//!
//! The one-sided power spectral density (units^2/Hz) is
//! `P[k] = c_k |X_w[k]|^2 / (fs sum_n w[n]^2)` (c as above, squared-amplitude factor 2 for
//! interior bins), so that `sum_k P[k] df` is the mean square of the record.

use crate::error::{DiagError, Result, check_fs, check_signal};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Data window of a spectrum.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Window {
    /// Rectangular (no window): exact at bin centres, narrowest main lobe, high leakage.
    Rectangular,
    /// Hann: `w = 0.5 (1 - cos(2 pi n / N))`, coherent gain 0.5, ENBW 1.5 bins.
    #[default]
    Hann,
    /// Flat-top (the five-term window of MATLAB's `flattopwin`): coherent gain
    /// 0.2156, ENBW 3.77 bins, amplitude flat within 0.01 dB over a bin.
    FlatTop,
}

const FLATTOP: [f64; 5] = [0.215_578_95, 0.416_631_58, 0.277_263_158, 0.083_578_947, 0.006_947_368];

impl Window {
    /// The periodic (DFT-even) window of length `n`.
    pub fn coefficients(self, n: usize) -> Vec<f64> {
        let nf = n as f64;
        (0..n)
            .map(|i| {
                let t = 2.0 * PI * i as f64 / nf;
                match self {
                    Window::Rectangular => 1.0,
                    Window::Hann => 0.5 * (1.0 - t.cos()),
                    Window::FlatTop => {
                        FLATTOP[0] - FLATTOP[1] * t.cos() + FLATTOP[2] * (2.0 * t).cos() - FLATTOP[3] * (3.0 * t).cos()
                            + FLATTOP[4] * (4.0 * t).cos()
                    }
                }
            })
            .collect()
    }

    /// Parses `hann`, `flattop` (or `flat-top`), `rect` (or `rectangular`, `none`).
    pub fn parse(s: &str) -> Result<Window> {
        match s.to_ascii_lowercase().as_str() {
            "hann" | "hanning" => Ok(Window::Hann),
            "flattop" | "flat-top" | "flat_top" => Ok(Window::FlatTop),
            "rect" | "rectangular" | "none" | "boxcar" => Ok(Window::Rectangular),
            _ => Err(DiagError::arg("window", s, "one of hann, flattop, rect")),
        }
    }
}

/// What the values of a [`Spectrum`] are.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpectrumKind {
    /// Peak amplitude of each sinusoidal component, in the signal's units.
    Amplitude,
    /// One-sided power spectral density, in signal units^2 / Hz.
    Psd,
}

/// A one-sided spectrum on the grid `f_k = k df`, `k = 0..values.len()`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Spectrum {
    /// Bin spacing (Hz).
    pub df: f64,
    /// Values, one per bin (see `kind` for the units).
    pub values: Vec<f64>,
    /// Amplitude or PSD.
    pub kind: SpectrumKind,
}

/// A spectral peak.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Peak {
    /// Frequency (Hz), refined by parabolic interpolation of the three bins around the
    /// local maximum.
    pub hz: f64,
    /// Value of the maximum bin (same units as the spectrum).
    pub amplitude: f64,
}

impl Spectrum {
    /// Frequency of bin `k` (Hz).
    pub fn frequency(&self, k: usize) -> f64 {
        k as f64 * self.df
    }

    /// All bin frequencies (Hz).
    pub fn frequencies(&self) -> Vec<f64> {
        (0..self.values.len()).map(|k| self.frequency(k)).collect()
    }

    /// Index of the bin nearest to `hz` (clamped to the grid).
    pub fn bin(&self, hz: f64) -> usize {
        ((hz / self.df).round().max(0.0) as usize).min(self.values.len().saturating_sub(1))
    }

    /// The `n` largest local maxima with frequency in `[fmin, fmax]` (Hz), largest first.
    /// A local maximum is a bin strictly larger than its two neighbours.
    pub fn peaks(&self, n: usize, fmin: f64, fmax: f64) -> Vec<Peak> {
        let v = &self.values;
        let mut out: Vec<Peak> = Vec::new();
        if v.len() < 3 {
            return out;
        }
        let lo = self.bin(fmin).max(1);
        let hi = self.bin(fmax).min(v.len() - 2);
        for k in lo..=hi {
            if v[k] > v[k - 1] && v[k] >= v[k + 1] {
                out.push(Peak { hz: self.refine(k), amplitude: v[k] });
            }
        }
        out.sort_by(|a, b| b.amplitude.total_cmp(&a.amplitude));
        out.truncate(n);
        out
    }

    /// Value at `hz` by linear interpolation between bins (0 outside the grid).
    pub fn interpolate(&self, hz: f64) -> f64 {
        let x = hz / self.df;
        if x.is_nan() || x < 0.0 || x >= (self.values.len() - 1) as f64 {
            return 0.0;
        }
        let k = x.floor() as usize;
        let t = x - k as f64;
        self.values[k] * (1.0 - t) + self.values[k + 1] * t
    }

    /// Frequency (Hz) of the maximum near bin `k`, by fitting a parabola through bins
    /// `k-1, k, k+1` (offset clamped to half a bin).
    pub fn refine(&self, k: usize) -> f64 {
        let v = &self.values;
        if k == 0 || k + 1 >= v.len() {
            return self.frequency(k);
        }
        let (a, b, c) = (v[k - 1], v[k], v[k + 1]);
        let den = a - 2.0 * b + c;
        let d = if den.abs() > 0.0 { (0.5 * (a - c) / den).clamp(-0.5, 0.5) } else { 0.0 };
        (k as f64 + d) * self.df
    }
}

/// Mean of a slice.
pub(crate) fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// One-sided amplitude spectrum of the whole record (peak amplitude, signal units),
/// after removing the mean if `detrend` is true. See the module doc for the scaling.
pub fn amplitude_spectrum(x: &[f64], fs: f64, window: Window, detrend: bool) -> Result<Spectrum> {
    check_fs(fs)?;
    check_signal(x, 2)?;
    let n = x.len();
    let w = window.coefficients(n);
    let m = if detrend { mean(x) } else { 0.0 };
    let fft = crate::plans::real_forward(n);
    let mut buf: Vec<f64> = x.iter().zip(&w).map(|(v, w)| (v - m) * w).collect();
    let mut out = fft.make_output_vec();
    fft.process(&mut buf, &mut out).map_err(|e| DiagError::InvalidSignal(e.to_string()))?;
    let sw: f64 = w.iter().sum();
    let values = out
        .iter()
        .enumerate()
        .map(|(k, c)| {
            let edge = k == 0 || (n.is_multiple_of(2) && k == n / 2);
            (if edge { 1.0 } else { 2.0 }) * c.norm() / sw
        })
        .collect();
    Ok(Spectrum { df: fs / n as f64, values, kind: SpectrumKind::Amplitude })
}

/// Options of [`welch`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WelchOptions {
    /// Segment length (samples), >= 2 and <= the record length.
    pub segment: usize,
    /// Overlap of consecutive segments, fraction in `[0, 1)` (0.5 is usual for Hann).
    pub overlap: f64,
    /// Window of each segment.
    pub window: Window,
    /// Amplitude or PSD.
    pub kind: SpectrumKind,
}

/// Welch-averaged spectrum: the record is cut into segments of `segment` samples with
/// the given overlap, each segment has its mean removed and is windowed, and the squared
/// magnitudes `|X_w[k]|^2` are averaged over segments.
///
/// - `SpectrumKind::Psd`: one-sided PSD (units^2/Hz), `c_k <|X_w|^2> / (fs sum w^2)`.
/// - `SpectrumKind::Amplitude`: RMS-averaged peak amplitude (units),
///   `sqrt(c_k^2 <|X_w|^2>) / sum w`: a stationary tone at a bin centre reads its
///   amplitude.
pub fn welch(x: &[f64], fs: f64, opts: &WelchOptions) -> Result<Spectrum> {
    check_fs(fs)?;
    let seg = opts.segment;
    if seg < 2 {
        return Err(DiagError::arg("segment", seg, "at least 2 samples"));
    }
    check_signal(x, seg)?;
    if !(opts.overlap >= 0.0 && opts.overlap < 1.0) {
        return Err(DiagError::arg("overlap", opts.overlap, "a fraction in [0, 1)"));
    }
    let hop = ((seg as f64 * (1.0 - opts.overlap)).round() as usize).max(1);
    let w = opts.window.coefficients(seg);
    let sw: f64 = w.iter().sum();
    let sw2: f64 = w.iter().map(|v| v * v).sum();
    let fft = crate::plans::real_forward(seg);
    let mut buf = fft.make_input_vec();
    let mut out = fft.make_output_vec();
    let mut acc = vec![0.0; seg / 2 + 1];
    let mut count = 0usize;
    let mut start = 0;
    while start + seg <= x.len() {
        let s = &x[start..start + seg];
        let m = mean(s);
        for i in 0..seg {
            buf[i] = (s[i] - m) * w[i];
        }
        fft.process(&mut buf, &mut out).map_err(|e| DiagError::InvalidSignal(e.to_string()))?;
        for (a, c) in acc.iter_mut().zip(&out) {
            *a += c.norm_sqr();
        }
        count += 1;
        start += hop;
    }
    let inv = 1.0 / count as f64;
    let values = acc
        .iter()
        .enumerate()
        .map(|(k, a)| {
            let edge = k == 0 || (seg.is_multiple_of(2) && k == seg / 2);
            let p = a * inv;
            match opts.kind {
                SpectrumKind::Psd => (if edge { 1.0 } else { 2.0 }) * p / (fs * sw2),
                SpectrumKind::Amplitude => (if edge { 1.0 } else { 2.0 }) * p.sqrt() / sw,
            }
        })
        .collect();
    Ok(Spectrum { df: fs / seg as f64, values, kind: opts.kind })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tone(n: usize, fs: f64, f: f64, a: f64, phase: f64) -> Vec<f64> {
        (0..n).map(|i| a * (2.0 * PI * f * i as f64 / fs + phase).cos()).collect()
    }

    #[test]
    fn tone_at_bin_centre_reads_its_amplitude_for_every_window() {
        let (n, fs) = (4096, 1024.0);
        let f = 100.0; // bin 400 exactly (df = 0.25 Hz)
        let x = tone(n, fs, f, 2.5, 0.3);
        for w in [Window::Rectangular, Window::Hann, Window::FlatTop] {
            let s = amplitude_spectrum(&x, fs, w, true).unwrap();
            let k = s.bin(f);
            // Exact up to FFT round-off (~1e-12 relative for n = 4096).
            assert!((s.values[k] - 2.5).abs() < 1e-9, "{w:?}: {}", s.values[k]);
            assert!((s.frequency(k) - f).abs() < 1e-12);
        }
    }

    #[test]
    fn flattop_reads_amplitude_between_bins_and_hann_scallops() {
        let (n, fs) = (4096, 1024.0);
        let x = tone(n, fs, 100.125, 1.0, 1.0); // half a bin off
        let ft = amplitude_spectrum(&x, fs, Window::FlatTop, true).unwrap();
        let peak = ft.peaks(1, 50.0, 150.0)[0];
        // Flat-top passband ripple: 0.01 dB = 0.12 %; allow 0.2 %.
        assert!((peak.amplitude - 1.0).abs() < 2e-3, "{}", peak.amplitude);
        let hn = amplitude_spectrum(&x, fs, Window::Hann, true).unwrap();
        let ph = hn.peaks(1, 50.0, 150.0)[0];
        // Hann scalloping loss at half a bin: sinc-type loss 1.42 dB -> 0.8488.
        assert!((ph.amplitude - 0.8488).abs() < 2e-3, "{}", ph.amplitude);
        // Parabolic refinement within 0.1 bin.
        assert!((ph.hz - 100.125).abs() < 0.1 * hn.df, "{}", ph.hz);
    }

    #[test]
    fn welch_psd_integrates_to_mean_square_and_amplitude_reads_tone() {
        let (n, fs) = (1 << 15, 2048.0);
        let x = tone(n, fs, 256.0, 3.0, 0.0); // bin centre of a 1024-sample segment
        let opts = WelchOptions { segment: 1024, overlap: 0.5, window: Window::Hann, kind: SpectrumKind::Psd };
        let p = welch(&x, fs, &opts).unwrap();
        let ms: f64 = p.values.iter().sum::<f64>() * p.df;
        // Parseval with the window's power normalisation: exact for a periodic tone.
        assert!((ms - 4.5).abs() < 1e-9, "{ms}");
        let a = welch(&x, fs, &WelchOptions { kind: SpectrumKind::Amplitude, ..opts }).unwrap();
        assert!((a.values[a.bin(256.0)] - 3.0).abs() < 1e-9);
    }

    #[test]
    fn bad_inputs_are_rejected() {
        assert!(amplitude_spectrum(&[1.0, f64::NAN, 2.0], 10.0, Window::Hann, true).is_err());
        assert!(amplitude_spectrum(&[1.0, 2.0], 0.0, Window::Hann, true).is_err());
        let opts = WelchOptions { segment: 64, overlap: 1.0, window: Window::Hann, kind: SpectrumKind::Psd };
        let e = welch(&[0.0; 128], 1.0, &opts).unwrap_err().to_string();
        assert!(e.contains("overlap"), "{e}");
        assert!(Window::parse("kaiser").is_err());
    }
}
