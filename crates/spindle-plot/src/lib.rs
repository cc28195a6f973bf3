//! PNG line plots for the validation report (plotters, bitmap backend, the DejaVu Sans
//! font shipped in `fonts/` of this crate, so no system font configuration is needed).

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;

/// A figure that could not be drawn or written: what and why.
#[derive(Debug, thiserror::Error)]
#[error("plot: {0}")]
pub struct PlotError(pub String);

/// Result of the plotting functions.
pub type Result<T> = std::result::Result<T, PlotError>;

macro_rules! anyhow {
    ($($t:tt)*) => { PlotError(format!($($t)*)) };
}

static FONT: Once = Once::new();

fn register_font() {
    FONT.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../fonts/DejaVuSans.ttf");
        // a shipped, valid TTF: failure would be a packaging error caught by the first plot
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, bytes);
    });
}

/// One curve.
pub struct Series<'a> {
    /// Legend entry.
    pub label: &'a str,
    /// Abscissae, in the unit of the figure's x label.
    pub x: &'a [f64],
    /// Ordinates, same length as `x`.
    pub y: &'a [f64],
}

/// A figure: title, axis labels, curves, optional vertical marker lines (x, label).
pub struct Figure<'a> {
    /// Title (shrunk to fit the width).
    pub title: &'a str,
    /// x-axis label, with its unit.
    pub x_label: &'a str,
    /// y-axis label, with its unit.
    pub y_label: &'a str,
    /// Curves.
    pub series: Vec<Series<'a>>,
    /// Vertical marker lines: position (x unit) and label.
    pub markers: Vec<(f64, String)>,
    /// Logarithmic y axis (non-positive values are left out).
    pub log_y: bool,
    /// Shown x range; default the data's.
    pub x_range: Option<(f64, f64)>,
}

const COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

/// Draws `fig` into a 1000 x 600 PNG at `path` (written to a temporary file first, then
/// renamed, so that no half-written figure is left behind).
pub fn line_plot(path: &Path, fig: &Figure) -> Result<()> {
    stacked_plot(path, std::slice::from_ref(fig))
}

