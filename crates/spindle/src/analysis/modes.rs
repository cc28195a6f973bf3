//! Complex modes at one speed on a converged modal basis.

use faer::c64;
use fe_core::LinearSystem;
use fe_core::analysis::{
    ComplexModes, Damping, WHIRL_THRESHOLD, Whirl, complex_modes_damped, complex_modes_krylov, forward_fraction,
};

use crate::error::Result;
use crate::system::{SpindleSystem, reduced_basis_size};

/// Convergence criterion of the `modal` analysis ([`converged_complex_modes`]): the
/// largest relative change of the wanted eigenvalues when the modal basis is doubled.
/// The reduced-basis error falls with each doubling; measured on the reference spindle
/// at 10 000 rpm (10 modes, 540 DOFs) the changes are 1.2e-6, 8.5e-7, 3.5e-8 from 40 to
/// 80, 160 and 320 modes and the error of the 320-mode basis against the full
/// eigenproblem is 5e-9: the larger basis' eigenvalues are returned once the change is
/// below this, within 1e-8 of the full problem's.
pub const MODAL_TOLERANCE: f64 = 5e-8;

/// Convergence criterion of the Campbell diagrams and critical speeds: 1e-5 relative
/// (0.1 rpm at 10 000 rpm), reached with a basis of 80 modes on the reference spindle
/// (each speed of a diagram is a static solve and an eigen-solution).
pub const CAMPBELL_TOLERANCE: f64 = 1e-5;

/// The lowest `n_modes` complex modes of `M x'' + (C + C_s) x' + K x = 0` (`C_s` the
/// structural `damping`).
///
/// First in the full space by shift-invert Arnoldi
/// ([`fe_core::analysis::complex_modes_krylov`]: exact, the eigenvalues within about
/// 1e-11 of the full state-space problem's, whatever `tolerance`); where that does not
/// apply (a singular `K`: a free rigid-body motion; a model too large for the dense
/// structural damping matrix), on a basis of undamped modes of [`reduced_basis_size`]
/// that is doubled until the eigenvalues change by less than `tolerance` (relative; see
/// [`MODAL_TOLERANCE`]) or the basis holds every mode (then the solution is the full
/// eigenproblem's).
/// Returns the modes and the basis size used (the number of DOFs for the full space).
pub fn converged_complex_modes(
    lin: &LinearSystem,
    damping: &Damping,
    n_modes: usize,
    whirl_pairs: &[(usize, usize)],
    tolerance: f64,
) -> Result<(ComplexModes, usize)> {
    converged_complex_modes_warm(lin, damping, n_modes, whirl_pairs, tolerance, &mut None)
}

/// [`converged_complex_modes`] with the Krylov start block `warm` taken from (and
/// updated to) a nearby problem's solution (speed sweeps).
pub fn converged_complex_modes_warm(
    lin: &LinearSystem,
    damping: &Damping,
    n_modes: usize,
    whirl_pairs: &[(usize, usize)],
    tolerance: f64,
    warm: &mut Option<faer::Mat<f64>>,
) -> Result<(ComplexModes, usize)> {
    let n = lin.n_dof();
    if n_modes > 0
        && let Some(cm) = complex_modes_krylov(lin, damping, n_modes, whirl_pairs, warm)?
    {
        return Ok((cm, n));
    }
    let mut nb = reduced_basis_size(n_modes, n);
    let mut cm = complex_modes_damped(lin, damping, n_modes, whirl_pairs, nb)?;
    while nb < n {
        let nb2 = (2 * nb).min(n);
        let cm2 = complex_modes_damped(lin, damping, n_modes, whirl_pairs, nb2)?;
        let change = if cm2.eigenvalues.len() == cm.eigenvalues.len() {
            // a floor of 1 rad/s keeps near-zero roots from dividing by round-off
            (cm.eigenvalues.iter().zip(&cm2.eigenvalues))
                .map(|(a, b)| (a - b).norm() / b.norm().max(1.0))
                .fold(0.0, f64::max)
        } else {
            f64::INFINITY
        };
        cm = cm2;
        nb = nb2;
        if change <= tolerance {
            break;
        }
    }
    Ok((cm, nb))
}

