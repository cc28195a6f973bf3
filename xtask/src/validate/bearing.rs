//! Validation rows of the `bearing` group: Hertz contact, the Jones bearing against its
//! zero-speed closed form and finite differences, arrangement symmetry, preload, the
//! stiffness-speed trend of the paper's two bearings, fault frequencies, defects.
//! Each tolerance is justified in bearing-jones' tests, where the same cases are
//! asserted.
use std::f64::consts::PI;

use bearing_jones::hertz::{self, HertzContact};
use bearing_jones::{
    Bearing, BearingOutput, BearingType, Defect, OperatingPoint, Race, RaceControl, pure_axial,
    solve_axial_displacement, testing,
};
use spindle_dynamics::catalogue::Catalogue;

use super::{Ctx, Row};

/// The paper's Table 1 bearing `fixture()` (`bearing_jones::testing`), checked to be
/// the catalogue's entry of the same name (the data the spindle model uses).
fn table1(fixture: fn() -> BearingType) -> anyhow::Result<BearingType> {
    let t = fixture();
    let shipped = Catalogue::builtin().get(&t.name)?.jones_type()?;
    anyhow::ensure!(
        shipped == t,
        "catalogue entry {} differs from bearing_jones::testing: {shipped:?} vs {t:?}",
        t.name
    );
    Ok(t)
}

fn rpm(n: f64) -> f64 {
    n * PI / 30.0
}

fn op(n_rpm: f64, cage: f64) -> OperatingPoint {
    OperatingPoint { shaft_speed: rpm(n_rpm), cage_angle: cage, shaft_angle: 0.0 }
}

fn eval(b: &Bearing, d: [f64; 5], o: OperatingPoint, defects: &[Defect]) -> anyhow::Result<BearingOutput> {
    let mut st = b.new_state();
    let mut out = BearingOutput::new(b);
    b.evaluate(&d, &o, defects, &mut st, &mut out)?;
    Ok(out)
}

/// Radial stiffness K_yy averaged over one ball pitch of cage angle (the stiffness
/// ripples with the ball positions).
fn mean_kyy(b: &Bearing, d: [f64; 5], n_rpm: f64) -> anyhow::Result<f64> {
    let n = 8;
    let mut s = 0.0;
    for i in 0..n {
        let cage = 2.0 * PI / b.n_balls() as f64 * i as f64 / n as f64;
        s += eval(b, d, op(n_rpm, cage), &[])?.stiffness[1][1];
    }
    Ok(s / n as f64)
}

fn max_fd_error(b: &Bearing, d: [f64; 5], o: OperatingPoint, defects: &[Defect]) -> anyhow::Result<f64> {
    let out = eval(b, d, o, defects)?;
    let h = [1e-9, 1e-9, 1e-9, 1e-7, 1e-7];
    let mut worst = 0.0f64;
    for j in 0..5 {
        let (mut p, mut m) = (d, d);
        p[j] += h[j];
        m[j] -= h[j];
        let fp = eval(b, p, o, defects)?.force;
        let fm = eval(b, m, o, defects)?.force;
        for i in 0..5 {
            let fd = (fp[i] - fm[i]) / (2.0 * h[j]);
            let scale = (out.stiffness[i][i] * out.stiffness[j][j]).abs().sqrt();
            worst = worst.max((fd - out.stiffness[i][j]).abs() / scale);
        }
    }
    Ok(worst)
}

/// A general bearing state (axial, radial and tilt displacements, m and rad) of the
/// tangent and symmetry rows.
const TANGENT_STATE: [f64; 5] = [12e-6, 3e-6, -2e-6, 2e-5, -1e-5];

/// The paper's two bearings, built once for the rows.
struct Fixtures {
    t10: BearingType,
    b10: Bearing,
    b07: Bearing,
}

