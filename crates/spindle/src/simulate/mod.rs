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
//!
//! Integration: by default on a Craig-Bampton reduced model of the linear structure
//! whose boundary is the bearing, load and output DOFs ([`reduced`]), integrated by its
//! diagonalised Newmark recurrence (or the dense step map); with [`RunOptions::full`] on
//! the full FE model by the sparse integrator. Both solve the bearing forces by the same exact condensed Newton; the static
//! state and the start state are computed on the full model in both cases.

use std::path::Path;
use std::time::Instant;

use std::cell::OnceCell;

use newmark::{DenseIntegrator, Integrator, ModalIntegrator, ModalState, Output, OutputMap, State};

use crate::catalogue::Catalogue;
use crate::error::{Context, Error, Result};
use crate::system::{BearingLaw, SpindleSystem};

mod case;
mod checkpoint;
mod forces;
mod output;
mod prepare;
pub mod reduced;
pub mod shared;

pub use case::{CaseSpec, DEFAULT_DEFECT_DEPTH, DefectSpec, OutputSpec, UnbalanceSpec};
pub use checkpoint::{CHECKPOINT_VERSION, Checkpointing, DEFAULT_CHECKPOINT_EVERY_S, Hook, Resume};
pub use forces::BearingForces;
pub use output::{
    OUTPUT_FILES, Response, Summary, WriteHook, npy_bytes, recover_outputs, write_outputs, write_outputs_with,
};
pub(crate) use output::{recover_all_outputs, sync_dir, sync_outputs, write_outputs_unsynced};
use prepare::Quantity;
pub use reduced::{ReducedBasis, ReductionCache};
pub use shared::{Prepared, SharedKey};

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

/// Options of a run.
#[derive(Default)]
pub struct RunOptions {
    /// Override of the case's duration (s).
    pub duration: Option<f64>,
    /// Override of the case's time step (s).
    pub dt: Option<f64>,
    /// Progress callback: fraction done in [0, 1].
    pub progress: Option<Box<dyn FnMut(f64)>>,
    /// Integrate the full FE model (sparse) instead of the reduced-order model (the
    /// default, see [`reduced`]).
    pub full: bool,
    /// Number of fixed-interface modes of the reduced model, instead of the cutoff rule
    /// ([`reduced::cutoff_hz`]); for convergence studies. Ignored with `full`.
    pub reduced_modes: Option<usize>,
    /// How the reduced model is stepped ([`ReducedStep`]; by default the diagonalised
    /// recurrence when the run is long enough for it to pay). Ignored with `full`.
    pub reduced_step: ReducedStep,
}

/// How the reduced model's linear step is taken: the two are the same step in exact
/// arithmetic ([`reduced`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum ReducedStep {
    /// The modal recurrence if the run has at least [`reduced::MODAL_MIN_STEPS_PER_COORDINATE`]
    /// steps per reduced coordinate (its eigen-decomposition, `O((2r)^3)`, then costs
    /// less than the dense step map's `O(r^2)` per step saves), else the step map.
    #[default]
    Auto,
    /// The diagonalised recurrence ([`newmark::ModalIntegrator`]), whatever the length.
    Modal,
    /// The dense step map ([`newmark::DenseIntegrator`]).
    StepMap,
}

/// The integrator of a run and its state.
enum Engine {
    /// The full model, sparse.
    Full(Box<Integrator>, State),
    /// The reduced-order model, dense step map.
    Reduced(Box<DenseIntegrator>, State),
    /// The reduced-order model, diagonalised.
    Modal(Box<ModalRun>),
}

/// The modal integrator with its state, the rows of the recorded coordinates, and the
/// physical state of the reduced coordinates, computed when asked for.
struct ModalRun {
    integ: ModalIntegrator,
    state: ModalState,
    outputs: OutputMap,
    values: Vec<f64>,
    physical: OnceCell<State>,
}

impl Engine {
    fn dt(&self) -> f64 {
        match self {
            Engine::Full(i, _) => i.dt(),
            Engine::Reduced(i, _) => i.dt(),
            Engine::Modal(r) => r.integ.dt(),
        }
    }

