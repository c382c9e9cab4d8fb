//! The files a comparison writes besides its lines (`wmr check`, `wmr compare`, `wmr run
//! --check`), each a transaction: the folder of difference images, the markdown report, the
//! HTML page and (`wmr check`) the pull-request comment.

use std::path::Path;

use crate::Error;
use wmr_output::compare::check_markdown::{self, MarkdownOptions, ReportMode};
use wmr_output::compare::check_report::CheckReport;
use wmr_output::compare::{check_html, html, pr_comment};
use wmr_output::output::{self, transaction::Transaction};

/// What a comparison writes besides its lines, each a transaction begun before it starts: the
/// folder of difference images (holding exactly this comparison's), the markdown report, the
/// HTML page and the pull-request comment. Put in place together once the comparison is
/// complete; dropped, none is.
pub(crate) struct ReportOutputs {
    pub(crate) diff: Option<Transaction>,
    pub(crate) report: Option<Transaction>,
    pub(crate) html: Option<Transaction>,
    pub(crate) pr_comment: Option<Transaction>,
}

/// What `wmr check`'s written reports need besides the check and the outputs' own places
/// (their links are made between those, as they will be once put in place).
#[derive(Clone, Copy, Debug)]
pub(crate) struct CheckReportsIn<'a> {
    /// The checked folder (the golden images the page shows), and as given on the command
    /// line (for the accept commands; empty: the folder shown).
    pub(crate) dir: &'a Path,
    pub(crate) dir_arg: &'a str,
    /// The run's images kept for the page (with `--html`).
    pub(crate) kept: Option<&'a Path>,
    pub(crate) mode: ReportMode,
    pub(crate) artifact_url: Option<&'a str>,
}

impl ReportOutputs {
    /// Claims `--diff-dir`, `--report` and `--html` (refused when two name the same path, or
    /// one is not wmr's to replace).
    pub(crate) fn begin(
        diff_dir: Option<&Path>,
        report: Option<&Path>,
        html: Option<&Path>,
    ) -> Result<Self, Error> {
        Self::begin_with_comment(diff_dir, report, html, None)
    }

    /// [`Self::begin`] and `--pr-comment`.
    pub(crate) fn begin_with_comment(
        diff_dir: Option<&Path>,
        report: Option<&Path>,
        html: Option<&Path>,
        pr_comment: Option<&Path>,
    ) -> Result<Self, Error> {
        let named = [
            ("--diff-dir", diff_dir),
            ("--report", report),
            ("--html", html),
            ("--pr-comment", pr_comment),
        ];
        let abs = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
        for (i, (flag, path)) in named.iter().enumerate() {
            for (other, theirs) in &named[..i] {
                if let (Some(a), Some(b)) = (path, theirs)
                    && abs(a) == abs(b)
                {
                    return Err(Error::Usage(format!(
                        "{flag} and {other} name the same path, {}: give each its own",
                        wmr_base::shown::path(a)
                    )));
                }
            }
        }
        Ok(Self {
            diff: diff_dir.map(Transaction::folder).transpose()?,
            report: report.map(Transaction::file).transpose()?,
            html: html.map(Transaction::file).transpose()?,
            pr_comment: pr_comment.map(Transaction::file).transpose()?,
        })
    }

    /// Writes `wmr check`'s Markdown report, page and pull-request comment (those claimed)
    /// into their staging files; [`Self::commit`] puts them in place.
    pub(crate) fn write_check(&self, c: &CheckReport, w: &CheckReportsIn) -> Result<(), Error> {
        let shown = w.dir.to_string_lossy();
        let dir_arg = if w.dir_arg.is_empty() {
            &shown
        } else {
            w.dir_arg
        };
        if let Some(tx) = &self.report {
            let text = check_markdown::markdown(
                c,
                &MarkdownOptions {
                    report_path: tx.target(),
                    diff_dir: self.diff.as_ref().map(Transaction::target),
                    html: self.html.as_ref().map(Transaction::target),
                    mode: w.mode,
                    artifact_url: w.artifact_url,
                    dir_arg,
                },
            );
            output::write_atomically(tx.path(), |f| f.write_all(text.as_bytes()))?;
        }
        if let (Some(tx), Some(kept)) = (&self.html, w.kept) {
            let src = html::Sources {
                expected: w.dir,
                actual: kept,
                diff_dir: self.diff_path(),
            };
            output::write_atomically(tx.path(), |f| check_html::write(c, &src, dir_arg, f))?;
        }
        if let Some(tx) = &self.pr_comment {
            let text = pr_comment::body(c, dir_arg, w.artifact_url);
            output::write_atomically(tx.path(), |f| f.write_all(text.as_bytes()))?;
        }
        Ok(())
    }

    /// Where the difference images go: the diff folder's staging folder.
    pub(crate) fn diff_path(&self) -> Option<&Path> {
        self.diff.as_ref().map(Transaction::path)
    }

    pub(crate) fn commit(self) -> Result<(), Error> {
        for tx in [self.diff, self.report, self.html, self.pr_comment]
            .into_iter()
            .flatten()
        {
            tx.commit()?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use wmr_output::compare::accept;

    /// Names a folder can hold: glob characters, commas, quotes, white space, control
    /// characters, a leading dash.
    const NAMES: &[&str] = &[
        "carol-mecanum/frames/frame_0000.png",
        "my set/plots/path.png",
        "a*b?[c]{d,e}\\f!/frames/x.png",
        "-rf",
        " lead and trail ",
        "it's \"q\" $(x) `y` ;&|<>",
        "new\nline\tand\x1besc",
        "ψ/фрейм.png",
    ];

    #[test]
    fn each_accept_word_is_one_shell_word_that_matches_exactly_its_name() {
        for name in NAMES {
            let pattern = accept::only_pattern(name);
            let glob = globset::GlobBuilder::new(pattern.trim())
                .literal_separator(true)
                .build()
                .unwrap_or_else(|e| panic!("{name:?}: {pattern}: {e}"))
                .compile_matcher();
            assert!(glob.is_match(name), "{name:?} by {pattern}");
            assert!(!glob.is_match(format!("x{name}")), "{pattern}");
            assert!(!pattern.contains(','), "{pattern}");
            // The shell reads the quoted word back as the pattern, whole.
            let Ok(out) = std::process::Command::new("bash")
                .args(["-c", &format!("printf '%s\\0' {}", accept::only_word(name))])
                .output()
            else {
                continue; // no bash here
            };
            assert_eq!(out.stdout, format!("{pattern}\0").into_bytes(), "{name:?}");
        }
        let cmd = accept::command("my goldens", &NAMES[..3]);
        let out = std::process::Command::new("bash")
            .args(["-c", &format!("printf '%s\\n' {}", &cmd["wmr ".len()..])])
            .output();
        if let Ok(out) = out {
            let words = String::from_utf8(out.stdout).unwrap();
            let words: Vec<&str> = words.lines().collect();
            assert_eq!(words[..4], ["check", "my goldens", "--update", "--only"]);
            assert_eq!(words.len(), 5, "one word for the list: {words:?}");
            assert_eq!(words[4].split(',').count(), 3);
        }
    }
}
