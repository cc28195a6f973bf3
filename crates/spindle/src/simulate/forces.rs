//! The bearing forces of a spindle as a Newmark nonlinearity.

use bearing_jones::{BearingOutput, Defect, OperatingPoint};
use newmark::Nonlinearity;

use crate::measurement::{CageTrack, SlipSpec};
use crate::system::{BearingLaw, SpindleSystem};

/// The bearing forces of a spindle as a Newmark nonlinearity on the 5 relative DOFs of
/// every bearing.
pub struct BearingForces {
    sys: SpindleSystem,
    omega: f64,
    cages: Vec<CageTrack>,
    defects: Vec<Vec<Defect>>,
    outs: Vec<BearingOutput>,
    offsets: Vec<[f64; 5]>,
}

impl BearingForces {
    /// The nonlinearity of `sys` at spin speed `omega` (rad/s).
    pub fn new(sys: SpindleSystem, omega: f64, cage_phase: f64, defects: Vec<Vec<Defect>>) -> Self {
        let nb = sys.bearings.len();
        let cages = Self::cage_tracks(&sys, omega, cage_phase, f64::INFINITY, None, 0);
        let outs = (0..nb).map(|b| sys.bearing_output(b)).collect();
        let offsets = sys
            .bearings
            .iter()
            .map(|b| {
                let mut o = [0.0; 5];
                o[0] = b.direction * b.offset;
                o
            })
            .collect();
        BearingForces { sys, omega, cages, defects, outs, offsets }
    }

    /// The cage of every bearing over a run of `duration` (s), with `slip` (each
    /// bearing's own random track, seeded from the slip's seed and the bearing's index).
    fn cage_tracks(
        sys: &SpindleSystem,
        omega: f64,
        cage_phase: f64,
        duration: f64,
        slip: Option<&SlipSpec>,
        seed: u64,
    ) -> Vec<CageTrack> {
        sys.bearings
            .iter()
            .enumerate()
            .map(|(b, s)| match &s.law {
                BearingLaw::Jones(brg) => CageTrack::new(
                    cage_phase,
                    brg.kinematics().cage_speed(omega, 0.0),
                    brg.n_balls(),
                    duration,
                    slip,
                    seed.wrapping_add(b as u64),
                ),
                BearingLaw::Linear(_) => CageTrack::new(cage_phase, 0.0, 0, duration, None, 0),
            })
            .collect()
    }

    /// Lets the cages slip over a run of `duration` (s) (see [`crate::measurement`]).
    pub fn set_slip(&mut self, slip: &SlipSpec, cage_phase: f64, duration: f64) {
        self.cages = Self::cage_tracks(&self.sys, self.omega, cage_phase, duration, Some(slip), slip.seed);
    }

    /// The last evaluated output of bearing `b`.
    pub fn output(&self, b: usize) -> &BearingOutput {
        &self.outs[b]
    }

    /// The spindle system.
    pub fn system(&self) -> &SpindleSystem {
        &self.sys
    }

    /// The spindle system, to restore its bearings' warm starts from a checkpoint.
    pub fn system_mut(&mut self) -> &mut SpindleSystem {
        &mut self.sys
    }
}

impl Nonlinearity for BearingForces {
    fn dim(&self) -> usize {
        5 * self.outs.len()
    }

    fn eval(&mut self, t: f64, y: &[f64], f: &mut [f64], jac: &mut [f64]) -> Result<(), newmark::BoxError> {
        let m = self.dim();
        for b in 0..self.outs.len() {
            let mut d = [0.0; 5];
            for k in 0..5 {
                d[k] = y[5 * b + k] + self.offsets[b][k];
            }
            let op = OperatingPoint {
                shaft_speed: self.omega,
                cage_angle: self.cages[b].angle(t),
                shaft_angle: self.omega * t,
            };
            let mut out = std::mem::replace(
                &mut self.outs[b],
                BearingOutput { force: [0.0; 5], stiffness: [[0.0; 5]; 5], balls: Vec::new() },
            );
            let r = self.sys.bearing_eval(b, &d, &op, &self.defects[b], &mut out);
            self.outs[b] = out;
            r.map_err(|e| -> newmark::BoxError { e.to_string().into() })?;
            let o = &self.outs[b];
            for i in 0..5 {
                f[5 * b + i] = o.force[i];
                for j in 0..5 {
                    jac[(5 * b + i) + (5 * b + j) * m] = o.stiffness[i][j];
                }
            }
        }
        Ok(())
    }
}
