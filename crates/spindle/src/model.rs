//! Spindle model files (TOML, SI units) and their validation.
//!
//! A model describes beams (rotating shaft, stationary housing, drawbar ...) as lists of
//! tubular segments along the spindle axis, and what sits on them: disks, mass sleeves,
//! linear springs and ball bearings. Positions are always given in metres along a named
//! beam (`"shaft@0.053"`), never as node numbers: the mesh is generated (see
//! [`crate::mesh`]). The format is documented with a full example in
//! `data/spindles/FORMAT.md`.
//!
//! Parsing is strict: unknown fields are errors (a misspelt field must not be silently
//! ignored), and every semantic error names the field path and the offending value,
//! e.g. ``beams[0].segments[2].id = 0.06 must be smaller than od = 0.05``.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

/// An error in a model file: where it is and what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{origin}: {message}")]
pub struct ModelError {
    /// File name or other origin of the text.
    pub origin: String,
    /// What is wrong, naming the field path and the value.
    pub message: String,
}

/// Shear coefficient choice of the Timoshenko elements, as written in a model file:
/// `"hutchinson"`, `"cowper"`, `"none"` (Euler-Bernoulli) or a number.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ShearSpec {
    /// A named formula.
    Named(ShearName),
    /// A fixed shear coefficient `kappa` (-).
    Value(f64),
}

/// Named shear-coefficient formulas for hollow circular sections.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ShearName {
    /// Hutchinson (2001).
    Hutchinson,
    /// Cowper (1966).
    Cowper,
    /// No shear deformation (Euler-Bernoulli beam).
    None,
}

impl Default for ShearSpec {
    fn default() -> Self {
        ShearSpec::Named(ShearName::Hutchinson)
    }
}

/// Linear elastic material.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// Young's modulus (Pa).
    pub youngs_modulus: f64,
    /// Poisson's ratio (-).
    pub poisson_ratio: f64,
    /// Density (kg/m^3).
    pub density: f64,
}

/// One tubular segment of a beam.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentSpec {
    /// Start position along the axis (m).
    pub x0: f64,
    /// End position along the axis (m), `> x0`.
    pub x1: f64,
    /// Outer diameter (m).
    pub od: f64,
    /// Inner diameter (m), `0 <= id < od`.
    #[serde(default)]
    pub id: f64,
    /// Material name (a key of `[materials]`).
    pub material: String,
    /// Number of elements in this segment (overrides the beam's maximum length).
    #[serde(default)]
    pub elements: Option<usize>,
}

/// A beam: rotating (shaft) or stationary (housing, drawbar ...).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BeamSpec {
    /// Unique name, used in points (`name@x`).
    pub name: String,
    /// Whether the beam spins at the spindle speed (gyroscopic terms).
    #[serde(default)]
    pub rotating: bool,
    /// Maximum element length (m); default [`DEFAULT_MAX_ELEMENT_LENGTH`].
    #[serde(default)]
    pub max_element_length: Option<f64>,
    /// Contiguous segments, in increasing x.
    pub segments: Vec<SegmentSpec>,
}

/// Default maximum element length (m).
pub const DEFAULT_MAX_ELEMENT_LENGTH: f64 = 0.01;

/// Largest mesh (nodes over all beams) a model may have: 20 000 nodes, 100 000 DOFs.
/// A 0.1 mm mesh of the reference spindle has about 12 000 nodes (60 000 DOFs); the sparse analyses
/// (static solve, subspace modes, reduced complex modes, FRF, time integration) need
/// some hundreds of MB at the limit. Checked before meshing, so that a 1000 m segment
/// or `elements = 1000000000` is refused at once.
pub const MAX_NODES: usize = 20_000;

/// Largest rigid preload offset accepted (m): 0.1 mm. Spindle bearings are preloaded by
/// 2-30 um; at 0.1 mm a B7010C carries 30 kN axially, three times its static load
/// rating, and larger offsets have no static equilibrium the Jones model can reach.
pub const MAX_PRELOAD_OFFSET: f64 = 1e-4;

/// Largest constant-force preload accepted (N): 100 kN, twenty times the heaviest
/// spindle preload.
pub const MAX_PRELOAD_FORCE: f64 = 1e5;

/// Physical ranges of material properties accepted by the loader: Young's modulus
/// (Pa) from soft elastomers to diamond, density (kg/m^3) from foams to osmium.
pub const YOUNGS_MODULUS_RANGE: (f64, f64) = (1e5, 1.2e12);
/// See [`YOUNGS_MODULUS_RANGE`].
pub const DENSITY_RANGE: (f64, f64) = (1.0, 2.3e4);
/// Poisson's ratio range accepted: the thermodynamic range is (-1, 0.5); auxetic
/// materials reach about -0.8, and beyond -0.9 the shear modulus `E / (2 (1 + nu))`
/// exceeds 10 E, which makes the Timoshenko shear terms numerically meaningless.
pub const POISSON_RATIO_RANGE: (f64, f64) = (-0.9, 0.5);

