//! One figure on a drawing area: title, axes, marker lines and their labels, curves,
//! legend.

use plotters::coord::Shift;
use plotters::coord::ranged1d::Ranged;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::decimate::{min_max_decimate, pixel_columns};
use crate::legend::{self, Place};
use crate::ticks::{log_ticks, tick_format};
use crate::{COLORS, Figure, Result, anyhow, pe};

/// Margin around the chart (px).
const MARGIN: u32 = 15;
/// Space above the title (px).
pub(crate) const TITLE_GAP: i32 = 6;
/// Margin between the title and the axes (px).
const MARGIN_TOP: u32 = 5;
/// Height of the x tick labels and axis label (px).
const X_LABEL_AREA: u32 = 45;
/// Width of the y tick labels and axis label (px).
const Y_LABEL_AREA: u32 = 95;
/// Height of a row of marker labels (px).
const MARKER_ROW: f64 = 17.0;
/// Font size of the marker labels (px).
const MARKER_FONT: u32 = 13;
/// Most rows of marker labels.
const MARKER_ROWS: usize = 5;
/// A trace of more points than this (x increasing) is drawn as pixel columns.
const DENSE: usize = 900;

/// The ranges of the axes (data units) and the size of the plotting area (px).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Axes {
    pub x0: f64,
    pub x1: f64,
    pub ylo: f64,
    pub yhi: f64,
    pub log: bool,
    /// Plotting-area width and height (px).
    pub pw: f64,
    pub ph: f64,
}

impl Axes {
    /// x as a fraction of the axis, 0 at the left.
    pub fn u(&self, x: f64) -> f64 {
        (x - self.x0) / (self.x1 - self.x0)
    }
    /// y as a fraction of the axis, 0 at the bottom.
    pub fn v(&self, y: f64) -> f64 {
        if self.log {
            (y.max(f64::MIN_POSITIVE).ln() - self.ylo.ln()) / (self.yhi.ln() - self.ylo.ln())
        } else {
            (y - self.ylo) / (self.yhi - self.ylo)
        }
    }
}

/// A marker label placed in the headroom: its row (0 at the top), its width (px), and
/// whether it is set left of its line (near the right edge).
#[derive(Clone, Debug)]
pub(crate) struct MarkerLabel {
    pub x: f64,
    pub text: String,
    pub row: usize,
    pub width: f64,
    pub left: bool,
}

impl MarkerLabel {
    /// The label's box in axes fractions: `[u0, u1, v0, v1]`.
    pub fn frac_box(&self, a: &Axes) -> [f64; 4] {
        let ux = a.u(self.x);
        let (du, gap) = (self.width / a.pw, 3.0 / a.pw);
        let (u0, u1) = if self.left { (ux - gap - du, ux - gap) } else { (ux + gap, ux + gap + du) };
        let v1 = 1.0 - (3.0 + self.row as f64 * MARKER_ROW) / a.ph;
        [u0, u1, v1 - MARKER_ROW / a.ph, v1]
    }
}

/// Rows for the marker labels, greedily from the left: each label takes the first row
/// in which it does not overlap the previous label (px, 6 px apart); one that finds no
/// free row among [`MARKER_ROWS`] is left out. Returns the labels placed (empty ones
/// left out) and the number of rows.
fn layout_markers(markers: &[(f64, String, f64)], x0: f64, x1: f64, pw: f64) -> (Vec<MarkerLabel>, usize) {
    let mut sorted: Vec<&(f64, String, f64)> =
        markers.iter().filter(|m| !m.1.is_empty() && m.0 >= x0 && m.0 <= x1).collect();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut ends = [f64::NEG_INFINITY; MARKER_ROWS];
    let mut out = Vec::new();
    let mut rows = 0;
    for (x, text, width) in sorted {
        let px = (x - x0) / (x1 - x0) * pw;
        let left = px + 3.0 + width > pw;
        let (start, end) = if left { (px - 3.0 - width, px) } else { (px, px + 3.0 + width) };
        // no free row: the line stays, its label is left out rather than overprinted
        let Some(row) = ends.iter().position(|&e| e + 6.0 <= start) else { continue };
        ends[row] = ends[row].max(end);
        rows = rows.max(row + 1);
        out.push(MarkerLabel { x: *x, text: text.clone(), row, width: *width, left });
    }
    (out, rows)
}

