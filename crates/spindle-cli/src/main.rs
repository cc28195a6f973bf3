//! The `spindle` command-line tool: modal analysis, Campbell diagrams, FRFs, bearing
//! states, time simulation and envelope diagnosis of machine-tool spindles.
//!
//! Speeds are given in rpm on the command line and converted to rad/s once, here at
//! the edge; everything else is SI.
//!
//! Output and errors: every subcommand writes its results through
//! [`cli::common::stdout`], whose write errors come back as `io::Error`s. A closed
//! pipe (`spindle modal M | head -1`) ends the program quietly with exit code 0, here in
//! one place ([`is_broken_pipe`]); a panic hook does the same for any remaining
//! `println!`. Every other error prints its chain of causes once each, shortened to
//! [`MAX_ERROR_BYTES`], and exits with code 1.

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use spindle_cli::cli;

/// Machine-tool spindle dynamics with defective ball bearings.
#[derive(Parser)]
#[command(name = "spindle", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Natural frequencies, damping ratios and whirl directions at a speed.
    Modal(cli::modal::Args),
    /// Campbell diagram: complex modes over a speed range.
    Campbell(cli::campbell::Args),
    /// Undamped critical speeds (1x and other orders, forward and backward).
    Critical(cli::critical::Args),
    /// Receptance frequency responses between points.
    Frf(cli::frf::Args),
    /// Steady-state unbalance response against speed (amplitude and phase).
    Unbalance(cli::unbalance::Args),
    /// Static preloaded state: deflection along the beams and bearing reactions.
    Static(cli::statics::Args),
    /// Jones bearing state: ring forces, 5x5 stiffness, ball loads, frequencies.
    Bearing(cli::bearing::Args),
    /// Nonlinear time response of a case (unbalance, raceway defects).
    Simulate(cli::simulate::Args),
    /// Envelope spectrum and bearing-fault identification of a signal.
    Envelope(cli::envelope::Args),
    /// Amplitude spectrum of a signal.
    Spectrum(cli::spectrum::Args),
    /// Fast kurtogram of a signal: spectral kurtosis per band, the best band.
    Kurtogram(cli::kurtogram::Args),
    /// Parameter study or labelled fault dataset: many cases in parallel, resumable, shardable.
    Sweep(cli::sweep::Args),
}

/// Longest error message printed (bytes): longer ones are cut with an ellipsis.
const MAX_ERROR_BYTES: usize = 400;

/// Whether a cause of `e` is a write to a closed pipe.
fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| c.downcast_ref::<std::io::Error>().is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe))
}

/// The causes of `e` joined by ": ", each printed once: a cause whose text the message so
/// far already contains (an error that prints its source and also returns it as its
/// `source()`) is skipped. Cut at [`MAX_ERROR_BYTES`].
fn error_text(e: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in e.chain() {
        let c = cause.to_string();
        let c = c.trim();
        if c.is_empty() || text.contains(c) {
            continue;
        }
        if !text.is_empty() {
            text.push_str(": ");
        }
        text.push_str(c);
    }
    // one line: messages from parsers may carry the offending source line
    let mut text = text.split_whitespace().collect::<Vec<_>>().join(" ");
    if text.len() > MAX_ERROR_BYTES {
        let mut cut = MAX_ERROR_BYTES - 3;
        while !text.is_char_boundary(cut) {
            cut -= 1;
        }
        text.truncate(cut);
        text.push_str("...");
    }
    text
}

fn main() {
    // a `print!` that meets a closed pipe panics: end quietly instead
    let default_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let msg = info
            .payload()
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| info.payload().downcast_ref::<&str>().copied())
            .unwrap_or("");
        if msg.starts_with("failed printing to std") && msg.contains("Broken pipe") {
            std::process::exit(0);
        }
        default_hook(info)
    }));
    // negative numbers are values, not flags (`--speed -100` is then refused for its
    // sign where it is invalid); clap's own test misses exponents (`--dt -1e-5`), so every
    // option that takes a value accepts one starting with '-'
    let matches = Cli::command()
        .mut_subcommands(|c| {
            c.allow_negative_numbers(true).mut_args(|a| {
                if !a.is_positional() && a.get_action().takes_values() { a.allow_hyphen_values(true) } else { a }
            })
        })
        .get_matches();
    let cli = Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit());
    let result = match cli.command {
        Command::Modal(a) => cli::modal::run(a),
        Command::Campbell(a) => cli::campbell::run(a),
        Command::Critical(a) => cli::critical::run(a),
        Command::Frf(a) => cli::frf::run(a),
        Command::Unbalance(a) => cli::unbalance::run(a),
        Command::Static(a) => cli::statics::run(a),
        Command::Bearing(a) => cli::bearing::run(a),
        Command::Simulate(a) => cli::simulate::run(a),
        Command::Envelope(a) => cli::envelope::run(a),
        Command::Spectrum(a) => cli::spectrum::run(a),
        Command::Kurtogram(a) => cli::kurtogram::run(a),
        Command::Sweep(a) => cli::sweep::run(a),
    };
    if let Err(e) = result {
        if is_broken_pipe(&e) {
            std::process::exit(0);
        }
        eprintln!("error: {}", error_text(&e));
        std::process::exit(1);
    }
}
