//! Lowest damped gyroscopic modes of `(lambda^2 M + lambda C + K) x = 0` by shift-invert
//! block Arnoldi on the first-order form, with one sparse LU factorisation of `K`.
//!
//! With `z = (x, lambda x / s)` (`s` > 0 a frequency scale that balances the two halves),
//! the operator
//!
//! `T (x, y) = ( -K^{-1} (C x + s M y), x / s )`
//!
//! has the eigenvalues `mu = 1 / lambda` and the eigenvectors `z`: the lowest modes are
//! its largest eigenvalues, well separated from the cluster of the high modes at 0, so a
//! Krylov space of a few times the number of wanted modes holds them to round-off. Each
//! application of `T` is a sparse matrix-vector product with `C` and `M` (plus a dense
//! one with an optional dense damping matrix) and one sparse LU back-substitution. The
//! Arnoldi process works in blocks of [`BLOCK`] vectors so that exactly repeated
//! eigenvalues (the two bending planes of an axisymmetric rotor at rest) are found with
//! their full multiplicity, and re-orthogonalises every new vector twice against the
//! whole basis (classical Gram-Schmidt twice). No restart is needed: the space grows
//! until every wanted Ritz pair has a small residual in the quadratic problem itself,
//!
//! `||(lambda^2 M + lambda C + K) x||_1 <= TOLERANCE (|lambda|^2 ||M||_1 + |lambda| ||C||_1
//! + ||K||_1) ||x||_1`,
//!
//! and gives up (`None`, the caller falls back to a dense or modal-basis solution) past
//! [`MAX_DIM`] vectors, when `K` is singular (a free rigid-body motion) or numerically so.

use faer::linalg::matmul::matmul;
use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::Lu;
use faer::{Accum, Mat, MatMut, MatRef, Par, c64};

use super::common::{Sp, dot, norm1, random_vector};

/// Block size of the Arnoldi process: the largest multiplicity of an eigenvalue that is
/// found in full (2: the y and z planes of an axisymmetric rotor).
pub(super) const BLOCK: usize = 2;

/// Largest Krylov dimension before giving up (vectors of length `2n`).
pub(super) const MAX_DIM: usize = 400;

/// Backward-error tolerance of a converged Ritz pair (see the module documentation).
/// Measured on the reference spindle (540 DOFs, 10 modes at 0, 10 000 and 30 000 rpm,
/// modal damping 3 %): the wanted pairs reach 1e-15 to 1e-14 within 40 to 60 vectors,
/// and the eigenvalues agree with the dense state-space solution to a few 1e-11
/// relative; 1e-12 keeps that margin while allowing for the round-off floor of the
/// residual itself (`||K x||` is computed to about `eps ||K|| ||x||`).
pub(super) const TOLERANCE: f64 = 1e-12;

/// The damping `C` of the quadratic problem: a sparse part and an optional dense one
/// (structural damping).
pub(super) struct Damp<'a> {
    pub sparse: &'a Sp,
    pub dense: Option<&'a Mat<f64>>,
}

impl Damp<'_> {
    /// `out = C x`.
    fn apply(&self, x: &[f64], out: &mut [f64]) {
        sparse_mv(self.sparse, x, out, false);
        if let Some(d) = self.dense {
            let n = x.len();
            for (j, &xj) in x.iter().enumerate() {
                if xj != 0.0 {
                    let col = d.col(j);
                    for i in 0..n {
                        out[i] += col[i] * xj;
                    }
                }
            }
        }
    }

    fn norm1(&self) -> f64 {
        let mut s = norm1(self.sparse);
        if let Some(d) = self.dense {
            let dn = (0..d.ncols()).map(|j| d.col(j).iter().map(|v| v.abs()).sum::<f64>()).fold(0.0, f64::max);
            s += dn;
        }
        s
    }
}

