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

use faer::Mat;
use faer::linalg::solvers::Solve;

use super::common::Sp;
use super::real_modes::{RealModes, shifted_cholesky, sparse_diag, symmetric_eigen};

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
    let (sigma, llt) = shifted_cholesky(m, k, t)?;
    let max_dim = MAX_DIM.min(n - b);
    if max_dim < nm {
        return None;
    }
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    // the basis V (M-orthonormal) and M V
    let mut v: Vec<Vec<f64>> = Vec::with_capacity(max_dim + b);
    let mut mv: Vec<Vec<f64>> = Vec::with_capacity(max_dim + b);
    for _ in 0..b {
        let x = random_vector(n, &mut state);
        push_orthonormal(m, &mut v, &mut mv, x, None, &mut state)?;
    }
    // columns of H: A v_j = sum_i H[j][i] v_i, i < j + b + 1
    let mut h: Vec<Vec<f64>> = Vec::with_capacity(max_dim);
    let mut rhs = Mat::<f64>::zeros(n, 1);
    let first_check = (2 * nm + 2 * b).max(nm + 3 * b).min(max_dim);
    let mut next_check = first_check;
    for j in 0..max_dim {
        for i in 0..n {
            rhs[(i, 0)] = mv[j][i];
        }
        llt.solve_in_place(rhs.as_mut());
        let w: Vec<f64> = (0..n).map(|i| rhs[(i, 0)]).collect();
        let coef = push_orthonormal(m, &mut v, &mut mv, w, Some(j), &mut state)?;
        h.push(coef);
        let dim = j + 1;
        if dim == next_check || dim == max_dim {
            next_check = dim + 2 * b;
            if let Some(modes) = ritz(&v, &h, dim, b, nm, sigma) {
                return Some(modes);
            }
        }
    }
    None
}

/// Ritz pairs of the basis after `dim` Lanczos steps: the `nm` lowest modes if all of
/// them are converged.
fn ritz(v: &[Vec<f64>], h: &[Vec<f64>], dim: usize, b: usize, nm: usize, sigma: f64) -> Option<RealModes> {
    let n = v[0].len();
    // T = V^T M A V, symmetric up to round-off: its symmetric part
    let at = |i: usize, j: usize| h[j].get(i).copied().unwrap_or(0.0);
    let T = Mat::<f64>::from_fn(dim, dim, |i, j| 0.5 * (at(i, j) + at(j, i)));
    let (theta, S) = symmetric_eigen(T.as_ref()).ok()?;
    // wanted: the nm largest theta, which must be positive (K - sigma M is positive
    // definite, so every theta is, up to round-off of the high modes)
    let mut eigenvalues = Vec::with_capacity(nm);
    let mut cols = Vec::with_capacity(nm);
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
        cols.push(c);
    }
    let mut shapes = Mat::<f64>::zeros(n, nm);
    for (r, &c) in cols.iter().enumerate() {
        for jc in 0..dim {
            let s = S[(jc, c)];
            if s != 0.0 {
                for (x, vi) in shapes.col_mut(r).iter_mut().zip(&v[jc]) {
                    *x += s * vi;
                }
            }
        }
    }
    // ascending eigenvalues (1/theta is ascending already; keep it explicit for ties)
    let mut order: Vec<usize> = (0..nm).collect();
    order.sort_by(|&a, &c| eigenvalues[a].total_cmp(&eigenvalues[c]));
    let eigenvalues: Vec<f64> = order.iter().map(|&i| eigenvalues[i]).collect();
    let shapes = Mat::<f64>::from_fn(n, nm, |i, c| shapes[(i, order[c])]);
    let frequencies_hz = eigenvalues.iter().map(|&l| l.max(0.0).sqrt() / (2.0 * PI)).collect();
    Some(RealModes { eigenvalues, frequencies_hz, shapes })
}

/// `M`-orthogonalises `w` against the basis twice (classical Gram-Schmidt), appends it
/// normalised, and returns the coefficients (those on the basis, then its norm). A
/// vector left with less than 1e-10 of its `M` norm (an invariant subspace, or a
/// dependent start vector) is replaced by a random one orthogonalised the same way,
/// with a zero coefficient: it does not enter `A V = V H`. `None` if no independent
/// vector is left.
fn push_orthonormal(
    m: &Sp,
    v: &mut Vec<Vec<f64>>,
    mv: &mut Vec<Vec<f64>>,
    mut w: Vec<f64>,
    from: Option<usize>,
    state: &mut u64,
) -> Option<Vec<f64>> {
    let n = w.len();
    let mut coef = vec![0.0; v.len() + 1];
    let mut mw = vec![0.0; n];
    sparse_mv(m, &w, &mut mw);
    let n0 = dot(&w, &mw).max(0.0).sqrt();
    let mut orth = |w: &mut Vec<f64>, coef: &mut [f64]| {
        for _ in 0..2 {
            for (i, (vi, mvi)) in v.iter().zip(mv.iter()).enumerate() {
                let c = dot(mvi, w);
                coef[i] += c;
                for (wk, vk) in w.iter_mut().zip(vi) {
                    *wk -= c * vk;
                }
            }
        }
    };
    orth(&mut w, &mut coef);
    sparse_mv(m, &w, &mut mw);
    let mut beta = dot(&w, &mw).max(0.0).sqrt();
    if !(beta.is_finite() && n0.is_finite()) {
        return None;
    }
    if beta <= 1e-10 * n0 || n0 == 0.0 {
        let mut tries = 0;
        loop {
            w = random_vector(n, state);
            let mut scratch = vec![0.0; v.len() + 1];
            sparse_mv(m, &w, &mut mw);
            let r0 = dot(&w, &mw).max(0.0).sqrt();
            orth(&mut w, &mut scratch);
            sparse_mv(m, &w, &mut mw);
            beta = dot(&w, &mw).max(0.0).sqrt();
            if beta > 1e-8 * r0 {
                break;
            }
            tries += 1;
            if tries > 3 {
                return None;
            }
        }
        if from.is_some() {
            *coef.last_mut().unwrap() = 0.0;
        }
    } else {
        *coef.last_mut().unwrap() = beta;
    }
    w.iter_mut().for_each(|e| *e /= beta);
    mw.iter_mut().for_each(|e| *e /= beta);
    v.push(w);
    mv.push(mw);
    Some(coef)
}

/// `out = A x` for sparse CSC `A`.
fn sparse_mv(a: &Sp, x: &[f64], out: &mut [f64]) {
    out.iter_mut().for_each(|o| *o = 0.0);
    let cp = a.symbolic().col_ptr();
    let ri = a.symbolic().row_idx();
    let val = a.val();
    for (j, &xj) in x.iter().enumerate() {
        if xj != 0.0 {
            for q in cp[j]..cp[j + 1] {
                out[ri[q]] += val[q] * xj;
            }
        }
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Deterministic pseudo-random vector (xorshift) of entries in [-0.5, 0.5).
fn random_vector(len: usize, state: &mut u64) -> Vec<f64> {
    (0..len)
        .map(|_| {
            *state ^= *state << 13;
            *state ^= *state >> 7;
            *state ^= *state << 17;
            (*state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        })
        .collect()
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
