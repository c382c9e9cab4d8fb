//! MATLAB's line specifications ('b--', 'r-', 'm:', 'ko'): a colour letter, a line style and a
//! marker, so a lecture's plotting commands carry over with the styles MATLAB draws.

use wmr_base::color::{Rgba, matlab_color};

/// Why a line spec does not parse.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum LineSpecError {
    #[error("line spec `{spec}` has two {what}")]
    Twice { spec: String, what: &'static str },
    #[error(
        "line spec `{spec}`: `{found}` is not a MATLAB colour (r g b c m y k w), style (- -- : -.) or marker (o s d + x * . ^)"
    )]
    Unknown { spec: String, found: char },
}

/// Line styles of a MATLAB line spec.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LineStyle {
    Solid,
    Dashed,
    Dotted,
    DashDot,
    /// Markers only.
    None,
}

impl LineStyle {
    /// On/off lengths in multiples of the line width (None for solid).
    pub fn dash_pattern(self, width_px: f32) -> Option<Vec<f32>> {
        let w = width_px.max(1.0);
        match self {
            Self::Solid | Self::None => None,
            Self::Dashed => Some(vec![6.0 * w, 4.0 * w]),
            Self::Dotted => Some(vec![1.0 * w, 2.5 * w]),
            Self::DashDot => Some(vec![6.0 * w, 3.0 * w, 1.0 * w, 3.0 * w]),
        }
    }
}

/// Marker shapes of a MATLAB line spec.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Marker {
    Circle,
    Square,
    Diamond,
    Plus,
    Cross,
    Star,
    Point,
    TriangleUp,
}

/// A parsed line spec: optional colour, a style, an optional marker.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LineSpec {
    pub color: Option<Rgba>,
    pub style: LineStyle,
    pub marker: Option<Marker>,
}

impl LineSpec {
    /// Parses MATLAB's line spec grammar: any order of one colour letter, one style
    /// ('-', '--', ':', '-.') and one marker ('o', 's', 'd', '+', 'x', '*', '.', '^'). With a
    /// marker and no style the line is not drawn, as in MATLAB.
    pub fn parse(spec: &str) -> Result<Self, LineSpecError> {
        let mut color = None;
        let mut style = None;
        let mut marker = None;
        let chars: Vec<char> = spec.chars().collect();
        let mut i = 0;
        while i < chars.len() {
            let c = chars[i];
            let next = chars.get(i + 1).copied();
            let mut set_style = |s: LineStyle, n: usize| -> Result<usize, LineSpecError> {
                if style.replace(s).is_some() {
                    return Err(LineSpecError::Twice {
                        spec: spec.into(),
                        what: "line styles",
                    });
                }
                Ok(n)
            };
            let used = match (c, next) {
                ('-', Some('-')) => set_style(LineStyle::Dashed, 2)?,
                ('-', Some('.')) => set_style(LineStyle::DashDot, 2)?,
                ('-', _) => set_style(LineStyle::Solid, 1)?,
                (':', _) => set_style(LineStyle::Dotted, 1)?,
                _ => {
                    let m = match c {
                        'o' => Some(Marker::Circle),
                        's' => Some(Marker::Square),
                        'd' => Some(Marker::Diamond),
                        '+' => Some(Marker::Plus),
                        'x' => Some(Marker::Cross),
                        '*' => Some(Marker::Star),
                        '.' => Some(Marker::Point),
                        '^' => Some(Marker::TriangleUp),
                        _ => None,
                    };
                    if let Some(m) = m {
                        if marker.replace(m).is_some() {
                            return Err(LineSpecError::Twice {
                                spec: spec.into(),
                                what: "markers",
                            });
                        }
                    } else if let Some(col) = matlab_color(&c.to_string()) {
                        if color.replace(col).is_some() {
                            return Err(LineSpecError::Twice {
                                spec: spec.into(),
                                what: "colours",
                            });
                        }
                    } else {
                        return Err(LineSpecError::Unknown {
                            spec: spec.into(),
                            found: c,
                        });
                    }
                    1
                }
            };
            i += used;
        }
        let style = style.unwrap_or(if marker.is_some() {
            LineStyle::None
        } else {
            LineStyle::Solid
        });
        Ok(Self {
            color,
            style,
            marker,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_specs_parse_like_matlab() {
        let s = LineSpec::parse("b--").unwrap();
        assert_eq!(
            (s.color, s.style, s.marker),
            (matlab_color("b"), LineStyle::Dashed, None)
        );
        let s = LineSpec::parse("r-").unwrap();
        assert_eq!(s.style, LineStyle::Solid);
        let s = LineSpec::parse("m-.").unwrap();
        assert_eq!(s.style, LineStyle::DashDot);
        let s = LineSpec::parse("ko").unwrap();
        assert_eq!((s.style, s.marker), (LineStyle::None, Some(Marker::Circle)));
        let s = LineSpec::parse(":x").unwrap();
        assert_eq!(
            (s.style, s.marker, s.color),
            (LineStyle::Dotted, Some(Marker::Cross), None)
        );
        assert!(
            LineSpec::parse("bq")
                .unwrap_err()
                .to_string()
                .contains("`q`")
        );
        assert!(LineSpec::parse("rb").is_err());
        assert!(LineSpec::parse("---").is_err());
    }
}
