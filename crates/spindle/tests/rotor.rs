//! Rotordynamic analyses against independent references: the Jeffcott rotor's closed
//! forms (critical speeds with the disk's gyroscopics, unbalance response), the full
//! dense eigenproblem (default modal accuracy), the dense direct solve (FRF and
//! unbalance response), table interpolation against refined roots (critical speeds of
//! the Jones-bearing spindle) and the equilibrium of the bearing reactions (static
//! state).

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use faer::c64;
use faer::linalg::solvers::Solve;
use fe_core::Dof;
use fe_core::analysis::{ModalBasis, complex_modes};
use spindle_dynamics::analysis::{self, Unbalance};
use spindle_dynamics::catalogue::Catalogue;
use spindle_dynamics::model::Model;
use spindle_dynamics::system::SpindleSystem;

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/spindles").join(name)
}

fn system(path: &Path) -> SpindleSystem {
    let model = Model::load(path).unwrap();
    SpindleSystem::build(&model, &Catalogue::builtin(), &[]).unwrap()
}

/// `name` with its `[damping]` table removed, written to a temporary file.
fn undamped_copy(name: &str) -> PathBuf {
    let text = std::fs::read_to_string(data(name)).unwrap();
    let kept: Vec<&str> =
        text.lines().filter(|l| !l.starts_with("[damping]") && !l.starts_with("modal_ratio")).collect();
    let p = std::env::temp_dir().join(format!("rotor-test-{}-{name}", std::process::id()));
    std::fs::write(&p, kept.join("\n")).unwrap();
    p
}

/// A function of the position along the shaft (m).
type Profile = Box<dyn Fn(f64) -> f64>;

/// The Jeffcott rotor of `data/spindles/jeffcott*.toml`: shaft length, E I, the shaft's
/// mass and diametral inertia per length, the disk and the support stiffness.
struct Jeffcott {
    l: f64,
    ei: f64,
    rho_a: f64,
    rho_i: f64,
    m: f64,
    id: f64,
    ip: f64,
    kb: f64,
}

impl Jeffcott {
    fn new(kb: f64) -> Jeffcott {
        let (d, rho) = (0.02f64, 1.0);
        let (a, i) = (PI * d * d / 4.0, PI * d.powi(4) / 64.0);
        Jeffcott { l: 0.5, ei: 2.1e11 * i, rho_a: rho * a, rho_i: rho * i, m: 10.0, id: 0.08, ip: 0.05, kb }
    }

    /// Integral over the shaft of `f(x)` (composite Simpson, 4000 intervals: the
    /// integrands are piecewise polynomials of degree 6 with a kink at mid-span, an
    /// interval boundary, so the rule's error is ~h^4 w^(4) ~ 1e-14 relative).
    fn integral(&self, f: impl Fn(f64) -> f64) -> f64 {
        let n = 4000;
        let h = self.l / n as f64;
        let s: f64 =
            (0..=n).map(|k| f(k as f64 * h) * if k == 0 || k == n { 1.0 } else { [4.0, 2.0][(k + 1) % 2] }).sum();
        s * h / 3.0
    }

    /// Synchronous critical speed (rpm) of the cylindrical (`conical = false`) or conical
    /// mode whirling forward or backward, by Rayleigh's quotient with the static shape
    /// of the massless shaft (a centre force or a centre couple on a simply supported
    /// beam on springs): exact for a massless shaft, and to second order in the shaft's
    /// share of the modal inertia (<= 1.2e-4 here, so ~1e-8) with its mass. In
    /// synchronous whirl (`w = Omega`) every rotary inertia `I_d` acts as `I_d - I_p`
    /// forward and `I_d + I_p` backward (`I_p = 2 I_d` for the shaft's sections).
    fn critical_rpm(&self, conical: bool, forward: bool) -> f64 {
        let (l, ei, kb) = (self.l, self.ei, self.kb);
        let sg = if forward { -1.0 } else { 1.0 };
        // static shape w(x) and slope for a unit load, and the load's work
        let (w, dw, stiff_work, disk): (Profile, Profile, f64, f64) = if !conical {
            let wc = l.powi(3) / (48.0 * ei) + 1.0 / (2.0 * kb);
            let half = move |x: f64| (3.0 * l * l * x - 4.0 * x.powi(3)) / (48.0 * ei) + 1.0 / (2.0 * kb);
            let dhalf = move |x: f64| (3.0 * l * l - 12.0 * x * x) / (48.0 * ei);
            (
                Box::new(move |x| if x <= l / 2.0 { half(x) } else { half(l - x) }),
                Box::new(move |x| if x <= l / 2.0 { dhalf(x) } else { -dhalf(l - x) }),
                wc,
                self.m * wc * wc,
            )
        } else {
            let th = l / (12.0 * ei) + 2.0 / (l * l * kb);
            let half = move |x: f64| -x * (l * l - 4.0 * x * x) / (24.0 * ei * l) + (2.0 * x / l - 1.0) / (l * kb);
            let dhalf = move |x: f64| -(l * l - 12.0 * x * x) / (24.0 * ei * l) + 2.0 / (l * l * kb);
            (
                Box::new(move |x| if x <= l / 2.0 { half(x) } else { -half(l - x) }),
                Box::new(move |x| if x <= l / 2.0 { dhalf(x) } else { dhalf(l - x) }),
                th,
                (self.id + sg * self.ip) * th * th,
            )
        };
        let shaft = self.integral(|x| self.rho_a * w(x).powi(2) + (self.rho_i + sg * 2.0 * self.rho_i) * dw(x).powi(2));
        (stiff_work / (disk + shaft)).sqrt() * 30.0 / PI
    }
}

