//! Nonlinear time response of a spindle: case files, the bearing nonlinearity for the
//! Newmark integrator, and the outputs (CSV, NPY, JSON summary).
//!
//! The equation of motion at constant spin speed `w` is
//! `M x'' + (C_s + C_c + w G) x' + (K_s [- w^2 M_C]) x + T^T f_B(T x + d_0, t) = F_pre + F_u(t)`
//! with `K_s` the structure without bearings, `T` the map to the bearings' relative
//! displacements, `d_0` the rigid preload offsets, `f_B` the Jones bearing forces
//! evaluated with the balls at their cage-kinematics azimuths and the defects at theirs,
//! `F_pre` the preload springs' forces and `F_u` the rotating unbalance.
//!
//! Damping: a model with Rayleigh damping uses it as is. A modal damping ratio `zeta`
//! (a dense matrix in modal form) is replaced in the time simulation by the Rayleigh
//! damping that gives `zeta` exactly at the first two bending modes of the linearised
//! system (`alpha = 2 zeta w1 w2 / (w1 + w2)`, `beta = 2 zeta / (w1 + w2)`), so that the
//! integration matrix stays sparse; the summary reports the two frequencies used.
//!
//! Start: the static preloaded equilibrium at the speed plus the steady-state response
//! of the linearised system to the unbalance, so that no start-up transient pollutes the
//! signal.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, anyhow, bail};
use bearing_jones::{BearingOutput, Defect, OperatingPoint, Race};
use fe_core::{Coupling5, Dof};
use newmark::{Integrator, NewmarkParams, NewtonOptions, Nonlinearity, Selection};
use serde::{Deserialize, Serialize};

use crate::catalogue::Catalogue;
use crate::measurement::{CageTrack, NoiseSpec, SlipSpec};
use crate::model::{ModelSpec, Point};
use crate::system::{BearingLaw, SpindleSystem};

/// Smallest time step accepted (s): 1 ns. Below it `K dt^2 / M` of the lowest flexible
/// modes of a spindle (100 Hz and up) falls to ~1e-13, a thousand round-offs: the
/// integration matrix `M / (beta dt^2) + ... + K` loses the stiffness and is numerically
/// singular.
pub const MIN_DT: f64 = 1e-9;
/// Most time steps of one run: 1e8 (about 8 hours at 0.3 ms per step).
pub const MAX_STEPS: f64 = 1e8;
/// Most values in the output table (rows x columns): 1e8, 800 MB in memory (plus the
/// files, written as streams).
pub const MAX_OUTPUT_VALUES: f64 = 1e8;
/// Steps per period of the highest mode of interest below which a warning is given.
pub const MIN_STEPS_PER_PERIOD: f64 = 10.0;
/// Steps per defect passage below which a warning is given.
pub const MIN_STEPS_PER_DEFECT: f64 = 5.0;

/// An unbalance: a force of constant magnitude turning with the shaft,
/// `F_y = F cos(s w t + phase)`, `F_z = F sin(s w t + phase)` with `s` the spin direction.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UnbalanceSpec {
    /// Point, `beam@x` on a rotating beam.
    pub at: String,
    /// Force amplitude (N); or give `mass` and `eccentricity`.
    #[serde(default)]
    pub force: Option<f64>,
    /// Unbalance mass (kg).
    #[serde(default)]
    pub mass: Option<f64>,
    /// Eccentricity (m): `F = m e w^2`.
    #[serde(default)]
    pub eccentricity: Option<f64>,
    /// Phase at t = 0 (degrees, from +y towards +z).
    #[serde(default)]
    pub phase_deg: f64,
}

/// A raceway defect on a bearing of the model.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DefectSpec {
    /// Bearing name.
    pub bearing: String,
    /// `"outer"` or `"inner"`.
    pub race: String,
    /// Azimuth of the defect's leading edge (degrees from +y towards +z); for the inner
    /// race, at t = 0 (it turns with the shaft).
    #[serde(default)]
    pub position_deg: f64,
    /// Length along the race (m).
    pub length: f64,
    /// Depth (m); default [`DEFAULT_DEFECT_DEPTH`].
    #[serde(default)]
    pub depth: Option<f64>,
}

pub use bearing_jones::DEFAULT_DEFECT_DEPTH;

/// An output point and its directions.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Point, `beam@x`.
    pub at: String,
    /// Directions among x, y, z, ry, rz.
    pub directions: Vec<String>,
}

/// A time-simulation case file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseSpec {
    /// Label.
    #[serde(default)]
    pub name: String,
    /// Model file, relative to the case file.
    pub model: String,
    /// Speed (rpm).
    pub speed_rpm: f64,
    /// Spin direction override (+1 or -1); default the model's.
    #[serde(default)]
    pub spin_direction: Option<f64>,
    /// Simulated duration (s).
    pub duration: f64,
    /// Time step (s).
    #[serde(default = "default_dt")]
    pub dt: f64,
    /// Keep every n-th step.
    #[serde(default = "one")]
    pub decimation: usize,
    /// Unbalances.
    #[serde(default)]
    pub unbalance: Vec<UnbalanceSpec>,
    /// Defects.
    #[serde(default)]
    pub defects: Vec<DefectSpec>,
    /// Output points.
    pub outputs: Vec<OutputSpec>,
    /// Bearings whose radial stiffness k_yy (N/m) history is recorded.
    #[serde(default)]
    pub stiffness_history: Vec<String>,
    /// Record each bearing's per-ball contact loads (inner race, N).
    #[serde(default)]
    pub contact_loads: bool,
    /// Azimuth of ball 0 at t = 0 (degrees).
    #[serde(default)]
    pub cage_phase_deg: f64,
    /// Newmark gamma/beta/alpha: "average" (default) or an HHT alpha in [-1/3, 0].
    #[serde(default)]
    pub hht_alpha: Option<f64>,
    /// Measurement noise added to the recorded signals (default: none).
    #[serde(default)]
    pub noise: Option<NoiseSpec>,
    /// Cage slip of the Jones bearings (default: none, the kinematic cage speed).
    #[serde(default)]
    pub slip: Option<SlipSpec>,
}

fn default_dt() -> f64 {
    1e-5
}
fn one() -> usize {
    1
}

impl CaseSpec {
    /// Reads a case file.
    pub fn load(path: &Path) -> Result<CaseSpec> {
        let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        let c: CaseSpec =
            toml::from_str(&text).map_err(|e| anyhow!("{}: {}", path.display(), e.to_string().trim_end()))?;
        c.validate().map_err(|e| anyhow!("{}: {e}", path.display()))?;
        Ok(c)
    }

