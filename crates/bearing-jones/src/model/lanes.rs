//! The warm-started per-ball solve of [`Bearing::evaluate`] as structure-of-arrays
//! arithmetic over a group of [`W`] balls, written so that the compiler vectorises it.
//!
//! A warm-started ball almost always takes the same path: both contacts loaded and on
//! the untapered part of their raceways, full Newton steps from the predicted centre,
//! the force tolerance met at the second or third evaluation. [`Bearing::warm_lanes`] takes that
//! path for all balls of a group at once, with no branch per ball: every quantity is an
//! array over the group, every test a mask. The operations are those of
//! [`Bearing::contact`], [`Bearing::residual`] and [`Bearing::newton_step`] in the same
//! order, and Rust never fuses or reorders floating-point operations, so a ball that
//! completes the path has the very bits the scalar solve gives it (the test
//! `lanes_agree_bitwise_with_scalar` compares the two). A ball that leaves the path
//! anywhere (an open or tapered contact, the full step not accepted, the tolerance not
//! met after three evaluations, a singular Jacobian, contacts that the carry-along of a
//! step below 1e-13 D would change too much) is left untouched for the scalar solve,
//! which starts it afresh.
//!
//! The arithmetic runs on the widest vector unit the processor has (AVX2 and FMA where
//! present, through `pulp`'s safe runtime dispatch); FMA is never contracted into the
//! code by the compiler, so the results do not depend on the dispatch either.

use super::{BallEnv, Bearing, BearingState, ContactEval, Edge, M2, V2};
use crate::hertz::HertzContact;

/// Balls per group.
pub(super) const W: usize = 8;

type A = [f64; W];

/// One contact of every ball of a group (see [`ContactEval`]), and whether it is on
/// the fast path (loaded, untapered).
#[derive(Clone, Copy)]
struct Contacts {
    hx: A,
    hy: A,
    g00: A,
    g01: A,
    g10: A,
    g11: A,
    q: A,
    dist: A,
    nx: A,
    ny: A,
    qvx: A,
    qvy: A,
    ok: [bool; W],
}

impl Contacts {
    const ZERO: Contacts = Contacts {
        hx: [0.0; W],
        hy: [0.0; W],
        g00: [0.0; W],
        g01: [0.0; W],
        g10: [0.0; W],
        g11: [0.0; W],
        q: [0.0; W],
        dist: [0.0; W],
        nx: [0.0; W],
        ny: [0.0; W],
        qvx: [0.0; W],
        qvy: [0.0; W],
        ok: [false; W],
    };

    /// Ball `j`'s contact as the scalar solve stores it.
    #[inline(always)]
    fn lane(&self, j: usize) -> ContactEval {
        ContactEval {
            h: V2::new(self.hx[j], self.hy[j]),
            g: M2::new(self.g00[j], self.g01[j], self.g10[j], self.g11[j]),
            q: self.q[j],
            dist: self.dist[j],
            n: V2::new(self.nx[j], self.ny[j]),
            qv: V2::new(self.qvx[j], self.qvy[j]),
        }
    }
}

