//! Linear analyses of an assembled model: static solution, undamped modes, structural
//! damping, complex modes at a speed, Campbell diagrams and receptance FRFs.
//!
//! Matrix names follow the mathematics (`M`, `C`, `K`, `L`, `Phi`).
#![allow(non_snake_case)]

use std::f64::consts::PI;

use faer::linalg::solvers::Solve;
use faer::linalg::triangular_solve::{solve_lower_triangular_in_place, solve_upper_triangular_in_place};
use faer::sparse::{SparseColMat, SymbolicSparseColMat, Triplet};
use faer::{Mat, MatRef, Par, Side, c64};

use crate::{FeError, LinearSystem};

type Sp = SparseColMat<usize, f64>;

/// Parallelism of the dense kernels: sequential, always. The analyses are bit-for-bit
/// reproducible whatever the number of threads (results feed time simulations that must
/// be identical run to run), and the problems are small enough (n <= a few thousand)
/// that parallelism pays at the level of independent operating points (speeds, cases)
/// instead, which callers parallelise themselves.
fn par() -> Par {
    Par::Seq
}

/// Working-memory budget of the dense kernels (bytes): 2 GiB. Dense paths (the dense
/// eigen-solvers, full state-space complex modes, dense structural damping, dense FRF
/// solves) estimate their memory from the problem size first and return
/// [`FeError::TooLarge`] above it instead of failing to allocate. With the estimates below
/// the dense undamped solver reaches about 5800 DOFs, full complex modes about 3300;
/// larger models use the sparse subspace iteration, the reduced modal basis and
/// [`complex_modes_damped`] / [`receptance_damped`], which build no `n x n` matrix.
pub const DENSE_MEMORY_LIMIT: u64 = 2 << 30;

/// Refuses an analysis whose estimated working memory, `n_mats` dense `n x n` f64
/// matrices plus `extra` bytes, is above [`DENSE_MEMORY_LIMIT`]. Overflow-free (f64).
fn check_memory(what: &'static str, n: usize, n_mats: f64, extra: f64) -> Result<(), FeError> {
    let bytes = n_mats * 8.0 * (n as f64) * (n as f64) + extra;
    if bytes > DENSE_MEMORY_LIMIT as f64 {
        return Err(FeError::TooLarge {
            what,
            n_dof: n,
            needed_mb: (bytes / 1e6).ceil().min(u64::MAX as f64) as u64,
            limit_mb: DENSE_MEMORY_LIMIT / 1_000_000,
        });
    }
    Ok(())
}

/// Whether the dense undamped eigen-solver fits [`DENSE_MEMORY_LIMIT`] for `n` DOFs.
pub fn dense_modes_fit(n: usize) -> bool {
    check_memory("", n, DENSE_MODES_MATS, 0.0).is_ok()
}

/// Dense `n x n` matrices alive at once in [`dense_modes`] (M, L, K, the congruence
/// copies, eigenvectors, scratch).
const DENSE_MODES_MATS: f64 = 8.0;

fn check_square(what: &'static str, a: &Sp, n: usize) -> Result<(), FeError> {
    if a.nrows() != n || a.ncols() != n {
        return Err(FeError::DimensionMismatch { what, expected: n, got: a.nrows().max(a.ncols()) });
    }
    Ok(())
}

fn check_dense(what: &'static str, a: Option<&Mat<f64>>, n: usize) -> Result<(), FeError> {
    if let Some(a) = a
        && (a.nrows() != n || a.ncols() != n)
    {
        return Err(FeError::DimensionMismatch { what, expected: n, got: a.nrows().max(a.ncols()) });
    }
    Ok(())
}

/// `y = A x` for sparse CSC `A` and dense `x`.
pub fn sparse_times_dense(A: &Sp, x: MatRef<'_, f64>) -> Mat<f64> {
    let mut y = Mat::<f64>::zeros(A.nrows(), x.ncols());
    faer::sparse::linalg::matmul::sparse_dense_matmul(y.as_mut(), faer::Accum::Replace, A.as_ref(), x, 1.0, Par::Seq);
    y
}

// ---------------------------------------------------------------------------------------
// static
// ---------------------------------------------------------------------------------------

/// Solves `K x = f` by sparse Cholesky (`K` symmetric positive definite).
///
/// A singular `K` (an unconstrained rigid-body motion, a node without stiffness) is reported
/// as [`FeError::Singular`]: either the factorisation meets a non-positive pivot, or (round-off
/// pivot) the solution's norm shows a condition number above `1e12` (the lower bound
/// `||K||_1 ||x||_1 / ||f||_1`).
pub fn static_solve(k: &Sp, f: &[f64]) -> Result<Vec<f64>, FeError> {
    let n = k.nrows();
    check_square("static_solve: K", k, n)?;
    if f.len() != n {
        return Err(FeError::DimensionMismatch { what: "static_solve: f", expected: n, got: f.len() });
    }
    if let Some((i, v)) = f.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        let _ = i;
        return Err(FeError::invalid("static_solve: f", *v, "load vector must be finite"));
    }
    let hint = "unconstrained rigid-body motion or DOF without stiffness";
    let llt = k.sp_cholesky(Side::Lower).map_err(|e| match e {
        faer::sparse::linalg::LltError::Numeric(faer::linalg::cholesky::llt::factor::LltError::NonPositivePivot {
            index,
        }) => FeError::Singular { what: "stiffness", index, hint },
        _ => FeError::Numerical("sparse Cholesky of K"),
    })?;
    let mut x = Mat::<f64>::from_fn(n, 1, |i, _| f[i]);
    llt.solve_in_place(x.as_mut());
    let xs: Vec<f64> = (0..n).map(|i| x[(i, 0)]).collect();
    let f1: f64 = f.iter().map(|v| v.abs()).sum();
    let x1: f64 = xs.iter().map(|v| v.abs()).sum();
    let k1 = norm1(k);
    if xs.iter().any(|v| !v.is_finite()) || (f1 > 0.0 && k1 * x1 > 1e12 * f1) {
        let index = xs.iter().enumerate().max_by(|a, b| a.1.abs().total_cmp(&b.1.abs())).map_or(0, |(i, _)| i);
        return Err(FeError::Singular { what: "stiffness", index, hint });
    }
    Ok(xs)
}

/// Matrix 1-norm (max column sum).
fn norm1(a: &Sp) -> f64 {
    let cp = a.symbolic().col_ptr();
    (0..a.ncols()).map(|j| a.val()[cp[j]..cp[j + 1]].iter().map(|v| v.abs()).sum::<f64>()).fold(0.0, f64::max)
}

// ---------------------------------------------------------------------------------------
// undamped modes
// ---------------------------------------------------------------------------------------

/// Undamped normal modes.
#[derive(Debug, Clone)]
pub struct RealModes {
    /// Eigenvalues `omega^2` (rad^2/s^2), ascending; slightly negative values are round-off
    /// of rigid-body modes, clearly negative ones mean an unstable (negative) stiffness.
    pub eigenvalues: Vec<f64>,
    /// Natural frequencies (Hz), `sqrt(max(omega^2, 0)) / (2 pi)`.
    pub frequencies_hz: Vec<f64>,
    /// Mode shapes, one column per mode, mass-normalised: `Phi^T M Phi = I`.
    pub shapes: Mat<f64>,
}

