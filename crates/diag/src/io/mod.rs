//! Signal readers: raw `.f64`, `.csv`, `.npy`, `.wav` and MATLAB v5 `.mat`, plus JSON
//! sidecars with the sampling rate, shaft speed and bearing geometry.
//!
//! Every reader rejects empty, truncated, mislabelled and non-finite data with an error
//! that names the file and the problem. [`read_signal`] chooses the reader by extension;
//! [`read_signal_bytes`] and [`parse_signal`] read the same formats from bytes in
//! memory (the path readers are thin wrappers around them).
//!
//! | extension | content | sampling rate from |
//! |---|---|---|
//! | `.f64` | little-endian IEEE f64, one channel | `--fs` or the sidecar |
//! | `.csv`, `.txt` | one column or a chosen column (index or header name); an optional header line; separators `,` `;` tab or spaces | `--fs` or the sidecar |
//! | `.npy` | NumPy format v1/v2/v3 (read with `npyz`), `<f8`, `<f4`, `<i8`, `<i4`, `<i2` (also big-endian `>`), converted to f64; 1-D or one column/row, or a column (0-based index) of a 2-D `(rows, columns)` array; C or Fortran order | `--fs` or the sidecar |
//! | `.wav` | PCM integer 8/16/24/32 bit (scaled to full scale +-1) or float 32/64 bit; channel 0 unless chosen | the header |
//! | `.mat` | MAT v5 (see [`mat`]) variable or `struct.field` path | a sibling scalar `sr`, `fs`, `Fs`, `sampling_rate` or the sidecar |
//!
//! The sidecar is `<stem>.json` or `<file>.json` next to the signal: an object with
//! `sampling_rate_hz` (or `fs`, `fs_hz`, `sample_rate`), `shaft_speed_hz` (or
//! `shaft_hz`, or `shaft_speed_rpm` / `rpm`), and `bearing` with `n_rolling_elements`
//! (or `n_balls`), `rolling_element_diameter_{in,mm,m}` (or `ball_diameter_*`),
//! `pitch_diameter_{in,mm,m}`, `contact_angle_deg` (or `contact_angle_rad`).
//!
//! # Limits
//!
//! Sizes declared inside a file (NPY header length and `shape`, MAT `dims` and element sizes, WAV chunk
//! sizes) are checked, with overflow-checked arithmetic, against the bytes actually
//! present and against [`Limits`] *before* anything is allocated; a refusal names the
//! file, the field and the value. The defaults ([`Limits::default`]):
//!
//! | limit | default | applies to |
//! |---|---|---|
//! | [`MAX_FILE_BYTES`] | 2 GiB | size of any signal file read from disk |
//! | [`MAX_SAMPLES`] | 2^28 = 268 435 456 samples (2 GiB as f64; 45 min at 100 kHz) | samples of one signal; for MAT, all numeric and char elements of the file together |
//! | [`MAX_DECOMPRESSED_BYTES`] | 2 GiB | decompressed output of all `miCOMPRESSED` elements of a MAT file together (a zlib bomb stops there) |
//! | [`MAX_MAT_VALUES`] | 2^22 = 4 194 304 | arrays (struct and cell elements included) of one MAT file |
//! | [`MAX_SIDECAR_BYTES`] | 1 MiB | a JSON sidecar |
//! | [`MAX_NPY_HEADER_BYTES`] | 65 535 bytes | the header of a `.npy` file (its nesting too: [`MAX_NPY_HEADER_DEPTH`]) |
//!
//! Each `miCOMPRESSED` element is also decompressed no further than the size that its
//! own inner element tag declares, so a stream that runs on past its element is cut.

pub mod mat;
mod npy;

pub use npy::{MAX_NPY_HEADER_BYTES, MAX_NPY_HEADER_DEPTH, parse_npy, parse_npy_column, read_npy, write_npy};

use crate::error::{DiagError, Result, clip, show_f64};
use bearing_kinematics::KinematicGeometry;
use serde::Serialize;
use serde_json::Value;
use std::io::Read;
use std::path::{Path, PathBuf};