#[test]
fn jeffcott_critical_speeds_match_the_closed_forms() {
    for (file, kb) in [("jeffcott.toml", 1e6), ("jeffcott-rigid.toml", 1e9)] {
        let j = Jeffcott::new(kb);
        let mut sys = system(&data(file));
        let grid: Vec<f64> = (0..=24).map(|k| 500.0 * k as f64).collect();
        let camp = analysis::campbell_tracked(&mut sys, &grid, 6, false).unwrap();
        let crit = analysis::crossings(&mut sys, &camp, &[1.0, 2.0]).unwrap();
        for c in &crit {
            eprintln!(
                "{file}: {}x {} {:?} {:.6} rpm (interpolated {:.3})",
                c.order, c.whirl, c.kind, c.rpm, c.interpolated_rpm
            );
        }
        let find = |order: f64, whirl: &str, near: f64| {
            crit.iter()
                .filter(|c| c.order == order && c.whirl == whirl)
                .min_by(|a, b| (a.rpm - near).abs().total_cmp(&(b.rpm - near).abs()))
                .unwrap_or_else(|| panic!("{file}: no {order}x {whirl} crossing near {near}"))
                .rpm
        };
        for (conical, forward) in [(false, true), (false, false), (true, true), (true, false)] {
            let exact = j.critical_rpm(conical, forward);
            eprintln!("{file}: closed form conical {conical} forward {forward}: {exact:.6} rpm");
            let got = find(1.0, if forward { "forward" } else { "backward" }, exact);
            // Rayleigh's quotient is exact to ~1e-8 here (see `critical_rpm`), Brent stops
            // at 1e-7 of the speed, the modal basis is the full one (15 DOFs). What limits
            // the agreement is the conditioning: the shaft's end nodes (2.6e-5 kg) on
            // 1e9 N/m springs put the highest eigenvalue at 4e13 rad^2/s^2, 6e8 times the
            // cylindrical mode's, and a dense symmetric eigen-solver's absolute error
            // is ~eps lambda_max, 1.3e-7 of it (measured 2.3e-7 on the critical speed's
            // square: 1.2e-7 on the speed); 1e-6 leaves a margin of 4
            let rel = (got - exact).abs() / exact;
            eprintln!("{file}: conical {conical} forward {forward}: {got:.6} vs {exact:.6} rpm ({rel:.1e})");
            assert!(rel < 1e-6, "{file}: conical {conical}, forward {forward}: {got} vs {exact} rpm");
        }
        // the cylindrical mode does not depend on the speed (no gyroscopic coupling at the
        // symmetric disk): it crosses 2x at half its 1x critical speed
        let c1 = j.critical_rpm(false, true);
        let got2 = find(2.0, "forward", c1 / 2.0);
        assert!((got2 - c1 / 2.0).abs() < 1e-6 * c1, "{file}: 2x {got2} vs {}", c1 / 2.0);
    }
}

