//! `spindle bearing`: the Jones state of one catalogue bearing at an operating point —
//! ring forces, 5x5 tangent stiffness, per-ball loads and contact angles, fault
//! frequencies.
//!
//! The bearing is built with `axial_sign = +1`: `--axial-displacement` is the inner
//! ring's axial displacement relative to the outer ring along +x, measured from the
//! zero-load contact position (positive loads the contacts). `--axial-force` instead
//! solves for the displacement that carries that axial force (constant-force
//! preload). Lengths in m, angles on the command line in degrees, speed in rpm; the
//! output is SI.
//!
//! Refused, with an error naming the flag, the value and the admissible range: a speed
//! that is negative (the speed is a magnitude: a single bearing's state does not
//! depend on the spin direction) or above twice the limiting speed; displacements and
//! tilts outside the bearing's range (`bearing_jones::Bearing::check_displacement`); a
//! state whose maximum Hertz contact pressure exceeds
//! `bearing_jones::DESTRUCTIVE_PRESSURE` (6.2 GPa). Flagged (stderr, and the
//! `warnings` array of the JSON): a pressure above the ISO 76 static-capacity
//! reference `bearing_jones::STATIC_PRESSURE_LIMIT` (4.2 GPa), a speed above the
//! limiting speed.

use anyhow::{Context, bail};
use bearing_jones::{
    Bearing, BearingError, BearingOutput, Defect, OperatingPoint, Race, RaceControl, STATIC_PRESSURE_LIMIT,
    solve_axial_displacement,
};
use serde::Serialize;
use std::f64::consts::PI;
use std::path::PathBuf;

pub use bearing_jones::DEFAULT_DEFECT_DEPTH;

/// Arguments of `spindle bearing`.
#[derive(clap::Args)]
#[command(group(clap::ArgGroup::new("axial").required(true).args(["axial_displacement", "axial_force"])))]
pub struct Args {
    /// Catalogue designation, e.g. B7010C.
    #[arg(long = "type", value_name = "NAME")]
    pub bearing_type: String,
    /// Shaft speed (rpm, >= 0).
    #[arg(long, value_name = "RPM", default_value_t = 0.0, allow_hyphen_values = true)]
    pub speed: f64,
    /// Axial displacement of the inner ring relative to the outer ring from zero-load
    /// contact (m).
    #[arg(long, value_name = "M", allow_hyphen_values = true)]
    pub axial_displacement: Option<f64>,
    /// Axial force the bearing carries (N, > 0): solves for the axial displacement.
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub axial_force: Option<f64>,
    /// Radial displacements uy,uz of the inner ring (m).
    #[arg(long, value_name = "Y,Z", allow_hyphen_values = true, value_parser = pair)]
    pub radial: Option<(f64, f64)>,
    /// Tilts rot_y,rot_z of the inner ring (rad).
    #[arg(long, value_name = "RY,RZ", allow_hyphen_values = true, value_parser = pair)]
    pub tilt: Option<(f64, f64)>,
    /// A raceway defect `outer|inner:LENGTH@ANGLE_DEG[:DEPTH]` (m, degrees of the
    /// leading edge's azimuth, m; default depth 0.5 mm). Repeatable.
    #[arg(long, value_name = "SPEC", value_parser = parse_defect)]
    pub defect: Vec<Defect>,
    /// Azimuth of ball 0 (degrees).
    #[arg(long, value_name = "DEG", default_value_t = 0.0, allow_hyphen_values = true)]
    pub cage_angle: f64,
    /// Shaft rotation angle (degrees): turns inner-race defects.
    #[arg(long, value_name = "DEG", default_value_t = 0.0, allow_hyphen_values = true)]
    pub shaft_angle: f64,
    /// Race control of the gyroscopic moment: both (lambda_i = lambda_o = 1) or outer.
    #[arg(long, value_name = "both|outer", default_value = "both", value_parser = parse_control)]
    pub control: RaceControl,
    /// Extra bearing catalogue (TOML) on top of the built-in one.
    #[arg(long, value_name = "FILE")]
    pub catalogue: Option<PathBuf>,
    /// Machine-readable output.
    #[arg(long)]
    pub json: bool,
}

