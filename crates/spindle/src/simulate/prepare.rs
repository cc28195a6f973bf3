//! The phases of [`Simulation::new`]: resolve the case against its model, the defects,
//! the static state, the warnings, the damping fit, the integration matrices, the
//! start state and the output columns.

use std::path::Path;

use bearing_jones::{Defect, Race};
use fe_core::analysis::{Damping, HarmonicSolver, RealModes};
use fe_core::{Coupling5, Dof, LinearSystem};
use newmark::{Integrator, NewmarkParams, NewtonOptions, Selection};

use super::case::CaseSpec;
use super::{
    MAX_OUTPUT_VALUES, MAX_STEPS, MIN_DT, MIN_STEPS_PER_DEFECT, MIN_STEPS_PER_PERIOD, RunOptions, UnbalanceLoad,
};
use crate::error::{Result, bail, input, solve};
use crate::model::{Model, Point};
use crate::system::{BearingLaw, SpindleSystem, StaticState};
use fe_core::sparse::add as add_sparse;

/// The run's time grid, with the names of the inputs its values came from (for errors).
pub(super) struct TimeGrid {
    pub dt: f64,
    pub nsteps: usize,
    pub dt_field: &'static str,
}

/// Duration and time step from the case or the options, checked; sizes in f64 before
/// any cast or allocation.
pub(super) fn time_grid(case: &CaseSpec, opts: &RunOptions) -> Result<TimeGrid> {
    let duration = opts.duration.unwrap_or(case.duration);
    let dt = opts.dt.unwrap_or(case.dt);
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
    Ok(TimeGrid { dt, nsteps, dt_field: dt_f })
}

/// An output point of the case with its directions and its label (`beam@x` as written).
pub(super) struct Probe {
    pub at: Point,
    pub dofs: Vec<Dof>,
    pub label: String,
}

/// The case's points on the model: output probes, and unbalances (point, phase rad).
/// The unbalances' points with their phases (rad).
pub(super) type UnbalancePoints = Vec<(Point, f64)>;

pub(super) fn case_points(model: &Model, case: &CaseSpec) -> Result<(Vec<Probe>, UnbalancePoints)> {
    let mut probes = Vec::with_capacity(case.outputs.len());
    for (i, o) in case.outputs.iter().enumerate() {
        let at = model.point(&o.at, &format!("outputs[{i}].at")).map_err(crate::error::Error::Input)?;
        probes.push(Probe { at, dofs: o.directions.clone(), label: o.at.clone() });
    }
    let mut unb = Vec::with_capacity(case.unbalance.len());
    for (i, u) in case.unbalance.iter().enumerate() {
        let p = model.point(&u.at, &format!("unbalance[{i}].at")).map_err(crate::error::Error::Input)?;
        if !model.rotating(p.beam) {
            bail!("unbalance[{i}].at = \"{}\" must be on a rotating beam", u.at);
        }
        unb.push((p, u.phase_deg.to_radians()));
    }
    Ok((probes, unb))
}

/// The defects of each bearing, checked against its geometry.
pub(super) fn defects(sys: &SpindleSystem, case: &CaseSpec) -> Result<Vec<Vec<Defect>>> {
    let mut out: Vec<Vec<Defect>> = vec![Vec::new(); sys.bearings.len()];
    for (i, d) in case.defects.iter().enumerate() {
        let b = bearing_index(sys, &d.bearing, &format!("defects[{i}].bearing"))?;
        let BearingLaw::Jones(brg) = &sys.bearings[b].law else {
            bail!("defects[{i}].bearing = \"{}\" is a linear stand-in: defects need a Jones bearing", d.bearing);
        };
        let defect = Defect {
            race: d.race,
            position: d.position_deg.to_radians(),
            length: d.length,
            depth: d.depth.unwrap_or(bearing_jones::DEFAULT_DEFECT_DEPTH),
        };
        let g = brg.kinematics();
        // a defect as long as the distance between balls (on the pitch circle) would hold
        // two at once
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
        out[b].push(defect);
    }
    Ok(out)
}