pub fn rows(_ctx: &Ctx) -> anyhow::Result<Vec<Row>> {
    let mut rows = Vec::new();
    let t10 = table1(testing::b7010c)?;
    let t07 = table1(testing::b7007c)?;
    let b10 = Bearing::new(&t10, 1.0, RaceControl::Both)?;
    let b07 = Bearing::new(&t07, 1.0, RaceControl::Both)?;

    let f = Fixtures { t10, b10, b07 };
    hertz(&f, &mut rows)?;
    zero_speed_closed_form(&f, &mut rows)?;
    analytic_tangent_vs_finite_differences(&f, &mut rows)?;
    arrangement_symmetry(&f, &mut rows)?;
    stiffness_vs_speed_at_the_paper_s_preloads(&f, &mut rows)?;
    gyroscopic_moment_effect_info(&f, &mut rows)?;
    fault_frequencies(&f, &mut rows)?;
    defect(&f, &mut rows)?;
    the_paper_s_stiffness_level_info(&f, &mut rows)?;
    Ok(rows)
}

/// Rows: Hertz.
fn hertz(f: &Fixtures, rows: &mut Vec<Row>) -> anyhow::Result<()> {
    let Fixtures { b10, .. } = f;
    let (ki, ko) = b10.hertz_constants();
    for (label, c) in [("inner", b10.hertz().0), ("outer", b10.hertz().1)] {
        let (k, e, f) = hertz::hamrock_brewe(c.r_y / c.r_x);
        let khb = PI * k * c.reduced_modulus * (2.0 * e * c.effective_radius() / 9.0).sqrt() / f.powf(1.5);
        rows.push(Row::rel(
            format!("B7010C Hertz K_{label} (exact elliptic) vs Hamrock-Brewe approximation (N/m^1.5)"),
            c.stiffness,
            khb,
            0.06,
        ));
    }
    rows.push(Row::check(
        "B7010C Hertz constants K_i, K_o (N/mm^1.5)",
        format!("K_i = {:.4e}, K_o = {:.4e}", ki * 1e-3f64.powf(1.5), ko * 1e-3f64.powf(1.5)),
        "K_i < K_o (the inner contact is more curved)",
        ki < ko,
    ));
    let chart = HertzContact::new(1e-3, 49e-3, 230e9);
    rows.push(Row::rel("Harris delta* at F(rho) = 0.96 (chart value 0.545)", chart.harris_delta_star(), 0.545, 0.01));
    let ep = hertz::reduced_modulus(210e9, 0.3, 210e9, 0.3);
    let sph = HertzContact::new(2.5e-3, 2.5e-3, ep);
    let closed = (9.0 * 100.0f64.powi(2) / (16.0 * 2.5e-3 * (0.5 * ep).powi(2))).cbrt();
    rows.push(Row::rel("Hertz sphere-sphere approach at 100 N (m) vs closed form", sph.approach(100.0), closed, 1e-12));
    Ok(())
}

/// Rows: zero-speed closed form.
fn zero_speed_closed_form(f: &Fixtures, rows: &mut Vec<Row>) -> anyhow::Result<()> {
    let Fixtures { b10, .. } = f;
    for xi in [5e-6, 10e-6] {
        let out = eval(b10, [xi, 0.0, 0.0, 0.0, 0.0], op(0.0, 0.0), &[])?;
        let p = pure_axial(b10, xi);
        rows.push(Row::rel(
            format!("B7010C 0 rpm, {:.0} um axial: K_xx (N/m) vs series-Hertz closed form", xi * 1e6),
            out.stiffness[0][0],
            p.axial_stiffness,
            1e-9,
        ));
        rows.push(Row::rel(
            format!("B7010C 0 rpm, {:.0} um axial: axial force (N) vs closed form", xi * 1e6),
            out.force[0],
            p.axial_force,
            1e-9,
        ));
        rows.push(Row::rel(
            format!("B7010C 0 rpm, {:.0} um axial: K_yy (N/m) vs closed form", xi * 1e6),
            out.stiffness[1][1],
            p.radial_stiffness,
            1e-9,
        ));
    }
    Ok(())
}

