//! `Model` (modal, Campbell, FRF, unbalance response, critical speeds) and `bearing`.

use std::path::PathBuf;

use pyo3::prelude::*;
use spindle_cli::cli::{bearing as bearing_cli, campbell, common, critical, frf, modal, unbalance};
use spindle_dynamics::catalogue::Catalogue;

use crate::{py_err, to_py};

/// A checked spindle model with its bearing catalogue.
#[pyclass(module = "spindle_dynamics._native", frozen)]
pub struct Model {
    spec: spindle_dynamics::model::Model,
    catalogue: Catalogue,
    /// Where the model came from (its path, or `<toml>`).
    origin: PathBuf,
}

impl Model {
    fn args(&self) -> common::ModelArgs {
        common::ModelArgs::new(self.origin.clone())
    }
}

#[pymethods]
impl Model {
    /// Reads and checks a model file (TOML, data/spindles/FORMAT.md); `catalogue` is an
    /// extra bearing catalogue file on top of the built-in one.
    #[staticmethod]
    #[pyo3(signature = (path, catalogue = None))]
    fn load(py: Python<'_>, path: PathBuf, catalogue: Option<PathBuf>) -> PyResult<Model> {
        let (spec, cat) = py.detach(|| common::load_model(&path, catalogue.as_deref())).map_err(py_err)?;
        Ok(Model { spec, catalogue: cat, origin: path })
    }

    /// Parses and checks a model from TOML text.
    #[staticmethod]
    #[pyo3(signature = (text, catalogue = None))]
    fn from_toml(py: Python<'_>, text: &str, catalogue: Option<PathBuf>) -> PyResult<Model> {
        let r = py.detach(|| -> anyhow::Result<_> {
            let spec = spindle_dynamics::model::Model::parse(text, "<toml>")?;
            Ok((spec, common::load_catalogue(catalogue.as_deref())?))
        });
        let (spec, cat) = r.map_err(py_err)?;
        Ok(Model { spec, catalogue: cat, origin: PathBuf::from("<toml>") })
    }

    /// Where the model came from.
    #[getter]
    fn origin(&self) -> String {
        self.origin.display().to_string()
    }

    /// `spindle modal` as a dict.
    #[pyo3(signature = (speed_rpm = None, n = 6, shapes = false))]
    fn modal<'py>(
        &self,
        py: Python<'py>,
        speed_rpm: Option<f64>,
        n: usize,
        shapes: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let args = modal::Args { model: self.args(), speed: speed_rpm, modes: n, json: true, shapes, plot: None };
        let r = py.detach(|| modal::report_model(&args, &self.spec, &self.catalogue)).map_err(py_err)?;
        to_py(py, &r)
    }

    /// `spindle campbell --speeds FROM:TO:COUNT --orders ORDERS` as a dict (modes tracked
    /// by MAC, the crossings with the excitation orders, comma-separated, or "none").
    #[pyo3(signature = (speeds, n = 6, orders = "1".to_string()))]
    fn campbell<'py>(&self, py: Python<'py>, speeds: String, n: usize, orders: String) -> PyResult<Bound<'py, PyAny>> {
        let args = campbell::Args { model: self.args(), speeds, modes: n, orders, json: true, plot: None };
        let r = py.detach(|| campbell::report_model(&args, &self.spec, &self.catalogue)).map_err(py_err)?;
        to_py(py, &r)
    }

    /// `spindle frf --in INPUT --out OUTPUT` as a dict.
    #[pyo3(signature = (input, output, fmin, fmax, points, speed_rpm = None))]
    fn frf<'py>(
        &self,
        py: Python<'py>,
        input: OneOrMany,
        output: OneOrMany,
        fmin: f64,
        fmax: f64,
        points: usize,
        speed_rpm: Option<f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let args = frf::Args {
            model: self.args(),
            input: input.into_vec(),
            output: output.into_vec(),
            fmax,
            fmin,
            points,
            speed: speed_rpm,
            json: true,
            csv: false,
            plot: None,
        };
        let r = py.detach(|| frf::report_model(&args, &self.spec, &self.catalogue)).map_err(py_err)?;
        to_py(py, &r)
    }

    /// `spindle unbalance --at AT --me ME --phase PHASE --speeds FROM:TO:COUNT --probe ...`
    /// as a dict: the steady-state response to an unbalance `me` (kg m) at `at`
    /// (`BEAM@X`), `phase` (degrees) its angle at t = 0, at each speed (rpm).
    #[pyo3(signature = (at, me, phase, speeds, probes))]
    fn unbalance<'py>(
        &self,
        py: Python<'py>,
        at: String,
        me: f64,
        phase: f64,
        speeds: String,
        probes: Vec<String>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let args = unbalance::Args {
            model: self.args(),
            at,
            me,
            phase,
            speeds,
            probe: probes,
            json: true,
            csv: None,
            plot: None,
        };
        let r = py.detach(|| unbalance::report_model(&args, &self.spec, &self.catalogue)).map_err(py_err)?;
        to_py(py, &r)
    }

    /// `spindle critical --orders ORDERS [--max-rpm R] --points N --modes M` as a dict:
    /// the undamped critical speeds (rpm) up to `max_rpm` (default: the bearings' lowest
    /// limiting speed) and the undamped Campbell diagram of the search grid.
    #[pyo3(signature = (orders, max_rpm, points, modes))]
    fn critical<'py>(
        &self,
        py: Python<'py>,
        orders: String,
        max_rpm: Option<f64>,
        points: usize,
        modes: usize,
    ) -> PyResult<Bound<'py, PyAny>> {
        let args = critical::Args { model: self.args(), orders, max_rpm, points, modes, json: true, plot: None };
        let r = py.detach(|| critical::report_model(&args, &self.spec, &self.catalogue)).map_err(py_err)?;
        to_py(py, &r)
    }
}

