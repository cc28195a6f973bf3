//! Reference cases with independent solutions, shared by the crate's tests, the
//! validation report and the benchmarks, so that each case is written once.
//!
//! * Closed forms of the single-DOF oscillator (1 Hz, unit mass): the exact response
//!   to a harmonic force ([`sdof_exact`]) and the exact discrete solution of the
//!   average-acceleration rule ([`sdof_trapezoidal`]).
//! * Systems whose reference is a fine-step classical Runge-Kutta solution ([`rk4`]) of
//!   the first-order form: the damped gyroscopic 4-DOF chain ([`chain`]), the Duffing
//!   link ([`duffing`]) and the Hertzian contact that loses contact ([`hertz`]).
//! * The plumbing to run the integrator on small dense systems ([`DenseSystem`],
//!   [`integrate`]) and to measure a convergence order ([`orders`]).
//!
//! SI units throughout: kg, N/m, N s/m, s, m.
//!
//! ```
//! use newmark::testing::{integrate, sdof, sdof_exact};
//! use newmark::{NewmarkParams, NoNonlinearity, Selection};
//! // 1 Hz, 5 % damped, from x = 1 mm: 200 steps of 5 ms against the closed form
//! let st = integrate(&sdof(0.05), Selection::empty(1), &mut NoNonlinearity, 5e-3, 200,
//!     NewmarkParams::average_acceleration(), &[1e-3], &[0.0], |_t, f| f[0] = 0.0).unwrap();
//! let err = st.iter().map(|s| (s.x[0] - sdof_exact(0.05, 0.0, 0.0, 1e-3, 0.0, s.t)).abs()).fold(0.0, f64::max);
//! // phase error (w dt)^2 / 12 * w t = 5e-4 rad after 1 s: at most 5e-7 m on 1 mm
//! assert!(err < 1e-6, "{err}");
//! ```

use std::f64::consts::PI;
use std::ops::ControlFlow;

use faer::sparse::{SparseColMat, Triplet};

use crate::{BoxError, Integrator, NewmarkError, NewmarkParams, NewtonOptions, Nonlinearity, Selection, State};

/// A linear system `M x'' + C x' + K x` given by dense row-major `n x n` matrices.
#[derive(Debug, Clone, PartialEq)]
pub struct DenseSystem {
    /// Mass matrix (kg).
    pub m: Vec<Vec<f64>>,
    /// Damping matrix (N s/m), any skew part included.
    pub c: Vec<Vec<f64>>,
    /// Stiffness matrix (N/m).
    pub k: Vec<Vec<f64>>,
}

/// Sparse matrix of a dense row-major `n x n` array (zeros dropped).
///
/// # Panics
/// If the rows are not all of length `n`.
pub fn sparse(a: &[Vec<f64>]) -> SparseColMat<usize, f64> {
    let n = a.len();
    let t: Vec<_> = (0..n)
        .flat_map(|i| (0..n).filter(move |&j| a[i][j] != 0.0).map(move |j| Triplet::new(i, j, a[i][j])))
        .collect();
    SparseColMat::try_new_from_triplets(n, n, &t).expect("a square matrix has valid triplets")
}

/// Dense `A x` (row-major `A`).
pub fn matvec(a: &[Vec<f64>], x: &[f64]) -> Vec<f64> {
    a.iter().map(|r| r.iter().zip(x).map(|(p, q)| p * q).sum()).collect()
}

/// The Newton options of the reference runs: relative tolerance 1e-13 on the condensed
/// residual (a few ulps of the displacements), no absolute floor, 50 iterations.
pub const REFERENCE_NEWTON: NewtonOptions = NewtonOptions { tol: 1e-13, abs_tol: 1e-300, max_iter: 50 };

/// Integrates `sys` with the nonlinearity `nl` on `sel` for `n_steps` steps of `dt`
/// (s) from `(x0, v0)` (m, m/s) under the force `force(t, f)` (N), with
/// [`REFERENCE_NEWTON`]; returns every state, the initial one included.
pub fn integrate<N: Nonlinearity>(
    sys: &DenseSystem,
    sel: Selection,
    nl: &mut N,
    dt: f64,
    n_steps: usize,
    params: NewmarkParams,
    x0: &[f64],
    v0: &[f64],
    mut force: impl FnMut(f64, &mut [f64]),
) -> Result<Vec<State>, NewmarkError> {
    let mut int =
        Integrator::new(&sparse(&sys.m), &sparse(&sys.c), &sparse(&sys.k), sel, dt, params, REFERENCE_NEWTON)?;
    let mut f0 = vec![0.0; x0.len()];
    force(0.0, &mut f0);
    let mut st = int.initial_state(x0, v0, 0.0, &f0, nl)?;
    let mut out = vec![st.clone()];
    int.run(&mut st, n_steps, 1, force, nl, |s| {
        out.push(s.clone());
        ControlFlow::Continue(())
    })?;
    Ok(out)
}

