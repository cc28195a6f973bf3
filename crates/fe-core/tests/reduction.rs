//! Craig-Bampton reduction against the full model: exact statics for boundary loads,
//! convergence of the undamped and gyroscopic modes with the number of fixed-interface
//! modes, the boundary-coordinate convention, and the refusals.

use faer::Mat;
use faer::linalg::solvers::{DenseSolveCore, Solve};
use faer::sparse::{SparseColMat, Triplet};
use fe_core::analysis::{ModalBasis, complex_modes, natural_modes, static_solve};
use fe_core::reduction::CraigBampton;
use fe_core::testing::{bearing_nodes, spindle_like, steel_element};
use fe_core::{Dof, FeError, FeModel, LinearSystem, ShearCoefficient};

/// Boundary DOFs: all five DOFs of each bearing node, and the nose's `uy`, `uz` (load
/// input and output).
fn boundary(model: &FeModel, n_el: usize) -> Vec<usize> {
    let mut b = Vec::new();
    for node in bearing_nodes(n_el) {
        b.extend(Dof::ALL.iter().map(|&d| model.dof_index(node, d).unwrap()));
    }
    b.push(model.dof_index(0, Dof::Uy).unwrap());
    b.push(model.dof_index(0, Dof::Uz).unwrap());
    b
}

fn dense_to_sparse(a: &Mat<f64>) -> SparseColMat<usize, f64> {
    let mut t = Vec::new();
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            if a[(i, j)] != 0.0 {
                t.push(Triplet::new(i, j, a[(i, j)]));
            }
        }
    }
    SparseColMat::try_new_from_triplets(a.nrows(), a.ncols(), &t).unwrap()
}

/// 1-norm condition number of a dense matrix (explicit inverse; small test sizes).
fn cond1(a: &Mat<f64>) -> f64 {
    let n1 =
        |a: &Mat<f64>| (0..a.ncols()).map(|j| (0..a.nrows()).map(|i| a[(i, j)].abs()).sum::<f64>()).fold(0.0, f64::max);
    n1(a) * n1(&a.partial_piv_lu().inverse())
}

#[test]
fn static_response_to_boundary_loads_is_exact() {
    let n_el = 60;
    let model = spindle_like(n_el).unwrap();
    let s = model.assemble().unwrap();
    let bnd = boundary(&model, n_el);
    let n = model.n_dof();
    let kappa = cond1(&s.stiffness.to_dense());
    for n_modes in [0, 10] {
        let cb = CraigBampton::new(&s.mass, &s.stiffness, &bnd, n_modes).unwrap();
        // loads of mixed signs and sizes on every boundary DOF (forces N, moments N m)
        let mut f = vec![0.0; n];
        for (k, &d) in bnd.iter().enumerate() {
            f[d] = 100.0 * ((k as f64) * 1.7).sin();
        }
        let x = static_solve(&s.stiffness, &f).unwrap();
        let fr = cb.reduce_load(&f).unwrap();
        // T^T f of a boundary load is [f_b; 0] exactly (T is the identity on those rows)
        for (k, &d) in bnd.iter().enumerate() {
            assert_eq!(fr[k], f[d]);
        }
        assert!(fr[bnd.len()..].iter().all(|&v| v == 0.0));
        let mut q = Mat::<f64>::from_fn(cb.n_reduced(), 1, |i, _| fr[i]);
        cb.stiffness.partial_piv_lu().solve_in_place(q.as_mut());
        let q: Vec<f64> = (0..cb.n_reduced()).map(|i| q[(i, 0)]).collect();
        let xr = cb.expand(&q).unwrap();
        let scale = x.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let err = x.iter().zip(&xr).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / scale;
        eprintln!("m = {n_modes}: static boundary-load error {err:.1e} (cond_1(K) {kappa:.1e})");
        // exact in exact arithmetic; the constraint modes and both solves are backward
        // stable, so the difference is round-off, bounded by eps cond(K)
        assert!(err <= 10.0 * f64::EPSILON * kappa, "m = {n_modes}: {err:e}");
        // the boundary coordinates are the physical boundary displacements
        for (k, &d) in bnd.iter().enumerate() {
            assert_eq!(cb.boundary_coordinate(d), Some(k));
            assert!((q[k] - x[d]).abs() <= 10.0 * f64::EPSILON * kappa * scale);
        }
        // the test discriminates: a load on an interior DOF (mid-span, between the
        // bearings) is not in the span of the constraint modes, and a few fixed-interface
        // modes leave a clearly visible error
        let mid = model.dof_index(n_el / 2, Dof::Uy).unwrap();
        assert_eq!(cb.boundary_coordinate(mid), None);
        let mut fi = vec![0.0; n];
        fi[mid] = 100.0;
        let xi = static_solve(&s.stiffness, &fi).unwrap();
        let fri = cb.reduce_load(&fi).unwrap();
        let mut qi = Mat::<f64>::from_fn(cb.n_reduced(), 1, |i, _| fri[i]);
        cb.stiffness.partial_piv_lu().solve_in_place(qi.as_mut());
        let ri = cb.recover(&(0..cb.n_reduced()).map(|i| qi[(i, 0)]).collect::<Vec<_>>(), &[mid]).unwrap()[0];
        let e_int = ((ri - xi[mid]) / xi[mid]).abs();
        eprintln!("m = {n_modes}: static interior-load error at the load point {e_int:.1e}");
        assert!(e_int > 1e3 * err.max(f64::EPSILON), "interior load reproduced too well: {e_int:e}");
    }
}

