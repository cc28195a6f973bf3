//! Nonlinear systems: Duffing and Hertzian contact oscillators against fine-step RK4
//! references, and the condensed Newton against a dense full Newton on the whole system.

mod common;
use common::*;
use newmark::testing::{
    DUFFING_X0, duffing, duffing_force, duffing_reference, hertz, hertz_force, hertz_reference, hertz_static_deflection,
};
use newmark::{BoxError, NewmarkParams, Nonlinearity, Selection};

#[test]
fn duffing_link_converges_at_order_two_to_rk4_reference() {
    let (x0, v0) = (DUFFING_X0, [0.0, 0.0]);
    let t_end: f64 = 0.4;
    for params in [NewmarkParams::average_acceleration(), NewmarkParams::hht(-0.1)] {
        let mut errs = [0.0; 3];
        let mut iters = 0;
        for (e, dt) in errs.iter_mut().zip([1e-4, 5e-5, 2.5e-5]) {
            let ns = (t_end / dt).round() as usize;
            let (sys, sel, mut nl) = duffing();
            let num = integrate(&sys, sel, &mut nl, dt, ns, params, &x0, &v0, duffing_force);
            let refz = duffing_reference(dt, ns, &x0, &v0);
            let scale = refz.iter().map(|z| z[0].abs()).fold(0.0, f64::max);
            *e = num.iter().zip(&refz).map(|(s, z)| (s.x[0] - z[0]).abs()).fold(0.0, f64::max) / scale;
            iters = iters.max(num.len());
        }
        let p = orders(errs);
        // the error at dt = 1e-4 is ~3e-3 relative: the next term of the expansion,
        // relative O(3e-3 * ...) and O((w dt)^2) with the stiffest linearised frequency
        // ~ 600 rad/s (w dt = 0.06), moves the observed order by ~0.05 at most (at
        // dt = 2e-4 it was 2.12: pre-asymptotic, hence the smaller steps); RK4 with
        // h = dt/64 is ~1e-9 accurate, far below the Newmark error.
        for pi in p {
            assert!((1.9..=2.1).contains(&pi), "{params:?}: errors {errs:?}, orders {p:?}");
        }
        assert!(errs[2] < 1e-3, "{params:?}: errors {errs:?}");
    }
}

#[test]
fn hertzian_contact_with_loss_of_contact_matches_rk4_reference() {
    // 1 kg on a Hertz contact kh = 1e9 N/m^1.5 preloaded by 100 N (static deflection
    // 21.5 um, linearised 420 Hz) and shaken by 150 N at 100 Hz: the contact opens
    // during part of every cycle; a soft 1e4 N/m spring and light damping keep it bounded.
    let (sys, sel, mut nl) = hertz();
    let (x0, v0) = ([hertz_static_deflection()], [0.0]);
    let t_end: f64 = 0.05;
    let mut errs = [0.0; 3];
    let mut opened = false;
    let dts = [2e-5, 1e-5, 5e-6];
    for (e, dt) in errs.iter_mut().zip(dts) {
        let ns = (t_end / dt).round() as usize;
        let num =
            integrate(&sys, sel.clone(), &mut nl, dt, ns, NewmarkParams::average_acceleration(), &x0, &v0, hertz_force);
        let refz = hertz_reference(dt, ns);
        opened |= refz.iter().any(|z| z[0] < 0.0);
        let scale = refz.iter().map(|z| z[0].abs()).fold(0.0, f64::max);
        *e = num.iter().zip(&refz).map(|(s, z)| (s.x[0] - z[0]).abs()).fold(0.0, f64::max) / scale;
    }
    assert!(opened, "the test must exercise loss of contact");
    let p = orders(errs);
    eprintln!("hertz: errors {errs:?}, orders {p:?}");
    // f = kh y^1.5 has a singular second derivative at y = 0, so the local error at
    // each contact onset is O(dt^2.5) instead of O(dt^3): the global error is still
    // dominated by the smooth O(dt^2) phase error; the window is kept at [1.8, 2.2]
    // for that reason. RK4 with h = dt/100 (w h = 1.3e-4) has a smooth-part error
    // ~(w h)^4 w t ~ 1e-14 and a kink error far below the Newmark one.
    for pi in p {
        assert!((1.8..=2.2).contains(&pi), "errors {errs:?}, orders {p:?}");
    }
    // measured 1.5e-4 at dt = 5 us (order 2 confirmed above, so it is the O(dt^2)
    // discretisation error); 1e-3 catches a loss of accuracy at the contact kinks.
    assert!(errs[2] < 1e-3, "errors {errs:?}");
}

