//! Resolution of a [`ModelSpec`] into a [`Model`]: every check of the file with its field
//! path, and every reference (`"beam@x"`, material name, bearing name) turned into what it
//! names. Nothing below this module parses a string of the model file.
//!
//! The phases run in file order: header, materials, beams (with the mesh size bound),
//! disks, sleeves, springs, bearings, bearing sets (with the loading directions), the
//! radial support of every beam, damping.

use std::path::Path;

use fe_core::analysis::Damping;
use fe_core::{Material, ShearCoefficient};

use super::*;

/// A resolved beam segment: its section and material.
#[derive(Debug, Clone, PartialEq)]
pub struct Section {
    /// Start (m).
    pub x0: f64,
    /// End (m).
    pub x1: f64,
    /// Outer diameter (m).
    pub od: f64,
    /// Inner diameter (m).
    pub id: f64,
    /// Outer diameter at `x1` (m): equal to `od` unless the segment is tapered.
    pub od_end: f64,
    /// Inner diameter at `x1` (m): equal to `id` unless the segment is tapered.
    pub id_end: f64,
    /// Material.
    pub material: Material,
}

impl Section {
    /// Whether the diameters vary along the segment.
    pub fn tapered(&self) -> bool {
        self.od_end != self.od || self.id_end != self.id
    }

    /// Outer and inner diameters (m) at `x` (linear between the ends).
    pub fn diameters_at(&self, x: f64) -> (f64, f64) {
        let t = ((x - self.x0) / (self.x1 - self.x0)).clamp(0.0, 1.0);
        (self.od + (self.od_end - self.od) * t, self.id + (self.id_end - self.id) * t)
    }
}

/// A rigid disk at a point.
#[derive(Debug, Clone, PartialEq)]
pub struct PlacedDisk {
    /// Label.
    pub name: String,
    /// Where.
    pub at: Point,
    /// Mass and inertias.
    pub disk: fe_core::Disk,
}

/// The mass and inertia of a tube over an interval of a beam.
#[derive(Debug, Clone, PartialEq)]
pub struct MassSleeve {
    /// Label.
    pub name: String,
    /// Start point.
    pub from: Point,
    /// End point (same beam, larger x).
    pub to: Point,
    /// Outer diameter (m).
    pub od: f64,
    /// Inner diameter (m).
    pub id: f64,
    /// Effective density (kg/m^3): material or given density times the fill, or the
    /// given mass over the tube volume.
    pub density: f64,
}

/// A linear spring/damper.
#[derive(Debug, Clone, PartialEq)]
pub struct Spring {
    /// Label.
    pub name: String,
    /// First point.
    pub a: Point,
    /// Second point, `None` for ground.
    pub b: Option<Point>,
    /// Its 5x5 stiffness and damping (SI, DOF order `ux, uy, uz, rot_y, rot_z`), possibly
    /// against speed.
    pub law: LinearLaw,
}

/// The 5x5 stiffness and damping of a linear spring or bearing against speed: rows of
/// `(rpm, coefficients)` in increasing rpm, interpolated linearly in rpm and held constant
/// beyond the first and last rows. One row is a constant law.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearLaw {
    /// `(speed in rpm, stiffness and damping)`, strictly increasing in rpm.
    pub rows: Vec<(f64, fe_core::Coupling5)>,
}

impl LinearLaw {
    /// A law that does not depend on speed.
    pub fn constant(c: fe_core::Coupling5) -> LinearLaw {
        LinearLaw { rows: vec![(0.0, c)] }
    }

    /// The coefficients at a speed (rpm; its magnitude is looked up).
    pub fn at_rpm(&self, rpm: f64) -> fe_core::Coupling5 {
        let r = rpm.abs();
        let k = self.rows.partition_point(|(x, _)| *x <= r);
        match (k, self.rows.len()) {
            (0, _) => self.rows[0].1,
            (k, n) if k == n => self.rows[n - 1].1,
            (k, _) => {
                let ((r0, a), (r1, b)) = (&self.rows[k - 1], &self.rows[k]);
                let t = (r - r0) / (r1 - r0);
                let mix = |p: &[[f64; 5]; 5], q: &[[f64; 5]; 5]| {
                    std::array::from_fn(|i| std::array::from_fn(|j| p[i][j] + t * (q[i][j] - p[i][j])))
                };
                fe_core::Coupling5 { stiffness: mix(&a.stiffness, &b.stiffness), damping: mix(&a.damping, &b.damping) }
            }
        }
    }

