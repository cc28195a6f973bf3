//! The reduced-order time integration (the default): a Craig-Bampton model of the linear
//! structure with the bearing, load and output DOFs as boundary, integrated by the
//! diagonalised average-acceleration recurrence ([`ModalIntegrator`]) or the dense step
//! map ([`DenseIntegrator`]), with the same exact condensed Newton on the bearing DOFs.
//!
//! * Boundary: all 5 DOFs of the shaft node and of the outer-ring node of every bearing,
//!   the unbalance DOFs, the output DOFs, and every DOF the preload springs load. The
//!   first reduced coordinates are these DOFs' physical displacements, so the bearings,
//!   the loads and the outputs act on the same numbers as in the full model.
//! * Fixed-interface modes: every one below the cutoff [`cutoff_hz`]. The highest
//!   frequency of interest is the output's Nyquist frequency `f_N = 1 / (2 dt
//!   decimation)` (25 kHz for the paper's cases): the envelope diagnosis may demodulate
//!   any band below it, and the kurtogram does choose 12.5-25 kHz for the defect cases.
//!   The reference, the full model under the trapezoidal rule, responds at `f` as the
//!   continuous model does at the prewarped `tan(pi f dt) / (pi dt)` (the rule is the
//!   bilinear transform): 31.8 kHz for 25 kHz at dt = 10 us. The cutoff is that image
//!   (`CUTOFF_FACTOR` = 1): every mode inside the recorded band's image is kept.
//! * Residual vectors: the interior's static response to the inertia of each constraint
//!   mode ([`CraigBampton::add_residual_vectors`]), one per boundary DOF; they carry the
//!   omitted modes to first order in `(f / f_mode)^2`. Measured on the outer-race case
//!   (0.2 s, 12.5-25 kHz envelope band): without them a 30 kHz cutoff leaves the
//!   envelope lines 6.6 % off and 65 kHz 0.4 %; with them 21 kHz gives 0.08 % and
//!   32 kHz 0.03 %.
//! * Without decimation `f_N` is the step's own Nyquist frequency, whose image is
//!   infinite: every interior mode is kept, up to [`MAX_MODES`]. The run's options may
//!   fix the count instead (convergence studies).
//! * Matrices: the Galerkin projections `T^T M T`, `T^T K_s T` and, exactly at the run's
//!   speed, `T^T (C_s + w G + alpha M + beta K_t) T`.
//! * Start: the full model's static preloaded state plus its steady-state unbalance
//!   response, projected ([`fe_core::reduction::CraigBampton::reduce_state`]): boundary
//!   coordinates are the physical values, modal coordinates the `M`-orthogonal
//!   projection of what the constraint modes leave of the interior (zero for the static
//!   state, whose interior is exactly the constraint modes' response to the bearing and
//!   preload forces on the boundary). The reduced model's own steady state differs from
//!   the projected one by the truncation of the interior modes, a start transient of the
//!   order of the reduction error. A model with `gravity` loads the interior too: its
//!   weight is projected (`T^T f`) like the preload, and the interior's static sag is
//!   then carried by the modes, to the truncation of the interior modes' static
//!   response (the boundary is not widened to every DOF the weight loads).
//! * Loads: three patterns per run (the preload springs and the weight, and each unbalance's y and z
//!   components, unit vectors on their boundary coordinates), so that a step needs no
//!   product with the load.
//! * Step: the model is linear and time-invariant at the run's speed, so the
//!   average-acceleration step is diagonalised once ([`ModalIntegrator`]: the real
//!   eigen-decomposition of the `2r x 2r` step map); a step is then `O(r m)`, the free
//!   update `O(r)`, the products with the `m` bearing forces and for the `m` bearing
//!   DOFs `2r x m` each, and the recorded coordinates are read through rows of their own.
//!   The same recurrence as the dense step map in exact arithmetic; its round-off is
//!   amplified by the eigenvectors' condition number (about 1e4 on the paper's cases,
//!   reported as `modal_condition`). HHT-alpha, a run shorter than
//!   [`MODAL_MIN_STEPS_PER_COORDINATE`] steps per coordinate (the eigen-decomposition
//!   would cost more than it saves), [`super::RunOptions::reduced_step`] or a condition
//!   number above [`newmark::MAX_CONDITION`] keep the dense step map.

use faer::Mat;
use fe_core::reduction::CraigBampton;

use newmark::{DenseIntegrator, ModalIntegrator, NewmarkError, NewtonOptions};
use serde::Serialize;

