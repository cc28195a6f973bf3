//! Model tests: closed forms, finite differences, virtual work, symmetry, defects.

use crate::testing::{b7007c, b7010c};
use crate::*;
use std::f64::consts::PI;

fn rpm(n: f64) -> f64 {
    n * PI / 30.0
}

fn eval(b: &Bearing, delta: [f64; 5], op: OperatingPoint, defects: &[Defect]) -> BearingOutput {
    let mut st = b.new_state();
    let mut out = BearingOutput::new(b);
    b.evaluate(&delta, &op, defects, &mut st, &mut out).unwrap();
    out
}

fn op(speed_rpm: f64, cage: f64) -> OperatingPoint {
    OperatingPoint { shaft_speed: rpm(speed_rpm), cage_angle: cage, shaft_angle: 0.0 }
}

#[test]
fn validation_names_field_and_value() {
    let mut t = b7010c();
    t.f_inner = 0.5;
    let e = Bearing::new(&t, 1.0, RaceControl::Both).unwrap_err().to_string();
    assert!(e.contains("f_inner") && e.contains("0.5"), "{e}");
    let mut t = b7010c();
    t.ball_diameter = -1e-3;
    let e = Bearing::new(&t, 1.0, RaceControl::Both).unwrap_err().to_string();
    assert!(e.contains("ball_diameter") && e.contains("-0.001"), "{e}");
    let mut t = b7010c();
    t.race.poisson_ratio = f64::NAN;
    assert!(Bearing::new(&t, 1.0, RaceControl::Both).unwrap_err().to_string().contains("race.poisson_ratio"));
    let e = Bearing::new(&b7010c(), 0.5, RaceControl::Both).unwrap_err().to_string();
    assert!(e.contains("axial_sign"), "{e}");
}

#[test]
fn hertz_constants_agree_with_hamrock_brewe_closed_form() {
    // Independent path: Hamrock-Brewe's approximate k, E, K in the same Hertz formula;
    // their stated accuracy (3 % on each) bounds the difference in K_c to ~6 %.
    let b = Bearing::new(&b7010c(), 1.0, RaceControl::Both).unwrap();
    for c in [b.hertz().0, b.hertz().1] {
        let (k, e, f) = hertz::hamrock_brewe(c.r_y / c.r_x);
        let r = c.effective_radius();
        let khb = PI * k * c.reduced_modulus * (2.0 * e * r / 9.0).sqrt() / f.powf(1.5);
        assert!((khb / c.stiffness - 1.0).abs() < 0.06, "{} vs {khb}", c.stiffness);
    }
    // the inner contact is the more curved one: smaller constant
    let (ki, ko) = b.hertz_constants();
    assert!(ki < ko, "{ki} {ko}");
}

#[test]
fn zero_speed_pure_axial_matches_closed_form() {
    let b = Bearing::new(&b7010c(), 1.0, RaceControl::Both).unwrap();
    for &xi in &[2e-6, 10e-6, 30e-6] {
        let out = eval(&b, [xi, 0.0, 0.0, 0.0, 0.0], op(0.0, 0.1), &[]);
        let p = pure_axial(&b, xi);
        // both are exact to rounding (per-ball Newton to ~1e-13 D): 1e-9 relative
        assert!((out.force[0] / p.axial_force - 1.0).abs() < 1e-9, "{} {}", out.force[0], p.axial_force);
        assert!((out.stiffness[0][0] / p.axial_stiffness - 1.0).abs() < 1e-9);
        assert!((out.stiffness[1][1] / p.radial_stiffness - 1.0).abs() < 1e-9);
        assert!((out.stiffness[2][2] / p.radial_stiffness - 1.0).abs() < 1e-9);
        assert!((out.stiffness[3][3] / p.tilt_stiffness - 1.0).abs() < 1e-9);
        for ball in &out.balls {
            assert!((ball.q_inner / p.ball_load - 1.0).abs() < 1e-9);
            assert!((ball.angle_inner() - p.contact_angle).abs() < 1e-9);
            assert!((ball.angle_outer() - p.contact_angle).abs() < 1e-9);
        }
        // radial force and moments vanish by symmetry (Z >= 3)
        for i in 1..5 {
            assert!(out.force[i].abs() < 1e-9 * out.force[0], "{:?}", out.force);
        }
    }
    // the inverse
    let xi = pure_axial_displacement(&b, 500.0).unwrap();
    assert!((pure_axial(&b, xi).axial_force / 500.0 - 1.0).abs() < 1e-10);
}

fn fd_check(b: &Bearing, delta: [f64; 5], o: OperatingPoint, defects: &[Defect]) -> f64 {
    let out = eval(b, delta, o, defects);
    // steps: 1 nm and 1e-7 rad (tilt x R ~ 3 nm); central differences err O(h^2/delta^2)
    // ~ 1e-7 relative for deflections of ~10 um.
    let h = [1e-9, 1e-9, 1e-9, 1e-7, 1e-7];
    let mut worst = 0.0f64;
    for j in 0..5 {
        let mut p = delta;
        let mut m = delta;
        p[j] += h[j];
        m[j] -= h[j];
        let fp = eval(b, p, o, defects).force;
        let fm = eval(b, m, o, defects).force;
        for i in 0..5 {
            let fd = (fp[i] - fm[i]) / (2.0 * h[j]);
            // scale of row i, column j: sqrt(|K_ii K_jj|) keeps translations and tilts comparable
            let scale = (out.stiffness[i][i] * out.stiffness[j][j]).abs().sqrt();
            worst = worst.max((fd - out.stiffness[i][j]).abs() / scale);
        }
    }
    worst
}

#[test]
fn analytic_tangent_matches_central_differences() {
    let delta = [12e-6, 3e-6, -2e-6, 2e-5, -1e-5];
    for (control, speed) in [(RaceControl::Both, 0.0), (RaceControl::Both, 15000.0), (RaceControl::Outer, 20000.0)] {
        let b = Bearing::new(&b7010c(), 1.0, control).unwrap();
        let w = fd_check(&b, delta, op(speed, 0.13), &[]);
        // central differences with h = 1 nm on deflections ~ 10 um: truncation ~ 1e-7,
        // rounding ~ 1e-16 * F / h / K ~ 1e-9: 1e-5 leaves margin for the load spread.
        assert!(w < 1e-5, "{control:?} {speed}: {w}");
    }
    let b = Bearing::new(&b7007c(), -1.0, RaceControl::Both).unwrap();
    let w = fd_check(&b, [-15e-6, -4e-6, 1e-6, -1e-5, 2e-5], op(12000.0, 0.4), &[]);
    assert!(w < 1e-5, "{w}");
}

#[test]
fn virtual_work_zero_speed_force_is_gradient_of_elastic_energy() {
    // At zero speed the model is conservative: U = sum 2/5 Q delta over contacts, and
    // force = dU/d(delta) (checks the moment-arm and sign conventions independently of
    // the T_k mapping).
    let b = Bearing::new(&b7010c(), 1.0, RaceControl::Both).unwrap();
    let (ki, ko) = b.hertz_constants();
    let energy = |d: [f64; 5]| -> f64 {
        let out = eval(&b, d, op(0.0, 0.2), &[]);
        out.balls
            .iter()
            .map(|x| {
                0.4 * x.q_inner * (x.q_inner / ki).powf(2.0 / 3.0) + 0.4 * x.q_outer * (x.q_outer / ko).powf(2.0 / 3.0)
            })
            .sum()
    };
    let delta = [10e-6, 4e-6, -3e-6, 3e-5, 2e-5];
    let out = eval(&b, delta, op(0.0, 0.2), &[]);
    let h = [1e-9, 1e-9, 1e-9, 1e-7, 1e-7];
    for j in 0..5 {
        let mut p = delta;
        let mut m = delta;
        p[j] += h[j];
        m[j] -= h[j];
        let g = (energy(p) - energy(m)) / (2.0 * h[j]);
        let scale = out.force[0].abs() * if j >= 3 { b.inner_groove_radius() } else { 1.0 };
        // central difference O(h^2) plus rounding of U: 1e-6 of the axial force scale
        assert!((g - out.force[j]).abs() < 1e-6 * scale, "component {j}: dU = {g}, F = {}", out.force[j]);
    }
    // and the zero-speed tangent is symmetric (Hessian of U)
    for i in 0..5 {
        for j in 0..5 {
            let s = (out.stiffness[i][i] * out.stiffness[j][j]).sqrt();
            assert!((out.stiffness[i][j] - out.stiffness[j][i]).abs() < 1e-9 * s);
        }
    }
}