impl Args {
    /// Arguments for a bearing type at an axial displacement (m), everything else at
    /// its default (library use and tests).
    pub fn new(bearing_type: &str, axial_displacement: f64) -> Args {
        Args {
            bearing_type: bearing_type.to_string(),
            speed: 0.0,
            axial_displacement: Some(axial_displacement),
            axial_force: None,
            radial: None,
            tilt: None,
            defect: Vec::new(),
            cage_angle: 0.0,
            shaft_angle: 0.0,
            control: RaceControl::Both,
            catalogue: None,
            json: false,
        }
    }
}

/// Fault frequencies (Hz) in a report.
#[derive(Debug, Clone, Serialize)]
pub struct Frequencies {
    /// Shaft.
    pub shaft: f64,
    /// Fundamental train (cage) frequency.
    pub ftf: f64,
    /// Ball spin frequency.
    pub bsf: f64,
    /// Ball pass frequency, outer race.
    pub bpfo: f64,
    /// Ball pass frequency, inner race.
    pub bpfi: f64,
}

impl From<&bearing_kinematics::FaultFrequencies> for Frequencies {
    fn from(f: &bearing_kinematics::FaultFrequencies) -> Frequencies {
        Frequencies { shaft: f.shaft, ftf: f.ftf, bsf: f.bsf, bpfo: f.bpfo, bpfi: f.bpfi }
    }
}

/// One ball in a report.
#[derive(Debug, Clone, Serialize)]
pub struct BallReport {
    /// Azimuth (rad).
    pub azimuth: f64,
    /// Inner-contact load (N).
    pub q_inner: f64,
    /// Outer-contact load (N).
    pub q_outer: f64,
    /// Inner contact angle (rad).
    pub angle_inner: f64,
    /// Outer contact angle (rad).
    pub angle_outer: f64,
}

/// Hertz load-deflection constants (N/m^1.5).
#[derive(Debug, Clone, Serialize)]
pub struct HertzConstants {
    /// Inner contact.
    pub inner: f64,
    /// Outer contact.
    pub outer: f64,
}

/// The JSON document of `spindle bearing`.
#[derive(Debug, Clone, Serialize)]
pub struct BearingReport {
    /// Designation.
    pub bearing: String,
    /// Speed (rpm).
    pub speed_rpm: f64,
    /// `(ux, uy, uz, rot_y, rot_z)` (m, rad).
    pub delta: [f64; 5],
    /// Axial force (N).
    pub axial_force_n: f64,
    /// Ring forces (N, N m).
    pub forces: [f64; 5],
    /// Tangent stiffness (SI).
    pub stiffness: [[f64; 5]; 5],
    /// Per-ball state.
    pub balls: Vec<BallReport>,
    /// Mean operating contact angle of the loaded balls (rad).
    pub operating_contact_angle_rad: Option<f64>,
    /// Fault frequencies at the operating contact angle (Hz).
    pub frequencies_hz: Option<Frequencies>,
    /// Fault frequencies at the nominal contact angle (Hz).
    pub frequencies_nominal_hz: Frequencies,
    /// Hertz constants.
    pub hertz_constants_n_per_m1_5: HertzConstants,
    /// Centrifugal force of a ball (N).
    pub centrifugal_force_n: f64,
    /// Gyroscopic moment of a ball (N m).
    pub gyroscopic_moment_nm: f64,
    /// Maximum Hertz contact pressure over the balls and races (Pa).
    pub max_contact_pressure_pa: f64,
    /// Limiting speed of the bearing (rpm).
    pub limiting_speed_rpm: f64,
    /// Conditions a user must know the numbers hold under (overload, speed).
    pub warnings: Vec<String>,
    /// Race control (text output).
    #[serde(skip)]
    pub control: RaceControl,
    /// Nominal contact angle (rad, text output).
    #[serde(skip)]
    pub nominal_contact_angle: f64,
}

fn pair(s: &str) -> Result<(f64, f64), String> {
    let mut it = s.split(',');
    let parse = |p: Option<&str>| -> Result<f64, String> {
        let p = p.ok_or_else(|| format!("`{s}`: expected two comma-separated numbers"))?;
        p.trim().parse::<f64>().map_err(|e| format!("`{p}`: {e}"))
    };
    let a = parse(it.next())?;
    let b = parse(it.next())?;
    if it.next().is_some() {
        return Err(format!("`{s}`: expected two comma-separated numbers"));
    }
    Ok((a, b))
}

fn parse_control(s: &str) -> Result<RaceControl, String> {
    match s {
        "both" => Ok(RaceControl::Both),
        "outer" => Ok(RaceControl::Outer),
        _ => Err(format!("`{s}`: expected `both` or `outer`")),
    }
}

