//! `simulate`: a case file or dict, integrated; time and named columns as numpy arrays.

use std::path::{Path, PathBuf};

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use spindle_cli::cli::common::load_catalogue;
use spindle_dynamics::simulate::{CaseSpec, RunOptions, Simulation, write_outputs};

use crate::{py_err, to_py};

/// A case: its parsed spec and the path that locates its model file.
fn case_of(case: &Bound<'_, PyAny>, base_dir: Option<PathBuf>) -> PyResult<(CaseSpec, PathBuf)> {
    if case.is_instance_of::<PyDict>() {
        let value: toml::Value =
            pythonize::depythonize(case).map_err(|e| crate::SpindleError::new_err(format!("case dict: {e}")))?;
        let text = toml::to_string(&value).map_err(|e| crate::SpindleError::new_err(format!("case dict: {e}")))?;
        let spec = CaseSpec::parse(&text, "<case dict>").map_err(py_err)?;
        // a relative `model` path is relative to base_dir (default: the working directory)
        let at = base_dir.unwrap_or_else(|| PathBuf::from(".")).join("<case dict>");
        return Ok((spec, at));
    }
    let path: PathBuf = case.extract()?;
    let spec = CaseSpec::load(&path).map_err(py_err)?;
    Ok((spec, path))
}

/// What `simulate` returns to Python: columns, summary, warnings, files written.
type Simulated<'py> = (Bound<'py, PyDict>, Bound<'py, PyAny>, Vec<String>, Vec<String>);

/// Runs a case as `spindle simulate` does: `(columns, summary, warnings, files)` with
/// `columns` a dict of name -> numpy array (`t` in s first), `files` the outputs written
/// to `out` if given.
#[pyfunction]
#[pyo3(signature = (case, duration, dt, full, catalogue, out, base_dir))]
pub fn simulate<'py>(
    py: Python<'py>,
    case: &Bound<'py, PyAny>,
    duration: Option<f64>,
    dt: Option<f64>,
    full: bool,
    catalogue: Option<PathBuf>,
    out: Option<PathBuf>,
    base_dir: Option<PathBuf>,
) -> PyResult<Simulated<'py>> {
    let (spec, case_path) = case_of(case, base_dir)?;
    let run = || -> anyhow::Result<_> {
        let cat = load_catalogue(catalogue.as_deref())?;
        let opts = RunOptions { duration, dt, full, ..Default::default() };
        let sim = Simulation::new(&spec, &case_path, &cat, &opts)?;
        let warnings = sim.warnings().to_vec();
        let resp = sim.run(None)?;
        let files = match &out {
            Some(dir) => write_outputs(&resp, Path::new(dir))?,
            None => Vec::new(),
        };
        Ok((resp, warnings, files))
    };
    let (resp, warnings, files) = py.detach(run).map_err(py_err)?;
    let columns = PyDict::new(py);
    let (nc, nr) = (resp.columns.len(), resp.rows());
    for (c, name) in resp.columns.iter().enumerate() {
        let v: Vec<f64> = (0..nr).map(|r| resp.data[r * nc + c]).collect();
        columns.set_item(name, PyArray1::from_vec(py, v))?;
    }
    let summary = to_py(py, &resp.summary)?;
    let files = files.iter().map(|f| f.display().to_string()).collect();
    Ok((columns, summary, warnings, files))
}