/// The index of the bearing called `name`; `field` names the input.
pub(super) fn bearing_index(sys: &SpindleSystem, name: &str, field: &str) -> Result<usize> {
    sys.bearings
        .iter()
        .position(|s| s.name == name)
        .ok_or_else(|| input!("{field} = \"{name}\": no bearing of that name in the model"))
}

/// The lowest 12 undamped modes of the linearised spindle at the static state (`lin0`:
/// bearings at their tangents, no gyroscopic term), computed once for the warnings and
/// the Rayleigh fit.
pub(super) fn low_modes(sys: &SpindleSystem, lin0: &LinearSystem) -> Result<RealModes> {
    Ok(fe_core::analysis::natural_modes(&lin0.m, &lin0.k, 12.min(sys.n_dof()))?)
}

/// Warnings about the time step against the modes of interest (the lowest four distinct
/// flexible modes of the linearised spindle, the lateral pairs that dominate the
/// response), the output sampling rate, and the defect passages.
pub(super) fn warnings(
    sys: &SpindleSystem,
    rm: &RealModes,
    case: &CaseSpec,
    grid: &TimeGrid,
    omega: f64,
) -> Result<Vec<String>> {
    let (dt, dt_f) = (grid.dt, grid.dt_field);
    let mut warnings = Vec::new();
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
        let BearingLaw::Jones(brg) = &sys.bearings[b].law else { continue };
        let wc = brg.kinematics().cage_speed(omega.abs(), 0.0);
        // surface speed of the contact over the race
        let v = match d.race {
            Race::Outer => wc.abs(),
            Race::Inner => (omega.abs() - wc).abs(),
        } * brg.race_radius(d.race);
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
    Ok(warnings)
}

/// `(alpha 1/s, beta s, fit frequencies Hz)`.
pub(super) type RayleighFit = (f64, f64, Option<(f64, f64)>);

/// Rayleigh damping of the time simulation: the model's, or the one that gives a modal
/// ratio exactly at the first two flexible modes; `(alpha 1/s, beta s, fit frequencies
/// Hz)`.
///
/// `rm` are the [`low_modes`] (the modes of [`SpindleSystem::natural_modes`] at the
/// run's speed: the same static state and matrices).
pub(super) fn rayleigh(sys: &SpindleSystem, rm: &RealModes) -> Result<RayleighFit> {
    Ok(match sys.damping_model() {
        Damping::Rayleigh { alpha, beta } => (alpha, beta, None),
        Damping::Modal { ratio } => {
            // the first two distinct flexible modes (the lateral ones come in y/z pairs)
            let mut bend: Vec<f64> = Vec::new();
            for f in rm.frequencies_hz.iter().copied().filter(|f| *f > 1.0) {
                if bend.last().is_none_or(|l| (f - l).abs() > 1e-3 * l) {
                    bend.push(f);
                }
            }
            if bend.len() < 2 {
                return Err(solve!("cannot fit Rayleigh damping: fewer than two flexible modes"));
            }
            let (w1, w2) = (2.0 * std::f64::consts::PI * bend[0], 2.0 * std::f64::consts::PI * bend[1]);
            (2.0 * ratio * w1 * w2 / (w1 + w2), 2.0 * ratio / (w1 + w2), Some((bend[0], bend[1])))
        }
        _ => (0.0, 0.0, None),
    })
}

/// The linear structure of the time integration: the model without bearings (they act
/// through the nonlinearity) at the run's speed, `M`, `K_s` (with `K_P` and, if asked,
/// `-w^2 M_C`) and the damping `C = C_s + w G + alpha M + beta K_t` (`K_t` with the
/// bearing tangents at the static state) with the linear bearings' own damping.
/// Leaves the bearing couplings without stiffness (the bearings' forces act through the
/// nonlinearity), a linear bearing's with its damping.
pub(super) struct Structure {
    /// `M` (kg) and `K_s` (N/m); `lin.c` is the structural and gyroscopic part alone.
    pub lin: LinearSystem,
    /// The whole damping matrix of the integration (N s/m).
    pub c: fe_core::sparse::SparseMat,
}

