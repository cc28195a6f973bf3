//! The spindle-system model of spindle-dynamics: model and case files, the FE system
//! with its bearings and preload mechanisms, the linearised analyses and the nonlinear
//! time response. The `spindle` command-line tool is built on it (crate `spindle-cli`).
//!
//! ```
//! use spindle_dynamics::{catalogue::Catalogue, model::Model, system::SpindleSystem};
//! # fn main() -> Result<(), spindle_dynamics::Error> {
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/spindles/reference.toml");
//! let model = Model::load(std::path::Path::new(path))?;
//! let mut sys = SpindleSystem::build(&model, &Catalogue::builtin(), &[])?;
//! let modes = sys.natural_modes(sys.omega_from_rpm(0.0), 6)?;
//! assert!(modes.frequencies_hz.iter().all(|f| f.is_finite()));
//! # Ok(()) }
//! ```
#![warn(missing_docs)]

// lets modules refer to this crate as `spindle_dynamics::...`
extern crate self as spindle_dynamics;

pub mod analysis;
pub mod catalogue;
pub mod error;
pub mod measurement;
pub mod mesh;
pub mod model;
pub mod simulate;
pub mod sweep;
pub mod system;

pub use error::{Error, Result};
