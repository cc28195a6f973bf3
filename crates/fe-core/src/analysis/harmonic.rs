//! Steady-state harmonic response `[K - w^2 M + i w C] x = f` by sparse complex LU, and
//! the factorisation it shares with the direct receptance.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::lu::{NumericLu, SymbolicLu, factorize_symbolic_lu};
use faer::sparse::{SparseColMat, SymbolicSparseColMat, Triplet};
use faer::{Mat, MatMut, Par, c64};

use faer::linalg::solvers::Solve;

use super::common::{Extra, Sp, check_square, project};
use super::receptance::frf_basis_size;
use super::{Damping, natural_modes, static_solve};
use crate::FeError;
use crate::LinearSystem;

/// The dynamic stiffness `Z(w) = K - w^2 M + i w C` on the union pattern of `M`, `C`,
/// `K`, with its symbolic LU computed once and the numeric storage and workspace reused
/// for every frequency (no allocation per frequency).
pub(super) struct DynamicStiffness {
    values: [Vec<f64>; 3],
    symbolic: SymbolicLu<usize>,
    numeric: NumericLu<usize, c64>,
    buf: MemBuffer,
    z: SparseColMat<usize, c64>,
}

impl DynamicStiffness {
    /// Pattern union and symbolic LU of `Z` (square `M`, `C`, `K` of one size).
    pub(super) fn new(m: &Sp, c: &Sp, k: &Sp) -> Result<Self, FeError> {
        let (sym, values) = common_pattern(m, c, k)?;
        let symbolic = factorize_symbolic_lu(sym.as_ref(), Default::default())
            .map_err(|_| FeError::Numerical("symbolic sparse LU"))?;
        let p = Par::Seq;
        let req = symbolic
            .factorize_numeric_lu_scratch::<c64>(p, Default::default())
            .or(symbolic.solve_in_place_scratch::<c64>(1, p));
        let nnz = values[2].len();
        Ok(DynamicStiffness {
            values,
            symbolic,
            numeric: NumericLu::new(),
            buf: MemBuffer::new(req),
            z: SparseColMat::<usize, c64>::new(sym, vec![c64::new(0.0, 0.0); nnz]),
        })
    }

    /// Overwrites the single column `rhs` with `Z(w)^{-1} rhs` (`w` in rad/s). `Err(())`
    /// if the numeric LU fails (a structurally singular `Z`); a numerically singular one
    /// gives non-finite entries, which callers check.
    pub(super) fn solve_in_place(&mut self, w: f64, rhs: MatMut<'_, c64>) -> Result<(), ()> {
        let [mv, cv, kv] = &self.values;
        for (z, ((m, c), k)) in self.z.val_mut().iter_mut().zip(mv.iter().zip(cv).zip(kv)) {
            *z = c64::new(k - w * w * m, w * c);
        }
        let p = Par::Seq;
        let lu = self
            .symbolic
            .factorize_numeric_lu(
                &mut self.numeric,
                self.z.as_ref(),
                p,
                MemStack::new(&mut self.buf),
                Default::default(),
            )
            .map_err(|_| ())?;
        lu.solve_in_place_with_conj(faer::Conj::No, rhs, p, MemStack::new(&mut self.buf));
        Ok(())
    }
}

/// Values of `M`, `C`, `K` on one common pattern (fast path: identical patterns).
fn common_pattern(m: &Sp, c: &Sp, k: &Sp) -> Result<(SymbolicSparseColMat<usize>, [Vec<f64>; 3]), FeError> {
    let same = |a: &Sp, b: &Sp| {
        a.symbolic().col_ptr() == b.symbolic().col_ptr() && a.symbolic().row_idx() == b.symbolic().row_idx()
    };
    if same(m, k) && same(c, k) && k.symbolic().col_nnz().is_none() {
        return Ok((
            k.symbolic().to_owned().map_err(|_| FeError::Numerical("sparse pattern"))?,
            [m.val().to_vec(), c.val().to_vec(), k.val().to_vec()],
        ));
    }
    // general case: union of the three patterns
    let n = m.nrows();
    let mut trip: Vec<Triplet<usize, usize, f64>> = Vec::new();
    for a in [m, c, k] {
        for t in a.triplet_iter() {
            trip.push(Triplet::new(t.row, t.col, 0.0));
        }
    }
    for i in 0..n {
        trip.push(Triplet::new(i, i, 0.0));
    }
    let union = Sp::try_new_from_triplets(n, n, &trip).map_err(|_| FeError::Numerical("sparse pattern"))?;
    let sym = union.symbolic().to_owned().map_err(|_| FeError::Numerical("sparse pattern"))?;
    let cp = sym.col_ptr().to_vec();
    let ri = sym.row_idx().to_vec();
    let scatter = |a: &Sp| {
        let mut v = vec![0.0; ri.len()];
        for t in a.triplet_iter() {
            let col = &ri[cp[t.col]..cp[t.col + 1]];
            let p = cp[t.col] + col.binary_search(&t.row).expect("union contains every entry");
            v[p] += *t.val;
        }
        v
    };
    Ok((sym.clone(), [scatter(m), scatter(c), scatter(k)]))
}

