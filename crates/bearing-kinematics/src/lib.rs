//! Rolling-bearing kinematics without slip: cage speed, ball azimuths and the
//! characteristic defect frequencies of a bearing with a stationary or rotating outer
//! race.
//!
//! This crate is the single definition of these formulas in the workspace: the Jones
//! bearing model (`bearing-jones`) uses it to move its balls, the diagnosis crate
//! (`diag`) uses it to know which lines to look for.
//!
//! Conventions: the bearing axis is x; a ball's azimuth is measured from +y towards +z
//! (right-handed about +x); speeds are signed (positive = rotation about +x).
//!
//! With `gamma = (d / d_m) cos(alpha)` (ball diameter `d`, pitch diameter `d_m`,
//! contact angle `alpha`) and race rotation frequencies `f_i` (inner), `f_o` (outer):
//!
//! - cage (fundamental train) frequency `FTF = [f_i (1 - gamma) + f_o (1 + gamma)] / 2`
//!   (the paper's eq. 7 when `f_o = 0`);
//! - outer-race ball-pass frequency `BPFO = Z |FTF - f_o|`;
//! - inner-race ball-pass frequency `BPFI = Z |f_i - FTF|`;
//! - ball spin frequency relative to the cage
//!   `BSF = d_m / (2 d) |f_i - f_o| (1 - gamma^2)`; a ball defect strikes both races,
//!   so its line in an envelope spectrum is `2 BSF`.
//!
//! # Example
//!
//! ```
//! use bearing_kinematics::KinematicGeometry;
//! // B7010C angular-contact bearing: 21 balls of 7.5 mm on a 65 mm pitch circle, 15 deg
//! let g = KinematicGeometry { n_balls: 21, ball_diameter: 7.5e-3, pitch_diameter: 65e-3,
//!     contact_angle: 15f64.to_radians() };
//! g.validate().unwrap();
//! // at 1000 rpm (Hz): BPFO = Z fr (1 - gamma) / 2, BPFI = Z fr (1 + gamma) / 2
//! let f = g.frequencies(1000.0 / 60.0);
//! // Li, Cao, Chen (2015), Table 1: 155.5 and 194.5 Hz, printed to 0.1 Hz (+-0.05)
//! assert!((f.bpfo - 155.5).abs() < 0.05, "{}", f.bpfo);
//! assert!((f.bpfi - 194.5).abs() < 0.05, "{}", f.bpfi);
//! // the two ball-pass frequencies add up to Z times the shaft rate
//! assert!((f.bpfo + f.bpfi - 21.0 * f.shaft).abs() < 1e-9);
//! ```
#![warn(missing_docs)]

use std::f64::consts::PI;

/// Geometry that fixes a ball bearing's kinematics.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct KinematicGeometry {
    /// Number of rolling elements `Z`.
    pub n_balls: usize,
    /// Ball (rolling element) diameter `d` (m).
    pub ball_diameter: f64,
    /// Pitch diameter `d_m` (m).
    pub pitch_diameter: f64,
    /// Contact angle `alpha` (rad); the nominal one, or the operating one where known.
    pub contact_angle: f64,
}

/// Errors of invalid geometry.
#[derive(Debug, Clone, PartialEq)]
pub enum GeometryError {
    /// A field is not a finite number in its admissible range.
    Invalid {
        /// Name of the field.
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// What the field must satisfy.
        requirement: &'static str,
    },
}

impl std::fmt::Display for GeometryError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            GeometryError::Invalid { field, value, requirement } => {
                write!(f, "bearing geometry: `{field}` = {value} is invalid: {requirement}")
            }
        }
    }
}

impl std::error::Error for GeometryError {}

/// The characteristic frequencies of a bearing at one operating speed (Hz).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FaultFrequencies {
    /// Inner-race (shaft) rotation frequency (Hz).
    pub shaft: f64,
    /// Fundamental train (cage) frequency (Hz), absolute.
    pub ftf: f64,
    /// Ball spin frequency relative to the cage (Hz).
    pub bsf: f64,
    /// Ball pass frequency, outer race (Hz).
    pub bpfo: f64,
    /// Ball pass frequency, inner race (Hz).
    pub bpfi: f64,
}

impl KinematicGeometry {
    /// Checks that every field is finite and physically admissible
    /// (`Z >= 1`, `0 < d < d_m`, `|alpha| < pi/2`).
    pub fn validate(&self) -> Result<(), GeometryError> {
        let bad = |field, value, requirement| Err(GeometryError::Invalid { field, value, requirement });
        if self.n_balls == 0 {
            return bad("n_balls", 0.0, "at least one rolling element");
        }
        if !(self.ball_diameter.is_finite() && self.ball_diameter > 0.0) {
            return bad("ball_diameter", self.ball_diameter, "finite and > 0 (m)");
        }
        if !(self.pitch_diameter.is_finite() && self.pitch_diameter > self.ball_diameter) {
            return bad("pitch_diameter", self.pitch_diameter, "finite and larger than the ball diameter (m)");
        }
        if !(self.contact_angle.is_finite() && self.contact_angle.abs() < 0.5 * PI) {
            return bad("contact_angle", self.contact_angle, "finite, |angle| < 90 deg (rad)");
        }
        Ok(())
    }

    /// `gamma = (d / d_m) cos(alpha)`.
    pub fn gamma(&self) -> f64 {
        self.ball_diameter / self.pitch_diameter * self.contact_angle.cos()
    }

