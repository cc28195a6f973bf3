//! Campbell diagrams with the modes tracked across speeds by shape (the modal assurance
//! criterion), and the speeds where they cross excitation orders (critical speeds),
//! refined by Brent's method on the tracked mode.

use faer::c64;
use fe_core::analysis::{ComplexModes, Whirl};
use serde::Serialize;

use super::modes::{CAMPBELL_TOLERANCE, modes_at, whirl_label};
use crate::error::{Result, solve};
use crate::system::{ModeKind, SpindleSystem};

/// Modal assurance criterion of two complex shapes, `|a^H b|^2 / (|a|^2 |b|^2)`: 1 for
/// the same shape (up to a complex factor), 0 for orthogonal ones (0 if either is zero).
pub fn mac(a: &[c64], b: &[c64]) -> f64 {
    let (mut ab, mut aa, mut bb) = (c64::new(0.0, 0.0), 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        ab += x.conj() * y;
        aa += x.norm_sqr();
        bb += y.norm_sqr();
    }
    if aa > 0.0 && bb > 0.0 { ab.norm_sqr() / (aa * bb) } else { 0.0 }
}

/// One mode followed over the speeds of a [`Campbell`] diagram.
#[derive(Debug, Clone, Serialize)]
pub struct Track {
    /// Frequency at each speed (Hz).
    pub frequencies_hz: Vec<f64>,
    /// Damping ratio at each speed (-); 0 for an undamped diagram.
    pub damping_ratios: Vec<f64>,
    /// Whirl at each speed relative to the spin: "forward", "backward", "mixed", or
    /// "none" at 0 rpm.
    pub whirl: Vec<String>,
    /// MAC of the shape at each speed with the track's shape at the previous speed (1 at
    /// the first speed); a low value marks a place where the tracking was uncertain.
    pub mac: Vec<f64>,
    /// What the mode mostly moves, at the highest speed.
    pub kind: ModeKind,
    /// The whirl the track has at most of the speeds above 0 rpm ("none" if there are
    /// none).
    pub whirl_summary: String,
    /// Complex shape at each speed (all free DOFs).
    #[serde(skip)]
    pub shapes: Vec<Vec<c64>>,
}

/// A Campbell diagram: the tracked modes over a speed grid.
#[derive(Debug, Clone, Serialize)]
pub struct Campbell {
    /// Speeds (rpm).
    pub speeds_rpm: Vec<f64>,
    /// Whether the modes are damped (model damping) or undamped (gyroscopics only).
    pub damped: bool,
    /// Tracks, in order of frequency at the first speed.
    pub tracks: Vec<Track>,
    /// Modes computed at each speed to match the tracks against (more than the
    /// tracks, so that a mode coming down from above can be told apart).
    pub n_candidates: usize,
}

/// The columns of a mode set's shapes.
fn columns(cm: &ComplexModes) -> Vec<Vec<c64>> {
    (0..cm.shapes.ncols()).map(|j| (0..cm.shapes.nrows()).map(|i| cm.shapes[(i, j)]).collect()).collect()
}

/// Greedy unique assignment of the tracks' last shapes to the candidates, by
/// decreasing MAC (a tie, as between the two planes of a pair at rest, goes to the
/// closer frequency). Returns per track the candidate and the MAC.
fn assign(tracks: &[Track], cand: &[Vec<c64>], cand_f: &[f64]) -> Vec<(usize, f64)> {
    let mut pairs = Vec::with_capacity(tracks.len() * cand.len());
    for (t, tr) in tracks.iter().enumerate() {
        let (shape, f) = (tr.shapes.last().map_or(&[][..], |s| s), *tr.frequencies_hz.last().unwrap_or(&0.0));
        for (c, cs) in cand.iter().enumerate() {
            let m = mac(shape, cs);
            pairs.push((m - 1e-3 * (cand_f[c] - f).abs() / f.abs().max(1.0), t, c, m));
        }
    }
    pairs.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut out = vec![None; tracks.len()];
    let mut used = vec![false; cand.len()];
    for (_, t, c, m) in pairs {
        if out[t].is_none() && !used[c] {
            out[t] = Some((c, m));
            used[c] = true;
        }
    }
    out.into_iter().map(|o| o.unwrap_or((0, 0.0))).collect()
}

