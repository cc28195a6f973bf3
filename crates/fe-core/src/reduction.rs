//! Craig-Bampton component mode synthesis: reduction of a large linear structure to its
//! boundary DOFs plus a few fixed-interface normal modes, for fast time integration with
//! nonlinear elements (bearings) acting on the boundary.
//!
//! # Method
//!
//! The DOFs are split into retained boundary DOFs `b` (bearing DOFs, load-input DOFs,
//! output DOFs) and the interior `i`. The transformation
//!
//! ```text
//! x = T q,   q = [u_b; eta],   T = [ I      0     ]   (rows of the boundary DOFs)
//!                                  [ Psi    Phi_i ]   (rows of the interior DOFs)
//! ```
//!
//! has the static constraint modes `Psi = -K_ii^{-1} K_ib` (the interior's static response
//! to a unit displacement of each boundary DOF, the others held at zero) and the lowest
//! `m` fixed-interface normal modes `K_ii Phi_i = M_ii Phi_i Lambda`, mass-normalised
//! (`Phi_i^T M_ii Phi_i = I`). The reduced matrices are the Galerkin projections
//! `A_r = T^T A T` of each full matrix; with `T` built from `(M, K)` only, the projection
//! of a speed-dependent matrix (gyroscopic `G`, centrifugal `M_C`, bearing tangent) at
//! any speed is exactly `T^T (Omega G) T = Omega T^T G T`, so each matrix is projected
//! once ([`CraigBampton::project`]) and combined per run.
//!
//! # Conventions
//!
//! * The reduced coordinates are ordered `[u_b (in the order of the given boundary
//!   list); eta_1..eta_m]`. The first `n_b` reduced coordinates **are** the physical
//!   boundary displacements (m, rad), because `T` is the identity on the boundary rows:
//!   a bearing acting on boundary DOFs acts on the same numbers in the reduced model
//!   ([`CraigBampton::boundary_coordinate`]), and a load on boundary DOFs enters the
//!   reduced model unchanged. The modal coordinates `eta` (m sqrt(kg)) have no physical
//!   location.
//! * Exact properties: any static response to loads on the boundary DOFs is reproduced
//!   exactly (the constraint modes span it); the reduced eigenvalues are Rayleigh-Ritz
//!   upper bounds of the full ones, decreasing monotonically as modes are added (nested
//!   subspaces); the error is governed by the first omitted fixed-interface frequency.
//! * Units: SI throughout; frequencies named `_hz` in Hz, eigenvalues in rad^2/s^2.
#![allow(non_snake_case)]

use std::f64::consts::PI;

use faer::linalg::matmul::matmul;
use faer::linalg::solvers::Solve;
use faer::linalg::triangular_solve::solve_upper_triangular_in_place;
use faer::sparse::SparseColMat;
use faer::{Accum, Mat, MatRef, Par, Side};

use crate::FeError;
use crate::analysis::real_modes::{congruence, symmetric_part};
use crate::analysis::{RealModes, natural_modes, sparse_times_dense, symmetric_eigen};

type Sp = SparseColMat<usize, f64>;

/// A Craig-Bampton reduced model of `(M, K)` (see the [module documentation](self)).
#[derive(Debug, Clone)]
pub struct CraigBampton {
    /// Retained boundary DOFs (global indices), in the order of the reduced coordinates.
    boundary: Vec<usize>,
    /// `position[dof] = Some(k)` if `dof` is boundary DOF `k`.
    position: Vec<Option<usize>>,
    /// The transformation `T` (`n x r`, `r = n_b + m`): column `k < n_b` is the static
    /// constraint mode of boundary DOF `k`, column `n_b + j` the fixed-interface mode `j`.
    pub transformation: Mat<f64>,
    /// Reduced mass `T^T M T` (`r x r`, symmetric).
    pub mass: Mat<f64>,
    /// Reduced stiffness `T^T K T` (`r x r`). For a symmetric `K` it is symmetric and
    /// block diagonal up to round-off: `[K_bb + K_bi Psi, 0; 0, Lambda]`.
    pub stiffness: Mat<f64>,
    /// Eigenvalues `omega^2` (rad^2/s^2) of the retained fixed-interface modes, ascending.
    pub interior_eigenvalues: Vec<f64>,
}