#[test]
fn reduced_eigenfrequencies_converge_monotonically_to_the_full_ones() {
    let n_el = 99; // 500 DOFs
    let model = spindle_like(n_el).unwrap();
    let s = model.assemble().unwrap();
    assert_eq!(model.n_dof(), 500);
    let bnd = boundary(&model, n_el);
    let n_interior = model.n_dof() - bnd.len();
    let n_check = 10;
    let full = natural_modes(&s.mass, &s.stiffness, n_check).unwrap();
    // the requested table (5..40) plus two larger bases and the complete one, which spans
    // every vector and must reproduce the full model to round-off
    let ms = [5, 10, 20, 40, 80, 160, n_interior];
    let mut errs = Vec::new();
    for &m in &ms {
        let cb = CraigBampton::new(&s.mass, &s.stiffness, &bnd, m).unwrap();
        assert_eq!(cb.n_reduced(), bnd.len() + m);
        let red = cb.reduced_modes(n_check).unwrap();
        errs.push(
            (0..n_check)
                .map(|j| (red.frequencies_hz[j] - full.frequencies_hz[j]) / full.frequencies_hz[j])
                .collect::<Vec<_>>(),
        );
    }
    eprintln!("relative frequency error of the Craig-Bampton model ({} boundary DOFs, 500 DOFs):", bnd.len());
    eprintln!("mode   f (Hz)  {}", ms.iter().map(|m| format!("{:>9}", format!("m = {m}"))).collect::<String>());
    for j in 0..n_check {
        let row: String = errs.iter().map(|e| format!("{:>9.1e}", e[j])).collect();
        eprintln!("{:>4} {:>8.1}  {row}", j + 1, full.frequencies_hz[j]);
    }
    // the complete basis (T square and invertible) is exact up to the round-off of the
    // two dense eigen-solutions and of the projection: measured 3e-11, allow 1e-10
    let floor = 1e-10;
    let last = errs.last().unwrap();
    assert!(last.iter().all(|e| e.abs() < floor), "complete basis: {last:?}");
    // Rayleigh-Ritz on nested subspaces: exact errors are non-negative and non-increasing
    // in m; allow the round-off floor in both checks
    for j in 0..n_check {
        for k in 0..ms.len() {
            assert!(errs[k][j] >= -floor, "mode {j}, m = {}: below the full frequency ({:e})", ms[k], errs[k][j]);
            if k > 0 {
                assert!(
                    errs[k][j] <= errs[k - 1][j] + floor,
                    "mode {j}: error grew from m = {} to {}",
                    ms[k - 1],
                    ms[k]
                );
            }
        }
    }
    // convergence of the lowest seven modes (all below 1.3 kHz): under 1e-4 at m = 40
    // (measured 1e-5: the axial mode, whose fixed-interface rod modes are few among the
    // bending ones and grow only linearly in frequency, converges slowest), and under
    // 1e-6 at m = 160 (measured 3e-7)
    for j in 0..7 {
        assert!(errs[3][j] < 1e-4, "mode {j}: {:e} at m = 40", errs[3][j]);
        assert!(errs[5][j] < 1e-6, "mode {j}: {:e} at m = 160", errs[5][j]);
    }
    // and the reduction matters: with 5 modes some of the 10 is visibly off
    assert!(errs[0].iter().fold(0.0f64, |a, &e| a.max(e)) > 1e-3);
}

