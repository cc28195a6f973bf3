#![no_main]

#[path = "../common/loaders.rs"]
mod loaders;

libfuzzer_sys::fuzz_target!(|data: &[u8]| loaders::model(data));