/// Complex modes of the linearised system at spin speed `omega` (rad/s, signed), the
/// Jones bearings at their tangent at that speed (static preloaded state solved first).
/// `damped`: with the model's structural damping and the couplings' viscous damping;
/// otherwise undamped, only the gyroscopic `omega G` in the velocity matrix (the modes
/// of critical-speed analysis). The basis is converged to `tolerance`
/// ([`converged_complex_modes`]); degenerate pairs are split into their forward and
/// backward circular combinations.
pub fn modes_at(
    sys: &mut SpindleSystem,
    omega: f64,
    n_modes: usize,
    damped: bool,
    tolerance: f64,
) -> Result<ComplexModes> {
    sys.linearise(omega)?;
    let mats = sys.fe.assemble()?;
    let mut lin = mats.at_speed(omega, sys.model.spec.centrifugal_softening);
    let damping = if damped {
        sys.damping_model()
    } else {
        lin.c = fe_core::sparse::add(&[(omega, &mats.gyroscopic)])?;
        Damping::None
    };
    let pairs = sys.whirl_pairs();
    let mut cm = converged_complex_modes(&lin, &damping, n_modes, &pairs, tolerance)?.0;
    circular_pairs(&mut cm, &pairs);
    Ok(cm)
}

/// Relative eigenvalue distance below which two modes are one degenerate pair (the
/// eigenvalues are converged to 1e-10).
const PAIR_TOLERANCE: f64 = 1e-6;

/// Replaces the shapes of every degenerate pair of modes (equal eigenvalues: a rotor at
/// rest, or a mode without gyroscopic coupling such as a symmetric rotor's cylindrical
/// mode) by the two combinations that whirl most forward and most backward. The
/// solver's basis of such a pair is arbitrary (two planar modes, or any mix); the
/// circular combinations are the ones a speed above zero would single out, so they
/// whirl-label and track consistently.
pub(crate) fn circular_pairs(cm: &mut ComplexModes, pairs: &[(usize, usize)]) {
    let nm = cm.eigenvalues.len();
    let mut j = 0;
    while j + 1 < nm && !pairs.is_empty() {
        let (a, b) = (cm.eigenvalues[j], cm.eigenvalues[j + 1]);
        if (a - b).norm() > PAIR_TOLERANCE * a.norm() {
            j += 1;
            continue;
        }
        let n = cm.shapes.nrows();
        let u: Vec<c64> = (0..n).map(|i| cm.shapes[(i, j)]).collect();
        let v: Vec<c64> = (0..n).map(|i| cm.shapes[(i, j + 1)]).collect();
        if let Some((x1, x2)) = circular_combinations(&u, &v, pairs) {
            for (k, x) in [(j, x1), (j + 1, x2)] {
                let ff = forward_fraction(&x, pairs);
                for (i, xi) in x.iter().enumerate() {
                    cm.shapes[(i, k)] = *xi;
                }
                cm.forward_fraction[k] = ff;
                cm.whirl[k] = if ff >= WHIRL_THRESHOLD {
                    Whirl::Forward
                } else if ff <= 1.0 - WHIRL_THRESHOLD {
                    Whirl::Backward
                } else {
                    Whirl::Mixed
                };
            }
        }
        j += 2;
    }
}

