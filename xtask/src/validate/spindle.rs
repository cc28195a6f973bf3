//! Validation rows of the spindle model: the linear reference spindle against an
//! independent computation, the paper's FRF peaks, the Jones reference spindle's modes
//! and preload readings, whirl sign, and model-file error messages.

use anyhow::{Context, Result};
use spindle_cli::cli;
use spindle_dynamics::catalogue::Catalogue;
use spindle_dynamics::model::{Model, PreloadSpec};
use spindle_dynamics::system::SpindleSystem;

use super::{Ctx, Row};
use spindle_plot::{Figure, Series, line_plot};

fn frf_args(ctx: &Ctx, model: &str) -> cli::frf::Args {
    cli::frf::Args {
        model: cli::common::ModelArgs::new(ctx.data(model)),
        input: vec!["shaft@0:y".into()],
        output: vec!["shaft@0:y".into()],
        // the independent computation's grid: 1..3000 Hz by 0.5 Hz
        fmax: 3000.0,
        fmin: 1.0,
        points: 5999,
        speed: None,
        json: true,
        csv: false,
        plot: None,
    }
}

/// The rows.
pub fn rows(ctx: &Ctx) -> Result<Vec<Row>> {
    let (mut rows, frf) = linear_rows(ctx)?;
    fig_frf(ctx, &frf)?;
    jones_figures(ctx)?;
    rows.extend(jones_rows(ctx)?);
    rows.extend(model_error_rows(ctx)?);
    Ok(rows)
}

/// The linear reference spindle against the independent computation and the paper.
fn linear_rows(ctx: &Ctx) -> Result<(Vec<Row>, cli::frf::FrfReport)> {
    let mut rows = Vec::new();
    // ---- linear reference spindle vs the independent computation ---------------------
    let refj: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(ctx.data("validation/reference-linear-independent.json"))
            .context("reading data/validation/reference-linear-independent.json")?,
    )?;
    let modal = cli::modal::report(&cli::modal::Args {
        model: cli::common::ModelArgs::new(ctx.data("spindles/reference-linear.toml")),
        speed: Some(0.0),
        modes: 16,
        json: true,
        shapes: false,
        plot: None,
    })?;
    // The planar independent model has the lateral modes only; at 0 rpm the 3D model has
    // each lateral mode twice (y and z planes) plus axial modes. Match each independent
    // frequency with the nearest undamped frequency of the 3D model.
    let lat: Vec<f64> = refj["lateral_frequencies_hz"].as_array().unwrap().iter().filter_map(|v| v.as_f64()).collect();
    for (k, f_ref) in lat.iter().take(4).enumerate() {
        let f = modal
            .undamped_frequencies_hz
            .iter()
            .copied()
            .min_by(|a, b| (a - f_ref).abs().total_cmp(&(b - f_ref).abs()))
            .unwrap_or(f64::NAN);
        // Both are converged cubic-Hermite Timoshenko meshes (10 mm vs 2 mm elements,
        // frequency error ~ (h / wavelength)^4 < 1e-4 for these modes); 1e-3 leaves room
        // for the different discretisation of the mass sleeves, nothing more.
        rows.push(Row::rel(
            format!("linear reference: lateral mode {} vs independent FE (Hz)", k + 1),
            f,
            *f_ref,
            1e-3,
        ));
    }
    let frf = cli::frf::report(&frf_args(ctx, "spindles/reference-linear.toml"))?;
    let peaks = refj["frf_nose_y"]["peaks"].as_array().unwrap();
    for (k, p) in peaks.iter().take(2).enumerate() {
        let (f_ref, m_ref) = (p["hz"].as_f64().unwrap(), p["magnitude_m_per_n"].as_f64().unwrap());
        let (f, m) = frf.peaks.get(k).copied().unwrap_or((f64::NAN, f64::NAN));
        // same 0.5 Hz grid: the peak must fall on the same or a neighbouring bin
        rows.push(Row::check(
            format!("linear reference: nose FRF peak {} frequency (Hz)", k + 1),
            format!("{f:.1}"),
            format!("{f_ref:.1} +/- 0.5 (independent FE, same grid)"),
            (f - f_ref).abs() <= 0.5 + 1e-9,
        ));
        // 3 % modal damping in both; peak heights agree to the frequency error squared
        // over the damping, far below 1 %
        rows.push(Row::rel(format!("linear reference: nose FRF peak {} magnitude (m/N)", k + 1), m, m_ref, 1e-2));
    }
    for (k, f_paper) in [810.0, 1580.0].iter().enumerate() {
        let f = frf.peaks.iter().map(|p| p.0).find(|f| (f - f_paper).abs() < 300.0).unwrap_or(f64::NAN);
        // the representative geometry was chosen to land near the paper's simulated
        // peaks (the paper's own measurement: 760 and 1520 Hz); 5 % is "near", the
        // spread between the paper's simulation and its measurement
        rows.push(Row::rel(
            format!("linear reference: nose FRF peak near the paper's {f_paper} Hz"),
            f,
            *f_paper,
            0.05,
        ));
        let _ = k;
    }

    Ok((rows, frf))
}

