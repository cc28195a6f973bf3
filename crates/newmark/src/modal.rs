//! The modal form of the average-acceleration step for small dense systems: the linear
//! part of a step is diagonalised once, so that a step costs `O(r m)` instead of the
//! `O(r^2)` of the dense step map ([`crate::DenseIntegrator`]).
//!
//! # The recurrence
//!
//! With `gamma = 1/2`, `beta = 1/4`, `alpha = 0` (the average-acceleration rule), a
//! Newmark step on `M x'' + C x' + K x = G(t)`, `G = B u - T^T f`, is the trapezoidal
//! rule on the first-order state `z = [x; w]`, `w = (dt/2) v` (the velocity scaled so
//! that both blocks of the step map are of order one):
//!
//! ```text
//! z_{n+1} = Phi z_n + [K_hat^{-1}; K_hat^{-1}] (G_n + G_{n+1}),
//! Phi = [I - 2 P_K, (8/dt^2) P_M; -2 P_K, (8/dt^2) P_M - I],
//! ```
//!
//! `K_hat = a0 M + a1 C + K` (`a0 = 4/dt^2`, `a1 = 2/dt`), `P_M = K_hat^{-1} M`,
//! `P_K = K_hat^{-1} K`. (Eliminate `v_{n+1} = (2/dt)(x_{n+1} - x_n) - v_n` from the
//! trapezoidal rule: `K_hat x_{n+1} = (K_hat - 2K) x_n + (4/dt) M v_n + G_n + G_{n+1}`.)
//! This is the step of [`crate::DenseIntegrator`] in exact arithmetic, since each of its
//! steps enforces the equation of motion at `t_{n+1}` and so its acceleration is the
//! equilibrium one.
//!
//! `Phi` has the real eigen-decomposition `Phi W = W D`, `D` block-diagonal: a `2 x 2`
//! block `[c d; -d c]` per complex pair `mu = c + i d` (eigenvector `p + i q`, the
//! columns `p` and `q` of `W`) and a scalar per real eigenvalue. In the modal
//! coordinates `xi = W^{-1} z` the free step is `O(r)`. The forces enter through
//! `g_f = W^{-1} [A; A]` (`A = K_hat^{-1} T^T`, `2r x m`) and the loads through
//! `g_u = W^{-1} [K_hat^{-1} B; K_hat^{-1} B]`; the nonlinear DOFs are `y = Y xi`,
//! `Y = T W_x`. The state carried is the modal predictor `q_n = xi_n + g_f f_n` (the
//! modal state without the response to its own bearing force), whose recurrence needs a
//! single product with the forces per step:
//!
//! ```text
//! q_{n+1} = D q_n - (D + I) g_f f_n + g_u (u_n + u_{n+1}),   y0 = Y q_{n+1},
//! ```
//!
//! then the same exact condensed Newton `y + S f(y) = y0` as the other integrators
//! (`S = T A`, computed directly), and `xi_{n+1} = q_{n+1} - g_f f_{n+1}`.
//!
//! # Parts
//!
//! Coordinates that no entry of `M`, `C` or `K` couples (above round-off,
//! [`DECOUPLING_TOL`]) form separate parts ([`coupled_parts`]): a rotor's axial motion
//! and its bending, once the structure's modes are pure-plane. `Phi` is then
//! block-diagonal over the parts' states, and each block is diagonalised alone: the same
//! eigen-decomposition, at the cost of the sum of the blocks' cubes (on the paper's
//! cases, 64 and 404 states instead of 468: about 0.65 of the cost).
//!
//! # Conditioning
//!
//! The recurrence is exact, but its round-off is amplified by the condition number
//! `kappa(W)` of the (column-normalised) eigenvector matrix. [`ModalIntegrator::new`]
//! estimates it and refuses (`NewmarkError::IllConditioned`) above [`MAX_CONDITION`],
//! where a nearly defective eigenvalue (a mode close to critical damping, an undamped
//! rigid-body mode) would make the modal form lose digits; the caller then keeps the
//! dense step map. It also checks that `Y g_f` reproduces `S`.

use std::ops::ControlFlow;
use std::sync::Arc;

use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{ComputeEigenvectors, evd_real, evd_scratch};
use faer::linalg::lu::partial_pivoting::{factor, solve};
use faer::linalg::matmul::matmul;
use faer::perm::PermRef;
use faer::{Accum, Mat, MatMut, MatRef, Par};

use crate::condensed::{Condensed, NewtonHistory};
use crate::dense::norm2;
use crate::{NewmarkError, NewmarkParams, NewtonOptions, Nonlinearity, RunStats, Selection, State, StepInfo};

/// Largest estimated condition number of the eigenvector matrix accepted: `1e6`. The
/// modal state then carries the round-off amplified to at most `kappa eps = 2e-10`
/// relative, the default Newton tolerance (`1e-10`), so that the answers agree with the
/// dense step map's to the precision the step is solved to anyway.
pub const MAX_CONDITION: f64 = 1e6;

/// Largest relative difference `||Y g_f - S|| / ||S||` accepted (the modal form's
/// reproduction of the condensed compliance): `1e-8`, a hundred times `kappa eps` at
/// [`MAX_CONDITION`].
const MAX_COMPLIANCE_MISMATCH: f64 = 1e-8;

fn check_len(what: &'static str, expected: usize, got: usize) -> Result<(), NewmarkError> {
    if expected != got { Err(NewmarkError::Dimension { what, expected, got }) } else { Ok(()) }
}

fn first_non_finite(x: &[f64]) -> bool {
    x.iter().any(|v| !v.is_finite())
}

