//! Bearing-fault identification from the squared-envelope spectrum.
//!
//! **Pre-processing.** By default the record is cepstrum pre-whitened first
//! ([`crate::cepstrum_prewhiten`]): shaft harmonics, gear or electrical lines and the
//! colouring of the transfer path are flattened, so the kurtogram and the envelope see
//! the impacts. [`IdentifyOptions::prewhiten`] turns it off.
//!
//! **Expected lines.** From the geometry and shaft speed, [`bearing_kinematics`] gives
//! `fr, FTF, BSF, BPFO, BPFI` (the only definition of these in the workspace). A
//! localised fault produces a periodic train of impacts, hence a *harmonic series* in
//! the envelope spectrum:
//! - outer race (stationary, in the load zone): `k BPFO`;
//! - inner race: `k BPFI`, amplitude-modulated at `fr` as the defect turns through the
//!   load zone, hence sidebands `k BPFI +- fr`;
//! - rolling element: the defect strikes both races once per spin, `k 2BSF`, modulated
//!   at the cage rate: sidebands `k 2BSF +- FTF`;
//! - shaft-rate lines `k fr` are reported too (unbalance, misalignment, looseness) but
//!   are not a bearing verdict.
//!
//! **Speed factor.** Measured lines sit up to ~1-2 % off the kinematic values (rolling
//! elements slip, the nominal speed is not the true one). For each family a common
//! factor `s` in `[1 - tol, 1 + tol]` (`tol` = [`IdentifyOptions::speed_tolerance`],
//! default 2 %) is fitted jointly over its harmonics by maximising the summed
//! significance of the lines at `s k f0`; sidebands are then looked for at
//! `s (k f0 +- f_mod)`. A joint fit cannot lock each harmonic onto a different
//! random peak, which independent windows of +-2 % would allow.
//!
//! **Significance of a line.** The largest bin within the line's search window is
//! followed uphill to the local maximum it belongs to (a bin at the window's edge may be
//! the flank of a neighbouring line). The local floor is the median of the spectrum over
//! `+-max(20 df, fr/2)` around the line, excluding the search window. Within a band of
//! noise the squared envelope's spectral bins are complex-Gaussian, so their magnitudes
//! are Rayleigh-distributed, whose median is `sigma sqrt(2 ln 2)`: the probability that
//! a noise bin exceeds `r` times the median is `2^{-r^2}`. A line found as the maximum of
//! `M` bins (the bins of its `+-tol` window, counted as if each line were searched on
//! its own: conservative) has false-alarm probability `P = min(1, M 2^{-r^2})`. It is
//! *significant* when
//! - `P < p_line` (default 1e-3; for the fallback bands the threshold is divided by
//!   their number, a Bonferroni correction for trying several bands);
//! - the refined peak lies within the line's acceptance of its expected frequency:
//!   `0.75 df` for a harmonic (the fitted speed factor places it to a quarter bin, the
//!   peak is quantised to half a bin), `0.75 df + tol f_mod` for a sideband (the
//!   modulation may slip apart from the carrier);
//! - no nearer line claims the same peak: one spectral peak counts for one line of one
//!   family. Where several significant lines of any families sit on the same local
//!   maximum, the one whose expected frequency is nearest (relative to its acceptance)
//!   keeps it, a harmonic before a sideband on ties; the others report the owner in
//!   `claimed_by`.
//!
//! Its `snr` is `r` (amplitude over floor) and its weight `log10(1/P)`, computed in the
//! log domain: on a noise-free (simulated) spectrum `P` underflows, and a weight capped
//! there would make a family's score count its lines instead of weighing them.
//!
//! **Verdict.** A family is *present* only with the structure its mechanism implies,
//! not on one line (a lone line can be anything periodic: an electrical 2x mains line, a
//! gear, a neighbouring machine):
//! - outer race: `1 BPFO` and at least one of `2 BPFO`, `3 BPFO` significant (its
//!   `+-fr` sidebands, from a rotating load, are scored but not required);
//! - inner race: a significant `k BPFI` (k = 1 or 2) with at least one significant
//!   sideband of that harmonic at `+-fr` (the defect passing through a fixed load zone)
//!   or `+-2fr` (a uniform, e.g. axial, load seen by a directional sensor: the
//!   projection `cos phi` of the impact on the sensor axis makes the squared envelope
//!   go as `cos^2 phi`, at `2 fr`; the paper's `fi +- 2fr`);
//! - ball: a significant `k 2BSF` (k = 1 or 2) with at least one significant `+-FTF`
//!   sideband of that harmonic;
//! - a second defect: beside a family that is present by the rules above, an inner-race
//!   or ball family whose carriers `1x, 2x, 3x` are all significant (its sidebands are
//!   the first evidence a short or slipping record loses).
//!
//! The score of a family is the sum of the weights of its significant lines (decades
//! of significance); the verdict is the present family of highest score, `healthy` if
//! none is present. A second family is reported present beside the strongest one only
//! when its strongest harmonic reaches [`IdentifyOptions::secondary_ratio`] of the
//! strongest family's (on a clean signal the dominant fault's lines and their
//! intermodulation fill the spectrum, and a speed tolerance of a few percent can fit a
//! weak comb of them to any family).
//!
//! **Resolution.** Two lines are told apart when they are at least two bins apart (the
//! Hann main lobe's half-width). A record whose envelope spectrum has `df > fr/2`
//! cannot separate the fault lines from their shaft-rate sidebands (nor, in general, the
//! families from each other): the verdict is [`Verdict::Inconclusive`], with a note
//! giving the record length needed. The ball family needs `df <= FTF/2` for its
//! cage-rate sidebands; below that it is *not resolved* and never present.
//!
//! **Band.** By default the demodulation band is the fast kurtogram's best cell among
//! those wide enough to carry the lines searched (bandwidth >= `2 (H f_max + f_mod)`,
//! `H` harmonics: an envelope line at `f` needs two spectral components `f` apart inside
//! the band; the factor 2 leaves room for the filter edges and the resonance's width).
//! The next best kurtogram cells (non-overlapping) and a few fixed octave bands are
//! tried too (their line threshold divided by their number). When the kurtogram's band
//! shows no fault, the best-scored band that does is used; the band used is reported
//! with its source. A fault family present in another band but not in the one used is
//! reported in [`Diagnosis::also_present`] (two defects may ring different resonances).

