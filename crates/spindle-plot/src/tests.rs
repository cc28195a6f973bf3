//! Tests of the drawing and the helpers.

use super::*;
use crate::decimate::{min_max_decimate, pixel_columns};
use crate::ticks::tick_format;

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