/// Interiors of at most this many DOFs are solved whole by [`CraigBampton::with_cutoff`]
/// (every mode of each disconnected part by the dense solver, those below the cutoff
/// kept) instead of in Lanczos batches: 600. The dense solution of such an interior costs
/// about as much as a first Lanczos batch of 32 modes, and a cutoff high enough to need
/// more than a quarter of the modes (the rule's 31.8 kHz on the reference spindle: 159 of
/// 502) ends in the dense solve anyway, after the batch. Measured on the reference
/// spindle (interior parts of 328, 129 and fewer DOFs): the reduction's eigen-solutions
/// took 38 ms in batches, 13 ms whole.
pub const WHOLE_INTERIOR_DOFS: usize = 600;

impl CraigBampton {
    /// Builds the reduction of the `n x n` sparse `M` (symmetric positive definite) and
    /// `K` (symmetric; a non-symmetric `K` builds `T` from its symmetric part and is
    /// projected whole) on the `boundary` DOFs with `n_modes` fixed-interface modes
    /// (`n_modes = 0` is Guyan's static condensation).
    ///
    /// The constraint modes come from one sparse Cholesky factorisation of `K_ii`; the
    /// fixed-interface modes from [`natural_modes`] of `(M_ii, K_ii)` (dense symmetric
    /// QR for small interiors, sparse shift-invert subspace iteration for a few modes of
    /// a large one).
    ///
    /// # Errors
    ///
    /// [`FeError::DofOutOfRange`] or [`FeError::InvalidParameter`] for a boundary DOF out
    /// of range or repeated, or `n_modes` above the number of interior DOFs;
    /// [`FeError::Singular`] if `K_ii` is not positive definite (the boundary does not
    /// restrain every rigid-body motion of the interior: retain more DOFs).
    pub fn new(m: &Sp, k: &Sp, boundary: &[usize], n_modes: usize) -> Result<CraigBampton, FeError> {
        Self::build(m, k, boundary, ModeCount::Fixed(n_modes))
    }

    /// Builds the reduction with every fixed-interface mode whose frequency is below
    /// `cutoff_hz` (Hz), at most `max_modes` of them; otherwise as [`CraigBampton::new`].
    /// The interior modes are computed in growing batches (at least doubling, or to the
    /// count extrapolated from the last batch) until one lies at or above the cutoff; an
    /// interior of at most [`WHOLE_INTERIOR_DOFS`] is solved whole at once (the dense
    /// eigen-solver returns every mode at the cost of a few).
    ///
    /// # Errors
    ///
    /// As [`CraigBampton::new`]; [`FeError::InvalidParameter`] for a cutoff that is not
    /// finite and positive.
    pub fn with_cutoff(
        m: &Sp,
        k: &Sp,
        boundary: &[usize],
        cutoff_hz: f64,
        max_modes: usize,
    ) -> Result<CraigBampton, FeError> {
        if !(cutoff_hz.is_finite() && cutoff_hz > 0.0) {
            return Err(FeError::invalid("CraigBampton: cutoff_hz", cutoff_hz, "must be finite and > 0"));
        }
        Self::build(m, k, boundary, ModeCount::Below { cutoff_hz, max: max_modes })
    }