/// Largest signal file read from disk (bytes).
pub const MAX_FILE_BYTES: u64 = 2 << 30;
/// Most samples in one signal (and in all numeric arrays of one MAT file).
pub const MAX_SAMPLES: usize = 1 << 28;
/// Most bytes decompressed from the `miCOMPRESSED` elements of one MAT file.
pub const MAX_DECOMPRESSED_BYTES: usize = 2 << 30;
/// Most arrays (including struct and cell elements) in one MAT file.
pub const MAX_MAT_VALUES: usize = 1 << 22;
/// Largest JSON sidecar (bytes).
pub const MAX_SIDECAR_BYTES: u64 = 1 << 20;

/// Resource limits of the readers (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// Largest file read from disk (bytes).
    pub max_file_bytes: u64,
    /// Most samples of one signal; for MAT files, of all numeric and char arrays.
    pub max_samples: usize,
    /// Most decompressed bytes of all `miCOMPRESSED` elements of a MAT file.
    pub max_decompressed_bytes: usize,
    /// Most arrays (struct and cell elements included) of a MAT file.
    pub max_mat_values: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_file_bytes: MAX_FILE_BYTES,
            max_samples: MAX_SAMPLES,
            max_decompressed_bytes: MAX_DECOMPRESSED_BYTES,
            max_mat_values: MAX_MAT_VALUES,
        }
    }
}

/// A signal and what is known about how it was recorded.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Signal {
    /// Samples (signal units, e.g. g or m/s^2).
    #[serde(skip)]
    pub samples: Vec<f64>,
    /// Sampling rate (Hz), if the file or its sidecar gives it.
    pub fs: Option<f64>,
    /// Shaft speed (Hz), if the file or its sidecar gives it.
    pub shaft_hz: Option<f64>,
    /// Bearing geometry (SI), if the sidecar gives it.
    pub geometry: Option<KinematicGeometry>,
    /// Free-text fault label of the sidecar (`fault_type`), if any.
    pub label: Option<String>,
    /// Where the samples came from (file, and variable or column).
    pub source: String,
}

/// Which part of a file to read.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReadOptions {
    /// MAT variable or `struct.field` path; for CSV a column (0-based index or header
    /// name); for NPY a column (0-based index) of a 2-D array; for WAV a channel index.
    pub var: Option<String>,
}

fn ferr(path: &Path, problem: impl std::fmt::Display) -> DiagError {
    DiagError::format(path, problem)
}

/// Reads a whole file, refusing files larger than `max` bytes before reading them.
fn read_file(path: &Path, max: u64) -> Result<Vec<u8>> {
    let io_err = |source| DiagError::Io { path: path.to_path_buf(), source };
    let f = std::fs::File::open(path).map_err(io_err)?;
    let too_big = |n: u64| ferr(path, format!("file size {n} bytes exceeds the limit of {max} bytes"));
    if let Ok(m) = f.metadata()
        && m.len() > max
    {
        return Err(too_big(m.len()));
    }
    let mut b = Vec::new();
    f.take(max.saturating_add(1)).read_to_end(&mut b).map_err(io_err)?;
    if b.len() as u64 > max {
        return Err(too_big(b.len() as u64));
    }
    Ok(b)
}

/// Rejects empty data and non-finite samples.
fn finish(path: &Path, x: Vec<f64>) -> Result<Vec<f64>> {
    if x.is_empty() {
        return Err(ferr(path, "no samples"));
    }
    if let Some(i) = x.iter().position(|v| !v.is_finite()) {
        return Err(ferr(path, format!("sample {i} is {} (non-finite)", x[i])));
    }
    Ok(x)
}

/// Refuses `n` samples above the limit (`field` names what declared them).
fn check_count(path: &Path, field: &str, n: usize, limits: &Limits) -> Result<()> {
    if n > limits.max_samples {
        return Err(ferr(path, format!("{field}: {n} samples exceed the limit of {} samples", limits.max_samples)));
    }
    Ok(())
}

