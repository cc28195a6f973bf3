//! The linearly tapered Timoshenko element: equal to the uniform element when both ends
//! are equal, exact rigid-body inertia of a frustum, and a tapered cantilever's bending
//! frequencies against two independent references: a Rayleigh-Ritz solution with a
//! Legendre polynomial basis (Euler-Bernoulli bending with rotary inertia, computed
//! here), and, with shear, a fine mesh of uniform elements with the midpoint sections.

mod common;

use common::*;
use fe_core::analysis::natural_modes;
use fe_core::element::TaperedBeamElement;
use fe_core::{BeamElement, Dof, FeModel, Mat10, ShearCoefficient};
use std::f64::consts::PI;

fn tapered(l: f64, od: [f64; 2], id: [f64; 2], shear: ShearCoefficient) -> TaperedBeamElement {
    TaperedBeamElement { length: l, outer_diameter: od, inner_diameter: id, material: STEEL, shear }
}

fn max_abs(m: &Mat10) -> f64 {
    m.iter().flatten().fold(0.0, |a, v| a.max(v.abs()))
}

fn max_diff(a: &Mat10, b: &Mat10) -> f64 {
    a.iter().flatten().zip(b.iter().flatten()).fold(0.0, |m, (x, y)| m.max((x - y).abs()))
}

const SHEARS: [ShearCoefficient; 3] = [ShearCoefficient::Hutchinson, ShearCoefficient::Cowper, ShearCoefficient::None];

#[test]
fn equal_ends_give_the_uniform_element_to_round_off() {
    for (l, od, id) in [(0.1, 0.05, 0.0), (0.02, 0.08, 0.06), (0.5, 0.03, 0.01)] {
        for shear in SHEARS {
            let u = element(l, od, id, shear);
            let t = tapered(l, [od, od], [id, id], shear);
            assert!((t.shear_parameter() - u.shear_parameter()).abs() <= 1e-14 * u.shear_parameter().max(1e-300));
            for (name, a, b) in [
                ("M", t.mass(), u.mass()),
                ("K", t.stiffness(), u.stiffness()),
                ("G", t.gyroscopic(), u.gyroscopic()),
                ("M_C", t.centrifugal(), u.centrifugal()),
                ("K_P", t.geometric_stiffness(321.0), u.geometric_stiffness(321.0)),
            ] {
                // the 5-point quadrature integrates the uniform element's polynomials
                // exactly: the difference is the round-off of about 25 products per entry
                let d = max_diff(&a, &b);
                assert!(d <= 1e-13 * max_abs(&b), "{name} of {u:?}: differs by {d:e} of {:e}", max_abs(&b));
            }
        }
    }
}

#[test]
fn tapered_matrices_are_symmetric_and_carry_the_frustum_inertia() {
    let (l, od, id) = (0.2, [0.08, 0.04], [0.03, 0.01]);
    for shear in SHEARS {
        let t = tapered(l, od, id, shear);
        for (name, m) in [("M", t.mass()), ("K", t.stiffness()), ("M_C", t.centrifugal())] {
            for i in 0..10 {
                for j in 0..10 {
                    assert!((m[i][j] - m[j][i]).abs() <= 1e-15 * max_abs(&m), "{name} not symmetric at ({i},{j})");
                }
            }
        }
        let g = t.gyroscopic();
        assert!((0..10).all(|i| (0..10).all(|j| g[i][j] == -g[j][i])), "G not skew");
        // rigid translation: the mass of a hollow frustum, pi L / 12 (D1^2 + D1 D2 + D2^2)
        // minus the bore's, exact for the quadrature (the integrand is quadratic)
        let frustum = |d: [f64; 2]| PI * l / 12.0 * (d[0] * d[0] + d[0] * d[1] + d[1] * d[1]);
        let mass = STEEL.density * (frustum(od) - frustum(id));
        let m = t.mass();
        for (a, b) in [(0, 5), (1, 6), (2, 7)] {
            let q = m[a][a] + m[b][b] + 2.0 * m[a][b];
            assert!((q / mass - 1.0).abs() < 1e-14, "rigid translation {a}: {q} vs {mass}");
        }
        // the polar inertia between the rigid rotations (rot_z: uy = x, rot_z = 1; rot_y:
        // uz = -x, rot_y = 1) is rho pi / 32 int (od^4 - id^4) dx, and for a diameter
        // linear from a to b, int d^4 = L (a^4 + a^3 b + a^2 b^2 + a b^3 + b^4) / 5
        let quartic = |d: [f64; 2]| {
            let (a, b) = (d[0], d[1]);
            l * (a.powi(4) + a.powi(3) * b + a * a * b * b + a * b.powi(3) + b.powi(4)) / 5.0
        };
        let polar = STEEL.density * PI / 32.0 * (quartic(od) - quartic(id));
        let rz = [0.0, 0.0, 0.0, 0.0, 1.0, 0.0, l, 0.0, 0.0, 1.0];
        let ry = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -l, 1.0, 0.0];
        let g = t.gyroscopic();
        // with the sign of a disk, G[rot_y][rot_z] = +Ip
        let grr: f64 = (0..10).map(|i| (0..10).map(|j| ry[i] * g[i][j] * rz[j]).sum::<f64>()).sum();
        assert!((grr / polar - 1.0).abs() < 1e-13, "polar inertia {grr} vs {polar}");
        // K has the rigid translations in its null space
        let k = t.stiffness();
        for (a, b) in [(0, 5), (1, 6), (2, 7)] {
            for i in 0..10 {
                assert!((k[i][a] + k[i][b]).abs() <= 1e-12 * max_abs(&k), "rigid translation loads DOF {i}");
            }
        }
    }
}