    /// Checks values (the model-dependent checks happen when the case is prepared).
    pub fn validate(&self) -> Result<(), String> {
        let pos = |f: &str, v: f64| {
            if v.is_finite() && v > 0.0 { Ok(()) } else { Err(format!("{f} = {v} must be finite and > 0")) }
        };
        if !(self.speed_rpm.is_finite() && self.speed_rpm >= 0.0) {
            return Err(format!("speed_rpm = {} must be finite and >= 0", self.speed_rpm));
        }
        pos("duration", self.duration)?;
        pos("dt", self.dt)?;
        if self.dt < MIN_DT {
            return Err(format!("dt = {:e} s is below {MIN_DT:e} s, too small to be numerically meaningful", self.dt));
        }
        if self.dt > self.duration {
            return Err(format!("dt = {} is longer than duration = {}", self.dt, self.duration));
        }
        if self.decimation == 0 {
            return Err("decimation = 0 must be >= 1".into());
        }
        if let Some(s) = self.spin_direction
            && s != 1.0
            && s != -1.0
        {
            return Err(format!("spin_direction = {s} must be 1 or -1"));
        }
        if let Some(a) = self.hht_alpha
            && !(a.is_finite() && (-1.0 / 3.0..=0.0).contains(&a))
        {
            return Err(format!("hht_alpha = {a} must lie in [-1/3, 0]"));
        }
        for (i, u) in self.unbalance.iter().enumerate() {
            match (u.force, u.mass, u.eccentricity) {
                (Some(f), None, None) => pos(&format!("unbalance[{i}].force"), f)?,
                (None, Some(m), Some(e)) => {
                    pos(&format!("unbalance[{i}].mass"), m)?;
                    pos(&format!("unbalance[{i}].eccentricity"), e)?;
                }
                _ => return Err(format!("unbalance[{i}]: give `force` (N), or `mass` (kg) and `eccentricity` (m)")),
            }
            if !u.phase_deg.is_finite() {
                return Err(format!("unbalance[{i}].phase_deg = {} must be finite", u.phase_deg));
            }
        }
        for (i, d) in self.defects.iter().enumerate() {
            if d.race != "outer" && d.race != "inner" {
                return Err(format!("defects[{i}].race = \"{}\" must be \"outer\" or \"inner\"", d.race));
            }
            pos(&format!("defects[{i}].length"), d.length)?;
            if let Some(h) = d.depth {
                pos(&format!("defects[{i}].depth"), h)?;
            }
            if !d.position_deg.is_finite() {
                return Err(format!("defects[{i}].position_deg = {} must be finite", d.position_deg));
            }
        }
        if let Some(n) = &self.noise {
            n.validate("noise")?;
        }
        if let Some(s) = &self.slip {
            s.validate("slip")?;
        }
        if self.outputs.is_empty() {
            return Err("outputs: at least one output point is needed".into());
        }
        for (i, o) in self.outputs.iter().enumerate() {
            if o.directions.is_empty() {
                return Err(format!("outputs[{i}].directions: empty"));
            }
            for d in &o.directions {
                parse_dir(d).map_err(|e| format!("outputs[{i}].directions: {e}"))?;
            }
        }
        Ok(())
    }
}

fn parse_dir(d: &str) -> Result<Dof, String> {
    Ok(match d {
        "x" => Dof::Ux,
        "y" => Dof::Uy,
        "z" => Dof::Uz,
        "ry" => Dof::RotY,
        "rz" => Dof::RotZ,
        _ => return Err(format!("`{d}` is not one of x, y, z, ry, rz")),
    })
}

/// The bearing forces of a spindle as a Newmark nonlinearity on the 5 relative DOFs of
/// every bearing.
pub struct BearingForces {
    sys: SpindleSystem,
    omega: f64,
    cages: Vec<CageTrack>,
    defects: Vec<Vec<Defect>>,
    outs: Vec<BearingOutput>,
    offsets: Vec<[f64; 5]>,
}

impl BearingForces {
    /// The nonlinearity of `sys` at spin speed `omega` (rad/s).
    pub fn new(sys: SpindleSystem, omega: f64, cage_phase: f64, defects: Vec<Vec<Defect>>) -> Self {
        let nb = sys.bearings.len();
        let cages = Self::cage_tracks(&sys, omega, cage_phase, f64::INFINITY, None, 0);
        let outs = (0..nb).map(|b| sys.bearing_output(b)).collect();
        let offsets = sys
            .bearings
            .iter()
            .map(|b| {
                let mut o = [0.0; 5];
                o[0] = b.direction * b.offset;
                o
            })
            .collect();
        BearingForces { sys, omega, cages, defects, outs, offsets }
    }

    /// The cage of every bearing over a run of `duration` (s), with `slip` (each
    /// bearing's own random track, seeded from the slip's seed and the bearing's index).
    fn cage_tracks(
        sys: &SpindleSystem,
        omega: f64,
        cage_phase: f64,
        duration: f64,
        slip: Option<&SlipSpec>,
        seed: u64,
    ) -> Vec<CageTrack> {
        sys.bearings
            .iter()
            .enumerate()
            .map(|(b, s)| match &s.law {
                BearingLaw::Jones(brg) => CageTrack::new(
                    cage_phase,
                    brg.kinematics().cage_speed(omega, 0.0),
                    brg.n_balls(),
                    duration,
                    slip,
                    seed.wrapping_add(b as u64),
                ),
                BearingLaw::Linear(_) => CageTrack::new(cage_phase, 0.0, 0, duration, None, 0),
            })
            .collect()
    }

    /// Lets the cages slip over a run of `duration` (s) (see [`crate::measurement`]).
    pub fn set_slip(&mut self, slip: &SlipSpec, cage_phase: f64, duration: f64) {
        self.cages = Self::cage_tracks(&self.sys, self.omega, cage_phase, duration, Some(slip), slip.seed);
    }

    /// The last evaluated output of bearing `b`.
    pub fn output(&self, b: usize) -> &BearingOutput {
        &self.outs[b]
    }

    /// The spindle system.
    pub fn system(&self) -> &SpindleSystem {
        &self.sys
    }
}

impl Nonlinearity for BearingForces {
    fn dim(&self) -> usize {
        5 * self.outs.len()
    }

