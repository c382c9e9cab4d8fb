//! Round tick values (steps of 1, 2 or 5 times a power of ten), sensible ranges for constant
//! data, and tick labels formatted by their step.

/// Tick positions over a range and the step between them.
#[derive(Clone, Debug, PartialEq)]
pub struct Ticks {
    pub step: f64,
    pub values: Vec<f64>,
}

/// The range to show for data spanning `lo..=hi`: itself when it has width, else a symmetric
/// pad around a constant (+-1 around 0, +-10 % of the value's power of ten otherwise), so a
/// constant series still gets an axis with ticks.
pub fn data_range(lo: f64, hi: f64) -> (f64, f64) {
    let (lo, hi) = if lo <= hi { (lo, hi) } else { (hi, lo) };
    if !(lo.is_finite() && hi.is_finite()) {
        return (-1.0, 1.0);
    }
    let scale = lo.abs().max(hi.abs());
    if hi - lo > 1e-12 * scale.max(f64::MIN_POSITIVE) && hi > lo {
        return (lo, hi);
    }
    let mid = 0.5 * (lo + hi);
    let pad = if mid == 0.0 {
        1.0
    } else {
        0.1 * 10f64.powf(mid.abs().log10().floor())
    };
    (mid - pad, mid + pad)
}

/// A 1-2-5 step giving at most `max_count` ticks over `lo..=hi` (at least 2 ticks whenever
/// the range allows).
pub fn nice_step(lo: f64, hi: f64, max_count: usize) -> f64 {
    let span = (hi - lo).abs();
    let max_count = max_count.max(2) as f64;
    let raw = span / (max_count - 1.0);
    let mag = 10f64.powf(raw.log10().floor());
    for m in [1.0, 2.0, 2.5, 5.0, 10.0] {
        let step = m * mag;
        let count = (hi / step).floor() - (lo / step).ceil() + 1.0;
        if count <= max_count {
            return step;
        }
    }
    10.0 * mag
}

/// Tick values: multiples of a 1-2-5 step inside `lo..=hi`.
pub fn ticks(lo: f64, hi: f64, max_count: usize) -> Ticks {
    let step = nice_step(lo, hi, max_count);
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    let values = (first..=last)
        .map(|k| {
            let v = k as f64 * step;
            if v.abs() < step * 1e-9 { 0.0 } else { v }
        })
        .collect();
    Ticks { step, values }
}

/// `lo..=hi` widened outward to the nearest multiples of a 1-2-5 step (MATLAB's auto limits).
pub fn nice_limits(lo: f64, hi: f64, max_count: usize) -> (f64, f64) {
    let (lo, hi) = data_range(lo, hi);
    let step = nice_step(lo, hi, max_count);
    (
        (lo / step + 1e-9).floor() * step,
        (hi / step - 1e-9).ceil() * step,
    )
}

/// Decimals needed to tell ticks `step` apart (0.25 needs 2, 0.5 needs 1, 20 needs 0).
pub fn decimals_for(step: f64) -> usize {
    let mut d = 0;
    while d < 12 {
        let scaled = step * 10f64.powi(d as i32);
        if (scaled - scaled.round()).abs() < 1e-6 * scaled.max(1.0) {
            break;
        }
        d += 1;
    }
    d
}

/// A tick label: fixed decimals chosen by the step, scientific notation for very large or
/// very small magnitudes, and never "-0".
pub fn format_tick(value: f64, step: f64) -> String {
    let v = if value.abs() < step * 1e-9 {
        0.0
    } else {
        value
    };
    let mag = v.abs();
    if v != 0.0 && (mag >= 1e6 || step < 1e-4) {
        // Digits enough to tell neighbours apart: mantissa decimals from step relative to value.
        let exp = mag.log10().floor();
        let rel = step / 10f64.powf(exp);
        let d = decimals_for((rel * 1e6).round() / 1e6).min(6);
        return format!("{v:.d$e}");
    }
    let d = decimals_for(step);
    let s = format!("{v:.d$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_range() {
        let t = ticks(0.0, 1.0, 7);
        assert_eq!(t.step, 0.2);
        assert_eq!(t.values.len(), 6);
        let labels: Vec<String> = t.values.iter().map(|&v| format_tick(v, t.step)).collect();
        assert_eq!(labels, ["0.0", "0.2", "0.4", "0.6", "0.8", "1.0"]);
        assert_eq!(ticks(0.0, 1.0, 11).step, 0.1);
    }

    #[test]
    fn small_signed_range() {
        let t = ticks(-0.003, 0.002, 7);
        assert_eq!(t.step, 0.001);
        let labels: Vec<String> = t.values.iter().map(|&v| format_tick(v, t.step)).collect();
        assert_eq!(
            labels,
            ["-0.003", "-0.002", "-0.001", "0.000", "0.001", "0.002"]
        );
    }

    #[test]
    fn large_offset_range() {
        let t = ticks(1e5, 1e5 + 3.0, 7);
        assert_eq!(t.step, 0.5);
        assert_eq!(t.values.first().copied(), Some(1e5));
        assert_eq!(t.values.last().copied(), Some(1e5 + 3.0));
        // Labels differ from each other although the range is tiny next to the values.
        let labels: Vec<String> = t.values.iter().map(|&v| format_tick(v, t.step)).collect();
        assert_eq!(labels[0], "100000.0");
        assert_eq!(labels[1], "100000.5");
        let mut dedup = labels.clone();
        dedup.dedup();
        assert_eq!(dedup.len(), labels.len());
    }

    #[test]
    fn constant_series_gets_a_range() {
        assert_eq!(data_range(0.0, 0.0), (-1.0, 1.0));
        let (lo, hi) = data_range(5.0, 5.0);
        assert!((lo - 4.9).abs() < 1e-12 && (hi - 5.1).abs() < 1e-12);
        let (lo, hi) = data_range(1e5, 1e5);
        assert!(lo < 1e5 && hi > 1e5);
        assert!(ticks(lo, hi, 7).values.len() >= 3);
        assert_eq!(nice_limits(0.0, 0.0, 7), (-1.0, 1.0));
    }

    #[test]
    fn limits_snap_outward_to_steps() {
        assert_eq!(nice_limits(0.13, 2.71, 7), (0.0, 3.0));
        assert_eq!(nice_limits(-0.9, 2.2, 7), (-1.0, 2.5));
    }

    #[test]
    fn labels_never_negative_zero_and_go_scientific_at_extremes() {
        assert_eq!(format_tick(-1e-17, 0.1), "0.0");
        assert_eq!(format_tick(2e6, 5e5), "2.0e6");
        assert_eq!(format_tick(3e-6, 1e-6), "3e-6");
        assert_eq!(format_tick(20.0, 5.0), "20");
        assert_eq!(format_tick(0.75, 0.25), "0.75");
    }
}
