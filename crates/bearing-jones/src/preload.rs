//! Preload: the axial displacement that makes a bearing carry a given axial force
//! (constant-force preload), and the closed form of a bearing under pure axial load at
//! zero speed.

use crate::{Bearing, BearingError, BearingOutput, BearingState, Defect, OperatingPoint};

/// The axial displacement `ux` (m, global x) at which `bearing` carries the axial
/// force `axial_force` (N, > 0) in its loaded direction, i.e. `force[0] =
/// axial_sign * axial_force`, the other components of the displacement being
/// `others = (uy, uz, rot_y, rot_z)`.
///
/// Safeguarded Newton on `ux` with the analytic `K_xx`, inside a bracket found by
/// expansion within the admissible displacements `|ux| <=`
/// [`Bearing::max_displacement`]; converges to `1e-9` relative in force or `1e-15 m` in
/// displacement. A force larger than the bearing carries at that displacement is an
/// error.
/// `state` and `out` are used as work space and hold the final evaluation.
pub fn solve_axial_displacement(
    bearing: &Bearing,
    axial_force: f64,
    others: [f64; 4],
    op: &OperatingPoint,
    defects: &[Defect],
    state: &mut BearingState,
    out: &mut BearingOutput,
) -> Result<f64, BearingError> {
    if !(axial_force.is_finite() && axial_force > 0.0) {
        return Err(BearingError::AxialForce { axial_force, reason: "the force must be finite and > 0" });
    }
    let s = bearing.axial_sign();
    // g(xi) = s Fx(s xi) - F, increasing in xi (xi the displacement along the loaded
    // direction); dg/dxi = K_xx.
    let eval = |xi: f64, state: &mut BearingState, out: &mut BearingOutput| -> Result<(f64, f64), BearingError> {
        let delta = [s * xi, others[0], others[1], others[2], others[3]];
        bearing.evaluate(&delta, op, defects, state, out)?;
        Ok((s * out.force[0] - axial_force, out.stiffness[0][0]))
    };
    // The admissible axial displacements (Bearing::max_displacement).
    let xmax = bearing.max_displacement();
    // Starting value: zero-speed closed form for the axial part.
    let mut xi = crate::preload::pure_axial_displacement(bearing, axial_force).unwrap_or(0.0).clamp(-xmax, xmax);
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    let step0 = 1e-6;
    let (mut g, mut dg) = eval(xi, state, out)?;
    // Expand a bracket.
    let mut width = step0;
    for _ in 0..60 {
        if g < 0.0 {
            lo = xi;
        } else {
            hi = xi;
        }
        if lo.is_finite() && hi.is_finite() {
            break;
        }
        if (g < 0.0 && xi >= xmax) || (g >= 0.0 && xi <= -xmax) {
            break;
        }
        let next = (if g < 0.0 { xi + width } else { xi - width }).clamp(-xmax, xmax);
        width *= 2.0;
        let r = eval(next, state, out)?;
        xi = next;
        g = r.0;
        dg = r.1;
    }
    if !(lo.is_finite() && hi.is_finite()) {
        let reason = if g < 0.0 {
            "more than the bearing carries at its largest admissible axial displacement (Bearing::max_displacement, A0 = (f_i + f_o - 1) D)"
        } else {
            "no bracket found"
        };
        return Err(BearingError::AxialForce { axial_force, reason });
    }
    for _ in 0..100 {
        if g.abs() <= 1e-9 * axial_force || hi - lo <= 1e-15 {
            return Ok(s * xi);
        }
        let newton = if dg > 0.0 { xi - g / dg } else { f64::NAN };
        let next = if newton.is_finite() && newton > lo && newton < hi { newton } else { 0.5 * (lo + hi) };
        let r = eval(next, state, out)?;
        xi = next;
        g = r.0;
        dg = r.1;
        if g < 0.0 {
            lo = xi;
        } else {
            hi = xi;
        }
    }
    Err(BearingError::AxialForce { axial_force, reason: "not converged in 100 iterations" })
}

