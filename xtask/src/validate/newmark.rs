//! Validation rows of the `newmark` group: the integrator against closed forms and
//! independent references (SDOF exact solutions, convergence order, discrete energy,
//! HHT spectral radius, nonlinear oscillators against fine-step RK4, condensed versus
//! full Newton).
use std::f64::consts::PI;

use newmark::testing::{
    self, CHAIN_V0, CHAIN_X0, DUFFING_X0, DenseSystem, SDOF_OMEGA as OMEGA, chain_force, chain_reference,
    duffing_force, duffing_reference, hertz_force, hertz_reference, hertz_static_deflection, integrate, matvec, orders,
    sdof, sdof_max_error, sdof_trapezoidal, sparse,
};
use newmark::{BoxError, Integrator, NewmarkParams, NewtonOptions, NoNonlinearity, Nonlinearity, Selection};

use super::{Ctx, Row};

fn order_row(name: &str, e: [f64; 3], lo: f64, hi: f64) -> Row {
    let p = orders(e);
    Row::check(
        name,
        format!("orders {:.3}, {:.3} (errors {:.2e}, {:.2e}, {:.2e})", p[0], p[1], e[0], e[1], e[2]),
        format!("in [{lo}, {hi}]"),
        p.iter().all(|q| (lo..=hi).contains(q)),
    )
}

fn sdof_rows(rows: &mut Vec<Row>) -> anyhow::Result<()> {
    // discrete closed form of the trapezoidal rule: x_n = x0 cos(n theta) + v0/w sin(n theta)
    let (dt, x0, v0) = (0.01, 1e-3, 5e-3);
    let st = integrate(
        &sdof(0.0),
        Selection::empty(1),
        &mut NoNonlinearity,
        dt,
        1000,
        NewmarkParams::average_acceleration(),
        &[x0],
        &[v0],
        |_, f| f[0] = 0.0,
    )?;
    let amp = (x0 * x0 + (v0 / OMEGA).powi(2)).sqrt();
    let worst =
        st.iter().enumerate().map(|(n, s)| (s.x[0] - sdof_trapezoidal(dt, x0, v0, n)).abs() / amp).fold(0.0, f64::max);
    // round-off amplified ~1e3 by the acceleration update, over 1000 steps
    rows.push(Row::check(
        "SDOF undamped, average acceleration = its discrete closed form cos(n theta), tan(theta/2) = w dt/2",
        format!("max rel. deviation {worst:.2e} over 1000 steps"),
        "<= 7e-12 (round-off)",
        worst <= 7e-12,
    ));
    let dts = [1.0 / 50.0, 1.0 / 100.0, 1.0 / 200.0];
    let cases: [(&str, f64, f64, f64, f64, f64, NewmarkParams); 5] = [
        ("undamped free", 0.0, 0.0, 1.0, 1e-3, 0.0, NewmarkParams::average_acceleration()),
        ("damped free (zeta 0.05)", 0.05, 0.0, 1.0, 1e-3, 2e-3, NewmarkParams::average_acceleration()),
        (
            "forced 1.7 Hz, transient + steady state",
            0.05,
            10.0,
            2.0 * PI * 1.7,
            0.0,
            0.0,
            NewmarkParams::average_acceleration(),
        ),
        ("damped free, HHT alpha = -0.3", 0.05, 0.0, 1.0, 1e-3, 2e-3, NewmarkParams::hht(-0.3)),
        ("forced, HHT alpha = -0.2", 0.05, 10.0, 2.0 * PI * 1.7, 0.0, 0.0, NewmarkParams::hht(-0.2)),
    ];
    for (name, zeta, f0, w, x0, v0, p) in cases {
        let mut e = [0.0; 3];
        for (ei, dt) in e.iter_mut().zip(dts) {
            *ei = sdof_max_error(zeta, f0, w, x0, v0, dt, p)?;
        }
        // w dt <= 0.13: higher-order terms move the observed order by < 0.03
        rows.push(order_row(&format!("SDOF 1 Hz {name}: order vs exact, dt = 20/10/5 ms"), e, 1.9, 2.1));
    }
    // absolute accuracy: forced damped at dt = 5 ms, error vs the closed form
    let e = sdof_max_error(0.05, 10.0, 2.0 * PI * 1.7, 0.0, 0.0, 1.0 / 200.0, NewmarkParams::average_acceleration())?;
    let xs = 10.0 / ((OMEGA * OMEGA - (2.0 * PI * 1.7f64).powi(2)).abs());
    // phase error (w dt)^2/12 * W t ~ 4e-3 rad at t = 2 s on a response of amplitude ~ xs
    rows.push(Row::check(
        "SDOF forced damped, dt = 5 ms: max |x - x_exact| / static amplitude",
        format!("{:.2e}", e / xs),
        "<= 1e-2 (phase error (w dt)^2/12 * w t)",
        e / xs <= 1e-2,
    ));
    Ok(())
}