/// Rows: analytic tangent vs finite differences.
fn analytic_tangent_vs_finite_differences(f: &Fixtures, rows: &mut Vec<Row>) -> anyhow::Result<()> {
    let Fixtures { t10, b10, b07, .. } = f;
    let d = TANGENT_STATE;
    for (label, b, n) in
        [("B7010C 0 rpm", &b10, 0.0), ("B7010C 15000 rpm", &b10, 15000.0), ("B7007C 20000 rpm", &b07, 20000.0)]
    {
        let w = max_fd_error(b, d, op(n, 0.13), &[])?;
        rows.push(Row::check(
            format!("{label}: analytic 5x5 tangent vs central differences (max rel. error)"),
            format!("{w:.2e}"),
            "< 1e-5 (O(h^2) truncation, h = 1 nm)",
            w < 1e-5,
        ));
    }
    let b10o = Bearing::new(t10, 1.0, RaceControl::Outer)?;
    let w = max_fd_error(&b10o, d, op(20000.0, 0.13), &[])?;
    rows.push(Row::check(
        "B7010C 20000 rpm outer-race control: analytic tangent vs central differences",
        format!("{w:.2e}"),
        "< 1e-5",
        w < 1e-5,
    ));
    Ok(())
}

/// Rows: arrangement symmetry.
fn arrangement_symmetry(f: &Fixtures, rows: &mut Vec<Row>) -> anyhow::Result<()> {
    let d = TANGENT_STATE;
    let Fixtures { t10, b10, .. } = f;
    let bm = Bearing::new(t10, -1.0, RaceControl::Both)?;
    let dm = [-d[0], d[1], d[2], -d[3], -d[4]];
    let a = eval(b10, d, op(18000.0, 0.3), &[])?;
    let c = eval(&bm, dm, op(18000.0, 0.3), &[])?;
    let mirror = [-1.0, 1.0, 1.0, -1.0, -1.0];
    let err = (0..5).map(|i| (a.force[i] - mirror[i] * c.force[i]).abs()).fold(0.0, f64::max) / a.force[0].abs();
    rows.push(Row::check(
        "Mirror symmetry: sign +1 at delta vs sign -1 at mirrored delta (force, rel.)",
        format!("{err:.2e}"),
        "< 1e-9 (rounding)",
        err < 1e-9,
    ));
    let spacing = 0.03;
    let tilt = |pattern: (f64, f64)| -> anyhow::Result<(f64, f64)> {
        // rigid shaft, bearings at -s/2 and +s/2, 10 um rigid preload each
        let mut krr = 0.0;
        let mut kyy = 0.0;
        for (sign, x) in [(pattern.0, -spacing / 2.0), (pattern.1, spacing / 2.0)] {
            let b = Bearing::new(t10, sign, RaceControl::Both)?;
            let out = eval(&b, [sign * 10e-6, 0.0, 0.0, 0.0, 0.0], op(1000.0, 0.0), &[])?;
            let k = out.stiffness;
            // rot_z at the pair centre: uy = x rot_z at the bearing
            krr += k[4][4] + x * (k[1][4] + k[4][1]) + x * x * k[1][1];
            kyy += k[1][1];
        }
        Ok((krr, kyy))
    };
    let (ko_t, ko_y) = tilt((1.0, -1.0))?;
    let (kx_t, kx_y) = tilt((-1.0, 1.0))?;
    rows.push(Row::check(
        "O (+1,-1) vs X (-1,+1) pair, 30 mm apart, 10 um each: tilt stiffness (N m/rad)",
        format!("O {ko_t:.4e}, X {kx_t:.4e}; K_yy O {ko_y:.4e}, X {kx_y:.4e}"),
        "O > X, equal K_yy",
        ko_t > kx_t && ((ko_y - kx_y) / ko_y).abs() < 1e-9,
    ));
    Ok(())
}

