//! The sweep manifest: one row per case, as Parquet (read by pandas, polars, pyarrow,
//! DuckDB, Spark) and as CSV; merging the manifests of shards.
//!
//! The Parquet file is written with the `parquet` crate's low-level writer: one row
//! group, uncompressed, nullable columns (a null where a failed case has no value,
//! never a NaN). Key-value metadata: `spindle.sweep_hash` (the sweep's identity),
//! `spindle.shard` (`I/N`), `spindle.cases` (cases in the whole sweep).

use std::fs::File;
use std::path::{Component, Path, PathBuf};
use std::sync::Arc;

use parquet::basic::{LogicalType, Repetition, Type as Physical};
use parquet::data_type::{BoolType, ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::file::writer::SerializedFileWriter;
use parquet::record::Field;
use parquet::schema::types::Type;
use serde::{Deserialize, Serialize};
use toml::Value;

use super::run::{Shard, write_atomic};
use super::spec::{Sweep, SweepCase};
use crate::error::{Error, Result};

/// Status of a case.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Outputs complete.
    Ok,
    /// Failed; `error` says why.
    Failed,
}

/// Standard features of the diagnosis signal (in its units: m/s^2 for an acceleration).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Features {
    /// Root mean square.
    pub rms: f64,
    /// Largest absolute value.
    pub peak: f64,
    /// `peak / rms`.
    pub crest_factor: f64,
    /// Kurtosis `m4 / m2^2` of the mean-removed signal (3 for a Gaussian).
    pub kurtosis: f64,
}

impl Features {
    /// The features of `x` (zeros for an empty or constant record).
    pub fn of(x: &[f64]) -> Features {
        let n = x.len().max(1) as f64;
        let mean = x.iter().sum::<f64>() / n;
        let rms = (x.iter().map(|v| v * v).sum::<f64>() / n).sqrt();
        let peak = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let m2 = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
        let m4 = x.iter().map(|v| (v - mean).powi(4)).sum::<f64>() / n;
        Features {
            rms,
            peak,
            crest_factor: if rms > 0.0 { peak / rms } else { 0.0 },
            kurtosis: if m2 > 0.0 { m4 / (m2 * m2) } else { 0.0 },
        }
    }
}

/// The envelope diagnosis of a case, as manifest columns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Diagnosed {
    /// Output column diagnosed.
    pub signal: String,
    /// Bearing whose frequencies were looked for.
    pub bearing: String,
    /// `healthy`, `outer_race`, `inner_race`, `ball`, `inconclusive`.
    pub verdict: String,
    /// Demodulation band (Hz).
    pub band_hz: [f64; 2],
    /// Kinematic frequencies: fr, FTF, BSF, BPFO, BPFI (Hz).
    pub frequencies_hz: [f64; 5],
    /// Family scores (sum of log10(1/P) of the significant lines): outer race, inner
    /// race, ball, shaft.
    pub scores: [f64; 4],
    /// Squared-envelope spectrum amplitude (signal units^2) at fr, BPFO, BPFI, BSF: the
    /// largest bin within `max(2 df, 2 %)` of each.
    pub envelope: [f64; 4],
}

impl Diagnosed {
    /// The columns of a diagnosis.
    pub fn of(d: &diag::Diagnosis, signal: &str, bearing: &str) -> Diagnosed {
        use diag::Family;
        let ff = &d.fault_frequencies;
        let score = |f| d.family(f).map_or(0.0, |e| e.score);
        let spec = &d.envelope_spectrum;
        let at = |f: f64| {
            let half = (2.0 * spec.df).max(0.02 * f);
            let lo = ((f - half) / spec.df).floor().max(0.0) as usize;
            let hi = (((f + half) / spec.df).ceil() as usize).min(spec.values.len().saturating_sub(1));
            spec.values.get(lo..=hi).map_or(0.0, |v| v.iter().fold(0.0f64, |m, x| m.max(*x)))
        };
        Diagnosed {
            signal: signal.to_string(),
            bearing: bearing.to_string(),
            verdict: d.verdict.to_string(),
            band_hz: [d.band.lo_hz, d.band.hi_hz],
            frequencies_hz: [ff.shaft, ff.ftf, ff.bsf, ff.bpfo, ff.bpfi],
            scores: [score(Family::OuterRace), score(Family::InnerRace), score(Family::Ball), score(Family::Shaft)],
            envelope: [at(ff.shaft), at(ff.bpfo), at(ff.bpfi), at(ff.bsf)],
        }
    }
}

