//! Manifest errors that point at a file, a line, a column and a key, shown as scenario errors
//! are (`FILE:LINE:COL: key `KEY`: MESSAGE`, then the line): `located`'s error, built from a
//! TOML or serde error. Knows nothing of what any key means.

use crate::located::key_on_line;
pub use crate::located::{LocatedError as Located, Source};

// The manifest's way of locating a TOML error; the type is `located`'s, so this inherent
// method lives here beside the manifest code that uses it.
impl Source<'_> {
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