/// Dense Cholesky factor `L` of `M = L L^T`.
fn mass_cholesky(m: &Sp) -> Result<Mat<f64>, FeError> {
    check_memory("dense Cholesky factorisation of M", m.nrows(), 2.0, 0.0)?;
    let Md = m.to_dense();
    let llt = Md.llt(Side::Lower).map_err(|e| match e {
        faer::linalg::cholesky::llt::factor::LltError::NonPositivePivot { index } => FeError::Singular {
            what: "mass",
            index,
            hint: "a free DOF carries no mass or inertia (give it mass, or fix it)",
        },
    })?;
    Ok(llt.L().to_owned())
}

/// `L^{-1} A L^{-T}` for dense `A`.
fn congruence(L: MatRef<'_, f64>, A: MatRef<'_, f64>) -> Mat<f64> {
    let mut X = A.to_owned();
    solve_lower_triangular_in_place(L, X.as_mut(), par());
    let mut Y = X.transpose().to_owned();
    solve_lower_triangular_in_place(L, Y.as_mut(), par());
    // Y = L^{-1} A^T L^{-T}
    Y.transpose().to_owned()
}

/// Symmetric eigen-decomposition (ascending eigenvalues, orthonormal eigenvectors) by
/// tridiagonalisation and the implicit QR algorithm.
///
/// faer 0.24's divide-and-conquer tridiagonal solver (used by `self_adjoint_eigen` from
/// n = 128) returns wrong eigenvectors for matrices with exactly repeated eigenvalues, which
/// every axisymmetric rotor has (two identical bending planes): residuals of 5e-4 were
/// observed at n = 256. The QR algorithm is slower (about 3x) but accurate for them.
pub fn symmetric_eigen(A: MatRef<'_, f64>) -> Result<(Vec<f64>, Mat<f64>), FeError> {
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::linalg::evd::{ComputeEigenvectors, SelfAdjointEvdParams, self_adjoint_evd, self_adjoint_evd_scratch};
    let n = A.nrows();
    let mut params: SelfAdjointEvdParams = faer::auto!(f64);
    params.recursion_threshold = usize::MAX;
    let mut s = faer::diag::Diag::<f64>::zeros(n);
    let mut U = Mat::<f64>::zeros(n, n);
    let p = par();
    let mut buf = MemBuffer::new(self_adjoint_evd_scratch::<f64>(n, ComputeEigenvectors::Yes, p, params.into()));
    self_adjoint_evd(A, s.as_mut(), Some(U.as_mut()), p, MemStack::new(&mut buf), params.into())
        .map_err(|_| FeError::Numerical("symmetric eigen-solver"))?;
    let s: Vec<f64> = s.column_vector().iter().copied().collect();
    // ascending order (the QR path sorts already; keep it explicit)
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| s[a].total_cmp(&s[b]));
    let vals = order.iter().map(|&i| s[i]).collect();
    let vecs = Mat::<f64>::from_fn(n, n, |r, c| U[(r, order[c])]);
    Ok((vals, vecs))
}

/// Lowest `n_modes` eigenpairs of `K phi = lambda M phi` by shift-invert block subspace
/// iteration with Rayleigh-Ritz (Bathe): `X = (K - sigma M)^{-1} M Q`, Ritz pairs of
/// `(X^T K X, X^T M X)`, `Q = X V`, with `p = max(2 n_modes, n_modes + 8)` vectors and the
/// sparse Cholesky factorisation of `K - sigma M` computed once. The shift `sigma < 0`
/// (a tiny fraction of `max K_ii / M_ii`, larger if needed) keeps the factorisation
/// positive definite with rigid-body modes. Converged when every wanted pair has
/// `|K q - lambda M q| <= 1e-9 max(|lambda|, 1e-6 t) |M q|`, `t = max K_ii/M_ii`.
/// Returns `None` (caller falls back to the dense solver) if no shift gives a positive
/// definite `K - sigma M` (e.g. a strongly negative stiffness) or it does not converge.
fn subspace_modes(m: &Sp, k: &Sp, n_modes: usize, start: Option<&Mat<f64>>) -> Option<(RealModes, Mat<f64>)> {
    let n = m.nrows();
    let nm = n_modes.min(n);
    if nm == 0 {
        return None;
    }
    let p = (2 * nm).max(nm + 8).min(n);
    // blocks of n x p (Q, X, K X, M X, the products) and p x p Ritz matrices
    if check_memory("subspace iteration", p, 8.0, 10.0 * 8.0 * n as f64 * p as f64).is_err() {
        return None;
    }
    let Md = |x: MatRef<'_, f64>| sparse_times_dense(m, x);
    let Kd = |x: MatRef<'_, f64>| sparse_times_dense(k, x);
    let diag = |a: &Sp, i: usize| -> f64 {
        let cp = a.symbolic().col_ptr();
        let ri = a.symbolic().row_idx();
        (cp[i]..cp[i + 1]).find(|&q| ri[q] == i).map_or(0.0, |q| a.val()[q])
    };
    let t = (0..n).map(|i| diag(k, i).abs() / diag(m, i).max(f64::MIN_POSITIVE)).fold(0.0, f64::max);
    // a massless DOF: let the dense path report the singular mass matrix
    if !(t.is_finite() && t > 0.0) || (0..n).any(|i| diag(m, i) <= 0.0) {
        return None;
    }
    let mut factor = None;
    for rel in [1e-8, 1e-6, 1e-4, 1e-2] {
        let sigma = -rel * t;
        let shifted = k + &(m * faer::Scale(-sigma));
        if let Ok(llt) = shifted.sp_cholesky(Side::Lower) {
            factor = Some(llt);
            break;
        }
    }
    let llt = factor?;
    // deterministic pseudo-random start (xorshift), full rank with probability one
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut Q = match start {
        // warm start from a previous (nearby) problem's Ritz block
        Some(q) if q.nrows() == n && q.ncols() == p => q.clone(),
        _ => Mat::<f64>::from_fn(n, p, |_, _| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        }),
    };
    let floor = 1e-6 * t;
    // round-off floor of a residual: |K q| is computed to ~eps ||K||_1 ||q|| per entry.
    // On fine meshes (||K|| ~ 1e17 at 0.1 mm elements) that floor is far above
    // 1e-9 lambda |M q| for the lowest modes, which then never pass the relative test;
    // they are converged when their residual is at round-off level and the eigenvalues
    // no longer move.
    let k_norm = norm1(k);
    let mut last_lam: Option<Vec<f64>> = None;
    for _ in 0..300 {
        let mut X = Md(Q.as_ref());
        llt.solve_in_place(X.as_mut());
        let KX = Kd(X.as_ref());
        let MX = Md(X.as_ref());
        let Kr = X.transpose() * &KX;
        let mut Mr = X.transpose() * &MX;
        for i in 0..p {
            for j in 0..i {
                let s = 0.5 * (Mr[(i, j)] + Mr[(j, i)]);
                Mr[(i, j)] = s;
                Mr[(j, i)] = s;
            }
        }
        let Lr = Mr.llt(Side::Lower).ok()?.L().to_owned();
        let mut A = congruence(Lr.as_ref(), Kr.as_ref());
        for i in 0..p {
            for j in 0..i {
                let s = 0.5 * (A[(i, j)] + A[(j, i)]);
                A[(i, j)] = s;
                A[(j, i)] = s;
            }
        }
        let (lam, mut V) = symmetric_eigen(A.as_ref()).ok()?;
        solve_upper_triangular_in_place(Lr.transpose(), V.as_mut(), par());
        Q = &X * &V;
        // residuals of the wanted pairs, from K X V and M X V
        let KQ = &KX * V.subcols(0, nm);
        let MQ = &MX * V.subcols(0, nm);
        let stalled = last_lam
            .as_ref()
            .is_some_and(|l: &Vec<f64>| (0..nm).all(|j| (lam[j] - l[j]).abs() <= 1e-10 * lam[j].abs().max(floor)));
        let converged = (0..nm).all(|j| {
            let mut r = 0.0;
            let mut mq = 0.0;
            let mut q2 = 0.0;
            for i in 0..n {
                let d = KQ[(i, j)] - lam[j] * MQ[(i, j)];
                r += d * d;
                mq += MQ[(i, j)] * MQ[(i, j)];
            }
            for i in 0..n {
                q2 += Q[(i, j)] * Q[(i, j)];
            }
            let r = r.sqrt();
            r <= 1e-9 * lam[j].abs().max(floor) * mq.sqrt()
                || (stalled && r <= 100.0 * f64::EPSILON * k_norm * q2.sqrt())
        });
        last_lam = Some(lam[..nm].to_vec());
        if converged {
            let eigenvalues: Vec<f64> = lam[..nm].to_vec();
            let frequencies_hz = eigenvalues.iter().map(|&l| l.max(0.0).sqrt() / (2.0 * PI)).collect();
            let shapes = Q.subcols(0, nm).to_owned();
            return Some((RealModes { eigenvalues, frequencies_hz, shapes }, Q));
        }
    }
    None
}

