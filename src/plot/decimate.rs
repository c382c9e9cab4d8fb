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

#[cfg(test)]
mod tests {
    use super::*;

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
