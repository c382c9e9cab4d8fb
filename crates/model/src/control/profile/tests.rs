//! Unit tests of the trapezoidal profiles: the assignment's numbers, triangular and mirrored
//! moves, integrals and continuity, and every rejected input.

use super::*;

/// Tolerance for values that hand calculation gives exactly: a few ulps
/// of numbers of order 1–10.
const EXACT: f64 = 1e-12;

fn close(actual: f64, expected: f64, tol: f64, what: &str) {
    assert!(
        (actual - expected).abs() <= tol,
        "{what}: got {actual}, expected {expected} (tolerance {tol})"
    );
}

fn plan(distance: f64, accel: f64, decel: f64, max_speed: f64) -> Profile {
    Trapezoid {
        distance,
        accel,
        decel,
        max_speed,
    }
    .plan()
    .expect("valid trapezoid")
}

/// Navigation assignment: a = d = 0.5, w = 1, theta_d = 5.
fn assignment() -> Profile {
    plan(5.0, 0.5, 0.5, 1.0)
}

fn cases() -> Vec<(&'static str, Profile)> {
    vec![
        ("assignment", assignment()),
        ("asymmetric", plan(10.0, 1.0, 2.0, 2.0)),
        ("triangular", plan(4.0, 1.0, 1.0, 10.0)),
        ("negative", plan(-5.0, 0.5, 0.5, 1.0)),
        ("negative asymmetric triangular", plan(-1.3, 0.7, 2.9, 5.0)),
    ]
}

#[test]
fn assignment_phase_times() {
    let p = assignment();
    // T1 = w/a = 1/0.5 = 2; T3 = w/d = 2; T2 = 5/1 - (2 + 2)/2 = 3.
    close(p.t_accel, 2.0, EXACT, "T1");
    close(p.t_decel, 2.0, EXACT, "T3");
    close(p.t_cruise, 3.0, EXACT, "T2");
    close(p.total_time(), 7.0, EXACT, "total");
    close(p.peak_speed, 1.0, EXACT, "peak");
    assert!(!p.triangular);
}

#[test]
fn assignment_positions() {
    let p = assignment();
    // 0.5·a·T1² = 0.5·0.5·4 = 1; 1 + w·T2 = 4; end = 5.
    close(p.position(0.0), 0.0, EXACT, "position(0)");
    close(p.position(2.0), 1.0, EXACT, "position(T1)");
    close(p.position(5.0), 4.0, EXACT, "position(T1+T2)");
    close(p.position(7.0), 5.0, EXACT, "position(total)");
    // Mid-phase: 0.5·0.5·1² = 0.25; 1 + 1.5 = 2.5; 5 - 0.5·0.5·1² = 4.75.
    close(p.position(1.0), 0.25, EXACT, "position(1)");
    close(p.position(3.5), 2.5, EXACT, "position(3.5)");
    close(p.position(6.0), 4.75, EXACT, "position(6)");
    assert_eq!(p.position(-1.0), 0.0);
    assert_eq!(p.position(7.0), 5.0);
    assert_eq!(p.position(100.0), 5.0);
}

#[test]
fn assignment_speeds_and_accelerations() {
    let p = assignment();
    close(p.speed(1.0), 0.5, EXACT, "speed(1)");
    close(p.speed(3.5), 1.0, EXACT, "speed(3.5)");
    close(p.speed(6.0), 0.5, EXACT, "speed(6)");
    assert_eq!(p.speed(-0.1), 0.0);
    assert_eq!(p.speed(0.0), 0.0);
    assert_eq!(p.speed(7.0), 0.0);
    assert_eq!(p.speed(7.1), 0.0);
    assert_eq!(p.acceleration(1.0), 0.5);
    assert_eq!(p.acceleration(3.5), 0.0);
    assert_eq!(p.acceleration(6.0), -0.5);
    assert_eq!(p.acceleration(-0.1), 0.0);
    assert_eq!(p.acceleration(7.5), 0.0);
}

