//! The error type of the crate.
//!
//! Messages stay short whatever the input: every value or text taken from a file or an
//! argument goes through [`clip`] (at most [`MAX_SHOWN`] bytes), file paths through
//! [`clip_path`], and each variant's `Display` clips its fields again, so that no
//! message exceeds a few hundred bytes even for errors built elsewhere. Buffers are
//! never formatted into messages.

use std::fmt::{self, Display, Write as _};
use std::path::{Path, PathBuf};

/// Longest value or text (bytes) embedded in an error message; longer ones are cut
/// and marked with `...` and their full length.
pub const MAX_SHOWN: usize = 96;
/// Longest `problem` / free-text part (bytes) of an error message.
pub const MAX_PROBLEM: usize = 200;
/// Longest file path (bytes) shown in an error message (its tail is kept).
pub const MAX_PATH_SHOWN: usize = 120;

/// A `fmt::Write` sink that keeps at most `max` bytes (on a char boundary) and counts
/// the rest, so that clipping never materialises a long rendering.
struct Bounded {
    out: String,
    max: usize,
    total: usize,
}

impl fmt::Write for Bounded {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        self.total = self.total.saturating_add(s.len());
        let room = self.max.saturating_sub(self.out.len());
        if room > 0 {
            let mut end = s.len().min(room);
            while !s.is_char_boundary(end) {
                end -= 1;
            }
            self.out.push_str(&s[..end]);
        }
        Ok(())
    }
}

/// `v` rendered and cut to at most `max` bytes; a cut rendering ends with
/// `...(N bytes)`.
pub fn clip_to(v: impl Display, max: usize) -> String {
    let mut w = Bounded { out: String::new(), max: max.saturating_add(1), total: 0 };
    let _ = write!(w, "{v}");
    if w.total <= max {
        return w.out;
    }
    let keep = max.saturating_sub(16);
    let mut end = keep.min(w.out.len());
    while !w.out.is_char_boundary(end) {
        end -= 1;
    }
    w.out.truncate(end);
    let _ = write!(w.out, "...({} bytes)", w.total);
    w.out
}

/// `v` rendered and cut to at most [`MAX_SHOWN`] bytes: the one way values and texts
/// from inputs enter error messages.
pub fn clip(v: impl Display) -> String {
    clip_to(v, MAX_SHOWN)
}

/// A path for an error message: the last [`MAX_PATH_SHOWN`] bytes (the file name end).
pub fn clip_path(p: &Path) -> String {
    let s = p.display().to_string();
    if s.len() <= MAX_PATH_SHOWN {
        return s;
    }
    let mut start = s.len() - (MAX_PATH_SHOWN - 3);
    while !s.is_char_boundary(start) {
        start += 1;
    }
    format!("...{}", &s[start..])
}

/// Longest list of alternatives (bytes) shown in a [`DiagError::NotFound`] message.
const MAX_LIST_SHOWN: usize = 160;

/// A number for an error message: plain when moderate, in exponent form otherwise
/// (`1e300`, not 301 digits).
pub fn show_f64(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-4..1e15).contains(&v.abs()) { format!("{v}") } else { format!("{v:e}") }
}

fn show_list(items: &[String]) -> String {
    if items.is_empty() {
        return "none".into();
    }
    let mut out = String::new();
    for (i, it) in items.iter().enumerate() {
        let piece = clip_to(it, 64);
        if out.len() + piece.len() + 2 > MAX_LIST_SHOWN {
            let _ = write!(out, ", ... ({} more)", items.len() - i);
            return out;
        }
        if i > 0 {
            out.push_str(", ");
        }
        out.push_str(&piece);
    }
    out
}