#[test]
fn sign_conventions_radial_and_tilt() {
    let b = Bearing::new(&b7010c(), 1.0, RaceControl::Both).unwrap();
    let base = eval(&b, [10e-6, 0.0, 0.0, 0.0, 0.0], op(0.0, 0.0), &[]);
    let dy = eval(&b, [10e-6, 2e-6, 0.0, 0.0, 0.0], op(0.0, 0.0), &[]);
    assert!(dy.force[1] > 0.0 && base.force[1].abs() < 1e-9);
    // ball 0 at azimuth 0 (+y) is the most loaded one under +y
    let qmax = dy.balls.iter().map(|x| x.q_inner).fold(0.0, f64::max);
    assert_eq!(dy.balls[0].q_inner, qmax);
    let dz = eval(&b, [10e-6, 0.0, 2e-6, 0.0, 0.0], op(0.0, 0.0), &[]);
    assert!(dz.force[2] > 0.0);
    let ry = eval(&b, [10e-6, 0.0, 0.0, 1e-4, 0.0], op(0.0, 0.0), &[]);
    assert!(ry.force[3] > 0.0);
    // rot_y > 0 moves the +z side's groove centres along +x: balls near 90 deg load up
    let k90 = 5; // ball 5 at 85.7 deg
    assert!(ry.balls[k90].q_inner > base.balls[k90].q_inner);
}

#[test]
fn mirror_symmetry_of_axial_sign() {
    // Reflection x -> -x: ux, rot_y, rot_z change sign; speed (about x) does not.
    let bp = Bearing::new(&b7010c(), 1.0, RaceControl::Both).unwrap();
    let bm = Bearing::new(&b7010c(), -1.0, RaceControl::Both).unwrap();
    let d = [11e-6, 3e-6, -1e-6, 2e-5, 1e-5];
    let dm = [-d[0], d[1], d[2], -d[3], -d[4]];
    let m = [-1.0, 1.0, 1.0, -1.0, -1.0];
    for speed in [0.0, 18000.0] {
        let a = eval(&bp, d, op(speed, 0.3), &[]);
        let c = eval(&bm, dm, op(speed, 0.3), &[]);
        for i in 0..5 {
            // same arithmetic up to sign: rounding only
            assert!((a.force[i] - m[i] * c.force[i]).abs() < 1e-9 * a.force[0].abs(), "{i}");
            for j in 0..5 {
                let s = (a.stiffness[i][i] * a.stiffness[j][j]).abs().sqrt();
                assert!((a.stiffness[i][j] - m[i] * m[j] * c.stiffness[i][j]).abs() < 1e-9 * s);
            }
        }
    }
}

#[test]
fn centrifugal_force_turns_contact_angles_and_softens_radially() {
    // Paper 2.1: speed raises the inner contact angle, lowers the outer one; at a rigid
    // preload the inner contact unloads and the radial stiffness falls.
    let b = Bearing::new(&b7010c(), 1.0, RaceControl::Both).unwrap();
    let mut last_kyy = f64::INFINITY;
    let mut last = None;
    for n in [0.0, 5000.0, 10000.0, 15000.0, 20000.0] {
        let out = eval(&b, [10e-6, 0.0, 0.0, 0.0, 0.0], op(n, 0.0), &[]);
        let ball = out.balls[0];
        if let Some((ai, ao)) = last {
            assert!(ball.angle_inner() > ai && ball.angle_outer() < ao, "{n}: {ball:?}");
        }
        assert!(out.stiffness[1][1] < last_kyy, "{n}: {}", out.stiffness[1][1]);
        last_kyy = out.stiffness[1][1];
        last = Some((ball.angle_inner(), ball.angle_outer()));
        assert!(ball.q_outer > ball.q_inner || n == 0.0);
    }
}

#[test]
fn ball_loads_are_harris_formulas() {
    let b = Bearing::new(&b7010c(), 1.0, RaceControl::Both).unwrap();
    let w = rpm(20000.0);
    let (fc, mg) = b.ball_loads(w);
    let g = 7.5 / 65.0 * 15f64.to_radians().cos();
    let wc = 0.5 * w * (1.0 - g);
    let wb = 0.5 * 65.0 / 7.5 * w * (1.0 - g * g);
    let m = 3200.0 * PI * 7.5e-3f64.powi(3) / 6.0;
    assert!((fc / (0.5 * m * 65e-3 * wc * wc) - 1.0).abs() < 1e-12);
    assert!((mg / (0.1 * m * 7.5e-3f64.powi(2) * wb * wc * 15f64.to_radians().sin()) - 1.0).abs() < 1e-12);
    assert_eq!(b.ball_loads(-w), (fc, mg));
}

#[test]
fn gyroscopic_moment_balance() {
    // Independent 3D check of the traction directions: the ball's angular velocity from
    // no-slip rolling on the stationary outer race, its angular momentum H = J w, and
    // dH/dt by differencing along the orbit, against the moment of the model's
    // tractions (c_i t_i at the inner contact, -c_o t_o at the outer one) about the
    // ball centre.
    for &sign in &[1.0, -1.0] {
        for &speed in &[rpm(20000.0), -rpm(20000.0)] {
            let b = Bearing::new(&b7010c(), sign, RaceControl::Both).unwrap();
            let (_, mg) = b.ball_loads(speed);
            let (d, dm) = (7.5e-3, 65e-3);
            let alpha = 15f64.to_radians();
            let wc = b.kinematics().cage_speed(speed, 0.0);
            let j = b.ball_inertia();
            let frame = |phi: f64| {
                let ex = [1.0, 0.0, 0.0];
                let er = [0.0, phi.cos(), phi.sin()];
                let et = [0.0, -phi.sin(), phi.cos()];
                (ex, er, et)
            };
            let comb = |a: [f64; 3], x: f64, c: [f64; 3], y: f64| {
                [a[0] * x + c[0] * y, a[1] * x + c[1] * y, a[2] * x + c[2] * y]
            };
            let cross = |a: [f64; 3], c: [f64; 3]| {
                [a[1] * c[2] - a[2] * c[1], a[2] * c[0] - a[0] * c[2], a[0] * c[1] - a[1] * c[0]]
            };
            let omega = |phi: f64| {
                let (ex, er, et) = frame(phi);
                let ea = [sign * ex[0], 0.0, 0.0];
                let n = comb(ea, alpha.sin(), er, alpha.cos());
                let t = comb(ea, alpha.cos(), er, -alpha.sin());
                // Absolute angular velocity w = w_c e_x + w_R t (spin about the contact
                // tangent relative to the cage); no slip at the outer contact:
                // v_centre + w x (D/2 n) = 0, solved along e_theta for w_R.
                let dot = |a: [f64; 3], c: [f64; 3]| a[0] * c[0] + a[1] * c[1] + a[2] * c[2];
                let v = wc * dm / 2.0;
                let base = v + wc * 0.5 * d * dot(cross(ex, n), et);
                let wr = -base / (0.5 * d * dot(cross(t, n), et));
                [wc * ex[0] + wr * t[0], wr * t[1], wr * t[2]]
            };
            let phi = 0.7;
            let dt = 1e-7;
            let hp = omega(phi + wc * dt);
            let hm = omega(phi - wc * dt);
            let dhdt: Vec<f64> = (0..3).map(|i| j * (hp[i] - hm[i]) / (2.0 * dt)).collect();
            // model tractions (lambda_i = lambda_o = 1, alpha_i = alpha_o = alpha)
            let (ex, er, _) = frame(phi);
            let ea = [sign * ex[0], 0.0, 0.0];
            let n = comb(ea, alpha.sin(), er, alpha.cos());
            let t = comb(ea, alpha.cos(), er, -alpha.sin());
            let c = mg / d;
            let pi_ = [-0.5 * d * n[0], -0.5 * d * n[1], -0.5 * d * n[2]];
            let po = [0.5 * d * n[0], 0.5 * d * n[1], 0.5 * d * n[2]];
            let fi = [c * t[0], c * t[1], c * t[2]];
            let fo = [-c * t[0], -c * t[1], -c * t[2]];
            let mi = cross(pi_, fi);
            let mo = cross(po, fo);
            let mom: Vec<f64> = (0..3).map(|i| mi[i] + mo[i]).collect();
            let norm = dhdt.iter().map(|x| x * x).sum::<f64>().sqrt();
            let err = (0..3).map(|i| (mom[i] - dhdt[i]).powi(2)).sum::<f64>().sqrt();
            // The rolling-derived spin equals the kinematics crate's
            // d_m/(2D) (1 - gamma^2) w exactly; dH/dt by central differences with
            // w_c dt = 2e-4 rad: O(1e-8) error. 1e-6 tolerance; a wrong sign gives 200 %.
            assert!(err < 1e-6 * norm, "sign {sign} speed {speed}: {mom:?} vs {dhdt:?}");
        }
    }
}

