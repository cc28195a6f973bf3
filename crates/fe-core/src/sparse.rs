//! Small sparse-matrix helpers on faer's CSC matrices: linear combinations and
//! matrix-vector products.
//!
//! Both are sequential and deterministic: the same inputs give bit-identical outputs,
//! whatever the thread count.

use faer::sparse::{SparseColMat, Triplet};
use faer::{Accum, ColMut, ColRef, Par};

use crate::FeError;

/// A sparse matrix in compressed-column form with `usize` indices, as assembled by
/// [`crate::FeModel::assemble`].
pub type SparseMat = SparseColMat<usize, f64>;

/// `sum_k c_k A_k` for `terms = [(c_k, A_k)]`, all `A_k` of the same shape.
///
/// The result's pattern is the union of the patterns of the terms with a non-zero
/// coefficient (a term with `c_k == 0.0` is skipped entirely, pattern included; stored
/// zeros of the other terms are kept), with sorted row indices and no duplicates.
/// Entries are summed in the order of `terms`, so the result is reproducible bit for bit.
///
/// # Errors
///
/// [`FeError::InvalidParameter`] for an empty `terms` or a non-finite coefficient,
/// [`FeError::DimensionMismatch`] if the shapes differ.
pub fn add(terms: &[(f64, &SparseMat)]) -> Result<SparseMat, FeError> {
    let Some((_, first)) = terms.first() else {
        return Err(FeError::invalid("sparse::add: terms", 0.0, "at least one matrix is needed"));
    };
    let (nrows, ncols) = (first.nrows(), first.ncols());
    let mut nnz = 0;
    for (c, a) in terms {
        if !c.is_finite() {
            return Err(FeError::invalid("sparse::add: coefficient", *c, "must be finite"));
        }
        if a.nrows() != nrows || a.ncols() != ncols {
            let got = if a.nrows() != nrows { a.nrows() } else { a.ncols() };
            let expected = if a.nrows() != nrows { nrows } else { ncols };
            return Err(FeError::DimensionMismatch { what: "sparse::add: matrix", expected, got });
        }
        nnz += a.compute_nnz();
    }
    let mut trip = Vec::with_capacity(nnz);
    for &(c, a) in terms {
        if c == 0.0 {
            continue;
        }
        for t in a.triplet_iter() {
            trip.push(Triplet::new(t.row, t.col, c * *t.val));
        }
    }
    SparseMat::try_new_from_triplets(nrows, ncols, &trip).map_err(|_| FeError::Numerical("sparse::add: assembly"))
}

/// `y = A x` (sparse `A` of `m x n`, `x` of length `n`), with faer's sparse-dense
/// product. Allocates `y`; see [`mul_vec_to`] for a preallocated output.
///
/// # Panics
///
/// If `x.len() != A.ncols()`.
pub fn mul_vec(a: &SparseMat, x: &[f64]) -> Vec<f64> {
    let mut y = vec![0.0; a.nrows()];
    mul_vec_to(a, x, &mut y);
    y
}

/// `y = A x` into a preallocated `y` (overwritten), without allocating: the kernel of
/// a time step. Each column `j` of `A` adds `A_ij x_j` to `y_i` in storage order.
///
/// # Panics
///
/// If `x.len() != A.ncols()` or `y.len() != A.nrows()`.
pub fn mul_vec_to(a: &SparseMat, x: &[f64], y: &mut [f64]) {
    assert_eq!(x.len(), a.ncols(), "mul_vec: x has {} entries, A has {} columns", x.len(), a.ncols());
    assert_eq!(y.len(), a.nrows(), "mul_vec: y has {} entries, A has {} rows", y.len(), a.nrows());
    let xr = ColRef::from_slice(x);
    let yr = ColMut::from_slice_mut(y);
    faer::sparse::linalg::matmul::sparse_dense_matmul(
        yr.as_mat_mut(),
        Accum::Replace,
        a.as_ref(),
        xr.as_mat(),
        1.0,
        Par::Seq,
    );
}

