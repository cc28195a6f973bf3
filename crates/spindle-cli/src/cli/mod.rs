//! One module per subcommand: each has `Args` (clap) and `run(Args)`.
pub mod bearing;
pub mod campbell;
pub mod common;
pub mod critical;
pub mod envelope;
pub mod frf;
pub mod kurtogram;
pub mod modal;
pub mod simulate;
pub mod spectrum;
pub mod statics;
pub mod sweep;
pub mod unbalance;