/// Draws `figs` one above the other (each 1000 x 420, or 600 for a single one) into one
/// PNG at `path`, e.g. an FRF's magnitude over its phase; written like [`line_plot`].
pub fn stacked_plot(path: &Path, figs: &[Figure]) -> Result<()> {
    register_font();
    if figs.is_empty() {
        return Err(anyhow!("{}: no figure to draw", path.display()));
    }
    let h = if figs.len() == 1 { 600 } else { 420 * figs.len() as u32 };
    let tmp = path.with_extension("partial.png");
    let drawn = (|| -> Result<()> {
        let root = BitMapBackend::new(&tmp, (1000, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| anyhow!("{e:?}"))?;
        for (area, fig) in root.split_evenly((figs.len(), 1)).iter().zip(figs) {
            draw_figure(area, fig)?;
        }
        root.present().map_err(|e| anyhow!("{e:?}"))
    })();
    if let Err(e) = drawn {
        let _ = std::fs::remove_file(&tmp);
        return Err(e);
    }
    std::fs::rename(&tmp, path).map_err(|e| anyhow!("renaming {} to {}: {e}", tmp.display(), path.display()))?;
    Ok(())
}

/// The data range of a figure: `(x0, x1, y0, y1)`, finite, with `x1 > x0`, `y1 > y0`.
fn data_range(fig: &Figure) -> Result<(f64, f64, f64, f64)> {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for s in &fig.series {
        for (&x, &y) in s.x.iter().zip(s.y) {
            if let Some((a, b)) = fig.x_range
                && (x < a || x > b)
            {
                continue;
            }
            if !(x.is_finite() && y.is_finite()) || (fig.log_y && y <= 0.0) {
                continue;
            }
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    }
    if let Some((a, b)) = fig.x_range {
        x0 = a;
        x1 = b;
    }
    if !(x0.is_finite() && x1 > x0 && y0.is_finite() && y1.is_finite()) {
        return Err(anyhow!("{}: nothing finite to plot", fig.title));
    }
    if y1 <= y0 {
        y1 = y0 + 1.0;
    }
    Ok((x0, x1, y0, y1))
}

/// Draws one figure on a drawing area.
fn draw_figure<DB: DrawingBackend>(root: &DrawingArea<DB, plotters::coord::Shift>, fig: &Figure) -> Result<()> {
    let (x0, x1, y0, y1) = data_range(fig)?;
    let mut b = ChartBuilder::on(root);
    // a long title gets a smaller font rather than being clipped
    let title_size = (1700.0 / fig.title.chars().count().max(1) as f64).clamp(13.0, 22.0) as u32;
    b.caption(fig.title, ("sans-serif", title_size)).margin(15).x_label_area_size(45).y_label_area_size(95);
    let pad = 0.05 * (y1 - y0);
    // headroom above the data for the marker labels, so that no peak hides them
    let head = if fig.markers.is_empty() { pad } else { 0.2 * (y1 - y0) };
    // a quantity that is never negative (an amplitude) gets no axis below zero
    let floor = if y0 >= 0.0 { (y0 - pad).max(0.0) } else { y0 - pad };
    if fig.log_y {
        let mut chart =
            b.build_cartesian_2d(x0..x1, (y0 * 0.8..y1 * 1.25).log_scale()).map_err(|e| anyhow!("{e:?}"))?;
        let xfmt = tick_format(x0, x1);
        chart
            .configure_mesh()
            .x_desc(fig.x_label)
            .y_desc(fig.y_label)
            .x_label_formatter(&xfmt)
            .y_label_formatter(&log_tick)
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|e| anyhow!("{e:?}"))?;
        draw_series(&mut chart, fig, y0 * 0.8, y1 * 1.25, x1 - x0)
    } else {
        let mut chart = b.build_cartesian_2d(x0..x1, floor..(y1 + head)).map_err(|e| anyhow!("{e:?}"))?;
        let yfmt = tick_format(y0, y1);
        let xfmt = tick_format(x0, x1);
        chart
            .configure_mesh()
            .x_desc(fig.x_label)
            .y_desc(fig.y_label)
            .y_label_formatter(&yfmt)
            .x_label_formatter(&xfmt)
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|e| anyhow!("{e:?}"))?;
        draw_series(&mut chart, fig, floor, y1 + head, x1 - x0)
    }
}

