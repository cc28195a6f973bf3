//! Undamped normal modes: dense Cholesky reduction with the symmetric QR algorithm, and
//! sparse shift-invert subspace iteration for a few modes of a large model.

use std::f64::consts::PI;

use faer::linalg::solvers::Solve;
use faer::linalg::triangular_solve::{solve_lower_triangular_in_place, solve_upper_triangular_in_place};
use faer::{Mat, MatRef, Side};

use super::common::{DENSE_MODES_MATS, Sp, check_memory, check_square, norm1, par, sparse_times_dense};
use crate::FeError;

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
pub(super) fn mass_cholesky(m: &Sp) -> Result<Mat<f64>, FeError> {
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
pub(crate) fn congruence(L: MatRef<'_, f64>, A: MatRef<'_, f64>) -> Mat<f64> {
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
pub(super) fn subspace_modes(
    m: &Sp,
    k: &Sp,
    n_modes: usize,
    start: Option<&Mat<f64>>,
) -> Option<(RealModes, Mat<f64>)> {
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
    let t = (0..n).map(|i| sparse_diag(k, i).abs() / sparse_diag(m, i).max(f64::MIN_POSITIVE)).fold(0.0, f64::max);
    // a massless DOF: let the dense path report the singular mass matrix
    if !(t.is_finite() && t > 0.0) || (0..n).any(|i| sparse_diag(m, i) <= 0.0) {
        return None;
    }
    let (_, llt) = shifted_cholesky(m, k, t)?;
    let mut Q = start_block(n, p, start);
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
        let (lam, V) = rayleigh_ritz(&X, &KX, &MX)?;
        Q = &X * &V;
        // residuals of the wanted pairs, from K X V and M X V
        let KQ = &KX * V.subcols(0, nm);
        let MQ = &MX * V.subcols(0, nm);
        let stalled = last_lam
            .as_ref()
            .is_some_and(|l: &Vec<f64>| (0..nm).all(|j| (lam[j] - l[j]).abs() <= 1e-10 * lam[j].abs().max(floor)));
        let converged = (0..nm).all(|j| {
            let (r, mq, q) = residual_norms(&KQ, &MQ, &Q, lam[j], j);
            r <= 1e-9 * lam[j].abs().max(floor) * mq || (stalled && r <= 100.0 * f64::EPSILON * k_norm * q)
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

/// Diagonal entry `a_ii` of a sparse matrix (0 if not stored).
pub(super) fn sparse_diag(a: &Sp, i: usize) -> f64 {
    let cp = a.symbolic().col_ptr();
    let ri = a.symbolic().row_idx();
    (cp[i]..cp[i + 1]).find(|&q| ri[q] == i).map_or(0.0, |q| a.val()[q])
}

/// Sparse Cholesky factor of `K - sigma M` for the first shift `sigma = -rel t`,
/// `rel` in `1e-8, 1e-6, 1e-4, 1e-2`, that makes it positive definite (`t = max K_ii /
/// M_ii`), with that shift; `None` if none does.
pub(super) fn shifted_cholesky(
    m: &Sp,
    k: &Sp,
    t: f64,
) -> Option<(f64, faer::sparse::linalg::solvers::Llt<usize, f64>)> {
    for rel in [1e-8, 1e-6, 1e-4, 1e-2] {
        let sigma = -rel * t;
        let shifted = k + &(m * faer::Scale(-sigma));
        if let Ok(llt) = shifted.sp_cholesky(Side::Lower) {
            return Some((sigma, llt));
        }
    }
    None
}

/// Start block of the subspace iteration: `start` if it has the right shape (warm start
/// from a nearby problem's Ritz block), else a deterministic pseudo-random block
/// (xorshift), of full rank with probability one.
fn start_block(n: usize, p: usize, start: Option<&Mat<f64>>) -> Mat<f64> {
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    match start {
        Some(q) if q.nrows() == n && q.ncols() == p => q.clone(),
        _ => Mat::<f64>::from_fn(n, p, |_, _| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        }),
    }
}

/// Ritz pairs of `(X^T K X, X^T M X)` from `X`, `K X`, `M X`: eigenvalues ascending and
/// `M`-orthonormal coefficient vectors `V` (`None` if `X^T M X` is not positive definite).
fn rayleigh_ritz(X: &Mat<f64>, KX: &Mat<f64>, MX: &Mat<f64>) -> Option<(Vec<f64>, Mat<f64>)> {
    let Kr = X.transpose() * KX;
    let mut Mr = X.transpose() * MX;
    symmetrise(&mut Mr);
    let Lr = Mr.llt(Side::Lower).ok()?.L().to_owned();
    let mut A = congruence(Lr.as_ref(), Kr.as_ref());
    symmetrise(&mut A);
    let (lam, mut V) = symmetric_eigen(A.as_ref()).ok()?;
    solve_upper_triangular_in_place(Lr.transpose(), V.as_mut(), par());
    Some((lam, V))
}

/// Replaces a square matrix by its symmetric part `(A + A^T) / 2`, in place.
fn symmetrise(A: &mut Mat<f64>) {
    for i in 0..A.nrows() {
        for j in 0..i {
            let s = 0.5 * (A[(i, j)] + A[(j, i)]);
            A[(i, j)] = s;
            A[(j, i)] = s;
        }
    }
}

/// Norms of the residual `K q - lambda M q`, of `M q` and of `q` for column `j` of the
/// blocks `K Q`, `M Q`, `Q`.
fn residual_norms(KQ: &Mat<f64>, MQ: &Mat<f64>, Q: &Mat<f64>, lam: f64, j: usize) -> (f64, f64, f64) {
    let n = Q.nrows();
    let mut r = 0.0;
    let mut mq = 0.0;
    let mut q2 = 0.0;
    for i in 0..n {
        let d = KQ[(i, j)] - lam * MQ[(i, j)];
        r += d * d;
        mq += MQ[(i, j)] * MQ[(i, j)];
    }
    for i in 0..n {
        q2 += Q[(i, j)] * Q[(i, j)];
    }
    (r.sqrt(), mq.sqrt(), q2.sqrt())
}

/// Lowest `n_modes` undamped modes of `K phi = omega^2 M phi` (`M` symmetric positive
/// definite, `K` symmetric), by dense Cholesky reduction `L^{-1} K L^{-T}` and a symmetric
/// eigen-solver (fine up to a few thousand DOFs). For a few modes of a larger system
/// (at least [`LANCZOS_MIN_DOF`](super::lanczos::LANCZOS_MIN_DOF) DOFs and `n_modes <=
/// n/4`) the sparse shift-invert block Lanczos process of [`super::lanczos`] is used
/// instead (the same eigenvalues to ~1e-12 relative, the same modal subspaces, at a
/// small fraction of the cost), then, from 1500 DOFs, a shift-invert subspace
/// iteration, and the dense path as the last fallback. A model of disconnected parts (no
/// entry of `M` or `K` couples them: the separate bodies of a Craig-Bampton interior,
/// whose only links are the fixed boundary DOFs, or identical bodies side by side) is
/// solved part by part: the same eigenproblem at a fraction of the cost, and no
/// eigenvalue shared by several parts can exceed the Lanczos block's multiplicity.
/// Rigid-body modes come out with frequency 0 (eigenvalues at round-off level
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
    by_parts(m, k.as_ref(), n_modes, connected_modes)
}

/// The lowest modes of one connected model: block Lanczos, then (from 1500 DOFs) the
/// subspace iteration, for a few modes; the dense solver otherwise and as the fallback.
fn connected_modes(m: &Sp, k: &Sp, n_modes: usize) -> Result<RealModes, FeError> {
    let n = m.nrows();
    if n >= super::lanczos::LANCZOS_MIN_DOF
        && 4 * n_modes <= n
        && let Some(modes) = super::lanczos::lanczos_modes(m, k, n_modes)
    {
        return Ok(modes);
    }
    if n >= SUBSPACE_MIN_DOF
        && 4 * n_modes <= n
        && let Some((modes, _)) = subspace_modes(m, k, n_modes, None)
    {
        return Ok(modes);
    }
    dense_modes_connected(m, k, n_modes)
}

/// `(K + K^T) / 2`, borrowed when `K` is symmetric already.
pub(crate) fn symmetric_part(k: &Sp) -> Result<std::borrow::Cow<'_, Sp>, FeError> {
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
pub(super) const SUBSPACE_MIN_DOF: usize = 1500;

/// All-dense path of [`natural_modes`], part by part (see [`by_parts`]): the tests'
/// reference.
#[cfg(test)]
pub(super) fn dense_modes(m: &Sp, k: &Sp, n_modes: usize) -> Result<RealModes, FeError> {
    by_parts(m, k, n_modes, dense_modes_connected)
}

/// The lowest `n_modes` modes of a model, its disconnected parts (see [`components`])
/// each solved alone by `solve` (its lowest `n_modes`, or all it has) and merged in
/// ascending order (ties in the order of the parts); a connected model goes to `solve`
/// whole. An error of a part that names a DOF names it in the whole model's numbering.
fn by_parts(
    m: &Sp,
    k: &Sp,
    n_modes: usize,
    solve: fn(&Sp, &Sp, usize) -> Result<RealModes, FeError>,
) -> Result<RealModes, FeError> {
    let n = m.nrows();
    let parts = components(m, k);
    if parts.len() == 1 {
        return solve(m, k, n_modes);
    }
    let nm = n_modes.min(n);
    // (eigenvalue, part, column in the part's modes)
    let mut all: Vec<(f64, usize, usize)> = Vec::new();
    let mut solved = Vec::with_capacity(parts.len());
    for (p, dofs) in parts.iter().enumerate() {
        let mut local = vec![usize::MAX; n];
        for (l, &d) in dofs.iter().enumerate() {
            local[d] = l;
        }
        let block = |a: &Sp| crate::sparse::principal_block(a, dofs, &local, "natural_modes: a part of the model");
        let (mp, kp) = (block(m)?, block(k)?);
        let rm = solve(&mp, &kp, nm.min(dofs.len())).map_err(|e| match e {
            FeError::Singular { what, index, hint } => {
                FeError::Singular { what, index: dofs[index.min(dofs.len() - 1)], hint }
            }
            e => e,
        })?;
        all.extend(rm.eigenvalues.iter().enumerate().map(|(c, &l)| (l, p, c)));
        solved.push(rm);
    }
    all.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    all.truncate(nm);
    let mut shapes = Mat::<f64>::zeros(n, nm);
    for (j, &(_, p, c)) in all.iter().enumerate() {
        for (l, &d) in parts[p].iter().enumerate() {
            shapes[(d, j)] = solved[p].shapes[(l, c)];
        }
    }
    let eigenvalues: Vec<f64> = all.iter().map(|a| a.0).collect();
    let frequencies_hz = eigenvalues.iter().map(|&l| l.max(0.0).sqrt() / (2.0 * PI)).collect();
    Ok(RealModes { eigenvalues, frequencies_hz, shapes })
}

/// Couplings below this fraction of the geometric mean of the two diagonal entries
/// (`|a_ij| <= DECOUPLING_TOL sqrt(|a_ii a_jj|)`, in `M` or `K`) do not join their DOFs
/// into one part of [`natural_modes`]: `1e-14`. Such couplings are round-off of sums
/// that vanish in exact arithmetic: a ball bearing's tangent at an axisymmetric static
/// state couples its axial and radial DOFs, and its two radial planes, by sums of
/// `cos psi_j` and `sin psi_j cos psi_j` over equally spaced balls (`6e-17` relative on
/// the reference spindle). Dropping them perturbs the matrices by less than the dense
/// eigen-solver's own backward error (`O(n eps)`, about `1e-13` at 500 DOFs).
pub const DECOUPLING_TOL: f64 = 1e-14;

/// The connected parts of the graph of the DOFs coupled by an entry of `M` or `K` above
/// [`DECOUPLING_TOL`] (a zero diagonal makes every nonzero entry of its row and column a
/// coupling), each as its ascending DOFs, in the order of their first DOF. Stored zeros
/// do not couple: an assembly that stores whole element blocks keeps the structural
/// zeros between a beam's axial and bending DOFs and between its two bending planes. The
/// eigenproblem is block-diagonal over the parts this finds: a beam's axial motion and
/// each bending plane are solved apart, and the two planes' equal frequencies come out
/// as pure-plane modes instead of arbitrary mixtures.
fn components(m: &Sp, k: &Sp) -> Vec<Vec<usize>> {
    let n = m.nrows();
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for a in [m, k] {
        let cp = a.symbolic().col_ptr();
        let ri = a.symbolic().row_idx();
        let v = a.val();
        let diag: Vec<f64> = (0..n).map(|i| sparse_diag(a, i).abs()).collect();
        for j in 0..a.ncols() {
            for q in cp[j]..cp[j + 1] {
                let i = ri[q];
                if i == j || v[q].abs() <= DECOUPLING_TOL * (diag[i] * diag[j]).sqrt() {
                    continue;
                }
                let (x, y) = (find(&mut parent, ri[q]), find(&mut parent, j));
                if x != y {
                    parent[x.max(y)] = x.min(y);
                }
            }
        }
    }
    let mut index = vec![usize::MAX; n];
    let mut parts: Vec<Vec<usize>> = Vec::new();
    for d in 0..n {
        let r = find(&mut parent, d);
        if index[r] == usize::MAX {
            index[r] = parts.len();
            parts.push(Vec::new());
        }
        parts[index[r]].push(d);
    }
    parts
}

/// [`dense_modes`] of one connected model.
fn dense_modes_connected(m: &Sp, k: &Sp, n_modes: usize) -> Result<RealModes, FeError> {
    let n = m.nrows();
    check_memory("dense undamped eigen-solution", n, DENSE_MODES_MATS, 0.0)?;
    let L = mass_cholesky(m)?;
    let mut A = congruence(L.as_ref(), k.to_dense().as_ref());
    symmetrise(&mut A);
    let (s, U) = symmetric_eigen(A.as_ref())?;
    let nm = n_modes.min(n);
    let eigenvalues: Vec<f64> = s[..nm].to_vec();
    let frequencies_hz = eigenvalues.iter().map(|&l| l.max(0.0).sqrt() / (2.0 * PI)).collect();
    let mut shapes = U.subcols(0, nm).to_owned();
    solve_upper_triangular_in_place(L.transpose(), shapes.as_mut(), par());
    Ok(RealModes { eigenvalues, frequencies_hz, shapes })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::common::test_models::rotor;

    /// Two disconnected rotors solved part by part equal the whole solved at once
    /// (eigenvalues to round-off, each mode within one part and in the whole's
    /// subspace).
    #[test]
    fn disconnected_parts_are_solved_apart_with_the_same_modes() {
        let a = rotor(30, true).assemble().unwrap();
        let b = rotor(21, false).assemble().unwrap();
        let (na, nb) = (a.mass.nrows(), b.mass.nrows());
        let join = |x: &Sp, y: &Sp| {
            let mut t = Vec::new();
            for e in x.triplet_iter() {
                t.push(faer::sparse::Triplet::new(e.row, e.col, *e.val));
            }
            for e in y.triplet_iter() {
                t.push(faer::sparse::Triplet::new(e.row + na, e.col + na, *e.val));
            }
            Sp::try_new_from_triplets(na + nb, na + nb, &t).unwrap()
        };
        let (m, k) = (join(&a.mass, &b.mass), join(&a.stiffness, &b.stiffness));
        // each rotor's axial motion and bending planes are parts of their own, and no
        // part spans both rotors
        let found = components(&m, &k);
        assert!(found.len() >= 2, "{} parts", found.len());
        for p in &found {
            assert!(p.iter().all(|&d| d < na) || p.iter().all(|&d| d >= na), "a part spans both rotors");
        }
        let nm = 40;
        let parts = dense_modes(&m, &k, nm).unwrap();
        let whole = dense_modes_connected(&m, &k, nm + 6).unwrap();
        let l_el = *whole.eigenvalues.iter().find(|&&l| l > 1.0).unwrap();
        for j in 0..nm {
            let (lp, lw) = (parts.eigenvalues[j], whole.eigenvalues[j]);
            // rigid-body modes of the free rotor: zero to round-off of the largest eigenvalue
            let tol = if lw.abs() < 1e-6 * l_el { 1e-8 * l_el } else { 1e-10 * lw };
            assert!((lp - lw).abs() <= tol, "mode {j}: {lp} vs {lw}");
        }
        let P = whole.shapes.transpose() * sparse_times_dense(&m, parts.shapes.as_ref());
        for j in 0..nm - 2 {
            let norm2: f64 = (0..nm + 6).map(|i| P[(i, j)] * P[(i, j)]).sum();
            assert!((norm2 - 1.0).abs() < 1e-8, "mode {j} not in the whole's subspace: {norm2}");
            let in_a = (0..na).any(|i| parts.shapes[(i, j)] != 0.0);
            let in_b = (na..na + nb).any(|i| parts.shapes[(i, j)] != 0.0);
            assert!(in_a != in_b, "mode {j} spans both parts");
        }
    }

    /// A beam's axial DOFs and its two bending planes are uncoupled (stored zeros
    /// between them in the element blocks): three parts. A coupling at round-off level
    /// (1e-17 of the diagonal, below [`DECOUPLING_TOL`]) keeps them apart; a real one
    /// (1e-10) joins them.
    #[test]
    fn a_beam_splits_into_its_axial_motion_and_bending_planes() {
        let s = rotor(12, true).assemble().unwrap();
        let parts = components(&s.mass, &s.stiffness);
        assert_eq!(parts.len(), 3, "{:?}", parts.iter().map(|p| p.len()).collect::<Vec<_>>());
        // node 1's DOFs: ux in one part, uy and rot_z in another, uz and rot_y in the third
        let part_of = |d: usize| parts.iter().position(|p| p.contains(&d)).unwrap();
        let (ux, uy, uz, ry, rz) = (5, 6, 7, 8, 9);
        assert_eq!(part_of(uy), part_of(rz));
        assert_eq!(part_of(uz), part_of(ry));
        assert!(part_of(ux) != part_of(uy) && part_of(ux) != part_of(uz) && part_of(uy) != part_of(uz));
        let with = |rel: f64| {
            let kd = |i: usize| sparse_diag(&s.stiffness, i);
            let c = rel * (kd(ux) * kd(uy)).sqrt();
            let mut t: Vec<_> =
                s.stiffness.triplet_iter().map(|e| faer::sparse::Triplet::new(e.row, e.col, *e.val)).collect();
            t.push(faer::sparse::Triplet::new(ux, uy, c));
            t.push(faer::sparse::Triplet::new(uy, ux, c));
            let n = s.stiffness.nrows();
            components(&s.mass, &Sp::try_new_from_triplets(n, n, &t).unwrap()).len()
        };
        assert_eq!(with(1e-17), 3);
        assert_eq!(with(1e-10), 2);
    }

    /// Three identical rotors side by side: every eigenvalue of a bending pair is
    /// sixfold, beyond the Lanczos block; solved part by part, each appears three times.
    #[test]
    fn identical_disconnected_bodies_give_every_repeated_mode() {
        let one = rotor(40, true).assemble().unwrap();
        let n1 = one.mass.nrows();
        let copies = |a: &Sp| {
            let mut t = Vec::new();
            for c in 0..3 {
                for e in a.triplet_iter() {
                    t.push(faer::sparse::Triplet::new(e.row + c * n1, e.col + c * n1, *e.val));
                }
            }
            Sp::try_new_from_triplets(3 * n1, 3 * n1, &t).unwrap()
        };
        let (m, k) = (copies(&one.mass), copies(&one.stiffness));
        let nm = 18;
        let all = natural_modes(&m, &k, nm).unwrap();
        let single = natural_modes(&one.mass, &one.stiffness, nm).unwrap();
        // each part and the single rotor go through the same solver on the same matrices:
        // agreement to round-off of the 1e-11 Lanczos residual, 1e-10 leaves a margin
        for j in 0..nm {
            let l1 = single.eigenvalues[j / 3];
            assert!((all.eigenvalues[j] - l1).abs() <= 1e-10 * l1, "mode {j}: {} vs {l1}", all.eigenvalues[j]);
        }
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
}