    /// The nonlinear DOFs' Jacobian of the current state.
    fn jac(&self) -> &[f64] {
        match self {
            Engine::Full(_, s) | Engine::Reduced(_, s) => &s.jac,
            Engine::Modal(r) => &r.state.jac,
        }
    }

    /// The time of the current state (s).
    fn t(&self) -> f64 {
        match self {
            Engine::Full(_, s) | Engine::Reduced(_, s) => s.t,
            Engine::Modal(r) => r.state.t,
        }
    }
}

/// An integrator before its initial state (which needs the bearing nonlinearity).
enum Pending {
    Full(Box<Integrator>),
    Reduced(reduced::ReducedIntegrator),
}

impl Pending {
    /// The engine started at `(x0, v0, load amplitudes or force u0)`; `taps` are the
    /// recorded coordinates (read through an output map by the modal integrator).
    fn start(
        self,
        (x0, v0, u0): (&[f64], &[f64], &[f64]),
        taps: &[(usize, Quantity)],
        nl: &mut BearingForces,
        output_map: &dyn Fn(&newmark::ModalIntegrator, &[Output]) -> Result<newmark::OutputMap>,
    ) -> Result<Engine> {
        Ok(match self {
            Pending::Full(i) => {
                let st = i.initial_state(x0, v0, 0.0, u0, nl)?;
                Engine::Full(i, st)
            }
            Pending::Reduced(reduced::ReducedIntegrator::Dense(i)) => {
                let st = i.initial_state(x0, v0, 0.0, u0, nl)?;
                Engine::Reduced(i, st)
            }
            Pending::Reduced(reduced::ReducedIntegrator::Modal(integ)) => {
                let state = integ.initial_state(x0, v0, 0.0, u0, nl)?;
                let outs: Vec<Output> = (taps.iter())
                    .map(|&(i, q)| match q {
                        Quantity::Displacement => Output::Displacement(i),
                        Quantity::Velocity => Output::Velocity(i),
                        Quantity::Acceleration => Output::Acceleration(i),
                    })
                    .collect();
                let outputs = output_map(&integ, &outs)?;
                let values = vec![0.0; outs.len()];
                Engine::Modal(Box::new(ModalRun { integ: *integ, state, outputs, values, physical: OnceCell::new() }))
            }
        })
    }
}

/// An unbalance force on the model: `F_y = F cos(s w t + phase)` on DOF `dof_y`,
/// `F_z = F sin(s w t + phase)` on `dof_z`, `s` the spin direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnbalanceLoad {
    /// Global index of the uy DOF.
    pub dof_y: usize,
    /// Global index of the uz DOF.
    pub dof_z: usize,
    /// Force amplitude (N).
    pub force: f64,
    /// Phase at t = 0 (rad, from +y towards +z).
    pub phase: f64,
}

/// A prepared time simulation: the system at its static preloaded state, the integrator
/// with its one factorisation, the initial state; [`Simulation::step`] advances it,
/// [`Simulation::run`] runs it to the end and collects the outputs.
pub struct Simulation {
    engine: Engine,
    nl: BearingForces,
    f_pre: Vec<f64>,
    unbalance: Vec<UnbalanceLoad>,
    s_dir: f64,
    w_abs: f64,
    fbuf: Vec<f64>,
    taps: Vec<(usize, Quantity)>,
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
    ///
    /// Phases ([`prepare`]): the shared part ([`Prepared::new`]: the time grid, the
    /// case's points on the model, the system, the static state, the low modes, the
    /// damping fit, the linear structure, the reduced model and its integrator), then
    /// the per-case part ([`Simulation::from_prepared`]: the defects, the warnings, the
    /// start state, the output columns, the integrator's initial state). Of two faults
    /// of a case, one in the shared part is reported first.
    pub fn new(case: &CaseSpec, case_path: &Path, catalogue: &Catalogue, opts: &RunOptions) -> Result<Simulation> {
        let prepared = Prepared::new(case, case_path, catalogue, opts)?;
        Simulation::from_prepared(&prepared, case, case_path, opts)
    }

