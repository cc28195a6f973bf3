//! The integrator: one factorisation of `K_hat` per run, condensed Newton per step.

use std::ops::ControlFlow;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::cholesky::{CholeskySymbolicParams, SymmetricOrdering, factorize_symbolic_cholesky};
use faer::sparse::linalg::lu::{LuRef, NumericLu, SymbolicLu, factorize_symbolic_lu};
use faer::sparse::{SparseColMat, Triplet};
use faer::{Conj, MatMut, Par, Side};

use crate::condensed::{Condensed, NewtonHistory};
use crate::dense::{gemv, norm2};
use crate::sparse::{Csc, Csc3};
use crate::{NewmarkError, NewmarkParams, NewtonOptions, Nonlinearity, Selection};

/// The state at time `t`: displacements, velocities, accelerations and the nonlinear
/// DOFs with their force and Jacobian.
#[derive(Clone, Debug)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct State {
    /// Time (s).
    pub t: f64,
    /// Displacements `x(t)` (m, rad), length n.
    pub x: Vec<f64>,
    /// Velocities `x'(t)` (m/s, rad/s), length n.
    pub v: Vec<f64>,
    /// Accelerations `x''(t)` (m/s^2, rad/s^2), length n.
    pub a: Vec<f64>,
    /// Nonlinear DOFs `y = T x` (m, rad), length m: the converged Newton iterate, equal to
    /// `T x` up to the Newton tolerance.
    pub y: Vec<f64>,
    /// Nonlinear force `f(y, t)` (N, N m), length m.
    pub f_nl: Vec<f64>,
    /// Jacobian `df/dy` at `(y, t)`, column-major `m x m` (N/m, ...); used as the
    /// predictor of the next step.
    pub jac: Vec<f64>,
    /// External force `F(t)` (N, N m), length n (needed by HHT-alpha).
    pub f_ext: Vec<f64>,
    /// Number of steps taken since the initial state.
    pub steps: u64,
    pub(crate) t_start: f64,
}

/// What one step cost.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepInfo {
    /// Newton iterations (accepted iterates; each one an evaluation of the nonlinearity at
    /// `t_{n+1}`; the first starts from the linearised predictor). 0 for a linear system.
    pub iterations: usize,
    /// Evaluations of the nonlinearity, including rejected line-search trials.
    pub evaluations: usize,
    /// Euclidean norm of the final condensed residual (units of y).
    pub residual: f64,
}

/// Totals of a [`Integrator::run`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RunStats {
    /// Steps taken.
    pub steps: usize,
    /// Sum of Newton iterations over all steps.
    pub newton_iterations: usize,
    /// Largest number of Newton iterations in one step.
    pub max_iterations: usize,
    /// Largest final condensed residual of a step (units of y).
    pub max_residual: f64,
}

/// Implicit Newmark-beta / HHT-alpha integrator of
/// `M x'' + C x' + K x + T^T f(T x, t) = F(t)` with a constant step `dt`.
///
/// Owns the sparse LU factorisation of
/// `K_hat = a0 M + (1 + alpha) a1 C + (1 + alpha) K` (`a0 = 1/(beta dt^2)`,
/// `a1 = gamma/(beta dt)`), the condensed matrices `A = K_hat^{-1} T^T` (n x m) and
/// `S = T A` (m x m), and every work buffer: [`Integrator::step`] does not allocate.
pub struct Integrator {
    n: usize,
    m: usize,
    dt: f64,
    params: NewmarkParams,
    opts: NewtonOptions,
    // scheme constants
    a0: f64,
    a1: f64,
    a2: f64,
    a3: f64,
    c4: f64,
    c5: f64,
    s: f64,
    mass: Csc,
    damp: Csc,
    stiff: Csc,
    mck: Csc3,
    sel: Selection,
    lu_sym: SymbolicLu<usize>,
    lu_num: NumericLu<usize, f64>,
    solve_mem: MemBuffer,
    /// `A = K_hat^{-1} T^T`, column-major n x m.
    a_mat: Vec<f64>,
    /// `S = T A` and the Newton iteration on the condensed system.
    cn: Condensed,
    // n-vectors
    rhs: Vec<f64>,
    x_new: Vec<f64>,
    v_new: Vec<f64>,
    a_new: Vec<f64>,
    force_buf: Vec<f64>,
}

