//! Rotordynamic analyses of a [`SpindleSystem`](crate::system::SpindleSystem), each
//! returning plain data (SI units, speeds in rpm where the name says so) for the command
//! line, a report or a binding to render:
//!
//! - [`modes`]: damped or undamped complex modes at a speed on a modal basis grown
//!   until the eigenvalues are converged, with the Jones
//!   bearings at their tangent at that speed;
//! - [`campbell`]: modes over a speed grid tracked by shape (MAC), their crossings with
//!   excitation orders refined by Brent's method (critical speeds);
//! - [`response`]: receptances between several inputs and outputs, and the
//!   steady-state unbalance response against speed;
//! - [`statics`]: the static preloaded state along the beams and the bearing reactions.

pub mod campbell;
pub mod modes;
pub mod response;
pub mod statics;

pub use campbell::{Campbell, CriticalSpeed, Track, campbell_tracked, crossings, mac};
pub use modes::{CAMPBELL_TOLERANCE, MODAL_TOLERANCE, converged_complex_modes, modes_at, whirl_label, whirl_relative};
pub use response::{ProbeResponse, Unbalance, UnbalanceResponse, receptances, unbalance_response};
pub use statics::{BearingReaction, StaticDeflection, static_deflection};
