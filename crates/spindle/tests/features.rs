//! Model features: point masses, tapered segments, cross-coupled (and speed-dependent)
//! linear springs and bearings, each against a closed form or a second computation.

use std::f64::consts::PI;
use std::path::Path;

use faer::c64;
use fe_core::Dof;
use spindle_dynamics::catalogue::Catalogue;
use spindle_dynamics::model::Model;
use spindle_dynamics::system::SpindleSystem;

const STEEL: &str = "[materials.steel]\nyoungs_modulus = 2.1e11\npoisson_ratio = 0.3\ndensity = 7850\n";

fn system(text: &str) -> SpindleSystem {
    let m = Model::parse(text, "features.toml").unwrap_or_else(|e| panic!("{e}"));
    SpindleSystem::build(&m, &Catalogue::builtin(), &[]).unwrap_or_else(|e| panic!("{e}"))
}

fn model_error(text: &str) -> String {
    Model::parse(text, "m.toml").unwrap_err().to_string()
}

fn natural(text: &str, rpm: f64, n: usize) -> Vec<f64> {
    let mut s = system(text);
    let w = s.omega_from_rpm(rpm);
    s.natural_modes(w, n).unwrap().frequencies_hz
}

/// The roots of `f` on `[a, b]` by scanning in `n` steps and bisecting every sign change.
fn roots(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> Vec<f64> {
    let mut out = Vec::new();
    for k in 0..n {
        let (mut lo, mut hi) = (a + (b - a) * k as f64 / n as f64, a + (b - a) * (k + 1) as f64 / n as f64);
        if f(lo) * f(hi) > 0.0 {
            continue;
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if f(lo) * f(mid) <= 0.0 { hi = mid } else { lo = mid }
        }
        out.push(0.5 * (lo + hi));
    }
    out
}

// ---------------------------------------------------------------- point masses

#[test]
fn cantilever_with_a_tip_mass_matches_the_euler_bernoulli_frequency_equation() {
    let (l, d, tip) = (0.5, 0.01, 0.5);
    let text = format!(
        r#"shear = "none"
{STEEL}
[[beams]]
name = "shaft"
max_element_length = 0.0125
segments = [ {{ x0 = 0.0, x1 = {l}, od = {d}, material = "steel" }} ]
[[springs]]
a = "shaft@0"
b = "ground"
stiffness = [1e10, 1e10, 1e10, 1e10, 1e10]
[[point_masses]]
name = "tip"
at = "shaft@{l}"
mass = {tip}
"#
    );
    let f = natural(&text, 0.0, 4);
    // Euler-Bernoulli cantilever with an end mass M (mass ratio a = M / (rho A L)):
    // 1 + cos b cosh b + a b (cos b sinh b - sin b cosh b) = 0, w = b^2 sqrt(EI / (rho A L^4))
    let (area, inertia) = (PI * d * d / 4.0, PI * d.powi(4) / 64.0);
    let a = tip / (7850.0 * area * l);
    let eq = |b: f64| 1.0 + b.cos() * b.cosh() + a * b * (b.cos() * b.sinh() - b.sin() * b.cosh());
    let beta = roots(eq, 0.1, 8.0, 400);
    let r_g = (inertia / area).sqrt();
    for (mode, b) in beta.iter().take(2).enumerate() {
        let exact = b * b * (2.1e11 * inertia / (7850.0 * area * l.powi(4))).sqrt() / (2.0 * PI);
        // modes come in pairs (the y and z planes); the axial mode is far above
        let fe = f[2 * mode];
        assert!((f[2 * mode + 1] / fe - 1.0).abs() < 1e-7, "planes differ: {f:?}");
        // the element keeps the beam's rotary inertia, which the closed form lacks: it
        // lowers the frequency by about half the ratio of rotary to translational kinetic
        // energy, (b r_g / L)^2 / 2 at most; the mesh (40 cubic elements, h^4) adds ~1e-9
        // from above; the 1e10 N/m (N m/rad) clamp springs lower it by ~2e-7 (their
        // compliance against the tip's 3 EI / L^3), and the eigen-solver's round-off
        // (eps times the clamp's 3e12 1/s^2 over w^2) is ~1e-7
        let rotary = (b * r_g / l).powi(2);
        let rel = fe / exact - 1.0;
        assert!(
            rel < 3e-7 && rel > -rotary - 5e-7,
            "mode {mode}: FE {fe} Hz vs closed form {exact} Hz ({rel:e}, bound {rotary:e})"
        );
        println!("tip-mass cantilever mode {mode}: {fe} Hz, closed form {exact} Hz, rel {rel:e}");
    }
}

const ROTOR: &str = r#"
[[beams]]
name = "shaft"
rotating = true
segments = [ { x0 = 0.0, x1 = 0.3, od = 0.04, id = 0.01, material = "steel" } ]
[[springs]]
a = "shaft@0.02"
b = "ground"
stiffness = [1e8, 2e7, 2e7, 1e3, 1e3]
damping = [0, 50, 50, 0, 0]
[[springs]]
a = "shaft@0.28"
b = "ground"
stiffness = [0, 3e7, 3e7, 0, 0]
"#;

#[test]
fn point_mass_is_a_disk_with_the_same_inertias() {
    for (inertias, extra) in [("", ""), ("diametral_inertia = 2e-3\npolar_inertia = 3e-3\n", "")] {
        let pm = format!("{STEEL}{ROTOR}[[point_masses]]\nat = \"shaft@0.12\"\nmass = 1.3\n{inertias}{extra}");
        let disk = format!("{STEEL}{ROTOR}[[disks]]\nat = \"shaft@0.12\"\nmass = 1.3\n{inertias}");
        let (a, b) = (system(&pm), system(&disk));
        let (ma, mb) = (a.fe.assemble().unwrap(), b.fe.assemble().unwrap());
        // the same node and the same nodal matrices: identical assembled values
        assert_eq!(ma.mass.val(), mb.mass.val());
        assert_eq!(ma.gyroscopic.val(), mb.gyroscopic.val());
        assert_eq!(ma.stiffness.val(), mb.stiffness.val());
        let (mut a, mut b) = (a, b);
        let w = a.omega_from_rpm(12000.0);
        let (ca, cb) = (a.complex_modes(w, 6).unwrap(), b.complex_modes(w, 6).unwrap());
        assert_eq!(ca.frequencies_hz, cb.frequencies_hz);
    }
    // and the point mass is felt: it lowers the first bending pair
    let bare = natural(&format!("{STEEL}{ROTOR}"), 0.0, 2)[0];
    let with = natural(&format!("{STEEL}{ROTOR}[[point_masses]]\nat = \"shaft@0.15\"\nmass = 1.3\n"), 0.0, 2)[0];
    assert!(with < 0.9 * bare, "{with} vs {bare}");
}

#[test]
fn bad_point_masses_name_the_field() {
    let base = format!("{STEEL}{ROTOR}");
    for (extra, needle) in [
        (
            "[[point_masses]]\nat = \"shaft@0.5\"\nmass = 1\n",
            "point_masses[0].at = \"shaft@0.5\": x = 0.5 m is off beam",
        ),
        ("[[point_masses]]\nat = \"shaft@0.1\"\nmass = -1\n", "point_masses[0].mass = -1 must be finite and > 0"),
        (
            "[[point_masses]]\nat = \"shaft@0.1\"\nmass = 1\npolar_inertia = nan\n",
            "point_masses[0].polar_inertia = NaN",
        ),
        ("[[point_masses]]\nat = \"shaft@0.1\"\nmass = 1e9\n", "point_masses[0].mass = 1e9 is above"),
        ("[[point_masses]]\nat = \"shaft@0.1\"\nmas = 1\n", "unknown field `mas`"),
    ] {
        let e = model_error(&format!("{base}{extra}"));
        assert!(e.contains(needle), "expected `{needle}` in: {e}");
    }
}

// ---------------------------------------------------------------- tapered segments

/// A cantilever (clamped by stiff springs at x = 0) of a conical tube from `od0`/`id0`
/// to `od1`/`id1` over 0.6 m: one tapered segment, or `steps` uniform segments with the
/// midpoint diameters.
fn cone(steps: Option<usize>, shear: &str) -> String {
    let (l, od, id) = (0.6, [0.06, 0.03], [0.02, 0.012]);
    let segs = match steps {
        None => format!(
            "{{ x0 = 0.0, x1 = {l}, od = {}, id = {}, od_end = {}, id_end = {}, material = \"steel\" }}",
            od[0], id[0], od[1], id[1]
        ),
        Some(n) => (0..n)
            .map(|k| {
                let t = (k as f64 + 0.5) / n as f64;
                let (x0, x1) = (l * k as f64 / n as f64, l * (k + 1) as f64 / n as f64);
                let (o, i) = (od[0] + (od[1] - od[0]) * t, id[0] + (id[1] - id[0]) * t);
                format!("{{ x0 = {x0}, x1 = {x1}, od = {o}, id = {i}, material = \"steel\" }}")
            })
            .collect::<Vec<_>>()
            .join(",\n"),
    };
    format!(
        r#"shear = "{shear}"
{STEEL}
[[beams]]
name = "shaft"
max_element_length = 0.01
segments = [ {segs} ]
[[springs]]
a = "shaft@0"
b = "ground"
stiffness = [1e10, 1e10, 1e10, 1e10, 1e10]
"#
    )
}

#[test]
fn tapered_segment_matches_a_fine_staircase_of_uniform_segments() {
    // a second discretisation of the same cone (same clamp springs): uniform elements
    // with the midpoint sections converge to it as h^2, so Richardson's extrapolation of
    // 120 and 240 steps (5 and 2.5 mm) removes the leading error; the tapered mesh (60
    // elements, h^4 without shear) is within ~1e-8 of the limit, and the extrapolated
    // staircase's h^4 remainder is of the same order
    let t = natural(&cone(None, "none"), 0.0, 6);
    let (s1, s2) = (natural(&cone(Some(120), "none"), 0.0, 6), natural(&cone(Some(240), "none"), 0.0, 6));
    let s: Vec<f64> = (0..6).map(|k| (4.0 * s2[k] - s1[k]) / 3.0).collect();
    for k in 0..6 {
        let rel = (t[k] - s[k]).abs() / s[k];
        println!("mode {k}: staircase 240 {:e}, extrapolated {rel:e}", (t[k] - s2[k]).abs() / s[k]);
        assert!(rel < 1e-6, "mode {k}: tapered {} vs staircase {} Hz ({rel:e})", t[k], s[k]);
    }
    // and the taper is felt: the uniform tube of the mean section is far off
    let mean = natural(&cone(Some(1), "none"), 0.0, 2);
    assert!((mean[0] - t[0]).abs() > 0.05 * t[0], "{mean:?} vs {t:?}");
    println!("cone (Hz): tapered {t:?}, staircase {s:?}");
}

#[test]
fn equal_end_diameters_give_todays_uniform_segment_exactly() {
    let plain = format!("{STEEL}{ROTOR}");
    let explicit = plain.replace("od = 0.04, id = 0.01,", "od = 0.04, id = 0.01, od_end = 0.04, id_end = 0.01,");
    assert_ne!(plain, explicit);
    let (a, b) = (system(&plain).fe.assemble().unwrap(), system(&explicit).fe.assemble().unwrap());
    assert_eq!(a.mass.val(), b.mass.val());
    assert_eq!(a.stiffness.val(), b.stiffness.val());
    assert_eq!(a.gyroscopic.val(), b.gyroscopic.val());
}

#[test]
fn bad_tapers_name_the_field() {
    let base = format!("{STEEL}{ROTOR}");
    for (from, to, needle) in [
        (
            "id = 0.01,",
            "id = 0.01, od_end = 0.02, id_end = 0.03,",
            "beams[0].segments[0].id_end = 0.03 must be smaller than od_end = 0.02",
        ),
        ("id = 0.01,", "id = 0.01, od_end = -0.02,", "beams[0].segments[0].od_end = -0.02 must be finite and > 0"),
        (
            "id = 0.01,",
            "id = 0.01, od_end = 0.005,",
            "beams[0].segments[0].id_end = 0.01 must be smaller than od_end = 0.005",
        ),
    ] {
        let e = model_error(&base.replace(from, to));
        assert!(e.contains(needle), "expected `{needle}` in: {e}");
    }
}

// ---------------------------------------------------------------- cross-coupled supports

/// A 10 kg point mass on a short stiff steel stub (20 mm long, 20 mm in diameter, 49 g,
/// two elements; each half, a 10 mm cantilever from the centre, bends and shears above
/// 30 kHz, so that at the 50 Hz of the translation modes the stub bends by less than
/// (50 / 3e4)^2 of its motion), held at its centre by one spring to ground with the
/// given stiffness and damping (TOML values).
fn mass_on_spring(stiffness: &str, damping: &str) -> String {
    format!(
        r#"
{STEEL}
[[beams]]
name = "rotor"
segments = [ {{ x0 = 0.0, x1 = 0.02, od = 0.02, material = "steel" }} ]
[[point_masses]]
at = "rotor@0.01"
mass = 10
diametral_inertia = 0.01
[[springs]]
a = "rotor@0.01"
b = "ground"
stiffness = {stiffness}
damping = {damping}
"#
    )
}

/// Total translating mass of [`mass_on_spring`]: the point mass and the beam (a rigid
/// translation is exact in the element's interpolation).
fn translating_mass() -> f64 {
    10.0 + 7850.0 * PI / 4.0 * 0.02 * 0.02 * 0.02
}

fn matrix(k: f64, kyz: f64, kzy: f64, kzz: f64) -> String {
    format!(
        "[[4e7, 0, 0, 0, 0], [0, {k:e}, {kyz:e}, 0, 0], [0, {kzy:e}, {kzz:e}, 0, 0], [0, 0, 0, 1e5, 0], [0, 0, 0, 0, 1e5]]"
    )
}

/// The two oscillating roots of `m l^2 + c l + k = -/+ i q` (the y-z block
/// `[[k, q], [-q, k]]`, damping `c I`), by the quadratic formula, sorted by frequency.
fn circulatory_roots(m: f64, k: f64, q: f64, c: f64) -> Vec<c64> {
    let mut out: Vec<c64> = [c64::new(k, q), c64::new(k, -q)]
        .into_iter()
        .flat_map(|kk| {
            let disc = (c64::new(c * c, 0.0) - kk * (4.0 * m)).sqrt();
            [(-c + disc) / (2.0 * m), (-c - disc) / (2.0 * m)]
        })
        .filter(|l| l.im > 0.0)
        .collect();
    out.sort_by(|a, b| a.im.total_cmp(&b.im));
    out
}

#[test]
fn circulatory_spring_matches_the_two_dof_closed_form_and_its_stability_onset() {
    let (m, k, c) = (translating_mass(), 1e6, 40.0);
    // tolerance: the stub's bending, (50 Hz / 30 kHz)^2 = 3e-6 of its 0.5 % share of
    // the mass (1e-8 at most), and the eigen-solver's round-off on the stub's stiff, nearly
    // massless end rotations (measured 1e-9 to 3e-9 on these roots): 1e-8
    let wn = (k / m).sqrt();
    // onset: the forward root's real part vanishes when q = c wn
    for (q, stable) in [(0.0, true), (0.9 * c * wn, true), (1.1 * c * wn, false), (0.2 * k, false)] {
        let text = mass_on_spring(&matrix(k, q, -q, k), "[0, 40, 40, 0, 0]");
        let mut s = system(&text);
        let cm = s.complex_modes(0.0, 2).unwrap();
        let exact = circulatory_roots(m, k, q, c);
        for (j, e) in exact.iter().enumerate() {
            // the 2-DOF block is exact on the model (the reduced basis holds both
            // translations); below the onset both roots have the same frequency to
            // first order in q, so they are matched to the nearest FE root
            let l = cm.eigenvalues[..2].iter().min_by(|a, b| (**a - e).norm().total_cmp(&(**b - e).norm())).unwrap();
            assert!((l - e).norm() < 1e-8 * e.norm(), "q = {q}: root {j} {l} vs {e}");
        }
        let least = cm.damping_ratios[..2].iter().copied().fold(f64::INFINITY, f64::min);
        assert_eq!(least > 0.0, stable, "q = {q}: damping ratios {:?}", &cm.damping_ratios[..2]);
        if q > 0.0 {
            // max |K - K^T| / max |K| = 2 q over the stub's largest stiffness entry
            assert!(s.stiffness_asymmetry().unwrap() > 0.0);
        }
        // the undamped modes are those of the symmetric part: the skew q drops out
        let f = s.natural_modes(0.0, 2).unwrap().frequencies_hz;
        for fj in f {
            assert!((fj / (wn / (2.0 * PI)) - 1.0).abs() < 1e-8, "q = {q}: undamped {fj} Hz vs {} Hz", wn / (2.0 * PI));
        }
    }
}

#[test]
fn circulatory_spring_frequency_response_and_static_deflection_match_the_closed_form() {
    let (m, k, q, c) = (translating_mass(), 1e6, 3e5, 40.0);
    let text = mass_on_spring(&matrix(k, q, -q, k), "[0, 40, 40, 0, 0]");
    let mut s = system(&text);
    let p = s.model.point("rotor@0.01", "probe").unwrap();
    let (y, z) = (s.dof(&p, Dof::Uy).unwrap(), s.dof(&p, Dof::Uz).unwrap());
    // static: [[k, q], [-q, k]] (y, z) = (F, 0) gives y = k F / (k^2 + q^2), z = q F / (k^2 + q^2)
    let sys = s.fe.assemble().unwrap();
    let mut f = vec![0.0; s.n_dof()];
    f[y] = 100.0;
    let x = fe_core::analysis::static_solve(&sys.stiffness, &f).unwrap();
    let d = k * k + q * q;
    assert!((x[y] / (k * 100.0 / d) - 1.0).abs() < 1e-9, "y = {}", x[y]);
    assert!((x[z] / (q * 100.0 / d) - 1.0).abs() < 1e-9, "z = {}", x[z]);
    // FRF (no structural damping: the direct solve): H = (K - w^2 m + i w c)^-1 on (y, z)
    let freqs = [10.0, 45.0, 52.0, 80.0];
    for (out, col) in [(y, 0), (z, 1)] {
        let h = s.receptance(0.0, y, out, &freqs).unwrap();
        for (hz, hv) in freqs.iter().zip(&h) {
            let w = 2.0 * PI * hz;
            let a = c64::new(k - w * w * m, w * c);
            let det = a * a + q * q;
            // inverse of [[a, q], [-q, a]]: [[a, -q], [q, a]] / det, first column
            let exact = if col == 0 { a / det } else { c64::new(q, 0.0) / det };
            // the model's 1e-9 (see the complex roots) amplified near the 50.2 Hz
            // resonance by w^2 m / |k - w^2 m + i w c| (15 at 52 Hz)
            assert!((hv - exact).norm() < 1e-7 * exact.norm(), "{hz} Hz, out {col}: {hv} vs {exact}");
        }
    }
}

#[test]
fn symmetric_cross_coupling_equals_rotated_principal_springs() {
    let (m, k1, k2, a) = (translating_mass(), 2e6, 5e5, 0.4f64);
    // K = R diag(k1, k2) R^T in the y-z plane, R the rotation by a
    let (cs, sn) = (a.cos(), a.sin());
    let (kyy, kzz, kyz) = (k1 * cs * cs + k2 * sn * sn, k1 * sn * sn + k2 * cs * cs, (k1 - k2) * sn * cs);
    let rotated = natural(&mass_on_spring(&matrix(kyy, kyz, kyz, kzz), "[0, 0, 0, 0, 0]"), 0.0, 2);
    let principal = natural(&mass_on_spring(&format!("[4e7, {k1:e}, {k2:e}, 1e5, 1e5]"), "[0, 0, 0, 0, 0]"), 0.0, 2);
    for j in 0..2 {
        // the same eigenvalues of a rotated matrix: equal to round-off of the solver
        // eigenvalues of a rotated matrix: equal to the solver's round-off on the stub
        // (measured 3e-9, see the complex roots above)
        assert!((rotated[j] / principal[j] - 1.0).abs() < 1e-8, "{rotated:?} vs {principal:?}");
    }
    let exact = [k2, k1].map(|k| (k / m).sqrt() / (2.0 * PI));
    for j in 0..2 {
        assert!((principal[j] / exact[j] - 1.0).abs() < 1e-8, "{principal:?} vs {exact:?}");
    }
}

/// A rotating version of [`mass_on_spring`] held by one linear bearing (or the
/// equivalent spring) at its centre.
fn mass_on_bearing(support: &str) -> String {
    mass_on_spring("[1, 1, 1, 1, 1]", "[0, 0, 0, 0, 0]")
        .replace("[[beams]]\nname = \"rotor\"", "[[beams]]\nname = \"rotor\"\nrotating = true")
        .replace(
            "[[springs]]\na = \"rotor@0.01\"\nb = \"ground\"\nstiffness = [1, 1, 1, 1, 1]\ndamping = [0, 0, 0, 0, 0]\n",
            support,
        )
}

#[test]
fn cross_coupled_linear_bearing_equals_the_spring_of_the_same_matrix() {
    let bearing = mass_on_bearing(
        r#"[[bearings]]
name = "B1"
type = "B7010C"
shaft = "rotor@0.01"
housing = "ground"
model = "linear"
linear = { radial = 1e6, axial = 4e7, tilt = 1e5, radial_damping = 40, kyz = 2e5, kzy = -2e5, cyz = 5, czy = -5 }
"#,
    );
    let spring = mass_on_bearing(
        r#"[[springs]]
a = "rotor@0.01"
b = "ground"
stiffness = [[4e7, 0, 0, 0, 0], [0, 1e6, 2e5, 0, 0], [0, -2e5, 1e6, 0, 0], [0, 0, 0, 1e5, 0], [0, 0, 0, 0, 1e5]]
damping = [[0, 0, 0, 0, 0], [0, 40, 5, 0, 0], [0, -5, 40, 0, 0], [0, 0, 0, 0, 0], [0, 0, 0, 0, 0]]
"#,
    );
    // the same bearing given by its full matrices
    let matrices = bearing.replace(
        "linear = { radial = 1e6, axial = 4e7, tilt = 1e5, radial_damping = 40, kyz = 2e5, kzy = -2e5, cyz = 5, czy = -5 }",
        &format!(
            "linear = {{ {} }}",
            spring.split("[[springs]]").nth(1).unwrap().lines().skip(3).collect::<Vec<_>>().join(", ")
        ),
    );
    assert_ne!(matrices, bearing);
    let w = system(&bearing).omega_from_rpm(3000.0);
    let cb = system(&spring).complex_modes(w, 4).unwrap();
    for text in [&bearing, &matrices] {
        let ca = system(text).complex_modes(w, 4).unwrap();
        for j in 0..4 {
            // the same matrices assembled: equal to round-off
            assert!((ca.eigenvalues[j] - cb.eigenvalues[j]).norm() < 1e-10 * cb.eigenvalues[j].norm());
        }
    }
    let ca = system(&bearing).complex_modes(w, 4).unwrap();
    assert!(ca.damping_ratios[0] < 0.0 || ca.damping_ratios[1] < 0.0, "kyz = 2e5 > c wn = 1.3e4: unstable");
}

#[test]
fn speed_tables_interpolate_linearly_in_rpm_and_hold_beyond_the_ends() {
    let m = translating_mass();
    let f = |k: f64| (k / m).sqrt() / (2.0 * PI);
    let spring = mass_on_spring("[1, 1, 1, 1, 1]", "[0, 0, 0, 0, 0]").replace(
        "stiffness = [1, 1, 1, 1, 1]\ndamping = [0, 0, 0, 0, 0]",
        "speed_table = [ { rpm = 1000, stiffness = [4e7, 1e6, 1e6, 1e5, 1e5] },\n  { rpm = 11000, stiffness = [4e7, 3e6, 3e6, 1e5, 1e5], damping = [0, 10, 10, 0, 0] } ]",
    );
    let bearing = mass_on_bearing(
        r#"[[bearings]]
name = "B1"
type = "B7010C"
shaft = "rotor@0.01"
housing = "ground"
model = "linear"
linear_table = [ { rpm = 1000, radial = 1e6, axial = 4e7, tilt = 1e5 }, { rpm = 11000, radial = 3e6, axial = 4e7, tilt = 1e5 } ]
"#,
    );
    for text in [spring, bearing] {
        // below the table, at a quarter, beyond it (the beam's gyroscopic effect on the
        // translations is nil: the point mass sits at the centre of a symmetric support)
        for (rpm, k) in [(0.0, 1e6), (500.0, 1e6), (3500.0, 1.5e6), (6000.0, 2e6), (20000.0, 3e6)] {
            let got = natural(&text, rpm, 1)[0];
            // the closed form of a mass on a spring; 1e-8 as for the complex roots above
            assert!((got / f(k) - 1.0).abs() < 1e-8, "{rpm} rpm: {got} Hz vs {} Hz", f(k));
        }
    }
}

#[test]
fn bad_linear_supports_name_the_field_and_value() {
    let s = |st: &str| mass_on_spring(st, "[0, 0, 0, 0, 0]");
    let bad_rows = "[[4e6, 0, 0, 0, 0], [0, 1e6, 0, 0, 0], [0, 0, -1, 0, 0], [0, 0, 0, 1e3, 0], [0, 0, 0, 0, 1e3]]";
    let nan_off = "[[4e6, 0, 0, 0, 0], [0, 1e6, nan, 0, 0], [0, 0, 1e6, 0, 0], [0, 0, 0, 1e3, 0], [0, 0, 0, 0, 1e3]]";
    let cases = [
        (s(bad_rows), "springs[0].stiffness[2][2] = -1 must be finite and >= 0".to_string()),
        (s(nan_off), "springs[0].stiffness[1][2] = NaN must be finite".to_string()),
        (s("[1, 2, 3, 4]"), "4 entries: expected 5 numbers".to_string()),
        (s("[[1, 2, 3, 4, 5], [1, 2, 3, 4, 5], [1, 2, 3, 4, 5], [1, 2, 3, 4, 5], [1, 2, 3, 4]]"), "row 4 has 4 entries".to_string()),
        (
            s("[1, 1, 1, 1, 1]").replace(
                "stiffness = [1, 1, 1, 1, 1]\ndamping = [0, 0, 0, 0, 0]",
                "speed_table = [ { rpm = 5000, stiffness = [1, 1, 1, 1, 1] }, { rpm = 4000, stiffness = [1, 1, 1, 1, 1] } ]",
            ),
            "springs[0].speed_table[1].rpm = 4000 must be greater than the previous row's 5000".to_string(),
        ),
        (
            s("[1, 1, 1, 1, 1]").replace("damping = [0, 0, 0, 0, 0]", "speed_table = [ { rpm = 0, stiffness = [1, 1, 1, 1, 1] } ]"),
            "springs[0]: give either stiffness/damping or speed_table, not both".to_string(),
        ),
        (
            s("[1, 1, 1, 1, 1]").replace("stiffness = [1, 1, 1, 1, 1]\n", "speed_table = [ { rpm = 0, stiffness = [1, 1, 1, 1, 1] } ]\n"),
            "springs[0].damping: give the damping in the rows of speed_table".to_string(),
        ),
        (s("[1, 1, 1, 1, 1]").replace("stiffness = [1, 1, 1, 1, 1]\n", ""), "springs[0].stiffness: missing".to_string()),
    ];
    for (text, needle) in cases {
        let e = model_error(&text);
        assert!(e.contains(&needle), "expected `{needle}` in: {e}");
    }
    let b = |lin: &str| {
        mass_on_bearing(&format!(
            "[[bearings]]\nname = \"B1\"\ntype = \"B7010C\"\nshaft = \"rotor@0.01\"\nhousing = \"ground\"\nmodel = \"linear\"\n{lin}\n"
        ))
    };
    for (lin, needle) in [
        ("linear = { radial = 1e6, axial = 1e6, kyz = nan }", "bearings[0].linear.kyz = NaN must be finite"),
        ("linear = { radial = 1e6, axial = 1e6, rpm = 100 }", "bearings[0].linear.rpm = 100: a speed belongs"),
        ("linear_table = [ { radial = 1e6, axial = 1e6 } ]", "bearings[0].linear_table[0].rpm: missing"),
        ("linear_table = [ { rpm = -5, radial = 1e6, axial = 1e6 } ]", "bearings[0].linear_table[0].rpm = -5"),
        ("linear_table = [ { rpm = 0, radial = -1e6, axial = 1e6 } ]", "bearings[0].linear_table[0].radial = -1000000"),
        ("linear = { axial = 1e6 }", "bearings[0].linear.radial: missing (N/m)"),
        (
            "linear = { radial = 1e6, stiffness = [1, 1, 1, 1, 1] }",
            "bearings[0].linear: give either the stiffness/damping",
        ),
        ("linear = { stiffness = [1, 1, -1, 1, 1] }", "bearings[0].linear.stiffness[2] = -1"),
        (
            "linear = { radial = 1e6, axial = 1e6, damping = [1, 1, 1, 1, 1] }",
            "bearings[0].linear.damping: a damping matrix",
        ),
    ] {
        let e = model_error(&b(lin));
        assert!(e.contains(needle), "expected `{needle}` in: {e}");
    }
}

// ---------------------------------------------------------------- shipped files

#[test]
fn the_features_example_loads_and_has_its_features() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/spindles/features.toml");
    let m = Model::load(&path).unwrap_or_else(|e| panic!("{e}"));
    assert!(!m.point_masses.is_empty());
    assert!(m.sections.iter().flatten().any(|s| s.tapered()));
    assert!(m.springs.iter().any(|s| s.law.speed_dependent()));
    let mut s = SpindleSystem::build(&m, &Catalogue::builtin(), &[]).unwrap();
    let w = s.omega_from_rpm(m.spec.speed_rpm);
    let cm = s.complex_modes(w, 6).unwrap();
    assert!(cm.frequencies_hz.iter().all(|f| f.is_finite() && *f > 0.0));
}

