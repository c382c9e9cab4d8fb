//! The files a comparison writes besides its lines (`wmr check`, `wmr compare`, `wmr run
//! --check`), each a transaction: the folder of difference images, the markdown report and the
//! HTML page.

use std::path::Path;

use crate::Error;
use wmr_output::output::transaction::Transaction;

/// What a comparison writes besides its lines, each a transaction begun before it starts: the
/// folder of difference images (holding exactly this comparison's), the markdown report and
/// the HTML page. Put in place together once the comparison is complete; dropped, none is.
pub(crate) struct ReportOutputs {
    pub(crate) diff: Option<Transaction>,
    pub(crate) report: Option<Transaction>,
    pub(crate) html: Option<Transaction>,
}

impl ReportOutputs {
    /// Claims `--diff-dir`, `--report` and `--html` (refused when two name the same path, or
    /// one is not wmr's to replace).
    pub(crate) fn begin(
        diff_dir: Option<&Path>,
        report: Option<&Path>,
        html: Option<&Path>,
    ) -> Result<Self, Error> {
        let named = [
            ("--diff-dir", diff_dir),
            ("--report", report),
            ("--html", html),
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
        })
    }

    /// Where the difference images go: the diff folder's staging folder.
    pub(crate) fn diff_path(&self) -> Option<&Path> {
        self.diff.as_ref().map(Transaction::path)
    }

    pub(crate) fn commit(self) -> Result<(), Error> {
        for tx in [self.diff, self.report, self.html].into_iter().flatten() {
            tx.commit()?;
        }
        Ok(())
    }
}
