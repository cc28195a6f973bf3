//! Lowest undamped modes of `K phi = lambda M phi` by shift-invert block Lanczos in the
//! `M` inner product, with full re-orthogonalisation.
//!
//! The operator `A = (K - sigma M)^{-1} M` is self-adjoint in the `M` inner product, and
//! its eigenvalues `theta = 1 / (lambda - sigma)` put the lowest modes at the top of its
//! spectrum, well separated from the cluster of the high modes at 0: a Krylov space of a
//! few times the number of wanted modes holds them to round-off. The shift `sigma < 0`
//! is the one of the subspace iteration (a tiny fraction of `max K_ii / M_ii`, larger if
//! needed), so that the sparse Cholesky factorisation of `K - sigma M`, computed once,
//! exists with rigid-body modes. Each new vector costs one sparse back-substitution, one
//! sparse product with `M`, and its re-orthogonalisation against the whole basis
//! (classical Gram-Schmidt twice, in the `M` inner product); no restart is needed.
//!
//! The process works in blocks of [`BLOCK`] vectors, so that repeated eigenvalues (the
//! two bending planes of an axisymmetric rotor, or of each of the separate bodies of a
//! Craig-Bampton interior, which may happen to coincide) are found with their
//! multiplicity up to the block size. A Ritz pair `(theta, x = V s)` has the residual
//! `A x - theta x = V_next H_next s`, whose `M` norm is the norm of the coupling
//! coefficients of `s` to the next block; the wanted pairs are converged when it is at
//! most [`TOLERANCE`] `theta`. The Ritz vectors are `M`-orthonormal by construction.
//!
//! [`natural_modes`](super::natural_modes) uses it for a few modes of any system of at
//! least [`LANCZOS_MIN_DOF`] DOFs, and falls back to the dense solution where it returns
//! `None` (no shift gives a positive definite `K - sigma M`, a massless DOF, or no
//! convergence within [`MAX_DIM`] vectors).

use std::f64::consts::PI;

use faer::linalg::solvers::Solve;
use faer::{Col, Mat};

use super::common::{DENSE_MEMORY_LIMIT, Sp, dot, random_vector};
use super::real_modes::{RealModes, shifted_cholesky, sparse_diag, symmetric_eigen};
use crate::sparse::mul_vec_to;

/// Block size: the largest multiplicity of an eigenvalue that is found in full.
pub(super) const BLOCK: usize = 4;

/// Largest Lanczos basis before giving up.
pub(super) const MAX_DIM: usize = 800;

/// Systems from this size on use the Lanczos process for a few modes (below it the dense
/// solution costs well under a millisecond).
pub(super) const LANCZOS_MIN_DOF: usize = 64;

/// Convergence of a wanted Ritz pair: `||A x - theta x||_M <= TOLERANCE theta`. The
/// eigenvalue error is then of the order of the square of that over the relative gap
/// (round-off), and the eigenvector's angle of that over the gap. Measured on the
/// reference spindle and the test rotors: the wanted pairs fall from 1e-8 to 1e-15
/// within one or two blocks once the basis holds about twice the wanted modes, so the
/// tolerance costs almost nothing over a tighter one, and it stays three decades above
/// the round-off floor of the residual (`eps` times the largest `theta`, over `theta`
/// of the highest wanted mode, which is 1e3 to 1e4 times smaller on a fine mesh).
pub(super) const TOLERANCE: f64 = 1e-11;

/// The lowest `n_modes` modes (see the module documentation), `None` where the method
/// does not apply.
pub(super) fn lanczos_modes(m: &Sp, k: &Sp, n_modes: usize) -> Option<RealModes> {
    let n = m.nrows();
    let nm = n_modes.min(n);
    let b = BLOCK.min(n);
    if nm == 0 || n < 2 * b {
        return None;
    }
    let t = (0..n).map(|i| sparse_diag(k, i).abs() / sparse_diag(m, i).max(f64::MIN_POSITIVE)).fold(0.0, f64::max);
    if !(t.is_finite() && t > 0.0) || (0..n).any(|i| sparse_diag(m, i) <= 0.0) {
        return None;
    }
    // the basis V and M V (two n x dim blocks) within the dense working-memory budget
    let budget = (DENSE_MEMORY_LIMIT as f64 / (2.0 * 8.0 * n as f64)) as usize;
    let max_dim = MAX_DIM.min(n - b).min(budget.saturating_sub(b));
    if max_dim < nm + b {
        return None;
    }
    let (sigma, llt) = shifted_cholesky(m, k, t)?;
    let mut basis = Basis::new(n, (4 * nm + 8 * b).min(max_dim + b), max_dim + b);
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    for _ in 0..b {
        let x = random_vector(n, &mut state);
        basis.push_orthonormal(m, Col::from_iter(x), false, &mut state)?;
    }
    // columns of H: A v_j = sum_i H[j][i] v_i, i < j + b + 1
    let mut h: Vec<Vec<f64>> = Vec::with_capacity(max_dim);
    let mut rhs = Mat::<f64>::zeros(n, 1);
    // Ritz checks from about twice the wanted modes, then every quarter more vectors
    // (each costs a dense eigen-solution of the projected matrix)
    let mut next_check = (2 * nm + 2 * b).max(nm + 3 * b).min(max_dim);
    for j in 0..max_dim {
        rhs.col_mut(0).copy_from(basis.mv.col(j));
        llt.solve_in_place(rhs.as_mut());
        let w = rhs.col(0).to_owned();
        let coef = basis.push_orthonormal(m, w, true, &mut state)?;
        h.push(coef);
        let dim = j + 1;
        if dim == next_check || dim == max_dim {
            next_check = (dim + dim / 4).max(dim + 2 * b);
            if let Some(modes) = ritz(&basis, &h, dim, b, nm, sigma) {
                return Some(modes);
            }
        }
    }
    None
}