use crate::envelope::{Band, Demodulator, EnvelopeKind, cepstrum_prewhiten};
use crate::error::{DiagError, Result, check_fs, check_signal};
use crate::kurtogram::{Kurtogram, KurtogramCell, KurtogramOptions, fast_kurtogram_with};
use crate::spectrum::{Peak, Spectrum, Window};
use bearing_kinematics::{FaultFrequencies, KinematicGeometry};
use serde::{Deserialize, Serialize};

/// The diagnosis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// No bearing-fault family present.
    Healthy,
    /// Outer-race fault.
    OuterRace,
    /// Inner-race fault.
    InnerRace,
    /// Rolling-element (ball) fault.
    Ball,
    /// The record cannot tell the families apart (too short for the shaft speed);
    /// [`Diagnosis::notes`] says why and how much signal is needed.
    Inconclusive,
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Verdict::Healthy => "healthy",
            Verdict::OuterRace => "outer_race",
            Verdict::InnerRace => "inner_race",
            Verdict::Ball => "ball",
            Verdict::Inconclusive => "inconclusive",
        })
    }
}

/// A family of envelope lines.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Family {
    /// `k BPFO`.
    OuterRace,
    /// `k BPFI +- fr`.
    InnerRace,
    /// `k 2BSF +- FTF`.
    Ball,
    /// `k fr`.
    Shaft,
}

/// Where the demodulation band came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BandSource {
    /// Given by the user.
    User,
    /// The kurtogram's best (wide enough) cell.
    Kurtogram,
    /// One of the fallback bands (next kurtogram cells, octave bands).
    Fallback,
}

/// One expected line and what was found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MatchedLine {
    /// Name, e.g. `2xBPFI`, `1xBPFI+fr`.
    pub label: String,
    /// Expected frequency after the fitted speed factor (Hz).
    pub expected_hz: f64,
    /// Frequency of the maximum found (Hz, interpolated).
    pub found_hz: f64,
    /// Squared-envelope amplitude of the maximum (signal units^2).
    pub amplitude: f64,
    /// Amplitude over the local floor (median), `r`.
    pub snr: f64,
    /// False-alarm probability `min(1, M 2^{-r^2})`.
    pub p_false_alarm: f64,
    /// Decades of significance `log10(1/P)` when significant, else 0 (computed in the
    /// log domain, so it does not saturate where `P` underflows).
    pub weight: f64,
    /// Whether `p_false_alarm` is below the threshold, the peak lies within the line's
    /// acceptance, and no nearer line of any family claims the same peak.
    pub significant: bool,
    /// The label of the line that owns the spectral peak this one was found on, when
    /// another line is nearer to it (one peak counts once).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub claimed_by: Option<String>,
}

/// The evidence for one family.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FamilyEvidence {
    /// The family.
    pub family: Family,
    /// Kinematic base frequency (Hz): BPFO, BPFI, 2BSF or fr.
    pub base_hz: f64,
    /// Fitted speed factor `s` (measured / kinematic).
    pub speed_factor: f64,
    /// Sum of `log10(1/P)` over significant lines.
    pub score: f64,
    /// Whether the family's structure rule is met (see the module doc).
    pub present: bool,
    /// Whether the record resolves the family's lines (see the module doc); a family
    /// that is not resolved is never present.
    pub resolved: bool,
    /// Harmonics and sidebands, in order.
    pub lines: Vec<MatchedLine>,
}

/// Options of [`identify`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IdentifyOptions {
    /// Demodulation band; `None`: kurtogram (with fallbacks).
    pub band: Option<Band>,
    /// Apply cepstrum pre-whitening before everything else (default true).
    pub prewhiten: bool,
    /// Number of harmonics `H` of each family (>= 2).
    pub harmonics: usize,
    /// Relative speed uncertainty `tol` (fraction, e.g. 0.02).
    pub speed_tolerance: f64,
    /// False-alarm probability threshold of one line.
    pub p_line: f64,
    /// Try fallback bands when the kurtogram's band shows no fault.
    pub fallback: bool,
    /// Kurtogram settings.
    pub kurtogram: KurtogramOptions,
    /// Number of envelope-spectrum peaks reported.
    pub n_peaks: usize,
    /// A second fault family is reported present beside the strongest one only when its
    /// strongest carrier reaches this fraction of the strongest family's (default 0.2,
    /// -14 dB in squared-envelope amplitude): weaker structures on a clean signal are
    /// intermodulation of the dominant fault's line forest, not a second defect.
    pub secondary_ratio: f64,
}