/// The dynamic stiffness `Z(w) = K - w^2 M + i w C` factorised at one frequency (sparse
/// complex LU), for the steady-state responses to many loads at that frequency (as
/// [`harmonic_response`], one back-substitution each). `Send + Sync`: one factorisation
/// serves every thread.
pub struct HarmonicSolver {
    lu: faer::sparse::linalg::solvers::Lu<usize, c64>,
    n: usize,
}

impl HarmonicSolver {
    /// Factorises `Z(w)` (`w` in rad/s; matrices as in [`harmonic_response`]).
    ///
    /// # Errors
    ///
    /// As [`harmonic_response`]: inconsistent sizes, a non-finite `w`, a singular `Z(w)`.
    pub fn new(m: &Sp, c: &Sp, k: &Sp, w: f64) -> Result<HarmonicSolver, FeError> {
        let n = k.nrows();
        if n == 0 {
            return Err(FeError::Empty);
        }
        check_square("HarmonicSolver: K", k, n)?;
        check_square("HarmonicSolver: M", m, n)?;
        check_square("HarmonicSolver: C", c, n)?;
        if !w.is_finite() {
            return Err(FeError::invalid("HarmonicSolver: w", w, "must be finite"));
        }
        let (sym, [mv, cv, kv]) = common_pattern(m, c, k)?;
        let vals: Vec<c64> = mv.iter().zip(&cv).zip(&kv).map(|((m, c), k)| c64::new(k - w * w * m, w * c)).collect();
        let z = SparseColMat::<usize, c64>::new(sym, vals);
        let lu = z.sp_lu().map_err(|_| FeError::Singular {
            what: "dynamic stiffness",
            index: 0,
            hint: "K - w^2 M + i w C is singular at this frequency (undamped resonance, or rigid body at w = 0)",
        })?;
        Ok(HarmonicSolver { lu, n })
    }

    /// The complex amplitude `x` of the steady-state response to the load `f` (one entry
    /// per DOF, N and N m).
    ///
    /// # Errors
    ///
    /// [`FeError::DimensionMismatch`] for a load of the wrong length,
    /// [`FeError::InvalidParameter`] for a non-finite one, [`FeError::Singular`] if the
    /// response is not finite (a numerically singular `Z(w)`).
    pub fn solve(&self, f: &[c64]) -> Result<Vec<c64>, FeError> {
        let n = self.n;
        if f.len() != n {
            return Err(FeError::DimensionMismatch { what: "HarmonicSolver::solve: f", expected: n, got: f.len() });
        }
        if let Some(v) = f.iter().find(|v| !(v.re.is_finite() && v.im.is_finite())) {
            let bad = if v.re.is_finite() { v.im } else { v.re };
            return Err(FeError::invalid("HarmonicSolver::solve: f", bad, "load must be finite"));
        }
        let mut x = Mat::<c64>::from_fn(n, 1, |i, _| f[i]);
        self.lu.solve_in_place(x.as_mut());
        let x: Vec<c64> = (0..n).map(|i| x[(i, 0)]).collect();
        if let Some(i) = x.iter().position(|v| !(v.re.is_finite() && v.im.is_finite())) {
            return Err(FeError::Singular {
                what: "dynamic stiffness",
                index: i,
                hint: "K - w^2 M + i w C is singular at this frequency (undamped resonance, or rigid body at w = 0)",
            });
        }
        Ok(x)
    }
}