/// Ritz pairs of the basis after `dim` Lanczos steps: the `nm` lowest modes if all of
/// them are converged.
fn ritz(basis: &Basis, h: &[Vec<f64>], dim: usize, b: usize, nm: usize, sigma: f64) -> Option<RealModes> {
    // T = V^T M A V, symmetric up to round-off: its symmetric part
    let at = |i: usize, j: usize| h[j].get(i).copied().unwrap_or(0.0);
    let T = Mat::<f64>::from_fn(dim, dim, |i, j| 0.5 * (at(i, j) + at(j, i)));
    let (theta, S) = symmetric_eigen(T.as_ref()).ok()?;
    // wanted: the nm largest theta, which must be positive (K - sigma M is positive
    // definite, so every theta is, up to round-off of the high modes); 1/theta is then
    // ascending, so the eigenvalues come out in ascending order
    let mut eigenvalues = Vec::with_capacity(nm);
    let mut coef = Mat::<f64>::zeros(dim, nm);
    for r in 0..nm {
        let c = dim - 1 - r;
        let th = theta[c];
        if !(th.is_finite() && th > 0.0) {
            return None;
        }
        // residual: the coupling of the last b columns to the b vectors beyond `dim`
        let mut res2 = 0.0;
        for i in dim..dim + b {
            let s: f64 = (dim.saturating_sub(b)..dim).map(|jc| at(i, jc) * S[(jc, c)]).sum();
            res2 += s * s;
        }
        if res2.sqrt() > TOLERANCE * th {
            return None;
        }
        eigenvalues.push(sigma + 1.0 / th);
        coef.col_mut(r).copy_from(S.col(c));
    }
    let shapes = basis.v.subcols(0, dim) * &coef;
    let frequencies_hz = eigenvalues.iter().map(|&l| l.max(0.0).sqrt() / (2.0 * PI)).collect();
    Some(RealModes { eigenvalues, frequencies_hz, shapes })
}

/// The `M`-orthonormal Lanczos basis `V` and `M V`, column by column.
struct Basis {
    v: Mat<f64>,
    mv: Mat<f64>,
    len: usize,
    max: usize,
}

impl Basis {
    /// Room for `capacity` vectors, grown by halves up to `max`.
    fn new(n: usize, capacity: usize, max: usize) -> Basis {
        Basis { v: Mat::zeros(n, capacity), mv: Mat::zeros(n, capacity), len: 0, max }
    }

    /// `M`-orthogonalises `w` against the basis twice (classical Gram-Schmidt, as
    /// matrix-vector products), appends it normalised, and returns the coefficients
    /// (those on the basis, then its norm). A vector left with less than 1e-10 of its
    /// `M` norm (an invariant subspace, or a dependent start vector) is replaced by a
    /// random one orthogonalised the same way, with a zero coefficient (`lanczos`): it
    /// does not enter `A V = V H`. `None` if no independent vector is left.
    fn push_orthonormal(&mut self, m: &Sp, mut w: Col<f64>, lanczos: bool, state: &mut u64) -> Option<Vec<f64>> {
        let n = w.nrows();
        let len = self.len;
        let mut coef = vec![0.0; len + 1];
        let n0 = m_norm(m, &w).0;
        let orth = |w: &mut Col<f64>, coef: &mut [f64]| {
            for _ in 0..2 {
                let c: Col<f64> = self.mv.subcols(0, len).transpose() * &*w;
                *w -= self.v.subcols(0, len) * &c;
                for (ci, d) in coef.iter_mut().zip(c.iter()) {
                    *ci += d;
                }
            }
        };
        orth(&mut w, &mut coef);
        let (mut beta, mut mw) = m_norm(m, &w);
        if !(beta.is_finite() && n0.is_finite()) {
            return None;
        }
        if beta <= 1e-10 * n0 || n0 == 0.0 {
            let mut tries = 0;
            loop {
                w = Col::from_iter(random_vector(n, state));
                let r0 = m_norm(m, &w).0;
                let mut scratch = vec![0.0; len + 1];
                orth(&mut w, &mut scratch);
                (beta, mw) = m_norm(m, &w);
                if beta > 1e-8 * r0 {
                    break;
                }
                tries += 1;
                if tries > 3 {
                    return None;
                }
            }
            coef[len] = if lanczos { 0.0 } else { beta };
        } else {
            coef[len] = beta;
        }
        // the new vector and its M product (that of the norm), normalised
        w /= faer::Scale(beta);
        mw.iter_mut().for_each(|e| *e /= beta);
        if len == self.v.ncols() {
            let cap = (len + len / 2).max(len + 1).min(self.max);
            self.v.resize_with(n, cap, |_, _| 0.0);
            self.mv.resize_with(n, cap, |_, _| 0.0);
        }
        self.v.col_mut(len).copy_from(&w);
        for (d, s) in self.mv.col_mut(len).iter_mut().zip(&mw) {
            *d = *s;
        }
        self.len += 1;
        Some(coef)
    }
}