fn draw_series<'a, DB, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    fig: &Figure,
    ylo: f64,
    yhi: f64,
    xspan: f64,
) -> Result<()>
where
    DB: DrawingBackend + 'a,
    X: plotters::coord::ranged1d::Ranged<ValueType = f64>,
    Y: plotters::coord::ranged1d::Ranged<ValueType = f64>,
{
    // in x order, so that neighbours get different label rows
    let mut markers: Vec<&(f64, String)> = fig.markers.iter().collect();
    markers.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (k, (x, label)) in markers.into_iter().enumerate() {
        let c = RGBColor(150, 150, 150);
        chart
            .draw_series(LineSeries::new(vec![(*x, ylo), (*x, yhi)], c.stroke_width(1)))
            .map_err(|e| anyhow!("{e:?}"))?;
        // labels in the headroom, staggered over three rows, just right of their line
        let y_text = yhi - (yhi - ylo) * (0.01 + 0.045 * (k % 3) as f64);
        chart
            .draw_series(std::iter::once(Text::new(
                label.clone(),
                (*x + 0.004 * xspan, y_text),
                ("sans-serif", 13).into_font(),
            )))
            .map_err(|e| anyhow!("{e:?}"))?;
    }
    for (k, s) in fig.series.iter().enumerate() {
        let color = COLORS[k % COLORS.len()];
        let pts: Vec<(f64, f64)> =
            s.x.iter()
                .zip(s.y)
                .filter(|(x, y)| {
                    x.is_finite()
                        && y.is_finite()
                        && (!fig.log_y || **y > 0.0)
                        && fig.x_range.is_none_or(|(a, b)| **x >= a && **x <= b)
                })
                .map(|(x, y)| (*x, *y))
                .collect();
        // A dense trace (about a point per pixel column or more, x increasing) is drawn
        // as one vertical segment per pixel column, from its minimum to its maximum,
        // each extended to meet its neighbours: continuous, every peak kept, and only
        // exactly vertical segments, which plotters rasterises without the overshoot it
        // gives steep slanted ones (spikes past the data). An orbit (x not monotone) or
        // a sparse curve is drawn as a polyline.
        let dense = pts.len() > 900 && pts.windows(2).all(|p| p[0].0 <= p[1].0);
        if dense {
            let cols = pixel_columns(&pts, 900);
            chart
                .draw_series(
                    cols.into_iter().map(|(x, lo, hi)| PathElement::new(vec![(x, lo), (x, hi)], color.stroke_width(1))),
                )
                .map_err(|e| anyhow!("{e:?}"))?
                .label(s.label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
        } else {
            chart
                .draw_series(LineSeries::new(pts, color.stroke_width(2)))
                .map_err(|e| anyhow!("{e:?}"))?
                .label(s.label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
        }
    }
    if fig.series.len() > 1 {
        chart
            .configure_series_labels()
            .position(legend_position(fig, ylo, yhi))
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(|e| anyhow!("{e:?}"))?;
    }
    Ok(())
}

/// A kurtogram-style map: one row per level (`(label, cell width in x units, values)`,
/// cell `i` spanning `[i, i+1] * width`), coloured from dark (0) to yellow (the
/// largest value), with a colour bar's end values in the title line.
pub fn heat_map(path: &Path, title: &str, x_label: &str, rows: &[(String, f64, Vec<f64>)]) -> Result<()> {
    register_font();
    let vmax = rows.iter().flat_map(|r| r.2.iter().copied()).filter(|v| v.is_finite()).fold(0.0, f64::max);
    let xmax = rows.iter().map(|r| r.1 * r.2.len() as f64).fold(0.0, f64::max);
    if !(vmax > 0.0 && xmax > 0.0) {
        return Err(anyhow!("{title}: nothing to draw"));
    }
    let tmp = path.with_extension("partial.png");
    {
        let root = BitMapBackend::new(&tmp, (1000, 600)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| anyhow!("{e:?}"))?;
        let caption = format!("{title} (colour: 0 dark .. {vmax:.2} yellow)");
        let size = (1700.0 / caption.chars().count().max(1) as f64).clamp(13.0, 22.0) as u32;
        let n = rows.len();
        let mut chart = ChartBuilder::on(&root)
            .caption(caption, ("sans-serif", size))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..xmax, 0.0..n as f64)
            .map_err(|e| anyhow!("{e:?}"))?;
        let labels: Vec<String> = rows.iter().map(|r| r.0.clone()).collect();
        let xfmt = tick_format(0.0, xmax);
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(x_label)
            .y_desc("level")
            .x_label_formatter(&xfmt)
            .y_labels(n.min(30))
            .y_label_formatter(&|v: &f64| {
                let i = (n as f64 - v - 0.5).round();
                if (0.0..n as f64).contains(&i) { labels[i as usize].clone() } else { String::new() }
            })
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(|e| anyhow!("{e:?}"))?;
        for (i, (_, w, vals)) in rows.iter().enumerate() {
            // level 0 at the top
            let (y0, y1) = ((n - 1 - i) as f64, (n - i) as f64);
            chart
                .draw_series(vals.iter().enumerate().map(|(j, v)| {
                    let c = colour((v / vmax).clamp(0.0, 1.0));
                    Rectangle::new([(j as f64 * w, y0), ((j + 1) as f64 * w, y1)], c.filled())
                }))
                .map_err(|e| anyhow!("{e:?}"))?;
        }
        root.present().map_err(|e| anyhow!("{e:?}"))?;
    }
    std::fs::rename(&tmp, path).map_err(|e| anyhow!("renaming {} to {}: {e}", tmp.display(), path.display()))?;
    Ok(())
}

/// A dark-blue to yellow colour scale (viridis-like), `t` in [0, 1].
fn colour(t: f64) -> RGBColor {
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

/// Tick labels with as many digits as the axis span needs: `50`, `0.25`, `3.2e8`.
fn tick_format(lo: f64, hi: f64) -> impl Fn(&f64) -> String {
    let big = lo.abs().max(hi.abs());
    let span = (hi - lo).abs().max(big * 1e-12).max(f64::MIN_POSITIVE);
    let sci = !(1e-2..1e5).contains(&big);
    // ~5-10 ticks: one significant digit of the tick step, plus one
    let step_exp = (span / 8.0).log10().floor();
    let decimals = (-step_exp).max(0.0) as usize;
    let mantissa = ((big.log10().floor() - step_exp).max(0.0) as usize).min(6);
    move |v: &f64| {
        if *v == 0.0 {
            "0".to_string()
        } else if sci {
            format!("{v:.mantissa$e}")
        } else {
            format!("{v:.decimals$}")
        }
    }
}

/// The points of `pts` (sorted by x) reduced to the first, smallest, largest and last of
/// each of `columns` equal x-intervals, in x order.
/// A tick label of a logarithmic axis: two significant digits in scientific notation
/// (`2e-8`, `5.5e-8`).
fn log_tick(v: &f64) -> String {
    let s = format!("{v:.1e}");
    match s.split_once('e') {
        Some((m, e)) => format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.')),
        None => s,
    }
}

/// The legend's place: the corner (or side middle) whose box holds the fewest data
/// points. The box is about 30 % of the width and 4 % of the height per entry.
fn legend_position(fig: &Figure, ylo: f64, yhi: f64) -> SeriesLabelPosition {
    let xs = fig.series.iter().flat_map(|s| s.x.iter().copied()).filter(|x| x.is_finite());
    let (x0, x1) =
        fig.x_range.unwrap_or_else(|| xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x))));
    let ty = |y: f64| {
        if fig.log_y {
            (y.max(f64::MIN_POSITIVE).ln() - ylo.ln()) / (yhi.ln() - ylo.ln())
        } else {
            (y - ylo) / (yhi - ylo)
        }
    };
    let h = (0.04 * fig.series.len() as f64 + 0.03).min(0.9);
    // (position, x from, x to, y from, y to) in axes fractions
    let boxes = [
        (SeriesLabelPosition::UpperRight, 0.7, 1.0, 1.0 - h, 1.0),
        (SeriesLabelPosition::UpperLeft, 0.0, 0.3, 1.0 - h, 1.0),
        (SeriesLabelPosition::LowerRight, 0.7, 1.0, 0.0, h),
        (SeriesLabelPosition::LowerLeft, 0.0, 0.3, 0.0, h),
        (SeriesLabelPosition::MiddleRight, 0.7, 1.0, 0.5 - h / 2.0, 0.5 + h / 2.0),
        (SeriesLabelPosition::MiddleLeft, 0.0, 0.3, 0.5 - h / 2.0, 0.5 + h / 2.0),
    ];
    let mut best = (usize::MAX, SeriesLabelPosition::UpperRight);
    for (pos, bx0, bx1, by0, by1) in boxes {
        let n = fig
            .series
            .iter()
            .flat_map(|s| s.x.iter().zip(s.y))
            .filter(|(x, y)| {
                let (u, v) = ((**x - x0) / (x1 - x0), ty(**y));
                u >= bx0 && u <= bx1 && v >= by0 && v <= by1
            })
            .count();
        if n < best.0 {
            best = (n, pos);
        }
    }
    best.1
}

