//! Damped complex modes at a speed, with whirl classification.

use std::f64::consts::PI;

use faer::linalg::triangular_solve::solve_upper_triangular_in_place;
use faer::{Mat, MatRef, c64};

use super::common::{Extra, check_dense, check_memory, check_square, par, project, real_times_complex};
use super::krylov::{Damp, quadratic_modes};
use super::real_modes::{SUBSPACE_MIN_DOF, congruence, mass_cholesky, subspace_modes, symmetric_part};
use super::{Damping, natural_modes, structural_damping};
use crate::{FeError, LinearSystem};

/// Whirl direction of a mode of a rotating system.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Whirl {
    /// Orbits turn in the spin sense (+y towards +z).
    Forward,
    /// Orbits turn against the spin.
    Backward,
    /// Neither dominates (nearly straight-line orbits or nodes disagreeing), or no
    /// rotating node moves radially.
    Mixed,
}

/// How the complex eigenproblem is solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModalBasis {
    /// Full first-order state space of size `2n` (dense non-symmetric eigen-solver).
    Full,
    /// Project `M`, `C`, `K` on the lowest `n_basis` undamped modes of `(M, K)` at the same
    /// speed first (Ritz reduction), then solve the `2 n_basis` state space. The retained
    /// modes' gyroscopic and damping coupling is exact; only coupling to higher modes is
    /// lost, so the lowest modes converge quickly with `n_basis` (keep `n_basis` at least
    /// 2 to 3 times the number of modes wanted). Measured: 40 of 150 modes of a two-disk
    /// rotor at 4000 rpm with 2 % modal damping give the 8 lowest eigenvalues to 5e-8
    /// relative; on a 700-DOF rotor one speed costs well under a second (sparse subspace
    /// iteration for the basis) against about 15 s for [`ModalBasis::Full`].
    Reduced(usize),
}

/// Damped complex modes at one operating point, positive-frequency roots only, sorted by
/// frequency.
#[derive(Debug, Clone)]
pub struct ComplexModes {
    /// Eigenvalues `lambda = sigma + i omega_d` (1/s), `omega_d > 0`.
    pub eigenvalues: Vec<c64>,
    /// Damped natural frequencies `omega_d / (2 pi)` (Hz).
    pub frequencies_hz: Vec<f64>,
    /// Damping ratios `-sigma / |lambda|` (-); negative means unstable.
    pub damping_ratios: Vec<f64>,
    /// Whirl direction per mode.
    pub whirl: Vec<Whirl>,
    /// Share of the forward circular component in the radial orbit energy of the rotating
    /// nodes (1 = pure forward, 0 = pure backward, NaN-free: 0.5 when nothing moves).
    pub forward_fraction: Vec<f64>,
    /// Mode shapes (physical DOFs), one column per mode, scaled so that the largest
    /// component is 1 (real).
    pub shapes: Mat<c64>,
}

/// Forward share above which a mode is [`Whirl::Forward`] (below `1 - WHIRL_THRESHOLD`:
/// backward). 0.75 corresponds to an elliptic orbit with minor/major axis ratio 0.27.
pub const WHIRL_THRESHOLD: f64 = 0.75;

/// Forward fraction of a complex shape at `(uy, uz)` pairs: with `uy = Re(a e^{i w t})`,
/// `uz = Re(b e^{i w t})` and `w > 0`, `uy + i uz = (a + i b)/2 e^{i w t} + conj(a - i b)/2
/// e^{-i w t}`, so `|a + i b|` is the forward and `|a - i b|` the backward radius. Summed
/// squared radii over the nodes weigh each node by its orbit energy.
pub fn forward_fraction(shape: &[c64], whirl_pairs: &[(usize, usize)]) -> f64 {
    let i = c64::new(0.0, 1.0);
    let (mut f, mut b) = (0.0, 0.0);
    for &(y, z) in whirl_pairs {
        let (a, bz) = (shape[y], shape[z]);
        f += (a + i * bz).norm_sqr();
        b += (a - i * bz).norm_sqr();
    }
    if f + b > 0.0 { f / (f + b) } else { 0.5 }
}

fn classify(ff: f64, has_pairs: bool) -> Whirl {
    if !has_pairs {
        Whirl::Mixed
    } else if ff >= WHIRL_THRESHOLD {
        Whirl::Forward
    } else if ff <= 1.0 - WHIRL_THRESHOLD {
        Whirl::Backward
    } else {
        Whirl::Mixed
    }
}

