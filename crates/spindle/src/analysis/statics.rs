//! The static preloaded state: the deflected shape along every beam and the bearing
//! reactions.

use serde::Serialize;

use crate::error::Result;
use crate::system::{BeamShape, SpindleSystem};

/// One bearing at the static state.
#[derive(Debug, Clone, Serialize)]
pub struct BearingReaction {
    /// Name in the model.
    pub name: String,
    /// Catalogue type.
    pub r#type: String,
    /// Load the inner ring puts on the bearing (N, N m): `Fx, Fy, Fz, My, Mz`; the
    /// bearing's reaction on the shaft is its opposite. A linear bearing carries no
    /// preload (its rigid offset is ignored).
    pub force: [f64; 5],
    /// Relative displacement inner minus outer ring, including the rigid preload
    /// offset (m, rad): `ux, uy, uz, rot_y, rot_z`.
    pub delta: [f64; 5],
    /// Tangent stiffness k_xx (N/m).
    pub k_axial_n_per_m: f64,
    /// Tangent stiffness k_yy (N/m).
    pub k_radial_n_per_m: f64,
}

/// The static state at one speed.
#[derive(Debug, Clone, Serialize)]
pub struct StaticDeflection {
    /// Speed (rpm).
    pub speed_rpm: f64,
    /// Displacements along every beam (m, rad).
    pub shapes: Vec<BeamShape>,
    /// Bearings.
    pub bearings: Vec<BearingReaction>,
    /// Newton iterations of the static solve.
    pub iterations: usize,
}

/// The static preloaded equilibrium at `rpm` (the model's loads are the preloads; the
/// Jones bearings' centrifugal and gyroscopic ball loads depend on the speed).
pub fn static_deflection(sys: &mut SpindleSystem, rpm: f64) -> Result<StaticDeflection> {
    let st = sys.solve_static(sys.omega_from_rpm(rpm))?;
    let bearings = (sys.bearings.iter().enumerate())
        .map(|(b, s)| BearingReaction {
            name: s.name.clone(),
            r#type: s.type_name.clone(),
            force: st.forces[b],
            delta: st.deltas[b],
            k_axial_n_per_m: st.stiffness[b][0][0],
            k_radial_n_per_m: st.stiffness[b][1][1],
        })
        .collect();
    Ok(StaticDeflection { speed_rpm: rpm, shapes: sys.shape_along_beams(&st.x), bearings, iterations: st.iterations })
}