/// Reads a raw little-endian f64 file.
pub fn read_f64(path: &Path) -> Result<Vec<f64>> {
    let limits = Limits::default();
    parse_f64(&read_file(path, limits.max_file_bytes)?, path, &limits)
}

/// Parses raw little-endian f64 bytes; `path` names them in errors.
pub fn parse_f64(b: &[u8], path: &Path, limits: &Limits) -> Result<Vec<f64>> {
    if b.is_empty() {
        return Err(ferr(path, "empty file"));
    }
    if !b.len().is_multiple_of(8) {
        return Err(ferr(
            path,
            format!("data size {} bytes is not a whole number of 8-byte f64 samples (truncated?)", b.len()),
        ));
    }
    check_count(path, "data size", b.len() / 8, limits)?;
    finish(path, b.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8]))).collect())
}

/// Reads one column of a delimited text file. `column`: 0-based index or header name;
/// `None` requires a single column.
pub fn read_csv(path: &Path, column: Option<&str>) -> Result<Vec<f64>> {
    let limits = Limits::default();
    parse_csv(&read_file(path, limits.max_file_bytes)?, column, path, &limits)
}

/// Parses delimited text (see [`read_csv`]); `path` names it in errors.
pub fn parse_csv(bytes: &[u8], column: Option<&str>, path: &Path, limits: &Limits) -> Result<Vec<f64>> {
    let text = std::str::from_utf8(bytes)
        .map_err(|e| ferr(path, format!("not UTF-8 text (invalid byte at offset {})", e.valid_up_to())))?;
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let split = |l: &str| -> Vec<String> {
        let l = l.trim();
        let parts: Vec<&str> = if l.contains(',') {
            l.split(',').collect()
        } else if l.contains(';') {
            l.split(';').collect()
        } else if l.contains('\t') {
            l.split('\t').collect()
        } else {
            l.split_whitespace().collect()
        };
        parts.iter().map(|s| s.trim().trim_matches('"').to_string()).collect()
    };
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let Some((_, first)) = lines.next() else { return Err(ferr(path, "empty file (no data lines)")) };
    let first_cells = split(first);
    let header = first_cells.iter().any(|c| c.parse::<f64>().is_err());
    let ncol = first_cells.len();
    let col = match column {
        None if ncol == 1 => 0,
        None => {
            return Err(ferr(
                path,
                format!("{ncol} columns ({}); choose one by index or name", clip(first_cells.join(", "))),
            ));
        }
        Some(c) => match c.parse::<usize>() {
            Ok(i) if i < ncol => i,
            Ok(i) => return Err(ferr(path, format!("column {i} does not exist ({ncol} columns)"))),
            Err(_) if header => first_cells
                .iter()
                .position(|h| h == c)
                .ok_or_else(|| DiagError::not_found(path, c, first_cells.clone()))?,
            Err(_) => {
                return Err(ferr(path, format!("column `{}` asked for, but the file has no header line", clip(c))));
            }
        },
    };
    let mut x = Vec::new();
    let mut parse_row = |lineno: usize, cells: &[String]| -> Result<()> {
        let cell = cells
            .get(col)
            .ok_or_else(|| ferr(path, format!("line {}: {} columns, column {col} missing", lineno + 1, cells.len())))?;
        let v: f64 =
            cell.parse().map_err(|_| ferr(path, format!("line {}: `{}` is not a number", lineno + 1, clip(cell))))?;
        if x.len() >= limits.max_samples {
            return Err(ferr(
                path,
                format!("line {}: more than the limit of {} samples", lineno + 1, limits.max_samples),
            ));
        }
        x.push(v);
        Ok(())
    };
    if !header {
        parse_row(0, &first_cells)?;
    }
    for (i, l) in lines {
        parse_row(i, &split(l))?;
    }
    finish(path, x)
}

/// Reads one channel of a WAV file; returns the samples and the sampling rate (Hz).
/// Integer samples are scaled to full scale +-1.
pub fn read_wav(path: &Path, channel: usize) -> Result<(Vec<f64>, f64)> {
    let limits = Limits::default();
    parse_wav(&read_file(path, limits.max_file_bytes)?, channel, path, &limits)
}

