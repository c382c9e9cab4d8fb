//! Numbers for people: fixed decimals without a minus sign on a value that rounds to zero
//! (`-0.00001` with four decimals prints `0.0000`, not `-0.0000`). For the terminal and the
//! summaries written in words; files meant for machines keep full precision instead.

use std::fmt;

/// `value` with `decimals` digits after the point; a result of zero never carries a sign.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fixed(pub f64, pub usize);

impl fmt::Display for Fixed {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let Fixed(value, decimals) = *self;
        let text = format!("{value:.decimals$}");
        let unsigned = match text.strip_prefix('-') {
            Some(rest) if rest.bytes().all(|b| b == b'0' || b == b'.') => rest,
            _ => &text,
        };
        f.pad(unsigned)
    }
}

#[cfg(test)]
mod tests {
    use super::Fixed;

    #[test]
    fn values_that_round_to_zero_lose_their_sign() {
        assert_eq!(Fixed(-0.00001, 4).to_string(), "0.0000");
        assert_eq!(Fixed(-0.0, 2).to_string(), "0.00");
        assert_eq!(Fixed(-0.0, 0).to_string(), "0");
        assert_eq!(Fixed(-0.00005, 4).to_string(), "-0.0001");
        assert_eq!(Fixed(-1.25, 1).to_string(), "-1.2");
        assert_eq!(Fixed(1.23456, 3).to_string(), "1.235");
        assert_eq!(format!("{:>8}", Fixed(-0.0001, 2)), "    0.00");
        assert_eq!(Fixed(f64::NAN, 2).to_string(), "NaN");
        assert_eq!(Fixed(f64::NEG_INFINITY, 2).to_string(), "-inf");
    }
}
