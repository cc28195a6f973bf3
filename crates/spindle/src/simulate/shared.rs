//! The part of a run's preparation that does not depend on the case's defects, loads'
//! magnitudes, noise or slip: [`Prepared`], computed once and shared by every case with
//! the same [`SharedKey`] (a sweep's cases at one speed), with results bit-identical to
//! a run prepared alone ([`super::Simulation::new`] is [`Prepared::new`] followed by
//! [`super::Simulation::from_prepared`]).
//!
//! What each phase of the preparation reads, and so what the key holds:
//!
//! | phase | reads | shared |
//! |---|---|---|
//! | model | the model file's text, the case's `spin_direction` | yes |
//! | system | the model, the catalogue, the output and unbalance points (nodes are placed at them) | yes |
//! | static state, linearisation | the system, `speed_rpm` | yes |
//! | low modes, Rayleigh fit | the system at its static state | yes |
//! | structure (`M`, `K_s`, `C`) | the system, the speed, the Rayleigh fit | yes |
//! | reduction, integrator | the structure, the boundary (bearing DOFs, unbalance and output DOFs, preload DOFs), `dt`, `decimation` (the cutoff), `hht_alpha`, the reduced options, and the step choice (`duration / dt` against 20 per reduced coordinate, when the choice is automatic) | yes |
//! | defects, stiffness histories, warnings, columns | the case, the system's bearings and DOF numbering | per case |
//! | unbalance forces, start state | the unbalances' `mass`, `eccentricity`, `force`, `phase_deg` | per case |
//! | cage tracks, slip, noise | `cage_phase_deg`, `slip`, `noise` | per case |
//!
//! The unbalance loads enter the reduced model only through their DOFs (unit load
//! patterns, their amplitudes are set at each step), so their magnitudes and phases stay
//! per case. The key is the text of those inputs (exact: floats by their bit patterns),
//! not a hash; the step choice, which needs the reduced model's size, is checked by
//! [`Prepared::admits`]. The catalogue is not in the key: a sweep prepares all its cases
//! with one catalogue.

use std::path::Path;

use fe_core::LinearSystem;
use fe_core::analysis::RealModes;

use super::case::CaseSpec;
use super::prepare::{self, RayleighFit, Structure};
use super::reduced::{self, ReducedIntegrator, ReducedModel, ReductionCache};
use super::{ReducedStep, RunOptions, unbalance_loads};
use crate::catalogue::Catalogue;
use crate::error::{Error, Result};
use crate::model::Model;
use crate::system::{SpindleSystem, StaticState};

/// The inputs that the shared preparation depends on, as text (see the module
/// documentation).
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct SharedKey(String);

impl SharedKey {
    /// The key of `case` whose model file holds `model_text`, run with `opts`.
    pub fn of(case: &CaseSpec, model_text: &str, opts: &RunOptions) -> SharedKey {
        let dt = opts.dt.unwrap_or(case.dt);
        let outputs: Vec<_> = case.outputs.iter().map(|o| (&o.at, &o.directions)).collect();
        let unbalance: Vec<&str> = case.unbalance.iter().map(|u| u.at.as_str()).collect();
        SharedKey(format!(
            "spin={:?}\nspeed_rpm={:016x}\ndt={:016x}\ndecimation={}\nhht_alpha={:?}\noutputs={outputs:?}\nunbalance_at={unbalance:?}\nfull={}\nreduced_modes={:?}\nreduced_step={:?}\nmodel:\n{model_text}",
            case.spin_direction,
            case.speed_rpm.to_bits(),
            dt.to_bits(),
            case.decimation,
            case.hht_alpha.map(f64::to_bits),
            opts.full,
            opts.reduced_modes,
            opts.reduced_step,
        ))
    }

    /// The key as text.
    pub fn as_str(&self) -> &str {
        &self.0
    }
}