fn check_len(what: &'static str, expected: usize, got: usize) -> Result<(), NewmarkError> {
    if expected != got { Err(NewmarkError::Dimension { what, expected, got }) } else { Ok(()) }
}

fn check_square(what: &'static str, a: &SparseColMat<usize, f64>, n: usize) -> Result<(), NewmarkError> {
    check_len(what, n, a.nrows())?;
    check_len(what, n, a.ncols())
}

fn first_non_finite(x: &[f64]) -> bool {
    x.iter().any(|v| !v.is_finite())
}

impl Integrator {
    /// Builds the integrator for step `dt` (s): assembles and factorises `K_hat` (sparse
    /// LU, fill-reducing COLAMD ordering, sequential), then computes `A` and `S` with `m`
    /// solves. This is the only factorisation of the run.
    ///
    /// `m`, `c`, `k` are `n x n` (C and K may be non-symmetric); `t` is `m x n`.
    pub fn new(
        m: &SparseColMat<usize, f64>,
        c: &SparseColMat<usize, f64>,
        k: &SparseColMat<usize, f64>,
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
        let n = m.nrows();
        let (mass, damp, stiff) = checked_matrices(m, c, k, &t, n)?;
        let NewmarkParams { gamma, beta, alpha } = params;
        let a0 = 1.0 / (beta * dt * dt);
        let a1 = gamma / (beta * dt);
        let a2 = 1.0 / (beta * dt);
        let a3 = 1.0 / (2.0 * beta) - 1.0;
        let c4 = 1.0 - gamma / beta;
        let c5 = dt * (1.0 - gamma / (2.0 * beta));
        let s = 1.0 + alpha;
        let k_hat = assemble_k_hat(&mass, &damp, &stiff, a0, s * a1, s, n)?;
        let (lu_sym, lu_num) = factorise(&k_hat)?;
        let msel = t.dim();
        let mut solve_mem = MemBuffer::new(lu_sym.solve_in_place_scratch::<f64>(msel.max(1), Par::Seq));
        check_factorisation(&k_hat, &lu_sym, &lu_num, &mut solve_mem)?;
        let (a_mat, s_mat) = condense(&t, &lu_sym, &lu_num, &mut solve_mem, n)?;
        let mck = Csc3::new(&mass, &damp, &stiff);
        Ok(Integrator {
            n,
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
            mck,
            sel: t,
            lu_sym,
            lu_num,
            solve_mem,
            a_mat,
            cn: Condensed::new(s_mat, msel, s),
            rhs: vec![0.0; n],
            x_new: vec![0.0; n],
            v_new: vec![0.0; n],
            a_new: vec![0.0; n],
            force_buf: vec![0.0; n],
        })
    }

