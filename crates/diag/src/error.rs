//! The error type of the crate.

use std::path::PathBuf;

/// Everything that can go wrong in `diag`: bad arguments and unreadable files.
#[derive(Debug, thiserror::Error)]
pub enum DiagError {
    /// An argument is out of its admissible range.
    #[error("invalid `{field}` = {value}: {requirement}")]
    InvalidArgument {
        /// Name of the argument.
        field: &'static str,
        /// The rejected value, printed.
        value: String,
        /// What it must satisfy.
        requirement: &'static str,
    },
    /// A signal is unusable (too short, non-finite samples...).
    #[error("invalid signal: {0}")]
    InvalidSignal(String),
    /// A file could not be read at all.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// A file was read but its content is not what its format requires.
    #[error("{}: {problem}", path.display())]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong, in words.
        problem: String,
    },
    /// A named variable (MAT file) or column (CSV) does not exist.
    #[error("{}: no variable `{name}`; available: {}", path.display(), if available.is_empty() { "none".to_string() } else { available.join(", ") })]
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
    pub(crate) fn arg(field: &'static str, value: impl std::fmt::Display, requirement: &'static str) -> Self {
        DiagError::InvalidArgument { field, value: value.to_string(), requirement }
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
        return Err(DiagError::InvalidSignal(format!("sample {i} is {}", x[i])));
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
        Err(DiagError::arg("fs", fs, "finite, > 0 and <= 1e9 (Hz)"))
    }
}
