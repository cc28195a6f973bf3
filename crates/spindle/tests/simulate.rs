//! Time simulation of the spindle: case-file errors, output formats, the steady-state
//! start of a linear spindle, determinism run to run and across thread counts.

use std::path::{Path, PathBuf};

use spindle_dynamics::catalogue::Catalogue;
use spindle_dynamics::simulate::{CaseSpec, RunOptions, npy_bytes, run_case, write_outputs};

fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data").join(rel)
}

fn case_from(text: &str) -> Result<CaseSpec, String> {
    let c: CaseSpec = toml::from_str(text).map_err(|e| e.to_string())?;
    c.validate()?;
    Ok(c)
}

const CASE: &str = r#"
model = "../spindles/reference-linear.toml"
speed_rpm = 1000.0
duration = 0.01
dt = 1e-5
[[unbalance]]
at = "shaft@0.0"
force = 300.0
[[outputs]]
at = "shaft@0.0"
directions = ["y", "z"]
"#;

#[test]
fn case_errors_name_the_field() {
    assert!(case_from(CASE).is_ok());
    for (from, to, needle) in [
        ("duration = 0.01", "duration = -1.0", "duration = -1"),
        ("dt = 1e-5", "dt = 0.5", "dt = 0.5 is longer than duration"),
        ("force = 300.0", "force = nan", "unbalance[0].force = NaN"),
        ("directions = [\"y\", \"z\"]", "directions = [\"w\"]", "directions: `w` is not one of x, y, z, ry, rz"),
        ("speed_rpm = 1000.0", "speed_rpm = 1000.0\nspin_direction = 2.0", "spin_direction = 2"),
        ("force = 300.0", "forc = 300.0", "unknown field `forc`"),
    ] {
        let e = case_from(&CASE.replace(from, to)).unwrap_err();
        assert!(e.contains(needle), "expected `{needle}` in: {e}");
    }
    let with_defect = format!("{CASE}\n[[defects]]\nbearing = \"B1\"\nrace = \"middle\"\nlength = 1e-3\n");
    // typed fields are checked by the parser: its message gives the line and the value
    let e = case_from(&with_defect).unwrap_err();
    assert!(e.contains("race = \"middle\" must be \"outer\" or \"inner\"") && e.contains("line 15"), "{e}");
}

#[test]
fn npy_header_is_valid() {
    let b = npy_bytes(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0], 2, 3);
    assert_eq!(&b[..8], b"\x93NUMPY\x01\x00");
    let hlen = u16::from_le_bytes([b[8], b[9]]) as usize;
    // NPY requires the data to start at a multiple of 64 bytes
    assert_eq!((10 + hlen) % 64, 0);
    let h = std::str::from_utf8(&b[10..10 + hlen]).unwrap();
    assert!(h.contains("'shape': (2, 3)") && h.contains("'<f8'") && h.ends_with('\n'), "{h}");
    assert_eq!(b.len(), 10 + hlen + 6 * 8);
    assert_eq!(f64::from_le_bytes(b[10 + hlen + 8..10 + hlen + 16].try_into().unwrap()), 2.0);
}

/// With linear bearings the start is the exact steady state of the unbalance response,
/// so the nose orbit is a circle-like ellipse whose y amplitude stays constant: one
/// revolution later (60 ms at 1000 rpm) the displacement repeats.
#[test]
fn linear_spindle_starts_in_steady_state() {
    let dir = std::env::temp_dir().join(format!("spindle-sim-lin-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // the case text is not a file: only its directory matters (the model path is
    // relative to it)
    let path = data("cases/in-memory.toml");
    // one revolution (60 ms) and one step
    let case = case_from(&CASE.replace("duration = 0.01", "duration = 0.06001")).unwrap();
    let r = run_case(&case, &path, &Catalogue::builtin(), RunOptions::default()).unwrap();
    let y = r.column("shaft@0.0:y:disp").unwrap();
    let n = y.len();
    assert_eq!(n, 6001);
    let amp = y.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    assert!(amp > 0.0);
    // Newmark's period error at w dt = 0.01 is (w dt)^2 / 12 ~ 1e-5 of a cycle; the
    // higher modes are not excited by a start in steady state. 1e-3 of the amplitude
    // bounds both with margin, and would fail for a start at rest (transient of the
    // order of the amplitude itself).
    // t = dt and t = T + dt: the same phase of the unbalance
    let y_start = y[0];
    let first_rev_end = y[n - 1];
    assert!((first_rev_end - y_start).abs() <= 1e-3 * amp, "{y_start} vs {first_rev_end}, amplitude {amp}");
    let files = write_outputs(&r, &dir).unwrap();
    assert_eq!(files.len(), 3);
    let csv = std::fs::read_to_string(dir.join("signals.csv")).unwrap();
    assert_eq!(csv.lines().count(), n + 1);
    assert!(csv.starts_with("t,shaft@0.0:y:disp,"));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(json["steps"], 6001);
    // round trip write_outputs -> diag's readers: column 1 of the NPY table and the
    // CSV column of the same name give back the displacement, the NPY bit for bit
    // (float64 written and read), the CSV to its printed precision (`{:e}` prints the
    // shortest representation that reads back exactly)
    use diag::io::{ReadOptions, read_signal};
    let npy = read_signal(&dir.join("signals.npy"), &ReadOptions { var: Some("1".into()) }).unwrap();
    assert_eq!(npy.samples, y);
    let csv = read_signal(&dir.join("signals.csv"), &ReadOptions { var: Some("shaft@0.0:y:disp".into()) }).unwrap();
    assert_eq!(csv.samples, y);
    std::fs::remove_dir_all(&dir).ok();
}

fn outer_case_bits(threads: usize) -> Vec<u64> {
    let path = data("cases/outer-1mm.toml");
    let case = CaseSpec::load(&path).unwrap();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    let r = pool.install(|| {
        run_case(&case, &path, &Catalogue::builtin(), RunOptions { duration: Some(0.003), ..Default::default() })
            .unwrap()
    });
    r.data.iter().map(|v| v.to_bits()).collect()
}

#[test]
fn bit_identical_run_to_run_and_across_thread_counts() {
    let a = outer_case_bits(1);
    let b = outer_case_bits(2);
    let c = outer_case_bits(2);
    assert!(!a.is_empty());
    let first_diff = |x: &[u64], y: &[u64]| x.iter().zip(y).position(|(p, q)| p != q);
    assert_eq!(b.len(), c.len());
    assert_eq!(first_diff(&b, &c), None, "two runs differ");
    assert_eq!(a.len(), b.len());
    assert_eq!(first_diff(&a, &b), None, "1 thread and 2 threads differ");
}
