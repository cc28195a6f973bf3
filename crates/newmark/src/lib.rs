//! Implicit Newmark-beta / HHT-alpha time integration of
//!
//! ```text
//! M x'' + C x' + K x + T^T f(T x, t) = F(t)
//! ```
//!
//! for large sparse linear parts (`M`, `C`, `K`: n x n, `C` and `K` possibly
//! non-symmetric, e.g. with a skew gyroscopic term) and a small nonlinear part acting on
//! `m << n` DOFs `y = T x` (e.g. 5 relative DOFs per bearing), with an exact Newton
//! solve of the nonlinear part at the cost of one back-substitution per step.
//!
//! # Algorithm
//!
//! With `a0 = 1/(beta dt^2)`, `a1 = gamma/(beta dt)` and the HHT weight `s = 1 + alpha`
//! (alpha in [-1/3, 0]; `s = 1` for plain Newmark), the HHT-alpha equation at
//! `t_{n+1}`,
//!
//! ```text
//! M a_{n+1} + s (C v_{n+1} + K x_{n+1} + T^T f_{n+1}) - alpha (C v_n + K x_n + T^T f_n)
//!     = s F_{n+1} - alpha F_n,
//! ```
//!
//! with the Newmark relations for `v_{n+1}`, `a_{n+1}`, becomes
//! `K_hat x_{n+1} + s T^T f(T x_{n+1}) = F_hat` with
//! `K_hat = a0 M + s a1 C + s K` (constant) and `F_hat` built from the previous state.
//!
//! * Once per run ([`Integrator::new`]): sparse LU of `K_hat`, `A = K_hat^{-1} T^T`
//!   (m solves) and the condensed compliance `S = T A` (m x m, dense).
//! * Each step ([`Integrator::step`]): `x0 = K_hat^{-1} F_hat` (one solve), `y0 = T x0`;
//!   Newton on `r(y) = y + s S f(y) - y0 = 0` with Jacobian `I + s S J(y)` (m x m dense
//!   LU), started from the predictor linearised at the previous step and globalised by a
//!   backtracking line search on `||r||`; then `x = x0 - s A f(y)` and the Newmark
//!   updates of `a`, `v`. This is full Newton on the whole system, condensed exactly.
//!   Converged when `||r|| <= tol ||y0|| + abs_tol` ([`NewtonOptions`]).
//!
//! # Invariants
//!
//! * `K_hat` is factorised once per [`Integrator`] (per step size and speed); nothing is
//!   refactorised during a run.
//! * [`Integrator::step`] and [`Integrator::run`] do not allocate: every buffer lives in
//!   the integrator (the closures passed to `run` and the [`Nonlinearity`] are the
//!   caller's business).
//! * Deterministic: all faer calls are sequential (`Par::Seq`), so results are
//!   bit-identical run to run and independent of the thread count.
//! * A failed step (non-convergence, NaN, error from the nonlinearity) returns a
//!   [`NewmarkError`] naming the time, and leaves the [`State`] at the last accepted step.
//!
//! # Example
//!
//! ```
//! use faer::sparse::{SparseColMat, Triplet};
//! use newmark::{Integrator, NewmarkParams, NewtonOptions, NoNonlinearity, Selection};
//! // SDOF: m = 1 kg, k = 4 pi^2 N/m (1 Hz), free vibration from x = 1 mm
//! let one = |v: f64| SparseColMat::<usize, f64>::try_new_from_triplets(1, 1, &[Triplet::new(0, 0, v)]).unwrap();
//! let (m, c, k) = (one(1.0), one(0.0), one(4.0 * std::f64::consts::PI.powi(2)));
//! let mut int = Integrator::new(&m, &c, &k, Selection::empty(1), 1e-3, NewmarkParams::average_acceleration(),
//!     NewtonOptions::default()).unwrap();
//! let mut st = int.initial_state(&[1e-3], &[0.0], 0.0, &[0.0], &mut NoNonlinearity).unwrap();
//! int.run(&mut st, 1000, 1000, |_t, f| f[0] = 0.0, &mut NoNonlinearity, |_s| std::ops::ControlFlow::Continue(())).unwrap();
//! // one period later; the period elongation (w dt)^2/12 = 3.3e-6 shifts the phase by
//! // 2e-5 rad, which at the crest changes x by about 1e-3 * (2e-5)^2 / 2 = 2e-13 m
//! assert!((st.x[0] - 1e-3).abs() < 1e-12);
//! ```
#![warn(missing_docs)]

mod condensed;
mod dense;
mod dense_integrator;
mod error;
mod integrator;
mod modal;
mod nonlinearity;
mod params;
mod selection;
mod sparse;
pub mod testing;

pub use condensed::NewtonHistory;
pub use dense_integrator::DenseIntegrator;
pub use error::NewmarkError;
pub use integrator::{Integrator, RunStats, State, StepInfo};
pub use modal::{DECOUPLING_TOL, MAX_CONDITION, ModalIntegrator, ModalState, Output, OutputMap, coupled_parts};
pub use nonlinearity::{BoxError, NoNonlinearity, Nonlinearity};
pub use params::{NewmarkParams, NewtonOptions};
pub use selection::Selection;
