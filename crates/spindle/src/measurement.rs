//! What makes a simulated record look like a measured one: measurement noise on the
//! recorded signals, and cage slip in the kinematics.
//!
//! **Noise** ([`NoiseSpec`]) is added to the recorded output columns after the run; it
//! does not enter the dynamics (an accelerometer's electronic noise does not shake the
//! spindle). Two models, which may be combined:
//! - `snr_db`: white Gaussian noise on every displacement, velocity and acceleration
//!   column, of variance `var(column) / 10^(snr_db / 10)`, with `var` the column's own
//!   variance over the record (its AC power);
//! - `acc_density`: an accelerometer noise floor, white, of one-sided density
//!   `acc_density` ((m/s^2)/sqrt(Hz)) on the acceleration columns: standard deviation
//!   `acc_density sqrt(fs / 2)` at the output rate `fs`.
//!
//! **Slip** ([`SlipSpec`]) follows the models of Antoni and Randall (2002): the rolling
//! elements do not roll perfectly, so the intervals between ball passages fluctuate
//! randomly by about 1-2 % and the mean cage speed may fall short of the kinematic one.
//! Here the cage of every Jones bearing turns at `w_c (1 - mean) (1 + eps_j)` during
//! the `j`-th interval of one nominal ball-passage period (`1 / BPFO`), with `eps_j`
//! independent and normal of standard deviation `jitter`, and the cage's phase wanders
//! as a random walk, as it does in a real bearing. The interval between two ball
//! passages over a point of the race straddles two such periods (fractions `u` and
//! `1 - u`, `u` uniform as the phase wanders), so it varies by
//! `jitter sqrt(E[u^2 + (1-u)^2]) = jitter sqrt(2/3) = 0.82 jitter` (relative). The cage angle is a continuous, piecewise-linear function
//! of time, evaluated in O(1) and without allocation on the integrator's hot path.
//!
//! Both are seeded (SplitMix64, [`diag::synth::SplitMix64`]) and reproducible; without
//! them a case is noise-free and slip-free, bit for bit as before they existed.

use diag::synth::SplitMix64;
use serde::{Deserialize, Serialize};

/// Measurement noise on the recorded signals (see the module doc).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseSpec {
    /// Signal-to-noise ratio (dB) of every displacement, velocity and acceleration
    /// column, relative to the column's own variance.
    #[serde(default)]
    pub snr_db: Option<f64>,
    /// Accelerometer noise density ((m/s^2)/sqrt(Hz)) added to the acceleration columns.
    #[serde(default)]
    pub acc_density: Option<f64>,
    /// Seed of the noise generator.
    #[serde(default)]
    pub seed: u64,
}

/// Cage slip (see the module doc).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlipSpec {
    /// Standard deviation of the relative fluctuation of the cage speed over each
    /// nominal ball-passage period (fraction); the passage intervals then vary by
    /// `0.82 jitter` (see the module doc). 0.01-0.02 is typical.
    #[serde(default)]
    pub jitter: f64,
    /// Mean relative cage-speed deficit (fraction; 0 = kinematic speed).
    #[serde(default)]
    pub mean: f64,
    /// Seed of the slip generator.
    #[serde(default)]
    pub seed: u64,
}

impl NoiseSpec {
    /// Checks the values; `field` is the table's name in the case file.
    pub fn validate(&self, field: &str) -> Result<(), String> {
        if self.snr_db.is_none() && self.acc_density.is_none() {
            return Err(format!("{field}: give `snr_db` (dB) and/or `acc_density` ((m/s^2)/sqrt(Hz))"));
        }
        if let Some(s) = self.snr_db
            && !(s.is_finite() && (-40.0..=200.0).contains(&s))
        {
            return Err(format!("{field}.snr_db = {s} must lie in [-40, 200] dB"));
        }
        if let Some(d) = self.acc_density
            && !(d.is_finite() && (0.0..=1e3).contains(&d))
        {
            return Err(format!("{field}.acc_density = {d} must lie in [0, 1e3] (m/s^2)/sqrt(Hz)"));
        }
        Ok(())
    }

