//! Static solution `K x = f`.

use faer::Mat;
use faer::Side;
use faer::linalg::solvers::Solve;

use super::common::{Sp, check_square, norm1};
use crate::FeError;

/// Solves `K x = f` by sparse Cholesky (`K` symmetric positive definite), or by sparse
/// LU when `K` is not exactly symmetric (cross-coupled supports, bearing tangents): a
/// Cholesky factorisation reads one triangle only and would solve with the wrong matrix.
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
    let mut x = Mat::<f64>::from_fn(n, 1, |i, _| f[i]);
    if matches!(super::real_modes::symmetric_part(k)?, std::borrow::Cow::Borrowed(_)) {
        let llt = k.sp_cholesky(Side::Lower).map_err(|e| match e {
            faer::sparse::linalg::LltError::Numeric(
                faer::linalg::cholesky::llt::factor::LltError::NonPositivePivot { index },
            ) => FeError::Singular { what: "stiffness", index, hint },
            _ => FeError::Numerical("sparse Cholesky of K"),
        })?;
        llt.solve_in_place(x.as_mut());
    } else {
        // a singular K shows as a non-finite or huge solution, caught below
        let lu = k.sp_lu().map_err(|_| FeError::Singular { what: "stiffness", index: 0, hint })?;
        lu.solve_in_place(x.as_mut());
    }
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
