//! Text for terminals and CI logs: names that come from outside (file names, paths, scenario
//! keys, manifest entries) are shown with their control characters as escapes, so that a name
//! can neither start a new line nor move the cursor, retitle the terminal or clear it; and no
//! line wmr prints begins with a CI runner's control syntax (GitHub Actions' `::command::`,
//! Azure Pipelines' `##vso[` and `##[`), which runners act on when a line starts with it.
//!
//! [`text`] and [`path`] are for a name inside a message; [`lines`] is the last step before a
//! message reaches stdout or stderr ([`say`], and `main`'s error line). Knows nothing of what
//! the names mean.

use std::borrow::Cow;
use std::path::Path;

/// Whether `c` must not reach a terminal as it is: C0 and C1 controls, DEL, and the Unicode
/// line, paragraph and bidirectional-override characters that reorder what a reader sees.
fn unsafe_char(c: char) -> bool {
    c.is_control()
        || matches!(
            c,
            '\u{2028}' | '\u{2029}' | '\u{200E}' | '\u{200F}' | '\u{202A}'..='\u{202E}'
                | '\u{2066}'..='\u{2069}'
        )
}

/// `s` with every control character shown as an escape (`\n`, `\r`, `\t`, `\x1b`, `\u{2028}`).
/// Backslashes are kept as they are, so Windows-style names stay readable.
pub fn text(s: &str) -> Cow<'_, str> {
    if !s.chars().any(unsafe_char) {
        return Cow::Borrowed(s);
    }
    let mut out = String::with_capacity(s.len() + 8);
    for c in s.chars() {
        match c {
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if unsafe_char(c) && (c as u32) < 0x100 => {
                out.push_str(&format!("\\x{:02x}", c as u32));
            }
            c if unsafe_char(c) => out.push_str(&format!("\\u{{{:x}}}", c as u32)),
            c => out.push(c),
        }
    }
    Cow::Owned(out)
}

/// A path as [`text`] shows it (bytes that are not UTF-8 as U+FFFD).
pub fn path(p: &Path) -> String {
    text(&p.to_string_lossy()).into_owned()
}

/// Whether a line, as a CI runner reads it (leading white space ignored), would be a command.
fn looks_like_command(line: &str) -> bool {
    let t = line.trim_start();
    t.starts_with("::") || t.starts_with("##")
}

/// A whole message ready to print: control characters other than newline and tab escaped (as
/// [`text`] does), and every line that a CI runner would take for a command prefixed with a
/// backslash, so the runner prints it instead of acting on it.
pub fn lines(msg: &str) -> Cow<'_, str> {
    let clean = !msg
        .chars()
        .any(|c| c != '\n' && c != '\t' && unsafe_char(c))
        && !msg.split('\n').any(looks_like_command);
    if clean {
        return Cow::Borrowed(msg);
    }
    let mut out = String::with_capacity(msg.len() + 8);
    for (i, line) in msg.split('\n').enumerate() {
        if i > 0 {
            out.push('\n');
        }
        if looks_like_command(line) {
            out.push('\\');
        }
        for c in line.chars() {
            if c == '\t' {
                out.push(c);
            } else {
                out.push_str(&text(c.encode_utf8(&mut [0; 4])));
            }
        }
    }
    Cow::Owned(out)
}

/// Prints `msg` on stdout through [`lines`] (for `println!`-style output of messages that hold
/// names from outside).
#[macro_export]
macro_rules! say {
    ($($arg:tt)*) => {{
        let msg = format!($($arg)*);
        $crate::outln!("{}", $crate::shown::lines(&msg));
    }};
}

/// `print!` that does not panic when stdout is closed (`wmr check | head`): a reader that
/// went away is not wmr's failure, and the exit code still says how the command went.
#[macro_export]
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = write!(std::io::stdout(), $($arg)*);
    }};
}

/// `println!` that does not panic when stdout is closed, as [`out!`].
#[macro_export]
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

/// As [`say!`], on stderr.
#[macro_export]
macro_rules! say_err {
    ($($arg:tt)*) => {{
        let msg = format!($($arg)*);
        eprintln!("{}", $crate::shown::lines(&msg));
    }};
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn control_characters_become_escapes() {
        assert_eq!(text("plain/name.png"), "plain/name.png");
        assert_eq!(
            text("x\n::error title=pwned::y.png"),
            "x\\n::error title=pwned::y.png"
        );
        assert_eq!(
            text("\u{1b}]0;pwned\u{7}\u{1b}[2J"),
            "\\x1b]0;pwned\\x07\\x1b[2J"
        );
        assert_eq!(text("a\u{202E}b\u{85}"), "a\\u{202e}b\\x85");
        assert_eq!(text("C:\\runs\tx"), "C:\\runs\\tx");
    }

    #[test]
    fn no_line_begins_with_a_runner_command() {
        let msg =
            "error: bad\n::error title=pwned::x\n  ::add-mask::secret\n##vso[task.setvariable]\nok";
        let out = lines(msg);
        for l in out.lines() {
            assert!(!l.trim_start().starts_with("::"), "{l}");
            assert!(!l.trim_start().starts_with("##"), "{l}");
        }
        assert_eq!(out.lines().count(), 5);
        assert!(out.contains("\\::error title=pwned::x"));
        assert_eq!(lines("all 3 images match"), "all 3 images match");
        assert_eq!(lines("a\u{1b}[2Jb\tc"), "a\\x1b[2Jb\tc");
    }
}
