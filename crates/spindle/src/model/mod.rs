//! Spindle model files (TOML, SI units): the file's schema ([`ModelSpec`], typed where
//! the file allows one spelling: enums for arrangement, preload kind, bearing model,
//! spin and tandem direction) and its resolution into a [`Model`] ([`resolve`]), where
//! every `"beam@x"` is a [`Point`] and every material name its material, each checked
//! once with its field path.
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

use serde::{Deserialize, Serialize};

mod resolve;
pub use resolve::*;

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
    /// Outer diameter at `x1` (m) of a tapered segment: the diameter varies linearly
    /// from `od` at `x0`; default `od` (a uniform segment).
    #[serde(default)]
    pub od_end: Option<f64>,
    /// Inner diameter at `x1` (m) of a tapered segment, `0 <= id_end < od_end`; default
    /// `id`.
    #[serde(default)]
    pub id_end: Option<f64>,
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

/// A point mass at any point of a beam: a mass, optionally with the rotary inertias of
/// a rigid body (a point mass is a disk whose inertias default to zero).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointMassSpec {
    /// Label for reports.
    #[serde(default)]
    pub name: String,
    /// Where: `beam@x`.
    pub at: String,
    /// Mass (kg), on the three translations.
    pub mass: f64,
    /// Diametral moment of inertia (kg m^2), on `rot_y` and `rot_z`; default 0.
    #[serde(default)]
    pub diametral_inertia: f64,
    /// Polar moment of inertia (kg m^2), gyroscopic on a rotating beam; default 0.
    #[serde(default)]
    pub polar_inertia: f64,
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
    /// Stiffness (N/m, N/rad, N m/m, N m/rad): five diagonal values or a 5x5 matrix;
    /// required unless `speed_table` is given.
    #[serde(default)]
    pub stiffness: Option<Coeffs5>,
    /// Damping coefficients (N s/m, ..., N m s/rad), same forms; default zero.
    #[serde(default)]
    pub damping: Option<Coeffs5>,
    /// Stiffness and damping against speed, instead of `stiffness` and `damping`:
    /// interpolated linearly in rpm, held constant beyond the first and last rows.
    #[serde(default)]
    pub speed_table: Vec<SpringRowSpec>,
}

/// One row of a spring's speed table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpringRowSpec {
    /// Spindle speed (rpm, >= 0; the magnitude of the run's speed is looked up).
    pub rpm: f64,
    /// Stiffness at that speed, as [`SpringSpec::stiffness`].
    pub stiffness: Coeffs5,
    /// Damping at that speed; default zero.
    #[serde(default)]
    pub damping: Option<Coeffs5>,
}

/// Linear coefficients on the 5 DOFs `ux, uy, uz, rot_y, rot_z`, written either as five
/// diagonal values `[kx, ky, kz, k_ry, k_rz]` or as a 5x5 matrix (five rows of five:
/// row `i` gives the force on DOF `i` per unit displacement of each DOF, e.g. `[1][2]`
/// is `kyz`). A matrix may be non-symmetric (cross-coupled, circulatory stiffness).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Coeffs5 {
    /// Diagonal values.
    Diagonal([f64; 5]),
    /// Full matrix, `m[row][column]`.
    Matrix([[f64; 5]; 5]),
}

impl Coeffs5 {
    /// The 5x5 matrix.
    pub fn matrix(&self) -> [[f64; 5]; 5] {
        match self {
            Coeffs5::Diagonal(d) => std::array::from_fn(|i| std::array::from_fn(|j| if i == j { d[i] } else { 0.0 })),
            Coeffs5::Matrix(m) => *m,
        }
    }
}

