//! The reduced-order time integration (Craig-Bampton model of the structure, the
//! default) against the full FE model on the paper's cases: the front bearing's
//! stiffness history, the nose acceleration, the envelope lines and the verdicts; and its
//! convergence to the full model as fixed-interface modes are added.

use std::path::{Path, PathBuf};

use diag::{EnvelopeKind, IdentifyOptions, Window};
use spindle_dynamics::catalogue::Catalogue;
use spindle_dynamics::simulate::{CaseSpec, Response, RunOptions, run_case};

fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data").join(rel)
}

fn run(file: &str, duration: f64, full: bool, modes: Option<usize>) -> Response {
    let path = data(&format!("cases/{file}"));
    let case = CaseSpec::load(&path).unwrap();
    let opts = RunOptions { duration: Some(duration), full, reduced_modes: modes, ..Default::default() };
    run_case(&case, &path, &Catalogue::builtin(), opts).unwrap()
}

/// The differences of a reduced run against the full one.
#[derive(Debug, Clone, Copy)]
struct Errors {
    /// Largest |k_red - k_full| of B1's k_yy over the full run's first value (the static
    /// state plus one step).
    kyy: f64,
    /// RMS of the nose y acceleration difference over the full run's RMS.
    acc_rms: f64,
}

fn errors(red: &Response, full: &Response) -> Errors {
    let k_r = red.column("B1:kyy").unwrap();
    let k_f = full.column("B1:kyy").unwrap();
    let a_r = red.column("shaft@0.0:y:acc").unwrap();
    let a_f = full.column("shaft@0.0:y:acc").unwrap();
    assert_eq!(k_r.len(), k_f.len());
    let kyy = k_r.iter().zip(&k_f).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / k_f[0];
    let rms = |v: &mut dyn Iterator<Item = f64>| {
        let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x * x, n + 1));
        (s / n as f64).sqrt()
    };
    let acc_rms = rms(&mut a_r.iter().zip(&a_f).map(|(a, b)| a - b)) / rms(&mut a_f.iter().copied());
    Errors { kyy, acc_rms }
}

#[test]
#[ignore]
fn explore() {
    for file in ["outer-1mm.toml"] {
        let full = run(file, 0.02, true, None);
        let red = run(file, 0.02, false, None);
        eprintln!("{file}: rule {:?} {:?}", red.summary.reduced_basis, errors(&red, &full));
        for m in [0, 10, 20, 40, 80, 120, 160, 240] {
            let red = run(file, 0.02, false, Some(m));
            eprintln!(
                "m = {m}: {:?} {:?} {:.3}",
                red.summary.reduced_basis.as_ref().unwrap().highest_mode_hz,
                errors(&red, &full),
                red.summary.run_time_s
            );
        }
        eprintln!("full {:.3}", full.summary.run_time_s);
    }
}
