//! Trapezoidal motion profiles: how to make a displacement (a straight move
//! or a rotation) with bounded acceleration, deceleration and speed.
//!
//! A [`Trapezoid`] states the move and its limits; [`Trapezoid::plan`] checks
//! them and turns them into a [`Profile`], which splits the move into three
//! phases — accelerate at `accel`, cruise at the peak speed, decelerate at
//! `decel` — and gives position, speed and acceleration at any time.
//! When the distance is too short to reach `max_speed`, the cruise phase
//! vanishes and the profile is *triangular*.
//!
//! The math, with `v = max_speed`, `a = accel`, `d = decel`, `D = distance`:
//!
//! ```text
//! T1 = v / a,  T3 = v / d,  ramp distance = v²/(2a) + v²/(2d)
//! ramp distance <= |D|:  T2 = (|D| - ramp distance) / v         (trapezoidal)
//! ramp distance  > |D|:  v_peak = sqrt(2 |D| a d / (a + d)), T2 = 0  (triangular)
//! ```
//!
//! This module is pure math: no I/O, no drawing, no state, no allocation
//! except the `String` of [`Profile::describe`]. Units are whatever the
//! caller uses (metres or radians, seconds), as long as they agree.

use std::fmt;

/// A displacement to make with bounded acceleration, deceleration and speed.
///
/// `distance` may be negative (move backwards / rotate clockwise);
/// `accel`, `decel` and `max_speed` are magnitudes and must be > 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trapezoid {
    pub distance: f64,
    pub accel: f64,
    pub decel: f64,
    pub max_speed: f64,
}

/// Which input of a [`Trapezoid`] a [`ProfileError`] is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    Distance,
    Accel,
    Decel,
    MaxSpeed,
}

impl fmt::Display for Quantity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Quantity::Distance => "distance",
            Quantity::Accel => "accel",
            Quantity::Decel => "decel",
            Quantity::MaxSpeed => "max_speed",
        })
    }
}

/// Why a [`Trapezoid`] cannot be planned.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProfileError {
    /// An input is NaN or infinite.
    #[error("{quantity} must be a finite number, got {value}")]
    NonFinite { quantity: Quantity, value: f64 },
    /// `accel`, `decel` or `max_speed` is zero or negative.
    #[error("{quantity} must be greater than zero, got {value}")]
    NonPositive { quantity: Quantity, value: f64 },
    /// `distance` is zero (or -0.0).
    #[error("distance is {value}: nothing to move")]
    ZeroDistance { value: f64 },
    /// The inputs are valid but so extreme that a phase time overflows or
    /// the peak speed underflows in `f64`.
    #[error(
        "profile cannot be represented in f64: t_accel {t_accel}, t_cruise {t_cruise}, \
         t_decel {t_decel}, peak speed {peak_speed}"
    )]
    NotRepresentable {
        t_accel: f64,
        t_cruise: f64,
        t_decel: f64,
        peak_speed: f64,
    },
}

/// A planned move: three phases (accelerate, cruise, decelerate), starting
/// at rest at position 0 at time 0 and ending at rest at `distance`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Profile {
    /// Signed displacement, as in the [`Trapezoid`].
    pub distance: f64,
    /// Acceleration magnitude of the first phase.
    pub accel: f64,
    /// Deceleration magnitude of the last phase.
    pub decel: f64,
    /// The speed limit that was asked for (magnitude).
    pub max_speed: f64,
    /// Magnitude actually reached (= `max_speed`, or lower when triangular).
    pub peak_speed: f64,
    /// Duration of the acceleration phase.
    pub t_accel: f64,
    /// Duration of the constant-speed phase (0 when triangular).
    pub t_cruise: f64,
    /// Duration of the deceleration phase.
    pub t_decel: f64,
    /// True when `max_speed` cannot be reached over this distance.
    pub triangular: bool,
}

fn check_magnitude(quantity: Quantity, value: f64) -> Result<(), ProfileError> {
    if !value.is_finite() {
        Err(ProfileError::NonFinite { quantity, value })
    } else if value <= 0.0 {
        Err(ProfileError::NonPositive { quantity, value })
    } else {
        Ok(())
    }
}

