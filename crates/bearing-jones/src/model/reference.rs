//! Test-only reference: the straightforward formulation of the per-ball solve and the
//! ring sums, as it was before the evaluation was optimised (per-ball `sin_cos` of the
//! azimuth, contact angles by `atan2`, dense `T_k^T D T_k` products, a fresh contact
//! evaluation at the converged point, plain warm start from the previous centre or a
//! cold start). The optimised [`Bearing::evaluate`] is compared against it.

use super::{BallEnv, ContactEval, Edge, M2, V2};
use crate::hertz::HertzContact;
use crate::{Bearing, Defect, OperatingPoint};
use nalgebra::SMatrix;
use std::f64::consts::PI;

/// One contact, with the contact angle by `atan2` and the raceway-extent test on it.
fn contact(hz: &HertzContact, v: V2, gap: f64, traction: f64, mu: f64, edge: &Edge) -> ContactEval {
    let dist = v.norm();
    let n = if dist > 0.0 { v / dist } else { V2::new(0.0, 1.0) };
    let delta = dist - gap;
    let alpha = n.x.atan2(n.y);
    if delta <= 0.0 || dist <= 0.0 || alpha <= edge.lo || alpha >= edge.hi {
        return ContactEval::open(dist, n);
    }
    let (s, ds) = edge.taper(alpha);
    let sd = delta.sqrt();
    let q0 = hz.stiffness * delta.powf(1.5);
    let q = s * q0;
    let t = V2::new(n.y, -n.x);
    let qv = n.transpose() * (1.5 * hz.stiffness * sd * s) + t.transpose() * (q0 * ds / dist);
    let (c, dcdq) = if traction <= mu * q { (traction, 0.0) } else { (mu * q, mu) };
    let p = M2::identity() - n * n.transpose();
    let j = M2::new(0.0, 1.0, -1.0, 0.0);
    let g = n * qv + p * (q / dist) + t * qv * dcdq + (j * p) * (c / dist);
    ContactEval { h: n * q + t * c, g, q, dist, n, qv: qv.transpose() }
}

fn residual(b: &Bearing, x: V2, a: V2, gaps: (f64, f64), env: &BallEnv) -> (V2, ContactEval, ContactEval) {
    let ci = contact(&b.hertz_inner, a - x, gaps.0, env.ti, b.traction_mu, &b.edge);
    let co = contact(&b.hertz_outer, x, gaps.1, env.to, b.traction_mu, &b.edge);
    (ci.h - co.h + V2::new(0.0, env.fc), ci, co)
}

fn cold_start(b: &Bearing, a: V2, gaps: (f64, f64), fc: f64) -> V2 {
    let na = a.norm();
    let dir = if na > 0.0 { a / na } else { V2::new(0.0, 1.0) };
    let total = na - gaps.0 - gaps.1;
    let (ki, ko) = (b.hertz_inner.stiffness, b.hertz_outer.stiffness);
    let (wi, wo) = (ki.powf(-2.0 / 3.0), ko.powf(-2.0 / 3.0));
    let delta_o = if total > 0.0 {
        total * wo / (wi + wo) + (fc / ko).powf(2.0 / 3.0)
    } else if fc > 0.0 {
        (fc / ko).powf(2.0 / 3.0)
    } else {
        total * wo / (wi + wo)
    };
    dir * (gaps.1 + delta_o)
}

