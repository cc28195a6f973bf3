//! The modal (diagonalised) integrator against the exact discrete solution of the
//! average-acceleration rule and against the dense step map: the same recurrence in
//! other coordinates, so the trajectories agree to round-off amplified by the condition
//! number of the eigenvectors; and its refusals (another scheme, a defective step map).

use newmark::testing::{
    CHAIN_V0, CHAIN_X0, DenseSystem, REFERENCE_NEWTON, chain, chain_force, duffing, duffing_force, hertz, hertz_force,
    hertz_static_deflection, sdof, sdof_trapezoidal,
};
use newmark::{
    DenseIntegrator, ModalIntegrator, NewmarkError, NewmarkParams, NoNonlinearity, Nonlinearity, Output, Selection,
    State,
};
use std::ops::ControlFlow;

fn dense(a: &[Vec<f64>]) -> faer::Mat<f64> {
    faer::Mat::from_fn(a.len(), a.len(), |i, j| a[i][j])
}

fn modal(sys: &DenseSystem, sel: Selection, dt: f64) -> Result<ModalIntegrator, NewmarkError> {
    let n = sys.m.len();
    let eye = faer::Mat::<f64>::identity(n, n);
    let (m, c, k) = (dense(&sys.m), dense(&sys.c), dense(&sys.k));
    let aa = NewmarkParams::average_acceleration();
    ModalIntegrator::new(m.as_ref(), c.as_ref(), k.as_ref(), eye.as_ref(), sel, dt, aa, REFERENCE_NEWTON)
}

/// `(x, v, a)` of every coordinate at every step: the dense step map and the modal
/// integrator (read through an [`newmark::OutputMap`]), with the identity as load
/// patterns (`u = F`). Also checks the output map against the whole physical state.
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn both<N: Nonlinearity>(
    sys: &DenseSystem,
    sel: Selection,
    nl: &mut N,
    dt: f64,
    n_steps: usize,
    x0: &[f64],
    v0: &[f64],
    force: impl Fn(f64, &mut [f64]) + Copy,
) -> (Vec<Vec<f64>>, Vec<Vec<f64>>, f64, f64) {
    let n = x0.len();
    let eye = faer::Mat::<f64>::identity(n, n);
    let (m, c, k) = (dense(&sys.m), dense(&sys.c), dense(&sys.k));
    let aa = NewmarkParams::average_acceleration();
    let mut d =
        DenseIntegrator::new(m.as_ref(), c.as_ref(), k.as_ref(), eye.as_ref(), sel.clone(), dt, aa, REFERENCE_NEWTON)
            .unwrap();
    let mut f0 = vec![0.0; n];
    force(0.0, &mut f0);
    let pack = |s: &State| -> Vec<f64> { s.x.iter().chain(&s.v).chain(&s.a).copied().collect() };
    let mut st = d.initial_state(x0, v0, 0.0, &f0, nl).unwrap();
    let mut a = vec![pack(&st)];
    d.run(&mut st, n_steps, 1, force, nl, |s| {
        a.push(pack(s));
        ControlFlow::Continue(())
    })
    .unwrap();

    let mut mi = modal(sys, sel.clone(), dt).unwrap();
    // a second, identical integrator (the construction is deterministic) reads the whole
    // physical state while the first one runs
    let twin = modal(sys, sel, dt).unwrap();
    let cond = twin.condition();
    let outs: Vec<Output> = (0..n)
        .map(Output::Displacement)
        .chain((0..n).map(Output::Velocity))
        .chain((0..n).map(Output::Acceleration))
        .collect();
    let map = mi.output_map(&outs).unwrap();
    let mut ms = mi.initial_state(x0, v0, 0.0, &f0, nl).unwrap();
    let mut row = vec![0.0; 3 * n];
    map.eval(&ms, &mut row);
    let mut b = vec![row.clone()];
    let mut map_vs_state = 0.0f64;
    mi.run(&mut ms, n_steps, 1, force, nl, |s| {
        map.eval(s, &mut row);
        let p = pack(&twin.physical_state(s));
        map_vs_state = map_vs_state.max(row.iter().zip(&p).map(|(u, v)| (u - v).abs()).fold(0.0, f64::max));
        b.push(row.clone());
        ControlFlow::Continue(())
    })
    .unwrap();
    (a, b, map_vs_state, cond)
}

