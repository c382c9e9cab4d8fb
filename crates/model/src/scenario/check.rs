//! Value checks shared by every table: positive, finite and not-negative numbers, arrays of an
//! exact length, and the rounding used when a message suggests a value.
//!
//! Knows only a value, its span and its key; nothing about which table asks or why.

use super::error::{Located, ScenarioError};
use super::file::S;

/// A positive, finite number. `unit` names it in the message; empty when the key's
/// documentation gives it.
pub(super) fn positive(
    loc: &Located,
    v: &S<f64>,
    key: &str,
    unit: &str,
) -> Result<f64, ScenarioError> {
    let x = *v.get_ref();
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(loc.at(
            v.span(),
            key,
            if unit.is_empty() {
                format!("must be positive and finite (got {x})")
            } else {
                format!("must be a positive, finite number of {unit} (got {x})")
            },
        ))
    }
}

/// Any finite number.
pub(super) fn finite(loc: &Located, v: &S<f64>, key: &str) -> Result<f64, ScenarioError> {
    let x = *v.get_ref();
    if x.is_finite() {
        Ok(x)
    } else {
        Err(loc.at(v.span(), key, format!("must be finite (got {x})")))
    }
}

/// A finite number, zero allowed.
pub(super) fn not_negative(loc: &Located, v: &S<f64>, key: &str) -> Result<f64, ScenarioError> {
    let x = *v.get_ref();
    if x.is_finite() && x >= 0.0 {
        Ok(x)
    } else {
        Err(loc.at(v.span(), key, "must be finite and not negative"))
    }
}

/// Exactly `N` values. `what` names them in the message, e.g. `"numbers [u, v, r]"`.
pub(super) fn exact<T: Copy, const N: usize>(
    loc: &Located,
    v: &S<Vec<T>>,
    key: &str,
    what: &str,
) -> Result<[T; N], ScenarioError> {
    <[T; N]>::try_from(v.get_ref().as_slice()).map_err(|_| {
        loc.at(
            v.span(),
            key,
            format!("expected {N} {what}, got {}", v.get_ref().len()),
        )
    })
}

/// Exactly `N` finite numbers (see [`exact`]).
pub(super) fn numbers<const N: usize>(
    loc: &Located,
    v: &S<Vec<f64>>,
    key: &str,
    what: &str,
) -> Result<[f64; N], ScenarioError> {
    let values = exact::<f64, N>(loc, v, key, &format!("numbers {what}"))?;
    all_finite(loc, &values, v.span(), key)?;
    Ok(values)
}

/// Every value finite; the message names the first that is not.
pub(super) fn all_finite(
    loc: &Located,
    values: &[f64],
    span: std::ops::Range<usize>,
    key: &str,
) -> Result<(), ScenarioError> {
    match values.iter().find(|x| !x.is_finite()) {
        Some(x) => Err(loc.at(span, key, format!("values must be finite (got {x})"))),
        None => Ok(()),
    }
}

/// Trims the round-off of `k * dt` for display (0.30000000000000004 -> 0.3).
pub(super) fn round_sig(x: f64) -> f64 {
    let p = 10f64.powi(12 - x.abs().log10().ceil() as i32);
    (x * p).round() / p
}
