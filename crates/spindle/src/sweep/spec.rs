//! The sweep file: a base case and axes over its fields (see `data/sweeps/FORMAT.md`),
//! expanded into checked cases with stable ids.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use toml::{Table, Value};

use super::path::{self, Segment};
use crate::error::{Error, Result};
use crate::model::Model;
use crate::simulate::CaseSpec;

/// How the axes combine into cases.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Combine {
    /// Every combination of the axes' values (the first axis varies slowest).
    #[default]
    Grid,
    /// The i-th case takes every axis's i-th value (equal-length lists).
    Zip,
    /// `samples` cases drawn independently from the axes' ranges or choices (seeded).
    Random,
}

#[derive(Deserialize)]
#[serde(untagged)]
enum BaseToml {
    Path(String),
    Inline(Table),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepToml {
    #[serde(default)]
    name: String,
    base: BaseToml,
    #[serde(default)]
    combine: Combine,
    samples: Option<usize>,
    #[serde(default)]
    seed: u64,
    /// Fixed overrides of the base case: field path -> value.
    #[serde(default)]
    set: Table,
    axes: Vec<AxisToml>,
    #[serde(default)]
    diagnosis: DiagnosisSpec,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct AxisToml {
    field: String,
    values: Option<Vec<Value>>,
    range: Option<[f64; 2]>,
    #[serde(default)]
    log: bool,
    #[serde(default)]
    integer: bool,
    choices: Option<Vec<Value>>,
}

/// What the manifest's diagnosis and features are computed on.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DiagnosisSpec {
    /// Output column (e.g. `shaft@0.0:y:acc`); default the first acceleration column.
    pub signal: Option<String>,
    /// Jones bearing whose kinematic frequencies the diagnosis looks for; default the
    /// base case's first defect's bearing, else the model's first bearing. Fixed for the
    /// whole sweep, so that the features never depend on a swept label.
    pub bearing: Option<String>,
}

/// Where an axis draws its values from.
#[derive(Debug, Clone, PartialEq)]
pub enum Domain {
    /// A list (grid, zip; random: uniform choice).
    Values(Vec<Value>),
    /// `[lo, hi]` (random only): uniform, log-uniform with `log`, rounded with `integer`.
    Range {
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
        /// Log-uniform.
        log: bool,
        /// Rounded to integers.
        integer: bool,
    },
}

/// One axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// The field path as written (`defects[0].length`, `model.sets[0].preload.force`,
    /// `defects.count`).
    pub field: String,
    /// The manifest column: the path with `[i]` and `.` as `_`, and the unit appended
    /// (`defects_0_length_m`).
    pub column: String,
    /// Target document and path.
    target: Target,
    /// Values.
    pub domain: Domain,
}

#[derive(Debug, Clone, PartialEq)]
enum Target {
    Case(Vec<Segment>),
    Model(Vec<Segment>),
    /// `defects.count`: the number of copies of `defects[0]`.
    DefectCount,
    /// `defects.spacing_deg`: their angular spacing (default 360 / count).
    DefectSpacing,
}

/// A checked sweep.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// Label.
    pub name: String,
    /// The sweep file (or the origin given to [`Sweep::parse`]).
    pub origin: String,
    /// How the axes combine.
    pub combine: Combine,
    /// The axes.
    pub axes: Vec<Axis>,
    /// Diagnosis settings.
    pub diagnosis: DiagnosisSpec,
    /// The cases, in order.
    pub cases: Vec<SweepCase>,
    /// A hash of every case id in order: the sweep's identity in manifests.
    pub hash: String,
}

/// One resolved case of a sweep (serialisable, to be sent to a worker process).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SweepCase {
    /// Position in the sweep (0-based).
    pub index: usize,
    /// Stable id: 16 hex digits of a hash of the resolved case and model.
    pub id: String,
    /// The swept values, one per axis.
    pub params: Vec<Value>,
    /// The resolved case (its `model` field is `model.toml`).
    pub case_toml: String,
    /// The resolved model file.
    pub model_toml: String,
    /// The parsed case.
    pub case: CaseSpec,
    /// Time steps of the case.
    pub steps: u64,
}

/// Unit suffix of a case or model field by its last name (fields whose name carries
/// the unit, `speed_rpm`, `*_deg`, `snr_db`, get none).
fn unit_of(last: &str) -> &'static str {
    match last {
        "duration" | "dt" => "s",
        "force" => "N",
        "mass" | "sleeve_mass" => "kg",
        "eccentricity" | "length" | "depth" | "offset" => "m",
        "acc_density" => "m_s2_per_rtHz",
        "spring_stiffness" | "sleeve_radial_stiffness" => "N_per_m",
        "jitter" | "mean" => "frac",
        _ => "",
    }
}

