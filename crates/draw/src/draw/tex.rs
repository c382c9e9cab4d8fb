//! MATLAB's default TeX interpreter, the subset every title, axis label and legend entry goes
//! through: a label becomes [`Run`]s of plain text, each with a size and a baseline shift, that
//! `draw::text` measures and places for every backend (CPU, GPU, SVG/PDF) alike.
//!
//! What is interpreted, as MATLAB's `'tex'` interpreter does:
//! - `_x` and `^x` make the next character (or `\word` symbol) a subscript or superscript;
//!   `_{...}` and `^{...}` a whole group. Scripts are [`SCRIPT_SCALE`] times as large, shifted
//!   down by [`SUB_SHIFT`] or up by [`SUP_SHIFT`] of the size they sit on; they nest.
//! - `\alpha` ... `\omega`, the capitals MATLAB has (`\Gamma \Delta \Theta \Lambda \Xi \Pi
//!   \Sigma \Upsilon \Phi \Psi \Omega`) and the symbols of [`symbol`] (`\circ \pm \times \cdot
//!   \infty \leq \geq \neq \approx \rightarrow` ...) become their Unicode characters, which the
//!   embedded DejaVu Sans has.
//! - `\_ \^ \\ \{ \}` are the literal characters; `{` and `}` alone only group.
//! - An unknown `\word` (and a `\` before anything else) is drawn as written, as MATLAB does; a
//!   `_` or `^` with nothing after it, and an unmatched `}`, are drawn literally.
//!
//! Which strings are TeX is the caller's choice (`Primitive::Text`'s `tex` flag): titles, axis
//! labels and legend entries are; tick labels are not, and names that are not labels (run
//! names from file names, column names, paths) are put into labels through [`escape`], so they
//! stay literal. This module is a pure parser: it knows no font, pixels or backend.

/// Size of a sub- or superscript relative to the text it sits on (TeX's script size).
pub const SCRIPT_SCALE: f32 = 0.7;
/// How far a subscript's baseline drops, in units of the size it sits on.
pub const SUB_SHIFT: f32 = 0.22;
/// How far a superscript's baseline rises, in units of the size it sits on.
pub const SUP_SHIFT: f32 = 0.42;
/// Scripts nested deeper than this stay at this depth's size and shift.
const MAX_DEPTH: usize = 4;

/// A piece of a label drawn at one size on one baseline.
#[derive(Clone, Debug, PartialEq)]
pub struct Run {
    pub text: String,
    /// Size relative to the label's size (1 for the main line).
    pub scale: f32,
    /// Baseline shift in units of the label's size, positive up.
    pub rise: f32,
}

/// The runs of `label` read as MATLAB TeX; consecutive pieces on one baseline and size are one
/// run, so a label without TeX is one run holding the label unchanged.
pub fn runs(label: &str) -> Vec<Run> {
    let chars: Vec<char> = label.chars().collect();
    let mut p = Parser {
        chars: &chars,
        i: 0,
        out: Vec::new(),
    };
    p.sequence(Level::MAIN, false);
    p.out
}

/// `name` with every character TeX would interpret escaped, so [`runs`] gives it back
/// literally: for names put into a label (run and file names, column names).
pub fn escape(name: &str) -> String {
    let mut s = String::with_capacity(name.len());
    for c in name.chars() {
        if matches!(c, '_' | '^' | '\\' | '{' | '}') {
            s.push('\\');
        }
        s.push(c);
    }
    s
}