/// Builds the [`Structure`] of the run.
pub(super) fn structure(
    sys: &mut SpindleSystem,
    lin_t: &LinearSystem,
    omega: f64,
    (alpha, beta): (f64, f64),
) -> Result<Structure> {
    for b in 0..sys.bearings.len() {
        let id = sys.bearings[b].coupling;
        let damping = match &sys.bearings[b].law {
            crate::system::BearingLaw::Linear(c) => c.damping,
            crate::system::BearingLaw::Jones(_) => [[0.0; 5]; 5],
        };
        sys.fe.set_coupling(id, Coupling5 { stiffness: [[0.0; 5]; 5], damping })?;
    }
    let lin = sys.fe.assemble()?.at_speed(omega, sys.model.spec.centrifugal_softening);
    let c = add_sparse(&[(1.0, &lin.c), (alpha, &lin.m), (beta, &lin_t.k)])?;
    Ok(Structure { lin, c })
}

/// The global DOFs of every bearing: `(shaft-node DOF, outer-node DOF)` for each of its
/// 5 DOFs (`None` where the DOF is fixed or the outer ring is grounded).
pub(super) fn bearing_dofs(sys: &SpindleSystem) -> Vec<[(Option<usize>, Option<usize>); 5]> {
    (sys.bearings.iter())
        .map(|s| {
            Dof::ALL
                .map(|dof| (sys.fe.dof_index(s.shaft_node, dof), s.outer_node.and_then(|o| sys.fe.dof_index(o, dof))))
        })
        .collect()
}

/// The selection of 5 relative DOFs per bearing (inner minus outer ring), on coordinates
/// `coord(global DOF)` of a system of `n` coordinates.
pub(super) fn selection(sys: &SpindleSystem, n: usize, coord: impl Fn(usize) -> usize) -> Result<Selection> {
    let mut rows = Vec::new();
    for b in bearing_dofs(sys) {
        for (inner, outer) in b {
            let mut r = Vec::new();
            if let Some(i) = inner {
                r.push((coord(i), 1.0));
            }
            if let Some(o) = outer {
                r.push((coord(o), -1.0));
            }
            rows.push(r);
        }
    }
    Ok(Selection::new(n, rows)?)
}

/// The scheme: HHT-alpha if the case asks for it, else the average-acceleration rule.
pub(super) fn scheme(hht_alpha: Option<f64>) -> NewmarkParams {
    match hht_alpha {
        Some(a) if a != 0.0 => NewmarkParams::hht(a),
        _ => NewmarkParams::average_acceleration(),
    }
}

/// The sparse integrator of the full model.
pub(super) fn integrator(sys: &SpindleSystem, st: &Structure, dt: f64, hht_alpha: Option<f64>) -> Result<Integrator> {
    let n = sys.n_dof();
    let sel = selection(sys, n, |i| i)?;
    Ok(Integrator::new(&st.lin.m, &st.c, &st.lin.k, sel, dt, scheme(hht_alpha), NewtonOptions::default())?)
}

/// The dynamic stiffness `K_t - w^2 M + i w (C_t + alpha M + beta K_t)` of the
/// linearised system with its Rayleigh damping at the spin frequency `w = |omega|`,
/// factorised for [`start_state`].
pub(super) fn start_solver(lin_t: &LinearSystem, (alpha, beta): (f64, f64), w_abs: f64) -> Result<HarmonicSolver> {
    let c_t = add_sparse(&[(1.0, &lin_t.c), (alpha, &lin_t.m), (beta, &lin_t.k)])?;
    HarmonicSolver::new(&lin_t.m, &c_t, &lin_t.k, w_abs).map_err(|e| solve!("the steady-state unbalance response: {e}"))
}