fn column_name(field: &str) -> String {
    let mut c: String = field.chars().map(|ch| if ch.is_ascii_alphanumeric() { ch } else { '_' }).collect();
    while c.contains("__") {
        c = c.replace("__", "_");
    }
    let c = c.trim_end_matches('_').to_string();
    let last = field.rsplit('.').next().unwrap_or(field);
    let last = last.split('[').next().unwrap_or(last);
    match unit_of(last) {
        "" => c,
        u => format!("{c}_{u}"),
    }
}

fn parse_axis(i: usize, a: AxisToml, combine: Combine) -> std::result::Result<Axis, String> {
    let at = format!("axes[{i}] (field \"{}\")", a.field);
    let target = match a.field.as_str() {
        "defects.count" => Target::DefectCount,
        "defects.spacing_deg" => Target::DefectSpacing,
        f => match f.strip_prefix("model.") {
            Some(m) => Target::Model(path::parse(m)?),
            None => Target::Case(path::parse(f)?),
        },
    };
    if matches!(&target, Target::Case(p) if p.first() == Some(&Segment::Key("model".into()))) {
        return Err(format!("{at}: the model file is fixed by the base case; sweep its fields as model.<path>"));
    }
    let domain = match (a.values.or(a.choices), a.range) {
        (Some(_), Some(_)) => return Err(format!("{at}: give either values/choices or range, not both")),
        (None, None) => return Err(format!("{at}: give values (or choices), or a range")),
        (Some(v), None) if v.is_empty() => return Err(format!("{at}: values is empty")),
        (Some(v), None) => Domain::Values(v),
        (None, Some([lo, hi])) => {
            if combine != Combine::Random {
                return Err(format!(
                    "{at}: range = [{lo}, {hi}] needs combine = \"random\"; give values for a grid or zip"
                ));
            }
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(format!("{at}: range = [{lo}, {hi}] must be finite with lo <= hi"));
            }
            if a.log && lo <= 0.0 {
                return Err(format!("{at}: a log range needs lo > 0, got {lo}"));
            }
            Domain::Range { lo, hi, log: a.log, integer: a.integer }
        }
    };
    Ok(Axis { column: column_name(&a.field), field: a.field, target, domain })
}

/// FNV-1a (64 bit): stable across platforms and releases, enough for case ids.
pub(super) fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3))
}

/// The parameter tuples of the cases.
fn combinations(
    axes: &[Axis],
    combine: Combine,
    samples: Option<usize>,
    seed: u64,
) -> std::result::Result<Vec<Vec<Value>>, String> {
    let list = |a: &Axis| match &a.domain {
        Domain::Values(v) => v.clone(),
        Domain::Range { .. } => Vec::new(),
    };
    match combine {
        Combine::Grid => {
            if samples.is_some() {
                return Err("samples is for combine = \"random\"".into());
            }
            let mut out = vec![Vec::new()];
            for a in axes {
                let vals = list(a);
                out = out
                    .into_iter()
                    .flat_map(|p| vals.iter().map(move |v| [p.clone(), vec![v.clone()]].concat()))
                    .collect();
            }
            Ok(out)
        }
        Combine::Zip => {
            if samples.is_some() {
                return Err("samples is for combine = \"random\"".into());
            }
            let n = axes.first().map_or(0, |a| list(a).len());
            if let Some(a) = axes.iter().find(|a| list(a).len() != n) {
                return Err(format!(
                    "combine = \"zip\" needs equal-length values: axes[0] has {n}, \"{}\" has {}",
                    a.field,
                    list(a).len()
                ));
            }
            Ok((0..n).map(|i| axes.iter().map(|a| list(a)[i].clone()).collect()).collect())
        }
        Combine::Random => {
            let n = samples.ok_or("combine = \"random\" needs samples = N")?;
            if n == 0 {
                return Err("samples = 0 must be >= 1".into());
            }
            let mut rng = diag::synth::SplitMix64::new(seed);
            let mut uniform = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
            Ok((0..n)
                .map(|_| {
                    axes.iter()
                        .map(|a| match &a.domain {
                            Domain::Values(v) => v[((uniform() * v.len() as f64) as usize).min(v.len() - 1)].clone(),
                            Domain::Range { lo, hi, log, integer } => {
                                let u = uniform();
                                let x =
                                    if *log { (lo.ln() + u * (hi.ln() - lo.ln())).exp() } else { lo + u * (hi - lo) };
                                if *integer { Value::Integer(x.round() as i64) } else { Value::Float(x) }
                            }
                        })
                        .collect()
                })
                .collect())
        }
    }
}