    fn eval(&mut self, t: f64, y: &[f64], f: &mut [f64], jac: &mut [f64]) -> Result<(), newmark::BoxError> {
        let m = self.dim();
        for b in 0..self.outs.len() {
            let mut d = [0.0; 5];
            for k in 0..5 {
                d[k] = y[5 * b + k] + self.offsets[b][k];
            }
            let op = OperatingPoint {
                shaft_speed: self.omega,
                cage_angle: self.cages[b].angle(t),
                shaft_angle: self.omega * t,
            };
            let mut out = std::mem::replace(
                &mut self.outs[b],
                BearingOutput { force: [0.0; 5], stiffness: [[0.0; 5]; 5], balls: Vec::new() },
            );
            let r = self.sys.bearing_eval(b, &d, &op, &self.defects[b], &mut out);
            self.outs[b] = out;
            r.map_err(|e| -> newmark::BoxError { format!("{e:#}").into() })?;
            let o = &self.outs[b];
            for i in 0..5 {
                f[5 * b + i] = o.force[i];
                for j in 0..5 {
                    jac[(5 * b + i) + (5 * b + j) * m] = o.stiffness[i][j];
                }
            }
        }
        Ok(())
    }
}

/// What a run produced, besides the files.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Case label.
    pub case: String,
    /// Model file.
    pub model: String,
    /// Speed (rpm) and spin direction.
    pub speed_rpm: f64,
    /// +1 or -1.
    pub spin_direction: f64,
    /// Time step (s).
    pub dt: f64,
    /// Duration (s).
    pub duration: f64,
    /// Steps taken.
    pub steps: usize,
    /// Output samples.
    pub samples: usize,
    /// Sampling rate of the outputs (Hz).
    pub sample_rate_hz: f64,
    /// Newton iterations in all.
    pub newton_iterations: usize,
    /// Most Newton iterations in one step.
    pub max_newton_iterations: usize,
    /// Largest final condensed residual (m).
    pub max_residual: f64,
    /// Wall time of the time integration (s).
    pub run_time_s: f64,
    /// Simulated seconds per wall second.
    pub real_time_factor: f64,
    /// Free DOFs of the FE model.
    pub n_dof: usize,
    /// The Rayleigh coefficients used (alpha 1/s, beta s), and the two frequencies they
    /// were fitted at (Hz) when the model gives a modal ratio.
    pub rayleigh: (f64, f64),
    /// Fit frequencies (Hz), if any.
    pub rayleigh_fit_hz: Option<(f64, f64)>,
    /// Column names of the signal table.
    pub columns: Vec<String>,
    /// Characteristic frequencies (Hz) of each bearing with defects or stiffness history.
    pub bearing_frequencies_hz: Vec<(String, bearing_kinematics::FaultFrequencies)>,
    /// Static bearing loads (N, N m).
    pub static_bearing_forces: Vec<(String, [f64; 5])>,
    /// Measurement noise added to the recorded signals, if any.
    pub noise: Option<NoiseSpec>,
    /// Cage slip, if any.
    pub slip: Option<SlipSpec>,
    /// Warnings about the inputs (time step against the modes of interest and the
    /// defect passages, output sampling rate); also printed on stderr.
    pub warnings: Vec<String>,
}

/// A computed time response.
pub struct Response {
    /// Column names.
    pub columns: Vec<String>,
    /// Samples, row-major (`rows x columns`).
    pub data: Vec<f64>,
    /// Summary.
    pub summary: Summary,
}

impl Response {
    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.data.len() / self.columns.len()
    }
    /// Column `name` as a vector.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let c = self.columns.iter().position(|n| n == name)?;
        let nc = self.columns.len();
        Some((0..self.rows()).map(|r| self.data[r * nc + c]).collect())
    }
}

/// Options of a run.
#[derive(Default)]
pub struct RunOptions {
    /// Override of the case's duration (s).
    pub duration: Option<f64>,
    /// Override of the case's time step (s).
    pub dt: Option<f64>,
    /// Progress callback: fraction done in [0, 1].
    pub progress: Option<Box<dyn FnMut(f64)>>,
}

/// A prepared time simulation: the system at its static preloaded state, the integrator
/// with its one factorisation, the initial state; [`Simulation::step`] advances it,
/// [`Simulation::run`] runs it to the end and collects the outputs.
pub struct Simulation {
    integ: Integrator,
    state: newmark::State,
    nl: BearingForces,
    f_pre: Vec<f64>,
    unb_dofs: Vec<(usize, usize, f64, f64)>,
    s_dir: f64,
    w_abs: f64,
    fbuf: Vec<f64>,
    probes: Vec<(usize, usize)>,
    hist: Vec<usize>,
    contact_loads: bool,
    m_dim: usize,
    nsteps: usize,
    dec: usize,
    done: usize,
    columns: Vec<String>,
    data: Vec<f64>,
    iters: usize,
    max_it: usize,
    max_res: f64,
    run_time: f64,
    summary: Summary,
    /// The case's defects, named for errors of the ball equilibria.
    defects_hint: String,
}

/// Runs a case to the end: [`Simulation::new`] then [`Simulation::run`].
pub fn run_case(case: &CaseSpec, case_path: &Path, catalogue: &Catalogue, mut opts: RunOptions) -> Result<Response> {
    let progress = opts.progress.take();
    Simulation::new(case, case_path, catalogue, &opts)?.run(progress)
}