    /// Cage angular speed (rad/s) for inner- and outer-race angular speeds (rad/s).
    pub fn cage_speed(&self, inner: f64, outer: f64) -> f64 {
        let g = self.gamma();
        0.5 * (inner * (1.0 - g) + outer * (1.0 + g))
    }

    /// Ball spin angular speed about its own axis, relative to the cage (rad/s).
    pub fn ball_spin_speed(&self, inner: f64, outer: f64) -> f64 {
        let g = self.gamma();
        0.5 * self.pitch_diameter / self.ball_diameter * (inner - outer) * (1.0 - g * g)
    }

    /// Characteristic frequencies (Hz) for a shaft (inner race) at `shaft_hz` and a
    /// stationary outer race.
    pub fn frequencies(&self, shaft_hz: f64) -> FaultFrequencies {
        self.frequencies_with_outer(shaft_hz, 0.0)
    }

    /// Characteristic frequencies (Hz) for inner race at `inner_hz` and outer race at
    /// `outer_hz`.
    pub fn frequencies_with_outer(&self, inner_hz: f64, outer_hz: f64) -> FaultFrequencies {
        let z = self.n_balls as f64;
        let ftf = self.cage_speed(inner_hz, outer_hz);
        FaultFrequencies {
            shaft: inner_hz,
            ftf,
            bsf: self.ball_spin_speed(inner_hz, outer_hz).abs(),
            bpfo: z * (ftf - outer_hz).abs(),
            bpfi: z * (inner_hz - ftf).abs(),
        }
    }

    /// Azimuth (rad, from +y towards +z) of ball `k` at time `t` (s), the balls being
    /// evenly spaced, ball 0 at `phi0` (rad) at `t = 0`, the cage turning at
    /// `cage_speed` (rad/s). Not wrapped.
    pub fn ball_azimuth(&self, k: usize, phi0: f64, cage_speed: f64, t: f64) -> f64 {
        phi0 + 2.0 * PI * k as f64 / self.n_balls as f64 + cage_speed * t
    }
}

/// Wraps an angle (rad) to `[0, 2 pi)`.
pub fn wrap_2pi(angle: f64) -> f64 {
    let a = angle.rem_euclid(2.0 * PI);
    if a >= 2.0 * PI { 0.0 } else { a }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mfpt() -> KinematicGeometry {
        // MFPT test-rig bearing (inches -> m).
        KinematicGeometry {
            n_balls: 8,
            ball_diameter: 0.235 * 0.0254,
            pitch_diameter: 1.245 * 0.0254,
            contact_angle: 0.0,
        }
    }

    #[test]
    fn mfpt_published_multiples() {
        // Published kinematic multiples of fr (4 significant digits).
        let f = mfpt().frequencies(25.0);
        assert!((f.bpfo / 25.0 - 3.245).abs() < 5e-4, "{f:?}");
        assert!((f.bpfi / 25.0 - 4.755).abs() < 5e-4, "{f:?}");
        assert!((f.bsf / 25.0 - 2.555).abs() < 5e-4, "{f:?}");
        assert!((f.ftf / 25.0 - 0.4056).abs() < 5e-5, "{f:?}");
    }

    #[test]
    fn b7010c_table1_at_1000_rpm() {
        // Table 1 of the paper, nominal 15 deg: BPFO 155.5 Hz, BPFI 194.5 Hz (0.1 Hz).
        let g = KinematicGeometry {
            n_balls: 21,
            ball_diameter: 7.5e-3,
            pitch_diameter: 65e-3,
            contact_angle: 15f64.to_radians(),
        };
        let f = g.frequencies(1000.0 / 60.0);
        assert!((f.bpfo - 155.5).abs() < 0.1, "{f:?}");
        assert!((f.bpfi - 194.5).abs() < 0.1, "{f:?}");
        // identities: BPFO + BPFI = Z fr, BPFO = Z FTF
        assert!((f.bpfo + f.bpfi - 21.0 * f.shaft).abs() < 1e-9);
        assert!((f.bpfo - 21.0 * f.ftf).abs() < 1e-9);
    }

    #[test]
    fn rotating_outer_race_is_relative() {
        // Only the relative race speed matters for BPFO/BPFI/BSF.
        let g = mfpt();
        let a = g.frequencies_with_outer(25.0, 0.0);
        let b = g.frequencies_with_outer(35.0, 10.0);
        assert!((a.bpfo - b.bpfo).abs() < 1e-9 && (a.bpfi - b.bpfi).abs() < 1e-9);
        assert!((a.bsf - b.bsf).abs() < 1e-9);
        assert!((b.ftf - a.ftf - 10.0).abs() < 1e-9);
    }

    #[test]
    fn validation_names_field() {
        let mut g = mfpt();
        g.pitch_diameter = g.ball_diameter * 0.5;
        let e = g.validate().unwrap_err().to_string();
        assert!(e.contains("pitch_diameter"), "{e}");
        g = mfpt();
        g.contact_angle = f64::NAN;
        assert!(g.validate().unwrap_err().to_string().contains("contact_angle"));
    }

    #[test]
    fn azimuth_and_wrap() {
        let g = mfpt();
        let a = g.ball_azimuth(2, 0.1, 3.0, 0.5);
        assert!((a - (0.1 + PI / 2.0 + 1.5)).abs() < 1e-12);
        assert!((wrap_2pi(-0.5) - (2.0 * PI - 0.5)).abs() < 1e-12);
        assert!(wrap_2pi(7.0) < 2.0 * PI);
    }
}