/// `out (+)= A x` for sparse CSC `A`.
fn sparse_mv(a: &Sp, x: &[f64], out: &mut [f64], accumulate: bool) {
    if !accumulate {
        out.iter_mut().for_each(|v| *v = 0.0);
    }
    let cp = a.symbolic().col_ptr();
    let ri = a.symbolic().row_idx();
    let v = a.val();
    for (j, &xj) in x.iter().enumerate() {
        if xj != 0.0 {
            for q in cp[j]..cp[j + 1] {
                out[ri[q]] += v[q] * xj;
            }
        }
    }
}

fn norm2(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

/// Orthogonalises `w` against the columns of `basis` twice (classical Gram-Schmidt, as
/// two matrix-vector products each time), accumulating the coefficients in `h`; returns
/// the norm of what is left.
fn orthogonalise(w: &mut [f64], basis: MatRef<'_, f64>, h: &mut [f64]) -> f64 {
    let len = basis.ncols();
    if len > 0 {
        let mut c = vec![0.0; len];
        for _ in 0..2 {
            let wv = MatRef::from_column_major_slice(w, w.len(), 1);
            matmul(
                MatMut::from_column_major_slice_mut(&mut c, len, 1),
                Accum::Replace,
                basis.transpose(),
                wv,
                1.0,
                Par::Seq,
            );
            let cv = MatRef::from_column_major_slice(&c, len, 1);
            let n = w.len();
            matmul(MatMut::from_column_major_slice_mut(w, n, 1), Accum::Add, basis, cv, -1.0, Par::Seq);
            for (hi, ci) in h.iter_mut().zip(&c) {
                *hi += ci;
            }
        }
    }
    norm2(w)
}

/// The shift-invert operator `T` with its factorisation and scale.
struct Operator<'a> {
    m: &'a Sp,
    c: &'a Damp<'a>,
    lu: Lu<usize, f64>,
    s: f64,
    rhs: Mat<f64>,
    tmp: Vec<f64>,
}

impl Operator<'_> {
    fn apply(&mut self, z: &[f64], out: &mut [f64]) {
        let n = self.m.nrows();
        let (x, y) = z.split_at(n);
        // r = C x + s M y
        self.c.apply(x, &mut self.tmp);
        let mut my = vec![0.0; n];
        sparse_mv(self.m, y, &mut my, false);
        for i in 0..n {
            self.rhs[(i, 0)] = self.tmp[i] + self.s * my[i];
        }
        self.lu.solve_in_place(self.rhs.as_mut());
        for i in 0..n {
            out[i] = -self.rhs[(i, 0)];
            out[n + i] = x[i] / self.s;
        }
    }
}

