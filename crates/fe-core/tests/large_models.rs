//! Large models: the damping-model paths (no `n x n` matrix) agree with the dense ones,
//! and dense kernels refuse, before allocating, problems beyond the memory limit.

mod common;

use common::*;
use fe_core::analysis::{
    Damping, ModalBasis, complex_modes, complex_modes_damped, receptance, receptance_damped, structural_damping,
};
use fe_core::{Coupling5, Disk, Dof, FeError, FeModel, ShearCoefficient};

/// A rotor on two stiff supports with a disk, `n_el` elements, spinning.
fn rotor(n_el: usize) -> FeModel {
    let mut m = uniform_beam(n_el, 0.8, 0.06, 0.02, ShearCoefficient::Hutchinson);
    m.add_disk(n_el / 3, Disk::tube(0.2, 0.06, 0.03, 7800.0), true).unwrap();
    for node in [0, 3 * n_el / 4] {
        m.add_coupling(node, None, Coupling5::diagonal([1e8, 2e8, 1e8, 1e4, 1e4], [0.0; 5])).unwrap();
    }
    m
}

#[test]
fn damping_model_paths_match_the_dense_matrix() {
    // 1500 DOFs and more: the subspace iteration gives the basis on both paths
    for n_el in [40, 320] {
        let m = rotor(n_el);
        let pairs = m.whirl_pairs();
        let sys = m.assemble().unwrap().at_speed(1500.0, false);
        for damping in [
            Damping::Modal { ratio: 0.03 },
            // (per-mode ratios are left out: different ratios on the two modes of a
            // degenerate y/z pair depend on which basis of the pair a solver returns)
            Damping::Rayleigh { alpha: 20.0, beta: 2e-6 },
            Damping::None,
        ] {
            let c = structural_damping(&sys.m, &sys.k, &damping).unwrap();
            let dense = complex_modes(&sys, Some(&c), 8, &pairs, ModalBasis::Reduced(40)).unwrap();
            let model = complex_modes_damped(&sys, &damping, 8, &pairs, 40).unwrap();
            for j in 0..8 {
                let (a, b) = (model.eigenvalues[j], dense.eigenvalues[j]);
                // the same projection computed two ways: round-off apart (the dense modal
                // damping sums over all n modes, ~1e-13 relative)
                assert!((a - b).norm() <= 1e-9 * b.norm(), "{n_el} el, {damping:?}, mode {j}: {a} vs {b}");
            }
            let f: Vec<f64> = (0..50).map(|k| 10.0 + 60.0 * k as f64).collect();
            let (i, o) = (m.dof_index(0, Dof::Uy).unwrap(), m.dof_index(n_el / 2, Dof::Uz).unwrap());
            // no damping model: the exact sparse direct solve, as `receptance` without one
            let hd = if damping == Damping::None {
                receptance(&sys, None, i, o, &f).unwrap()
            } else {
                receptance(&sys, Some(&c), i, o, &f).unwrap()
            };
            let hm = receptance_damped(&sys, &damping, i, o, &f).unwrap();
            for k in 0..f.len() {
                // same basis, the damping projected two ways: the dense C uses the full
                // dense modal set, the basis comes from the subspace iteration (residual
                // 1e-9) from 1500 DOFs on, so they agree to first order in that, 1e-9 ~ 1e-8
                assert!(
                    (hm[k] - hd[k]).norm() <= 1e-7 * hd[k].norm(),
                    "{n_el} el, {damping:?}, {} Hz: {} vs {}",
                    f[k],
                    hm[k],
                    hd[k]
                );
            }
        }
    }
}

#[test]
fn dense_kernels_refuse_oversized_problems() {
    // 6000 elements: 30 005 DOFs; an n x n matrix alone is 7.2 GB
    let m = rotor(6000);
    let sys = m.assemble().unwrap().at_speed(0.0, false);
    let t0 = std::time::Instant::now();
    let e = structural_damping(&sys.m, &sys.k, &Damping::Modal { ratio: 0.02 }).unwrap_err();
    assert!(matches!(e, FeError::TooLarge { n_dof: 30005, .. }), "{e}");
    assert!(e.to_string().contains("MB") && e.to_string().len() < 300, "{e}");
    let e = complex_modes(&sys, None, 4, &[], ModalBasis::Full).unwrap_err();
    assert!(matches!(e, FeError::TooLarge { .. }), "{e}");
    assert!(t0.elapsed().as_secs_f64() < 5.0, "refused too slowly");
    // while the damping-model path runs at that size
    let cm = complex_modes_damped(&sys, &Damping::Modal { ratio: 0.02 }, 4, &m.whirl_pairs(), 16).unwrap();
    assert_eq!(cm.frequencies_hz.len(), 4);
    assert!(cm.damping_ratios.iter().all(|z| (z - 0.02).abs() < 1e-6), "{:?}", cm.damping_ratios);
}