/// Parses `outer|inner:LENGTH@ANGLE_DEG[:DEPTH]`.
pub fn parse_defect(s: &str) -> Result<Defect, String> {
    let (race, rest) =
        s.split_once(':').ok_or_else(|| format!("`{s}`: expected outer|inner:LENGTH@ANGLE_DEG[:DEPTH]"))?;
    let race = match race {
        "outer" => Race::Outer,
        "inner" => Race::Inner,
        _ => return Err(format!("`{race}`: the race must be `outer` or `inner`")),
    };
    let (length, rest) = rest.split_once('@').ok_or_else(|| format!("`{s}`: missing `@ANGLE_DEG`"))?;
    let (angle, depth) = match rest.split_once(':') {
        Some((a, d)) => (a, Some(d)),
        None => (rest, None),
    };
    let num = |what: &str, v: &str| v.trim().parse::<f64>().map_err(|e| format!("defect {what} `{v}`: {e}"));
    let length = num("length", length)?;
    let angle = num("angle", angle)?;
    let depth = match depth {
        Some(d) => num("depth", d)?,
        None => DEFAULT_DEFECT_DEPTH,
    };
    if !(length.is_finite() && length > 0.0) {
        return Err(format!("defect length {length} m: must be > 0"));
    }
    if !(depth.is_finite() && depth >= 0.0) {
        return Err(format!("defect depth {depth} m: must be >= 0"));
    }
    if !angle.is_finite() {
        return Err(format!("defect angle {angle}: must be finite"));
    }
    Ok(Defect { race, position: angle.to_radians(), length, depth })
}

/// The command-line flag and value of the displacement component an error names.
fn flag_and_value(field: &str, delta: &[f64; 5]) -> String {
    if field.starts_with("delta[0]") {
        format!("--axial-displacement {}", delta[0])
    } else if field.starts_with("delta[1]") || field.starts_with("delta[2]") {
        format!("--radial {},{}", delta[1], delta[2])
    } else {
        format!("--tilt {},{}", delta[3], delta[4])
    }
}

/// The operating point of the flags, checked: the speed against the bearing's
/// admissible range (a warning above its limiting speed) and the angles. Returns it with
/// the limiting speed (rpm).
fn operating_point(
    args: &Args,
    bearing: &Bearing,
    name: &str,
    warnings: &mut Vec<String>,
) -> anyhow::Result<(OperatingPoint, f64)> {
    let to_rpm = 30.0 / PI;
    let (lim_rpm, max_rpm) = (bearing.limiting_speed() * to_rpm, bearing.max_speed() * to_rpm);
    if !(args.speed.is_finite() && args.speed >= 0.0) {
        bail!(
            "--speed {}: the speed must be finite and >= 0 rpm, at most {max_rpm:.0} rpm for {} (it is a magnitude: a bearing's state does not depend on the spin direction)",
            args.speed,
            name
        );
    }
    if args.speed > max_rpm {
        bail!(
            "--speed {}: outside the admissible range 0 to {max_rpm:.0} rpm for {}, twice its limiting speed {lim_rpm:.0} rpm (n d_m = {:.1e} mm/min): no ball bearing runs faster",
            args.speed,
            name,
            bearing_jones::LIMITING_SPEED_FACTOR
        );
    }
    if args.speed > lim_rpm {
        warnings.push(format!(
            "--speed {}: above the limiting speed {lim_rpm:.0} rpm of {} (n d_m = {:.1e} mm/min), where cage and lubrication, which the model does not describe, limit the bearing",
            args.speed,
            name,
            bearing_jones::LIMITING_SPEED_FACTOR
        ));
    }
    for (flag, v) in [("--cage-angle", args.cage_angle), ("--shaft-angle", args.shaft_angle)] {
        if !v.is_finite() {
            bail!("{flag} {v}: must be a finite angle (degrees)");
        }
    }
    let op = OperatingPoint {
        shaft_speed: args.speed * PI / 30.0,
        cage_angle: args.cage_angle.to_radians(),
        shaft_angle: args.shaft_angle.to_radians(),
    };
    Ok((op, lim_rpm))
}