/// Everything that can go wrong in `diag`: bad arguments and unreadable files.
#[derive(Debug, thiserror::Error)]
pub enum DiagError {
    /// An argument is out of its admissible range.
    #[error("invalid `{field}` = {}: {requirement}", clip(value))]
    InvalidArgument {
        /// Name of the argument.
        field: &'static str,
        /// The rejected value, printed.
        value: String,
        /// What it must satisfy.
        requirement: &'static str,
    },
    /// A signal is unusable (too short, non-finite samples...).
    #[error("invalid signal: {}", clip_to(.0, MAX_PROBLEM))]
    InvalidSignal(String),
    /// A file could not be read at all.
    #[error("{}: {}", clip_path(path), clip_to(source, MAX_PROBLEM))]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// A file was read but its content is not what its format requires.
    #[error("{}: {}", clip_path(path), clip_to(problem, MAX_PROBLEM))]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong, in words.
        problem: String,
    },
    /// A named variable (MAT file) or column (CSV) does not exist.
    #[error("{}: no variable `{}`; available: {}", clip_path(path), clip_to(name, 64), show_list(available))]
    NotFound {
        /// The file.
        path: PathBuf,
        /// The name asked for.
        name: String,
        /// What the file offers.
        available: Vec<String>,
    },
}

impl DiagError {
    pub(crate) fn arg(field: &'static str, value: impl Display, requirement: &'static str) -> Self {
        DiagError::InvalidArgument { field, value: clip(value), requirement }
    }

    /// A format error of `path`; the problem text is clipped to [`MAX_PROBLEM`] bytes.
    #[cfg_attr(not(feature = "io"), allow(dead_code))] // the readers' helper
    pub(crate) fn format(path: &Path, problem: impl Display) -> Self {
        DiagError::Format { path: path.to_path_buf(), problem: clip_to(problem, MAX_PROBLEM) }
    }

    /// A missing name; the name is clipped and the list of alternatives kept short.
    #[cfg_attr(not(feature = "io"), allow(dead_code))] // the readers' helper
    pub(crate) fn not_found(path: &Path, name: &str, mut available: Vec<String>) -> Self {
        const MAX_LISTED: usize = 64;
        let more = available.len().saturating_sub(MAX_LISTED);
        available.truncate(MAX_LISTED);
        for a in &mut available {
            if a.len() > MAX_SHOWN {
                *a = clip(&*a);
            }
        }
        if more > 0 {
            available.push(format!("... ({more} more)"));
        }
        DiagError::NotFound { path: path.to_path_buf(), name: clip_to(name, 64), available }
    }
}

/// Result alias of the crate.
pub type Result<T> = std::result::Result<T, DiagError>;

/// Checks that a signal has at least `min_len` samples and that all are finite.
pub(crate) fn check_signal(x: &[f64], min_len: usize) -> Result<()> {
    if x.len() < min_len {
        return Err(DiagError::InvalidSignal(format!("{} samples, at least {min_len} needed", x.len())));
    }
    if let Some(i) = x.iter().position(|v| !v.is_finite()) {
        return Err(DiagError::InvalidSignal(format!("sample {i} is {}", show_f64(x[i]))));
    }
    Ok(())
}

/// Largest sampling rate accepted (Hz).
pub const MAX_FS: f64 = 1e9;

/// Checks a sampling rate (Hz).
pub(crate) fn check_fs(fs: f64) -> Result<()> {
    // 1 GHz: far above any vibration acquisition; a larger value is a unit mistake
    if fs.is_finite() && fs > 0.0 && fs <= MAX_FS {
        Ok(())
    } else {
        Err(DiagError::arg("fs", show_f64(fs), "finite, > 0 and <= 1e9 (Hz)"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clip_keeps_short_values_and_cuts_long_ones_on_char_boundaries() {
        assert_eq!(clip("abc"), "abc");
        let long = "é".repeat(10_000);
        let c = clip(&long);
        assert!(c.len() <= MAX_SHOWN, "{}", c.len());
        assert!(c.ends_with("...(20000 bytes)"), "{c}");
        let p = PathBuf::from("/".to_string() + &"d/".repeat(500) + "file.mat");
        let s = clip_path(&p);
        assert!(s.len() <= MAX_PATH_SHOWN && s.ends_with("file.mat"), "{s}");
        let e = DiagError::not_found(&p, &"n".repeat(5000), (0..10_000).map(|i| format!("v{i}")).collect());
        let m = e.to_string();
        assert!(m.len() < 400 && m.contains("more"), "{} {m}", m.len());
    }
}