/// A cantilever (node 0 clamped) of `n` tapered elements, bending in the x-y plane only.
fn tapered_cantilever(n: usize, l: f64, od: [f64; 2], id: [f64; 2], shear: ShearCoefficient) -> FeModel {
    let mut m = FeModel::new();
    m.add_nodes(n + 1);
    let at = |v: [f64; 2], k: usize| v[0] + (v[1] - v[0]) * k as f64 / n as f64;
    for e in 0..n {
        let el = tapered(l / n as f64, [at(od, e), at(od, e + 1)], [at(id, e), at(id, e + 1)], shear);
        m.add_tapered_beam(e, e + 1, el, false, 0.0).unwrap();
    }
    clamp_plane(&mut m);
    m
}

/// The same cantilever of `n` uniform elements with the sections at their midpoints.
fn stepped_cantilever(n: usize, l: f64, od: [f64; 2], id: [f64; 2], shear: ShearCoefficient) -> FeModel {
    let mut m = FeModel::new();
    m.add_nodes(n + 1);
    let mid = |v: [f64; 2], e: usize| v[0] + (v[1] - v[0]) * (e as f64 + 0.5) / n as f64;
    for e in 0..n {
        let el = BeamElement { length: l / n as f64, ..element(l, mid(od, e), mid(id, e), shear) };
        m.add_beam(e, e + 1, el, false, 0.0).unwrap();
    }
    clamp_plane(&mut m);
    m
}

fn clamp_plane(m: &mut FeModel) {
    for d in [Dof::Ux, Dof::Uz, Dof::RotY] {
        fix_all(m, d);
    }
    for d in Dof::ALL {
        m.fix(0, d).unwrap();
    }
}

fn frequencies(m: &FeModel, n: usize) -> Vec<f64> {
    let s = m.assemble().unwrap();
    natural_modes(&s.mass, &s.stiffness, n).unwrap().frequencies_hz
}

/// Gauss-Legendre nodes and weights on [0, 1] (Newton on the Legendre polynomial from
/// the Chebyshev guesses, to round-off).
fn gauss(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            let mut t = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 0.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, t);
                for k in 1..n {
                    let p2 = ((2 * k + 1) as f64 * t * p1 - k as f64 * p0) / (k + 1) as f64;
                    p0 = p1;
                    p1 = p2;
                }
                dp = n as f64 * (t * p1 - p0) / (t * t - 1.0);
                let dt = p1 / dp;
                t -= dt;
                if dt.abs() < 1e-16 {
                    break;
                }
            }
            ((1.0 + t) / 2.0, 1.0 / ((1.0 - t * t) * dp * dp))
        })
        .collect()
}