    /// Number of global DOFs n.
    pub fn n(&self) -> usize {
        self.n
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
    /// Newton options.
    pub fn newton_options(&self) -> NewtonOptions {
        self.opts
    }
    /// Changes the Newton options (no refactorisation needed).
    pub fn set_newton_options(&mut self, opts: NewtonOptions) -> Result<(), NewmarkError> {
        opts.validate()?;
        self.opts = opts;
        Ok(())
    }
    /// The selection map T.
    pub fn selection(&self) -> &Selection {
        &self.sel
    }
    /// The condensed compliance `S = T K_hat^{-1} T^T`, column-major m x m.
    pub fn condensed_compliance(&self) -> &[f64] {
        &self.cn.s_mat
    }

    /// The initial state at `t0` from `x0`, `v0` and `F(t0)` = `f0`: evaluates
    /// `f(T x0, t0)` and solves `M a0 = F(t0) - C v0 - K x0 - T^T f(T x0, t0)` with a
    /// sparse Cholesky factorisation of M (computed here, once; M must be symmetric
    /// positive definite). Calls `nl.accept(t0, T x0)`.
    pub fn initial_state<N: Nonlinearity + ?Sized>(
        &self,
        x0: &[f64],
        v0: &[f64],
        t0: f64,
        f0: &[f64],
        nl: &mut N,
    ) -> Result<State, NewmarkError> {
        let mut st = self.state_without_acceleration(x0, v0, t0, f0, nl)?;
        let n = self.n;
        // b = F - C v - K x - T^T f
        let mut b = f0.to_vec();
        let mut neg = vec![0.0; n];
        self.damp.mul_add(v0, &mut neg);
        self.stiff.mul_add(x0, &mut neg);
        self.sel.apply_transpose_add(&st.f_nl, 1.0, &mut neg);
        for (bi, ni) in b.iter_mut().zip(&neg) {
            *bi -= ni;
        }
        let asym = self.mass.asymmetry();
        // M comes from element matrices assembled in floating point: asymmetry at
        // round-off level (1e-12 relative leaves a wide margin over eps * nnz per entry)
        // is accepted; anything larger is not a mass matrix.
        if asym.is_nan() || asym > 1e-12 {
            return Err(NewmarkError::NotFactorisable {
                matrix: "M",
                reason: format!("not symmetric (relative asymmetry {asym:e})"),
            });
        }
        let m_faer = {
            let trip: Vec<_> = self.mass.triplets().map(|(i, j, v)| Triplet::new(i, j, v)).collect();
            SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &trip)
                .map_err(|e| NewmarkError::NotFactorisable { matrix: "M", reason: format!("assembly failed: {e:?}") })?
        };
        let sym = factorize_symbolic_cholesky(
            m_faer.symbolic(),
            Side::Lower,
            SymmetricOrdering::Amd,
            CholeskySymbolicParams::default(),
        )
        .map_err(|e| NewmarkError::NotFactorisable {
            matrix: "M",
            reason: format!("symbolic Cholesky failed: {e:?}"),
        })?;
        let mut l_val = vec![0.0; sym.len_val()];
        let mut mem = MemBuffer::new(
            sym.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default())
                .or(sym.solve_in_place_scratch::<f64>(1, Par::Seq)),
        );
        let llt = sym
            .factorize_numeric_llt(
                &mut l_val,
                m_faer.as_ref(),
                Side::Lower,
                Default::default(),
                Par::Seq,
                MemStack::new(&mut mem),
                Default::default(),
            )
            .map_err(|e| NewmarkError::NotFactorisable {
                matrix: "M",
                reason: format!("not positive definite ({e:?})"),
            })?;
        llt.solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(&mut b, n, 1),
            Par::Seq,
            MemStack::new(&mut mem),
        );
        if first_non_finite(&b) {
            return Err(NewmarkError::NonFinite { time: t0, quantity: "a0" });
        }
        st.a = b;
        nl.accept(t0, &st.y);
        Ok(st)
    }

    /// The initial state with a given initial acceleration `a0` (e.g. zero at a static
    /// equilibrium, or when M is singular); no factorisation of M. Calls
    /// `nl.accept(t0, T x0)`.
    pub fn initial_state_with_acceleration<N: Nonlinearity + ?Sized>(
        &self,
        x0: &[f64],
        v0: &[f64],
        a0: &[f64],
        t0: f64,
        f0: &[f64],
        nl: &mut N,
    ) -> Result<State, NewmarkError> {
        check_len("a0", self.n, a0.len())?;
        if first_non_finite(a0) {
            return Err(NewmarkError::NonFinite { time: t0, quantity: "a0" });
        }
        let mut st = self.state_without_acceleration(x0, v0, t0, f0, nl)?;
        st.a.copy_from_slice(a0);
        nl.accept(t0, &st.y);
        Ok(st)
    }

    fn state_without_acceleration<N: Nonlinearity + ?Sized>(
        &self,
        x0: &[f64],
        v0: &[f64],
        t0: f64,
        f0: &[f64],
        nl: &mut N,
    ) -> Result<State, NewmarkError> {
        let (n, m) = (self.n, self.m);
        check_len("x0", n, x0.len())?;
        check_len("v0", n, v0.len())?;
        check_len("f0", n, f0.len())?;
        check_len("nonlinearity dim", m, nl.dim())?;
        if !t0.is_finite() {
            return Err(NewmarkError::InvalidParameter { name: "t0", value: t0, reason: "must be finite" });
        }
        for (name, v) in [("x0", x0), ("v0", v0), ("f0", f0)] {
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
            a: vec![0.0; n],
            y,
            f_nl: f,
            jac,
            f_ext: f0.to_vec(),
            steps: 0,
            t_start: t0,
        })
    }

    fn check_state(&self, st: &State) -> Result<(), NewmarkError> {
        let (n, m) = (self.n, self.m);
        check_len("state.x", n, st.x.len())?;
        check_len("state.v", n, st.v.len())?;
        check_len("state.a", n, st.a.len())?;
        check_len("state.f_ext", n, st.f_ext.len())?;
        check_len("state.y", m, st.y.len())?;
        check_len("state.f_nl", m, st.f_nl.len())?;
        check_len("state.jac", m * m, st.jac.len())
    }

    /// Advances `state` from `t_n` to `t_{n+1} = t_n + dt` with `F(t_{n+1})` =
    /// `force_next`. Allocation-free. On error the state is left unchanged (at `t_n`).
    ///
    /// 1. `F_hat = s F_{n+1} - alpha F_n + M (a0 x + a2 v + a3 a)
    ///    + C (s a1 x - (s c4 - alpha) v - s c5 a) + alpha K x + alpha T^T f_n`
    ///    (`s = 1 + alpha`, `c4 = 1 - gamma/beta`, `c5 = dt (1 - gamma/(2 beta))`);
    /// 2. `x0 = K_hat^{-1} F_hat`, `y0 = T x0`;
    /// 3. Newton on `r(y) = y + s S f(y, t_{n+1}) - y0 = 0`, Jacobian `I + s S J(y)`,
    ///    started from the linearised predictor `y_n + (I + s S J_n)^{-1} (-r_n)`, with
    ///    a backtracking line search on `||r||`;
    /// 4. `x = x0 - s A f(y)`, then the Newmark updates of `a` and `v`.
    pub fn step<N: Nonlinearity + ?Sized>(
        &mut self,
        state: &mut State,
        force_next: &[f64],
        nl: &mut N,
    ) -> Result<StepInfo, NewmarkError> {
        self.check_state(state)?;
        check_len("force_next", self.n, force_next.len())?;
        check_len("nonlinearity dim", self.m, nl.dim())?;
        self.step_unchecked(state, force_next, nl)
    }

    fn step_unchecked<N: Nonlinearity + ?Sized>(
        &mut self,
        state: &mut State,
        force_next: &[f64],
        nl: &mut N,
    ) -> Result<StepInfo, NewmarkError> {
        let (n, m) = (self.n, self.m);
        let alpha = self.params.alpha;
        let s = self.s;
        let t1 = state.t_start + (state.steps + 1) as f64 * self.dt;
        if first_non_finite(force_next) {
            return Err(NewmarkError::NonFinite { time: t1, quantity: "force" });
        }

        // 1. F_hat
        for i in 0..n {
            self.rhs[i] = s * force_next[i] - alpha * state.f_ext[i];
        }
        let (a0, a1, a2, a3, c5) = (self.a0, self.a1, self.a2, self.a3, self.c5);
        let cv = s * self.c4 - alpha;
        let (x, v, a) = (&state.x, &state.v, &state.a);
        self.mck.mul_add_with(
            |j| [a0 * x[j] + a2 * v[j] + a3 * a[j], s * a1 * x[j] - cv * v[j] - s * c5 * a[j], alpha * x[j]],
            &mut self.rhs,
        );
        if alpha != 0.0 {
            self.sel.apply_transpose_add(&state.f_nl, alpha, &mut self.rhs);
        }

        // 2. x0 = K_hat^{-1} F_hat (in place in rhs)
        LuRef::new_unchecked(&self.lu_sym, &self.lu_num).solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(&mut self.rhs, n, 1),
            Par::Seq,
            MemStack::new(&mut self.solve_mem),
        );

        let mut info = StepInfo::default();
        if m > 0 {
            self.sel.apply(&self.rhs, &mut self.cn.y0);
            if first_non_finite(&self.cn.y0) {
                return Err(NewmarkError::NonFinite { time: t1, quantity: "y0" });
            }
            self.cn.solve((&state.y, &state.f_nl, &state.jac), t1, nl, &self.opts, &mut info)?;
        }

        // 4. x = x0 - s A f, a and v updates
        self.x_new.copy_from_slice(&self.rhs);
        if m > 0 {
            gemv(&self.a_mat, n, m, -s, &self.cn.f, 1.0, &mut self.x_new);
        }
        let g = self.params.gamma;
        for i in 0..n {
            let an = self.a0 * (self.x_new[i] - state.x[i]) - self.a2 * state.v[i] - self.a3 * state.a[i];
            self.a_new[i] = an;
            self.v_new[i] = state.v[i] + self.dt * ((1.0 - g) * state.a[i] + g * an);
        }
        if first_non_finite(&self.x_new) || first_non_finite(&self.v_new) || first_non_finite(&self.a_new) {
            return Err(NewmarkError::NonFinite { time: t1, quantity: "x" });
        }
        // commit
        std::mem::swap(&mut state.x, &mut self.x_new);
        std::mem::swap(&mut state.v, &mut self.v_new);
        std::mem::swap(&mut state.a, &mut self.a_new);
        state.f_ext.copy_from_slice(force_next);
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

    /// Runs `n_steps` steps. `force(t, out)` writes `F(t)` (N, N m) into `out` (length n);
    /// `observer(state)` is called after steps `decimation, 2 decimation, ...` and may
    /// stop the run early with `ControlFlow::Break(())`. Nothing is stored: the observer
    /// decides what to keep. Allocation-free apart from what the closures do.
    pub fn run<Fo, Ob, N>(
        &mut self,
        state: &mut State,
        n_steps: usize,
        decimation: usize,
        mut force: Fo,
        nl: &mut N,
        mut observer: Ob,
    ) -> Result<RunStats, NewmarkError>
    where
        Fo: FnMut(f64, &mut [f64]),
        Ob: FnMut(&State) -> ControlFlow<()>,
        N: Nonlinearity + ?Sized,
    {
        if decimation == 0 {
            return Err(NewmarkError::InvalidParameter { name: "decimation", value: 0.0, reason: "must be >= 1" });
        }
        self.check_state(state)?;
        check_len("nonlinearity dim", self.m, nl.dim())?;
        let mut stats = RunStats::default();
        let mut buf = std::mem::take(&mut self.force_buf);
        let result = (|| {
            for k in 1..=n_steps {
                let t1 = state.t_start + (state.steps + 1) as f64 * self.dt;
                buf.iter_mut().for_each(|v| *v = 0.0);
                force(t1, &mut buf);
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
        self.force_buf = buf;
        result.map(|()| stats)
    }
}

/// `M`, `C`, `K` in the integrator's own storage, after checking their sizes against
/// each other and the selection, and that every entry is finite.
fn checked_matrices(
    m: &SparseColMat<usize, f64>,
    c: &SparseColMat<usize, f64>,
    k: &SparseColMat<usize, f64>,
    t: &Selection,
    n: usize,
) -> Result<(Csc, Csc, Csc), NewmarkError> {
    check_square("M", m, n)?;
    check_square("C", c, n)?;
    check_square("K", k, n)?;
    check_len("selection columns", n, t.n())?;
    let (mass, damp, stiff) = (Csc::from_faer(m), Csc::from_faer(c), Csc::from_faer(k));
    for (name, a) in [("M", &mass), ("C", &damp), ("K", &stiff)] {
        if !a.all_finite() {
            return Err(NewmarkError::NonFinite { time: f64::NAN, quantity: name });
        }
    }
    Ok((mass, damp, stiff))
}

/// `K_hat = cm M + cc C + ck K` (duplicates summed by faer), with the diagonal kept
/// structurally present so that the symbolic LU sees it.
fn assemble_k_hat(
    mass: &Csc,
    damp: &Csc,
    stiff: &Csc,
    cm: f64,
    cc: f64,
    ck: f64,
    n: usize,
) -> Result<SparseColMat<usize, f64>, NewmarkError> {
    let mut trip = Vec::new();
    trip.extend(mass.triplets().map(|(i, j, v)| Triplet::new(i, j, cm * v)));
    trip.extend(damp.triplets().map(|(i, j, v)| Triplet::new(i, j, cc * v)));
    trip.extend(stiff.triplets().map(|(i, j, v)| Triplet::new(i, j, ck * v)));
    trip.extend((0..n).map(|i| Triplet::new(i, i, 0.0)));
    SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &trip)
        .map_err(|e| NewmarkError::NotFactorisable { matrix: "K_hat", reason: format!("assembly failed: {e:?}") })
}

fn not_factorisable(reason: String) -> NewmarkError {
    NewmarkError::NotFactorisable { matrix: "K_hat", reason }
}

/// The sparse LU of `K_hat` (fill-reducing COLAMD ordering, sequential).
fn factorise(k_hat: &SparseColMat<usize, f64>) -> Result<(SymbolicLu<usize>, NumericLu<usize, f64>), NewmarkError> {
    let lu_sym = factorize_symbolic_lu(k_hat.symbolic(), Default::default())
        .map_err(|e| not_factorisable(format!("symbolic LU failed: {e:?}")))?;
    let mut lu_num = NumericLu::new();
    let mut mem = MemBuffer::new(lu_sym.factorize_numeric_lu_scratch::<f64>(Par::Seq, Default::default()));
    lu_sym
        .factorize_numeric_lu(&mut lu_num, k_hat.as_ref(), Par::Seq, MemStack::new(&mut mem), Default::default())
        .map_err(|e| not_factorisable(format!("numeric LU failed: {e:?}")))?;
    Ok((lu_sym, lu_num))
}

/// Checks the factorisation: solves `K_hat z = 1` and measures the backward error.
fn check_factorisation(
    k_hat: &SparseColMat<usize, f64>,
    lu_sym: &SymbolicLu<usize>,
    lu_num: &NumericLu<usize, f64>,
    solve_mem: &mut MemBuffer,
) -> Result<(), NewmarkError> {
    let n = k_hat.nrows();
    let k_hat_csc = Csc::from_faer(k_hat);
    let mut z = vec![1.0; n];
    LuRef::new_unchecked(lu_sym, lu_num).solve_in_place_with_conj(
        Conj::No,
        MatMut::from_column_major_slice_mut(&mut z, n, 1),
        Par::Seq,
        MemStack::new(solve_mem),
    );
    let mut res = vec![-1.0; n];
    k_hat_csc.mul_add(&z, &mut res);
    let rel = norm2(&res) / (n as f64).sqrt().max(1.0);
    // A backward-stable LU leaves a residual of order n eps ||K_hat|| ||z||; a relative
    // residual above 1e-6 (ten orders above round-off for the sizes met here) or a
    // non-finite solution means K_hat is numerically singular.
    if first_non_finite(&z) || rel.is_nan() || rel > 1e-6 {
        return Err(not_factorisable(format!("K_hat is numerically singular (relative residual {rel:e})")));
    }
    Ok(())
}

/// The condensation on the selected DOFs: `A = K_hat^{-1} T^T` (`n x m`, column-major)
/// and `S = T A` (`m x m`).
fn condense(
    t: &Selection,
    lu_sym: &SymbolicLu<usize>,
    lu_num: &NumericLu<usize, f64>,
    solve_mem: &mut MemBuffer,
    n: usize,
) -> Result<(Vec<f64>, Vec<f64>), NewmarkError> {
    let msel = t.dim();
    let mut a_mat = vec![0.0; n * msel];
    for i in 0..msel {
        for (j, v) in t.row(i) {
            a_mat[j + i * n] += v;
        }
    }
    if msel > 0 {
        LuRef::new_unchecked(lu_sym, lu_num).solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(&mut a_mat, n, msel),
            Par::Seq,
            MemStack::new(solve_mem),
        );
    }
    if first_non_finite(&a_mat) {
        return Err(not_factorisable("K_hat^{-1} T^T is not finite".into()));
    }
    let mut s_mat = vec![0.0; msel * msel];
    for j in 0..msel {
        t.apply(&a_mat[j * n..(j + 1) * n], &mut s_mat[j * msel..(j + 1) * msel]);
    }
    Ok((a_mat, s_mat))
}
