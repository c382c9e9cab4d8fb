//! Manifest errors that point at a file, a line, a column and a key, shown as scenario errors
//! are (`FILE:LINE:COL: key `KEY`: MESSAGE`, then the line): `located`'s error, built from a
//! TOML or serde error. Knows nothing of what any key means.

use wmr_base::located::key_on_line;
pub use wmr_base::located::{LocatedError as Located, Source};

/// A TOML or serde error in a manifest, located; the key is the missing or unknown one when
/// the message names it, else the key of the line the error is on. (Scenario files name the
/// closest valid key instead: `Source::from_toml`.)
pub fn toml_error(loc: &Source<'_>, e: &toml::de::Error) -> Located {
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
        return loc.error(span, Some(field), message);
    }
    let key =
        named("unknown field `").or_else(|| e.span().and_then(|r| key_on_line(loc.src, r.start)));
    loc.error(e.span(), key, msg)
}