    fn build(m: &Sp, k: &Sp, boundary: &[usize], count: ModeCount) -> Result<CraigBampton, FeError> {
        let n = m.nrows();
        check_square("CraigBampton: M", m, n)?;
        check_square("CraigBampton: K", k, n)?;
        let position = boundary_positions(boundary, n)?;
        let interior: Vec<usize> = (0..n).filter(|&d| position[d].is_none()).collect();
        let ni = interior.len();
        if let ModeCount::Fixed(n_modes) = count
            && n_modes > ni
        {
            return Err(FeError::invalid("CraigBampton: n_modes", n_modes as f64, "must not exceed the interior DOFs"));
        }
        // interior index of each global DOF
        let mut local = vec![usize::MAX; n];
        for (l, &d) in interior.iter().enumerate() {
            local[d] = l;
        }
        let ks = symmetric_part(k)?;
        let ks = ks.as_ref();
        let nb = boundary.len();
        let mut psi = Mat::<f64>::zeros(0, nb);
        let mut modes: Option<RealModes> = None;
        if ni > 0 {
            let kii = interior_block(ks, &interior, &local)?;
            psi = constraint_modes(ks, &kii, boundary, &local, ni)?;
            let mii = || interior_block(m, &interior, &local);
            modes = match count {
                ModeCount::Fixed(0) => None,
                ModeCount::Fixed(n_modes) => Some(natural_modes(&mii()?, &kii, n_modes)?),
                ModeCount::Below { cutoff_hz, max } => {
                    let mii = mii()?;
                    let limit = max.min(ni);
                    let mut batch = if ni <= WHOLE_INTERIOR_DOFS { limit } else { limit.min(32) };
                    loop {
                        // natural_modes solves dense (all modes) unless n_modes <= n / 4
                        if 4 * batch > ni {
                            batch = limit;
                        }
                        let rm = natural_modes(&mii, &kii, batch)?;
                        let below = rm.frequencies_hz.iter().take_while(|&&f| f < cutoff_hz).count();
                        if below < batch || batch == limit {
                            break Some(truncate_modes(rm, below));
                        }
                        // the next batch: the count below the cutoff extrapolated
                        // linearly in frequency from this batch's highest mode (beams'
                        // axial, torsional and shear-dominated modes are evenly spaced
                        // in frequency; bending modes, denser at low frequency, make it
                        // an over-estimate), so that a count far above the batch goes
                        // to its final solve at once instead of doubling through it
                        let f_top = rm.frequencies_hz[batch - 1].max(f64::MIN_POSITIVE);
                        let estimate = (batch as f64 * cutoff_hz / f_top * 1.1).ceil();
                        let estimate = if estimate.is_finite() { estimate.min(limit as f64) as usize } else { limit };
                        batch = estimate.max(2 * batch).min(limit);
                    }
                }
            };
        }
        let n_modes = modes.as_ref().map_or(0, |md| md.eigenvalues.len());
        let r = nb + n_modes;
        let mut T = Mat::<f64>::zeros(n, r);
        for (j, &b) in boundary.iter().enumerate() {
            T[(b, j)] = 1.0;
            for (l, &d) in interior.iter().enumerate() {
                T[(d, j)] = psi[(l, j)];
            }
        }
        let mut interior_eigenvalues = Vec::new();
        if let Some(md) = modes {
            for j in 0..n_modes {
                for (l, &d) in interior.iter().enumerate() {
                    T[(d, nb + j)] = md.shapes[(l, j)];
                }
            }
            interior_eigenvalues = md.eigenvalues;
        }
        let mut cb = CraigBampton {
            boundary: boundary.to_vec(),
            position,
            transformation: T,
            mass: Mat::zeros(0, 0),
            stiffness: Mat::zeros(0, 0),
            interior_eigenvalues,
        };
        cb.mass = cb.project(m)?;
        cb.stiffness = cb.project(k)?;
        Ok(cb)
    }

