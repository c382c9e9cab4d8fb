//! Manifest errors that point at a file, a line, a column and a key, shown as scenario errors
//! are (`FILE:LINE:COL: key `KEY`: MESSAGE`, then the line): turns TOML spans into lines and
//! columns, and knows nothing of what any key means.

use std::fmt;
use std::ops::Range;

use crate::shown::text;

/// An invalid manifest, located.
#[derive(Debug, Clone, PartialEq)]
pub struct Located {
    pub file: String,
    /// 1-based line and column, when the error has a place in the file.
    pub line: Option<usize>,
    pub column: Option<usize>,
    /// Dotted key such as `render.size` or `image[2].sha256`.
    pub key: Option<String>,
    pub message: String,
    /// The manifest line the error points at (at most [`SHOWN`] characters of it).
    pub source_line: Option<String>,
}

impl std::error::Error for Located {}

impl fmt::Display for Located {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", text(&self.file))?;
        if let (Some(l), Some(c)) = (self.line, self.column) {
            write!(f, ":{l}:{c}")?;
        }
        write!(f, ": ")?;
        if let Some(k) = &self.key {
            write!(f, "key `{}`: ", text(k))?;
        }
        write!(f, "{}", text(&self.message))?;
        if let (Some(l), Some(src)) = (self.line, &self.source_line) {
            write!(f, "\n{l:>5} | {}", text(src))?;
        }
        Ok(())
    }
}

/// The most characters of a manifest line shown under an error.
const SHOWN: usize = 160;

/// Builds errors against one manifest's text.
pub struct Source<'a> {
    pub file: &'a str,
    pub src: &'a str,
}

impl Source<'_> {
    pub fn error(
        &self,
        span: Option<Range<usize>>,
        key: Option<String>,
        message: String,
    ) -> Located {
        let place =
            span.filter(|r| r.start <= self.src.len() && self.src.is_char_boundary(r.start));
        let (line, column, source_line) = match place {
            Some(r) => {
                let before = &self.src[..r.start];
                let line_start = before.rfind('\n').map_or(0, |i| i + 1);
                let shown: String = self.src[line_start..]
                    .lines()
                    .next()
                    .unwrap_or("")
                    .trim_end()
                    .chars()
                    .take(SHOWN)
                    .collect();
                (
                    Some(before.matches('\n').count() + 1),
                    Some(self.src[line_start..r.start].chars().count() + 1),
                    Some(shown),
                )
            }
            None => (None, None, None),
        };
        Located {
            file: self.file.to_string(),
            line,
            column,
            key,
            message,
            source_line,
        }
    }

    /// A TOML or serde error, located; the key is the missing or unknown one when the message
    /// names it, else the key of the line the error is on.
    pub fn toml_error(&self, e: &toml::de::Error) -> Located {
        let msg = e.message().trim().to_string();
        let named = |prefix: &str| {
            msg.strip_prefix(prefix)
                .and_then(|r| r.split('`').next())
                .map(str::to_string)
        };
        if let Some(field) = named("missing field `") {
            // Reported against the table that lacks it: its start, or no line for the top.
            let span = e.span().filter(|r| r.start > 0);
            let message = format!("missing required key `{field}`");
            return self.error(span, Some(field), message);
        }
        let key = named("unknown field `")
            .or_else(|| e.span().and_then(|r| key_on_line(self.src, r.start)));
        self.error(e.span(), key, msg)
    }
}

/// The `key` of a `key = value` line containing byte `offset`.
fn key_on_line(src: &str, offset: usize) -> Option<String> {
    let offset = offset.min(src.len());
    let start = src.get(..offset)?.rfind('\n').map_or(0, |i| i + 1);
    let line = src[start..].lines().next()?;
    let (k, _) = line.split_once('=')?;
    let k = k.trim().trim_matches('"');
    (!k.is_empty() && !k.starts_with('[')).then(|| k.to_string())
}