/// Rows: stiffness vs speed at the paper's preloads.
fn stiffness_vs_speed_at_the_paper_s_preloads(f: &Fixtures, rows: &mut Vec<Row>) -> anyhow::Result<()> {
    let Fixtures { b10, b07, .. } = f;
    let speeds: Vec<f64> = (0..=8).map(|i| 2500.0 * i as f64).collect();
    let k10: Vec<f64> =
        speeds.iter().map(|&n| mean_kyy(b10, [10e-6, 0.0, 0.0, 0.0, 0.0], n)).collect::<anyhow::Result<_>>()?;
    let k07: Vec<f64> = speeds
        .iter()
        .map(|&n| -> anyhow::Result<f64> {
            let mut st = b07.new_state();
            let mut out = BearingOutput::new(b07);
            let ux = solve_axial_displacement(b07, 250.0, [0.0; 4], &op(n, 0.0), &[], &mut st, &mut out)?;
            mean_kyy(b07, [ux, 0.0, 0.0, 0.0, 0.0], n)
        })
        .collect::<anyhow::Result<_>>()?;
    let fmt = |k: &[f64]| k.iter().map(|x| format!("{x:.3e}")).collect::<Vec<_>>().join(", ");
    let falls = |k: &[f64]| k.windows(2).all(|w| w[1] < w[0]);
    rows.push(Row::check(
        "B7010C rigid 10 um: K_yy (N/m) at 0, 2.5k, ..., 20k rpm",
        fmt(&k10),
        "strictly falling with speed",
        falls(&k10),
    ));
    rows.push(Row::check(
        "B7007C constant 250 N: K_yy (N/m) at 0, 2.5k, ..., 20k rpm",
        fmt(&k07),
        "strictly falling with speed",
        falls(&k07),
    ));
    Ok(())
}

/// Rows: gyroscopic moment effect (information).
fn gyroscopic_moment_effect_info(f: &Fixtures, rows: &mut Vec<Row>) -> anyhow::Result<()> {
    let Fixtures { b10, .. } = f;
    let bg = b10.clone().with_gyroscopic_moment(false);
    let with = eval(b10, [10e-6, 0.0, 0.0, 0.0, 0.0], op(20000.0, 0.0), &[])?;
    let without = eval(&bg, [10e-6, 0.0, 0.0, 0.0, 0.0], op(20000.0, 0.0), &[])?;
    let df = with.force[0] / without.force[0] - 1.0;
    let dk = with.stiffness[1][1] / without.stiffness[1][1] - 1.0;
    rows.push(Row::check(
        "B7010C 10 um, 20000 rpm: effect of the gyroscopic moment on Fx / K_yy",
        format!(
            "Fx {:.2} vs {:.2} N ({:+.2} %), K_yy {:+.2} %",
            with.force[0],
            without.force[0],
            100.0 * df,
            100.0 * dk
        ),
        "information (sign convention: see bearing-jones docs)",
        with.force[0].is_finite() && without.force[0].is_finite(),
    ));
    Ok(())
}

/// Rows: fault frequencies.
fn fault_frequencies(f: &Fixtures, rows: &mut Vec<Row>) -> anyhow::Result<()> {
    let Fixtures { b10, .. } = f;
    let f = b10.kinematics().frequencies(1000.0 / 60.0);
    rows.push(Row::rel("B7010C 1000 rpm BPFO (Hz), nominal 15 deg, Table 1", f.bpfo, 155.5, 0.1 / 155.5));
    rows.push(Row::rel("B7010C 1000 rpm BPFI (Hz), nominal 15 deg, Table 1", f.bpfi, 194.5, 0.1 / 194.5));
    for (label, xi) in [("10 um", 10e-6), ("5 um", 5e-6)] {
        let out = eval(b10, [xi, 0.0, 0.0, 0.0, 0.0], op(1000.0, 0.0), &[])?;
        let a = out.mean_contact_angle().unwrap_or(b10.contact_angle());
        let fo = b10.kinematics_at(a).frequencies(1000.0 / 60.0);
        rows.push(Row::check(
            format!("B7010C 1000 rpm at {label}: BPFO / BPFI at the operating angle"),
            format!("angle {:.2} deg: BPFO {:.2} Hz, BPFI {:.2} Hz", a.to_degrees(), fo.bpfo, fo.bpfi),
            "preload raises the angle, so BPFO rises (paper prints 152 / 198 Hz: not reproduced by Table 1, reported)",
            a > b10.contact_angle() && fo.bpfo > f.bpfo && fo.bpfi < f.bpfi,
        ));
    }
    Ok(())
}

