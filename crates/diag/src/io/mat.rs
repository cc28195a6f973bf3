//! MATLAB level-5 MAT-file reader (the format of `save -v6` and `-v7`).
//!
//! Layout (MathWorks, "MAT-File Format", level 5): a 128-byte header (116 bytes of text
//! beginning `MATLAB 5.0 MAT-file`, 8 bytes of subsystem offset, a 2-byte version 0x0100
//! and the endian indicator `IM` for little-endian files, `MI` for big-endian ones), then
//! data elements. Each element has an 8-byte tag (type, byte count) or, when its payload
//! fits in 4 bytes, a 4-byte "small element" tag; payloads are padded to 8 bytes.
//! `miCOMPRESSED` (15) elements hold one zlib-compressed element; `miMATRIX` (14) elements
//! hold the array flags (class, complex flag), the dimensions, the name, and then the
//! data: real and imaginary parts for numeric classes (stored in any numeric type and
//! converted to f64 here), characters, the field names and one `miMATRIX` per field and
//! element for structs, one `miMATRIX` per element for cells.
//!
//! Supported: numeric classes double, single, int8..uint64 (real; complex keeps the real
//! part and says so), char, struct arrays, cell arrays. Sparse and object arrays are
//! listed but not readable. MAT v7.3 files are HDF5 and are rejected with that reason.
//!
//! Sizes are checked before allocation (see [`Limits`]): every element's
//! byte count against the bytes left in its container; `dims` (non-negative, product
//! overflow-checked) against the data actually present (numeric arrays) or against one
//! 8-byte tag per struct field / cell element; the samples, arrays and decompressed bytes
//! of the whole file against the limits. A `miCOMPRESSED` element is inflated no further
//! than the size its inner tag declares, and never beyond the remaining decompression
//! budget; a stream that holds more than that element is refused.

use super::Limits;
use crate::error::{DiagError, Result, clip};
use std::cell::Cell;
use std::path::{Path, PathBuf};

/// A value stored in a MAT file.
#[derive(Debug, Clone, PartialEq)]
pub enum MatValue {
    /// Numeric array (column-major), converted to f64.
    Numeric {
        /// Dimensions.
        dims: Vec<usize>,
        /// Real part, column-major.
        real: Vec<f64>,
        /// Whether the array had an imaginary part (dropped).
        complex: bool,
    },
    /// Character array.
    Char(String),
    /// Struct array: `values[element][field]`.
    Struct {
        /// Dimensions.
        dims: Vec<usize>,
        /// Field names.
        fields: Vec<String>,
        /// One entry per element, each holding one value per field.
        values: Vec<Vec<MatValue>>,
    },
    /// Cell array (column-major).
    Cell {
        /// Dimensions.
        dims: Vec<usize>,
        /// Elements.
        items: Vec<MatValue>,
    },
    /// A class this reader does not decode (sparse, object, function handle...).
    Unsupported {
        /// MATLAB class code.
        class: u8,
    },
}

fn dims_text(dims: &[usize]) -> String {
    clip(dims.iter().map(|v| v.to_string()).collect::<Vec<_>>().join("x"))
}

impl MatValue {
    fn describe(&self) -> String {
        match self {
            MatValue::Numeric { dims, .. } => format!("numeric {}", dims_text(dims)),
            MatValue::Char(s) => format!("char {}", s.chars().count()),
            MatValue::Struct { dims, .. } => format!("struct {}", dims_text(dims)),
            MatValue::Cell { dims, .. } => format!("cell {}", dims_text(dims)),
            MatValue::Unsupported { class } => format!("unsupported class {class}"),
        }
    }

    /// The single real number of a 1x1 numeric array.
    pub fn scalar(&self) -> Option<f64> {
        match self {
            MatValue::Numeric { real, .. } if real.len() == 1 => Some(real[0]),
            _ => None,
        }
    }
}

/// The variables of a MAT file, in file order.
#[derive(Debug, Clone, PartialEq)]
pub struct MatFile {
    /// The file (for error messages).
    pub path: PathBuf,
    /// `(name, value)` pairs.
    pub variables: Vec<(String, MatValue)>,
}

