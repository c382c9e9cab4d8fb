//! MATLAB's colour letters and line specifications ('b--', 'r-', 'm:', 'ko'), so a lecture's
//! plotting commands carry over with the colours MATLAB draws.

/// Straight (not premultiplied) RGBA, each channel 0..1.
pub type Rgba = [f32; 4];

pub const BLACK: Rgba = [0.0, 0.0, 0.0, 1.0];
pub const WHITE: Rgba = [1.0, 1.0, 1.0, 1.0];

/// A MATLAB colour by letter or long name: 'r' [1 0 0], 'g' [0 1 0], 'b' [0 0 1], 'c' [0 1 1],
/// 'm' [1 0 1], 'y' [1 1 0], 'k' [0 0 0], 'w' [1 1 1].
pub fn matlab_color(name: &str) -> Option<Rgba> {
    let rgb = match name {
        "r" | "red" => [1.0, 0.0, 0.0],
        "g" | "green" => [0.0, 1.0, 0.0],
        "b" | "blue" => [0.0, 0.0, 1.0],
        "c" | "cyan" => [0.0, 1.0, 1.0],
        "m" | "magenta" => [1.0, 0.0, 1.0],
        "y" | "yellow" => [1.0, 1.0, 0.0],
        "k" | "black" => [0.0, 0.0, 0.0],
        "w" | "white" => [1.0, 1.0, 1.0],
        _ => return None,
    };
    Some([rgb[0], rgb[1], rgb[2], 1.0])
}

/// The colour scaled towards black, for outlines of filled shapes.
pub fn darker(c: Rgba, factor: f32) -> Rgba {
    [c[0] * factor, c[1] * factor, c[2] * factor, c[3]]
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
    pub fn parse(spec: &str) -> Result<Self, String> {
        let mut color = None;
        let mut style = None;
        let mut marker = None;
        let chars: Vec<char> = spec.chars().collect();
        let mut i = 0;
        while i < chars.len() {
            let c = chars[i];
            let next = chars.get(i + 1).copied();
            let mut set_style = |s: LineStyle, n: usize| -> Result<usize, String> {
                if style.replace(s).is_some() {
                    return Err(format!("line spec `{spec}` has two line styles"));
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
                            return Err(format!("line spec `{spec}` has two markers"));
                        }
                    } else if let Some(col) = matlab_color(&c.to_string()) {
                        if color.replace(col).is_some() {
                            return Err(format!("line spec `{spec}` has two colours"));
                        }
                    } else {
                        return Err(format!(
                            "line spec `{spec}`: `{c}` is not a MATLAB colour (r g b c m y k w), style (- -- : -.) or marker (o s d + x * . ^)"
                        ));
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
    fn matlab_letters_are_matlab_values() {
        assert_eq!(matlab_color("g"), Some([0.0, 1.0, 0.0, 1.0]));
        assert_eq!(matlab_color("b"), Some([0.0, 0.0, 1.0, 1.0]));
        assert_eq!(matlab_color("magenta"), Some([1.0, 0.0, 1.0, 1.0]));
        assert_eq!(matlab_color("q"), None);
    }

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
        assert!(LineSpec::parse("bq").unwrap_err().contains("`q`"));
        assert!(LineSpec::parse("rb").is_err());
        assert!(LineSpec::parse("---").is_err());
    }
}