impl Default for IdentifyOptions {
    fn default() -> Self {
        IdentifyOptions {
            band: None,
            prewhiten: true,
            harmonics: 3,
            speed_tolerance: 0.02,
            p_line: 1e-3,
            fallback: true,
            kurtogram: KurtogramOptions::default(),
            n_peaks: 10,
            secondary_ratio: 0.2,
        }
    }
}

/// The result of [`identify`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Diagnosis {
    /// The verdict.
    pub verdict: Verdict,
    /// Kinematic frequencies at the given shaft speed (Hz).
    pub fault_frequencies: FaultFrequencies,
    /// Demodulation band used (Hz).
    pub band: Band,
    /// Where it came from.
    pub band_source: BandSource,
    /// The kurtogram's best cell (any width) when the kurtogram was computed.
    pub kurtogram_best: Option<KurtogramCell>,
    /// Frequency resolution of the envelope spectrum (Hz).
    pub df_hz: f64,
    /// Evidence for the outer-race, inner-race, ball and shaft families.
    pub families: Vec<FamilyEvidence>,
    /// Largest squared-envelope peaks in the band used (Hz, signal units^2).
    pub peaks: Vec<Peak>,
    /// Number of bands evaluated.
    pub bands_tried: usize,
    /// Why the verdict is inconclusive, which family could not be resolved, which was
    /// found in another band.
    pub notes: Vec<String>,
    /// Fault families present in another of the bands tried but not in the one used
    /// (a second defect may ring another resonance), with the band and score.
    pub also_present: Vec<BandFamily>,
    /// The squared-envelope spectrum of the band used (Hann window).
    #[serde(skip)]
    pub envelope_spectrum: Spectrum,
    /// The whole kurtogram map, when it was computed (for plotting).
    #[serde(skip)]
    pub kurtogram: Option<Kurtogram>,
}

/// A fault family found in a band other than the one the diagnosis used.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BandFamily {
    /// The family.
    pub family: Family,
    /// The band it is present in (Hz).
    pub band: Band,
    /// Its score there.
    pub score: f64,
}

impl Diagnosis {
    /// Whether `f` is present, in the band used or in another band tried.
    pub fn has(&self, f: Family) -> bool {
        self.family(f).is_some_and(|e| e.present) || self.also_present.iter().any(|a| a.family == f)
    }

    /// Evidence of one family.
    pub fn family(&self, f: Family) -> Option<&FamilyEvidence> {
        self.families.iter().find(|e| e.family == f)
    }
}

/// Lowest bandwidth (Hz) that carries the lines searched (see the module doc).
pub fn min_bandwidth(ff: &FaultFrequencies, harmonics: usize, tol: f64) -> f64 {
    let h = harmonics as f64;
    let top = (h * ff.bpfo).max(h * ff.bpfi + ff.shaft).max(h * 2.0 * ff.bsf + ff.ftf).max(h * ff.shaft);
    2.0 * top * (1.0 + tol)
}

/// One expected line, before it is looked for.
struct LineSpec {
    label: String,
    /// Expected frequency (Hz).
    f: f64,
    /// Search half-width (bins) around the expected bin.
    hw: usize,
    /// Largest distance (Hz) between the peak found and `f` for the line to count.
    accept_hz: f64,
    /// Bins the line could have come from, for its false-alarm probability.
    m_bins: usize,
    /// A harmonic of the family's base frequency (false: a sideband).
    carrier: bool,
}

/// A line as looked for, with the spectral peak it sits on.
struct Found {
    line: MatchedLine,
    /// Bin of the local maximum the line was found on.
    peak_bin: Option<usize>,
    /// `|found - expected| / accept_hz`.
    distance: f64,
    carrier: bool,
}

struct Evaluator<'a> {
    s: &'a Spectrum,
    tol: f64,
    p_line: f64,
    floor_half: usize,
}