impl Serialize for Coeffs5 {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Coeffs5::Diagonal(d) => d.serialize(s),
            Coeffs5::Matrix(m) => m.serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for Coeffs5 {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Item {
            Number(f64),
            Row(Vec<f64>),
        }
        let items = Vec::<Item>::deserialize(d)?;
        let shape = "expected 5 numbers [kx, ky, kz, k_ry, k_rz] or a 5x5 matrix (5 rows of 5 numbers)";
        let err = |what: String| serde::de::Error::custom(format!("{what}: {shape}"));
        if items.len() != 5 {
            return Err(err(format!("{} entries", items.len())));
        }
        match &items[0] {
            Item::Number(_) => {
                let mut v = [0.0; 5];
                for (k, it) in items.iter().enumerate() {
                    let Item::Number(x) = it else { return Err(err(format!("entry {k} is a list"))) };
                    v[k] = *x;
                }
                Ok(Coeffs5::Diagonal(v))
            }
            Item::Row(_) => {
                let mut m = [[0.0; 5]; 5];
                for (k, it) in items.iter().enumerate() {
                    let Item::Row(r) = it else { return Err(err(format!("row {k} is a number"))) };
                    if r.len() != 5 {
                        return Err(err(format!("row {k} has {} entries", r.len())));
                    }
                    m[k].copy_from_slice(r);
                }
                Ok(Coeffs5::Matrix(m))
            }
        }
    }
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
    /// Radial stiffness, each of y and z (N/m); required unless `stiffness` is given.
    #[serde(default)]
    pub radial: Option<f64>,
    /// Axial stiffness (N/m); required unless `stiffness` is given.
    #[serde(default)]
    pub axial: Option<f64>,
    /// Tilt stiffness, each of rot_y and rot_z (N m/rad).
    #[serde(default)]
    pub tilt: f64,
    /// Radial damping (N s/m).
    #[serde(default)]
    pub radial_damping: f64,
    /// Axial damping (N s/m).
    #[serde(default)]
    pub axial_damping: f64,
    /// Cross-coupled radial stiffness (N/m): force along y per unit z displacement;
    /// default 0.
    #[serde(default)]
    pub kyz: f64,
    /// Cross-coupled radial stiffness (N/m): force along z per unit y displacement;
    /// default 0 (`kzy = -kyz` is the circulatory coupling of a fluid-film or seal).
    #[serde(default)]
    pub kzy: f64,
    /// Cross-coupled radial damping (N s/m), y force per unit z velocity; default 0.
    #[serde(default)]
    pub cyz: f64,
    /// Cross-coupled radial damping (N s/m), z force per unit y velocity; default 0.
    #[serde(default)]
    pub czy: f64,
    /// The full 5x5 stiffness on the relative displacement `ux, uy, uz, rot_y, rot_z`
    /// (as a spring's [`SpringSpec::stiffness`]), instead of the named coefficients.
    #[serde(default)]
    pub stiffness: Option<Coeffs5>,
    /// The full 5x5 damping, with `stiffness`; default zero.
    #[serde(default)]
    pub damping: Option<Coeffs5>,
    /// Speed of this row (rpm, >= 0), in a bearing's `linear_table` only.
    #[serde(default)]
    pub rpm: Option<f64>,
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
    /// The linear stand-in against speed, instead of `linear`: rows with `rpm`,
    /// interpolated linearly in rpm and held constant beyond the first and last rows.
    #[serde(default)]
    pub linear_table: Vec<LinearBearingSpec>,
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
    pub tandem_direction: Option<AxialDirection>,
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
    /// Spin direction: `1` (about +x, from +y towards +z) or `-1`.
    #[serde(default)]
    pub spin_direction: Spin,
    /// Shear coefficient of every beam element.
    #[serde(default)]
    pub shear: ShearSpec,
    /// Whether the paper's centrifugal term -w^2 M_C is included (see ARCHITECTURE.md).
    #[serde(default)]
    pub centrifugal_softening: bool,
    /// Structural damping.
    #[serde(default)]
    pub damping: Option<DampingSpec>,
    /// Acceleration of gravity `[g_x, g_y, g_z]` (m/s^2) in the model's axes, e.g.
    /// `[0, -9.81, 0]` for a horizontal spindle with +y up; default none. It loads every
    /// mass of the model (`M a_g`, the consistent nodal weights) in the static state,
    /// and so in the time response's start and its constant load.
    #[serde(default)]
    pub gravity: Option<[f64; 3]>,
    /// Materials by name.
    pub materials: BTreeMap<String, MaterialSpec>,
    /// Beams.
    pub beams: Vec<BeamSpec>,
    /// Disks.
    #[serde(default)]
    pub disks: Vec<DiskSpec>,
    /// Point masses.
    #[serde(default)]
    pub point_masses: Vec<PointMassSpec>,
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

/// Sense of rotation of the rotating beams, written `1` (about +x, from +y towards +z)
/// or `-1` in model and case files.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Spin {
    /// About +x: from +y towards +z.
    #[default]
    Positive,
    /// About -x.
    Negative,
}

impl Spin {
    /// +1.0 or -1.0.
    pub fn sign(self) -> f64 {
        match self {
            Spin::Positive => 1.0,
            Spin::Negative => -1.0,
        }
    }
}

impl Serialize for Spin {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_i8(self.sign() as i8)
    }
}

impl<'de> Deserialize<'de> for Spin {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = f64::deserialize(d)?;
        if v == 1.0 {
            Ok(Spin::Positive)
        } else if v == -1.0 {
            Ok(Spin::Negative)
        } else {
            Err(serde::de::Error::custom(format!("spin_direction = {v} must be 1 or -1")))
        }
    }
}

/// A direction along the spindle axis, written `"+x"` or `"-x"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum AxialDirection {
    /// Towards +x.
    #[serde(rename = "+x")]
    PlusX,
    /// Towards -x.
    #[serde(rename = "-x")]
    MinusX,
}

impl AxialDirection {
    /// +1.0 or -1.0.
    pub fn sign(self) -> f64 {
        match self {
            AxialDirection::PlusX => 1.0,
            AxialDirection::MinusX => -1.0,
        }
    }
}

/// A position on a named beam.
#[derive(Debug, Clone, Copy, PartialEq)]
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
        Model::parse(text, "m.toml").unwrap_err().to_string()
    }

    #[test]
    fn base_parses() {
        let m = Model::parse(BASE, "m.toml").unwrap();
        assert_eq!(m.beam_extent(0), (0.0, 0.3));
        assert_eq!(m.spec.shear, ShearSpec::Named(ShearName::Hutchinson));
    }

    #[test]
    fn shear_variants() {
        for (s, e) in [
            ("\"cowper\"", ShearSpec::Named(ShearName::Cowper)),
            ("\"none\"", ShearSpec::Named(ShearName::None)),
            ("0.9", ShearSpec::Value(0.9)),
        ] {
            let m = Model::parse(&format!("shear = {s}\n{BASE}"), "m").unwrap();
            assert_eq!(m.spec.shear, e);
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
        let m = Model::parse(&text, "m").unwrap();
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
    use std::path::Path;

    #[test]
    fn shipped_models_parse() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/spindles");
        for f in ["reference-linear.toml", "reference.toml"] {
            let m = Model::load(&dir.join(f)).unwrap_or_else(|e| panic!("{e}"));
            assert!(m.beam_index("shaft").is_some(), "{f}: the shaft beam is named `shaft`");
            assert_eq!(m.bearings.len(), 4, "{f}");
        }
    }
}