use super::UnbalanceLoad;
use super::prepare::{Structure, bearing_dofs, scheme, selection};
use crate::error::{Result, solve};
use crate::system::SpindleSystem;

/// The cutoff of the fixed-interface modes is this multiple of the prewarped output
/// Nyquist frequency (see the module documentation and the tests in `tests/reduced.rs`).
pub const CUTOFF_FACTOR: f64 = 1.0;

/// The reduced basis of a run, reported in the summary.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ReducedBasis {
    /// Boundary DOFs (bearing, load and output DOFs), the first reduced coordinates.
    pub boundary_dofs: usize,
    /// Fixed-interface modes kept.
    pub modes: usize,
    /// Residual (inertia-relief) vectors of the boundary, one per boundary DOF unless
    /// dependent ([`CraigBampton::add_residual_vectors`]).
    pub residual_vectors: usize,
    /// Reduced coordinates in all (`boundary_dofs + modes + residual_vectors`).
    pub coordinates: usize,
    /// Cutoff of the fixed-interface modes (Hz), `None` when the count was given or every
    /// mode is kept.
    pub cutoff_hz: Option<f64>,
    /// Frequency of the highest fixed-interface mode kept (Hz), `None` if none.
    pub highest_mode_hz: Option<f64>,
    /// How the reduced model's linear step is taken: `"modal"` (the diagonalised
    /// recurrence, [`ModalIntegrator`]) or `"step map"` (the dense step map,
    /// [`DenseIntegrator`]: with HHT-alpha, when asked, or when the eigenvectors are
    /// ill-conditioned).
    pub step: &'static str,
    /// Estimated condition number of the modal form's eigenvector matrix (`None` if it
    /// was not computed).
    pub modal_condition: Option<f64>,
}

/// The cutoff (Hz) of the fixed-interface modes at time step `dt` (s) with output
/// `decimation`: `CUTOFF_FACTOR tan(pi f_N dt) / (pi dt)`, `f_N = 1 / (2 dt decimation)`;
/// infinite without decimation (keep every mode).
pub fn cutoff_hz(dt: f64, decimation: usize) -> f64 {
    if decimation <= 1 {
        return f64::INFINITY;
    }
    let arg = std::f64::consts::PI / (2.0 * decimation as f64);
    CUTOFF_FACTOR * arg.tan() / (std::f64::consts::PI * dt)
}

/// Fewest steps per reduced coordinate for which [`super::ReducedStep::Auto`] takes the
/// modal recurrence: 20. Its preparation (the eigen-decomposition of the `2r x 2r` step
/// map, about 70 ms of CPU at r = 234 when it was set, 45-55 ms since the axial and
/// bending parts are diagonalised apart) costs about as much as 14-20 r steps of the
/// dense step map's `r x 2r` product save (about 16 us a step at r = 234), both measured
/// on the outer-race case; both scale alike with r (`r^3` against `r^2` per step). The
/// rule keeps the upper end: below it the two are within the noise of the machine.
pub const MODAL_MIN_STEPS_PER_COORDINATE: usize = 20;

/// Upper bound on the fixed-interface modes kept by the cutoff rule: beyond a few hundred
/// coordinates the dense step costs more than the sparse one.
pub const MAX_MODES: usize = 400;

/// The integrator of the reduced model.
pub(super) enum ReducedIntegrator {
    /// The diagonalised average-acceleration recurrence (the default).
    Modal(Box<ModalIntegrator>),
    /// The dense step map.
    Dense(Box<DenseIntegrator>),
}

impl ReducedIntegrator {
    /// Number of load amplitudes.
    pub fn n_loads(&self) -> usize {
        match self {
            ReducedIntegrator::Modal(i) => i.n_loads(),
            ReducedIntegrator::Dense(i) => i.n_loads(),
        }
    }
}

/// The reduced model of a run: its integrator, the reduction, and the load patterns'
/// layout (`1 + 2 * unbalances` amplitudes).
pub(super) struct ReducedModel {
    pub integ: ReducedIntegrator,
    pub cb: CraigBampton,
    pub info: ReducedBasis,
}

