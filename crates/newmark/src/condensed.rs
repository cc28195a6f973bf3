//! The exact Newton solve of the condensed nonlinear system `y + s S f(y, t) = y0`,
//! shared by the sparse [`crate::Integrator`] and the dense [`crate::DenseIntegrator`]:
//! both reduce a step to it once the linear part has been solved for `y0`.

use crate::dense::{gemv, lu_in_place, lu_solve, norm2};
use crate::{NewmarkError, NewtonOptions, Nonlinearity, StepInfo};

/// Number of halvings of the Newton step tried by the backtracking line search.
const MAX_BACKTRACKS: usize = 10;
/// Sufficient-decrease constant of the line search: accept `lambda` when
/// `||r(y + lambda dy)|| <= (1 - C lambda) ||r(y)||`.
const ARMIJO: f64 = 1e-4;

/// Number of past steps whose departures of the force from its linearisation the
/// predictor extrapolates (by the polynomial through them). Measured on the paper's
/// cases over 50 ms (Newton iterations per step; healthy, outer-race, inner-race):
/// none 1.21 / 1.97 / 1.99, one 1.00 / 1.59 / 1.76, two 1.00 / 1.23 / 1.29, three
/// 1.00 / 1.10 / 1.15, four 1.00 / 1.08 / 1.11 (kept at three: each order amplifies the
/// round-off and the kinks of the force, where a ball enters a defect, more).
pub(crate) const EXTRAPOLATION_ORDER: usize = 3;

/// `(-1)^j C(k, j + 1)`: the weight of the `j`-th newest of `k` equally spaced values in
/// their polynomial extrapolation one step ahead.
fn extrapolation_weight(k: usize, j: usize) -> f64 {
    let mut c = 1.0;
    for i in 0..j + 1 {
        c = c * (k - i) as f64 / (i + 1) as f64;
    }
    if j.is_multiple_of(2) { c } else { -c }
}

fn first_non_finite(x: &[f64]) -> bool {
    x.iter().any(|v| !v.is_finite())
}

/// The condensed compliance `S` (m x m, column-major), the HHT weight `s`, and every
/// m-vector and m x m buffer of the Newton iteration (no allocation per step).
#[derive(Clone, Debug)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Condensed {
    pub(crate) m: usize,
    pub(crate) s: f64,
    /// `S = T K_hat^{-1} T^T`, column-major m x m.
    pub(crate) s_mat: Vec<f64>,
    /// The linear predictor `y0 = T K_hat^{-1} F_hat` of the step (set by the caller).
    pub(crate) y0: Vec<f64>,
    /// The converged iterate, its force and Jacobian.
    pub(crate) y: Vec<f64>,
    pub(crate) f: Vec<f64>,
    pub(crate) jac: Vec<f64>,
    y_try: Vec<f64>,
    f_try: Vec<f64>,
    jac_try: Vec<f64>,
    r: Vec<f64>,
    r_try: Vec<f64>,
    dy: Vec<f64>,
    g: Vec<f64>,
    piv: Vec<usize>,
    /// The previous call's inputs `(y_{n-1}, f_{n-1}, J_{n-1})`, and whether it succeeded
    /// (then `y`, `f` are its outputs), for the predictor's extrapolation.
    hist_y: Vec<f64>,
    hist_f: Vec<f64>,
    hist_jac: Vec<f64>,
    hist_ok: bool,
    /// The extrapolated departure of the force from its linearisation.
    e: Vec<f64>,
    /// The last departures, newest first (`EXTRAPOLATION_ORDER` blocks of m), and how
    /// many are valid.
    departures: Vec<f64>,
    n_departures: usize,
}

/// The condensed Newton's state of an integrator ([`crate::Integrator::newton_history`]):
/// serialisable with the `serde` feature, opaque otherwise.
pub type NewtonHistory = Condensed;

impl Condensed {
    /// Replaces this state by `h`, taken from an integrator of the same system.
    pub(crate) fn restore(&mut self, h: Condensed) -> Result<(), crate::NewmarkError> {
        if h.m != self.m {
            return Err(crate::NewmarkError::Dimension { what: "newton history", expected: self.m, got: h.m });
        }
        if h.s.to_bits() != self.s.to_bits() || h.s_mat != self.s_mat {
            return Err(crate::NewmarkError::InvalidParameter {
                name: "newton history",
                value: h.s,
                reason: "taken from an integrator of another system (its condensed matrix differs)",
            });
        }
        *self = h;
        Ok(())
    }