/// Steady-state response to a harmonic load: solves
/// `[K - w^2 M + i w C] x = f` for the complex amplitude `x` (m, rad) of
/// `M q'' + C q' + K q = Re(f e^{i w t})`, `q = Re(x e^{i w t})`.
///
/// * `w` is the excitation frequency (rad/s, any sign; `w = 0` is the static solve).
/// * `C` is the whole velocity matrix: at spin speed `Omega` it includes the gyroscopic
///   term, `C = C_s + Omega G` (as in [`crate::LinearSystem::c`]), so the solve is
///   `[K - w^2 M + i w (C_s + Omega G)] x = f`.
/// * `f` is the complex load amplitude (N, N m), one entry per DOF: a force
///   `F cos(w t + phi)` is `F e^{i phi}`.
///
/// `M`, `C`, `K` may have different sparsity patterns (their union is factorised). The
/// solve is a sparse complex LU (sequential, deterministic), exact to round-off.
///
/// # Errors
///
/// [`FeError::DimensionMismatch`] for inconsistent sizes, [`FeError::InvalidParameter`]
/// for a non-finite `w` or load, [`FeError::Singular`] if `Z(w)` is singular (an
/// undamped resonance at `w`, a rigid-body motion at `w = 0`).
pub fn harmonic_response(m: &Sp, c: &Sp, k: &Sp, w: f64, f: &[c64]) -> Result<Vec<c64>, FeError> {
    let n = k.nrows();
    if n == 0 {
        return Err(FeError::Empty);
    }
    check_square("harmonic_response: K", k, n)?;
    check_square("harmonic_response: M", m, n)?;
    check_square("harmonic_response: C", c, n)?;
    if f.len() != n {
        return Err(FeError::DimensionMismatch { what: "harmonic_response: f", expected: n, got: f.len() });
    }
    if !w.is_finite() {
        return Err(FeError::invalid("harmonic_response: w", w, "must be finite"));
    }
    if let Some(v) = f.iter().find(|v| !(v.re.is_finite() && v.im.is_finite())) {
        let bad = if v.re.is_finite() { v.im } else { v.re };
        return Err(FeError::invalid("harmonic_response: f", bad, "load must be finite"));
    }
    let singular = |index| FeError::Singular {
        what: "dynamic stiffness",
        index,
        hint: "K - w^2 M + i w C is singular at this frequency (undamped resonance, or rigid body at w = 0)",
    };
    let mut z = DynamicStiffness::new(m, c, k)?;
    let mut x = Mat::<c64>::from_fn(n, 1, |i, _| f[i]);
    z.solve_in_place(w, x.as_mut()).map_err(|_| singular(0))?;
    let x: Vec<c64> = (0..n).map(|i| x[(i, 0)]).collect();
    if let Some(i) = x.iter().position(|v| !(v.re.is_finite() && v.im.is_finite())) {
        return Err(singular(i));
    }
    Ok(x)
}

/// Steady-state response to the harmonic load `f` (as [`harmonic_response`]) of
/// `M q'' + (C + C_s) q' + K q = Re(f e^{i w t})`, with the structural damping `C_s`
/// given as a [`Damping`] model: [`Damping::None`] and [`Damping::Rayleigh`] are the
/// exact sparse solve (`C_s = alpha M + beta K` is sparse); modal damping, which has no
/// sparse matrix, is modal superposition with the damping projected exactly on the
/// modes: on every undamped mode (exact) up to [`FULL_MODAL_BASIS_MAX`] DOFs, beyond on
/// those up to 5 times `w` (the basis of [`receptance_damped`](super::receptance_damped))
/// plus the static residual `K^{-1} f - Phi Lambda^{-1} Phi^T f` of the truncated modes.
pub fn harmonic_response_damped(sys: &LinearSystem, damping: &Damping, w: f64, f: &[c64]) -> Result<Vec<c64>, FeError> {
    match damping {
        Damping::None => harmonic_response(&sys.m, &sys.c, &sys.k, w, f),
        Damping::Rayleigh { alpha, beta } => {
            for (what, v) in [("damping.alpha", *alpha), ("damping.beta", *beta)] {
                if !v.is_finite() || v < 0.0 {
                    return Err(FeError::invalid(what, v, "must be finite and >= 0"));
                }
            }
            let c = crate::sparse::add(&[(1.0, &sys.c), (*alpha, &sys.m), (*beta, &sys.k)])?;
            harmonic_response(&sys.m, &c, &sys.k, w, f)
        }
        _ => harmonic_modal(sys, damping, w, f),
    }
}

