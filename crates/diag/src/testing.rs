//! Reference cases with known answers, shared by the crate's tests, the validation
//! report and the benchmarks, so that each case is written once.
//!
//! The synthetic records are impulse trains ([`crate::synth`]) on the MFPT test rig's
//! bearing ([`mfpt_geometry`]) at [`SHAFT_HZ`], sampled at [`FS`], with the impacts
//! ringing a 7 kHz resonance in white noise and running [`SLIP`] below their kinematic
//! rate, as on the rig. [`Fault::train`] gives the record of each fault and
//! [`Fault::verdict`] the diagnosis it must receive.
//!
//! ```
//! use diag::testing::{Fault, FS, SHAFT_HZ, mfpt_geometry};
//! let x = diag::synth::impulse_train(&Fault::OuterRace.train(1));
//! let d = diag::identify(&x, FS, &mfpt_geometry(), SHAFT_HZ, &Default::default()).unwrap();
//! assert_eq!(d.verdict, Fault::OuterRace.verdict());
//! ```

use crate::Verdict;
use crate::synth::ImpulseTrain;
use bearing_kinematics::KinematicGeometry;

/// Sampling rate of the synthetic records (Hz).
pub const FS: f64 = 25_600.0;
/// Shaft speed of the synthetic records (Hz), the MFPT rig's 1500 rpm.
pub const SHAFT_HZ: f64 = 25.0;
/// Ratio of the simulated fault rates to their kinematic values: 1 % slip, as the
/// measured MFPT lines show.
pub const SLIP: f64 = 0.99;
/// Resonance rung by each impact (Hz).
pub const RESONANCE_HZ: f64 = 7_000.0;

/// The MFPT rig's bearing (`data/real/README.md`): 8 rolling elements of 0.235 in on a
/// 1.245 in pitch circle, 0 deg contact angle (SI units here).
pub fn mfpt_geometry() -> KinematicGeometry {
    KinematicGeometry { n_balls: 8, ball_diameter: 0.235 * 0.0254, pitch_diameter: 1.245 * 0.0254, contact_angle: 0.0 }
}

/// A 2 s record at [`FS`] of impacts at `fault_hz` (0: none) ringing [`RESONANCE_HZ`]
/// (2 % damping, unit amplitude, 0.5 % jitter, no modulation) in white noise of
/// standard deviation 0.4, from generator seed `seed`.
pub fn train(fault_hz: f64, seed: u64) -> ImpulseTrain {
    ImpulseTrain {
        fs: FS,
        duration: 2.0,
        fault_hz,
        resonance_hz: RESONANCE_HZ,
        damping: 0.02,
        amplitude: 1.0,
        modulation_hz: 0.0,
        modulation_depth: 0.0,
        jitter: 0.005,
        noise_std: 0.4,
        seed,
    }
}

/// The synthetic cases with known verdicts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fault {
    /// Impacts at the slipped BPFO, unmodulated (stationary defect in the load zone).
    OuterRace,
    /// Impacts at the slipped BPFI, 80 % amplitude modulation at the slipped shaft rate
    /// (the defect turns through the load zone).
    InnerRace,
    /// Impacts at twice the slipped BSF, 80 % modulation at the slipped FTF.
    Ball,
    /// Noise only.
    Noise,
    /// Unmodulated impacts at 120 Hz, 0.95 % above BPFI: a strong harmonic series near
    /// BPFI but without the shaft-rate sidebands of an inner-race fault, as in the
    /// MFPT baseline record.
    LineNearBpfi,
}

impl Fault {
    /// Every case, in the order of the validation report.
    pub const ALL: [Fault; 5] = [Fault::OuterRace, Fault::InnerRace, Fault::Ball, Fault::Noise, Fault::LineNearBpfi];

    /// The record's parameters, from generator seed `seed`.
    pub fn train(self, seed: u64) -> ImpulseTrain {
        let f = mfpt_geometry().frequencies(SHAFT_HZ);
        match self {
            Fault::OuterRace => train(f.bpfo * SLIP, seed),
            Fault::InnerRace => {
                ImpulseTrain { modulation_hz: SHAFT_HZ * SLIP, modulation_depth: 0.8, ..train(f.bpfi * SLIP, seed) }
            }
            Fault::Ball => {
                ImpulseTrain { modulation_hz: f.ftf * SLIP, modulation_depth: 0.8, ..train(2.0 * f.bsf * SLIP, seed) }
            }
            Fault::Noise => train(0.0, seed),
            Fault::LineNearBpfi => train(120.0, seed),
        }
    }

    /// The verdict [`identify`](crate::identify()) must give.
    pub fn verdict(self) -> Verdict {
        match self {
            Fault::OuterRace => Verdict::OuterRace,
            Fault::InnerRace => Verdict::InnerRace,
            Fault::Ball => Verdict::Ball,
            Fault::Noise | Fault::LineNearBpfi => Verdict::Healthy,
        }
    }

    /// A short description, as the validation report names the case.
    pub fn name(self) -> &'static str {
        match self {
            Fault::OuterRace => "outer race",
            Fault::InnerRace => "inner race",
            Fault::Ball => "ball",
            Fault::Noise => "noise only",
            Fault::LineNearBpfi => "120 Hz impacts, no sidebands",
        }
    }
}