    /// Adds the residual (inertia-relief) vectors of the boundary: the interior's static
    /// response `K_ii^{-1} (M_ib + M_ii Psi)` to the inertia of each constraint mode,
    /// `M`-orthogonalised against the interior columns already in `T` (twice, classical
    /// Gram-Schmidt, as one block) and against the vectors added before it (twice), and
    /// `M_ii`-normalised; a column left with less than 1e-8 of its norm
    /// is dropped. They carry the first-order dynamic correction of every omitted
    /// fixed-interface mode (the mode-acceleration term `Phi Lambda^{-2} Phi^T` of the
    /// interior's response to boundary acceleration), so that a smaller modal basis
    /// reaches a given accuracy at frequencies well below the omitted modes. The boundary
    /// coordinates keep their meaning (the vectors are zero on the boundary rows);
    /// [`CraigBampton::reduce_state`] stays an `M`-orthogonal projection. Returns the
    /// number of vectors added; `M` and `K` are the matrices the reduction was built
    /// with, and the reduced mass and stiffness are projected again.
    pub fn add_residual_vectors(&mut self, m: &Sp, k: &Sp) -> Result<usize, FeError> {
        let n = self.n_full();
        check_square("CraigBampton::add_residual_vectors: M", m, n)?;
        check_square("CraigBampton::add_residual_vectors: K", k, n)?;
        let nb = self.n_boundary();
        let interior: Vec<usize> = (0..n).filter(|&d| self.position[d].is_none()).collect();
        let ni = interior.len();
        if ni == 0 || nb == 0 {
            return Ok(0);
        }
        let mut local = vec![usize::MAX; n];
        for (l, &d) in interior.iter().enumerate() {
            local[d] = l;
        }
        let ks = symmetric_part(k)?;
        let kii = interior_block(ks.as_ref(), &interior, &local)?;
        let llt = kii.sp_cholesky(Side::Lower).map_err(|_| FeError::Singular {
            what: "interior stiffness K_ii",
            index: 0,
            hint: "the boundary DOFs do not restrain every rigid-body motion of the interior: retain more DOFs",
        })?;
        // right-hand sides: interior rows of M T_b
        let mtb = sparse_times_dense(m, self.transformation.subcols(0, nb));
        let mut rhs = Mat::<f64>::from_fn(ni, nb, |l, j| mtb[(interior[l], j)]);
        llt.solve_in_place(rhs.as_mut());
        // the candidates on every DOF (zero on the boundary rows), their M-norms
        let mut v = Mat::<f64>::zeros(n, nb);
        for (l, &d) in interior.iter().enumerate() {
            for j in 0..nb {
                v[(d, j)] = rhs[(l, j)];
            }
        }
        let col_dot =
            |a: MatRef<'_, f64>, b: MatRef<'_, f64>| (0..a.nrows()).map(|i| a[(i, 0)] * b[(i, 0)]).sum::<f64>();
        let mv = sparse_times_dense(m, v.as_ref());
        let norm0: Vec<f64> = (0..nb).map(|j| col_dot(v.subcols(j, 1), mv.subcols(j, 1)).sqrt()).collect();
        // M-orthogonal to the interior columns already in T (zero on the boundary rows
        // too): twice, as one block (classical Gram-Schmidt)
        let r0 = self.n_reduced();
        let u = self.transformation.subcols(nb, r0 - nb);
        let mu = sparse_times_dense(m, u);
        let mut c = Mat::<f64>::zeros(r0 - nb, nb);
        for _ in 0..2 {
            matmul(c.as_mut(), Accum::Replace, mu.transpose(), v.as_ref(), 1.0, Par::Seq);
            matmul(v.as_mut(), Accum::Add, u, c.as_ref(), -1.0, Par::Seq);
        }
        // then each against the vectors kept before it, twice, and M-normalised
        let (mut kept, mut mkept) = (Mat::<f64>::zeros(n, nb), Mat::<f64>::zeros(n, nb));
        let mut added = 0;
        let mut ck = Mat::<f64>::zeros(nb, 1);
        for j in 0..nb {
            if !(norm0[j] > 0.0 && norm0[j].is_finite()) {
                continue;
            }
            let mut vj = v.subcols(j, 1).to_owned();
            if added > 0 {
                for _ in 0..2 {
                    let cj = ck.subrows_mut(0, added);
                    matmul(cj, Accum::Replace, mkept.subcols(0, added).transpose(), vj.as_ref(), 1.0, Par::Seq);
                    matmul(vj.as_mut(), Accum::Add, kept.subcols(0, added), ck.subrows(0, added), -1.0, Par::Seq);
                }
            }
            let mvj = sparse_times_dense(m, vj.as_ref());
            let norm = col_dot(vj.as_ref(), mvj.as_ref()).sqrt();
            if norm.is_nan() || norm <= 1e-8 * norm0[j] {
                continue;
            }
            for i in 0..n {
                kept[(i, added)] = vj[(i, 0)] / norm;
                mkept[(i, added)] = mvj[(i, 0)] / norm;
            }
            added += 1;
        }
        let mut t = Mat::<f64>::zeros(n, r0 + added);
        for j in 0..r0 {
            for i in 0..n {
                t[(i, j)] = self.transformation[(i, j)];
            }
        }
        for q in 0..added {
            for i in 0..n {
                t[(i, r0 + q)] = kept[(i, q)];
            }
        }
        self.transformation = t;
        // the projections of the columns already there are kept: only the new rows and
        // columns are computed
        self.mass = self.extend_projection(&self.mass, m, r0)?;
        self.stiffness = self.extend_projection(&self.stiffness, k, r0)?;
        Ok(added)
    }