/// Computes the bearing state of `spindle bearing` (what `--json` prints); errors name
/// the flag, the value and the admissible range.
pub fn report(args: &Args) -> anyhow::Result<BearingReport> {
    let cat = super::common::load_catalogue(args.catalogue.as_deref())?;
    let entry = cat.get(&args.bearing_type)?;
    let t = entry.jones_type().with_context(|| format!("--type {}", args.bearing_type))?;
    let bearing = Bearing::new(&t, 1.0, args.control).with_context(|| format!("--type {}", args.bearing_type))?;
    let mut warnings = Vec::new();
    let (op, lim_rpm) = operating_point(args, &bearing, &t.name, &mut warnings)?;
    bearing.validate_defects(&args.defect).context("--defect")?;
    let (uy, uz) = args.radial.unwrap_or((0.0, 0.0));
    let (ry, rz) = args.tilt.unwrap_or((0.0, 0.0));
    let check = |delta: &[f64; 5]| -> anyhow::Result<()> {
        bearing.check_displacement(delta).map_err(|e| {
            let field = match &e {
                BearingError::OutOfRange { field, .. } => *field,
                _ => "",
            };
            anyhow::Error::new(e).context(flag_and_value(field, delta))
        })
    };
    // radial and tilt first: they enter the axial-force solve
    check(&[0.0, uy, uz, ry, rz])?;
    let mut state = bearing.new_state();
    let mut out = BearingOutput::new(&bearing);
    let ux = match (args.axial_displacement, args.axial_force) {
        (Some(ux), None) => ux,
        (None, Some(fa)) => {
            solve_axial_displacement(&bearing, fa, [uy, uz, ry, rz], &op, &args.defect, &mut state, &mut out)
                .with_context(|| format!("--axial-force {fa}: solving for the axial displacement that carries it"))?
        }
        _ => bail!("give exactly one of --axial-displacement and --axial-force"),
    };
    let delta = [ux, uy, uz, ry, rz];
    check(&delta)?;
    bearing.evaluate(&delta, &op, &args.defect, &mut state, &mut out)?;
    let input = match args.axial_force {
        Some(fa) => format!("--axial-force {fa}"),
        None => format!("--axial-displacement {ux}"),
    };
    let p = bearing.max_contact_pressure(&out);
    if let Some(w) = bearing.check_contact_pressure(&out).with_context(|| format!("{input}: refused"))? {
        warnings.push(format!(
            "{input}: maximum Hertz contact pressure {:.3e} Pa (ball {}, {} race) exceeds {:.1e} Pa, the ISO 76 static-capacity reference: the raceways deform permanently (more than 1e-4 of the ball diameter)",
            w.pressure,
            w.ball,
            if w.race == Race::Inner { "inner" } else { "outer" },
            STATIC_PRESSURE_LIMIT
        ));
    }

    let shaft_hz = args.speed / 60.0;
    let nominal = bearing.kinematics().frequencies(shaft_hz);
    let op_angle = out.mean_contact_angle();
    let operating = op_angle.map(|a| bearing.kinematics_at(a).frequencies(shaft_hz));
    let (ki, ko) = bearing.hertz_constants();
    let (fc, mg) = bearing.ball_loads(op.shaft_speed);
    let r = BearingReport {
        bearing: t.name.clone(),
        speed_rpm: args.speed,
        delta,
        axial_force_n: out.force[0],
        forces: out.force,
        stiffness: out.stiffness,
        balls: out
            .balls
            .iter()
            .map(|b| BallReport {
                azimuth: b.azimuth,
                q_inner: b.q_inner,
                q_outer: b.q_outer,
                angle_inner: b.angle_inner(),
                angle_outer: b.angle_outer(),
            })
            .collect(),
        operating_contact_angle_rad: op_angle,
        frequencies_hz: operating.as_ref().map(Frequencies::from),
        frequencies_nominal_hz: Frequencies::from(&nominal),
        hertz_constants_n_per_m1_5: HertzConstants { inner: ki, outer: ko },
        centrifugal_force_n: fc,
        gyroscopic_moment_nm: mg,
        max_contact_pressure_pa: p.pressure,
        limiting_speed_rpm: lim_rpm,
        warnings,
        control: args.control,
        nominal_contact_angle: t.contact_angle,
    };
    // never confident NaNs
    let finite = r.forces.iter().chain(r.stiffness.iter().flatten()).chain(r.delta.iter()).all(|v| v.is_finite())
        && r.max_contact_pressure_pa.is_finite()
        && r.balls.iter().all(|b| [b.q_inner, b.q_outer, b.angle_inner, b.angle_outer].iter().all(|v| v.is_finite()));
    if !finite {
        bail!("the bearing state at {input} is not finite: refusing to report it");
    }
    Ok(r)
}

