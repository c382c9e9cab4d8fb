//! Fewer points, same picture: long series are cut down to what the pixel grid can show while
//! every local extreme survives, so a million-step run plots like its full data.

/// Indices of the points to keep from a series whose x increases (time series), for a plot
/// `columns` pixels wide spanning `x0..x1`: per pixel column the first, lowest, highest and
/// last points (the M4 rule), in their original order. Series shorter than four points per
/// column are returned whole.
pub fn by_columns(x: &[f64], y: &[f64], x0: f64, x1: f64, columns: usize) -> Vec<usize> {
    let n = x.len().min(y.len());
    if n <= 4 * columns.max(1) || x1 <= x0 {
        return (0..n).collect();
    }
    let scale = columns as f64 / (x1 - x0);
    let mut keep = Vec::with_capacity(4 * columns + 2);
    let mut i = 0;
    while i < n {
        let col = ((x[i] - x0) * scale).floor();
        let start = i;
        let (mut lo, mut hi) = (i, i);
        while i < n && ((x[i] - x0) * scale).floor() == col {
            if y[i] < y[lo] {
                lo = i;
            }
            if y[i] > y[hi] {
                hi = i;
            }
            i += 1;
        }
        let end = i - 1;
        let mut group = [start, lo, hi, end];
        group.sort_unstable();
        for g in group {
            if keep.last() != Some(&g) {
                keep.push(g);
            }
        }
    }
    keep
}

/// Indices of points of a curve in pixels (any shape) that are at least `tol` px from the last
/// kept one; the last point is always kept.
pub fn by_distance(px: &[[f32; 2]], tol: f32) -> Vec<usize> {
    let mut keep: Vec<usize> = Vec::new();
    for (i, p) in px.iter().enumerate() {
        match keep.last() {
            Some(&j) if (p[0] - px[j][0]).hypot(p[1] - px[j][1]) < tol => {}
            _ => keep.push(i),
        }
    }
    if let (Some(&last), n) = (keep.last(), px.len())
        && n > 0
        && last != n - 1
    {
        keep.push(n - 1);
    }
    keep
}

/// Series up to this many points are kept whole by [`thin`].
pub const THIN_ABOVE: usize = 1 << 16;

/// Most points [`by_distance_capped`] keeps: a polyline's geometry stays far below every
/// adapter's buffer limits however long the run.
pub const MAX_CURVE_POINTS: usize = 1 << 16;

/// Points of a long series worth keeping before any layout exists, so a figure of a
/// million-step run holds tens of thousands of points, not millions (memory stays bounded).
/// Series of up to [`THIN_ABOVE`] points are kept whole; a series over increasing x keeps each
/// of `THIN_ABOVE / 4` columns' first, lowest, highest and last points (finer than any plot's
/// pixels, so the drawn picture is the same); any other curve keeps points at least 1 / 65536
/// of its extent's diagonal apart, capped at [`MAX_CURVE_POINTS`].
pub fn thin(x: &[f64], y: &[f64]) -> Vec<usize> {
    let n = x.len().min(y.len());
    if n <= THIN_ABOVE {
        return (0..n).collect();
    }
    let finite = |i: &usize| x[*i].is_finite() && y[*i].is_finite();
    if x[..n].windows(2).all(|w| w[0] <= w[1]) && x[0].is_finite() && x[n - 1].is_finite() {
        return by_columns(x, y, x[0], x[n - 1], THIN_ABOVE / 4);
    }
    let pts: Vec<usize> = (0..n).filter(finite).collect();
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &i in &pts {
        (x0, x1, y0, y1) = (x0.min(x[i]), x1.max(x[i]), y0.min(y[i]), y1.max(y[i]));
    }
    let diag = (x1 - x0).hypot(y1 - y0);
    if pts.is_empty() || diag.is_nan() || diag <= 0.0 {
        return pts.into_iter().take(1).collect();
    }
    // Kept points, as data-unit distances scaled so the extent is 65536 "pixels" across.
    let scale = 65536.0 / diag;
    let px: Vec<[f32; 2]> = pts
        .iter()
        .map(|&i| [((x[i] - x0) * scale) as f32, ((y[i] - y0) * scale) as f32])
        .collect();
    by_distance_capped(&px, 1.0)
        .into_iter()
        .map(|k| pts[k])
        .collect()
}

