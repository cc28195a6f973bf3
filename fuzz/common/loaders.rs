// Checks shared by the TOML loader fuzz targets (fuzz/fuzz_targets/*_toml.rs) and the
// corpus replay test (crates/spindle/tests/fuzz_corpus.rs).
#![allow(dead_code)]

use spindle_dynamics::catalogue::Catalogue;
use spindle_dynamics::model::Model;
use spindle_dynamics::simulate::CaseSpec;
use spindle_dynamics::system::SpindleSystem;

/// Most beam elements of a model that is also built (keeps each input fast; larger
/// meshes are not bounded by the model validation, see fuzz/artifacts-kept/README.md).
pub const MAX_BUILD_ELEMENTS: f64 = 2000.0;

/// Model TOML: parse and validate; build the FE system of small valid models.
pub fn model(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(model) = Model::parse(text, "fuzz") else { return };
    let spec = &model.spec;
    let elements: f64 = (0..spec.beams.len())
        .map(|i| {
            let (a, b) = spec.beam_extent(i);
            let h = spec.beams[i].max_element_length.unwrap_or(spindle_dynamics::model::DEFAULT_MAX_ELEMENT_LENGTH);
            let explicit: f64 = spec.beams[i].segments.iter().filter_map(|s| s.elements).map(|n| n as f64).sum();
            (b - a).abs() / h + explicit + spec.beams[i].segments.len() as f64
        })
        .sum();
    if elements.is_finite() && elements <= MAX_BUILD_ELEMENTS && spec.bearings.len() <= 16 {
        let _ = SpindleSystem::build(&model, &Catalogue::builtin(), &[]);
    }
}

/// Case TOML: parse and validate as `CaseSpec::load` does.
pub fn case(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(c) = toml::from_str::<CaseSpec>(text) {
        let _ = c.validate();
    }
}
