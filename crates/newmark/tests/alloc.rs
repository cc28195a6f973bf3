//! `Integrator::step`, `Integrator::run` and their `DenseIntegrator` counterparts do not
//! allocate: a counting global allocator (the only test in this binary) watches a banded
//! 300-DOF system with 20 nonlinear DOFs through many steps of each.
// A global allocator needs `unsafe impl GlobalAlloc`; it only forwards to `System`.
#![allow(unsafe_code)]

mod common;
use common::*;
use newmark::{
    BoxError, DenseIntegrator, Integrator, ModalIntegrator, NewmarkParams, NewtonOptions, Nonlinearity, Output,
    Selection,
};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::ops::ControlFlow;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);
thread_local! {
    static WATCH: Cell<bool> = const { Cell::new(false) };
}
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        if WATCH.with(|w| w.get()) {
            ALLOCS.fetch_add(1, Ordering::SeqCst);
        }
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        if WATCH.with(|w| w.get()) {
            ALLOCS.fetch_add(1, Ordering::SeqCst);
        }
        unsafe { System.realloc(p, l, n) }
    }
}
#[global_allocator]
static GLOBAL: Counting = Counting;

/// Preloaded Hertzian contacts on 20 DOFs: f = kh (d0 + y)^1.5 for d0 + y > 0.
struct Contacts;
impl Nonlinearity for Contacts {
    fn dim(&self) -> usize {
        20
    }
    fn eval(&mut self, _t: f64, y: &[f64], f: &mut [f64], jac: &mut [f64]) -> Result<(), BoxError> {
        for i in 0..20 {
            let d = (1e-5 + y[i]).max(0.0);
            f[i] = 1e9 * d * d.sqrt() - 1e9 * 1e-5f64.powf(1.5);
            jac[i + 20 * i] = 1.5e9 * d.sqrt();
        }
        Ok(())
    }
}