impl Evaluator<'_> {
    /// Looks for the largest bin within `+-hw` bins of `f`, climbs to the local maximum
    /// it belongs to (a bin at the window's edge may be the flank of a neighbouring
    /// line), and scores that peak against the local floor.
    fn line(&self, spec: LineSpec) -> Found {
        let v = &self.s.values;
        let df = self.s.df;
        let b = (spec.f / df).round() as isize;
        let last = v.len() as isize - 2;
        let lo = (b - spec.hw as isize).max(1);
        let hi = (b + spec.hw as isize).min(last);
        let mut out = Found {
            line: MatchedLine {
                label: spec.label,
                expected_hz: spec.f,
                found_hz: spec.f,
                amplitude: 0.0,
                snr: 0.0,
                p_false_alarm: 1.0,
                weight: 0.0,
                significant: false,
                claimed_by: None,
            },
            peak_bin: None,
            distance: f64::INFINITY,
            carrier: spec.carrier,
        };
        if lo > hi {
            return out;
        }
        let mut kb = lo as usize;
        for k in lo as usize..=hi as usize {
            if v[k] > v[kb] {
                kb = k;
            }
        }
        while (kb as isize) < last && v[kb + 1] > v[kb] {
            kb += 1;
        }
        while kb > 1 && v[kb - 1] > v[kb] {
            kb -= 1;
        }
        // local floor: median outside the search window
        let ex = spec.hw as isize + 2;
        let mut w: Vec<f64> = Vec::with_capacity(2 * self.floor_half);
        let f0 = (b - ex - self.floor_half as isize).max(1);
        let f1 = (b + ex + self.floor_half as isize).min(last + 1);
        for k in f0..=f1 {
            if (k - b).abs() > ex {
                w.push(v[k as usize]);
            }
        }
        if w.len() < 8 {
            return out;
        }
        let mid = w.len() / 2;
        w.select_nth_unstable_by(mid, f64::total_cmp);
        let floor = w[mid];
        if floor.is_nan() || floor <= 0.0 {
            return out;
        }
        let amp = v[kb];
        let r = amp / floor;
        // log10 P = log10(M 2^{-r^2}), kept in the log domain: on a clean (simulated)
        // spectrum P underflows and a capped weight would make every line count the same
        let log10_p = ((spec.m_bins.max(1) as f64).log10() - r * r * std::f64::consts::LOG10_2).min(0.0);
        let found_hz = self.s.refine(kb);
        out.distance = (found_hz - spec.f).abs() / spec.accept_hz;
        out.peak_bin = Some(kb);
        out.line.found_hz = found_hz;
        out.line.amplitude = amp;
        out.line.snr = r;
        out.line.p_false_alarm = 10f64.powf(log10_p);
        out.line.significant = log10_p < self.p_line.log10() && out.distance <= 1.0;
        out.line.weight = if out.line.significant { -log10_p } else { 0.0 };
        out
    }

    /// Joint speed-factor fit and lines of one family: carriers `k base`, sidebands
    /// `k base +- m` for each modulation `m` of `mods`.
    fn family(
        &self,
        family: Family,
        base: f64,
        mods: &[(f64, &str)],
        harmonics: usize,
    ) -> (FamilyEvidence, Vec<Found>) {
        let df = self.s.df;
        let fmax = self.s.frequency(self.s.values.len() - 2);
        let name = match family {
            Family::OuterRace => "BPFO",
            Family::InnerRace => "BPFI",
            Family::Ball => "2BSF",
            Family::Shaft => "fr",
        };
        let mod_max = mods.iter().map(|m| m.0).fold(0.0, f64::max);
        let hmax =
            (1..=harmonics).take_while(|&h| h as f64 * base * (1.0 + self.tol) + mod_max < fmax).last().unwrap_or(0);
        let mut ev = FamilyEvidence {
            family,
            base_hz: base,
            speed_factor: 1.0,
            score: 0.0,
            present: false,
            resolved: true,
            lines: vec![],
        };
        if hmax == 0 || base <= 0.0 {
            return (ev, vec![]);
        }
        // bins of the +-tol window of harmonic h
        let m_bins = |h: usize| 2 * ((self.tol * h as f64 * base / df).ceil() as usize + 1) + 1;
        // Grid of s: the highest harmonic moves by half a bin per step. The criterion is
        // the sum over harmonics of ln(r) at the exact (interpolated) line position, the
        // floor of each harmonic being taken once outside its whole +-tol window: a
        // geometric-mean criterion that no single strong harmonic dominates.
        let floors: Vec<f64> = (1..=hmax)
            .map(|h| {
                let hw = (self.tol * h as f64 * base / df).ceil() as usize + 1;
                let l = self.line(LineSpec {
                    label: String::new(),
                    f: h as f64 * base,
                    hw,
                    accept_hz: f64::INFINITY,
                    m_bins: 1,
                    carrier: true,
                });
                if l.line.snr > 0.0 { l.line.amplitude / l.line.snr } else { 0.0 }
            })
            .collect();
        let step = 0.5 * df / (hmax as f64 * base);
        // |s - 1| <= tol exactly: the grid does not overshoot the tolerance
        let nstep = (self.tol / step).floor() as isize;
        let mut best = (f64::NEG_INFINITY, 1.0);
        for i in -nstep..=nstep {
            let s = 1.0 + i as f64 * step;
            let j: f64 = (1..=hmax)
                .map(|h| {
                    let fl = floors[h - 1];
                    if fl > 0.0 { (self.s.interpolate(s * h as f64 * base) / fl).max(1.0).ln() } else { 0.0 }
                })
                .sum();
            // prefer the factor nearest 1 on ties
            if j > best.0 + 1e-12 || ((j - best.0).abs() <= 1e-12 && (s - 1.0).abs() < (best.1 - 1.0f64).abs()) {
                best = (j, s);
            }
        }
        let s = best.1;
        ev.speed_factor = s;
        // Acceptance: a carrier's expected position is known to a quarter bin (the s
        // grid) and the peak's to half a bin (quantisation; the parabolic refinement of
        // an isolated line is far better); a sideband's modulation may slip apart from
        // the carrier by up to tol.
        let mut found = Vec::new();
        for h in 1..=hmax {
            let f = s * h as f64 * base;
            found.push(self.line(LineSpec {
                label: format!("{h}x{name}"),
                f,
                hw: 1,
                accept_hz: 0.75 * df,
                m_bins: m_bins(h),
                carrier: true,
            }));
            for &(m, mname) in mods {
                for (sign, tag) in [(-1.0, "-"), (1.0, "+")] {
                    let fm = f + sign * s * m;
                    if fm > df {
                        let accept_hz = 0.75 * df + self.tol * m;
                        found.push(self.line(LineSpec {
                            label: format!("{h}x{name}{tag}{mname}"),
                            f: fm,
                            hw: (accept_hz / df).ceil() as usize,
                            accept_hz,
                            m_bins: 2 * (accept_hz / df).ceil() as usize + 1,
                            carrier: false,
                        }));
                    }
                }
            }
        }
        (ev, found)
    }
}