    /// [`CraigBampton::project`] of `a` when the first `r0` columns of `T` were
    /// projected before into `p0` (`r0 x r0`): the new rows and columns only, for an
    /// exactly symmetric or skew `a` (the others are projected whole).
    fn extend_projection(&self, p0: &Mat<f64>, a: &Sp, r0: usize) -> Result<Mat<f64>, FeError> {
        check_square("CraigBampton::project: A", a, self.n_full())?;
        let s = match symmetry(a) {
            Symmetry::Symmetric => 1.0,
            Symmetry::Skew => -1.0,
            Symmetry::None => return self.project(a),
        };
        let T = self.transformation.as_ref();
        let r = T.ncols();
        if p0.nrows() != r0 || p0.ncols() != r0 || r0 > r {
            return self.project(a);
        }
        let added = r - r0;
        // T^T A T_new: the new columns (r x added)
        let x = T.transpose() * sparse_times_dense(a, T.subcols(r0, added));
        let mut P = Mat::<f64>::zeros(r, r);
        for j in 0..r0 {
            for i in 0..r0 {
                P[(i, j)] = p0[(i, j)];
            }
        }
        for j in 0..added {
            for i in 0..r {
                P[(i, r0 + j)] = x[(i, j)];
            }
            // the new rows of the old columns, by the (skew) symmetry
            for i in 0..r0 {
                P[(r0 + j, i)] = s * x[(i, j)];
            }
        }
        average(&mut P, s);
        Ok(P)
    }

    /// Number of full DOFs `n`.
    pub fn n_full(&self) -> usize {
        self.transformation.nrows()
    }

    /// Number of reduced coordinates `r = n_b + m`.
    pub fn n_reduced(&self) -> usize {
        self.transformation.ncols()
    }

    /// Number of boundary DOFs `n_b` (the first `n_b` reduced coordinates).
    pub fn n_boundary(&self) -> usize {
        self.boundary.len()
    }

    /// The boundary DOFs (global indices) in reduced-coordinate order.
    pub fn boundary(&self) -> &[usize] {
        &self.boundary
    }

    /// The reduced coordinate of a boundary DOF (its position in the boundary list),
    /// `None` for an interior DOF. That coordinate is the DOF's physical displacement.
    pub fn boundary_coordinate(&self, dof: usize) -> Option<usize> {
        self.position.get(dof).copied().flatten()
    }