/// [`Bearing::contact`] on the untapered, loaded branch for every ball of a group: `v`
/// per ball, the same `gap`s per ball, constant `traction` and `mu`. `ok` is false where
/// the scalar contact would take another branch (open, zero distance, off the
/// untapered interior), and there the values are meaningless.
#[inline(always)]
fn contacts(hz: &HertzContact, vx: &A, vy: &A, gap: &A, traction: f64, mu: f64, edge: &Edge) -> Contacts {
    let k = hz.stiffness;
    let (sa, ca) = edge.in_lo;
    let (sb, cb) = edge.in_hi;
    let mut c = Contacts::ZERO;
    for j in 0..W {
        let (x, y) = (vx[j], vy[j]);
        let dist = (0.0 + (x * x + y * y)).sqrt();
        let inv_dist = 1.0 / dist;
        let (nx, ny) = (x * inv_dist, y * inv_dist);
        let delta = dist - gap[j];
        let interior = (nx * ca - ny * sa > 0.0) & (sb * ny - cb * nx > 0.0);
        c.ok[j] = (delta > 0.0) & (dist > 0.0) & interior;
        // a negative deflection (masked out) must not make a NaN that costs time
        let sd = delta.max(0.0).sqrt();
        let q0 = k * delta * sd;
        // the taper is 1 on this branch: q = 1 * q0, and its derivative term is zero
        let q = 1.0 * q0;
        let (tx, ty) = (ny, -nx);
        let a = 1.5 * k * sd * 1.0;
        let b = q0 * 0.0 * inv_dist;
        let (qvx, qvy) = (nx * a + tx * b, ny * a + ty * b);
        // the scalar test `traction <= mu q` (false for a NaN, as here)
        let free = traction <= mu * q;
        let cc = if free { traction } else { mu * q };
        let dcdq = if free { 0.0 } else { mu };
        let (qd, cd) = (q * inv_dist, cc * inv_dist);
        let (wx, wy) = (nx + tx * dcdq, ny + ty * dcdq);
        let (xx, xy, yy) = (nx * nx, nx * ny, ny * ny);
        c.g00[j] = wx * qvx + qd * yy - cd * xy;
        c.g01[j] = wx * qvy - qd * xy + cd * xx;
        c.g10[j] = wy * qvx - qd * xy - cd * yy;
        c.g11[j] = wy * qvy + qd * xx + cd * xy;
        c.hx[j] = nx * q + tx * cc;
        c.hy[j] = ny * q + ty * cc;
        c.q[j] = q;
        c.dist[j] = dist;
        c.nx[j] = nx;
        c.ny[j] = ny;
        c.qvx[j] = qvx;
        c.qvy[j] = qvy;
    }
    c
}

/// The residual `R = h_i(A - X) - h_o(X) + F_c e_r` ([`Bearing::residual`] at scale 1)
/// and the two contacts of every ball of a group.
#[inline(always)]
fn residuals(b: &Bearing, x: &(A, A), a: &(A, A), gaps: &(A, A), env: &BallEnv) -> ((A, A), Contacts, Contacts) {
    let (mut vx, mut vy) = ([0.0; W], [0.0; W]);
    for j in 0..W {
        vx[j] = a.0[j] - x.0[j];
        vy[j] = a.1[j] - x.1[j];
    }
    let ci = contacts(&b.hertz_inner, &vx, &vy, &gaps.0, env.ti * 1.0, b.traction_mu, &b.edge);
    let co = contacts(&b.hertz_outer, &x.0, &x.1, &gaps.1, env.to * 1.0, b.traction_mu, &b.edge);
    let (mut rx, mut ry) = ([0.0; W], [0.0; W]);
    let fc = env.fc * 1.0;
    for j in 0..W {
        rx[j] = ci.hx[j] - co.hx[j] + 0.0;
        ry[j] = ci.hy[j] - co.hy[j] + fc;
    }
    ((rx, ry), ci, co)
}

/// The arithmetic of a group, run under the dispatched instruction set (inputs and
/// output by reference: the arrays are not moved across the dispatch).
struct Kernel<'a> {
    input: &'a Input<'a>,
    out: &'a mut Outcome,
}

/// The inputs of a group's fast path.
struct Input<'a> {
    bearing: &'a Bearing,
    env: &'a BallEnv,
    delta: &'a [f64; 5],
    /// `(sin, cos)` of the cage angle.
    cage: (f64, f64),
    /// Per ball (padding lanes copy a real one): the pitch angle's sine and cosine, the
    /// last solution, its groove centre and sensitivity, and the gaps.
    pitch: (A, A),
    x_last: (A, A),
    a_last: (A, A),
    sens_last: [A; 4],
    gaps: (A, A),
    /// The cage angle (rad) and the balls' indices.
    cage_angle: f64,
    index: A,
}

