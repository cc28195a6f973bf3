//! Tests of the drawing and the helpers.

use super::*;
use crate::decimate::{min_max_decimate, pixel_columns};
use crate::ticks::{log_ticks, tick_format};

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
fn log_ticks_label_1_2_5_over_decades() {
    let wide = log_ticks(1e-9, 1e-7);
    assert_eq!([wide(&2e-8), wide(&5e-8), wide(&1e-7), wide(&7e-8)], ["2e-8", "5e-8", "1e-7", ""]);
    let narrow = log_ticks(2e-8, 6e-8);
    assert_eq!(narrow(&3e-8), "3e-8");
}

#[test]
fn tick_labels_have_the_digits_the_span_needs() {
    assert_eq!(tick_format(0.0, 600.0)(&50.0), "50");
    assert_eq!(tick_format(0.0, 0.2)(&0.05), "0.05");
    assert_eq!(tick_format(2.8e8, 3.2e8)(&3.0e8), "3.00e8");
}

/// A scratch directory for one test.
fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("spindle-plot-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn sine_figure<'a>(x: &'a [f64], y: &'a [f64]) -> Figure<'a> {
    Figure {
        title: "a <sine> & its marker",
        x_label: "t (s)",
        y_label: "y (m)",
        series: vec![Series { label: "sin", x, y }, Series { label: "sin/2", x, y }],
        markers: vec![(1.0, "1 s".into())],
        log_y: false,
        x_range: None,
    }
}

#[test]
fn svg_by_extension_with_escaped_text() {
    let dir = scratch("svg");
    let x: Vec<f64> = (0..200).map(|i| i as f64 * 0.01).collect();
    let y: Vec<f64> = x.iter().map(|v| (6.0 * v).sin()).collect();
    let p = dir.join("t.SVG");
    line_plot(&p, &sine_figure(&x, &y)).unwrap();
    let s = std::fs::read_to_string(&p).unwrap();
    assert!(s.starts_with("<svg") && s.trim_end().ends_with("</svg>"), "{}", &s[..80]);
    // the title's markup characters escaped, the labels as text elements
    assert!(s.contains("a &lt;sine&gt; &amp; its marker") || s.contains("a &lt;sine> &amp; its marker"));
    for t in ["t (s)", "y (m)", "1 s", "sin/2"] {
        assert!(s.contains(&format!("{t}\n</text>")), "no text element {t}");
    }
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1, "only the figure is left");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_names_and_failed_drawings_leave_no_file() {
    let dir = scratch("bad");
    let x = [0.0, 1.0];
    let y = [f64::NAN, f64::NAN];
    for (name, needle) in [("f.jpg", "unknown figure type `.jpg`"), ("f", "no file extension")] {
        let e = line_plot(&dir.join(name), &sine_figure(&x, &x)).unwrap_err().to_string();
        assert!(e.contains(name) && e.contains(needle), "{e}");
    }
    let e = line_plot(&dir.join("none/f.png"), &sine_figure(&x, &x)).unwrap_err().to_string();
    assert!(e.contains("does not exist"), "{e}");
    // nothing finite: an error during the drawing, in both formats, and no file left
    for name in ["nan.png", "nan.svg"] {
        let e = line_plot(&dir.join(name), &sine_figure(&x, &y)).unwrap_err().to_string();
        assert!(e.contains(name) && e.contains("nothing finite"), "{e}");
    }
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0, "a file was left");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn grid_and_heat_map_in_both_formats() {
    let dir = scratch("grid");
    let t: Vec<f64> = (0..2000).map(|i| i as f64 * 1e-3).collect();
    let (c, s): (Vec<f64>, Vec<f64>) = t.iter().map(|t| (40.0 * t).sin_cos()).unzip();
    let rows: Vec<(String, f64, Vec<f64>)> =
        (0..4).map(|k| (format!("{k}"), 100.0 / (1 << k) as f64, (0..1 << k).map(|j| j as f64).collect())).collect();
    for ext in ["png", "svg"] {
        let orbit = Figure { title: "orbit", x_label: "y (um)", y_label: "z (um)", ..sine_figure(&c, &s) };
        let trace = sine_figure(&t, &s);
        let p = dir.join(format!("g.{ext}"));
        grid_plot(&p, &[Panel::Lines(trace), Panel::Orbit(orbit)], 2).unwrap();
        let b = std::fs::read(&p).unwrap();
        let h = dir.join(format!("h.{ext}"));
        let map = HeatMap {
            title: "map",
            x_label: "f (Hz)",
            y_label: "level",
            value_label: "SK (-)",
            rows: &rows,
            mark: Some((3, 75.0, 87.5, "best".into())),
        };
        heat_map_with(&h, &map).unwrap();
        let hb = std::fs::read(&h).unwrap();
        if ext == "png" {
            // width and height from the IHDR chunk
            let dim = |b: &[u8]| {
                (u32::from_be_bytes(b[16..20].try_into().unwrap()), u32::from_be_bytes(b[20..24].try_into().unwrap()))
            };
            assert_eq!(dim(&b), (1400, 460));
            assert_eq!(dim(&hb), (1000, 600));
        } else {
            let (g, m) = (String::from_utf8(b).unwrap(), String::from_utf8(hb).unwrap());
            assert!(g.contains("width=\"1400\" height=\"460\"") && g.contains("z (um)"));
            assert!(m.contains("SK (-)") && m.contains("best"));
        }
    }
    // a mark outside the map is an error, not a panic
    let map = HeatMap {
        title: "m",
        x_label: "",
        y_label: "",
        value_label: "",
        rows: &rows,
        mark: Some((9, 0.0, 1.0, String::new())),
    };
    assert!(heat_map_with(&dir.join("bad.png"), &map).is_err());
    assert!(!dir.join("bad.png").exists());
    std::fs::remove_dir_all(&dir).ok();
}