fn chain(gyro: f64, damped: bool) -> DenseSystem {
    testing::chain(if damped { (0.5, 1e-5) } else { (0.0, 0.0) }, gyro)
}

fn energy_rows(rows: &mut Vec<Row>) -> anyhow::Result<()> {
    let sys = chain(300.0, false);
    let (x0, v0) = (CHAIN_X0, CHAIN_V0);
    let e = |x: &[f64], v: &[f64]| {
        0.5 * v.iter().zip(matvec(&sys.m, v)).map(|(a, b)| a * b).sum::<f64>()
            + 0.5 * x.iter().zip(matvec(&sys.k, x)).map(|(a, b)| a * b).sum::<f64>()
    };
    let st = integrate(
        &sys,
        Selection::empty(4),
        &mut NoNonlinearity,
        2e-3,
        10_000,
        NewmarkParams::average_acceleration(),
        &x0,
        &v0,
        |_, f| f.fill(0.0),
    )?;
    let e0 = e(&x0, &v0);
    let drift = st.iter().map(|s| (e(&s.x, &s.v) - e0).abs() / e0).fold(0.0, f64::max);
    rows.push(Row::check(
        "energy v'Mv/2 + x'Kx/2 conserved, 4-DOF chain with skew gyroscopic C, 1e4 steps (avg. acceleration)",
        format!("max rel. drift {drift:.2e}"),
        "<= 1e-11 (round-off random walk)",
        drift <= 1e-11,
    ));
    Ok(())
}

fn mdof_rows(rows: &mut Vec<Row>) -> anyhow::Result<()> {
    // damped gyroscopic 4-DOF chain under two harmonic forces vs state-space RK4 (h = dt/64)
    let sys = chain(30.0, true);
    let (x0, v0) = (CHAIN_X0, CHAIN_V0);
    let mut e = [0.0; 3];
    for (ei, dt) in e.iter_mut().zip([1e-3f64, 5e-4, 2.5e-4]) {
        let ns = (0.5 / dt).round() as usize;
        let num = integrate(
            &sys,
            Selection::empty(4),
            &mut NoNonlinearity,
            dt,
            ns,
            NewmarkParams::average_acceleration(),
            &x0,
            &v0,
            chain_force,
        )?;
        let refz = chain_reference(&sys, &x0, &v0, dt, ns);
        let scale = refz.iter().flat_map(|z| z[..4].iter()).fold(0.0f64, |s, v| s.max(v.abs()));
        *ei = num.iter().zip(&refz).flat_map(|(s, z)| (0..4).map(move |i| (s.x[i] - z[i]).abs())).fold(0.0, f64::max)
            / scale;
    }
    rows.push(order_row("4-DOF chain, Rayleigh + gyroscopic C, forced: order vs state-space RK4", e, 1.9, 2.1));
    Ok(())
}