/// The points of every series that are drawn: finite, inside the x range, positive on a
/// logarithmic axis.
fn drawn_points(fig: &Figure) -> Vec<Vec<(f64, f64)>> {
    fig.series
        .iter()
        .map(|s| {
            s.x.iter()
                .zip(s.y)
                .filter(|(x, y)| {
                    x.is_finite()
                        && y.is_finite()
                        && (!fig.log_y || **y > 0.0)
                        && fig.x_range.is_none_or(|(a, b)| **x >= a && **x <= b)
                })
                .map(|(x, y)| (*x, *y))
                .collect()
        })
        .collect()
}

/// The data range `(x0, x1, y0, y1)` of the drawn points, finite, with `x1 > x0` and
/// `y1 > y0`; `x_range` replaces the x extent when given.
fn data_range(fig: &Figure, pts: &[Vec<(f64, f64)>]) -> Result<(f64, f64, f64, f64)> {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for &(x, y) in pts.iter().flatten() {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if let Some((a, b)) = fig.x_range {
        x0 = a;
        x1 = b;
    }
    if !(x0.is_finite() && x1 > x0 && y0.is_finite() && y1.is_finite()) {
        return Err(anyhow!("{}: nothing finite to plot", fig.title));
    }
    if y1 <= y0 {
        // a constant: a unit-wide band around it (a decade on a log axis)
        if fig.log_y {
            (y0, y1) = (y0 / 3.0, y1 * 3.0);
        } else {
            let h = if y0 == 0.0 { 1.0 } else { 0.5 * y0.abs() };
            (y0, y1) = (y0 - h, y1 + h);
        }
    }
    Ok((x0, x1, y0, y1))
}

/// The y axis range: 5 % padding (an amplitude that is never negative gets no axis below
/// zero, except for an orbit), and above the data `head` px of headroom for the marker
/// labels, out of a plotting area `ph` px high.
fn y_range(fig: &Figure, y0: f64, y1: f64, head: f64, ph: f64, orbit: bool) -> (f64, f64) {
    let f = (head / ph).clamp(0.0, 0.5);
    if fig.log_y {
        let (lo, top) = (y0 / 1.25, y1 * 1.25);
        (lo, (lo.ln() + (top.ln() - lo.ln()) / (1.0 - f)).exp())
    } else {
        let pad = 0.05 * (y1 - y0);
        let lo = if y0 >= 0.0 && !orbit { (y0 - pad).max(0.0) } else { y0 - pad };
        (lo, lo + (y1 + pad - lo) / (1.0 - f))
    }
}

/// Widens the shorter side so that a data unit is as long on both axes (px).
fn equalise(a: &mut Axes) {
    let s = ((a.x1 - a.x0) / a.pw).max((a.yhi - a.ylo) / a.ph);
    let (cx, cy) = (0.5 * (a.x0 + a.x1), 0.5 * (a.ylo + a.yhi));
    (a.x0, a.x1) = (cx - 0.5 * s * a.pw, cx + 0.5 * s * a.pw);
    (a.ylo, a.yhi) = (cy - 0.5 * s * a.ph, cy + 0.5 * s * a.ph);
}

/// The largest title font (22 down to 11 px) at which `title` fits the width `w`.
fn title_font<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, title: &str, w: u32) -> u32 {
    (11..=22)
        .rev()
        .find(|&s| {
            area.estimate_text_size(title, &TextStyle::from(("sans-serif", s).into_font()))
                .is_ok_and(|(tw, _)| tw + 20 <= w)
        })
        .unwrap_or(11)
}

