//! Structural damping models and their dense matrices.

use faer::Mat;

use super::common::{DENSE_MODES_MATS, Sp, check_memory, check_square, sparse_times_dense};
use super::natural_modes;
use crate::FeError;

/// Structural damping model, added to the viscous damping of the couplings.
#[derive(Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Damping {
    /// No structural damping.
    #[default]
    None,
    /// The same modal damping ratio (-) for every undamped mode.
    Modal {
        /// Damping ratio zeta (-).
        ratio: f64,
    },
    /// Damping ratio per undamped mode, in ascending frequency order (rigid-body modes
    /// included); modes beyond the list take its last entry.
    ModalPerMode(Vec<f64>),
    /// Rayleigh damping `C = alpha M + beta K` (alpha in 1/s, beta in s).
    Rayleigh {
        /// Mass-proportional coefficient (1/s).
        alpha: f64,
        /// Stiffness-proportional coefficient (s).
        beta: f64,
    },
}

/// Dense structural damping matrix of `(M, K)`.
///
/// Modal damping: `C = M Phi diag(2 zeta_r omega_r) Phi^T M` over the full undamped modal set
/// (mass-normalised `Phi`), which gives every undamped mode `r` exactly the ratio `zeta_r`;
/// rigid-body modes (omega = 0) get no damping. Rayleigh: `alpha M + beta K`.
pub fn structural_damping(m: &Sp, k: &Sp, damping: &Damping) -> Result<Mat<f64>, FeError> {
    let n = m.nrows();
    check_square("structural_damping: K", k, n)?;
    let mats = match damping {
        Damping::None => 1.0,
        Damping::Rayleigh { .. } => 3.0,
        _ => DENSE_MODES_MATS + 3.0,
    };
    check_memory("dense structural damping matrix", n, mats, 0.0)?;
    let ratios: Vec<f64> = match damping {
        Damping::None => return Ok(Mat::zeros(n, n)),
        Damping::Rayleigh { alpha, beta } => {
            for (f, v) in [("damping.alpha", *alpha), ("damping.beta", *beta)] {
                if !v.is_finite() || v < 0.0 {
                    return Err(FeError::invalid(f, v, "must be finite and >= 0"));
                }
            }
            let Md = m.to_dense();
            let Kd = k.to_dense();
            return Ok(Mat::from_fn(n, n, |i, j| alpha * Md[(i, j)] + beta * Kd[(i, j)]));
        }
        Damping::Modal { ratio } => vec![*ratio],
        Damping::ModalPerMode(v) => {
            if v.is_empty() {
                return Err(FeError::invalid("damping.ratios", f64::NAN, "list of modal ratios is empty"));
            }
            v.clone()
        }
    };
    if let Some(&z) = ratios.iter().find(|z| !z.is_finite() || **z < 0.0) {
        return Err(FeError::invalid("damping.ratio", z, "must be finite and >= 0"));
    }
    let modes = natural_modes(m, k, n)?;
    let mut MPhi = sparse_times_dense(m, modes.shapes.as_ref());
    let MPhi_t = MPhi.transpose().to_owned();
    for r in 0..n {
        let z = ratios[r.min(ratios.len() - 1)];
        let w = modes.eigenvalues[r].max(0.0).sqrt();
        let s = 2.0 * z * w;
        for i in 0..n {
            MPhi[(i, r)] *= s;
        }
    }
    Ok(&MPhi * &MPhi_t)
}