/// The combinations `x = a u + b v` with the largest and the smallest forward share of
/// the radial orbits: the eigenvectors of the 2x2 pencil `(F, F + B)` of the forward and
/// backward energies (`F_rs = sum_k conj(p_k(r)) p_k(s)`, `p_k = u_y + i u_z` at each
/// rotating node, `q_k = u_y - i u_z` for `B`), scaled to a largest component of 1.
/// `None` when the pair does not move radially (an axial pair) or is degenerate itself.
fn circular_combinations(u: &[c64], v: &[c64], pairs: &[(usize, usize)]) -> Option<(Vec<c64>, Vec<c64>)> {
    let i1 = c64::new(0.0, 1.0);
    let (mut f, mut t) = ([[c64::new(0.0, 0.0); 2]; 2], [[c64::new(0.0, 0.0); 2]; 2]);
    for &(y, z) in pairs {
        let p = [u[y] + i1 * u[z], v[y] + i1 * v[z]];
        let q = [u[y] - i1 * u[z], v[y] - i1 * v[z]];
        for r in 0..2 {
            for s in 0..2 {
                f[r][s] += p[r].conj() * p[s];
                t[r][s] += p[r].conj() * p[s] + q[r].conj() * q[s];
            }
        }
    }
    // A = T^{-1} F (2x2), its eigenvalues (the forward shares) and eigenvectors
    let det = t[0][0] * t[1][1] - t[0][1] * t[1][0];
    if det.norm() <= 1e-12 * (t[0][0].norm() * t[1][1].norm()) || !det.norm().is_finite() {
        return None;
    }
    let inv = [[t[1][1] / det, -t[0][1] / det], [-t[1][0] / det, t[0][0] / det]];
    let a: [[c64; 2]; 2] = std::array::from_fn(|r| std::array::from_fn(|s| inv[r][0] * f[0][s] + inv[r][1] * f[1][s]));
    let (tr, dt) = (a[0][0] + a[1][1], a[0][0] * a[1][1] - a[0][1] * a[1][0]);
    let disc = (tr * tr - dt * 4.0).sqrt();
    let mut out = Vec::with_capacity(2);
    for mu in [(tr + disc) * 0.5, (tr - disc) * 0.5] {
        // (A - mu I) c = 0: c = (a01, mu - a00), or (mu - a11, a10) if that one is zero
        let c = if a[0][1].norm() + (mu - a[0][0]).norm() > (mu - a[1][1]).norm() + a[1][0].norm() {
            [a[0][1], mu - a[0][0]]
        } else {
            [mu - a[1][1], a[1][0]]
        };
        let x: Vec<c64> = u.iter().zip(v).map(|(p, q)| c[0] * p + c[1] * q).collect();
        let big = x.iter().copied().max_by(|p, q| p.norm().total_cmp(&q.norm()))?;
        if !(big.norm() > 0.0 && big.norm().is_finite()) {
            return None;
        }
        out.push(x.iter().map(|p| p / big).collect::<Vec<c64>>());
    }
    let x2 = out.pop()?;
    Some((out.pop()?, x2))
}

/// The whirl label of a mode of kind `kind`: relative to the spin ([`whirl_relative`]);
/// an axial mode, whose radial orbits are round-off, has no whirl sense ("mixed",
/// "none" at 0 rpm): its label must not depend on the round-off of a solver.
pub fn whirl_label(w: Whirl, kind: crate::system::ModeKind, spin_sign: f64, rpm: f64) -> &'static str {
    match kind {
        crate::system::ModeKind::Axial => whirl_relative(Whirl::Mixed, spin_sign, rpm),
        _ => whirl_relative(w, spin_sign, rpm),
    }
}

/// The whirl of a mode relative to the spin: fe-core classifies it about +x; with
/// `spin_sign = -1` the shaft turns about -x, so a whirl from +y towards +z runs
/// against it. At 0 rpm there is no spin and no whirl sense: `"none"`.
pub fn whirl_relative(w: Whirl, spin_sign: f64, rpm: f64) -> &'static str {
    match (w, rpm == 0.0, spin_sign < 0.0) {
        (_, true, _) => "none",
        (Whirl::Forward, _, false) | (Whirl::Backward, _, true) => "forward",
        (Whirl::Backward, _, false) | (Whirl::Forward, _, true) => "backward",
        _ => "mixed",
    }
}