/// The time simulation of the features example (linear bearings, one cross-coupled,
/// damped; a seal spring with a speed table) against the same spindle with each bearing
/// replaced by the spring of the same 5x5 stiffness and damping: the bearings act
/// through the integrator's nonlinearity, the springs in its linear part (with their
/// non-symmetric K), so the two runs are two computations of one response.
#[test]
fn simulated_linear_bearings_equal_the_springs_of_the_same_coefficients() {
    use spindle_dynamics::simulate::{CaseSpec, RunOptions, run_case};
    let dir = std::env::temp_dir().join(format!("spindle-features-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let model =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/spindles/features.toml"))
            .unwrap();
    let start = model.find("[[bearings]]").unwrap();
    let end = model.find("# a labyrinth seal").unwrap();
    let springs = r#"[[springs]]
a = "shaft@0.08"
b = "ground"
stiffness = [5.0e7, 2.0e8, 2.0e8, 0.0, 0.0]
damping = [0.0, 2000.0, 2000.0, 0.0, 0.0]
[[springs]]
a = "shaft@0.28"
b = "ground"
stiffness = [[0, 0, 0, 0, 0], [0, 1.2e8, 2.0e6, 0, 0], [0, -2.0e6, 1.2e8, 0, 0], [0, 0, 0, 0, 0], [0, 0, 0, 0, 0]]
damping = [0.0, 1500.0, 1500.0, 0.0, 0.0]

"#;
    std::fs::write(dir.join("bearings.toml"), &model).unwrap();
    std::fs::write(dir.join("springs.toml"), format!("{}{springs}{}", &model[..start], &model[end..])).unwrap();
    let run = |file: &str, full: bool| {
        let text = format!(
            "model = \"{file}\"\nspeed_rpm = 15000.0\nduration = 0.004\ndt = 1e-5\n[[unbalance]]\nat = \"shaft@0.0\"\nforce = 50.0\n[[outputs]]\nat = \"shaft@0.0\"\ndirections = [\"y\", \"z\"]\n"
        );
        let case: CaseSpec = toml::from_str(&text).unwrap();
        let opts = RunOptions { full, ..Default::default() };
        let r = run_case(&case, &dir.join("case.toml"), &Catalogue::builtin(), opts).unwrap_or_else(|e| panic!("{e}"));
        (r.column("shaft@0.0:y:disp").unwrap(), r.column("shaft@0.0:z:disp").unwrap())
    };
    let (by, bz) = run("bearings.toml", true);
    let (sy, sz) = run("springs.toml", true);
    let amp = by.iter().chain(&bz).fold(0.0f64, |a, v| a.max(v.abs()));
    assert!(amp > 0.0);
    // the same linear equations, solved once with the supports in the condensed Newton
    // (converged to round-off: they are linear) and once in the factorised matrix:
    // measured 4e-13 of the amplitude (with the bearings' damping dropped, as before it
    // was kept, 1.8e-2)
    let diff = by.iter().zip(&sy).chain(bz.iter().zip(&sz)).fold(0.0f64, |a, (p, q)| a.max((p - q).abs()));
    assert!(diff <= 1e-10 * amp, "bearings vs springs: {diff:e} of {amp:e}");
    let (ry, rz) = run("bearings.toml", false);
    let rd = ry.iter().zip(&by).chain(rz.iter().zip(&bz)).fold(0.0f64, |a, (p, q)| a.max((p - q).abs()));
    // the default reduced-order run: the same, its boundary holds every support DOF
    // (measured 1e-12 on this steady-state start)
    assert!(rd <= 1e-8 * amp, "reduced vs full: {rd:e} of {amp:e}");
    println!("full: bearings vs springs {:e}; reduced vs full {:e} (of the amplitude)", diff / amp, rd / amp);
    std::fs::remove_dir_all(&dir).ok();
}

