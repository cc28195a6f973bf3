//! Criterion benchmarks of the spindle time simulation: one Newmark step of the paper's
//! outer-race case (reference spindle, four Jones bearings, 1 mm outer-race defect on
//! B1, 1000 rpm, dt = 10 us) on the reduced-order model (the default: its diagonalised
//! recurrence; and with the dense step map, `ReducedStep::StepMap`) and on the full
//! 540-DOF model, preparing a run (static preloaded equilibrium, reduction or
//! factorisation, steady-state start), and 20 000 steps of a linear 200-DOF spindle
//! (`fe_core::testing::spindle_like(39)` at 10 000 rpm with 2 % Rayleigh-like damping)
//! with the sparse integrator and with the diagonalised recurrence
//! (`newmark::ModalIntegrator`).
//!
//! Steps per second = 1 / (time per step); the real-time factor at dt = 10 us is
//! 1e-5 s x steps per second. `cargo xtask bench` reads the estimates into its table.
#![allow(missing_docs)]

use std::hint::black_box;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use criterion::{Criterion, criterion_group, criterion_main};
use fe_core::sparse::add;
use newmark::{Integrator, ModalIntegrator, NewmarkParams, NewtonOptions, NoNonlinearity, Output, Selection};
use spindle_dynamics::catalogue::Catalogue;
use spindle_dynamics::simulate::{CaseSpec, ReducedStep, RunOptions, Simulation};

fn case_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/cases/outer-1mm.toml")
}

fn bench_step(c: &mut Criterion) {
    let path = case_path();
    let case = CaseSpec::load(&path).expect("case file");
    let cat = Catalogue::builtin();
    let mut g = c.benchmark_group("simulate");
    for (name, full, reduced_step) in [
        ("outer_1mm_step_dt10us", false, ReducedStep::Auto),
        ("outer_1mm_step_dt10us_step_map", false, ReducedStep::StepMap),
        ("outer_1mm_step_dt10us_full", true, ReducedStep::Auto),
    ] {
        // long enough that the benchmark never reaches the end of the run
        let opts = RunOptions { duration: Some(100.0), full, reduced_step, ..Default::default() };
        let mut sim = Simulation::new(&case, &path, &cat, &opts).expect("prepare");
        g.bench_function(name, |b| b.iter(|| sim.step().expect("step")));
    }
    g.sample_size(10);
    for (name, full) in [("outer_1mm_prepare", false), ("outer_1mm_prepare_full", true)] {
        g.bench_function(name, |b| {
            b.iter(|| {
                let opts = RunOptions { duration: Some(0.01), full, ..Default::default() };
                Simulation::new(&case, &path, &cat, &opts).expect("prepare")
            })
        });
    }
    g.finish();
}

fn bench_linear(c: &mut Criterion) {
    let model = fe_core::testing::spindle_like(39).expect("model");
    let s = model.assemble().expect("assemble");
    let n = model.n_dof();
    assert_eq!(n, 200);
    let lin = s.at_speed(10_000.0 * std::f64::consts::PI / 30.0, false);
    // Rayleigh damping of about 2 % between 1 and 5 kHz
    let (w1, w2) = (2.0 * std::f64::consts::PI * 1e3, 2.0 * std::f64::consts::PI * 5e3);
    let (alpha, beta) = (2.0 * 0.02 * w1 * w2 / (w1 + w2), 2.0 * 0.02 / (w1 + w2));
    let cmat = add(&[(1.0, &lin.c), (alpha, &lin.m), (beta, &lin.k)]).expect("damping");
    let mut int = Integrator::new(
        &lin.m,
        &cmat,
        &lin.k,
        Selection::empty(n),
        1e-5,
        NewmarkParams::average_acceleration(),
        NewtonOptions::default(),
    )
    .expect("integrator");
    let zero = vec![0.0; n];
    let st0 = int.initial_state(&zero, &zero, 0.0, &zero, &mut NoNonlinearity).expect("state");
    let nose_y = model.dof_index(0, fe_core::Dof::Uy).expect("nose");
    let nose_z = model.dof_index(0, fe_core::Dof::Uz).expect("nose");
    let mut g = c.benchmark_group("linear");
    g.sample_size(10);
    g.bench_function("spindle_200dof_20000_steps", |b| {
        b.iter(|| {
            let mut st = st0.clone();
            let w = 1000.0 * std::f64::consts::PI / 30.0;
            let stats = int.run(
                &mut st,
                20_000,
                2,
                |t, f| {
                    f[nose_y] = 300.0 * (w * t).cos();
                    f[nose_z] = 300.0 * (w * t).sin();
                },
                &mut NoNonlinearity,
                |s| {
                    black_box(s.x[nose_y]);
                    ControlFlow::Continue(())
                },
            );
            black_box(stats.expect("run"))
        })
    });
    // The same run on the diagonalised recurrence of the step map (the reduced spindle
    // model's integrator): the nose forces as two load patterns, the nose displacement
    // read through an output row. The eigen-decomposition of the 400 x 400 step map is
    // the preparation (measured apart), outside the run's measurement as the
    // factorisation is above.
    let mut loads = faer::Mat::<f64>::zeros(n, 2);
    loads[(nose_y, 0)] = 1.0;
    loads[(nose_z, 1)] = 1.0;
    let (md, cd, kd) = (lin.m.to_dense(), cmat.to_dense(), lin.k.to_dense());
    let prepare = || {
        ModalIntegrator::new(
            md.as_ref(),
            cd.as_ref(),
            kd.as_ref(),
            loads.as_ref(),
            Selection::empty(n),
            1e-5,
            NewmarkParams::average_acceleration(),
            NewtonOptions::default(),
        )
        .expect("modal integrator")
    };
    g.bench_function("spindle_200dof_modal_prepare", |b| b.iter(prepare));
    let mut modal = prepare();
    let rows = modal.output_map(&[Output::Displacement(nose_y)]).expect("output row");
    let mst0 = modal.initial_state(&zero, &zero, 0.0, &[0.0, 0.0], &mut NoNonlinearity).expect("state");
    g.bench_function("spindle_200dof_20000_steps_modal", |b| {
        b.iter(|| {
            let mut st = mst0.clone();
            let mut out = [0.0];
            let w = 1000.0 * std::f64::consts::PI / 30.0;
            let stats = modal.run(
                &mut st,
                20_000,
                2,
                |t, u| {
                    u[0] = 300.0 * (w * t).cos();
                    u[1] = 300.0 * (w * t).sin();
                },
                &mut NoNonlinearity,
                |s| {
                    rows.eval(s, &mut out);
                    black_box(out[0]);
                    ControlFlow::Continue(())
                },
            );
            black_box(stats.expect("run"))
        })
    });
    g.finish();
}

criterion_group!(benches, bench_step, bench_linear);
criterion_main!(benches);
