//! FFT plans from planners kept per thread: a plan (and the tables and sub-plans it
//! holds) is made once per length and direction on each thread and reused by every later
//! analysis of that length (a sweep's cases, the bands of one record, the segments of a
//! spectrum). A planner returns the same algorithm for a length whatever it planned
//! before, so the results do not depend on the cache.

use std::cell::RefCell;
use std::sync::Arc;

use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};
use rustfft::{Fft, FftPlanner};

thread_local! {
    static REAL: RefCell<RealFftPlanner<f64>> = RefCell::new(RealFftPlanner::new());
    static COMPLEX: RefCell<FftPlanner<f64>> = RefCell::new(FftPlanner::new());
}

/// The forward real FFT of length `n`.
pub(crate) fn real_forward(n: usize) -> Arc<dyn RealToComplex<f64>> {
    REAL.with(|p| p.borrow_mut().plan_fft_forward(n))
}

/// The inverse real FFT of length `n`.
pub(crate) fn real_inverse(n: usize) -> Arc<dyn ComplexToReal<f64>> {
    REAL.with(|p| p.borrow_mut().plan_fft_inverse(n))
}

/// The forward complex FFT of length `n`.
pub(crate) fn forward(n: usize) -> Arc<dyn Fft<f64>> {
    COMPLEX.with(|p| p.borrow_mut().plan_fft_forward(n))
}

/// The inverse complex FFT of length `n`.
pub(crate) fn inverse(n: usize) -> Arc<dyn Fft<f64>> {
    COMPLEX.with(|p| p.borrow_mut().plan_fft_inverse(n))
}