impl Simulation {
    /// Prepares a case: `case_path` locates the model file (relative paths are relative
    /// to it).
    pub fn new(case: &CaseSpec, case_path: &Path, catalogue: &Catalogue, opts: &RunOptions) -> Result<Simulation> {
        let model_path = case_path.parent().unwrap_or(Path::new(".")).join(&case.model);
        let mut spec = ModelSpec::load(&model_path)?;
        if let Some(s) = case.spin_direction {
            spec.spin_direction = s;
        }
        let duration = opts.duration.unwrap_or(case.duration);
        let dt = opts.dt.unwrap_or(case.dt);
        // which input each value came from, for the errors
        let (dur_f, dt_f) = (
            if opts.duration.is_some() { "--duration" } else { "duration" },
            if opts.dt.is_some() { "--dt" } else { "dt" },
        );
        if !(duration.is_finite() && duration > 0.0 && dt.is_finite() && dt > 0.0 && dt <= duration) {
            bail!("{dur_f} = {duration} s and {dt_f} = {dt} s must be finite, > 0, with dt <= duration");
        }
        if dt < MIN_DT {
            bail!("{dt_f} = {dt:e} s is below {MIN_DT:e} s, too small to be numerically meaningful");
        }
        // sizes, in f64 before any cast or allocation
        let steps_f = (duration / dt).round();
        if steps_f > MAX_STEPS {
            bail!("{dur_f} = {duration} s / {dt_f} = {dt} s is {steps_f:.3e} steps, above the limit of {MAX_STEPS:e}");
        }
        let nsteps = steps_f as usize;
        if case.decimation == 0 {
            bail!("decimation = 0 must be >= 1");
        }
        if case.decimation > nsteps {
            bail!(
                "decimation = {} is larger than the {nsteps} steps of the run: no output row would be written",
                case.decimation
            );
        }
        // points
        let mut extra: Vec<Point> = Vec::new();
        let mut outs: Vec<(Point, Vec<Dof>, String)> = Vec::new();
        for (i, o) in case.outputs.iter().enumerate() {
            let p = spec.parse_point(&o.at, &format!("outputs[{i}].at")).map_err(|e| anyhow!(e))?;
            let dirs: Vec<Dof> =
                o.directions.iter().map(|d| parse_dir(d).map_err(|e| anyhow!(e))).collect::<Result<_>>()?;
            extra.push(p.clone());
            outs.push((p, dirs, o.at.clone()));
        }
        let mut unb: Vec<(Point, f64, f64)> = Vec::new();
        for (i, u) in case.unbalance.iter().enumerate() {
            let p = spec.parse_point(&u.at, &format!("unbalance[{i}].at")).map_err(|e| anyhow!(e))?;
            if !spec.beams[p.beam].rotating {
                bail!("unbalance[{i}].at = \"{}\" must be on a rotating beam", u.at);
            }
            extra.push(p.clone());
            unb.push((p, 0.0, u.phase_deg.to_radians()));
        }
        let mut sys = SpindleSystem::build(&spec, catalogue, &extra)?;
        sys.check_speed(case.speed_rpm, "speed_rpm")?;
        let omega = sys.omega_from_rpm(case.speed_rpm);
        for (k, u) in case.unbalance.iter().enumerate() {
            unb[k].1 = match u.force {
                Some(f) => f,
                None => u.mass.unwrap_or(0.0) * u.eccentricity.unwrap_or(0.0) * omega * omega,
            };
        }
        // defects per bearing
        let mut defects: Vec<Vec<Defect>> = vec![Vec::new(); sys.bearings.len()];
        for (i, d) in case.defects.iter().enumerate() {
            let b = sys.bearings.iter().position(|s| s.name == d.bearing).ok_or_else(|| {
                anyhow!("defects[{i}].bearing = \"{}\": no bearing of that name in the model", d.bearing)
            })?;
            if !matches!(sys.bearings[b].law, BearingLaw::Jones(_)) {
                bail!("defects[{i}].bearing = \"{}\" is a linear stand-in: defects need a Jones bearing", d.bearing);
            }
            let defect = Defect {
                race: if d.race == "outer" { Race::Outer } else { Race::Inner },
                position: d.position_deg.to_radians(),
                length: d.length,
                depth: d.depth.unwrap_or(DEFAULT_DEFECT_DEPTH),
            };
            if let BearingLaw::Jones(brg) = &sys.bearings[b].law {
                let g = brg.kinematics();
                // a defect as long as the distance between balls (on the pitch circle)
                // would hold two at once
                let spacing = std::f64::consts::PI * g.pitch_diameter / g.n_balls as f64;
                if defect.length >= spacing {
                    bail!(
                        "defects[{i}].length = {} m is not shorter than the ball spacing of `{}` ({spacing:.4e} m)",
                        d.length,
                        d.bearing
                    );
                }
                let radius = 0.5 * g.ball_diameter;
                if defect.depth > radius {
                    bail!(
                        "defects[{i}].depth = {} m is deeper than the ball radius of `{}` ({radius:e} m)",
                        defect.depth,
                        d.bearing
                    );
                }
            }
            defects[b].push(defect);
        }
        let hist: Vec<usize> = case
            .stiffness_history
            .iter()
            .enumerate()
            .map(|(i, n)| {
                sys.bearings
                    .iter()
                    .position(|s| &s.name == n)
                    .ok_or_else(|| anyhow!("stiffness_history[{i}] = \"{n}\": no bearing of that name"))
            })
            .collect::<Result<_>>()?;

        // --- static state and linearised system ------------------------------------------
        let st = sys.solve_static(omega)?;
        let mats = sys.fe.assemble()?;
        let lin_t = mats.at_speed(omega, spec.centrifugal_softening); // with bearing tangents
        let mut warnings = Vec::new();
        {
            // modes of interest: the lowest four distinct flexible modes of the linearised
            // spindle (the lateral pairs that dominate the response)
            let l0 = mats.at_speed(0.0, false);
            let rm = fe_core::analysis::natural_modes(&l0.m, &l0.k, 12.min(sys.n_dof()))?;
            let mut modes: Vec<f64> = Vec::new();
            for f in rm.frequencies_hz.iter().copied().filter(|f| *f > 1.0) {
                if modes.last().is_none_or(|l| (f - l).abs() > 1e-3 * l) && modes.len() < 4 {
                    modes.push(f);
                }
            }
            if let Some(&f) = modes.last() {
                let per_period = 1.0 / (f * dt);
                if per_period < MIN_STEPS_PER_PERIOD {
                    warnings.push(format!(
                        "{dt_f} = {dt:e} s gives {per_period:.1} steps per period of the {f:.0} Hz mode: at least {MIN_STEPS_PER_PERIOD} are needed to resolve it (dt <= {:.1e} s)",
                        1.0 / (MIN_STEPS_PER_PERIOD * f)
                    ));
                }
                let fs_out = 1.0 / (dt * case.decimation as f64);
                if fs_out < 2.0 * f {
                    warnings.push(format!(
                        "output sampling rate {fs_out:.0} Hz (dt x decimation) is below twice the {f:.0} Hz mode: the signals alias"
                    ));
                }
            }
            for (i, d) in case.defects.iter().enumerate() {
                let Some(b) = sys.bearings.iter().position(|s| s.name == d.bearing) else { continue };
                if let BearingLaw::Jones(brg) = &sys.bearings[b].law {
                    let race = if d.race == "outer" { Race::Outer } else { Race::Inner };
                    let wc = brg.kinematics().cage_speed(omega.abs(), 0.0);
                    // surface speed of the contact over the race
                    let v = match race {
                        Race::Outer => wc.abs(),
                        Race::Inner => (omega.abs() - wc).abs(),
                    } * brg.race_radius(race);
                    if v > 0.0 {
                        let passage = d.length / v;
                        if passage < MIN_STEPS_PER_DEFECT * dt {
                            warnings.push(format!(
                                "defects[{i}]: a ball crosses the {} m defect in {passage:.2e} s, {:.1} steps of {dt_f} = {dt:e} s: at least {MIN_STEPS_PER_DEFECT} are needed to resolve the impact",
                                d.length,
                                passage / dt
                            ));
                        }
                    }
                }
            }
        }
        // Rayleigh damping
        let (alpha, beta, fit) = match sys.damping_model() {
            fe_core::analysis::Damping::Rayleigh { alpha, beta } => (alpha, beta, None),
            fe_core::analysis::Damping::Modal { ratio } => {
                let rm = sys.natural_modes(omega, 12)?;
                // the first two distinct flexible modes (the lateral ones come in y/z pairs)
                let mut bend: Vec<f64> = Vec::new();
                for f in rm.frequencies_hz.iter().copied().filter(|f| *f > 1.0) {
                    if bend.last().is_none_or(|l| (f - l).abs() > 1e-3 * l) {
                        bend.push(f);
                    }
                }
                if bend.len() < 2 {
                    bail!("cannot fit Rayleigh damping: fewer than two flexible modes");
                }
                let (w1, w2) = (2.0 * std::f64::consts::PI * bend[0], 2.0 * std::f64::consts::PI * bend[1]);
                (2.0 * ratio * w1 * w2 / (w1 + w2), 2.0 * ratio / (w1 + w2), Some((bend[0], bend[1])))
            }
            _ => (0.0, 0.0, None),
        };
        // structure without bearings (they act through the nonlinearity)
        for b in 0..sys.bearings.len() {
            let id = sys.bearings[b].coupling;
            sys.fe.set_coupling(id, Coupling5::diagonal([0.0; 5], [0.0; 5]))?;
        }
        let mats_s = sys.fe.assemble()?;
        let lin_s = mats_s.at_speed(omega, spec.centrifugal_softening);
        let n = sys.n_dof();
        let c = add_sparse(&[(1.0, &lin_s.c), (alpha, &lin_s.m), (beta, &lin_t.k)], n)?;
        // selection: 5 rows per bearing, inner minus outer
        let mut rows = Vec::new();
        for s in &sys.bearings {
            for dof in Dof::ALL {
                let mut r = Vec::new();
                if let Some(i) = sys.fe.dof_index(s.shaft_node, dof) {
                    r.push((i, 1.0));
                }
                if let Some(i) = s.outer_node.and_then(|o| sys.fe.dof_index(o, dof)) {
                    r.push((i, -1.0));
                }
                rows.push(r);
            }
        }
        let sel = Selection::new(n, rows)?;
        let params = match case.hht_alpha {
            Some(a) if a != 0.0 => NewmarkParams::hht(a),
            _ => NewmarkParams::average_acceleration(),
        };
        let integ = Integrator::new(&lin_s.m, &c, &lin_s.k, sel, dt, params, NewtonOptions::default())?;

        // --- forces ------------------------------------------------------------------------
        let f_pre = sys.static_load();
        let s_dir = spec.spin_direction;
        let w_abs = omega.abs();
        let unb_dofs: Vec<(usize, usize, f64, f64)> = unb
            .iter()
            .map(|(p, f, ph)| Ok((sys.dof(p, Dof::Uy)?, sys.dof(p, Dof::Uz)?, *f, *ph)))
            .collect::<Result<_>>()?;
        // --- initial state: static + steady-state unbalance response of the linearised system
        let mut x0 = st.x.clone();
        let mut v0 = vec![0.0; n];
        if !unb_dofs.is_empty() && w_abs > 0.0 {
            let c_t = add_sparse(&[(1.0, &lin_t.c), (alpha, &lin_t.m), (beta, &lin_t.k)], n)?;
            let mut pr = vec![0.0; n];
            let mut pi = vec![0.0; n];
            for &(iy, iz, f, ph) in &unb_dofs {
                // F_y = Re(P_y e^{i w t}), P_y = F e^{i s ph}; F_z: P_z = -i s F e^{i s ph}
                let (c0, s0) = ((s_dir * ph).cos(), (s_dir * ph).sin());
                pr[iy] += f * c0;
                pi[iy] += f * s0;
                pr[iz] += s_dir * f * s0;
                pi[iz] += -s_dir * f * c0;
            }
            let (xr, xi) = harmonic_solve(&lin_t.k, &c_t, &lin_t.m, w_abs, &pr, &pi)?;
            for i in 0..n {
                x0[i] += xr[i];
                v0[i] = -w_abs * xi[i];
            }
        }
        let cage_phase = case.cage_phase_deg.to_radians();
        let bearing_names: Vec<String> = sys.bearings.iter().map(|b| b.name.clone()).collect();
        let mut freqs = Vec::new();
        for (b, s) in sys.bearings.iter().enumerate() {
            if let BearingLaw::Jones(brg) = &s.law
                && (!defects[b].is_empty() || hist.contains(&b))
            {
                freqs.push((s.name.clone(), brg.kinematics().frequencies(w_abs / (2.0 * std::f64::consts::PI))));
            }
        }
        let static_forces: Vec<(String, [f64; 5])> =
            bearing_names.iter().cloned().zip(st.forces.iter().copied()).collect();
        let n_balls: Vec<usize> = (0..sys.bearings.len()).map(|b| sys.bearing_output(b).balls.len()).collect();
        let n_dof = sys.n_dof();

        // columns
        let mut columns = vec!["t".to_string()];
        let mut probes: Vec<(usize, usize)> = Vec::new(); // (dof, quantity 0 x / 1 v / 2 a)
        for (p, dirs, label) in &outs {
            for (d, name) in dirs
                .iter()
                .zip(case.outputs.iter().find(|o| &o.at == label).map(|o| o.directions.clone()).unwrap_or_default())
            {
                let i = sys.dof(p, *d)?;
                for (q, qn) in ["disp", "vel", "acc"].iter().enumerate() {
                    columns.push(format!("{label}:{name}:{qn}"));
                    probes.push((i, q));
                }
            }
        }
        for &b in &hist {
            columns.push(format!("{}:kyy", bearing_names[b]));
        }
        if case.contact_loads {
            for (b, name) in bearing_names.iter().enumerate() {
                for k in 0..n_balls[b] {
                    columns.push(format!("{name}:ball{k}:q_inner"));
                }
            }
        }
        let dec = case.decimation;
        let m_dim = 5 * sys.bearings.len();
        let rows = nsteps / dec;
        let values = rows as f64 * columns.len() as f64;
        if values > MAX_OUTPUT_VALUES {
            bail!(
                "the output table would have {rows} rows x {} columns = {values:.3e} values, above the limit of {MAX_OUTPUT_VALUES:e}: raise decimation or shorten the duration",
                columns.len()
            );
        }

        let mut nl = BearingForces::new(sys, omega, cage_phase, defects);
        if let Some(slip) = &case.slip {
            nl.set_slip(slip, cage_phase, duration);
        }
        let mut f0 = vec![0.0; n];
        fill_force(&f_pre, &unb_dofs, s_dir, w_abs, 0.0, &mut f0);
        let state = integ.initial_state(&x0, &v0, 0.0, &f0, &mut nl)?;
        Ok(Simulation {
            integ,
            state,
            nl,
            f_pre,
            unb_dofs,
            s_dir,
            w_abs,
            fbuf: vec![0.0; n],
            probes,
            hist,
            contact_loads: case.contact_loads,
            m_dim,
            nsteps,
            dec,
            done: 0,
            data: Vec::with_capacity((nsteps / dec + 1) * columns.len()),
            columns: columns.clone(),
            defects_hint: case
                .defects
                .iter()
                .enumerate()
                .map(|(i, d)| format!("defects[{i}] ({} m on {})", d.length, d.bearing))
                .collect::<Vec<_>>()
                .join(", "),
            iters: 0,
            max_it: 0,
            max_res: 0.0,
            run_time: 0.0,
            summary: Summary {
                case: case.name.clone(),
                model: model_path.display().to_string(),
                speed_rpm: case.speed_rpm,
                spin_direction: s_dir,
                dt,
                duration: nsteps as f64 * dt,
                steps: 0,
                samples: 0,
                sample_rate_hz: 1.0 / (dt * dec as f64),
                newton_iterations: 0,
                max_newton_iterations: 0,
                max_residual: 0.0,
                run_time_s: 0.0,
                real_time_factor: 0.0,
                n_dof,
                rayleigh: (alpha, beta),
                rayleigh_fit_hz: fit,
                columns,
                bearing_frequencies_hz: freqs,
                static_bearing_forces: static_forces,
                noise: case.noise.clone(),
                slip: case.slip.clone(),
                warnings,
            },
        })
    }