    /// The Galerkin projection `T^T A T` (`r x r`) of any `n x n` sparse matrix: damping
    /// `C`, gyroscopic `G` (project once, scale by the run's speed), geometric or
    /// centrifugal stiffness. An exactly symmetric `A` gives an exactly symmetric result,
    /// an exactly skew `A` an exactly skew one (the round-off asymmetry of the products
    /// is averaged out).
    pub fn project(&self, a: &Sp) -> Result<Mat<f64>, FeError> {
        check_square("CraigBampton::project: A", a, self.n_full())?;
        let T = self.transformation.as_ref();
        let mut P = T.transpose() * sparse_times_dense(a, T);
        match symmetry(a) {
            Symmetry::Symmetric => average(&mut P, 1.0),
            Symmetry::Skew => average(&mut P, -1.0),
            Symmetry::None => {}
        }
        Ok(P)
    }

    /// The reduced load `T^T f = [f_b + Psi^T f_i; Phi_i^T f_i]` (length `r`) of a full
    /// load `f` (length `n`); a load on boundary DOFs only gives `[f_b; 0]`.
    pub fn reduce_load(&self, f: &[f64]) -> Result<Vec<f64>, FeError> {
        let n = self.n_full();
        if f.len() != n {
            return Err(FeError::DimensionMismatch { what: "CraigBampton::reduce_load: f", expected: n, got: f.len() });
        }
        let T = &self.transformation;
        Ok((0..self.n_reduced()).map(|j| (0..n).map(|i| T[(i, j)] * f[i]).sum()).collect())
    }

    /// Full displacements `x_d = T[d, :] q` at the chosen DOFs from reduced coordinates
    /// `q` (length `r`). Boundary DOFs return their own coordinate exactly.
    pub fn recover(&self, q: &[f64], dofs: &[usize]) -> Result<Vec<f64>, FeError> {
        let rows = self.recovery_matrix(dofs)?;
        if q.len() != self.n_reduced() {
            return Err(FeError::DimensionMismatch {
                what: "CraigBampton::recover: q",
                expected: self.n_reduced(),
                got: q.len(),
            });
        }
        Ok((0..dofs.len()).map(|i| (0..q.len()).map(|j| rows[(i, j)] * q[j]).sum()).collect())
    }

    /// The rows of `T` at `dofs` (`dofs.len() x r`): the output matrix of a time
    /// integration in reduced coordinates (`y = R q`), precomputed once.
    pub fn recovery_matrix(&self, dofs: &[usize]) -> Result<Mat<f64>, FeError> {
        let n = self.n_full();
        if let Some(&d) = dofs.iter().find(|&&d| d >= n) {
            return Err(FeError::DofOutOfRange { what: "CraigBampton: recovery DOF", index: d, n_dof: n });
        }
        Ok(Mat::from_fn(dofs.len(), self.n_reduced(), |i, j| self.transformation[(dofs[i], j)]))
    }

    /// All full displacements `x = T q`.
    pub fn expand(&self, q: &[f64]) -> Result<Vec<f64>, FeError> {
        let all: Vec<usize> = (0..self.n_full()).collect();
        self.recover(q, &all)
    }