#[test]
fn jeffcott_unbalance_response_matches_the_closed_form() {
    let j = Jeffcott::new(1e6);
    let mut sys = system(&data("jeffcott.toml"));
    let model = sys.model.clone();
    let disk = model.point("shaft@0.25", "test").unwrap();
    let (me, phase) = (1e-4, 30f64.to_radians());
    let nc = j.critical_rpm(false, true);
    let speeds: Vec<f64> = [0.3, 0.8, 0.95, 1.05, 1.3, 3.0].iter().map(|r| r * nc).collect();
    let r = analysis::unbalance_response(
        &mut sys,
        &[Unbalance { at: disk, me, phase }],
        &speeds,
        &[(disk, Dof::Uy), (disk, Dof::Uz)],
    )
    .unwrap();
    // the undamped Jeffcott rotor: x = m e w^2 / (k - m w^2), with k and m those of the
    // critical speed (the shaft's inertia share 1.6e-5 in m; the 1-DOF reduction on the
    // static shape is exact to second order in it, ~1e-10, amplified near resonance by
    // 1 / |1 - r^2| <= 10)
    let wc = nc * PI / 30.0;
    let k = 1.0 / (j.l.powi(3) / (48.0 * j.ei) + 1.0 / (2.0 * j.kb));
    let m_eff = k / (wc * wc);
    for (s, &n) in speeds.iter().enumerate() {
        let w = n * PI / 30.0;
        let x = me * w * w / (k - m_eff * w * w);
        let (ay, py) = (r.probes[0].amplitude[s], r.probes[0].phase_deg[s]);
        let (az, pz) = (r.probes[1].amplitude[s], r.probes[1].phase_deg[s]);
        eprintln!("{n:.1} rpm: |uy| {ay:.6e} vs {:.6e}, phase {py:.3} / {pz:.3} deg", x.abs());
        assert!((ay - x.abs()).abs() <= 1e-8 * x.abs(), "{n} rpm: {ay} vs {x}");
        assert!((az - x.abs()).abs() <= 1e-8 * x.abs(), "{n} rpm: {az} vs {x}");
        // phase convention: u = |X| cos(w t + phase); in phase with the force below the
        // critical speed (y: 30 deg, z: 30 - 90 deg), opposite above
        let shift = if x > 0.0 { 0.0 } else { 180.0 };
        let wrap = |d: f64| (d + 540.0).rem_euclid(360.0) - 180.0;
        assert!(wrap(py - (30.0 + shift)).abs() < 1e-6, "{n} rpm: y phase {py}");
        assert!(wrap(pz - (30.0 - 90.0 + shift)).abs() < 1e-6, "{n} rpm: z phase {pz}");
    }
}

#[test]
fn default_complex_modes_match_the_full_eigenproblem() {
    let mut sys = system(&data("reference.toml"));
    for rpm in [0.0, 10_000.0, 30_000.0] {
        let omega = sys.omega_from_rpm(rpm);
        let got = sys.complex_modes(omega, 10).unwrap();
        let lin = sys.fe.assemble().unwrap().at_speed(omega, false);
        let (_, nb) = analysis::converged_complex_modes(
            &lin,
            &sys.damping_model(),
            10,
            &sys.whirl_pairs(),
            analysis::MODAL_TOLERANCE,
        )
        .unwrap();
        // the full-space Krylov solution applies (K is regular: every bearing holds)
        assert_eq!(nb, sys.n_dof(), "{rpm} rpm: solved on a modal basis of {nb}");
        let reference: Vec<c64> = if rpm == 0.0 {
            // at rest the velocity matrix is the modal damping alone (no gyroscopics, no
            // damped couplings): each undamped mode w_r of the symmetric K gives
            // lambda = w_r (-zeta + i sqrt(1 - zeta^2)) exactly (the dense state-space
            // solve of the exactly repeated pairs at rest is too slow for a test)
            assert!(lin.c.val().iter().all(|v| *v == 0.0), "no viscous damping at rest");
            let zeta = match sys.damping_model() {
                fe_core::analysis::Damping::Modal { ratio } => ratio,
                d => panic!("reference.toml has a uniform modal damping, got {d:?}"),
            };
            let rm = fe_core::analysis::natural_modes(&lin.m, &lin.k, 10).unwrap();
            rm.eigenvalues.iter().map(|&l| l.sqrt() * c64::new(-zeta, (1.0 - zeta * zeta).sqrt())).collect()
        } else {
            // the full state-space eigenproblem of the same linearised system, with the
            // dense structural damping matrix
            let (lin, cs) = sys.linear_system(omega).unwrap();
            complex_modes(&lin, Some(&cs), 10, &sys.whirl_pairs(), ModalBasis::Full).unwrap().eigenvalues
        };
        for j in 0..10 {
            let (a, b) = (got.eigenvalues[j], reference[j]);
            let rel = (a - b).norm() / b.norm();
            eprintln!("{rpm} rpm, mode {j}: {:.6} Hz, {:?}, rel diff {rel:.1e}", got.frequencies_hz[j], got.whirl[j]);
            // the target: better than 1e-8 (the dense solves themselves are
            // accurate to ~1e-12 with their scaling)
            assert!(rel < 1e-8, "{rpm} rpm, mode {j}: {a} vs {b}");
        }
    }
}