/// The trace `pts` (x increasing) as `columns` pixel columns: `(x, lo, hi)` with the
/// column's extremes, each range extended to the previous column's last value so that
/// consecutive segments join.
fn pixel_columns(pts: &[(f64, f64)], columns: usize) -> Vec<(f64, f64, f64)> {
    let dec = min_max_decimate(pts, columns);
    let (x0, x1) = (pts[0].0, pts[pts.len() - 1].0);
    let w = (x1 - x0) / columns as f64;
    let col = |x: f64| if w > 0.0 { ((x - x0) / w).floor().min(columns as f64 - 1.0) } else { 0.0 };
    let mut out: Vec<(f64, f64, f64)> = Vec::with_capacity(columns);
    let mut last: Option<(f64, f64)> = None; // (column, last y)
    for &(x, y) in &dec {
        let c = col(x);
        match out.last_mut() {
            Some(o) if last.is_some_and(|(lc, _)| lc == c) => {
                o.1 = o.1.min(y);
                o.2 = o.2.max(y);
            }
            _ => {
                let xc = x0 + (c + 0.5) * w;
                let prev = last.map_or(y, |(_, ly)| ly);
                out.push((if w > 0.0 { xc } else { x }, y.min(prev), y.max(prev)));
            }
        }
        last = Some((c, y));
    }
    out
}