/// Draws one figure on a drawing area; `orbit`: equal scales on both axes.
pub(crate) fn draw_figure<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, fig: &Figure, orbit: bool) -> Result<()> {
    let pts = drawn_points(fig);
    let (mut x0, mut x1, y0, y1) = data_range(fig, &pts)?;
    if orbit && fig.x_range.is_none() {
        let pad = 0.05 * (x1 - x0);
        (x0, x1) = (x0 - pad, x1 + pad);
    }
    let area = area.margin(TITLE_GAP, 0, 0, 0);
    let (w, _) = area.dim_in_pixel();
    let inner = area.titled(fig.title, ("sans-serif", title_font(&area, fig.title, w))).map_err(pe)?;
    let (w, h) = inner.dim_in_pixel();
    let marker_font = TextStyle::from(("sans-serif", MARKER_FONT).into_font());
    let widths: Vec<(f64, String, f64)> = fig
        .markers
        .iter()
        .map(|(x, t)| {
            let tw = if t.is_empty() { 0 } else { inner.estimate_text_size(t, &marker_font).map_or(0, |s| s.0) };
            (*x, t.clone(), tw as f64)
        })
        .collect();
    let ph = h.saturating_sub(MARGIN_TOP + MARGIN + X_LABEL_AREA).max(10) as f64;
    let axes_for = |side: u32| -> (Axes, Vec<MarkerLabel>) {
        let pw = w.saturating_sub(2 * MARGIN + Y_LABEL_AREA + side).max(10) as f64;
        let (labels, rows) = layout_markers(&widths, x0, x1, pw);
        let head = if rows == 0 { 0.0 } else { rows as f64 * MARKER_ROW + 8.0 };
        let (ylo, yhi) = y_range(fig, y0, y1, head, ph, orbit);
        (Axes { x0, x1, ylo, yhi, log: fig.log_y, pw, ph }, labels)
    };
    let (mut axes, mut labels) = axes_for(0);
    let entries: Vec<(&str, RGBColor)> = fig
        .series
        .iter()
        .enumerate()
        .filter(|(_, s)| !s.label.is_empty())
        .map(|(k, s)| (s.label, COLORS[k % COLORS.len()]))
        .collect();
    let place = if entries.len() > 1 || (entries.len() == 1 && fig.series.len() > 1) {
        let size = legend::size(&inner, &entries);
        legend::place(&axes, size, &pts, &labels, w)
    } else {
        Place::None
    };
    let mut plot_area = inner.clone();
    if let Place::Outside(side_w) = place {
        let (left, side) = inner.split_horizontally(w.saturating_sub(side_w));
        plot_area = left;
        (axes, labels) = axes_for(side_w);
        legend::draw(&side, (6, MARGIN_TOP as i32), &entries)?;
    }
    if orbit {
        equalise(&mut axes);
    }
    let mut b = ChartBuilder::on(&plot_area);
    b.margin(MARGIN).margin_top(MARGIN_TOP).x_label_area_size(X_LABEL_AREA).y_label_area_size(Y_LABEL_AREA);
    let xfmt = tick_format(axes.x0, axes.x1);
    if fig.log_y {
        let mut chart = b.build_cartesian_2d(axes.x0..axes.x1, (axes.ylo..axes.yhi).log_scale()).map_err(pe)?;
        let yfmt = log_ticks(axes.ylo, axes.yhi);
        let mut mesh = chart.configure_mesh();
        mesh.x_desc(fig.x_label).y_desc(fig.y_label).x_label_formatter(&xfmt).y_label_formatter(&yfmt);
        mesh.label_style(("sans-serif", 14)).draw().map_err(pe)?;
        draw_content(&mut chart, fig, &pts, &axes, &labels, &place, &entries)
    } else {
        let mut chart = b.build_cartesian_2d(axes.x0..axes.x1, axes.ylo..axes.yhi).map_err(pe)?;
        let yfmt = tick_format(axes.ylo, axes.yhi);
        let mut mesh = chart.configure_mesh();
        mesh.x_desc(fig.x_label).y_desc(fig.y_label).x_label_formatter(&xfmt).y_label_formatter(&yfmt);
        mesh.label_style(("sans-serif", 14)).draw().map_err(pe)?;
        draw_content(&mut chart, fig, &pts, &axes, &labels, &place, &entries)
    }
}

