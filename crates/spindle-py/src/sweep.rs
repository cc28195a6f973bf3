//! Sweeps for Python and Dask: cases as dicts, one case run, the manifest writer.
//!
//! A case dict is `{"case": <SweepCase>, "diagnosis": <DiagnosisSpec>, "engine":
//! "reduced" | "full", "catalogue": path | None}`: everything a worker process needs to
//! run it with no access to the sweep file.

use std::path::PathBuf;

use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde::{Deserialize, Serialize};
use spindle_cli::cli::common::load_catalogue;
use spindle_cli::cli::sweep::MAX_UNCONFIRMED_STEPS;
use spindle_dynamics::sweep::{DiagnosisSpec, ManifestRow, RunConfig, Shard, Sweep, SweepCase, manifest, run_case};

use crate::{py_err, to_py};

/// One case of a sweep with what `run_case` needs besides it.
#[derive(Serialize, Deserialize)]
struct CaseJob {
    case: SweepCase,
    diagnosis: DiagnosisSpec,
    engine: String,
    catalogue: Option<PathBuf>,
}

fn value_err(what: &str, e: impl std::fmt::Display) -> PyErr {
    crate::SpindleError::new_err(format!("{what}: {e}"))
}

/// The cases of a sweep file, in order, as dicts.
#[pyfunction]
#[pyo3(signature = (path, full, catalogue))]
pub fn sweep_cases<'py>(
    py: Python<'py>,
    path: PathBuf,
    full: bool,
    catalogue: Option<PathBuf>,
) -> PyResult<Vec<Bound<'py, PyAny>>> {
    let sweep = py.detach(|| Sweep::load(&path)).map_err(py_err)?;
    let engine = if full { "full" } else { "reduced" }.to_string();
    (sweep.cases.into_iter())
        .map(|case| {
            let job = CaseJob {
                case,
                diagnosis: sweep.diagnosis.clone(),
                engine: engine.clone(),
                catalogue: catalogue.clone(),
            };
            to_py(py, &job)
        })
        .collect()
}

/// The command line's confirmation limit: `(cases, steps)` of the sweep, or the
/// `spindle sweep` error when it needs `yes` and has not got it.
#[pyfunction]
#[pyo3(signature = (path, yes))]
pub fn sweep_check(py: Python<'_>, path: PathBuf, yes: bool) -> PyResult<(usize, u64)> {
    let sweep = py.detach(|| Sweep::load(&path)).map_err(py_err)?;
    let steps = sweep.total_steps();
    if steps > MAX_UNCONFIRMED_STEPS && !yes {
        return Err(crate::SpindleError::new_err(format!(
            "{}: {} cases integrate {steps} time steps in all (limit {MAX_UNCONFIRMED_STEPS} without --yes); \
             check the durations and time steps, then add --yes",
            path.display(),
            sweep.cases.len()
        )));
    }
    Ok((sweep.cases.len(), steps))
}

/// Runs one case dict into `out` (skipped if its outputs are complete, as `spindle sweep`
/// does): `(row, skipped)` with `row` the manifest row as a dict.
#[pyfunction]
pub fn sweep_run_case<'py>(
    py: Python<'py>,
    case: &Bound<'py, PyAny>,
    out: PathBuf,
) -> PyResult<(Bound<'py, PyAny>, bool)> {
    let job: CaseJob = pythonize::depythonize(case).map_err(|e| value_err("case dict", e))?;
    let full = match job.engine.as_str() {
        "reduced" => false,
        "full" => true,
        e => return Err(value_err("case dict", format!("engine = `{e}`: expected `reduced` or `full`"))),
    };
    let run = || -> anyhow::Result<(ManifestRow, bool)> {
        let cat = load_catalogue(job.catalogue.as_deref())?;
        for d in ["inputs", "cases", "rows"] {
            let p = out.join(d);
            std::fs::create_dir_all(&p).map_err(|e| anyhow::anyhow!("creating {}: {e}", p.display()))?;
        }
        let cfg = RunConfig { jobs: 1, shard: Shard::default(), full };
        Ok(run_case(&job.diagnosis, &job.case, &out, &cat, &cfg))
    };
    let (row, skipped) = py.detach(run).map_err(py_err)?;
    Ok((to_py(py, &row)?, skipped))
}

/// Writes the manifest (`manifest.parquet`, `manifest.csv`, or `manifest-I-of-N.*` for
/// a shard) of `rows` (dicts, in case order) into `out`; returns the paths.
#[pyfunction]
#[pyo3(signature = (path, rows, out, shard))]
pub fn sweep_write_manifest(
    py: Python<'_>,
    path: PathBuf,
    rows: Vec<Bound<'_, PyDict>>,
    out: PathBuf,
    shard: (usize, usize),
) -> PyResult<Vec<String>> {
    let rows: Vec<ManifestRow> = (rows.iter())
        .enumerate()
        .map(|(i, r)| pythonize::depythonize(r).map_err(|e| value_err(&format!("rows[{i}]"), e)))
        .collect::<PyResult<_>>()?;
    let shard: Shard = format!("{}/{}", shard.0, shard.1).parse().map_err(|e: String| value_err("shard", e))?;
    let files = py
        .detach(|| -> anyhow::Result<_> {
            let sweep = Sweep::load(&path)?;
            Ok(manifest::write_manifest(&sweep, &rows, &out, shard)?)
        })
        .map_err(py_err)?;
    Ok(files.iter().map(|f| f.display().to_string()).collect())
}
