//! NumPy `.npy` arrays, read and written through the `npyz` crate.
//!
//! Before `npyz` sees a file, its framing and the sizes it declares are checked here:
//! the header length against the bytes present and [`MAX_NPY_HEADER_BYTES`], the
//! nesting of the header literal against [`MAX_NPY_HEADER_DEPTH`], and the shape (read
//! from the same Python literal that `npyz` parses) with overflow-checked arithmetic
//! against [`Limits::max_samples`](super::Limits) and the data present. What reaches
//! `npyz` therefore cannot make it allocate beyond the file or overflow.

use super::{Limits, check_count, ferr, finish};
use crate::error::{Result, clip};
use npyz::{DType, NpyFile, Order, TypeChar, TypeStr, WriterBuilder};
use py_literal::Value;
use std::io::Write;
use std::path::Path;

/// Longest NPY header accepted (bytes): the most a version 1.0 file can declare
/// (its header length is a `u16`). NumPy writes a few hundred bytes; only structured
/// dtypes with thousands of fields need more, and those are not signals.
pub const MAX_NPY_HEADER_BYTES: usize = u16::MAX as usize;
/// Deepest bracket nesting accepted in an NPY header. A plain array header nests 2
/// levels (`{... (rows, cols)}`); the literal parser recurses once per level, so a
/// bound keeps a crafted header from exhausting the stack.
pub const MAX_NPY_HEADER_DEPTH: usize = 16;

/// The dtypes read, as (kind, bytes per value): IEEE floats of 4 and 8 bytes, signed
/// integers of 2, 4 and 8 bytes, either byte order.
const SUPPORTED: &str = "f8, f4, i8, i4 or i2, either byte order";

/// Deepest nesting of `(`, `[`, `{` outside string literals of a Python literal.
fn nesting_depth(text: &[u8]) -> usize {
    let (mut depth, mut deepest) = (0usize, 0usize);
    let mut quote: Option<u8> = None;
    let mut escaped = false;
    for &c in text {
        match quote {
            Some(q) => {
                if escaped {
                    escaped = false;
                } else if c == b'\\' {
                    escaped = true;
                } else if c == q {
                    quote = None;
                }
            }
            None => match c {
                b'\'' | b'"' => quote = Some(c),
                b'(' | b'[' | b'{' => {
                    depth += 1;
                    deepest = deepest.max(depth);
                }
                b')' | b']' | b'}' => depth = depth.saturating_sub(1),
                _ => {}
            },
        }
    }
    deepest
}

/// Reads a `.npy` array (f8, f4, i8, i4, i2, either byte order), 1-D or with a single
/// row or column, converted to f64.
pub fn read_npy(path: &Path) -> Result<Vec<f64>> {
    let limits = Limits::default();
    parse_npy(&super::read_file(path, limits.max_file_bytes)?, path, &limits)
}

/// Parses the bytes of a `.npy` file (see [`read_npy`]); `path` names it in errors.
pub fn parse_npy(b: &[u8], path: &Path, limits: &Limits) -> Result<Vec<f64>> {
    parse_npy_column(b, None, path, limits)
}