/// Lowest `n_modes` undamped modes of `K phi = omega^2 M phi` (`M` symmetric positive
/// definite, `K` symmetric), by dense Cholesky reduction `L^{-1} K L^{-T}` and a symmetric
/// eigen-solver (fine up to a few thousand DOFs). For a few modes of a larger system
/// (n >= 1500 DOFs and `n_modes <= n/4`) a sparse shift-invert subspace iteration is used
/// instead (same results to ~1e-12 relative, much faster), with the dense path as
/// fallback. Rigid-body modes come out with frequency 0 (eigenvalues at round-off level
/// are clamped in `frequencies_hz`).
pub fn natural_modes(m: &Sp, k: &Sp, n_modes: usize) -> Result<RealModes, FeError> {
    let n = m.nrows();
    if n == 0 {
        return Err(FeError::Empty);
    }
    check_square("natural_modes: M", m, n)?;
    check_square("natural_modes: K", k, n)?;
    // A non-symmetric K (e.g. a bearing tangent with non-conservative gyroscopic
    // tractions) has its undamped modes defined here as those of its symmetric part;
    // the skew part belongs to the complex modes, which keep the full K.
    let k = symmetric_part(k)?;
    let k = k.as_ref();
    if n >= SUBSPACE_MIN_DOF
        && 4 * n_modes <= n
        && let Some((modes, _)) = subspace_modes(m, k, n_modes, None)
    {
        return Ok(modes);
    }
    dense_modes(m, k, n_modes)
}

/// `(K + K^T) / 2`, borrowed when `K` is symmetric already.
fn symmetric_part(k: &Sp) -> Result<std::borrow::Cow<'_, Sp>, FeError> {
    if is_symmetric(k) {
        return Ok(std::borrow::Cow::Borrowed(k));
    }
    let kt = k.as_ref().transpose().to_col_major().map_err(|_| FeError::Empty)?;
    Ok(std::borrow::Cow::Owned((k + &kt) * faer::Scale(0.5)))
}

/// Whether `a` equals its transpose exactly (entry by entry, same pattern).
fn is_symmetric(a: &Sp) -> bool {
    let cp = a.symbolic().col_ptr();
    let ri = a.symbolic().row_idx();
    let v = a.val();
    for j in 0..a.ncols() {
        for q in cp[j]..cp[j + 1] {
            let i = ri[q];
            if i == j {
                continue;
            }
            // find (j, i): column i, row j
            let found = ri[cp[i]..cp[i + 1]].binary_search(&j).ok().map(|r| v[cp[i] + r]);
            if found != Some(v[q]) {
                return false;
            }
        }
    }
    true
}

/// Systems from this size on use shift-invert subspace iteration for a few modes. Below
/// it the dense path is faster in practice: the subspace iteration needs many sweeps
/// when the wanted modes come in close pairs (axisymmetric rotors: two bending planes,
/// split by a few Hz at speed), and a dense solve of 1500 DOFs takes about a second.
const SUBSPACE_MIN_DOF: usize = 1500;

/// All-dense path of [`natural_modes`].
fn dense_modes(m: &Sp, k: &Sp, n_modes: usize) -> Result<RealModes, FeError> {
    let n = m.nrows();
    check_memory("dense undamped eigen-solution", n, DENSE_MODES_MATS, 0.0)?;
    let L = mass_cholesky(m)?;
    let mut A = congruence(L.as_ref(), k.to_dense().as_ref());
    for i in 0..n {
        for j in 0..i {
            let s = 0.5 * (A[(i, j)] + A[(j, i)]);
            A[(i, j)] = s;
            A[(j, i)] = s;
        }
    }
    let (s, U) = symmetric_eigen(A.as_ref())?;
    let nm = n_modes.min(n);
    let eigenvalues: Vec<f64> = s[..nm].to_vec();
    let frequencies_hz = eigenvalues.iter().map(|&l| l.max(0.0).sqrt() / (2.0 * PI)).collect();
    let mut shapes = U.subcols(0, nm).to_owned();
    solve_upper_triangular_in_place(L.transpose(), shapes.as_mut(), par());
    Ok(RealModes { eigenvalues, frequencies_hz, shapes })
}

// ---------------------------------------------------------------------------------------
// structural damping
// ---------------------------------------------------------------------------------------

/// Structural damping model, added to the viscous damping of the couplings.
#[derive(Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Damping {
    /// No structural damping.
    #[default]
    None,
    /// The same modal damping ratio (-) for every undamped mode.
    Modal {
        /// Damping ratio zeta (-).
        ratio: f64,
    },
    /// Damping ratio per undamped mode, in ascending frequency order (rigid-body modes
    /// included); modes beyond the list take its last entry.
    ModalPerMode(Vec<f64>),
    /// Rayleigh damping `C = alpha M + beta K` (alpha in 1/s, beta in s).
    Rayleigh {
        /// Mass-proportional coefficient (1/s).
        alpha: f64,
        /// Stiffness-proportional coefficient (s).
        beta: f64,
    },
}

/// Dense structural damping matrix of `(M, K)`.
///
/// Modal damping: `C = M Phi diag(2 zeta_r omega_r) Phi^T M` over the full undamped modal set
/// (mass-normalised `Phi`), which gives every undamped mode `r` exactly the ratio `zeta_r`;
/// rigid-body modes (omega = 0) get no damping. Rayleigh: `alpha M + beta K`.
pub fn structural_damping(m: &Sp, k: &Sp, damping: &Damping) -> Result<Mat<f64>, FeError> {
    let n = m.nrows();
    check_square("structural_damping: K", k, n)?;
    let mats = match damping {
        Damping::None => 1.0,
        Damping::Rayleigh { .. } => 3.0,
        _ => DENSE_MODES_MATS + 3.0,
    };
    check_memory("dense structural damping matrix", n, mats, 0.0)?;
    let ratios: Vec<f64> = match damping {
        Damping::None => return Ok(Mat::zeros(n, n)),
        Damping::Rayleigh { alpha, beta } => {
            for (f, v) in [("damping.alpha", *alpha), ("damping.beta", *beta)] {
                if !v.is_finite() || v < 0.0 {
                    return Err(FeError::invalid(f, v, "must be finite and >= 0"));
                }
            }
            let Md = m.to_dense();
            let Kd = k.to_dense();
            return Ok(Mat::from_fn(n, n, |i, j| alpha * Md[(i, j)] + beta * Kd[(i, j)]));
        }
        Damping::Modal { ratio } => vec![*ratio],
        Damping::ModalPerMode(v) => {
            if v.is_empty() {
                return Err(FeError::invalid("damping.ratios", f64::NAN, "list of modal ratios is empty"));
            }
            v.clone()
        }
    };
    if let Some(&z) = ratios.iter().find(|z| !z.is_finite() || **z < 0.0) {
        return Err(FeError::invalid("damping.ratio", z, "must be finite and >= 0"));
    }
    let modes = natural_modes(m, k, n)?;
    let mut MPhi = sparse_times_dense(m, modes.shapes.as_ref());
    let MPhi_t = MPhi.transpose().to_owned();
    for r in 0..n {
        let z = ratios[r.min(ratios.len() - 1)];
        let w = modes.eigenvalues[r].max(0.0).sqrt();
        let s = 2.0 * z * w;
        for i in 0..n {
            MPhi[(i, r)] *= s;
        }
    }
    Ok(&MPhi * &MPhi_t)
}