/// A rigid disk at a point: either its inertia data or a tube (od, id, thickness) of a
/// material.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DiskSpec {
    /// Label for reports.
    #[serde(default)]
    pub name: String,
    /// Where: `beam@x`.
    pub at: String,
    /// Mass (kg), with `diametral_inertia` and `polar_inertia`.
    #[serde(default)]
    pub mass: Option<f64>,
    /// Diametral moment of inertia (kg m^2).
    #[serde(default)]
    pub diametral_inertia: Option<f64>,
    /// Polar moment of inertia (kg m^2).
    #[serde(default)]
    pub polar_inertia: Option<f64>,
    /// Tube outer diameter (m), with `id`, `thickness`, `material`.
    #[serde(default)]
    pub od: Option<f64>,
    /// Tube inner diameter (m).
    #[serde(default)]
    pub id: Option<f64>,
    /// Tube axial thickness (m).
    #[serde(default)]
    pub thickness: Option<f64>,
    /// Material name of the tube.
    #[serde(default)]
    pub material: Option<String>,
}

/// Mass and inertia of a tube over an interval of a beam, without stiffness.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SleeveSpec {
    /// Label for reports.
    #[serde(default)]
    pub name: String,
    /// Beam name.
    pub beam: String,
    /// Start (m).
    pub x0: f64,
    /// End (m).
    pub x1: f64,
    /// Outer diameter (m).
    pub od: f64,
    /// Inner diameter (m).
    pub id: f64,
    /// Material name (its density is used).
    #[serde(default)]
    pub material: Option<String>,
    /// Density (kg/m^3), instead of a material.
    #[serde(default)]
    pub density: Option<f64>,
    /// Fraction of the tube volume filled (-), e.g. 0.6 for a disc-spring stack.
    #[serde(default)]
    pub fill: Option<f64>,
    /// Total mass (kg), instead of material/density and fill: the density is scaled so
    /// that the tube has this mass.
    #[serde(default)]
    pub mass: Option<f64>,
}

/// A linear spring/damper between two points or from a point to ground, on the 5 DOFs
/// `ux, uy, uz, rot_y, rot_z`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpringSpec {
    /// Label for reports.
    #[serde(default)]
    pub name: String,
    /// First point, `beam@x`.
    pub a: String,
    /// Second point, `beam@x`, or `"ground"`.
    pub b: String,
    /// Stiffnesses (N/m, N/m, N/m, N m/rad, N m/rad).
    pub stiffness: [f64; 5],
    /// Damping coefficients (N s/m, ..., N m s/rad); default zero.
    #[serde(default)]
    pub damping: [f64; 5],
}

/// How a bearing set is mounted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Arrangement {
    /// Back-to-back (DB): the contact lines diverge towards the shaft axis outside the
    /// pair; the first bearing (lower x) is loaded when the shaft moves towards +x.
    O,
    /// Face-to-face (DF): the first bearing (lower x) is loaded when the shaft moves
    /// towards -x.
    X,
    /// Tandem (DT): all bearings loaded by the same shaft direction
    /// (`tandem_direction`).
    T,
}

/// Preload of a bearing set.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum PreloadSpec {
    /// Rigid (position) preload: each bearing's rings are offset axially by `offset`
    /// (m) from zero-load contact, in the bearing's loading direction.
    Rigid {
        /// Axial offset per bearing from zero-load contact (m).
        offset: f64,
    },
    /// Constant-force preload: the set's outer rings sit in a sleeve that slides in the
    /// housing and is pushed by a spring of force `force` (N, shared by the set's
    /// bearings) and axial stiffness `spring_stiffness` (N/m, soft).
    Spring {
        /// Spring force on the sleeve (N), shared by the set.
        force: f64,
        /// Axial stiffness of the preload spring (N/m).
        spring_stiffness: f64,
        /// Mass of the sliding sleeve with the set's outer rings (kg); default
        /// [`DEFAULT_SLEEVE_MASS`].
        #[serde(default)]
        sleeve_mass: Option<f64>,
        /// Radial stiffness of the sleeve's sliding fit in the housing (N/m); default
        /// [`DEFAULT_SLEEVE_RADIAL_STIFFNESS`].
        #[serde(default)]
        sleeve_radial_stiffness: Option<f64>,
    },
}

/// Default mass of a constant-preload sleeve with its outer rings (kg).
pub const DEFAULT_SLEEVE_MASS: f64 = 0.5;
/// Default radial stiffness of a sleeve's sliding fit (N/m): a stiff fit, of the order
/// of the housing mounts.
pub const DEFAULT_SLEEVE_RADIAL_STIFFNESS: f64 = 1e9;

/// Linear stand-in stiffness of a bearing (used when `model = "linear"`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinearBearingSpec {
    /// Radial stiffness, each of y and z (N/m).
    pub radial: f64,
    /// Axial stiffness (N/m).
    pub axial: f64,
    /// Tilt stiffness, each of rot_y and rot_z (N m/rad).
    #[serde(default)]
    pub tilt: f64,
    /// Radial damping (N s/m).
    #[serde(default)]
    pub radial_damping: f64,
    /// Axial damping (N s/m).
    #[serde(default)]
    pub axial_damping: f64,
}