/// Eigen-solution of `y'' + C y' + K y = 0` (identity mass) in state space: returns the
/// positive-frequency eigenvalues and the displacement parts of their eigenvectors.
fn state_space_modes(K: MatRef<'_, f64>, C: MatRef<'_, f64>) -> Result<(Vec<c64>, Mat<c64>), FeError> {
    let n = K.nrows();
    // A (2n x 2n real), its complex eigenvectors and the solver's scratch
    check_memory("state-space complex eigen-solution", n, 24.0, 0.0)?;
    // scaled state u = (s y, y'): A = [0, s I; -K/s, -C]. With s ~ sqrt(|K|) the blocks have
    // the size of a frequency and the eigenvalue error is ~eps w_max instead of
    // ~eps w_max^2 for the unscaled form (which costs 1e-7 relative on the lowest modes
    // of a fine beam mesh).
    let kmax = (0..n).map(|i| K[(i, i)].abs()).fold(0.0, f64::max);
    let sc = if kmax > 0.0 { kmax.sqrt() } else { 1.0 };
    let mut A = Mat::<f64>::zeros(2 * n, 2 * n);
    for i in 0..n {
        A[(i, n + i)] = sc;
        for j in 0..n {
            A[(n + i, j)] = -K[(i, j)] / sc;
            A[(n + i, n + j)] = -C[(i, j)];
        }
    }
    let eig = A.eigen().map_err(|_| FeError::Numerical("state-space eigen-solver"))?;
    let s = eig.S().column_vector();
    let lmax = (0..2 * n).map(|i| s[i].norm()).fold(0.0, f64::max);
    // roots whose imaginary part is below 1e-6 of the largest modulus are non-oscillatory
    // (rigid-body or overdamped): the round-off of a double zero root is ~sqrt(eps) |lambda|_max
    let tol = 1e-6 * lmax;
    let keep: Vec<usize> = (0..2 * n).filter(|&i| s[i].im > tol).collect();
    let vals: Vec<c64> = keep.iter().map(|&i| s[i]).collect();
    let U = eig.U();
    let vecs = Mat::<c64>::from_fn(n, keep.len(), |r, c| U[(r, keep[c])]);
    Ok((vals, vecs))
}

fn finish_modes(
    vals: Vec<c64>,
    X: Mat<c64>,
    n_modes: usize,
    whirl_pairs: &[(usize, usize)],
) -> Result<ComplexModes, FeError> {
    let n = X.nrows();
    let mut order: Vec<usize> = (0..vals.len()).collect();
    order.sort_by(|&a, &b| vals[a].im.total_cmp(&vals[b].im));
    order.truncate(n_modes);
    for &(y, z) in whirl_pairs {
        if y >= n || z >= n {
            return Err(FeError::DofOutOfRange { what: "whirl_pairs", index: y.max(z), n_dof: n });
        }
    }
    let mut shapes = Mat::<c64>::zeros(n, order.len());
    let mut out = ComplexModes {
        eigenvalues: Vec::with_capacity(order.len()),
        frequencies_hz: Vec::with_capacity(order.len()),
        damping_ratios: Vec::with_capacity(order.len()),
        whirl: Vec::with_capacity(order.len()),
        forward_fraction: Vec::with_capacity(order.len()),
        shapes: Mat::zeros(0, 0),
    };
    let mut col = vec![c64::new(0.0, 0.0); n];
    for (c, &k) in order.iter().enumerate() {
        let l = vals[k];
        for r in 0..n {
            col[r] = X[(r, k)];
        }
        let (imax, _) =
            col.iter().enumerate().max_by(|a, b| a.1.norm().total_cmp(&b.1.norm())).unwrap_or((0, &c64::new(1.0, 0.0)));
        let scale = if col[imax].norm() > 0.0 { c64::new(1.0, 0.0) / col[imax] } else { c64::new(1.0, 0.0) };
        for r in 0..n {
            col[r] *= scale;
            shapes[(r, c)] = col[r];
        }
        let ff = forward_fraction(&col, whirl_pairs);
        out.eigenvalues.push(l);
        out.frequencies_hz.push(l.im / (2.0 * PI));
        out.damping_ratios.push(if l.norm() > 0.0 { -l.re / l.norm() } else { 0.0 });
        out.whirl.push(classify(ff, !whirl_pairs.is_empty()));
        out.forward_fraction.push(ff);
    }
    out.shapes = shapes;
    Ok(out)
}