/// The character of a MATLAB TeX symbol name (the word after `\`), `None` for an unknown one.
pub fn symbol(word: &str) -> Option<char> {
    const GREEK: &str = "alpha α beta β gamma γ delta δ epsilon ε zeta ζ eta η \
        theta θ vartheta ϑ iota ι kappa κ lambda λ mu μ nu ν xi ξ pi π varpi ϖ rho ρ \
        sigma σ varsigma ς tau τ upsilon υ phi ϕ varphi φ chi χ psi ψ omega ω \
        Gamma Γ Delta Δ Theta Θ Lambda Λ Xi Ξ Pi Π Sigma Σ Upsilon ϒ Phi Φ Psi Ψ Omega Ω";
    const SYMBOLS: &str = "circ ∘ pm ± times × cdot · div ÷ infty ∞ partial ∂ nabla ∇ \
        leq ≤ geq ≥ neq ≠ approx ≈ equiv ≡ sim ∼ cong ≅ propto ∝ int ∫ surd √ \
        leftarrow ← rightarrow → uparrow ↑ downarrow ↓ leftrightarrow ↔ \
        Leftarrow ⇐ Rightarrow ⇒ Leftrightarrow ⇔ ldots … bullet • prime ′ \
        in ∈ subset ⊂ supset ⊃ subseteq ⊆ supseteq ⊇ cap ∩ cup ∪ forall ∀ exists ∃ \
        neg ¬ wedge ∧ vee ∨ perp ⊥ mid | oplus ⊕ otimes ⊗ oslash ⊘ copyright © \
        langle ⟨ rangle ⟩ aleph ℵ Re ℜ Im ℑ wp ℘ o ο 0 ∅ deg °";
    let mut words = GREEK.split_whitespace().chain(SYMBOLS.split_whitespace());
    while let (Some(name), Some(ch)) = (words.next(), words.next()) {
        if name == word {
            return ch.chars().next();
        }
    }
    None
}

/// Size and baseline of the text being read.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Level {
    scale: f32,
    rise: f32,
    depth: usize,
}

impl Level {
    const MAIN: Level = Level {
        scale: 1.0,
        rise: 0.0,
        depth: 0,
    };

    fn script(self, up: bool) -> Level {
        if self.depth >= MAX_DEPTH {
            return self;
        }
        let shift = if up { SUP_SHIFT } else { -SUB_SHIFT };
        Level {
            scale: self.scale * SCRIPT_SCALE,
            rise: self.rise + shift * self.scale,
            depth: self.depth + 1,
        }
    }
}

struct Parser<'a> {
    chars: &'a [char],
    i: usize,
    out: Vec<Run>,
}

