//! The rotordynamic verbs through their `report()` functions and plots: critical speeds
//! and unbalance response of the Jeffcott rotor against its closed forms, the static
//! state's reactions, several FRF pairs against single ones, the Campbell tracking,
//! and bad input named in the error.

use std::path::PathBuf;

use spindle_cli::cli::{campbell, common::ModelArgs, critical, frf, statics, unbalance};

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../data/spindles").join(name)
}

fn tmp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("spindle-cli-rotor-{}-{name}", std::process::id()))
}

#[test]
fn critical_speeds_of_the_jeffcott_rotor() {
    let args = critical::Args {
        model: ModelArgs::new(data("jeffcott.toml")),
        orders: "1,2".into(),
        max_rpm: Some(12_000.0),
        points: 25,
        modes: 6,
        json: true,
        plot: None,
    };
    let r = critical::report(&args).unwrap();
    // the cylindrical mode: sqrt(k / m) with 1/k = L^3/(48 E I) + 1/(2 k_b), the shaft's
    // inertia (1.6e-5 of the disk's) left out: 2094.37 rpm to ~1e-5 (the library test
    // adds the Rayleigh correction and checks to 1e-6)
    let (l, ei, kb, m) = (0.5f64, 2.1e11 * std::f64::consts::PI * 0.02f64.powi(4) / 64.0, 1e6, 10.0);
    let k = 1.0 / (l.powi(3) / (48.0 * ei) + 1.0 / (2.0 * kb));
    let nc = (k / m).sqrt() * 30.0 / std::f64::consts::PI;
    for whirl in ["forward", "backward"] {
        let c = r.critical_speeds.iter().find(|c| c.order == 1.0 && c.whirl == whirl && (c.rpm - nc).abs() < 1.0);
        let c = c.unwrap_or_else(|| panic!("no 1x {whirl} crossing near {nc} rpm: {:?}", r.critical_speeds));
        assert!((c.rpm - nc).abs() < 2e-5 * nc, "{whirl}: {} vs {nc}", c.rpm);
    }
    let p = tmp("critical.png");
    critical::plot(&r, &p).unwrap();
    assert!(std::fs::metadata(&p).unwrap().len() > 10_000);
    std::fs::remove_file(&p).ok();
    // bad input names the flag
    let mut bad = args;
    bad.orders = "1,-2".into();
    assert!(critical::report(&bad).err().unwrap().to_string().contains("--orders"));
    bad.orders = "1".into();
    bad.max_rpm = None;
    assert!(critical::report(&bad).err().unwrap().to_string().contains("--max-rpm"));
}

#[test]
fn unbalance_response_of_the_jeffcott_rotor_with_csv_and_plot() {
    let args = unbalance::Args {
        model: ModelArgs::new(data("jeffcott.toml")),
        at: "shaft@0.25".into(),
        me: 1e-4,
        phase: 0.0,
        speeds: "0:4000:9".into(),
        probe: vec!["shaft@0.25:y".into(), "shaft@0.5:z".into()],
        json: false,
        csv: None,
        plot: None,
    };
    let r = unbalance::report(&args).unwrap();
    // at 1000 rpm (r = 0.48), far below the critical speed, the disk follows
    // m e w^2 / (k - m w^2) to the shaft's inertia share (1.6e-5)
    let (l, ei, kb, m) = (0.5f64, 2.1e11 * std::f64::consts::PI * 0.02f64.powi(4) / 64.0, 1e6, 10.0);
    let k = 1.0 / (l.powi(3) / (48.0 * ei) + 1.0 / (2.0 * kb));
    let w = 1000.0 * std::f64::consts::PI / 30.0;
    let x = 1e-4 * w * w / (k - m * w * w);
    let got = r.probes[0].amplitude[2];
    assert!((got - x).abs() < 1e-4 * x, "{got} vs {x}");
    assert_eq!(r.probes[0].phase_deg[2], 0.0);
    // the support moves with the disk's load share: x_b = k x / (2 k_b)
    let xb = k * x / (2.0 * kb);
    assert!((r.probes[1].amplitude[2] - xb).abs() < 1e-4 * xb);
    let c = unbalance::csv(&r);
    assert!(c.starts_with("speed_rpm,shaft@0.25:y amplitude,shaft@0.25:y phase_deg,shaft@0.25:y re,shaft@0.25:y im"));
    assert_eq!(c.lines().count(), 10);
    let p = tmp("unbalance.png");
    unbalance::plot(&r, &p).unwrap();
    assert!(std::fs::metadata(&p).unwrap().len() > 10_000);
    std::fs::remove_file(&p).ok();
    let mut bad = args;
    bad.me = -1.0;
    assert!(unbalance::report(&bad).err().unwrap().to_string().contains("--me -1"));
    bad.me = 1e-4;
    bad.probe = vec!["shaft@0.25:w".into()];
    assert!(unbalance::report(&bad).err().unwrap().to_string().contains("--probe"));
}

