//! Validation rows of the `fe` group: the Timoshenko shaft element and the rotor analyses
//! of fe-core against closed forms (each tolerance is justified in fe-core's tests, where
//! the same cases are asserted).
use std::f64::consts::PI;

use fe_core::analysis::{
    Damping, ModalBasis, Whirl, complex_modes, forward_fraction, natural_modes, receptance, static_solve,
    structural_damping,
};
use fe_core::testing::{PinnedBeam, STEEL, fix_all, steel_element as element, uniform_beam};
use fe_core::{Coupling5, Disk, Dof, FeModel, ShearCoefficient, c64};

use super::{Ctx, Row};

/// The shared pinned-pinned reference beam (hollow steel shaft, L/OD = 7.5).
const BEAM: PinnedBeam = PinnedBeam::reference(ShearCoefficient::Hutchinson);
const L: f64 = BEAM.length;
const OD: f64 = BEAM.outer_diameter;
const ID: f64 = BEAM.inner_diameter;

fn pinned_freqs(n: usize, shear: ShearCoefficient) -> anyhow::Result<Vec<f64>> {
    let s = PinnedBeam { shear, ..BEAM }.model(n)?.assemble()?;
    Ok(natural_modes(&s.mass, &s.stiffness, 8)?.frequencies_hz)
}

/// The rows of this group.
pub fn rows(_ctx: &Ctx) -> anyhow::Result<Vec<Row>> {
    let mut rows = Vec::new();
    element_rows(&mut rows)?;
    static_rows(&mut rows)?;
    frequency_rows(&mut rows)?;
    rotor_rows(&mut rows)?;
    Ok(rows)
}

fn element_rows(rows: &mut Vec<Row>) -> anyhow::Result<()> {
    let mut max_asym: f64 = 0.0;
    let mut max_g: f64 = 0.0;
    let mut all_pd = true;
    let mut null_dims = Vec::new();
    for (l, od, id) in [(0.1, 0.05, 0.0), (0.02, 0.08, 0.06), (0.5, 0.03, 0.01)] {
        for shear in [ShearCoefficient::Hutchinson, ShearCoefficient::Cowper, ShearCoefficient::None] {
            let e = element(l, od, id, shear);
            for m in [e.mass(), e.stiffness(), e.geometric_stiffness(1e3), e.centrifugal()] {
                let s = m.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
                for i in 0..10 {
                    for j in 0..10 {
                        max_asym = max_asym.max((m[i][j] - m[j][i]).abs() / s);
                    }
                }
            }
            let g = e.gyroscopic();
            let s = g.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
            for i in 0..10 {
                for j in 0..10 {
                    max_g = max_g.max((g[i][j] + g[j][i]).abs() / s);
                }
            }
            let dm = faer::Mat::<f64>::from_fn(10, 10, |i, j| e.mass()[i][j]);
            all_pd &= dm.llt(faer::Side::Lower).is_ok();
            let k = e.stiffness();
            let ev = faer::Mat::<f64>::from_fn(10, 10, |i, j| k[i][j])
                .self_adjoint_eigenvalues(faer::Side::Lower)
                .map_err(|e| anyhow::anyhow!("{e:?}"))?;
            null_dims.push(ev.iter().filter(|v| v.abs() < 1e-11 * ev[9]).count());
        }
    }
    rows.push(Row::check(
        "element M, K, K_P, M_C symmetric; G skew (9 elements)",
        format!("max rel asym {max_asym:.1e}, G+G^T {max_g:.1e}"),
        "<= 1e-15 (one rounding)",
        max_asym <= 1e-15 && max_g == 0.0,
    ));
    rows.push(Row::check(
        "element M positive definite, K null space = 5 rigid motions",
        format!("M PD: {all_pd}, null dims {null_dims:?}"),
        "PD, all 5 (3 translations + 2 rotations; no torsion DOF)",
        all_pd && null_dims.iter().all(|&d| d == 5),
    ));
    Ok(())
}

fn static_rows(rows: &mut Vec<Row>) -> anyhow::Result<()> {
    let e = element(L, OD, ID, ShearCoefficient::Hutchinson);
    let ei = e.material.youngs_modulus * e.inertia();
    let kga = e.shear_coefficient() * e.material.shear_modulus() * e.area();
    let p = 1000.0;
    let exact = p * L.powi(3) / (3.0 * ei) + p * L / kga;
    for n in [1, 5] {
        let mut m = uniform_beam(n, L, OD, ID, ShearCoefficient::Hutchinson)?;
        for d in Dof::ALL {
            m.fix(0, d)?;
        }
        let mut f = vec![0.0; m.n_dof()];
        let tip = m.dof_index(n, Dof::Uy).ok_or_else(|| anyhow::anyhow!("tip DOF"))?;
        f[tip] = p;
        let x = static_solve(&m.assemble()?.stiffness, &f)?;
        // nodally exact element: round-off only
        rows.push(Row::rel(format!("cantilever tip deflection with shear, {n} element(s) (m)"), x[tip], exact, 1e-9));
    }
    Ok(())
}