// ---------------------------------------------------------------------------------------
// complex modes
// ---------------------------------------------------------------------------------------

/// Whirl direction of a mode of a rotating system.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Whirl {
    /// Orbits turn in the spin sense (+y towards +z).
    Forward,
    /// Orbits turn against the spin.
    Backward,
    /// Neither dominates (nearly straight-line orbits or nodes disagreeing), or no
    /// rotating node moves radially.
    Mixed,
}

/// How the complex eigenproblem is solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModalBasis {
    /// Full first-order state space of size `2n` (dense non-symmetric eigen-solver).
    Full,
    /// Project `M`, `C`, `K` on the lowest `n_basis` undamped modes of `(M, K)` at the same
    /// speed first (Ritz reduction), then solve the `2 n_basis` state space. The retained
    /// modes' gyroscopic and damping coupling is exact; only coupling to higher modes is
    /// lost, so the lowest modes converge quickly with `n_basis` (keep `n_basis` at least
    /// 2 to 3 times the number of modes wanted). Measured: 40 of 150 modes of a two-disk
    /// rotor at 4000 rpm with 2 % modal damping give the 8 lowest eigenvalues to 5e-8
    /// relative; on a 700-DOF rotor one speed costs well under a second (sparse subspace
    /// iteration for the basis) against about 15 s for [`ModalBasis::Full`].
    Reduced(usize),
}

/// Damped complex modes at one operating point, positive-frequency roots only, sorted by
/// frequency.
#[derive(Debug, Clone)]
pub struct ComplexModes {
    /// Eigenvalues `lambda = sigma + i omega_d` (1/s), `omega_d > 0`.
    pub eigenvalues: Vec<c64>,
    /// Damped natural frequencies `omega_d / (2 pi)` (Hz).
    pub frequencies_hz: Vec<f64>,
    /// Damping ratios `-sigma / |lambda|` (-); negative means unstable.
    pub damping_ratios: Vec<f64>,
    /// Whirl direction per mode.
    pub whirl: Vec<Whirl>,
    /// Share of the forward circular component in the radial orbit energy of the rotating
    /// nodes (1 = pure forward, 0 = pure backward, NaN-free: 0.5 when nothing moves).
    pub forward_fraction: Vec<f64>,
    /// Mode shapes (physical DOFs), one column per mode, scaled so that the largest
    /// component is 1 (real).
    pub shapes: Mat<c64>,
}

/// Forward share above which a mode is [`Whirl::Forward`] (below `1 - WHIRL_THRESHOLD`:
/// backward). 0.75 corresponds to an elliptic orbit with minor/major axis ratio 0.27.
pub const WHIRL_THRESHOLD: f64 = 0.75;

/// Forward fraction of a complex shape at `(uy, uz)` pairs: with `uy = Re(a e^{i w t})`,
/// `uz = Re(b e^{i w t})` and `w > 0`, `uy + i uz = (a + i b)/2 e^{i w t} + conj(a - i b)/2
/// e^{-i w t}`, so `|a + i b|` is the forward and `|a - i b|` the backward radius. Summed
/// squared radii over the nodes weigh each node by its orbit energy.
pub fn forward_fraction(shape: &[c64], whirl_pairs: &[(usize, usize)]) -> f64 {
    let i = c64::new(0.0, 1.0);
    let (mut f, mut b) = (0.0, 0.0);
    for &(y, z) in whirl_pairs {
        let (a, bz) = (shape[y], shape[z]);
        f += (a + i * bz).norm_sqr();
        b += (a - i * bz).norm_sqr();
    }
    if f + b > 0.0 { f / (f + b) } else { 0.5 }
}

fn classify(ff: f64, has_pairs: bool) -> Whirl {
    if !has_pairs {
        Whirl::Mixed
    } else if ff >= WHIRL_THRESHOLD {
        Whirl::Forward
    } else if ff <= 1.0 - WHIRL_THRESHOLD {
        Whirl::Backward
    } else {
        Whirl::Mixed
    }
}

/// Eigen-solution of `y'' + C y' + K y = 0` (identity mass) in state space: returns the
/// positive-frequency eigenvalues and the displacement parts of their eigenvectors.
fn state_space_modes(K: MatRef<'_, f64>, C: MatRef<'_, f64>) -> Result<(Vec<c64>, Mat<c64>), FeError> {
    let n = K.nrows();
    // A (2n x 2n real), its complex eigenvectors and the solver's scratch
    check_memory("state-space complex eigen-solution", n, 24.0, 0.0)?;
    // scaled state u = (s y, y'): A = [0, s I; -K/s, -C]. With s ~ sqrt(|K|) the blocks have
    // the size of a frequency and the eigenvalue error is ~eps w_max instead of
    // ~eps w_max^2 for the unscaled form (which costs 1e-7 relative on the lowest modes
    // of a fine beam mesh).
    let kmax = (0..n).map(|i| K[(i, i)].abs()).fold(0.0, f64::max);
    let sc = if kmax > 0.0 { kmax.sqrt() } else { 1.0 };
    let mut A = Mat::<f64>::zeros(2 * n, 2 * n);
    for i in 0..n {
        A[(i, n + i)] = sc;
        for j in 0..n {
            A[(n + i, j)] = -K[(i, j)] / sc;
            A[(n + i, n + j)] = -C[(i, j)];
        }
    }
    let eig = A.eigen().map_err(|_| FeError::Numerical("state-space eigen-solver"))?;
    let s = eig.S().column_vector();
    let lmax = (0..2 * n).map(|i| s[i].norm()).fold(0.0, f64::max);
    // roots whose imaginary part is below 1e-6 of the largest modulus are non-oscillatory
    // (rigid-body or overdamped): the round-off of a double zero root is ~sqrt(eps) |lambda|_max
    let tol = 1e-6 * lmax;
    let keep: Vec<usize> = (0..2 * n).filter(|&i| s[i].im > tol).collect();
    let vals: Vec<c64> = keep.iter().map(|&i| s[i]).collect();
    let U = eig.U();
    let vecs = Mat::<c64>::from_fn(n, keep.len(), |r, c| U[(r, keep[c])]);
    Ok((vals, vecs))
}