/// Largest difference of x, v and a, each relative to its largest value over the run.
fn worst(a: &[Vec<f64>], b: &[Vec<f64>], n: usize) -> f64 {
    assert_eq!(a.len(), b.len());
    let mut w = 0.0f64;
    for q in 0..3 {
        let r = q * n..(q + 1) * n;
        let scale = a.iter().flat_map(|s| s[r.clone()].iter().copied()).fold(0.0f64, |m, v| m.max(v.abs()));
        let d = a.iter().zip(b).flat_map(|(p, s)| p[r.clone()].iter().zip(&s[r.clone()]).map(|(u, v)| (u - v).abs()));
        w = w.max(d.fold(0.0, f64::max) / scale);
    }
    w
}

#[test]
fn modal_integrator_reproduces_the_exact_discrete_oscillator() {
    // undamped 1 Hz oscillator: the rule's exact discrete solution (a rotation by theta,
    // tan(theta/2) = w dt/2) after 10 000 steps; the modal recurrence multiplies by the
    // same complex eigenvalue, so the error is round-off growing linearly with the steps
    // (1e4 x 1e-16 x the amplitude): 1e-11 m of 1 mm leaves margin, and a wrong
    // eigenvalue (phase error of one step, w dt ~ 6e-3) would be off by 1e-3 m
    let sys = sdof(0.0);
    let sel = Selection::empty(1);
    let dt = 1e-3;
    let mut mi = modal(&sys, sel, dt).unwrap();
    let map = mi.output_map(&[Output::Displacement(0)]).unwrap();
    let (x0, v0) = (1e-3, 2e-3);
    let mut st = mi.initial_state(&[x0], &[v0], 0.0, &[0.0], &mut NoNonlinearity).unwrap();
    let ns = 10_000;
    mi.run(&mut st, ns, ns, |_, u| u[0] = 0.0, &mut NoNonlinearity, |_| ControlFlow::Continue(())).unwrap();
    let mut x = [0.0];
    map.eval(&st, &mut x);
    let exact = sdof_trapezoidal(dt, x0, v0, ns);
    assert!((x[0] - exact).abs() < 1e-11, "{} against {exact}", x[0]);
    assert_eq!(mi.eigen_counts(), (1, 0));
}

#[test]
fn modal_and_dense_integrators_agree_to_round_off() {
    // Duffing link (two DOFs, a cubic spring on their difference)
    let (sys, sel, mut nl) = duffing();
    let x0 = newmark::testing::DUFFING_X0;
    let (a, b, mv, cond) = both(&sys, sel, &mut nl, 2e-4, 2000, &x0, &[0.0; 2], duffing_force);
    let w = worst(&a, &b, 2);
    eprintln!("duffing: {w:.1e} (condition {cond:.1e}, output map against the state {mv:.1e})");
    // both solve Newton to 1e-13 of y; the modal coordinates carry each step's round-off
    // amplified by the condition of the eigenvectors, accumulating at most linearly over
    // the steps: bound 10 kappa eps N (4e-10 here; measured 4e-12), while a wrong input or
    // output term is at the 1e-3 level
    let bound = |cond: f64, steps: usize| 10.0 * cond * f64::EPSILON * steps as f64;
    assert!(w < bound(cond, 2000), "duffing: {w:e}");
    assert!(mv < 1e-10, "duffing: output map against the physical state {mv:e}");

    // Hertzian contact that opens and closes: the kinks amplify the round-off by the
    // local condition of the step (the dense against the sparse integrator: 5e-11; the
    // modal against the dense one: 7e-11), the tolerance of the dense-sparse test
    let (sys, sel, mut nl) = hertz();
    let x0 = [-hertz_static_deflection()];
    let (a, b, _, _) = both(&sys, sel, &mut nl, 5e-6, 4000, &x0, &[0.0], hertz_force);
    let w = worst(&a, &b, 1);
    eprintln!("hertz: {w:.1e}");
    assert!(w < 1e-9, "hertz: {w:e}");

    // the damped gyroscopic chain: complex pairs with non-proportional damping
    let sys = chain((2.0, 1e-4), 30.0);
    let sel = Selection::empty(4);
    let force = |t: f64, f: &mut [f64]| {
        f.iter_mut().for_each(|v| *v = 0.0);
        chain_force(t, f)
    };
    let (a, b, mv, cond) = both(&sys, sel, &mut NoNonlinearity, 1e-4, 3000, &CHAIN_X0, &CHAIN_V0, force);
    let w = worst(&a, &b, 4);
    eprintln!("chain: {w:.1e} (condition {cond:.1e}, output map {mv:.1e})");
    // the same bound: 3e-9 (measured 5e-11)
    assert!(w < bound(cond, 3000), "chain: {w:e}");
    assert!(mv < 1e-10, "chain: output map against the physical state {mv:e}");
}

