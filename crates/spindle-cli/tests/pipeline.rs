//! The way between verbs: `envelope` and `spectrum` read `simulate`'s outputs as they
//! are, a column chosen by its name and the sampling rate taken from the run.

use std::path::{Path, PathBuf};

use clap::Parser;
use spindle_cli::cli::{envelope, simulate, spectrum};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[derive(Parser)]
struct Sim {
    #[command(flatten)]
    a: simulate::Args,
}
#[derive(Parser)]
struct Spec {
    #[command(flatten)]
    a: spectrum::Args,
}
#[derive(Parser)]
struct Env {
    #[command(flatten)]
    a: envelope::Args,
}

#[test]
fn envelope_and_spectrum_read_simulate_outputs() {
    let dir = std::env::temp_dir().join(format!("spindle-pipeline-{}", std::process::id()));
    let out = dir.join("run");
    let case = root().join("crates/spindle/tests/data/linear-short.toml");
    let sim = Sim::try_parse_from(["x", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]).unwrap();
    let r = simulate::report(&sim.a).unwrap();
    let fs = r.summary.sample_rate_hz;
    let col = "shaft@0.0:y:acc";
    for file in ["signals.npy", "signals.csv"] {
        let path = out.join(file);
        let s = Spec::try_parse_from(["x", path.to_str().unwrap(), "--var", col, "--peaks", "3"]).unwrap();
        let sp = spectrum::report(&s.a).unwrap_or_else(|e| panic!("{file}: {e:#}"));
        // the summary's rate for the NPY; the `t` column's median step for the CSV, equal
        // to it up to the CSV's printed precision (17 significant digits: exact)
        assert!((sp.fs_hz - fs).abs() <= 1e-9 * fs, "{file}: {} vs {fs}", sp.fs_hz);
        assert_eq!(sp.n_samples, r.summary.samples);
        let e = Env::try_parse_from(["x", path.to_str().unwrap(), "--var", col]).unwrap();
        let er = envelope::report(&e.a).unwrap_or_else(|e| panic!("{file}: {e:#}"));
        assert_eq!(er.n_samples, r.summary.samples);
        assert!(!er.envelope_spectrum.amplitude.is_empty());
    }
    // a name that is not a column is refused with the columns listed
    let s = Spec::try_parse_from(["x", out.join("signals.npy").to_str().unwrap(), "--var", "shaft@0.0:q"]).unwrap();
    let e = spectrum::report(&s.a).unwrap_err().to_string();
    assert!(e.contains("--var shaft@0.0:q") && e.contains(col), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}
