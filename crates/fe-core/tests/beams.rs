//! Beam element against closed forms: static deflection with shear, Timoshenko and
//! Euler-Bernoulli frequencies, mesh convergence order, axial rod, geometric stiffness.

mod common;

use common::*;
use fe_core::analysis::{natural_modes, static_solve};
use fe_core::testing::PinnedBeam;
use fe_core::{Dof, FeModel, ShearCoefficient};
use std::f64::consts::PI;

/// The shared reference beam (hollow steel shaft, L/OD = 7.5).
const BEAM: PinnedBeam = PinnedBeam::reference(ShearCoefficient::Hutchinson);
const L: f64 = BEAM.length;
const OD: f64 = BEAM.outer_diameter;
const ID: f64 = BEAM.inner_diameter;

fn cantilever_tip(n: usize, shear: ShearCoefficient, load_dof: Dof) -> (FeModel, Vec<f64>) {
    let mut m = uniform_beam(n, L, OD, ID, shear);
    for d in Dof::ALL {
        m.fix(0, d).unwrap();
    }
    let mut f = vec![0.0; m.n_dof()];
    f[m.dof_index(n, load_dof).unwrap()] = 1000.0;
    let s = m.assemble().unwrap();
    let x = static_solve(&s.stiffness, &f).unwrap();
    (m, x)
}

#[test]
fn cantilever_tip_deflection_with_shear_is_exact_for_any_mesh() {
    let e = element(L, OD, ID, ShearCoefficient::Hutchinson);
    let ei = e.material.youngs_modulus * e.inertia();
    let kga = e.shear_coefficient() * e.material.shear_modulus() * e.area();
    let p = 1000.0;
    let exact = p * L.powi(3) / (3.0 * ei) + p * L / kga;
    let rot_exact = p * L * L / (2.0 * ei);
    for n in [1, 2, 5, 13] {
        let (m, x) = cantilever_tip(n, ShearCoefficient::Hutchinson, Dof::Uy);
        let d = x[m.dof_index(n, Dof::Uy).unwrap()];
        let r = x[m.dof_index(n, Dof::RotZ).unwrap()];
        // the Timoshenko element with exact interdependent interpolation is nodally exact in
        // statics: only round-off (condition number ~1e8 times eps) remains
        assert!(((d - exact) / exact).abs() < 1e-9, "n={n}: {d} vs {exact}");
        assert!(((r - rot_exact) / rot_exact).abs() < 1e-9, "n={n}: rot_z {r} vs {rot_exact}");
        // the shear part (1.1 % here) is 7 orders above the tolerance, so the test discriminates
        assert!((p * L / kga) / exact > 0.005);
        // x-z plane: a load along +z gives uz > 0 and rot_y = -duz/dx < 0
        let (m, x) = cantilever_tip(n, ShearCoefficient::Hutchinson, Dof::Uz);
        let d = x[m.dof_index(n, Dof::Uz).unwrap()];
        let r = x[m.dof_index(n, Dof::RotY).unwrap()];
        assert!(((d - exact) / exact).abs() < 1e-9);
        assert!(((r + rot_exact) / rot_exact).abs() < 1e-9, "rot_y {r} vs {}", -rot_exact);
    }
}

/// Frequencies (Hz) of the bending-only pinned-pinned reference model on `n` elements.
fn pinned(n: usize, shear: ShearCoefficient) -> Vec<f64> {
    let s = PinnedBeam { shear, ..BEAM }.model(n).unwrap().assemble().unwrap();
    natural_modes(&s.mass, &s.stiffness, 12).unwrap().frequencies_hz
}