/// Parses the bytes of a `.npy` file and returns one signal, converted to f64.
///
/// `column: None` needs a 1-D array or an array with a single non-trivial dimension
/// (one row or one column, any number of axes of length 1). `Some(c)`, with `c` a
/// 0-based column index, needs a 2-D array `(rows, columns)` (one sample per row, one
/// channel per column, as a table or NumPy's `np.column_stack`) and returns column `c`
/// in either memory order (C or Fortran). Plain arrays have no column names, so a name
/// is refused. `path` names the bytes in errors.
pub fn parse_npy_column(b: &[u8], column: Option<&str>, path: &Path, limits: &Limits) -> Result<Vec<f64>> {
    // ---- framing: magic, version, header length (npyz would allocate the declared
    // header length before reading it)
    if b.is_empty() {
        return Err(ferr(path, "empty file"));
    }
    if b.len() < 10 || &b[..6] != b"\x93NUMPY" {
        return Err(ferr(path, "not a .npy file (bad magic; expected \\x93NUMPY)"));
    }
    let (hlen, hstart) = match (b[6], b[7]) {
        (1, 0) => (u16::from_le_bytes([b[8], b[9]]) as usize, 10usize),
        (2 | 3, 0) if b.len() >= 12 => (u32::from_le_bytes([b[8], b[9], b[10], b[11]]) as usize, 12),
        (2 | 3, 0) => return Err(ferr(path, format!("truncated .npy header: {} bytes", b.len()))),
        (major, minor) => return Err(ferr(path, format!("unsupported .npy version {major}.{minor} (1.0, 2.0, 3.0)"))),
    };
    let hend = hstart.checked_add(hlen).filter(|&e| e <= b.len()).ok_or_else(|| {
        ferr(path, format!("truncated .npy header: header length {hlen} bytes, {} present", b.len() - hstart))
    })?;
    if hlen > MAX_NPY_HEADER_BYTES {
        return Err(ferr(
            path,
            format!("header length {hlen} bytes exceeds the limit of {MAX_NPY_HEADER_BYTES} bytes"),
        ));
    }
    let text = &b[hstart..hend];
    let depth = nesting_depth(text);
    if depth > MAX_NPY_HEADER_DEPTH {
        return Err(ferr(
            path,
            format!("npy header nests brackets {depth} deep, more than the limit of {MAX_NPY_HEADER_DEPTH}"),
        ));
    }
    // ---- the header dict, parsed by the same literal parser as npyz's
    let text = std::str::from_utf8(text.strip_suffix(b"\n").unwrap_or(text))
        .map_err(|e| ferr(path, format!("npy header is not UTF-8 (invalid byte at offset {})", e.valid_up_to())))?;
    let header: Value =
        text.parse().map_err(|e| ferr(path, format!("npy header is not a Python literal: {}", clip(e))))?;
    let Value::Dict(entries) = &header else { return Err(ferr(path, "npy header is not a Python dict")) };
    let key = |k: &str| entries.iter().find(|(name, _)| matches!(name, Value::String(s) if s == k)).map(|(_, v)| v);
    let descr = key("descr").ok_or_else(|| ferr(path, "npy header has no 'descr'"))?;
    let shape_v = key("shape").ok_or_else(|| ferr(path, "npy header has no 'shape'"))?;
    let shape_s = clip(shape_v);
    let bad_shape = |why: &str| ferr(path, format!("shape {shape_s}: {why}"));
    let Value::Tuple(dims) = shape_v else { return Err(bad_shape("not a tuple of dimensions")) };
    let shape: Vec<usize> = dims
        .iter()
        .map(|d| match d {
            Value::Integer(i) => usize::try_from(i).ok(),
            _ => None,
        })
        .collect::<Option<_>>()
        .ok_or_else(|| bad_shape("dimensions must be integers >= 0 that fit in usize"))?;
    // the product of the non-zero dimensions bounds every partial product (npyz forms
    // them for the strides of either order)
    shape
        .iter()
        .filter(|&&d| d > 0)
        .try_fold(1usize, |a, &d| a.checked_mul(d))
        .ok_or_else(|| bad_shape("the number of elements overflows"))?;
    let n: usize = shape.iter().product();
    let bad_descr = || {
        ferr(path, format!("descr {}: dtype not supported ({SUPPORTED}; structured arrays are not read)", clip(descr)))
    };
    // ---- which values form the signal: (rows, columns, chosen column)
    let (rows, cols, col) = match column {
        None => {
            if shape.iter().filter(|&&d| d > 1).count() > 1 {
                return Err(bad_shape(
                    "several channels; a signal is 1-D or a single row/column, or choose a column by index",
                ));
            }
            (n, 1, 0)
        }
        Some(c) => {
            let [rows, cols] = shape[..] else {
                return Err(bad_shape("a column is chosen, so a 2-D array (rows, columns) is needed"));
            };
            let Ok(i) = c.parse::<usize>() else {
                return Err(ferr(
                    path,
                    format!(
                        "column `{}` asked for, but .npy arrays have no column names; give a 0-based index",
                        clip(c)
                    ),
                ));
            };
            if i >= cols {
                return Err(ferr(path, format!("column {i} does not exist (shape {shape_s}: {cols} columns)")));
            }
            (rows, cols, i)
        }
    };
    check_count(path, &format!("shape {shape_s}"), rows, limits)?;
    // ---- the dtype, as npyz reads it
    // NumPy writes the byte order explicitly (`<`, `>`, or `|` where it is irrelevant)
    match descr {
        Value::String(d) if d.parse::<TypeStr>().is_ok() => {}
        _ => return Err(bad_descr()),
    }
    let npy = NpyFile::new(b).map_err(|e| ferr(path, format!("npy header: {}", clip(e))))?;
    let size = match npy.dtype() {
        DType::Plain(t) => match (t.type_char(), t.size_field()) {
            (TypeChar::Float, s @ (4 | 8)) | (TypeChar::Int, s @ (2 | 4 | 8)) => s as usize,
            _ => return Err(bad_descr()),
        },
        _ => return Err(bad_descr()),
    };
    let data = b.len() - hend;
    let nbytes = n.checked_mul(size).ok_or_else(|| bad_shape("the data size overflows"))?;
    if data < nbytes {
        return Err(ferr(path, format!("truncated: shape {shape_s} needs data size {nbytes} bytes, {data} present")));
    }
    // element (r, c) is at r * cols + c in C order, c * rows + r in Fortran order
    let (first, stride) = match npy.order() {
        Order::C => (col, cols),
        Order::Fortran => (col * rows, 1),
    };
    let read_err = |e: std::io::Error| ferr(path, format!("npy data: {}", clip(e)));
    let dtype_err = |_| bad_descr();
    let pick = |it: &mut dyn Iterator<Item = std::io::Result<f64>>| -> Result<Vec<f64>> {
        it.skip(first).step_by(stride).take(rows).map(|v| v.map_err(read_err)).collect()
    };
    let x = match npy.dtype() {
        DType::Plain(t) => match (t.type_char(), size) {
            (TypeChar::Float, 8) => pick(&mut npy.data::<f64>().map_err(dtype_err)?)?,
            (TypeChar::Float, _) => pick(&mut npy.data::<f32>().map_err(dtype_err)?.map(|v| v.map(f64::from)))?,
            (_, 8) => pick(&mut npy.data::<i64>().map_err(dtype_err)?.map(|v| v.map(|i| i as f64)))?,
            (_, 4) => pick(&mut npy.data::<i32>().map_err(dtype_err)?.map(|v| v.map(f64::from)))?,
            _ => pick(&mut npy.data::<i16>().map_err(dtype_err)?.map(|v| v.map(f64::from)))?,
        },
        _ => return Err(bad_descr()),
    };
    finish(path, x)
}

/// Writes a row-major (C order) table of f64 as a `.npy` array of dtype `<f8` and
/// shape `(rows, cols)`: one sample per row, one channel per column, as [`parse_npy_column`]
/// and [`read_signal`](super::read_signal) read it back (column by index).
///
/// `data[r * cols + c]` is the value of row `r`, column `c`, in whatever units the
/// channels carry. The output is buffered here; `w` may be a plain file. Errors: a
/// `data` length other than `rows * cols` (`InvalidInput`, naming both), and the
/// writer's own.
pub fn write_npy(w: impl Write, data: &[f64], rows: usize, cols: usize) -> std::io::Result<()> {
    if rows.checked_mul(cols) != Some(data.len()) {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("write_npy: data has {} values, rows {rows} x cols {cols} need rows * cols", data.len()),
        ));
    }
    let f8: TypeStr = "<f8".parse().map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidInput, e))?;
    let mut buf = std::io::BufWriter::with_capacity(1 << 16, w);
    let mut out = npyz::WriteOptions::new()
        .dtype(DType::Plain(f8))
        .shape(&[rows as u64, cols as u64])
        .writer(&mut buf)
        .begin_nd()?;
    out.extend(data.iter().copied())?;
    out.finish()?;
    buf.flush()
}
