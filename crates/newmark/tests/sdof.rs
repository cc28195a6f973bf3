//! Single-DOF oscillator against closed-form solutions: exactness of the discrete
//! solution, convergence order 2 in dt, free/damped/forced, Newmark and HHT-alpha.

mod common;
use common::*;
use newmark::testing::{SDOF_OMEGA as OMEGA, sdof, sdof_max_error, sdof_trapezoidal};
use newmark::{NewmarkParams, NoNonlinearity, Selection};
use std::f64::consts::PI;

/// Max |x_n - x(t_n)| over [0, 2 s] of the 1 Hz, 1 kg oscillator.
fn max_error(zeta: f64, f0: f64, big_w: f64, x0: f64, v0: f64, dt: f64, params: NewmarkParams) -> f64 {
    sdof_max_error(zeta, f0, big_w, x0, v0, dt, params).unwrap()
}

fn check_order(name: &str, zeta: f64, f0: f64, big_w: f64, x0: f64, v0: f64, params: NewmarkParams) {
    // w dt = 0.126, 0.063, 0.031: the leading error term is O((w dt)^2); the next one,
    // relative O((w dt)^2) = 1.6 % at the coarsest step, moves the observed order by
    // < 0.03, inside the [1.9, 2.1] window.
    let dts = [1.0 / 50.0, 1.0 / 100.0, 1.0 / 200.0];
    let e = dts.map(|dt| max_error(zeta, f0, big_w, x0, v0, dt, params));
    let p = orders(e);
    for pi in p {
        assert!((1.9..=2.1).contains(&pi), "{name}: errors {e:?}, orders {p:?}");
    }
}

#[test]
fn undamped_free_vibration_is_second_order() {
    check_order("undamped", 0.0, 0.0, 1.0, 1e-3, 0.0, NewmarkParams::average_acceleration());
    check_order("undamped hht", 0.0, 0.0, 1.0, 1e-3, 0.0, NewmarkParams::hht(-0.1));
}

#[test]
fn damped_free_vibration_is_second_order() {
    check_order("damped", 0.05, 0.0, 1.0, 1e-3, 2e-3, NewmarkParams::average_acceleration());
    check_order("damped hht", 0.05, 0.0, 1.0, 1e-3, 2e-3, NewmarkParams::hht(-0.3));
}

#[test]
fn harmonic_forcing_transient_plus_steady_state_is_second_order() {
    // 1.7 Hz forcing on a 1 Hz, 5 % damped oscillator, from rest: the exact solution
    // is the steady state plus the decaying transient.
    let w = 2.0 * PI * 1.7;
    check_order("forced", 0.05, 10.0, w, 0.0, 0.0, NewmarkParams::average_acceleration());
    check_order("forced hht", 0.05, 10.0, w, 0.0, 0.0, NewmarkParams::hht(-0.2));
    check_order("forced undamped", 0.0, 10.0, w, 1e-3, 0.0, NewmarkParams::average_acceleration());
}

#[test]
fn average_acceleration_reproduces_its_discrete_closed_form() {
    // The trapezoidal rule maps (x, v/w) by a rotation of angle theta with
    // tan(theta/2) = w dt/2, so x_n = x0 cos(n theta) + (v0/w) sin(n theta) exactly.
    let dt = 0.01;
    let (x0, v0) = (1e-3, 5e-3);
    let states = integrate(
        &sdof(0.0),
        Selection::empty(1),
        &mut NoNonlinearity,
        dt,
        1000,
        NewmarkParams::average_acceleration(),
        &[x0],
        &[v0],
        |_, f| f[0] = 0.0,
    );
    let amp = (x0 * x0 + (v0 / OMEGA).powi(2)).sqrt();
    let mut worst = 0.0f64;
    for (k, s) in states.iter().enumerate() {
        let xe = sdof_trapezoidal(dt, x0, v0, k);
        // round-off only: the update a_{n+1} = a0 (x_{n+1} - x_n) - ... cancels and
        // amplifies eps by 1/(beta (w dt)^2) ~ 1e3 per step; a random walk over 1000
        // steps gives ~ eps * 1e3 * 30 = 7e-12 relative to the amplitude.
        worst = worst.max((s.x[0] - xe).abs() / amp);
    }
    assert!(worst <= 7e-12, "worst relative deviation {worst:e}");
    eprintln!("discrete closed form: worst relative deviation {worst:e}");
}