/// What a group's fast path produced, per ball: the Newton iterations it took (0: it
/// left the path, and nothing else is meaningful), the `(sin, cos)` of its azimuth, the
/// groove centre `A`, the centre `X` and its two contacts, and, from `(G_i + G_o)^-1` at
/// the solution, `dF/dA = G_i (G_i + G_o)^-1 G_o` and `dX/dA = (G_i + G_o)^-1 G_i`
/// (row-major), as [`Bearing::finish_ball`] computes them (zero where it does).
pub(super) struct Outcome {
    pub iters: [usize; W],
    /// Azimuth (rad), wrapped to `[0, 2 pi)` as [`super::wrap_2pi`] does.
    pub azimuth: A,
    pub sp: A,
    pub cp: A,
    pub a: (A, A),
    pub x: (A, A),
    ci: Contacts,
    co: Contacts,
    pub dfda: [A; 4],
    pub sens: [A; 4],
}

impl Outcome {
    /// An outcome to be filled by [`Bearing::warm_chunk`].
    pub const ZERO: Outcome = Outcome {
        iters: [0; W],
        azimuth: [0.0; W],
        sp: [0.0; W],
        cp: [0.0; W],
        a: ([0.0; W], [0.0; W]),
        x: ([0.0; W], [0.0; W]),
        ci: Contacts::ZERO,
        co: Contacts::ZERO,
        dfda: [[0.0; W]; 4],
        sens: [[0.0; W]; 4],
    };

    /// Ball `j`'s contacts (inner, outer).
    #[inline(always)]
    pub fn contacts(&self, j: usize) -> (ContactEval, ContactEval) {
        (self.ci.lane(j), self.co.lane(j))
    }
}

/// Evaluations of the fast path: the predicted start, the full step from it, and the
/// next full step (where the scalar solve goes on with [`Bearing::newton`] from the
/// second step's trial point, accepting it without a decrease test).
const EVALUATIONS: usize = 3;

/// Ball `j`'s `(G_i + G_o)^-1` (row-major) as [`super::inverse2`] computes it, with the
/// determinant (the entries are meaningless where it is zero).
#[inline(always)]
fn inverse_lane(ci: &Contacts, co: &Contacts, j: usize) -> (f64, [f64; 4]) {
    let (m11, m12) = (ci.g00[j] + co.g00[j], ci.g01[j] + co.g01[j]);
    let (m21, m22) = (ci.g10[j] + co.g10[j], ci.g11[j] + co.g11[j]);
    let det = m11 * m22 - m21 * m12;
    let rd = 1.0 / det;
    (det, [m22 * rd, -m12 * rd, -m21 * rd, m11 * rd])
}

/// `c = a b` of 2x2 matrices stored as row-major arrays over the group (nalgebra's
/// order of operations).
#[inline(always)]
fn mul2(a: &[A; 4], b: &[A; 4]) -> [A; 4] {
    let mut c = [[0.0; W]; 4];
    for j in 0..W {
        c[0][j] = a[0][j] * b[0][j] + a[1][j] * b[2][j];
        c[1][j] = a[0][j] * b[1][j] + a[1][j] * b[3][j];
        c[2][j] = a[2][j] * b[0][j] + a[3][j] * b[2][j];
        c[3][j] = a[2][j] * b[1][j] + a[3][j] * b[3][j];
    }
    c
}