fn min_max_decimate(pts: &[(f64, f64)], columns: usize) -> Vec<(f64, f64)> {
    let (x0, x1) = (pts[0].0, pts[pts.len() - 1].0);
    let w = (x1 - x0) / columns as f64;
    let mut out = Vec::with_capacity(4 * columns);
    let mut i = 0;
    while i < pts.len() {
        let c = if w > 0.0 { ((pts[i].0 - x0) / w).floor() } else { 0.0 };
        let mut j = i;
        let (mut lo, mut hi) = (i, i);
        while j < pts.len() && (w <= 0.0 || ((pts[j].0 - x0) / w).floor() == c) {
            if pts[j].1 < pts[lo].1 {
                lo = j;
            }
            if pts[j].1 > pts[hi].1 {
                hi = j;
            }
            j += 1;
        }
        let mut idx = [i, lo, hi, j - 1];
        idx.sort_unstable();
        for (n, &k) in idx.iter().enumerate() {
            if n == 0 || k != idx[n - 1] {
                out.push(pts[k]);
            }
        }
        i = j;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_a_png() {
        let dir = std::env::temp_dir().join(format!("xtask-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let x: Vec<f64> = (0..200).map(|i| i as f64 * 0.01).collect();
        let y: Vec<f64> = x.iter().map(|v| (6.0 * v).sin()).collect();
        let p = dir.join("t.png");
        line_plot(
            &p,
            &Figure {
                title: "sine",
                x_label: "t (s)",
                y_label: "y",
                series: vec![Series { label: "sin", x: &x, y: &y }],
                markers: vec![(1.0, "1 s".into())],
                log_y: false,
                x_range: None,
            },
        )
        .unwrap();
        let bytes = std::fs::read(&p).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        assert!(bytes.len() > 5000, "a 1000x600 plot with text is several kB");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn decimation_keeps_every_extreme_in_order() {
        let pts: Vec<(f64, f64)> = (0..10_000).map(|i| (i as f64, ((i * 7919) % 1000) as f64)).collect();
        let d = min_max_decimate(&pts, 100);
        assert!(d.len() <= 400 && d.len() >= 100);
        assert!(d.windows(2).all(|p| p[0].0 < p[1].0));
        let max = |v: &[(f64, f64)]| v.iter().map(|p| p.1).fold(f64::MIN, f64::max);
        assert_eq!(max(&d), max(&pts));
        assert_eq!(d[0], pts[0]);
        assert_eq!(*d.last().unwrap(), *pts.last().unwrap());
    }

    #[test]
    fn pixel_columns_join_and_keep_the_extremes() {
        // a flat trace with one-sample spikes up and down: every spike is kept and the
        // drawn range never leaves [min, max] of the data (no overshoot)
        let pts: Vec<(f64, f64)> = (0..5000)
            .map(|i| {
                (
                    i as f64,
                    if i % 97 == 0 {
                        5.0
                    } else if i % 89 == 0 {
                        -3.0
                    } else {
                        0.1
                    },
                )
            })
            .collect();
        let c = pixel_columns(&pts, 300);
        assert!(c.len() <= 300);
        assert!(c.iter().all(|&(_, lo, hi)| lo >= -3.0 && hi <= 5.0 && lo <= hi));
        assert_eq!(c.iter().map(|p| p.2).fold(f64::MIN, f64::max), 5.0);
        assert_eq!(c.iter().map(|p| p.1).fold(f64::MAX, f64::min), -3.0);
        // consecutive columns overlap: a continuous trace
        assert!(c.windows(2).all(|w| w[1].1 <= w[0].2 && w[1].2 >= w[0].1), "columns do not join");
    }

    #[test]
    fn tick_labels_have_the_digits_the_span_needs() {
        assert_eq!(tick_format(0.0, 600.0)(&50.0), "50");
        assert_eq!(tick_format(0.0, 0.2)(&0.05), "0.05");
        assert_eq!(tick_format(2.8e8, 3.2e8)(&3.0e8), "3.00e8");
    }
}