#[test]
fn pinned_pinned_timoshenko_frequencies() {
    // stubby hollow shaft: L/OD = 7.5, shear and rotary inertia lower mode 4 by ~25 %
    let e = BEAM.section();
    let f40 = pinned(40, ShearCoefficient::Hutchinson);
    let f80 = pinned(80, ShearCoefficient::Hutchinson);
    for mode in 1..=4 {
        let exact = BEAM.frequency_hz(mode);
        // each mode appears twice (two planes), identical by symmetry up to round-off
        let (a, b) = (f80[2 * mode - 2], f80[2 * mode - 1]);
        assert!(((a - b) / a).abs() < 1e-9, "planes differ: {a} {b}");
        let err = (a - exact) / exact;
        // the element's shear strain is constant per element, so with shear the frequency
        // error is O(h^2) (see mesh_convergence_order): 3.8e-3 for mode 2 at 8 elements
        // scales to 3.8e-5 at 80; mode 4 has (k h)^2 four times and a shear-energy share
        // about 2.5 times larger, ~4e-4
        assert!(err > 0.0 && err < 6e-4, "mode {mode}: {a} Hz vs {exact} Hz (err {err:e})");
        // Richardson extrapolation of the O(h^2) term recovers the closed form to the
        // next-order (h^4) remainder
        let rich = (4.0 * f80[2 * mode - 2] - f40[2 * mode - 2]) / 3.0;
        let err_r = ((rich - exact) / exact).abs();
        assert!(err_r < 2e-6, "mode {mode}: extrapolated {rich} vs {exact} ({err_r:e})");
    }
    // the closed form really includes shear: Euler-Bernoulli would be far off for mode 3
    let eb =
        (3.0 * PI / L).powi(2) * (e.material.youngs_modulus * e.inertia() / (e.material.density * e.area())).sqrt();
    assert!(eb / (2.0 * PI) > 1.1 * f80[4]);
}

/// Frequency error of mode 2 of the pinned-pinned beam on 4, 8, 16 elements.
fn pinned_errors(shear: ShearCoefficient) -> [f64; 3] {
    // closed form: Timoshenko, or the Rayleigh beam (rotary inertia, no shear) for
    // ShearCoefficient::None
    let exact = PinnedBeam { shear, ..BEAM }.frequency_hz(2);
    [4, 8, 16].map(|n| ((pinned(n, shear)[2] - exact) / exact).abs())
}

#[test]
fn mesh_convergence_order() {
    // Euler-Bernoulli limit (phi = 0): conforming cubic Hermite element with consistent
    // mass, energy-norm error O(h^2), eigenvalue error O(h^4). [3.5, 4.5] allows the
    // pre-asymptotic higher-order terms at 4 elements (kh = pi/2).
    let e = pinned_errors(ShearCoefficient::None);
    for p in [(e[0] / e[1]).log2(), (e[1] / e[2]).log2()] {
        assert!((3.5..=4.5).contains(&p), "Euler-Bernoulli observed order {p} ({e:?})");
    }
    // with shear, Nelson's interdependent interpolation makes the shear strain w' - psi
    // constant per element (exact in statics, O(h) in dynamics where the shear force varies
    // along the element), so the shear-energy part converges at O(h^2): [1.8, 2.3]
    let e = pinned_errors(ShearCoefficient::Hutchinson);
    for p in [(e[0] / e[1]).log2(), (e[1] / e[2]).log2()] {
        assert!((1.8..=2.3).contains(&p), "Timoshenko observed order {p} ({e:?})");
    }
}

#[test]
fn free_free_euler_bernoulli_frequencies() {
    // slender solid rod: L/D = 500, rotary inertia shifts mode 3 by < 2e-5
    let (l, d, n) = (1.0, 0.002, 40);
    let mut m = uniform_beam(n, l, d, 0.0, ShearCoefficient::None);
    fix_all(&mut m, Dof::Ux);
    let s = m.assemble().unwrap();
    let modes = natural_modes(&s.mass, &s.stiffness, m.n_dof()).unwrap();
    let e = element(l, d, 0.0, ShearCoefficient::None);
    let c = (e.material.youngs_modulus * e.inertia() / (e.material.density * e.area() * l.powi(4))).sqrt();
    // 4 rigid-body modes (translation and rotation in each plane): eigenvalues at the
    // round-off level eps * lambda_max of the Cholesky reduction, far below the first
    // elastic one (lambda_5 / lambda_max ~ 1e-14 here, so compare with lambda_5)
    let lmax = *modes.eigenvalues.last().unwrap();
    for i in 0..4 {
        let l = modes.eigenvalues[i].abs();
        assert!(l < 1e-13 * lmax && l < 1e-6 * modes.eigenvalues[4], "rigid mode {i}: {l:e} (max {lmax:e})");
    }
    for (k, bl) in [4.730_040_745, 7.853_204_624, 10.995_607_838].iter().enumerate() {
        let exact = bl * bl * c / (2.0 * PI);
        let f = modes.frequencies_hz[4 + 2 * k];
        let err = ((f - exact) / exact).abs();
        eprintln!("ff mode {k}: {f} vs {exact} err {err:e}");
        // discretisation ~(beta h)^4/720 < 1e-5 plus rotary inertia < 2e-5
        assert!(err < 5e-5, "mode {k}: {f} vs {exact}");
    }
}