/// Runs `spindle bearing`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let r = report(&args)?;
    for w in &r.warnings {
        eprintln!("warning: {w}");
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&r)?);
        return Ok(());
    }
    let delta = r.delta;
    println!("{} at {} rpm, race control {:?}", r.bearing, r.speed_rpm, r.control);
    println!(
        "delta = (ux {:.4e} m, uy {:.4e} m, uz {:.4e} m, rot_y {:.4e} rad, rot_z {:.4e} rad)",
        delta[0], delta[1], delta[2], delta[3], delta[4]
    );
    let h = &r.hertz_constants_n_per_m1_5;
    println!(
        "Hertz K_i = {:.4e}, K_o = {:.4e} N/m^1.5; ball F_c = {:.4} N, M_g = {:.4e} N m",
        h.inner, h.outer, r.centrifugal_force_n, r.gyroscopic_moment_nm
    );
    println!("axial force {:.3} N; maximum contact pressure {:.3e} Pa", r.forces[0], r.max_contact_pressure_pa);
    println!(
        "forces: Fx {:.4e} N, Fy {:.4e} N, Fz {:.4e} N, My {:.4e} N m, Mz {:.4e} N m",
        r.forces[0], r.forces[1], r.forces[2], r.forces[3], r.forces[4]
    );
    println!("tangent stiffness d(Fx,Fy,Fz,My,Mz)/d(ux,uy,uz,rot_y,rot_z) (SI):");
    for row in &r.stiffness {
        println!("  {}", row.iter().map(|k| format!("{k:>12.4e}")).collect::<Vec<_>>().join(" "));
    }
    println!(
        "{:>4} {:>9} {:>11} {:>11} {:>9} {:>9}",
        "ball", "azim deg", "Q_inner N", "Q_outer N", "a_i deg", "a_o deg"
    );
    for (k, b) in r.balls.iter().enumerate() {
        println!(
            "{k:>4} {:>9.2} {:>11.3} {:>11.3} {:>9.3} {:>9.3}",
            b.azimuth.to_degrees(),
            b.q_inner,
            b.q_outer,
            b.angle_inner.to_degrees(),
            b.angle_outer.to_degrees()
        );
    }
    let show = |label: &str, f: &Frequencies| {
        println!(
            "{label}: shaft {:.3} Hz, FTF {:.3} Hz, BSF {:.3} Hz, BPFO {:.3} Hz, BPFI {:.3} Hz",
            f.shaft, f.ftf, f.bsf, f.bpfo, f.bpfi
        );
    };
    show(
        &format!("frequencies at the nominal angle {:.2} deg", r.nominal_contact_angle.to_degrees()),
        &r.frequencies_nominal_hz,
    );
    if let (Some(a), Some(f)) = (r.operating_contact_angle_rad, r.frequencies_hz.as_ref()) {
        show(&format!("frequencies at the operating angle {:.2} deg", a.to_degrees()), f);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use spindle_dynamics::catalogue::Catalogue;

    #[test]
    fn defect_spec_parses() {
        let d = parse_defect("outer:1e-3@90").unwrap();
        assert_eq!(d.race, Race::Outer);
        assert_eq!(d.length, 1e-3);
        assert!((d.position - PI / 2.0).abs() < 1e-15);
        assert_eq!(d.depth, DEFAULT_DEFECT_DEPTH);
        let d = parse_defect("inner:2e-3@-30:1e-4").unwrap();
        assert_eq!((d.race, d.depth), (Race::Inner, 1e-4));
        assert!(parse_defect("ball:1e-3@0").unwrap_err().contains("ball"));
        assert!(parse_defect("outer:1e-3").unwrap_err().contains("@"));
        assert!(parse_defect("outer:-1@0").unwrap_err().contains("length"));
    }

    #[test]
    fn catalogue_entries_convert() {
        let cat = Catalogue::builtin();
        let t = cat.get("B7010C").unwrap().jones_type().unwrap();
        assert_eq!(t.n_balls, 21);
        assert!((t.contact_angle - 15f64.to_radians()).abs() < 1e-15);
        assert_eq!(t.ball.density, 3200.0);
        let e = cat.get("MFPT").unwrap().jones_type().unwrap_err().to_string();
        assert!(e.contains("MFPT") && e.contains("f_inner"), "{e}");
    }
}
