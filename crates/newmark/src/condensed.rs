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

fn first_non_finite(x: &[f64]) -> bool {
    x.iter().any(|v| !v.is_finite())
}

/// The condensed compliance `S` (m x m, column-major), the HHT weight `s`, and every
/// m-vector and m x m buffer of the Newton iteration (no allocation per step).
#[derive(Clone, Debug)]
pub(crate) struct Condensed {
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
}

impl Condensed {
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

        // predictor: one Newton step from (y_n, f_n, J_n) of the previous step
        self.y.copy_from_slice(y_n);
        Self::residual(&self.s_mat, m, s, y_n, f_n, &self.y0, &mut self.r);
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
        Ok(())
    }
}