/// [`by_distance`] with the tolerance doubled until at most [`MAX_CURVE_POINTS`] points remain
/// (a path that revisits the same pixels many times would otherwise keep millions).
pub fn by_distance_capped(px: &[[f32; 2]], tol: f32) -> Vec<usize> {
    let mut tol = tol;
    loop {
        let keep = by_distance(px, tol);
        if keep.len() <= MAX_CURVE_POINTS || !tol.is_finite() {
            return keep;
        }
        tol *= 2.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_series_are_kept_whole_and_long_ones_thinned_keeping_extremes() {
        let x: Vec<f64> = (0..1000).map(f64::from).collect();
        assert_eq!(thin(&x, &x), (0..1000).collect::<Vec<_>>());
        let n = 2_000_000;
        let t: Vec<f64> = (0..n).map(|i| i as f64 * 1e-3).collect();
        let mut y: Vec<f64> = t.iter().map(|t| (t * 91.0).sin()).collect();
        y[1_234_567] = 9.0;
        let keep = thin(&t, &y);
        assert!(keep.len() <= THIN_ABOVE + 2, "{}", keep.len());
        assert!(keep.contains(&1_234_567) && keep[0] == 0 && *keep.last().unwrap() == n - 1);
    }

    #[test]
    fn a_path_round_the_same_circle_a_thousand_times_is_capped() {
        // 2 M points, 1000 laps of the unit circle: distance alone would keep them all.
        let n = 2_000_000;
        let a: Vec<f64> = (0..n)
            .map(|i| i as f64 * std::f64::consts::TAU * 1e-3 / 2.0)
            .collect();
        let (x, y): (Vec<f64>, Vec<f64>) = a.iter().map(|a| (a.cos(), a.sin())).unzip();
        let keep = thin(&x, &y);
        assert!(keep.len() <= MAX_CURVE_POINTS, "{}", keep.len());
        assert!(keep.len() > 1000, "still a circle: {}", keep.len());
        assert_eq!(*keep.last().unwrap(), n - 1);
    }

    #[test]
    fn a_million_points_become_a_few_per_column_and_keep_every_extreme() {
        let n = 1_000_000;
        let x: Vec<f64> = (0..n).map(|i| i as f64 * 1e-3).collect();
        // A fast oscillation with a single spike hidden in it.
        let mut y: Vec<f64> = x.iter().map(|t| (t * 37.0).sin()).collect();
        y[654_321] = 5.0;
        y[123_456] = -7.0;
        let keep = by_columns(&x, &y, 0.0, 1000.0, 800);
        assert!(keep.len() <= 4 * 800 + 2, "{}", keep.len());
        assert!(keep.contains(&654_321) && keep.contains(&123_456));
        assert!(keep.windows(2).all(|w| w[0] < w[1]), "order kept");
        assert_eq!((keep[0], *keep.last().unwrap()), (0, n - 1));
        // In every column the kept points span the same range as all points.
        let scale = 800.0 / 1000.0;
        let col = |t: f64| (t * scale).floor() as usize;
        let mut full = vec![(f64::MAX, f64::MIN); 800];
        let mut kept = full.clone();
        for i in 0..n {
            let c = col(x[i]).min(799);
            full[c] = (full[c].0.min(y[i]), full[c].1.max(y[i]));
        }
        for &i in &keep {
            let c = col(x[i]).min(799);
            kept[c] = (kept[c].0.min(y[i]), kept[c].1.max(y[i]));
        }
        assert_eq!(full, kept);
    }

    #[test]
    fn short_series_are_untouched() {
        let x = [0.0, 1.0, 2.0];
        assert_eq!(by_columns(&x, &x, 0.0, 2.0, 800), vec![0, 1, 2]);
    }

    #[test]
    fn distance_decimation_keeps_ends_and_spacing() {
        let px: Vec<[f32; 2]> = (0..1000).map(|i| [i as f32 * 0.01, 0.0]).collect();
        let k = by_distance(&px, 0.5);
        assert_eq!(k.first(), Some(&0));
        assert_eq!(k.last(), Some(&999));
        assert!(k.len() < 25, "{}", k.len());
    }
}