impl MatFile {
    /// Reads and parses a file (default [`Limits`]).
    pub fn open(path: &Path) -> Result<MatFile> {
        let limits = Limits::default();
        let bytes = super::read_file(path, limits.max_file_bytes)?;
        MatFile::parse_with(&bytes, path, &limits)
    }

    /// Parses the bytes of a MAT file; `path` names it in errors (default [`Limits`]).
    pub fn parse(bytes: &[u8], path: &Path) -> Result<MatFile> {
        MatFile::parse_with(bytes, path, &Limits::default())
    }

    /// Parses the bytes of a MAT file within `limits`; `path` names it in errors.
    pub fn parse_with(bytes: &[u8], path: &Path, limits: &Limits) -> Result<MatFile> {
        let ferr = |problem: String| DiagError::format(path, problem);
        if bytes.is_empty() {
            return Err(ferr("empty file".into()));
        }
        if bytes.len() < 128 {
            return Err(ferr(format!("truncated MAT header: {} bytes, 128 needed", bytes.len())));
        }
        let text = String::from_utf8_lossy(&bytes[..116]);
        if text.starts_with("MATLAB 7.3") {
            return Err(ferr("MAT v7.3 (HDF5) is not supported; save with -v7 or -v6".into()));
        }
        if !text.starts_with("MATLAB 5.0 MAT-file") {
            return Err(ferr("not a MATLAB 5 MAT-file (header text does not begin with `MATLAB 5.0 MAT-file`)".into()));
        }
        let be = match &bytes[126..128] {
            b"IM" => false,
            b"MI" => true,
            other => {
                return Err(ferr(format!(
                    "bad endian indicator {} (expected `IM` or `MI`)",
                    clip(format!("{:?}", String::from_utf8_lossy(other)))
                )));
            }
        };
        let p = Parser { path, be, limits, samples: Cell::new(0), values: Cell::new(0), inflated: Cell::new(0) };
        let version = p.u16(&bytes[124..126]);
        if version != 0x0100 {
            return Err(ferr(format!("unsupported MAT version 0x{version:04x} (expected 0x0100)")));
        }
        let mut variables = Vec::new();
        let mut pos = 128;
        while pos < bytes.len() {
            let el = p.element(bytes, pos)?;
            pos = el.next;
            match el.ty {
                MI_COMPRESSED => {
                    let raw = p.inflate(el.data, el.start)?;
                    let inner = p.element(&raw, 0)?;
                    if inner.ty != MI_MATRIX {
                        return Err(ferr(format!(
                            "compressed element at byte {} holds type {}, not miMATRIX",
                            el.start, inner.ty
                        )));
                    }
                    variables.push(p.matrix(inner.data, 0)?);
                }
                MI_MATRIX => variables.push(p.matrix(el.data, 0)?),
                t => return Err(ferr(format!("unexpected top-level element type {t} at byte {}", el.start))),
            }
        }
        if variables.is_empty() {
            return Err(ferr("the MAT file holds no variable".into()));
        }
        Ok(MatFile { path: path.to_path_buf(), variables })
    }

    /// Index path of `path` (`var.field.field` through 1x1 structs).
    fn locate(&self, path: &str) -> Result<(usize, Vec<usize>)> {
        let mut parts = path.split('.');
        let first = parts.next().unwrap_or("");
        let not_found = || DiagError::not_found(&self.path, path, self.listing());
        let top = self.variables.iter().position(|(n, _)| n == first).ok_or_else(not_found)?;
        let mut v = &self.variables[top].1;
        let mut idx = Vec::new();
        for part in parts {
            match v {
                MatValue::Struct { fields, values, .. } if values.len() == 1 => {
                    let i = fields.iter().position(|f| f == part).ok_or_else(not_found)?;
                    v = values[0].get(i).ok_or_else(not_found)?;
                    idx.push(i);
                }
                _ => return Err(not_found()),
            }
        }
        Ok((top, idx))
    }