/// The Jones reference spindle: static state under each preload reading, whirl order.
fn jones_rows(ctx: &Ctx) -> Result<Vec<Row>> {
    let mut rows = Vec::new();
    // ---- Jones reference spindle -------------------------------------------------------
    let cat = Catalogue::builtin();
    let spec = Model::load(&ctx.data("spindles/reference.toml"))?;
    for (label, spec) in preload_readings(&spec)? {
        let mut sys = SpindleSystem::build(&spec, &cat, &[])?;
        let omega = sys.omega_from_rpm(1000.0);
        let st = sys.solve_static(omega)?;
        let cm = sys.complex_modes(omega, 10)?;
        // lateral (forward/backward) modes only
        let lat: Vec<f64> = cm
            .frequencies_hz
            .iter()
            .zip(&cm.whirl)
            .filter(|(_, w)| !matches!(w, fe_core::analysis::Whirl::Mixed))
            .map(|(f, _)| *f)
            .collect();
        let sum_fx: f64 = st.forces.iter().map(|f| f[0]).sum::<f64>();
        let spring: f64 = sys.sleeves.iter().map(|s| s.force_x).sum();
        let rear: f64 = st.forces[2][0] + st.forces[3][0];
        rows.push(Row::check(
            format!("Jones reference ({label}): static state at 1000 rpm"),
            format!(
                "B1 Fx {:.0} N k_yy {:.3e} N/m; B2 Fx {:.0} N; B3+B4 Fx {rear:.1} N; sum Fx {sum_fx:.1e} N; lateral modes {} Hz",
                st.forces[0][0],
                st.stiffness[0][1][1],
                st.forces[1][0],
                lat.iter().take(4).map(|f| format!("{f:.0}")).collect::<Vec<_>>().join(", ")
            ),
            format!("shaft axial balance sum Fx = 0; rear pair carries the spring's {:.0} N", -spring),
            // The shaft has no external axial load: its bearings' axial forces balance to
            // the static solver's tolerance (1e-9 of the largest load, so < 1e-5 N here).
            // The rear pair carries the spring's force minus what the soft preload spring's
            // own stiffness takes as the sleeve moves (2e5 N/m x ~10 um = a few N): 2 %.
            st.forces.iter().all(|f| f.iter().all(|v| v.is_finite()))
                && sum_fx.abs() <= 1e-5
                && (rear + spring).abs() <= 0.02 * spring.abs().max(1.0),
        ));
    }
    // whirl sign at speed: forward above backward for the first bending pair
    let mut sys = SpindleSystem::build(&spec, &cat, &[])?;
    let omega = sys.omega_from_rpm(20000.0);
    let cm = sys.complex_modes(omega, 10)?;
    let b = cm.whirl.iter().position(|w| matches!(w, fe_core::analysis::Whirl::Backward));
    let f = cm.whirl.iter().position(|w| matches!(w, fe_core::analysis::Whirl::Forward));
    rows.push(match (b, f) {
        (Some(b), Some(f)) => Row::check(
            "Jones reference at 20 krpm: first backward / forward whirl (Hz)",
            format!("{:.1} / {:.1}", cm.frequencies_hz[b], cm.frequencies_hz[f]),
            "forward above backward (gyroscopic stiffening of forward whirl)",
            cm.frequencies_hz[f] > cm.frequencies_hz[b],
        ),
        _ => Row::check("Jones reference at 20 krpm: whirl pair", "no forward/backward pair found", "a pair", false),
    });

    Ok(rows)
}

