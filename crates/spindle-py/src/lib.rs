//! The `spindle_dynamics._native` Python extension module: thin bindings of the
//! spindle-dynamics library and of the `spindle` verbs' typed `report()` functions, so
//! that Python gets the same numbers and the same error messages as the command line.
//!
//! Every computation runs with the GIL released (`Python::detach`), so Python threads
//! and Dask workers run in parallel. Reports come back as dicts (through `pythonize`,
//! bit-exact for every `f64`); long vectors are numpy arrays. Units are SI unless a
//! name says otherwise (`_hz`, `_rpm`, `_deg`, `_mm`).
//!
//! The Python-facing API, its docstrings and type stubs are in
//! `python/spindle_dynamics/`; this crate holds no analysis logic of its own.

use pyo3::prelude::*;

mod model;
mod signal;
mod simulate;
mod sweep;

pyo3::create_exception!(
    _native,
    SpindleError,
    pyo3::exceptions::PyValueError,
    "An input or computation error of spindle-dynamics; the message is the command line's."
);

/// The message of an error chain as the `spindle` binary prints it after `error: `:
/// each cause once (a cause already contained in the text so far is skipped), joined by
/// `": "`, on one line.
pub(crate) fn error_text(e: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in e.chain() {
        let c = cause.to_string();
        let c = c.trim();
        if c.is_empty() || text.contains(c) {
            continue;
        }
        if !text.is_empty() {
            text.push_str(": ");
        }
        text.push_str(c);
    }
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// An error of the library as a [`SpindleError`].
pub(crate) fn py_err(e: impl Into<anyhow::Error>) -> PyErr {
    SpindleError::new_err(error_text(&e.into()))
}

/// A serialisable report as Python objects (dicts, lists, floats).
pub(crate) fn to_py<'py, T: serde::Serialize>(py: Python<'py>, v: &T) -> PyResult<Bound<'py, PyAny>> {
    pythonize::pythonize(py, v).map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))
}

/// The extension module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("SpindleError", m.py().get_type::<SpindleError>())?;
    m.add_class::<model::Model>()?;
    m.add_function(wrap_pyfunction!(model::bearing, m)?)?;
    m.add_function(wrap_pyfunction!(signal::envelope, m)?)?;
    m.add_function(wrap_pyfunction!(signal::spectrum, m)?)?;
    m.add_function(wrap_pyfunction!(signal::read_signal, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_cases, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_run_case, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_write_manifest, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_check, m)?)?;
    Ok(())
}