/// Complex modes of `M x'' + (C + C_extra) x' + K x = 0` (e.g. at one speed, with `C`
/// including `Omega G`), the lowest `n_modes` positive-frequency roots sorted by damped
/// frequency; `whirl_pairs` are the `(uy, uz)` global indices of the rotating nodes
/// ([`crate::FeModel::whirl_pairs`]) used for the forward/backward classification.
pub fn complex_modes(
    sys: &LinearSystem,
    extra_c: Option<&Mat<f64>>,
    n_modes: usize,
    whirl_pairs: &[(usize, usize)],
    basis: ModalBasis,
) -> Result<ComplexModes, FeError> {
    complex_modes_warm(sys, extra_c, n_modes, whirl_pairs, basis, &mut None)
}

/// [`complex_modes`] with a warm start of the reduced basis' subspace iteration from (and
/// updated to) `warm`, for sequences of nearby problems (Campbell diagrams).
pub(super) fn complex_modes_warm(
    sys: &LinearSystem,
    extra_c: Option<&Mat<f64>>,
    n_modes: usize,
    whirl_pairs: &[(usize, usize)],
    basis: ModalBasis,
    warm: &mut Option<Mat<f64>>,
) -> Result<ComplexModes, FeError> {
    let extra = match extra_c {
        Some(e) => Extra::Dense(e),
        None => Extra::None,
    };
    complex_modes_extra(sys, extra, n_modes, whirl_pairs, basis, warm)
}
/// Damped complex modes of `M x'' + (C + C_s) x' + K x = 0` on a reduced basis of the
/// lowest `n_basis` undamped modes of `(M, K)`, with the structural damping `C_s` given as
/// a [`Damping`] model instead of a dense matrix: on the basis, the modal damping of
/// [`structural_damping`](super::structural_damping) is exactly `diag(2 zeta_r omega_r)` (its `Phi` contains the
/// basis, and `Phi_b^T M Phi = [I 0]`), and Rayleigh damping is
/// `alpha I + beta Phi_b^T K Phi_b`. So this equals
/// `complex_modes(sys, Some(&structural_damping(..)), .., ModalBasis::Reduced(n_basis))` up
/// to round-off, with memory `O(n n_basis)` instead of `O(n^2)`: the path for models too
/// large for dense matrices (see [`DENSE_MEMORY_LIMIT`](super::DENSE_MEMORY_LIMIT)).
pub fn complex_modes_damped(
    sys: &LinearSystem,
    damping: &Damping,
    n_modes: usize,
    whirl_pairs: &[(usize, usize)],
    n_basis: usize,
) -> Result<ComplexModes, FeError> {
    complex_modes_extra(sys, Extra::Model(damping), n_modes, whirl_pairs, ModalBasis::Reduced(n_basis), &mut None)
}

/// Damped complex modes of `M x'' + (C + C_s) x' + K x = 0` (`C_s` the structural
/// `damping`, `K` possibly non-symmetric) in the full space, without modal truncation: the
/// lowest `n_modes` positive-frequency roots by shift-invert block Arnoldi on the
/// first-order form with one sparse LU factorisation of `K` (see `krylov.rs`), each Ritz
/// pair converged to a backward error of 1e-12 in the quadratic problem itself (relative
/// to `||M||`, `||C||`, `||K||`): the eigenvalues are those of the full state-space
/// problem ([`ModalBasis::Full`] with the dense [`structural_damping`]) to about 1e-11
/// relative. The structural damping is the dense matrix of [`structural_damping`] (a
/// model damping needs every undamped mode; none is built for [`Damping::None`]).
///
/// `warm` is a start block for the Krylov space (from and updated to the previous call
/// on a nearby problem: a speed sweep); `None` starts from a pseudo-random block.
///
/// Returns `Ok(None)` where the method does not apply: a singular (or numerically
/// singular, condition number above 1e13) `K`, as with a free rigid-body motion, a
/// dense damping matrix beyond [`DENSE_MEMORY_LIMIT`](super::DENSE_MEMORY_LIMIT), or no
/// convergence within the largest Krylov space; the caller then uses a modal basis
/// ([`complex_modes_damped`]) or the dense solution.
pub fn complex_modes_krylov(
    sys: &LinearSystem,
    damping: &Damping,
    n_modes: usize,
    whirl_pairs: &[(usize, usize)],
    warm: &mut Option<Mat<f64>>,
) -> Result<Option<ComplexModes>, FeError> {
    let n = sys.m.nrows();
    if n == 0 {
        return Err(FeError::Empty);
    }
    check_square("complex_modes: C", &sys.c, n)?;
    check_square("complex_modes: K", &sys.k, n)?;
    if n_modes == 0 {
        return Err(FeError::invalid("complex_modes: n_modes", 0.0, "must be >= 1"));
    }
    let cs = match damping {
        Damping::None => None,
        d => match structural_damping(&sys.m, &sys.k, d) {
            Ok(c) => Some(c),
            Err(FeError::TooLarge { .. }) => return Ok(None),
            Err(e) => return Err(e),
        },
    };
    let damp = Damp { sparse: &sys.c, dense: cs.as_ref() };
    match quadratic_modes(&sys.m, &damp, &sys.k, n_modes, warm.as_ref()) {
        Some((vals, X, start)) => {
            *warm = Some(start);
            Ok(Some(finish_modes(vals, X, n_modes, whirl_pairs)?))
        }
        None => Ok(None),
    }
}