fn finish_modes(
    vals: Vec<c64>,
    X: Mat<c64>,
    n_modes: usize,
    whirl_pairs: &[(usize, usize)],
) -> Result<ComplexModes, FeError> {
    let n = X.nrows();
    let mut order: Vec<usize> = (0..vals.len()).collect();
    order.sort_by(|&a, &b| vals[a].im.total_cmp(&vals[b].im));
    order.truncate(n_modes);
    for &(y, z) in whirl_pairs {
        if y >= n || z >= n {
            return Err(FeError::DofOutOfRange { what: "whirl_pairs", index: y.max(z), n_dof: n });
        }
    }
    let mut shapes = Mat::<c64>::zeros(n, order.len());
    let mut out = ComplexModes {
        eigenvalues: Vec::with_capacity(order.len()),
        frequencies_hz: Vec::with_capacity(order.len()),
        damping_ratios: Vec::with_capacity(order.len()),
        whirl: Vec::with_capacity(order.len()),
        forward_fraction: Vec::with_capacity(order.len()),
        shapes: Mat::zeros(0, 0),
    };
    let mut col = vec![c64::new(0.0, 0.0); n];
    for (c, &k) in order.iter().enumerate() {
        let l = vals[k];
        for r in 0..n {
            col[r] = X[(r, k)];
        }
        let (imax, _) =
            col.iter().enumerate().max_by(|a, b| a.1.norm().total_cmp(&b.1.norm())).unwrap_or((0, &c64::new(1.0, 0.0)));
        let scale = if col[imax].norm() > 0.0 { c64::new(1.0, 0.0) / col[imax] } else { c64::new(1.0, 0.0) };
        for r in 0..n {
            col[r] *= scale;
            shapes[(r, c)] = col[r];
        }
        let ff = forward_fraction(&col, whirl_pairs);
        out.eigenvalues.push(l);
        out.frequencies_hz.push(l.im / (2.0 * PI));
        out.damping_ratios.push(if l.norm() > 0.0 { -l.re / l.norm() } else { 0.0 });
        out.whirl.push(classify(ff, !whirl_pairs.is_empty()));
        out.forward_fraction.push(ff);
    }
    out.shapes = shapes;
    Ok(out)
}

/// Complex modes of `M x'' + (C + C_extra) x' + K x = 0` (e.g. at one speed, with `C`
/// including `Omega G`), the lowest `n_modes` positive-frequency roots sorted by damped
/// frequency; `whirl_pairs` are the `(uy, uz)` global indices of the rotating nodes
/// ([`crate::FeModel::whirl_pairs`]) used for the forward/backward classification.
pub fn complex_modes(
    sys: &LinearSystem,
    extra_c: Option<&Mat<f64>>,
    n_modes: usize,
    whirl_pairs: &[(usize, usize)],
    basis: ModalBasis,
) -> Result<ComplexModes, FeError> {
    complex_modes_warm(sys, extra_c, n_modes, whirl_pairs, basis, &mut None)
}

/// [`complex_modes`] with a warm start of the reduced basis' subspace iteration from (and
/// updated to) `warm`, for sequences of nearby problems (Campbell diagrams).
fn complex_modes_warm(
    sys: &LinearSystem,
    extra_c: Option<&Mat<f64>>,
    n_modes: usize,
    whirl_pairs: &[(usize, usize)],
    basis: ModalBasis,
    warm: &mut Option<Mat<f64>>,
) -> Result<ComplexModes, FeError> {
    let extra = match extra_c {
        Some(e) => Extra::Dense(e),
        None => Extra::None,
    };
    complex_modes_extra(sys, extra, n_modes, whirl_pairs, basis, warm)
}