/// Lowest bending frequencies (Hz) of the clamped-free tapered beam by Rayleigh-Ritz:
/// basis `xi^2 P_k(2 xi - 1)`, `k < nb` (clamped at xi = 0), energies
/// `int E I w''^2` and `int rho A w^2 + rho I w'^2` (rotary inertia, no shear: the
/// element's `ShearCoefficient::None` model) by 40-point Gauss quadrature, exact for the
/// polynomial integrands up to degree 79.
fn ritz_frequencies(l: f64, od: [f64; 2], id: [f64; 2], nb: usize, n_out: usize) -> Vec<f64> {
    let (mut k, mut m) = (faer::Mat::<f64>::zeros(nb, nb), faer::Mat::<f64>::zeros(nb, nb));
    for (xi, w) in gauss(40) {
        let s = element(l, od[0] + (od[1] - od[0]) * xi, id[0] + (id[1] - id[0]) * xi, ShearCoefficient::None);
        let (ei, ra, ri) = (STEEL.youngs_modulus * s.inertia(), STEEL.density * s.area(), STEEL.density * s.inertia());
        // Legendre P_k(t), P_k', P_k'' (d/dt) by the recurrence and its derivatives
        let t = 2.0 * xi - 1.0;
        let (mut p, mut dp, mut ddp) = (vec![1.0, t], vec![0.0, 1.0], vec![0.0, 0.0]);
        for j in 1..nb {
            let (a, b) = ((2 * j + 1) as f64, j as f64);
            p.push((a * t * p[j] - b * p[j - 1]) / (b + 1.0));
            dp.push((a * (p[j] + t * dp[j]) - b * dp[j - 1]) / (b + 1.0));
            ddp.push((a * (2.0 * dp[j] + t * ddp[j]) - b * ddp[j - 1]) / (b + 1.0));
        }
        // w = xi^2 P(2 xi - 1) and its xi-derivatives; d/dx = (1/L) d/dxi
        let f: Vec<[f64; 3]> = (0..nb)
            .map(|j| {
                let (p, d1, d2) = (p[j], 2.0 * dp[j], 4.0 * ddp[j]);
                [xi * xi * p, 2.0 * xi * p + xi * xi * d1, 2.0 * p + 4.0 * xi * d1 + xi * xi * d2]
            })
            .collect();
        for a in 0..nb {
            for b in 0..nb {
                k[(a, b)] += w * ei * f[a][2] * f[b][2] / l.powi(3);
                m[(a, b)] += w * (ra * l * f[a][0] * f[b][0] + ri / l * f[a][1] * f[b][1]);
            }
        }
    }
    let lc = m.llt(faer::Side::Lower).unwrap().L().to_owned();
    let li = faer::linalg::solvers::DenseSolveCore::inverse(&lc.as_ref().partial_piv_lu());
    let a = &li * &k * li.transpose();
    let a = faer::Mat::<f64>::from_fn(nb, nb, |i, j| 0.5 * (a[(i, j)] + a[(j, i)]));
    let mut ev = a.self_adjoint_eigenvalues(faer::Side::Lower).unwrap();
    ev.sort_by(f64::total_cmp);
    ev[..n_out].iter().map(|v| v.sqrt() / (2.0 * PI)).collect()
}

const L: f64 = 0.8;
const OD: [f64; 2] = [0.07, 0.035];
const ID: [f64; 2] = [0.02, 0.015];

#[test]
fn tapered_cantilever_matches_rayleigh_ritz() {
    // the reference has converged: 14 and 18 basis functions agree to 1e-12 on the three
    // lowest modes (smooth polynomial coefficients: spectral convergence)
    let r = ritz_frequencies(L, OD, ID, 18, 3);
    let r14 = ritz_frequencies(L, OD, ID, 14, 3);
    for j in 0..3 {
        assert!((r[j] - r14[j]).abs() < 1e-11 * r[j], "Ritz not converged, mode {j}: {} vs {}", r[j], r14[j]);
    }
    let mut last_err = [0.0; 3];
    for n in [8, 16, 32] {
        let f = frequencies(&tapered_cantilever(n, L, OD, ID, ShearCoefficient::None), 3);
        for j in 0..3 {
            let err = f[j] / r[j] - 1.0;
            // conforming element: the frequencies converge from above
            assert!(err > -1e-12, "n = {n}, mode {j}: {} below the reference {}", f[j], r[j]);
            if n == 32 {
                // h^4 convergence of the cubic element: measured 1.6e-8, 3.9e-7, 2.8e-6
                assert!(err < 5e-6, "n = {n}, mode {j}: error {err:e}");
            }
            if n > 8 {
                // halving h divides the error by about 16 (h^4; measured 13.9-15.7)
                let ratio = last_err[j] / err;
                assert!((12.0..20.0).contains(&ratio), "mode {j}: error ratio {ratio} from {} to {n} elements", n / 2);
            }
            last_err[j] = err;
        }
    }
    println!("tapered cantilever, Ritz reference (Hz): {r:?}; 32 elements errors {last_err:?}");
}