/// A 3-DOF nonlinearity with a non-symmetric Jacobian.
struct Coupled;
impl Nonlinearity for Coupled {
    fn dim(&self) -> usize {
        3
    }
    fn eval(&mut self, _t: f64, y: &[f64], f: &mut [f64], jac: &mut [f64]) -> Result<(), BoxError> {
        let (k, k3, q, kh) = (2.0e4, 1.0e10, 4.0e6, 1.0e9);
        let d = y[2].max(0.0);
        f[0] = k * y[0] + k3 * y[0].powi(3) + q * y[1] * y[1];
        f[1] = k * y[1] + k3 * y[1].powi(3);
        f[2] = kh * d * d.sqrt() + 1e3 * y[2];
        jac[0] = k + 3.0 * k3 * y[0] * y[0];
        jac[3] = 2.0 * q * y[1];
        jac[4] = k + 3.0 * k3 * y[1] * y[1];
        jac[8] = 1.5 * kh * d.sqrt() + 1e3;
        Ok(())
    }
}

#[test]
fn condensed_newton_equals_full_newton_on_the_uncondensed_system() {
    // 6-DOF chain with a skew term; nonlinear DOFs y0 = x1 - x4, y1 = x2, y2 = x5 - 0.5 x0
    let n = 6;
    let mut sys = Linear { m: vec![vec![0.0; n]; n], c: vec![vec![0.0; n]; n], k: vec![vec![0.0; n]; n] };
    for i in 0..n {
        sys.m[i][i] = 1.0 + 0.3 * i as f64;
        sys.k[i][i] = 3.0e4;
        if i + 1 < n {
            sys.k[i][i + 1] = -1.0e4;
            sys.k[i + 1][i] = -1.0e4;
            sys.m[i][i + 1] = 0.05;
            sys.m[i + 1][i] = 0.05;
        }
        sys.c[i][i] = 3.0;
    }
    sys.c[1][2] += 40.0;
    sys.c[2][1] -= 40.0;
    sys.k[0][3] += 2.0e3; // non-symmetric stiffness (circulatory)
    let t_rows = vec![vec![(1, 1.0), (4, -1.0)], vec![(2, 1.0)], vec![(5, 1.0), (0, -0.5)]];
    let mut t_dense = vec![vec![0.0; n]; 3];
    for (i, r) in t_rows.iter().enumerate() {
        for &(j, v) in r {
            t_dense[i][j] += v;
        }
    }
    let force = |t: f64, f: &mut [f64]| {
        f[1] = 30.0 * (80.0 * t).sin();
        f[5] = 20.0 + 10.0 * (150.0 * t).cos();
    };
    let x0 = [1e-4, 8e-4, -6e-4, 0.0, 1e-4, 2e-5];
    let v0 = [0.0; 6];
    let dt = 2e-4;
    let ns = 1000;
    for params in [NewmarkParams::average_acceleration(), NewmarkParams::hht(-0.25)] {
        let num =
            integrate(&sys, Selection::new(n, t_rows.clone()).unwrap(), &mut Coupled, dt, ns, params, &x0, &v0, force);
        // dense direct implementation: residual of the HHT equation in x_{n+1}
        let NewmarkParams { gamma, beta, alpha } = params;
        let s = 1.0 + alpha;
        let apply_t =
            |x: &[f64]| -> Vec<f64> { t_dense.iter().map(|r| r.iter().zip(x).map(|(a, b)| a * b).sum()).collect() };
        let apply_tt = |f: &[f64]| -> Vec<f64> { (0..n).map(|j| (0..3).map(|i| t_dense[i][j] * f[i]).sum()).collect() };
        let eval = |y: &[f64]| {
            let (mut f, mut j) = (vec![0.0; 3], vec![0.0; 9]);
            Coupled.eval(0.0, y, &mut f, &mut j).unwrap();
            (f, j)
        };
        let mut xn = x0.to_vec();
        let mut vn = v0.to_vec();
        let mut f_prev = vec![0.0; n];
        force(0.0, &mut f_prev);
        let (fnl0, _) = eval(&apply_t(&xn));
        let mut fnl_n = fnl0.clone();
        let rhs0: Vec<f64> = {
            let cv = matvec(&sys.c, &vn);
            let kx = matvec(&sys.k, &xn);
            let tf = apply_tt(&fnl0);
            (0..n).map(|i| f_prev[i] - cv[i] - kx[i] - tf[i]).collect()
        };
        let mut an = solve_dense(&sys.m, &rhs0);
        let mut worst = 0.0f64;
        let mut scale = 0.0f64;
        for step in 1..=ns {
            let t1 = step as f64 * dt;
            let mut f1 = vec![0.0; n];
            force(t1, &mut f1);
            let pred: Vec<f64> = (0..n).map(|i| xn[i] + dt * vn[i] + dt * dt * (0.5 - beta) * an[i]).collect();
            let acc = |x: &[f64]| -> Vec<f64> { (0..n).map(|i| (x[i] - pred[i]) / (beta * dt * dt)).collect() };
            let vel = |a: &[f64]| -> Vec<f64> {
                (0..n).map(|i| vn[i] + dt * ((1.0 - gamma) * an[i] + gamma * a[i])).collect()
            };
            let old: Vec<f64> = {
                let cv = matvec(&sys.c, &vn);
                let kx = matvec(&sys.k, &xn);
                let tf = apply_tt(&fnl_n);
                (0..n).map(|i| cv[i] + kx[i] + tf[i]).collect()
            };
            let mut x = xn.clone();
            let mut converged = false;
            for _ in 0..50 {
                let a = acc(&x);
                let v = vel(&a);
                let (fy, jy) = eval(&apply_t(&x));
                let ma = matvec(&sys.m, &a);
                let cv = matvec(&sys.c, &v);
                let kx = matvec(&sys.k, &x);
                let tf = apply_tt(&fy);
                let r: Vec<f64> = (0..n)
                    .map(|i| ma[i] + s * (cv[i] + kx[i] + tf[i]) - alpha * old[i] - s * f1[i] + alpha * f_prev[i])
                    .collect();
                let mut jac = vec![vec![0.0; n]; n];
                for p in 0..n {
                    for q in 0..n {
                        let mut tjt = 0.0;
                        for i in 0..3 {
                            for j in 0..3 {
                                tjt += t_dense[i][p] * jy[i + 3 * j] * t_dense[j][q];
                            }
                        }
                        jac[p][q] = sys.m[p][q] / (beta * dt * dt)
                            + s * gamma / (beta * dt) * sys.c[p][q]
                            + s * sys.k[p][q]
                            + s * tjt;
                    }
                }
                let dx = solve_dense(&jac, &r);
                let mut dn = 0.0f64;
                for i in 0..n {
                    x[i] -= dx[i];
                    dn = dn.max(dx[i].abs());
                }
                if dn <= 1e-14 * x.iter().fold(0.0f64, |s, v| s.max(v.abs())) + 1e-300 {
                    converged = true;
                    break;
                }
            }
            assert!(converged, "dense Newton did not converge at step {step}");
            let a = acc(&x);
            let v = vel(&a);
            fnl_n = eval(&apply_t(&x)).0;
            xn = x;
            vn = v;
            an = a;
            f_prev = f1;
            for i in 0..n {
                worst = worst.max((num[step].x[i] - xn[i]).abs());
                scale = scale.max(xn[i].abs());
            }
        }
        // Both solve the same discrete equations to Newton tolerance (1e-13 relative on y
        // for the crate, update below 1e-14 for the dense one); the difference is
        // round-off amplified by the acceleration update (factor 1/(beta (w dt)^2) ~ 2500
        // here) and accumulated over 1000 steps: measured 6e-12 and 1e-12; 1e-10 leaves
        // a margin while any error in the condensation (e.g. a missing factor s on
        // S or A) changes the solution at the O(dt) level, orders of magnitude above.
        assert!(worst <= 1e-10 * scale, "{params:?}: worst {worst:e}, scale {scale:e}");
        eprintln!("{params:?}: condensed vs full Newton: max |dx| / max |x| = {:e}", worst / scale);
    }
}
