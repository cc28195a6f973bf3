//! Mode types and whirl labels of `spindle modal`: whirl is stated relative to the spin
//! (the branch that rises with speed is "forward" whichever way the shaft turns), none
//! at 0 rpm; mode kinds from the shapes; shapes along every beam.

use std::path::{Path, PathBuf};

use spindle_cli::cli::common::ModelArgs;
use spindle_cli::cli::modal::{Args, ModalReport, report};
use spindle_dynamics::system::ModeKind;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn modal(model: &Path, rpm: f64, shapes: bool) -> ModalReport {
    let args = Args { model: ModelArgs::new(model), speed: Some(rpm), modes: 8, json: true, shapes, plot: None };
    report(&args).unwrap_or_else(|e| panic!("{e:#}"))
}

/// The first forward and backward lateral frequencies (Hz).
fn first_pair(r: &ModalReport) -> (f64, f64) {
    let pick = |w: &str| {
        (0..r.whirl.len())
            .find(|&i| r.whirl[i] == w && r.kinds[i] == ModeKind::Lateral)
            .map(|i| r.frequencies_hz[i])
            .unwrap_or_else(|| panic!("no {w} lateral mode in {:?}", r.whirl))
    };
    (pick("forward"), pick("backward"))
}

#[test]
fn whirl_is_relative_to_the_spin_and_none_at_rest() {
    let model = root().join("data/spindles/reference.toml");
    let text = std::fs::read_to_string(&model).unwrap();
    let dir = std::env::temp_dir().join(format!("spindle-modes-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let reversed = dir.join("reversed.toml");
    // same spindle, shaft turning about -x
    std::fs::write(&reversed, format!("spin_direction = -1\n{text}")).unwrap();
    let rest = modal(&model, 0.0, false);
    assert!(rest.whirl.iter().all(|w| w == "none"), "{:?}", rest.whirl);
    let f0 = rest.undamped_frequencies_hz[1];
    for m in [&model, &reversed] {
        let r = modal(m, 20000.0, false);
        let (fwd, bwd) = first_pair(&r);
        // gyroscopic stiffening: forward whirl above backward, both split about the
        // 0 rpm pair (the bearing state changes with speed too, so no exact centre)
        assert!(fwd > bwd, "{}: forward {fwd} Hz vs backward {bwd} Hz", m.display());
        assert!(bwd < f0 * 1.2 && fwd > f0 * 0.8, "{}: pair {bwd}/{fwd} Hz vs {f0} Hz at rest", m.display());
    }
    // the two senses give the same frequencies (mirror image)
    let (a, b) = (modal(&model, 20000.0, false), modal(&reversed, 20000.0, false));
    for (x, y) in a.frequencies_hz.iter().zip(&b.frequencies_hz) {
        // same eigenproblem mirrored: equal to the eigensolver's round-off
        assert!((x - y).abs() <= 1e-6 * x, "{x} vs {y}");
    }
    assert_eq!(a.whirl, b.whirl);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn kinds_and_shapes() {
    let model = root().join("data/spindles/reference.toml");
    let r = modal(&model, 0.0, true);
    // mode 1 of the reference spindle moves the shaft along its axis on the soft
    // axial stiffness of the bearings: every shaft node moves alike in ux
    assert_eq!(r.undamped_kinds[0], ModeKind::Axial);
    let shaft = r.shapes[0].iter().find(|b| b.beam == "shaft").expect("a shaft beam");
    let (lo, hi) = shaft.ux.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
    assert!(lo > 0.9 && hi <= 1.0 + 1e-12, "axial mode ux along the shaft: {lo} .. {hi}");
    assert!(shaft.uy.iter().chain(&shaft.uz).all(|v| v.abs() < 1e-6));
    // modes 2 and 3: the two planes of the first bending mode, lateral, equal frequency
    assert_eq!(&r.undamped_kinds[1..3], &[ModeKind::Lateral, ModeKind::Lateral]);
    let (f2, f3) = (r.undamped_frequencies_hz[1], r.undamped_frequencies_hz[2]);
    assert!((f2 - f3).abs() <= 1e-6 * f2, "{f2} vs {f3}");
    // a shape covers every beam and every node of it, and its largest translation is 1
    for s in &r.shapes {
        let peak = s.iter().flat_map(|b| b.ux.iter().chain(&b.uy).chain(&b.uz)).fold(0.0f64, |a, v| a.max(v.abs()));
        assert!((peak - 1.0).abs() < 1e-12);
        for b in s {
            assert!(b.x.len() > 1 && [&b.ux, &b.uy, &b.uz, &b.ry, &b.rz].iter().all(|c| c.len() == b.x.len()));
        }
    }
}
