//! The legend: its size, its place (a corner of the axes that covers no curve and no
//! marker label, else outside the axes to the right) and its drawing.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::chart::{Axes, MarkerLabel, outline};
use crate::{Result, pe};

/// Gap between the legend and the axes' edges (px).
const GAP: i32 = 10;
/// Height of a legend entry (px).
const ROW: u32 = 20;
/// Font size of the entries (px).
const FONT: u32 = 14;
/// Widest side strip a legend may take, as a fraction of the figure's width.
const MAX_SIDE: f64 = 0.3;

/// Where the legend goes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Place {
    /// No legend (a single series).
    None,
    /// In a corner of the axes.
    Inside(Corner),
    /// In a strip of this width (px) right of the axes.
    Outside(u32),
}

/// A place in the axes, in the order they are tried.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Corner {
    UpperRight,
    UpperLeft,
    LowerRight,
    LowerLeft,
    MiddleRight,
    MiddleLeft,
}

impl Corner {
    const ALL: [Corner; 6] = [
        Corner::UpperRight,
        Corner::UpperLeft,
        Corner::LowerRight,
        Corner::LowerLeft,
        Corner::MiddleRight,
        Corner::MiddleLeft,
    ];

    /// The top-left pixel of a legend of `size` in a plotting area of `dim` (px).
    pub fn origin(self, (bw, bh): (u32, u32), (aw, ah): (u32, u32)) -> (i32, i32) {
        let (bw, bh, aw, ah) = (bw as i32, bh as i32, aw as i32, ah as i32);
        let right = aw - GAP - bw;
        let (bottom, middle) = (ah - GAP - bh, (ah - bh) / 2);
        match self {
            Corner::UpperRight => (right, GAP),
            Corner::UpperLeft => (GAP, GAP),
            Corner::LowerRight => (right, bottom),
            Corner::LowerLeft => (GAP, bottom),
            Corner::MiddleRight => (right, middle),
            Corner::MiddleLeft => (GAP, middle),
        }
    }

    /// The legend's box in axes fractions `[u0, u1, v0, v1]` (v up).
    fn frac_box(self, size: (u32, u32), a: &Axes) -> [f64; 4] {
        let (x, y) = self.origin(size, (a.pw as u32, a.ph as u32));
        let (x, y) = (x as f64, y as f64);
        [x / a.pw, (x + size.0 as f64) / a.pw, 1.0 - (y + size.1 as f64) / a.ph, 1.0 - y / a.ph]
    }
}

/// The legend's size (px) for `entries`.
pub(crate) fn size<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, entries: &[(&str, RGBColor)]) -> (u32, u32) {
    let font = TextStyle::from(("sans-serif", FONT).into_font());
    let tw = entries.iter().map(|(l, _)| area.estimate_text_size(l, &font).map_or(8 * l.len() as u32, |s| s.0));
    (tw.max().unwrap_or(0) + 44, entries.len() as u32 * ROW + 8)
}