/// Complex modes at every speed of `speeds_rpm` (ascending, >= 0), `n_modes` of them
/// tracked by shape from the first speed: at each speed every track takes the mode whose
/// shape is closest (largest MAC) to its shape at the previous speed. `damped` selects
/// the model's damping or the undamped gyroscopic problem ([`modes_at`]).
pub fn campbell_tracked(sys: &mut SpindleSystem, speeds_rpm: &[f64], n_modes: usize, damped: bool) -> Result<Campbell> {
    let n_cand = n_modes + (n_modes / 2).max(4);
    let spin = sys.model.spec.spin_direction.sign();
    let mut tracks: Vec<Track> = Vec::new();
    for (s, &rpm) in speeds_rpm.iter().enumerate() {
        let cm = modes_at(sys, sys.omega_from_rpm(rpm), n_cand, damped, CAMPBELL_TOLERANCE)?;
        let cand = columns(&cm);
        let picks: Vec<(usize, f64)> = if s == 0 {
            (0..n_modes.min(cand.len())).map(|j| (j, 1.0)).collect()
        } else {
            if cand.len() < tracks.len() {
                return Err(solve!(
                    "Campbell diagram at {rpm} rpm: {} oscillating modes, fewer than the {} tracked",
                    cand.len(),
                    tracks.len()
                ));
            }
            assign(&tracks, &cand, &cm.frequencies_hz)
        };
        if s == 0 {
            tracks = picks
                .iter()
                .map(|_| Track {
                    frequencies_hz: Vec::new(),
                    damping_ratios: Vec::new(),
                    whirl: Vec::new(),
                    mac: Vec::new(),
                    kind: ModeKind::Lateral,
                    whirl_summary: String::new(),
                    shapes: Vec::new(),
                })
                .collect();
        }
        for (tr, &(j, m)) in tracks.iter_mut().zip(&picks) {
            tr.frequencies_hz.push(cm.frequencies_hz[j]);
            tr.damping_ratios.push(cm.damping_ratios[j]);
            let kind = sys.mode_kind(&cand[j].iter().map(|v| v.norm()).collect::<Vec<f64>>());
            tr.whirl.push(whirl_label(cm.whirl[j], kind, spin, rpm).to_string());
            tr.mac.push(m);
            tr.shapes.push(cand[j].clone());
        }
    }
    for tr in &mut tracks {
        let last: Vec<f64> = tr.shapes.last().map_or(Vec::new(), |s| s.iter().map(|v| v.norm()).collect());
        tr.kind = sys.mode_kind(&last);
        tr.whirl_summary = majority(tr.whirl.iter().zip(speeds_rpm).filter(|(_, r)| **r > 0.0).map(|(w, _)| w));
    }
    Ok(Campbell { speeds_rpm: speeds_rpm.to_vec(), damped, tracks, n_candidates: n_cand })
}

/// The most frequent label ("none" for none; ties to the first seen).
fn majority<'a>(labels: impl Iterator<Item = &'a String>) -> String {
    let mut counts: Vec<(&str, usize)> = Vec::new();
    for l in labels {
        match counts.iter_mut().find(|c| c.0 == l.as_str()) {
            Some(c) => c.1 += 1,
            None => counts.push((l, 1)),
        }
    }
    let best = counts.iter().fold(None::<(&str, usize)>, |b, c| if b.is_none_or(|b| c.1 > b.1) { Some(*c) } else { b });
    best.map_or("none", |b| b.0).to_string()
}