/// One case of the manifest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ManifestRow {
    /// Position in the sweep.
    pub index: usize,
    /// Stable id.
    pub id: String,
    /// Swept values, one per axis (TOML values).
    pub params: Vec<Value>,
    /// Status.
    pub status: Status,
    /// Why it failed.
    pub error: Option<String>,
    /// `reduced` or `full`.
    pub engine: String,
    /// Time steps integrated.
    pub steps: Option<u64>,
    /// Output files, relative to the sweep directory: signals.csv, signals.npy,
    /// summary.json, the case file.
    pub files: Vec<String>,
    /// Features of the diagnosis signal.
    pub features: Option<Features>,
    /// The envelope diagnosis.
    pub diagnosis: Option<Diagnosed>,
    /// Why the diagnosis failed (the outputs are complete).
    pub diagnosis_error: Option<String>,
    /// Wall time of the case (s): in `rows/<id>.json` only, not in the manifest (which
    /// is reproducible to the bit).
    pub wall_s: f64,
}

impl ManifestRow {
    /// A row for `c`, not yet run.
    pub fn new(c: &SweepCase, engine: &str) -> ManifestRow {
        ManifestRow {
            index: c.index,
            id: c.id.clone(),
            params: c.params.clone(),
            status: Status::Failed,
            error: None,
            engine: engine.to_string(),
            steps: None,
            files: Vec::new(),
            features: None,
            diagnosis: None,
            diagnosis_error: None,
            wall_s: 0.0,
        }
    }
}

/// A column's type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// 64-bit float.
    Double,
    /// 64-bit integer.
    Int64,
    /// UTF-8 string.
    Utf8,
    /// Boolean.
    Bool,
}

/// A value of a manifest cell.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// Missing.
    Null,
    /// Float.
    F64(f64),
    /// Integer.
    I64(i64),
    /// String.
    Str(String),
    /// Boolean.
    Bool(bool),
}

/// A manifest as a table.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Column names and types.
    pub columns: Vec<(String, Kind)>,
    /// Rows of cells, one per column.
    pub rows: Vec<Vec<Cell>>,
    /// Key-value metadata.
    pub metadata: Vec<(String, String)>,
}

impl Table {
    /// The index of column `name`.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|(n, _)| n == name)
    }
    /// A metadata value.
    pub fn meta(&self, key: &str) -> Option<&str> {
        self.metadata.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
    }
}

fn axis_kind(values: &[&Value]) -> Kind {
    if values.iter().all(|v| v.is_integer()) {
        Kind::Int64
    } else if values.iter().all(|v| v.is_integer() || v.is_float()) {
        Kind::Double
    } else if values.iter().all(|v| v.is_bool()) {
        Kind::Bool
    } else {
        Kind::Utf8
    }
}

fn param_cell(v: &Value, kind: Kind) -> Cell {
    match (kind, v) {
        (Kind::Int64, Value::Integer(i)) => Cell::I64(*i),
        (Kind::Double, Value::Integer(i)) => Cell::F64(*i as f64),
        (Kind::Double, Value::Float(f)) => Cell::F64(*f),
        (Kind::Bool, Value::Boolean(b)) => Cell::Bool(*b),
        (_, Value::String(s)) => Cell::Str(s.clone()),
        (_, v) => Cell::Str(v.to_string()),
    }
}

const FIXED: [(&str, Kind); 31] = [
    ("status", Kind::Utf8),
    ("error", Kind::Utf8),
    ("engine", Kind::Utf8),
    ("steps", Kind::Int64),
    ("signals_csv", Kind::Utf8),
    ("signals_npy", Kind::Utf8),
    ("summary_json", Kind::Utf8),
    ("case_toml", Kind::Utf8),
    ("verdict", Kind::Utf8),
    ("diagnosis_signal", Kind::Utf8),
    ("diagnosis_bearing", Kind::Utf8),
    ("band_lo_hz", Kind::Double),
    ("band_hi_hz", Kind::Double),
    ("fr_hz", Kind::Double),
    ("ftf_hz", Kind::Double),
    ("bsf_hz", Kind::Double),
    ("bpfo_hz", Kind::Double),
    ("bpfi_hz", Kind::Double),
    ("score_outer_race", Kind::Double),
    ("score_inner_race", Kind::Double),
    ("score_ball", Kind::Double),
    ("score_shaft", Kind::Double),
    ("rms", Kind::Double),
    ("peak", Kind::Double),
    ("crest_factor", Kind::Double),
    ("kurtosis", Kind::Double),
    ("env_fr", Kind::Double),
    ("env_bpfo", Kind::Double),
    ("env_bpfi", Kind::Double),
    ("env_bsf", Kind::Double),
    ("diagnosis_error", Kind::Utf8),
];