    /// Whether the law depends on speed (more than one row).
    pub fn speed_dependent(&self) -> bool {
        self.rows.len() > 1
    }

    /// Whether some row has radial stiffness (`kyy` or `kzz` > 0).
    pub fn radial(&self) -> bool {
        self.rows.iter().any(|(_, c)| c.stiffness[1][1] > 0.0 || c.stiffness[2][2] > 0.0)
    }
}

/// The force law of a resolved bearing.
#[derive(Debug, Clone, PartialEq)]
pub enum BearingModel {
    /// Jones' quasi-static model.
    Jones,
    /// A linear stand-in with these coefficients.
    Linear(LinearLaw),
}

/// A resolved bearing.
#[derive(Debug, Clone, PartialEq)]
pub struct PlacedBearing {
    /// Name.
    pub name: String,
    /// Catalogue designation.
    pub type_name: String,
    /// Inner-ring point (on a rotating beam).
    pub shaft: Point,
    /// Outer-ring point (on a stationary beam), `None` for ground.
    pub housing: Option<Point>,
    /// Force law.
    pub model: BearingModel,
    /// Loading direction: +1 if a shaft displacement towards +x loads the bearing.
    pub direction: f64,
}

/// A resolved bearing set.
#[derive(Debug, Clone, PartialEq)]
pub struct BearingSet {
    /// Label.
    pub name: String,
    /// Indices into [`Model::bearings`], in the order of the file.
    pub members: Vec<usize>,
    /// Arrangement.
    pub arrangement: Arrangement,
    /// Preload.
    pub preload: PreloadSpec,
}

/// A checked model with every reference resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// The file as written (names, free text, the beams' mesh settings).
    pub spec: ModelSpec,
    /// Per beam, its segments resolved.
    pub sections: Vec<Vec<Section>>,
    /// Disks.
    pub disks: Vec<PlacedDisk>,
    /// Point masses (a disk whose inertias default to zero).
    pub point_masses: Vec<PlacedDisk>,
    /// Mass sleeves.
    pub sleeves: Vec<MassSleeve>,
    /// Springs.
    pub springs: Vec<Spring>,
    /// Bearings, in file order.
    pub bearings: Vec<PlacedBearing>,
    /// Bearing sets, in file order.
    pub sets: Vec<BearingSet>,
    /// Shear coefficient of the beam elements.
    pub shear: ShearCoefficient,
    /// Structural damping.
    pub damping: Damping,
}

type Check<T = ()> = std::result::Result<T, String>;

fn pos(field: &str, v: f64) -> Check {
    if v.is_finite() && v > 0.0 { Ok(()) } else { Err(format!("{field} = {v} must be finite and > 0")) }
}
fn nonneg(field: &str, v: f64) -> Check {
    if v.is_finite() && v >= 0.0 { Ok(()) } else { Err(format!("{field} = {v} must be finite and >= 0")) }
}
// Physical ranges of a spindle's lumped parts, generous by orders of magnitude (a tool,
// chuck or pulley is well under 1 m and 1000 kg): beyond them a value is a unit
// mistake, and the element matrices would overflow or swamp the rest.
fn at_most(field: &str, v: f64, max: f64, unit: &str) -> Check {
    if v <= max { Ok(()) } else { Err(format!("{field} = {v:e} is above {max:e} {unit}: check the unit")) }
}