#[test]
fn frf_without_damping_is_the_exact_direct_solve() {
    let path = undamped_copy("reference.toml");
    let model = Model::load(&path).unwrap();
    let p = model.point("shaft@0", "test").unwrap();
    let q = model.point("shaft@0.2", "test").unwrap();
    let mut sys = SpindleSystem::build(&model, &Catalogue::builtin(), &[p, q]).unwrap();
    let omega = sys.omega_from_rpm(1000.0);
    let ins = [sys.dof(&p, Dof::Uy).unwrap(), sys.dof(&q, Dof::Uz).unwrap()];
    let outs = [sys.dof(&p, Dof::Uy).unwrap(), sys.dof(&q, Dof::Uy).unwrap(), sys.dof(&p, Dof::Uz).unwrap()];
    // the same frequency on a grid to 1500 Hz and on one to 100 kHz
    let narrow: Vec<f64> = (0..=15).map(|k| 100.0 * k as f64).collect();
    let wide: Vec<f64> = (0..=1000).map(|k| 100.0 * k as f64).collect();
    let a = analysis::receptances(&mut sys, omega, &ins, &outs, &narrow).unwrap();
    let b = analysis::receptances(&mut sys, omega, &ins, &outs, &wide).unwrap();
    // an independent dense solve of [K - w^2 M + i w C] x = e_in
    let (lin, _) = sys.linear_system(omega).unwrap();
    let (md, cd, kd) = (lin.m.to_dense(), lin.c.to_dense(), lin.k.to_dense());
    let n = lin.n_dof();
    for &f in &[700.0, 1400.0] {
        let w = 2.0 * PI * f;
        let z = faer::Mat::<c64>::from_fn(n, n, |i, j| c64::new(kd[(i, j)] - w * w * md[(i, j)], w * cd[(i, j)]));
        let lu = z.partial_piv_lu();
        let k = (f / 100.0) as usize;
        for (ii, &i) in ins.iter().enumerate() {
            let mut e = faer::Mat::<c64>::zeros(n, 1);
            e[(i, 0)] = c64::new(1.0, 0.0);
            lu.solve_in_place(e.as_mut());
            for (oi, &o) in outs.iter().enumerate() {
                let (ha, hb, hd) = (a[oi][ii][k], b[oi][ii][k], e[(o, 0)]);
                let scale = hd.norm().max(1e-3 * a[0][0][k].norm());
                eprintln!("{f} Hz, {ii}->{oi}: {ha} vs dense {hd}");
                // two exact solves of the same system: round-off apart (the dynamic
                // stiffness's condition number near 1.4 kHz is ~1e6, eps cond ~ 1e-10)
                assert!((ha - hd).norm() <= 1e-9 * scale, "{f} Hz {ii}->{oi}: {ha} vs {hd}");
                // independent of the frequency range asked for (no modal truncation, which
                // made 3.7e-4 of difference here): the two calls solve the static state
                // twice, from different Jones warm starts, to ~1e-12 apart
                assert!((ha - hb).norm() <= 1e-10 * scale, "{f} Hz {ii}->{oi}: {ha} vs {hb}");
            }
        }
    }
    std::fs::remove_file(&path).ok();
}