/// Damped Newton: full Cartesian steps, else polar steps with backtracking.
fn newton(b: &Bearing, mut x: V2, a: V2, gaps: (f64, f64), env: &BallEnv) -> Option<V2> {
    let tol_x = 1e-13 * b.d;
    let (mut r, mut ci, mut co) = residual(b, x, a, gaps, env);
    for _ in 0..60 {
        let rn = r.norm();
        if rn <= b.force_tolerance(ci.q, co.q, env.fc) {
            return Some(x);
        }
        let g = ci.g + co.g;
        if ci.q == 0.0 && co.q == 0.0 {
            if env.fc == 0.0 {
                return Some(x);
            }
            let rho = x.norm();
            let dir = if rho > 0.0 { x / rho } else { V2::new(0.0, 1.0) };
            x = dir * (gaps.1 + (env.fc / b.hertz_outer.stiffness).powf(2.0 / 3.0));
            (r, ci, co) = residual(b, x, a, gaps, env);
            continue;
        }
        let dx = g.try_inverse()? * r;
        if dx.norm() <= tol_x {
            return Some(x + dx);
        }
        let xt = x + dx;
        let (rt, cit, cot) = residual(b, xt, a, gaps, env);
        if rt.norm() < rn * (1.0 - 1e-4) {
            (x, r, ci, co) = (xt, rt, cit, cot);
            continue;
        }
        let rho = x.norm();
        let th = x.x.atan2(x.y);
        let (sn, cs) = th.sin_cos();
        let jac = g * M2::from_columns(&[V2::new(sn, cs), V2::new(cs, -sn) * rho]);
        let st = jac.try_inverse()? * r;
        let mut step = 1.0;
        let mut accepted = false;
        for _ in 0..40 {
            let (s2, c2) = (th + step * st.y).sin_cos();
            let xt = V2::new(s2, c2) * (rho + step * st.x);
            let (rt, cit, cot) = residual(b, xt, a, gaps, env);
            if rt.norm() < rn * (1.0 - 1e-4 * step) {
                (x, r, ci, co) = (xt, rt, cit, cot);
                accepted = true;
                break;
            }
            step *= 0.5;
        }
        if !accepted {
            return None;
        }
    }
    None
}

/// Reference ring forces and tangent `(force, stiffness, per-ball (q_i, q_o, a_i, a_o))`
/// from cold starts (`None` if a ball's Newton fails: choose states where it does not).
#[allow(clippy::type_complexity)]
pub(crate) fn evaluate(
    b: &Bearing,
    delta: &[f64; 5],
    op: &OperatingPoint,
    defects: &[Defect],
) -> Option<([f64; 5], [[f64; 5]; 5], Vec<[f64; 4]>)> {
    let env = b.env(op.shaft_speed);
    let mut force = [0.0; 5];
    let mut kmat = SMatrix::<f64, 5, 5>::zeros();
    let mut balls = Vec::new();
    let s = b.sign;
    let rg = b.r_groove_inner;
    let (sa0, ca0) = b.alpha0.sin_cos();
    for k in 0..b.z {
        let phi = op.cage_angle + 2.0 * PI * k as f64 / b.z as f64;
        let (sp, cp) = phi.sin_cos();
        let ta = [s, 0.0, 0.0, s * rg * sp, -s * rg * cp];
        let tr = [0.0, cp, sp, 0.0, 0.0];
        let (mut ua, mut ur) = (0.0, 0.0);
        for j in 0..5 {
            ua += ta[j] * delta[j];
            ur += tr[j] * delta[j];
        }
        let a = V2::new(b.a0 * sa0 + ua, b.a0 * ca0 + ur);
        let (dsi, dso) = b.defect_offsets(phi, op.shaft_angle, defects);
        let gaps = (b.gi + dsi, b.go + dso);
        let x = newton(b, cold_start(b, a, gaps, env.fc), a, gaps, &env)?;
        let (_, ci, co) = residual(b, x, a, gaps, &env);
        let dfda = if ci.q > 0.0 && co.q > 0.0 {
            (ci.g + co.g).try_inverse().map_or(M2::zeros(), |inv| ci.g * inv * co.g)
        } else {
            M2::zeros()
        };
        for i in 0..5 {
            force[i] += ta[i] * ci.h.x + tr[i] * ci.h.y;
            for j in 0..5 {
                kmat[(i, j)] += ta[i] * (dfda[(0, 0)] * ta[j] + dfda[(0, 1)] * tr[j])
                    + tr[i] * (dfda[(1, 0)] * ta[j] + dfda[(1, 1)] * tr[j]);
            }
        }
        let ao = if co.q > 0.0 || co.dist > 0.0 { co.n.x.atan2(co.n.y) } else { b.alpha0 };
        let ai = if ci.dist > 0.0 { ci.n.x.atan2(ci.n.y) } else { b.alpha0 };
        balls.push([ci.q, co.q, ai, ao]);
    }
    let mut stiffness = [[0.0; 5]; 5];
    for i in 0..5 {
        for j in 0..5 {
            stiffness[i][j] = kmat[(i, j)];
        }
    }
    Some((force, stiffness, balls))
}
