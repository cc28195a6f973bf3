//! The dense counterpart of [`crate::Integrator`] for small systems (a reduced-order
//! model of some tens to a few hundred coordinates): the whole linear part of a step is
//! precomputed as a step map, so that a step is a few dense matrix-vector products plus
//! the same exact condensed Newton on the nonlinear DOFs.

use std::ops::ControlFlow;

use crate::condensed::{Condensed, NewtonHistory};
use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};

use crate::dense::{gemv, lu_in_place, lu_solve, norm2};
use crate::{NewmarkError, NewmarkParams, NewtonOptions, Nonlinearity, RunStats, Selection, State, StepInfo};

fn check_len(what: &'static str, expected: usize, got: usize) -> Result<(), NewmarkError> {
    if expected != got { Err(NewmarkError::Dimension { what, expected, got }) } else { Ok(()) }
}

fn first_non_finite(x: &[f64]) -> bool {
    x.iter().any(|v| !v.is_finite())
}

/// Implicit Newmark-beta / HHT-alpha integrator of the dense system
/// `M q'' + C q' + K q + T^T f(T q, t) = B u(t)` (`r` coordinates, `p` load patterns).
///
/// The load is given by its patterns `B` (`r x p`, the columns of the reduced load
/// vectors, e.g. a constant preload and the two components of a rotating unbalance) and
/// their amplitudes `u(t)` (length `p`): [`DenseIntegrator::step`] takes `u(t_{n+1})`,
/// and [`State::f_ext`] holds `u(t_n)` (not a force vector of length `r`).
///
/// Once per run ([`DenseIntegrator::new`]): the dense LU of
/// `K_hat = a0 M + s a1 C + s K` (`a0 = 1/(beta dt^2)`, `a1 = gamma/(beta dt)`,
/// `s = 1 + alpha`) and, by `O(r^3)` solves, the step map
/// `P = K_hat^{-1} [M | C | alpha K]`, the load map `K_hat^{-1} B`, `A = K_hat^{-1} T^T`
/// and the condensed compliance `S = T A`. Each step:
///
/// 1. `x0 = P [a0 x + a2 v + a3 a; s a1 x - (s c4 - alpha) v - s c5 a; x]
///    + K_hat^{-1} B (s u_{n+1} - alpha u_n) + alpha A f_n`
///    (the third block only for HHT, `alpha != 0`): `2 r^2` (`3 r^2`) multiply-adds;
/// 2. Newton on `y + s S f(y) = T x0` exactly as [`crate::Integrator::step`];
/// 3. `x = x0 - s A f(y)`, then the Newmark updates of `a` and `v`.
///
/// This is algebraically the same step as the sparse integrator's (`x0 = K_hat^{-1}
/// F_hat`, with `F_hat` expanded); only the round-off differs. No allocation per step;
/// deterministic (sequential loops in a fixed order).
#[derive(Clone)]
pub struct DenseIntegrator {
    r: usize,
    p: usize,
    m: usize,
    dt: f64,
    params: NewmarkParams,
    opts: NewtonOptions,
    a0: f64,
    a1: f64,
    a2: f64,
    a3: f64,
    c4: f64,
    c5: f64,
    s: f64,
    /// `M`, `C`, `K` (column-major r x r), kept for the initial acceleration.
    mass: Vec<f64>,
    damp: Vec<f64>,
    stiff: Vec<f64>,
    /// `B` (column-major r x p).
    loads: Vec<f64>,
    sel: Selection,
    /// Blocks of the step map (2 without HHT, 3 with).
    blocks: usize,
    /// `K_hat^{-1} [M | C | alpha K]`, column-major r x (blocks r).
    step_map: Vec<f64>,
    /// `K_hat^{-1} B`, column-major r x p.
    load_map: Vec<f64>,
    /// `A = K_hat^{-1} T^T`, column-major r x m.
    a_mat: Vec<f64>,
    cn: Condensed,
    // work buffers
    uw: Vec<f64>,
    lw: Vec<f64>,
    x0: Vec<f64>,
    x_new: Vec<f64>,
    v_new: Vec<f64>,
    a_new: Vec<f64>,
    load_buf: Vec<f64>,
}

