//! `Bearing::evaluate` does not allocate: a counting global allocator (the only test in
//! this binary) watches evaluations of the B7010C, healthy and with defects on both
//! races, cold (the first call on a fresh state, and after `reset`) and warm, and one
//! solved by the bracketed fallback. The state and the output are the caller's,
//! allocated once by `Bearing::new_state` and `BearingOutput::new`.
// A global allocator needs `unsafe impl GlobalAlloc`; it only forwards to `System`.
#![allow(unsafe_code)]

use bearing_jones::testing::b7010c;
use bearing_jones::{Bearing, BearingOutput, Defect, OperatingPoint, Race, RaceControl};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::f64::consts::PI;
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

/// Allocations made by `f` on this thread.
fn allocations(f: impl FnOnce()) -> usize {
    ALLOCS.store(0, Ordering::SeqCst);
    WATCH.with(|w| w.set(true));
    f();
    WATCH.with(|w| w.set(false));
    ALLOCS.load(Ordering::SeqCst)
}

#[test]
fn evaluate_does_not_allocate() {
    // positive control: the counter does see an allocation
    assert_eq!(allocations(|| drop(std::hint::black_box(vec![1u8; 16]))), 1);

    let b = Bearing::new(&b7010c(), 1.0, RaceControl::Both).unwrap();
    let r_o = b.race_radius(Race::Outer);
    let outer = Defect { race: Race::Outer, position: -0.5e-3 / r_o, length: 1e-3, depth: 0.5e-3 };
    let inner = Defect { race: Race::Inner, position: 0.2, length: 1e-3, depth: 0.5e-3 };
    let w = 12000.0 * PI / 30.0;
    let wc = b.kinematics().cage_speed(w, 0.0);
    for defects in [&[][..], &[outer][..], &[outer, inner][..]] {
        let mut st = b.new_state();
        let mut out = BearingOutput::new(&b);
        let mut iterations = 0;
        let n = allocations(|| {
            // cold: the first call on the fresh state, a ball of 1 mm outer defect
            // (at +y) in its middle
            let op = OperatingPoint { shaft_speed: w, cage_angle: 0.0, shaft_angle: 0.0 };
            b.evaluate(&[10e-6, 1e-6, 0.0, 0.0, 0.0], &op, defects, &mut st, &mut out).unwrap();
            iterations += st.iterations;
            // warm: 400 time steps of 10 us, cage and shaft turning, the ring whirling
            for k in 1..=400 {
                let t = k as f64 * 10e-6;
                let op = OperatingPoint { shaft_speed: w, cage_angle: wc * t, shaft_angle: w * t };
                let d = [10e-6, 1e-6 * (w * t).cos(), 1e-6 * (w * t).sin(), 0.0, 0.0];
                b.evaluate(&d, &op, defects, &mut st, &mut out).unwrap();
                iterations += st.iterations;
            }
            // cold again
            st.reset();
            b.evaluate(&[12e-6, 0.0, 2e-6, 1e-5, 0.0], &OperatingPoint::default(), defects, &mut st, &mut out).unwrap();
        });
        assert_eq!(n, 0, "{} defects: allocations during evaluate", defects.len());
        assert!(iterations > 400 * 21 && out.force[0] > 0.0);
    }
    // the bracketed fallback: rings at zero-load contact at 1 rpm, each ball held only
    // by its centrifugal force (Newton creeps there)
    let mut st = b.new_state();
    let mut out = BearingOutput::new(&b);
    let op = OperatingPoint { shaft_speed: PI / 30.0, cage_angle: 0.0, shaft_angle: 0.0 };
    let n = allocations(|| b.evaluate(&[0.0; 5], &op, &[], &mut st, &mut out).unwrap());
    assert_eq!(n, 0, "allocations in the bracketed fallback");
    // the fallback did run: more iterations than Newton's two attempts (at most 60
    // each) can spend on 21 balls
    assert!(st.iterations > 21 * 2 * 60, "{} iterations", st.iterations);
    assert!(out.force[0] > 0.0);
}