/// Classical fourth-order Runge-Kutta on `z' = g(t, z)` from `z0` at `t = 0` with step
/// `h` (s); returns the states at `t = k * every * h`, `k = 0..=n_out`.
pub fn rk4(
    mut g: impl FnMut(f64, &[f64], &mut [f64]),
    z0: &[f64],
    h: f64,
    every: usize,
    n_out: usize,
) -> Vec<Vec<f64>> {
    let d = z0.len();
    let mut z = z0.to_vec();
    let mut k = vec![vec![0.0; d]; 4];
    let mut tmp = vec![0.0; d];
    let mut out = vec![z.clone()];
    let mut step = 0usize;
    for _ in 0..n_out {
        for _ in 0..every {
            let t = step as f64 * h;
            g(t, &z, &mut k[0]);
            for (s, c) in [(1usize, 0.5), (2, 0.5), (3, 1.0)] {
                for i in 0..d {
                    tmp[i] = z[i] + c * h * k[s - 1][i];
                }
                let (t_s, ks) = (t + c * h, &mut k[s]);
                g(t_s, &tmp, ks);
            }
            for i in 0..d {
                z[i] += h / 6.0 * (k[0][i] + 2.0 * k[1][i] + 2.0 * k[2][i] + k[3][i]);
            }
            step += 1;
        }
        out.push(z.clone());
    }
    out
}

/// Observed convergence orders `log2(e_0 / e_1)`, `log2(e_1 / e_2)` from the errors at
/// step sizes `h`, `h/2`, `h/4`.
pub fn orders(e: [f64; 3]) -> [f64; 2] {
    [(e[0] / e[1]).log2(), (e[1] / e[2]).log2()]
}

/// Natural circular frequency of the reference oscillator (rad/s): 1 Hz.
pub const SDOF_OMEGA: f64 = 2.0 * PI;

/// The reference oscillator: 1 kg, 1 Hz, damping ratio `zeta`.
pub fn sdof(zeta: f64) -> DenseSystem {
    DenseSystem { m: vec![vec![1.0]], c: vec![vec![2.0 * zeta * SDOF_OMEGA]], k: vec![vec![SDOF_OMEGA * SDOF_OMEGA]] }
}

/// Exact response (m) at `t` (s) of `x'' + 2 zeta w x' + w^2 x = F0 sin(W t)`
/// (`w` = [`SDOF_OMEGA`], unit mass, `f0` in N, `big_w` in rad/s, `zeta < 1`) from
/// `x(0) = x0` (m), `x'(0) = v0` (m/s): the steady state plus the decaying transient.
pub fn sdof_exact(zeta: f64, f0: f64, big_w: f64, x0: f64, v0: f64, t: f64) -> f64 {
    let w = SDOF_OMEGA;
    let wd = w * (1.0 - zeta * zeta).sqrt();
    // particular solution p sin(W t) + q cos(W t)
    let (re, im) = (w * w - big_w * big_w, 2.0 * zeta * w * big_w);
    let den = re * re + im * im;
    let (p, q) = (f0 * re / den, -f0 * im / den);
    let xp0 = q;
    let (c1, vh0) = (x0 - xp0, v0 - p * big_w);
    let c2 = (vh0 + zeta * w * c1) / wd;
    (-zeta * w * t).exp() * (c1 * (wd * t).cos() + c2 * (wd * t).sin()) + p * (big_w * t).sin() + q * (big_w * t).cos()
}

/// Exact discrete solution (m) of the average-acceleration rule on the undamped,
/// unforced [`sdof`] after `n` steps of `dt` (s) from `(x0, v0)` (m, m/s): the rule is
/// the Cayley transform of the flow, a rotation of `(x, v/w)` by `theta` with
/// `tan(theta/2) = w dt/2`, so `x_n = x0 cos(n theta) + (v0/w) sin(n theta)`.
pub fn sdof_trapezoidal(dt: f64, x0: f64, v0: f64, n: usize) -> f64 {
    let theta = 2.0 * (SDOF_OMEGA * dt / 2.0).atan();
    x0 * (n as f64 * theta).cos() + v0 / SDOF_OMEGA * (n as f64 * theta).sin()
}

/// Largest `|x_n - x(t_n)|` (m) of [`sdof`] over 2 s with steps of `dt` against
/// [`sdof_exact`] (same arguments).
pub fn sdof_max_error(
    zeta: f64,
    f0: f64,
    big_w: f64,
    x0: f64,
    v0: f64,
    dt: f64,
    params: NewmarkParams,
) -> Result<f64, NewmarkError> {
    let n = (2.0 / dt).round() as usize;
    let st = integrate(
        &sdof(zeta),
        Selection::empty(1),
        &mut crate::NoNonlinearity,
        dt,
        n,
        params,
        &[x0],
        &[v0],
        |t, f| f[0] = f0 * (big_w * t).sin(),
    )?;
    Ok(st.iter().map(|s| (s.x[0] - sdof_exact(zeta, f0, big_w, x0, v0, s.t)).abs()).fold(0.0, f64::max))
}