/// Parses the bytes of a WAV file (RIFF `fmt ` and `data` chunks; PCM, IEEE float and
/// WAVE_FORMAT_EXTENSIBLE with either subformat); `path` names it in errors.
pub fn parse_wav(b: &[u8], channel: usize, path: &Path, limits: &Limits) -> Result<(Vec<f64>, f64)> {
    let bad = |problem: String| ferr(path, format!("not a readable WAV file: {problem}"));
    if b.is_empty() {
        return Err(ferr(path, "empty file"));
    }
    if b.len() < 12 || &b[..4] != b"RIFF" || &b[8..12] != b"WAVE" {
        return Err(bad("no RIFF/WAVE header".into()));
    }
    let u16at = |p: usize| u16::from_le_bytes([b[p], b[p + 1]]);
    let u32at = |p: usize| u32::from_le_bytes([b[p], b[p + 1], b[p + 2], b[p + 3]]);
    // (format tag, channels, rate, bits per sample, block align)
    let mut fmt: Option<(u16, u16, u32, u16, u16)> = None;
    let mut pos = 12usize;
    let data = loop {
        if pos.checked_add(8).is_none_or(|e| e > b.len()) {
            return Err(bad(format!("no `data` chunk (truncated at byte {pos})")));
        }
        let id = &b[pos..pos + 4];
        let size = u32at(pos + 4) as usize;
        let start = pos + 8;
        let avail = b.len() - start;
        if id == b"data" {
            if fmt.is_none() {
                return Err(bad("`data` chunk before the `fmt ` chunk".into()));
            }
            if size > avail {
                return Err(ferr(
                    path,
                    format!("truncated WAV data: data size {size} bytes declared by the data chunk, {avail} present"),
                ));
            }
            break &b[start..start + size];
        }
        if size > avail {
            return Err(bad(format!(
                "chunk `{}` size {size} bytes, {avail} present",
                clip(String::from_utf8_lossy(id))
            )));
        }
        if id == b"fmt " {
            if size < 16 {
                return Err(bad(format!("fmt chunk size {size} bytes, at least 16 needed")));
            }
            let mut tag = u16at(start);
            if tag == 0xfffe {
                if size < 40 {
                    return Err(bad(format!("extensible fmt chunk size {size} bytes, 40 needed")));
                }
                tag = u16at(start + 24);
            }
            fmt = Some((tag, u16at(start + 2), u32at(start + 4), u16at(start + 14), u16at(start + 12)));
        }
        pos = start.saturating_add(size).saturating_add(size & 1);
    };
    let Some((tag, nch, rate, bits, align)) = fmt else { return Err(bad("no `fmt ` chunk".into())) };
    let nch = nch as usize;
    if nch == 0 {
        return Err(bad("channels 0".into()));
    }
    if channel >= nch {
        return Err(ferr(path, format!("channel {channel} does not exist ({nch} channels)")));
    }
    if rate == 0 {
        return Err(bad("sample rate 0 Hz".into()));
    }
    let width = align as usize / nch;
    if width == 0 || width * nch != align as usize {
        return Err(bad(format!("block align {align} bytes is not a whole sample size for {nch} channels")));
    }
    let float = match (tag, width) {
        (1, 1..=4) => false,
        (3, 4 | 8) => true,
        _ => {
            return Err(bad(format!(
                "format tag {tag} with {width}-byte samples ({bits} bits per sample) is not supported \
                 (PCM 8/16/24/32 bit, float 32/64 bit)"
            )));
        }
    };
    if bits as usize > 8 * width || bits == 0 {
        return Err(bad(format!("bits per sample {bits} do not fit {width}-byte samples")));
    }
    if data.len() % align as usize != 0 {
        return Err(ferr(
            path,
            format!("truncated or corrupt WAV data: data size {} bytes is not a multiple of {align}", data.len()),
        ));
    }
    let frames = data.len() / align as usize;
    check_count(path, "data size", frames, limits)?;
    let scale = 1.0 / (1u64 << (8 * width - 1)) as f64;
    let x: Vec<f64> = data
        .chunks_exact(align as usize)
        .map(|frame| {
            let c = &frame[channel * width..(channel + 1) * width];
            match (float, width) {
                (true, 4) => f32::from_le_bytes([c[0], c[1], c[2], c[3]]) as f64,
                (true, _) => f64::from_le_bytes(c.try_into().unwrap_or([0; 8])),
                (false, 1) => (c[0] as f64 - 128.0) * scale,
                (false, _) => {
                    // little-endian signed integer of `width` bytes, sign-extended
                    let mut a = [0u8; 4];
                    a[4 - width..].copy_from_slice(c);
                    (i32::from_le_bytes(a) >> (8 * (4 - width))) as f64 * scale
                }
            }
        })
        .collect();
    Ok((finish(path, x)?, rate as f64))
}

