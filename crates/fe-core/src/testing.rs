//! Reference cases with closed-form answers, shared by the crate's tests, the validation
//! report and the benchmarks, so that each case is written once.
//!
//! The main case is the pinned-pinned (simply supported) uniform Timoshenko beam, whose
//! bending frequencies solve a quadratic in `omega^2` for each wavenumber `k = n pi / L`
//! (shear deformation and rotary inertia included). A spindle-like stepped rotor on four
//! bearing springs serves the reduction tests and benchmarks. Units are SI (m, kg, Pa,
//! rad/s, Hz).

use std::f64::consts::PI;

use crate::{BeamElement, Coupling5, Disk, Dof, FeError, FeModel, Material, ShearCoefficient};

/// Structural steel of the reference cases: E = 210 GPa, nu = 0.3, rho = 7850 kg/m^3.
pub const STEEL: Material = Material { youngs_modulus: 2.1e11, poisson_ratio: 0.3, density: 7850.0 };

/// A steel tube element of length `l`, outer and inner diameters `od`, `id` (m).
pub fn steel_element(l: f64, od: f64, id: f64, shear: ShearCoefficient) -> BeamElement {
    BeamElement { length: l, outer_diameter: od, inner_diameter: id, material: STEEL, shear }
}

/// A uniform steel beam of `n` equal elements on nodes `0..=n` along a length `l`, not
/// rotating, without axial force, nothing fixed.
pub fn uniform_beam(n: usize, l: f64, od: f64, id: f64, shear: ShearCoefficient) -> Result<FeModel, FeError> {
    let mut m = FeModel::new();
    m.add_nodes(n + 1);
    for e in 0..n {
        m.add_beam(e, e + 1, steel_element(l / n as f64, od, id, shear), false, 0.0)?;
    }
    Ok(m)
}

/// Fixes `dof` at every node of `m`.
pub fn fix_all(m: &mut FeModel, dof: Dof) -> Result<(), FeError> {
    for n in 0..m.n_nodes() {
        m.fix(n, dof)?;
    }
    Ok(())
}

/// Lower-branch root `omega` (rad/s) of the simply supported Timoshenko beam's frequency
/// equation for the wavenumber `k = n pi / l`, with the section and material of `e` (its
/// length is not used):
/// `E I k^4 - w^2 (rho A + rho I k^2 + E I rho k^2 / (kappa G)) + w^4 rho^2 I / (kappa G) = 0`.
/// Needs a shear coefficient `kappa > 0` (see [`pinned_rayleigh`] for `kappa -> inf`).
pub fn pinned_timoshenko(e: &BeamElement, l: f64, n: usize) -> f64 {
    let k = n as f64 * PI / l;
    let (ei, rho, a, i) = (e.material.youngs_modulus * e.inertia(), e.material.density, e.area(), e.inertia());
    let kg = e.shear_coefficient() * e.material.shear_modulus();
    let qa = rho * rho * i / kg;
    let qb = -(rho * a + rho * i * k * k + ei * rho * k * k / kg);
    let qc = ei * k.powi(4);
    // lower root of qa x^2 + qb x + qc = 0, in the cancellation-free form
    let x = 2.0 * qc / (-qb + (qb * qb - 4.0 * qa * qc).sqrt());
    x.sqrt()
}

/// `omega` (rad/s) of mode `n` of the simply supported Rayleigh beam (rotary inertia, no
/// shear deformation): `w^2 = E I k^4 / (rho A + rho I k^2)`, `k = n pi / l`.
pub fn pinned_rayleigh(e: &BeamElement, l: f64, n: usize) -> f64 {
    let k = n as f64 * PI / l;
    let (ei, rho) = (e.material.youngs_modulus * e.inertia(), e.material.density);
    (ei * k.powi(4) / (rho * e.area() + rho * e.inertia() * k * k)).sqrt()
}

/// The pinned-pinned reference beam: a stubby hollow steel shaft (L/OD = 7.5) where shear
/// and rotary inertia lower the fourth bending frequency by about 25 %.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PinnedBeam {
    /// Length (m).
    pub length: f64,
    /// Outer diameter (m).
    pub outer_diameter: f64,
    /// Inner diameter (m).
    pub inner_diameter: f64,
    /// Shear model of the elements.
    pub shear: ShearCoefficient,
}

impl PinnedBeam {
    /// The reference geometry: L = 0.6 m, OD = 0.08 m, ID = 0.03 m, steel ([`STEEL`]).
    pub const fn reference(shear: ShearCoefficient) -> PinnedBeam {
        PinnedBeam { length: 0.6, outer_diameter: 0.08, inner_diameter: 0.03, shear }
    }