fn fixed_cells(r: &ManifestRow) -> Vec<Cell> {
    let s = |v: Option<&str>| v.map_or(Cell::Null, |s| Cell::Str(s.to_string()));
    let f = |v: Option<f64>| v.map_or(Cell::Null, Cell::F64);
    let file = |i: usize| s(r.files.get(i).map(String::as_str));
    let d = r.diagnosis.as_ref();
    let ft = r.features.as_ref();
    let mut c = vec![
        Cell::Str(if r.status == Status::Ok { "ok" } else { "failed" }.into()),
        s(r.error.as_deref()),
        Cell::Str(r.engine.clone()),
        r.steps.map_or(Cell::Null, |n| Cell::I64(n as i64)),
        file(0),
        file(1),
        file(2),
        file(3),
        s(d.map(|d| d.verdict.as_str())),
        s(d.map(|d| d.signal.as_str())),
        s(d.map(|d| d.bearing.as_str())),
        f(d.map(|d| d.band_hz[0])),
        f(d.map(|d| d.band_hz[1])),
    ];
    c.extend((0..5).map(|i| f(d.map(|d| d.frequencies_hz[i]))));
    c.extend((0..4).map(|i| f(d.map(|d| d.scores[i]))));
    c.extend([f(ft.map(|x| x.rms)), f(ft.map(|x| x.peak)), f(ft.map(|x| x.crest_factor)), f(ft.map(|x| x.kurtosis))]);
    c.extend((0..4).map(|i| f(d.map(|d| d.envelope[i]))));
    c.push(s(r.diagnosis_error.as_deref()));
    debug_assert_eq!(c.len(), FIXED.len());
    c
}

/// The manifest table of `rows` (in case order).
pub fn table(sweep: &Sweep, rows: &[ManifestRow], shard: Shard) -> Table {
    let mut columns = vec![("index".to_string(), Kind::Int64), ("id".to_string(), Kind::Utf8)];
    let kinds: Vec<Kind> = (0..sweep.axes.len())
        .map(|a| axis_kind(&sweep.cases.iter().map(|c| &c.params[a]).collect::<Vec<_>>()))
        .collect();
    columns.extend(sweep.axes.iter().zip(&kinds).map(|(a, k)| (a.column.clone(), *k)));
    columns.extend(FIXED.iter().map(|(n, k)| (n.to_string(), *k)));
    let rows = rows
        .iter()
        .map(|r| {
            let mut c = vec![Cell::I64(r.index as i64), Cell::Str(r.id.clone())];
            c.extend(r.params.iter().zip(&kinds).map(|(v, k)| param_cell(v, *k)));
            c.extend(fixed_cells(r));
            c
        })
        .collect();
    let metadata = vec![
        ("spindle.sweep_hash".to_string(), sweep.hash.clone()),
        ("spindle.shard".to_string(), format!("{}/{}", shard.index, shard.count)),
        ("spindle.cases".to_string(), sweep.cases.len().to_string()),
        ("spindle.sweep".to_string(), sweep.name.clone()),
    ];
    Table { columns, rows, metadata }
}

/// Writes the manifest of `rows` as `DIR/<stem>.parquet` and `DIR/<stem>.csv`.
pub fn write_manifest(sweep: &Sweep, rows: &[ManifestRow], dir: &Path, shard: Shard) -> Result<Vec<PathBuf>> {
    let t = table(sweep, rows, shard);
    write_table(&t, dir, &shard.manifest_stem())
}

/// Writes `t` as `DIR/<stem>.parquet` and `DIR/<stem>.csv` (each through a temporary
/// file and a rename).
pub fn write_table(t: &Table, dir: &Path, stem: &str) -> Result<Vec<PathBuf>> {
    let pq = dir.join(format!("{stem}.parquet"));
    let bytes = parquet_bytes(t).map_err(|e| Error::Solve(format!("writing {}: {e}", pq.display())))?;
    write_atomic(&pq, &bytes)?;
    let csv = dir.join(format!("{stem}.csv"));
    write_atomic(&csv, csv_text(t).as_bytes())?;
    Ok(vec![pq, csv])
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) { format!("\"{}\"", s.replace('"', "\"\"")) } else { s.to_string() }
}

