//! Criterion benchmarks of fe-core on a 500-DOF spindle-like rotor
//! (`fe_core::testing::spindle_like(99)`): its 10 lowest undamped modes, and the
//! Craig-Bampton reduction on the 20 bearing DOFs plus the nose's two radial DOFs with
//! 20 and 40 fixed-interface modes (constraint modes, interior modes, projected M and K),
//! plus the projection of the gyroscopic matrix.
#![allow(missing_docs)]
use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use fe_core::analysis::natural_modes;
use fe_core::reduction::CraigBampton;
use fe_core::testing::{bearing_nodes, spindle_like};
use fe_core::{Dof, FeModel};

fn boundary(model: &FeModel, n_el: usize) -> Vec<usize> {
    let mut b = Vec::new();
    for node in bearing_nodes(n_el) {
        b.extend(Dof::ALL.iter().map(|&d| model.dof_index(node, d).unwrap()));
    }
    b.push(model.dof_index(0, Dof::Uy).unwrap());
    b.push(model.dof_index(0, Dof::Uz).unwrap());
    b
}

fn bench(c: &mut Criterion) {
    let n_el = 99;
    let model = spindle_like(n_el).unwrap();
    let s = model.assemble().unwrap();
    assert_eq!(model.n_dof(), 500);
    let bnd = boundary(&model, n_el);
    let mut g = c.benchmark_group("fe_500dof");
    g.sample_size(10);
    g.bench_function("natural_modes 10", |b| b.iter(|| natural_modes(black_box(&s.mass), &s.stiffness, 10).unwrap()));
    for m in [20, 40] {
        g.bench_function(format!("craig_bampton 22 boundary + {m} modes"), |b| {
            b.iter(|| CraigBampton::new(black_box(&s.mass), &s.stiffness, &bnd, m).unwrap())
        });
    }
    let cb = CraigBampton::new(&s.mass, &s.stiffness, &bnd, 40).unwrap();
    g.bench_function("project G on 62 coordinates", |b| b.iter(|| cb.project(black_box(&s.gyroscopic)).unwrap()));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
