//! The dense integrator against the sparse one: the same scheme on the same system (a
//! step map instead of a back-substitution), so the trajectories agree to round-off, for
//! plain Newmark and HHT-alpha, linear and nonlinear, through loss of contact.

mod common;
use common::*;
use newmark::testing::{REFERENCE_NEWTON, duffing, duffing_force, hertz, hertz_force, hertz_static_deflection};
use newmark::{DenseIntegrator, NewmarkParams, Nonlinearity, Selection, State};
use std::ops::ControlFlow;

fn dense(a: &[Vec<f64>]) -> faer::Mat<f64> {
    faer::Mat::from_fn(a.len(), a.len(), |i, j| a[i][j])
}

/// Runs the dense integrator with the identity as load patterns (`u = F`).
#[allow(clippy::too_many_arguments)]
fn integrate_dense<N: Nonlinearity>(
    sys: &Linear,
    sel: Selection,
    nl: &mut N,
    dt: f64,
    n_steps: usize,
    params: NewmarkParams,
    x0: &[f64],
    v0: &[f64],
    mut force: impl FnMut(f64, &mut [f64]),
) -> Vec<State> {
    let n = x0.len();
    let eye = faer::Mat::<f64>::identity(n, n);
    let mut int = DenseIntegrator::new(
        dense(&sys.m).as_ref(),
        dense(&sys.c).as_ref(),
        dense(&sys.k).as_ref(),
        eye.as_ref(),
        sel,
        dt,
        params,
        REFERENCE_NEWTON,
    )
    .unwrap();
    let mut f0 = vec![0.0; n];
    force(0.0, &mut f0);
    let mut st = int.initial_state(x0, v0, 0.0, &f0, nl).unwrap();
    let mut out = vec![st.clone()];
    int.run(&mut st, n_steps, 1, force, nl, |s| {
        out.push(s.clone());
        ControlFlow::Continue(())
    })
    .unwrap();
    out
}

/// Largest difference of x, v, a over the run, relative to each quantity's largest value.
fn worst(a: &[State], b: &[State]) -> f64 {
    assert_eq!(a.len(), b.len());
    let mut w = 0.0f64;
    for q in 0..3 {
        let get = |s: &State| -> Vec<f64> {
            match q {
                0 => s.x.clone(),
                1 => s.v.clone(),
                _ => s.a.clone(),
            }
        };
        let scale = a.iter().flat_map(get).fold(0.0f64, |m, v| m.max(v.abs()));
        let d = a.iter().zip(b).flat_map(|(p, r)| get(p).into_iter().zip(get(r)).map(|(u, v)| (u - v).abs()));
        w = w.max(d.fold(0.0, f64::max) / scale);
    }
    w
}

#[test]
fn dense_and_sparse_integrators_agree_to_round_off() {
    for params in [NewmarkParams::average_acceleration(), NewmarkParams::hht(-0.2)] {
        // Duffing link: a hardening spring on a relative DOF
        let (sys, sel, mut nl) = duffing();
        let x0 = newmark::testing::DUFFING_X0;
        let (dt, ns) = (2e-4, 2000);
        let a = integrate(&sys, sel.clone(), &mut nl, dt, ns, params, &x0, &[0.0; 2], duffing_force);
        let b = integrate_dense(&sys, sel, &mut nl, dt, ns, params, &x0, &[0.0; 2], duffing_force);
        let w = worst(&a, &b);
        eprintln!("duffing, alpha = {}: {w:.1e}", params.alpha);
        // both converge Newton to 1e-13 of y and differ only in the association of the
        // linear solve (inverse-based step map against LU back-substitution): measured
        // ~1e-13; 1e-10 leaves margin and still fails for any algebraic difference
        // (a wrong HHT term changes the trajectory at the 1e-3 level)
        assert!(w < 1e-10, "duffing alpha {}: {w:e}", params.alpha);

        // Hertzian contact that opens and closes
        let (sys, sel, mut nl) = hertz();
        let x0 = [-hertz_static_deflection()];
        let n = x0.len();
        let (dt, ns) = (5e-6, 4000);
        let a = integrate(&sys, sel.clone(), &mut nl, dt, ns, params, &x0[..n], &vec![0.0; n], hertz_force);
        let b = integrate_dense(&sys, sel, &mut nl, dt, ns, params, &x0[..n], &vec![0.0; n], hertz_force);
        let w = worst(&a, &b);
        eprintln!("hertz, alpha = {}: {w:.1e}", params.alpha);
        // as above; the contact kinks amplify round-off differences by the local
        // condition of the step: measured 5e-11
        assert!(w < 1e-9, "hertz alpha {}: {w:e}", params.alpha);
    }
}

