//! Campbell diagrams: complex modes over a range of speeds.

use std::f64::consts::PI;

use faer::Mat;

use super::complex_modes::complex_modes_warm;
use super::{ComplexModes, ModalBasis, Whirl};
use crate::{FeError, LinearSystem};

/// A Campbell diagram: complex modes at each speed.
#[derive(Debug, Clone)]
pub struct Campbell {
    /// Spin speeds (rad/s).
    pub speeds: Vec<f64>,
    /// Modes at each speed (sorted by frequency at that speed, not tracked across speeds).
    pub modes: Vec<ComplexModes>,
}

impl Campbell {
    /// Speeds (rad/s) where the `k`-th forward-whirl frequency (counting forward modes in
    /// ascending order at each speed) crosses `order x` the spin frequency, by linear
    /// interpolation between computed speeds.
    pub fn forward_critical_speeds(&self, order: f64) -> Vec<(usize, f64)> {
        let fw = |m: &ComplexModes| -> Vec<f64> {
            m.frequencies_hz.iter().zip(&m.whirl).filter(|(_, w)| **w == Whirl::Forward).map(|(f, _)| *f).collect()
        };
        let mut out = Vec::new();
        for s in 1..self.speeds.len() {
            let (a, b) = (fw(&self.modes[s - 1]), fw(&self.modes[s]));
            let (wa, wb) = (self.speeds[s - 1], self.speeds[s]);
            for k in 0..a.len().min(b.len()) {
                let da = a[k] - order * wa / (2.0 * PI);
                let db = b[k] - order * wb / (2.0 * PI);
                if da * db <= 0.0 && da != db {
                    out.push((k, wa + (wb - wa) * da / (da - db)));
                }
            }
        }
        out
    }
}

/// Complex modes over `speeds` (rad/s); `system_at(omega)` returns the linear system (and an
/// optional dense extra damping, e.g. structural) at that speed, so that speed-dependent
/// bearing stiffness can be rebuilt per speed. With [`ModalBasis::Reduced`] the subspace
/// iteration of each speed starts from the previous speed's basis (same converged result,
/// fewer iterations).
pub fn campbell<E, F>(
    speeds: &[f64],
    mut system_at: F,
    n_modes: usize,
    whirl_pairs: &[(usize, usize)],
    basis: ModalBasis,
) -> Result<Campbell, E>
where
    E: From<FeError>,
    F: FnMut(f64) -> Result<(LinearSystem, Option<Mat<f64>>), E>,
{
    let mut modes = Vec::with_capacity(speeds.len());
    let mut warm = None;
    for &w in speeds {
        if !w.is_finite() {
            return Err(FeError::invalid("campbell.speed", w, "must be finite").into());
        }
        let (sys, extra) = system_at(w)?;
        modes.push(complex_modes_warm(&sys, extra.as_ref(), n_modes, whirl_pairs, basis, &mut warm)?);
    }
    Ok(Campbell { speeds: speeds.to_vec(), modes })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::common::test_models::rotor;
    use crate::analysis::complex_modes;

    #[test]
    fn warm_started_campbell_matches_independent_solves() {
        let m = rotor(60, true);
        let s = m.assemble().unwrap();
        let pairs = m.whirl_pairs();
        let speeds = [0.0, 500.0, 1000.0, 2000.0];
        let basis = ModalBasis::Reduced(30);
        let c = campbell::<FeError, _>(&speeds, |w| Ok((s.at_speed(w, false), None)), 8, &pairs, basis).unwrap();
        for (k, &w) in speeds.iter().enumerate() {
            let single = complex_modes(&s.at_speed(w, false), None, 8, &pairs, basis).unwrap();
            for j in 0..8 {
                let (a, b) = (c.modes[k].eigenvalues[j], single.eigenvalues[j]);
                // both bases are converged to residual 1e-9: the reduced eigenvalues agree to
                // the second order of the basis error
                assert!((a - b).norm() <= 1e-9 * b.norm(), "speed {w}, mode {j}: {a} vs {b}");
            }
        }
    }
}
