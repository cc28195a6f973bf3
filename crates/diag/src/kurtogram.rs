//! Spectral kurtosis and the fast kurtogram.
//!
//! **Spectral kurtosis** (Antoni 2006, "The spectral kurtosis: a useful tool for
//! characterising non-stationary signals", MSSP 20): for the complex envelope `c_f(t)`
//! of the signal in a narrow band around `f`, `SK(f) = <|c_f|^4> / <|c_f|^2>^2 - 2`.
//! Stationary Gaussian noise gives 0 (a circular complex Gaussian has
//! `E|c|^4 = 2 (E|c|^2)^2`), a pure tone gives -1, and a train of transients (a bearing
//! fault's impacts ringing a resonance) gives a large positive value in the band of the
//! resonance. [`spectral_kurtosis`] estimates it from a short-time Fourier transform.
//!
//! **Fast kurtogram** (Antoni 2007, "Fast computation of the kurtogram for the detection
//! of transient faults", MSSP 21): the SK of the complex envelope in every band of a
//! 1/3-binary tree covering `[0, fs/2]`: level `k` (`k = 0, 1, ..., K`) splits it into
//! `2^k` equal bands of width `fs / 2^{k+1}`, and the intermediate level `k + 0.585`
//! (`log2 3 = 1.585`, printed "k.6") into `3 * 2^{k-1}` bands of width
//! `fs / (3 * 2^k)`. The level-`k` bandwidth is `fs / 2^{k+1}`; the best cell (largest
//! kurtosis) gives the demodulation band (centre, bandwidth).
//!
//! *Implementation.* Antoni builds the tree with quasi-analytic FIR low/high-pass
//! filters and decimation. Here every cell's complex envelope is obtained from one FFT of
//! the record by the frequency-domain band-pass of [`crate::envelope`](mod@crate::envelope)
//! (raised-cosine edges 1/8 of the cell width wide), critically sampled (as many samples
//! as bins in the cell). This is the same tree, with sharper filters and the same
//! O(N log N) cost per level; the kurtosis of each cell is computed on its decimated
//! complex envelope exactly as in the FIR version.

use crate::envelope::{Band, Demodulator};
use crate::error::{DiagError, Result, check_fs, check_signal};
use serde::{Deserialize, Serialize};

/// Options of [`fast_kurtogram`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct KurtogramOptions {
    /// Deepest binary level `K` (the finest bands are `fs / 2^{K+1}` wide). `None`:
    /// `min(8, floor(log2 N) - 7)`, Antoni's bound (the finest cell keeps >= ~128
    /// samples for the kurtosis estimate).
    pub max_level: Option<usize>,
    /// Edge width of each cell's band-pass as a fraction of its width.
    pub taper: f64,
}

impl Default for KurtogramOptions {
    fn default() -> Self {
        KurtogramOptions { max_level: None, taper: 0.125 }
    }
}

/// One level of the kurtogram.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KurtogramLevel {
    /// Level number: `k` for a binary level, `k + log2(3) - 1` for a ternary one.
    pub level: f64,
    /// Width of each band (Hz).
    pub bandwidth_hz: f64,
    /// Spectral kurtosis of band `i`, which spans `[i, i+1] * bandwidth_hz`.
    pub kurtosis: Vec<f64>,
}

/// One cell (band) of the kurtogram.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct KurtogramCell {
    /// Level (see [`KurtogramLevel::level`]).
    pub level: f64,
    /// Centre frequency (Hz).
    pub centre_hz: f64,
    /// Bandwidth (Hz).
    pub bandwidth_hz: f64,
    /// Spectral kurtosis (-).
    pub kurtosis: f64,
}

impl KurtogramCell {
    /// The cell's band (Hz), with the kurtogram's edge width.
    pub fn band(&self) -> Band {
        Band::new(self.centre_hz - 0.5 * self.bandwidth_hz, self.centre_hz + 0.5 * self.bandwidth_hz)
    }
}

/// The whole map and its maximum.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Kurtogram {
    /// Sampling rate of the record (Hz).
    pub fs: f64,
    /// Levels in increasing order (0, 1, 1.585, 2, 2.585, ...).
    pub levels: Vec<KurtogramLevel>,
    /// The cell of largest kurtosis.
    pub best: KurtogramCell,
}

impl Kurtogram {
    /// Every cell of the map.
    pub fn cells(&self) -> Vec<KurtogramCell> {
        let mut out = Vec::new();
        for l in &self.levels {
            for (i, &k) in l.kurtosis.iter().enumerate() {
                out.push(KurtogramCell {
                    level: l.level,
                    centre_hz: (i as f64 + 0.5) * l.bandwidth_hz,
                    bandwidth_hz: l.bandwidth_hz,
                    kurtosis: k,
                });
            }
        }
        out
    }

