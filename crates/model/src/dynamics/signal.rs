//! Sample-series processing for identification: encoder counts to wheel and body speeds as the
//! assignment does it ([`wheel_speeds`], [`body_speeds`]), its filters ([`median_filter`] =
//! MATLAB `medfilt1`, [`moving_average`] = zero-padded trailing `tsmovavg 's'`), the whole
//! measurement chain as one description ([`Measurement`]) that applies to encoder counts and to
//! a model's simulated speeds alike, MATLAB `compare`'s fit measure ([`fit_percent`]) and small
//! statistics on series.
//!
//! This module must not know the grey-box model or how it is fitted: it works on plain series
//! of numbers. No file I/O, no printing, no global state.

/// How measured body speeds are made, so that a model's simulated speeds can be made the same
/// way and compared like for like: the filters' lag and smoothing, and the half-sample lead of
/// a forward difference, then act on both sides and bias nothing.
///
/// The chain is: speeds (forward differences of counts when `differenced`), then
/// [`median_filter`] of `median`, then [`moving_average`] of `average`, each applied to `v` and
/// `w` (as `wmr identify` does, after [`body_speeds`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Measurement {
    /// The speeds are forward differences of encoder counts ([`wheel_speeds`]): sample `k` is
    /// the mean speed over the interval from sample `k` to `k + 1`, and the last sample repeats
    /// the one before. Otherwise the speeds are instantaneous values at the sample times.
    pub differenced: bool,
    /// [`median_filter`] window (0 or 1: none).
    pub median: usize,
    /// [`moving_average`] window (0 or 1: none).
    pub average: usize,
}

impl Measurement {
    /// Instantaneous speeds, unfiltered: what a simulation gives directly.
    pub const DIRECT: Self = Self {
        differenced: false,
        median: 0,
        average: 0,
    };

    /// The filters of the chain, median then moving average, on one series.
    pub fn filter(&self, x: &[f64]) -> Vec<f64> {
        moving_average(&median_filter(x, self.median), self.average)
    }

    /// The chain applied to the motion itself: from the speeds at the `n` sample times
    /// (`at_samples`) and their means over the `n - 1` intervals between them (`means`), the
    /// series this measurement would report. Differencing reports the means, the last one
    /// repeated as [`wheel_speeds`] repeats it; then the filters.
    pub fn of_motion(&self, at_samples: &[f64], means: &[f64]) -> Vec<f64> {
        let n = at_samples.len();
        let speeds = if !self.differenced {
            at_samples.to_vec()
        } else if n < 2 {
            vec![0.0; n] // as wheel_speeds gives for a single count
        } else {
            let mut speeds = means[..n - 1].to_vec();
            speeds.push(speeds[n - 2]);
            speeds
        };
        self.filter(&speeds)
    }

    /// The chain applied to encoder counts (cumulative ticks, sampled every `ts`): body speeds
    /// `(v, w)` from [`wheel_speeds`] and [`body_speeds`] (wheel radius `r`, track width `l`),
    /// then the filters: the chain of a `differenced` measurement (counts are always
    /// differenced, so the field is not consulted).
    pub fn of_counts(
        &self,
        (left, right): (&[f64], &[f64]),
        ts: f64,
        ticks_per_rev: f64,
        (r, l): (f64, f64),
    ) -> (Vec<f64>, Vec<f64>) {
        let wl = wheel_speeds(left, ts, ticks_per_rev);
        let wr = wheel_speeds(right, ts, ticks_per_rev);
        let (v, w) = body_speeds(&wl, &wr, r, l);
        (self.filter(&v), self.filter(&w))
    }
}

/// Encoder processing as the assignment: wheel `speed_i = (count[i+1]-count[i])
/// / ts / ticks_per_rev * 2 pi`, the last sample repeats the previous; then
/// `v = r (wR + wL)/2`, `w = r (wR - wL)/L` ([`body_speeds`]).
///
/// Returns wheel speeds in rad/s, one per count. A single count gives a
/// speed of 0; no counts give an empty vector.
pub fn wheel_speeds(counts: &[f64], ts: f64, ticks_per_rev: f64) -> Vec<f64> {
    let n = counts.len();
    if n < 2 {
        return vec![0.0; n];
    }
    let scale = std::f64::consts::TAU / (ts * ticks_per_rev);
    let mut out: Vec<f64> = counts.windows(2).map(|c| (c[1] - c[0]) * scale).collect();
    out.push(out[n - 2]);
    out
}

