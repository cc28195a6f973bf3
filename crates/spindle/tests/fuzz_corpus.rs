//! Replays the committed fuzz corpora, seeds and regressions of the model and case TOML
//! loaders (fuzz/{corpus,seeds,regressions}/{model_toml,case_toml}/) through the same
//! code as the fuzz targets (fuzz/common/loaders.rs): parse, validate, and build the FE
//! system of small valid models, without panicking. Needs no nightly.
//!
//! Inputs that still crash the loaders are kept in fuzz/artifacts-kept/<target>/ and
//! are not replayed here until the loaders are fixed.
#[path = "../../../fuzz/common/loaders.rs"]
mod loaders;

use std::path::{Path, PathBuf};

fn files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = match std::fs::read_dir(dir) {
        Ok(rd) => rd.filter_map(|e| e.ok()).map(|e| e.path()).filter(|p| p.is_file()).collect(),
        Err(_) => vec![],
    };
    v.sort();
    v
}

#[test]
fn loader_corpora_replay_without_panics() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz");
    let t = std::time::Instant::now();
    for (target, run) in [("model_toml", loaders::model as fn(&[u8])), ("case_toml", loaders::case)] {
        let mut n = 0;
        for kind in ["corpus", "seeds", "regressions"] {
            for p in files(&root.join(kind).join(target)) {
                let data = std::fs::read(&p).unwrap();
                let r = std::panic::catch_unwind(|| run(&data));
                assert!(r.is_ok(), "{} panicked", p.display());
                n += 1;
            }
        }
        assert!(n > 0, "{target}: no corpus files");
    }
    assert!(t.elapsed().as_secs() < 60, "replay took {:?}", t.elapsed());
}

#[test]
fn seed_models_and_cases_are_valid() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/seeds");
    for p in files(&root.join("model_toml")) {
        let text = std::fs::read_to_string(&p).unwrap();
        let r = spindle_dynamics::model::Model::parse(&text, "seed");
        assert!(r.is_ok(), "{}: {:?}", p.display(), r.err().map(|e| e.to_string()));
    }
    for p in files(&root.join("case_toml")) {
        let text = std::fs::read_to_string(&p).unwrap();
        let c: spindle_dynamics::simulate::CaseSpec = toml::from_str(&text).unwrap();
        assert_eq!(c.validate(), Ok(()), "{}", p.display());
    }
}