/// The shared preparation of a run: the system at its static preloaded state at the
/// run's speed, its linearisation, low modes and Rayleigh fit, the linear structure of
/// the integration and, for the reduced model, the Craig-Bampton reduction with its
/// integrator (never stepped; each run takes a copy). `Send + Sync`: one `Arc` serves
/// the cases on every worker.
pub struct Prepared {
    pub(super) key: SharedKey,
    /// The system after [`prepare::structure`] (bearing couplings without stiffness),
    /// with the bearings' warm starts of the static solve.
    pub(super) sys: SpindleSystem,
    /// Spin speed (rad/s, signed), spin direction (+-1), `|omega|`.
    pub(super) omega: f64,
    pub(super) s_dir: f64,
    pub(super) w_abs: f64,
    pub(super) st: StaticState,
    /// The linearised system at the static state and speed (bearing tangents).
    pub(super) lin_t: LinearSystem,
    pub(super) modes0: RealModes,
    pub(super) fit: RayleighFit,
    pub(super) structure: Structure,
    pub(super) f_pre: Vec<f64>,
    /// The reduced model (`None` with [`RunOptions::full`]).
    pub(super) reduced: Option<ReducedModel>,
    /// The steps of the run it was prepared for (the automatic step choice).
    nsteps: usize,
    /// The dynamic stiffness at the spin frequency, factorised for the unbalance
    /// responses of the start state (computed by the first case with an unbalance; the
    /// error as text, reported by every such case).
    start_solver: std::sync::OnceLock<std::result::Result<fe_core::analysis::HarmonicSolver, String>>,
    /// The modal recurrence's output rows of the runs so far, by their outputs (every
    /// case of a group records the same probes: computed once).
    output_maps: std::sync::Mutex<Vec<(Vec<newmark::Output>, newmark::OutputMap)>>,
}

impl Prepared {
    /// Prepares the shared part of `case` (`case_path` locates the model file).
    pub fn new(case: &CaseSpec, case_path: &Path, catalogue: &Catalogue, opts: &RunOptions) -> Result<Prepared> {
        Prepared::new_cached(case, case_path, catalogue, opts, None)
    }

    /// [`Prepared::new`] taking the Craig-Bampton reduction from `cache` when it holds
    /// that of the same structure (and leaving its own there): the same computation,
    /// bit for bit (see [`ReductionCache`]).
    pub fn new_cached(
        case: &CaseSpec,
        case_path: &Path,
        catalogue: &Catalogue,
        opts: &RunOptions,
        cache: Option<&ReductionCache>,
    ) -> Result<Prepared> {
        let model_path = prepare::model_path(case, case_path);
        let mut model = Model::load(&model_path)?;
        let text = std::fs::read_to_string(&model_path).map_err(|e| Error::io("reading", &model_path, e))?;
        let key = SharedKey::of(case, &text, opts);
        if let Some(s) = case.spin_direction {
            model.spec.spin_direction = s;
        }
        let grid = prepare::time_grid(case, opts)?;
        let (probes, unb_points) = prepare::case_points(&model, case)?;
        let extra: Vec<_> = probes.iter().map(|p| p.at).chain(unb_points.iter().map(|u| u.0)).collect();
        let mut sys = SpindleSystem::build(&model, catalogue, &extra)?;
        sys.check_speed(case.speed_rpm, "speed_rpm")?;
        let omega = sys.omega_from_rpm(case.speed_rpm);
        let (s_dir, w_abs) = (model.spec.spin_direction.sign(), omega.abs());
        // only the unbalances' DOFs enter the shared part (the boundary, the load patterns)
        let unbalance = unbalance_loads(&sys, case, &unb_points, w_abs)?;

        let st = sys.solve_static(omega)?;
        let mats = sys.fe.assemble()?;
        let lin_t = mats.at_speed(omega, model.spec.centrifugal_softening); // with bearing tangents
        let modes0 = prepare::low_modes(&sys, &mats.at_speed(0.0, false))?;
        let fit = prepare::rayleigh(&sys, &modes0)?;
        let structure = prepare::structure(&mut sys, &lin_t, omega, (fit.0, fit.1))?;
        let f_pre = sys.static_load();
        let reduced = if opts.full {
            None
        } else {
            // the output DOFs in the order of the columns (reduced::boundary keeps the first
            // occurrence of each)
            let mut outputs = Vec::new();
            for p in &probes {
                for d in &p.dofs {
                    outputs.push(sys.dof(&p.at, *d)?);
                }
            }
            // the preload springs' DOFs join the boundary, not every DOF the weight loads:
            // gravity is projected like any interior load (reduced::build)
            let boundary = reduced::boundary(&sys, &unbalance, &outputs, &sys.preload_load());
            Some(reduced::build(
                &sys,
                &structure,
                &boundary,
                &f_pre,
                &unbalance,
                (grid.dt, case.decimation),
                case.hht_alpha,
                (opts.reduced_modes, opts.reduced_step, grid.nsteps),
                cache,
            )?)
        };
        Ok(Prepared {
            key,
            sys,
            omega,
            s_dir,
            w_abs,
            st,
            lin_t,
            modes0,
            fit,
            structure,
            f_pre,
            reduced,
            nsteps: grid.nsteps,
            start_solver: std::sync::OnceLock::new(),
            output_maps: std::sync::Mutex::new(Vec::new()),
        })
    }