/// Body speeds from wheel speeds (rad/s): `v = r (wR + wL) / 2` (m/s) and
/// `w = r (wR - wL) / L` (rad/s) with wheel radius `r` and track width `l`
/// (m). The output length is the shorter of the two inputs.
pub fn body_speeds(wl: &[f64], wr: &[f64], r: f64, l: f64) -> (Vec<f64>, Vec<f64>) {
    wl.iter()
        .zip(wr)
        .map(|(&a, &b)| (r * (b + a) / 2.0, r * (b - a) / l))
        .unzip()
}

/// MATLAB medfilt1 with window n (odd or even as medfilt1 does), zero-padded
/// at both ends; n <= 1 returns the input.
///
/// For odd `n`, `y[k] = median(x[k-(n-1)/2 ..= k+(n-1)/2])`; for even `n`,
/// `y[k] = median(x[k-n/2 ..= k+n/2-1])` (the mean of the two middle values),
/// samples outside the record being 0.
pub fn median_filter(x: &[f64], n: usize) -> Vec<f64> {
    if n <= 1 {
        return x.to_vec();
    }
    let before = (if n % 2 == 1 { (n - 1) / 2 } else { n / 2 }) as isize;
    let len = x.len() as isize;
    let at = |i: isize| {
        if (0..len).contains(&i) {
            x[i as usize]
        } else {
            0.0
        }
    };
    // The window kept sorted as it slides, one value out and one in per sample: the fit
    // filters the model's speeds at every evaluation, so no sort per sample.
    let mut window: Vec<f64> = (0..n as isize).map(|j| at(j - before)).collect();
    window.sort_by(f64::total_cmp);
    let middle = |w: &[f64]| {
        if n % 2 == 1 {
            w[n / 2]
        } else {
            0.5 * (w[n / 2 - 1] + w[n / 2])
        }
    };
    let mut out = Vec::with_capacity(x.len());
    for k in 0..len {
        if k > 0 {
            let gone = at(k - 1 - before);
            let came = at(k - before + n as isize - 1);
            let i = window
                .binary_search_by(|e| e.total_cmp(&gone))
                .expect("the value leaving the window is in it");
            window.remove(i);
            let j = window.partition_point(|e| e.total_cmp(&came).is_lt());
            window.insert(j, came);
        }
        out.push(middle(&window));
    }
    out
}

/// Trailing simple moving average over n samples with the record start padded
/// with zeros (the assignment prepends n-1 zeros before tsmovavg 's'); n <= 1
/// returns the input.
///
/// `y[k] = (x[k-n+1] + ... + x[k]) / n` with `x[i] = 0` for `i < 0`; the
/// output has the input's length.
pub fn moving_average(x: &[f64], n: usize) -> Vec<f64> {
    if n <= 1 {
        return x.to_vec();
    }
    // A running sum, summed afresh every n samples so that rounding cannot build up beyond
    // one window: linear in the record's length whatever the window (the fit filters the
    // model's speeds at every evaluation).
    let mut sum = 0.0;
    (0..x.len())
        .map(|k| {
            if k % n == 0 {
                sum = x[(k + 1).saturating_sub(n)..=k].iter().sum();
            } else {
                sum += x[k];
                if k >= n {
                    sum -= x[k - n];
                }
            }
            sum / n as f64
        })
        .collect()
}

/// MATLAB compare's fit: 100 (1 - |y - y_hat| / |y - mean(y)|) with 2-norms.
///
/// Uses the common length of the two series. A constant `y` gives 100 when
/// `y_hat` matches it exactly and negative infinity otherwise; an empty
/// record gives NaN.
pub fn fit_percent(y: &[f64], y_hat: &[f64]) -> f64 {
    let n = y.len().min(y_hat.len());
    if n == 0 {
        return f64::NAN;
    }
    let y = &y[..n];
    let mean = y.iter().sum::<f64>() / n as f64;
    let err = y
        .iter()
        .zip(y_hat)
        .map(|(a, b)| (a - b) * (a - b))
        .sum::<f64>()
        .sqrt();
    let spread = y
        .iter()
        .map(|a| (a - mean) * (a - mean))
        .sum::<f64>()
        .sqrt();
    if spread == 0.0 {
        return if err == 0.0 { 100.0 } else { f64::NEG_INFINITY };
    }
    100.0 * (1.0 - err / spread)
}

