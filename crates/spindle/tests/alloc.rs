//! A whole `Simulation::step` of the paper's outer-race case, on the reduced-order model
//! (modal recurrence and dense step map) and on the full one (540 DOFs, four Jones
//! bearings with centrifugal and gyroscopic terms, a raceway defect, the unbalance, the
//! recorded columns) allocates nothing: a counting global allocator (the only test in
//! this binary) watches 300 steps after a few warm-up ones. The output table is
//! allocated once, at its final size, when the simulation is prepared.
// A global allocator needs `unsafe impl GlobalAlloc`; it only forwards to `System`.
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

use spindle_dynamics::catalogue::Catalogue;
use spindle_dynamics::simulate::{CaseSpec, ReducedStep, RunOptions, Simulation};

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

#[test]
fn a_simulation_step_does_not_allocate() {
    // the reduced-order model (the default: the modal recurrence; and the dense step
    // map) and the full model
    for (full, reduced_step) in [(false, ReducedStep::Modal), (false, ReducedStep::StepMap), (true, ReducedStep::Auto)]
    {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/cases/outer-1mm.toml");
        let case = CaseSpec::load(&path).unwrap();
        // 400 steps of 10 us. The case starts ball 0 at the defect's leading edge (both at
        // azimuth 0); the cage turns at about 43 rad/s, so the ball takes about 0.6 ms (60
        // steps) to cross the 1 mm defect (0.027 rad of the outer race): the watched steps
        // include steps with a ball in the defect and steps without.
        let opts = RunOptions { duration: Some(400e-5), full, reduced_step, ..Default::default() };
        let mut sim = Simulation::new(&case, &path, &Catalogue::builtin(), &opts).unwrap();
        let step = sim.summary().reduced_basis.as_ref().map(|b| b.step);
        let expected = if reduced_step == ReducedStep::StepMap { "step map" } else { "modal" };
        assert_eq!(step, (!full).then_some(expected));
        for _ in 0..20 {
            sim.step().unwrap();
        }
        ALLOCS.store(0, Ordering::SeqCst);
        WATCH.with(|w| w.set(true));
        let mut iterations = 0;
        for _ in 0..300 {
            iterations += sim.step().unwrap().iterations;
        }
        WATCH.with(|w| w.set(false));
        assert!(iterations >= 300, "full = {full}, {reduced_step:?}: Newton ran: {iterations} iterations");
        assert_eq!(ALLOCS.load(Ordering::SeqCst), 0, "full = {full}, {reduced_step:?}: allocations during 300 steps");
    }
}