/// Whether the segment `p`-`q` meets the box `b` = `[u0, u1, v0, v1]` (Liang-Barsky
/// clipping; a point when `p == q`).
pub(crate) fn segment_hits(p: (f64, f64), q: (f64, f64), b: [f64; 4]) -> bool {
    let (dx, dy) = (q.0 - p.0, q.1 - p.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (pk, qk) in [(-dx, p.0 - b[0]), (dx, b[1] - p.0), (-dy, p.1 - b[2]), (dy, b[3] - p.1)] {
        if pk == 0.0 {
            if qk < 0.0 {
                return false;
            }
        } else {
            let r = qk / pk;
            if pk < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
            if t0 > t1 {
                return false;
            }
        }
    }
    true
}

/// How many curve segments and marker labels the box `b` (axes fractions) covers.
fn covered(b: [f64; 4], a: &Axes, pts: &[Vec<(f64, f64)>], labels: &[MarkerLabel]) -> usize {
    let mut n = 0;
    for p in pts {
        let o = outline(p);
        let f: Vec<(f64, f64)> = o.iter().map(|&(x, y)| (a.u(x), a.v(y))).collect();
        n += match f.len() {
            0 => 0,
            1 => usize::from(segment_hits(f[0], f[0], b)),
            _ => f.windows(2).filter(|s| segment_hits(s[0], s[1], b)).count(),
        };
    }
    n + labels
        .iter()
        .filter(|l| {
            let m = l.frac_box(a);
            m[0] < b[1] && m[1] > b[0] && m[2] < b[3] && m[3] > b[2]
        })
        .count()
}

/// The legend's place: the first corner of the axes that covers nothing; else a strip
/// right of the axes (`figure_w` px wide figure), if it is narrow enough; else the
/// corner that covers least.
pub(crate) fn place(
    a: &Axes,
    size: (u32, u32),
    pts: &[Vec<(f64, f64)>],
    labels: &[MarkerLabel],
    figure_w: u32,
) -> Place {
    let counts: Vec<(Corner, usize)> =
        Corner::ALL.iter().map(|&c| (c, covered(c.frac_box(size, a), a, pts, labels))).collect();
    if let Some((c, _)) = counts.iter().find(|(_, n)| *n == 0) {
        return Place::Inside(*c);
    }
    let side = size.0 + 2 * GAP as u32;
    if (side as f64) <= MAX_SIDE * figure_w as f64 {
        return Place::Outside(side);
    }
    Place::Inside(counts.iter().min_by_key(|(_, n)| *n).map_or(Corner::UpperRight, |(c, _)| *c))
}

/// Draws the legend with its top-left corner at `at` (px) of `area`: a white box with a
/// border, a line sample and the label per entry.
pub(crate) fn draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    at: (i32, i32),
    entries: &[(&str, RGBColor)],
) -> Result<()> {
    let (w, h) = size(area, entries);
    let (x, y) = at;
    let corner = (x + w as i32, y + h as i32);
    area.draw(&Rectangle::new([at, corner], WHITE.mix(0.9).filled())).map_err(pe)?;
    area.draw(&Rectangle::new([at, corner], BLACK.stroke_width(1))).map_err(pe)?;
    let font = TextStyle::from(("sans-serif", FONT).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    for (k, (label, color)) in entries.iter().enumerate() {
        let yy = y + 4 + (ROW as i32) * k as i32 + ROW as i32 / 2;
        area.draw(&PathElement::new(vec![(x + 8, yy), (x + 32, yy)], color.stroke_width(2))).map_err(pe)?;
        area.draw(&Text::new(label.to_string(), (x + 38, yy), font.clone())).map_err(pe)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segments_meet_a_box_when_they_cross_it() {
        let b = [0.4, 0.6, 0.4, 0.6];
        // crossing without an end inside
        assert!(segment_hits((0.0, 0.5), (1.0, 0.5), b));
        assert!(segment_hits((0.0, 0.0), (1.0, 1.0), b));
        // passing by, and a point inside and outside
        assert!(!segment_hits((0.0, 0.7), (1.0, 0.7), b));
        assert!(!segment_hits((0.0, 0.0), (0.3, 1.0), b));
        assert!(segment_hits((0.5, 0.5), (0.5, 0.5), b));
        assert!(!segment_hits((0.7, 0.5), (0.7, 0.5), b));
    }

    #[test]
    fn a_legend_over_every_corner_goes_outside() {
        let a = Axes { x0: 0.0, x1: 1.0, ylo: 0.0, yhi: 1.0, log: false, pw: 800.0, ph: 500.0 };
        // horizontal lines at 5 %, 50 % and 95 % of the height cross every corner's box
        let lines: Vec<Vec<(f64, f64)>> = [0.05, 0.5, 0.95].iter().map(|&y| vec![(0.0, y), (1.0, y)]).collect();
        assert_eq!(place(&a, (100, 60), &lines, &[], 1000), Place::Outside(120));
        // one line through the middle leaves the upper right free
        assert_eq!(place(&a, (100, 60), &lines[1..2], &[], 1000), Place::Inside(Corner::UpperRight));
        // a marker label in the upper right sends it to the upper left
        let l = MarkerLabel { x: 0.95, text: "m".into(), row: 0, width: 30.0, left: true };
        assert_eq!(place(&a, (100, 60), &lines[1..2], &[l], 1000), Place::Inside(Corner::UpperLeft));
    }
}
