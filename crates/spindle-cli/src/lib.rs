//! The `spindle` command-line tool of spindle-dynamics, as a library.
//!
//! Each verb is a module of [`cli`] with its clap `Args`, a typed `report(&Args)` that
//! computes what `--json` prints (a `Serialize` struct, usable without a process by
//! tests and automation), and a thin `run(Args)` that renders it as text or JSON, draws
//! its plot and writes its files. The numerical work is in `spindle-dynamics` and the
//! crates below it; this crate adds the argument parsing, the text rendering, the
//! progress bars and the plots (`spindle-plot`).
#![warn(missing_docs)]

pub mod cli;