/// A quantity of one coordinate that [`OutputMap`] reads from a [`ModalState`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Output {
    /// Displacement of the coordinate (m, rad).
    Displacement(usize),
    /// Velocity (m/s, rad/s).
    Velocity(usize),
    /// Acceleration (m/s^2, rad/s^2), from the equation of motion at the state's time.
    Acceleration(usize),
}

/// The state of a [`ModalIntegrator`] at time `t`: the modal predictor and the nonlinear
/// DOFs with their force and Jacobian. The physical coordinates are read through an
/// [`OutputMap`] (a few of them, per step) or [`ModalIntegrator::physical_state`] (all).
#[derive(Clone, Debug)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ModalState {
    /// Time (s).
    pub t: f64,
    /// Nonlinear DOFs `y` (the converged Newton iterate), length m.
    pub y: Vec<f64>,
    /// Nonlinear force `f(y, t)`, length m.
    pub f_nl: Vec<f64>,
    /// Jacobian `df/dy`, column-major `m x m`.
    pub jac: Vec<f64>,
    /// Load amplitudes `u(t)`, length p.
    pub f_ext: Vec<f64>,
    /// Number of steps taken since the initial state.
    pub steps: u64,
    /// Modal predictor `q = W^{-1} z + g_f f` (length 2r).
    q: Vec<f64>,
    t_start: f64,
}

impl ModalState {
    /// The modal predictor `q = W^{-1} z + g_f f` (length 2r; see the module docs).
    pub fn modal(&self) -> &[f64] {
        &self.q
    }
}

/// Linear rows that read chosen coordinates' displacement, velocity or acceleration from
/// a [`ModalState`]: `out = R_q q + R_f f + R_u u`. Built by [`ModalIntegrator::output_map`].
#[derive(Clone, Debug)]
pub struct OutputMap {
    k: usize,
    n2: usize,
    m: usize,
    p: usize,
    /// `R_q`, row-major k x 2r.
    rq: Vec<f64>,
    /// `R_f`, row-major k x m.
    rf: Vec<f64>,
    /// `R_u`, row-major k x p.
    ru: Vec<f64>,
}

impl OutputMap {
    /// Number of outputs.
    pub fn len(&self) -> usize {
        self.k
    }
    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.k == 0
    }

    /// Writes the outputs of `st` into `out` (length [`OutputMap::len`]). No allocation.
    ///
    /// # Panics
    ///
    /// If `out` or the state have other lengths than the integrator's.
    pub fn eval(&self, st: &ModalState, out: &mut [f64]) {
        assert_eq!(out.len(), self.k);
        assert_eq!(st.q.len(), self.n2);
        // R_q q by faer's dot kernels (the rows of R_q are the columns of its column-major
        // transpose; a sequential sum of 2r products is latency-bound), then the short rows
        product_t(&self.rq, self.n2, self.k, &st.q, out);
        for (i, o) in out.iter_mut().enumerate() {
            let dot = |row: &[f64], x: &[f64]| row.iter().zip(x).map(|(a, b)| a * b).sum::<f64>();
            *o += dot(&self.rf[i * self.m..(i + 1) * self.m], &st.f_nl)
                + dot(&self.ru[i * self.p..(i + 1) * self.p], &st.f_ext);
        }
    }
}

/// A dense LU factorisation with partial pivoting, sequential.
#[derive(Clone)]
struct Lu {
    lu: Mat<f64>,
    fwd: Vec<usize>,
    bwd: Vec<usize>,
}

impl Lu {
    fn new(a: Mat<f64>, what: &'static str) -> Result<Lu, NewmarkError> {
        let n = a.nrows();
        let mut lu = a;
        let (mut fwd, mut bwd) = (vec![0usize; n], vec![0usize; n]);
        let mut mem = MemBuffer::new(factor::lu_in_place_scratch::<usize, f64>(n, n, Par::Seq, Default::default()));
        factor::lu_in_place(lu.as_mut(), &mut fwd, &mut bwd, Par::Seq, MemStack::new(&mut mem), Default::default());
        if let Some(k) = (0..n).find(|&k| !(lu[(k, k)] != 0.0 && lu[(k, k)].is_finite())) {
            return Err(NewmarkError::NotFactorisable {
                matrix: what,
                reason: format!("zero or non-finite pivot {k} of the dense LU"),
            });
        }
        Ok(Lu { lu, fwd, bwd })
    }

    fn perm(&self) -> PermRef<'_, usize> {
        PermRef::new_checked(&self.fwd, &self.bwd, self.fwd.len())
    }

    /// `b <- A^{-1} b`.
    fn solve(&self, b: MatMut<'_, f64>) {
        let n = self.lu.nrows();
        let mut mem = MemBuffer::new(solve::solve_in_place_scratch::<usize, f64>(n, b.ncols(), Par::Seq));
        solve::solve_in_place(self.lu.as_ref(), self.lu.as_ref(), self.perm(), b, Par::Seq, MemStack::new(&mut mem));
    }

    /// `b <- A^{-T} b`.
    fn solve_transpose(&self, b: MatMut<'_, f64>) {
        let n = self.lu.nrows();
        let mut mem = MemBuffer::new(solve::solve_transpose_in_place_scratch::<usize, f64>(n, b.ncols(), Par::Seq));
        solve::solve_transpose_in_place(
            self.lu.as_ref(),
            self.lu.as_ref(),
            self.perm(),
            b,
            Par::Seq,
            MemStack::new(&mut mem),
        );
    }
}