impl Trapezoid {
    /// Checks the inputs (in the order distance, accel, decel, max_speed)
    /// and computes the phase times.
    pub fn plan(&self) -> Result<Profile, ProfileError> {
        if !self.distance.is_finite() {
            return Err(ProfileError::NonFinite {
                quantity: Quantity::Distance,
                value: self.distance,
            });
        }
        if self.distance == 0.0 {
            return Err(ProfileError::ZeroDistance {
                value: self.distance,
            });
        }
        check_magnitude(Quantity::Accel, self.accel)?;
        check_magnitude(Quantity::Decel, self.decel)?;
        check_magnitude(Quantity::MaxSpeed, self.max_speed)?;

        let (a, d, v_max) = (self.accel, self.decel, self.max_speed);
        let dist = self.distance.abs();

        // a·d/(a+d), written so that it neither overflows nor underflows
        // more than min(a, d) itself does.
        let h = if a <= d {
            a / (1.0 + a / d)
        } else {
            d / (1.0 + d / a)
        };
        // Peak speed of the triangular profile, sqrt(2|D| a d/(a+d)); the
        // ramps at max_speed fit in |D| exactly when max_speed <= this.
        let v_tri = (2.0 * dist * h).sqrt();
        // If 2|D|·h over- or underflows, take the roots one by one.
        let v_tri = if v_tri.is_normal() {
            v_tri
        } else {
            dist.sqrt() * std::f64::consts::SQRT_2 * h.sqrt()
        };

        let triangular = v_max > v_tri;
        let peak_speed = if triangular { v_tri } else { v_max };
        let t_accel = peak_speed / a;
        let t_decel = peak_speed / d;
        let t_cruise = if triangular {
            0.0
        } else {
            // v²/(2a) + v²/(2d), as v·T/2 so v² is never formed.
            let ramps = 0.5 * peak_speed * t_accel + 0.5 * peak_speed * t_decel;
            ((dist - ramps) / peak_speed).max(0.0)
        };

        let total = t_accel + t_cruise + t_decel;
        if !(total.is_finite() && peak_speed > 0.0 && peak_speed.is_finite() && total > 0.0) {
            return Err(ProfileError::NotRepresentable {
                t_accel,
                t_cruise,
                t_decel,
                peak_speed,
            });
        }

        Ok(Profile {
            distance: self.distance,
            accel: a,
            decel: d,
            max_speed: v_max,
            peak_speed,
            t_accel,
            t_cruise,
            t_decel,
            triangular,
        })
    }
}

impl Profile {
    /// Duration of the whole move.
    pub fn total_time(&self) -> f64 {
        self.t_accel + self.t_cruise + self.t_decel
    }

    /// +1 or -1: the direction of the move.
    fn sign(&self) -> f64 {
        1.0_f64.copysign(self.distance)
    }

    /// Signed position at time `t`: 0 for `t <= 0`, exactly `distance` for
    /// `t >= total_time()`. NaN for a NaN time.
    pub fn position(&self, t: f64) -> f64 {
        if t.is_nan() {
            return f64::NAN;
        }
        let total = self.total_time();
        if t <= 0.0 {
            return 0.0;
        }
        if t >= total {
            return self.distance;
        }
        let end_accel = self.t_accel;
        let end_cruise = self.t_accel + self.t_cruise;
        let magnitude = if t < end_accel {
            0.5 * self.accel * t * t
        } else if t < end_cruise {
            0.5 * self.accel * end_accel * end_accel + self.peak_speed * (t - end_accel)
        } else {
            // Measured back from the end, so the end is exact.
            let left = total - t;
            self.distance.abs() - 0.5 * self.decel * left * left
        };
        self.sign() * magnitude
    }

    /// Signed speed at time `t`; 0 outside `[0, total_time()]`.
    pub fn speed(&self, t: f64) -> f64 {
        if t.is_nan() {
            return f64::NAN;
        }
        let total = self.total_time();
        if t <= 0.0 || t >= total {
            return 0.0;
        }
        let magnitude = if t < self.t_accel {
            self.accel * t
        } else if t < self.t_accel + self.t_cruise {
            self.peak_speed
        } else {
            self.decel * (total - t)
        };
        self.sign() * magnitude
    }

    /// Signed acceleration at time `t`: `±accel` on `[0, t_accel)`, 0 while
    /// cruising, `∓decel` on `[t_accel + t_cruise, total_time())`, 0 outside.
    pub fn acceleration(&self, t: f64) -> f64 {
        if t.is_nan() {
            return f64::NAN;
        }
        let total = self.total_time();
        if t < 0.0 || t >= total {
            return 0.0;
        }
        let magnitude = if t < self.t_accel {
            self.accel
        } else if t < self.t_accel + self.t_cruise {
            0.0
        } else {
            -self.decel
        };
        self.sign() * magnitude
    }

    /// One line for logs and UIs, e.g.
    /// `trapezoidal: accelerate 2.000 s, cruise 3.000 s at 1.000, decelerate 2.000 s (7.000 s)`
    /// or
    /// `triangular (top speed 1 not reached, peak 0.707): accelerate 1.414 s, decelerate 1.414 s (2.828 s)`.
    pub fn describe(&self) -> String {
        if self.triangular {
            format!(
                "triangular (top speed {} not reached, peak {:.3}): accelerate {:.3} s, \
                 decelerate {:.3} s ({:.3} s)",
                self.max_speed,
                self.peak_speed,
                self.t_accel,
                self.t_decel,
                self.total_time()
            )
        } else {
            format!(
                "trapezoidal: accelerate {:.3} s, cruise {:.3} s at {:.3}, decelerate {:.3} s \
                 ({:.3} s)",
                self.t_accel,
                self.t_cruise,
                self.peak_speed,
                self.t_decel,
                self.total_time()
            )
        }
    }
}

#[cfg(test)]
mod tests;