/// Extra (structural) damping of an analysis: none, a dense matrix, or a damping model
/// projected on the modal basis without forming an `n x n` matrix.
#[derive(Clone, Copy)]
enum Extra<'a> {
    None,
    Dense(&'a Mat<f64>),
    Model(&'a Damping),
}

/// Damped complex modes of `M x'' + (C + C_s) x' + K x = 0` on a reduced basis of the
/// lowest `n_basis` undamped modes of `(M, K)`, with the structural damping `C_s` given as
/// a [`Damping`] model instead of a dense matrix: on the basis, the modal damping of
/// [`structural_damping`] is exactly `diag(2 zeta_r omega_r)` (its `Phi` contains the
/// basis, and `Phi_b^T M Phi = [I 0]`), and Rayleigh damping is
/// `alpha I + beta Phi_b^T K Phi_b`. So this equals
/// `complex_modes(sys, Some(&structural_damping(..)), .., ModalBasis::Reduced(n_basis))` up
/// to round-off, with memory `O(n n_basis)` instead of `O(n^2)`: the path for models too
/// large for dense matrices (see [`DENSE_MEMORY_LIMIT`]).
pub fn complex_modes_damped(
    sys: &LinearSystem,
    damping: &Damping,
    n_modes: usize,
    whirl_pairs: &[(usize, usize)],
    n_basis: usize,
) -> Result<ComplexModes, FeError> {
    complex_modes_extra(sys, Extra::Model(damping), n_modes, whirl_pairs, ModalBasis::Reduced(n_basis), &mut None)
}

fn complex_modes_extra(
    sys: &LinearSystem,
    extra: Extra<'_>,
    n_modes: usize,
    whirl_pairs: &[(usize, usize)],
    basis: ModalBasis,
    warm: &mut Option<Mat<f64>>,
) -> Result<ComplexModes, FeError> {
    let n = sys.m.nrows();
    if n == 0 {
        return Err(FeError::Empty);
    }
    check_square("complex_modes: C", &sys.c, n)?;
    check_square("complex_modes: K", &sys.k, n)?;
    let extra_c = match extra {
        Extra::Dense(e) => Some(e),
        _ => None,
    };
    check_dense("complex_modes: extra_c", extra_c, n)?;
    match basis {
        ModalBasis::Full => {
            if let Extra::Model(d) = extra
                && *d != Damping::None
            {
                return Err(FeError::invalid(
                    "complex_modes: basis",
                    f64::NAN,
                    "a damping model needs a reduced basis (give a dense matrix for the full one)",
                ));
            }
            // L, K, C, the congruences, and the state-space solve (2n x 2n)
            check_memory("full state-space complex modes", n, 5.0 + 24.0, 0.0)?;
            let L = mass_cholesky(&sys.m)?;
            let mut Cd = sys.c.to_dense();
            if let Some(e) = extra_c {
                Cd += e;
            }
            let Kt = congruence(L.as_ref(), sys.k.to_dense().as_ref());
            let Ct = congruence(L.as_ref(), Cd.as_ref());
            let (vals, Y) = state_space_modes(Kt.as_ref(), Ct.as_ref())?;
            // x = L^{-T} y, real and imaginary parts separately
            let mut re = Mat::<f64>::from_fn(n, Y.ncols(), |i, j| Y[(i, j)].re);
            let mut im = Mat::<f64>::from_fn(n, Y.ncols(), |i, j| Y[(i, j)].im);
            solve_upper_triangular_in_place(L.transpose(), re.as_mut(), par());
            solve_upper_triangular_in_place(L.transpose(), im.as_mut(), par());
            let X = Mat::<c64>::from_fn(n, Y.ncols(), |i, j| c64::new(re[(i, j)], im[(i, j)]));
            finish_modes(vals, X, n_modes, whirl_pairs)
        }
        ModalBasis::Reduced(nb) => {
            if nb == 0 {
                return Err(FeError::invalid("basis.n_basis", 0.0, "must be >= 1"));
            }
            // the basis is that of the symmetric part of K, as in `natural_modes`
            let sub = if n >= SUBSPACE_MIN_DOF && 4 * nb <= n {
                subspace_modes(&sys.m, symmetric_part(&sys.k)?.as_ref(), nb, warm.as_ref())
            } else {
                None
            };
            let modes = match sub {
                Some((modes, block)) => {
                    *warm = Some(block);
                    modes
                }
                None => natural_modes(&sys.m, &sys.k, nb)?,
            };
            let Phi = &modes.shapes;
            let (Kr, Cr) = project(sys, extra, &modes)?;
            let (vals, Q) = state_space_modes(Kr.as_ref(), Cr.as_ref())?;
            let X = real_times_complex(Phi.as_ref(), Q.as_ref());
            finish_modes(vals, X, n_modes, whirl_pairs)
        }
    }
}

/// `Phi^T K Phi` and `Phi^T (C + C_extra) Phi` for the mass-normalised undamped modes
/// `modes` of `(M, K)` (see [`complex_modes_damped`] for a damping model).
fn project(sys: &LinearSystem, extra: Extra<'_>, modes: &RealModes) -> Result<(Mat<f64>, Mat<f64>), FeError> {
    let Phi = modes.shapes.as_ref();
    let KPhi = sparse_times_dense(&sys.k, Phi);
    let mut CPhi = sparse_times_dense(&sys.c, Phi);
    if let Extra::Dense(e) = extra {
        CPhi += e * Phi;
    }
    let Kr = Phi.transpose() * &KPhi;
    let mut Cr = Phi.transpose() * &CPhi;
    if let Extra::Model(d) = extra {
        let nb = Phi.ncols();
        let ratio_of: Box<dyn Fn(usize) -> f64> = match d {
            Damping::None => return Ok((Kr, Cr)),
            Damping::Rayleigh { alpha, beta } => {
                for (f, v) in [("damping.alpha", *alpha), ("damping.beta", *beta)] {
                    if !v.is_finite() || v < 0.0 {
                        return Err(FeError::invalid(f, v, "must be finite and >= 0"));
                    }
                }
                let Mr = Phi.transpose() * sparse_times_dense(&sys.m, Phi);
                Cr += Mr * faer::Scale(*alpha) + &Kr * faer::Scale(*beta);
                return Ok((Kr, Cr));
            }
            Damping::Modal { ratio } => {
                let z = *ratio;
                Box::new(move |_| z)
            }
            Damping::ModalPerMode(v) => {
                if v.is_empty() {
                    return Err(FeError::invalid("damping.ratios", f64::NAN, "list of modal ratios is empty"));
                }
                let v = v.clone();
                Box::new(move |r| v[r.min(v.len() - 1)])
            }
        };
        for r in 0..nb {
            let z = ratio_of(r);
            if !z.is_finite() || z < 0.0 {
                return Err(FeError::invalid("damping.ratio", z, "must be finite and >= 0"));
            }
            Cr[(r, r)] += 2.0 * z * modes.eigenvalues[r].max(0.0).sqrt();
        }
    }
    Ok((Kr, Cr))
}

fn real_times_complex(A: MatRef<'_, f64>, B: MatRef<'_, c64>) -> Mat<c64> {
    let re = A * Mat::<f64>::from_fn(B.nrows(), B.ncols(), |i, j| B[(i, j)].re);
    let im = A * Mat::<f64>::from_fn(B.nrows(), B.ncols(), |i, j| B[(i, j)].im);
    Mat::<c64>::from_fn(A.nrows(), B.ncols(), |i, j| c64::new(re[(i, j)], im[(i, j)]))
}

// ---------------------------------------------------------------------------------------
// Campbell
// ---------------------------------------------------------------------------------------

/// A Campbell diagram: complex modes at each speed.
#[derive(Debug, Clone)]
pub struct Campbell {
    /// Spin speeds (rad/s).
    pub speeds: Vec<f64>,
    /// Modes at each speed (sorted by frequency at that speed, not tracked across speeds).
    pub modes: Vec<ComplexModes>,
}

impl Campbell {
    /// Speeds (rad/s) where the `k`-th forward-whirl frequency (counting forward modes in
    /// ascending order at each speed) crosses `order x` the spin frequency, by linear
    /// interpolation between computed speeds.
    pub fn forward_critical_speeds(&self, order: f64) -> Vec<(usize, f64)> {
        let fw = |m: &ComplexModes| -> Vec<f64> {
            m.frequencies_hz.iter().zip(&m.whirl).filter(|(_, w)| **w == Whirl::Forward).map(|(f, _)| *f).collect()
        };
        let mut out = Vec::new();
        for s in 1..self.speeds.len() {
            let (a, b) = (fw(&self.modes[s - 1]), fw(&self.modes[s]));
            let (wa, wb) = (self.speeds[s - 1], self.speeds[s]);
            for k in 0..a.len().min(b.len()) {
                let da = a[k] - order * wa / (2.0 * PI);
                let db = b[k] - order * wb / (2.0 * PI);
                if da * db <= 0.0 && da != db {
                    out.push((k, wa + (wb - wa) * da / (da - db)));
                }
            }
        }
        out
    }
}

/// Complex modes over `speeds` (rad/s); `system_at(omega)` returns the linear system (and an
/// optional dense extra damping, e.g. structural) at that speed, so that speed-dependent
/// bearing stiffness can be rebuilt per speed. With [`ModalBasis::Reduced`] the subspace
/// iteration of each speed starts from the previous speed's basis (same converged result,
/// fewer iterations).
pub fn campbell<E, F>(
    speeds: &[f64],
    mut system_at: F,
    n_modes: usize,
    whirl_pairs: &[(usize, usize)],
    basis: ModalBasis,
) -> Result<Campbell, E>
where
    E: From<FeError>,
    F: FnMut(f64) -> Result<(LinearSystem, Option<Mat<f64>>), E>,
{
    let mut modes = Vec::with_capacity(speeds.len());
    let mut warm = None;
    for &w in speeds {
        if !w.is_finite() {
            return Err(FeError::invalid("campbell.speed", w, "must be finite").into());
        }
        let (sys, extra) = system_at(w)?;
        modes.push(complex_modes_warm(&sys, extra.as_ref(), n_modes, whirl_pairs, basis, &mut warm)?);
    }
    Ok(Campbell { speeds: speeds.to_vec(), modes })
}

// ---------------------------------------------------------------------------------------
// receptance
// ---------------------------------------------------------------------------------------

/// How a receptance is computed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FrfMethod {
    /// Direct solve of `[K - w^2 M + i w C] x = e_in` at every frequency: sparse complex LU
    /// with the symbolic factorisation computed once (exact). With a dense extra damping
    /// matrix the solve is dense, `O(n^3)` per frequency.
    Direct,
    /// Modal superposition on the lowest `n_basis` undamped modes, with `M`, `K`, `C`
    /// (and the dense extra damping) projected on them (gyroscopic and non-proportional
    /// damping coupling between retained modes kept), plus, if `residual`, the static
    /// residual flexibility `K^{-1} - Phi Lambda^{-1} Phi^T` of the truncated modes (skipped
    /// when `K` is singular).
    Modal {
        /// Number of undamped modes kept.
        n_basis: usize,
        /// Add the static correction of the truncated modes.
        residual: bool,
    },
}

/// Receptance `H(f) = x_out / F_in` (m/N or rad/(N m), ...) of
/// `M x'' + (C + C_extra) x' + K x = F_in e^{i w t} e_in`, `H = [K - w^2 M + i w C]^{-1}`.
///
/// Without `extra_c` this is the exact sparse direct solve ([`FrfMethod::Direct`]); with a
/// dense `extra_c` (modal structural damping) it is [`FrfMethod::Modal`] with the static
/// residual, on a basis of 20 undamped modes doubled until it reaches 5 times the highest
/// requested frequency.
pub fn receptance(
    sys: &LinearSystem,
    extra_c: Option<&Mat<f64>>,
    input_dof: usize,
    output_dof: usize,
    freqs_hz: &[f64],
) -> Result<Vec<c64>, FeError> {
    let method = match extra_c {
        None => FrfMethod::Direct,
        Some(_) => FrfMethod::Modal { n_basis: frf_basis_size(sys, freqs_hz)?, residual: true },
    };
    receptance_with(sys, extra_c, input_dof, output_dof, freqs_hz, method)
}