impl pulp::WithSimd for Kernel<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        let &Input {
            bearing: b,
            env,
            delta,
            cage,
            ref pitch,
            ref x_last,
            ref a_last,
            ref sens_last,
            ref gaps,
            cage_angle,
            ref index,
        } = self.input;
        // the frame of every ball ([`Bearing::frame`]) and its predicted centre, the
        // last solution moved by dX/dA (A - A_last) ([`Bearing::evaluate`])
        let (mut sp, mut cp) = ([0.0; W], [0.0; W]);
        let mut a = ([0.0; W], [0.0; W]);
        let mut x = ([0.0; W], [0.0; W]);
        let s = b.sign;
        let srg = s * b.r_groove_inner;
        for j in 0..W {
            let (sy, cy) = (pitch.0[j], pitch.1[j]);
            let (sx, cx) = cage;
            (sp[j], cp[j]) = (sx * cy + cx * sy, cx * cy - sx * sy);
            let (ta3, ta4) = (srg * sp[j], -srg * cp[j]);
            let ua = s * delta[0] + ta3 * delta[3] + ta4 * delta[4];
            let ur = cp[j] * delta[1] + sp[j] * delta[2];
            a.0[j] = b.a_nominal[0] + ua;
            a.1[j] = b.a_nominal[1] + ur;
            let (da0, da1) = (a.0[j] - a_last.0[j], a.1[j] - a_last.1[j]);
            x.0[j] = x_last.0[j] + sens_last[0][j] * da0 + sens_last[1][j] * da1;
            x.1[j] = x_last.1[j] + sens_last[2][j] * da0 + sens_last[3][j] * da1;
        }
        let fc = env.fc * 1.0;
        let ftol = 1e-13 * b.force_scale;
        let step_tol = (1e-13 * b.d).powi(2);
        let accept = (1.0 - 1e-4f64).powi(2);
        let mut active = [true; W];
        let mut rn2 = [0.0; W];
        // the solution is built in place: all lanes from the first evaluation, then
        // each lane's from the evaluation it converged at
        let out = self.out;
        out.iters = [0; W];
        for e in 0..EVALUATIONS {
            let (r, ci, co) = residuals(b, &x, &a, gaps, env);
            let (mut done, mut go_on, mut carry) = ([false; W], [false; W], [false; W]);
            let (mut nx, mut ny) = (x.0, x.1);
            let (mut sx, mut sy) = ([0.0; W], [0.0; W]);
            for j in 0..W {
                let (rx, ry) = (r.0[j], r.1[j]);
                let r2 = 0.0 + (rx * rx + ry * ry);
                let tol = ftol.min(1e-11 * (ci.q[j] + co.q[j] + fc));
                // the second evaluation is the trial of a full step: accepted if it
                // reduces the residual (the third starts `newton` from the next trial)
                let accepted = e != 1 || r2 < rn2[j] * accept;
                let ok = active[j] & ci.ok[j] & co.ok[j] & accepted;
                done[j] = ok & (r2 <= tol * tol);
                // the full Newton step dX = (G_i + G_o)^-1 R
                let (det, [i11, i12, i21, i22]) = inverse_lane(&ci, &co, j);
                let (dx, dy) = (i11 * rx + i12 * ry, i21 * rx + i22 * ry);
                let big = 0.0 + (dx * dx + dy * dy) > step_tol;
                // (the scalar solve moves a ball with both loads zero onto the outer race)
                let loaded = !((ci.q[j] == 0.0) & (co.q[j] == 0.0));
                go_on[j] = ok & !done[j] & loaded & (det != 0.0) & big;
                // a step below 1e-13 D: the contacts carried to the corrected centre
                carry[j] = ok & !done[j] & (ci.q[j] > 0.0) & (co.q[j] > 0.0) & (det != 0.0) & !big;
                nx[j] = x.0[j] + dx;
                ny[j] = x.1[j] + dy;
                (sx[j], sy[j]) = (dx, dy);
                rn2[j] = r2;
                if done[j] {
                    out.iters[j] = e + 1;
                }
            }
            if e == 0 {
                (out.x, out.ci, out.co) = (x, ci, co);
            } else if done.iter().any(|&d| d) {
                for j in 0..W {
                    if done[j] {
                        (out.x.0[j], out.x.1[j]) = (x.0[j], x.1[j]);
                        copy_lane(&mut out.ci, &ci, j);
                        copy_lane(&mut out.co, &co, j);
                    }
                }
            }
            // the carried contacts, kept where neither load changes by more than 1e-6
            // of itself (else the scalar solve evaluates them anew)
            if carry.iter().any(|&c| c) {
                let (from_i, from_o) = if e == 0 { (&out.ci, &out.co) } else { (&ci, &co) };
                let (si, so) = (shifted(from_i, j_neg(&sx), j_neg(&sy)), shifted(from_o, sx, sy));
                for j in 0..W {
                    let small = ((from_i.q[j] - si.q[j]).abs() <= 1e-6 * from_i.q[j])
                        & ((from_o.q[j] - so.q[j]).abs() <= 1e-6 * from_o.q[j]);
                    carry[j] &= small;
                }
                for j in 0..W {
                    if carry[j] {
                        out.iters[j] = e + 1;
                        (out.x.0[j], out.x.1[j]) = (nx[j], ny[j]);
                        if e > 0 {
                            // the Jacobians and load derivatives of this evaluation
                            copy_lane(&mut out.ci, &ci, j);
                            copy_lane(&mut out.co, &co, j);
                        }
                        si.store(&mut out.ci, j);
                        so.store(&mut out.co, j);
                    }
                }
            }
            if !go_on.iter().any(|&g| g) {
                break;
            }
            active = go_on;
            x = (nx, ny);
        }
        let (ci, co) = (&out.ci, &out.co);
        // [`Bearing::finish_ball`]'s inverse, dF/dA and dX/dA at the solution
        let mut inv = [[0.0; W]; 4];
        let mut inv_ok = [false; W];
        let gi = [ci.g00, ci.g01, ci.g10, ci.g11];
        let go = [co.g00, co.g01, co.g10, co.g11];
        for j in 0..W {
            let (det, e) = inverse_lane(ci, co, j);
            inv_ok[j] = det != 0.0;
            (inv[0][j], inv[1][j], inv[2][j], inv[3][j]) = (e[0], e[1], e[2], e[3]);
        }
        let mut dfda = mul2(&mul2(&gi, &inv), &go);
        let mut sens = mul2(&inv, &gi);
        for j in 0..W {
            let both = (ci.q[j] > 0.0) & (co.q[j] > 0.0) & inv_ok[j];
            for c in 0..4 {
                if !both {
                    dfda[c][j] = 0.0;
                }
                if !inv_ok[j] {
                    sens[c][j] = 0.0;
                }
            }
        }
        // the azimuth phi = cage angle + 2 pi k / Z, wrapped
        let mut azimuth = [0.0; W];
        let tau = 2.0 * std::f64::consts::PI;
        for j in 0..W {
            let phi = cage_angle + 2.0 * std::f64::consts::PI * index[j] / b.z as f64;
            let w = phi - tau * (phi / tau).floor();
            azimuth[j] = if w >= tau || w < 0.0 { 0.0 } else { w };
        }
        (out.azimuth, out.sp, out.cp, out.a, out.dfda, out.sens) = (azimuth, sp, cp, a, dfda, sens);
    }
}