impl Model {
    /// Reads, checks and resolves a model file.
    pub fn load(path: &Path) -> Result<Model, ModelError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| ModelError { origin: origin.clone(), message: format!("cannot read: {e}") })?;
        Model::parse(&text, &origin)
    }

    /// Parses, checks and resolves a model from TOML text; `origin` names it in errors.
    pub fn parse(text: &str, origin: &str) -> Result<Model, ModelError> {
        let spec: ModelSpec = toml::from_str(text)
            .map_err(|e| ModelError { origin: origin.to_string(), message: e.to_string().trim_end().to_string() })?;
        Model::resolve(spec).map_err(|message| ModelError { origin: origin.to_string(), message })
    }

    /// Checks and resolves a model given as a value; the error names the field path and
    /// the value.
    pub fn resolve(spec: ModelSpec) -> std::result::Result<Model, String> {
        check_header(&spec)?;
        check_materials(&spec)?;
        let sections = resolve_beams(&spec)?;
        let disks = resolve_disks(&spec)?;
        let point_masses = resolve_point_masses(&spec)?;
        let sleeves = resolve_sleeves(&spec)?;
        let springs = resolve_springs(&spec)?;
        let mut bearings = resolve_bearings(&spec)?;
        let sets = resolve_sets(&spec, &mut bearings)?;
        check_radial_support(&spec, &springs, &bearings)?;
        let damping = resolve_damping(&spec)?;
        let shear = match spec.shear {
            ShearSpec::Named(ShearName::Hutchinson) => ShearCoefficient::Hutchinson,
            ShearSpec::Named(ShearName::Cowper) => ShearCoefficient::Cowper,
            ShearSpec::Named(ShearName::None) => ShearCoefficient::None,
            ShearSpec::Value(k) => ShearCoefficient::Value(k),
        };
        Ok(Model { spec, sections, disks, point_masses, sleeves, springs, bearings, sets, shear, damping })
    }

    /// Index of the beam called `name`.
    pub fn beam_index(&self, name: &str) -> Option<usize> {
        self.spec.beam_index(name)
    }

    /// Axial extent (m) of beam `i`.
    pub fn beam_extent(&self, i: usize) -> (f64, f64) {
        self.spec.beam_extent(i)
    }

    /// Name of beam `i`.
    pub fn beam_name(&self, i: usize) -> &str {
        &self.spec.beams[i].name
    }

    /// Whether beam `i` rotates.
    pub fn rotating(&self, i: usize) -> bool {
        self.spec.beams[i].rotating
    }

    /// Parses `beam@x` given outside the model file (a case's output point, a command
    /// line probe) and checks the point lies on the beam; `field` names the input.
    pub fn point(&self, s: &str, field: &str) -> std::result::Result<Point, String> {
        self.spec.parse_point(s, field)
    }

    /// Spin speed (rad/s, signed by the spin direction) for a speed in rpm.
    pub fn omega_from_rpm(&self, rpm: f64) -> f64 {
        self.spec.spin_direction.sign() * rpm * std::f64::consts::PI / 30.0
    }

    /// The loading direction of every bearing (see [`PlacedBearing::direction`]).
    pub fn bearing_directions(&self) -> Vec<f64> {
        self.bearings.iter().map(|b| b.direction).collect()
    }
}

impl ModelSpec {
    /// Index of the beam called `name`.
    pub fn beam_index(&self, name: &str) -> Option<usize> {
        self.beams.iter().position(|b| b.name == name)
    }

    /// Axial extent (m) of beam `i` (which must have segments).
    pub fn beam_extent(&self, i: usize) -> (f64, f64) {
        let s = &self.beams[i].segments;
        match (s.first(), s.last()) {
            (Some(a), Some(b)) => (a.x0, b.x1),
            _ => (0.0, 0.0),
        }
    }

