//! Colours: straight RGBA in 0..1, MATLAB's colour letters and names, and the darker shade of
//! a fill used for its outline. Shared by layout ([`wmr_draw::plot`], [`wmr_draw::view`]), scenario
//! checks and every renderer; it knows nothing of how colours reach pixels.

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
}
