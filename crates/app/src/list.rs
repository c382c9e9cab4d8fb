//! `wmr list`: the built-in scenarios with their descriptions, as the text the CLI prints.

use std::fmt::Write as _;

use wmr_model::scenario::{Scenario, builtin};

/// The built-in scenarios, one a line: name, description, and which is the default.
pub fn list_text() -> String {
    let mut s = String::new();
    for b in builtin::ALL {
        let desc = Scenario::parse(b.source, b.name, b.name)
            .ok()
            .and_then(|sc| sc.description)
            .unwrap_or_default();
        let mark = if b.name == builtin::DEFAULT {
            " (default)"
        } else {
            ""
        };
        let _ = writeln!(s, "{:<24} {desc}{mark}", b.name);
    }
    s
}