fn frequency_rows(rows: &mut Vec<Row>) -> anyhow::Result<()> {
    // pinned-pinned Timoshenko (shear + rotary inertia), 80 elements: O(h^2) error <= 6e-4
    let f80 = pinned_freqs(80, ShearCoefficient::Hutchinson)?;
    let f40 = pinned_freqs(40, ShearCoefficient::Hutchinson)?;
    for mode in 1..=4 {
        let exact = BEAM.frequency_hz(mode);
        rows.push(Row::rel(format!("pinned Timoshenko beam mode {mode}, 80 el (Hz)"), f80[2 * mode - 2], exact, 6e-4));
        let rich = (4.0 * f80[2 * mode - 2] - f40[2 * mode - 2]) / 3.0;
        rows.push(Row::rel(format!("pinned Timoshenko mode {mode}, Richardson 40/80 el (Hz)"), rich, exact, 2e-6));
    }
    // free-free Euler-Bernoulli, slender (L/D = 500), 40 elements
    let (l, d, n) = (1.0, 0.002, 40);
    let mut m = uniform_beam(n, l, d, 0.0, ShearCoefficient::None)?;
    fix_all(&mut m, Dof::Ux)?;
    let s = m.assemble()?;
    let modes = natural_modes(&s.mass, &s.stiffness, m.n_dof())?;
    let eb = element(l, d, 0.0, ShearCoefficient::None);
    let c = (eb.material.youngs_modulus * eb.inertia() / (eb.material.density * eb.area() * l.powi(4))).sqrt();
    let lmax = modes.eigenvalues.last().copied().unwrap_or(0.0);
    let rigid = modes.eigenvalues[..4].iter().fold(0.0f64, |a, v| a.max(v.abs()));
    rows.push(Row::check(
        "free-free beam: 4 rigid-body eigenvalues (rad^2/s^2)",
        format!("max abs(lambda) {rigid:.1e}, lambda_5 {:.1e}, lambda_max {lmax:.1e}", modes.eigenvalues[4]),
        "< 1e-13 lambda_max (round-off) and < 1e-6 lambda_5",
        rigid < 1e-13 * lmax && rigid < 1e-6 * modes.eigenvalues[4],
    ));
    for (k, bl) in [4.730_040_745, 7.853_204_624, 10.995_607_838].iter().enumerate() {
        rows.push(Row::rel(
            format!("free-free Euler-Bernoulli mode {} (beta L = {bl:.4}) (Hz)", k + 1),
            modes.frequencies_hz[4 + 2 * k],
            bl * bl * c / (2.0 * PI),
            5e-5,
        ));
    }
    // mesh convergence order, mode 2 of the pinned beam on 4/8/16 elements
    for (shear, lo, hi, label) in [
        (ShearCoefficient::None, 3.5, 4.5, "Euler-Bernoulli (phi = 0), expected 4"),
        (ShearCoefficient::Hutchinson, 1.8, 2.3, "Timoshenko, expected 2 (shear strain constant per element)"),
    ] {
        // Timoshenko closed form, or the Rayleigh beam's for ShearCoefficient::None
        let exact = PinnedBeam { shear, ..BEAM }.frequency_hz(2);
        let mut errs = Vec::new();
        for n in [4, 8, 16] {
            errs.push(((pinned_freqs(n, shear)?[2] - exact) / exact).abs());
        }
        let p1 = (errs[0] / errs[1]).log2();
        let p2 = (errs[1] / errs[2]).log2();
        rows.push(Row::check(
            format!("mesh convergence order of frequency, {label}"),
            format!("{p1:.2}, {p2:.2} (errors {:.1e}, {:.1e}, {:.1e})", errs[0], errs[1], errs[2]),
            format!("in [{lo}, {hi}]"),
            [p1, p2].iter().all(|p| (lo..=hi).contains(p)),
        ));
    }
    // fixed-free axial rod: exact discrete dispersion of consistent linear elements
    let (n, l) = (50, 2.0);
    let mut m = uniform_beam(n, l, 0.05, 0.0, ShearCoefficient::Hutchinson)?;
    for d in [Dof::Uy, Dof::Uz, Dof::RotY, Dof::RotZ] {
        fix_all(&mut m, d)?;
    }
    m.fix(0, Dof::Ux)?;
    let s = m.assemble()?;
    let modes = natural_modes(&s.mass, &s.stiffness, 3)?;
    let c = (STEEL.youngs_modulus / STEEL.density).sqrt();
    let h = l / n as f64;
    for j in 1..=3 {
        let k = (2 * j - 1) as f64 * PI / (2.0 * l);
        rows.push(Row::rel(
            format!("fixed-free rod axial mode {j}, 50 el vs continuum (Hz)"),
            modes.frequencies_hz[j - 1],
            k * c / (2.0 * PI),
            1.1 * (k * h).powi(2) / 24.0,
        ));
    }
    // axial tension: w^2 = w0^2 (1 + P L^2 / (pi^2 E I)), slender Euler-Bernoulli pinned beam
    let (l, d, n) = (1.0, 0.01, 30);
    let e = element(l / n as f64, d, 0.0, ShearCoefficient::None);
    let pcr = PI * PI * e.material.youngs_modulus * e.inertia() / (l * l);
    let f_at = |p: f64| -> anyhow::Result<f64> {
        let mut m = FeModel::new();
        m.add_nodes(n + 1);
        for k in 0..n {
            m.add_beam(k, k + 1, e, false, p)?;
        }
        fix_all(&mut m, Dof::Ux)?;
        for node in [0, n] {
            m.fix(node, Dof::Uy)?;
            m.fix(node, Dof::Uz)?;
        }
        let s = m.assemble()?;
        Ok(natural_modes(&s.mass, &(&s.stiffness + &s.geometric), 1)?.frequencies_hz[0])
    };
    let f0 = f_at(0.0)?;
    for ratio in [2.0, -0.5] {
        rows.push(Row::rel(
            format!("pinned beam under axial force P = {ratio} P_cr: (w/w0)^2"),
            (f_at(ratio * pcr)? / f0).powi(2),
            1.0 + ratio,
            1e-5,
        ));
    }
    Ok(())
}