/// Modal basis of the FRF with structural damping: 20 undamped modes doubled until the
/// highest reaches 5 times the highest requested frequency.
fn frf_basis_size(sys: &LinearSystem, freqs_hz: &[f64]) -> Result<usize, FeError> {
    let fmax = freqs_hz.iter().copied().filter(|f| f.is_finite()).fold(0.0, f64::max);
    // grow the basis until it reaches 5 f_max (the subspace solver is cheap for few modes)
    let n = sys.n_dof();
    let mut nb = 20.min(n);
    loop {
        let modes = natural_modes(&sys.m, &sys.k, nb)?;
        let top = modes.frequencies_hz.last().copied().unwrap_or(0.0);
        if top >= 5.0 * fmax || nb == n {
            return Ok(nb);
        }
        nb = (2 * nb).min(n);
    }
}

/// [`receptance`] with the structural damping given as a [`Damping`] model instead of
/// a dense matrix: modal superposition with the static residual on the same basis as
/// [`receptance`] (20 modes doubled until 5 f_max), the damping projected exactly on it
/// as in [`complex_modes_damped`]. Equal to `receptance(sys, Some(&structural_damping(..)),
/// ..)` up to round-off, without any `n x n` matrix; [`Damping::None`] is the exact
/// sparse direct solve.
pub fn receptance_damped(
    sys: &LinearSystem,
    damping: &Damping,
    input_dof: usize,
    output_dof: usize,
    freqs_hz: &[f64],
) -> Result<Vec<c64>, FeError> {
    if *damping == Damping::None {
        return receptance_with(sys, None, input_dof, output_dof, freqs_hz, FrfMethod::Direct);
    }
    check_frf_inputs(sys, None, input_dof, output_dof, freqs_hz)?;
    let nb = frf_basis_size(sys, freqs_hz)?;
    let out = receptance_modal(sys, Extra::Model(damping), input_dof, output_dof, freqs_hz, nb, true)?;
    check_frf_finite(out, input_dof)
}

/// Receptance with an explicit [`FrfMethod`].
pub fn receptance_with(
    sys: &LinearSystem,
    extra_c: Option<&Mat<f64>>,
    input_dof: usize,
    output_dof: usize,
    freqs_hz: &[f64],
    method: FrfMethod,
) -> Result<Vec<c64>, FeError> {
    check_frf_inputs(sys, extra_c, input_dof, output_dof, freqs_hz)?;
    let out = match method {
        FrfMethod::Direct => match extra_c {
            None => receptance_sparse(sys, input_dof, output_dof, freqs_hz)?,
            Some(e) => receptance_dense(sys, e, input_dof, output_dof, freqs_hz)?,
        },
        FrfMethod::Modal { n_basis, residual } => {
            let extra = match extra_c {
                Some(e) => Extra::Dense(e),
                None => Extra::None,
            };
            receptance_modal(sys, extra, input_dof, output_dof, freqs_hz, n_basis, residual)?
        }
    };
    check_frf_finite(out, input_dof)
}

fn check_frf_inputs(
    sys: &LinearSystem,
    extra_c: Option<&Mat<f64>>,
    input_dof: usize,
    output_dof: usize,
    freqs_hz: &[f64],
) -> Result<(), FeError> {
    let n = sys.m.nrows();
    if n == 0 {
        return Err(FeError::Empty);
    }
    check_square("receptance: C", &sys.c, n)?;
    check_square("receptance: K", &sys.k, n)?;
    check_dense("receptance: extra_c", extra_c, n)?;
    for (what, i) in [("receptance: input_dof", input_dof), ("receptance: output_dof", output_dof)] {
        if i >= n {
            return Err(FeError::DofOutOfRange { what, index: i, n_dof: n });
        }
    }
    if let Some(&f) = freqs_hz.iter().find(|f| !f.is_finite() || **f < 0.0) {
        return Err(FeError::invalid("receptance: frequency", f, "must be finite and >= 0"));
    }
    Ok(())
}

fn check_frf_finite(out: Vec<c64>, input_dof: usize) -> Result<Vec<c64>, FeError> {
    if out.iter().any(|h| !h.re.is_finite() || !h.im.is_finite()) {
        return Err(FeError::Singular {
            what: "dynamic stiffness",
            index: input_dof,
            hint: "K - w^2 M + i w C is singular at a requested frequency (undamped resonance or rigid body at 0 Hz)",
        });
    }
    Ok(out)
}

/// Values of `M`, `C`, `K` on one common pattern (fast path: identical patterns).
fn common_pattern(sys: &LinearSystem) -> Result<(SymbolicSparseColMat<usize>, [Vec<f64>; 3]), FeError> {
    let same = |a: &Sp, b: &Sp| {
        a.symbolic().col_ptr() == b.symbolic().col_ptr() && a.symbolic().row_idx() == b.symbolic().row_idx()
    };
    if same(&sys.m, &sys.k) && same(&sys.c, &sys.k) && sys.k.symbolic().col_nnz().is_none() {
        return Ok((
            sys.k.symbolic().to_owned().map_err(|_| FeError::Numerical("sparse pattern"))?,
            [sys.m.val().to_vec(), sys.c.val().to_vec(), sys.k.val().to_vec()],
        ));
    }
    // general case: union of the three patterns
    let n = sys.m.nrows();
    let mut trip: Vec<Triplet<usize, usize, f64>> = Vec::new();
    for a in [&sys.m, &sys.c, &sys.k] {
        for t in a.triplet_iter() {
            trip.push(Triplet::new(t.row, t.col, 0.0));
        }
    }
    for i in 0..n {
        trip.push(Triplet::new(i, i, 0.0));
    }
    let union = Sp::try_new_from_triplets(n, n, &trip).map_err(|_| FeError::Numerical("sparse pattern"))?;
    let sym = union.symbolic().to_owned().map_err(|_| FeError::Numerical("sparse pattern"))?;
    let cp = sym.col_ptr().to_vec();
    let ri = sym.row_idx().to_vec();
    let scatter = |a: &Sp| {
        let mut v = vec![0.0; ri.len()];
        for t in a.triplet_iter() {
            let col = &ri[cp[t.col]..cp[t.col + 1]];
            let p = cp[t.col] + col.binary_search(&t.row).expect("union contains every entry");
            v[p] += *t.val;
        }
        v
    };
    Ok((sym.clone(), [scatter(&sys.m), scatter(&sys.c), scatter(&sys.k)]))
}