/// Whether the family's structure rule (see the module doc) holds on its lines.
fn structure_present(ev: &FamilyEvidence) -> bool {
    let sig = |label: &str| ev.lines.iter().any(|l| l.label == label && l.significant);
    let sig_prefix = |prefix: &str| {
        ev.lines.iter().any(|l| l.significant && l.label.len() > prefix.len() && l.label.starts_with(prefix))
    };
    match ev.family {
        Family::OuterRace => sig("1xBPFO") && (sig("2xBPFO") || sig("3xBPFO")),
        Family::InnerRace => (1..=2).any(|h| sig(&format!("{h}xBPFI")) && sig_prefix(&format!("{h}xBPFI"))),
        Family::Ball => (1..=2).any(|h| sig(&format!("{h}x2BSF")) && sig_prefix(&format!("{h}x2BSF"))),
        Family::Shaft => sig("1xfr"),
    }
}

/// A second defect beside an established one: an inner-race or ball family whose
/// sidebands are not found but whose carrier comb `1x, 2x, 3x` is significant is present
/// when another fault family already is. A lone line, or a lone comb on an otherwise
/// healthy record (an electrical line and its harmonics), stays not present: the comb
/// rule needs the bearing to be shown faulty by the full structure of another family.
/// On a short record the sidebands of a second defect are the first evidence to go
/// (within two bins of another family's lines, or smeared by cage slip), its carrier
/// comb the last. The secondary-ratio rule ([`secondary_families`]) still applies.
fn second_defect_combs(families: &mut [FamilyEvidence], notes: &mut Vec<String>) {
    let established = families[..3].iter().any(|e| e.present);
    if !established {
        return;
    }
    for e in families[..3].iter_mut().filter(|e| e.resolved && !e.present) {
        let carrier = match e.family {
            Family::InnerRace => "BPFI",
            Family::Ball => "2BSF",
            _ => continue,
        };
        let comb = (1..=3).all(|h| e.lines.iter().any(|l| l.significant && l.label == format!("{h}x{carrier}")));
        if comb {
            e.present = true;
            notes.push(format!(
                "{:?} family present by its carrier comb 1-3x {carrier} beside another fault family (its sidebands are not found)",
                e.family
            ));
        }
    }
}

/// Largest amplitude of a family's significant carriers (0 if none).
fn carrier_level(e: &FamilyEvidence) -> f64 {
    let name = match e.family {
        Family::OuterRace => "BPFO",
        Family::InnerRace => "BPFI",
        Family::Ball => "2BSF",
        Family::Shaft => "fr",
    };
    e.lines
        .iter()
        .filter(|l| l.significant && l.label.split_once('x').is_some_and(|(_, rest)| rest == name))
        .map(|l| l.amplitude)
        .fold(0.0, f64::max)
}

/// A second fault family is reported beside the strongest present one only when its
/// carriers reach `ratio` times the strongest one's (see [`IdentifyOptions::secondary_ratio`]).
fn secondary_families(families: &mut [FamilyEvidence], ratio: f64, notes: &mut Vec<String>) {
    let Some(top) = families[..3].iter().filter(|e| e.present).max_by(|a, b| a.score.total_cmp(&b.score)) else {
        return;
    };
    let (top_family, top_level) = (top.family, carrier_level(top));
    for e in families[..3].iter_mut() {
        if e.present && e.family != top_family {
            let level = carrier_level(e);
            if level < ratio * top_level {
                e.present = false;
                notes.push(format!(
                    "{:?} lines found at {:.1} % of the {:?} carriers: below secondary_ratio = {ratio}, not reported \
                     as a second fault",
                    e.family,
                    100.0 * level / top_level,
                    top_family
                ));
            }
        }
    }
}