/// Closed form of a bearing under a pure axial load at zero speed (no centrifugal
/// force, no gyroscopic moment): all balls load alike, both contacts lie on the line
/// of groove centres, which the axial displacement `xi` (along the loaded direction)
/// turns to `tan(alpha) = (A0 sin a0 + xi) / (A0 cos a0)`; the two Hertz contacts in
/// series give `Q = K_eff (|A| - A0)^1.5`, `K_eff = (K_i^-2/3 + K_o^-2/3)^-1.5`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PureAxial {
    /// Ball load (N).
    pub ball_load: f64,
    /// Contact angle (rad).
    pub contact_angle: f64,
    /// Axial force `Z Q sin(alpha)` (N).
    pub axial_force: f64,
    /// Axial stiffness `Z [1.5 K_eff delta^0.5 sin^2 + Q cos^2 / |A|]` (N/m).
    pub axial_stiffness: f64,
    /// Radial stiffness `Z/2 [1.5 K_eff delta^0.5 cos^2 + Q sin^2 / |A|]` (N/m).
    pub radial_stiffness: f64,
    /// Tilt stiffness `Z/2 R^2 [axial term]` (N·m/rad), `R` the inner-groove radius.
    pub tilt_stiffness: f64,
}

/// Zero-speed closed form at the axial displacement `xi` (m, along the loaded
/// direction, measured from zero-load contact).
pub fn pure_axial(bearing: &Bearing, xi: f64) -> PureAxial {
    let (ki, ko) = bearing.hertz_constants();
    let keff = (ki.powf(-2.0 / 3.0) + ko.powf(-2.0 / 3.0)).powf(-1.5);
    let a0 = bearing.a0();
    let (sa0, ca0) = bearing.contact_angle().sin_cos();
    let (a1, a2) = (a0 * sa0 + xi, a0 * ca0);
    let na = a1.hypot(a2);
    let delta = (na - a0).max(0.0);
    let q = keff * delta.powf(1.5);
    let (sa, ca) = (a1 / na, a2 / na);
    let kn = 1.5 * keff * delta.sqrt();
    let z = bearing.n_balls() as f64;
    let kaa = kn * sa * sa + q * ca * ca / na;
    let krr = kn * ca * ca + q * sa * sa / na;
    let r = bearing.inner_groove_radius();
    PureAxial {
        ball_load: q,
        contact_angle: a1.atan2(a2),
        axial_force: z * q * sa,
        axial_stiffness: z * kaa,
        radial_stiffness: 0.5 * z * krr,
        tilt_stiffness: 0.5 * z * r * r * kaa,
    }
}

/// The axial displacement (m, along the loaded direction) at which the zero-speed
/// closed form carries `axial_force` (N > 0), by Newton on [`pure_axial`].
pub fn pure_axial_displacement(bearing: &Bearing, axial_force: f64) -> Option<f64> {
    if !(axial_force > 0.0 && axial_force.is_finite()) {
        return None;
    }
    // Start from the small-angle-change estimate, then Newton (monotone, convex).
    let mut xi = 1e-6;
    let (mut lo, mut hi) = (0.0f64, f64::INFINITY);
    for _ in 0..200 {
        let p = pure_axial(bearing, xi);
        let g = p.axial_force - axial_force;
        if g.abs() <= 1e-12 * axial_force {
            return Some(xi);
        }
        if g < 0.0 {
            lo = lo.max(xi);
        } else {
            hi = hi.min(xi);
        }
        let mut next = if p.axial_stiffness > 0.0 { xi - g / p.axial_stiffness } else { f64::NAN };
        if !(next.is_finite() && next > lo && next < hi) {
            next = if hi.is_finite() { 0.5 * (lo + hi) } else { 2.0 * xi.max(1e-9) };
        }
        if (next - xi).abs() <= 1e-16 {
            return Some(next);
        }
        xi = next;
    }
    None
}
