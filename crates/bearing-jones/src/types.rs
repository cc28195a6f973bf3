//! Plain-data descriptions: materials, bearing geometry, operating point, defects.

use crate::BearingError;
use std::f64::consts::PI;

/// Elastic and inertial constants of a material.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Elastic {
    /// Young's modulus (Pa).
    pub youngs_modulus: f64,
    /// Poisson's ratio (-), in `(-1, 0.5)`.
    pub poisson_ratio: f64,
    /// Density (kg/m^3).
    pub density: f64,
}

impl Elastic {
    /// Bearing steel (AISI 52100): 208 GPa, 0.3, 7800 kg/m^3.
    pub const STEEL: Elastic = Elastic { youngs_modulus: 208e9, poisson_ratio: 0.3, density: 7800.0 };
    /// Silicon nitride (Si3N4) balls: 320 GPa, 0.26, 3200 kg/m^3.
    pub const SILICON_NITRIDE: Elastic = Elastic { youngs_modulus: 320e9, poisson_ratio: 0.26, density: 3200.0 };
}

/// Geometry and materials of an angular-contact (or deep-groove) ball bearing.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct BearingType {
    /// Designation, used in error messages.
    pub name: String,
    /// Number of balls `Z` (>= 3 for a bearing that carries radial and tilt loads).
    pub n_balls: usize,
    /// Ball diameter `D` (m).
    pub ball_diameter: f64,
    /// Pitch diameter `d_m` (m).
    pub pitch_diameter: f64,
    /// Nominal (free, zero-load) contact angle `alpha_0` (rad), in `[0, pi/2)`.
    pub contact_angle: f64,
    /// Inner groove radius over ball diameter `f_i = r_i / D` (-), > 0.5.
    pub f_inner: f64,
    /// Outer groove radius over ball diameter `f_o = r_o / D` (-), > 0.5.
    pub f_outer: f64,
    /// Ball material.
    pub ball: Elastic,
    /// Ring (raceway) material.
    pub race: Elastic,
}

impl BearingType {
    /// Checks every field; the error names the field and the value.
    pub fn validate(&self) -> Result<(), BearingError> {
        let bad = |field: &'static str, value: f64, requirement: &'static str| {
            Err(BearingError::InvalidParameter { bearing: self.name.clone(), field, value, requirement })
        };
        if self.n_balls < 3 {
            return bad("n_balls", self.n_balls as f64, "at least 3 balls");
        }
        if !(self.ball_diameter.is_finite() && self.ball_diameter > 0.0) {
            return bad("ball_diameter", self.ball_diameter, "finite and > 0 (m)");
        }
        if !(self.pitch_diameter.is_finite() && self.pitch_diameter > self.ball_diameter) {
            return bad("pitch_diameter", self.pitch_diameter, "finite and larger than the ball diameter (m)");
        }
        // Z balls of diameter D on the pitch circle d_m each take an angle 2 asin(D/d_m)
        let room = (PI / (self.ball_diameter / self.pitch_diameter).asin()).floor();
        if self.n_balls as f64 > room {
            return Err(BearingError::InvalidParameter {
                bearing: self.name.clone(),
                field: "n_balls",
                value: self.n_balls as f64,
                requirement: "the balls must fit on the pitch circle: n_balls <= pi / asin(ball_diameter / pitch_diameter)",
            });
        }
        if !(self.contact_angle.is_finite() && (0.0..0.5 * PI).contains(&self.contact_angle)) {
            return bad("contact_angle", self.contact_angle, "finite, 0 <= angle < pi/2 (rad)");
        }
        if !(self.f_inner.is_finite() && self.f_inner > 0.5 && self.f_inner < 1.0) {
            return bad("f_inner", self.f_inner, "finite, 0.5 < f_inner < 1 (groove radius / ball diameter)");
        }
        if !(self.f_outer.is_finite() && self.f_outer > 0.5 && self.f_outer < 1.0) {
            return bad("f_outer", self.f_outer, "finite, 0.5 < f_outer < 1 (groove radius / ball diameter)");
        }
        for (mat, names) in [
            (&self.ball, ["ball.youngs_modulus", "ball.poisson_ratio", "ball.density"]),
            (&self.race, ["race.youngs_modulus", "race.poisson_ratio", "race.density"]),
        ] {
            if !(mat.youngs_modulus.is_finite() && mat.youngs_modulus > 0.0) {
                return bad(names[0], mat.youngs_modulus, "finite and > 0 (Pa)");
            }
            if !(mat.poisson_ratio.is_finite() && mat.poisson_ratio > -1.0 && mat.poisson_ratio < 0.5) {
                return bad(names[1], mat.poisson_ratio, "finite, -1 < nu < 0.5");
            }
            if !(mat.density.is_finite() && mat.density >= 0.0) {
                return bad(names[2], mat.density, "finite and >= 0 (kg/m^3)");
            }
        }
        Ok(())
    }
}

/// How the gyroscopic moment of a ball is shared between the raceways (Jones'
/// `lambda_i`, `lambda_o`, with `lambda_i + lambda_o = 2`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum RaceControl {
    /// Both raceways share it: `lambda_i = lambda_o = 1` (the paper's choice).
    #[default]
    Both,
    /// Outer-race control: `lambda_o = 2`, `lambda_i = 0`.
    Outer,
}

impl RaceControl {
    /// `(lambda_i, lambda_o)`.
    pub fn lambdas(self) -> (f64, f64) {
        match self {
            RaceControl::Both => (1.0, 1.0),
            RaceControl::Outer => (0.0, 2.0),
        }
    }
}

/// The operating point of one evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct OperatingPoint {
    /// Shaft (inner ring) angular speed relative to the outer ring (rad/s, signed,
    /// positive about +x).
    pub shaft_speed: f64,
    /// Cage angle (rad): azimuth of ball 0, from +y towards +z.
    pub cage_angle: f64,
    /// Shaft rotation angle (rad) of the inner ring; inner-race defects turn with it.
    pub shaft_angle: f64,
}

/// Which raceway carries a defect.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Race {
    /// The outer raceway (fixed to the housing).
    Outer,
    /// The inner raceway (turns with the shaft).
    Inner,
}

/// Default defect depth (m) for interfaces that let a user omit it: 0.5 mm, deeper than
/// a 1-2 mm spall lets a ball of a spindle bearing sink (tens of micrometres), so that
/// the law-of-cosines geometry, not the depth, limits the ball's travel, as in the
/// paper (which gives no depth).
pub const DEFAULT_DEFECT_DEPTH: f64 = 0.5e-3;

/// A localised raceway defect (a spall modelled as a gap of given length and depth).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Defect {
    /// The raceway.
    pub race: Race,
    /// Azimuth (rad) of the defect's leading edge (edge A, the one a ball reaches
    /// first when the cage turns positively). For an inner-race defect, the azimuth at
    /// `shaft_angle = 0`; it turns with the shaft.
    pub position: f64,
    /// Length along the raceway at the contact radius (m), > 0 and less than the
    /// raceway circumference.
    pub length: f64,
    /// Depth (m), >= 0: the cap on the ball's extra travel into the defect.
    pub depth: f64,
}