/// A crossing of a tracked mode with an excitation order: a critical speed.
#[derive(Debug, Clone, Serialize)]
pub struct CriticalSpeed {
    /// Excitation order (1 = synchronous, 1x).
    pub order: f64,
    /// Index of the track in the diagram.
    pub track: usize,
    /// Whirl of the mode at the crossing, relative to the spin.
    pub whirl: String,
    /// What the mode mostly moves at the crossing.
    pub kind: ModeKind,
    /// Speed of the crossing (rpm), refined by Brent's method on the tracked mode.
    pub rpm: f64,
    /// Frequency of the mode there (Hz), `order x rpm / 60`.
    pub frequency_hz: f64,
    /// The crossing by linear interpolation of the diagram's grid (rpm), for comparison.
    pub interpolated_rpm: f64,
    /// The grid speeds that bracket it (rpm).
    pub bracket_rpm: [f64; 2],
    /// Eigen-solutions used by the refinement.
    pub evaluations: usize,
}

/// The speeds where the tracks of `camp` cross `order x speed` for every order in
/// `orders`: each sign change of `f_track(n) - order n / 60` between two grid speeds is
/// refined by Brent's method, the mode at each trial speed being the one whose shape is
/// closest (MAC) to the track's at the bracket's lower end. The modes are those of the
/// diagram (damped or not), the bearings at their tangent at each trial speed. Sorted
/// by speed.
pub fn crossings(sys: &mut SpindleSystem, camp: &Campbell, orders: &[f64]) -> Result<Vec<CriticalSpeed>> {
    let spin = sys.model.spec.spin_direction.sign();
    let mut out = Vec::new();
    let n = &camp.speeds_rpm;
    for &order in orders {
        for (t, tr) in camp.tracks.iter().enumerate() {
            let g: Vec<f64> = tr.frequencies_hz.iter().zip(n).map(|(f, r)| f - order * r / 60.0).collect();
            for s in 1..g.len() {
                if (g[s - 1] <= 0.0) == (g[s] <= 0.0) {
                    continue;
                }
                let reference = &tr.shapes[s - 1];
                let last = std::cell::RefCell::new((f64::NAN, 0.0, Whirl::Mixed, Vec::new()));
                let mut eval = |rpm: f64| -> Result<f64> {
                    let cm =
                        modes_at(sys, sys.omega_from_rpm(rpm), camp.n_candidates, camp.damped, CAMPBELL_TOLERANCE)?;
                    let cand = columns(&cm);
                    let j = (0..cand.len())
                        .max_by(|&a, &b| mac(reference, &cand[a]).total_cmp(&mac(reference, &cand[b])))
                        .ok_or_else(|| solve!("critical speed near {rpm} rpm: no oscillating mode"))?;
                    *last.borrow_mut() =
                        (rpm, cm.frequencies_hz[j], cm.whirl[j], cand[j].iter().map(|v| v.norm()).collect());
                    Ok(cm.frequencies_hz[j] - order * rpm / 60.0)
                };
                let (a, b) = (n[s - 1], n[s]);
                // |g| within 1e-7 of the frequency: the root within ~1e-7 of the speed
                let f_tol = 1e-7 * order * b / 60.0;
                let (root, evaluations) = brent(&mut eval, a, b, g[s - 1], g[s], f_tol)?;
                if last.borrow().0 != root {
                    eval(root)?;
                }
                let (rpm, f, w, abs_shape) = last.into_inner();
                let kind = sys.mode_kind(&abs_shape);
                out.push(CriticalSpeed {
                    order,
                    track: t,
                    whirl: whirl_label(w, kind, spin, rpm).to_string(),
                    kind,
                    rpm,
                    frequency_hz: f,
                    interpolated_rpm: a + (b - a) * g[s - 1] / (g[s - 1] - g[s]),
                    bracket_rpm: [a, b],
                    evaluations,
                });
            }
        }
    }
    out.sort_by(|a, b| a.rpm.total_cmp(&b.rpm));
    Ok(out)
}