#[test]
fn asymmetric_case() {
    // a = 1, d = 2, v = 2, D = 10: T1 = 2, T3 = 1,
    // ramps = 2²/2 + 2²/4 = 2 + 1 = 3, T2 = (10 - 3)/2 = 3.5, total 6.5.
    let p = plan(10.0, 1.0, 2.0, 2.0);
    assert!(!p.triangular);
    close(p.t_accel, 2.0, EXACT, "T1");
    close(p.t_decel, 1.0, EXACT, "T3");
    close(p.t_cruise, 3.5, EXACT, "T2");
    close(p.total_time(), 6.5, EXACT, "total");
    close(p.peak_speed, 2.0, EXACT, "peak");
    // Position at T1 = 2, at T1+T2 = 2 + 7 = 9, at end 10.
    close(p.position(2.0), 2.0, EXACT, "position(T1)");
    close(p.position(5.5), 9.0, EXACT, "position(T1+T2)");
    close(p.position(6.5), 10.0, EXACT, "position(total)");
    // Half-way down the ramp: 10 - 0.5·2·0.5² = 9.75, speed 2·0.5 = 1.
    close(p.position(6.0), 9.75, EXACT, "position(6)");
    close(p.speed(6.0), 1.0, EXACT, "speed(6)");
    close(p.speed(1.0), 1.0, EXACT, "speed(1)");
    assert_eq!(p.acceleration(1.0), 1.0);
    assert_eq!(p.acceleration(6.0), -2.0);
}

#[test]
fn triangular_case() {
    // a = d = 1, v = 10, D = 4: ramps at v = 100/2 + 100/2 = 100 > 4, so
    // v_peak = sqrt(2·4·1·1/2) = 2, T1 = T3 = 2, T2 = 0.
    let p = plan(4.0, 1.0, 1.0, 10.0);
    assert!(p.triangular);
    close(p.peak_speed, 2.0, EXACT, "peak");
    close(p.t_accel, 2.0, EXACT, "T1");
    close(p.t_decel, 2.0, EXACT, "T3");
    assert_eq!(p.t_cruise, 0.0);
    close(p.total_time(), 4.0, EXACT, "total");
    close(p.position(2.0), 2.0, EXACT, "position(T1)");
    close(p.speed(2.0), 2.0, EXACT, "speed(T1)");
    close(p.speed(1.0), 1.0, EXACT, "speed(1)");
    close(p.speed(3.0), 1.0, EXACT, "speed(3)");
    assert_eq!(p.position(4.0), 4.0);
    assert_eq!(p.max_speed, 10.0);
}

#[test]
fn exactly_reachable_speed_is_trapezoidal() {
    // a = d = 1, D = 4: v_peak would be 2; asking for exactly 2 reaches it.
    let p = plan(4.0, 1.0, 1.0, 2.0);
    assert!(!p.triangular);
    close(p.t_cruise, 0.0, EXACT, "T2");
    close(p.total_time(), 4.0, EXACT, "total");
}

#[test]
fn negative_distance_mirrors_positive() {
    for (pos, neg) in [
        (plan(5.0, 0.5, 0.5, 1.0), plan(-5.0, 0.5, 0.5, 1.0)),
        (plan(10.0, 1.0, 2.0, 2.0), plan(-10.0, 1.0, 2.0, 2.0)),
        (plan(4.0, 1.0, 1.0, 10.0), plan(-4.0, 1.0, 1.0, 10.0)),
    ] {
        assert_eq!(neg.distance, -pos.distance);
        assert_eq!(neg.t_accel, pos.t_accel);
        assert_eq!(neg.t_cruise, pos.t_cruise);
        assert_eq!(neg.t_decel, pos.t_decel);
        assert_eq!(neg.peak_speed, pos.peak_speed);
        assert_eq!(neg.triangular, pos.triangular);
        assert_eq!(neg.describe(), pos.describe());
        let total = pos.total_time();
        for i in -10..=110 {
            let t = total * f64::from(i) / 100.0;
            assert_eq!(neg.position(t), -pos.position(t), "position({t})");
            assert_eq!(neg.speed(t), -pos.speed(t), "speed({t})");
            assert_eq!(neg.acceleration(t), -pos.acceleration(t), "accel({t})");
        }
    }
    let p = plan(-5.0, 0.5, 0.5, 1.0);
    close(p.position(2.0), -1.0, EXACT, "position(T1)");
    close(p.position(5.0), -4.0, EXACT, "position(T1+T2)");
    close(p.speed(3.5), -1.0, EXACT, "speed(3.5)");
    assert_eq!(p.acceleration(1.0), -0.5);
    assert_eq!(p.acceleration(6.0), 0.5);
}