    /// The reduced coordinates of a full state `x` (displacements, or velocities, or
    /// accelerations: the map is linear): the boundary coordinates are the boundary
    /// DOFs' values exactly, and the modal coordinates the `M`-orthogonal projection of
    /// what the constraint modes leave of the interior,
    /// `eta = Phi_i^T M_ii (x_i - Psi x_b)` (the modes are mass-normalised, so this is
    /// the best approximation of `x_i - Psi x_b` in the interior's kinetic-energy norm).
    /// A state in the span of `T` is recovered exactly (`expand(reduce_state(T q)) = T q`
    /// up to round-off); a static response to boundary loads has `eta = 0`.
    ///
    /// `m` is the full mass matrix the reduction was built with.
    pub fn reduce_state(&self, m: &Sp, x: &[f64]) -> Result<Vec<f64>, FeError> {
        let n = self.n_full();
        check_square("CraigBampton::reduce_state: M", m, n)?;
        if x.len() != n {
            return Err(FeError::DimensionMismatch {
                what: "CraigBampton::reduce_state: x",
                expected: n,
                got: x.len(),
            });
        }
        let nb = self.n_boundary();
        let T = self.transformation.as_ref();
        let xb = Mat::<f64>::from_fn(nb, 1, |j, _| x[self.boundary[j]]);
        // e = x - T_b x_b: zero on the boundary rows, x_i - Psi x_b on the interior
        let mut e = Mat::<f64>::from_fn(n, 1, |i, _| x[i]);
        matmul(e.as_mut(), Accum::Add, T.subcols(0, nb), xb.as_ref(), -1.0, Par::Seq);
        for &d in &self.boundary {
            e[(d, 0)] = 0.0;
        }
        let me = sparse_times_dense(m, e.as_ref());
        // a fixed-interface mode is zero on the boundary rows: T_j^T M e = Phi_j^T M_ii e_i
        let ni = self.n_reduced() - nb;
        let mut qi = Mat::<f64>::zeros(ni, 1);
        matmul(qi.as_mut(), Accum::Replace, T.subcols(nb, ni).transpose(), me.as_ref(), 1.0, Par::Seq);
        let mut q: Vec<f64> = (0..nb).map(|j| xb[(j, 0)]).collect();
        q.extend((0..ni).map(|j| qi[(j, 0)]));
        Ok(q)
    }

    /// The lowest `n_modes` undamped modes of the reduced model `(T^T M T, T^T K T)`,
    /// shapes in reduced coordinates (mass-normalised on the reduced mass; expand with
    /// [`CraigBampton::expand`]). Dense Cholesky reduction and the symmetric QR
    /// algorithm, `O(r^3)`.
    pub fn reduced_modes(&self, n_modes: usize) -> Result<RealModes, FeError> {
        let r = self.n_reduced();
        if r == 0 {
            return Err(FeError::Empty);
        }
        let llt = self.mass.llt(Side::Lower).map_err(|_| FeError::Singular {
            what: "reduced mass",
            index: 0,
            hint: "the reduced mass is not positive definite (massless boundary DOFs?)",
        })?;
        let L = llt.L().to_owned();
        let mut A = congruence(L.as_ref(), self.stiffness.as_ref());
        average(&mut A, 1.0);
        let (s, U) = symmetric_eigen(A.as_ref())?;
        let nm = n_modes.min(r);
        let eigenvalues: Vec<f64> = s[..nm].to_vec();
        let frequencies_hz = eigenvalues.iter().map(|&l| l.max(0.0).sqrt() / (2.0 * PI)).collect();
        let mut shapes = U.subcols(0, nm).to_owned();
        solve_upper_triangular_in_place(L.transpose(), shapes.as_mut(), Par::Seq);
        Ok(RealModes { eigenvalues, frequencies_hz, shapes })
    }

    /// Frequencies (Hz) of the retained fixed-interface modes.
    pub fn interior_frequencies_hz(&self) -> Vec<f64> {
        self.interior_eigenvalues.iter().map(|&l| l.max(0.0).sqrt() / (2.0 * PI)).collect()
    }
}

/// How many fixed-interface modes a reduction keeps.
#[derive(Clone, Copy)]
enum ModeCount {
    /// Exactly this many.
    Fixed(usize),
    /// Those below `cutoff_hz`, at most `max`.
    Below { cutoff_hz: f64, max: usize },
}

/// The first `k` modes of `rm`.
fn truncate_modes(rm: RealModes, k: usize) -> RealModes {
    RealModes {
        eigenvalues: rm.eigenvalues[..k].to_vec(),
        frequencies_hz: rm.frequencies_hz[..k].to_vec(),
        shapes: rm.shapes.subcols(0, k).to_owned(),
    }
}

fn check_square(what: &'static str, a: &Sp, n: usize) -> Result<(), FeError> {
    if a.nrows() != n || a.ncols() != n {
        return Err(FeError::DimensionMismatch { what, expected: n, got: a.nrows().max(a.ncols()) });
    }
    if n == 0 {
        return Err(FeError::Empty);
    }
    Ok(())
}