#[test]
fn static_state_of_the_reference_spindle() {
    let args =
        statics::Args { model: ModelArgs::new(data("reference.toml")), rpm: Some(1000.0), json: true, plot: None };
    let r = statics::report(&args).unwrap();
    assert_eq!(r.state.bearings.len(), 4);
    // the preload is internal: the bearings' axial loads cancel (solve residual 1e-9)
    let sum: f64 = r.state.bearings.iter().map(|b| b.force[0]).sum();
    let max = r.state.bearings.iter().map(|b| b.force[0].abs()).fold(0.0, f64::max);
    assert!(sum.abs() < 1e-8 * max, "{sum} of {max}");
    let p = tmp("static.png");
    statics::plot(&r, &p).unwrap();
    assert!(std::fs::metadata(&p).unwrap().len() > 10_000);
    std::fs::remove_file(&p).ok();
    let v = serde_json::to_value(&r).unwrap();
    assert!(v["bearings"][0]["force"].is_array() && v["shapes"][0]["ux"].is_array());
}

#[test]
fn several_frf_pairs_equal_the_single_ones() {
    let base = |i: Vec<&str>, o: Vec<&str>| frf::Args {
        model: ModelArgs::new(data("reference-linear.toml")),
        input: i.into_iter().map(String::from).collect(),
        output: o.into_iter().map(String::from).collect(),
        fmax: 2000.0,
        fmin: 10.0,
        points: 50,
        speed: None,
        json: false,
        csv: true,
        plot: None,
    };
    let all = frf::report(&base(vec!["shaft@0:y", "shaft@0.2:z"], vec!["shaft@0:y", "shaft@0.3:z"])).unwrap();
    assert_eq!(all.pairs.len(), 4);
    let one = frf::report(&base(vec!["shaft@0.2:z"], vec!["shaft@0.3:z"])).unwrap();
    let pair = &all.pairs[3];
    assert_eq!((pair.input.as_str(), pair.output.as_str()), ("shaft@0.2:z", "shaft@0.3:z"));
    for k in 0..50 {
        // the same computation for that pair (the build differs only by extra mesh
        // points, which move no node of this mesh: 10 mm elements, points on nodes)
        assert!((pair.real[k] - one.real[k]).abs() <= 1e-9 * one.magnitude[k], "{k}");
        assert!((pair.imag[k] - one.imag[k]).abs() <= 1e-9 * one.magnitude[k], "{k}");
    }
    let c = frf::csv(&all);
    let head = c.lines().next().unwrap();
    assert_eq!(head.split(',').count(), 1 + 4 * 4, "{head}");
    assert!(head.contains("shaft@0.3:z/shaft@0.2:z real"));
    let single = frf::csv(&one);
    assert!(single.starts_with("frequency_hz,magnitude,phase_rad,real,imag\n"));
}

#[test]
fn campbell_tracks_and_crossings_of_the_friswell_rotor() {
    let args = campbell::Args {
        model: ModelArgs::new(data("friswell-5.9.1.toml")),
        speeds: "0:8000:9".into(),
        modes: 4,
        orders: "1".into(),
        json: true,
        plot: None,
    };
    let r = campbell::report(&args).unwrap();
    assert_eq!(r.tracks.len(), 4);
    // tracking by shape: consecutive shapes of a track correlate (MAC near 1 at speed)
    for t in &r.tracks {
        assert!(t.mac[2..].iter().all(|m| *m > 0.9), "{:?}", t.mac);
    }
    // the book's first forward and backward modes split with speed
    let f = &r.frequencies_hz[8];
    assert!(f.iter().all(|v| v.is_finite() && *v > 0.0));
    assert!(r.whirl[0].iter().all(|w| w == "none"));
    for c in &r.crossings {
        // a crossing lies in its bracket and on the 1x line
        assert!(c.rpm >= c.bracket_rpm[0] && c.rpm <= c.bracket_rpm[1]);
        assert!((c.frequency_hz - c.rpm / 60.0).abs() < 1e-5 * c.frequency_hz, "{c:?}");
    }
    let p = tmp("campbell.png");
    campbell::plot(&r, &p).unwrap();
    assert!(std::fs::metadata(&p).unwrap().len() > 10_000);
    std::fs::remove_file(&p).ok();
}