    pub(crate) fn new(s_mat: Vec<f64>, m: usize, s: f64) -> Self {
        debug_assert_eq!(s_mat.len(), m * m);
        let mm = m * m;
        Condensed {
            m,
            s,
            s_mat,
            y0: vec![0.0; m],
            y: vec![0.0; m],
            f: vec![0.0; m],
            jac: vec![0.0; mm],
            y_try: vec![0.0; m],
            f_try: vec![0.0; m],
            jac_try: vec![0.0; mm],
            r: vec![0.0; m],
            r_try: vec![0.0; m],
            dy: vec![0.0; m],
            g: vec![0.0; mm],
            piv: vec![0; m],
            hist_y: vec![0.0; m],
            hist_f: vec![0.0; m],
            hist_jac: vec![0.0; mm],
            hist_ok: false,
            e: vec![0.0; m],
            departures: vec![0.0; EXTRAPOLATION_ORDER * m],
            n_departures: 0,
        }
    }

    /// `out = y + s S f - y0`.
    fn residual(s_mat: &[f64], m: usize, s: f64, y: &[f64], f: &[f64], y0: &[f64], out: &mut [f64]) {
        for i in 0..m {
            out[i] = y[i] - y0[i];
        }
        gemv(s_mat, m, m, s, f, 1.0, out);
    }

    /// `g = I + s S J`.
    fn newton_matrix(s_mat: &[f64], m: usize, s: f64, jac: &[f64], g: &mut [f64]) {
        for j in 0..m {
            let col = &mut g[j * m..(j + 1) * m];
            gemv(s_mat, m, m, s, &jac[j * m..(j + 1) * m], 0.0, col);
            col[j] += 1.0;
        }
    }

    fn eval_into<N: Nonlinearity + ?Sized>(
        nl: &mut N,
        t1: f64,
        y: &[f64],
        f: &mut [f64],
        jac: &mut [f64],
    ) -> Result<(), NewmarkError> {
        f.iter_mut().for_each(|v| *v = 0.0);
        jac.iter_mut().for_each(|v| *v = 0.0);
        nl.eval(t1, y, f, jac).map_err(|source| NewmarkError::Nonlinearity { time: t1, source })?;
        if first_non_finite(f) {
            return Err(NewmarkError::NonFinite { time: t1, quantity: "f_nl" });
        }
        if first_non_finite(jac) {
            return Err(NewmarkError::NonFinite { time: t1, quantity: "jacobian" });
        }
        Ok(())
    }

    /// Solves `y + s S f(y, t1) = y0` into `self.y`, `self.f`, `self.jac`, starting from
    /// the predictor linearised at the previous step's `(y_n, f_n, J_n)`, with a
    /// backtracking line search on `||r||`.
    pub(crate) fn solve<N: Nonlinearity + ?Sized>(
        &mut self,
        (y_n, f_n, jac_n): (&[f64], &[f64], &[f64]),
        t1: f64,
        nl: &mut N,
        opts: &NewtonOptions,
        info: &mut StepInfo,
    ) -> Result<(), NewmarkError> {
        let m = self.m;
        let s = self.s;
        let thresh = opts.tol * norm2(&self.y0) + opts.abs_tol;

        // predictor: one Newton step from (y_n, f_n, J_n) of the previous step, on the
        // force linearised there plus the departure from its linearisation that the last
        // step showed, e = f_n - f_{n-1} - J_{n-1} (y_n - y_{n-1}) (the explicit time
        // dependence and the curvature along the path, extrapolated at constant rate)
        self.extrapolate(y_n, f_n, jac_n);
        for i in 0..m {
            self.f_try[i] = f_n[i] + self.e[i];
        }
        self.y.copy_from_slice(y_n);
        Self::residual(&self.s_mat, m, s, y_n, &self.f_try, &self.y0, &mut self.r);
        Self::newton_matrix(&self.s_mat, m, s, jac_n, &mut self.g);
        if let Err(pivot) = lu_in_place(&mut self.g, m, &mut self.piv) {
            return Err(NewmarkError::SingularJacobian { time: t1, iteration: 0, pivot });
        }
        for i in 0..m {
            self.dy[i] = -self.r[i];
        }
        lu_solve(&self.g, m, &self.piv, &mut self.dy);
        for i in 0..m {
            self.y[i] += self.dy[i];
        }
        Self::eval_into(nl, t1, &self.y, &mut self.f, &mut self.jac)?;
        info.evaluations += 1;
        info.iterations = 1;
        Self::residual(&self.s_mat, m, s, &self.y, &self.f, &self.y0, &mut self.r);
        let mut rn = norm2(&self.r);

        while rn.is_nan() || rn > thresh {
            if !rn.is_finite() {
                return Err(NewmarkError::NonFinite { time: t1, quantity: "residual" });
            }
            if info.iterations >= opts.max_iter {
                return Err(NewmarkError::NonConvergence { time: t1, iteration: info.iterations, residual: rn });
            }
            Self::newton_matrix(&self.s_mat, m, s, &self.jac, &mut self.g);
            if let Err(pivot) = lu_in_place(&mut self.g, m, &mut self.piv) {
                return Err(NewmarkError::SingularJacobian { time: t1, iteration: info.iterations, pivot });
            }
            for i in 0..m {
                self.dy[i] = -self.r[i];
            }
            lu_solve(&self.g, m, &self.piv, &mut self.dy);
            // backtracking line search on ||r||
            let mut lambda = 1.0;
            let mut backtracks = 0;
            let rn_try = loop {
                for i in 0..m {
                    self.y_try[i] = self.y[i] + lambda * self.dy[i];
                }
                Self::eval_into(nl, t1, &self.y_try, &mut self.f_try, &mut self.jac_try)?;
                info.evaluations += 1;
                Self::residual(&self.s_mat, m, s, &self.y_try, &self.f_try, &self.y0, &mut self.r_try);
                let rt = norm2(&self.r_try);
                if rt <= (1.0 - ARMIJO * lambda) * rn || backtracks == MAX_BACKTRACKS {
                    break rt;
                }
                lambda *= 0.5;
                backtracks += 1;
            };
            std::mem::swap(&mut self.y, &mut self.y_try);
            std::mem::swap(&mut self.f, &mut self.f_try);
            std::mem::swap(&mut self.jac, &mut self.jac_try);
            std::mem::swap(&mut self.r, &mut self.r_try);
            rn = rn_try;
            info.iterations += 1;
        }
        info.residual = rn;
        self.hist_ok = true;
        Ok(())
    }

