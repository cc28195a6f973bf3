//! Receptance FRFs: sparse direct, dense, or modal superposition with a static residual.

use std::f64::consts::PI;

use faer::linalg::solvers::Solve;
use faer::{Mat, c64};

use super::common::{Extra, check_dense, check_memory, check_square, project};
use super::harmonic::DynamicStiffness;
use super::{Damping, natural_modes, static_solve};
use crate::{FeError, LinearSystem};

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
pub(super) fn frf_basis_size(sys: &LinearSystem, freqs_hz: &[f64]) -> Result<usize, FeError> {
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
/// as in [`complex_modes_damped`](super::complex_modes_damped). Equal to `receptance(sys, Some(&structural_damping(..)),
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

fn receptance_sparse(sys: &LinearSystem, input: usize, output: usize, freqs: &[f64]) -> Result<Vec<c64>, FeError> {
    let n = sys.m.nrows();
    let mut z = DynamicStiffness::new(&sys.m, &sys.c, &sys.k)?;
    let mut rhs = Mat::<c64>::zeros(n, 1);
    let mut out = Vec::with_capacity(freqs.len());
    for &f in freqs {
        rhs.fill(c64::new(0.0, 0.0));
        rhs[(input, 0)] = c64::new(1.0, 0.0);
        z.solve_in_place(2.0 * PI * f, rhs.as_mut()).map_err(|_| FeError::Singular {
            what: "dynamic stiffness",
            index: input,
            hint: "structurally singular K - w^2 M + i w C",
        })?;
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
