//! Line plots, panel grids and heat maps for spindle-dynamics, as PNG or SVG (plotters;
//! the DejaVu Sans font shipped in `fonts/` of this crate lays the text out, so no system
//! font configuration is needed; an SVG carries its text as `<text>` elements).
//!
//! The format follows the file extension (`.png` or `.svg`, [`check_path`]); every
//! figure is drawn to a temporary file in the target's directory and renamed, so that
//! an error leaves no half-written figure behind.
//!
//! Layout rules shared by every figure: dense traces are drawn as continuous min/max
//! pixel columns (every peak kept), tick labels carry the digits their span needs,
//! marker labels are set in rows in the headroom above the data so that they do not
//! overlap one another, and a legend sits in the corner of the axes where it covers no
//! data and no marker label, or outside the axes to the right when every corner would.

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;

mod chart;
mod decimate;
mod heat;
mod legend;
mod render;
mod ticks;

pub use render::{Format, check_path};

/// A figure that could not be drawn or written: what and why.
#[derive(Debug, thiserror::Error)]
#[error("plot: {0}")]
pub struct PlotError(pub String);

/// Result of the plotting functions.
pub type Result<T> = std::result::Result<T, PlotError>;

macro_rules! anyhow {
    ($($t:tt)*) => { $crate::PlotError(format!($($t)*)) };
}
pub(crate) use anyhow;

/// A plotters error as a [`PlotError`].
pub(crate) fn pe<E: std::fmt::Debug>(e: E) -> PlotError {
    PlotError(format!("{e:?}"))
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
    /// Vertical marker lines: position (x unit) and label (an empty label draws the
    /// line only; a label that finds no free row in the headroom is left out).
    pub markers: Vec<(f64, String)>,
    /// Logarithmic y axis (non-positive values are left out).
    pub log_y: bool,
    /// Shown x range; default the data's.
    pub x_range: Option<(f64, f64)>,
}

impl<'a> Figure<'a> {
    /// A figure of `series` on linear axes over the data's x range, without markers;
    /// the other fields can be set with struct update syntax
    /// (`Figure { log_y: true, ..Figure::new(..) }`).
    pub fn new(title: &'a str, x_label: &'a str, y_label: &'a str, series: Vec<Series<'a>>) -> Figure<'a> {
        Figure { title, x_label, y_label, series, markers: Vec::new(), log_y: false, x_range: None }
    }
}

/// One panel of a [`grid_plot`].
pub enum Panel<'a> {
    /// Curves against x, as in [`line_plot`].
    Lines(Figure<'a>),
    /// An x-y trajectory (an orbit) with equal scales on both axes, so that a circle
    /// looks round; the axis labels should then carry the same unit.
    Orbit(Figure<'a>),
}

/// A map of cells in rows (a kurtogram), for [`heat_map_with`].
pub struct HeatMap<'a> {
    /// Title.
    pub title: &'a str,
    /// x-axis label, with its unit.
    pub x_label: &'a str,
    /// y-axis label (what a row is).
    pub y_label: &'a str,
    /// Label of the colour bar: the quantity and its unit.
    pub value_label: &'a str,
    /// Rows from the top: `(label, cell width in x units, values)`, cell `i` spanning
    /// `[i, i+1] * width`.
    pub rows: &'a [(String, f64, Vec<f64>)],
    /// A cell to outline, with a label: `(row, x from, x to, label)`.
    pub mark: Option<(usize, f64, f64, String)>,
}

/// Series colours (the first six of the validation report, then four more), cycled.
pub(crate) const COLORS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(188, 189, 34),
    RGBColor(0, 0, 0),
];

/// Draws `fig` into a 1000 x 600 figure at `path` (`.png` or `.svg`, written to a
/// temporary file first, then renamed, so that no half-written figure is left behind).
pub fn line_plot(path: &Path, fig: &Figure) -> Result<()> {
    stacked_plot(path, std::slice::from_ref(fig))
}

/// Draws `figs` one above the other (each 1000 x 420, or 600 for a single one) into one
/// figure at `path`, e.g. an FRF's magnitude over its phase; written like [`line_plot`].
pub fn stacked_plot(path: &Path, figs: &[Figure]) -> Result<()> {
    if figs.is_empty() {
        return Err(anyhow!("{}: no figure to draw", path.display()));
    }
    let h = if figs.len() == 1 { 600 } else { 420 * figs.len() as u32 };
    render::render!(path, (1000, h), |root| {
        for (area, fig) in root.split_evenly((figs.len(), 1)).iter().zip(figs) {
            chart::draw_figure(area, fig, false)?;
        }
        Ok(())
    })
}

/// Draws `panels` in a grid of `columns` columns (row by row, each panel 700 x 460)
/// into one figure at `path`; written like [`line_plot`].
pub fn grid_plot(path: &Path, panels: &[Panel], columns: usize) -> Result<()> {
    if panels.is_empty() || columns == 0 {
        return Err(anyhow!("{}: no panel to draw (or no column)", path.display()));
    }
    let columns = columns.min(panels.len());
    let rows = panels.len().div_ceil(columns);
    render::render!(path, (700 * columns as u32, 460 * rows as u32), |root| {
        for (area, panel) in root.split_evenly((rows, columns)).iter().zip(panels) {
            match panel {
                Panel::Lines(f) => chart::draw_figure(area, f, false)?,
                Panel::Orbit(f) => chart::draw_figure(area, f, true)?,
            }
        }
        Ok(())
    })
}

/// A kurtogram-style map: one row per level (`(label, cell width in x units, values)`,
/// cell `i` spanning `[i, i+1] * width`), coloured from dark (0) to yellow (the
/// largest value), with a colour bar; written like [`line_plot`].
pub fn heat_map(path: &Path, title: &str, x_label: &str, rows: &[(String, f64, Vec<f64>)]) -> Result<()> {
    heat_map_with(path, &HeatMap { title, x_label, y_label: "level", value_label: "value", rows, mark: None })
}

/// [`heat_map`] with the axis and colour-bar labels given and a cell outlined.
pub fn heat_map_with(path: &Path, map: &HeatMap) -> Result<()> {
    render::render!(path, (1000, 600), |root| { heat::draw(&root, map) })
}

#[cfg(test)]
mod tests;
