//! Criterion benchmark of the modal analysis of the reference spindle
//! (`data/spindles/reference.toml`, 540 DOFs, four Jones bearings, 3 % modal damping):
//! its 10 lowest damped gyroscopic modes at 10 000 rpm through
//! `SpindleSystem::complex_modes`, the call behind `spindle modal` (linearisation at the
//! speed: static preloaded state and bearing tangents, assembly, the dense structural
//! damping matrix and the full-space shift-invert Arnoldi solve). The system is built
//! once, outside the measurement. `cargo xtask bench` reads the estimate into its table.
#![allow(missing_docs)]

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use spindle_dynamics::catalogue::Catalogue;
use spindle_dynamics::model::Model;
use spindle_dynamics::system::SpindleSystem;

fn bench(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/spindles/reference.toml");
    let model = Model::load(&path).expect("model file");
    let mut sys = SpindleSystem::build(&model, &Catalogue::builtin(), &[]).expect("build");
    let omega = sys.omega_from_rpm(10_000.0);
    let mut g = c.benchmark_group("modal");
    g.sample_size(20);
    g.bench_function("reference_10000rpm_10_modes", |b| {
        b.iter(|| sys.complex_modes(black_box(omega), 10).expect("modes"))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
