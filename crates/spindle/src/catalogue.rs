//! The bearing catalogue (`data/bearings.toml`, built into the binary; more files can be
//! loaded). Entries are plain data in SI units; `bearing-jones` turns them into models.

use bearing_kinematics::KinematicGeometry;
use serde::Deserialize;

/// The catalogue shipped with the project.
pub const BUILTIN: &str = include_str!("../../../data/bearings.toml");

/// Elastic and inertial data of a ball or race material.
#[derive(Debug, Clone, Copy, Deserialize, serde::Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MaterialEntry {
    /// Young's modulus (Pa).
    pub youngs_modulus: f64,
    /// Poisson's ratio (-).
    pub poisson_ratio: f64,
    /// Density (kg/m^3).
    pub density: f64,
}

/// One bearing of the catalogue.
#[derive(Debug, Clone, Deserialize, serde::Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BearingEntry {
    /// Designation, e.g. `B7010C`.
    pub name: String,
    /// Number of balls.
    pub n_balls: usize,
    /// Ball diameter (m).
    pub ball_diameter: f64,
    /// Pitch diameter (m).
    pub pitch_diameter: f64,
    /// Nominal contact angle (degrees).
    pub contact_angle_deg: f64,
    /// Inner groove radius / ball diameter (-), > 0.5.
    pub f_inner: Option<f64>,
    /// Outer groove radius / ball diameter (-), > 0.5.
    pub f_outer: Option<f64>,
    /// Ball material.
    pub ball: Option<MaterialEntry>,
    /// Race material.
    pub race: Option<MaterialEntry>,
    /// Where the data come from.
    #[serde(default)]
    pub source: String,
    /// Limiting speed (rpm) from the maker's catalogue; default
    /// [`DEFAULT_SPEED_FACTOR_MM_RPM`] / pitch diameter.
    #[serde(default)]
    pub limiting_speed_rpm: Option<f64>,
}

/// Default speed factor `n d_m` (rpm x mm) of an entry without `limiting_speed_rpm`:
/// the bearing model's own ([`bearing_jones::LIMITING_SPEED_FACTOR`], 2.0e6 mm/min:
/// 30 800 rpm for the B7010C, d_m = 65 mm; 40 800 rpm for the B7007C). One definition
/// for every verb: the analyses refuse speeds above
/// [`bearing_jones::MAX_SPEED_MULTIPLE`] times the limiting speed, as `spindle bearing`
/// does.
pub const DEFAULT_SPEED_FACTOR_MM_RPM: f64 = bearing_jones::LIMITING_SPEED_FACTOR;

impl BearingEntry {
    /// The Jones-model description of this entry; an entry lacking groove conformities
    /// or materials (a kinematics-only entry) gives an error naming the missing field.
    pub fn jones_type(&self) -> crate::error::Result<bearing_jones::BearingType> {
        let missing = |field: &str| {
            crate::error::input!(
                "bearing `{}` has no `{field}` in the catalogue: the Jones model needs it (kinematics-only entry)",
                self.name
            )
        };
        let elastic = |m: Option<MaterialEntry>, field: &str| {
            m.map(|m| bearing_jones::Elastic {
                youngs_modulus: m.youngs_modulus,
                poisson_ratio: m.poisson_ratio,
                density: m.density,
            })
            .ok_or_else(|| missing(field))
        };
        Ok(bearing_jones::BearingType {
            name: self.name.clone(),
            n_balls: self.n_balls,
            ball_diameter: self.ball_diameter,
            pitch_diameter: self.pitch_diameter,
            contact_angle: self.contact_angle_deg.to_radians(),
            f_inner: self.f_inner.ok_or_else(|| missing("f_inner"))?,
            f_outer: self.f_outer.ok_or_else(|| missing("f_outer"))?,
            ball: elastic(self.ball, "ball")?,
            race: elastic(self.race, "race")?,
        })
    }

    /// The limiting speed (rpm): the catalogue's, or [`DEFAULT_SPEED_FACTOR_MM_RPM`]
    /// divided by the pitch diameter in mm.
    pub fn limiting_speed_rpm(&self) -> f64 {
        self.limiting_speed_rpm.unwrap_or(DEFAULT_SPEED_FACTOR_MM_RPM / (self.pitch_diameter * 1e3))
    }

    /// The kinematic geometry at the nominal contact angle.
    pub fn kinematics(&self) -> KinematicGeometry {
        KinematicGeometry {
            n_balls: self.n_balls,
            ball_diameter: self.ball_diameter,
            pitch_diameter: self.pitch_diameter,
            contact_angle: self.contact_angle_deg.to_radians(),
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    bearing: Vec<BearingEntry>,
}

/// A set of bearings looked up by name.
#[derive(Debug, Clone)]
pub struct Catalogue {
    entries: Vec<BearingEntry>,
}

impl Catalogue {
    /// The catalogue shipped with the project.
    pub fn builtin() -> Catalogue {
        Catalogue::parse(BUILTIN, "data/bearings.toml").expect("the built-in catalogue is valid (tested)")
    }

    /// Parses a catalogue file's text; `origin` names it in errors.
    pub fn parse(text: &str, origin: &str) -> crate::error::Result<Catalogue> {
        let f: File = toml::from_str(text).map_err(|e| crate::error::input!("{origin}: {e}"))?;
        for b in &f.bearing {
            b.kinematics().validate().map_err(|e| crate::error::input!("{origin}: bearing `{}`: {e}", b.name))?;
            if let Some(n) = b.limiting_speed_rpm
                && !(n.is_finite() && n > 0.0)
            {
                crate::error::bail!("{origin}: bearing `{}`: limiting_speed_rpm = {n} must be finite and > 0", b.name);
            }
        }
        Ok(Catalogue { entries: f.bearing })
    }

    /// Adds the entries of another catalogue; later entries win on equal names.
    pub fn extend(&mut self, other: Catalogue) {
        for e in other.entries {
            self.entries.retain(|x| x.name != e.name);
            self.entries.push(e);
        }
    }

    /// The entry called `name`, or an error listing the known names.
    pub fn get(&self, name: &str) -> crate::error::Result<&BearingEntry> {
        self.entries.iter().find(|e| e.name == name).ok_or_else(|| {
            let names: Vec<&str> = self.entries.iter().map(|e| e.name.as_str()).collect();
            crate::error::input!("unknown bearing `{name}`; the catalogue has: {}", names.join(", "))
        })
    }

    /// All entries.
    pub fn entries(&self) -> &[BearingEntry] {
        &self.entries
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_parses_and_has_table1() {
        let c = Catalogue::builtin();
        let b = c.get("B7010C").unwrap();
        assert_eq!(b.n_balls, 21);
        assert_eq!(b.ball.unwrap().density, 3200.0);
        assert_eq!(c.get("B7007C").unwrap().ball.unwrap().density, 7800.0);
        let e = c.get("nope").unwrap_err().to_string();
        assert!(e.contains("nope") && e.contains("B7010C"), "{e}");
    }
}
