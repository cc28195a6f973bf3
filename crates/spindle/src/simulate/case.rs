//! Case files: the schema of a time-simulation case (TOML, SI units) and its checks that
//! need no model. The checks against the model (points on beams, bearing names, defect
//! sizes against the bearing) happen when a [`super::Simulation`] is prepared.

use std::path::Path;

use bearing_jones::Race;
use fe_core::Dof;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::error::{Error, Result, input};
use crate::measurement::{NoiseSpec, SlipSpec};
use crate::model::Spin;

use super::MIN_DT;

/// An unbalance: a force of constant magnitude turning with the shaft,
/// `F_y = F cos(s w t + phase)`, `F_z = F sin(s w t + phase)` with `s` the spin direction.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UnbalanceSpec {
    /// Point, `beam@x` on a rotating beam.
    pub at: String,
    /// Force amplitude (N); or give `mass` and `eccentricity`.
    #[serde(default)]
    pub force: Option<f64>,
    /// Unbalance mass (kg).
    #[serde(default)]
    pub mass: Option<f64>,
    /// Eccentricity (m): `F = m e w^2`.
    #[serde(default)]
    pub eccentricity: Option<f64>,
    /// Phase at t = 0 (degrees, from +y towards +z).
    #[serde(default)]
    pub phase_deg: f64,
}

/// A raceway defect on a bearing of the model.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DefectSpec {
    /// Bearing name.
    pub bearing: String,
    /// `"outer"` or `"inner"`.
    #[serde(serialize_with = "ser_race", deserialize_with = "de_race")]
    pub race: Race,
    /// Azimuth of the defect's leading edge (degrees from +y towards +z); for the inner
    /// race, at t = 0 (it turns with the shaft).
    #[serde(default)]
    pub position_deg: f64,
    /// Length along the race (m).
    pub length: f64,
    /// Depth (m); default [`DEFAULT_DEFECT_DEPTH`].
    #[serde(default)]
    pub depth: Option<f64>,
}

pub use bearing_jones::DEFAULT_DEFECT_DEPTH;

fn ser_race<S: Serializer>(r: &Race, s: S) -> std::result::Result<S::Ok, S::Error> {
    s.serialize_str(match r {
        Race::Outer => "outer",
        Race::Inner => "inner",
    })
}

fn de_race<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<Race, D::Error> {
    match String::deserialize(d)?.as_str() {
        "outer" => Ok(Race::Outer),
        "inner" => Ok(Race::Inner),
        other => Err(serde::de::Error::custom(format!("race = \"{other}\" must be \"outer\" or \"inner\""))),
    }
}

/// An output point and its directions.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Point, `beam@x`.
    pub at: String,
    /// Directions among x, y, z, ry, rz.
    #[serde(serialize_with = "ser_dofs", deserialize_with = "de_dofs")]
    pub directions: Vec<Dof>,
}

fn ser_dofs<S: Serializer>(d: &[Dof], s: S) -> std::result::Result<S::Ok, S::Error> {
    s.collect_seq(d.iter().map(|d| d.name()))
}

fn de_dofs<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<Vec<Dof>, D::Error> {
    Vec::<String>::deserialize(d)?
        .iter()
        .map(|s| {
            s.parse::<Dof>()
                .map_err(|_| serde::de::Error::custom(format!("directions: `{s}` is not one of x, y, z, ry, rz")))
        })
        .collect()
}

/// A time-simulation case file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseSpec {
    /// Label.
    #[serde(default)]
    pub name: String,
    /// Model file, relative to the case file.
    pub model: String,
    /// Speed (rpm).
    pub speed_rpm: f64,
    /// Spin direction override (`1` or `-1`); default the model's.
    #[serde(default)]
    pub spin_direction: Option<Spin>,
    /// Simulated duration (s).
    pub duration: f64,
    /// Time step (s).
    #[serde(default = "default_dt")]
    pub dt: f64,
    /// Keep every n-th step.
    #[serde(default = "one")]
    pub decimation: usize,
    /// Unbalances.
    #[serde(default)]
    pub unbalance: Vec<UnbalanceSpec>,
    /// Defects.
    #[serde(default)]
    pub defects: Vec<DefectSpec>,
    /// Output points.
    pub outputs: Vec<OutputSpec>,
    /// Bearings whose radial stiffness k_yy (N/m) history is recorded.
    #[serde(default)]
    pub stiffness_history: Vec<String>,
    /// Record each bearing's per-ball contact loads (inner race, N).
    #[serde(default)]
    pub contact_loads: bool,
    /// Azimuth of ball 0 at t = 0 (degrees).
    #[serde(default)]
    pub cage_phase_deg: f64,
    /// Newmark gamma/beta/alpha: "average" (default) or an HHT alpha in [-1/3, 0].
    #[serde(default)]
    pub hht_alpha: Option<f64>,
    /// Measurement noise added to the recorded signals (default: none).
    #[serde(default)]
    pub noise: Option<NoiseSpec>,
    /// Cage slip of the Jones bearings (default: none, the kinematic cage speed).
    #[serde(default)]
    pub slip: Option<SlipSpec>,
}

