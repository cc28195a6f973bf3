//! The shipped models at every speed: the static preloaded state and the modal analysis
//! of the reference spindles (Jones and linear bearings) from rest to 20 krpm, through
//! the library API of `spindle modal`.

use std::path::{Path, PathBuf};

use spindle_cli::cli::modal::{Args, ModalReport, report};

fn model(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/spindles").join(name)
}

fn modal(name: &str, rpm: f64) -> ModalReport {
    let args = Args {
        model: spindle_cli::cli::common::ModelArgs::new(model(name)),
        speed: Some(rpm),
        modes: 6,
        json: false,
        shapes: false,
        plot: None,
    };
    report(&args).unwrap_or_else(|e| panic!("{name} at {rpm} rpm: {e:#}"))
}

const SPEEDS: [f64; 11] = [0.0, 0.1, 1.0, 10.0, 50.0, 100.0, 1000.0, 5000.0, 10000.0, 15000.0, 20000.0];

#[test]
fn reference_spindle_solves_at_every_speed() {
    let rest = modal("reference.toml", 0.0);
    let mut last_front_k = f64::INFINITY;
    for rpm in SPEEDS {
        let r = modal("reference.toml", rpm);
        assert_eq!(r.frequencies_hz.len(), 6);
        assert!(r.frequencies_hz.iter().chain(&r.undamped_frequencies_hz).all(|f| f.is_finite() && *f > 0.0));
        assert_eq!(r.bearings.len(), 4);
        for b in &r.bearings {
            assert!(b.force.iter().all(|f| f.is_finite()), "{rpm}: {}", b.name);
            assert!(b.k_radial_n_per_m > 1e6 && b.k_axial_n_per_m > 1e6, "{rpm}: {} {}", b.name, b.k_radial_n_per_m);
        }
        // the rear tandem pair carries the 500 N sleeve spring (shared, loaded along
        // -x), less the soft spring's (2e5 N/m) relaxation over the sleeve's travel,
        // the bearings' axial deflection (~20 um under 250 N, < 50 um at any speed):
        // at most 2e5 x 50e-6 = 10 N, 2 %
        let rear: f64 = r.bearings[2..].iter().map(|b| b.force[0]).sum();
        assert!((rear / -500.0 - 1.0).abs() < 0.02, "{rpm}: rear pair {rear}");
        // near rest the state is the rest state: centrifugal and gyroscopic terms scale
        // as speed^2 (2e-5 relative on the frequencies at 1000 rpm, so < 1e-8 at 10 rpm);
        // 1e-6 relative
        if rpm <= 10.0 {
            for (f, f0) in r.undamped_frequencies_hz.iter().zip(&rest.undamped_frequencies_hz) {
                assert!((f / f0 - 1.0).abs() < 1e-6, "{rpm}: {f} vs {f0}");
            }
            for (b, b0) in r.bearings.iter().zip(&rest.bearings) {
                assert!((b.k_radial_n_per_m / b0.k_radial_n_per_m - 1.0).abs() < 1e-6, "{rpm}: {}", b.name);
            }
        }
        // rigid front preload: the centrifugal force unloads the inner contacts, the
        // pair's radial stiffness falls with speed (paper section 2.1; B1 alone takes
        // up part of the gyroscopic thrust and need not); checked from 5000 rpm on,
        // where the change (1 % and more) dwarfs the static solve's tolerance
        let front_k = r.bearings[0].k_radial_n_per_m + r.bearings[1].k_radial_n_per_m;
        if rpm >= 5000.0 {
            assert!(front_k < last_front_k, "{rpm}: {front_k} vs {last_front_k}");
        }
        last_front_k = front_k;
    }
}

#[test]
fn linear_reference_spindle_at_every_speed() {
    let rest = modal("reference-linear.toml", 0.0);
    for rpm in SPEEDS {
        let r = modal("reference-linear.toml", rpm);
        assert!(r.bearings.is_empty());
        // linear bearings: the undamped (non-rotating) frequencies do not depend on the
        // speed (same matrices: round-off only)
        for (f, f0) in r.undamped_frequencies_hz.iter().zip(&rest.undamped_frequencies_hz) {
            assert!((f / f0 - 1.0).abs() < 1e-9, "{rpm}: {f} vs {f0}");
        }
        assert!(r.frequencies_hz.iter().all(|f| f.is_finite() && *f > 0.0));
    }
}

#[test]
fn friswell_rotor_has_no_jones_bearings() {
    // springs only: nothing to solve statically; modal at a few speeds still works
    for rpm in [0.0, 1.0, 4000.0] {
        let r = modal("friswell-5.9.1.toml", rpm);
        assert!(r.bearings.is_empty());
        assert!(r.frequencies_hz.iter().all(|f| f.is_finite() && *f > 0.0));
    }
}