    /// Parses `beam@x` (x in m) and checks the point lies on the beam. `field` names
    /// the field in errors. `"ground"` is not a point (see [`ModelSpec::parse_end`]).
    pub fn parse_point(&self, s: &str, field: &str) -> Check<Point> {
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
    pub fn parse_end(&self, s: &str, field: &str) -> Check<Option<Point>> {
        if s.trim() == "ground" { Ok(None) } else { self.parse_point(s, field).map(Some) }
    }

    /// Material by name.
    pub fn material(&self, name: &str, field: &str) -> Check<&MaterialSpec> {
        self.materials.get(name).ok_or_else(|| {
            let names: Vec<&str> = self.materials.keys().map(|k| k.as_str()).collect();
            format!("{field} = \"{name}\": unknown material (materials: {})", names.join(", "))
        })
    }
}

fn material_of(m: &MaterialSpec) -> Material {
    Material { youngs_modulus: m.youngs_modulus, poisson_ratio: m.poisson_ratio, density: m.density }
}

fn check_header(spec: &ModelSpec) -> Check {
    if !(spec.speed_rpm.is_finite()) {
        return Err(format!("speed_rpm = {} must be finite", spec.speed_rpm));
    }
    if let ShearSpec::Value(k) = spec.shear
        && !(k.is_finite() && k > 0.0 && k <= 1.0)
    {
        return Err(format!("shear = {k} must be a named formula or a coefficient in (0, 1]"));
    }
    if let Some(g) = spec.gravity
        && !(g.iter().all(|v| v.is_finite()) && g.iter().map(|v| v * v).sum::<f64>().sqrt() <= 1000.0)
    {
        return Err(format!("gravity = {g:?} must be finite, of magnitude at most 1000 m/s^2"));
    }
    Ok(())
}

fn check_materials(spec: &ModelSpec) -> Check {
    for (name, m) in &spec.materials {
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
    Ok(())
}

fn resolve_beams(spec: &ModelSpec) -> Check<Vec<Vec<Section>>> {
    if spec.beams.is_empty() {
        return Err("beams: a model needs at least one beam".into());
    }
    let mut out = Vec::with_capacity(spec.beams.len());
    for (i, b) in spec.beams.iter().enumerate() {
        let f = format!("beams[{i}]");
        if b.name.is_empty() || b.name.contains('@') || b.name == "ground" {
            return Err(format!("{f}.name = \"{}\" must be non-empty, without '@', and not \"ground\"", b.name));
        }
        if spec.beams[..i].iter().any(|o| o.name == b.name) {
            return Err(format!("{f}.name = \"{}\" is used by two beams", b.name));
        }
        if let Some(h) = b.max_element_length {
            pos(&format!("{f}.max_element_length"), h)?;
        }
        if b.segments.is_empty() {
            return Err(format!("{f}.segments: beam `{}` has no segments", b.name));
        }
        out.push(resolve_segments(spec, b, &f)?);
    }
    check_mesh_size(spec)?;
    Ok(out)
}

fn resolve_segments(spec: &ModelSpec, b: &BeamSpec, f: &str) -> Check<Vec<Section>> {
    let mut out = Vec::with_capacity(b.segments.len());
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
        let (od_end, id_end) = (s.od_end.unwrap_or(s.od), s.id_end.unwrap_or(s.id));
        pos(&format!("{g}.od_end"), od_end)?;
        nonneg(&format!("{g}.id_end"), id_end)?;
        if id_end >= od_end {
            return Err(format!("{g}.id_end = {id_end} must be smaller than od_end = {od_end}"));
        }
        let m = spec.material(&s.material, &format!("{g}.material"))?;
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
        out.push(Section { x0: s.x0, x1: s.x1, od: s.od, id: s.id, od_end, id_end, material: material_of(m) });
    }
    Ok(out)
}

/// The mesh size, before anything is allocated (attachment points add a node each).
fn check_mesh_size(spec: &ModelSpec) -> Check {
    let points = spec.disks.len()
        + spec.point_masses.len()
        + 2 * spec.sleeves.len()
        + 2 * spec.springs.len()
        + 2 * spec.bearings.len();
    let mut total = points as f64;
    for (i, b) in spec.beams.iter().enumerate() {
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
    Ok(())
}

fn resolve_disks(spec: &ModelSpec) -> Check<Vec<PlacedDisk>> {
    let mut out = Vec::with_capacity(spec.disks.len());
    for (i, d) in spec.disks.iter().enumerate() {
        let f = format!("disks[{i}]");
        let at = spec.parse_point(&d.at, &format!("{f}.at"))?;
        let disk = match (d.mass, d.od) {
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
                fe_core::Disk {
                    mass: m,
                    diametral_inertia: d.diametral_inertia.unwrap_or(0.0),
                    polar_inertia: d.polar_inertia.unwrap_or(0.0),
                }
            }
            (None, Some(od)) => tube_disk(spec, d, od, &f)?,
            (Some(_), Some(_)) => return Err(format!("{f}: give either mass or od, not both")),
            (None, None) => return Err(format!("{f}: missing `mass` (kg) or `od` (m)")),
        };
        out.push(PlacedDisk { name: d.name.clone(), at, disk });
    }
    Ok(out)
}

fn resolve_point_masses(spec: &ModelSpec) -> Check<Vec<PlacedDisk>> {
    let mut out = Vec::with_capacity(spec.point_masses.len());
    for (i, p) in spec.point_masses.iter().enumerate() {
        let f = format!("point_masses[{i}]");
        let at = spec.parse_point(&p.at, &format!("{f}.at"))?;
        pos(&format!("{f}.mass"), p.mass)?;
        at_most(&format!("{f}.mass"), p.mass, 1e5, "kg")?;
        for (name, v) in [("diametral_inertia", p.diametral_inertia), ("polar_inertia", p.polar_inertia)] {
            nonneg(&format!("{f}.{name}"), v)?;
            at_most(&format!("{f}.{name}"), v, 1e5, "kg m^2")?;
        }
        let disk =
            fe_core::Disk { mass: p.mass, diametral_inertia: p.diametral_inertia, polar_inertia: p.polar_inertia };
        out.push(PlacedDisk { name: p.name.clone(), at, disk });
    }
    Ok(out)
}

fn tube_disk(spec: &ModelSpec, d: &DiskSpec, od: f64, f: &str) -> Check<fe_core::Disk> {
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
    let m = spec.material(mat, &format!("{f}.material"))?;
    if d.diametral_inertia.is_some() || d.polar_inertia.is_some() {
        return Err(format!("{f}: inertias are computed from od/id/thickness; do not give them too"));
    }
    Ok(fe_core::Disk::tube(od, id, t, m.density))
}

fn resolve_sleeves(spec: &ModelSpec) -> Check<Vec<MassSleeve>> {
    let mut out = Vec::with_capacity(spec.sleeves.len());
    for (i, s) in spec.sleeves.iter().enumerate() {
        let f = format!("sleeves[{i}]");
        let from = spec.parse_point(&format!("{}@{}", s.beam, s.x0), &format!("{f}.x0"))?;
        let to = spec.parse_point(&format!("{}@{}", s.beam, s.x1), &format!("{f}.x1"))?;
        if s.x1 <= s.x0 {
            return Err(format!("{f}: x1 = {} must be greater than x0 = {}", s.x1, s.x0));
        }
        pos(&format!("{f}.od"), s.od)?;
        nonneg(&format!("{f}.id"), s.id)?;
        if s.id >= s.od {
            return Err(format!("{f}.id = {} must be smaller than od = {}", s.id, s.od));
        }
        let fill = match s.fill {
            Some(fill) if !(fill.is_finite() && fill > 0.0 && fill <= 1.0) => {
                return Err(format!("{f}.fill = {fill} must lie in (0, 1]"));
            }
            Some(_) if s.mass.is_some() => return Err(format!("{f}: `fill` has no meaning with `mass`")),
            Some(fill) => fill,
            None => 1.0,
        };
        let volume = std::f64::consts::FRAC_PI_4 * (s.od * s.od - s.id * s.id) * (s.x1 - s.x0);
        let density = match (&s.material, s.density, s.mass) {
            (Some(m), None, None) => spec.material(m, &format!("{f}.material"))?.density * fill,
            (None, Some(d), None) => {
                pos(&format!("{f}.density"), d)?;
                d * fill
            }
            (None, None, Some(m)) => {
                pos(&format!("{f}.mass"), m)?;
                m / volume
            }
            _ => return Err(format!("{f}: give exactly one of `material`, `density` (kg/m^3) or `mass` (kg)")),
        };
        out.push(MassSleeve { name: s.name.clone(), from, to, od: s.od, id: s.id, density });
    }
    Ok(out)
}

fn resolve_springs(spec: &ModelSpec) -> Check<Vec<Spring>> {
    let mut out = Vec::with_capacity(spec.springs.len());
    for (i, s) in spec.springs.iter().enumerate() {
        let f = format!("springs[{i}]");
        let a = spec.parse_point(&s.a, &format!("{f}.a"))?;
        let b = spec.parse_end(&s.b, &format!("{f}.b"))?;
        if b.as_ref() == Some(&a) {
            return Err(format!("{f}: a = b = \"{}\" connects a point to itself", s.a));
        }
        let law = match (&s.stiffness, s.speed_table.is_empty()) {
            (Some(k), true) => LinearLaw::constant(coupling_of(k, s.damping.as_ref(), &f)?),
            (None, false) => {
                if s.damping.is_some() {
                    return Err(format!("{f}.damping: give the damping in the rows of speed_table"));
                }
                let rows = s.speed_table.iter().enumerate().map(|(j, r)| {
                    let g = format!("{f}.speed_table[{j}]");
                    Ok((r.rpm, coupling_of(&r.stiffness, r.damping.as_ref(), &g)?))
                });
                table_law(rows.collect::<Check<Vec<_>>>()?, &format!("{f}.speed_table"))?
            }
            (Some(_), false) => return Err(format!("{f}: give either stiffness/damping or speed_table, not both")),
            (None, true) => return Err(format!("{f}.stiffness: missing (or a speed_table)")),
        };
        out.push(Spring { name: s.name.clone(), a, b, law });
    }
    Ok(out)
}

/// Checks one set of 5x5 coefficients: every entry finite, the diagonal (direct
/// stiffness and damping) non-negative; off-diagonal (cross-coupled) terms may have
/// either sign. `f` is the field path of the owner of `stiffness` and `damping`.
fn coupling_of(k: &Coeffs5, c: Option<&Coeffs5>, f: &str) -> Check<fe_core::Coupling5> {
    for (name, v) in [("stiffness", Some(k)), ("damping", c)] {
        match v {
            Some(Coeffs5::Diagonal(d)) => {
                for (j, x) in d.iter().enumerate() {
                    nonneg(&format!("{f}.{name}[{j}]"), *x)?;
                }
            }
            Some(Coeffs5::Matrix(m)) => {
                for (r, row) in m.iter().enumerate() {
                    for (j, x) in row.iter().enumerate() {
                        let g = format!("{f}.{name}[{r}][{j}]");
                        if r == j {
                            nonneg(&g, *x)?;
                        } else if !x.is_finite() {
                            return Err(format!("{g} = {x} must be finite"));
                        }
                    }
                }
            }
            None => {}
        }
    }
    Ok(fe_core::Coupling5 { stiffness: k.matrix(), damping: c.map_or([[0.0; 5]; 5], Coeffs5::matrix) })
}

/// A speed table's law: the rows' speeds finite, non-negative and strictly increasing.
fn table_law(rows: Vec<(f64, fe_core::Coupling5)>, f: &str) -> Check<LinearLaw> {
    for (j, (rpm, _)) in rows.iter().enumerate() {
        nonneg(&format!("{f}[{j}].rpm"), *rpm)?;
        if j > 0 && *rpm <= rows[j - 1].0 {
            return Err(format!("{f}[{j}].rpm = {rpm} must be greater than the previous row's {}", rows[j - 1].0));
        }
    }
    Ok(LinearLaw { rows })
}

/// The 5x5 coefficients of a linear bearing row: the `stiffness`/`damping` matrices,
/// or from the named coefficients the diagonal `[axial, radial, radial, tilt, tilt]`,
/// damping `[axial_damping, radial_damping, radial_damping, 0, 0]`, and the
/// cross-coupled radial terms `kyz`, `kzy`, `cyz`, `czy`.
fn linear_bearing_coupling(l: &LinearBearingSpec, f: &str) -> Check<fe_core::Coupling5> {
    let named = [l.tilt, l.radial_damping, l.axial_damping, l.kyz, l.kzy, l.cyz, l.czy];
    match (&l.stiffness, l.radial, l.axial) {
        (Some(k), None, None) if named.iter().all(|v| *v == 0.0) => return coupling_of(k, l.damping.as_ref(), f),
        (Some(_), _, _) => {
            return Err(format!(
                "{f}: give either the stiffness/damping matrices or the named coefficients (radial, axial, tilt, ...), not both"
            ));
        }
        (None, _, _) if l.damping.is_some() => {
            return Err(format!("{f}.damping: a damping matrix needs the stiffness matrix (stiffness)"));
        }
        _ => {}
    }
    let radial = l.radial.ok_or_else(|| format!("{f}.radial: missing (N/m), or give the stiffness matrix"))?;
    let axial = l.axial.ok_or_else(|| format!("{f}.axial: missing (N/m), or give the stiffness matrix"))?;
    for (name, v) in [("radial", radial), ("axial", axial), ("tilt", l.tilt), ("radial_damping", l.radial_damping)]
        .into_iter()
        .chain([("axial_damping", l.axial_damping)])
    {
        nonneg(&format!("{f}.{name}"), v)?;
    }
    for (name, v) in [("kyz", l.kyz), ("kzy", l.kzy), ("cyz", l.cyz), ("czy", l.czy)] {
        if !v.is_finite() {
            return Err(format!("{f}.{name} = {v} must be finite"));
        }
    }
    let mut c = fe_core::Coupling5::diagonal(
        [axial, radial, radial, l.tilt, l.tilt],
        [l.axial_damping, l.radial_damping, l.radial_damping, 0.0, 0.0],
    );
    (c.stiffness[1][2], c.stiffness[2][1], c.damping[1][2], c.damping[2][1]) = (l.kyz, l.kzy, l.cyz, l.czy);
    Ok(c)
}

/// A bearing's linear law from `linear` or `linear_table` (`None` for neither).
fn linear_bearing_law(b: &BearingSpec, f: &str) -> Check<Option<LinearLaw>> {
    match (&b.linear, b.linear_table.is_empty()) {
        (Some(l), true) => {
            if let Some(r) = l.rpm {
                return Err(format!("{f}.linear.rpm = {r}: a speed belongs to the rows of linear_table"));
            }
            Ok(Some(LinearLaw::constant(linear_bearing_coupling(l, &format!("{f}.linear"))?)))
        }
        (None, false) => {
            let mut rows = Vec::with_capacity(b.linear_table.len());
            for (j, l) in b.linear_table.iter().enumerate() {
                let g = format!("{f}.linear_table[{j}]");
                let rpm = l.rpm.ok_or_else(|| format!("{g}.rpm: missing (the row's speed, rpm)"))?;
                rows.push((rpm, linear_bearing_coupling(l, &g)?));
            }
            table_law(rows, &format!("{f}.linear_table")).map(Some)
        }
        (Some(_), false) => Err(format!("{f}: give either linear or linear_table, not both")),
        (None, true) => Ok(None),
    }
}

/// The bearings, with the loading direction of a bearing in no set (+1); the sets give
/// the others theirs ([`resolve_sets`]).
fn resolve_bearings(spec: &ModelSpec) -> Check<Vec<PlacedBearing>> {
    let mut out = Vec::with_capacity(spec.bearings.len());
    for (i, b) in spec.bearings.iter().enumerate() {
        let f = format!("bearings[{i}]");
        if b.name.is_empty() || spec.bearings[..i].iter().any(|o| o.name == b.name) {
            return Err(format!("{f}.name = \"{}\" must be non-empty and unique", b.name));
        }
        let shaft = spec.parse_point(&b.shaft, &format!("{f}.shaft"))?;
        if !spec.beams[shaft.beam].rotating {
            return Err(format!("{f}.shaft = \"{}\" must be on a rotating beam", b.shaft));
        }
        let housing = spec.parse_end(&b.housing, &format!("{f}.housing"))?;
        if let Some(h) = &housing
            && spec.beams[h.beam].rotating
        {
            return Err(format!("{f}.housing = \"{}\" must be on a stationary beam or \"ground\"", b.housing));
        }
        let model = match (b.model, linear_bearing_law(b, &f)?) {
            (BearingModelKind::Linear, None) => {
                return Err(format!(
                    "{f}.linear: missing; `model = \"linear\"` needs radial/axial stiffnesses (linear or linear_table)"
                ));
            }
            (BearingModelKind::Linear, Some(l)) => BearingModel::Linear(l),
            (BearingModelKind::Jones, _) => BearingModel::Jones,
        };
        out.push(PlacedBearing {
            name: b.name.clone(),
            type_name: b.bearing_type.clone(),
            shaft,
            housing,
            model,
            direction: 1.0,
        });
    }
    Ok(out)
}

/// The sets, and the loading direction of each member from the set's arrangement
/// (ordered by shaft position, so that "first" means lower x).
fn resolve_sets(spec: &ModelSpec, bearings: &mut [PlacedBearing]) -> Check<Vec<BearingSet>> {
    let mut out: Vec<BearingSet> = Vec::with_capacity(spec.bearing_sets.len());
    for (i, set) in spec.bearing_sets.iter().enumerate() {
        let f = format!("bearing_sets[{i}]");
        if set.bearings.is_empty() {
            return Err(format!("{f}.bearings: empty"));
        }
        let mut members = Vec::with_capacity(set.bearings.len());
        for (j, n) in set.bearings.iter().enumerate() {
            let Some(b) = bearings.iter().position(|b| &b.name == n) else {
                return Err(format!("{f}.bearings[{j}] = \"{n}\": no bearing of that name"));
            };
            if out.iter().any(|o| o.members.contains(&b)) || members.contains(&b) {
                return Err(format!("{f}.bearings[{j}] = \"{n}\" is in two sets"));
            }
            members.push(b);
        }
        match (set.arrangement, set.tandem_direction) {
            (Arrangement::T, Some(_)) => {}
            (Arrangement::T, None) => {
                return Err(format!("{f}.tandem_direction: missing; a tandem set needs \"+x\" or \"-x\""));
            }
            (_, Some(d)) => {
                return Err(format!("{f}.tandem_direction = {d:?} only applies to tandem sets"));
            }
            _ => {}
        }
        if matches!(set.arrangement, Arrangement::O | Arrangement::X) && members.len() != 2 {
            return Err(format!(
                "{f}.bearings: arrangement {:?} needs exactly 2 bearings, got {}",
                set.arrangement,
                members.len()
            ));
        }
        let mut ordered = members.clone();
        ordered.sort_by(|&a, &b| bearings[a].shaft.x.total_cmp(&bearings[b].shaft.x));
        match set.arrangement {
            Arrangement::O => (bearings[ordered[0]].direction, bearings[ordered[1]].direction) = (1.0, -1.0),
            Arrangement::X => (bearings[ordered[0]].direction, bearings[ordered[1]].direction) = (-1.0, 1.0),
            Arrangement::T => {
                let s = set.tandem_direction.map_or(1.0, AxialDirection::sign);
                for &m in &ordered {
                    bearings[m].direction = s;
                }
            }
        }
        check_preload(set, &members, bearings, &f)?;
        out.push(BearingSet { name: set.name.clone(), members, arrangement: set.arrangement, preload: set.preload });
    }
    Ok(out)
}

fn check_preload(set: &BearingSetSpec, members: &[usize], bearings: &[PlacedBearing], f: &str) -> Check {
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
            // the sleeve slides in one housing: every outer ring of the set must be on
            // the same beam (or all on ground)
            let beams: Vec<Option<usize>> = members.iter().map(|&m| bearings[m].housing.map(|p| p.beam)).collect();
            if beams.windows(2).any(|w| w[0] != w[1]) {
                return Err(format!(
                    "{f}: the bearings of a spring-preloaded set must all sit in the same housing beam (or all on ground)"
                ));
            }
            // the spring pushes the sleeve one way: it loads every bearing of the set only
            // if they share a loading direction
            let dir = bearings[members[0]].direction;
            if members.iter().any(|&m| bearings[m].direction != dir) {
                return Err(format!(
                    "{f} (`{}`): a constant-force preload needs all its bearings loaded in one direction (a tandem set)",
                    set.name
                ));
            }
        }
    }
    Ok(())
}