impl Parser<'_> {
    fn push(&mut self, level: Level, s: &str) {
        if s.is_empty() {
            return;
        }
        match self.out.last_mut() {
            Some(r) if r.scale == level.scale && r.rise == level.rise => r.text.push_str(s),
            _ => self.out.push(Run {
                text: s.to_string(),
                scale: level.scale,
                rise: level.rise,
            }),
        }
    }

    /// Reads until the end, or until the `}` closing a group when `in_group`.
    fn sequence(&mut self, level: Level, in_group: bool) {
        while self.i < self.chars.len() {
            let c = self.chars[self.i];
            match c {
                '}' if in_group => {
                    self.i += 1;
                    return;
                }
                '{' => {
                    self.i += 1;
                    self.sequence(level, true);
                }
                '_' | '^' if self.i + 1 < self.chars.len() => {
                    self.i += 1;
                    self.atom(level.script(c == '^'));
                }
                '\\' => self.backslash(level),
                _ => {
                    self.i += 1;
                    self.push(level, c.encode_utf8(&mut [0; 4]));
                }
            }
        }
    }

    /// One script argument: a `{...}` group, a `\word` or escape, or one character.
    fn atom(&mut self, level: Level) {
        match self.chars[self.i] {
            '{' => {
                self.i += 1;
                self.sequence(level, true);
            }
            '\\' => self.backslash(level),
            c => {
                self.i += 1;
                self.push(level, c.encode_utf8(&mut [0; 4]));
            }
        }
    }

    /// At a `\`: an escaped character, a known symbol, or the backslash and word as written.
    fn backslash(&mut self, level: Level) {
        self.i += 1;
        let Some(&next) = self.chars.get(self.i) else {
            self.push(level, "\\");
            return;
        };
        if matches!(next, '_' | '^' | '\\' | '{' | '}') {
            self.i += 1;
            self.push(level, next.encode_utf8(&mut [0; 4]));
            return;
        }
        let start = self.i;
        if next.is_ascii_alphabetic() {
            while self
                .chars
                .get(self.i)
                .is_some_and(char::is_ascii_alphabetic)
            {
                self.i += 1;
            }
        } else if next == '0' {
            // `\0`, the empty set, is MATLAB's one symbol named by a digit.
            self.i += 1;
        }
        let word: String = self.chars[start..self.i].iter().collect();
        match symbol(&word) {
            Some(ch) => self.push(level, ch.encode_utf8(&mut [0; 4])),
            None => {
                self.push(level, "\\");
                self.push(level, &word);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plain(runs: &[Run]) -> Vec<(&str, f32, f32)> {
        runs.iter()
            .map(|r| (r.text.as_str(), r.scale, r.rise))
            .collect()
    }

    #[test]
    fn text_without_tex_is_one_run() {
        assert_eq!(plain(&runs("x, [m]")), [("x, [m]", 1.0, 0.0)]);
        assert!(runs("").is_empty());
    }

    #[test]
    fn subscripts_and_superscripts_are_smaller_and_shifted() {
        let r = runs("e_x");
        assert_eq!(plain(&r), [("e", 1.0, 0.0), ("x", 0.7, -SUB_SHIFT)]);
        let r = runs("v_{max}^2 m");
        assert_eq!(
            plain(&r),
            [
                ("v", 1.0, 0.0),
                ("max", 0.7, -SUB_SHIFT),
                ("2", 0.7, SUP_SHIFT),
                (" m", 1.0, 0.0)
            ]
        );
        // only the next character is the script
        assert_eq!(
            plain(&runs("x^23")),
            [("x", 1.0, 0.0), ("2", 0.7, SUP_SHIFT), ("3", 1.0, 0.0)]
        );
    }

    #[test]
    fn scripts_nest() {
        let r = runs("a_{b_c}");
        assert_eq!(r.len(), 3);
        assert!((r[2].scale - 0.49).abs() < 1e-6);
        assert!((r[2].rise - (-SUB_SHIFT - 0.7 * SUB_SHIFT)).abs() < 1e-6);
        // deep nesting stops shrinking
        let deep = runs("a_{b_{c_{d_{e_{f_{g}}}}}}");
        assert!(deep.last().unwrap().scale > 0.2);
    }

    #[test]
    fn greek_and_symbols() {
        assert_eq!(plain(&runs(r"\psi, [rad]")), [("ψ, [rad]", 1.0, 0.0)]);
        assert_eq!(runs(r"\Delta\Omega\omega\theta")[0].text, "ΔΩωθ");
        assert_eq!(
            plain(&runs(r"90^\circ")),
            [("90", 1.0, 0.0), ("∘", 0.7, SUP_SHIFT)]
        );
        assert_eq!(runs(r"a \pm b \times c \cdot d")[0].text, "a ± b × c · d");
        assert_eq!(
            plain(&runs(r"e_\psi")),
            [("e", 1.0, 0.0), ("ψ", 0.7, -SUB_SHIFT)]
        );
        assert_eq!(runs(r"\0")[0].text, "∅");
    }

    #[test]
    fn escapes_and_unknown_words_are_literal() {
        assert_eq!(runs(r"a\_b\^c\\d\{e\}")[0].text, r"a_b^c\d{e}");
        assert_eq!(runs(r"\foo bar")[0].text, r"\foo bar");
        assert_eq!(runs(r"50 \% ok\")[0].text, r"50 \% ok\");
        assert_eq!(runs("{ab}c")[0].text, "abc");
        assert_eq!(runs("x_")[0].text, "x_");
        assert_eq!(runs("a}b")[0].text, "a}b");
        assert_eq!(runs("a{b")[0].text, "ab");
    }

    #[test]
    fn escaped_names_come_back_literally() {
        for name in ["pure_pursuit", r"a^b\c{d}", "tracking_error_rms_m", "x_"] {
            let r = runs(&escape(name));
            assert_eq!(plain(&r), [(name, 1.0, 0.0)], "{name}");
        }
    }

    #[test]
    fn every_symbol_has_a_glyph_in_the_embedded_font() {
        let font = crate::draw::text::font();
        for w in [
            "alpha", "omega", "Omega", "Psi", "circ", "pm", "times", "cdot", "infty",
        ] {
            let c = symbol(w).unwrap();
            assert_ne!(font.lookup_glyph_index(c), 0, "{w} {c}");
        }
        let all = "αβγδεζηθϑικλμνξπϖρσςτυϕφχψωΓΔΘΛΞΠΣϒΦΨΩ∘±×·÷∞∂∇≤≥≠≈≡∼≅∝∫√←→↑↓↔⇐⇒⇔…•′∈⊂⊃⊆⊇∩∪∀∃¬∧∨⊥⊕⊗⊘©⟨⟩ℵℜℑ℘ο∅°";
        let missing: String = all
            .chars()
            .filter(|&c| font.lookup_glyph_index(c) == 0)
            .collect();
        assert!(missing.is_empty(), "no glyph for {missing}");
    }
}