#[test]
fn gyroscopic_complex_modes_of_the_reduced_model_converge_to_the_full_ones() {
    let n_el = 40;
    let model = spindle_like(n_el).unwrap();
    let s = model.assemble().unwrap();
    let bnd = boundary(&model, n_el);
    let omega = 2000.0; // rad/s, about 19 krpm
    let full_sys = s.at_speed(omega, false);
    let n_check = 8;
    let full = complex_modes(&full_sys, None, n_check, &[], ModalBasis::Full).unwrap();
    let mut worst = Vec::new();
    for m in [5, 10, 20, 40, 160] {
        let cb = CraigBampton::new(&s.mass, &s.stiffness, &bnd, m).unwrap();
        let g = cb.project(&s.gyroscopic).unwrap();
        // the projection of the skew G is exactly skew
        for i in 0..cb.n_reduced() {
            for j in 0..cb.n_reduced() {
                assert_eq!(g[(i, j)], -g[(j, i)]);
            }
        }
        let c = g * faer::Scale(omega);
        let red_sys =
            LinearSystem { m: dense_to_sparse(&cb.mass), c: dense_to_sparse(&c), k: dense_to_sparse(&cb.stiffness) };
        let red = complex_modes(&red_sys, None, n_check, &[], ModalBasis::Full).unwrap();
        let e = (0..n_check)
            .map(|j| (red.eigenvalues[j] - full.eigenvalues[j]).norm() / full.eigenvalues[j].norm())
            .fold(0.0, f64::max);
        eprintln!("m = {m}: max rel eigenvalue error of the {n_check} lowest gyroscopic modes {e:.1e}");
        worst.push(e);
    }
    // the gyroscopic problem is not a Rayleigh-Ritz bound, but the basis is nested and
    // the error falls with the first omitted fixed-interface frequency: require a
    // decrease at each step and convergence (state-space solves are accurate to ~1e-12
    // relative, far below the thresholds)
    assert!(worst.windows(2).all(|w| w[1] < w[0]), "{worst:?}");
    assert!(worst[3] < 1e-4 && worst[4] < 1e-6, "{worst:?}");
}

#[test]
fn recovery_and_projection_conventions() {
    let n_el = 30;
    let model = spindle_like(n_el).unwrap();
    let s = model.assemble().unwrap();
    let bnd = boundary(&model, n_el);
    let cb = CraigBampton::new(&s.mass, &s.stiffness, &bnd, 6).unwrap();
    let r = cb.n_reduced();
    assert_eq!((cb.n_full(), cb.n_boundary(), r), (model.n_dof(), bnd.len(), bnd.len() + 6));
    assert_eq!(cb.boundary(), &bnd[..]);
    // boundary DOFs recover their own coordinate exactly, whatever the modal part
    let q: Vec<f64> = (0..r).map(|i| (i as f64 + 1.0).sqrt()).collect();
    let x = cb.recover(&q, &bnd).unwrap();
    for k in 0..bnd.len() {
        assert_eq!(x[k], q[k]);
    }
    // the fixed-interface modes are mass-normalised and K-orthogonal: the modal block of
    // the reduced matrices is (I, Lambda) to round-off of the eigen-solver (~1e-12)
    let nb = bnd.len();
    let lmax = cb.interior_eigenvalues.last().copied().unwrap();
    for i in 0..6 {
        for j in 0..6 {
            let id = if i == j { 1.0 } else { 0.0 };
            assert!((cb.mass[(nb + i, nb + j)] - id).abs() < 1e-10, "M_r[{i},{j}]");
            let l = if i == j { cb.interior_eigenvalues[i] } else { 0.0 };
            assert!((cb.stiffness[(nb + i, nb + j)] - l).abs() < 1e-10 * lmax, "K_r[{i},{j}]");
        }
        // constraint modes are K-orthogonal to the fixed-interface modes (K_ii Psi = -K_ib)
        for b in 0..nb {
            let kb = cb.stiffness[(b, b)].abs();
            assert!(cb.stiffness[(b, nb + i)].abs() < 1e-9 * kb.max(lmax), "K_r[{b},{}]", nb + i);
        }
    }
    // symmetric matrices project exactly symmetric
    for i in 0..r {
        for j in 0..r {
            assert_eq!(cb.mass[(i, j)], cb.mass[(j, i)]);
            assert_eq!(cb.stiffness[(i, j)], cb.stiffness[(j, i)]);
        }
    }
    // a recovery matrix gives the same numbers as recover
    let out = [model.dof_index(0, Dof::Uy).unwrap(), model.dof_index(n_el / 2, Dof::Uz).unwrap()];
    let rm = cb.recovery_matrix(&out).unwrap();
    let xo = cb.recover(&q, &out).unwrap();
    for i in 0..2 {
        let v: f64 = (0..r).map(|j| rm[(i, j)] * q[j]).sum();
        assert_eq!(v, xo[i]);
    }
}