/// Metadata of a JSON sidecar.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Sidecar {
    /// Sampling rate (Hz).
    pub fs: Option<f64>,
    /// Shaft speed (Hz).
    pub shaft_hz: Option<f64>,
    /// Bearing geometry (SI).
    pub geometry: Option<KinematicGeometry>,
    /// `fault_type` label.
    pub label: Option<String>,
}

/// The sidecar of a signal file, if one exists (`<stem>.json`, then `<file>.json`).
pub fn find_sidecar(path: &Path) -> Option<PathBuf> {
    let a = path.with_extension("json");
    if a != path && a.is_file() {
        return Some(a);
    }
    let mut s = path.as_os_str().to_owned();
    s.push(".json");
    let b = PathBuf::from(s);
    b.is_file().then_some(b)
}

/// Parses a sidecar file (see the module doc for the keys).
pub fn read_sidecar(path: &Path) -> Result<Sidecar> {
    parse_sidecar(&read_file(path, MAX_SIDECAR_BYTES)?, path)
}

/// Parses the bytes of a JSON sidecar; `path` names it in errors.
pub fn parse_sidecar(bytes: &[u8], path: &Path) -> Result<Sidecar> {
    if bytes.len() as u64 > MAX_SIDECAR_BYTES {
        return Err(ferr(path, format!("sidecar size {} bytes exceeds the limit of {MAX_SIDECAR_BYTES}", bytes.len())));
    }
    let v: Value = serde_json::from_slice(bytes).map_err(|e| ferr(path, format!("not valid JSON: {}", clip(e))))?;
    if !v.is_object() {
        return Err(ferr(path, "not a JSON object"));
    }
    let num =
        |obj: &Value, keys: &[&str]| -> Option<f64> { keys.iter().find_map(|k| obj.get(*k).and_then(Value::as_f64)) };
    let fs = num(&v, &["sampling_rate_hz", "fs", "fs_hz", "sample_rate", "sampling_rate"]);
    let shaft_hz =
        num(&v, &["shaft_speed_hz", "shaft_hz"]).or_else(|| num(&v, &["shaft_speed_rpm", "rpm"]).map(|r| r / 60.0));
    let geometry = match v.get("bearing") {
        Some(b) => {
            let len = |stem: &[&str]| -> Option<f64> {
                stem.iter().find_map(|s| {
                    num(b, &[&format!("{s}_m")])
                        .or_else(|| num(b, &[&format!("{s}_mm")]).map(|v| v * 1e-3))
                        .or_else(|| num(b, &[&format!("{s}_in")]).map(|v| v * 0.0254))
                })
            };
            let n = num(b, &["n_rolling_elements", "n_balls"]);
            let d = len(&["rolling_element_diameter", "ball_diameter"]);
            let dm = len(&["pitch_diameter"]);
            let a = num(b, &["contact_angle_deg"]).map(f64::to_radians).or_else(|| num(b, &["contact_angle_rad"]));
            match (n, d, dm) {
                (Some(n), Some(d), Some(dm)) => {
                    if !(n.fract() == 0.0 && (1.0..=10_000.0).contains(&n)) {
                        return Err(ferr(
                            path,
                            format!("bearing.n_rolling_elements = {} must be a whole number in 1..=10000", show_f64(n)),
                        ));
                    }
                    let g = KinematicGeometry {
                        n_balls: n as usize,
                        ball_diameter: d,
                        pitch_diameter: dm,
                        contact_angle: a.unwrap_or(0.0),
                    };
                    g.validate().map_err(|e| ferr(path, format!("bearing: {}", clip(e))))?;
                    Some(g)
                }
                _ => None,
            }
        }
        None => None,
    };
    for (name, val) in [("sampling rate", fs), ("shaft speed", shaft_hz)] {
        if let Some(x) = val
            && !(x.is_finite() && x > 0.0)
        {
            return Err(ferr(path, format!("{name} {} is not finite and > 0", show_f64(x))));
        }
    }
    let label = v.get("fault_type").and_then(Value::as_str).map(str::to_string);
    Ok(Sidecar { fs, shaft_hz, geometry, label })
}