/// Largest model (DOFs) whose modally damped harmonic response is solved on the full
/// modal basis: one dense eigen-solution and one dense complex LU per call, about 0.3 s
/// at 540 DOFs; beyond, the truncated basis with the static residual (which errs by
/// ~1e-3 on the reference spindle at 400 Hz and 24 000 rpm, mostly the gyroscopic
/// coupling to the truncated modes).
pub const FULL_MODAL_BASIS_MAX: usize = 1500;

/// The modal-superposition path of [`harmonic_response_damped`].
fn harmonic_modal(sys: &LinearSystem, damping: &Damping, w: f64, f: &[c64]) -> Result<Vec<c64>, FeError> {
    let n = sys.n_dof();
    if f.len() != n {
        return Err(FeError::DimensionMismatch { what: "harmonic_response: f", expected: n, got: f.len() });
    }
    if !w.is_finite() || f.iter().any(|v| !(v.re.is_finite() && v.im.is_finite())) {
        return Err(FeError::invalid("harmonic_response: w or f", w, "must be finite"));
    }
    let nb =
        if n <= FULL_MODAL_BASIS_MAX { n } else { frf_basis_size(sys, &[w.abs() / (2.0 * std::f64::consts::PI)])? };
    let modes = natural_modes(&sys.m, &sys.k, nb)?;
    let Phi = &modes.shapes;
    let nb = Phi.ncols();
    let (Kr, Cr) = project(sys, Extra::Model(damping), &modes)?;
    let Z = Mat::<c64>::from_fn(nb, nb, |i, j| {
        let m = if i == j { 1.0 } else { 0.0 };
        c64::new(Kr[(i, j)] - w * w * m, w * Cr[(i, j)])
    });
    let mut q = Mat::<c64>::from_fn(nb, 1, |r, _| (0..n).map(|i| f[i] * Phi[(i, r)]).sum());
    Z.partial_piv_lu().solve_in_place(q.as_mut());
    let mut x: Vec<c64> = (0..n).map(|i| (0..nb).map(|r| q[(r, 0)] * Phi[(i, r)]).sum()).collect();
    // static residual of the truncated modes, if K is regular (no rigid-body mode)
    if nb < n && modes.eigenvalues.iter().all(|&l| l > 0.0) {
        let re: Vec<f64> = f.iter().map(|v| v.re).collect();
        let im: Vec<f64> = f.iter().map(|v| v.im).collect();
        if let (Ok(xr), Ok(xi)) = (static_solve(&sys.k, &re), static_solve(&sys.k, &im)) {
            let modal: Vec<c64> =
                (0..nb).map(|r| (0..n).map(|i| f[i] * Phi[(i, r)]).sum::<c64>() / modes.eigenvalues[r]).collect();
            for i in 0..n {
                let m: c64 = (0..nb).map(|r| modal[r] * Phi[(i, r)]).sum();
                x[i] += c64::new(xr[i], xi[i]) - m;
            }
        }
    }
    if let Some(i) = x.iter().position(|v| !(v.re.is_finite() && v.im.is_finite())) {
        return Err(FeError::Singular {
            what: "dynamic stiffness",
            index: i,
            hint: "the modal dynamic stiffness is singular at this frequency (undamped resonance)",
        });
    }
    Ok(x)
}

#[cfg(test)]
mod tests {
    /// The factorised solver gives the responses of [`super::harmonic_response`] to
    /// round-off (a different LU ordering: 1e-12 of the largest entry).
    #[test]
    fn harmonic_solver_equals_harmonic_response() {
        use crate::analysis::common::test_models::rotor;
        let s = rotor(30, true).assemble().unwrap();
        let n = s.mass.nrows();
        let c = &s.stiffness * faer::Scale(1e-5);
        let w = 2.0 * std::f64::consts::PI * 300.0;
        let solver = super::HarmonicSolver::new(&s.mass, &c, &s.stiffness, w).unwrap();
        for dof in [1, 7, n - 2] {
            let mut f = vec![faer::c64::new(0.0, 0.0); n];
            f[dof] = faer::c64::new(0.3, -1.2);
            let a = solver.solve(&f).unwrap();
            let b = super::harmonic_response(&s.mass, &c, &s.stiffness, w, &f).unwrap();
            let big = b.iter().map(|v| v.norm()).fold(0.0, f64::max);
            for (x, y) in a.iter().zip(&b) {
                assert!((x - y).norm() <= 1e-12 * big, "{x} vs {y}");
            }
        }
        assert!(solver.solve(&vec![faer::c64::new(0.0, 0.0); n - 1]).is_err());
        let mut f = vec![faer::c64::new(0.0, 0.0); n];
        f[0] = faer::c64::new(f64::NAN, 0.0);
        assert!(solver.solve(&f).is_err());
    }