    /// The beam's section and material as one element of the full length (for the closed
    /// forms).
    pub fn section(&self) -> BeamElement {
        steel_element(self.length, self.outer_diameter, self.inner_diameter, self.shear)
    }

    /// The bending-only model on `n` equal elements: axial DOFs fixed everywhere (so that
    /// rod modes do not interleave), `uy` and `uz` fixed at both ends, rotations free.
    /// Every bending frequency appears twice (two identical planes).
    pub fn model(&self, n: usize) -> Result<FeModel, FeError> {
        let mut m = uniform_beam(n, self.length, self.outer_diameter, self.inner_diameter, self.shear)?;
        fix_all(&mut m, Dof::Ux)?;
        for node in [0, n] {
            m.fix(node, Dof::Uy)?;
            m.fix(node, Dof::Uz)?;
        }
        Ok(m)
    }

    /// Closed-form natural frequency (Hz) of bending mode `n >= 1` (half-waves): the
    /// Timoshenko beam's, or the Rayleigh beam's for [`ShearCoefficient::None`].
    pub fn frequency_hz(&self, n: usize) -> f64 {
        let e = self.section();
        let omega = match self.shear {
            ShearCoefficient::None => pinned_rayleigh(&e, self.length, n),
            _ => pinned_timoshenko(&e, self.length, n),
        };
        omega / (2.0 * PI)
    }
}

/// Nodes of the four bearings of [`spindle_like`] with `n_el` elements.
pub fn bearing_nodes(n_el: usize) -> [usize; 4] {
    [n_el / 10, n_el / 5, 4 * n_el / 5, 8 * n_el / 9]
}

/// A spindle-like rotating stepped hollow shaft (0.5 m; OD 70/60/50 mm, bore 30 mm) of
/// `n_el` elements, a tool holder at the nose (node 0) and a pulley at the rear, on four
/// bearing springs to ground (front pair stiff axially, rear pair floating). 99 elements
/// give 500 DOFs; every DOF is free (the springs restrain the rigid-body motions).
pub fn spindle_like(n_el: usize) -> Result<FeModel, FeError> {
    let mut m = FeModel::new();
    m.add_nodes(n_el + 1);
    let h = 0.5 / n_el as f64;
    for k in 0..n_el {
        let od = if k < n_el / 3 {
            0.07
        } else if k < 2 * n_el / 3 {
            0.06
        } else {
            0.05
        };
        m.add_beam(k, k + 1, steel_element(h, od, 0.03, ShearCoefficient::Hutchinson), true, 0.0)?;
    }
    m.add_disk(0, Disk::tube(0.09, 0.03, 0.06, 7800.0), true)?;
    m.add_disk(n_el, Disk::tube(0.12, 0.05, 0.03, 7800.0), true)?;
    for (j, node) in bearing_nodes(n_el).into_iter().enumerate() {
        let (ka, kr) = if j < 2 { (1e8, 3e8) } else { (1e6, 1.5e8) };
        m.add_coupling(node, None, Coupling5::diagonal([ka, kr, kr, 2e3, 2e3], [0.0; 5]))?;
    }
    Ok(m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_forms_agree_in_the_slender_limit_and_differ_for_the_stubby_beam() {
        // for a slender beam (L/OD = 1000) shear is negligible: Timoshenko -> Rayleigh to
        // O((k r)^2 E/(kappa G)) ~ 1e-6 for mode 1
        let slender =
            PinnedBeam { length: 10.0, outer_diameter: 0.01, inner_diameter: 0.0, shear: ShearCoefficient::Hutchinson };
        let (t, r) = (slender.frequency_hz(1), PinnedBeam { shear: ShearCoefficient::None, ..slender }.frequency_hz(1));
        assert!(((t - r) / r).abs() < 1e-5, "{t} vs {r}");
        // the reference beam: shear lowers mode 4 by more than 10 % against Rayleigh
        let b = PinnedBeam::reference(ShearCoefficient::Hutchinson);
        let rb = PinnedBeam::reference(ShearCoefficient::None);
        assert!(b.frequency_hz(4) < 0.9 * rb.frequency_hz(4));
        // and the model has the expected free DOFs: 81 nodes x 4 bending DOFs - 4 fixed
        assert_eq!(b.model(80).unwrap().n_dof(), 81 * 4 - 4);
    }
}