/// A point mass's inertias against the closed form of a rigid rotor tilting on a
/// spring: `Id w^2 -/+ Ip W w - k_t = 0` for the forward and backward tilt whirl at spin
/// speed `W`, with `Id`, `Ip` the point mass's plus the stub's (a rigid rotation is
/// exact in the element's interpolation: `rho A L^3 / 12 + rho I L` and `2 rho I L`).
#[test]
fn point_mass_inertias_give_the_gyroscopic_tilt_whirl_of_a_rigid_rotor() {
    let text =
        mass_on_bearing("[[springs]]\na = \"rotor@0.01\"\nb = \"ground\"\nstiffness = [4e7, 1e6, 1e6, 1e5, 1e5]\n")
            .replace("diametral_inertia = 0.01\n", "diametral_inertia = 0.01\npolar_inertia = 0.015\n");
    let (rho, l, d) = (7850.0, 0.02f64, 0.02f64);
    let (a, i) = (PI * d * d / 4.0, PI * d.powi(4) / 64.0);
    let id = 0.01 + rho * a * l.powi(3) / 12.0 + rho * i * l;
    let ip = 0.015 + 2.0 * rho * i * l;
    let kt = 1e5;
    let mut s = system(&text);
    for rpm in [0.0, 8000.0, 20000.0] {
        let w = s.omega_from_rpm(rpm);
        let cm = s.complex_modes(w, 8).unwrap();
        for sign in [1.0, -1.0] {
            let g = sign * ip * w;
            let exact = (g + (g * g + 4.0 * id * kt).sqrt()) / (2.0 * id) / (2.0 * PI);
            let fe = cm.frequencies_hz.iter().min_by(|x, y| (*x - exact).abs().total_cmp(&(*y - exact).abs())).unwrap();
            // the stub bends by less than (f / 30 kHz)^2 of its motion and carries 3e-4 of
            // the inertia: 2e-7 at the 812 Hz forward whirl of 20000 rpm (measured 1.6e-8
            // there, 1e-9 and below at the lower speeds)
            assert!((fe / exact - 1.0).abs() < 2e-7, "{rpm} rpm, sign {sign}: {fe} Hz vs {exact} Hz");
        }
    }
}
