// Checks shared by the reader fuzz targets (fuzz/fuzz_targets/*.rs) and the corpus
// replay test (crates/diag/tests/fuzz_corpus.rs): the same entry points with the same
// assertions, so that a committed corpus file or regression replays exactly as it was
// fuzzed.
#![allow(dead_code)]

use diag::DiagError;
use diag::io::{MatFile, Signal, parse_sidecar, read_signal_bytes};
use std::path::Path;

/// Longest error message accepted (bytes).
pub const MAX_MESSAGE: usize = 600;

/// Asserts the contract of every reader: an `Ok` signal is non-empty and finite with a
/// finite positive sampling rate if any; an `Err` has a short message.
pub fn check(r: Result<Signal, DiagError>) {
    match r {
        Ok(s) => {
            assert!(!s.samples.is_empty(), "empty signal accepted");
            assert!(s.samples.iter().all(|v| v.is_finite()), "non-finite sample accepted");
            if let Some(fs) = s.fs {
                assert!(fs.is_finite() && fs > 0.0, "sampling rate {fs} accepted");
            }
            if let Some(f) = s.shaft_hz {
                assert!(f.is_finite() && f >= 0.0, "shaft speed {f} accepted");
            }
        }
        Err(e) => check_err(&e),
    }
}

/// Asserts that an error message is short.
pub fn check_err(e: &DiagError) {
    let m = e.to_string();
    assert!(m.len() <= MAX_MESSAGE, "error message of {} bytes: {}...", m.len(), &m[..200.min(m.len())]);
}

/// MAT v5: the automatic choice of variable, then every listed path.
pub fn mat(data: &[u8]) {
    check(read_signal_bytes("mat", data, None));
    match MatFile::parse(data, Path::new("<bytes>.mat")) {
        Ok(m) => {
            for (name, _) in m.numeric_vectors().into_iter().take(8) {
                check(read_signal_bytes("mat", data, Some(&name)));
            }
            let _ = m.listing();
            if let Err(e) = m.get("no.such.variable") {
                check_err(&e);
            }
        }
        Err(e) => check_err(&e),
    }
}

/// NPY.
pub fn npy(data: &[u8]) {
    check(read_signal_bytes("npy", data, None));
}

/// CSV: the single-column reading, then column 1 and a column by name.
pub fn csv(data: &[u8]) {
    check(read_signal_bytes("csv", data, None));
    check(read_signal_bytes("csv", data, Some("1")));
    check(read_signal_bytes("csv", data, Some("accel")));
}

/// WAV: channels 0 and 1.
pub fn wav(data: &[u8]) {
    check(read_signal_bytes("wav", data, None));
    check(read_signal_bytes("wav", data, Some("1")));
}

/// Raw f64 with a JSON sidecar: `json NUL f64-bytes` (no NUL: JSON only).
pub fn f64_sidecar(data: &[u8]) {
    let (json, raw) = match data.iter().position(|&b| b == 0) {
        Some(i) => (&data[..i], &data[i + 1..]),
        None => (data, &[][..]),
    };
    let origin = Path::new("<bytes>.json");
    let sc = match parse_sidecar(json, origin) {
        Ok(sc) => {
            for v in [sc.fs, sc.shaft_hz].into_iter().flatten() {
                assert!(v.is_finite() && v > 0.0, "sidecar value {v} accepted");
            }
            if let Some(g) = &sc.geometry {
                assert!(g.validate().is_ok(), "invalid geometry accepted: {g:?}");
                let f = g.frequencies(sc.shaft_hz.unwrap_or(25.0));
                assert!(f.bpfo.is_finite() && f.bpfi.is_finite(), "{f:?}");
            }
            Some(sc)
        }
        Err(e) => {
            check_err(&e);
            None
        }
    };
    let sig = read_signal_bytes("f64", raw, None);
    check(sig.and_then(|s| s.with_sidecar(sc.as_ref(), Path::new("<bytes>.f64"))));
}