    /// Adds the noise to the row-major table `data` (`columns` wide): `kinds[c]` tells
    /// which columns are displacements/velocities (1), accelerations (2) or neither
    /// (0); `fs` is the output rate (Hz).
    pub fn apply(&self, data: &mut [f64], kinds: &[u8], fs: f64) {
        let nc = kinds.len();
        if nc == 0 || data.is_empty() {
            return;
        }
        let rows = data.len() / nc;
        let mut rng = SplitMix64::new(self.seed ^ 0x6E6F_6973_6521_u64);
        for c in 0..nc {
            if kinds[c] == 0 {
                continue;
            }
            let mut var = 0.0;
            if let Some(snr) = self.snr_db {
                let mean = (0..rows).map(|r| data[r * nc + c]).sum::<f64>() / rows as f64;
                let v = (0..rows).map(|r| (data[r * nc + c] - mean).powi(2)).sum::<f64>() / rows as f64;
                var += v / 10f64.powf(snr / 10.0);
            }
            if let Some(d) = self.acc_density
                && kinds[c] == 2
            {
                var += d * d * 0.5 * fs;
            }
            let sd = var.sqrt();
            for r in 0..rows {
                // one draw per sample and column whatever sd is, so that the noise of a
                // column does not depend on the other columns' settings
                let n = rng.normal();
                data[r * nc + c] += sd * n;
            }
        }
    }
}

impl SlipSpec {
    /// Checks the values; `field` is the table's name in the case file.
    pub fn validate(&self, field: &str) -> Result<(), String> {
        if !(self.jitter.is_finite() && (0.0..=0.2).contains(&self.jitter)) {
            return Err(format!("{field}.jitter = {} must lie in [0, 0.2] (fraction)", self.jitter));
        }
        if !(self.mean.is_finite() && (-0.2..=0.2).contains(&self.mean)) {
            return Err(format!("{field}.mean = {} must lie in [-0.2, 0.2] (fraction)", self.mean));
        }
        Ok(())
    }
}

/// The cage angle of one bearing over a run, with slip: `angle(t)`.
#[derive(Debug, Clone)]
pub struct CageTrack {
    phase: f64,
    speed: f64,
    /// Nominal ball-passage interval (s).
    period: f64,
    /// Cage angle (rad) at the start of each interval, and the relative speed change
    /// within it.
    start: Vec<f64>,
    eps: Vec<f64>,
}

impl CageTrack {
    /// A track of `duration` (s) for a cage at kinematic speed `cage_speed` (rad/s, signed)
    /// with `z` balls, starting at `phase` (rad). `slip = None` turns at the kinematic speed.
    pub fn new(phase: f64, cage_speed: f64, z: usize, duration: f64, slip: Option<&SlipSpec>, seed: u64) -> Self {
        let speed = cage_speed * (1.0 - slip.map_or(0.0, |s| s.mean));
        let jitter = slip.map_or(0.0, |s| s.jitter);
        let rate = cage_speed.abs() * z as f64 / (2.0 * std::f64::consts::PI);
        if jitter == 0.0 || rate == 0.0 || z == 0 {
            return CageTrack { phase, speed, period: f64::INFINITY, start: vec![phase], eps: vec![0.0] };
        }
        let period = 1.0 / rate;
        // intervals to cover the run and the Newton iterates at its end
        let n = (duration / period).ceil() as usize + 2;
        let mut rng = SplitMix64::new(seed ^ 0x736C_6970_u64);
        let mut start = Vec::with_capacity(n);
        let mut eps = Vec::with_capacity(n);
        let mut a = phase;
        for _ in 0..n {
            let e = jitter * rng.normal();
            start.push(a);
            eps.push(e);
            a += speed * (1.0 + e) * period;
        }
        CageTrack { phase, speed, period, start, eps }
    }

