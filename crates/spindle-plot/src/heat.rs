//! Heat maps (a kurtogram): rows of cells coloured by value, a colour bar, an outlined
//! cell.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::ticks::tick_format;
use crate::{HeatMap, Result, anyhow, pe};

/// Width of the colour-bar strip (px).
const BAR_STRIP: u32 = 130;

/// The colour range `(lo, hi)` of the finite values: from `min(0, smallest)` to the
/// largest, `hi > lo`.
fn value_range(map: &HeatMap) -> Result<(f64, f64)> {
    let vals = map.rows.iter().flat_map(|r| r.2.iter().copied()).filter(|v| v.is_finite());
    let (lo, hi) = vals.fold((0.0f64, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if !hi.is_finite() {
        return Err(anyhow!("{}: no finite value to draw", map.title));
    }
    Ok(if hi > lo { (lo, hi) } else { (lo, lo + 1.0) })
}

/// Draws the map on the root area.
pub(crate) fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, map: &HeatMap) -> Result<()> {
    let (vlo, vhi) = value_range(map)?;
    let xmax = map.rows.iter().map(|r| r.1 * r.2.len() as f64).fold(0.0, f64::max);
    if !(xmax > 0.0 && xmax.is_finite()) {
        return Err(anyhow!("{}: no cell to draw", map.title));
    }
    let root = root.margin(crate::chart::TITLE_GAP, 0, 0, 0);
    let (w, _) = root.dim_in_pixel();
    let size = (11..=22)
        .rev()
        .find(|&s| {
            root.estimate_text_size(map.title, &TextStyle::from(("sans-serif", s).into_font()))
                .is_ok_and(|(tw, _)| tw + 20 <= w)
        })
        .unwrap_or(11);
    let inner = root.titled(map.title, ("sans-serif", size)).map_err(pe)?;
    let (iw, _) = inner.dim_in_pixel();
    let (left, bar) = inner.split_horizontally(iw.saturating_sub(BAR_STRIP));
    let n = map.rows.len();
    let mut chart = ChartBuilder::on(&left)
        .margin(15)
        .margin_top(5)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..xmax, 0.0..n as f64)
        .map_err(pe)?;
    let xfmt = tick_format(0.0, xmax);
    let mut mesh = chart.configure_mesh();
    mesh.disable_mesh().x_desc(map.x_label).y_desc(map.y_label).x_label_formatter(&xfmt);
    // the row labels are drawn below, one at each row's centre
    mesh.y_label_formatter(&|_| String::new()).label_style(("sans-serif", 13)).draw().map_err(pe)?;
    row_labels(&chart, &left, map)?;
    for (i, (_, cw, vals)) in map.rows.iter().enumerate() {
        // row 0 at the top
        let (y0, y1) = ((n - 1 - i) as f64, (n - i) as f64);
        chart
            .draw_series(vals.iter().enumerate().map(|(j, v)| {
                let t = if v.is_finite() { (v - vlo) / (vhi - vlo) } else { 0.0 };
                Rectangle::new([(j as f64 * cw, y0), ((j + 1) as f64 * cw, y1)], colour(t.clamp(0.0, 1.0)).filled())
            }))
            .map_err(pe)?;
    }
    if let Some((row, a, b, label)) = &map.mark {
        mark_cell(&mut chart, n, *row, (*a, *b), label, xmax)?;
    }
    colour_bar(&bar, map.value_label, vlo, vhi)
}

/// The row labels left of the map, right-aligned at each row's centre (every second
/// one when rows are closer than 16 px).
fn row_labels<'a, DB: DrawingBackend + 'a>(
    chart: &ChartContext<
        'a,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    area: &DrawingArea<DB, Shift>,
    map: &HeatMap,
) -> Result<()> {
    let n = map.rows.len();
    let (_, ph) = chart.plotting_area().dim_in_pixel();
    let step = if n > 0 && (ph as usize) < 16 * n { 2 } else { 1 };
    let (ox, oy) = area.get_base_pixel();
    let style = TextStyle::from(("sans-serif", 13).into_font()).pos(Pos::new(HPos::Right, VPos::Center));
    for (i, (label, _, _)) in map.rows.iter().enumerate().step_by(step) {
        let (x, y) = chart.backend_coord(&(0.0, (n - i) as f64 - 0.5));
        area.draw(&Text::new(label.clone(), (x - ox - 6, y - oy), style.clone())).map_err(pe)?;
    }
    Ok(())
}