fn default_dt() -> f64 {
    1e-5
}
fn one() -> usize {
    1
}

impl CaseSpec {
    /// Reads and checks a case file.
    pub fn load(path: &Path) -> Result<CaseSpec> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io("reading", path, e))?;
        CaseSpec::parse(&text, &path.display().to_string())
    }

    /// Parses and checks a case from TOML text; `origin` names it in errors.
    pub fn parse(text: &str, origin: &str) -> Result<CaseSpec> {
        let c: CaseSpec = toml::from_str(text).map_err(|e| input!("{origin}: {}", e.to_string().trim_end()))?;
        c.validate().map_err(|e| input!("{origin}: {e}"))?;
        Ok(c)
    }

    /// Checks values (the model-dependent checks happen when the case is prepared).
    pub fn validate(&self) -> std::result::Result<(), String> {
        let pos = |f: &str, v: f64| {
            if v.is_finite() && v > 0.0 { Ok(()) } else { Err(format!("{f} = {v} must be finite and > 0")) }
        };
        if !(self.speed_rpm.is_finite() && self.speed_rpm >= 0.0) {
            return Err(format!("speed_rpm = {} must be finite and >= 0", self.speed_rpm));
        }
        pos("duration", self.duration)?;
        pos("dt", self.dt)?;
        if self.dt < MIN_DT {
            return Err(format!("dt = {:e} s is below {MIN_DT:e} s, too small to be numerically meaningful", self.dt));
        }
        if self.dt > self.duration {
            return Err(format!("dt = {} is longer than duration = {}", self.dt, self.duration));
        }
        if self.decimation == 0 {
            return Err("decimation = 0 must be >= 1".into());
        }
        if let Some(a) = self.hht_alpha
            && !(a.is_finite() && (-1.0 / 3.0..=0.0).contains(&a))
        {
            return Err(format!("hht_alpha = {a} must lie in [-1/3, 0]"));
        }
        for (i, u) in self.unbalance.iter().enumerate() {
            match (u.force, u.mass, u.eccentricity) {
                (Some(f), None, None) => pos(&format!("unbalance[{i}].force"), f)?,
                (None, Some(m), Some(e)) => {
                    pos(&format!("unbalance[{i}].mass"), m)?;
                    pos(&format!("unbalance[{i}].eccentricity"), e)?;
                }
                _ => return Err(format!("unbalance[{i}]: give `force` (N), or `mass` (kg) and `eccentricity` (m)")),
            }
            if !u.phase_deg.is_finite() {
                return Err(format!("unbalance[{i}].phase_deg = {} must be finite", u.phase_deg));
            }
        }
        for (i, d) in self.defects.iter().enumerate() {
            pos(&format!("defects[{i}].length"), d.length)?;
            if let Some(h) = d.depth {
                pos(&format!("defects[{i}].depth"), h)?;
            }
            if !d.position_deg.is_finite() {
                return Err(format!("defects[{i}].position_deg = {} must be finite", d.position_deg));
            }
        }
        if let Some(n) = &self.noise {
            n.validate("noise")?;
        }
        if let Some(s) = &self.slip {
            s.validate("slip")?;
        }
        if self.outputs.is_empty() {
            return Err("outputs: at least one output point is needed".into());
        }
        for (i, o) in self.outputs.iter().enumerate() {
            if o.directions.is_empty() {
                return Err(format!("outputs[{i}].directions: empty"));
            }
        }
        Ok(())
    }
}
