//! Linear multi-DOF systems: comparison with an independent state-space RK4 reference,
//! discrete energy conservation, and the condensation of a linear "nonlinearity".

mod common;
use common::*;
use newmark::testing::{CHAIN_V0, CHAIN_X0, chain, chain_force as force, chain_reference as reference};
use newmark::{BoxError, NewmarkParams, NoNonlinearity, Nonlinearity, Selection};

#[test]
fn chain_with_rayleigh_and_gyroscopic_damping_matches_state_space_reference() {
    let sys = chain((0.5, 1e-5), 30.0);
    let (x0, v0) = (CHAIN_X0, CHAIN_V0);
    let t_end: f64 = 0.5;
    for params in [NewmarkParams::average_acceleration(), NewmarkParams::hht(-0.05)] {
        let mut errs = [0.0; 3];
        for (e, dt) in errs.iter_mut().zip([1e-3, 5e-4, 2.5e-4]) {
            let ns = (t_end / dt).round() as usize;
            let num = integrate(&sys, Selection::empty(4), &mut NoNonlinearity, dt, ns, params, &x0, &v0, force);
            let refz = reference(&sys, &x0, &v0, dt, ns);
            let scale = refz.iter().flat_map(|z| z[..4].iter()).fold(0.0f64, |s, v| s.max(v.abs()));
            *e =
                num.iter().zip(&refz).flat_map(|(s, z)| (0..4).map(move |i| (s.x[i] - z[i]).abs())).fold(0.0, f64::max)
                    / scale;
        }
        let p = orders(errs);
        // highest mode ~ 200 rad/s: w dt <= 0.2, the O(dt^4) correction to the O(dt^2)
        // error is ~ (w dt)^2/12 < 0.4 % and moves the observed order by < 0.01; RK4 with
        // h = dt/64 has error ~ (w h)^4 ~ 1e-10, far below the Newmark error (~1e-3).
        for pi in p {
            assert!((1.9..=2.1).contains(&pi), "{params:?}: errors {errs:?}, orders {p:?}");
        }
        // at dt = 0.25 ms the phase error (w dt)^2/12 * w t ~ 4e-4 relative bounds the error
        assert!(errs[2] < 2e-3, "{params:?}: errors {errs:?}");
    }
}

fn energy(sys: &Linear, x: &[f64], v: &[f64]) -> f64 {
    let mv = matvec(&sys.m, v);
    let kx = matvec(&sys.k, x);
    0.5 * v.iter().zip(&mv).map(|(a, b)| a * b).sum::<f64>() + 0.5 * x.iter().zip(&kx).map(|(a, b)| a * b).sum::<f64>()
}

#[test]
fn average_acceleration_conserves_discrete_energy_with_and_without_gyroscopic_term() {
    // With gamma = 1/2, beta = 1/4 Newmark is the trapezoidal rule on (x, v), i.e. the
    // Cayley transform of the linear flow: it conserves every quadratic invariant,
    // here E = v'Mv/2 + x'Kx/2 (the skew term does no work).
    for gyro in [0.0, 300.0] {
        let sys = chain((0.0, 0.0), gyro);
        let (x0, v0) = (CHAIN_X0, CHAIN_V0);
        let states = integrate(
            &sys,
            Selection::empty(4),
            &mut NoNonlinearity,
            2e-3,
            10_000,
            NewmarkParams::average_acceleration(),
            &x0,
            &v0,
            |_, f| f.iter_mut().for_each(|q| *q = 0.0),
        );
        let e0 = energy(&sys, &x0, &v0);
        let drift = states.iter().map(|s| (energy(&sys, &s.x, &s.v) - e0).abs() / e0).fold(0.0, f64::max);
        // round-off: ~1e-14 per step in E, random walk over 1e4 steps -> ~1e-12
        assert!(drift < 1e-11, "gyro {gyro}: relative energy drift {drift:e}");
        // and HHT dissipates (sanity of the measure): energy strictly decreases
        let hht = integrate(
            &sys,
            Selection::empty(4),
            &mut NoNonlinearity,
            2e-3,
            2000,
            NewmarkParams::hht(-0.3),
            &x0,
            &v0,
            |_, f| f.iter_mut().for_each(|q| *q = 0.0),
        );
        let e_end = energy(&sys, &hht.last().unwrap().x, &hht.last().unwrap().v);
        assert!(e_end < 0.99 * e0, "HHT should dissipate: {e_end} vs {e0}");
    }
}

/// f = K_b y: a linear spring passed through the nonlinear interface.
struct LinearSpring {
    kb: Vec<f64>, // column-major m x m
    m: usize,
}
impl Nonlinearity for LinearSpring {
    fn dim(&self) -> usize {
        self.m
    }
    fn eval(&mut self, _t: f64, y: &[f64], f: &mut [f64], jac: &mut [f64]) -> Result<(), BoxError> {
        for i in 0..self.m {
            f[i] = (0..self.m).map(|j| self.kb[i + j * self.m] * y[j]).sum();
        }
        jac.copy_from_slice(&self.kb);
        Ok(())
    }
}

#[test]
fn linear_force_through_the_condensation_equals_the_assembled_linear_system() {
    // y0 = x1 - x3, y1 = x2 (ground); K_b non-symmetric 2 x 2
    let base = chain((0.5, 1e-5), 30.0);
    let rows = vec![vec![(1, 1.0), (3, -1.0)], vec![(2, 1.0)]];
    let kb = [8e3, -1e3, 2e3, 5e3]; // column-major
    let t = [[0.0, 1.0, 0.0, -1.0], [0.0, 0.0, 1.0, 0.0]];
    let mut assembled = base.clone();
    for p in 0..4 {
        for q in 0..4 {
            let mut s = 0.0;
            for i in 0..2 {
                for j in 0..2 {
                    s += t[i][p] * kb[i + j * 2] * t[j][q];
                }
            }
            assembled.k[p][q] += s;
        }
    }
    let (x0, v0) = (CHAIN_X0, CHAIN_V0);
    for params in [NewmarkParams::average_acceleration(), NewmarkParams::hht(-0.3)] {
        let mut nl = LinearSpring { kb: kb.to_vec(), m: 2 };
        let a = integrate(&base, Selection::new(4, rows.clone()).unwrap(), &mut nl, 1e-3, 500, params, &x0, &v0, force);
        let b = integrate(&assembled, Selection::empty(4), &mut NoNonlinearity, 1e-3, 500, params, &x0, &v0, force);
        let scale = b.iter().flat_map(|s| s.x.iter()).fold(0.0f64, |s, v| s.max(v.abs()));
        let diff = a.iter().zip(&b).flat_map(|(p, q)| (0..4).map(move |i| (p.x[i] - q.x[i]).abs())).fold(0.0, f64::max);
        // the two are the same linear recurrence evaluated in different orders: they differ
        // by round-off (the Newton tolerance 1e-13 is reached in one iteration)
        assert!(diff <= 1e-11 * scale, "{params:?}: max difference {diff:e} (scale {scale:e})");
    }
}
