//! `envelope`, `spectrum` and `read_signal`: numpy in and out.

use std::path::PathBuf;

use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use spindle_cli::cli::{common::SignalArgs, envelope as envelope_cli, spectrum as spectrum_cli};

use crate::{py_err, to_py};

/// Where the samples of an array come from, in reports.
const ARRAY_SOURCE: &str = "<array>";

/// The samples of `x` as a signal, refused as a file's would be when empty or not finite
/// (the message of the file readers, with `<array>` for the path).
fn signal_of(x: &PyReadonlyArray1<'_, f64>) -> PyResult<diag::io::Signal> {
    let samples: Vec<f64> = x.as_array().iter().copied().collect();
    if samples.is_empty() {
        return Err(crate::SpindleError::new_err(format!("{ARRAY_SOURCE}: no samples")));
    }
    if let Some(i) = samples.iter().position(|v| !v.is_finite()) {
        return Err(crate::SpindleError::new_err(format!("{ARRAY_SOURCE}: sample {i} is {} (non-finite)", samples[i])));
    }
    Ok(diag::io::Signal {
        samples,
        fs: None,
        shaft_hz: None,
        geometry: None,
        label: None,
        source: ARRAY_SOURCE.to_string(),
    })
}

/// Replaces `dict[outer][inner]` (a list of floats) by a numpy array.
fn to_numpy(d: &Bound<'_, PyAny>, outer: Option<&str>, inner: &str, v: Vec<f64>) -> PyResult<()> {
    let py = d.py();
    let target = match outer {
        Some(o) => d.get_item(o)?,
        None => d.clone(),
    };
    target.set_item(inner, PyArray1::from_vec(py, v))
}

/// `spindle envelope` on a 1-D float64 array sampled at `fs` (Hz).
#[pyfunction]
#[pyo3(signature = (signal, fs, bearing, geometry, shaft_hz, rpm, band, prewhiten, min_bandwidth, peaks, kurtogram_map))]
pub fn envelope<'py>(
    py: Python<'py>,
    signal: PyReadonlyArray1<'py, f64>,
    fs: f64,
    bearing: Option<String>,
    geometry: Option<String>,
    shaft_hz: Option<f64>,
    rpm: Option<f64>,
    band: Option<String>,
    prewhiten: bool,
    min_bandwidth: f64,
    peaks: usize,
    kurtogram_map: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let sig = signal_of(&signal)?;
    let args = envelope_cli::Args {
        input: SignalArgs::new(ARRAY_SOURCE),
        band,
        auto: false,
        bearing,
        geometry,
        shaft_hz,
        rpm,
        no_prewhiten: !prewhiten,
        min_bandwidth,
        peaks,
        json: true,
        kurtogram_map,
        plot: None,
    };
    check_fs(fs)?;
    let mut r = py.detach(|| envelope_cli::report_signal(&args, &sig, fs)).map_err(py_err)?;
    let f = std::mem::take(&mut r.envelope_spectrum.frequency_hz);
    let a = std::mem::take(&mut r.envelope_spectrum.amplitude);
    let d = to_py(py, &r)?;
    to_numpy(&d, Some("envelope_spectrum"), "frequency_hz", f)?;
    to_numpy(&d, Some("envelope_spectrum"), "amplitude", a)?;
    Ok(d)
}

/// The command line's check of `--fs` (the sampling rate of a file is checked there).
fn check_fs(fs: f64) -> PyResult<()> {
    if fs.is_finite() && fs > 0.0 {
        Ok(())
    } else {
        Err(crate::SpindleError::new_err(format!("--fs {fs}: must be finite and > 0 (Hz)")))
    }
}

/// `spindle spectrum` on a 1-D float64 array sampled at `fs` (Hz).
#[pyfunction]
#[pyo3(signature = (signal, fs, window, welch, overlap, psd, fmax, peaks))]
pub fn spectrum<'py>(
    py: Python<'py>,
    signal: PyReadonlyArray1<'py, f64>,
    fs: f64,
    window: String,
    welch: Option<usize>,
    overlap: f64,
    psd: bool,
    fmax: Option<f64>,
    peaks: usize,
) -> PyResult<Bound<'py, PyAny>> {
    let sig = signal_of(&signal)?;
    let args = spectrum_cli::Args {
        input: SignalArgs::new(ARRAY_SOURCE),
        window,
        welch,
        overlap,
        psd,
        fmax,
        peaks,
        json: true,
        csv: false,
        plot: None,
    };
    check_fs(fs)?;
    let mut r = py.detach(|| spectrum_cli::report_signal(&args, &sig, fs)).map_err(py_err)?;
    let f = std::mem::take(&mut r.frequency_hz);
    let v = std::mem::take(&mut r.values);
    let d = to_py(py, &r)?;
    to_numpy(&d, None, "frequency_hz", f)?;
    to_numpy(&d, None, "values", v)?;
    Ok(d)
}

/// Reads a signal file as the diagnosis verbs do: `(samples, info)` with `info` the
/// sampling rate `fs` (Hz), `shaft_hz`, the sidecar's `geometry` and `label`, `source`.
#[pyfunction]
#[pyo3(signature = (path, var = None, fs = None))]
pub fn read_signal<'py>(
    py: Python<'py>,
    path: PathBuf,
    var: Option<String>,
    fs: Option<f64>,
) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyDict>)> {
    let args = SignalArgs { signal: path, fs, var };
    let (mut sig, rate) = py.detach(|| args.load()).map_err(py_err)?;
    let samples = std::mem::take(&mut sig.samples);
    let info = to_py(py, &sig)?.cast_into::<PyDict>()?;
    info.set_item("fs", rate)?;
    Ok((PyArray1::from_vec(py, samples), info))
}