const SAMPLES: u32 = 100_000;

#[test]
fn position_is_integral_of_speed() {
    // Speed is continuous and piecewise linear, so the trapezoid rule is
    // exact except on the two intervals holding a kink (error there
    // below max(a, d)·h²), plus rounding: 1e-6 is ample.
    for (name, p) in cases() {
        let total = p.total_time();
        let h = total / f64::from(SAMPLES);
        let mut integral = 0.0;
        let mut prev = p.speed(0.0);
        for k in 1..=SAMPLES {
            let t = if k == SAMPLES {
                total
            } else {
                h * f64::from(k)
            };
            let s = p.speed(t);
            integral += 0.5 * (prev + s) * h;
            prev = s;
            close(integral, p.position(t), 1e-6, name);
        }
        close(integral, p.distance, 1e-6, name);
    }
}

#[test]
fn speed_is_integral_of_acceleration() {
    // Acceleration is piecewise constant: the trapezoid rule is exact
    // except on an interval holding a jump, where it errs by at most
    // |jump|·h/2. Jumps of size accel (end of acceleration) and decel
    // (start of deceleration, and back to 0 at the very end, where the
    // last sample reads 0) give the bound (a + 2d)·h/2; 1e-9 covers
    // rounding. With 10^5 samples that is about 5e-5 for the assignment.
    for (name, p) in cases() {
        let total = p.total_time();
        let h = total / f64::from(SAMPLES);
        let tol = (p.accel + 2.0 * p.decel) * h / 2.0 + 1e-9;
        let mut integral = 0.0;
        let mut prev = p.acceleration(0.0);
        for k in 1..=SAMPLES {
            let t = if k == SAMPLES {
                total
            } else {
                h * f64::from(k)
            };
            let acc = p.acceleration(t);
            integral += 0.5 * (prev + acc) * h;
            prev = acc;
            close(integral, p.speed(t), tol, name);
        }
        close(integral, 0.0, tol, name);
    }
}

#[test]
fn continuity_at_phase_boundaries() {
    for (name, p) in cases() {
        let total = p.total_time();
        let boundaries = [0.0, p.t_accel, p.t_accel + p.t_cruise, total];
        for b in boundaries {
            let (before, after) = (b.next_down(), b.next_up());
            for t in [before, after] {
                close(p.position(t), p.position(b), EXACT, name);
                close(p.speed(t), p.speed(b), EXACT, name);
            }
        }
        // The formulas of neighbouring phases agree at the boundaries.
        let end_cruise = p.t_accel + p.t_cruise;
        let left_of_cruise_end =
            0.5 * p.accel * p.t_accel * p.t_accel + p.peak_speed * (end_cruise - p.t_accel);
        let right_of_cruise_end = p.distance.abs() - 0.5 * p.decel * (total - end_cruise).powi(2);
        close(left_of_cruise_end, right_of_cruise_end, EXACT, name);
        close(p.accel * p.t_accel, p.peak_speed, EXACT, name);
        close(p.decel * (total - end_cruise), p.peak_speed, EXACT, name);
        assert_eq!(p.position(total), p.distance, "{name}");
    }
}