    /// Prepares a case on a shared preparation ([`shared`]): the per-case phases (the
    /// time grid, the case's points, the defects, the warnings, the unbalance forces, the
    /// start state, the output columns, the bearing nonlinearity with its cages) and a
    /// copy of the integrator. The same run as [`Simulation::new`], bit for bit.
    ///
    /// Refused when `case` and `opts` do not match the preparation ([`Prepared::admits`]).
    pub fn from_prepared(p: &Prepared, case: &CaseSpec, case_path: &Path, opts: &RunOptions) -> Result<Simulation> {
        let model_path = prepare::model_path(case, case_path);
        let text = std::fs::read_to_string(&model_path).map_err(|e| Error::io("reading", &model_path, e))?;
        if SharedKey::of(case, &text, opts) != p.key {
            return Err(Error::Input(format!(
                "case `{}`: its model, speed, time step, outputs, unbalance points or options differ from the shared preparation's",
                case.name
            )));
        }
        let grid = prepare::time_grid(case, opts)?;
        if !p.admits_steps(grid.nsteps, opts) {
            return Err(Error::Input(format!(
                "case `{}`: duration / dt = {} steps changes the reduced model's step choice of the shared preparation",
                case.name, grid.nsteps
            )));
        }
        let sys = &p.sys;
        let (probes, unb_points) = prepare::case_points(&sys.model, case)?;
        let (omega, s_dir, w_abs) = (p.omega, p.s_dir, p.w_abs);
        let defects = prepare::defects(sys, case)?;
        let hist: Vec<usize> = (case.stiffness_history.iter().enumerate())
            .map(|(i, n)| prepare::bearing_index(sys, n, &format!("stiffness_history[{i}]")))
            .collect::<Result<_>>()?;
        let unbalance = unbalance_loads(sys, case, &unb_points, w_abs)?;
        let warnings = prepare::warnings(sys, &p.modes0, case, &grid, omega)?;
        let (alpha, beta, fit) = p.fit;
        let (x0, v0) = prepare::start_state(&p.st, || p.start_solver(), &unbalance, s_dir, w_abs)?;
        let (columns, mut taps) = prepare::columns(sys, case, &probes, &hist, grid.nsteps / case.decimation)?;

        let run = RunInfo { case, model_path: &model_path, grid: &grid, s_dir, w_abs };
        let mut summary = summary(&run, sys, &p.st, (alpha, beta, fit), &columns, &defects, &hist, warnings);
        let m_dim = 5 * sys.bearings.len();
        let n = sys.n_dof();
        let cage_phase = case.cage_phase_deg.to_radians();
        // the engine and its start: the full state, or its reduced coordinates
        let (pending, q0, qv0, f0) = match &p.reduced {
            None => {
                let integ = prepare::integrator(sys, &p.structure, grid.dt, case.hht_alpha)?;
                let mut f0 = vec![0.0; n];
                fill_force(&p.f_pre, &unbalance, s_dir, w_abs, 0.0, &mut f0);
                (Pending::Full(Box::new(integ)), x0, v0, f0)
            }
            Some(rm) => {
                for t in &mut taps {
                    // the outputs are boundary DOFs (reduced::boundary), hence coordinates
                    t.0 = rm.cb.boundary_coordinate(t.0).ok_or_else(|| {
                        crate::error::Error::Solve(format!("output DOF {} is not a reduced coordinate", t.0))
                    })?;
                }
                let q0 = rm.cb.reduce_state(&p.structure.lin.m, &x0)?;
                let qv0 = rm.cb.reduce_state(&p.structure.lin.m, &v0)?;
                let mut u0 = vec![0.0; rm.integ.n_loads()];
                reduced::fill_amplitudes(&unbalance, s_dir, w_abs, 0.0, &mut u0);
                summary.reduced_basis = Some(rm.info.clone());
                (Pending::Reduced(Prepared::reduced_integrator(rm)), q0, qv0, u0)
            }
        };
        let mut nl = BearingForces::new(sys.clone(), omega, cage_phase, defects);
        if let Some(slip) = &case.slip {
            nl.set_slip(slip, cage_phase, grid.nsteps as f64 * grid.dt);
        }
        let engine = pending.start((&q0, &qv0, &f0), &taps, &mut nl, &|i, o| p.output_map(i, o))?;
        Ok(Simulation {
            engine,
            nl,
            f_pre: p.f_pre.clone(),
            unbalance,
            s_dir,
            w_abs,
            fbuf: vec![0.0; f0.len()],
            taps,
            hist,
            contact_loads: case.contact_loads,
            m_dim,
            nsteps: grid.nsteps,
            dec: case.decimation,
            done: 0,
            data: Vec::with_capacity((grid.nsteps / case.decimation + 1) * columns.len()),
            columns,
            defects_hint: defects_hint(case),
            iters: 0,
            max_it: 0,
            max_res: 0.0,
            run_time: 0.0,
            summary,
        })
    }