/// The boundary DOFs: the bearings' (shaft and outer nodes, all 5 DOFs), the unbalance
/// DOFs, the `extra` DOFs (outputs), and those with a preload force; each once, in that
/// order.
pub(super) fn boundary(sys: &SpindleSystem, unbalance: &[UnbalanceLoad], extra: &[usize], f_pre: &[f64]) -> Vec<usize> {
    let mut seen = vec![false; sys.n_dof()];
    let mut out = Vec::new();
    let mut push = |d: usize| {
        if !seen[d] {
            seen[d] = true;
            out.push(d);
        }
    };
    for b in bearing_dofs(sys) {
        for (inner, _) in b {
            inner.into_iter().for_each(&mut push);
        }
        for (_, outer) in b {
            outer.into_iter().for_each(&mut push);
        }
    }
    for u in unbalance {
        push(u.dof_y);
        push(u.dof_z);
    }
    extra.iter().copied().for_each(&mut push);
    (f_pre.iter().enumerate()).filter(|(_, v)| **v != 0.0).for_each(|(i, _)| push(i));
    out
}

/// Craig-Bampton reductions (with their residual vectors) made before, for runs whose
/// structure is the same to the bit: a speed map's cases at different speeds share their
/// mass and structural stiffness (the bearings act through the nonlinearity, and without
/// centrifugal softening nothing else in `M` or `K_s` depends on the speed), hence the
/// reduction, while the damping, the step map and everything after are per speed. A hit
/// needs `M`, `K_s` (pattern and values, by their bits), the boundary, the mode rule and
/// the cutoff to be equal, so a run that takes a reduction from the cache computes
/// nothing differently from one that makes it. `Sync`: one cache serves every worker of
/// a sweep; it keeps the last [`ReductionCache::ENTRIES`] reductions.
#[derive(Default)]
pub struct ReductionCache {
    entries: std::sync::Mutex<Vec<std::sync::Arc<CachedReduction>>>,
    hits: std::sync::atomic::AtomicUsize,
}

struct CachedReduction {
    m: fe_core::sparse::SparseMat,
    k: fe_core::sparse::SparseMat,
    boundary: Vec<usize>,
    modes: Option<usize>,
    cutoff_bits: u64,
    cb: CraigBampton,
    n_residual: usize,
}

impl ReductionCache {
    /// Reductions kept (each a few MB: the transformation and the reduced matrices).
    pub const ENTRIES: usize = 4;

    /// How many preparations took their reduction from the cache.
    pub fn hits(&self) -> usize {
        self.hits.load(std::sync::atomic::Ordering::Relaxed)
    }

    fn find(
        &self,
        lin: &fe_core::LinearSystem,
        boundary: &[usize],
        modes: Option<usize>,
        cutoff: f64,
    ) -> Option<(CraigBampton, usize)> {
        let entries = self.entries.lock().unwrap_or_else(|e| e.into_inner());
        (entries.iter())
            .find(|e| {
                e.boundary == boundary
                    && e.modes == modes
                    && e.cutoff_bits == cutoff.to_bits()
                    && same_bits(&e.m, &lin.m)
                    && same_bits(&e.k, &lin.k)
            })
            .map(|e| {
                self.hits.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                (e.cb.clone(), e.n_residual)
            })
    }

    fn insert(&self, entry: CachedReduction) {
        let mut entries = self.entries.lock().unwrap_or_else(|e| e.into_inner());
        if entries.len() == Self::ENTRIES {
            entries.remove(0);
        }
        entries.push(std::sync::Arc::new(entry));
    }
}

/// Whether two sparse matrices have the same pattern and the same values, bit for bit.
fn same_bits(a: &fe_core::sparse::SparseMat, b: &fe_core::sparse::SparseMat) -> bool {
    let (sa, sb) = (a.symbolic(), b.symbolic());
    a.nrows() == b.nrows()
        && a.ncols() == b.ncols()
        && sa.col_ptr() == sb.col_ptr()
        && sa.row_idx() == sb.row_idx()
        && a.val().len() == b.val().len()
        && a.val().iter().zip(b.val()).all(|(x, y)| x.to_bits() == y.to_bits())
}