#[test]
fn describe_lines() {
    assert_eq!(
        assignment().describe(),
        "trapezoidal: accelerate 2.000 s, cruise 3.000 s at 1.000, decelerate 2.000 s (7.000 s)"
    );
    // a = d = 1, v = 1, D = 0.5: v_peak = sqrt(0.5) = 0.707, T = 0.707 each.
    assert_eq!(
        plan(0.5, 1.0, 1.0, 1.0).describe(),
        "triangular (top speed 1 not reached, peak 0.707): accelerate 0.707 s, \
         decelerate 0.707 s (1.414 s)"
    );
}

fn error_for(distance: f64, accel: f64, decel: f64, max_speed: f64) -> ProfileError {
    Trapezoid {
        distance,
        accel,
        decel,
        max_speed,
    }
    .plan()
    .expect_err("invalid trapezoid")
}

#[test]
fn bad_distance() {
    for bad in [0.0, -0.0] {
        let e = error_for(bad, 1.0, 1.0, 1.0);
        assert!(matches!(e, ProfileError::ZeroDistance { .. }), "{e:?}");
        assert!(e.to_string().contains("nothing to move"), "{e}");
    }
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let e = error_for(bad, 1.0, 1.0, 1.0);
        assert!(
            matches!(e, ProfileError::NonFinite { quantity: Quantity::Distance, value }
                if value.to_bits() == bad.to_bits()),
            "{e:?}"
        );
        assert!(
            e.to_string().starts_with("distance must be a finite"),
            "{e}"
        );
    }
    assert_eq!(
        error_for(f64::INFINITY, 1.0, 1.0, 1.0).to_string(),
        "distance must be a finite number, got inf"
    );
}

#[test]
fn bad_magnitudes() {
    let good = 1.0;
    for quantity in [Quantity::Accel, Quantity::Decel, Quantity::MaxSpeed] {
        let with = |bad: f64| {
            let (mut a, mut d, mut v) = (good, good, good);
            match quantity {
                Quantity::Accel => a = bad,
                Quantity::Decel => d = bad,
                Quantity::MaxSpeed => v = bad,
                Quantity::Distance => unreachable!(),
            }
            error_for(2.0, a, d, v)
        };
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let e = with(bad);
            assert!(
                matches!(e, ProfileError::NonFinite { quantity: q, value }
                    if q == quantity && value.to_bits() == bad.to_bits()),
                "{e:?}"
            );
            assert!(e.to_string().starts_with(&quantity.to_string()), "{e}");
        }
        for bad in [0.0, -0.0, -1.5, -f64::MIN_POSITIVE] {
            let e = with(bad);
            assert!(
                matches!(e, ProfileError::NonPositive { quantity: q, value }
                    if q == quantity && value.to_bits() == bad.to_bits()),
                "{e:?}"
            );
        }
        assert_eq!(
            with(-1.5).to_string(),
            format!("{quantity} must be greater than zero, got -1.5")
        );
    }
    assert_eq!(
        error_for(1.0, 1.0, 1.0, f64::NAN).to_string(),
        "max_speed must be a finite number, got NaN"
    );
    assert_eq!(
        error_for(1.0, 0.0, 1.0, 1.0).to_string(),
        "accel must be greater than zero, got 0"
    );
}

#[test]
fn unrepresentable_profile() {
    // D = 1e308 at 1e-10 per second cruises for 1e318 s: overflows f64.
    let e = error_for(1e308, 1.0, 1.0, 1e-10);
    assert!(matches!(e, ProfileError::NotRepresentable { .. }), "{e:?}");
    // Extreme but representable inputs still plan and end exactly.
    let p = plan(1e-300, 1e300, 1e-300, 1e300);
    assert!(p.triangular);
    assert!(p.total_time().is_finite() && p.total_time() > 0.0);
    assert_eq!(p.position(p.total_time()), 1e-300);
    let p = plan(f64::MAX, 1.0, 1.0, 1e150);
    assert!(!p.triangular);
    assert!(p.total_time().is_finite());
}

#[test]
fn nan_time_gives_nan() {
    let p = assignment();
    assert!(p.position(f64::NAN).is_nan());
    assert!(p.speed(f64::NAN).is_nan());
    assert!(p.acceleration(f64::NAN).is_nan());
}
