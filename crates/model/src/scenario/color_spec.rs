//! A colour as a scenario file writes it, wherever a colour is accepted (`[render]
//! body_color`, `path_color`, `reference_color`): a MATLAB colour letter or name (`"g"`,
//! `"green"`) or, as MATLAB takes them, an RGB triple `[0.2, 0.6, 0.2]` with each channel in
//! 0..1, or an RGBA quadruple whose fourth number is the opacity (0 transparent, 1 opaque).
//!
//! [`ColorSpec`] only reads the TOML value (a string, or a list of at most
//! [`MAX_READ`] numbers; longer lists are counted, not kept); [`resolve`] checks it into an
//! [`Rgba`] with a located error naming the key. It knows nothing of how colours are drawn.

use super::error::{Located, ScenarioError};
use super::file::S;
use wmr_base::color::{Rgba, matlab_color};

/// The most channel values kept while reading a list (a longer list is refused by its length).
pub const MAX_READ: usize = 4;

/// A colour value as written: a name, or a list of numbers (`len` counts them all).
#[derive(Clone, Debug, PartialEq)]
pub enum ColorSpec {
    Name(String),
    Channels { values: Vec<f64>, len: usize },
}

impl<'de> serde::Deserialize<'de> for ColorSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(SpecVisitor)
    }
}

struct SpecVisitor;

impl<'de> serde::de::Visitor<'de> for SpecVisitor {
    type Value = ColorSpec;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a MATLAB colour name such as \"g\" or an RGB triple such as [0.2, 0.6, 0.2]")
    }

    fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<ColorSpec, E> {
        Ok(ColorSpec::Name(v.to_string()))
    }

    fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<ColorSpec, A::Error> {
        let mut values = Vec::with_capacity(MAX_READ);
        let mut len = 0;
        while let Some(v) = seq.next_element::<f64>()? {
            if values.len() < MAX_READ {
                values.push(v);
            }
            len += 1;
        }
        Ok(ColorSpec::Channels { values, len })
    }
}

/// The colour `c` names; `default` when the key is absent. Errors point at the value and name
/// `key`.
pub fn resolve(
    loc: &Located,
    c: &Option<S<ColorSpec>>,
    key: &str,
    default: Rgba,
) -> Result<Rgba, ScenarioError> {
    let Some(c) = c else { return Ok(default) };
    match c.get_ref() {
        ColorSpec::Name(name) => matlab_color(name).ok_or_else(|| loc.at(c.span(), key, format!(
            "`{}` is not a MATLAB colour: use r, g, b, c, m, y, k, w, red, green, blue, cyan, magenta, yellow, black, white, or an RGB triple such as [0.2, 0.6, 0.2]",
            wmr_base::shown::text(name)
        ))),
        ColorSpec::Channels { values, len } => {
            if !(3..=4).contains(len) {
                return Err(loc.at(c.span(), key, format!(
                    "an RGB colour is 3 numbers [r, g, b] (or 4 with the opacity last), each from 0 to 1 (got {len} numbers)"
                )));
            }
            if let Some(v) = values.iter().find(|v| !(0.0..=1.0).contains(*v)) {
                return Err(loc.at(c.span(), key, format!(
                    "each channel of an RGB colour is from 0 to 1, as in MATLAB (got {v}; for 0..255 values divide by 255)"
                )));
            }
            let a = values.get(3).copied().unwrap_or(1.0);
            Ok([values[0] as f32, values[1] as f32, values[2] as f32, a as f32])
        }
    }
}