fn nonlinear_rows(rows: &mut Vec<Row>) -> anyhow::Result<()> {
    // Duffing link between a shaft (1 kg) and a housing (2 kg), both on ground springs
    let (x0, v0) = (DUFFING_X0, [0.0, 0.0]);
    let mut e = [0.0; 3];
    for (ei, dt) in e.iter_mut().zip([1e-4f64, 5e-5, 2.5e-5]) {
        let ns = (0.4 / dt).round() as usize;
        let (sys, sel, mut nl) = testing::duffing();
        let num =
            integrate(&sys, sel, &mut nl, dt, ns, NewmarkParams::average_acceleration(), &x0, &v0, duffing_force)?;
        let refz = duffing_reference(dt, ns, &x0, &v0);
        let scale = refz.iter().map(|z| z[0].abs()).fold(0.0, f64::max);
        *ei = num.iter().zip(&refz).map(|(s, z)| (s.x[0] - z[0]).abs()).fold(0.0, f64::max) / scale;
    }
    rows.push(order_row("Duffing link (cubic = linear force at 1 mm) vs RK4 h = dt/64: order", e, 1.9, 2.1));
    rows.push(Row::check(
        "Duffing link vs RK4, dt = 25 us: max rel. error",
        format!("{:.2e}", e[2]),
        "<= 1e-3 (O(dt^2) phase error)",
        e[2] <= 1e-3,
    ));

    // Hertzian contact 1e9 N/m^1.5, 100 N preload, 150 N at 100 Hz: loses contact
    let (sys, sel, mut nl) = testing::hertz();
    let mut e = [0.0; 3];
    let mut opened = false;
    for (ei, dt) in e.iter_mut().zip([2e-5f64, 1e-5, 5e-6]) {
        let ns = (0.05 / dt).round() as usize;
        let num = integrate(
            &sys,
            sel.clone(),
            &mut nl,
            dt,
            ns,
            NewmarkParams::average_acceleration(),
            &[hertz_static_deflection()],
            &[0.0],
            hertz_force,
        )?;
        let refz = hertz_reference(dt, ns);
        opened |= refz.iter().any(|z| z[0] < 0.0);
        let scale = refz.iter().map(|z| z[0].abs()).fold(0.0, f64::max);
        *ei = num.iter().zip(&refz).map(|(s, z)| (s.x[0] - z[0]).abs()).fold(0.0, f64::max) / scale;
    }
    // the y^1.5 kink at contact onset costs O(dt^2.5) locally: window [1.8, 2.2]
    let mut r = order_row("Hertz contact oscillator with loss of contact vs RK4 h = dt/100: order", e, 1.8, 2.2);
    r.pass &= opened;
    if !opened {
        r.value.push_str(" (contact never opened)");
    }
    rows.push(r);
    rows.push(Row::check(
        "Hertz contact oscillator vs RK4, dt = 5 us: max rel. error",
        format!("{:.2e}", e[2]),
        "<= 1e-3 (O(dt^2) phase error)",
        e[2] <= 1e-3,
    ));
    Ok(())
}