fn number(v: &Value) -> Option<f64> {
    match v {
        Value::Float(f) => Some(*f),
        Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// Applies one case's values to copies of the base case and model.
fn apply(axes: &[Axis], values: &[Value], case: &mut Table, model: &mut Table) -> std::result::Result<(), String> {
    let (mut count, mut spacing) = (None, None);
    for (a, v) in axes.iter().zip(values) {
        match &a.target {
            Target::Case(p) => path::set(case, p, v.clone(), &a.field)?,
            Target::Model(p) => path::set(model, p, v.clone(), &a.field)?,
            Target::DefectCount => match v {
                Value::Integer(n) if (0..=64).contains(n) => count = Some(*n as usize),
                _ => return Err(format!("defects.count = {v} must be an integer in 0..=64")),
            },
            Target::DefectSpacing => {
                spacing = Some(number(v).ok_or_else(|| format!("defects.spacing_deg = {v} must be a number"))?)
            }
        }
    }
    if let Some(n) = count {
        let defects = case.get("defects").and_then(Value::as_array).cloned().unwrap_or_default();
        let first = match defects.first() {
            Some(Value::Table(t)) => t.clone(),
            _ if n == 0 => Table::new(),
            _ => return Err("defects.count needs a base case with at least one defect (defects[0] is copied)".into()),
        };
        let step = spacing.unwrap_or(360.0 / n.max(1) as f64);
        let p0 = first.get("position_deg").and_then(number).unwrap_or(0.0);
        let copies = (0..n)
            .map(|k| {
                let mut d = first.clone();
                d.insert("position_deg".into(), Value::Float(p0 + k as f64 * step));
                Value::Table(d)
            })
            .collect();
        case.insert("defects".into(), Value::Array(copies));
    } else if spacing.is_some() {
        return Err("defects.spacing_deg needs a defects.count axis".into());
    }
    Ok(())
}

fn describe(axes: &[Axis], values: &[Value]) -> String {
    axes.iter().zip(values).map(|(a, v)| format!("{} = {v}", a.field)).collect::<Vec<_>>().join(", ")
}

/// Checks the case's model-dependent names and points on the resolved model (the
/// rest is checked when it is prepared).
fn check_against_model(case: &CaseSpec, model: &Model) -> std::result::Result<(), String> {
    let bearing = |name: &str, field: String| {
        if model.bearings.iter().any(|b| b.name == name) {
            Ok(())
        } else {
            let names: Vec<&str> = model.bearings.iter().map(|b| b.name.as_str()).collect();
            Err(format!("{field} = \"{name}\" is not a bearing of the model ({})", names.join(", ")))
        }
    };
    for (i, d) in case.defects.iter().enumerate() {
        bearing(&d.bearing, format!("defects[{i}].bearing"))?;
    }
    for (i, n) in case.stiffness_history.iter().enumerate() {
        bearing(n, format!("stiffness_history[{i}]"))?;
    }
    for (i, u) in case.unbalance.iter().enumerate() {
        model.point(&u.at, &format!("unbalance[{i}].at"))?;
    }
    for (i, o) in case.outputs.iter().enumerate() {
        model.point(&o.at, &format!("outputs[{i}].at"))?;
    }
    Ok(())
}

impl Sweep {
    /// Reads and expands a sweep file; every case is checked before any runs.
    pub fn load(path: &Path) -> Result<Sweep> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io("reading", path, e))?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Sweep::parse(&text, &path.display().to_string(), &dir)
    }

    /// Parses and expands a sweep from TOML text; `origin` names it in errors, relative
    /// paths are relative to `dir`.
    pub fn parse(text: &str, origin: &str, dir: &Path) -> Result<Sweep> {
        let bad = |e: String| Error::Input(format!("{origin}: {e}"));
        let raw: SweepToml = toml::from_str(text).map_err(|e| bad(e.to_string().trim_end().to_string()))?;
        if raw.axes.is_empty() {
            return Err(bad("axes is empty: give at least one [[axes]]".into()));
        }
        let (mut base, base_dir) = base_case(raw.base, dir).map_err(bad)?;
        let mut fixed = Vec::new();
        for (field, v) in &raw.set {
            if field == "model" || field.starts_with("model.") || field.starts_with("defects.") {
                return Err(bad(format!(
                    "set.\"{field}\": only case fields can be set here; sweep model fields as an axis"
                )));
            }
            let p = path::parse(field).map_err(|e| bad(format!("set: {e}")))?;
            fixed.push((p, v.clone(), field.clone()));
        }
        for (p, v, field) in fixed {
            path::set(&mut base, &p, v, &field).map_err(|e| bad(format!("set: {e}")))?;
        }
        let model_rel =
            base.get("model").and_then(Value::as_str).ok_or_else(|| bad("the base case has no model".into()))?;
        let model_path = base_dir.join(model_rel);
        let model_text = std::fs::read_to_string(&model_path)
            .map_err(|e| Error::io("reading the base case's model", &model_path, e))?;
        let model: Table = toml::from_str(&model_text).map_err(|e| bad(format!("{}: {e}", model_path.display())))?;
        let axes = (raw.axes.into_iter().enumerate())
            .map(|(i, a)| parse_axis(i, a, raw.combine))
            .collect::<std::result::Result<Vec<_>, _>>()
            .map_err(bad)?;
        let mut seen = std::collections::HashSet::new();
        if let Some(a) = axes.iter().find(|a| !seen.insert(a.column.clone())) {
            return Err(bad(format!("field \"{}\" is swept twice", a.field)));
        }
        let combos = combinations(&axes, raw.combine, raw.samples, raw.seed).map_err(bad)?;
        let mut models: std::collections::HashMap<String, Model> = Default::default();
        let mut cases = Vec::with_capacity(combos.len());
        for (index, values) in combos.into_iter().enumerate() {
            let at = |e: String| bad(format!("case {index} ({}): {e}", describe(&axes, &values)));
            let (mut c, mut m) = (base.clone(), model.clone());
            apply(&axes, &values, &mut c, &mut m).map_err(at)?;
            c.insert("model".into(), Value::String("model.toml".into()));
            let case_toml = toml::to_string(&c).map_err(|e| at(e.to_string()))?;
            let model_toml = toml::to_string(&m).map_err(|e| at(e.to_string()))?;
            let case = CaseSpec::parse(&case_toml, "case")
                .map_err(|e| at(e.to_string().trim_start_matches("case: ").to_string()))?;
            if !models.contains_key(&model_toml) {
                let resolved = Model::parse(&model_toml, "model")
                    .map_err(|e| at(format!("the model: {}", e.to_string().trim_start_matches("model: "))))?;
                models.insert(model_toml.clone(), resolved);
            }
            check_against_model(&case, &models[&model_toml]).map_err(at)?;
            let id = format!("{:016x}", fnv1a(format!("{case_toml}\n\u{0}\n{model_toml}").as_bytes()));
            let steps = (case.duration / case.dt).round() as u64;
            cases.push(SweepCase { index, id, params: values, case_toml, model_toml, case, steps });
        }
        let all: String = cases.iter().map(|c| c.id.as_str()).collect::<Vec<_>>().join(",");
        let hash = format!("{:016x}", fnv1a(all.as_bytes()));
        let mut diagnosis = raw.diagnosis;
        if diagnosis.bearing.is_none() {
            let m = models.values().next().expect("at least one case");
            diagnosis.bearing = base_defect_bearing(&base).or_else(|| m.bearings.first().map(|b| b.name.clone()));
        }
        Ok(Sweep { name: raw.name, origin: origin.to_string(), combine: raw.combine, axes, diagnosis, cases, hash })
    }

    /// Time steps of every case.
    pub fn total_steps(&self) -> u64 {
        self.cases.iter().map(|c| c.steps).sum()
    }
}