/// The CSV text of `t`: a header, then one line per row; nulls are empty fields,
/// floats in Rust's shortest round-trip form.
pub fn csv_text(t: &Table) -> String {
    let mut out = t.columns.iter().map(|(n, _)| csv_field(n)).collect::<Vec<_>>().join(",");
    out.push('\n');
    for r in &t.rows {
        let line: Vec<String> = r
            .iter()
            .map(|c| match c {
                Cell::Null => String::new(),
                Cell::F64(v) => format!("{v:?}"),
                Cell::I64(v) => v.to_string(),
                Cell::Str(s) => csv_field(s),
                Cell::Bool(b) => b.to_string(),
            })
            .collect();
        out.push_str(&line.join(","));
        out.push('\n');
    }
    out
}

fn parquet_bytes(t: &Table) -> parquet::errors::Result<Vec<u8>> {
    let fields = t
        .columns
        .iter()
        .map(|(name, kind)| {
            let (phys, logical) = match kind {
                Kind::Double => (Physical::DOUBLE, None),
                Kind::Int64 => (Physical::INT64, None),
                Kind::Utf8 => (Physical::BYTE_ARRAY, Some(LogicalType::String)),
                Kind::Bool => (Physical::BOOLEAN, None),
            };
            Type::primitive_type_builder(name, phys)
                .with_repetition(Repetition::OPTIONAL)
                .with_logical_type(logical)
                .build()
                .map(Arc::new)
        })
        .collect::<parquet::errors::Result<Vec<_>>>()?;
    let schema = Arc::new(Type::group_type_builder("manifest").with_fields(fields).build()?);
    let kv = t.metadata.iter().map(|(k, v)| KeyValue::new(k.clone(), v.clone())).collect();
    let props = Arc::new(
        WriterProperties::builder()
            .set_key_value_metadata(Some(kv))
            .set_created_by(format!("spindle-dynamics {}", env!("CARGO_PKG_VERSION")))
            .build(),
    );
    let mut buf = Vec::new();
    let mut w = SerializedFileWriter::new(&mut buf, schema, props)?;
    let mut rg = w.next_row_group()?;
    let mut j = 0;
    while let Some(mut col) = rg.next_column()? {
        let cells = t.rows.iter().map(|r| &r[j]);
        let defs: Vec<i16> = cells.clone().map(|c| i16::from(*c != Cell::Null)).collect();
        match t.columns[j].1 {
            Kind::Double => {
                let v: Vec<f64> = cells.filter_map(|c| if let Cell::F64(x) = c { Some(*x) } else { None }).collect();
                col.typed::<DoubleType>().write_batch(&v, Some(&defs), None)?;
            }
            Kind::Int64 => {
                let v: Vec<i64> = cells.filter_map(|c| if let Cell::I64(x) = c { Some(*x) } else { None }).collect();
                col.typed::<Int64Type>().write_batch(&v, Some(&defs), None)?;
            }
            Kind::Utf8 => {
                let v: Vec<ByteArray> = cells
                    .filter_map(|c| if let Cell::Str(s) = c { Some(ByteArray::from(s.as_str())) } else { None })
                    .collect();
                col.typed::<ByteArrayType>().write_batch(&v, Some(&defs), None)?;
            }
            Kind::Bool => {
                let v: Vec<bool> = cells.filter_map(|c| if let Cell::Bool(b) = c { Some(*b) } else { None }).collect();
                col.typed::<BoolType>().write_batch(&v, Some(&defs), None)?;
            }
        }
        col.close()?;
        j += 1;
    }
    rg.close()?;
    w.close()?;
    Ok(buf)
}

/// Reads a manifest written by [`write_table`] (any Parquet file of flat columns of
/// these four types).
pub fn read_parquet(path: &Path) -> Result<Table> {
    let bad =
        |e: parquet::errors::ParquetError| Error::Input(format!("{}: not a readable manifest: {e}", path.display()));
    let file = File::open(path).map_err(|e| Error::io("reading", path, e))?;
    let reader = SerializedFileReader::new(file).map_err(bad)?;
    let meta = reader.metadata().file_metadata();
    let metadata = meta
        .key_value_metadata()
        .map(|kv| kv.iter().map(|k| (k.key.clone(), k.value.clone().unwrap_or_default())).collect())
        .unwrap_or_default();
    let columns: Vec<(String, Kind)> = meta
        .schema_descr()
        .columns()
        .iter()
        .map(|c| {
            let kind = match c.physical_type() {
                Physical::DOUBLE => Kind::Double,
                Physical::INT64 => Kind::Int64,
                Physical::BOOLEAN => Kind::Bool,
                _ => Kind::Utf8,
            };
            (c.name().to_string(), kind)
        })
        .collect();
    let mut rows = Vec::new();
    for row in reader.get_row_iter(None).map_err(bad)? {
        let row = row.map_err(bad)?;
        rows.push(
            row.get_column_iter()
                .map(|(_, f)| match f {
                    Field::Null => Cell::Null,
                    Field::Double(v) => Cell::F64(*v),
                    Field::Long(v) => Cell::I64(*v),
                    Field::Bool(b) => Cell::Bool(*b),
                    Field::Str(s) => Cell::Str(s.clone()),
                    other => Cell::Str(other.to_string()),
                })
                .collect(),
        );
    }
    Ok(Table { columns, rows, metadata })
}