/// The condensed solution equals a linear system with K + T' K_b T when f = K_b y.
fn condensation_rows(rows: &mut Vec<Row>) -> anyhow::Result<()> {
    struct Lin;
    impl Nonlinearity for Lin {
        fn dim(&self) -> usize {
            2
        }
        fn eval(&mut self, _t: f64, y: &[f64], f: &mut [f64], jac: &mut [f64]) -> Result<(), BoxError> {
            let kb = [8e3, -1e3, 2e3, 5e3];
            f[0] = kb[0] * y[0] + kb[2] * y[1];
            f[1] = kb[1] * y[0] + kb[3] * y[1];
            jac.copy_from_slice(&kb);
            Ok(())
        }
    }
    let sys = chain(30.0, true);
    let mut assembled = sys.clone();
    let ka = &mut assembled.k;
    // T rows: x1 - x3, x2; K_b column-major [8e3, -1e3; 2e3, 5e3]
    let t = [[0.0, 1.0, 0.0, -1.0], [0.0, 0.0, 1.0, 0.0]];
    let kb = [[8e3, 2e3], [-1e3, 5e3]];
    for p in 0..4 {
        for q in 0..4 {
            for i in 0..2 {
                for j in 0..2 {
                    ka[p][q] += t[i][p] * kb[i][j] * t[j][q];
                }
            }
        }
    }
    let force = |t: f64, f: &mut [f64]| f[0] = 50.0 * (23.0 * t).sin();
    let (x0, v0) = (CHAIN_X0, CHAIN_V0);
    let sel = Selection::new(4, vec![vec![(1, 1.0), (3, -1.0)], vec![(2, 1.0)]])?;
    let a = integrate(&sys, sel, &mut Lin, 1e-3, 500, NewmarkParams::hht(-0.3), &x0, &v0, force)?;
    let b = integrate(
        &assembled,
        Selection::empty(4),
        &mut NoNonlinearity,
        1e-3,
        500,
        NewmarkParams::hht(-0.3),
        &x0,
        &v0,
        force,
    )?;
    let scale = b.iter().flat_map(|s| s.x.iter()).fold(0.0f64, |s, v| s.max(v.abs()));
    let diff =
        a.iter().zip(&b).flat_map(|(p, q)| (0..4).map(move |i| (p.x[i] - q.x[i]).abs())).fold(0.0, f64::max) / scale;
    rows.push(Row::check(
        "condensation: linear f = K_b y through T equals the assembled K + T'K_bT (HHT -0.3, 500 steps)",
        format!("max rel. difference {diff:.2e}"),
        "<= 1e-11 (round-off)",
        diff <= 1e-11,
    ));
    Ok(())
}

fn hht_rows(rows: &mut Vec<Row>) -> anyhow::Result<()> {
    // one-step map of x'' + w^2 x = 0 at w dt = 1e4, spectral radius by repeated squaring
    for alpha in [-0.1, -0.3] {
        let p = NewmarkParams::hht(alpha);
        let w: f64 = 1e4;
        let mut int = Integrator::new(
            &sparse(&[vec![1.0]]),
            &sparse(&[vec![0.0]]),
            &sparse(&[vec![w * w]]),
            Selection::empty(1),
            1.0,
            p,
            NewtonOptions::default(),
        )?;
        let mut a = [[0.0; 3]; 3];
        for j in 0..3 {
            let mut e = [0.0; 3];
            e[j] = 1.0;
            let mut st =
                int.initial_state_with_acceleration(&[e[0]], &[e[1]], &[e[2]], 0.0, &[0.0], &mut NoNonlinearity)?;
            int.step(&mut st, &[0.0], &mut NoNonlinearity)?;
            a[0][j] = st.x[0];
            a[1][j] = st.v[0];
            a[2][j] = st.a[0];
        }
        let mut log_norm = 0.0;
        for _ in 0..40 {
            let mut b = [[0.0; 3]; 3];
            for i in 0..3 {
                for j in 0..3 {
                    b[i][j] = (0..3).map(|q| a[i][q] * a[q][j]).sum();
                }
            }
            let nrm = b.iter().flatten().fold(0.0f64, |s, v| s.max(v.abs()));
            b.iter_mut().flatten().for_each(|v| *v /= nrm);
            log_norm = 2.0 * log_norm + nrm.ln();
            a = b;
        }
        let rho = (log_norm / 2f64.powi(40)).exp();
        // the coalesced roots deviate from the limit by O((w dt)^-2) ~ 3e-6 here
        rows.push(Row::rel(
            format!("HHT alpha = {alpha}: spectral radius at w dt = 1e4 vs (1+alpha)/(1-alpha)"),
            rho,
            (1.0 + alpha) / (1.0 - alpha),
            1e-5,
        ));
    }
    Ok(())
}

/// The rows of this group.
pub fn rows(_ctx: &Ctx) -> anyhow::Result<Vec<Row>> {
    let mut rows = Vec::new();
    sdof_rows(&mut rows)?;
    energy_rows(&mut rows)?;
    mdof_rows(&mut rows)?;
    nonlinear_rows(&mut rows)?;
    condensation_rows(&mut rows)?;
    hht_rows(&mut rows)?;
    Ok(rows)
}
