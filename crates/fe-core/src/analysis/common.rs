//! Shared helpers of the analyses: the sequential parallelism policy, the dense memory
//! budget, argument checks, sparse products and the projection on a modal basis.

use faer::sparse::SparseColMat;
use faer::{Mat, MatRef, Par, c64};

use super::{Damping, RealModes};
use crate::{FeError, LinearSystem};

pub(super) type Sp = SparseColMat<usize, f64>;

/// Parallelism of the dense kernels: sequential, always. The analyses are bit-for-bit
/// reproducible whatever the number of threads (results feed time simulations that must
/// be identical run to run), and the problems are small enough (n <= a few thousand)
/// that parallelism pays at the level of independent operating points (speeds, cases)
/// instead, which callers parallelise themselves.
pub(super) fn par() -> Par {
    Par::Seq
}

/// Working-memory budget of the dense kernels (bytes): 2 GiB. Dense paths (the dense
/// eigen-solvers, full state-space complex modes, dense structural damping, dense FRF
/// solves) estimate their memory from the problem size first and return
/// [`FeError::TooLarge`] above it instead of failing to allocate. With the estimates below
/// the dense undamped solver reaches about 5800 DOFs, full complex modes about 3300;
/// larger models use the sparse subspace iteration, the reduced modal basis and
/// [`complex_modes_damped`](super::complex_modes_damped) / [`receptance_damped`](super::receptance_damped), which build no `n x n` matrix.
pub const DENSE_MEMORY_LIMIT: u64 = 2 << 30;

/// Refuses an analysis whose estimated working memory, `n_mats` dense `n x n` f64
/// matrices plus `extra` bytes, is above [`DENSE_MEMORY_LIMIT`]. Overflow-free (f64).
pub(super) fn check_memory(what: &'static str, n: usize, n_mats: f64, extra: f64) -> Result<(), FeError> {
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

/// Dense `n x n` matrices alive at once in [`dense_modes`](super::real_modes::dense_modes) (M, L, K, the congruence
/// copies, eigenvectors, scratch).
pub(super) const DENSE_MODES_MATS: f64 = 8.0;

pub(super) fn check_square(what: &'static str, a: &Sp, n: usize) -> Result<(), FeError> {
    if a.nrows() != n || a.ncols() != n {
        return Err(FeError::DimensionMismatch { what, expected: n, got: a.nrows().max(a.ncols()) });
    }
    Ok(())
}

pub(super) fn check_dense(what: &'static str, a: Option<&Mat<f64>>, n: usize) -> Result<(), FeError> {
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

/// Dot product of two slices (sequential, in order).
pub(super) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Deterministic pseudo-random vector (xorshift) of entries in [-0.5, 0.5): the start
/// blocks of the Krylov solvers.
pub(super) fn random_vector(len: usize, state: &mut u64) -> Vec<f64> {
    (0..len)
        .map(|_| {
            *state ^= *state << 13;
            *state ^= *state >> 7;
            *state ^= *state << 17;
            (*state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        })
        .collect()
}

/// Matrix 1-norm (max column sum).
pub(super) fn norm1(a: &Sp) -> f64 {
    let cp = a.symbolic().col_ptr();
    (0..a.ncols()).map(|j| a.val()[cp[j]..cp[j + 1]].iter().map(|v| v.abs()).sum::<f64>()).fold(0.0, f64::max)
}

/// Extra (structural) damping of an analysis: none, a dense matrix, or a damping model
/// projected on the modal basis without forming an `n x n` matrix.
#[derive(Clone, Copy)]
pub(super) enum Extra<'a> {
    None,
    Dense(&'a Mat<f64>),
    Model(&'a Damping),
}

/// `Phi^T K Phi` and `Phi^T (C + C_extra) Phi` for the mass-normalised undamped modes
/// `modes` of `(M, K)` (see [`complex_modes_damped`](super::complex_modes_damped) for a damping model).
pub(super) fn project(
    sys: &LinearSystem,
    extra: Extra<'_>,
    modes: &RealModes,
) -> Result<(Mat<f64>, Mat<f64>), FeError> {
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

pub(super) fn real_times_complex(A: MatRef<'_, f64>, B: MatRef<'_, c64>) -> Mat<c64> {
    let re = A * Mat::<f64>::from_fn(B.nrows(), B.ncols(), |i, j| B[(i, j)].re);
    let im = A * Mat::<f64>::from_fn(B.nrows(), B.ncols(), |i, j| B[(i, j)].im);
    Mat::<c64>::from_fn(A.nrows(), B.ncols(), |i, j| c64::new(re[(i, j)], im[(i, j)]))
}

#[cfg(test)]
pub(super) mod test_models {
    use crate::{BeamElement, Coupling5, Disk, FeModel, Material, ShearCoefficient};

    /// A hollow steel shaft of `n_el` elements with a disk at a third of its length, on
    /// two grounded springs if `grounded` (free-free otherwise).
    pub(in crate::analysis) fn rotor(n_el: usize, grounded: bool) -> FeModel {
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
}