/// Builds the reduced model of `st` on `boundary` with the fixed-interface modes of the
/// rule (`modes = None`: every mode below [`cutoff_hz`]) or a given count; the
/// reduction from `cache` when it holds that of the same structure.
#[allow(clippy::too_many_arguments)]
pub(super) fn build(
    sys: &SpindleSystem,
    st: &Structure,
    boundary: &[usize],
    f_pre: &[f64],
    unbalance: &[UnbalanceLoad],
    (dt, decimation): (f64, usize),
    hht_alpha: Option<f64>,
    (modes, step, nsteps): (Option<usize>, super::ReducedStep, usize),
    cache: Option<&ReductionCache>,
) -> Result<ReducedModel> {
    let lin = &st.lin;
    let cutoff = cutoff_hz(dt, decimation);
    let n_interior = lin.m.nrows() - boundary.len();
    let cached = cache.and_then(|c| c.find(lin, boundary, modes, cutoff));
    let (cb, n_residual) = match cached {
        Some(hit) => hit,
        None => {
            let cb = match modes {
                Some(m) => CraigBampton::new(&lin.m, &lin.k, boundary, m),
                None if cutoff.is_infinite() => CraigBampton::new(&lin.m, &lin.k, boundary, MAX_MODES.min(n_interior)),
                None => CraigBampton::with_cutoff(&lin.m, &lin.k, boundary, cutoff, MAX_MODES),
            }
            .map_err(|e| solve!("the Craig-Bampton reduction of the structure: {e}"))?;
            let mut cb = cb;
            // the modes are counted before the residual vectors join the interior columns
            let n_residual = cb.add_residual_vectors(&lin.m, &lin.k)?;
            if let Some(c) = cache {
                c.insert(CachedReduction {
                    m: lin.m.clone(),
                    k: lin.k.clone(),
                    boundary: boundary.to_vec(),
                    modes,
                    cutoff_bits: cutoff.to_bits(),
                    cb: cb.clone(),
                    n_residual,
                });
            }
            (cb, n_residual)
        }
    };
    let c = cb.project(&st.c)?;
    let r = cb.n_reduced();
    let coord = |d: usize| cb.boundary_coordinate(d).expect("every bearing DOF is a boundary DOF");
    let sel = selection(sys, r, coord)?;
    let fp = cb.reduce_load(f_pre)?;
    let mut loads = Mat::<f64>::zeros(r, 1 + 2 * unbalance.len());
    for i in 0..r {
        loads[(i, 0)] = fp[i];
    }
    for (k, u) in unbalance.iter().enumerate() {
        loads[(coord(u.dof_y), 1 + 2 * k)] = 1.0;
        loads[(coord(u.dof_z), 2 + 2 * k)] = 1.0;
    }
    let (m, k) = (cb.mass.as_ref(), cb.stiffness.as_ref());
    let (params, opts) = (scheme(hht_alpha), NewtonOptions::default());
    let modal_pays = nsteps >= MODAL_MIN_STEPS_PER_COORDINATE * r;
    let want_modal = match step {
        super::ReducedStep::Auto => modal_pays,
        super::ReducedStep::Modal => true,
        super::ReducedStep::StepMap => false,
    };
    let modal = if !want_modal || params.alpha != 0.0 {
        None
    } else {
        match ModalIntegrator::new(m, c.as_ref(), k, loads.as_ref(), sel.clone(), dt, params, opts) {
            Ok(i) => Some(i),
            // a nearly defective step map: the dense step map is as exact and well-conditioned
            Err(NewmarkError::IllConditioned { .. }) => None,
            Err(e) => return Err(e.into()),
        }
    };
    let modal_condition = modal.as_ref().map(|i| i.condition());
    let integ = match modal {
        Some(i) => ReducedIntegrator::Modal(Box::new(i)),
        None => {
            let i = DenseIntegrator::new(m, c.as_ref(), k, loads.as_ref(), sel, dt, params, opts)?;
            ReducedIntegrator::Dense(Box::new(i))
        }
    };
    let f = cb.interior_frequencies_hz();
    let info = ReducedBasis {
        boundary_dofs: cb.n_boundary(),
        modes: f.len(),
        residual_vectors: n_residual,
        coordinates: r,
        cutoff_hz: (modes.is_none() && cutoff.is_finite()).then_some(cutoff),
        highest_mode_hz: f.last().copied(),
        step: if matches!(integ, ReducedIntegrator::Modal(_)) { "modal" } else { "step map" },
        modal_condition,
    };
    Ok(ReducedModel { integ, cb, info })
}

/// The load amplitudes at time `t` (s): `1` for the preload, then `F cos(s w t + phase)`
/// and `F sin(s w t + phase)` (N) for each unbalance.
pub(super) fn fill_amplitudes(unb: &[UnbalanceLoad], s_dir: f64, w_abs: f64, t: f64, out: &mut [f64]) {
    out[0] = 1.0;
    for (k, u) in unb.iter().enumerate() {
        let a = s_dir * w_abs * t + u.phase;
        out[1 + 2 * k] = u.force * a.cos();
        out[2 + 2 * k] = u.force * a.sin();
    }
}