fn receptance_sparse(sys: &LinearSystem, input: usize, output: usize, freqs: &[f64]) -> Result<Vec<c64>, FeError> {
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::sparse::linalg::lu::{NumericLu, factorize_symbolic_lu};
    let n = sys.m.nrows();
    let (sym, [mv, cv, kv]) = common_pattern(sys)?;
    // symbolic analysis once; numeric storage and workspace reused: no allocation per frequency
    let symbolic_lu = factorize_symbolic_lu(sym.as_ref(), Default::default())
        .map_err(|_| FeError::Numerical("symbolic sparse LU"))?;
    let mut numeric = NumericLu::<usize, c64>::new();
    let p = Par::Seq;
    let req = symbolic_lu
        .factorize_numeric_lu_scratch::<c64>(p, Default::default())
        .or(symbolic_lu.solve_in_place_scratch::<c64>(1, p));
    let mut buf = MemBuffer::new(req);
    let mut Z = SparseColMat::<usize, c64>::new(sym, vec![c64::new(0.0, 0.0); kv.len()]);
    let mut rhs = Mat::<c64>::zeros(n, 1);
    let mut out = Vec::with_capacity(freqs.len());
    for &f in freqs {
        let w = 2.0 * PI * f;
        for (z, ((m, c), k)) in Z.val_mut().iter_mut().zip(mv.iter().zip(&cv).zip(&kv)) {
            *z = c64::new(k - w * w * m, w * c);
        }
        let lu = symbolic_lu
            .factorize_numeric_lu(&mut numeric, Z.as_ref(), p, MemStack::new(&mut buf), Default::default())
            .map_err(|_| FeError::Singular {
                what: "dynamic stiffness",
                index: input,
                hint: "structurally singular K - w^2 M + i w C",
            })?;
        rhs.fill(c64::new(0.0, 0.0));
        rhs[(input, 0)] = c64::new(1.0, 0.0);
        lu.solve_in_place_with_conj(faer::Conj::No, rhs.as_mut(), p, MemStack::new(&mut buf));
        out.push(rhs[(output, 0)]);
    }
    Ok(out)
}

fn receptance_dense(
    sys: &LinearSystem,
    extra_c: &Mat<f64>,
    input: usize,
    output: usize,
    freqs: &[f64],
) -> Result<Vec<c64>, FeError> {
    let n = sys.m.nrows();
    check_memory("dense receptance", n, 8.0, 0.0)?;
    let Md = sys.m.to_dense();
    let Kd = sys.k.to_dense();
    let Cd = sys.c.to_dense() + extra_c;
    let mut out = Vec::with_capacity(freqs.len());
    for &f in freqs {
        let w = 2.0 * PI * f;
        let Z = Mat::<c64>::from_fn(n, n, |i, j| c64::new(Kd[(i, j)] - w * w * Md[(i, j)], w * Cd[(i, j)]));
        let mut rhs = Mat::<c64>::zeros(n, 1);
        rhs[(input, 0)] = c64::new(1.0, 0.0);
        Z.partial_piv_lu().solve_in_place(rhs.as_mut());
        out.push(rhs[(output, 0)]);
    }
    Ok(out)
}

fn receptance_modal(
    sys: &LinearSystem,
    extra: Extra<'_>,
    input: usize,
    output: usize,
    freqs: &[f64],
    n_basis: usize,
    residual: bool,
) -> Result<Vec<c64>, FeError> {
    let n = sys.m.nrows();
    if n_basis == 0 {
        return Err(FeError::invalid("frf.n_basis", 0.0, "must be >= 1"));
    }
    let modes = natural_modes(&sys.m, &sys.k, n_basis)?;
    let Phi = &modes.shapes;
    let nb = Phi.ncols();
    let (Kr, Cr) = project(sys, extra, &modes)?;
    // static residual of the truncated modes at (output, input)
    let mut res = 0.0;
    if residual && nb < n {
        let mut e = vec![0.0; n];
        e[input] = 1.0;
        if let Ok(x) = static_solve(&sys.k, &e) {
            let mut modal_static = 0.0;
            let mut ok = true;
            for r in 0..nb {
                let l = modes.eigenvalues[r];
                if l <= 0.0 {
                    ok = false;
                    break;
                }
                modal_static += Phi[(output, r)] * Phi[(input, r)] / l;
            }
            if ok {
                res = x[output] - modal_static;
            }
        }
    }
    let mut out = Vec::with_capacity(freqs.len());
    for &f in freqs {
        let w = 2.0 * PI * f;
        let Z = Mat::<c64>::from_fn(nb, nb, |i, j| {
            let m = if i == j { 1.0 } else { 0.0 };
            c64::new(Kr[(i, j)] - w * w * m, w * Cr[(i, j)])
        });
        let mut q = Mat::<c64>::from_fn(nb, 1, |r, _| c64::new(Phi[(input, r)], 0.0));
        Z.partial_piv_lu().solve_in_place(q.as_mut());
        let mut h = c64::new(res, 0.0);
        for r in 0..nb {
            h += q[(r, 0)] * Phi[(output, r)];
        }
        out.push(h);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{BeamElement, Coupling5, Disk, FeModel, Material, ShearCoefficient};

    fn rotor(n_el: usize, grounded: bool) -> FeModel {
        let steel = Material { youngs_modulus: 2.1e11, poisson_ratio: 0.3, density: 7850.0 };
        let e = BeamElement {
            length: 0.8 / n_el as f64,
            outer_diameter: 0.06,
            inner_diameter: 0.02,
            material: steel,
            shear: ShearCoefficient::Hutchinson,
        };
        let mut m = FeModel::new();
        m.add_nodes(n_el + 1);
        for k in 0..n_el {
            m.add_beam(k, k + 1, e, true, 0.0).unwrap();
        }
        m.add_disk(n_el / 3, Disk::tube(0.2, 0.06, 0.03, 7800.0), true).unwrap();
        if grounded {
            for node in [0, 3 * n_el / 4] {
                m.add_coupling(node, None, Coupling5::diagonal([1e8, 2e8, 1e8, 1e4, 1e4], [0.0; 5])).unwrap();
            }
        }
        m
    }

    #[test]
    fn subspace_iteration_matches_dense_eigen_solver() {
        for grounded in [true, false] {
            let m = rotor(80, grounded);
            let s = m.assemble().unwrap();
            let nm = 24;
            let (a, _) = subspace_modes(&s.mass, &s.stiffness, nm, None).expect("subspace iteration converges");
            let b = dense_modes(&s.mass, &s.stiffness, nm).unwrap();
            let lmax = b.eigenvalues[nm - 1];
            for j in 0..nm {
                // both are accurate to round-off (~1e-12 relative for elastic modes); rigid
                // modes (free rotor) are zero to ~1e-12 of the highest wanted eigenvalue
                let (la, lb) = (a.eigenvalues[j], b.eigenvalues[j]);
                assert!((la - lb).abs() <= 1e-10 * lb.abs().max(1e-2 * lmax), "mode {j}: {la} vs {lb}");
            }
            // same subspaces: |Phi_a^T M Phi_b| is orthogonal on the wanted set (degenerate
            // pairs make single vectors arbitrary, the spanned spaces are not); the last
            // pair is excluded as it may be split from its partner by the cut-off
            let P = a.shapes.transpose() * sparse_times_dense(&s.mass, b.shapes.as_ref());
            for j in 0..nm - 2 {
                let norm2: f64 = (0..nm).map(|i| P[(i, j)] * P[(i, j)]).sum();
                assert!((norm2 - 1.0).abs() < 1e-8, "mode {j} not in the other subspace: {norm2}");
            }
        }
    }

    #[test]
    fn warm_started_campbell_matches_independent_solves() {
        let m = rotor(60, true);
        let s = m.assemble().unwrap();
        let pairs = m.whirl_pairs();
        let speeds = [0.0, 500.0, 1000.0, 2000.0];
        let basis = ModalBasis::Reduced(30);
        let c = campbell::<FeError, _>(&speeds, |w| Ok((s.at_speed(w, false), None)), 8, &pairs, basis).unwrap();
        for (k, &w) in speeds.iter().enumerate() {
            let single = complex_modes(&s.at_speed(w, false), None, 8, &pairs, basis).unwrap();
            for j in 0..8 {
                let (a, b) = (c.modes[k].eigenvalues[j], single.eigenvalues[j]);
                // both bases are converged to residual 1e-9: the reduced eigenvalues agree to
                // the second order of the basis error
                assert!((a - b).norm() <= 1e-9 * b.norm(), "speed {w}, mode {j}: {a} vs {b}");
            }
        }
    }
}
