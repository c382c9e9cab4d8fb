//! Text inside HTML and XML (the overview page, the comparison report, SVG plots): one escape
//! for all three, so a name, label or description from a scenario can never become markup.
//! Knows nothing of what the documents hold.

/// Text for character data and attribute values of HTML5 and XML 1.0: the five markup
/// characters as references (`&#39;` for the apostrophe, which both read), and the characters
/// XML 1.0 cannot hold (control characters other than tab, newline and carriage return, and
/// U+FFFE/U+FFFF) replaced by U+FFFD, one for one, so that text placed character by character
/// keeps each character's place.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            '\t' | '\n' | '\r' => out.push(c),
            c if (c as u32) < 0x20 || c == '\u{FFFE}' || c == '\u{FFFF}' => out.push('\u{FFFD}'),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::escape;

    #[test]
    fn markup_characters_become_references_and_control_characters_placeholders() {
        assert_eq!(
            escape("a<b & \"c\" 'd'>"),
            "a&lt;b &amp; &quot;c&quot; &#39;d&#39;&gt;"
        );
        assert_eq!(escape("x\u{1}y\tz\u{FFFF}"), "x\u{FFFD}y\tz\u{FFFD}");
        assert_eq!(escape("ψ = 1.5"), "ψ = 1.5");
    }
}