    /// Cells of bandwidth >= `min_bandwidth_hz`, by decreasing kurtosis.
    pub fn ranked(&self, min_bandwidth_hz: f64) -> Vec<KurtogramCell> {
        let mut c: Vec<KurtogramCell> =
            self.cells().into_iter().filter(|c| c.bandwidth_hz >= min_bandwidth_hz * (1.0 - 1e-9)).collect();
        c.sort_by(|a, b| b.kurtosis.total_cmp(&a.kurtosis));
        c
    }
}

/// Kurtosis `<|c|^4> / <|c|^2>^2 - 2` of complex samples (0 for circular Gaussian noise);
/// 0 for an all-zero band.
pub fn complex_kurtosis(c: &[rustfft::num_complex::Complex64]) -> f64 {
    let (mut s2, mut s4) = (0.0, 0.0);
    for v in c {
        let p = v.norm_sqr();
        s2 += p;
        s4 += p * p;
    }
    let n = c.len() as f64;
    if s2 <= 0.0 { 0.0 } else { (s4 / n) / (s2 / n).powi(2) - 2.0 }
}

/// Antoni's fast kurtogram of a record sampled at `fs` (Hz), see the module doc.
pub fn fast_kurtogram(x: &[f64], fs: f64, opts: &KurtogramOptions) -> Result<Kurtogram> {
    let mut d = Demodulator::new(x, fs)?;
    fast_kurtogram_with(&mut d, opts)
}

/// [`fast_kurtogram`] from an existing [`Demodulator`] (reuses its FFT).
pub fn fast_kurtogram_with(d: &mut Demodulator, opts: &KurtogramOptions) -> Result<Kurtogram> {
    let n = d.len();
    let fs = d.fs();
    let auto = ((n as f64).log2().floor() as usize).saturating_sub(7).min(8);
    let max_level = opts.max_level.unwrap_or(auto);
    if max_level > 16 || (1usize << (max_level + 1)) > n / 4 {
        return Err(DiagError::arg("max_level", max_level, "at most 16 and with >= 8 samples per finest cell"));
    }
    if !(opts.taper.is_finite() && opts.taper >= 0.0) {
        return Err(DiagError::arg("taper", opts.taper, "finite and >= 0"));
    }
    let mut levels = Vec::new();
    let half = 0.5 * fs;
    let mut push = |level: f64, nbands: usize, d: &mut Demodulator| -> Result<()> {
        let bw = half / nbands as f64;
        let mut k = Vec::with_capacity(nbands);
        for i in 0..nbands {
            let band = Band { lo_hz: i as f64 * bw, hi_hz: ((i + 1) as f64 * bw).min(half), taper: opts.taper };
            let (c, _) = d.complex_envelope(&band, 1)?;
            k.push(complex_kurtosis(&c));
        }
        levels.push(KurtogramLevel { level, bandwidth_hz: bw, kurtosis: k });
        Ok(())
    };
    let third = 3f64.log2() - 1.0;
    for k in 0..=max_level {
        push(k as f64, 1 << k, d)?;
        if k >= 1 && k < max_level {
            push(k as f64 + third, 3 << (k - 1), d)?;
        }
    }
    let mut best = KurtogramCell { level: 0.0, centre_hz: 0.25 * fs, bandwidth_hz: half, kurtosis: f64::NEG_INFINITY };
    for l in &levels {
        for (i, &k) in l.kurtosis.iter().enumerate() {
            if k > best.kurtosis {
                best = KurtogramCell {
                    level: l.level,
                    centre_hz: (i as f64 + 0.5) * l.bandwidth_hz,
                    bandwidth_hz: l.bandwidth_hz,
                    kurtosis: k,
                };
            }
        }
    }
    Ok(Kurtogram { fs, levels, best })
}

