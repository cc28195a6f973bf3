//! Reference bearings for tests, benchmarks and validation: the two bearing types of
//! the paper's Table 1 (Li, Cao, Chen 2015), defined once.
//!
//! The same data is in the catalogue the spindle model reads (`data/bearings.toml`);
//! the validation checks that the two agree.

use crate::{BearingType, Elastic};

/// The paper's front bearing, B7010C (Table 1): 21 balls of 7.5 mm on a 65 mm pitch
/// circle, 15 deg nominal contact angle, groove conformities `f_i = f_o = 0.52`;
/// silicon-nitride balls (320 GPa, 0.26; the density 3200 kg/m^3 is not in the paper)
/// in steel rings (210 GPa, 0.3, 7800 kg/m^3). SI units.
pub fn b7010c() -> BearingType {
    BearingType {
        name: "B7010C".into(),
        n_balls: 21,
        ball_diameter: 7.5e-3,
        pitch_diameter: 65e-3,
        contact_angle: 15f64.to_radians(),
        f_inner: 0.52,
        f_outer: 0.52,
        ball: Elastic { youngs_modulus: 320e9, poisson_ratio: 0.26, density: 3200.0 },
        race: Elastic { youngs_modulus: 210e9, poisson_ratio: 0.3, density: 7800.0 },
    }
}

/// The paper's rear bearing, B7007C (Table 1): 17 steel balls of 6.5 mm on a 49 mm
/// pitch circle, 15 deg, `f_i = f_o = 0.52`; steel balls and rings (210 GPa, 0.3,
/// 7800 kg/m^3, the density assumed). SI units.
pub fn b7007c() -> BearingType {
    BearingType {
        name: "B7007C".into(),
        n_balls: 17,
        ball_diameter: 6.5e-3,
        pitch_diameter: 49e-3,
        contact_angle: 15f64.to_radians(),
        f_inner: 0.52,
        f_outer: 0.52,
        ball: Elastic { youngs_modulus: 210e9, poisson_ratio: 0.3, density: 7800.0 },
        race: Elastic { youngs_modulus: 210e9, poisson_ratio: 0.3, density: 7800.0 },
    }
}