/// Every beam must be held radially: connected to ground through a chain of bearings
/// (Jones, or linear with radial stiffness) and springs with radial stiffness. A beam
/// that is not would be a free rigid body: singular statics, 0 Hz modes.
fn check_radial_support(spec: &ModelSpec, springs: &[Spring], bearings: &[PlacedBearing]) -> Check {
    let nb = spec.beams.len();
    // edges between beams; index nb is ground
    let end = |p: &Option<Point>| p.map_or(nb, |p| p.beam);
    let mut edges: Vec<(usize, usize)> = Vec::new();
    for s in springs {
        if s.law.radial() {
            edges.push((s.a.beam, end(&s.b)));
        }
    }
    for b in bearings {
        let radial = match &b.model {
            BearingModel::Jones => true,
            BearingModel::Linear(l) => l.radial(),
        };
        if radial {
            edges.push((b.shaft.beam, end(&b.housing)));
        }
    }
    let mut held = vec![false; nb + 1];
    held[nb] = true;
    loop {
        let mut changed = false;
        for &(a, b) in &edges {
            if held[a] != held[b] {
                held[a] = true;
                held[b] = true;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    match (0..nb).find(|&i| !held[i]) {
        Some(i) => Err(format!(
            "beams[{i}] (`{}`) has no radial support: no chain of bearings or springs with radial stiffness (ky or kz > 0: stiffness[1], stiffness[2] or a matrix's [1][1], [2][2]) connects it to ground",
            spec.beams[i].name
        )),
        None => Ok(()),
    }
}

fn resolve_damping(spec: &ModelSpec) -> Check<Damping> {
    let Some(d) = &spec.damping else { return Ok(Damping::None) };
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
    Ok(match (d.modal_ratio, d.rayleigh_alpha, d.rayleigh_beta) {
        (Some(z), _, _) => Damping::Modal { ratio: z },
        (None, a, b) if a.is_some() || b.is_some() => {
            Damping::Rayleigh { alpha: a.unwrap_or(0.0), beta: b.unwrap_or(0.0) }
        }
        _ => Damping::None,
    })
}