/// Draws the marker lines and labels, the curves and an inside legend on a built chart.
fn draw_content<'a, DB, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<plotters::coord::types::RangedCoordf64, Y>>,
    fig: &Figure,
    pts: &[Vec<(f64, f64)>],
    axes: &Axes,
    labels: &[MarkerLabel],
    place: &Place,
    entries: &[(&str, RGBColor)],
) -> Result<()>
where
    DB: DrawingBackend + 'a,
    Y: Ranged<ValueType = f64>,
{
    // dashed and darker than the grid
    let grey = RGBColor(110, 110, 110);
    for (x, _) in fig.markers.iter().filter(|m| m.0 >= axes.x0 && m.0 <= axes.x1) {
        let line = vec![(*x, axes.ylo), (*x, axes.yhi)];
        chart.draw_series(DashedLineSeries::new(line, 6, 4, grey.stroke_width(1))).map_err(pe)?;
    }
    for (k, p) in pts.iter().enumerate() {
        let color = COLORS[k % COLORS.len()];
        // A dense trace (about a point per pixel column or more, x increasing) is drawn
        // as one vertical segment per pixel column, from its minimum to its maximum,
        // each extended to meet its neighbours: continuous, every peak kept, and only
        // exactly vertical segments, which plotters rasterises without the overshoot it
        // gives steep slanted ones (spikes past the data). An orbit (x not monotone) or
        // a sparse curve is drawn as a polyline.
        if p.len() > DENSE && p.windows(2).all(|q| q[0].0 <= q[1].0) {
            let cols = pixel_columns(p, DENSE);
            chart
                .draw_series(
                    cols.into_iter().map(|(x, lo, hi)| PathElement::new(vec![(x, lo), (x, hi)], color.stroke_width(1))),
                )
                .map_err(pe)?;
        } else {
            // plotters draws a 2 px stroke as one polygon per segment, which breaks
            // into dashes along a steep curve of pixel-long segments: a curve of more
            // points than pixel columns (an orbit) gets a 1 px stroke
            let line = pixel_steps(p, axes);
            let width = if p.len() > DENSE { 1 } else { 2 };
            chart.draw_series(LineSeries::new(line, color.stroke_width(width))).map_err(pe)?;
        }
    }
    // the labels over everything, each on a white box (px of the plotting area)
    let area = chart.plotting_area().strip_coord_spec();
    for l in labels {
        let b = l.frac_box(axes);
        let px = |u: f64, v: f64| ((u * axes.pw).round() as i32, ((1.0 - v) * axes.ph).round() as i32);
        let (p0, p1) = (px(b[0] - 1.0 / axes.pw, b[3]), px(b[1] + 1.0 / axes.pw, b[2]));
        area.draw(&Rectangle::new([p0, p1], WHITE.mix(0.85).filled())).map_err(pe)?;
        let (x, anchor) = if l.left { (p1.0 - 1, HPos::Right) } else { (p0.0 + 1, HPos::Left) };
        let style = TextStyle::from(("sans-serif", MARKER_FONT).into_font()).pos(Pos::new(anchor, VPos::Top));
        area.draw(&Text::new(l.text.clone(), (x, p0.1 + 1), style)).map_err(pe)?;
    }
    if let Place::Inside(corner) = place {
        let (aw, ah) = area.dim_in_pixel();
        let at = corner.origin(legend::size(&area, entries), (aw, ah));
        legend::draw(&area, at, entries)?;
    }
    Ok(())
}