#[test]
fn jones_spindle_critical_speeds_refine_the_table_interpolation() {
    let mut sys = system(&data("reference.toml"));
    let grid: Vec<f64> = (0..=15).map(|k| 2000.0 * k as f64).collect();
    let camp = analysis::campbell_tracked(&mut sys, &grid, 6, false).unwrap();
    // below 30 000 rpm the axial mode (422 Hz) crosses 1x, the lateral pairs (670 Hz) 2x
    let crit = analysis::crossings(&mut sys, &camp, &[1.0, 2.0]).unwrap();
    assert!(crit.iter().any(|c| c.order == 1.0), "no 1x crossing below 30 000 rpm");
    assert!(crit.iter().any(|c| c.order == 2.0 && c.whirl == "forward"), "no 2x forward crossing");
    for c in &crit {
        // linear interpolation of g = f - n/60 between grid speeds errs by at most
        // h^2/8 max|g''| / |g'|; g'' from the table's second differences (3x margin for
        // their own error), g' from the bracket
        let tr = &camp.tracks[c.track];
        let s = grid.iter().position(|&n| n == c.bracket_rpm[1]).unwrap();
        let g = |k: usize| tr.frequencies_hz[k] - c.order * grid[k] / 60.0;
        let h = grid[1] - grid[0];
        let d2 = (s.max(2) - 1..=(s + 1).min(grid.len() - 2))
            .map(|k| (g(k + 1) - 2.0 * g(k) + g(k - 1)).abs() / (h * h))
            .fold(0.0, f64::max);
        let slope = ((g(s) - g(s - 1)) / h).abs();
        let bound = 3.0 * h * h / 8.0 * d2 / slope + 1e-5 * c.rpm;
        eprintln!(
            "{}x {} {:?}: {:.4} rpm, interpolated {:.4}, bound {bound:.3e}, {} evaluations",
            c.order, c.whirl, c.kind, c.rpm, c.interpolated_rpm, c.evaluations
        );
        assert!((c.rpm - c.interpolated_rpm).abs() <= bound, "{c:?}");
        assert!(c.rpm > c.bracket_rpm[0] && c.rpm < c.bracket_rpm[1]);
        // an independent evaluation at the root: an undamped mode at 1x there
        let omega = sys.omega_from_rpm(c.rpm);
        let cm = analysis::modes_at(&mut sys, omega, 12, false, analysis::MODAL_TOLERANCE).unwrap();
        let best = cm.frequencies_hz.iter().map(|f| (f - c.order * c.rpm / 60.0).abs()).fold(f64::INFINITY, f64::min);
        // the root's modes are converged to 1e-5 (the diagram's tolerance)
        assert!(best <= 2e-5 * c.frequency_hz, "{c:?}: nearest mode {best} Hz off");
    }
}

#[test]
fn jones_spindle_unbalance_response_matches_the_dense_direct_solve() {
    let mut sys = system(&data("reference.toml"));
    let model = sys.model.clone();
    let at = model.point("shaft@0.2", "test").unwrap();
    let nose = model.point("shaft@0", "test").unwrap();
    let mut sys2 = SpindleSystem::build(&model, &Catalogue::builtin(), &[at, nose]).unwrap();
    std::mem::swap(&mut sys, &mut sys2);
    let (me, phase) = (1e-5, 0.7);
    let speeds = [3000.0, 12_000.0, 24_000.0];
    let probes = [(nose, Dof::Uy), (nose, Dof::Uz), (at, Dof::Uy)];
    let r = analysis::unbalance_response(&mut sys, &[Unbalance { at, me, phase }], &speeds, &probes).unwrap();
    let s_dir = model.spec.spin_direction.sign();
    for (k, &n) in speeds.iter().enumerate() {
        let omega = sys.omega_from_rpm(n);
        let w = omega.abs();
        // the exact dense solve with the dense modal damping matrix, at the same tangent
        let (lin, cs) = sys.linear_system(omega).unwrap();
        let nd = lin.n_dof();
        let (md, cd, kd) = (lin.m.to_dense(), lin.c.to_dense() + &cs, lin.k.to_dense());
        let z = faer::Mat::<c64>::from_fn(nd, nd, |i, j| c64::new(kd[(i, j)] - w * w * md[(i, j)], w * cd[(i, j)]));
        let f = me * w * w;
        let mut x = faer::Mat::<c64>::zeros(nd, 1);
        // F_y = F cos(s w t + phase), F_z = F sin(s w t + phase), written out again
        x[(sys.dof(&at, Dof::Uy).unwrap(), 0)] = c64::new(f * (s_dir * phase).cos(), f * (s_dir * phase).sin());
        x[(sys.dof(&at, Dof::Uz).unwrap(), 0)] =
            c64::new(s_dir * f * (s_dir * phase).sin(), -s_dir * f * (s_dir * phase).cos());
        z.partial_piv_lu().solve_in_place(x.as_mut());
        for (p, &(pt, d)) in probes.iter().enumerate() {
            let xd = x[(sys.dof(&pt, d).unwrap(), 0)];
            let got = c64::new(r.probes[p].re[k], r.probes[p].im[k]);
            let rel = (got - xd).norm() / xd.norm();
            eprintln!("{n} rpm probe {p}: {:.6e} vs dense {:.6e} ({rel:.1e})", got.norm(), xd.norm());
            // modal superposition on the full modal basis (540 DOFs) against the dense
            // direct solve: two exact methods, round-off apart (eps times the dynamic
            // stiffness's condition number, ~1e6 here, and the eigen-solver's 1e-12)
            assert!(rel < 1e-8, "{n} rpm probe {p}: {got} vs {xd}");
        }
    }
}

