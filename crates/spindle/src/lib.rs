//! The spindle-system model of spindle-dynamics: model files, the FE system with its
//! bearings and preload mechanisms, the analyses, and the command-line subcommands
//! (each in [`cli`], usable as a library: `cli::modal::report(&args)` returns what
//! `spindle modal --json` prints).
#![warn(missing_docs)]

// lets modules refer to this crate as `spindle_dynamics::...` as the binary does
extern crate self as spindle_dynamics;

pub mod catalogue;
pub mod cli;
pub mod measurement;
pub mod mesh;
pub mod model;
pub mod simulate;
pub mod system;