#[test]
fn unloaded_balls_carry_zero_load_without_nan() {
    for speed in [0.0, 15000.0] {
        let b = Bearing::new(&b7010c(), 1.0, RaceControl::Both).unwrap();
        // large -y displacement: balls near +y lose the inner contact (at -20 um a
        // ball at speed slides along the outer groove under its gyroscopic traction
        // and may just touch the inner race: take -40 um)
        let out = eval(&b, [5e-6, -40e-6, 0.0, 0.0, 0.0], op(speed, 0.05), &[]);
        assert!(out.force.iter().all(|f| f.is_finite()));
        assert!(out.stiffness.iter().flatten().all(|f| f.is_finite()));
        assert_eq!(out.balls[0].q_inner, 0.0);
        if speed > 0.0 {
            // the centrifugal force holds the ball on the outer race
            let (fc, _) = b.ball_loads(rpm(speed));
            assert!((out.balls[0].q_outer * out.balls[0].angle_outer().cos() / fc - 1.0).abs() < 0.05);
        } else {
            assert_eq!(out.balls[0].q_outer, 0.0);
        }
        // a completely unloaded bearing: the inner ring backed off by 60 um (at a few
        // um of clearance the centrifugal force rolls the balls down the outer groove
        // and wedges them against the inner race: that is still a loaded bearing)
        let out = eval(&b, [-60e-6, 0.0, 0.0, 0.0, 0.0], op(speed, 0.0), &[]);
        assert!(out.force.iter().all(|&f| f == 0.0), "{:?}", out.force);
        assert!(out.stiffness.iter().flatten().all(|&k| k == 0.0));
        assert!(out.balls.iter().all(|x| x.q_inner == 0.0));
    }
}

#[test]
fn warm_start_reproduces_cold_solution() {
    let b = Bearing::new(&b7010c(), 1.0, RaceControl::Both).unwrap();
    let mut st = b.new_state();
    let mut out = BearingOutput::new(&b);
    let o = op(12000.0, 0.2);
    b.evaluate(&[10e-6, 1e-6, 0.0, 0.0, 0.0], &o, &[], &mut st, &mut out).unwrap();
    let cold_iters = st.iterations;
    let d2 = [10.1e-6, 1.05e-6, 0.0, 0.0, 0.0];
    b.evaluate(&d2, &o, &[], &mut st, &mut out).unwrap();
    assert!(st.iterations < cold_iters, "{} vs {cold_iters}", st.iterations);
    let cold = eval(&b, d2, o, &[]);
    for i in 0..5 {
        assert!((cold.force[i] - out.force[i]).abs() < 1e-9 * cold.force[0]);
    }
}

#[test]
fn input_errors_are_clear() {
    let b = Bearing::new(&b7010c(), 1.0, RaceControl::Both).unwrap();
    let mut st = b.new_state();
    let mut out = BearingOutput::new(&b);
    let e = b.evaluate(&[f64::NAN, 0.0, 0.0, 0.0, 0.0], &op(0.0, 0.0), &[], &mut st, &mut out).unwrap_err();
    assert!(e.to_string().contains("ux"), "{e}");
    let long = Defect { race: Race::Outer, position: 0.0, length: 1.0, depth: 1e-4 };
    let e = b.evaluate(&[1e-5, 0.0, 0.0, 0.0, 0.0], &op(0.0, 0.0), &[long], &mut st, &mut out).unwrap_err();
    assert!(e.to_string().contains("length") && e.to_string().contains("#0"), "{e}");
    let neg = Defect { race: Race::Inner, position: 0.0, length: 1e-3, depth: -1e-4 };
    let e = b.evaluate(&[1e-5, 0.0, 0.0, 0.0, 0.0], &op(0.0, 0.0), &[neg], &mut st, &mut out).unwrap_err();
    assert!(e.to_string().contains("depth"), "{e}");
    let other = Bearing::new(&b7007c(), 1.0, RaceControl::Both).unwrap();
    let mut wrong = other.new_state();
    let e = b.evaluate(&[1e-5, 0.0, 0.0, 0.0, 0.0], &op(0.0, 0.0), &[], &mut wrong, &mut out).unwrap_err();
    assert!(matches!(e, BearingError::SizeMismatch { .. }));
}

