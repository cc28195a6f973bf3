//! Forced responses of the linearised spindle: receptances between several points, and
//! the steady-state response to unbalance against speed.

use std::f64::consts::PI;

use faer::c64;
use fe_core::{Dof, LinearSystem};
use serde::Serialize;

use crate::error::{Result, bail, solve};
use crate::model::Point;
use crate::system::SpindleSystem;

/// The linearised system at spin speed `omega` (rad/s): bearings at their tangent at
/// that speed, `C` with the couplings' damping and `omega G` (no structural damping).
fn linear_at(sys: &mut SpindleSystem, omega: f64) -> Result<LinearSystem> {
    sys.linearise(omega)?;
    let mats = sys.fe.assemble()?;
    Ok(mats.at_speed(omega, sys.model.spec.centrifugal_softening))
}

/// Receptances `H[o][i][k] = x(outputs[o]) / F(inputs[i])` at `freqs_hz[k]` (m/N, or
/// rad/(N m) ... for rotational DOFs), at spin speed `omega` (rad/s), with the model's
/// structural damping: without one (and whatever the couplings' damping) the exact
/// sparse direct solve; with one, modal superposition with the static residual
/// ([`fe_core::analysis::receptance_damped`]).
pub fn receptances(
    sys: &mut SpindleSystem,
    omega: f64,
    inputs: &[usize],
    outputs: &[usize],
    freqs_hz: &[f64],
) -> Result<Vec<Vec<Vec<c64>>>> {
    let lin = linear_at(sys, omega)?;
    let damping = sys.damping_model();
    outputs
        .iter()
        .map(|&o| {
            inputs
                .iter()
                .map(|&i| Ok(fe_core::analysis::receptance_damped(&lin, &damping, i, o, freqs_hz)?))
                .collect::<Result<Vec<_>>>()
        })
        .collect()
}

/// An unbalance on a rotating beam.
#[derive(Debug, Clone, Copy)]
pub struct Unbalance {
    /// Where (a point on a rotating beam).
    pub at: Point,
    /// Unbalance `m e` (kg m): the force is `m e w^2`.
    pub me: f64,
    /// Angular position at t = 0 (rad, from +y towards +z).
    pub phase: f64,
}

/// The response of one probe to the unbalance, at every speed.
#[derive(Debug, Clone, Serialize)]
pub struct ProbeResponse {
    /// Complex amplitude `X` of `u(t) = Re(X e^{i w t}) = |X| cos(w t + arg X)`, `w` the
    /// spin frequency (rad/s, positive): real parts (m, or rad for a rotation).
    pub re: Vec<f64>,
    /// Imaginary parts, same units.
    pub im: Vec<f64>,
    /// Amplitude `|X|` (m or rad).
    pub amplitude: Vec<f64>,
    /// Phase `arg X` (degrees, in (-180, 180]); at 0 rpm (no force, amplitude 0) the
    /// phase the response takes as the speed rises from rest.
    pub phase_deg: Vec<f64>,
}

/// The steady-state unbalance response against speed.
#[derive(Debug, Clone, Serialize)]
pub struct UnbalanceResponse {
    /// Speeds (rpm).
    pub speeds_rpm: Vec<f64>,
    /// Per probe, in the order given.
    pub probes: Vec<ProbeResponse>,
}