fn complex_modes_extra(
    sys: &LinearSystem,
    extra: Extra<'_>,
    n_modes: usize,
    whirl_pairs: &[(usize, usize)],
    basis: ModalBasis,
    warm: &mut Option<Mat<f64>>,
) -> Result<ComplexModes, FeError> {
    let n = sys.m.nrows();
    if n == 0 {
        return Err(FeError::Empty);
    }
    check_square("complex_modes: C", &sys.c, n)?;
    check_square("complex_modes: K", &sys.k, n)?;
    let extra_c = match extra {
        Extra::Dense(e) => Some(e),
        _ => None,
    };
    check_dense("complex_modes: extra_c", extra_c, n)?;
    match basis {
        ModalBasis::Full => {
            if let Extra::Model(d) = extra
                && *d != Damping::None
            {
                return Err(FeError::invalid(
                    "complex_modes: basis",
                    f64::NAN,
                    "a damping model needs a reduced basis (give a dense matrix for the full one)",
                ));
            }
            // L, K, C, the congruences, and the state-space solve (2n x 2n)
            check_memory("full state-space complex modes", n, 5.0 + 24.0, 0.0)?;
            let L = mass_cholesky(&sys.m)?;
            let mut Cd = sys.c.to_dense();
            if let Some(e) = extra_c {
                Cd += e;
            }
            let Kt = congruence(L.as_ref(), sys.k.to_dense().as_ref());
            let Ct = congruence(L.as_ref(), Cd.as_ref());
            let (vals, Y) = state_space_modes(Kt.as_ref(), Ct.as_ref())?;
            // x = L^{-T} y, real and imaginary parts separately
            let mut re = Mat::<f64>::from_fn(n, Y.ncols(), |i, j| Y[(i, j)].re);
            let mut im = Mat::<f64>::from_fn(n, Y.ncols(), |i, j| Y[(i, j)].im);
            solve_upper_triangular_in_place(L.transpose(), re.as_mut(), par());
            solve_upper_triangular_in_place(L.transpose(), im.as_mut(), par());
            let X = Mat::<c64>::from_fn(n, Y.ncols(), |i, j| c64::new(re[(i, j)], im[(i, j)]));
            finish_modes(vals, X, n_modes, whirl_pairs)
        }
        ModalBasis::Reduced(nb) => {
            if nb == 0 {
                return Err(FeError::invalid("basis.n_basis", 0.0, "must be >= 1"));
            }
            // the basis is that of the symmetric part of K, as in `natural_modes`
            let sub = if n >= SUBSPACE_MIN_DOF && 4 * nb <= n {
                subspace_modes(&sys.m, symmetric_part(&sys.k)?.as_ref(), nb, warm.as_ref())
            } else {
                None
            };
            let modes = match sub {
                Some((modes, block)) => {
                    *warm = Some(block);
                    modes
                }
                None => natural_modes(&sys.m, &sys.k, nb)?,
            };
            let Phi = &modes.shapes;
            let (Kr, Cr) = project(sys, extra, &modes)?;
            let (vals, Q) = state_space_modes(Kr.as_ref(), Cr.as_ref())?;
            let X = real_times_complex(Phi.as_ref(), Q.as_ref());
            finish_modes(vals, X, n_modes, whirl_pairs)
        }
    }
}
