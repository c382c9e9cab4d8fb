//! Clap value parsers shared by the subcommands' flags: the only place where a flag's text
//! becomes a number, with `Result<_, String>` as clap's value-parser contract wants. They know
//! nothing of what the numbers mean; and `--renderer`'s value enum.

use wmr_app::scenario::RendererChoice;

/// `--renderer`'s values, as clap lists them (the library's [`RendererChoice`] knows no clap).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum RendererArg {
    /// A hardware GPU when there is one, the embedded CPU renderer otherwise.
    Auto,
    /// A GPU adapter (hardware, or a software driver such as Mesa's lavapipe).
    Gpu,
    /// The embedded CPU renderer (tiny-skia): the same bytes on every machine.
    Cpu,
}

impl From<RendererArg> for RendererChoice {
    fn from(r: RendererArg) -> Self {
        match r {
            RendererArg::Auto => RendererChoice::Auto,
            RendererArg::Gpu => RendererChoice::Gpu,
            RendererArg::Cpu => RendererChoice::Cpu,
        }
    }
}

/// Clap value parser: a finite number > 0.
pub fn positive(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("`{s}` is not a number"))?;
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(format!("must be positive (got {v})"))
    }
}

/// Clap value parser: a finite number >= 0.
pub fn non_negative(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("`{s}` is not a number"))?;
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(format!("must be a number >= 0 (got {v})"))
    }
}

/// Clap value parser: a number in 0..=1.
pub fn unit_interval(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("`{s}` is not a number"))?;
    if (0.0..=1.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!("{v} is not between 0 and 1"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_parsers_refuse_what_they_should() {
        assert_eq!(positive("0.5"), Ok(0.5));
        assert!(positive("0").is_err() && positive("-1").is_err() && positive("inf").is_err());
        assert!(positive("NaN").is_err() && positive("x").is_err());
        assert_eq!(non_negative("0"), Ok(0.0));
        assert!(non_negative("-0.1").is_err() && non_negative("NaN").is_err());
        assert_eq!(unit_interval("1"), Ok(1.0));
        assert!(unit_interval("1.01").is_err() && unit_interval("NaN").is_err());
    }
}