/// The entries of an owned column (contiguous).
fn slice(w: &Col<f64>) -> &[f64] {
    w.try_as_col_major().expect("an owned column is contiguous").as_slice()
}

/// `sqrt(w^T M w)` and `M w`.
fn m_norm(m: &Sp, w: &Col<f64>) -> (f64, Vec<f64>) {
    let mut mw = vec![0.0; w.nrows()];
    mul_vec_to(m, slice(w), &mut mw);
    (dot(slice(w), &mw).max(0.0).sqrt(), mw)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::common::test_models::rotor;
    use crate::analysis::real_modes::dense_modes;
    use crate::analysis::sparse_times_dense;

    /// Lanczos against the dense solution: eigenvalues and modal subspaces, on a grounded
    /// and a free rotor (rigid-body modes), for a few and for many modes.
    #[test]
    fn lanczos_matches_dense_eigen_solver() {
        for grounded in [true, false] {
            let s = rotor(80, grounded).assemble().unwrap();
            for nm in [1, 6, 12, 40] {
                let a = lanczos_modes(&s.mass, &s.stiffness, nm).expect("Lanczos converges");
                let b = dense_modes(&s.mass, &s.stiffness, nm + 8).unwrap();
                // the first elastic eigenvalue: rigid-body modes (the free rotor's five)
                // are zero to round-off of the model's largest eigenvalue in both solvers
                let l_el = *b.eigenvalues.iter().find(|&&l| l > 1.0).unwrap();
                for j in 0..nm {
                    // elastic modes: both accurate to round-off (the dense one to ~1e-13
                    // relative, Lanczos to the square of its 1e-11 residual)
                    let (la, lb) = (a.eigenvalues[j], b.eigenvalues[j]);
                    if lb.abs() < 1e-6 * l_el {
                        assert!(la.abs() <= 1e-8 * l_el, "{nm} modes, rigid mode {j}: {la} vs {lb}");
                    } else {
                        assert!((la - lb).abs() <= 1e-10 * lb, "{nm} modes, mode {j}: {la} vs {lb}");
                    }
                }
                // mass-orthonormal
                let G = a.shapes.transpose() * sparse_times_dense(&s.mass, a.shapes.as_ref());
                for i in 0..nm {
                    for j in 0..nm {
                        let e = if i == j { 1.0 } else { 0.0 };
                        assert!((G[(i, j)] - e).abs() < 1e-12, "Phi^T M Phi [{i},{j}] = {}", G[(i, j)]);
                    }
                }
                // same subspaces: each Lanczos mode lies in the span of the dense modes
                // (eight more than wanted, so that a pair split by the cut-off is whole; the
                // free rotor's five rigid modes are one degenerate cluster)
                let P = b.shapes.transpose() * sparse_times_dense(&s.mass, a.shapes.as_ref());
                for j in 0..nm {
                    let norm2: f64 = (0..nm + 8).map(|i| P[(i, j)] * P[(i, j)]).sum();
                    assert!((norm2 - 1.0).abs() < 1e-9, "{nm} modes, mode {j} not in the dense subspace: {norm2}");
                }
            }
        }
    }

    /// An exactly repeated eigenvalue of multiplicity 4 (two identical decoupled rotors,
    /// each with its two bending planes) is found in full.
    #[test]
    fn lanczos_finds_a_fourfold_eigenvalue() {
        let s = rotor(40, true).assemble().unwrap();
        let n = s.mass.nrows();
        let twice = |a: &Sp| {
            let mut t = Vec::new();
            let cp = a.symbolic().col_ptr();
            let ri = a.symbolic().row_idx();
            for j in 0..n {
                for q in cp[j]..cp[j + 1] {
                    t.push(faer::sparse::Triplet::new(ri[q], j, a.val()[q]));
                    t.push(faer::sparse::Triplet::new(ri[q] + n, j + n, a.val()[q]));
                }
            }
            Sp::try_new_from_triplets(2 * n, 2 * n, &t).unwrap()
        };
        let (m2, k2) = (twice(&s.mass), twice(&s.stiffness));
        let a = lanczos_modes(&m2, &k2, 8).expect("Lanczos converges");
        let b = dense_modes(&s.mass, &s.stiffness, 4).unwrap();
        // the lowest pair of one rotor appears four times, then the next pair four times
        for j in 0..8 {
            let lb = b.eigenvalues[2 * (j / 4) + (j % 4) / 2];
            assert!((a.eigenvalues[j] - lb).abs() <= 1e-10 * lb, "mode {j}: {} vs {lb}", a.eigenvalues[j]);
        }
    }
}