/// A column-major copy of a dense matrix, checked for its size and finite entries.
fn dense_copy(
    what: &'static str,
    a: faer::MatRef<'_, f64>,
    nrows: usize,
    ncols: usize,
) -> Result<Vec<f64>, NewmarkError> {
    check_len(what, nrows, a.nrows())?;
    check_len(what, ncols, a.ncols())?;
    let mut v = Vec::with_capacity(nrows * ncols);
    for j in 0..ncols {
        for i in 0..nrows {
            v.push(a[(i, j)]);
        }
    }
    if first_non_finite(&v) {
        return Err(NewmarkError::NonFinite { time: f64::NAN, quantity: what });
    }
    Ok(v)
}

impl DenseIntegrator {
    /// A fingerprint of the system in its coordinates (FNV-1a 64 of the bits of `M`, `C`,
    /// `K`, the loads and the step map), as [`crate::ModalIntegrator::fingerprint`]: a
    /// state may be restored only into an integrator with the same one.
    pub fn fingerprint(&self) -> u64 {
        crate::dense::fingerprint(&[&self.mass, &self.damp, &self.stiff, &self.loads, &self.step_map])
    }

    /// Builds the integrator for step `dt` (s) of the dense `r x r` system `M`, `C`, `K`
    /// (C and K may be non-symmetric) with load patterns `loads` (`r x p`) and the
    /// selection `t` (`m x r`) of the nonlinear DOFs. Factorises `K_hat` (dense LU with
    /// partial pivoting, the only factorisation of the run) and precomputes the step map.
    ///
    /// # Errors
    ///
    /// [`NewmarkError::Dimension`] for inconsistent sizes, [`NewmarkError::NonFinite`] for
    /// a non-finite entry, [`NewmarkError::InvalidParameter`] for `dt` or the scheme,
    /// [`NewmarkError::NotFactorisable`] if `K_hat` is numerically singular.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        m: faer::MatRef<'_, f64>,
        c: faer::MatRef<'_, f64>,
        k: faer::MatRef<'_, f64>,
        loads: faer::MatRef<'_, f64>,
        t: Selection,
        dt: f64,
        params: NewmarkParams,
        opts: NewtonOptions,
    ) -> Result<Self, NewmarkError> {
        params.validate()?;
        opts.validate()?;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(NewmarkError::InvalidParameter { name: "dt", value: dt, reason: "must be finite and > 0" });
        }
        let r = m.nrows();
        let p = loads.ncols();
        let mass = dense_copy("M", m, r, r)?;
        let damp = dense_copy("C", c, r, r)?;
        let stiff = dense_copy("K", k, r, r)?;
        let loads = dense_copy("loads", loads, r, p)?;
        check_len("selection columns", r, t.n())?;
        let NewmarkParams { gamma, beta, alpha } = params;
        let a0 = 1.0 / (beta * dt * dt);
        let a1 = gamma / (beta * dt);
        let a2 = 1.0 / (beta * dt);
        let a3 = 1.0 / (2.0 * beta) - 1.0;
        let c4 = 1.0 - gamma / beta;
        let c5 = dt * (1.0 - gamma / (2.0 * beta));
        let s = 1.0 + alpha;
        let k_hat: Vec<f64> = (0..r * r).map(|q| a0 * mass[q] + s * a1 * damp[q] + s * stiff[q]).collect();
        let mut lu = k_hat.clone();
        let mut piv = vec![0; r];
        lu_in_place(&mut lu, r, &mut piv).map_err(|pivot| NewmarkError::NotFactorisable {
            matrix: "K_hat",
            reason: format!("zero or non-finite pivot {pivot} of the dense LU"),
        })?;
        check_factorisation(&k_hat, &lu, &piv, r)?;
        let solve_cols = |cols: &mut [f64]| {
            for col in cols.chunks_exact_mut(r) {
                lu_solve(&lu, r, &piv, col);
            }
        };
        let blocks = if alpha != 0.0 { 3 } else { 2 };
        let mut step_map = Vec::with_capacity(blocks * r * r);
        step_map.extend_from_slice(&mass);
        step_map.extend_from_slice(&damp);
        if blocks == 3 {
            step_map.extend(stiff.iter().map(|v| alpha * v));
        }
        solve_cols(&mut step_map);
        let mut load_map = loads.clone();
        solve_cols(&mut load_map);
        let msel = t.dim();
        let mut a_mat = vec![0.0; r * msel];
        for i in 0..msel {
            for (j, v) in t.row(i) {
                a_mat[j + i * r] += v;
            }
        }
        solve_cols(&mut a_mat);
        for (what, v) in [("K_hat^{-1} [M | C | alpha K]", &step_map), ("K_hat^{-1} B", &load_map), ("A", &a_mat)] {
            if first_non_finite(v) {
                return Err(NewmarkError::NotFactorisable { matrix: "K_hat", reason: format!("{what} is not finite") });
            }
        }
        let mut s_mat = vec![0.0; msel * msel];
        for j in 0..msel {
            t.apply(&a_mat[j * r..(j + 1) * r], &mut s_mat[j * msel..(j + 1) * msel]);
        }
        Ok(DenseIntegrator {
            r,
            p,
            m: msel,
            dt,
            params,
            opts,
            a0,
            a1,
            a2,
            a3,
            c4,
            c5,
            s,
            mass,
            damp,
            stiff,
            loads,
            sel: t,
            blocks,
            step_map,
            load_map,
            a_mat,
            cn: Condensed::new(s_mat, msel, s),
            uw: vec![0.0; blocks * r],
            lw: vec![0.0; p],
            x0: vec![0.0; r],
            x_new: vec![0.0; r],
            v_new: vec![0.0; r],
            a_new: vec![0.0; r],
            load_buf: vec![0.0; p],
        })
    }

    /// Number of coordinates r.
    pub fn n(&self) -> usize {
        self.r
    }
    /// Number of load patterns p.
    pub fn n_loads(&self) -> usize {
        self.p
    }
    /// Number of nonlinear DOFs m.
    pub fn m(&self) -> usize {
        self.m
    }
    /// Time step (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }
    /// The condensed Newton's state carried from one step to the next (its predictor's
    /// history), for checkpoints: with the [`State`], what a run restarted on a fresh
    /// integrator needs to continue bit for bit.
    pub fn newton_history(&self) -> &NewtonHistory {
        &self.cn
    }
    /// Restores a [`Self::newton_history`]; refused unless it was taken from an
    /// integrator of the same system (the same condensed matrix, to the bit).
    pub fn set_newton_history(&mut self, h: NewtonHistory) -> Result<(), NewmarkError> {
        self.cn.restore(h)
    }
    /// Scheme parameters.
    pub fn params(&self) -> NewmarkParams {
        self.params
    }
    /// The selection map T.
    pub fn selection(&self) -> &Selection {
        &self.sel
    }
    /// The condensed compliance `S = T K_hat^{-1} T^T`, column-major m x m.
    pub fn condensed_compliance(&self) -> &[f64] {
        &self.cn.s_mat
    }

    /// The initial state at `t0` from `x0`, `v0` (length r) and the load amplitudes
    /// `u0 = u(t0)` (length p): evaluates `f(T x0, t0)` and solves
    /// `M a0 = B u0 - C v0 - K x0 - T^T f` (dense LU of M, computed here). Calls
    /// `nl.accept(t0, T x0)`.
    pub fn initial_state<N: Nonlinearity + ?Sized>(
        &self,
        x0: &[f64],
        v0: &[f64],
        t0: f64,
        u0: &[f64],
        nl: &mut N,
    ) -> Result<State, NewmarkError> {
        let r = self.r;
        let mut st = self.state_without_acceleration(x0, v0, t0, u0, nl)?;
        let mut b = vec![0.0; r];
        gemv(&self.loads, r, self.p, 1.0, u0, 0.0, &mut b);
        gemv(&self.damp, r, r, -1.0, v0, 1.0, &mut b);
        gemv(&self.stiff, r, r, -1.0, x0, 1.0, &mut b);
        self.sel.apply_transpose_add(&st.f_nl, -1.0, &mut b);
        let mut lu = self.mass.clone();
        let mut piv = vec![0; r];
        lu_in_place(&mut lu, r, &mut piv).map_err(|pivot| NewmarkError::NotFactorisable {
            matrix: "M",
            reason: format!("zero or non-finite pivot {pivot} of the dense LU"),
        })?;
        lu_solve(&lu, r, &piv, &mut b);
        if first_non_finite(&b) {
            return Err(NewmarkError::NonFinite { time: t0, quantity: "a0" });
        }
        st.a = b;
        nl.accept(t0, &st.y);
        Ok(st)
    }

    /// The initial state with a given initial acceleration `a0` (length r). Calls
    /// `nl.accept(t0, T x0)`.
    pub fn initial_state_with_acceleration<N: Nonlinearity + ?Sized>(
        &self,
        x0: &[f64],
        v0: &[f64],
        a0: &[f64],
        t0: f64,
        u0: &[f64],
        nl: &mut N,
    ) -> Result<State, NewmarkError> {
        check_len("a0", self.r, a0.len())?;
        if first_non_finite(a0) {
            return Err(NewmarkError::NonFinite { time: t0, quantity: "a0" });
        }
        let mut st = self.state_without_acceleration(x0, v0, t0, u0, nl)?;
        st.a.copy_from_slice(a0);
        nl.accept(t0, &st.y);
        Ok(st)
    }

    fn state_without_acceleration<N: Nonlinearity + ?Sized>(
        &self,
        x0: &[f64],
        v0: &[f64],
        t0: f64,
        u0: &[f64],
        nl: &mut N,
    ) -> Result<State, NewmarkError> {
        let (r, m) = (self.r, self.m);
        check_len("x0", r, x0.len())?;
        check_len("v0", r, v0.len())?;
        check_len("u0", self.p, u0.len())?;
        check_len("nonlinearity dim", m, nl.dim())?;
        if !t0.is_finite() {
            return Err(NewmarkError::InvalidParameter { name: "t0", value: t0, reason: "must be finite" });
        }
        for (name, v) in [("x0", x0), ("v0", v0), ("u0", u0)] {
            if first_non_finite(v) {
                return Err(NewmarkError::NonFinite { time: t0, quantity: name });
            }
        }
        let mut y = vec![0.0; m];
        self.sel.apply(x0, &mut y);
        let mut f = vec![0.0; m];
        let mut jac = vec![0.0; m * m];
        if m > 0 {
            nl.eval(t0, &y, &mut f, &mut jac).map_err(|source| NewmarkError::Nonlinearity { time: t0, source })?;
            if first_non_finite(&f) {
                return Err(NewmarkError::NonFinite { time: t0, quantity: "f_nl" });
            }
            if first_non_finite(&jac) {
                return Err(NewmarkError::NonFinite { time: t0, quantity: "jacobian" });
            }
        }
        Ok(State {
            t: t0,
            x: x0.to_vec(),
            v: v0.to_vec(),
            a: vec![0.0; r],
            y,
            f_nl: f,
            jac,
            f_ext: u0.to_vec(),
            steps: 0,
            t_start: t0,
        })
    }

    fn check_state(&self, st: &State) -> Result<(), NewmarkError> {
        let (r, m) = (self.r, self.m);
        check_len("state.x", r, st.x.len())?;
        check_len("state.v", r, st.v.len())?;
        check_len("state.a", r, st.a.len())?;
        check_len("state.f_ext (load amplitudes)", self.p, st.f_ext.len())?;
        check_len("state.y", m, st.y.len())?;
        check_len("state.f_nl", m, st.f_nl.len())?;
        check_len("state.jac", m * m, st.jac.len())
    }

    /// Advances `state` from `t_n` to `t_{n+1} = t_n + dt` with the load amplitudes
    /// `u(t_{n+1})` = `load_next` (length p). Allocation-free. On error the state is left
    /// unchanged (at `t_n`).
    pub fn step<N: Nonlinearity + ?Sized>(
        &mut self,
        state: &mut State,
        load_next: &[f64],
        nl: &mut N,
    ) -> Result<StepInfo, NewmarkError> {
        self.check_state(state)?;
        check_len("load_next", self.p, load_next.len())?;
        check_len("nonlinearity dim", self.m, nl.dim())?;
        self.step_unchecked(state, load_next, nl)
    }

    fn step_unchecked<N: Nonlinearity + ?Sized>(
        &mut self,
        state: &mut State,
        load_next: &[f64],
        nl: &mut N,
    ) -> Result<StepInfo, NewmarkError> {
        let (r, m) = (self.r, self.m);
        let alpha = self.params.alpha;
        let s = self.s;
        let t1 = state.t_start + (state.steps + 1) as f64 * self.dt;
        if first_non_finite(load_next) {
            return Err(NewmarkError::NonFinite { time: t1, quantity: "load" });
        }
        // 1. x0 = P [u; w; x] + K_hat^{-1} B (s u_{n+1} - alpha u_n) + alpha A f_n
        let (a0, a1, a2, a3, c5) = (self.a0, self.a1, self.a2, self.a3, self.c5);
        let cv = s * self.c4 - alpha;
        {
            let (x, v, a) = (&state.x, &state.v, &state.a);
            let (u, rest) = self.uw.split_at_mut(r);
            let (w, xa) = rest.split_at_mut(r);
            for i in 0..r {
                u[i] = a0 * x[i] + a2 * v[i] + a3 * a[i];
                w[i] = s * a1 * x[i] - cv * v[i] - s * c5 * a[i];
            }
            if self.blocks == 3 {
                xa.copy_from_slice(x);
            }
        }
        for k in 0..self.p {
            self.lw[k] = s * load_next[k] - alpha * state.f_ext[k];
        }
        product(&self.step_map, r, self.blocks * r, &self.uw, Accum::Replace, &mut self.x0);
        product(&self.load_map, r, self.p, &self.lw, Accum::Add, &mut self.x0);
        if alpha != 0.0 && m > 0 {
            gemv(&self.a_mat, r, m, alpha, &state.f_nl, 1.0, &mut self.x0);
        }

        // 2. Newton on the condensed system
        let mut info = StepInfo::default();
        if m > 0 {
            self.sel.apply(&self.x0, &mut self.cn.y0);
            if first_non_finite(&self.cn.y0) {
                return Err(NewmarkError::NonFinite { time: t1, quantity: "y0" });
            }
            self.cn.solve((&state.y, &state.f_nl, &state.jac), t1, nl, &self.opts, &mut info)?;
        }

        // 3. x = x0 - s A f, a and v updates
        self.x_new.copy_from_slice(&self.x0);
        if m > 0 {
            gemv(&self.a_mat, r, m, -s, &self.cn.f, 1.0, &mut self.x_new);
        }
        let g = self.params.gamma;
        for i in 0..r {
            let an = self.a0 * (self.x_new[i] - state.x[i]) - self.a2 * state.v[i] - self.a3 * state.a[i];
            self.a_new[i] = an;
            self.v_new[i] = state.v[i] + self.dt * ((1.0 - g) * state.a[i] + g * an);
        }
        if first_non_finite(&self.x_new) || first_non_finite(&self.v_new) || first_non_finite(&self.a_new) {
            return Err(NewmarkError::NonFinite { time: t1, quantity: "x" });
        }
        std::mem::swap(&mut state.x, &mut self.x_new);
        std::mem::swap(&mut state.v, &mut self.v_new);
        std::mem::swap(&mut state.a, &mut self.a_new);
        state.f_ext.copy_from_slice(load_next);
        if m > 0 {
            state.y.copy_from_slice(&self.cn.y);
            state.f_nl.copy_from_slice(&self.cn.f);
            state.jac.copy_from_slice(&self.cn.jac);
        }
        state.steps += 1;
        state.t = t1;
        if m > 0 {
            nl.accept(t1, &state.y);
        }
        Ok(info)
    }

    /// Runs `n_steps` steps. `load(t, out)` writes the amplitudes `u(t)` into `out`
    /// (length p); `observer(state)` is called after steps `decimation, 2 decimation,
    /// ...` and may stop the run early. Allocation-free apart from what the closures do.
    pub fn run<Lo, Ob, N>(
        &mut self,
        state: &mut State,
        n_steps: usize,
        decimation: usize,
        mut load: Lo,
        nl: &mut N,
        mut observer: Ob,
    ) -> Result<RunStats, NewmarkError>
    where
        Lo: FnMut(f64, &mut [f64]),
        Ob: FnMut(&State) -> ControlFlow<()>,
        N: Nonlinearity + ?Sized,
    {
        if decimation == 0 {
            return Err(NewmarkError::InvalidParameter { name: "decimation", value: 0.0, reason: "must be >= 1" });
        }
        self.check_state(state)?;
        check_len("nonlinearity dim", self.m, nl.dim())?;
        let mut stats = RunStats::default();
        let mut buf = std::mem::take(&mut self.load_buf);
        let result = (|| {
            for k in 1..=n_steps {
                let t1 = state.t_start + (state.steps + 1) as f64 * self.dt;
                buf.iter_mut().for_each(|v| *v = 0.0);
                load(t1, &mut buf);
                let info = self.step_unchecked(state, &buf, nl)?;
                stats.steps += 1;
                stats.newton_iterations += info.iterations;
                stats.max_iterations = stats.max_iterations.max(info.iterations);
                stats.max_residual = stats.max_residual.max(info.residual);
                if k % decimation == 0 && observer(state).is_break() {
                    break;
                }
            }
            Ok(())
        })();
        self.load_buf = buf;
        result.map(|()| stats)
    }
}