/// The start state: the static preloaded equilibrium plus the steady-state response of
/// the linearised system (bearings at their tangents) to the unbalances, so that no
/// start-up transient pollutes the signal, with `solver` from [`start_solver`] (asked
/// for only when there is an unbalance and the shaft spins). Returns `(x0, v0)`.
pub(super) fn start_state<'a>(
    st: &StaticState,
    solver: impl FnOnce() -> Result<&'a HarmonicSolver>,
    unb: &[UnbalanceLoad],
    s_dir: f64,
    w_abs: f64,
) -> Result<(Vec<f64>, Vec<f64>)> {
    let n = st.x.len();
    let mut x0 = st.x.clone();
    let mut v0 = vec![0.0; n];
    if unb.is_empty() || w_abs == 0.0 {
        return Ok((x0, v0));
    }
    let mut pr = vec![0.0; n];
    let mut pi = vec![0.0; n];
    for u in unb {
        // F_y = Re(P_y e^{i w t}), P_y = F e^{i s ph}; F_z: P_z = -i s F e^{i s ph}
        let (c0, s0) = ((s_dir * u.phase).cos(), (s_dir * u.phase).sin());
        pr[u.dof_y] += u.force * c0;
        pi[u.dof_y] += u.force * s0;
        pr[u.dof_z] += s_dir * u.force * s0;
        pi[u.dof_z] += -s_dir * u.force * c0;
    }
    let load: Vec<faer::c64> = pr.iter().zip(&pi).map(|(r, i)| faer::c64::new(*r, *i)).collect();
    let x = solver()?.solve(&load).map_err(|e| solve!("the steady-state unbalance response: {e}"))?;
    for i in 0..n {
        x0[i] += x[i].re;
        v0[i] = -w_abs * x[i].im;
    }
    Ok((x0, v0))
}

/// The probes' `(DOF or coordinate, quantity)`.
pub(super) type Taps = Vec<(usize, Quantity)>;

/// Where a column's value comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Quantity {
    /// Displacement (m or rad).
    Displacement,
    /// Velocity.
    Velocity,
    /// Acceleration.
    Acceleration,
}

/// The output columns (`t`, then disp/vel/acc per probe direction, then the stiffness
/// histories, then the contact loads) and the probes' `(dof, quantity)`, checked against
/// the table-size limit.
pub(super) fn columns(
    sys: &SpindleSystem,
    case: &CaseSpec,
    probes: &[Probe],
    hist: &[usize],
    rows: usize,
) -> Result<(Vec<String>, Taps)> {
    let mut columns = vec!["t".to_string()];
    let mut taps = Vec::new();
    for p in probes {
        for d in &p.dofs {
            let i = sys.dof(&p.at, *d)?;
            for (q, qn) in
                [(Quantity::Displacement, "disp"), (Quantity::Velocity, "vel"), (Quantity::Acceleration, "acc")]
            {
                columns.push(format!("{}:{}:{qn}", p.label, d.name()));
                taps.push((i, q));
            }
        }
    }
    for &b in hist {
        columns.push(format!("{}:kyy", sys.bearings[b].name));
    }
    if case.contact_loads {
        for (b, s) in sys.bearings.iter().enumerate() {
            for k in 0..sys.bearing_output(b).balls.len() {
                columns.push(format!("{}:ball{k}:q_inner", s.name));
            }
        }
    }
    let values = rows as f64 * columns.len() as f64;
    if values > MAX_OUTPUT_VALUES {
        bail!(
            "the output table would have {rows} rows x {} columns = {values:.3e} values, above the limit of {MAX_OUTPUT_VALUES:e}: raise decimation or shorten the duration",
            columns.len()
        );
    }
    Ok((columns, taps))
}

/// The model file of a case: `case.model` relative to the case file's directory.
pub(super) fn model_path(case: &CaseSpec, case_path: &Path) -> std::path::PathBuf {
    case_path.parent().unwrap_or(Path::new(".")).join(&case.model)
}