    /// The value at `path`: a variable name, or `var.field.field` through 1x1 structs.
    pub fn get(&self, path: &str) -> Result<&MatValue> {
        let (top, idx) = self.locate(path)?;
        let mut v = &self.variables[top].1;
        for i in idx {
            if let MatValue::Struct { values, .. } = v {
                v = &values[0][i];
            }
        }
        Ok(v)
    }

    /// The value at `path`, mutable (see [`MatFile::get`]).
    pub fn get_mut(&mut self, path: &str) -> Result<&mut MatValue> {
        let (top, idx) = self.locate(path)?;
        let mut v = &mut self.variables[top].1;
        for i in idx {
            if let MatValue::Struct { values, .. } = v {
                v = &mut values[0][i];
            }
        }
        Ok(v)
    }

    /// Every reachable value path with a short description (`bearing.gs (numeric 146484x1)`).
    pub fn listing(&self) -> Vec<String> {
        let mut out = Vec::new();
        fn walk(prefix: &str, v: &MatValue, out: &mut Vec<String>) {
            out.push(format!("{prefix} ({})", v.describe()));
            if let MatValue::Struct { fields, values, .. } = v
                && values.len() == 1
            {
                for (f, x) in fields.iter().zip(&values[0]) {
                    walk(&format!("{prefix}.{f}"), x, out);
                }
            }
        }
        for (n, v) in &self.variables {
            walk(n, v, &mut out);
        }
        out
    }

    /// Paths of all numeric arrays with more than one element, with their lengths.
    pub fn numeric_vectors(&self) -> Vec<(String, usize)> {
        let mut out = Vec::new();
        fn walk(prefix: &str, v: &MatValue, out: &mut Vec<(String, usize)>) {
            match v {
                MatValue::Numeric { real, .. } if real.len() > 1 => out.push((prefix.to_string(), real.len())),
                MatValue::Struct { fields, values, .. } if values.len() == 1 => {
                    for (f, x) in fields.iter().zip(&values[0]) {
                        walk(&format!("{prefix}.{f}"), x, out);
                    }
                }
                _ => {}
            }
        }
        for (n, v) in &self.variables {
            walk(n, v, &mut out);
        }
        out
    }
}

const MI_INT8: u32 = 1;
const MI_INT32: u32 = 5;
const MI_UINT32: u32 = 6;
const MI_MATRIX: u32 = 14;
const MI_COMPRESSED: u32 = 15;
/// Deepest nesting of struct and cell arrays.
const MAX_DEPTH: usize = 32;

struct Element<'a> {
    ty: u32,
    data: &'a [u8],
    start: usize,
    next: usize,
}

struct Parser<'p> {
    path: &'p Path,
    be: bool,
    limits: &'p Limits,
    /// Samples (numeric values and characters) decoded so far.
    samples: Cell<usize>,
    /// Arrays decoded so far.
    values: Cell<usize>,
    /// Bytes decompressed so far.
    inflated: Cell<usize>,
}

/// Bytes per value of a numeric MAT data type.
fn type_width(ty: u32) -> Option<usize> {
    Some(match ty {
        1 | 2 | 16 => 1,
        3 | 4 | 17 => 2,
        5 | 6 | 7 | 18 => 4,
        9 | 12 | 13 => 8,
        _ => return None,
    })
}

