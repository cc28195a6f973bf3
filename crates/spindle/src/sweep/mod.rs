//! Parameter sweeps and labelled fault datasets: a sweep file (a base case and axes
//! over its fields, `data/sweeps/FORMAT.md`) expands into cases with stable ids, which
//! run in parallel into one directory, resumably and shardably, with a manifest
//! (Parquet and CSV) of one row per case: the swept values, the status, the output
//! files, the envelope diagnosis and standard features.
//!
//! ```no_run
//! use spindle_dynamics::{catalogue::Catalogue, sweep::{RunConfig, Sweep, run_sweep}};
//! # fn main() -> Result<(), spindle_dynamics::Error> {
//! let sweep = Sweep::load("data/sweeps/defect-size.toml".as_ref())?;
//! let out = run_sweep(&sweep, "out/sweep".as_ref(), &Catalogue::builtin(), &RunConfig::default(), &|_| {})?;
//! println!("{} cases, {} failed", out.rows.len(), out.failed);
//! # Ok(()) }
//! ```

pub mod manifest;
mod path;
pub mod run;
pub mod spec;

pub use manifest::{Cell, Kind, ManifestRow, Status, Table, merge, read_parquet};
pub use run::{Progress, RunConfig, Shard, SweepOutcome, run_case, run_one, run_sweep, run_sweep_checkpointed};
pub use spec::{Axis, Combine, DiagnosisSpec, Domain, Sweep, SweepCase};