#[test]
fn fixed_free_rod_axial_frequencies() {
    // bending DOFs removed; consistent linear rod elements
    let (n, l) = (50, 2.0);
    let mut m = uniform_beam(n, l, 0.05, 0.0, ShearCoefficient::Hutchinson);
    for d in [Dof::Uy, Dof::Uz, Dof::RotY, Dof::RotZ] {
        fix_all(&mut m, d);
    }
    m.fix(0, Dof::Ux).unwrap();
    let s = m.assemble().unwrap();
    let modes = natural_modes(&s.mass, &s.stiffness, 5).unwrap();
    let c = (STEEL.youngs_modulus / STEEL.density).sqrt();
    let h = l / n as f64;
    for j in 1..=5 {
        let k = (2 * j - 1) as f64 * PI / (2.0 * l);
        let exact = k * c / (2.0 * PI);
        // discrete dispersion of consistent linear elements, exact for the sampled sine
        // (symmetric half of a fixed-fixed chain): w^2 = 6 c^2/h^2 (1 - cos kh)/(2 + cos kh)
        let disc = (6.0 * c * c / (h * h) * (1.0 - (k * h).cos()) / (2.0 + (k * h).cos())).sqrt() / (2.0 * PI);
        let f = modes.frequencies_hz[j - 1];
        assert!(((f - disc) / disc).abs() < 1e-10, "mode {j}: {f} vs discrete {disc}");
        // and the continuum within the leading error (kh)^2/24 (consistent mass is stiff)
        let err = (f - exact) / exact;
        assert!(err > 0.0 && err < 1.1 * (k * h).powi(2) / 24.0, "mode {j}: {err:e}");
    }
}

#[test]
fn axial_tension_raises_pinned_beam_frequency() {
    // Euler-Bernoulli, slender: w^2 = w0^2 (1 + P L^2 / (pi^2 E I)) for the first mode
    let (l, d, n) = (1.0, 0.01, 30);
    let e = element(l / n as f64, d, 0.0, ShearCoefficient::None);
    let ei = e.material.youngs_modulus * e.inertia();
    let pcr = PI * PI * ei / (l * l);
    let f_at = |p: f64| {
        let mut m = FeModel::new();
        m.add_nodes(n + 1);
        for k in 0..n {
            m.add_beam(k, k + 1, e, false, p).unwrap();
        }
        fix_all(&mut m, Dof::Ux);
        for node in [0, n] {
            m.fix(node, Dof::Uy).unwrap();
            m.fix(node, Dof::Uz).unwrap();
        }
        let s = m.assemble().unwrap();
        let k = &s.stiffness + &s.geometric;
        natural_modes(&s.mass, &k, 1).unwrap().frequencies_hz[0]
    };
    let f0 = f_at(0.0);
    for ratio in [0.5, 2.0, -0.5, -0.9] {
        let r = (f_at(ratio * pcr) / f0).powi(2);
        let exact = 1.0 + ratio;
        eprintln!("P/Pcr {ratio}: {r} vs {exact}");
        // discretisation of K_P with 30 cubic elements: O(h^4) ~ 1e-7 relative
        assert!(((r - exact) / exact).abs() < 1e-5, "P/Pcr = {ratio}: {r} vs {exact}");
    }
}