/// Rows: defect.
fn defect(f: &Fixtures, rows: &mut Vec<Row>) -> anyhow::Result<()> {
    let Fixtures { b10, .. } = f;
    let r_o = b10.race_radius(Race::Outer);
    let defect = Defect { race: Race::Outer, position: -0.5e-3 / r_o, length: 1e-3, depth: 0.5e-3 };
    let healthy = eval(b10, [10e-6, 0.0, 0.0, 0.0, 0.0], op(1000.0, 0.0), &[])?;
    let damaged = eval(b10, [10e-6, 0.0, 0.0, 0.0, 0.0], op(1000.0, 0.0), &[defect])?;
    rows.push(Row::check(
        "B7010C 10 um 1000 rpm: K_yy with a ball at the middle of a 1 mm outer defect (on +y)",
        format!(
            "{:.4e} N/m vs {:.4e} healthy ({:+.1} %)",
            damaged.stiffness[1][1],
            healthy.stiffness[1][1],
            100.0 * (damaged.stiffness[1][1] / healthy.stiffness[1][1] - 1.0)
        ),
        "lower than healthy",
        damaged.stiffness[1][1] < healthy.stiffness[1][1],
    ));
    let w = max_fd_error(b10, [10e-6, 1e-6, 0.0, 0.0, 0.0], op(1000.0, 0.02), &[defect])?;
    rows.push(Row::check(
        "B7010C with a ball in the defect: analytic tangent vs central differences",
        format!("{w:.2e}"),
        "< 1e-5",
        w < 1e-5,
    ));
    Ok(())
}

/// Rows: the paper's stiffness level (information).
fn the_paper_s_stiffness_level_info(f: &Fixtures, rows: &mut Vec<Row>) -> anyhow::Result<()> {
    let Fixtures { b10, .. } = f;
    let k_10 = mean_kyy(b10, [10e-6, 0.0, 0.0, 0.0, 0.0], 1000.0)?;
    let k_5 = mean_kyy(b10, [5e-6, 0.0, 0.0, 0.0, 0.0], 1000.0)?;
    rows.push(Row::check(
        "B7010C 1000 rpm radial stiffness K_yy: 10 um per bearing / 5 um (10 um per pair)",
        format!("{k_10:.4e} / {k_5:.4e} N/m"),
        "~3e8 expected at 10 um; paper Fig. 10: 1.05-1.25e8 (not a criterion)",
        k_10 > 2e8 && k_10 < 4e8,
    ));
    // preload at which K_yy = 1.15e8 (bisection on the axial displacement)
    let (mut lo, mut hi) = (0.05e-6, 10e-6);
    for _ in 0..50 {
        let mid = 0.5 * (lo + hi);
        if mean_kyy(b10, [mid, 0.0, 0.0, 0.0, 0.0], 1000.0)? < 1.15e8 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let xi = 0.5 * (lo + hi);
    let fa = eval(b10, [xi, 0.0, 0.0, 0.0, 0.0], op(1000.0, 0.0), &[])?.force[0];
    rows.push(Row::info(
        "B7010C 1000 rpm: axial displacement giving K_yy = 1.15e8 N/m (paper Fig. 10 level)",
        format!("{:.3} um (axial force {:.1} N)", xi * 1e6, fa),
        "~2-3 um expected; bisection inside [0.05, 10] um",
    ));
    Ok(())
}