/// What [`Bearing::shifted`] changes of a group's loaded contacts: `h`, `Q`, the
/// distance and the normal, the Jacobians kept.
struct Shifted {
    hx: A,
    hy: A,
    q: A,
    dist: A,
    nx: A,
    ny: A,
}

impl Shifted {
    /// Writes lane `j` into `c`.
    #[inline(always)]
    fn store(&self, c: &mut Contacts, j: usize) {
        (c.hx[j], c.hy[j], c.q[j], c.dist[j], c.nx[j], c.ny[j]) =
            (self.hx[j], self.hy[j], self.q[j], self.dist[j], self.nx[j], self.ny[j]);
    }
}

/// `-v` per lane.
#[inline(always)]
fn j_neg(v: &A) -> A {
    v.map(|x| -x)
}

/// [`Bearing::shifted`] for every ball of a group (loaded contacts): the contacts moved
/// by `(dvx, dvy)` to first order.
#[inline(always)]
fn shifted(c: &Contacts, dvx: A, dvy: A) -> Shifted {
    let mut s = Shifted { hx: [0.0; W], hy: [0.0; W], q: [0.0; W], dist: [0.0; W], nx: [0.0; W], ny: [0.0; W] };
    for j in 0..W {
        let (dx, dy) = (dvx[j], dvy[j]);
        let along = c.nx[j] * dx + c.ny[j] * dy;
        s.nx[j] = c.nx[j] + (dx - c.nx[j] * along) / c.dist[j];
        s.ny[j] = c.ny[j] + (dy - c.ny[j] * along) / c.dist[j];
        s.hx[j] = c.hx[j] + (c.g00[j] * dx + c.g01[j] * dy);
        s.hy[j] = c.hy[j] + (c.g10[j] * dx + c.g11[j] * dy);
        s.q[j] = c.q[j] + (c.qvx[j] * dx + c.qvy[j] * dy);
        s.dist[j] = c.dist[j] + along;
    }
    s
}