    /// The output rows of `outs` for `integ` (a copy of this preparation's modal
    /// integrator, whose matrices it shares), computed by the first run that asks.
    pub(super) fn output_map(
        &self,
        integ: &newmark::ModalIntegrator,
        outs: &[newmark::Output],
    ) -> Result<newmark::OutputMap> {
        let mut maps = self.output_maps.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((_, m)) = maps.iter().find(|(o, _)| o == outs) {
            return Ok(m.clone());
        }
        let m = integ.output_map(outs)?;
        maps.push((outs.to_vec(), m.clone()));
        Ok(m)
    }

    /// The dynamic stiffness of the linearised system with the Rayleigh damping at the
    /// spin frequency `|omega|`, factorised once (see [`prepare::start_state`]).
    pub(super) fn start_solver(&self) -> Result<&fe_core::analysis::HarmonicSolver> {
        self.start_solver
            .get_or_init(|| {
                prepare::start_solver(&self.lin_t, (self.fit.0, self.fit.1), self.w_abs).map_err(|e| e.to_string())
            })
            .as_ref()
            .map_err(|e| Error::Solve(e.clone()))
    }

    /// The key of the inputs it was prepared from.
    pub fn key(&self) -> &SharedKey {
        &self.key
    }

    /// Whether a run of `case` with `opts` may use this preparation: the same key, and
    /// the same automatic choice of the reduced step (the modal recurrence from
    /// [`reduced::MODAL_MIN_STEPS_PER_COORDINATE`] steps per reduced coordinate on); a
    /// case whose time grid is invalid is not admitted (its own preparation reports it).
    pub fn admits(&self, case: &CaseSpec, opts: &RunOptions, model_text: &str) -> bool {
        if SharedKey::of(case, model_text, opts) != self.key {
            return false;
        }
        let Ok(grid) = prepare::time_grid(case, opts) else { return false };
        self.admits_steps(grid.nsteps, opts)
    }

    /// The step-choice part of [`Prepared::admits`].
    pub(super) fn admits_steps(&self, nsteps: usize, opts: &RunOptions) -> bool {
        match &self.reduced {
            Some(rm) if opts.reduced_step == ReducedStep::Auto => {
                let need = reduced::MODAL_MIN_STEPS_PER_COORDINATE * rm.info.coordinates;
                (nsteps >= need) == (self.nsteps >= need)
            }
            _ => true,
        }
    }

    /// A copy of the reduced model's integrator, never stepped.
    pub(super) fn reduced_integrator(rm: &ReducedModel) -> ReducedIntegrator {
        match &rm.integ {
            ReducedIntegrator::Modal(i) => ReducedIntegrator::Modal(i.clone()),
            ReducedIntegrator::Dense(i) => ReducedIntegrator::Dense(i.clone()),
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn prepared_is_send_and_sync() {
        fn check<T: Send + Sync>() {}
        check::<super::Prepared>();
    }
}