/// The principal block `A[dofs, dofs]` on the numbering `local` (`local[d]` is the
/// position of DOF `d` in `dofs`, `usize::MAX` outside): the interior block of a
/// Craig-Bampton reduction, a disconnected part of a model. `what` names the block in
/// the error.
pub(crate) fn principal_block(
    a: &SparseMat,
    dofs: &[usize],
    local: &[usize],
    what: &'static str,
) -> Result<SparseMat, FeError> {
    let cp = a.symbolic().col_ptr();
    let ri = a.symbolic().row_idx();
    let mut trip = Vec::new();
    for (lj, &j) in dofs.iter().enumerate() {
        for q in cp[j]..cp[j + 1] {
            let li = local[ri[q]];
            if li != usize::MAX {
                trip.push(Triplet::new(li, lj, a.val()[q]));
            }
        }
    }
    SparseMat::try_new_from_triplets(dofs.len(), dofs.len(), &trip).map_err(|_| FeError::Numerical(what))
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::Mat;

    /// A deterministic `m x n` sparse matrix with about `fill` of its entries set, the
    /// diagonal always present, values in [-1, 1).
    fn random_sparse(m: usize, n: usize, fill: f64, seed: u64) -> SparseMat {
        let mut s = seed;
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut trip = Vec::new();
        for j in 0..n {
            for i in 0..m {
                if i == j || next() < fill {
                    trip.push(Triplet::new(i, j, 2.0 * next() - 1.0));
                }
            }
        }
        SparseMat::try_new_from_triplets(m, n, &trip).unwrap()
    }

    #[test]
    fn add_matches_dense_sum_and_merges_patterns() {
        let a = random_sparse(30, 30, 0.1, 1);
        let b = random_sparse(30, 30, 0.1, 2);
        let c = random_sparse(30, 30, 0.1, 3);
        let (ca, cb, cc) = (1.5, -2.0e3, 0.25);
        let s = add(&[(ca, &a), (cb, &b), (cc, &c)]).unwrap();
        let dense = a.to_dense() * faer::Scale(ca) + b.to_dense() * faer::Scale(cb) + c.to_dense() * faer::Scale(cc);
        let sd = s.to_dense();
        for j in 0..30 {
            for i in 0..30 {
                // each entry is a sum of at most three products: a few roundings of the
                // largest term (|cb| = 2e3)
                assert!((sd[(i, j)] - dense[(i, j)]).abs() <= 4.0 * f64::EPSILON * 2e3, "({i}, {j})");
            }
        }
        // union pattern without duplicates: as many entries as the dense sum's non-zeros
        // (random values never cancel exactly)
        let nz = (0..30).flat_map(|j| (0..30).map(move |i| (i, j))).filter(|&(i, j)| dense[(i, j)] != 0.0).count();
        assert_eq!(s.compute_nnz(), nz);
        // a zero coefficient drops the term's pattern
        let s0 = add(&[(1.0, &a), (0.0, &b)]).unwrap();
        assert_eq!(s0.compute_nnz(), a.compute_nnz());
        assert_eq!(s0.to_dense(), a.to_dense());
    }

    #[test]
    fn add_refuses_bad_terms() {
        let a = random_sparse(4, 4, 0.5, 1);
        let b = random_sparse(4, 5, 0.5, 2);
        assert!(matches!(add(&[]), Err(FeError::InvalidParameter { .. })));
        assert!(matches!(add(&[(1.0, &a), (1.0, &b)]), Err(FeError::DimensionMismatch { expected: 4, got: 5, .. })));
        assert!(matches!(add(&[(f64::NAN, &a)]), Err(FeError::InvalidParameter { .. })));
    }

    #[test]
    fn mul_vec_matches_dense_product_and_the_column_loop() {
        for (m, n) in [(40, 40), (25, 60), (60, 25)] {
            let a = random_sparse(m, n, 0.15, 7);
            let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).sin() * 1e3).collect();
            let y = mul_vec(&a, &x);
            let yd = a.to_dense() * Mat::<f64>::from_fn(n, 1, |i, _| x[i]);
            // dense and sparse sum in different orders: a few roundings of sum |a_ij x_j|
            let scale: f64 = x.iter().map(|v| v.abs()).sum();
            for i in 0..m {
                assert!((y[i] - yd[(i, 0)]).abs() <= 1e-14 * scale, "row {i}: {} vs {}", y[i], yd[(i, 0)]);
            }
            // the column-by-column scatter loop (storage order) gives the same bits
            let mut yl = vec![0.0; m];
            let (cp, ri, v) = (a.col_ptr(), a.row_idx(), a.val());
            for j in 0..n {
                for q in cp[j]..cp[j + 1] {
                    yl[ri[q]] += v[q] * x[j];
                }
            }
            assert_eq!(y, yl);
            // mul_vec_to overwrites whatever was in y
            let mut y2 = vec![f64::NAN; m];
            mul_vec_to(&a, &x, &mut y2);
            assert_eq!(y2, y);
        }
    }
}