/// `position[dof]` of each boundary DOF; refuses out-of-range and repeated DOFs.
fn boundary_positions(boundary: &[usize], n: usize) -> Result<Vec<Option<usize>>, FeError> {
    let mut position = vec![None; n];
    for (k, &d) in boundary.iter().enumerate() {
        if d >= n {
            return Err(FeError::DofOutOfRange { what: "CraigBampton: boundary DOF", index: d, n_dof: n });
        }
        if position[d].is_some() {
            return Err(FeError::invalid("CraigBampton: boundary DOF", d as f64, "listed twice"));
        }
        position[d] = Some(k);
    }
    Ok(position)
}

/// The interior block `A_ii` as a sparse matrix on the interior numbering `local`.
fn interior_block(a: &Sp, interior: &[usize], local: &[usize]) -> Result<Sp, FeError> {
    crate::sparse::principal_block(a, interior, local, "CraigBampton: interior block")
}

/// Static constraint modes `Psi = -K_ii^{-1} K_ib` (`n_i x n_b`) by sparse Cholesky.
fn constraint_modes(k: &Sp, kii: &Sp, boundary: &[usize], local: &[usize], ni: usize) -> Result<Mat<f64>, FeError> {
    let llt = kii.sp_cholesky(Side::Lower).map_err(|e| match e {
        faer::sparse::linalg::LltError::Numeric(faer::linalg::cholesky::llt::factor::LltError::NonPositivePivot {
            index,
        }) => FeError::Singular {
            what: "interior stiffness K_ii",
            index,
            hint: "the boundary DOFs do not restrain every rigid-body motion of the interior: retain more DOFs",
        },
        _ => FeError::Numerical("sparse Cholesky of K_ii"),
    })?;
    // -K_ib, column by column from the boundary columns of K
    let mut psi = Mat::<f64>::zeros(ni, boundary.len());
    let cp = k.symbolic().col_ptr();
    let ri = k.symbolic().row_idx();
    for (jb, &b) in boundary.iter().enumerate() {
        for q in cp[b]..cp[b + 1] {
            let li = local[ri[q]];
            if li != usize::MAX {
                psi[(li, jb)] = -k.val()[q];
            }
        }
    }
    llt.solve_in_place(psi.as_mut());
    let finite = (0..boundary.len()).all(|j| (0..ni).all(|i| psi[(i, j)].is_finite()));
    if !finite {
        return Err(FeError::Singular {
            what: "interior stiffness K_ii",
            index: 0,
            hint: "the constraint modes are not finite: retain more DOFs",
        });
    }
    Ok(psi)
}

enum Symmetry {
    Symmetric,
    Skew,
    None,
}

/// Whether `a` is exactly symmetric, exactly skew, or neither (entry by entry).
fn symmetry(a: &Sp) -> Symmetry {
    let cp = a.symbolic().col_ptr();
    let ri = a.symbolic().row_idx();
    let v = a.val();
    let (mut sym, mut skew) = (true, true);
    for j in 0..a.ncols() {
        for q in cp[j]..cp[j + 1] {
            let i = ri[q];
            let t = ri[cp[i]..cp[i + 1]].binary_search(&j).ok().map_or(0.0, |p| v[cp[i] + p]);
            sym &= t == v[q];
            skew &= t == -v[q];
        }
        if !sym && !skew {
            return Symmetry::None;
        }
    }
    if sym {
        Symmetry::Symmetric
    } else if skew {
        Symmetry::Skew
    } else {
        Symmetry::None
    }
}

/// `A <- (A + s A^T) / 2` in place (`s = 1`: symmetric part, `s = -1`: skew part).
fn average(A: &mut Mat<f64>, s: f64) {
    for i in 0..A.nrows() {
        for j in 0..=i {
            let v = 0.5 * (A[(i, j)] + s * A[(j, i)]);
            A[(i, j)] = v;
            A[(j, i)] = s * v;
        }
    }
}