/// Outlines cell `(row, x from a to b)` in red, with `label` beside it on a white box.
fn mark_cell<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<
        'a,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    n: usize,
    row: usize,
    (a, b): (f64, f64),
    label: &str,
    xmax: f64,
) -> Result<()> {
    if row >= n {
        return Err(anyhow!("marked row {row}: the map has {n} rows"));
    }
    let (y0, y1) = ((n - 1 - row) as f64, (n - row) as f64);
    let red = RGBColor(230, 20, 20);
    chart.draw_series(std::iter::once(Rectangle::new([(a, y0), (b, y1)], red.stroke_width(3)))).map_err(pe)?;
    if label.is_empty() {
        return Ok(());
    }
    // beside the cell, on the side with more room; one row lower (or higher at the bottom)
    let right = 0.5 * (a + b) < 0.5 * xmax;
    let yl = if row + 1 < n { y0 - 0.5 } else { y1 + 0.5 };
    let (x, anchor) = if right { (b + 0.01 * xmax, HPos::Left) } else { (a - 0.01 * xmax, HPos::Right) };
    let style = TextStyle::from(("sans-serif", 15).into_font()).pos(Pos::new(anchor, VPos::Center));
    let area = chart.plotting_area();
    let (px, py) = area.map_coordinate(&(x, yl));
    let (tw, th) = area.estimate_text_size(label, &style).map_err(pe)?;
    let (bx0, bx1) = if right { (px - 3, px + tw as i32 + 3) } else { (px - tw as i32 - 3, px + 3) };
    let plain = area.strip_coord_spec();
    let (ox, oy) = plain.get_base_pixel();
    let rect = [(bx0 - ox, py - oy - th as i32 / 2 - 3), (bx1 - ox, py - oy + th as i32 / 2 + 3)];
    plain.draw(&Rectangle::new(rect, WHITE.mix(0.9).filled())).map_err(pe)?;
    plain.draw(&Rectangle::new(rect, red.stroke_width(1))).map_err(pe)?;
    plain.draw(&Text::new(label.to_string(), (px - ox, py - oy), style)).map_err(pe)?;
    Ok(())
}

/// A vertical colour bar from `lo` (bottom) to `hi`, with ticks and `label`.
fn colour_bar<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, label: &str, lo: f64, hi: f64) -> Result<()> {
    let mut chart = ChartBuilder::on(area)
        .margin(15)
        .margin_top(5)
        .margin_left(5)
        .x_label_area_size(45)
        .y_label_area_size(75)
        .build_cartesian_2d(0.0..1.0, lo..hi)
        .map_err(pe)?;
    let yfmt = tick_format(lo, hi);
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(label)
        .y_label_formatter(&yfmt)
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(pe)?;
    let steps = 100;
    chart
        .draw_series((0..steps).map(|i| {
            let (a, b) = (i as f64 / steps as f64, (i + 1) as f64 / steps as f64);
            Rectangle::new([(0.0, lo + a * (hi - lo)), (1.0, lo + b * (hi - lo))], colour(0.5 * (a + b)).filled())
        }))
        .map_err(pe)?;
    Ok(())
}

/// A dark-blue to yellow colour scale (viridis-like), `t` in [0, 1].
pub(crate) fn colour(t: f64) -> RGBColor {
    const STOPS: [(f64, [f64; 3]); 5] = [
        (0.0, [68.0, 1.0, 84.0]),
        (0.25, [59.0, 82.0, 139.0]),
        (0.5, [33.0, 145.0, 140.0]),
        (0.75, [94.0, 201.0, 98.0]),
        (1.0, [253.0, 231.0, 37.0]),
    ];
    let k = STOPS.iter().position(|s| s.0 >= t).unwrap_or(4).max(1);
    let (a, b) = (STOPS[k - 1], STOPS[k]);
    let u = ((t - a.0) / (b.0 - a.0)).clamp(0.0, 1.0);
    let c = |i: usize| (a.1[i] + u * (b.1[i] - a.1[i])).round() as u8;
    RGBColor(c(0), c(1), c(2))
}