#[test]
fn refusals_name_the_problem() {
    let n_el = 10;
    let model = spindle_like(n_el).unwrap();
    let s = model.assemble().unwrap();
    let n = model.n_dof();
    let e = CraigBampton::new(&s.mass, &s.stiffness, &[0, n], 2).unwrap_err();
    assert!(matches!(e, FeError::DofOutOfRange { index, .. } if index == n), "{e}");
    let e = CraigBampton::new(&s.mass, &s.stiffness, &[3, 3], 2).unwrap_err();
    assert!(matches!(e, FeError::InvalidParameter { .. }), "{e}");
    let e = CraigBampton::new(&s.mass, &s.stiffness, &[3], n).unwrap_err();
    assert!(matches!(e, FeError::InvalidParameter { .. }), "{e}");
    // a free-free beam held at one DOF only: the interior keeps rigid-body motions
    let mut free = FeModel::new();
    free.add_nodes(5);
    for k in 0..4 {
        free.add_beam(k, k + 1, steel_element(0.1, 0.05, 0.0, ShearCoefficient::Hutchinson), false, 0.0).unwrap();
    }
    let fs = free.assemble().unwrap();
    let e = CraigBampton::new(&fs.mass, &fs.stiffness, &[1], 2).unwrap_err();
    assert!(matches!(e, FeError::Singular { .. }), "{e}");
}

#[test]
fn cutoff_keeps_exactly_the_fixed_interface_modes_below_it() {
    let n_el = 60;
    let model = spindle_like(n_el).unwrap();
    let s = model.assemble().unwrap();
    let bnd = boundary(&model, n_el);
    let n_interior = model.n_dof() - bnd.len();
    let all = CraigBampton::new(&s.mass, &s.stiffness, &bnd, n_interior).unwrap().interior_frequencies_hz();
    for cutoff in [5e3, 2e4, 1e5] {
        let cb = CraigBampton::with_cutoff(&s.mass, &s.stiffness, &bnd, cutoff, usize::MAX).unwrap();
        let f = cb.interior_frequencies_hz();
        let expected = all.iter().filter(|&&v| v < cutoff).count();
        assert_eq!(f.len(), expected, "cutoff {cutoff} Hz");
        assert!(expected > 0 && expected < n_interior, "cutoff {cutoff} Hz keeps {expected} of {n_interior}");
        assert_eq!(cb.n_reduced(), bnd.len() + expected);
        // the same modes as the complete basis (same solver path on the same interior)
        for (a, b) in f.iter().zip(&all) {
            assert!((a - b).abs() <= 1e-9 * b, "{a} vs {b}");
        }
    }
    // the cap wins over the cutoff
    let cb = CraigBampton::with_cutoff(&s.mass, &s.stiffness, &bnd, 1e9, 7).unwrap();
    assert_eq!(cb.n_reduced(), bnd.len() + 7);
    let e = CraigBampton::with_cutoff(&s.mass, &s.stiffness, &bnd, f64::NAN, 7).unwrap_err();
    assert!(e.to_string().contains("cutoff_hz"), "{e}");
}