    use super::*;
    use crate::analysis::common::test_models::rotor;
    use crate::analysis::static_solve;
    use crate::sparse;
    use faer::linalg::solvers::{DenseSolveCore, Solve};

    /// Dense `Z(w) = K - w^2 M + i w C`.
    fn dense_z(m: &Sp, c: &Sp, k: &Sp, w: f64) -> Mat<c64> {
        let (md, cd, kd) = (m.to_dense(), c.to_dense(), k.to_dense());
        Mat::<c64>::from_fn(m.nrows(), m.nrows(), |i, j| c64::new(kd[(i, j)] - w * w * md[(i, j)], w * cd[(i, j)]))
    }

    fn norm1(a: &Mat<c64>) -> f64 {
        (0..a.ncols()).map(|j| (0..a.nrows()).map(|i| a[(i, j)].norm()).sum::<f64>()).fold(0.0, f64::max)
    }

    #[test]
    fn harmonic_response_matches_dense_solve_with_gyroscopics_and_damping() {
        let model = rotor(12, true);
        let s = model.assemble().unwrap();
        let omega = 2000.0;
        let lin = s.at_speed(omega, false);
        // Rayleigh damping on a pattern different from M's and K's: C = 5 M + 1e-6 K + Omega G
        let c = sparse::add(&[(1.0, &lin.c), (5.0, &lin.m), (1e-6, &lin.k)]).unwrap();
        let n = lin.n_dof();
        let f: Vec<c64> = (0..n).map(|i| c64::new((i as f64).sin(), (0.3 * i as f64).cos())).collect();
        for w in [0.0, 300.0, 2.0 * omega, 1.3e4] {
            let x = harmonic_response(&lin.m, &c, &lin.k, w, &f).unwrap();
            let z = dense_z(&lin.m, &c, &lin.k, w);
            let lu = z.partial_piv_lu();
            let mut xd = Mat::<c64>::from_fn(n, 1, |i, _| f[i]);
            lu.solve_in_place(xd.as_mut());
            // both solves are backward stable, so they agree to ~eps cond_1(Z) relative
            // (forward error bound); 100 eps covers the growth factors of the two LUs
            let cond = norm1(&z) * norm1(&lu.inverse());
            let xn: f64 = (0..n).map(|i| xd[(i, 0)].norm()).fold(0.0, f64::max);
            let err = (0..n).map(|i| (x[i] - xd[(i, 0)]).norm()).fold(0.0, f64::max) / xn;
            eprintln!("w = {w}: rel diff to dense {err:.1e}, bound {:.1e}", 100.0 * f64::EPSILON * cond);
            assert!(err <= 100.0 * f64::EPSILON * cond, "w = {w}: rel err {err:e}, cond {cond:e}");
            // and the sparse solution's own residual is at round-off (backward error)
            let zx = &z * Mat::<c64>::from_fn(n, 1, |i, _| x[i]);
            let r = (0..n).map(|i| (zx[(i, 0)] - f[i]).norm()).fold(0.0, f64::max);
            let fmax = f.iter().map(|v| v.norm()).fold(0.0, f64::max);
            eprintln!("w = {w}: backward error {:.1e}", r / (norm1(&z) * xn + fmax));
            // backward stability of LU with partial pivoting: ~n eps ||Z|| ||x|| (growth
            // factors of these banded matrices are small)
            assert!(r <= n as f64 * f64::EPSILON * (norm1(&z) * xn + fmax), "w = {w}: residual {r:e}");
        }
        // w = 0 is the static solve (real part from the real part of the load)
        let x0 = harmonic_response(&lin.m, &c, &lin.k, 0.0, &f).unwrap();
        let xs = static_solve(&lin.k, &f.iter().map(|v| v.re).collect::<Vec<_>>()).unwrap();
        let scale = xs.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let d0 = (0..n).map(|i| (x0[i].re - xs[i]).abs()).fold(0.0, f64::max);
        let z0 = dense_z(&lin.m, &c, &lin.k, 0.0);
        let cond0 = norm1(&z0) * norm1(&z0.partial_piv_lu().inverse());
        eprintln!("w = 0: LU vs Cholesky {:.1e} relative, bound {:.1e}", d0 / scale, 100.0 * f64::EPSILON * cond0);
        // LU and Cholesky of the same SPD matrix, both backward stable: eps cond(K) apart
        assert!(d0 <= 100.0 * f64::EPSILON * cond0 * scale);
    }