/// Which bearing model a bearing uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum BearingModelKind {
    /// Jones' quasi-static model (`bearing-jones`), linearised at the static state for
    /// modal/FRF analyses.
    #[default]
    Jones,
    /// A linear spring with the `linear` stiffnesses.
    Linear,
}

/// One ball bearing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BearingSpec {
    /// Unique name (used by cases to place defects).
    pub name: String,
    /// Catalogue designation, e.g. `"B7010C"`.
    #[serde(rename = "type")]
    pub bearing_type: String,
    /// Inner-ring point, `beam@x` on a rotating beam.
    pub shaft: String,
    /// Outer-ring point, `beam@x`, or `"ground"`.
    pub housing: String,
    /// Bearing model.
    #[serde(default)]
    pub model: BearingModelKind,
    /// Stiffness of the linear stand-in.
    #[serde(default)]
    pub linear: Option<LinearBearingSpec>,
}

/// A set of bearings mounted together (a pair, a triplet ...), with its arrangement and
/// preload.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BearingSetSpec {
    /// Label.
    pub name: String,
    /// Bearing names, in increasing x.
    pub bearings: Vec<String>,
    /// Arrangement.
    pub arrangement: Arrangement,
    /// For tandem sets: `"+x"` (loaded when the shaft moves towards +x relative to the
    /// outer rings) or `"-x"`.
    #[serde(default)]
    pub tandem_direction: Option<String>,
    /// Preload.
    pub preload: PreloadSpec,
}

/// Structural damping of the whole model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DampingSpec {
    /// Modal damping ratio applied to every undamped mode (-).
    #[serde(default)]
    pub modal_ratio: Option<f64>,
    /// Rayleigh mass coefficient alpha (1/s): C = alpha M + beta K.
    #[serde(default)]
    pub rayleigh_alpha: Option<f64>,
    /// Rayleigh stiffness coefficient beta (s).
    #[serde(default)]
    pub rayleigh_beta: Option<f64>,
}

/// A whole spindle model file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSpec {
    /// Title.
    #[serde(default)]
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Nominal spindle speed (rpm) for analyses that are not given one.
    #[serde(default)]
    pub speed_rpm: f64,
    /// Spin direction: +1 (about +x, from +y towards +z) or -1.
    #[serde(default = "one")]
    pub spin_direction: f64,
    /// Shear coefficient of every beam element.
    #[serde(default)]
    pub shear: ShearSpec,
    /// Whether the paper's centrifugal term -w^2 M_C is included (see ARCHITECTURE.md).
    #[serde(default)]
    pub centrifugal_softening: bool,
    /// Structural damping.
    #[serde(default)]
    pub damping: Option<DampingSpec>,
    /// Materials by name.
    pub materials: BTreeMap<String, MaterialSpec>,
    /// Beams.
    pub beams: Vec<BeamSpec>,
    /// Disks.
    #[serde(default)]
    pub disks: Vec<DiskSpec>,
    /// Mass sleeves.
    #[serde(default)]
    pub sleeves: Vec<SleeveSpec>,
    /// Linear springs.
    #[serde(default)]
    pub springs: Vec<SpringSpec>,
    /// Ball bearings.
    #[serde(default)]
    pub bearings: Vec<BearingSpec>,
    /// Bearing sets (arrangement, preload). A bearing in no set has no preload and is
    /// loaded by a shaft displacement towards +x.
    #[serde(default)]
    pub bearing_sets: Vec<BearingSetSpec>,
}

fn one() -> f64 {
    1.0
}

/// A position on a named beam.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// Beam index in [`ModelSpec::beams`].
    pub beam: usize,
    /// Axial position (m).
    pub x: f64,
}

/// Tolerance (m) for a point to lie on a beam's ends: positions are written in
/// millimetres with a few decimals, so 1 nm is far below any meaningful precision and
/// far above round-off.
pub const POSITION_TOL: f64 = 1e-9;