/// One spectral peak counts for one line: where several significant lines (of any
/// family) sit on the same local maximum, the line whose expected frequency is nearest
/// (relative to its acceptance) keeps it, a carrier before a sideband on ties; the
/// others are marked not significant, with the owner's label.
fn assign_peaks(fams: &mut [(FamilyEvidence, Vec<Found>)]) {
    let mut owners: Vec<(usize, f64, bool, usize, usize)> = Vec::new(); // (bin, dist, sideband, fam, line)
    for (fi, (_, lines)) in fams.iter().enumerate() {
        for (li, f) in lines.iter().enumerate() {
            let Some(pb) = f.peak_bin else { continue };
            if !f.line.significant {
                continue;
            }
            let cand = (pb, f.distance, !f.carrier, fi, li);
            match owners.iter_mut().find(|o| o.0 == pb) {
                Some(o) => {
                    let better = cand.1 < o.1 - 1e-12 || ((cand.1 - o.1).abs() <= 1e-12 && !cand.2 && o.2);
                    if better {
                        *o = cand;
                    }
                }
                None => owners.push(cand),
            }
        }
    }
    let labels: Vec<(usize, String)> = owners.iter().map(|o| (o.0, fams[o.3].1[o.4].line.label.clone())).collect();
    for (fi, (_, lines)) in fams.iter_mut().enumerate() {
        for (li, f) in lines.iter_mut().enumerate() {
            let (Some(pb), true) = (f.peak_bin, f.line.significant) else { continue };
            let o = owners.iter().position(|o| o.0 == pb).expect("every significant peak has an owner");
            if (owners[o].3, owners[o].4) != (fi, li) {
                f.line.significant = false;
                f.line.weight = 0.0;
                f.line.claimed_by = Some(labels[o].1.clone());
            }
        }
    }
}

struct BandResult {
    band: Band,
    spectrum: Spectrum,
    families: Vec<FamilyEvidence>,
    verdict: Verdict,
    score: f64,
    notes: Vec<String>,
}

fn evaluate(
    d: &mut Demodulator,
    band: Band,
    ff: &FaultFrequencies,
    opts: &IdentifyOptions,
    p_line: f64,
) -> Result<BandResult> {
    let spectrum = d.envelope_spectrum(&band, EnvelopeKind::Squared, Window::Hann)?;
    let df = spectrum.df;
    let floor_half = ((0.5 * ff.shaft / df).ceil() as usize).max(20);
    let ev = Evaluator { s: &spectrum, tol: opts.speed_tolerance, p_line, floor_half };
    let h = opts.harmonics;
    let fr = ff.shaft;
    let mut fams = vec![
        ev.family(Family::OuterRace, ff.bpfo, &[(fr, "fr")], h),
        ev.family(Family::InnerRace, ff.bpfi, &[(fr, "fr"), (2.0 * fr, "2fr")], h),
        ev.family(Family::Ball, 2.0 * ff.bsf, &[(ff.ftf, "FTF")], h),
        ev.family(Family::Shaft, fr, &[], h),
    ];
    assign_peaks(&mut fams);
    let mut notes = Vec::new();
    // two lines are told apart when they are at least two bins apart (the Hann main
    // lobe's half-width): the shaft-rate sidebands need df <= fr/2, the cage-rate ones
    // of the ball family df <= FTF/2
    let resolved = df <= 0.5 * fr;
    if !resolved {
        notes.push(format!(
            "inconclusive: the envelope spectrum resolves df = {df:.3e} Hz (a record of {:.3e} s); telling the \
             fault lines and their shaft-rate sidebands apart (fr = {fr:.3e} Hz) needs df <= fr/2, i.e. at least \
             {:.3e} s of signal",
            1.0 / df,
            2.0 / fr
        ));
    } else if ff.ftf < 2.0 * df {
        notes.push(format!(
            "ball family not resolved: its cage-rate sidebands (FTF = {:.3} Hz) need df <= FTF/2 = {:.3} Hz, \
             i.e. at least {:.3} s of signal (df = {df:.3} Hz here)",
            ff.ftf,
            0.5 * ff.ftf,
            2.0 / ff.ftf
        ));
    }
    let families: Vec<FamilyEvidence> = fams
        .into_iter()
        .map(|(mut e, lines)| {
            e.lines = lines.into_iter().map(|f| f.line).collect();
            e.score = e.lines.iter().map(|l| l.weight).sum();
            e.resolved = resolved && (e.family != Family::Ball || ff.ftf >= 2.0 * df);
            e.present = e.resolved && structure_present(&e);
            e
        })
        .collect();
    let mut families = families;
    second_defect_combs(&mut families, &mut notes);
    secondary_families(&mut families, opts.secondary_ratio, &mut notes);
    let mut verdict = if resolved { Verdict::Healthy } else { Verdict::Inconclusive };
    let mut score = 0.0;
    for e in &families[..3] {
        if e.present && e.score > score {
            score = e.score;
            verdict = match e.family {
                Family::OuterRace => Verdict::OuterRace,
                Family::InnerRace => Verdict::InnerRace,
                _ => Verdict::Ball,
            };
        }
    }
    Ok(BandResult { band, spectrum, families, verdict, score, notes })
}

