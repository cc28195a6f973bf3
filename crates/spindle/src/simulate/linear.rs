//! Sparse helpers of the preparation: sums of sparse matrices and the harmonic
//! (steady-state) solve of the unbalance response.

use crate::error::{Result, solve};

pub(super) fn add_sparse(
    terms: &[(f64, &faer::sparse::SparseColMat<usize, f64>)],
    n: usize,
) -> Result<faer::sparse::SparseColMat<usize, f64>> {
    let mut trip = Vec::new();
    for (s, a) in terms {
        if *s == 0.0 {
            continue;
        }
        let cp = a.col_ptr();
        let ri = a.row_idx();
        let v = a.val();
        for j in 0..a.ncols() {
            for k in cp[j]..cp[j + 1] {
                trip.push(faer::sparse::Triplet::new(ri[k], j, s * v[k]));
            }
        }
    }
    faer::sparse::SparseColMat::try_new_from_triplets(n, n, &trip).map_err(|e| solve!("sparse assembly: {e:?}"))
}

/// Solves `(K - w^2 M + i w C) (xr + i xi) = pr + i pi` as a real 2n system.
pub(super) fn harmonic_solve(
    k: &faer::sparse::SparseColMat<usize, f64>,
    c: &faer::sparse::SparseColMat<usize, f64>,
    m: &faer::sparse::SparseColMat<usize, f64>,
    w: f64,
    pr: &[f64],
    pi: &[f64],
) -> Result<(Vec<f64>, Vec<f64>)> {
    use faer::sparse::Triplet;
    let n = pr.len();
    let mut trip = Vec::new();
    let mut push = |a: &faer::sparse::SparseColMat<usize, f64>, s: f64, ro: usize, co: usize| {
        let cp = a.col_ptr();
        let ri = a.row_idx();
        let v = a.val();
        for j in 0..a.ncols() {
            for q in cp[j]..cp[j + 1] {
                trip.push(Triplet::new(ri[q] + ro, j + co, s * v[q]));
            }
        }
    };
    // [[K - w^2 M, -w C], [w C, K - w^2 M]]
    push(k, 1.0, 0, 0);
    push(m, -w * w, 0, 0);
    push(k, 1.0, n, n);
    push(m, -w * w, n, n);
    push(c, -w, 0, n);
    push(c, w, n, 0);
    let a = faer::sparse::SparseColMat::<usize, f64>::try_new_from_triplets(2 * n, 2 * n, &trip)
        .map_err(|e| solve!("harmonic system: {e:?}"))?;
    let lu = a.sp_lu().map_err(|e| solve!("harmonic system not factorisable: {e:?}"))?;
    let mut rhs = faer::Mat::<f64>::zeros(2 * n, 1);
    for i in 0..n {
        rhs[(i, 0)] = pr[i];
        rhs[(n + i, 0)] = pi[i];
    }
    use faer::linalg::solvers::SolveCore;
    lu.solve_in_place_with_conj(faer::Conj::No, rhs.as_mut());
    let xr: Vec<f64> = (0..n).map(|i| rhs[(i, 0)]).collect();
    let xi: Vec<f64> = (0..n).map(|i| rhs[(n + i, 0)]).collect();
    if xr.iter().chain(&xi).any(|v| !v.is_finite()) {
        return Err(solve!("the steady-state unbalance response is not finite"));
    }
    Ok((xr, xi))
}