    /// Sets `e`, the extrapolated departure of the force from its linearisation, from the
    /// previous calls (zero unless the last one succeeded and its outputs are this call's
    /// inputs, i.e. the steps are consecutive), and records this call's inputs.
    fn extrapolate(&mut self, y_n: &[f64], f_n: &[f64], jac_n: &[f64]) {
        let m = self.m;
        if self.hist_ok && self.y == y_n && self.f == f_n {
            // the departure of this step: d_n = f_n - f_{n-1} - J_{n-1} (y_n - y_{n-1})
            for i in 0..m {
                self.dy[i] = y_n[i] - self.hist_y[i];
                self.e[i] = f_n[i] - self.hist_f[i];
            }
            gemv(&self.hist_jac, m, m, -1.0, &self.dy, 1.0, &mut self.e);
            self.departures.copy_within(0..(EXTRAPOLATION_ORDER - 1) * m, m);
            self.departures[..m].copy_from_slice(&self.e);
            self.n_departures = (self.n_departures + 1).min(EXTRAPOLATION_ORDER);
            let k = self.n_departures;
            self.e.iter_mut().for_each(|v| *v = 0.0);
            for j in 0..k {
                let w = extrapolation_weight(k, j);
                for i in 0..m {
                    self.e[i] += w * self.departures[j * m + i];
                }
            }
        } else {
            self.e.iter_mut().for_each(|v| *v = 0.0);
            self.n_departures = 0;
        }
        self.hist_ok = false;
        self.hist_y.copy_from_slice(y_n);
        self.hist_f.copy_from_slice(f_n);
        self.hist_jac.copy_from_slice(jac_n);
    }
}

#[cfg(test)]
mod tests {
    use super::extrapolation_weight;

    #[test]
    fn extrapolation_weights_are_exact_for_polynomials() {
        // k points of a polynomial of degree k - 1 extrapolate it exactly one step ahead
        for k in 1..=4 {
            let p = |x: f64| (0..k).map(|d| (d as f64 + 0.5) * x.powi(d as i32)).sum::<f64>();
            let ahead: f64 = (0..k).map(|j| extrapolation_weight(k, j) * p(-(j as f64))).sum();
            assert!((ahead - p(1.0)).abs() < 1e-12 * p(1.0).abs(), "k = {k}: {ahead} against {}", p(1.0));
        }
        assert_eq!((0..3).map(|j| extrapolation_weight(3, j)).collect::<Vec<_>>(), [3.0, -3.0, 1.0]);
    }
}