fn base_defect_bearing(base: &Table) -> Option<String> {
    let d = base.get("defects")?.as_array()?.first()?;
    Some(d.get("bearing")?.as_str()?.to_string())
}

/// The base case as a table, and the directory its model path is relative to.
fn base_case(base: BaseToml, dir: &Path) -> std::result::Result<(Table, PathBuf), String> {
    match base {
        BaseToml::Inline(t) => Ok((t, dir.to_path_buf())),
        BaseToml::Path(p) => {
            let path = dir.join(&p);
            let text = std::fs::read_to_string(&path)
                .map_err(|e| format!("base = \"{p}\": reading {}: {e}", path.display()))?;
            let t: Table = toml::from_str(&text).map_err(|e| format!("base = \"{p}\": {e}"))?;
            Ok((t, path.parent().map(Path::to_path_buf).unwrap_or_default()))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_carry_units() {
        assert_eq!(column_name("speed_rpm"), "speed_rpm");
        assert_eq!(column_name("defects[0].length"), "defects_0_length_m");
        assert_eq!(column_name("model.sets[0].preload.force"), "model_sets_0_preload_force_N");
        assert_eq!(column_name("noise.snr_db"), "noise_snr_db");
        assert_eq!(column_name("duration"), "duration_s");
    }

    #[test]
    fn fnv_matches_the_published_vectors() {
        // FNV-1a 64-bit test vectors (Fowler, Noll, Vo; IETF draft-eastlake-fnv)
        assert_eq!(fnv1a(b""), 0xcbf29ce484222325);
        assert_eq!(fnv1a(b"a"), 0xaf63dc4c8601ec8c);
        assert_eq!(fnv1a(b"foobar"), 0x85944171f73967e8);
    }
}