impl ModelSpec {
    /// Reads and validates a model file.
    pub fn load(path: &Path) -> Result<ModelSpec, ModelError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| ModelError { origin: origin.clone(), message: format!("cannot read: {e}") })?;
        ModelSpec::parse(&text, &origin)
    }

    /// Parses and validates a model from TOML text; `origin` names it in errors.
    pub fn parse(text: &str, origin: &str) -> Result<ModelSpec, ModelError> {
        let m: ModelSpec = toml::from_str(text)
            .map_err(|e| ModelError { origin: origin.to_string(), message: e.to_string().trim_end().to_string() })?;
        m.validate().map_err(|message| ModelError { origin: origin.to_string(), message })?;
        Ok(m)
    }

    /// Index of the beam called `name`.
    pub fn beam_index(&self, name: &str) -> Option<usize> {
        self.beams.iter().position(|b| b.name == name)
    }

    /// Axial extent (m) of beam `i`.
    pub fn beam_extent(&self, i: usize) -> (f64, f64) {
        let s = &self.beams[i].segments;
        (s[0].x0, s[s.len() - 1].x1)
    }

    /// Parses `beam@x` (x in m) and checks the point lies on the beam. `field` names
    /// the field in errors. `"ground"` is not a point (see [`ModelSpec::parse_end`]).
    pub fn parse_point(&self, s: &str, field: &str) -> Result<Point, String> {
        let Some((name, x)) = s.split_once('@') else {
            return Err(format!("{field} = \"{s}\" is not a point: expected \"BEAM@X\" with X in metres"));
        };
        let name = name.trim();
        let beam = self.beam_index(name).ok_or_else(|| {
            let names: Vec<&str> = self.beams.iter().map(|b| b.name.as_str()).collect();
            format!("{field} = \"{s}\": unknown beam `{name}` (beams: {})", names.join(", "))
        })?;
        let x: f64 =
            x.trim().parse().map_err(|_| format!("{field} = \"{s}\": position `{}` is not a number (m)", x.trim()))?;
        if !x.is_finite() {
            return Err(format!("{field} = \"{s}\": position is not finite"));
        }
        let (a, b) = self.beam_extent(beam);
        if x < a - POSITION_TOL || x > b + POSITION_TOL {
            return Err(format!("{field} = \"{s}\": x = {x} m is off beam `{name}`, which spans {a} to {b} m"));
        }
        Ok(Point { beam, x: x.clamp(a, b) })
    }

    /// Parses a point or `"ground"` (`None`).
    pub fn parse_end(&self, s: &str, field: &str) -> Result<Option<Point>, String> {
        if s.trim() == "ground" { Ok(None) } else { self.parse_point(s, field).map(Some) }
    }

    /// Material by name.
    pub fn material(&self, name: &str, field: &str) -> Result<&MaterialSpec, String> {
        self.materials.get(name).ok_or_else(|| {
            let names: Vec<&str> = self.materials.keys().map(|k| k.as_str()).collect();
            format!("{field} = \"{name}\": unknown material (materials: {})", names.join(", "))
        })
    }

    /// Semantic checks; the error names the field path and the value.
    pub fn validate(&self) -> Result<(), String> {
        fn pos(field: &str, v: f64) -> Result<(), String> {
            if v.is_finite() && v > 0.0 { Ok(()) } else { Err(format!("{field} = {v} must be finite and > 0")) }
        }
        fn nonneg(field: &str, v: f64) -> Result<(), String> {
            if v.is_finite() && v >= 0.0 { Ok(()) } else { Err(format!("{field} = {v} must be finite and >= 0")) }
        }
        // Physical ranges of a spindle's lumped parts, generous by orders of magnitude
        // (a tool, chuck or pulley is well under 1 m and 1000 kg): beyond them a value is
        // a unit mistake, and the element matrices would overflow or swamp the rest.
        fn at_most(field: &str, v: f64, max: f64, unit: &str) -> Result<(), String> {
            if v <= max { Ok(()) } else { Err(format!("{field} = {v:e} is above {max:e} {unit}: check the unit")) }
        }
        if !(self.speed_rpm.is_finite()) {
            return Err(format!("speed_rpm = {} must be finite", self.speed_rpm));
        }
        if self.spin_direction != 1.0 && self.spin_direction != -1.0 {
            return Err(format!("spin_direction = {} must be 1 or -1", self.spin_direction));
        }
        if let ShearSpec::Value(k) = self.shear
            && !(k.is_finite() && k > 0.0 && k <= 1.0)
        {
            return Err(format!("shear = {k} must be a named formula or a coefficient in (0, 1]"));
        }
        for (name, m) in &self.materials {
            pos(&format!("materials.{name}.youngs_modulus"), m.youngs_modulus)?;
            pos(&format!("materials.{name}.density"), m.density)?;
            let nu = m.poisson_ratio;
            if !(nu.is_finite() && nu > -1.0 && nu < 0.5) {
                return Err(format!("materials.{name}.poisson_ratio = {nu} must lie in (-1, 0.5)"));
            }
            for (field, v, (lo, hi), unit) in [
                ("youngs_modulus", m.youngs_modulus, YOUNGS_MODULUS_RANGE, "Pa"),
                ("density", m.density, DENSITY_RANGE, "kg/m^3"),
            ] {
                if !(lo..=hi).contains(&v) {
                    return Err(format!(
                        "materials.{name}.{field} = {v:e} {unit} is outside the physical range [{lo:e}, {hi:e}] {unit}"
                    ));
                }
            }
            if nu < POISSON_RATIO_RANGE.0 {
                return Err(format!(
                    "materials.{name}.poisson_ratio = {nu} is below {}: no structural material is that auxetic (steel 0.3)",
                    POISSON_RATIO_RANGE.0
                ));
            }
        }
        if self.beams.is_empty() {
            return Err("beams: a model needs at least one beam".into());
        }
        for (i, b) in self.beams.iter().enumerate() {
            let f = format!("beams[{i}]");
            if b.name.is_empty() || b.name.contains('@') || b.name == "ground" {
                return Err(format!("{f}.name = \"{}\" must be non-empty, without '@', and not \"ground\"", b.name));
            }
            if self.beams[..i].iter().any(|o| o.name == b.name) {
                return Err(format!("{f}.name = \"{}\" is used by two beams", b.name));
            }
            if let Some(h) = b.max_element_length {
                pos(&format!("{f}.max_element_length"), h)?;
            }
            if b.segments.is_empty() {
                return Err(format!("{f}.segments: beam `{}` has no segments", b.name));
            }
            for (j, s) in b.segments.iter().enumerate() {
                let g = format!("{f}.segments[{j}]");
                for (k, v) in [("x0", s.x0), ("x1", s.x1)] {
                    if !v.is_finite() {
                        return Err(format!("{g}.{k} = {v} must be finite"));
                    }
                }
                if s.x1 <= s.x0 {
                    return Err(format!("{g}: x1 = {} must be greater than x0 = {}", s.x1, s.x0));
                }
                pos(&format!("{g}.od"), s.od)?;
                nonneg(&format!("{g}.id"), s.id)?;
                if s.id >= s.od {
                    return Err(format!("{g}.id = {} must be smaller than od = {}", s.id, s.od));
                }
                self.material(&s.material, &format!("{g}.material"))?;
                if s.elements == Some(0) {
                    return Err(format!("{g}.elements = 0 must be at least 1"));
                }
                if j > 0 {
                    let prev = &b.segments[j - 1];
                    if s.x0 < prev.x1 - POSITION_TOL {
                        return Err(format!(
                            "{g}: x0 = {} overlaps the previous segment, which ends at x1 = {}",
                            s.x0, prev.x1
                        ));
                    }
                    if s.x0 > prev.x1 + POSITION_TOL {
                        return Err(format!(
                            "{g}: x0 = {} leaves a gap after the previous segment, which ends at x1 = {}",
                            s.x0, prev.x1
                        ));
                    }
                }
            }
        }
        // mesh size, before anything is allocated (attachment points add a node each)
        let points = self.disks.len() + 2 * self.sleeves.len() + 2 * self.springs.len() + 2 * self.bearings.len();
        let mut total = points as f64;
        for (i, b) in self.beams.iter().enumerate() {
            let n = crate::mesh::beam_node_estimate(b);
            total += n;
            if total > MAX_NODES as f64 {
                let h = b.max_element_length.unwrap_or(DEFAULT_MAX_ELEMENT_LENGTH);
                return Err(format!(
                    "beams[{i}] (`{}`): the mesh would have {n:.3e} nodes (max_element_length = {h:e} m, segment `elements`), above the limit of {MAX_NODES} nodes for the model",
                    b.name
                ));
            }
        }
        for (i, d) in self.disks.iter().enumerate() {
            let f = format!("disks[{i}]");
            self.parse_point(&d.at, &format!("{f}.at"))?;
            match (d.mass, d.od) {
                (Some(m), None) => {
                    pos(&format!("{f}.mass"), m)?;
                    at_most(&format!("{f}.mass"), m, 1e5, "kg")?;
                    for (name, v) in [("diametral_inertia", d.diametral_inertia), ("polar_inertia", d.polar_inertia)] {
                        nonneg(&format!("{f}.{name}"), v.unwrap_or(0.0))?;
                        at_most(&format!("{f}.{name}"), v.unwrap_or(0.0), 1e5, "kg m^2")?;
                    }
                    if d.thickness.is_some() || d.id.is_some() || d.material.is_some() {
                        return Err(format!("{f}: give either mass/inertias or od/id/thickness/material, not both"));
                    }
                }
                (None, Some(od)) => {
                    pos(&format!("{f}.od"), od)?;
                    at_most(&format!("{f}.od"), od, 10.0, "m")?;
                    if let Some(t) = d.thickness {
                        at_most(&format!("{f}.thickness"), t, 10.0, "m")?;
                    }
                    let id = d.id.unwrap_or(0.0);
                    nonneg(&format!("{f}.id"), id)?;
                    if id >= od {
                        return Err(format!("{f}.id = {id} must be smaller than od = {od}"));
                    }
                    let t = d.thickness.ok_or_else(|| format!("{f}.thickness: missing (m), needed with od"))?;
                    pos(&format!("{f}.thickness"), t)?;
                    let mat = d.material.as_deref().ok_or_else(|| format!("{f}.material: missing, needed with od"))?;
                    self.material(mat, &format!("{f}.material"))?;
                    if d.diametral_inertia.is_some() || d.polar_inertia.is_some() {
                        return Err(format!("{f}: inertias are computed from od/id/thickness; do not give them too"));
                    }
                }
                (Some(_), Some(_)) => return Err(format!("{f}: give either mass or od, not both")),
                (None, None) => return Err(format!("{f}: missing `mass` (kg) or `od` (m)")),
            }
        }
        for (i, s) in self.sleeves.iter().enumerate() {
            let f = format!("sleeves[{i}]");
            let a = self.parse_point(&format!("{}@{}", s.beam, s.x0), &format!("{f}.x0"))?;
            self.parse_point(&format!("{}@{}", s.beam, s.x1), &format!("{f}.x1"))?;
            let _ = a;
            if s.x1 <= s.x0 {
                return Err(format!("{f}: x1 = {} must be greater than x0 = {}", s.x1, s.x0));
            }
            pos(&format!("{f}.od"), s.od)?;
            nonneg(&format!("{f}.id"), s.id)?;
            if s.id >= s.od {
                return Err(format!("{f}.id = {} must be smaller than od = {}", s.id, s.od));
            }
            let n_src = s.material.is_some() as u8 + s.density.is_some() as u8 + s.mass.is_some() as u8;
            if n_src != 1 {
                return Err(format!("{f}: give exactly one of `material`, `density` (kg/m^3) or `mass` (kg)"));
            }
            if let Some(m) = &s.material {
                self.material(m, &format!("{f}.material"))?;
            }
            if let Some(d) = s.density {
                pos(&format!("{f}.density"), d)?;
            }
            if let Some(m) = s.mass {
                pos(&format!("{f}.mass"), m)?;
            }
            if let Some(fill) = s.fill {
                if !(fill.is_finite() && fill > 0.0 && fill <= 1.0) {
                    return Err(format!("{f}.fill = {fill} must lie in (0, 1]"));
                }
                if s.mass.is_some() {
                    return Err(format!("{f}: `fill` has no meaning with `mass`"));
                }
            }
        }
        for (i, s) in self.springs.iter().enumerate() {
            let f = format!("springs[{i}]");
            let a = self.parse_point(&s.a, &format!("{f}.a"))?;
            let b = self.parse_end(&s.b, &format!("{f}.b"))?;
            if b.as_ref() == Some(&a) {
                return Err(format!("{f}: a = b = \"{}\" connects a point to itself", s.a));
            }
            for (k, v) in s.stiffness.iter().enumerate() {
                nonneg(&format!("{f}.stiffness[{k}]"), *v)?;
            }
            for (k, v) in s.damping.iter().enumerate() {
                nonneg(&format!("{f}.damping[{k}]"), *v)?;
            }
        }
        for (i, b) in self.bearings.iter().enumerate() {
            let f = format!("bearings[{i}]");
            if b.name.is_empty() || self.bearings[..i].iter().any(|o| o.name == b.name) {
                return Err(format!("{f}.name = \"{}\" must be non-empty and unique", b.name));
            }
            let s = self.parse_point(&b.shaft, &format!("{f}.shaft"))?;
            if !self.beams[s.beam].rotating {
                return Err(format!("{f}.shaft = \"{}\" must be on a rotating beam", b.shaft));
            }
            let h = self.parse_end(&b.housing, &format!("{f}.housing"))?;
            if let Some(h) = &h
                && self.beams[h.beam].rotating
            {
                return Err(format!("{f}.housing = \"{}\" must be on a stationary beam or \"ground\"", b.housing));
            }
            match (b.model, &b.linear) {
                (BearingModelKind::Linear, None) => {
                    return Err(format!("{f}.linear: missing; `model = \"linear\"` needs radial/axial stiffnesses"));
                }
                (_, Some(l)) => {
                    nonneg(&format!("{f}.linear.radial"), l.radial)?;
                    nonneg(&format!("{f}.linear.axial"), l.axial)?;
                    nonneg(&format!("{f}.linear.tilt"), l.tilt)?;
                    nonneg(&format!("{f}.linear.radial_damping"), l.radial_damping)?;
                    nonneg(&format!("{f}.linear.axial_damping"), l.axial_damping)?;
                }
                _ => {}
            }
        }
        for (i, set) in self.bearing_sets.iter().enumerate() {
            let f = format!("bearing_sets[{i}]");
            if set.bearings.is_empty() {
                return Err(format!("{f}.bearings: empty"));
            }
            for (j, n) in set.bearings.iter().enumerate() {
                if !self.bearings.iter().any(|b| &b.name == n) {
                    return Err(format!("{f}.bearings[{j}] = \"{n}\": no bearing of that name"));
                }
                if self.bearing_sets[..i].iter().any(|o| o.bearings.contains(n)) || set.bearings[..j].contains(n) {
                    return Err(format!("{f}.bearings[{j}] = \"{n}\" is in two sets"));
                }
            }
            match (set.arrangement, set.tandem_direction.as_deref()) {
                (Arrangement::T, Some("+x" | "-x")) => {}
                (Arrangement::T, other) => {
                    return Err(format!("{f}.tandem_direction = {other:?} must be \"+x\" or \"-x\" for a tandem set"));
                }
                (_, Some(d)) => return Err(format!("{f}.tandem_direction = \"{d}\" only applies to tandem sets")),
                _ => {}
            }
            if matches!(set.arrangement, Arrangement::O | Arrangement::X) && set.bearings.len() != 2 {
                return Err(format!(
                    "{f}.bearings: arrangement {:?} needs exactly 2 bearings, got {}",
                    set.arrangement,
                    set.bearings.len()
                ));
            }
            match set.preload {
                PreloadSpec::Rigid { offset } => {
                    nonneg(&format!("{f}.preload.offset"), offset)?;
                    if offset > MAX_PRELOAD_OFFSET {
                        return Err(format!(
                            "{f}.preload.offset = {offset} m is above {MAX_PRELOAD_OFFSET} m: rigid preloads are micrometres (2-30 um); 0.1 mm already loads a B7010C with 30 kN, three times its static rating"
                        ));
                    }
                }
                PreloadSpec::Spring { force, spring_stiffness, sleeve_mass, sleeve_radial_stiffness } => {
                    nonneg(&format!("{f}.preload.force"), force)?;
                    if force > MAX_PRELOAD_FORCE {
                        return Err(format!(
                            "{f}.preload.force = {force:e} N is above {MAX_PRELOAD_FORCE:e} N: spindle preload springs give 0.1-5 kN"
                        ));
                    }
                    pos(&format!("{f}.preload.spring_stiffness"), spring_stiffness)?;
                    if let Some(m) = sleeve_mass {
                        pos(&format!("{f}.preload.sleeve_mass"), m)?;
                    }
                    if let Some(k) = sleeve_radial_stiffness {
                        pos(&format!("{f}.preload.sleeve_radial_stiffness"), k)?;
                    }
                    // the sleeve slides in one housing: every outer ring of the set must be
                    // on the same beam (or all on ground)
                    let mut beams = Vec::new();
                    for n in &set.bearings {
                        if let Some(b) = self.bearings.iter().find(|b| &b.name == n) {
                            beams.push(self.parse_end(&b.housing, "")?.map(|p| p.beam));
                        }
                    }
                    if beams.windows(2).any(|w| w[0] != w[1]) {
                        return Err(format!(
                            "{f}: the bearings of a spring-preloaded set must all sit in the same housing beam (or all on ground)"
                        ));
                    }
                }
            }
        }
        if let Some(d) = &self.damping {
            if let Some(z) = d.modal_ratio {
                if !(z.is_finite() && (0.0..1.0).contains(&z)) {
                    return Err(format!("damping.modal_ratio = {z} must lie in [0, 1)"));
                }
                if d.rayleigh_alpha.is_some() || d.rayleigh_beta.is_some() {
                    return Err("damping: give either modal_ratio or rayleigh_alpha/rayleigh_beta".into());
                }
            }
            if let Some(a) = d.rayleigh_alpha {
                nonneg("damping.rayleigh_alpha", a)?;
            }
            if let Some(b) = d.rayleigh_beta {
                nonneg("damping.rayleigh_beta", b)?;
            }
        }
        Ok(())
    }

    /// The loading direction (+1: the bearing carries load when the shaft moves towards
    /// +x relative to the outer ring; -1 the other way) of every bearing, from the sets'
    /// arrangements. Bearings in no set get +1.
    pub fn bearing_directions(&self) -> Vec<f64> {
        let mut dir = vec![1.0; self.bearings.len()];
        for set in &self.bearing_sets {
            let idx: Vec<usize> =
                set.bearings.iter().filter_map(|n| self.bearings.iter().position(|b| &b.name == n)).collect();
            // order by shaft position so that "first" means lower x
            let mut ordered = idx.clone();
            ordered.sort_by(|&a, &b| {
                let xa = self.parse_point(&self.bearings[a].shaft, "").map(|p| p.x).unwrap_or(0.0);
                let xb = self.parse_point(&self.bearings[b].shaft, "").map(|p| p.x).unwrap_or(0.0);
                xa.total_cmp(&xb)
            });
            match set.arrangement {
                Arrangement::O => {
                    dir[ordered[0]] = 1.0;
                    dir[ordered[1]] = -1.0;
                }
                Arrangement::X => {
                    dir[ordered[0]] = -1.0;
                    dir[ordered[1]] = 1.0;
                }
                Arrangement::T => {
                    let s = if set.tandem_direction.as_deref() == Some("-x") { -1.0 } else { 1.0 };
                    for &i in &ordered {
                        dir[i] = s;
                    }
                }
            }
        }
        dir
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const BASE: &str = r#"
name = "t"
[materials.steel]
youngs_modulus = 210e9
poisson_ratio = 0.3
density = 7850
[[beams]]
name = "shaft"
rotating = true
segments = [ { x0 = 0.0, x1 = 0.1, od = 0.05, id = 0.02, material = "steel" },
             { x0 = 0.1, x1 = 0.3, od = 0.04, material = "steel" } ]
[[springs]]
a = "shaft@0.05"
b = "ground"
stiffness = [1e8, 1e8, 1e8, 0, 0]
"#;

    fn err_of(text: &str) -> String {
        ModelSpec::parse(text, "m.toml").unwrap_err().to_string()
    }

    #[test]
    fn base_parses() {
        let m = ModelSpec::parse(BASE, "m.toml").unwrap();
        assert_eq!(m.beam_extent(0), (0.0, 0.3));
        assert_eq!(m.shear, ShearSpec::Named(ShearName::Hutchinson));
    }

    #[test]
    fn shear_variants() {
        for (s, e) in [
            ("\"cowper\"", ShearSpec::Named(ShearName::Cowper)),
            ("\"none\"", ShearSpec::Named(ShearName::None)),
            ("0.9", ShearSpec::Value(0.9)),
        ] {
            let m = ModelSpec::parse(&format!("shear = {s}\n{BASE}"), "m").unwrap();
            assert_eq!(m.shear, e);
        }
        assert!(err_of(&format!("shear = 1.5\n{BASE}")).contains("shear = 1.5"));
    }

    #[test]
    fn bad_inputs_name_the_field() {
        let cases = [
            (BASE.replace("material = \"steel\" },", "material = \"steal\" },"), "beams[0].segments[0].material"),
            (BASE.replace("od = 0.05, id = 0.02", "od = 0.05, id = 0.06"), "beams[0].segments[0].id = 0.06"),
            (BASE.replace("od = 0.05, id = 0.02", "od = -0.05, id = 0.02"), "beams[0].segments[0].od = -0.05"),
            (BASE.replace("x0 = 0.1, x1 = 0.3", "x0 = 0.08, x1 = 0.3"), "overlaps"),
            (BASE.replace("x0 = 0.1, x1 = 0.3", "x0 = 0.12, x1 = 0.3"), "gap"),
            (BASE.replace("x0 = 0.0, x1 = 0.1", "x0 = 0.1, x1 = 0.0"), "x1 = 0 must be greater"),
            (BASE.replace("shaft@0.05", "shaft@0.5"), "off beam `shaft`"),
            (BASE.replace("shaft@0.05", "shft@0.05"), "unknown beam `shft`"),
            (BASE.replace("shaft@0.05", "shaft0.05"), "springs[0].a"),
            (BASE.replace("density = 7850", "density = nan"), "materials.steel.density = NaN"),
            (BASE.replace("poisson_ratio = 0.3", "poisson_ratio = 0.7"), "poisson_ratio = 0.7"),
            (BASE.replace("od = 0.04, material", "material"), "missing field `od`"),
            (BASE.replace("stiffness = [1e8", "stiffnes = [1e8"), "unknown field `stiffnes`"),
            (
                BASE.replace("stiffness = [1e8, 1e8, 1e8, 0, 0]", "stiffness = [1e8, 1e8, -1, 0, 0]"),
                "stiffness[2] = -1",
            ),
        ];
        for (text, needle) in cases {
            let e = err_of(&text);
            assert!(e.contains(needle), "expected `{needle}` in: {e}");
            assert!(e.starts_with("m.toml"), "{e}");
        }
    }

    #[test]
    fn arrangement_directions() {
        let text = format!(
            "{BASE}\n{}",
            r#"
[[bearings]]
name = "B1"
type = "B7010C"
shaft = "shaft@0.02"
housing = "ground"
[[bearings]]
name = "B2"
type = "B7010C"
shaft = "shaft@0.08"
housing = "ground"
[[bearings]]
name = "B3"
type = "B7007C"
shaft = "shaft@0.25"
housing = "ground"
[[bearing_sets]]
name = "front"
bearings = ["B2", "B1"]
arrangement = "O"
preload = { kind = "rigid", offset = 10e-6 }
[[bearing_sets]]
name = "rear"
bearings = ["B3"]
arrangement = "T"
tandem_direction = "-x"
preload = { kind = "spring", force = 500, spring_stiffness = 1e5 }
"#
        );
        let m = ModelSpec::parse(&text, "m").unwrap();
        // listed out of order: directions still follow x
        assert_eq!(m.bearing_directions(), vec![1.0, -1.0, -1.0]);
        let e = err_of(&text.replace("arrangement = \"T\"", "arrangement = \"O\""));
        assert!(e.contains("bearing_sets[1]"), "{e}");
        let e = err_of(&text.replace("offset = 10e-6", "offset = -1e-6"));
        assert!(e.contains("bearing_sets[0].preload.offset = -0.000001"), "{e}");
    }
}

#[cfg(test)]
mod reference_files {
    use super::*;

    #[test]
    fn shipped_models_parse() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/spindles");
        for f in ["reference-linear.toml", "reference.toml"] {
            let m = ModelSpec::load(&dir.join(f)).unwrap_or_else(|e| panic!("{e}"));
            assert!(m.beam_index("shaft").is_some(), "{f}: the shaft beam is named `shaft`");
            assert_eq!(m.bearings.len(), 4, "{f}");
        }
    }
}