/// `C = A B` (sequential).
fn mul(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Mat<f64> {
    let mut c = Mat::zeros(a.nrows(), b.ncols());
    matmul(c.as_mut(), Accum::Replace, a, b, 1.0, Par::Seq);
    c
}

/// A checked dense copy.
fn dense(what: &'static str, a: MatRef<'_, f64>, nrows: usize, ncols: usize) -> Result<Mat<f64>, NewmarkError> {
    check_len(what, nrows, a.nrows())?;
    check_len(what, ncols, a.ncols())?;
    let c = a.to_owned();
    if (0..ncols).any(|j| (0..nrows).any(|i| !c[(i, j)].is_finite())) {
        return Err(NewmarkError::NonFinite { time: f64::NAN, quantity: what });
    }
    Ok(c)
}

/// The real eigen-decomposition of the step map, reordered: the `p` columns of the
/// pairs, their `q` columns, then the real eigenvectors, each pair (or column)
/// normalised to unit Euclidean norm.
struct Eigen {
    w: Mat<f64>,
    /// `(c, d)` of each pair.
    pairs: Vec<(f64, f64)>,
    reals: Vec<f64>,
}

fn eigen(phi: &Mat<f64>) -> Result<Eigen, NewmarkError> {
    let n = phi.nrows();
    let (mut s_re, mut s_im) = (Diag::<f64>::zeros(n), Diag::<f64>::zeros(n));
    let mut u = Mat::<f64>::zeros(n, n);
    let mut mem = MemBuffer::new(evd_scratch::<f64>(
        n,
        ComputeEigenvectors::No,
        ComputeEigenvectors::Yes,
        Par::Seq,
        Default::default(),
    ));
    let stack = MemStack::new(&mut mem);
    evd_real(phi.as_ref(), s_re.as_mut(), s_im.as_mut(), None, Some(u.as_mut()), Par::Seq, stack, Default::default())
        .map_err(|e| NewmarkError::NotFactorisable {
        matrix: "step map",
        reason: format!("the eigen-decomposition did not converge ({e:?})"),
    })?;
    let (mut pcols, mut qcols, mut rcols) = (Vec::new(), Vec::new(), Vec::new());
    let (mut pairs, mut reals) = (Vec::new(), Vec::new());
    let mut i = 0;
    while i < n {
        if s_im[i] == 0.0 {
            rcols.push(i);
            reals.push(s_re[i]);
            i += 1;
        } else {
            if i + 1 == n || s_im[i + 1] != -s_im[i] || s_re[i + 1] != s_re[i] {
                return Err(NewmarkError::NotFactorisable {
                    matrix: "step map",
                    reason: format!("eigenvalue {i} has no conjugate after it"),
                });
            }
            pcols.push(i);
            qcols.push(i + 1);
            pairs.push((s_re[i], s_im[i]));
            i += 2;
        }
    }
    let order: Vec<usize> = pcols.iter().chain(&qcols).chain(&rcols).copied().collect();
    let mut w = Mat::<f64>::from_fn(n, n, |r, c| u[(r, order[c])]);
    let np = pairs.len();
    let col_norm2 = |w: &Mat<f64>, c: usize| (0..n).map(|r| w[(r, c)] * w[(r, c)]).sum::<f64>();
    for k in 0..n - np {
        let (c, partner) = if k < np { (k, Some(np + k)) } else { (np + k, None) };
        let nn = col_norm2(&w, c) + partner.map_or(0.0, |p| col_norm2(&w, p));
        let s = 1.0 / nn.sqrt();
        for cc in std::iter::once(c).chain(partner) {
            for r in 0..n {
                w[(r, cc)] *= s;
            }
        }
    }
    if (0..n).any(|c| (0..n).any(|r| !w[(r, c)].is_finite())) {
        return Err(NewmarkError::NotFactorisable { matrix: "step map", reason: "non-finite eigenvector".into() });
    }
    Ok(Eigen { w, pairs, reals })
}

/// Couplings between coordinates below this fraction of the geometric mean of their
/// diagonal entries (`|a_ij| <= DECOUPLING_TOL sqrt(|a_ii a_jj|)`, in each of `M`, `C`
/// and `K`) do not join their coordinates into one part of [`coupled_parts`]: `1e-14`.
/// Such couplings are the round-off of sums that vanish in exact arithmetic (a ball
/// bearing's axial-radial tangent terms at an axisymmetric static state are sums of
/// `cos psi_j` over equally spaced balls: `6e-17` on the paper's cases), and dropping
/// them perturbs the step map by less than the eigen-solver's own backward error
/// (`O(n eps)`, about `1e-13` relative at `2r = 468`). The same rule as
/// `fe_core::analysis::DECOUPLING_TOL` for the undamped modes (the two crates are
/// independent of each other).
pub const DECOUPLING_TOL: f64 = 1e-14;

/// The parts of the coordinates coupled, directly or through others, by an entry of `M`,
/// `C` or `K` above [`DECOUPLING_TOL`] (a zero diagonal entry makes every nonzero entry
/// of its row and column a coupling); each part as its ascending coordinates, in the
/// order of their first coordinate. A beam's axial motion is one part and its bending
/// (the two planes, joined by the gyroscopic terms) another.
pub fn coupled_parts(mats: &[MatRef<'_, f64>], r: usize) -> Vec<Vec<usize>> {
    fn find(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    let mut parent: Vec<usize> = (0..r).collect();
    for a in mats {
        for j in 0..r {
            let ajj = a[(j, j)].abs();
            for i in 0..r {
                let v = a[(i, j)].abs();
                if i == j || v == 0.0 || v <= DECOUPLING_TOL * (a[(i, i)].abs() * ajj).sqrt() {
                    continue;
                }
                let (x, y) = (find(&mut parent, i), find(&mut parent, j));
                if x != y {
                    parent[x.max(y)] = x.min(y);
                }
            }
        }
    }
    let mut index = vec![usize::MAX; r];
    let mut parts: Vec<Vec<usize>> = Vec::new();
    for i in 0..r {
        let root = find(&mut parent, i);
        if index[root] == usize::MAX {
            index[root] = parts.len();
            parts.push(Vec::new());
        }
        parts[index[root]].push(i);
    }
    parts
}

/// [`eigen`] of the step map of `r` coordinates part by part ([`coupled_parts`]): the
/// step map of each part is the block of `Phi` on its states (`x_i` and `w_i`, `i` in
/// the part), the entries of `Phi` between parts (at most round-off, see
/// [`DECOUPLING_TOL`]) are dropped, and the eigenvectors, zero outside their part, are
/// merged in the layout of [`eigen`] (the pairs' first columns, part by part, then their
/// second columns, then the real eigenvalues). A single part is [`eigen`] itself. The
/// cost is the sum of the parts' cubes instead of the whole's.
fn eigen_by_parts(phi: &Mat<f64>, parts: &[Vec<usize>], r: usize) -> Result<Eigen, NewmarkError> {
    if parts.len() <= 1 {
        return eigen(phi);
    }
    let n = phi.nrows();
    let solved: Vec<(Vec<usize>, Eigen)> = parts
        .iter()
        .map(|p| {
            let states: Vec<usize> = p.iter().copied().chain(p.iter().map(|&i| r + i)).collect();
            let sub = Mat::<f64>::from_fn(states.len(), states.len(), |i, j| phi[(states[i], states[j])]);
            eigen(&sub).map(|e| (states, e))
        })
        .collect::<Result<_, _>>()?;
    let np: usize = solved.iter().map(|(_, e)| e.pairs.len()).sum();
    let mut w = Mat::<f64>::zeros(n, n);
    let (mut pairs, mut reals) = (Vec::with_capacity(np), Vec::new());
    let (mut kp, mut kr) = (0, 2 * np);
    for (states, e) in &solved {
        let npp = e.pairs.len();
        let scatter = |w: &mut Mat<f64>, src: usize, dst: usize| {
            for (l, &g) in states.iter().enumerate() {
                w[(g, dst)] = e.w[(l, src)];
            }
        };
        for k in 0..npp {
            scatter(&mut w, k, kp + k);
            scatter(&mut w, npp + k, np + kp + k);
        }
        for k in 0..e.reals.len() {
            scatter(&mut w, 2 * npp + k, kr + k);
        }
        kp += npp;
        kr += e.reals.len();
        pairs.extend_from_slice(&e.pairs);
        reals.extend_from_slice(&e.reals);
    }
    Ok(Eigen { w, pairs, reals })
}

/// Estimate of the 2-norm condition number `||W|| ||W^{-1}||` by power iterations on
/// `W^T W` and `W^{-1} W^{-T}` (from a fixed start: deterministic; each until its
/// estimate changes by less than 1e-6 of itself from one iteration to the next, at most
/// 30): a lower bound, within a small factor of the true value unless the top singular
/// values cluster, which only makes the iteration slower, not the bound looser. The
/// estimate guards against an ill-conditioned basis ([`MAX_CONDITION`], orders of
/// magnitude above the values met): its last digits do not matter.
fn condition(w: &Mat<f64>, lu: &Lu) -> f64 {
    let n = w.nrows();
    let start = || Mat::<f64>::from_fn(n, 1, |i, _| 1.0 + ((i * 7 + 3) % 11) as f64 / 11.0);
    let power = |apply: &dyn Fn(&Mat<f64>) -> Mat<f64>| {
        let mut x = start();
        let mut est: f64 = 0.0;
        for _ in 0..30 {
            let nx = x.norm_l2();
            x = Mat::from_fn(n, 1, |i, _| x[(i, 0)] / nx);
            let y = apply(&x);
            let prev = std::mem::replace(&mut est, y.norm_l2());
            x = y;
            if (est - prev).abs() <= 1e-6 * est {
                break;
            }
        }
        est.sqrt()
    };
    let big = power(&|x| mul(w.transpose(), mul(w.as_ref(), x.as_ref()).as_ref()));
    let small_inv = power(&|x| {
        let mut y = x.clone();
        lu.solve_transpose(y.as_mut());
        lu.solve(y.as_mut());
        y
    });
    big * small_inv
}

/// The diagonalised average-acceleration integrator of the dense system
/// `M q'' + C q' + K q + T^T f(T q, t) = B u(t)` (`r` coordinates, `p` load patterns,
/// `m` nonlinear DOFs): the algorithm and its conditioning are in the module docs.
///
/// A step is `2 (2r m) + 2r p + O(r)` multiply-adds plus the condensed Newton; no
/// allocation; deterministic (sequential loops in a fixed order). The states are
/// [`ModalState`]s; [`OutputMap`] reads coordinates from them.
#[derive(Clone)]
pub struct ModalIntegrator {
    r: usize,
    p: usize,
    m: usize,
    dt: f64,
    opts: NewtonOptions,
    sel: Selection,
    np: usize,
    /// The constant matrices that a step reads, owned by each clone: a copy made for a
    /// run on another thread lives in that thread's memory, and no cache line of it is
    /// shared with data that another core writes. A few hundred kB.
    hot: StepMatrices,
    /// The other constant matrices (start states, physical states), shared by the clones.
    mx: Arc<Matrices>,
    cond: f64,
    cn: Condensed,
    q_new: Vec<f64>,
    lw: Vec<f64>,
    load_buf: Vec<f64>,
}

/// The constant matrices of a [`ModalIntegrator`]'s step.
#[derive(Clone)]
struct StepMatrices {
    /// `c` of each pair, then the real eigenvalues (length np + nreal).
    diag_c: Vec<f64>,
    /// `d` of each pair.
    diag_d: Vec<f64>,
    /// `(D + I) g_f`, column-major 2r x m.
    e_mat: Vec<f64>,
    /// `g_u`, column-major 2r x p.
    g_u: Vec<f64>,
    /// `Y^T = (T W_x)^T`, column-major 2r x m.
    y_t: Vec<f64>,
}

/// The constant matrices of a [`ModalIntegrator`] outside its step.
struct Matrices {
    /// `g_f`, column-major 2r x m.
    g_f: Vec<f64>,
    w: Mat<f64>,
    w_lu: Lu,
    /// `A = K_hat^{-1} T^T`, r x m.
    a_mat: Mat<f64>,
    mass_lu: Lu,
    damp: Mat<f64>,
    stiff: Mat<f64>,
    loads: Mat<f64>,
}

/// What [`ModalIntegrator::new`] computes from the system before the eigen-solution.
struct StepMap {
    phi: Mat<f64>,
    /// `K_hat^{-1} [T^T | B]`, r x (m + p).
    inputs: Mat<f64>,
}

fn step_map(
    m: &Mat<f64>,
    c: &Mat<f64>,
    k: &Mat<f64>,
    b: &Mat<f64>,
    t: &Selection,
    dt: f64,
) -> Result<StepMap, NewmarkError> {
    let r = m.nrows();
    let (p, msel) = (b.ncols(), t.dim());
    let (a0, a1) = (4.0 / (dt * dt), 2.0 / dt);
    let k_hat = Mat::<f64>::from_fn(r, r, |i, j| a0 * m[(i, j)] + a1 * c[(i, j)] + k[(i, j)]);
    let lu = Lu::new(k_hat, "K_hat")?;
    let mut rhs = Mat::<f64>::zeros(r, 2 * r + msel + p);
    for j in 0..r {
        for i in 0..r {
            rhs[(i, j)] = m[(i, j)];
            rhs[(i, r + j)] = k[(i, j)];
        }
    }
    for i in 0..msel {
        for (j, v) in t.row(i) {
            rhs[(j, 2 * r + i)] += v;
        }
    }
    for j in 0..p {
        for i in 0..r {
            rhs[(i, 2 * r + msel + j)] = b[(i, j)];
        }
    }
    lu.solve(rhs.as_mut());
    if (0..rhs.ncols()).any(|j| (0..r).any(|i| !rhs[(i, j)].is_finite())) {
        return Err(NewmarkError::NotFactorisable {
            matrix: "K_hat",
            reason: "K_hat^{-1} [M | K | T^T | B] is not finite".into(),
        });
    }
    // z = [x; w], w = (dt/2) v: Phi = [I - 2 P_K, (8/dt^2) P_M; -2 P_K, (8/dt^2) P_M - I]
    let b8 = 8.0 / (dt * dt);
    let phi = Mat::<f64>::from_fn(2 * r, 2 * r, |i, j| {
        let (ib, jb) = (i / r, j / r);
        let (ii, jj) = (i % r, j % r);
        let eye = if ii == jj { 1.0 } else { 0.0 };
        match (ib, jb) {
            (0, 0) => eye - 2.0 * rhs[(ii, r + jj)],
            (0, _) => b8 * rhs[(ii, jj)],
            (_, 0) => -2.0 * rhs[(ii, r + jj)],
            _ => b8 * rhs[(ii, jj)] - eye,
        }
    });
    let inputs = Mat::<f64>::from_fn(r, msel + p, |i, j| rhs[(i, 2 * r + j)]);
    Ok(StepMap { phi, inputs })
}

/// Column `j` of a column-major matrix with `n` rows.
fn col(v: &[f64], n: usize, j: usize) -> &[f64] {
    &v[j * n..(j + 1) * n]
}

/// `y (+)= alpha A x` for a column-major `nrows x ncols` slice (faer's kernel, sequential).
fn product(a: &[f64], nrows: usize, ncols: usize, x: &[f64], alpha: f64, accum: Accum, y: &mut [f64]) {
    matmul(
        MatMut::from_column_major_slice_mut(y, nrows, 1),
        accum,
        MatRef::from_column_major_slice(a, nrows, ncols),
        MatRef::from_column_major_slice(x, ncols, 1),
        alpha,
        Par::Seq,
    );
}

/// `y = A^T x` for a column-major `nrows x ncols` slice `A` (dot products of its columns).
fn product_t(a: &[f64], nrows: usize, ncols: usize, x: &[f64], y: &mut [f64]) {
    matmul(
        MatMut::from_column_major_slice_mut(y, ncols, 1),
        Accum::Replace,
        MatRef::from_column_major_slice(a, nrows, ncols).transpose(),
        MatRef::from_column_major_slice(x, nrows, 1),
        1.0,
        Par::Seq,
    );
}

/// The modal matrices of the integrator, from the eigen-decomposition and the inputs.
struct Modal {
    g_f: Vec<f64>,
    g_u: Vec<f64>,
    e_mat: Vec<f64>,
    y_t: Vec<f64>,
    diag_c: Vec<f64>,
    diag_d: Vec<f64>,
}

fn modal_matrices(eig: &Eigen, w_lu: &Lu, inputs: &Mat<f64>, t: &Selection) -> Modal {
    let (n2, r) = (eig.w.nrows(), inputs.nrows());
    let (msel, np) = (t.dim(), eig.pairs.len());
    let mut g = Mat::<f64>::from_fn(n2, inputs.ncols(), |i, j| inputs[(i % r, j)]);
    w_lu.solve(g.as_mut());
    let flat = |j0: usize, j1: usize| -> Vec<f64> {
        (j0..j1).flat_map(|j| (0..n2).map(move |i| (i, j))).map(|(i, j)| g[(i, j)]).collect()
    };
    let g_f = flat(0, msel);
    let g_u = flat(msel, inputs.ncols());
    let diag_c: Vec<f64> = eig.pairs.iter().map(|p| p.0).chain(eig.reals.iter().copied()).collect();
    let diag_d: Vec<f64> = eig.pairs.iter().map(|p| p.1).collect();
    // (D + I) g_f, block by block
    let mut e_mat = vec![0.0; n2 * msel];
    for j in 0..msel {
        let (gc, ec) = (col(&g_f, n2, j), &mut e_mat[j * n2..(j + 1) * n2]);
        for k in 0..np {
            let (c, d) = (diag_c[k] + 1.0, diag_d[k]);
            ec[k] = c * gc[k] + d * gc[np + k];
            ec[np + k] = -d * gc[k] + c * gc[np + k];
        }
        for k in 2 * np..n2 {
            ec[k] = (diag_c[k - np] + 1.0) * gc[k];
        }
    }
    let mut y_t = vec![0.0; n2 * msel];
    let mut yc = vec![0.0; msel];
    let mut wx = vec![0.0; r];
    for c in 0..n2 {
        for (i, v) in wx.iter_mut().enumerate() {
            *v = eig.w[(i, c)];
        }
        t.apply(&wx, &mut yc);
        for i in 0..msel {
            y_t[c + i * n2] = yc[i];
        }
    }
    Modal { g_f, g_u, e_mat, y_t, diag_c, diag_d }
}

impl ModalIntegrator {
    /// Builds the integrator for step `dt` (s) of the dense `r x r` system `M`, `C`, `K`
    /// with load patterns `loads` (`r x p`) and the selection `t` (`m x r`): the step map,
    /// its real eigen-decomposition (`O((2r)^3)`, the cost of the preparation), the modal
    /// input and output matrices. `params` must be the average-acceleration rule.
    ///
    /// # Errors
    ///
    /// [`NewmarkError::InvalidParameter`] for another scheme or a bad `dt`;
    /// [`NewmarkError::Dimension`], [`NewmarkError::NonFinite`] for bad inputs;
    /// [`NewmarkError::NotFactorisable`] if `K_hat`, `M` or the eigenvectors are singular or
    /// the eigen-solution fails; [`NewmarkError::IllConditioned`] above [`MAX_CONDITION`] or
    /// if the modal form does not reproduce the condensed compliance.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        m: MatRef<'_, f64>,
        c: MatRef<'_, f64>,
        k: MatRef<'_, f64>,
        loads: MatRef<'_, f64>,
        t: Selection,
        dt: f64,
        params: NewmarkParams,
        opts: NewtonOptions,
    ) -> Result<Self, NewmarkError> {
        params.validate()?;
        opts.validate()?;
        let aa = NewmarkParams::average_acceleration();
        if (params.gamma, params.beta, params.alpha) != (aa.gamma, aa.beta, aa.alpha) {
            return Err(NewmarkError::InvalidParameter {
                name: "alpha",
                value: params.alpha,
                reason: "the modal form is that of the average-acceleration rule (gamma = 1/2, beta = 1/4, alpha = 0)",
            });
        }
        if !(dt.is_finite() && dt > 0.0) {
            return Err(NewmarkError::InvalidParameter { name: "dt", value: dt, reason: "must be finite and > 0" });
        }
        let r = m.nrows();
        let (mass, damp, stiff) = (dense("M", m, r, r)?, dense("C", c, r, r)?, dense("K", k, r, r)?);
        let loads = dense("loads", loads, r, loads.ncols())?;
        check_len("selection columns", r, t.n())?;
        let (p, msel) = (loads.ncols(), t.dim());
        let sm = step_map(&mass, &damp, &stiff, &loads, &t, dt)?;
        let parts = coupled_parts(&[mass.as_ref(), damp.as_ref(), stiff.as_ref()], r);
        let eig = eigen_by_parts(&sm.phi, &parts, r)?;
        let w_lu = Lu::new(eig.w.clone(), "eigenvector matrix")?;
        let cond = condition(&eig.w, &w_lu);
        if cond.is_nan() || cond > MAX_CONDITION {
            return Err(NewmarkError::IllConditioned {
                what: "eigenvector matrix of the step map",
                value: cond,
                limit: MAX_CONDITION,
            });
        }
        let md = modal_matrices(&eig, &w_lu, &sm.inputs, &t);
        let n2 = 2 * r;
        let a_mat = Mat::<f64>::from_fn(r, msel, |i, j| sm.inputs[(i, j)]);
        // S = T A directly, and its modal reproduction Y g_f
        let mut s_mat = vec![0.0; msel * msel];
        let mut s_modal = vec![0.0; msel * msel];
        for j in 0..msel {
            let aj: Vec<f64> = (0..r).map(|i| a_mat[(i, j)]).collect();
            t.apply(&aj, &mut s_mat[j * msel..(j + 1) * msel]);
            product_t(&md.y_t, n2, msel, col(&md.g_f, n2, j), &mut s_modal[j * msel..(j + 1) * msel]);
        }
        let diff: Vec<f64> = s_mat.iter().zip(&s_modal).map(|(a, b)| a - b).collect();
        let mismatch = norm2(&diff) / norm2(&s_mat).max(f64::MIN_POSITIVE);
        if (mismatch.is_nan() || mismatch > MAX_COMPLIANCE_MISMATCH) && msel > 0 {
            return Err(NewmarkError::IllConditioned {
                what: "modal reproduction of the condensed compliance (relative difference)",
                value: mismatch,
                limit: MAX_COMPLIANCE_MISMATCH,
            });
        }
        let mass_lu = Lu::new(mass, "M")?;
        Ok(ModalIntegrator {
            r,
            p,
            m: msel,
            dt,
            opts,
            sel: t,
            np: eig.pairs.len(),
            hot: StepMatrices { diag_c: md.diag_c, diag_d: md.diag_d, e_mat: md.e_mat, g_u: md.g_u, y_t: md.y_t },
            mx: Arc::new(Matrices { g_f: md.g_f, w: eig.w, w_lu, a_mat, mass_lu, damp, stiff, loads }),
            cond,
            cn: Condensed::new(s_mat, msel, 1.0),
            q_new: vec![0.0; n2],
            lw: vec![0.0; p],
            load_buf: vec![0.0; p],
        })
    }

    /// A fingerprint of the modal coordinates (FNV-1a 64 of the bits of the eigenvalues
    /// and of the modal input and output matrices): two integrators whose states mean the
    /// same numbers have the same one. A state saved by one integrator may be restored
    /// into another only if they agree (a program whose eigen-solution orders or scales
    /// the modes otherwise gives its states another meaning, with the same shape).
    pub fn fingerprint(&self) -> u64 {
        let h = &self.hot;
        crate::dense::fingerprint(&[&h.diag_c, &h.diag_d, &h.e_mat, &h.g_u, &h.y_t])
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
    /// The estimated condition number of the eigenvector matrix (see the module docs).
    pub fn condition(&self) -> f64 {
        self.cond
    }
    /// Number of complex pairs and of real eigenvalues of the step map.
    pub fn eigen_counts(&self) -> (usize, usize) {
        (self.np, 2 * self.r - 2 * self.np)
    }
    /// The condensed compliance `S = T K_hat^{-1} T^T`, column-major m x m.
    pub fn condensed_compliance(&self) -> &[f64] {
        &self.cn.s_mat
    }
}

impl ModalIntegrator {
    /// The initial state at `t0` from the coordinates' `x0`, `v0` (length r) and the load
    /// amplitudes `u0` (length p): evaluates `f(T x0, t0)` and projects
    /// `[x0; (dt/2) v0]` on the modes. Calls `nl.accept(t0, T x0)`.
    pub fn initial_state<N: Nonlinearity + ?Sized>(
        &self,
        x0: &[f64],
        v0: &[f64],
        t0: f64,
        u0: &[f64],
        nl: &mut N,
    ) -> Result<ModalState, NewmarkError> {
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
        let (mut f, mut jac) = (vec![0.0; m], vec![0.0; m * m]);
        if m > 0 {
            nl.eval(t0, &y, &mut f, &mut jac).map_err(|source| NewmarkError::Nonlinearity { time: t0, source })?;
            if first_non_finite(&f) {
                return Err(NewmarkError::NonFinite { time: t0, quantity: "f_nl" });
            }
            if first_non_finite(&jac) {
                return Err(NewmarkError::NonFinite { time: t0, quantity: "jacobian" });
            }
        }
        let h2 = 0.5 * self.dt;
        let mut z = Mat::<f64>::from_fn(2 * r, 1, |i, _| if i < r { x0[i] } else { h2 * v0[i - r] });
        self.mx.w_lu.solve(z.as_mut());
        let mut q: Vec<f64> = (0..2 * r).map(|i| z[(i, 0)]).collect();
        if m > 0 {
            product(&self.mx.g_f, 2 * r, m, &f, 1.0, Accum::Add, &mut q);
        }
        nl.accept(t0, &y);
        Ok(ModalState { t: t0, y, f_nl: f, jac, f_ext: u0.to_vec(), steps: 0, q, t_start: t0 })
    }

    fn check_state(&self, st: &ModalState) -> Result<(), NewmarkError> {
        let m = self.m;
        check_len("state.q", 2 * self.r, st.q.len())?;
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
        state: &mut ModalState,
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
        state: &mut ModalState,
        load_next: &[f64],
        nl: &mut N,
    ) -> Result<StepInfo, NewmarkError> {
        let (m, n2, np) = (self.m, 2 * self.r, self.np);
        let t1 = state.t_start + (state.steps + 1) as f64 * self.dt;
        if first_non_finite(load_next) {
            return Err(NewmarkError::NonFinite { time: t1, quantity: "load" });
        }
        // q_{n+1} = D q_n - (D + I) g_f f_n + g_u (u_n + u_{n+1})
        {
            let (q, qn) = (&state.q, &mut self.q_new);
            let (c, d) = (&self.hot.diag_c, &self.hot.diag_d);
            for k in 0..np {
                let (a, b) = (q[k], q[np + k]);
                qn[k] = c[k] * a + d[k] * b;
                qn[np + k] = c[k] * b - d[k] * a;
            }
            for k in 2 * np..n2 {
                qn[k] = c[k - np] * q[k];
            }
        }
        for k in 0..self.p {
            self.lw[k] = state.f_ext[k] + load_next[k];
        }
        product(&self.hot.g_u, n2, self.p, &self.lw, 1.0, Accum::Add, &mut self.q_new);
        let mut info = StepInfo::default();
        if m > 0 {
            product(&self.hot.e_mat, n2, m, &state.f_nl, -1.0, Accum::Add, &mut self.q_new);
            product_t(&self.hot.y_t, n2, m, &self.q_new, &mut self.cn.y0);
            if first_non_finite(&self.cn.y0) {
                return Err(NewmarkError::NonFinite { time: t1, quantity: "y0" });
            }
            self.cn.solve((&state.y, &state.f_nl, &state.jac), t1, nl, &self.opts, &mut info)?;
        } else if first_non_finite(&self.q_new) {
            return Err(NewmarkError::NonFinite { time: t1, quantity: "x" });
        }
        std::mem::swap(&mut state.q, &mut self.q_new);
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
        state: &mut ModalState,
        n_steps: usize,
        decimation: usize,
        mut load: Lo,
        nl: &mut N,
        mut observer: Ob,
    ) -> Result<RunStats, NewmarkError>
    where
        Lo: FnMut(f64, &mut [f64]),
        Ob: FnMut(&ModalState) -> ControlFlow<()>,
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

    /// The rows that read `outputs` from a state (see [`OutputMap`]). The acceleration is
    /// the equation of motion's, `M^{-1} (B u - T^T f - C v - K x)`.
    ///
    /// # Errors
    ///
    /// [`NewmarkError::InvalidParameter`] for a coordinate `>= r`.
    pub fn output_map(&self, outputs: &[Output]) -> Result<OutputMap, NewmarkError> {
        let (r, n2, m, p) = (self.r, 2 * self.r, self.m, self.p);
        let k = outputs.len();
        let (mut rq, mut rf, mut ru) = (vec![0.0; k * n2], vec![0.0; k * m], vec![0.0; k * p]);
        let rv = 2.0 / self.dt;
        for (o, out) in outputs.iter().enumerate() {
            let (Output::Displacement(i) | Output::Velocity(i) | Output::Acceleration(i)) = *out;
            if i >= r {
                return Err(NewmarkError::InvalidParameter {
                    name: "output coordinate",
                    value: i as f64,
                    reason: "must be below the number of coordinates",
                });
            }
            let (rq, rf, ru) =
                (&mut rq[o * n2..(o + 1) * n2], &mut rf[o * m..(o + 1) * m], &mut ru[o * p..(o + 1) * p]);
            match *out {
                Output::Displacement(i) => {
                    (0..n2).for_each(|c| rq[c] = self.mx.w[(i, c)]);
                    (0..m).for_each(|j| rf[j] = -self.mx.a_mat[(i, j)]);
                }
                Output::Velocity(i) => {
                    (0..n2).for_each(|c| rq[c] = rv * self.mx.w[(r + i, c)]);
                    (0..m).for_each(|j| rf[j] = -rv * self.mx.a_mat[(i, j)]);
                }
                Output::Acceleration(i) => self.acceleration_row(i, rq, rf, ru),
            }
        }
        Ok(OutputMap { k, n2, m, p, rq, rf, ru })
    }

    /// The rows of `a_i = g^T (B u - T^T f - C v - K x)`, `g = M^{-T} e_i`, with
    /// `x = W_x (q - g_f f)`, `v = (2/dt) W_w (q - g_f f)` and `W_x g_f = W_w g_f = A`.
    fn acceleration_row(&self, i: usize, rq: &mut [f64], rf: &mut [f64], ru: &mut [f64]) {
        let (r, n2, m) = (self.r, 2 * self.r, self.m);
        let rv = 2.0 / self.dt;
        let mut g = Mat::<f64>::zeros(r, 1);
        g[(i, 0)] = 1.0;
        self.mx.mass_lu.solve_transpose(g.as_mut());
        let kg = mul(self.mx.stiff.transpose(), g.as_ref());
        let cg = mul(self.mx.damp.transpose(), g.as_ref());
        for c in 0..n2 {
            rq[c] =
                -(0..r).map(|j| kg[(j, 0)] * self.mx.w[(j, c)] + rv * cg[(j, 0)] * self.mx.w[(r + j, c)]).sum::<f64>();
        }
        let gv: Vec<f64> = (0..r).map(|j| g[(j, 0)]).collect();
        let mut tg = vec![0.0; m];
        self.sel.apply(&gv, &mut tg);
        for jf in 0..m {
            rf[jf] = (0..r).map(|j| (kg[(j, 0)] + rv * cg[(j, 0)]) * self.mx.a_mat[(j, jf)]).sum::<f64>() - tg[jf];
        }
        for (jp, u) in ru.iter_mut().enumerate() {
            *u = (0..r).map(|j| g[(j, 0)] * self.mx.loads[(j, jp)]).sum::<f64>();
        }
    }

    /// The whole physical state of the coordinates (`x`, `v`, `a` of length r) at the
    /// state's time: `O(r^2)`, allocates; for inspection, not for every step.
    pub fn physical_state(&self, st: &ModalState) -> State {
        let (r, n2, m) = (self.r, 2 * self.r, self.m);
        let mut xi = st.q.clone();
        if m > 0 {
            product(&self.mx.g_f, n2, m, &st.f_nl, -1.0, Accum::Add, &mut xi);
        }
        let zm = mul(self.mx.w.as_ref(), MatRef::from_column_major_slice(&xi, n2, 1));
        let z: Vec<f64> = (0..n2).map(|i| zm[(i, 0)]).collect();
        let x = z[..r].to_vec();
        let v: Vec<f64> = z[r..].iter().map(|w| 2.0 / self.dt * w).collect();
        let mut g = Mat::<f64>::zeros(r, 1);
        for j in 0..r {
            g[(j, 0)] = (0..self.p).map(|k| self.mx.loads[(j, k)] * st.f_ext[k]).sum::<f64>()
                - (0..r).map(|k| self.mx.damp[(j, k)] * v[k] + self.mx.stiff[(j, k)] * x[k]).sum::<f64>();
        }
        let mut gv: Vec<f64> = (0..r).map(|j| g[(j, 0)]).collect();
        self.sel.apply_transpose_add(&st.f_nl, -1.0, &mut gv);
        let mut gm = Mat::<f64>::from_fn(r, 1, |j, _| gv[j]);
        self.mx.mass_lu.solve(gm.as_mut());
        State {
            t: st.t,
            x,
            v,
            a: (0..r).map(|j| gm[(j, 0)]).collect(),
            y: st.y.clone(),
            f_nl: st.f_nl.clone(),
            jac: st.jac.clone(),
            f_ext: st.f_ext.clone(),
            steps: st.steps,
            t_start: st.t_start,
        }
    }
}
