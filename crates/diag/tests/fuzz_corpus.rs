//! Replays the committed fuzz corpora, seeds and regressions of the signal readers
//! (fuzz/corpus/<target>/, fuzz/seeds/<target>/, fuzz/regressions/<target>/) through
//! the same checks as the fuzz targets (fuzz/common/readers.rs): no panic, every error
//! message short, every accepted signal non-empty and finite. Needs no nightly.
#[path = "../../../fuzz/common/readers.rs"]
mod readers;

use std::path::{Path, PathBuf};

/// A fuzz target's checks.
type Check = fn(&[u8]);

const TARGETS: [(&str, Check); 5] = [
    ("mat", readers::mat),
    ("npy", readers::npy),
    ("csv", readers::csv),
    ("wav", readers::wav),
    ("f64_sidecar", readers::f64_sidecar),
];

fn fuzz_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz")
}

fn files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = match std::fs::read_dir(dir) {
        Ok(rd) => rd.filter_map(|e| e.ok()).map(|e| e.path()).filter(|p| p.is_file()).collect(),
        Err(_) => vec![],
    };
    v.sort();
    v
}

fn replay(kind: &str, target: &str, run: fn(&[u8])) -> usize {
    let dir = fuzz_dir().join(kind).join(target);
    let mut n = 0;
    for p in files(&dir) {
        let data = std::fs::read(&p).unwrap();
        let r = std::panic::catch_unwind(|| run(&data));
        assert!(r.is_ok(), "{} panicked", p.display());
        n += 1;
    }
    n
}

#[test]
fn reader_corpora_replay_cleanly() {
    let t = std::time::Instant::now();
    for (target, run) in TARGETS {
        let corpus = replay("corpus", target, run);
        let seeds = replay("seeds", target, run);
        replay("regressions", target, run);
        assert!(corpus > 0 && seeds > 0, "{target}: corpus {corpus}, seeds {seeds} files");
    }
    assert!(t.elapsed().as_secs() < 60, "replay took {:?}", t.elapsed());
}

#[test]
fn valid_seeds_are_read() {
    // seeds written as valid files (fuzz/make_seeds.py) must read, not just not panic
    for (target, kind) in [("mat", "mat"), ("npy", "npy"), ("wav", "wav")] {
        for p in files(&fuzz_dir().join("seeds").join(target)) {
            let name = p.file_name().unwrap().to_string_lossy().to_string();
            if name.contains("refused") || name.contains("truncated") {
                continue;
            }
            let data = std::fs::read(&p).unwrap();
            let r = diag::io::read_signal_bytes(kind, &data, None);
            let ok = match &r {
                Ok(s) => s.samples.iter().all(|v| v.is_finite()),
                // several arrays and no choice is a clean, expected refusal
                Err(e) => e.to_string().contains("choose one"),
            };
            assert!(ok, "{name}: {:?}", r.map(|s| s.samples.len()));
        }
    }
    for p in files(&fuzz_dir().join("seeds").join("f64_sidecar")) {
        let data = std::fs::read(&p).unwrap();
        let i = data.iter().position(|&b| b == 0).unwrap();
        let sc = diag::io::parse_sidecar(&data[..i], Path::new("s.json"));
        assert!(i == 0 || sc.is_ok(), "{}: {:?}", p.display(), sc);
        assert!(diag::io::read_signal_bytes("f64", &data[i + 1..], None).is_ok(), "{}", p.display());
    }
}

#[test]
fn regressions_are_refused_naming_the_field() {
    // inputs that aborted, panicked or printed megabytes before the readers were bounded
    let dir = fuzz_dir().join("regressions");
    for (file, kind, parts) in [
        ("mat/struct-dims-51e9-abort.mat", "mat", &["struct `bearing`", "dims 2147483647x24"][..]),
        ("mat/corrupt-zlib-24MB-message.mat", "mat", &["corrupt compressed element at byte 128"][..]),
        ("npy/shape-2pow61-overflow.npy", "npy", &["shape (2305843009213693952,)"][..]),
        ("wav/data-size-4GB.wav", "wav", &["data size 4294967280 bytes"][..]),
    ] {
        let data = std::fs::read(dir.join(file)).unwrap();
        let e = match diag::io::read_signal_bytes(kind, &data, None) {
            Ok(_) => panic!("{file} accepted"),
            Err(e) => e.to_string(),
        };
        for p in parts {
            assert!(e.contains(p) && e.len() <= readers::MAX_MESSAGE, "{file}: {e}");
        }
    }
}