/// 4-DOF spring chain between two walls (masses 1, 2, 1.5, 1 kg; springs 1e4, 2e4,
/// 1.5e4, 1e4, 5e3 N/m), Rayleigh damping `C = a M + b K` (`rayleigh = (a, b)`, 1/s and
/// s) plus a skew gyroscopic-like coupling `gyro` (N s/m) of the DOF pairs (0, 1) and
/// (2, 3) (half of it on the second pair). Highest mode about 200 rad/s.
pub fn chain(rayleigh: (f64, f64), gyro: f64) -> DenseSystem {
    let masses = [1.0, 2.0, 1.5, 1.0];
    let springs = [1.0e4, 2.0e4, 1.5e4, 1.0e4, 5.0e3];
    let n = 4;
    let (mut m, mut k, mut c) = (vec![vec![0.0; n]; n], vec![vec![0.0; n]; n], vec![vec![0.0; n]; n]);
    for i in 0..n {
        m[i][i] = masses[i];
        k[i][i] = springs[i] + springs[i + 1];
        if i + 1 < n {
            k[i][i + 1] = -springs[i + 1];
            k[i + 1][i] = -springs[i + 1];
        }
    }
    if rayleigh != (0.0, 0.0) {
        for i in 0..n {
            for j in 0..n {
                c[i][j] = rayleigh.0 * m[i][j] + rayleigh.1 * k[i][j];
            }
        }
    }
    c[0][1] += gyro;
    c[1][0] -= gyro;
    c[2][3] += 0.5 * gyro;
    c[3][2] -= 0.5 * gyro;
    DenseSystem { m, c, k }
}

/// Initial displacements (m) and velocities (m/s) of the [`chain`] runs.
pub const CHAIN_X0: [f64; 4] = [1e-3, 0.0, -5e-4, 2e-4];
/// See [`CHAIN_X0`].
pub const CHAIN_V0: [f64; 4] = [0.0, 0.1, 0.0, -0.05];

/// Two harmonic forces (N) on the [`chain`]: 50 N at 23 rad/s on DOF 0, 20 N at
/// 71 rad/s on DOF 2.
pub fn chain_force(t: f64, f: &mut [f64]) {
    f[0] = 50.0 * (23.0 * t).sin();
    f[2] = 20.0 * (71.0 * t).cos();
}

/// RK4 reference (h = dt/64) of a [`chain`] `sys` (diagonal mass) under
/// [`chain_force`] from `(x0, v0)`: `[x; v]` at `t = k dt`, `k = 0..=n_steps`. With
/// `w h <= 0.003` its error, ~`(w h)^4`, is far below any Newmark error.
pub fn chain_reference(sys: &DenseSystem, x0: &[f64], v0: &[f64], dt: f64, n_steps: usize) -> Vec<Vec<f64>> {
    let n = x0.len();
    let minv_diag: Vec<f64> = (0..n).map(|i| 1.0 / sys.m[i][i]).collect();
    let z0: Vec<f64> = x0.iter().chain(v0).copied().collect();
    rk4(
        |t, z, dz| {
            let mut f = vec![0.0; n];
            chain_force(t, &mut f);
            let (cv, kx) = (matvec(&sys.c, &z[n..]), matvec(&sys.k, &z[..n]));
            for i in 0..n {
                dz[i] = z[n + i];
                dz[n + i] = (f[i] - cv[i] - kx[i]) * minv_diag[i];
            }
        },
        &z0,
        dt / 64.0,
        64,
        n_steps,
    )
}

/// Cubic spring `f = k1 y + k3 y^3` (N, `y` in m) on one relative DOF.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Duffing {
    /// Linear stiffness (N/m).
    pub k1: f64,
    /// Cubic stiffness (N/m^3).
    pub k3: f64,
}

impl Nonlinearity for Duffing {
    fn dim(&self) -> usize {
        1
    }
    fn eval(&mut self, _t: f64, y: &[f64], f: &mut [f64], jac: &mut [f64]) -> Result<(), BoxError> {
        f[0] = self.k1 * y[0] + self.k3 * y[0].powi(3);
        jac[0] = self.k1 + 3.0 * self.k3 * y[0] * y[0];
        Ok(())
    }
}