/// A point (`"BEAM@X:DIR"`) or a list of them.
#[derive(FromPyObject)]
pub enum OneOrMany {
    /// One.
    One(String),
    /// Several.
    Many(Vec<String>),
}

impl OneOrMany {
    fn into_vec(self) -> Vec<String> {
        match self {
            OneOrMany::One(s) => vec![s],
            OneOrMany::Many(v) => v,
        }
    }
}

/// `spindle bearing` as a dict: `defects` in the command line's
/// `outer|inner:LENGTH@ANGLE_DEG[:DEPTH]` form.
#[pyfunction]
#[pyo3(signature = (bearing_type, speed_rpm, axial_displacement, axial_force, radial, tilt, defects, cage_angle, shaft_angle, control, catalogue))]
pub fn bearing<'py>(
    py: Python<'py>,
    bearing_type: String,
    speed_rpm: f64,
    axial_displacement: Option<f64>,
    axial_force: Option<f64>,
    radial: Option<(f64, f64)>,
    tilt: Option<(f64, f64)>,
    defects: Vec<String>,
    cage_angle: f64,
    shaft_angle: f64,
    control: String,
    catalogue: Option<PathBuf>,
) -> PyResult<Bound<'py, PyAny>> {
    let mut args = bearing_cli::Args::new(&bearing_type, 0.0);
    args.speed = speed_rpm;
    args.axial_displacement = axial_displacement;
    args.axial_force = axial_force;
    args.radial = radial;
    args.tilt = tilt;
    args.cage_angle = cage_angle;
    args.shaft_angle = shaft_angle;
    args.catalogue = catalogue;
    args.control = match control.as_str() {
        "both" => bearing_jones::RaceControl::Both,
        "outer" => bearing_jones::RaceControl::Outer,
        _ => return Err(crate::SpindleError::new_err(format!("--control `{control}`: expected `both` or `outer`"))),
    };
    for d in &defects {
        let parsed = bearing_cli::parse_defect(d)
            .map_err(|e| crate::SpindleError::new_err(format!("invalid value '{d}' for '--defect <DEFECT>': {e}")))?;
        args.defect.push(parsed);
    }
    let r = py.detach(|| bearing_cli::report(&args)).map_err(py_err)?;
    to_py(py, &r)
}
