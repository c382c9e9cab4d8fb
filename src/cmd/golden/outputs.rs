//! The files `wmr check` writes besides its lines, each a transaction: the folder of difference
//! images, the markdown report and the HTML page.

use std::path::Path;

use super::CheckDirArgs;
use crate::Error;
use crate::output::transaction::Transaction;

/// What `wmr check` writes besides its lines, each a transaction begun before the check: the
/// folder of difference images (holding exactly this check's), the markdown report and the
/// HTML page. Put in place together once the check is complete; dropped, none is.
pub(super) struct CheckOutputs {
    pub(super) diff: Option<Transaction>,
    pub(super) report: Option<Transaction>,
    pub(super) html: Option<Transaction>,
}

impl CheckOutputs {
    pub(super) fn begin(args: &CheckDirArgs) -> Result<Self, Error> {
        let named = [
            ("--diff-dir", &args.diff_dir),
            ("--report", &args.report),
            ("--html", &args.html),
        ];
        let abs = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
        for (i, (flag, path)) in named.iter().enumerate() {
            for (other, theirs) in &named[..i] {
                if let (Some(a), Some(b)) = (path, theirs)
                    && abs(a) == abs(b)
                {
                    return Err(Error::Usage(format!(
                        "{flag} and {other} name the same path, {}: give each its own",
                        crate::shown::path(a)
                    )));
                }
            }
        }
        Ok(Self {
            diff: args
                .diff_dir
                .as_deref()
                .map(Transaction::folder)
                .transpose()?,
            report: args.report.as_deref().map(Transaction::file).transpose()?,
            html: args.html.as_deref().map(Transaction::file).transpose()?,
        })
    }

    pub(super) fn commit(self) -> Result<(), Error> {
        for tx in [self.diff, self.report, self.html].into_iter().flatten() {
            tx.commit()?;
        }
        Ok(())
    }
}