/// `y = A x` (`Accum::Replace`) or `y += A x` (`Accum::Add`) for a column-major
/// `nrows x ncols` matrix: faer's matrix-vector kernel (SIMD chosen at run time,
/// sequential, no allocation), the bulk of a step's linear algebra.
fn product(a: &[f64], nrows: usize, ncols: usize, x: &[f64], accum: Accum, y: &mut [f64]) {
    matmul(
        MatMut::from_column_major_slice_mut(y, nrows, 1),
        accum,
        MatRef::from_column_major_slice(a, nrows, ncols),
        MatRef::from_column_major_slice(x, ncols, 1),
        1.0,
        Par::Seq,
    );
}

/// Checks the dense factorisation: solves `K_hat z = 1` and measures the backward error
/// (the same criterion as the sparse integrator's).
fn check_factorisation(k_hat: &[f64], lu: &[f64], piv: &[usize], r: usize) -> Result<(), NewmarkError> {
    let mut z = vec![1.0; r];
    lu_solve(lu, r, piv, &mut z);
    let mut res = vec![-1.0; r];
    gemv(k_hat, r, r, 1.0, &z, 1.0, &mut res);
    let rel = norm2(&res) / (r as f64).sqrt().max(1.0);
    // a backward-stable LU leaves a residual of order r eps ||K_hat|| ||z||; above 1e-6
    // (ten orders above round-off for these sizes) K_hat is numerically singular
    if first_non_finite(&z) || rel.is_nan() || rel > 1e-6 {
        return Err(NewmarkError::NotFactorisable {
            matrix: "K_hat",
            reason: format!("K_hat is numerically singular (relative residual {rel:e})"),
        });
    }
    Ok(())
}