#[test]
fn tapered_timoshenko_cantilever_matches_a_fine_stepped_mesh() {
    // a stubby cone, L/OD = 4, where shear lowers the fundamental by several percent
    let (l, od, id) = (0.2, [0.07, 0.035], [0.02, 0.015]);
    let shear = ShearCoefficient::Hutchinson;
    let eb = frequencies(&tapered_cantilever(64, l, od, id, ShearCoefficient::None), 3);
    let (t1, t2) = (
        frequencies(&tapered_cantilever(64, l, od, id, shear), 3),
        frequencies(&tapered_cantilever(128, l, od, id, shear), 3),
    );
    let (s1, s2) = (
        frequencies(&stepped_cantilever(1500, l, od, id, shear), 3),
        frequencies(&stepped_cantilever(3000, l, od, id, shear), 3),
    );
    for j in 0..3 {
        // both meshes converge as h^2 (the element's constant shear strain; the stepped
        // one also from its midpoint sections): the tapered one's error falls 4x per
        // halving (measured 0.97, 0.25, 0.062 Hz on mode 1 from 16 to 128 elements), and
        // Richardson's extrapolation of each pair removes the h^2 term. The limits agree
        // to 1e-8 on mode 1 (1663.38195 and 1663.38193 Hz), 5e-8 on mode 3; 2e-7 leaves
        // room for the h^4 remainders. Unextrapolated, 128 tapered elements are within
        // 1.2e-5, 2.3e-5 and 6.7e-5 on modes 1-3.
        let (t, s) = ((4.0 * t2[j] - t1[j]) / 3.0, (4.0 * s2[j] - s1[j]) / 3.0);
        assert!((t - s).abs() < 2e-7 * s, "mode {j}: tapered limit {t} vs stepped {s}");
        assert!((t2[j] - s).abs() < 1e-4 * s, "mode {j}: 128 tapered elements {} vs {s}", t2[j]);
        // and the check can fail: shear changes the frequencies far beyond the tolerance
        assert!((eb[j] - s).abs() / s > 1e-2, "mode {j}: shear effect too small to test");
    }
    println!("stubby cone with shear (Hz): tapered {t2:?}, stepped {s2:?}, Euler-Bernoulli {eb:?}");
}

#[test]
fn invalid_tapered_elements_name_the_field() {
    let mut m = FeModel::new();
    m.add_nodes(2);
    for (el, field) in [
        (tapered(0.1, [0.05, 0.02], [0.01, 0.03], ShearCoefficient::Hutchinson), "beam.inner_diameter"),
        (tapered(0.1, [0.05, -0.02], [0.0, 0.0], ShearCoefficient::Hutchinson), "beam.outer_diameter"),
        (tapered(f64::NAN, [0.05, 0.04], [0.0, 0.0], ShearCoefficient::Hutchinson), "beam.length"),
    ] {
        let e = m.add_tapered_beam(0, 1, el, false, 0.0).unwrap_err().to_string();
        assert!(e.contains(field), "{e} should name {field}");
    }
    let ok = tapered(0.1, [0.05, 0.04], [0.0, 0.0], ShearCoefficient::Hutchinson);
    assert!(m.add_tapered_beam(0, 1, ok, false, f64::INFINITY).unwrap_err().to_string().contains("beam.axial_force"));
    assert!(m.add_tapered_beam(0, 0, ok, false, 0.0).is_err());
}

/// `assemble_stiffness` is `assemble().stiffness` bit for bit on a model with every kind
/// of part (uniform and tapered beams under axial load, a sleeve, a disk, a coupling to
/// ground and one between nodes, a fixed DOF), before and after a coupling's values
/// change.
#[test]
fn the_stiffness_alone_is_the_assembly_s_stiffness() {
    let mut m = FeModel::new();
    m.add_nodes(6);
    m.add_beam(0, 1, element(0.1, 0.05, 0.01, ShearCoefficient::Hutchinson), true, 120.0).unwrap();
    m.add_tapered_beam(1, 2, tapered(0.08, [0.05, 0.04], [0.01, 0.01], ShearCoefficient::Cowper), true, 0.0).unwrap();
    m.add_beam(2, 3, element(0.12, 0.04, 0.0, ShearCoefficient::None), false, -50.0).unwrap();
    m.add_beam(4, 5, element(0.3, 0.12, 0.09, ShearCoefficient::Hutchinson), false, 0.0).unwrap();
    m.add_sleeve(3, 4, 0.02, 0.06, 0.04, 7800.0, true).unwrap();
    m.add_disk(2, fe_core::Disk::tube(0.15, 0.04, 0.02, 7800.0), true).unwrap();
    m.add_coupling(5, None, fe_core::Coupling5::diagonal([1e8, 2e8, 2e8, 1e4, 1e4], [0.0; 5])).unwrap();
    let c = m.add_coupling(1, Some(4), fe_core::Coupling5::diagonal([5e7, 1e8, 1e8, 0.0, 0.0], [10.0; 5])).unwrap();
    m.fix(0, Dof::Ux).unwrap();
    let same = |m: &FeModel| {
        let (a, b) = (m.assemble().unwrap().stiffness, m.assemble_stiffness().unwrap());
        assert_eq!(a.symbolic().col_ptr(), b.symbolic().col_ptr());
        assert_eq!(a.symbolic().row_idx(), b.symbolic().row_idx());
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(a.val()), bits(b.val()));
    };
    same(&m);
    let mut k = [[0.0; 5]; 5];
    for (i, row) in k.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = if i == j { 3e7 } else { 1e5 * (i as f64 - j as f64) };
        }
    }
    m.set_coupling(c, fe_core::Coupling5 { stiffness: k, damping: [[0.0; 5]; 5] }).unwrap();
    same(&m);
}