/// The lowest `n_modes` modes (by modulus of the eigenvalue, positive frequencies only)
/// of `(lambda^2 M + lambda C + K) x = 0`: their eigenvalues and displacement vectors
/// `x` (one column each, unnormalised), or `None` where the method does not apply (see
/// the module documentation). `start`: a `2n x BLOCK` start block (e.g. from a nearby
/// problem, [`quadratic_modes`] returns one), else a pseudo-random one.
pub(super) fn quadratic_modes(
    m: &Sp,
    c: &Damp<'_>,
    k: &Sp,
    n_modes: usize,
    start: Option<&Mat<f64>>,
) -> Option<(Vec<c64>, Mat<c64>, Mat<f64>)> {
    let n = m.nrows();
    if n_modes == 0 || n == 0 {
        return None;
    }
    let lu = k.sp_lu().ok()?;
    let (nk, nm, nc) = (norm1(k), norm1(m), c.norm1());
    if !(nk.is_finite() && nk > 0.0 && nm.is_finite() && nm > 0.0 && nc.is_finite()) {
        return None;
    }
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    // frequency scale: Rayleigh quotient after a few inverse iterations x <- K^{-1} M x,
    // which also exposes a singular (or numerically singular) K
    let mut rhs = Mat::<f64>::zeros(n, 1);
    let mut x = random_vector(n, &mut state);
    let mut mx = vec![0.0; n];
    for _ in 0..4 {
        sparse_mv(m, &x, &mut mx, false);
        for i in 0..n {
            rhs[(i, 0)] = mx[i];
        }
        lu.solve_in_place(rhs.as_mut());
        let u: Vec<f64> = (0..n).map(|i| rhs[(i, 0)]).collect();
        let (n_u, n_f) = (u.iter().map(|v| v.abs()).sum::<f64>(), mx.iter().map(|v| v.abs()).sum::<f64>());
        // condition number of K above 1e13 (lower bound ||K|| ||u|| / ||f||): treat as
        // singular, the eigenvalues near 0 would carry no accurate digits
        if !(n_u.is_finite() && n_u > 0.0) || nk * n_u > 1e13 * n_f {
            return None;
        }
        let s = norm2(&u);
        x = u.iter().map(|v| v / s).collect();
    }
    sparse_mv(m, &x, &mut mx, false);
    let mut kx = vec![0.0; n];
    sparse_mv(k, &x, &mut kx, false);
    let s = (dot(&x, &kx).abs() / dot(&x, &mx)).sqrt();
    if !(s.is_finite() && s > 0.0) {
        return None;
    }
    let mut op = Operator { m, c, lu, s, rhs, tmp: vec![0.0; n] };

    let dim = 2 * n;
    let max_dim = MAX_DIM.min(dim);
    // the basis, one column per vector (the first `len`)
    // (room for 4 times the wanted modes at first, grown by halves up to the limit)
    let cap_max = max_dim + BLOCK;
    let mut basis = Mat::<f64>::zeros(dim, (8 * n_modes + 40).min(cap_max));
    let mut len = 0;
    let push = |basis: &mut Mat<f64>, len: &mut usize, v: &[f64], r: f64| {
        if *len == basis.ncols() {
            let cap = (*len + *len / 2).max(*len + 1).min(cap_max);
            basis.resize_with(dim, cap, |_, _| 0.0);
        }
        for (d, e) in basis.col_mut(*len).iter_mut().zip(v) {
            *d = e / r;
        }
        *len += 1;
    };
    // start block, orthonormalised (a dependent column is replaced by a random one)
    for j in 0..BLOCK.min(dim) {
        let mut v = match start {
            Some(st) if st.nrows() == dim && st.ncols() == BLOCK => st.col(j).iter().copied().collect(),
            _ => random_vector(dim, &mut state),
        };
        let n0 = norm2(&v);
        let mut h = vec![0.0; len];
        let mut r = orthogonalise(&mut v, basis.subcols(0, len), &mut h);
        if r.is_nan() || r <= 1e-8 * n0 {
            v = random_vector(dim, &mut state);
            h = vec![0.0; len];
            r = orthogonalise(&mut v, basis.subcols(0, len), &mut h);
        }
        push(&mut basis, &mut len, &v, r);
    }
    // H: (max_dim + BLOCK) x max_dim band Hessenberg, T V_m = V_{m+b} H
    let mut H = Mat::<f64>::zeros(max_dim + BLOCK, max_dim);
    let want = n_modes + 2;
    let first_check = (2 * want + 10).min(max_dim);
    let mut next_check = first_check;
    let mut w = vec![0.0; dim];
    let mut v = vec![0.0; dim];
    for kcol in 0..max_dim {
        for (d, e) in v.iter_mut().zip(basis.col(kcol).iter()) {
            *d = *e;
        }
        op.apply(&v, &mut w);
        let n0 = norm2(&w);
        let mut h = vec![0.0; len];
        let mut r = orthogonalise(&mut w, basis.subcols(0, len), &mut h);
        for (i, hi) in h.iter().enumerate() {
            H[(i, kcol)] = *hi;
        }
        let full = len >= dim;
        if !full {
            if r > 1e-12 * n0 {
                H[(len, kcol)] = r;
            } else {
                // invariant subspace (or deflation within the block): continue with a
                // random direction, which does not enter T V_m = V_{m+b} H
                w = random_vector(dim, &mut state);
                let mut h2 = vec![0.0; len];
                r = orthogonalise(&mut w, basis.subcols(0, len), &mut h2);
            }
            push(&mut basis, &mut len, &w, r);
        }
        let m_cur = kcol + 1;
        if m_cur == next_check || m_cur == max_dim || (full && m_cur == dim) {
            // every 10 vectors, then every quarter more (each check is a dense
            // Hessenberg eigen-solution of the projected matrix)
            next_check = m_cur + (m_cur / 4).max(10);
            let exact = m_cur >= dim;
            if let Some(found) = ritz_pairs(&H, basis.as_ref(), m_cur, n, want, exact, m, c, k, (nm, nc, nk)) {
                let (vals, X, z) = found;
                // warm start for a nearby problem: the real and imaginary parts of the
                // sum of the converged vectors
                let mut st = Mat::<f64>::zeros(dim, BLOCK);
                for i in 0..dim {
                    let sum: c64 = (0..z.ncols()).map(|j| z[(i, j)]).sum();
                    st[(i, 0)] = sum.re;
                    st[(i, 1 % BLOCK)] = sum.im;
                }
                return Some((vals, X, st));
            }
            if exact {
                return None;
            }
        }
    }
    None
}

