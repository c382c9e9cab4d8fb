//! Errors that point at a file, a line, a column and a key, for every TOML file wmr reads
//! (scenarios, sweep files, golden manifests): turns byte spans into 1-based lines and columns,
//! shows the offending line (a window of it when long), and displays as
//! `FILE:LINE:COL: key `KEY`: MESSAGE` followed by that line. Names from outside (the file's
//! path, a key the file spelled, the line) are shown through `shown`, so none can start a line
//! of its own in a terminal or a CI log. Knows nothing of what any table or key means.

use std::fmt;
use std::ops::Range;

use crate::shown::text;

/// An invalid file, located. Displays as `FILE:LINE:COL: key `KEY`: MESSAGE` followed by the
/// offending source line, so a user can find and fix it without reading code.
#[derive(Debug, Clone, PartialEq)]
pub struct LocatedError {
    pub file: String,
    /// 1-based line and column, when the error has a place in the file.
    pub line: Option<usize>,
    pub column: Option<usize>,
    /// Dotted key path such as `robot.wheel_radius` or `segment[2].duration`.
    pub key: Option<String>,
    pub message: String,
    /// The source line the error points at, for display.
    pub source_line: Option<String>,
}

impl std::error::Error for LocatedError {}

impl fmt::Display for LocatedError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", text(&self.file))?;
        if let (Some(l), Some(c)) = (self.line, self.column) {
            write!(f, ":{l}:{c}")?;
        }
        write!(f, ": ")?;
        if let Some(k) = &self.key {
            write!(f, "key `{}`: ", text(k))?;
        }
        // Messages are one line: a name from the file quoted in one (an unknown key) is
        // escaped with the rest.
        write!(f, "{}", text(&self.message))?;
        if let (Some(l), Some(src)) = (self.line, &self.source_line) {
            write!(f, "\n{l:>5} | {}", text(src))?;
        }
        Ok(())
    }
}

/// Builds errors against one source text (the scenario's and the manifest's readers add their
/// own ways of turning a TOML error into one).
pub struct Source<'a> {
    pub file: &'a str,
    pub src: &'a str,
}

impl Source<'_> {
    pub fn error(
        &self,
        span: Option<Range<usize>>,
        key: Option<String>,
        message: impl Into<String>,
    ) -> LocatedError {
        let place =
            span.filter(|r| r.start <= self.src.len() && self.src.is_char_boundary(r.start));
        let (line, column, source_line) = match place {
            Some(r) => {
                let before = &self.src[..r.start];
                let line = before.matches('\n').count() + 1;
                let line_start = before.rfind('\n').map_or(0, |i| i + 1);
                let column = self.src[line_start..r.start].chars().count() + 1;
                let text = self.src[line_start..]
                    .lines()
                    .next()
                    .unwrap_or("")
                    .trim_end();
                (Some(line), Some(column), Some(excerpt(text, column)))
            }
            None => (None, None, None),
        };
        LocatedError {
            file: self.file.to_string(),
            line,
            column,
            key,
            message: message.into(),
            source_line,
        }
    }
}

/// The most characters of a source line shown under an error.
pub const SHOWN: usize = 160;

/// `line` as shown under an error: a window of [`SHOWN`] characters around `column` (from 1)
/// when it is longer, marked with "..." where it was cut.
pub fn excerpt(line: &str, column: usize) -> String {
    let len = line.chars().count();
    if len <= SHOWN {
        return line.to_string();
    }
    let start = column.saturating_sub(1 + SHOWN / 4).min(len - SHOWN);
    let mut out: String = line.chars().skip(start).take(SHOWN).collect();
    if start > 0 {
        out.insert_str(0, "...");
    }
    if start + SHOWN < len {
        out.push_str("...");
    }
    out
}

/// The `key` of a `key = value` line containing byte `offset`.
pub fn key_on_line(src: &str, offset: usize) -> Option<String> {
    let offset = offset.min(src.len());
    let start = src.get(..offset)?.rfind('\n').map_or(0, |i| i + 1);
    let line = src[start..].lines().next()?;
    let (k, _) = line.split_once('=')?;
    let k = k.trim().trim_matches('"');
    (!k.is_empty() && !k.starts_with('[')).then(|| k.to_string())
}

// The ways scenario files build located errors (the manifest's reader maps TOML errors its
// own way, in `compare::manifest::located`).
impl Source<'_> {
    pub fn at(
        &self,
        span: Range<usize>,
        key: impl Into<String>,
        message: impl Into<String>,
    ) -> LocatedError {
        self.error(Some(span), Some(key.into()), message)
    }

    /// Turns a TOML or serde error into a located one, naming the closest valid key or value
    /// when the file used an unknown one.
    pub fn from_toml(&self, e: &toml::de::Error) -> LocatedError {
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
    fn lines_and_columns_are_one_based() {
        let src = "a = 1\nbb = 2\n";
        let l = Source {
            file: "f.toml",
            src,
        };
        let e = l.error(Some(11..12), Some("bb".into()), "bad");
        assert_eq!((e.line, e.column), (Some(2), Some(6)));
        assert_eq!(e.to_string(), "f.toml:2:6: key `bb`: bad\n    2 | bb = 2");
        // A span inside a character, or past the end, has no place.
        let l = Source {
            file: "f",
            src: "é",
        };
        assert_eq!(l.error(Some(1..2), None, "x").line, None);
        assert_eq!(l.error(Some(9..9), None, "x").line, None);
    }

    #[test]
    fn long_source_lines_are_cut_around_the_column() {
        let line = format!("x = \"{}\"", "t+".repeat(1000));
        let l = Source {
            file: "f.toml",
            src: &line,
        };
        let shown = l.error(Some(0..1), None, "bad").source_line.unwrap();
        assert!(
            shown.starts_with("x = \"t+") && shown.ends_with("..."),
            "{shown}"
        );
        assert_eq!(shown.chars().count(), SHOWN + 3);
        let shown = l.error(Some(1000..1001), None, "bad").source_line.unwrap();
        assert!(
            shown.starts_with("...") && shown.ends_with("..."),
            "{shown}"
        );
        assert_eq!(excerpt("short", 3), "short");
    }

    #[test]
    fn the_key_of_a_line() {
        let src = "[render]\n\"size\" = [1, 2]\n";
        assert_eq!(key_on_line(src, 12).as_deref(), Some("size"));
        assert_eq!(key_on_line(src, 2), None);
    }
}