fn disk_rotor(n_el: usize) -> anyhow::Result<FeModel> {
    let mut m = FeModel::new();
    m.add_nodes(n_el + 1);
    let e = element(1.5 / n_el as f64, 0.05, 0.0, ShearCoefficient::Hutchinson);
    for k in 0..n_el {
        m.add_beam(k, k + 1, e, true, 0.0)?;
    }
    let per = n_el / 6;
    m.add_disk(2 * per, Disk::tube(0.28, 0.05, 0.07, 7810.0), true)?;
    m.add_disk(5 * per, Disk::tube(0.35, 0.05, 0.07, 7810.0), true)?;
    for node in [0, n_el] {
        m.add_coupling(node, None, Coupling5::diagonal([1e7, 1e6, 1e6, 0.0, 0.0], [0.0; 5]))?;
    }
    Ok(m)
}

fn rotor_rows(rows: &mut Vec<Row>) -> anyhow::Result<()> {
    // rigid disk on isotropic springs: Id w^2 -/+ Ip Omega w - kr = 0
    let d = Disk { mass: 10.0, diametral_inertia: 0.05, polar_inertia: 0.09 };
    let (kt, kr, omega) = (1e8, 2e4, 3000.0);
    let mut m = FeModel::new();
    m.add_nodes(1);
    m.add_disk(0, d, true)?;
    m.add_coupling(0, None, Coupling5::diagonal([0.0, kt, kt, kr, kr], [0.0; 5]))?;
    m.fix(0, Dof::Ux)?;
    let modes = complex_modes(&m.assemble()?.at_speed(omega, false), None, 4, &[], ModalBasis::Full)?;
    let disc = ((d.polar_inertia * omega).powi(2) + 4.0 * d.diametral_inertia * kr).sqrt();
    let wf = (d.polar_inertia * omega + disc) / (2.0 * d.diametral_inertia);
    let wb = (-d.polar_inertia * omega + disc) / (2.0 * d.diametral_inertia);
    let (ry, rz) = (m.dof_index(0, Dof::RotY).unwrap_or(0), m.dof_index(0, Dof::RotZ).unwrap_or(0));
    let find = |w: f64| modes.eigenvalues.iter().position(|l| (l.im / w - 1.0).abs() < 1e-6);
    for (label, w, forward) in [("forward", wf, true), ("backward", wb, false)] {
        let Some(k) = find(w) else {
            rows.push(Row::check(
                format!("rigid disk {label} tilt whirl at 3000 rad/s"),
                "not found",
                format!("{w:.6e} rad/s"),
                false,
            ));
            continue;
        };
        rows.push(Row::rel(
            format!("rigid disk {label} tilt whirl at 3000 rad/s (rad/s)"),
            modes.eigenvalues[k].im,
            w,
            1e-10,
        ));
        let sh = modes.shapes.col(k);
        let ff = forward_fraction(&[sh[rz], -sh[ry]], &[(0, 1)]);
        rows.push(Row::check(
            format!("gyroscopic sign: {label} root's axis orbit (rot_z, -rot_y)"),
            format!("forward fraction {ff:.4}"),
            if forward { "> 0.999 (turns +y -> +z with the spin)" } else { "< 0.001 (turns against the spin)" },
            if forward { ff > 0.999 } else { ff < 0.001 },
        ));
    }
    disk_rotor_rows(rows)
}

