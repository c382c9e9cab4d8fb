//! Scenario errors that point at a file, a line and a key: `located`'s error, built from TOML
//! and serde errors with the closest valid key or value named when the file used an unknown
//! one. It must not know what any table or key means.

use std::ops::Range;

/// An invalid scenario: the located error every TOML file of wmr's gives.
pub use crate::located::LocatedError as ScenarioError;
/// Builds errors against one scenario's text.
pub use crate::located::Source as Located;
use crate::located::key_on_line;

// Scenario-specific ways of building located errors; the type is `located`'s, so these
// inherent methods live here beside the scenario code that uses them.
impl Located<'_> {
    pub fn at(
        &self,
        span: Range<usize>,
        key: impl Into<String>,
        message: impl Into<String>,
    ) -> ScenarioError {
        self.error(Some(span), Some(key.into()), message)
    }

    /// Turns a TOML or serde error into a located one, naming the closest valid key or value
    /// when the file used an unknown one.
    pub fn from_toml(&self, e: &toml::de::Error) -> ScenarioError {
        let msg = e.message().trim().to_string();
        let span = e.span();
        let mut key = None;
        let mut message = msg.clone();
        if let Some((what, got, expected)) = parse_unknown(&msg) {
            key = (what == "field").then(|| got.clone());
            message = match closest(&got, &expected) {
                Some(best) => format!(
                    "unknown {what} `{got}`; did you mean `{best}`? (valid: {})",
                    expected.join(", ")
                ),
                None => format!("unknown {what} `{got}` (valid: {})", expected.join(", ")),
            };
        } else if let Some(field) = msg
            .strip_prefix("missing field `")
            .and_then(|r| r.split('`').next())
        {
            key = Some(field.to_string());
            message = format!("missing required key `{field}`");
        } else if let Some(r) = &span {
            key = key_on_line(self.src, r.start);
        }
        // A missing key at top level is reported against the whole document: no useful line.
        let span =
            span.filter(|r| !(key.is_some() && message.starts_with("missing") && r.start == 0));
        self.error(span, key, message)
    }
}

/// `unknown field `x`, expected one of `a`, `b`` -> ("field", "x", ["a", "b"]).
fn parse_unknown(msg: &str) -> Option<(String, String, Vec<String>)> {
    let rest = msg.strip_prefix("unknown ")?;
    let (what, rest) = rest.split_once(" `")?;
    let (got, rest) = rest.split_once('`')?;
    let expected = rest
        .split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect();
    Some((what.to_string(), got.to_string(), expected))
}

/// The valid name most like `got`, if any is close enough to be a likely typo.
pub fn closest(got: &str, valid: &[String]) -> Option<String> {
    valid
        .iter()
        .map(|v| (strsim::jaro_winkler(got, v), v))
        .filter(|(score, _)| *score >= 0.8)
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, v)| v.clone())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_field_message_is_parsed() {
        let (what, got, exp) =
            parse_unknown("unknown field `wheel_radus`, expected one of `kind`, `wheel_radius`")
                .unwrap();
        assert_eq!((what.as_str(), got.as_str()), ("field", "wheel_radus"));
        assert_eq!(exp, vec!["kind", "wheel_radius"]);
        assert_eq!(
            closest("wheel_radus", &exp).as_deref(),
            Some("wheel_radius")
        );
        assert_eq!(closest("zzz", &exp), None);
    }

    #[test]
    fn at_names_the_key() {
        let l = Located {
            file: "f.toml",
            src: "a = 1\nbb = 2\n",
        };
        assert_eq!(
            l.at(11..12, "bb", "bad").to_string(),
            "f.toml:2:6: key `bb`: bad\n    2 | bb = 2"
        );
    }
}