/// Independent defect geometry: a circle of radius r whose centre lies on the ray at
/// angle e from the edge point (R, 0), at the distance where it touches the edge;
/// bisection on the centre distance.
fn touching_distance(rr: f64, r: f64, e: f64, outer: bool) -> f64 {
    let f = |rho: f64| ((rho * e.cos() - rr).powi(2) + (rho * e.sin()).powi(2)).sqrt() - r;
    let (mut lo, mut hi) = if outer { (rr - r, rr) } else { (rr, rr + r) };
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        // outer: distance to the edge decreases as rho grows towards R; inner: increases
        let fm = f(mid);
        if (fm > 0.0) == outer {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn defect_geometry_law_of_cosines() {
    let b = Bearing::new(&b7010c(), 1.0, RaceControl::Both).unwrap();
    let r = 3.75e-3;
    for (race, outer) in [(Race::Outer, true), (Race::Inner, false)] {
        let rr = b.race_radius(race);
        let len = 1e-3;
        let span = len / rr;
        let df = Defect { race, position: 0.4, length: len, depth: 1.0 };
        for &frac in &[0.0, 0.1, 0.3, 0.5, 0.7, 0.95] {
            let phi = 0.4 + frac * span;
            let (si, so) = b.defect_offsets(phi, 0.0, &[df]);
            let e = if frac <= 0.5 { frac * span } else { span - frac * span };
            let rho = touching_distance(rr, r, e, outer);
            let expect = if outer { rho - (rr - r) } else { (rr + r) - rho };
            let got = if outer { so } else { si };
            // bisection to rounding: 1e-15 m absolute
            assert!((got - expect).abs() < 1e-15, "{race:?} {frac}: {got} vs {expect}");
            assert_eq!(if outer { si } else { so }, 0.0);
        }
        // flat-edge estimate at mid-defect: r - sqrt(r^2 - (L/2)^2) ~ 33.4 um; the race
        // curvature changes it by O(r/R) ~ 10 %
        let (si, so) = b.defect_offsets(0.4 + 0.5 * span, 0.0, &[df]);
        let flat = r - (r * r - 0.25 * len * len).sqrt();
        let got = if outer { so } else { si };
        assert!((got / flat - 1.0).abs() < 0.15, "{got} vs {flat}");
        // outside: nothing; depth cap
        assert_eq!(b.defect_offsets(0.39, 0.0, &[df]), (0.0, 0.0));
        let shallow = Defect { depth: 5e-6, ..df };
        let (si, so) = b.defect_offsets(0.4 + 0.5 * span, 0.0, &[shallow]);
        assert_eq!(si.max(so), 5e-6);
    }
    // an inner defect turns with the shaft
    let rr = b.race_radius(Race::Inner);
    let di = Defect { race: Race::Inner, position: 1.0, length: 1e-3, depth: 1.0 };
    let a = b.defect_offsets(1.0 + 0.2e-3 / rr, 0.0, &[di]);
    let moved = b.defect_offsets(1.0 + 0.2e-3 / rr + 0.5, 0.5, &[di]);
    assert!((a.0 - moved.0).abs() < 1e-15 && a.0 > 0.0);
    // two defects on the same race, far apart, act independently
    let d2 = [di, Defect { position: 3.0, ..di }];
    assert_eq!(b.defect_offsets(3.0 + 0.2e-3 / rr, 0.0, &d2), b.defect_offsets(1.0 + 0.2e-3 / rr, 0.0, &d2));
}

#[test]
fn ball_in_outer_defect_lowers_radial_stiffness() {
    let b = Bearing::new(&b7010c(), 1.0, RaceControl::Both).unwrap();
    let rr = b.race_radius(Race::Outer);
    let df = Defect { race: Race::Outer, position: -0.5e-3 / rr, length: 1e-3, depth: 0.5e-3 };
    let o = op(1000.0, 0.0); // ball 0 at the defect's middle, on +y
    let d = [10e-6, 0.0, 0.0, 0.0, 0.0];
    let healthy = eval(&b, d, o, &[]);
    let damaged = eval(&b, d, o, &[df]);
    // a 1 mm defect lets a 7.5 mm ball sink ~30 um: more than the ~5 um deflection, the
    // ball leaves the inner race; only its centrifugal force (0.05 N at 1000 rpm)
    // presses it into the defect
    assert_eq!(damaged.balls[0].q_inner, 0.0);
    let (fc, _) = b.ball_loads(o.shaft_speed);
    assert!((damaged.balls[0].q_outer / fc - 1.0).abs() < 0.01, "{:?}", damaged.balls[0]);
    assert!(damaged.stiffness[1][1] < healthy.stiffness[1][1]);
    // the net radial force points away from the defect's side (-y pushes the ring)
    assert!(damaged.force[1] < 0.0);
    // the tangent stays consistent with finite differences with a ball in the defect
    let w = fd_check(&b, [10e-6, 1e-6, 0.0, 0.0, 0.0], OperatingPoint { cage_angle: 0.02, ..o }, &[df]);
    assert!(w < 1e-5, "{w}");
}

/// Rigid-shaft pair: bearing k at axial position x_k (m) with sign s_k and rigid
/// preload offset e (m, along each bearing's loaded direction). Returns the pair's
/// force and stiffness on the shaft's 5 DOFs at x = 0.
fn pair(bs: &[(&Bearing, f64)], e: f64, q: [f64; 5], o: OperatingPoint) -> ([f64; 5], [[f64; 5]; 5]) {
    let mut f = [0.0; 5];
    let mut k = [[0.0; 5]; 5];
    for &(b, x) in bs {
        // uy(x) = uy + x rot_z, uz(x) = uz - x rot_y
        let bmat = [
            [1.0, 0.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0, x],
            [0.0, 0.0, 1.0, -x, 0.0],
            [0.0, 0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 0.0, 1.0],
        ];
        let mut d = [0.0; 5];
        for i in 0..5 {
            for j in 0..5 {
                d[i] += bmat[i][j] * q[j];
            }
        }
        d[0] += b.axial_sign() * e;
        let out = eval(b, d, o, &[]);
        for i in 0..5 {
            for j in 0..5 {
                f[j] += bmat[i][j] * out.force[i];
                for l in 0..5 {
                    for m in 0..5 {
                        k[j][m] += bmat[i][j] * out.stiffness[i][l] * bmat[l][m];
                    }
                }
            }
        }
    }
    (f, k)
}

#[test]
fn rigidly_preloaded_pairs_o_versus_x() {
    let t = b7010c();
    let plus = Bearing::new(&t, 1.0, RaceControl::Both).unwrap();
    let minus = Bearing::new(&t, -1.0, RaceControl::Both).unwrap();
    let l = 0.03;
    let o_pair = [(&plus, -l / 2.0), (&minus, l / 2.0)];
    let x_pair = [(&minus, -l / 2.0), (&plus, l / 2.0)];
    for speed in [0.0, 10000.0] {
        let o = op(speed, 0.0);
        let (fo, ko) = pair(&o_pair, 10e-6, [0.0; 5], o);
        let (fx, kx) = pair(&x_pair, 10e-6, [0.0; 5], o);
        // preload balanced internally: zero net force (symmetry, rounding only)
        for i in 0..5 {
            assert!(fo[i].abs() < 1e-6 && fx[i].abs() < 1e-6, "{fo:?} {fx:?}");
        }
        // same translational stiffness, larger tilt stiffness for O (apexes spread)
        assert!((ko[0][0] / kx[0][0] - 1.0).abs() < 1e-9 && (ko[1][1] / kx[1][1] - 1.0).abs() < 1e-9);
        assert!(ko[3][3] > 1.5 * kx[3][3], "{} {}", ko[3][3], kx[3][3]);
        // static equilibrium under an external thrust F: Newton on ux with K_xx
        let fext = 800.0;
        let mut ux = 0.0;
        for _ in 0..30 {
            let (f, k) = pair(&o_pair, 10e-6, [ux, 0.0, 0.0, 0.0, 0.0], o);
            ux -= (f[0] - fext) / k[0][0];
        }
        let (f, _) = pair(&o_pair, 10e-6, [ux, 0.0, 0.0, 0.0, 0.0], o);
        assert!((f[0] - fext).abs() < 1e-6 * fext);
        // the +1 bearing carries more, the -1 bearing less, and the difference is F
        let a = eval(&plus, [ux + 10e-6, 0.0, 0.0, 0.0, 0.0], o, &[]).force[0];
        let bm = eval(&minus, [ux - 10e-6, 0.0, 0.0, 0.0, 0.0], o, &[]).force[0];
        assert!(a > fext / 2.0 && bm < 0.0 && (a + bm - fext).abs() < 1e-6 * fext);
    }
}

#[test]
fn constant_force_preload() {
    for (t, sign) in [(b7007c(), 1.0), (b7007c(), -1.0), (b7010c(), 1.0)] {
        let b = Bearing::new(&t, sign, RaceControl::Both).unwrap();
        let mut st = b.new_state();
        let mut out = BearingOutput::new(&b);
        for speed in [0.0, 10000.0, 20000.0] {
            let o = op(speed, 0.1);
            let ux = solve_axial_displacement(&b, 250.0, [1e-6, 0.0, 0.0, 0.0], &o, &[], &mut st, &mut out).unwrap();
            let f = eval(&b, [ux, 1e-6, 0.0, 0.0, 0.0], o, &[]).force[0];
            // solver tolerance 1e-9 relative
            assert!((sign * f / 250.0 - 1.0).abs() < 2e-9, "{speed}: {f}");
            assert!(sign * ux > 0.0);
        }
        // zero speed and no radial displacement: the closed form
        let ux = solve_axial_displacement(&b, 250.0, [0.0; 4], &op(0.0, 0.0), &[], &mut st, &mut out).unwrap();
        let xi = pure_axial_displacement(&b, 250.0).unwrap();
        assert!((sign * ux - xi).abs() < 1e-6 * xi);
    }
    let b = Bearing::new(&b7007c(), 1.0, RaceControl::Both).unwrap();
    let mut st = b.new_state();
    let mut out = BearingOutput::new(&b);
    let e = solve_axial_displacement(&b, -3.0, [0.0; 4], &op(0.0, 0.0), &[], &mut st, &mut out).unwrap_err();
    assert!(e.to_string().contains("-3"), "{e}");
}

#[test]
fn batch_evaluation_equals_sequential() {
    let b = Bearing::new(&b7010c(), 1.0, RaceControl::Both).unwrap();
    let cases: Vec<_> =
        (0..40).map(|i| ([10e-6, 1e-6, 0.0, 0.0, 0.0], op(500.0 * i as f64, 0.01 * i as f64))).collect();
    let par = b.evaluate_batch(&cases, &[]).unwrap();
    for (c, p) in cases.iter().zip(&par) {
        let s = eval(&b, c.0, c.1, &[]);
        // warm vs cold start converge to the same root: rounding-level differences
        for i in 0..5 {
            assert!((s.force[i] - p.force[i]).abs() < 1e-9 * s.force[0]);
        }
        assert!((s.stiffness[1][1] / p.stiffness[1][1] - 1.0).abs() < 1e-9);
    }
}

#[test]
fn batch_evaluation_is_blockwise_sequential_bit_for_bit() {
    // The batch is defined as blocks of BATCH_BLOCK cases, each from a fresh state and
    // warm-started within the block: the same arithmetic with or without the
    // `parallel` feature, so the results must be equal to the last bit.
    let b = Bearing::new(&b7010c(), 1.0, RaceControl::Both).unwrap();
    let cases: Vec<_> = (0..3 * BATCH_BLOCK + 3)
        .map(|i| ([10e-6, 1e-6 + 1e-8 * i as f64, 0.0, 0.0, 0.0], op(12000.0 + 100.0 * i as f64, 0.01 * i as f64)))
        .collect();
    let batch = b.evaluate_batch(&cases, &[]).unwrap();
    assert_eq!(batch.len(), cases.len());
    for (n, chunk) in cases.chunks(BATCH_BLOCK).enumerate() {
        let mut st = b.new_state();
        for (i, (d, o)) in chunk.iter().enumerate() {
            let mut out = BearingOutput::new(&b);
            b.evaluate(d, o, &[], &mut st, &mut out).unwrap();
            assert_eq!(out, batch[n * BATCH_BLOCK + i], "case {}", n * BATCH_BLOCK + i);
        }
    }
    // the first error in case order is the one returned
    let mut bad = cases.clone();
    bad[5].0[0] = 1.0;
    bad[BATCH_BLOCK + 1].0[1] = 1.0;
    let e = b.evaluate_batch(&bad, &[]).unwrap_err().to_string();
    assert!(e.contains("ux") && !e.contains("uy"), "{e}");
}

/// Bearing types like those of the catalogue and beyond it: the paper's two (hybrid
/// and steel), a deep-groove bearing (alpha_0 = 0), 25 and 40 degree angular-contact
/// bearings, loose conformities, a small and a large spindle bearing.
fn catalogue_like_types() -> Vec<BearingType> {
    let steel = Elastic::STEEL;
    let si3n4 = Elastic::SILICON_NITRIDE;
    let mk = |name: &str, z, d: f64, dm: f64, deg: f64, fi, fo, ball| BearingType {
        name: name.into(),
        n_balls: z,
        ball_diameter: d,
        pitch_diameter: dm,
        contact_angle: deg.to_radians(),
        f_inner: fi,
        f_outer: fo,
        ball,
        race: steel,
    };
    vec![
        b7010c(),
        b7007c(),
        mk("6205-like", 9, 7.938e-3, 38.5e-3, 0.0, 0.515, 0.525, steel),
        mk("7010E-like", 21, 7.5e-3, 65e-3, 25.0, 0.52, 0.53, steel),
        mk("7010B-like", 20, 7.938e-3, 65e-3, 40.0, 0.52, 0.53, steel),
        mk("loose", 17, 6.5e-3, 49e-3, 15.0, 0.54, 0.56, si3n4),
        mk("7002C-like", 12, 4.0e-3, 23.5e-3, 15.0, 0.52, 0.53, si3n4),
        mk("7020C-like", 26, 12.7e-3, 125e-3, 15.0, 0.52, 0.52, steel),
    ]
}

fn speeds_grid(b: &Bearing) -> Vec<f64> {
    let lim = b.limiting_speed() * 30.0 / PI;
    let max = b.max_speed() * 30.0 / PI;
    let mut v = vec![
        0.0, 0.01, 0.1, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 70.0, 100.0, 200.0, 500.0, 1000.0, 2000.0, 3000.0,
        5000.0, 7500.0, 10000.0, 12500.0, 15000.0, 17500.0, 20000.0,
    ];
    v.extend([0.5 * lim, lim, 0.5 * (lim + max), max]);
    v
}

#[test]
fn every_type_solves_over_dense_speed_grid() {
    // Rigid axial displacements from pulled apart through zero-load contact (the
    // degenerate onset of both Hertz contacts) to a heavy preload, with and without a
    // small radial/tilt offset, at every speed from rest to the admissible maximum, in
    // both axial directions and both race controls. Every evaluation must succeed, be
    // finite and satisfy each ball's equilibrium to the solver's acceptance level.
    let mut n = 0;
    for t in catalogue_like_types() {
        for (sign, control) in [(1.0, RaceControl::Both), (-1.0, RaceControl::Both), (1.0, RaceControl::Outer)] {
            let b = Bearing::new(&t, sign, control).unwrap();
            let a0 = b.a0();
            let uxs = [-0.9 * a0, -0.3 * a0, -2e-6, -1e-9, 0.0, 1e-12, 1e-10, 1e-9, 1e-7, 2e-6, 10e-6, 25e-6];
            let mut warm = b.new_state();
            for &rpm_ in &speeds_grid(&b) {
                for &ux in &uxs {
                    for extra in [[0.0; 4], [2e-6, -1e-6, 1e-4, 0.0]] {
                        let delta = [sign * ux, extra[0], extra[1], extra[2], extra[3]];
                        let o = op(rpm_, 0.07);
                        let mut st = b.new_state();
                        let mut out = BearingOutput::new(&b);
                        b.evaluate(&delta, &o, &[], &mut st, &mut out)
                            .unwrap_or_else(|e| panic!("{} sign {sign} {control:?} {rpm_} rpm {delta:?}: {e}", t.name));
                        assert!(out.force.iter().chain(out.stiffness.iter().flatten()).all(|v| v.is_finite()));
                        assert!(out.balls.iter().all(|x| x.q_inner >= 0.0 && x.q_outer >= 0.0));
                        let ratio = b.residual_ratio(&delta, &o, &[], &st);
                        assert!(
                            ratio <= 1.0,
                            "{} {rpm_} rpm {delta:?}: residual {ratio} x the acceptance level",
                            t.name
                        );
                        // the warm-started sweep (the way a time integration calls it)
                        b.evaluate(&delta, &o, &[], &mut warm, &mut out).unwrap();
                        n += 1;
                    }
                }
            }
        }
    }
    assert!(n > 5000, "{n}");
}

#[test]
fn every_type_carries_constant_preloads_at_every_speed() {
    // Constant-force preloads from a light touch to a heavy spring, from rest to the
    // admissible maximum speed: the displacement solve converges and reproduces the
    // force (its tolerance, 1e-9 relative, with a factor 2 for the re-evaluation).
    for t in catalogue_like_types() {
        let b = Bearing::new(&t, -1.0, RaceControl::Both).unwrap();
        let mut st = b.new_state();
        let mut out = BearingOutput::new(&b);
        for &rpm_ in &speeds_grid(&b) {
            for f in [0.5, 10.0, 100.0, 250.0, 500.0, 1000.0] {
                let o = op(rpm_, 0.0);
                let ux = solve_axial_displacement(&b, f, [0.0; 4], &o, &[], &mut st, &mut out)
                    .unwrap_or_else(|e| panic!("{} {rpm_} rpm {f} N: {e}", t.name));
                // the solver stops at 1e-9 relative in force or at a bracket of 1e-15 m
                // in displacement (K_xx x 1e-15 m), doubled for margin
                let tol = 2e-9 * f + 2.0 * out.stiffness[0][0] * 1e-15;
                assert!((-out.force[0] - f).abs() < tol, "{} {rpm_} rpm {f} N: {:?}", t.name, out.force);
                assert!(ux.is_finite() && ux.abs() <= b.max_displacement());
            }
        }
    }
}

#[test]
fn bracketed_fallback_finds_the_newton_root() {
    // Where Newton converges, the bracketed polar search alone lands on the same ball
    // centre: both solve to round-off, 1e-12 D leaves room for the conditioning of
    // lightly loaded balls.
    let mut compared = 0;
    for t in [b7010c(), b7007c()] {
        let b = Bearing::new(&t, 1.0, RaceControl::Both).unwrap();
        let d = t.ball_diameter;
        for rpm_ in [0.0, 1000.0, 12000.0, 20000.0] {
            for delta in [[10e-6, 0.0, 0.0, 0.0, 0.0], [12e-6, 3e-6, -2e-6, 2e-5, -1e-5], [5e-6, -20e-6, 0.0, 0.0, 0.0]]
            {
                for k in 0..t.n_balls {
                    let (newton, brk, loaded) = b.ball_by_both(k, &delta, &op(rpm_, 0.1));
                    if let (Some(xn), true) = (newton, loaded) {
                        let xb = brk.unwrap_or_else(|| panic!("{} {rpm_} {delta:?} ball {k}", t.name));
                        let err = ((xn[0] - xb[0]).powi(2) + (xn[1] - xb[1]).powi(2)).sqrt();
                        assert!(err < 1e-12 * d, "{} {rpm_} {delta:?} ball {k}: {xn:?} vs {xb:?}", t.name);
                        compared += 1;
                    }
                }
            }
        }
    }
    assert!(compared > 400, "{compared}");
}

#[test]
fn near_zero_load_low_speed_states_converge() {
    // The shipped model's failure: rings at zero-load contact (delta = 0, the start of
    // a constant-force preload) at 0.1 - 50 rpm. The per-ball equilibrium exists (each
    // ball wedges between the races under its tiny centrifugal force): the solve must
    // give it, with a force that vanishes with the speed (F_c ~ speed^2).
    for t in [b7007c(), b7010c()] {
        for sign in [1.0, -1.0] {
            let b = Bearing::new(&t, sign, RaceControl::Both).unwrap();
            let mut last: Option<(f64, f64)> = None;
            for rpm_ in [0.1, 1.0, 10.0, 50.0] {
                let mut st = b.new_state();
                let mut out = BearingOutput::new(&b);
                b.evaluate(&[0.0; 5], &op(rpm_, 0.0), &[], &mut st, &mut out).unwrap();
                let (fc, _) = b.ball_loads(rpm(rpm_));
                let fx = sign * out.force[0];
                eprintln!("{} {sign} {rpm_}: fx {fx:e} fc {fc:e}", t.name);
                assert!(fx > 0.0);
                // The wedge: a ball slid by s along the groove meets an interference
                // ~ s^2, a load Q ~ s^3 and a turn of the contact normals ~ s; the
                // tangential balance Q s ~ F_c gives Q ~ F_c^(3/4). The exponent between
                // neighbouring speeds: 0.75 to within the gyroscopic traction's share
                // and the speed dependence of the wedge angles (+-0.05).
                if let Some((f0, c0)) = last {
                    let slope = (fx / f0).ln() / (fc / c0).ln();
                    assert!((slope - 0.75).abs() < 0.05, "{rpm_}: slope {slope}");
                }
                last = Some((fx, fc));
            }
        }
    }
}

#[test]
fn pulled_apart_rings_carry_no_load() {
    // Pulled apart along the unloading direction by more than the clearance
    // 2 A0 sin(alpha_0), the full-torus grooves would pinch each ball between their
    // reverse flanks (the old -3.8 MN of a B7010C at -1 mm): an angular-contact ring
    // has no raceway there, the rings separate. Exactly zero at rest and at speed.
    for t in [b7010c(), b7007c()] {
        for sign in [1.0, -1.0] {
            let b = Bearing::new(&t, sign, RaceControl::Both).unwrap();
            let a0 = b.a0();
            for frac in [0.2, 0.5, 0.52, 0.55, 0.7, 0.9, 1.0] {
                for rpm_ in [0.0, 1.0, 5000.0, 20000.0] {
                    // beyond 0.6 A0 (clearance 0.52 A0 for 15 deg) a radial push of 5 um
                    // cannot bring a ball back within -alpha_0 of the groove bottom
                    let radials: &[f64] = if frac >= 0.6 { &[0.0, 5e-6] } else { &[0.0] };
                    for &radial in radials {
                        let out = eval(&b, [-sign * frac * a0, radial, 0.0, 0.0, 0.0], op(rpm_, 0.0), &[]);
                        assert!(out.force.iter().all(|&f| f == 0.0), "{frac} {rpm_}: {:?}", out.force);
                        assert!(out.balls.iter().all(|x| x.q_inner == 0.0));
                    }
                }
            }
        }
    }
    // the deep-groove bearing has both flanks: pulled back, it carries thrust the other
    // way (its contact angles turn negative)
    let t = &catalogue_like_types()[2];
    let b = Bearing::new(t, 1.0, RaceControl::Both).unwrap();
    let out = eval(&b, [-20e-6, 0.0, 0.0, 0.0, 0.0], op(0.0, 0.0), &[]);
    assert!(out.force[0] < 0.0 && out.balls[0].angle_inner() < 0.0, "{:?}", out.balls[0]);
}

#[test]
fn displacements_tilts_and_speeds_outside_the_range_are_refused() {
    for t in catalogue_like_types() {
        let b = Bearing::new(&t, 1.0, RaceControl::Both).unwrap();
        let (dmax, tmax) = (b.max_displacement(), b.max_tilt());
        let vmax = b.max_speed();
        let mut st = b.new_state();
        let mut out = BearingOutput::new(&b);
        let cases: Vec<([f64; 5], f64, &str)> = vec![
            ([1e-3, 0.0, 0.0, 0.0, 0.0], 0.0, "delta[0] (ux)"),
            ([-1e-3, 0.0, 0.0, 0.0, 0.0], 0.0, "delta[0] (ux)"),
            ([1.01 * dmax, 0.0, 0.0, 0.0, 0.0], 0.0, "delta[0] (ux)"),
            ([10e-6, 1.5 * dmax, 0.0, 0.0, 0.0], 0.0, "delta[1] (uy)"),
            ([10e-6, 0.0, -0.01, 0.0, 0.0], 0.0, "delta[2] (uz)"),
            ([10e-6, 0.0, 0.0, 100.0, 0.0], 0.0, "delta[3] (rot_y)"),
            ([10e-6, 0.0, 0.0, 0.0, -1.01 * tmax], 0.0, "delta[4] (rot_z)"),
            ([10e-6, 0.0, 0.0, 0.0, 0.0], 1e7 * PI / 30.0, "shaft_speed"),
            ([10e-6, 0.0, 0.0, 0.0, 0.0], -1.01 * vmax, "shaft_speed"),
            ([10e-6, 0.0, 0.0, 0.0, 0.0], f64::INFINITY, "shaft_speed"),
            ([f64::NAN, 0.0, 0.0, 0.0, 0.0], 0.0, "delta[0] (ux)"),
        ];
        for (delta, w, field) in cases {
            let o = OperatingPoint { shaft_speed: w, cage_angle: 0.0, shaft_angle: 0.0 };
            let e = b.evaluate(&delta, &o, &[], &mut st, &mut out).unwrap_err();
            let msg = e.to_string();
            assert!(msg.contains(field), "{}: {msg}", t.name);
            if !msg.contains("finite") {
                assert!(matches!(e, BearingError::OutOfRange { .. }), "{msg}");
                assert!(msg.contains("admissible range") && msg.contains(&t.name), "{msg}");
            }
        }
        // just inside the range: evaluated (the contact-stress check flags the load)
        let o = OperatingPoint { shaft_speed: 0.99 * vmax, cage_angle: 0.0, shaft_angle: 0.0 };
        b.evaluate(&[10e-6, 0.0, 0.0, 0.0, 0.0], &o, &[], &mut st, &mut out).unwrap();
        b.evaluate(&[10e-6, 0.0, 0.0, 0.0, 0.99 * tmax], &op(0.0, 0.0), &[], &mut st, &mut out).unwrap();
        b.evaluate(&[0.99 * dmax, 0.0, 0.0, 0.0, 0.0], &op(1000.0, 0.0), &[], &mut st, &mut out).unwrap();
        let p = b.max_contact_pressure(&out);
        assert!(!matches!(b.check_contact_pressure(&out), Ok(None)), "{}: {p:?}", t.name);
    }
}

#[test]
fn contact_pressure_is_flagged_and_refused() {
    let b = Bearing::new(&b7010c(), 1.0, RaceControl::Both).unwrap();
    // the paper's 10 um preload: ~1 GPa, no flag
    let out = eval(&b, [10e-6, 0.0, 0.0, 0.0, 0.0], op(1000.0, 0.0), &[]);
    let p = b.max_contact_pressure(&out);
    assert!(p.pressure > 0.5e9 && p.pressure < 2.5e9, "{p:?}");
    assert_eq!(b.check_contact_pressure(&out), Ok(None));
    // the pressure rises monotonically with the axial displacement; find the
    // classification on a fine grid and check each class occurs in order
    let mut classes = Vec::new();
    let mut last = 0.0;
    for i in 1..=300 {
        let xi = i as f64 * 1e-6;
        let out = eval(&b, [xi, 0.0, 0.0, 0.0, 0.0], op(0.0, 0.0), &[]);
        let p = b.max_contact_pressure(&out).pressure;
        assert!(p > last);
        last = p;
        let class = match b.check_contact_pressure(&out) {
            Ok(None) => 0,
            Ok(Some(w)) => {
                assert!(w.pressure > STATIC_PRESSURE_LIMIT && w.pressure <= DESTRUCTIVE_PRESSURE);
                1
            }
            Err(e) => {
                let m = e.to_string();
                assert!(m.contains("B7010C") && m.contains("Pa") && m.contains("ball"), "{m}");
                2
            }
        };
        if classes.last() != Some(&class) {
            classes.push(class);
        }
    }
    assert_eq!(classes, vec![0, 1, 2]);
    // the inner contact (the more conforming race curvature, smaller constant) is the
    // most stressed at zero speed; p scales as Q^(1/3): check against the semi-axes
    let out = eval(&b, [40e-6, 0.0, 0.0, 0.0, 0.0], op(0.0, 0.0), &[]);
    let p = b.max_contact_pressure(&out);
    assert_eq!(p.race, Race::Inner);
    let (a, bb) = b.hertz().0.semi_axes(out.balls[p.ball].q_inner);
    assert!((p.pressure / (1.5 * out.balls[p.ball].q_inner / (PI * a * bb)) - 1.0).abs() < 1e-12);
}

#[test]
fn impossible_bearing_types_are_refused() {
    type Change = fn(&mut BearingType);
    let cases: Vec<(Change, &str)> = vec![
        (|t| t.contact_angle = 3.0, "contact_angle"),
        (|t| t.contact_angle = -0.1, "contact_angle"),
        (|t| t.contact_angle = 0.5 * PI, "contact_angle"),
        (|t| t.contact_angle = f64::NAN, "contact_angle"),
        (|t| t.n_balls = 40, "n_balls"),
        (|t| t.n_balls = 2, "n_balls"),
        (|t| t.pitch_diameter = 5e-3, "pitch_diameter"),
        (|t| t.f_outer = 1.2, "f_outer"),
        (|t| t.ball.density = -1.0, "ball.density"),
        (|t| t.race.youngs_modulus = 0.0, "race.youngs_modulus"),
    ];
    for (change, field) in cases {
        let mut t = b7010c();
        change(&mut t);
        let e = Bearing::new(&t, 1.0, RaceControl::Both).unwrap_err().to_string();
        assert!(e.contains(field) && e.contains("B7010C"), "{e}");
    }
    // 27 balls of 7.5 mm fit on a 65 mm pitch circle (pi / asin(7.5/65) = 27.2)
    let mut t = b7010c();
    t.n_balls = 27;
    assert!(Bearing::new(&t, 1.0, RaceControl::Both).is_ok());
}

#[test]
fn huge_axial_force_is_refused_by_the_displacement_range() {
    let b = Bearing::new(&b7010c(), 1.0, RaceControl::Both).unwrap();
    let mut st = b.new_state();
    let mut out = BearingOutput::new(&b);
    for f in [1e6, 1e8, 1e12] {
        let e = solve_axial_displacement(&b, f, [0.0; 4], &op(0.0, 0.0), &[], &mut st, &mut out).unwrap_err();
        let m = e.to_string();
        assert!(m.contains("largest admissible axial displacement"), "{m}");
    }
    for f in [0.0, -5.0, f64::NAN] {
        let e = solve_axial_displacement(&b, f, [0.0; 4], &op(0.0, 0.0), &[], &mut st, &mut out).unwrap_err();
        assert!(e.to_string().contains("> 0"), "{e}");
    }
}

#[test]
fn tangent_is_consistent_on_the_tapered_raceway_edge() {
    // Rings pulled back to the clearance and pushed radially: the loaded balls contact
    // the reverse flank at -5 to -15 degrees, inside the edge taper. The analytic
    // tangent must still match central differences (same tolerance and reasoning as
    // analytic_tangent_matches_central_differences), and the load must fall smoothly
    // to zero towards -alpha_0.
    let b = Bearing::new(&b7010c(), 1.0, RaceControl::Both).unwrap();
    let a0 = b.a0();
    let delta = [-0.45 * a0, 30e-6, 4e-6, 1e-5, -2e-5];
    let out = eval(&b, delta, op(0.0, 0.13), &[]);
    let tapered = out.balls.iter().filter(|x| x.q_inner > 0.0 && x.angle_inner() < -5f64.to_radians()).count();
    assert!(tapered > 0, "{:?}", out.balls);
    for speed in [0.0, 8000.0] {
        let w = fd_check(&b, delta, op(speed, 0.13), &[]);
        assert!(w < 1e-5, "{speed}: {w}");
    }
    // the reverse thrust first grows, then falls continuously to zero as the rings are
    // pulled further (the contact angle runs towards -15 degrees)
    let mut last = f64::NAN;
    let mut max_step = 0.0f64;
    let mut peak = 0.0f64;
    for i in 0..=200 {
        let xi = -(0.40 + 0.2 * i as f64 / 200.0) * a0;
        let f = eval(&b, [xi, 30e-6, 0.0, 0.0, 0.0], op(0.0, 0.0), &[]).force[0];
        if last.is_finite() {
            max_step = max_step.max((f - last).abs());
        }
        peak = peak.max(f.abs());
        last = f;
    }
    assert_eq!(last, 0.0);
    assert!(peak > 10.0, "{peak}");
    // continuity: no jump larger than a few percent of the peak between steps of
    // 0.1 % A0 (a switched contact would jump by the whole load)
    assert!(max_step < 0.05 * peak, "{max_step} vs {peak}");
}

/// Largest difference between an evaluation and the straightforward reference
/// formulation (`model::reference`, cold starts): forces relative to the largest force
/// component, tangent entries relative to `sqrt(|K_ii K_jj|)`, ball loads relative to
/// the largest ball load, contact angles in radians.
fn reference_difference(
    b: &Bearing,
    delta: [f64; 5],
    o: OperatingPoint,
    defects: &[Defect],
    out: &BearingOutput,
) -> [f64; 4] {
    let (force, stiffness, balls) =
        crate::model::reference::evaluate(b, &delta, &o, defects).expect("reference Newton");
    let fscale = force.iter().fold(0.0f64, |m, f| m.max(f.abs()));
    let df = (0..5).map(|i| (out.force[i] - force[i]).abs() / fscale).fold(0.0, f64::max);
    let mut dk = 0.0f64;
    for i in 0..5 {
        for j in 0..5 {
            let scale = (stiffness[i][i] * stiffness[j][j]).abs().sqrt();
            dk = dk.max((out.stiffness[i][j] - stiffness[i][j]).abs() / scale);
        }
    }
    let qscale = balls.iter().fold(0.0f64, |m, x| m.max(x[0]).max(x[1]));
    let (mut dq, mut da) = (0.0f64, 0.0f64);
    for (x, r) in out.balls.iter().zip(&balls) {
        dq = dq.max((x.q_inner - r[0]).abs() / qscale).max((x.q_outer - r[1]).abs() / qscale);
        // an unloaded contact's angle is that of wherever the ball was left
        if r[0] > 0.0 {
            da = da.max((x.angle_inner() - r[2]).abs());
        }
        if r[1] > 0.0 {
            da = da.max((x.angle_outer() - r[3]).abs());
        }
    }
    [df, dk, dq, da]
}

#[test]
fn optimised_evaluation_matches_the_reference_formulation() {
    // Both solve the same equations; each per-ball solve stops when its Newton step is
    // below 1e-13 D (7.5e-16 m), so the two ball centres may differ by that much
    // (the error after the step is of its square). A load Q = K delta^1.5 then moves by
    // at most 1.5 x 7.5e-16 m / delta_max of the largest load, 2.3e-10 for the >= 5 um
    // of the most loaded ball here, and so do the ring forces and the tangent
    // (G ~ delta^0.5 moves by half as much): 1e-9. A contact normal of length
    // (f - 1/2) D = 0.15 mm turns by at most 7.5e-16 / 1.5e-4 = 5e-12 rad: 1e-11 rad.
    let outer = Defect { race: Race::Outer, position: 0.05, length: 1e-3, depth: 0.5e-3 };
    let inner = Defect { race: Race::Inner, position: -0.4, length: 1.5e-3, depth: 0.5e-3 };
    let cases: [(RaceControl, f64, [f64; 5], &[Defect]); 6] = [
        (RaceControl::Both, 0.0, [10e-6, 2e-6, -1e-6, 2e-5, -1e-5], &[]),
        (RaceControl::Both, 12000.0, [10e-6, 1e-6, 0.5e-6, 1e-5, 2e-5], &[]),
        (RaceControl::Outer, 20000.0, [12e-6, 3e-6, -2e-6, 2e-5, -1e-5], &[]),
        (RaceControl::Both, 12000.0, [10e-6, 1e-6, 0.0, 0.0, 0.0], &[outer]),
        (RaceControl::Both, 15000.0, [8e-6, -2e-6, 1e-6, 0.0, 1e-5], &[inner]),
        (RaceControl::Both, 1000.0, [10e-6, 1e-6, 0.0, 0.0, 0.0], &[outer, inner]),
    ];
    for (control, speed, delta, defects) in cases {
        let b = Bearing::new(&b7010c(), 1.0, control).unwrap();
        // cold, then warm along a time-step-like path (cage and ring moving), the
        // state carried from step to step
        let mut st = b.new_state();
        let mut out = BearingOutput::new(&b);
        for step in 0..40 {
            let s = step as f64;
            let o = op(speed, 0.02 + 4e-3 * s);
            let d = [delta[0], delta[1] * (1.0 + 0.01 * s), delta[2] - 1e-8 * s, delta[3], delta[4]];
            b.evaluate(&d, &o, defects, &mut st, &mut out).unwrap();
            let [df, dk, dq, da] = reference_difference(&b, d, o, defects, &out);
            assert!(
                df < 1e-9 && dk < 1e-9 && dq < 1e-9 && da < 1e-11,
                "{control:?} {speed} rpm step {step}: force {df:e}, tangent {dk:e}, loads {dq:e}, angles {da:e}"
            );
        }
    }
    // a ball in each defect at some step: the defect cases did exercise the gaps
    let b = Bearing::new(&b7010c(), 1.0, RaceControl::Both).unwrap();
    let healthy = eval(&b, [10e-6, 1e-6, 0.0, 0.0, 0.0], op(12000.0, 0.06), &[]);
    let damaged = eval(&b, [10e-6, 1e-6, 0.0, 0.0, 0.0], op(12000.0, 0.06), &[outer]);
    assert!(damaged.balls[0].q_outer < 0.9 * healthy.balls[0].q_outer);
}

#[test]
fn fast_atan2_agrees_with_std() {
    // Cephes' approximation is accurate to 2.3e-16 relative on the reduced argument;
    // the reductions (pi/4 + ..., pi/2 - ..., pi - ...) add a rounding each: 4 units of
    // 2.2e-16 relative (or of pi/4 in absolute terms near the reduction points).
    let mut worst = 0.0f64;
    let n = 4000;
    for i in 0..n {
        let th = -PI + 2.0 * PI * (i as f64 + 0.37) / n as f64;
        for r in [1e-3, 1.0, 7.0e4] {
            let (y, x) = (r * th.sin(), r * th.cos());
            let (fast, exact) = (crate::model::atan2(y, x), y.atan2(x));
            worst = worst.max((fast - exact).abs() / exact.abs().max(0.25 * PI));
        }
    }
    // small angles keep their relative accuracy
    for e in [1e-300, 1e-20, 1e-9, 1e-3] {
        let (fast, exact) = (crate::model::atan2(e, 1.0), e.atan2(1.0));
        worst = worst.max((fast - exact).abs() / exact);
    }
    assert!(worst <= 4.0 * f64::EPSILON, "{worst:e}");
    for (y, x) in [(0.0, 1.0), (-0.0, -1.0), (1.0, 0.0), (f64::INFINITY, 1.0), (f64::NAN, 1.0), (0.0, 0.0)] {
        let (fast, exact) = (crate::model::atan2(y, x), f64::atan2(y, x));
        assert!(fast == exact || (fast.is_nan() && exact.is_nan()), "{y} {x}: {fast} {exact}");
    }
}

/// The vectorised fast path of the warm-started solve (`model/lanes.rs`) gives every
/// ball the very bits of the scalar solve: forces, tangents, per-ball outputs and the
/// warm-start state, along time-stepping trajectories (the ring whirling and tilting,
/// the cage turning by `w_c dt` a step) of every catalogue-like type, at speeds from
/// rest to the limiting speed, healthy and with outer, inner and multiple defects, and
/// with orbits large enough to unload balls and reach the tapered raceway edges. The
/// fast path must carry most balls of the warm steps (else it would test nothing).
#[test]
fn lanes_agree_bitwise_with_scalar() {
    use crate::model::lanes::{FAST, FAST_BALLS};
    let (mut fast_balls, mut all_balls) = (0usize, 0usize);
    for t in catalogue_like_types() {
        for sign in [1.0, -1.0] {
            let b = Bearing::new(&t, sign, RaceControl::Both).unwrap();
            let lim = b.limiting_speed() * 30.0 / PI;
            let da = b.max_displacement();
            let defect_sets: [Vec<Defect>; 4] = [
                vec![],
                vec![Defect { race: Race::Outer, position: 0.3, length: 1e-3, depth: 0.2e-3 }],
                vec![Defect { race: Race::Inner, position: 1.1, length: 0.5e-3, depth: 0.1e-3 }],
                vec![
                    Defect { race: Race::Outer, position: 2.0, length: 2e-3, depth: 0.5e-3 },
                    Defect { race: Race::Inner, position: 4.0, length: 1e-3, depth: 0.05e-3 },
                ],
            ];
            for n_rpm in [0.0, 50.0, 3000.0, 12000.0, 0.9 * lim] {
                for (amp, axial) in [(0.01, 0.02), (0.2, 0.1), (0.6, 0.0)] {
                    for defects in &defect_sets {
                        let w = rpm(n_rpm);
                        let wc = b.kinematics().cage_speed(w, 0.0);
                        let (mut s_fast, mut s_scalar) = (b.new_state(), b.new_state());
                        let (mut o_fast, mut o_scalar) = (BearingOutput::new(&b), BearingOutput::new(&b));
                        for k in 0..40u32 {
                            let tt = f64::from(k) * 1e-5;
                            let ph = 2.0 * PI * 200.0 * tt;
                            let d = [
                                sign * axial * da * (1.0 + 0.3 * ph.sin()),
                                amp * da * ph.cos(),
                                amp * da * ph.sin(),
                                0.3 * amp * b.max_tilt() * ph.sin(),
                                -0.3 * amp * b.max_tilt() * ph.cos(),
                            ];
                            let o = OperatingPoint {
                                shaft_speed: w,
                                cage_angle: (0.1 + wc * tt).rem_euclid(2.0 * PI),
                                shaft_angle: (w * tt).rem_euclid(2.0 * PI),
                            };
                            let before = FAST_BALLS.with(|c| c.get());
                            let rf = b.evaluate(&d, &o, defects, &mut s_fast, &mut o_fast);
                            if k > 0 {
                                fast_balls += FAST_BALLS.with(|c| c.get()) - before;
                                all_balls += b.n_balls();
                            }
                            FAST.with(|f| f.set(false));
                            let rs = b.evaluate(&d, &o, defects, &mut s_scalar, &mut o_scalar);
                            FAST.with(|f| f.set(true));
                            let what = format!("{} sign {sign} {n_rpm} rpm amp {amp} {defects:?} step {k}", t.name);
                            assert_eq!(rf.is_ok(), rs.is_ok(), "{what}");
                            if rf.is_err() {
                                break;
                            }
                            let bits = |o: &BearingOutput| {
                                let mut v: Vec<u64> = o.force.iter().map(|x| x.to_bits()).collect();
                                v.extend(o.stiffness.iter().flatten().map(|x| x.to_bits()));
                                for ball in &o.balls {
                                    v.extend(
                                        [
                                            ball.azimuth,
                                            ball.q_inner,
                                            ball.q_outer,
                                            ball.angle_inner(),
                                            ball.angle_outer(),
                                        ]
                                        .iter()
                                        .map(|x| x.to_bits()),
                                    );
                                }
                                v
                            };
                            assert_eq!(bits(&o_fast), bits(&o_scalar), "{what}");
                            assert_eq!(o_fast.balls, o_scalar.balls, "{what}");
                            assert_eq!(s_fast, s_scalar, "{what}");
                        }
                    }
                }
            }
        }
    }
    eprintln!("fast path: {fast_balls} of {all_balls} warm balls");
    assert!(fast_balls * 2 > all_balls, "fast path took {fast_balls} of {all_balls} warm balls");
}