/// Identifies a bearing fault in `signal` sampled at `fs` (Hz), for a bearing of
/// `geometry` on a shaft at `shaft_hz` (Hz), stationary outer race. See the module doc.
pub fn identify(
    signal: &[f64],
    fs: f64,
    geometry: &KinematicGeometry,
    shaft_hz: f64,
    opts: &IdentifyOptions,
) -> Result<Diagnosis> {
    check_fs(fs)?;
    check_signal(signal, 64)?;
    geometry.validate().map_err(|e| DiagError::InvalidSignal(e.to_string()))?;
    if !(shaft_hz.is_finite() && shaft_hz > 0.0) {
        return Err(DiagError::arg("shaft_hz", shaft_hz, "finite and > 0 (Hz)"));
    }
    if opts.harmonics < 2 {
        return Err(DiagError::arg("harmonics", opts.harmonics, "at least 2"));
    }
    if !(opts.speed_tolerance.is_finite() && opts.speed_tolerance >= 0.0 && opts.speed_tolerance < 0.2) {
        return Err(DiagError::arg("speed_tolerance", opts.speed_tolerance, "a fraction in [0, 0.2)"));
    }
    if !(opts.secondary_ratio.is_finite() && (0.0..=1.0).contains(&opts.secondary_ratio)) {
        return Err(DiagError::arg("secondary_ratio", opts.secondary_ratio, "a fraction in [0, 1]"));
    }
    if !(opts.p_line > 0.0 && opts.p_line < 1.0) {
        return Err(DiagError::arg("p_line", opts.p_line, "a probability in (0, 1)"));
    }
    let ff = geometry.frequencies(shaft_hz);
    let x = if opts.prewhiten { cepstrum_prewhiten(signal)? } else { signal.to_vec() };
    let mut d = Demodulator::new(&x, fs)?;
    let n_peaks = opts.n_peaks;
    let finish = |r: BandResult, source: BandSource, map: Option<Kurtogram>, tried: usize| {
        let peaks = r.spectrum.peaks(n_peaks, r.spectrum.df, r.spectrum.frequency(r.spectrum.values.len() - 1));
        Diagnosis {
            verdict: r.verdict,
            fault_frequencies: ff,
            band: r.band,
            band_source: source,
            kurtogram_best: map.as_ref().map(|k| k.best),
            df_hz: r.spectrum.df,
            families: r.families,
            peaks,
            bands_tried: tried,
            notes: r.notes,
            also_present: Vec::new(),
            envelope_spectrum: r.spectrum,
            kurtogram: map,
        }
    };
    if let Some(b) = opts.band {
        let need = min_bandwidth(&ff, opts.harmonics, opts.speed_tolerance);
        if b.hi_hz - b.lo_hz < need {
            return Err(DiagError::arg(
                "band",
                format!("{:.1}-{:.1} Hz ({:.1} Hz wide; {need:.1} Hz needed)", b.lo_hz, b.hi_hz, b.hi_hz - b.lo_hz),
                "at least as wide as the envelope lines searched need: 2 (H f_max + f_mod)(1 + tol)",
            ));
        }
        let r = evaluate(&mut d, b, &ff, opts, opts.p_line)?;
        return Ok(finish(r, BandSource::User, None, 1));
    }
    let half = 0.5 * fs;
    let bmin = min_bandwidth(&ff, opts.harmonics, opts.speed_tolerance);
    if bmin >= half {
        return Err(DiagError::arg("fs", fs, "too low for the fault frequencies: the band needed is wider than fs/2"));
    }
    let k = fast_kurtogram_with(&mut d, &opts.kurtogram)?;
    let ranked = k.ranked(bmin);
    let first = ranked.first().map(|c| c.band()).unwrap_or(Band::new(0.0, half));
    let r0 = evaluate(&mut d, first, &ff, opts, opts.p_line)?;
    if r0.verdict == Verdict::Inconclusive || !opts.fallback {
        return Ok(finish(r0, BandSource::Kurtogram, Some(k), 1));
    }
    // fallback candidates: the next non-overlapping kurtogram cells, then octave bands
    let mut cands: Vec<Band> = Vec::new();
    let overlaps = |a: &Band, b: &Band| a.lo_hz < b.hi_hz && b.lo_hz < a.hi_hz;
    let mut taken = vec![first];
    for c in ranked.iter().skip(1) {
        let b = c.band();
        if taken.iter().all(|t| !overlaps(t, &b)) {
            taken.push(b);
            cands.push(b);
            if cands.len() == 3 {
                break;
            }
        }
    }
    let mut hi = half;
    while hi / 2.0 >= bmin && cands.len() < 8 {
        cands.push(Band::new(hi / 2.0, hi));
        hi /= 2.0;
    }
    let p_fb = opts.p_line / cands.len().max(1) as f64;
    let results: Vec<BandResult> =
        cands.iter().map(|b| evaluate(&mut d, *b, &ff, opts, p_fb)).collect::<Result<_>>()?;
    let tried = 1 + cands.len();
    // the kurtogram's band when it shows a fault, else the best-scored fallback band
    // that does; the other bands can still show a second fault the main band misses
    // (two defects ring different resonances)
    let (main, source, others): (BandResult, BandSource, Vec<BandResult>) = if r0.verdict != Verdict::Healthy {
        (r0, BandSource::Kurtogram, results)
    } else {
        let best = results
            .iter()
            .enumerate()
            .filter(|(_, r)| r.verdict != Verdict::Healthy && r.verdict != Verdict::Inconclusive)
            .max_by(|a, b| a.1.score.total_cmp(&b.1.score))
            .map(|(i, _)| i);
        match best {
            Some(i) => {
                let mut results = results;
                let main = results.remove(i);
                results.push(r0);
                (main, BandSource::Fallback, results)
            }
            None => (r0, BandSource::Kurtogram, Vec::new()),
        }
    };
    let mut also: Vec<BandFamily> = Vec::new();
    for r in &others {
        for e in r.families[..3].iter().filter(|e| e.present) {
            if main.families.iter().any(|m| m.family == e.family && m.present) {
                continue;
            }
            match also.iter_mut().find(|a| a.family == e.family) {
                Some(a) if a.score >= e.score => {}
                Some(a) => *a = BandFamily { family: e.family, band: r.band, score: e.score },
                None => also.push(BandFamily { family: e.family, band: r.band, score: e.score }),
            }
        }
    }
    let mut diag = finish(main, source, Some(k), tried);
    for a in &also {
        diag.notes.push(format!(
            "{:?} family also present in the band {:.0}-{:.0} Hz (score {:.1})",
            a.family, a.band.lo_hz, a.band.hi_hz, a.score
        ));
    }
    diag.also_present = also;
    Ok(diag)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectrum::SpectrumKind;

    /// A spectrum with a floor of 1 (and a deterministic +-10 % ripple so that the
    /// median is well defined) and lines of the given heights at `(Hz, amplitude)`, on a
    /// 1 Hz grid; each line is a three-bin Hann-like peak.
    fn spectrum(lines: &[(f64, f64)]) -> Spectrum {
        let mut v: Vec<f64> = (0..2000).map(|k| 1.0 + 0.1 * ((k as f64) * 0.7).sin()).collect();
        for &(f, a) in lines {
            let k = f.round() as usize;
            v[k] += a;
            v[k - 1] += 0.5 * a;
            v[k + 1] += 0.5 * a;
        }
        Spectrum { df: 1.0, values: v, kind: SpectrumKind::Amplitude }
    }

    #[test]
    fn a_peak_shared_by_two_families_goes_to_the_nearer_line() {
        // BPFO = 100 Hz with harmonics; the ball family's 2BSF + FTF = 90.5 + 10 = 100.5 Hz
        // lies within its sideband acceptance (0.75 df, no speed tolerance) of the BPFO
        // peak.
        let s = spectrum(&[(100.0, 50.0), (200.0, 50.0), (300.0, 50.0)]);
        let ev = Evaluator { s: &s, tol: 0.0, p_line: 1e-3, floor_half: 20 };
        let mut fams = vec![
            ev.family(Family::OuterRace, 100.0, &[(25.0, "fr")], 3),
            ev.family(Family::Ball, 90.5, &[(10.0, "FTF")], 3),
        ];
        let ball_sb = |f: &[(FamilyEvidence, Vec<Found>)]| {
            f[1].1
                .iter()
                .find(|l| l.line.label == "1x2BSF+FTF")
                .map(|l| (l.line.significant, l.line.claimed_by.clone()))
        };
        // before the assignment the ball's sideband counts the BPFO peak as its own
        assert_eq!(ball_sb(&fams), Some((true, None)));
        assign_peaks(&mut fams);
        assert_eq!(ball_sb(&fams), Some((false, Some("1xBPFO".to_string()))));
        // the outer race keeps its line
        assert!(fams[0].1[0].line.significant && fams[0].1[0].line.claimed_by.is_none());
    }

    #[test]
    fn a_window_edge_on_a_neighbours_flank_is_not_a_line() {
        // a strong line at 104 Hz; the search window of a line expected at 102 Hz (+-1
        // bin) only sees its flank at 103 Hz: climbing leads to 104 Hz, outside the
        // acceptance, so the line is not found
        let s = spectrum(&[(104.0, 100.0)]);
        let ev = Evaluator { s: &s, tol: 0.0, p_line: 1e-3, floor_half: 20 };
        let f = ev.line(LineSpec { label: "x".into(), f: 102.0, hw: 1, accept_hz: 0.75, m_bins: 3, carrier: true });
        assert_eq!(f.peak_bin, Some(104));
        assert!(!f.line.significant);
        // the same line expected at 104 Hz is found
        let f = ev.line(LineSpec { label: "x".into(), f: 104.0, hw: 1, accept_hz: 0.75, m_bins: 3, carrier: true });
        assert!(f.line.significant && f.line.weight > 100.0, "{:?}", f.line);
    }

    #[test]
    fn weights_do_not_saturate_on_clean_spectra() {
        // P underflows for both lines; their weights still order them by SNR
        let s = spectrum(&[(100.0, 1e3), (200.0, 1e4)]);
        let ev = Evaluator { s: &s, tol: 0.0, p_line: 1e-3, floor_half: 20 };
        let w = |f: f64| {
            ev.line(LineSpec { label: "x".into(), f, hw: 1, accept_hz: 0.75, m_bins: 3, carrier: true }).line.weight
        };
        let (a, b) = (w(100.0), w(200.0));
        assert!(a > 300.0 && b > 50.0 * a, "{a} {b}");
    }
}