/// Root of `f` in `[a, b]` with `f(a) = fa`, `f(b) = fb` of opposite signs, by Brent's
/// method (inverse quadratic interpolation, secant, bisection): stops when the bracket
/// is below `1e-7` of the root or `|f| <= f_tol`. Returns the root and the number of
/// evaluations.
fn brent(f: &mut impl FnMut(f64) -> Result<f64>, a: f64, b: f64, fa: f64, fb: f64, f_tol: f64) -> Result<(f64, usize)> {
    let (mut a, mut b, mut fa, mut fb) = (a, b, fa, fb);
    if fa.abs() < fb.abs() {
        std::mem::swap(&mut a, &mut b);
        std::mem::swap(&mut fa, &mut fb);
    }
    let (mut c, mut fc, mut d) = (a, fa, a);
    let mut bisected = true;
    for k in 0..100 {
        let tol = 1e-7 * b.abs().max(1.0);
        if fb.abs() <= f_tol || (b - a).abs() <= tol {
            return Ok((b, k));
        }
        let mut s = if fa != fc && fb != fc {
            a * fb * fc / ((fa - fb) * (fa - fc))
                + b * fa * fc / ((fb - fa) * (fb - fc))
                + c * fa * fb / ((fc - fa) * (fc - fb))
        } else {
            b - fb * (b - a) / (fb - fa)
        };
        let lo = (3.0 * a + b) / 4.0;
        let outside = !((s > lo.min(b)) && (s < lo.max(b)));
        if outside
            || (bisected && (s - b).abs() >= (b - c).abs() / 2.0)
            || (!bisected && (s - b).abs() >= (c - d).abs() / 2.0)
            || (bisected && (b - c).abs() < tol)
            || (!bisected && (c - d).abs() < tol)
        {
            s = (a + b) / 2.0;
            bisected = true;
        } else {
            bisected = false;
        }
        let fs = f(s)?;
        d = c;
        c = b;
        fc = fb;
        if fa * fs < 0.0 {
            b = s;
            fb = fs;
        } else {
            a = s;
            fa = fs;
        }
        if fa.abs() < fb.abs() {
            std::mem::swap(&mut a, &mut b);
            std::mem::swap(&mut fa, &mut fb);
        }
    }
    Err(solve!("critical speed between {a} and {b} rpm: Brent's method did not converge in 100 evaluations"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn brent_finds_roots_of_smooth_and_kinked_functions() {
        // a cubic with a root at 2.5, and a function with a kink at its root
        for (g, root) in [
            (Box::new(|x: f64| (x - 2.5) * (x * x + 1.0)) as Box<dyn Fn(f64) -> f64>, 2.5),
            (Box::new(|x: f64| if x < 1.7 { x - 1.7 } else { 10.0 * (x - 1.7) }), 1.7),
        ] {
            let mut f = |x: f64| Ok(g(x));
            let (r, k) = brent(&mut f, 0.0, 10.0, g(0.0), g(10.0), 0.0).unwrap();
            // stops within the 1e-7 bracket tolerance
            assert!((r - root).abs() <= 1e-6, "{r} vs {root}");
            assert!(k < 100);
        }
    }

    #[test]
    fn mac_is_one_for_scaled_shapes_and_zero_for_orthogonal_ones() {
        let a = [c64::new(1.0, 0.0), c64::new(0.0, 2.0)];
        let b: Vec<c64> = a.iter().map(|v| v * c64::new(0.3, -4.0)).collect();
        assert!((mac(&a, &b) - 1.0).abs() < 1e-15);
        let o = [c64::new(2.0, 0.0), c64::new(0.0, -1.0)];
        // a^H o = 1*2 + conj(2i)(-i) = 2 - 2 = 0
        assert!(mac(&a, &o) < 1e-30);
        assert_eq!(mac(&a, &[c64::new(0.0, 0.0); 2]), 0.0);
    }
}