/// Model-file errors name the field.
fn model_error_rows(ctx: &Ctx) -> Result<Vec<Row>> {
    let mut rows = Vec::new();
    // ---- model-file errors -----------------------------------------------------------------
    let text = std::fs::read_to_string(ctx.data("spindles/reference-linear.toml"))?;
    let bad = [
        ("od = 0.050, id = 0.022", "od = 0.050, id = 0.052", "beams[0].segments[2].id = 0.052"),
        ("material = \"steel\" }, # S2", "material = \"stel\" }, # S2", "unknown material"),
        ("at = \"shaft@0.380\"", "at = \"shaft@0.480\"", "off beam `shaft`"),
        ("x0 = 0.025, x1 = 0.045", "x0 = 0.020, x1 = 0.045", "overlaps"),
        ("density = 7850.0", "density = nan", "density = NaN"),
        ("od = 0.075, id = 0.038", "od = -0.075, id = 0.038", "od = -0.075"),
    ];
    let mut ok = 0;
    let mut msgs = Vec::new();
    for (from, to, needle) in bad {
        let t = text.replacen(from, to, 1);
        match Model::parse(&t, "bad.toml") {
            Err(e) if e.to_string().contains(needle) => ok += 1,
            Err(e) => msgs.push(format!("`{needle}` not in: {e}")),
            Ok(_) => msgs.push(format!("accepted: {to}")),
        }
    }
    rows.push(Row::check(
        "model files: bad inputs give errors naming the field",
        format!("{ok}/{} {}", bad.len(), msgs.join("; ")),
        "all",
        ok == bad.len(),
    ));
    Ok(rows)
}

/// The reference model under the chosen and the other preload readings.
fn preload_readings(model: &Model) -> Result<Vec<(&'static str, Model)>> {
    let mut out = vec![("10 um per bearing, 500 N per pair", model.clone())];
    let mut a = model.spec.clone();
    let mut b = model.spec.clone();
    for set in &mut a.bearing_sets {
        if let PreloadSpec::Rigid { offset } = &mut set.preload {
            *offset *= 0.5;
        }
    }
    for set in &mut b.bearing_sets {
        if let PreloadSpec::Spring { force, .. } = &mut set.preload {
            *force *= set.bearings.len() as f64;
        }
    }
    out.push(("5 um per bearing", Model::resolve(a).map_err(|e| anyhow::anyhow!(e))?));
    out.push(("500 N per rear bearing", Model::resolve(b).map_err(|e| anyhow::anyhow!(e))?));
    Ok(out)
}

fn fig_frf(ctx: &Ctx, frf: &cli::frf::FrfReport) -> Result<()> {
    Ok(line_plot(
        &ctx.out_dir.join("spindle_frf_reference_linear.png"),
        &Figure {
            title: "Nose receptance, linear reference spindle (shaft@0, y/y)",
            x_label: "frequency (Hz)",
            y_label: "|H| (m/N)",
            series: vec![Series { label: "spindle frf", x: &frf.frequency_hz, y: &frf.magnitude }],
            markers: vec![(810.0, "paper 810 Hz".into()), (1580.0, "paper 1580 Hz".into())],
            log_y: true,
            x_range: None,
        },
    )?)
}

/// Figures of the Jones reference spindle: the first mode shapes and the nose FRF at
/// 1000 rpm (magnitude and phase), the Campbell diagram with the 1x line and its
/// crossings.
fn jones_figures(ctx: &Ctx) -> Result<()> {
    let modes = cli::modal::report(&cli::modal::Args {
        model: cli::common::ModelArgs::new(ctx.data("spindles/reference.toml")),
        speed: Some(1000.0),
        modes: 10,
        json: true,
        shapes: true,
        plot: None,
    })?;
    cli::modal::plot(&modes, &ctx.out_dir.join("spindle_mode_shapes_jones.png"))?;
    let mut a = frf_args(ctx, "spindles/reference.toml");
    a.speed = Some(1000.0);
    let frf = cli::frf::report(&a)?;
    cli::frf::plot(&frf, &ctx.out_dir.join("spindle_frf_jones.png"))?;
    let camp = cli::campbell::report(&cli::campbell::Args {
        model: cli::common::ModelArgs::new(ctx.data("spindles/reference.toml")),
        speeds: "0:20000:21".into(),
        modes: 8,
        orders: "1".into(),
        json: true,
        plot: None,
    })?;
    cli::campbell::plot(&camp, &ctx.out_dir.join("spindle_campbell_jones.png"))?;
    Ok(())
}
