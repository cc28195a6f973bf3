//! Linear analyses of an assembled model: static solution, undamped modes, structural
//! damping, complex modes at a speed, Campbell diagrams, receptance FRFs and harmonic
//! responses.
//!
//! One submodule per analysis; every public item is re-exported here, so
//! `fe_core::analysis::natural_modes` and friends are the paths to use.
//!
//! Matrix names follow the mathematics (`M`, `C`, `K`, `L`, `Phi`).
#![allow(non_snake_case)]

mod campbell;
mod common;
mod complex_modes;
mod damping;
mod harmonic;
mod krylov;
mod lanczos;
pub(crate) mod real_modes;
mod receptance;
mod statics;

pub use campbell::{Campbell, campbell};
pub use common::{DENSE_MEMORY_LIMIT, dense_modes_fit, sparse_times_dense};
pub use complex_modes::{
    ComplexModes, ModalBasis, WHIRL_THRESHOLD, Whirl, complex_modes, complex_modes_damped, complex_modes_krylov,
    forward_fraction,
};
pub use damping::{Damping, structural_damping};
pub use harmonic::{FULL_MODAL_BASIS_MAX, HarmonicSolver, harmonic_response, harmonic_response_damped};
pub use real_modes::{DECOUPLING_TOL, RealModes, natural_modes, symmetric_eigen};
pub use receptance::{FrfMethod, receptance, receptance_damped, receptance_with};
pub use statics::static_solve;
