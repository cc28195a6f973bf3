//! Shared helpers of the integration tests: the reference cases of
//! `newmark::testing`, a dense solver, and a runner that records every step.
#![allow(dead_code)]

use newmark::{NewmarkParams, Nonlinearity, Selection, State};

use faer::sparse::SparseColMat;
// each test binary uses its own subset
#[allow(unused_imports)]
pub use newmark::testing::{DenseSystem as Linear, matvec, orders, sparse};

/// `1 x 1` sparse matrix.
pub fn scalar(v: f64) -> SparseColMat<usize, f64> {
    sparse(&[vec![v]])
}

/// Dense Gaussian elimination with partial pivoting (row-major copy), for references.
pub fn solve_dense(a: &[Vec<f64>], b: &[f64]) -> Vec<f64> {
    let n = b.len();
    let mut m: Vec<Vec<f64>> = a.to_vec();
    let mut x = b.to_vec();
    for k in 0..n {
        let p = (k..n).max_by(|&i, &j| m[i][k].abs().partial_cmp(&m[j][k].abs()).unwrap()).unwrap();
        m.swap(k, p);
        x.swap(k, p);
        for i in k + 1..n {
            let l = m[i][k] / m[k][k];
            for j in k..n {
                m[i][j] -= l * m[k][j];
            }
            x[i] -= l * x[k];
        }
    }
    for k in (0..n).rev() {
        let mut s = x[k];
        for j in k + 1..n {
            s -= m[k][j] * x[j];
        }
        x[k] = s / m[k][k];
    }
    x
}

/// [`newmark::testing::integrate`], which must succeed.
pub fn integrate<N: Nonlinearity, F: FnMut(f64, &mut [f64])>(
    sys: &Linear,
    sel: Selection,
    nl: &mut N,
    dt: f64,
    n_steps: usize,
    params: NewmarkParams,
    x0: &[f64],
    v0: &[f64],
    force: F,
) -> Vec<State> {
    newmark::testing::integrate(sys, sel, nl, dt, n_steps, params, x0, v0, force).unwrap()
}