impl Parser<'_> {
    fn err(&self, problem: String) -> DiagError {
        DiagError::format(self.path, problem)
    }
    fn u16(&self, b: &[u8]) -> u16 {
        let a = [b[0], b[1]];
        if self.be { u16::from_be_bytes(a) } else { u16::from_le_bytes(a) }
    }
    fn u32(&self, b: &[u8]) -> u32 {
        let a = [b[0], b[1], b[2], b[3]];
        if self.be { u32::from_be_bytes(a) } else { u32::from_le_bytes(a) }
    }

    /// Charges `n` samples to the file's budget.
    fn charge_samples(&self, n: usize, what: &str) -> Result<()> {
        let total = self.samples.get().saturating_add(n);
        if total > self.limits.max_samples {
            return Err(self.err(format!(
                "{what}: {n} values bring the file to {total}, over the limit of {} samples",
                self.limits.max_samples
            )));
        }
        self.samples.set(total);
        Ok(())
    }

    /// Charges `n` arrays to the file's budget.
    fn charge_values(&self, n: usize, what: &str) -> Result<()> {
        let total = self.values.get().saturating_add(n);
        if total > self.limits.max_mat_values {
            return Err(self.err(format!(
                "{what}: {n} arrays bring the file to {total}, over the limit of {} arrays",
                self.limits.max_mat_values
            )));
        }
        self.values.set(total);
        Ok(())
    }

    /// Inflates the zlib stream of a `miCOMPRESSED` element at byte `at`, no further than
    /// its inner element's declared size and the remaining decompression budget.
    fn inflate(&self, z: &[u8], at: usize) -> Result<Vec<u8>> {
        use miniz_oxide::inflate::{TINFLStatus, decompress_to_vec_zlib_with_limit};
        let corrupt = |s: TINFLStatus| self.err(format!("corrupt compressed element at byte {at}: {s:?}"));
        let head = match decompress_to_vec_zlib_with_limit(z, 8) {
            Ok(v) => v,
            Err(e) if e.status == TINFLStatus::HasMoreOutput => e.output,
            Err(e) => return Err(corrupt(e.status)),
        };
        if head.len() < 8 {
            return Err(self.err(format!(
                "corrupt compressed element at byte {at}: {} decompressed bytes, an 8-byte tag needed",
                head.len()
            )));
        }
        let w0 = self.u32(&head);
        let declared = if w0 >> 16 != 0 { 8 } else { 8 + self.u32(&head[4..]) as usize };
        let budget = self.limits.max_decompressed_bytes.saturating_sub(self.inflated.get());
        if declared >= budget {
            return Err(self.err(format!(
                "compressed element at byte {at}: inner data size {declared} bytes exceeds the remaining \
                 decompression limit of {budget} bytes (limit {} per file)",
                self.limits.max_decompressed_bytes
            )));
        }
        // one byte of room beyond the element, so that a stream ending with it is
        // decoded to its end (and its Adler-32 checked), and one running on is caught
        let raw = match decompress_to_vec_zlib_with_limit(z, declared + 1) {
            Ok(v) => v,
            Err(e) if e.status == TINFLStatus::HasMoreOutput => {
                return Err(self.err(format!(
                    "compressed element at byte {at}: the stream holds more than its inner data size \
                     {declared} bytes (corrupt or padded with a decompression bomb)"
                )));
            }
            Err(e) => return Err(corrupt(e.status)),
        };
        self.inflated.set(self.inflated.get() + raw.len());
        Ok(raw)
    }

    fn element<'a>(&self, buf: &'a [u8], pos: usize) -> Result<Element<'a>> {
        if pos.checked_add(8).is_none_or(|e| e > buf.len()) {
            return Err(self.err(format!(
                "truncated: data element tag at byte {pos} is cut off ({} bytes left)",
                buf.len().saturating_sub(pos)
            )));
        }
        let w0 = self.u32(&buf[pos..]);
        if w0 >> 16 != 0 {
            // small data element: type in the low half, size in the high half
            let ty = w0 & 0xffff;
            let n = (w0 >> 16) as usize;
            if n > 4 {
                return Err(self.err(format!("small data element at byte {pos}: data size {n} bytes (max 4)")));
            }
            return Ok(Element { ty, data: &buf[pos + 4..pos + 4 + n], start: pos, next: pos + 8 });
        }
        let n = self.u32(&buf[pos + 4..]) as usize;
        let start = pos + 8;
        let left = buf.len() - start;
        if n > left {
            return Err(self.err(format!(
                "truncated: element at byte {pos} (type {w0}) declares data size {n} bytes, {left} left"
            )));
        }
        let end = start + n;
        let next = if w0 == MI_COMPRESSED { end } else { start.saturating_add(n.div_ceil(8) * 8).min(buf.len()) };
        Ok(Element { ty: w0, data: &buf[start..end], start: pos, next })
    }

    /// The values of a numeric data element, converted to f64; `expect` is the count
    /// the array's `dims` require (checked before anything is allocated).
    #[allow(clippy::modulo_one)] // the macro is instantiated for 1-byte types too
    fn numbers(&self, el: &Element, expect: Option<usize>, what: &str) -> Result<Vec<f64>> {
        let d = el.data;
        let be = self.be;
        let w = type_width(el.ty)
            .ok_or_else(|| self.err(format!("{what}: element at byte {}: type {} is not numeric", el.start, el.ty)))?;
        if !d.len().is_multiple_of(w) {
            return Err(self.err(format!(
                "{what}: element at byte {}: data size {} bytes is not a multiple of {w}",
                el.start,
                d.len()
            )));
        }
        let count = d.len() / w;
        if let Some(n) = expect
            && n != count
        {
            return Err(self.err(format!("{what}: {count} values in the data for {n} elements of dims")));
        }
        self.charge_samples(count, what)?;
        macro_rules! conv {
            ($t:ty, $n:expr) => {{
                d.chunks_exact($n)
                    .map(|c| {
                        let a: [u8; $n] = c.try_into().unwrap_or([0; $n]);
                        (if be { <$t>::from_be_bytes(a) } else { <$t>::from_le_bytes(a) }) as f64
                    })
                    .collect()
            }};
        }
        Ok(match el.ty {
            1 => conv!(i8, 1),
            2 | 16 => conv!(u8, 1),
            3 => conv!(i16, 2),
            4 | 17 => conv!(u16, 2),
            5 => conv!(i32, 4),
            6 | 18 => conv!(u32, 4),
            7 => conv!(f32, 4),
            9 => conv!(f64, 8),
            12 => conv!(i64, 8),
            _ => conv!(u64, 8),
        })
    }

    /// Parses the payload of an miMATRIX element into `(name, value)`.
    fn matrix(&self, d: &[u8], depth: usize) -> Result<(String, MatValue)> {
        if depth > MAX_DEPTH {
            return Err(self.err(format!("arrays nested more than {MAX_DEPTH} deep")));
        }
        self.charge_values(1, "array")?;
        if d.is_empty() {
            return Ok((String::new(), MatValue::Numeric { dims: vec![0, 0], real: vec![], complex: false }));
        }
        let flags = self.element(d, 0)?;
        if flags.ty != MI_UINT32 || flags.data.len() < 8 {
            return Err(self.err(format!(
                "array flags: expected miUINT32 x2, got type {} ({} bytes)",
                flags.ty,
                flags.data.len()
            )));
        }
        let f0 = self.u32(flags.data);
        let class = (f0 & 0xff) as u8;
        let complex = f0 & 0x0800 != 0;
        let dims_el = self.element(d, flags.next)?;
        if dims_el.ty != MI_INT32 || dims_el.data.len() % 4 != 0 {
            return Err(self.err(format!(
                "dims: expected miINT32 values, got type {} ({} bytes)",
                dims_el.ty,
                dims_el.data.len()
            )));
        }
        let raw_dims: Vec<i32> = dims_el
            .data
            .chunks_exact(4)
            .map(|c| {
                let a = [c[0], c[1], c[2], c[3]];
                if self.be { i32::from_be_bytes(a) } else { i32::from_le_bytes(a) }
            })
            .collect();
        let name_el = self.element(d, dims_el.next)?;
        if name_el.ty != MI_INT8 {
            return Err(self.err(format!("array name: expected miINT8, got type {}", name_el.ty)));
        }
        let name = String::from_utf8_lossy(name_el.data).into_owned();
        let shown = clip(&name);
        let dims_s = || clip(raw_dims.iter().map(|v| v.to_string()).collect::<Vec<_>>().join("x"));
        if raw_dims.iter().any(|&v| v < 0) {
            return Err(self.err(format!("array `{shown}`: dims {} has a negative dimension", dims_s())));
        }
        let dims: Vec<usize> = raw_dims.iter().map(|&v| v as usize).collect();
        let nelem = dims
            .iter()
            .try_fold(1usize, |a, &v| a.checked_mul(v))
            .ok_or_else(|| self.err(format!("array `{shown}`: dims {}: element count overflows", dims_s())))?;
        let mut pos = name_el.next;
        let value = match class {
            6..=15 => {
                let re = self.element(d, pos)?;
                let what = format!("array `{shown}` (dims {})", dims_s());
                let real = self.numbers(&re, Some(nelem), &what)?;
                MatValue::Numeric { dims, real, complex }
            }
            4 => {
                let el = self.element(d, pos)?;
                let codes = self.numbers(&el, None, &format!("char array `{shown}`"))?;
                MatValue::Char(codes.iter().map(|&c| char::from_u32(c as u32).unwrap_or('\u{fffd}')).collect())
            }
            2 => {
                let len_el = self.element(d, pos)?;
                let what = format!("struct `{shown}` field-name length");
                let flen = self.numbers(&len_el, None, &what)?.first().copied().ok_or_else(|| self.err(what))?;
                let names_el = self.element(d, len_el.next)?;
                let nb = names_el.data.len();
                if !(flen >= 1.0 && (nb == 0 || flen <= nb as f64)) || nb % flen as usize != 0 {
                    return Err(self.err(format!(
                        "struct `{shown}`: field names of {} bytes with field-name length {}",
                        names_el.data.len(),
                        crate::error::show_f64(flen)
                    )));
                }
                let flen = flen as usize;
                let fields: Vec<String> = names_el
                    .data
                    .chunks(flen)
                    .map(|c| String::from_utf8_lossy(c).trim_end_matches('\0').to_string())
                    .collect();
                pos = names_el.next;
                self.check_children(d, pos, nelem, fields.len(), &format!("struct `{shown}`"), &dims_s())?;
                let mut values = Vec::with_capacity(if fields.is_empty() { 0 } else { nelem });
                for _ in 0..nelem {
                    let mut row = Vec::with_capacity(fields.len());
                    for _ in &fields {
                        let el = self.element(d, pos)?;
                        if el.ty != MI_MATRIX {
                            return Err(self.err(format!("struct `{shown}`: field element of type {}", el.ty)));
                        }
                        row.push(self.matrix(el.data, depth + 1)?.1);
                        pos = el.next;
                    }
                    values.push(row);
                }
                MatValue::Struct { dims, fields, values }
            }
            1 => {
                self.check_children(d, pos, nelem, 1, &format!("cell `{shown}`"), &dims_s())?;
                let mut items = Vec::with_capacity(nelem);
                for _ in 0..nelem {
                    let el = self.element(d, pos)?;
                    if el.ty != MI_MATRIX {
                        return Err(self.err(format!("cell `{shown}`: element of type {}", el.ty)));
                    }
                    items.push(self.matrix(el.data, depth + 1)?.1);
                    pos = el.next;
                }
                MatValue::Cell { dims, items }
            }
            c => MatValue::Unsupported { class: c },
        };
        Ok((name, value))
    }

    /// Checks that `nelem x per` child arrays (each at least an 8-byte tag) fit in the
    /// bytes left after `pos` and in the array budget, before anything is allocated.
    fn check_children(&self, d: &[u8], pos: usize, nelem: usize, per: usize, what: &str, dims: &str) -> Result<()> {
        let left = d.len().saturating_sub(pos);
        let n = nelem.checked_mul(per);
        let need = n.and_then(|n| n.checked_mul(8));
        match need {
            Some(need) if need <= left => {}
            _ => {
                return Err(self.err(format!(
                    "{what}: dims {dims} with {per} field(s) needs {} child arrays of at least 8 bytes each, \
                     {left} bytes present",
                    n.map_or_else(|| "an overflowing number of".to_string(), |n| n.to_string())
                )));
            }
        }
        if per == 0 {
            // struct elements without fields: no bytes, but one row each
            return self.charge_values(nelem, &format!("{what} (dims {dims})"));
        }
        if let Some(n) = n
            && self.values.get().saturating_add(n) > self.limits.max_mat_values
        {
            return Err(self.err(format!(
                "{what}: dims {dims}: {n} child arrays exceed the limit of {} arrays per file",
                self.limits.max_mat_values
            )));
        }
        Ok(())
    }
}