#[test]
fn load_patterns_equal_the_assembled_force() {
    // a gyroscopic chain driven through two patterns (a constant load and a harmonic
    // one) equals the identity-pattern run with the assembled force
    let sys = newmark::testing::chain((2.0, 1e-4), 30.0);
    let n = sys.m.len();
    let (dt, ns) = (1e-4, 500);
    let b0: Vec<f64> = (0..n).map(|i| 1.0 + i as f64).collect();
    let b1: Vec<f64> = (0..n).map(|i| if i == n - 1 { 5.0 } else { 0.0 }).collect();
    let full = |t: f64, f: &mut [f64]| {
        for i in 0..n {
            f[i] = b0[i] + b1[i] * (300.0 * t).sin();
        }
    };
    let a = integrate_dense(
        &sys,
        Selection::empty(n),
        &mut newmark::NoNonlinearity,
        dt,
        ns,
        NewmarkParams::hht(-0.1),
        &vec![0.0; n],
        &vec![0.0; n],
        full,
    );
    let loads = faer::Mat::<f64>::from_fn(n, 2, |i, j| if j == 0 { b0[i] } else { b1[i] });
    let mut int = DenseIntegrator::new(
        dense(&sys.m).as_ref(),
        dense(&sys.c).as_ref(),
        dense(&sys.k).as_ref(),
        loads.as_ref(),
        Selection::empty(n),
        dt,
        NewmarkParams::hht(-0.1),
        REFERENCE_NEWTON,
    )
    .unwrap();
    let mut st =
        int.initial_state(&vec![0.0; n], &vec![0.0; n], 0.0, &[1.0, 0.0], &mut newmark::NoNonlinearity).unwrap();
    let mut b = vec![st.clone()];
    int.run(
        &mut st,
        ns,
        1,
        |t, u| {
            u[0] = 1.0;
            u[1] = (300.0 * t).sin();
        },
        &mut newmark::NoNonlinearity,
        |s| {
            b.push(s.clone());
            ControlFlow::Continue(())
        },
    )
    .unwrap();
    // patterns and the identity differ by the association of K_hat^{-1} B u: round-off,
    // measured 4e-11 of the largest value (the acceleration at the start from rest);
    // 1e-9 fails for any wrong pattern amplitude or HHT weight of the load
    let w = worst(&a, &b);
    assert!(w < 1e-9, "{w:e}");
    // the test discriminates: the response is not trivial
    assert!(b.last().unwrap().x.iter().any(|v| v.abs() > 1e-6));
}

#[test]
fn dense_integrator_refuses_bad_inputs() {
    let (sys, sel, _) = duffing();
    let eye = faer::Mat::<f64>::identity(2, 2);
    let mut k = dense(&sys.k);
    k[(0, 1)] = f64::NAN;
    let e = DenseIntegrator::new(
        dense(&sys.m).as_ref(),
        dense(&sys.c).as_ref(),
        k.as_ref(),
        eye.as_ref(),
        sel.clone(),
        1e-4,
        NewmarkParams::default(),
        REFERENCE_NEWTON,
    )
    .err()
    .unwrap();
    assert!(e.to_string().contains("non-finite value in K"), "{e}");
    let wide = faer::Mat::<f64>::zeros(3, 1);
    let e = DenseIntegrator::new(
        dense(&sys.m).as_ref(),
        dense(&sys.c).as_ref(),
        dense(&sys.k).as_ref(),
        wide.as_ref(),
        sel.clone(),
        1e-4,
        NewmarkParams::default(),
        REFERENCE_NEWTON,
    )
    .err()
    .unwrap();
    assert!(e.to_string().contains("loads has dimension 3, expected 2"), "{e}");
    let e = DenseIntegrator::new(
        dense(&sys.m).as_ref(),
        dense(&sys.c).as_ref(),
        dense(&sys.k).as_ref(),
        eye.as_ref(),
        sel,
        -1.0,
        NewmarkParams::default(),
        REFERENCE_NEWTON,
    )
    .err()
    .unwrap();
    assert!(e.to_string().contains("dt = -1"), "{e}");
}
