//! The error type of spindle-dynamics.
//!
//! Every message names where the problem is: the file, the field path and the value
//! (`case.toml: defects[0].length = 0.02 m is not shorter than the ball spacing ...`),
//! or the bearing, the speed and the cause for a failed solve. Errors of the crates
//! below (fe-core, bearing-jones, newmark) are kept as typed sources. [`Error::Context`]
//! adds where an inner error happened (`bearings[2] (B3): ...`); its `Display` prints
//! the context and the inner message, and `source()` returns the inner error, so a
//! caller printing the chain should skip causes whose text it already printed.

use std::path::{Path, PathBuf};

use crate::model::ModelError;

/// Everything that can go wrong in spindle-dynamics.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A model file that does not parse or is not valid.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// A case file, catalogue or argument value that is not valid; the message names
    /// the field (or option) and the value.
    #[error("{0}")]
    Input(String),
    /// A computation that failed on valid input (no static equilibrium, a singular
    /// system, a bearing state that does not converge); the message says why and, where
    /// it can, which input causes it.
    #[error("{0}")]
    Solve(String),
    /// Reading or writing a file.
    #[error("{action} {}: {source}", path.display())]
    Io {
        /// What was being done: `reading`, `writing`, `renaming` ...
        action: &'static str,
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// An error of the FE model (fe-core).
    #[error(transparent)]
    Fe(#[from] fe_core::FeError),
    /// An error of the time integrator (newmark).
    #[error(transparent)]
    Newmark(#[from] newmark::NewmarkError),
    /// An error of a Jones bearing model, with the bearing's name.
    #[error("bearing `{name}`: {source}")]
    Bearing {
        /// The bearing's name in the model.
        name: String,
        /// The bearing model's error.
        #[source]
        source: bearing_jones::BearingError,
    },
    /// An inner error with where it happened.
    #[error("{context}: {source}")]
    Context {
        /// Where: a field path, a bearing, a phase of the preparation.
        context: String,
        /// The inner error.
        #[source]
        source: Box<Error>,
    },
    /// A run stopped on request (the output-writing test hook).
    #[error("interrupted ({0})")]
    Interrupted(&'static str),
}

/// Result with [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// An [`Error::Io`] for `action` on `path`.
    pub fn io(action: &'static str, path: &Path, source: std::io::Error) -> Error {
        Error::Io { action, path: path.to_path_buf(), source }
    }

    /// The innermost error, through every [`Error::Context`].
    pub fn root(&self) -> &Error {
        match self {
            Error::Context { source, .. } => source.root(),
            e => e,
        }
    }
}

/// Adds context to a result's error, like `anyhow::Context` for [`Error`].
pub trait Context<T> {
    /// Wraps the error in [`Error::Context`] with the message `f()`.
    fn context_with<S: Into<String>>(self, f: impl FnOnce() -> S) -> Result<T>;
}

impl<T, E: Into<Error>> Context<T> for std::result::Result<T, E> {
    fn context_with<S: Into<String>>(self, f: impl FnOnce() -> S) -> Result<T> {
        self.map_err(|e| Error::Context { context: f().into(), source: Box::new(e.into()) })
    }
}

/// Returns early with an [`Error::Input`] made from a format string.
macro_rules! bail {
    ($($t:tt)*) => { return Err($crate::error::Error::Input(format!($($t)*))) };
}
/// An [`Error::Input`] made from a format string.
macro_rules! input {
    ($($t:tt)*) => { $crate::error::Error::Input(format!($($t)*)) };
}
/// An [`Error::Solve`] made from a format string.
macro_rules! solve {
    ($($t:tt)*) => { $crate::error::Error::Solve(format!($($t)*)) };
}
pub(crate) use {bail, input, solve};