/// Lane `j` of `from` into `into`.
#[inline(always)]
fn copy_lane(into: &mut Contacts, from: &Contacts, j: usize) {
    macro_rules! cp {
        ($($f:ident),*) => {$( into.$f[j] = from.$f[j]; )*};
    }
    cp!(hx, hy, g00, g01, g10, g11, q, dist, nx, ny, qvx, qvy);
    into.ok[j] = from.ok[j];
}

#[cfg(test)]
thread_local! {
    /// Test switch: `false` sends every ball of this thread's evaluations through the
    /// scalar solve.
    pub(crate) static FAST: std::cell::Cell<bool> = const { std::cell::Cell::new(true) };
    /// Test counter: balls this thread's evaluations completed on the fast path.
    pub(crate) static FAST_BALLS: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// Whether [`Bearing::evaluate`] takes the fast path (always, but for tests).
#[inline(always)]
pub(super) fn enabled() -> bool {
    #[cfg(test)]
    return FAST.with(|f| f.get());
    #[cfg(not(test))]
    true
}

impl Bearing {
    /// The fast path (see the module documentation) for balls `k0 .. k0 + m` (at most
    /// [`W`]), every one warm-started (`state` holds its last solution). `gaps`: the
    /// balls' contact gaps. The caller stores the balls that completed it
    /// (`iters[j] > 0`) and solves the others.
    pub(super) fn warm_chunk(
        &self,
        k0: usize,
        m: usize,
        delta: &[f64; 5],
        op_cage: (f64, (f64, f64)),
        gaps: &[(f64, f64); W],
        env: &BallEnv,
        state: &BearingState,
        out: &mut Outcome,
    ) {
        debug_assert!((1..=W).contains(&m) && k0 + m <= self.z);
        let (cage_angle, cage) = op_cage;
        let mut k = Input {
            bearing: self,
            env,
            delta,
            cage,
            pitch: ([0.0; W], [0.0; W]),
            x_last: ([0.0; W], [0.0; W]),
            a_last: ([0.0; W], [0.0; W]),
            sens_last: [[0.0; W]; 4],
            gaps: ([0.0; W], [0.0; W]),
            cage_angle,
            index: [0.0; W],
        };
        for j in 0..W {
            // padding lanes repeat the first ball: valid numbers, results unused
            let (i, jj) = if j < m { (k0 + j, j) } else { (k0, 0) };
            (k.pitch.0[j], k.pitch.1[j]) = state.pitch[i];
            [k.x_last.0[j], k.x_last.1[j]] = state.x[i];
            [k.a_last.0[j], k.a_last.1[j]] = state.a[i];
            let sn = state.sens[i];
            for c in 0..4 {
                k.sens_last[c][j] = sn[c];
            }
            (k.gaps.0[j], k.gaps.1[j]) = gaps[jj];
            k.index[j] = i as f64;
        }
        pulp::Arch::new().dispatch(Kernel { input: &k, out });
        out.iters[m..].iter_mut().for_each(|i| *i = 0);
        #[cfg(test)]
        FAST_BALLS.with(|c| c.set(c.get() + out.iters.iter().filter(|&&i| i > 0).count()));
    }
}