    #[test]
    fn damped_harmonic_response_matches_the_dense_solve_with_the_damping_matrix() {
        use crate::analysis::{Damping, structural_damping};
        let model = rotor(12, true);
        let lin = model.assemble().unwrap().at_speed(1500.0, false);
        let n = lin.n_dof();
        let f: Vec<c64> = (0..n).map(|i| c64::new((0.7 * i as f64).cos(), (0.2 * i as f64).sin())).collect();
        for damping in [Damping::Modal { ratio: 0.02 }, Damping::Rayleigh { alpha: 15.0, beta: 3e-6 }, Damping::None] {
            let cs = structural_damping(&lin.m, &lin.k, &damping).unwrap();
            for w in [0.0, 900.0, 4000.0] {
                let x = harmonic_response_damped(&lin, &damping, w, &f).unwrap();
                // the dense solve of [K - w^2 M + i w (C + C_s)] x = f, C_s the dense
                // damping matrix (modal: over all n modes)
                let mut z = dense_z(&lin.m, &lin.c, &lin.k, w);
                for i in 0..n {
                    for j in 0..n {
                        z[(i, j)] += c64::new(0.0, w * cs[(i, j)]);
                    }
                }
                let lu = z.partial_piv_lu();
                let mut xd = Mat::<c64>::from_fn(n, 1, |i, _| f[i]);
                lu.solve_in_place(xd.as_mut());
                let cond = norm1(&z) * norm1(&lu.inverse());
                let xn: f64 = (0..n).map(|i| xd[(i, 0)].norm()).fold(0.0, f64::max);
                let err = (0..n).map(|i| (x[i] - xd[(i, 0)]).norm()).fold(0.0, f64::max) / xn;
                // the full modal basis (65 DOFs) or the sparse solve: exact methods, apart by
                // eps cond(Z) and the eigen-solver's round-off (~1e-13 relative)
                assert!(err <= 1e-10 + 100.0 * f64::EPSILON * cond, "{damping:?}, w = {w}: {err:e}, cond {cond:e}");
            }
        }
    }

    #[test]
    fn harmonic_response_of_a_single_dof_oscillator_and_its_errors() {
        use faer::sparse::Triplet;
        let one = |v: f64| Sp::try_new_from_triplets(1, 1, &[Triplet::new(0, 0, v)]).unwrap();
        let (m, c, k) = (one(2.0), one(40.0), one(8e5));
        for w in [0.0, 100.0, 632.0, 5e3] {
            let x = harmonic_response(&m, &c, &k, w, &[c64::new(3.0, -1.0)]).unwrap()[0];
            let exact = c64::new(3.0, -1.0) / c64::new(8e5 - 2.0 * w * w, 40.0 * w);
            // one complex division each way: a few roundings
            assert!((x - exact).norm() <= 4.0 * f64::EPSILON * exact.norm(), "w = {w}: {x} vs {exact}");
        }
        // undamped resonance: w^2 = k/m exactly (8e5 / 2 = 632.45...^2)
        let c0 = one(0.0);
        let wn = (8e5f64 / 2.0).sqrt();
        let r = harmonic_response(&m, &c0, &k, wn, &[c64::new(1.0, 0.0)]);
        // k - wn^2 m is either exactly 0 (singular) or a round-off residue giving a huge
        // but finite response; both mean "at resonance"
        if let Ok(x) = r {
            assert!(x[0].norm() > 1e9 / 8e5, "{x:?}");
        } else {
            assert!(matches!(r, Err(FeError::Singular { .. })));
        }
        assert!(matches!(
            harmonic_response(&m, &c, &k, 1.0, &[c64::new(1.0, 0.0); 2]),
            Err(FeError::DimensionMismatch { .. })
        ));
        assert!(matches!(
            harmonic_response(&m, &c, &k, f64::NAN, &[c64::new(1.0, 0.0)]),
            Err(FeError::InvalidParameter { .. })
        ));
        assert!(matches!(
            harmonic_response(&m, &c, &k, 1.0, &[c64::new(f64::INFINITY, 0.0)]),
            Err(FeError::InvalidParameter { .. })
        ));
    }
}