/// `target` relative to `base` (both absolute or both relative to the same directory).
fn relative(target: &Path, base: &Path) -> PathBuf {
    let t: Vec<Component> = target.components().collect();
    let b: Vec<Component> = base.components().collect();
    let common = t.iter().zip(&b).take_while(|(x, y)| x == y).count();
    let mut out = PathBuf::new();
    for _ in common..b.len() {
        out.push("..");
    }
    for c in &t[common..] {
        out.push(c.as_os_str());
    }
    out
}

fn absolute(p: &Path) -> Result<PathBuf> {
    std::fs::canonicalize(p).map_err(|e| Error::io("resolving", p, e))
}

/// Merges the shard manifests (`manifest-I-of-N.parquet`) found in `dirs` into
/// `out/manifest.{parquet,csv}`: checks that they belong to one sweep, that every shard
/// `0..N` is there once and every case once; the rows are put in case order and their
/// file paths made relative to `out`.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(out).map_err(|e| Error::io("creating", out, e))?;
    let out_abs = absolute(out)?;
    let mut parts: Vec<(PathBuf, Table)> = Vec::new();
    for d in dirs {
        let entries = std::fs::read_dir(d).map_err(|e| Error::io("reading", d, e))?;
        let mut found = false;
        for e in entries {
            let p = e.map_err(|e| Error::io("reading", d, e))?.path();
            let name = p.file_name().and_then(|n| n.to_str()).unwrap_or_default();
            if name.starts_with("manifest-") && name.ends_with(".parquet") {
                parts.push((absolute(d)?, read_parquet(&p)?));
                found = true;
            }
        }
        if !found {
            return Err(Error::Input(format!("{}: no shard manifest (manifest-I-of-N.parquet) in it", d.display())));
        }
    }
    let first = parts[0].1.clone();
    let hash = first.meta("spindle.sweep_hash").unwrap_or_default().to_string();
    let total: usize = first.meta("spindle.cases").and_then(|v| v.parse().ok()).unwrap_or(0);
    let mut shards = std::collections::BTreeMap::new();
    for (dir, t) in &parts {
        if t.meta("spindle.sweep_hash") != Some(hash.as_str()) || t.columns != first.columns {
            return Err(Error::Input(format!(
                "{}: a manifest of another sweep (hash or columns differ)",
                dir.display()
            )));
        }
        let shard: Shard = t.meta("spindle.shard").unwrap_or_default().parse().map_err(Error::Input)?;
        if shards.insert(shard.index, shard.count).is_some() {
            return Err(Error::Input(format!("shard {}/{} is given twice", shard.index, shard.count)));
        }
    }
    let count = *shards.values().next().unwrap_or(&1);
    let missing: Vec<usize> = (0..count).filter(|i| !shards.contains_key(i)).collect();
    if !missing.is_empty() || shards.values().any(|&n| n != count) {
        return Err(Error::Input(format!(
            "shards missing or of another split: have {shards:?}, need 0..{count} of {count}"
        )));
    }
    let path_cols: Vec<usize> =
        ["signals_csv", "signals_npy", "summary_json", "case_toml"].iter().filter_map(|n| first.column(n)).collect();
    let mut rows = Vec::new();
    for (dir, t) in parts {
        for mut r in t.rows {
            for &c in &path_cols {
                if let Cell::Str(s) = &r[c] {
                    r[c] = Cell::Str(relative(&dir.join(s), &out_abs).to_string_lossy().replace('\\', "/"));
                }
            }
            rows.push(r);
        }
    }
    let index = |r: &Vec<Cell>| if let Cell::I64(i) = r[0] { i } else { -1 };
    rows.sort_by_key(index);
    if rows.len() != total || rows.iter().enumerate().any(|(i, r)| index(r) != i as i64) {
        return Err(Error::Input(format!(
            "the shards hold {} rows, not the sweep's {total} cases once each",
            rows.len()
        )));
    }
    let mut metadata = first.metadata.clone();
    for (k, v) in &mut metadata {
        if k == "spindle.shard" {
            *v = "0/1".into();
        }
    }
    write_table(&Table { columns: first.columns, rows, metadata }, out, "manifest")
}