impl Signal {
    /// Completes the signal with a sidecar's metadata where the file itself has none,
    /// and checks the sampling rate.
    pub fn with_sidecar(mut self, sc: Option<&Sidecar>, path: &Path) -> Result<Signal> {
        if let Some(s) = sc {
            self.fs = self.fs.or(s.fs);
            self.shaft_hz = self.shaft_hz.or(s.shaft_hz);
            self.geometry = s.geometry;
            self.label = s.label.clone();
        }
        if let Some(fs) = self.fs
            && !(fs.is_finite() && fs > 0.0)
        {
            return Err(ferr(path, format!("sampling rate {} is not finite and > 0", show_f64(fs))));
        }
        if let Some(f) = self.shaft_hz
            && !(f.is_finite() && f >= 0.0)
        {
            return Err(ferr(path, format!("shaft speed {} Hz is not finite and >= 0", show_f64(f))));
        }
        Ok(self)
    }
}

/// Reads a signal of any supported format (by extension), with its sidecar's metadata
/// where the file itself has none.
pub fn read_signal(path: &Path, opts: &ReadOptions) -> Result<Signal> {
    let limits = Limits::default();
    let kind = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    if !KINDS.contains(&kind.as_str()) {
        return Err(unknown_kind(path, &kind));
    }
    let bytes = read_file(path, limits.max_file_bytes)?;
    let sig = parse_signal(&kind, &bytes, opts.var.as_deref(), path, &limits)?;
    drop(bytes);
    let sc = match find_sidecar(path) {
        Some(p) => Some(read_sidecar(&p)?),
        None => None,
    };
    sig.with_sidecar(sc.as_ref(), path)
}

/// Signal kinds (file extensions) known to [`parse_signal`].
pub const KINDS: [&str; 8] = ["f64", "bin", "csv", "txt", "tsv", "npy", "wav", "mat"];

fn unknown_kind(path: &Path, kind: &str) -> DiagError {
    ferr(path, format!("unknown signal format `.{}` (known: .f64, .csv, .txt, .npy, .wav, .mat)", clip(kind)))
}

/// Reads a signal from bytes in memory: `kind` is the format's file extension (`mat`,
/// `npy`, `csv`, `wav`, `f64`...), `var` as in [`ReadOptions::var`]. Errors name the
/// source `<bytes>.<kind>`; the default [`Limits`] apply; no sidecar is looked for.
pub fn read_signal_bytes(kind: &str, bytes: &[u8], var: Option<&str>) -> Result<Signal> {
    let kind = kind.trim_start_matches('.').to_ascii_lowercase();
    let origin = PathBuf::from(format!("<bytes>.{}", clip(&kind)));
    parse_signal(&kind, bytes, var, &origin, &Limits::default())?.with_sidecar(None, &origin)
}