/// Population standard deviation.
pub(super) fn std_dev(x: &[f64]) -> f64 {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    (x.iter().map(|e| (e - mean) * (e - mean)).sum::<f64>() / n).sqrt()
}

/// Whether all values equal the first one up to rounding.
pub(super) fn is_constant(x: &[f64]) -> bool {
    let scale = x.iter().fold(1.0_f64, |m, e| m.max(e.abs()));
    x.iter().all(|e| (e - x[0]).abs() <= 1e-12 * scale)
}

/// Whether all values are zero up to rounding of PWM percentages.
pub(super) fn is_zero(x: &[f64]) -> bool {
    x.iter().all(|e| e.abs() <= 1e-12)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::fixtures::{L, R, TICKS, TS};

    fn assert_close(a: &[f64], b: &[f64], tol: f64) {
        assert_eq!(a.len(), b.len());
        for (i, (x, y)) in a.iter().zip(b).enumerate() {
            assert!((x - y).abs() <= tol, "index {i}: {x} vs {y}");
        }
    }

    #[test]
    fn median_filter_matches_medfilt1() {
        let x = [1.0, 5.0, 2.0, 8.0, 3.0];
        // n = 3, padded 0 1 5 2 8 3 0: medians of [0 1 5] [1 5 2] [5 2 8] [2 8 3] [8 3 0]
        assert_eq!(median_filter(&x, 3), vec![1.0, 2.0, 5.0, 3.0, 3.0]);
        // n = 2 (even): window x[k-1..=k]: [0 1] [1 5] [5 2] [2 8] [8 3]
        assert_eq!(median_filter(&x, 2), vec![0.5, 3.0, 3.5, 5.0, 5.5]);
        // n = 4: window x[k-2..=k+1]: [0 0 1 5] [0 1 5 2] [1 5 2 8] [5 2 8 3] [2 8 3 0]
        assert_eq!(median_filter(&x, 4), vec![0.5, 1.5, 3.5, 4.0, 2.5]);
        assert_eq!(median_filter(&x, 1), x.to_vec());
        assert_eq!(median_filter(&x, 0), x.to_vec());
        assert!(median_filter(&[], 3).is_empty());
    }

    #[test]
    fn sliding_filters_match_their_definitions() {
        // Direct re-implementations: every window gathered, sorted or summed afresh.
        let x: Vec<f64> = (0..50)
            .map(|k| ((k * 37 % 11) as f64 - 5.0) * 0.3 + (k as f64 * 0.2).sin())
            .collect();
        let padded = |i: isize| {
            usize::try_from(i)
                .ok()
                .and_then(|i| x.get(i).copied())
                .unwrap_or(0.0)
        };
        for n in [2, 3, 4, 5, 7, 12, 49, 60] {
            let before = (if n % 2 == 1 { (n - 1) / 2 } else { n / 2 }) as isize;
            let median: Vec<f64> = (0..50)
                .map(|k| {
                    let mut w: Vec<f64> = (0..n as isize).map(|j| padded(k - before + j)).collect();
                    w.sort_by(f64::total_cmp);
                    if n % 2 == 1 {
                        w[n / 2]
                    } else {
                        0.5 * (w[n / 2 - 1] + w[n / 2])
                    }
                })
                .collect();
            assert_eq!(median_filter(&x, n), median, "median {n}");
            let average: Vec<f64> = (0..50)
                .map(|k| (0..n as isize).map(|j| padded(k - j)).sum::<f64>() / n as f64)
                .collect();
            assert_close(&moving_average(&x, n), &average, 1e-14);
        }
    }

    #[test]
    fn moving_average_is_zero_padded_trailing() {
        let x = [1.0, 5.0, 2.0, 8.0, 3.0];
        // n = 2: [0+1, 1+5, 5+2, 2+8, 8+3] / 2
        assert_close(&moving_average(&x, 2), &[0.5, 3.0, 3.5, 5.0, 5.5], 1e-15);
        // n = 3: [0+0+1, 0+1+5, 1+5+2, 5+2+8, 2+8+3] / 3
        assert_close(
            &moving_average(&x, 3),
            &[1.0 / 3.0, 2.0, 8.0 / 3.0, 5.0, 13.0 / 3.0],
            1e-15,
        );
        assert_eq!(moving_average(&x, 1), x.to_vec());
    }

    #[test]
    fn measurement_treats_motion_and_counts_alike() {
        let chain = Measurement {
            differenced: true,
            median: 3,
            average: 2,
        };
        // Means 1 5 2 8 over four intervals: differenced 1 5 2 8 8, median 3 (zero-padded)
        // 1 2 5 8 8, average 2 (zero-padded) 0.5 1.5 3.5 6.5 8.
        let at = [0.0, 9.0, 9.0, 9.0, 9.0];
        let means = [1.0, 5.0, 2.0, 8.0];
        assert_close(
            &chain.of_motion(&at, &means),
            &[0.5, 1.5, 3.5, 6.5, 8.0],
            1e-15,
        );
        let direct = Measurement {
            differenced: false,
            ..chain
        };
        // The samples themselves: 0 9 9 9 9, median 0 9 9 9 9, average 0 4.5 9 9 9.
        assert_close(
            &direct.of_motion(&at, &means),
            &[0.0, 4.5, 9.0, 9.0, 9.0],
            1e-15,
        );
        assert_eq!(Measurement::DIRECT.of_motion(&at, &means), at.to_vec());
        assert_eq!(chain.of_motion(&[3.0], &[]), vec![0.0]);
        // Counts whose differences are those means (in ticks per sample) on both wheels: the
        // same series, scaled to rad/s and then to v = r w_wheel, w = 0.
        let counts = [0.0, 1.0, 6.0, 8.0, 16.0];
        let (v, w) = chain.of_counts((&counts, &counts), TS, TICKS, (R, L));
        let scale = R * std::f64::consts::TAU / (TS * TICKS);
        let expected: Vec<f64> = chain
            .of_motion(&at, &means)
            .iter()
            .map(|x| x * scale)
            .collect();
        assert_close(&v, &expected, 1e-12);
        assert_close(&w, &[0.0; 5], 0.0);
    }

    #[test]
    fn fit_percent_perfect_and_mean() {
        let y = [1.0, 3.0, 2.0, 6.0];
        assert_eq!(fit_percent(&y, &y), 100.0);
        assert!(fit_percent(&y, &[3.0; 4]).abs() < 1e-12);
        // |y - y_hat| = |(1,1,1,1)| = 2; |y - 3| = |(-2,0,-1,3)| = sqrt(14)
        let expected = 100.0 * (1.0 - 2.0 / 14f64.sqrt());
        assert!((fit_percent(&y, &[2.0, 4.0, 3.0, 7.0]) - expected).abs() < 1e-12);
    }

    #[test]
    fn encoder_processing_hand_numbers() {
        // 540 ticks/rev, ts = 0.03: 27 ticks in a sample = 0.05 rev / 0.03 s
        // = 10.471975... rad/s.
        let counts = [0.0, 27.0, 81.0, 81.0];
        let ws = wheel_speeds(&counts, TS, TICKS);
        let one = 27.0 / TS / TICKS * std::f64::consts::TAU;
        assert_close(&ws, &[one, 2.0 * one, 0.0, 0.0], 1e-12);
        assert!((one - 10.471_975_511_965_976).abs() < 1e-12);
        assert_eq!(wheel_speeds(&[5.0], TS, TICKS), vec![0.0]);
        // wL = 2, wR = 4 rad/s: v = 0.05 * 6 / 2 = 0.15, w = 0.05 * 2 / 0.13
        let (v, w) = body_speeds(&[2.0, -1.0], &[4.0, 1.0], R, L);
        assert_close(&v, &[0.15, 0.0], 1e-15);
        assert_close(&w, &[0.1 / 0.13, 0.1 / 0.13], 1e-15);
    }
}