    /// `F(t)`: preload springs plus the rotating unbalances.
    fn fill_force(&self, t: f64, out: &mut [f64]) {
        fill_force(&self.f_pre, &self.unb_dofs, self.s_dir, self.w_abs, t, out);
    }

    /// Warnings about the inputs (also in the summary).
    pub fn warnings(&self) -> &[String] {
        &self.summary.warnings
    }

    /// Steps still to run.
    pub fn remaining(&self) -> usize {
        self.nsteps - self.done
    }

    /// The current state.
    pub fn state(&self) -> &newmark::State {
        &self.state
    }

    /// Advances one step (recording every `decimation`-th); allocation-free apart from
    /// the growth of the output table.
    pub fn step(&mut self) -> Result<newmark::StepInfo> {
        let t1 = (self.done + 1) as f64 * self.integ.dt();
        let mut fbuf = std::mem::take(&mut self.fbuf);
        self.fill_force(t1, &mut fbuf);
        let info = self.integ.step(&mut self.state, &fbuf, &mut self.nl);
        self.fbuf = fbuf;
        let info = info.map_err(|e| {
            let e = anyhow::Error::from(e);
            if self.defects_hint.is_empty() {
                e
            } else {
                e.context(format!("time step failed with {}: shorten or flatten them, or lower dt", self.defects_hint))
            }
        })?;
        self.done += 1;
        self.iters += info.iterations;
        self.max_it = self.max_it.max(info.iterations);
        self.max_res = self.max_res.max(info.residual);
        if self.done.is_multiple_of(self.dec) {
            self.record();
        }
        Ok(info)
    }

