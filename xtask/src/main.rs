//! Project automation (`cargo xtask bench-sweep`: the scaling of `spindle sweep`, see
//! `sweep_bench.rs`): `cargo xtask validate [--quick] [--out DIR]` runs every
//! verification case and the paper's study and prints a pass/fail table (exit code 1 on
//! any failure); `cargo xtask bench [--no-criterion] [--runs N]` runs the criterion
//! benchmarks behind the performance targets, times the whole `spindle simulate` process,
//! and prints the table of targets and measurements.
#![allow(missing_docs)]

use std::path::{Path, PathBuf};
use std::process::ExitCode;

mod bench;
mod sweep_bench;
mod validate;

fn project_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("xtask lives in the workspace").to_path_buf()
}

fn usage() -> ExitCode {
    eprintln!(
        "usage: cargo xtask validate [--quick] [--only GROUP] [--out DIR]\n       cargo xtask bench [--no-criterion] [--runs N] [CRITERION ARGS...]\n       cargo xtask bench-sweep [--runs N] [--duration S] [--bin BIN] [--baseline BIN]"
    );
    ExitCode::from(2)
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(cmd) = args.first() else { return usage() };
    match cmd.as_str() {
        "validate" => {
            let mut ctx = validate::Ctx::new(project_root());
            let mut it = args.iter().skip(1);
            while let Some(a) = it.next() {
                match a.as_str() {
                    "--quick" => ctx.quick = true,
                    "--only" => ctx.only = it.next().cloned(),
                    "--out" => match it.next() {
                        Some(d) => ctx.out_dir = PathBuf::from(d),
                        None => return usage(),
                    },
                    _ => return usage(),
                }
            }
            validate::run(&mut ctx)
        }
        "bench" => bench::run(project_root(), &args[1..]),
        "bench-sweep" => match sweep_bench::run(&project_root(), &args[1..]) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("error: {e:#}");
                ExitCode::FAILURE
            }
        },
        _ => usage(),
    }
}