/// A shaft (1 kg, 1e4 N/m to ground, 2 N s/m) linked by a [`Duffing`] spring
/// (2e4 N/m, 2e10 N/m^3: the cubic force equals the linear one at 1 mm) to a housing
/// (2 kg, 5e4 N/m, 4 N s/m); the spring acts on `y = x0 - x1`.
pub fn duffing() -> (DenseSystem, Selection, Duffing) {
    let sys = DenseSystem {
        m: vec![vec![1.0, 0.0], vec![0.0, 2.0]],
        c: vec![vec![2.0, 0.0], vec![0.0, 4.0]],
        k: vec![vec![1.0e4, 0.0], vec![0.0, 5.0e4]],
    };
    let sel = Selection::new(2, vec![vec![(0, 1.0), (1, -1.0)]]).expect("two DOFs, one row");
    (sys, sel, Duffing { k1: 2.0e4, k3: 2.0e10 })
}

/// Initial displacements (m) of the [`duffing`] runs (from rest).
pub const DUFFING_X0: [f64; 2] = [1.5e-3, -2e-4];

/// 40 N at 60 rad/s on the shaft of [`duffing`].
pub fn duffing_force(t: f64, f: &mut [f64]) {
    f[0] = 40.0 * (60.0 * t).sin();
}

/// RK4 reference (h = dt/64) of [`duffing`] under [`duffing_force`] from `(x0, v0)`:
/// `[x0, x1, v0, v1]` at `t = k dt`, `k = 0..=n_steps`.
pub fn duffing_reference(dt: f64, n_steps: usize, x0: &[f64; 2], v0: &[f64; 2]) -> Vec<Vec<f64>> {
    let (_, _, d) = duffing();
    rk4(
        |t, z, dz| {
            let mut f = [0.0; 2];
            duffing_force(t, &mut f);
            let y = z[0] - z[1];
            let fnl = d.k1 * y + d.k3 * y.powi(3);
            dz[0] = z[2];
            dz[1] = z[3];
            dz[2] = f[0] - fnl - 2.0 * z[2] - 1.0e4 * z[0];
            dz[3] = (fnl - 4.0 * z[3] - 5.0e4 * z[1]) / 2.0;
        },
        &[x0[0], x0[1], v0[0], v0[1]],
        dt / 64.0,
        64,
        n_steps,
    )
}

/// Hertzian contact `f = kh max(y, 0)^1.5` (N, `y` in m): no force, and no stiffness,
/// once the contact opens.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hertz {
    /// Contact constant (N/m^1.5).
    pub kh: f64,
}

impl Nonlinearity for Hertz {
    fn dim(&self) -> usize {
        1
    }
    fn eval(&mut self, _t: f64, y: &[f64], f: &mut [f64], jac: &mut [f64]) -> Result<(), BoxError> {
        let d = y[0].max(0.0);
        f[0] = self.kh * d * d.sqrt();
        jac[0] = 1.5 * self.kh * d.sqrt();
        Ok(())
    }
}

/// 1 kg on a [`Hertz`] contact (1e9 N/m^1.5) with a soft 1e4 N/m spring and 5 N s/m,
/// preloaded by 100 N (static deflection [`hertz_static_deflection`], 21.5 um,
/// linearised 420 Hz) and shaken by 150 N at 100 Hz ([`hertz_force`]): the contact opens
/// during part of every cycle.
pub fn hertz() -> (DenseSystem, Selection, Hertz) {
    let sys = DenseSystem { m: vec![vec![1.0]], c: vec![vec![5.0]], k: vec![vec![1.0e4]] };
    (sys, Selection::new(1, vec![vec![(0, 1.0)]]).expect("one DOF, one row"), Hertz { kh: 1e9 })
}

/// Deflection (m) of the [`hertz`] contact under its 100 N preload alone.
pub fn hertz_static_deflection() -> f64 {
    (100.0f64 / 1e9).powf(2.0 / 3.0)
}

/// 100 N preload plus 150 N at 100 Hz on [`hertz`].
pub fn hertz_force(t: f64, f: &mut [f64]) {
    f[0] = 100.0 + 150.0 * (2.0 * PI * 100.0 * t).sin();
}

/// RK4 reference (h = dt/100) of [`hertz`] under [`hertz_force`] from rest at the
/// static deflection: `[x, v]` at `t = k dt`, `k = 0..=n_steps`. With `w h = 1.3e-4`
/// at dt = 5 us its smooth-part error is ~1e-14, and the kink of `y^1.5` at contact
/// onset costs it far less than the Newmark step.
pub fn hertz_reference(dt: f64, n_steps: usize) -> Vec<Vec<f64>> {
    rk4(
        |t, z, dz| {
            let mut f = [0.0];
            hertz_force(t, &mut f);
            let d = z[0].max(0.0);
            dz[0] = z[1];
            dz[1] = f[0] - 5.0 * z[1] - 1.0e4 * z[0] - 1e9 * d * d.sqrt();
        },
        &[hertz_static_deflection(), 0.0],
        dt / 100.0,
        100,
        n_steps,
    )
}