/// Ritz pairs of the `m_cur`-dimensional space; `Some` when the `want` smallest-modulus
/// positive-frequency ones all pass the residual test (or `exact`: the space is
/// invariant, every pair is taken). Returns the eigenvalues, displacement vectors and
/// state vectors `z`.
///
/// The eigenvectors of the Hessenberg matrix are not taken from its eigen-decomposition:
/// for a cluster of (nearly) equal Ritz values, such as the two bending planes of an
/// axisymmetric rotor at rest split by round-off, those are ill-conditioned (the error
/// grows as the inverse of the split). Each cluster's invariant subspace comes instead
/// from two steps of inverse iteration on `H - theta I` with as many vectors as the
/// cluster has members, and its Ritz pairs from that subspace (accurate whatever the
/// split: any vector of the subspace is an eigenvector to the split).
#[allow(clippy::too_many_arguments)]
fn ritz_pairs(
    H: &Mat<f64>,
    basis: MatRef<'_, f64>,
    m_cur: usize,
    n: usize,
    want: usize,
    exact: bool,
    m: &Sp,
    c: &Damp<'_>,
    k: &Sp,
    norms: (f64, f64, f64),
) -> Option<(Vec<c64>, Mat<c64>, Mat<c64>)> {
    let Hm = H.submatrix(0, 0, m_cur, m_cur).to_owned();
    let theta = Hm.eigenvalues().ok()?;
    // eigenvalues lambda = 1 / theta with a positive frequency (a real theta is a
    // non-oscillating root: rigid-body or overdamped), by increasing modulus
    let positive = |t: c64| {
        t.norm() > 0.0 && {
            let l = c64::new(1.0, 0.0) / t;
            l.im > 1e-6 * l.norm()
        }
    };
    let mut cand: Vec<usize> = (0..m_cur).filter(|&i| positive(theta[i])).collect();
    cand.sort_by(|&a, &b| theta[b].norm().total_cmp(&theta[a].norm()));
    if !exact {
        if cand.len() < want {
            return None;
        }
        cand.truncate(want);
    }
    let Hc = Mat::<c64>::from_fn(m_cur, m_cur, |i, j| c64::new(Hm[(i, j)], 0.0));
    // (cluster's refined Ritz value, coefficient vector in the basis)
    let mut pairs: Vec<(c64, Vec<c64>)> = Vec::new();
    let mut done = vec![false; m_cur];
    let mut state: u64 = 0x2545_f491_4f6c_dd1d;
    for &i in &cand {
        if done[i] {
            continue;
        }
        // members: every positive-frequency Ritz value within 1e-8 of theta_i (relative)
        let members: Vec<usize> = (0..m_cur)
            .filter(|&j| positive(theta[j]) && (theta[j] - theta[i]).norm() <= 1e-8 * theta[i].norm())
            .collect();
        for &j in &members {
            done[j] = true;
        }
        let p = members.len();
        // a shift off the eigenvalue by 1e-12 relative keeps H - shift I regular; the
        // cluster's directions are amplified by ~1e12 per step over the others
        let shift = theta[i] * c64::new(1.0 + 1e-12, 1e-12);
        let A = Mat::<c64>::from_fn(m_cur, m_cur, |r, q| Hc[(r, q)] - if r == q { shift } else { c64::new(0.0, 0.0) });
        let lu = A.partial_piv_lu();
        let mut Y = Mat::<c64>::from_fn(m_cur, p, |_, _| {
            let v = random_vector(2, &mut state);
            c64::new(v[0], v[1])
        });
        for _ in 0..2 {
            Y = lu.solve(&Y);
            if !complex_orthonormalise(&mut Y) {
                return None;
            }
        }
        let G = Y.adjoint() * &Hc * &Y;
        let eig = G.eigen().ok()?;
        let (gs, gw) = (eig.S().column_vector(), eig.U());
        let YW = &Y * gw;
        for q in 0..p {
            pairs.push((gs[q], (0..m_cur).map(|r| YW[(r, q)]).collect()));
        }
    }
    let (nm, nc, nk) = norms;
    let dim = 2 * n;
    let mut vals = Vec::with_capacity(pairs.len());
    let mut X = Mat::<c64>::zeros(n, pairs.len());
    let mut Z = Mat::<c64>::zeros(dim, pairs.len());
    let (mut xr, mut xi) = (vec![0.0; n], vec![0.0; n]);
    let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
    for (col, (th, coef)) in pairs.iter().enumerate() {
        if th.norm().is_nan() || th.norm() == 0.0 {
            return None;
        }
        let lam = c64::new(1.0, 0.0) / *th;
        let mut z = vec![c64::new(0.0, 0.0); dim];
        for j in 0..m_cur {
            let sj = coef[j];
            for (zi, vi) in z.iter_mut().zip(basis.col(j).iter()) {
                *zi += sj * *vi;
            }
        }
        for r in 0..n {
            xr[r] = z[r].re;
            xi[r] = z[r].im;
        }
        // r = lambda^2 M x + lambda C x + K x, x = xr + i xi
        let mut res = vec![c64::new(0.0, 0.0); n];
        let l2 = lam * lam;
        sparse_mv(m, &xr, &mut a, false);
        sparse_mv(m, &xi, &mut b, false);
        for r in 0..n {
            res[r] += l2 * c64::new(a[r], b[r]);
        }
        c.apply(&xr, &mut a);
        c.apply(&xi, &mut b);
        for r in 0..n {
            res[r] += lam * c64::new(a[r], b[r]);
        }
        sparse_mv(k, &xr, &mut a, false);
        sparse_mv(k, &xi, &mut b, false);
        for r in 0..n {
            res[r] += c64::new(a[r], b[r]);
        }
        let r1: f64 = res.iter().map(|v| v.norm()).sum();
        let x1: f64 = (0..n).map(|r| c64::new(xr[r], xi[r]).norm()).sum();
        let scale = (lam.norm_sqr() * nm + lam.norm() * nc + nk) * x1;
        if !(x1 > 0.0 && lam.re.is_finite() && lam.im.is_finite())
            || (!exact && (r1.is_nan() || r1 > TOLERANCE * scale))
        {
            return None;
        }
        vals.push(lam);
        for r in 0..n {
            X[(r, col)] = c64::new(xr[r], xi[r]);
        }
        for r in 0..dim {
            Z[(r, col)] = z[r];
        }
    }
    Some((vals, X, Z))
}