/// Parses the bytes of a signal file of format `kind` (a file extension); `path` names
/// it in errors and in [`Signal::source`]. The sidecar is not consulted.
pub fn parse_signal(kind: &str, bytes: &[u8], var: Option<&str>, path: &Path, limits: &Limits) -> Result<Signal> {
    let mut sig = Signal {
        samples: vec![],
        fs: None,
        shaft_hz: None,
        geometry: None,
        label: None,
        source: path.display().to_string(),
    };
    match kind {
        "f64" | "bin" => sig.samples = parse_f64(bytes, path, limits)?,
        "csv" | "txt" | "tsv" => {
            sig.samples = parse_csv(bytes, var, path, limits)?;
            if let Some(c) = var {
                sig.source = format!("{} column {c}", path.display());
            }
        }
        "npy" => {
            sig.samples = parse_npy_column(bytes, var, path, limits)?;
            if let Some(c) = var {
                sig.source = format!("{} column {c}", path.display());
            }
        }
        "wav" => {
            let ch = match var {
                Some(c) => {
                    c.parse::<usize>().map_err(|_| DiagError::arg("channel", c, "a channel index for WAV files"))?
                }
                None => 0,
            };
            let (x, fs) = parse_wav(bytes, ch, path, limits)?;
            sig.samples = x;
            sig.fs = Some(fs);
        }
        "mat" => {
            let mut m = mat::MatFile::parse_with(bytes, path, limits)?;
            let name = match var {
                Some(v) => v.to_string(),
                None => {
                    let v = m.numeric_vectors();
                    let long: Vec<&(String, usize)> = v.iter().filter(|(_, n)| *n >= 16).collect();
                    if long.len() == 1 {
                        long[0].0.clone()
                    } else {
                        return Err(DiagError::not_found(
                            path,
                            "(none given: several or no signal-like arrays; choose one)",
                            m.listing(),
                        ));
                    }
                }
            };
            let shown = clip(&name);
            match m.get_mut(&name)? {
                MatValue::Numeric { real, dims, complex } => {
                    if *complex {
                        return Err(ferr(path, format!("`{shown}` is complex; a real signal is needed")));
                    }
                    if dims.iter().filter(|&&d| d > 1).count() > 1 {
                        return Err(ferr(
                            path,
                            format!(
                                "`{shown}` is a {} matrix; a vector is needed",
                                clip(dims.iter().map(|d| d.to_string()).collect::<Vec<_>>().join("x"))
                            ),
                        ));
                    }
                    sig.samples = finish(path, std::mem::take(real))?;
                }
                other => return Err(ferr(path, format!("`{shown}` is not numeric ({})", other.describe_pub()))),
            }
            // sibling scalars: sampling rate and shaft speed
            let parent = name.rsplit_once('.').map(|(p, _)| format!("{p}."));
            let sib = |keys: &[&str]| -> Option<f64> {
                keys.iter().find_map(|k| {
                    m.get(&format!("{}{k}", parent.as_deref().unwrap_or(""))).ok().and_then(MatValue::scalar)
                })
            };
            sig.fs = sib(&["sr", "fs", "Fs", "sampling_rate"]);
            sig.shaft_hz = sib(&["rate", "shaft_hz"]);
            if sig.shaft_hz.is_none() {
                // CWRU style: a top-level `X097RPM` next to `X097_DE_time`
                sig.shaft_hz = m
                    .variables
                    .iter()
                    .find(|(n, _)| n.ends_with("RPM"))
                    .and_then(|(_, v)| v.scalar())
                    .map(|r| r / 60.0);
            }
            sig.source = format!("{}:{name}", path.display());
        }
        e => return Err(unknown_kind(path, e)),
    }
    Ok(sig)
}

pub use mat::{MatFile, MatValue};

impl MatValue {
    fn describe_pub(&self) -> String {
        match self {
            MatValue::Char(_) => "char".into(),
            MatValue::Struct { .. } => "struct".into(),
            MatValue::Cell { .. } => "cell".into(),
            MatValue::Unsupported { class } => format!("class {class}"),
            MatValue::Numeric { .. } => "numeric".into(),
        }
    }
}