#[test]
fn modal_integrator_refuses_what_it_cannot_represent() {
    let (sys, sel, _) = duffing();
    let n = 2;
    let eye = faer::Mat::<f64>::identity(n, n);
    let (m, c, k) = (dense(&sys.m), dense(&sys.c), dense(&sys.k));
    // HHT-alpha is not the trapezoidal rule
    let e = ModalIntegrator::new(
        m.as_ref(),
        c.as_ref(),
        k.as_ref(),
        eye.as_ref(),
        sel,
        1e-4,
        NewmarkParams::hht(-0.1),
        REFERENCE_NEWTON,
    )
    .err()
    .unwrap();
    assert!(e.to_string().contains("alpha = -0.1"), "{e}");
    // a free undamped mass: the step map [[1, dt], [0, 1]] is a Jordan block (no
    // eigenvector basis), the condition number is infinite or huge
    let free = DenseSystem { m: vec![vec![1.0]], c: vec![vec![0.0]], k: vec![vec![0.0]] };
    match modal(&free, Selection::empty(1), 1e-3) {
        Err(NewmarkError::IllConditioned { value, .. }) => assert!(value > newmark::MAX_CONDITION, "{value}"),
        Err(e) => panic!("unexpected error {e}"),
        Ok(mi) => panic!("accepted with condition {}", mi.condition()),
    }
    // a coordinate beyond the system
    let mi = modal(&sdof(0.05), Selection::empty(1), 1e-3).unwrap();
    let e = mi.output_map(&[Output::Velocity(1)]).err().unwrap();
    assert!(e.to_string().contains("output coordinate = 1"), "{e}");
}

#[test]
fn uncoupled_parts_are_diagonalised_apart() {
    // the gyroscopic chain (4 DOFs) beside a damped oscillator, joined only by couplings
    // at round-off level (1e-17 of the diagonal, as a bearing tangent's axial-radial sums
    // at an axisymmetric state): two parts, each step map diagonalised alone, and the
    // trajectories still those of the dense step map of the whole (with the couplings)
    let chain4 = chain((2.0, 1e-4), 30.0);
    let one = sdof(0.02);
    let n = 5;
    let join = |a: &[Vec<f64>], b: &[Vec<f64>]| -> Vec<Vec<f64>> {
        let mut out = vec![vec![0.0; n]; n];
        for i in 0..4 {
            out[i][..4].copy_from_slice(&a[i]);
        }
        out[4][4] = b[0][0];
        // a coupling of 1e-17 of the geometric mean of the diagonal entries
        let c = 1e-17 * (out[0][0] * out[4][4]).sqrt();
        out[0][4] = c;
        out[4][0] = c;
        out
    };
    let sys = DenseSystem { m: join(&chain4.m, &one.m), c: join(&chain4.c, &one.c), k: join(&chain4.k, &one.k) };
    let (m, c, k) = (dense(&sys.m), dense(&sys.c), dense(&sys.k));
    let parts = newmark::coupled_parts(&[m.as_ref(), c.as_ref(), k.as_ref()], n);
    assert_eq!(parts, vec![vec![0, 1, 2, 3], vec![4]]);
    // a coupling well above round-off (1e-8) joins them
    let mut k2 = k.clone();
    k2[(0, 4)] = 1e-8 * (k[(0, 0)] * k[(4, 4)]).sqrt();
    assert_eq!(newmark::coupled_parts(&[m.as_ref(), c.as_ref(), k2.as_ref()], n).len(), 1);

    let mut x0 = CHAIN_X0.to_vec();
    x0.push(1e-3);
    let mut v0 = CHAIN_V0.to_vec();
    v0.push(-2e-3);
    let force = |t: f64, f: &mut [f64]| {
        f.iter_mut().for_each(|v| *v = 0.0);
        chain_force(t, &mut f[..4]);
        f[4] = (40.0 * t).sin();
    };
    let (a, b, mv, cond) = both(&sys, Selection::empty(n), &mut NoNonlinearity, 1e-4, 3000, &x0, &v0, force);
    let w = worst(&a, &b, n);
    eprintln!("chain + oscillator: {w:.1e} (condition {cond:.1e}, output map {mv:.1e})");
    // the bound of `modal_and_dense_integrators_agree_to_round_off`: 10 kappa eps N
    assert!(w < 10.0 * cond * f64::EPSILON * 3000.0, "chain + oscillator: {w:e}");
    assert!(mv < 1e-10, "output map against the physical state {mv:e}");
    // the chain's four complex pairs and the oscillator's one
    assert_eq!(modal(&sys, Selection::empty(n), 1e-4).unwrap().eigen_counts(), (5, 0));
}