/// The two-disk rotor: whirl splitting with speed, reduced against full complex modes.
fn disk_rotor_rows(rows: &mut Vec<Row>) -> anyhow::Result<()> {
    // Friswell-style two-disk rotor: forward frequencies rise, backward fall with speed
    let m = disk_rotor(6)?;
    let s = m.assemble()?;
    let pairs = m.whirl_pairs();
    let first = |rpm: f64, which: Whirl| -> anyhow::Result<Vec<f64>> {
        let modes = complex_modes(&s.at_speed(rpm * PI / 30.0, false), None, 10, &pairs, ModalBasis::Full)?;
        Ok(modes
            .frequencies_hz
            .iter()
            .zip(&modes.whirl)
            .filter(|(_, w)| **w == which)
            .map(|(f, _)| *f)
            .take(2)
            .collect())
    };
    let (f1, f4) = (first(1000.0, Whirl::Forward)?, first(4000.0, Whirl::Forward)?);
    let (b1, b4) = (first(1000.0, Whirl::Backward)?, first(4000.0, Whirl::Backward)?);
    let ok = f1.len() == 2
        && f4.len() == 2
        && b1.len() == 2
        && b4.len() == 2
        && (0..2).all(|i| f4[i] > f1[i] && b4[i] < b1[i]);
    rows.push(Row::check(
        "two-disk rotor 1000 -> 4000 rpm: first two forward / backward modes (Hz)",
        format!("FW {f1:.2?} -> {f4:.2?}; BW {b1:.2?} -> {b4:.2?}"),
        "forward rise, backward fall",
        ok,
    ));
    // Reduced vs Full complex modes with modal damping
    let m = disk_rotor(30)?;
    let s = m.assemble()?;
    let pairs = m.whirl_pairs();
    let sys = s.at_speed(4000.0 * PI / 30.0, false);
    let cs = structural_damping(&sys.m, &sys.k, &Damping::Modal { ratio: 0.02 })?;
    let full = complex_modes(&sys, Some(&cs), 8, &pairs, ModalBasis::Full)?;
    let red = complex_modes(&sys, Some(&cs), 8, &pairs, ModalBasis::Reduced(40))?;
    let err = (0..8)
        .map(|k| (full.eigenvalues[k] - red.eigenvalues[k]).norm() / full.eigenvalues[k].norm())
        .fold(0.0, f64::max);
    rows.push(Row::check(
        "complex modes Reduced(40) vs Full, 8 lowest, 150-DOF rotor at 4000 rpm",
        format!("max rel eigenvalue diff {err:.1e}"),
        "< 1e-5",
        err < 1e-5 && full.whirl == red.whirl,
    ));
    // receptance of a single-DOF oscillator
    let (mass, k, c) = (2.0, 8e5, 40.0);
    let mut m = FeModel::new();
    m.add_nodes(1);
    m.add_disk(0, Disk { mass, diametral_inertia: 0.0, polar_inertia: 0.0 }, false)?;
    m.add_coupling(0, None, Coupling5::diagonal([0.0, k, 0.0, 0.0, 0.0], [0.0, c, 0.0, 0.0, 0.0]))?;
    for d in [Dof::Ux, Dof::Uz, Dof::RotY, Dof::RotZ] {
        m.fix(0, d)?;
    }
    let freqs: Vec<f64> = (0..400).map(|i| i as f64 * 0.5).collect();
    let h = receptance(&m.assemble()?.at_speed(0.0, false), None, 0, 0, &freqs)?;
    let err = freqs
        .iter()
        .zip(&h)
        .map(|(f, h)| {
            let w = 2.0 * PI * f;
            let exact = c64::new(1.0, 0.0) / c64::new(k - mass * w * w, w * c);
            (h - exact).norm() / exact.norm()
        })
        .fold(0.0, f64::max);
    rows.push(Row::check(
        "receptance of a 1-DOF oscillator, 0-200 Hz",
        format!("max rel err {err:.1e}"),
        "<= 1e-12",
        err <= 1e-12,
    ));
    Ok(())
}