/// STFT estimate of the spectral kurtosis: Hann segments of `nwin` samples with 75 %
/// overlap; `SK(f_k) = <|X_k|^4> / <|X_k|^2>^2 - 2` over segments, `f_k = k fs / nwin`.
/// Returns `(df, values)` for `k = 0..=nwin/2` (DC and Nyquist bins are real-valued and
/// biased: their SK of noise is 1, not 0).
pub fn spectral_kurtosis(x: &[f64], fs: f64, nwin: usize) -> Result<(f64, Vec<f64>)> {
    check_fs(fs)?;
    if nwin < 4 {
        return Err(DiagError::arg("nwin", nwin, "at least 4 samples"));
    }
    check_signal(x, 4 * nwin)?;
    let hop = (nwin / 4).max(1);
    let w = crate::spectrum::Window::Hann.coefficients(nwin);
    let fft = crate::plans::real_forward(nwin);
    let mut buf = fft.make_input_vec();
    let mut out = fft.make_output_vec();
    let mut s2 = vec![0.0; nwin / 2 + 1];
    let mut s4 = vec![0.0; nwin / 2 + 1];
    let mut count = 0.0;
    let mut start = 0;
    while start + nwin <= x.len() {
        for i in 0..nwin {
            buf[i] = x[start + i] * w[i];
        }
        fft.process(&mut buf, &mut out).map_err(|e| DiagError::InvalidSignal(e.to_string()))?;
        for (k, c) in out.iter().enumerate() {
            let p = c.norm_sqr();
            s2[k] += p;
            s4[k] += p * p;
        }
        count += 1.0;
        start += hop;
    }
    let sk = s2
        .iter()
        .zip(&s4)
        .map(|(&a, &b)| if a > 0.0 { (b / count) / (a / count).powi(2) - 2.0 } else { 0.0 })
        .collect();
    Ok((fs / nwin as f64, sk))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::{ImpulseTrain, SplitMix64, impulse_train};
    use rustfft::num_complex::Complex64;

    #[test]
    fn complex_kurtosis_of_tone_and_noise() {
        // constant modulus: <|c|^4> / <|c|^2>^2 = 1, so SK = -1 exactly
        let tone: Vec<Complex64> = (0..1000).map(|i| Complex64::from_polar(2.0, 0.01 * i as f64)).collect();
        assert!((complex_kurtosis(&tone) + 1.0).abs() < 1e-12);
        // circular complex Gaussian: 0 within ~4 standard errors sqrt(20/n) (n = 1e5)
        let mut r = SplitMix64::new(5);
        let g: Vec<Complex64> = (0..100_000).map(|_| Complex64::new(r.normal(), r.normal())).collect();
        assert!(complex_kurtosis(&g).abs() < 0.06, "{}", complex_kurtosis(&g));
        assert_eq!(complex_kurtosis(&[Complex64::new(0.0, 0.0); 4]), 0.0);
    }

    #[test]
    fn stft_spectral_kurtosis_peaks_at_the_resonance() {
        let p = ImpulseTrain {
            fs: 20_000.0,
            duration: 2.0,
            fault_hz: 37.0,
            resonance_hz: 5_000.0,
            damping: 0.03,
            amplitude: 1.0,
            modulation_hz: 0.0,
            modulation_depth: 0.0,
            jitter: 0.0,
            noise_std: 0.2,
            seed: 9,
        };
        let x = impulse_train(&p);
        let (df, sk) = spectral_kurtosis(&x, p.fs, 128).unwrap();
        let kmax = (1..sk.len() - 1).max_by(|&a, &b| sk[a].total_cmp(&sk[b])).unwrap();
        // the resonance's half-power width is 2 zeta f_n = 300 Hz; bins are 156 Hz wide
        assert!((kmax as f64 * df - 5000.0).abs() < 400.0, "{}", kmax as f64 * df);
        // far from the resonance the noise dominates: SK near 0 (3000 segments: std ~0.1)
        let far = (1000.0 / df).round() as usize;
        assert!(sk[far].abs() < 0.5, "{}", sk[far]);
        assert!(spectral_kurtosis(&x, p.fs, 2).is_err());
    }

    #[test]
    fn tree_levels_and_bandwidths() {
        let x: Vec<f64> = {
            let mut r = SplitMix64::new(1);
            (0..8192).map(|_| r.normal()).collect()
        };
        let k = fast_kurtogram(&x, 1000.0, &KurtogramOptions { max_level: Some(4), taper: 0.125 }).unwrap();
        let got: Vec<(f64, usize)> =
            k.levels.iter().map(|l| ((l.level * 1000.0).round() / 1000.0, l.kurtosis.len())).collect();
        let want = [(0.0, 1), (1.0, 2), (1.585, 3), (2.0, 4), (2.585, 6), (3.0, 8), (3.585, 12), (4.0, 16)];
        assert_eq!(got, want);
        for l in &k.levels {
            // the cells of a level tile [0, fs/2]
            assert!((l.bandwidth_hz * l.kurtosis.len() as f64 - 500.0).abs() < 1e-9);
        }
        assert_eq!(k.cells().len(), want.iter().map(|w| w.1).sum::<usize>());
        let e = fast_kurtogram(&x, 1000.0, &KurtogramOptions { max_level: Some(12), taper: 0.125 })
            .unwrap_err()
            .to_string();
        assert!(e.contains("max_level"), "{e}");
    }
}
