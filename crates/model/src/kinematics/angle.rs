//! Angles: wrapping a heading to (-pi, pi].
//!
//! Headings are stored unwrapped (see [`super::Pose`]); whatever compares two of them (a
//! tracking error, a bearing to a lookahead point) wraps the difference here. Pure math: no
//! control law, no drawing, no files.

use std::f64::consts::{PI, TAU};

/// Wraps an angle to (-pi, pi]: -pi itself maps to pi. NaN and infinities give NaN.
pub fn wrap_angle(a: f64) -> f64 {
    // `rem_euclid` lies in [0, TAU] (TAU itself when a tiny negative remainder rounds up), so
    // `w` lies in [-PI, PI] and only -PI needs moving.
    let w = (a + PI).rem_euclid(TAU) - PI;
    if w == -PI { PI } else { w }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn range_and_the_half_turn() {
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert_eq!(wrap_angle(-PI), PI);
        assert_eq!(wrap_angle(PI), PI);
        assert!((wrap_angle(-3.0 * PI / 2.0) - PI / 2.0).abs() < 1e-12);
        assert!((wrap_angle(7.0 * PI / 4.0) - -PI / 4.0).abs() < 1e-12);
        assert_eq!(wrap_angle(0.0), 0.0);
        assert!((wrap_angle(-0.5) + 0.5).abs() < 1e-15);
        assert!(wrap_angle(f64::NAN).is_nan() && wrap_angle(f64::INFINITY).is_nan());
    }

    /// Pure pursuit used to wrap with `if w <= -PI { w + TAU }`; the tracking error with
    /// `if w == -PI { PI }`. Since `w >= -PI` always and `-PI + TAU == PI` exactly, the two
    /// agree bit for bit; this checks it over multiples of pi/4 and a dense sweep.
    #[test]
    fn agrees_bitwise_with_the_former_pursuit_wrap() {
        let former = |a: f64| {
            let w = (a + PI).rem_euclid(TAU) - PI;
            if w <= -PI { w + TAU } else { w }
        };
        let mut values: Vec<f64> = (-64..=64).map(|k| k as f64 * PI / 4.0).collect();
        values.extend((-200_000..=200_000).map(|k| k as f64 * 1.234_567e-4));
        values.extend([
            -0.0,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            1e-300,
            -1e-300,
            PI.next_up(),
            (-PI).next_down(),
            (-PI).next_up(),
            1e17,
            -1e17,
            f64::MAX,
            f64::MIN,
        ]);
        for a in values {
            assert_eq!(wrap_angle(a).to_bits(), former(a).to_bits(), "a = {a:e}");
        }
    }
}
