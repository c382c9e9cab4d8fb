//! The `[render] title` template: text with the frame's time in it. `{t}` is the time with as
//! many decimals as the frame spacing needs; `{t:.Nf}` (N from 0 to [`MAX_PRECISION`]) with N
//! decimals, as Python and MATLAB's `sprintf('%.1f')` write it; `{{` and `}}` are literal
//! braces (a TeX group in a title is written `x_{{max}}`). Any other placeholder, and a lone
//! `}`, is refused when the scenario is loaded ([`check`]), so a frame never shows a template.
//!
//! Scenario data only: it formats a number into a string and knows nothing of drawing (the
//! TeX in the result is `wmr_draw`'s).

/// The most decimals `{t:.Nf}` accepts.
pub const MAX_PRECISION: usize = 9;

/// One piece of a parsed template.
#[derive(Clone, Debug, PartialEq)]
pub enum Piece {
    Text(String),
    /// The time, with this many decimals (`None`: the frame spacing's).
    Time(Option<usize>),
}

/// Why a template is refused: the message names the placeholder and what is accepted.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct TemplateError(pub String);

/// The pieces of `template`, or why it is refused.
pub fn parse(template: &str) -> Result<Vec<Piece>, TemplateError> {
    let mut out = Vec::new();
    let mut text = String::new();
    let mut rest = template;
    while let Some(i) = rest.find(['{', '}']) {
        text.push_str(&rest[..i]);
        let tail = &rest[i..];
        if let Some(r) = tail.strip_prefix("{{") {
            text.push('{');
            rest = r;
        } else if let Some(r) = tail.strip_prefix("}}") {
            text.push('}');
            rest = r;
        } else if tail.starts_with('}') {
            return Err(TemplateError(format!(
                "a lone `}}` at character {}: write `}}}}` for a literal brace (a TeX group: `x_{{{{max}}}}`)",
                template[..template.len() - tail.len()].chars().count() + 1
            )));
        } else {
            let Some(end) = tail.find('}') else {
                return Err(unknown(tail));
            };
            let placeholder = &tail[..=end];
            let precision = match &placeholder[1..end] {
                "t" => None,
                spec => Some(precision(spec).ok_or_else(|| unknown(placeholder))?),
            };
            if !text.is_empty() {
                out.push(Piece::Text(std::mem::take(&mut text)));
            }
            out.push(Piece::Time(precision));
            rest = &tail[end + 1..];
        }
    }
    text.push_str(rest);
    if !text.is_empty() {
        out.push(Piece::Text(text));
    }
    Ok(out)
}

/// The N of `t:.Nf`.
fn precision(spec: &str) -> Option<usize> {
    let n = spec.strip_prefix("t:.")?.strip_suffix('f')?;
    if n.is_empty() || n.len() > 1 || !n.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    n.parse().ok().filter(|&n| n <= MAX_PRECISION)
}

fn unknown(placeholder: &str) -> TemplateError {
    let shown: String = placeholder.chars().take(24).collect();
    TemplateError(format!(
        "`{}` is not a placeholder: a title may hold `{{t}}` (the time) or `{{t:.1f}}` (the time with 1 decimal; 0 to {MAX_PRECISION}); write `{{{{` and `}}}}` for literal braces (a TeX group: `x_{{{{max}}}}`)",
        wmr_base::shown::text(&shown)
    ))
}

/// Whether the title shows the time (`{t}` or `{t:.Nf}`).
pub fn shows_time(template: &str) -> bool {
    parse(template).is_ok_and(|p| p.iter().any(|p| matches!(p, Piece::Time(_))))
}

/// Whether `template` is a valid title template.
pub fn check(template: &str) -> Result<(), TemplateError> {
    parse(template).map(|_| ())
}

/// The title at time `t`: `{t}` with `decimals` decimals, `{t:.Nf}` with N. A template that
/// [`check`] refuses (never one from a loaded scenario) is shown as written.
pub fn format(template: &str, t: f64, decimals: usize) -> String {
    let Ok(pieces) = parse(template) else {
        return template.to_string();
    };
    let mut s = String::with_capacity(template.len() + 8);
    for p in pieces {
        match p {
            Piece::Text(text) => s.push_str(&text),
            Piece::Time(n) => {
                let n = n.unwrap_or(decimals);
                s.push_str(&std::format!("{t:.n$}"));
            }
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn placeholders_with_and_without_precision() {
        assert_eq!(format("t = {t} s", 12.5, 1), "t = 12.5 s");
        assert_eq!(format("t = {t:.2f} s", 12.5, 1), "t = 12.50 s");
        assert_eq!(format("t = {t:.0f} s", 12.5, 3), "t = 12 s");
        assert_eq!(format("{t:.1f}/{t}", 1.23456, 3), "1.2/1.235");
        assert_eq!(format("no time", 1.0, 1), "no time");
        assert_eq!(format("v_{{max}} {{t}}", 1.0, 1), "v_{max} {t}");
        assert!(shows_time("a {t:.2f}") && shows_time("{t}"));
        assert!(!shows_time("a {{t}}") && !shows_time("plain"));
    }

    #[test]
    fn unknown_placeholders_and_bad_formats_are_refused() {
        for bad in [
            "{x}", "{t:q}", "{t:.1}", "{t:.10f}", "{t:.f}", "{ t}", "a{t", "a}b", "{}",
        ] {
            let e = check(bad).expect_err(bad);
            assert!(
                e.0.contains("placeholder") || e.0.contains("lone"),
                "{bad}: {e}"
            );
        }
        assert!(check("{x}").unwrap_err().0.contains("`{x}`"));
        assert!(check("t = {t:.3f} s, {{}}").is_ok());
    }
}