/// Orthonormalises the columns of `Y` in place (modified Gram-Schmidt, twice); `false`
/// if they are dependent or not finite.
fn complex_orthonormalise(Y: &mut Mat<c64>) -> bool {
    let (m, p) = (Y.nrows(), Y.ncols());
    for j in 0..p {
        for _ in 0..2 {
            for i in 0..j {
                let mut d = c64::new(0.0, 0.0);
                for r in 0..m {
                    d += Y[(r, i)].conj() * Y[(r, j)];
                }
                for r in 0..m {
                    let yi = Y[(r, i)];
                    Y[(r, j)] -= d * yi;
                }
            }
        }
        let nrm = (0..m).map(|r| Y[(r, j)].norm_sqr()).sum::<f64>().sqrt();
        if !(nrm.is_finite() && nrm > 0.0) {
            return false;
        }
        for r in 0..m {
            Y[(r, j)] /= nrm;
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::super::common::test_models::rotor;
    use super::super::{Damping, ModalBasis, complex_modes, complex_modes_krylov, structural_damping};

    /// The full-space Krylov solution against the dense state-space one: a grounded
    /// rotor at rest (exactly repeated pairs) and at speed, with modal damping, and with
    /// a cross-coupled (non-symmetric) support.
    #[test]
    fn krylov_modes_match_the_dense_state_space_solution() {
        let mut m = rotor(60, true);
        let symmetric = m.assemble().unwrap();
        // a cross-coupled support: k_yz = -k_zy (non-symmetric K, circulatory)
        let mut cc = crate::Coupling5::diagonal([1e8, 2e8, 1e8, 1e4, 1e4], [0.0; 5]);
        cc.stiffness[1][2] = 3e7;
        cc.stiffness[2][1] = -3e7;
        m.set_coupling(0, cc).unwrap();
        let cross = m.assemble().unwrap();
        let pairs = m.whirl_pairs();
        for (s, omega) in
            [(&symmetric, 0.0), (&symmetric, 800.0), (&symmetric, 3000.0), (&cross, 0.0), (&cross, 3000.0)]
        {
            let sys = s.at_speed(omega, false);
            let damping = Damping::Modal { ratio: 0.02 };
            let cs = structural_damping(&sys.m, &sys.k, &damping).unwrap();
            let full = complex_modes(&sys, Some(&cs), 10, &pairs, ModalBasis::Full).unwrap();
            let got = complex_modes_krylov(&sys, &damping, 10, &pairs, &mut None).unwrap().expect("applies");
            for j in 0..10 {
                let (a, b) = (got.eigenvalues[j], full.eigenvalues[j]);
                let rel = (a - b).norm() / b.norm();
                // both solve the same problem; the Krylov pairs have a backward error of
                // 1e-12 and the dense solve is accurate to ~1e-12 with its scaling:
                // measured 2e-13 to 4e-11, the bound is 1e-8
                assert!(rel < 1e-8, "{omega} rad/s mode {j}: {a} vs {b}");
                // an isolated mode (the pairs at rest are degenerate and may rotate within
                // their two planes) has the same whirl classification and shape (MAC 1)
                let ev = &full.eigenvalues;
                let isolated = (j == 0 || (ev[j] - ev[j - 1]).norm() > 1e-6 * b.norm())
                    && (j + 1 >= ev.len() || (ev[j + 1] - ev[j]).norm() > 1e-6 * b.norm());
                if isolated {
                    // the whirl of a mode that barely moves radially (an axial mode) is
                    // the sense of round-off orbits: compared for the others only
                    let radial: f64 = pairs
                        .iter()
                        .map(|&(y, z)| full.shapes[(y, j)].norm_sqr() + full.shapes[(z, j)].norm_sqr())
                        .sum();
                    let total: f64 = (0..full.shapes.nrows()).map(|i| full.shapes[(i, j)].norm_sqr()).sum();
                    if radial > 1e-6 * total {
                        assert_eq!(
                            got.whirl[j],
                            full.whirl[j],
                            "{omega} rad/s mode {j}: radial share {:e}",
                            radial / total
                        );
                    }
                    let (x, y) = (got.shapes.col(j), full.shapes.col(j));
                    let (mut xy, mut xx, mut yy) = (faer::c64::new(0.0, 0.0), 0.0, 0.0);
                    for i in 0..x.nrows() {
                        xy += x[i].conj() * y[i];
                        xx += x[i].norm_sqr();
                        yy += y[i].norm_sqr();
                    }
                    let mac = xy.norm_sqr() / (xx * yy);
                    // distinct eigenvalues: the shapes agree to round-off
                    assert!((1.0 - mac).abs() < 1e-8, "{omega} rad/s mode {j}: MAC {mac}");
                }
            }
        }
    }
}