    fn record(&mut self) {
        let st = &self.state;
        self.data.push(st.t);
        for &(i, q) in &self.probes {
            self.data.push(match q {
                0 => st.x[i],
                1 => st.v[i],
                _ => st.a[i],
            });
        }
        for &b in &self.hist {
            let k = 5 * b + 1;
            self.data.push(st.jac[k + k * self.m_dim]);
        }
        if self.contact_loads {
            for b in 0..self.nl.outs.len() {
                for ball in &self.nl.outs[b].balls {
                    self.data.push(ball.q_inner);
                }
            }
        }
    }

    /// Runs the remaining steps and returns the outputs; `progress(fraction)` is called
    /// about 200 times.
    pub fn run(mut self, mut progress: Option<Box<dyn FnMut(f64)>>) -> Result<Response> {
        let chunk = (self.nsteps / 200).max(1);
        let t0 = Instant::now();
        while self.done < self.nsteps {
            self.step()?;
            if self.done.is_multiple_of(chunk)
                && let Some(p) = progress.as_mut()
            {
                p(self.done as f64 / self.nsteps as f64);
            }
        }
        self.run_time += t0.elapsed().as_secs_f64();
        if let Some(noise) = self.summary.noise.clone() {
            // t, then (disp, vel, acc) per probe, then the bearing columns
            let mut kinds = vec![0u8];
            kinds.extend(self.probes.iter().map(|&(_, q)| if q == 2 { 2 } else { 1 }));
            kinds.resize(self.columns.len(), 0);
            noise.apply(&mut self.data, &kinds, self.summary.sample_rate_hz);
        }
        let mut summary = self.summary;
        summary.steps = self.done;
        summary.samples = self.data.len() / self.columns.len();
        summary.newton_iterations = self.iters;
        summary.max_newton_iterations = self.max_it;
        summary.max_residual = self.max_res;
        summary.run_time_s = self.run_time;
        summary.real_time_factor = self.done as f64 * summary.dt / self.run_time.max(1e-12);
        Ok(Response { columns: self.columns, data: self.data, summary })
    }
}

/// `F(t)` = preload forces `f_pre` plus unbalances `(uy dof, uz dof, force N, phase rad)`
/// turning as `s w t + phase`.
fn fill_force(f_pre: &[f64], unb: &[(usize, usize, f64, f64)], s_dir: f64, w_abs: f64, t: f64, out: &mut [f64]) {
    out.copy_from_slice(f_pre);
    for &(iy, iz, f, ph) in unb {
        let a = s_dir * w_abs * t + ph;
        out[iy] += f * a.cos();
        out[iz] += f * a.sin();
    }
}