/// A polyline without its sub-pixel steps: a point is kept when it lies at least a pixel
/// from the last one kept (the first and last always), so that each segment is long
/// enough to be rasterised as a line (a wide stroke over sub-pixel segments leaves
/// gaps), and an orbit of many turns stays small in an SVG.
fn pixel_steps(p: &[(f64, f64)], a: &Axes) -> Vec<(f64, f64)> {
    let px = |q: (f64, f64)| (a.u(q.0) * a.pw, a.v(q.1) * a.ph);
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(p.len().min(4096));
    let mut last = (f64::NAN, f64::NAN);
    for (i, &q) in p.iter().enumerate() {
        let (x, y) = px(q);
        if out.is_empty() || i + 1 == p.len() || (x - last.0).hypot(y - last.1) >= 1.0 {
            out.push(q);
            last = (x, y);
        }
    }
    out
}

/// The drawn points reduced for the legend's overlap test: a dense trace to its min/max
/// decimation (its shape at the pixel scale).
pub(crate) fn outline(p: &[(f64, f64)]) -> std::borrow::Cow<'_, [(f64, f64)]> {
    if p.len() > DENSE && p.windows(2).all(|q| q[0].0 <= q[1].0) {
        std::borrow::Cow::Owned(min_max_decimate(p, DENSE))
    } else {
        std::borrow::Cow::Borrowed(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn marker_labels_of_close_lines_take_different_rows() {
        // three labels 50 px wide at 10 px spacing on a 1000 px axis: three rows; a
        // fourth far away goes back to the first row
        let m: Vec<(f64, String, f64)> = [0.10, 0.11, 0.12, 0.5].iter().map(|&x| (x, format!("{x}"), 50.0)).collect();
        let (l, rows) = layout_markers(&m, 0.0, 1.0, 1000.0);
        assert_eq!(rows, 3);
        assert_eq!(l.iter().map(|l| l.row).collect::<Vec<_>>(), [0, 1, 2, 0]);
        // seven at the same place: five rows, two labels left out
        let m: Vec<(f64, String, f64)> = (0..7).map(|i| (0.3, format!("m{i}"), 50.0)).collect();
        let (l, rows) = layout_markers(&m, 0.0, 1.0, 1000.0);
        assert_eq!((l.len(), rows), (MARKER_ROWS, MARKER_ROWS));
        // near the right edge a label is set left of its line
        let (l, _) = layout_markers(&[(0.99, "edge".into(), 50.0)], 0.0, 1.0, 1000.0);
        assert!(l[0].left);
    }

    #[test]
    fn polylines_keep_pixel_steps_only() {
        // a unit circle at 50 px per unit sampled 100 000 times (steps of 3e-3 px): about
        // its circumference in pixels (314) points are kept, every step >= 1 px but the
        // last, and at most 1 px + one sample step long
        let a = Axes { x0: -2.0, x1: 2.0, ylo: -2.0, yhi: 2.0, log: false, pw: 200.0, ph: 200.0 };
        let p: Vec<(f64, f64)> =
            (0..=100_000).map(|i| (i as f64 * std::f64::consts::TAU / 100_000.0).sin_cos()).collect();
        let q = pixel_steps(&p, &a);
        assert!((300..=320).contains(&q.len()), "{}", q.len());
        let d = |u: (f64, f64), v: (f64, f64)| 50.0 * (u.0 - v.0).hypot(u.1 - v.1);
        assert!(q.windows(2).rev().skip(1).all(|w| (1.0..1.01).contains(&d(w[0], w[1]))));
        assert_eq!((q[0], *q.last().unwrap()), (p[0], *p.last().unwrap()));
    }

    #[test]
    fn equal_axes_give_a_data_unit_the_same_length() {
        let mut a = Axes { x0: -1.0, x1: 1.0, ylo: -3.0, yhi: 3.0, log: false, pw: 600.0, ph: 300.0 };
        equalise(&mut a);
        let (sx, sy) = ((a.x1 - a.x0) / a.pw, (a.yhi - a.ylo) / a.ph);
        assert!((sx - sy).abs() < 1e-12 * sx, "{sx} {sy}");
        // the data still fit
        assert!(a.x0 <= -1.0 && a.x1 >= 1.0 && a.ylo <= -3.0 && a.yhi >= 3.0);
    }
}