#[test]
fn static_bearing_reactions_are_in_equilibrium() {
    let mut sys = system(&data("reference.toml"));
    for rpm in [0.0, 15_000.0] {
        let st = analysis::static_deflection(&mut sys, rpm).unwrap();
        // the rotor (shaft, drawbar) is held by the bearings alone: the loads it puts on
        // them sum to zero, forces and moments about x = 0 (My - x Fz, Mz + x Fy)
        let xs: Vec<f64> = sys.model.bearings.iter().map(|b| b.shaft.x).collect();
        let mut sum = [0.0f64; 5];
        let mut scale = 0.0f64;
        for (b, r) in st.bearings.iter().enumerate() {
            let f = r.force;
            for i in 0..3 {
                sum[i] += f[i];
            }
            sum[3] += f[3] - xs[b] * f[2];
            sum[4] += f[4] + xs[b] * f[1];
            scale = scale.max(f[0].abs());
        }
        eprintln!("{rpm} rpm: sums {sum:?}, largest axial load {scale} N");
        assert!(scale > 100.0, "the preload is there");
        // the static solve converges to a residual of 1e-9 of the largest load
        for (i, s) in sum.iter().enumerate() {
            assert!(s.abs() <= 1e-8 * scale, "{rpm} rpm: component {i} sums to {s}");
        }
        // the axial preload pushes the shaft: its deflection is axial, not radial
        let shaft = st.shapes.iter().find(|s| s.beam == "shaft").unwrap();
        let ux = shaft.ux.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let ur = shaft.uy.iter().chain(&shaft.uz).fold(0.0f64, |a, v| a.max(v.abs()));
        assert!(ux > 1e-7 && ur <= 1e-9 * ux.max(1.0), "ux {ux}, radial {ur}");
    }
}

#[test]
fn campbell_tracks_modes_through_crossings_by_shape() {
    // the Jeffcott rotor's backward conical mode falls with speed through the axial
    // (50.2 Hz) and cylindrical (34.9 Hz) modes, which do not depend on the speed: a
    // diagram sorted by frequency would swap them there, tracking by shape must not
    let mut sys = system(&data("jeffcott.toml"));
    let grid: Vec<f64> = (0..=40).map(|k| 1000.0 * k as f64).collect();
    let camp = analysis::campbell_tracked(&mut sys, &grid, 5, false).unwrap();
    let j = Jeffcott::new(1e6);
    let f_cyl = j.critical_rpm(false, true) / 60.0;
    let (mut flat, mut falling) = (0, 0);
    for t in &camp.tracks {
        let (lo, hi) = t.frequencies_hz.iter().fold((f64::INFINITY, 0.0f64), |(a, b), f| (a.min(*f), b.max(*f)));
        eprintln!("{:?} {}: {lo:.3} .. {hi:.3} Hz", t.kind, t.whirl_summary);
        if hi - lo <= 1e-5 * hi {
            // a speed-independent mode: the cylindrical pair (f = sqrt(k/m), to the
            // Rayleigh quotient's 1e-7 here) or the axial mode
            flat += 1;
            if t.kind == spindle_dynamics::system::ModeKind::Axial {
                // an axial mode has no whirl sense
                assert_eq!(t.whirl_summary, "mixed");
            }
            assert!((lo - f_cyl).abs() <= 1e-6 * f_cyl || (lo - 50.234).abs() < 0.01, "{lo} Hz");
        } else if t.whirl_summary == "backward" {
            // the backward conical mode: falls monotonically, through both others
            falling += 1;
            assert!(t.frequencies_hz.windows(2).all(|w| w[1] < w[0]), "{:?}", t.frequencies_hz);
            assert!(lo < f_cyl && t.frequencies_hz[0] > 50.3, "{lo} .. {hi}");
        }
    }
    assert_eq!(
        (flat, falling),
        (3, 1),
        "tracks: {:?}",
        camp.tracks.iter().map(|t| &t.frequencies_hz).collect::<Vec<_>>()
    );
}
