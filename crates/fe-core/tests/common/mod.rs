//! Shared builders for the integration tests (thin panicking wrappers of
//! [`fe_core::testing`]).
#![allow(dead_code)]

use fe_core::{BeamElement, Dof, FeModel, Material, ShearCoefficient};

pub const STEEL: Material = fe_core::testing::STEEL;

pub fn element(l: f64, od: f64, id: f64, shear: ShearCoefficient) -> BeamElement {
    fe_core::testing::steel_element(l, od, id, shear)
}

/// A uniform beam of `n` elements on nodes `0..=n`, not rotating, no axial force.
pub fn uniform_beam(n: usize, l: f64, od: f64, id: f64, shear: ShearCoefficient) -> FeModel {
    fe_core::testing::uniform_beam(n, l, od, id, shear).unwrap()
}

pub fn fix_all(m: &mut FeModel, dof: Dof) {
    fe_core::testing::fix_all(m, dof).unwrap()
}