    /// The model the run was built from (with the case's `spin_direction`, if given).
    pub fn model(&self) -> &crate::model::Model {
        &self.nl.system().model
    }

    /// The summary of the prepared run (its counters are filled in by [`Simulation::run`]).
    pub fn summary(&self) -> &Summary {
        &self.summary
    }

    /// Warnings about the inputs (also in the summary).
    pub fn warnings(&self) -> &[String] {
        &self.summary.warnings
    }

    /// Steps still to run.
    pub fn remaining(&self) -> usize {
        self.nsteps - self.done
    }

    /// The current state: of the full model's DOFs with [`RunOptions::full`], else of the
    /// reduced coordinates (the boundary DOFs first, see [`reduced`]).
    ///
    /// With the modal recurrence (the default) the state is reconstructed from the modal
    /// coordinates on the first call after a step (`O(r^2)`, allocates).
    pub fn state(&self) -> &newmark::State {
        match &self.engine {
            Engine::Full(_, s) | Engine::Reduced(_, s) => s,
            Engine::Modal(r) => r.physical.get_or_init(|| r.integ.physical_state(&r.state)),
        }
    }

    /// Advances one step (recording every `decimation`-th); allocation-free apart from
    /// the growth of the output table.
    pub fn step(&mut self) -> Result<newmark::StepInfo> {
        let t1 = (self.done + 1) as f64 * self.engine.dt();
        let (unb, s_dir, w_abs) = (&self.unbalance, self.s_dir, self.w_abs);
        let info = match &mut self.engine {
            Engine::Full(integ, state) => {
                fill_force(&self.f_pre, unb, s_dir, w_abs, t1, &mut self.fbuf);
                integ.step(state, &self.fbuf, &mut self.nl)
            }
            Engine::Reduced(integ, state) => {
                reduced::fill_amplitudes(unb, s_dir, w_abs, t1, &mut self.fbuf);
                integ.step(state, &self.fbuf, &mut self.nl)
            }
            Engine::Modal(r) => {
                reduced::fill_amplitudes(unb, s_dir, w_abs, t1, &mut self.fbuf);
                r.physical.take();
                r.integ.step(&mut r.state, &self.fbuf, &mut self.nl)
            }
        };
        let info = match info {
            Ok(i) => i,
            Err(e) if self.defects_hint.is_empty() => return Err(e.into()),
            Err(e) => {
                let hint = &self.defects_hint;
                return Err(e)
                    .context_with(|| format!("time step failed with {hint}: shorten or flatten them, or lower dt"));
            }
        };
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
        self.data.push(self.engine.t());
        match &mut self.engine {
            Engine::Full(_, st) | Engine::Reduced(_, st) => {
                for &(i, q) in &self.taps {
                    self.data.push(match q {
                        Quantity::Displacement => st.x[i],
                        Quantity::Velocity => st.v[i],
                        Quantity::Acceleration => st.a[i],
                    });
                }
            }
            Engine::Modal(r) => {
                r.outputs.eval(&r.state, &mut r.values);
                self.data.extend_from_slice(&r.values);
            }
        }
        let jac = self.engine.jac();
        for &b in &self.hist {
            let k = 5 * b + 1;
            self.data.push(jac[k + k * self.m_dim]);
        }
        if self.contact_loads {
            for b in 0..self.m_dim / 5 {
                for ball in &self.nl.output(b).balls {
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
        self.finish()
    }

    /// The outputs of a run whose steps are all taken: the noise applied, the counters
    /// in the summary.
    fn finish(mut self) -> Result<Response> {
        if let Some(noise) = self.summary.noise.clone() {
            // t, then (disp, vel, acc) per probe, then the bearing columns
            let mut kinds = vec![0u8];
            kinds.extend(self.taps.iter().map(|&(_, q)| if q == Quantity::Acceleration { 2 } else { 1 }));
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

/// The unbalance forces on the model's DOFs: the given force, or `m e w^2`.
fn unbalance_loads(
    sys: &SpindleSystem,
    case: &CaseSpec,
    points: &[(crate::model::Point, f64)],
    w_abs: f64,
) -> Result<Vec<UnbalanceLoad>> {
    (case.unbalance.iter().zip(points))
        .map(|(u, (p, phase))| {
            let force =
                u.force.unwrap_or_else(|| u.mass.unwrap_or(0.0) * u.eccentricity.unwrap_or(0.0) * w_abs * w_abs);
            Ok(UnbalanceLoad {
                dof_y: sys.dof(p, fe_core::Dof::Uy)?,
                dof_z: sys.dof(p, fe_core::Dof::Uz)?,
                force,
                phase: *phase,
            })
        })
        .collect()
}

/// The case's defects, named for the errors of the ball equilibria.
fn defects_hint(case: &CaseSpec) -> String {
    (case.defects.iter().enumerate())
        .map(|(i, d)| format!("defects[{i}] ({} m on {})", d.length, d.bearing))
        .collect::<Vec<_>>()
        .join(", ")
}

/// What the summary needs to know of the run.
struct RunInfo<'a> {
    case: &'a CaseSpec,
    model_path: &'a Path,
    grid: &'a prepare::TimeGrid,
    s_dir: f64,
    w_abs: f64,
}

/// The summary of a prepared run (the counters are filled in when it ends).
fn summary(
    run: &RunInfo,
    sys: &SpindleSystem,
    st: &crate::system::StaticState,
    (alpha, beta, fit): (f64, f64, Option<(f64, f64)>),
    columns: &[String],
    defects: &[Vec<bearing_jones::Defect>],
    hist: &[usize],
    warnings: Vec<String>,
) -> Summary {
    Summary {
        case: run.case.name.clone(),
        model: run.model_path.display().to_string(),
        speed_rpm: run.case.speed_rpm,
        spin_direction: run.s_dir,
        dt: run.grid.dt,
        duration: run.grid.nsteps as f64 * run.grid.dt,
        steps: 0,
        samples: 0,
        sample_rate_hz: 1.0 / (run.grid.dt * run.case.decimation as f64),
        newton_iterations: 0,
        max_newton_iterations: 0,
        max_residual: 0.0,
        run_time_s: 0.0,
        real_time_factor: 0.0,
        n_dof: sys.n_dof(),
        rayleigh: (alpha, beta),
        rayleigh_fit_hz: fit,
        columns: columns.to_vec(),
        bearing_frequencies_hz: bearing_frequencies(sys, defects, hist, run.w_abs),
        static_bearing_forces: sys.bearings.iter().map(|b| b.name.clone()).zip(st.forces.iter().copied()).collect(),
        reduced_basis: None,
        noise: run.case.noise.clone(),
        slip: run.case.slip.clone(),
        warnings,
    }
}

/// `F(t)` = preload forces `f_pre` plus the unbalances turning as `s w t + phase`.
fn fill_force(f_pre: &[f64], unb: &[UnbalanceLoad], s_dir: f64, w_abs: f64, t: f64, out: &mut [f64]) {
    out.copy_from_slice(f_pre);
    for u in unb {
        let a = s_dir * w_abs * t + u.phase;
        out[u.dof_y] += u.force * a.cos();
        out[u.dof_z] += u.force * a.sin();
    }
}

/// Characteristic frequencies (Hz) of each Jones bearing with defects or a stiffness
/// history.
fn bearing_frequencies(
    sys: &SpindleSystem,
    defects: &[Vec<bearing_jones::Defect>],
    hist: &[usize],
    w_abs: f64,
) -> Vec<(String, bearing_kinematics::FaultFrequencies)> {
    let fr = w_abs / (2.0 * std::f64::consts::PI);
    (sys.bearings.iter().enumerate())
        .filter(|(b, _)| !defects[*b].is_empty() || hist.contains(b))
        .filter_map(|(_, s)| match &s.law {
            BearingLaw::Jones(brg) => Some((s.name.clone(), brg.kinematics().frequencies(fr))),
            BearingLaw::Linear(_) => None,
        })
        .collect()
}