fn add_sparse(
    terms: &[(f64, &faer::sparse::SparseColMat<usize, f64>)],
    n: usize,
) -> Result<faer::sparse::SparseColMat<usize, f64>> {
    let mut trip = Vec::new();
    for (s, a) in terms {
        if *s == 0.0 {
            continue;
        }
        let cp = a.col_ptr();
        let ri = a.row_idx();
        let v = a.val();
        for j in 0..a.ncols() {
            for k in cp[j]..cp[j + 1] {
                trip.push(faer::sparse::Triplet::new(ri[k], j, s * v[k]));
            }
        }
    }
    faer::sparse::SparseColMat::try_new_from_triplets(n, n, &trip).map_err(|e| anyhow!("sparse assembly: {e:?}"))
}

/// Solves `(K - w^2 M + i w C) (xr + i xi) = pr + i pi` as a real 2n system.
fn harmonic_solve(
    k: &faer::sparse::SparseColMat<usize, f64>,
    c: &faer::sparse::SparseColMat<usize, f64>,
    m: &faer::sparse::SparseColMat<usize, f64>,
    w: f64,
    pr: &[f64],
    pi: &[f64],
) -> Result<(Vec<f64>, Vec<f64>)> {
    use faer::sparse::Triplet;
    let n = pr.len();
    let mut trip = Vec::new();
    let mut push = |a: &faer::sparse::SparseColMat<usize, f64>, s: f64, ro: usize, co: usize| {
        let cp = a.col_ptr();
        let ri = a.row_idx();
        let v = a.val();
        for j in 0..a.ncols() {
            for q in cp[j]..cp[j + 1] {
                trip.push(Triplet::new(ri[q] + ro, j + co, s * v[q]));
            }
        }
    };
    // [[K - w^2 M, -w C], [w C, K - w^2 M]]
    push(k, 1.0, 0, 0);
    push(m, -w * w, 0, 0);
    push(k, 1.0, n, n);
    push(m, -w * w, n, n);
    push(c, -w, 0, n);
    push(c, w, n, 0);
    let a = faer::sparse::SparseColMat::<usize, f64>::try_new_from_triplets(2 * n, 2 * n, &trip)
        .map_err(|e| anyhow!("harmonic system: {e:?}"))?;
    let lu = a.sp_lu().map_err(|e| anyhow!("harmonic system not factorisable: {e:?}"))?;
    let mut rhs = faer::Mat::<f64>::zeros(2 * n, 1);
    for i in 0..n {
        rhs[(i, 0)] = pr[i];
        rhs[(n + i, 0)] = pi[i];
    }
    use faer::linalg::solvers::SolveCore;
    lu.solve_in_place_with_conj(faer::Conj::No, rhs.as_mut());
    let xr: Vec<f64> = (0..n).map(|i| rhs[(i, 0)]).collect();
    let xi: Vec<f64> = (0..n).map(|i| rhs[(n + i, 0)]).collect();
    if xr.iter().chain(&xi).any(|v| !v.is_finite()) {
        bail!("the steady-state unbalance response is not finite");
    }
    Ok((xr, xi))
}

/// The files of an output set, in the order they are written.
pub const OUTPUT_FILES: [&str; 3] = ["signals.csv", "signals.npy", "summary.json"];

/// What a [`write_outputs_with`] hook asks for at an interruption point.
#[doc(hidden)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WriteHook {
    /// Go on.
    Continue,
    /// Fail here as a full disk would: the error path runs (temporary removed).
    Fail,
    /// Stop here as a killed process would: return at once, nothing cleaned up.
    Kill,
}

/// Writes the response into `dir` as one set of files: `signals.csv`, `signals.npy`
/// (float64, rows x columns, C order) and `summary.json`.
///
/// Protocol, with `NAME` the last component of `dir` and `PID` this process's id:
/// 1. recovery: if `dir` is missing but a sibling `.NAME.old-*` exists (a run stopped
///    between the two renames of step 4), it is renamed back to `dir`; then the
///    siblings `.NAME.tmp-*` and `.NAME.old-*` of processes that no longer run are
///    removed;
/// 2. `dir`, if it exists, must hold nothing but a previous set (the files above):
///    anything else is refused, since the directory is replaced as a whole;
/// 3. the new set is written into the sibling directory `.NAME.tmp-PID`, each file
///    flushed and synced;
/// 4. `dir` (if it exists) is renamed to `.NAME.old-PID`, `.NAME.tmp-PID` is renamed
///    to `dir`, and `.NAME.old-PID` is removed.
///
/// Guarantee: renames within one directory are atomic, so after an interruption at
/// any point (signal, SIGKILL, full disk, error) `dir` holds either the complete
/// previous set or the complete new set; the one exception is the instant between the
/// two renames of step 4, when `dir` is absent and the complete previous set sits in
/// `.NAME.old-PID`, which the next run puts back (step 1). On an error the temporary
/// directory is removed and `dir` is left as it was.
pub fn write_outputs(resp: &Response, dir: &Path) -> Result<Vec<PathBuf>> {
    write_outputs_with(resp, dir, &mut || WriteHook::Continue)
}

/// [`write_outputs`] with `hook` called at every interruption point (each CSV row, the
/// NPY header and data, each file's sync, each rename), for tests of the protocol.
#[doc(hidden)]
pub fn write_outputs_with(resp: &Response, dir: &Path, hook: &mut dyn FnMut() -> WriteHook) -> Result<Vec<PathBuf>> {
    let name = dir
        .file_name()
        .and_then(|n| n.to_str())
        .filter(|n| !n.is_empty())
        .ok_or_else(|| {
            anyhow!("--out {}: give the output directory by name (it is replaced as a whole)", dir.display())
        })?
        .to_string();
    let parent = match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    std::fs::create_dir_all(&parent).with_context(|| format!("creating {}", parent.display()))?;
    recover_outputs(&parent, &name, dir)?;
    if dir.exists() {
        if !dir.is_dir() {
            bail!("--out {}: exists and is not a directory", dir.display());
        }
        let foreign: Vec<String> = std::fs::read_dir(dir)
            .with_context(|| format!("reading {}", dir.display()))?
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| !OUTPUT_FILES.contains(&n.as_str()) && !n.ends_with(".partial"))
            .collect();
        if !foreign.is_empty() {
            bail!(
                "--out {}: holds other files ({}{}); simulate replaces the directory as a whole: give a new or a previous output directory",
                dir.display(),
                foreign.iter().take(3).cloned().collect::<Vec<_>>().join(", "),
                if foreign.len() > 3 { ", ..." } else { "" }
            );
        }
    }
    let pid = std::process::id();
    let tmp = parent.join(format!(".{name}.tmp-{pid}"));
    let old = parent.join(format!(".{name}.old-{pid}"));
    let _ = std::fs::remove_dir_all(&tmp);
    let killed = || anyhow!("interrupted (test hook)");
    let result = (|| -> Result<bool> {
        std::fs::create_dir(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
        if !write_set(resp, &tmp, hook)? {
            return Ok(false);
        }
        let had_old = dir.exists();
        if had_old {
            match hook() {
                WriteHook::Continue => {}
                WriteHook::Fail => bail!("renaming {} (test hook)", dir.display()),
                WriteHook::Kill => return Ok(false),
            }
            std::fs::rename(dir, &old).with_context(|| format!("renaming {} to {}", dir.display(), old.display()))?;
        }
        match hook() {
            WriteHook::Continue => {}
            WriteHook::Fail => {
                if had_old {
                    std::fs::rename(&old, dir).ok();
                }
                bail!("renaming {} (test hook)", tmp.display())
            }
            WriteHook::Kill => return Ok(false),
        }
        if let Err(e) = std::fs::rename(&tmp, dir) {
            if had_old {
                std::fs::rename(&old, dir).ok();
            }
            return Err(e).with_context(|| format!("renaming {} to {}", tmp.display(), dir.display()));
        }
        if had_old {
            match hook() {
                WriteHook::Kill => return Ok(false),
                _ => {
                    let _ = std::fs::remove_dir_all(&old);
                }
            }
        }
        Ok(true)
    })();
    match result {
        Ok(true) => Ok(OUTPUT_FILES.iter().map(|f| dir.join(f)).collect()),
        Ok(false) => Err(killed()),
        Err(e) => {
            let _ = std::fs::remove_dir_all(&tmp);
            Err(e)
        }
    }
}

