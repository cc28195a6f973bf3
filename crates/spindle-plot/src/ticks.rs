//! Tick labels.

/// Tick labels with as many digits as the axis span needs: `50`, `0.25`, `3.2e8`.
pub(crate) fn tick_format(lo: f64, hi: f64) -> impl Fn(&f64) -> String {
    let big = lo.abs().max(hi.abs());
    let span = (hi - lo).abs().max(big * 1e-12).max(f64::MIN_POSITIVE);
    let sci = !(1e-2..1e5).contains(&big);
    // ~5-10 ticks: one significant digit of the tick step, plus one
    let step_exp = (span / 8.0).log10().floor();
    let decimals = (-step_exp).max(0.0) as usize;
    let mantissa = ((big.log10().floor() - step_exp).max(0.0) as usize).min(6);
    move |v: &f64| {
        // a tick at zero computed as a difference of large numbers prints as zero
        if *v == 0.0 || v.abs() < 1e-9 * span {
            "0".to_string()
        } else if sci {
            format!("{v:.mantissa$e}")
        } else {
            format!("{v:.decimals$}")
        }
    }
}

/// A tick label of a logarithmic axis: two significant digits in scientific notation
/// (`2e-8`, `5.5e-8`).
pub(crate) fn log_tick(v: &f64) -> String {
    let s = format!("{v:.1e}");
    match s.split_once('e') {
        Some((m, e)) => format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.')),
        None => s,
    }
}

/// The tick labels of a logarithmic axis over `[lo, hi]`: on an axis of more than about
/// a decade only the mantissas 1, 2 and 5 are labelled (the ticks 6e-8 to 9e-8 sit a
/// few pixels apart near the top of a decade and their labels would overlap); on a
/// shorter one every tick is.
pub(crate) fn log_ticks(lo: f64, hi: f64) -> impl Fn(&f64) -> String {
    let sparse = (hi / lo).log10() > 0.8;
    move |v: &f64| {
        let label = log_tick(v);
        let mantissa = label.split_once('e').map_or(label.as_str(), |(m, _)| m);
        if !sparse || ["1", "2", "5"].contains(&mantissa) { label } else { String::new() }
    }
}