#[test]
fn reduce_state_keeps_the_boundary_values_and_inverts_the_expansion() {
    let n_el = 60;
    let model = spindle_like(n_el).unwrap();
    let s = model.assemble().unwrap();
    let bnd = boundary(&model, n_el);
    let n = model.n_dof();
    let cb = CraigBampton::new(&s.mass, &s.stiffness, &bnd, 12).unwrap();
    // a state in the span of T comes back as its own coordinates
    let q: Vec<f64> = (0..cb.n_reduced()).map(|j| 1e-6 * ((j as f64) * 0.9).cos()).collect();
    let x = cb.expand(&q).unwrap();
    let q2 = cb.reduce_state(&s.mass, &x).unwrap();
    let scale = q.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let err = q.iter().zip(&q2).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / scale;
    // Phi^T M Phi = I to the eigen-solver's round-off (1e-13 here), Phi^T M Psi is not
    // involved (the boundary part is subtracted first): a few 1e-13
    assert!(err < 1e-11, "{err:e}");
    // a static response to boundary loads has no modal content
    let mut f = vec![0.0; n];
    for (k, &d) in bnd.iter().enumerate() {
        f[d] = 50.0 * ((k as f64) * 1.3).sin();
    }
    let xs = static_solve(&s.stiffness, &f).unwrap();
    let qs = cb.reduce_state(&s.mass, &xs).unwrap();
    for (k, &d) in bnd.iter().enumerate() {
        assert_eq!(qs[k], xs[d], "boundary coordinate {k}");
    }
    let xmax = xs.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    // eta is the projection of the static-solve round-off: eta_j ~ eps cond(K) |x| / omega_j
    // in m sqrt(kg); against sqrt(m_total) |x| it is far below 1e-8
    let eta = qs[bnd.len()..].iter().fold(0.0f64, |a, v| a.max(v.abs()));
    assert!(eta < 1e-8 * xmax, "eta {eta:e} vs |x| {xmax:e}");
    // the test discriminates: a point load on the interior gives modal content
    let mut fi = vec![0.0; n];
    fi[model.dof_index(n_el / 2, Dof::Uy).unwrap()] = 100.0;
    let xi = static_solve(&s.stiffness, &fi).unwrap();
    let qi = cb.reduce_state(&s.mass, &xi).unwrap();
    let eta_i = qi[bnd.len()..].iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let ximax = xi.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    assert!(eta_i > 1e-3 * ximax, "eta {eta_i:e} vs |x| {ximax:e}");
}

#[test]
fn residual_vectors_are_m_orthonormal_interior_shapes_that_improve_the_modes() {
    let n_el = 99;
    let model = spindle_like(n_el).unwrap();
    let s = model.assemble().unwrap();
    let bnd = boundary(&model, n_el);
    let full = natural_modes(&s.mass, &s.stiffness, 10).unwrap();
    let plain = CraigBampton::new(&s.mass, &s.stiffness, &bnd, 10).unwrap();
    let mut cb = plain.clone();
    let added = cb.add_residual_vectors(&s.mass, &s.stiffness).unwrap();
    // one per boundary DOF: the inertia loads of independent constraint modes are
    // independent on this rotor
    assert_eq!(added, bnd.len());
    assert_eq!(cb.n_reduced(), bnd.len() + 10 + added);
    let nb = bnd.len();
    // zero on the boundary rows: the boundary coordinates keep their meaning
    for &d in &bnd {
        for j in nb..cb.n_reduced() {
            assert_eq!(cb.transformation[(d, j)], 0.0);
        }
    }
    // the reduced matrices, extended by the new rows and columns only, are the whole
    // projections T^T A T: round-off of the products' summation orders (measured ~1e-16
    // of the largest entry)
    for (reduced, a) in [(&cb.mass, &s.mass), (&cb.stiffness, &s.stiffness)] {
        let whole = cb.project(a).unwrap();
        let scale = (0..whole.nrows())
            .flat_map(|i| (0..whole.ncols()).map(move |j| (i, j)))
            .fold(0.0f64, |m, (i, j)| m.max(whole[(i, j)].abs()));
        for i in 0..whole.nrows() {
            for j in 0..whole.ncols() {
                let e = (reduced[(i, j)] - whole[(i, j)]).abs();
                assert!(e <= 1e-12 * scale, "({i}, {j}): {} against {}", reduced[(i, j)], whole[(i, j)]);
            }
        }
    }
    // the interior columns are M-orthonormal (reduced mass block = I): two Gram-Schmidt
    // passes leave round-off, measured ~1e-14
    for i in nb..cb.n_reduced() {
        for j in nb..cb.n_reduced() {
            let e = cb.mass[(i, j)] - if i == j { 1.0 } else { 0.0 };
            assert!(e.abs() < 1e-10, "({i}, {j}): {e:e}");
        }
    }
    // a larger Ritz space containing the plain one: every frequency at least as close,
    // and the highest of the ten checked (the slowest to converge) clearly closer
    let err = |c: &CraigBampton| -> Vec<f64> {
        let r = c.reduced_modes(10).unwrap();
        (0..10).map(|j| (r.frequencies_hz[j] - full.frequencies_hz[j]) / full.frequencies_hz[j]).collect()
    };
    let (e0, e1) = (err(&plain), err(&cb));
    eprintln!("plain {e0:?}\nresidual {e1:?}");
    for j in 0..10 {
        assert!(e1[j] <= e0[j] + 1e-10, "mode {j}: {} vs {}", e1[j], e0[j]);
    }
    assert!(e1[9] < 0.5 * e0[9], "{e1:?} vs {e0:?}");
}
