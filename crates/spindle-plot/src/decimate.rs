//! Dense traces reduced to what a pixel column shows.

/// The trace `pts` (x increasing) as `columns` pixel columns: `(x, lo, hi)` with the
/// column's extremes, each range extended to the previous column's last value so that
/// consecutive segments join.
pub(crate) fn pixel_columns(pts: &[(f64, f64)], columns: usize) -> Vec<(f64, f64, f64)> {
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

/// The points of `pts` (sorted by x) reduced to the first, smallest, largest and last of
/// each of `columns` equal x-intervals, in x order.
pub(crate) fn min_max_decimate(pts: &[(f64, f64)], columns: usize) -> Vec<(f64, f64)> {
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