/// Step 1 of the [`write_outputs`] protocol: puts back a previous set left in
/// `.NAME.old-*` when `dir` is missing, and removes the temporaries of processes that
/// no longer run.
pub fn recover_outputs(parent: &Path, name: &str, dir: &Path) -> Result<()> {
    let Ok(entries) = std::fs::read_dir(parent) else { return Ok(()) };
    let (tmp_prefix, old_prefix) = (format!(".{name}.tmp-"), format!(".{name}.old-"));
    let me = std::process::id();
    let alive = |pid: &str| -> bool {
        match pid.parse::<u32>() {
            Ok(p) if p == me => false,
            // a process of that id still runs (Linux); elsewhere assume it does
            Ok(p) => !Path::new("/proc").is_dir() || Path::new("/proc").join(p.to_string()).exists(),
            Err(_) => true,
        }
    };
    let mut leftovers: Vec<(PathBuf, bool, String)> = Vec::new();
    for e in entries.filter_map(|e| e.ok()) {
        let f = e.file_name().to_string_lossy().into_owned();
        if let Some(pid) = f.strip_prefix(&tmp_prefix) {
            leftovers.push((e.path(), false, pid.to_string()));
        } else if let Some(pid) = f.strip_prefix(&old_prefix) {
            leftovers.push((e.path(), true, pid.to_string()));
        }
    }
    for (path, is_old, pid) in &leftovers {
        if *is_old && !dir.exists() && !alive(pid) {
            std::fs::rename(path, dir)
                .with_context(|| format!("restoring the previous outputs {} to {}", path.display(), dir.display()))?;
        }
    }
    for (path, _, pid) in &leftovers {
        if path.exists() && !alive(pid) {
            std::fs::remove_dir_all(path).with_context(|| format!("removing the leftover {}", path.display()))?;
        }
    }
    Ok(())
}

/// Writes the three files into `dir`; `Ok(false)` when the hook asked to stop as if
/// killed.
fn write_set(resp: &Response, dir: &Path, hook: &mut dyn FnMut() -> WriteHook) -> Result<bool> {
    macro_rules! point {
        ($what:expr) => {
            match hook() {
                WriteHook::Continue => {}
                WriteHook::Fail => bail!("writing {}: no space left on device (test hook)", $what),
                WriteHook::Kill => return Ok(false),
            }
        };
    }
    let nc = resp.columns.len();
    let rows = resp.rows();
    // signals.csv
    let path = dir.join(OUTPUT_FILES[0]);
    let ctx = || format!("writing {}", path.display());
    let mut w = std::io::BufWriter::new(std::fs::File::create(&path).with_context(ctx)?);
    writeln!(w, "{}", resp.columns.join(",")).with_context(ctx)?;
    for r in 0..rows {
        point!(path.display());
        let row = &resp.data[r * nc..(r + 1) * nc];
        for (c, v) in row.iter().enumerate() {
            if c > 0 {
                w.write_all(b",").with_context(ctx)?;
            }
            write!(w, "{v:e}").with_context(ctx)?;
        }
        w.write_all(b"\n").with_context(ctx)?;
    }
    point!(path.display());
    w.into_inner().map_err(|e| e.into_error()).with_context(ctx)?.sync_all().with_context(ctx)?;
    // signals.npy
    let path = dir.join(OUTPUT_FILES[1]);
    let ctx = || format!("writing {}", path.display());
    let mut w = std::io::BufWriter::new(std::fs::File::create(&path).with_context(ctx)?);
    point!(path.display());
    w.write_all(&npy_bytes(&[], rows, nc)).with_context(ctx)?;
    for chunk in resp.data[..rows * nc].chunks(1 << 16) {
        point!(path.display());
        for v in chunk {
            w.write_all(&v.to_le_bytes()).with_context(ctx)?;
        }
    }
    point!(path.display());
    w.into_inner().map_err(|e| e.into_error()).with_context(ctx)?.sync_all().with_context(ctx)?;
    // summary.json
    let path = dir.join(OUTPUT_FILES[2]);
    let ctx = || format!("writing {}", path.display());
    let json = serde_json::to_string_pretty(&resp.summary)?;
    point!(path.display());
    let mut f = std::fs::File::create(&path).with_context(ctx)?;
    f.write_all(json.as_bytes()).with_context(ctx)?;
    point!(path.display());
    f.sync_all().with_context(ctx)?;
    Ok(true)
}

/// NPY v1.0 bytes of a row-major float64 matrix.
pub fn npy_bytes(data: &[f64], rows: usize, cols: usize) -> Vec<u8> {
    let mut header = format!("{{'descr': '<f8', 'fortran_order': False, 'shape': ({rows}, {cols}), }}");
    // magic (6) + version (2) + header length (2) + header, padded to a multiple of 64
    let total = 10 + header.len() + 1;
    let pad = (64 - total % 64) % 64;
    header.push_str(&" ".repeat(pad));
    header.push('\n');
    let mut out = Vec::with_capacity(10 + header.len() + 8 * data.len());
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    for v in data {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out
}
