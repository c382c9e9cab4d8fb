//! The command that accepts what a check found: `wmr check DIR --update` for everything that
//! failed, `wmr check DIR --update --only NAME,NAME` for some images (`SET/frames/x.png`) or
//! sets (`SET`), DIR as given on the command line. Names come from file and folder names, so
//! each is written as a literal `--only` pattern and quoted for a POSIX shell (or bash's `$'...'`
//! where it holds a control character): pasted into a terminal, the command names exactly
//! those files and runs nothing else. Knows nothing of how `--update` works.

use super::check_report::{CheckReport, SetProblem, SetReport};

/// `text` as one word of a shell command: as it is when it holds only characters no shell reads
/// specially, else in single quotes (a `'` as `'\''`), or in `$'...'` with escapes when it holds
/// a control character, so the command stays on one line.
pub fn shell_quote(text: &str) -> String {
    let plain = |c: char| c.is_ascii_alphanumeric() || "_-./,:=@%+^".contains(c);
    if !text.is_empty() && text.chars().all(plain) {
        return text.to_string();
    }
    if !text.chars().any(char::is_control) {
        return format!("'{}'", text.replace('\'', r"'\''"));
    }
    let mut s = String::from("$'");
    for c in text.chars() {
        match c {
            '\\' => s.push_str(r"\\"),
            '\'' => s.push_str(r"\'"),
            '\n' => s.push_str(r"\n"),
            '\t' => s.push_str(r"\t"),
            '\r' => s.push_str(r"\r"),
            c if c.is_control() => {
                let mut buf = [0u8; 4];
                for b in c.encode_utf8(&mut buf).bytes() {
                    s.push_str(&format!("\\x{b:02x}"));
                }
            }
            c => s.push(c),
        }
    }
    s.push('\'');
    s
}

/// `name` as an `--only` pattern that matches it literally: each glob character in a class of
/// its own (`[*]`), a `,` (which separates patterns), a `\` and white space at either end (which
/// `--only` trims) as `?` (one character, which they are), and a leading `-` as `[-]` so the
/// list is never read as a flag.
pub fn only_pattern(name: &str) -> String {
    let mut s = String::with_capacity(name.len());
    let last = name.chars().count().saturating_sub(1);
    for (k, c) in name.chars().enumerate() {
        match c {
            '*' | '?' | '[' | ']' | '{' | '}' => {
                s.push('[');
                s.push(c);
                s.push(']');
            }
            '-' if k == 0 => s.push_str("[-]"),
            ',' | '\\' => s.push('?'),
            // `--only` trims its patterns.
            c if c.is_whitespace() && (k == 0 || k == last) => s.push('?'),
            c => s.push(c),
        }
    }
    s
}

/// One name as the `--only` list writes it: a literal pattern, quoted for the shell. The
/// list is these joined by `,` (the shell joins adjacent quoted words into one).
pub fn only_word(name: &str) -> String {
    shell_quote(&only_pattern(name))
}

/// `wmr check DIR --update`, with `--only` and the names when there are any.
pub fn command(dir_arg: &str, names: &[&str]) -> String {
    let mut s = format!("wmr check {} --update", shell_quote(dir_arg));
    if !names.is_empty() {
        let words: Vec<String> = names.iter().map(|n| only_word(n)).collect();
        s.push_str(" --only ");
        s.push_str(&words.join(","));
    }
    s
}

/// Whether `--update` settles this finding (the set drawn again and written): a different
/// number of frames or another wmr version; not a set that is invalid, cannot be drawn here or
/// has lost its scenario (those need a fixed file).
pub fn acceptable(p: &SetProblem) -> bool {
    matches!(
        p,
        SetProblem::FrameCount { .. } | SetProblem::Version { .. }
    )
}

/// The sets that failed and that `--update --only SET` can accept: an acceptable problem, or
/// a failing image.
pub fn failing_sets(c: &CheckReport) -> Vec<&SetReport> {
    c.sets
        .iter()
        .filter(|s| {
            !s.passed(&c.report)
                && s.problems.iter().all(acceptable)
                && (!s.problems.is_empty() || s.images(&c.report).iter().any(|i| !i.passed))
        })
        .collect()
}

/// Whether anything that failed can be accepted with `--update`.
pub fn anything_to_accept(c: &CheckReport) -> bool {
    c.report.images.iter().any(|i| !i.passed)
        || c.sets.iter().flat_map(|s| &s.problems).any(acceptable)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_names_stay_and_others_are_quoted_for_the_shell() {
        assert_eq!(shell_quote("goldens"), "goldens");
        assert_eq!(
            shell_quote("a/frames/frame_0000.png"),
            "a/frames/frame_0000.png"
        );
        assert_eq!(shell_quote("my set"), "'my set'");
        assert_eq!(shell_quote("it's"), r"'it'\''s'");
        assert_eq!(shell_quote("$(rm -rf ~)`x`"), "'$(rm -rf ~)`x`'");
        assert_eq!(shell_quote("a\nb\x1b'"), r"$'a\nb\x1b\''");
        assert_eq!(shell_quote(""), "''");
    }

    #[test]
    fn only_patterns_match_the_name_literally() {
        assert_eq!(only_pattern("a/frames/x.png"), "a/frames/x.png");
        assert_eq!(only_pattern("a*[b]{c}?"), "a[*][[]b[]][{]c[}][?]");
        assert_eq!(only_pattern("-set,x"), "[-]set?x");
        assert_eq!(only_pattern(" a b\\!"), "?a b?!");
        assert_eq!(
            command("goldens", &["a/frames/x.png", "my set"]),
            "wmr check goldens --update --only a/frames/x.png,'my set'"
        );
        assert_eq!(
            command("my goldens", &[]),
            "wmr check 'my goldens' --update"
        );
    }
}