#[test]
fn stepping_does_not_allocate() {
    let n = 300;
    let mut m = vec![vec![0.0; n]; n];
    let mut k = vec![vec![0.0; n]; n];
    let mut c = vec![vec![0.0; n]; n];
    for i in 0..n {
        m[i][i] = 1.0;
        k[i][i] = 4e6;
        c[i][i] = 10.0;
        for d in 1..4 {
            if i + d < n {
                k[i][i + d] = -5e5 / d as f64;
                k[i + d][i] = -5e5 / d as f64;
                c[i][i + d] = 20.0;
                c[i + d][i] = -20.0;
            }
        }
    }
    let rows: Vec<Vec<(usize, f64)>> = (0..20).map(|i| vec![(15 * i, 1.0), (15 * i + 7, -1.0)]).collect();
    let mut int = Integrator::new(
        &sparse(&m),
        &sparse(&c),
        &sparse(&k),
        Selection::new(n, rows).unwrap(),
        1e-5,
        NewmarkParams::hht(-0.05),
        NewtonOptions::default(),
    )
    .unwrap();
    let mut st = int.initial_state(&vec![0.0; n], &vec![0.0; n], 0.0, &vec![0.0; n], &mut Contacts).unwrap();
    let mut force = vec![0.0; n];
    let mut checksum = 0.0;
    // positive control: the counter does see an allocation
    WATCH.with(|w| w.set(true));
    let probe = std::hint::black_box(vec![1u8; 16]);
    WATCH.with(|w| w.set(false));
    assert_eq!(ALLOCS.swap(0, Ordering::SeqCst), 1);
    drop(probe);
    WATCH.with(|w| w.set(true));
    for s in 0..200 {
        force[0] = 300.0 * (1e3 * s as f64 * 1e-5).sin();
        int.step(&mut st, &force, &mut Contacts).unwrap();
    }
    let stats = int
        .run(
            &mut st,
            200,
            10,
            |t, f| f[5] = 200.0 * (2e3 * t).cos(),
            &mut Contacts,
            |s| {
                checksum += s.x[0];
                ControlFlow::Continue(())
            },
        )
        .unwrap();
    WATCH.with(|w| w.set(false));
    assert_eq!(ALLOCS.load(Ordering::SeqCst), 0, "allocations during stepping");
    assert_eq!(stats.steps, 200);
    assert!(checksum.is_finite() && stats.max_iterations >= 1);

    // the dense integrator on the same 300 coordinates, with two load patterns
    let dense = |a: &[Vec<f64>]| faer::Mat::<f64>::from_fn(n, n, |i, j| a[i][j]);
    let loads =
        faer::Mat::<f64>::from_fn(n, 2, |i, j| if (j == 0 && i == 0) || (j == 1 && i == 5) { 1.0 } else { 0.0 });
    let rows: Vec<Vec<(usize, f64)>> = (0..20).map(|i| vec![(15 * i, 1.0), (15 * i + 7, -1.0)]).collect();
    let mut dint = DenseIntegrator::new(
        dense(&m).as_ref(),
        dense(&c).as_ref(),
        dense(&k).as_ref(),
        loads.as_ref(),
        Selection::new(n, rows).unwrap(),
        1e-5,
        NewmarkParams::hht(-0.05),
        NewtonOptions::default(),
    )
    .unwrap();
    let mut st = dint.initial_state(&vec![0.0; n], &vec![0.0; n], 0.0, &[0.0, 0.0], &mut Contacts).unwrap();
    let mut u = [0.0; 2];
    WATCH.with(|w| w.set(true));
    for s in 0..200 {
        u[0] = 300.0 * (1e3 * s as f64 * 1e-5).sin();
        dint.step(&mut st, &u, &mut Contacts).unwrap();
    }
    let stats = dint
        .run(
            &mut st,
            200,
            10,
            |t, u| u[1] = 200.0 * (2e3 * t).cos(),
            &mut Contacts,
            |s| {
                checksum += s.x[0];
                ControlFlow::Continue(())
            },
        )
        .unwrap();
    WATCH.with(|w| w.set(false));
    assert_eq!(ALLOCS.load(Ordering::SeqCst), 0, "allocations during dense stepping");
    assert_eq!(stats.steps, 200);
    assert!(checksum.is_finite() && stats.max_iterations >= 1);

    // the modal integrator on the same system (average acceleration), reading two
    // coordinates through an output map at every recorded step
    let rows: Vec<Vec<(usize, f64)>> = (0..20).map(|i| vec![(15 * i, 1.0), (15 * i + 7, -1.0)]).collect();
    let mut mint = ModalIntegrator::new(
        dense(&m).as_ref(),
        dense(&c).as_ref(),
        dense(&k).as_ref(),
        loads.as_ref(),
        Selection::new(n, rows).unwrap(),
        1e-5,
        NewmarkParams::average_acceleration(),
        NewtonOptions::default(),
    )
    .unwrap();
    let map = mint.output_map(&[Output::Displacement(0), Output::Acceleration(5)]).unwrap();
    let mut out = [0.0; 2];
    let mut st = mint.initial_state(&vec![0.0; n], &vec![0.0; n], 0.0, &[0.0, 0.0], &mut Contacts).unwrap();
    WATCH.with(|w| w.set(true));
    for s in 0..200 {
        u[0] = 300.0 * (1e3 * s as f64 * 1e-5).sin();
        mint.step(&mut st, &u, &mut Contacts).unwrap();
        map.eval(&st, &mut out);
        checksum += out[0] + out[1];
    }
    let stats = mint
        .run(
            &mut st,
            200,
            10,
            |t, u| u[1] = 200.0 * (2e3 * t).cos(),
            &mut Contacts,
            |s| {
                map.eval(s, &mut out);
                checksum += out[0];
                ControlFlow::Continue(())
            },
        )
        .unwrap();
    WATCH.with(|w| w.set(false));
    assert_eq!(ALLOCS.load(Ordering::SeqCst), 0, "allocations during modal stepping");
    assert_eq!(stats.steps, 200);
    assert!(checksum.is_finite() && stats.max_iterations >= 1);
}