    /// Cage angle (rad) at time `t` (s).
    pub fn angle(&self, t: f64) -> f64 {
        if self.period.is_infinite() {
            return self.phase + self.speed * t;
        }
        let j = ((t / self.period).floor().max(0.0) as usize).min(self.start.len() - 1);
        self.start[j] + self.speed * (1.0 + self.eps[j]) * (t - j as f64 * self.period)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_slip_is_the_kinematic_angle() {
        let c = CageTrack::new(0.3, 50.0, 21, 1.0, None, 0);
        for t in [0.0, 0.1, 0.77] {
            assert_eq!(c.angle(t), 0.3 + 50.0 * t);
        }
    }

    #[test]
    fn slip_jitters_the_ball_passage_intervals_by_the_given_fraction() {
        let z = 21;
        let w = 2.0 * std::f64::consts::PI * 7.4; // cage rate 7.4 Hz: BPFO 155 Hz
        let slip = SlipSpec { jitter: 0.015, mean: 0.01, seed: 3 };
        let c = CageTrack::new(0.0, w, z, 20.0, Some(&slip), 9);
        // continuous at the interval boundaries
        for j in 1..50 {
            let tb = j as f64 * c.period;
            assert!((c.angle(tb - 1e-12) - c.angle(tb + 1e-12)).abs() < 1e-9);
        }
        // times at which the cage has advanced by k 2 pi / z: intervals between them
        let step = 2.0 * std::f64::consts::PI / z as f64;
        let mut times = Vec::new();
        let (mut t, dt) = (0.0, 1e-6);
        let mut next = step;
        while t < 20.0 {
            if c.angle(t) >= next {
                times.push(t);
                next += step;
            }
            t += dt;
        }
        let iv: Vec<f64> = times.windows(2).map(|p| p[1] - p[0]).collect();
        let mean = iv.iter().sum::<f64>() / iv.len() as f64;
        let sd = (iv.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / iv.len() as f64).sqrt();
        // mean interval: nominal / (1 - mean slip), to the sampling of 1 us over ~3000 intervals
        let nominal = 1.0 / (w * z as f64 / (2.0 * std::f64::consts::PI));
        assert!((mean / (nominal / 0.99) - 1.0).abs() < 1e-3, "{mean} {nominal}");
        // relative spread: sqrt(2/3) jitter, each passage interval straddling two
        // periods of independent speeds (sampling error of an sd over ~3000 draws: ~1.3 %;
        // the passage detection's 1 us quantisation adds ~0.02 % of the interval)
        assert!((sd / mean / (0.015 * (2.0f64 / 3.0).sqrt()) - 1.0).abs() < 0.06, "{}", sd / mean);
    }

    #[test]
    fn noise_has_the_requested_snr_and_density() {
        let rows = 20000;
        let fs = 1e4;
        let mut data = Vec::with_capacity(rows * 3);
        for r in 0..rows {
            let t = r as f64 / fs;
            data.extend_from_slice(&[t, (2.0 * std::f64::consts::PI * 50.0 * t).sin(), 0.0]);
        }
        let clean = data.clone();
        let n = NoiseSpec { snr_db: Some(20.0), acc_density: Some(1e-3), seed: 1 };
        n.apply(&mut data, &[0, 1, 2], fs);
        let var = |c: usize| {
            let d: Vec<f64> = (0..rows).map(|r| data[r * 3 + c] - clean[r * 3 + c]).collect();
            d.iter().map(|v| v * v).sum::<f64>() / rows as f64
        };
        assert_eq!(
            (0..rows).map(|r| data[r * 3]).collect::<Vec<_>>(),
            (0..rows).map(|r| clean[r * 3]).collect::<Vec<_>>()
        );
        // sine variance 0.5, 20 dB: 5e-3 (sampling error of a variance over 2e4 draws: 1 %)
        assert!((var(1) / 5e-3 - 1.0).abs() < 0.04, "{}", var(1));
        // a zero column gets only the density floor: 1e-6 * fs / 2 = 5e-3
        assert!((var(2) / 5e-3 - 1.0).abs() < 0.04, "{}", var(2));
        // reproducible
        let mut again = clean.clone();
        n.apply(&mut again, &[0, 1, 2], fs);
        assert_eq!(again, data);
    }
}