/// Steady-state response of the system linearised about its static preloaded state to
/// the unbalances `unb`, at every speed of `speeds_rpm` (>= 0), at the DOFs `probes`.
///
/// At each speed `n` (spin `w = 2 pi n / 60`, signed by the model's spin direction `s`)
/// the bearings are at their tangent at that speed, and each unbalance puts on the
/// shaft the force `F = m e w^2` turning with it: `F_y = F cos(s w t + phase)`,
/// `F_z = F sin(s w t + phase)` (the convention of the simulation cases). The response
/// of a probe is `u(t) = |X| cos(w t + arg X)`: below the first resonance, a probe along
/// y at the unbalance of a shaft spinning about +x has the phase of the unbalance, one
/// along z 90 degrees less. The damping is the model's (exact direct solve without
/// structural damping or with Rayleigh damping; modal superposition with the static
/// residual for modal damping, [`fe_core::analysis::harmonic_response_damped`]).
pub fn unbalance_response(
    sys: &mut SpindleSystem,
    unb: &[Unbalance],
    speeds_rpm: &[f64],
    probes: &[(Point, Dof)],
) -> Result<UnbalanceResponse> {
    let s_dir = sys.model.spec.spin_direction.sign();
    let mut dofs = Vec::with_capacity(unb.len());
    for (k, u) in unb.iter().enumerate() {
        if !sys.model.rotating(u.at.beam) {
            bail!("unbalance {k}: {}@{} is not on a rotating beam", sys.model.beam_name(u.at.beam), u.at.x);
        }
        if !(u.me.is_finite() && u.me >= 0.0 && u.phase.is_finite()) {
            bail!("unbalance {k}: m e = {} kg m and phase {} rad must be finite, m e >= 0", u.me, u.phase);
        }
        dofs.push((sys.dof(&u.at, Dof::Uy)?, sys.dof(&u.at, Dof::Uz)?));
    }
    let taps: Vec<usize> = probes.iter().map(|(p, d)| sys.dof(p, *d)).collect::<Result<_>>()?;
    let mut out: Vec<Vec<c64>> = vec![Vec::with_capacity(speeds_rpm.len()); taps.len()];
    let damping = sys.damping_model();
    let mut zero_speed = Vec::new();
    for &rpm in speeds_rpm {
        if !(rpm.is_finite() && rpm >= 0.0) {
            bail!("unbalance speed {rpm} rpm: must be finite and >= 0");
        }
        let omega = sys.omega_from_rpm(rpm);
        let w = omega.abs();
        let lin = linear_at(sys, omega)?;
        let mut load = vec![c64::new(0.0, 0.0); lin.n_dof()];
        // at rest the force vanishes with w^2: solve for the limit of X / w^2, which
        // gives the phase the response starts with (its amplitude is 0)
        let scale = if w > 0.0 { w * w } else { 1.0 };
        for (u, &(dy, dz)) in unb.iter().zip(&dofs) {
            // F_y = Re(P_y e^{i w t}), P_y = F e^{i s phase}; F_z: P_z = -i s F e^{i s phase}
            let p = c64::from_polar(u.me * scale, s_dir * u.phase);
            load[dy] += p;
            load[dz] += c64::new(0.0, -s_dir) * p;
        }
        let x = fe_core::analysis::harmonic_response_damped(&lin, &damping, w, &load)
            .map_err(|e| solve!("unbalance response at {rpm} rpm: {e}"))?;
        for (o, &t) in out.iter_mut().zip(&taps) {
            o.push(x[t]);
        }
        if w == 0.0 {
            zero_speed.push(out.iter().map(|o| o.len() - 1).collect::<Vec<_>>());
        }
    }
    // phase in (-180, 180], no negative zero
    let phase = |v: &c64| {
        let p = v.im.atan2(v.re) * 180.0 / PI;
        if p <= -180.0 + 1e-9 { 180.0 } else { p + 0.0 }
    };
    let rest: Vec<usize> = zero_speed.into_iter().filter_map(|v| v.first().copied()).collect();
    let probes = out
        .into_iter()
        .map(|x| {
            let phase_deg = x.iter().map(phase).collect();
            let x: Vec<c64> =
                x.iter().enumerate().map(|(k, v)| if rest.contains(&k) { c64::new(0.0, 0.0) } else { *v }).collect();
            ProbeResponse {
                re: x.iter().map(|v| v.re + 0.0).collect(),
                im: x.iter().map(|v| v.im + 0.0).collect(),
                amplitude: x.iter().map(|v| v.norm()).collect(),
                phase_deg,
            }
        })
        .collect();
    Ok(UnbalanceResponse { speeds_rpm: speeds_rpm.to_vec(), probes })
}
