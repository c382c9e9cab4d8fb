//! `wmr compare EXPECTED ACTUAL`: two PNG files, or two folders of them file by file, with the
//! tolerances, difference images and reports that `wmr run --check` shares.
//!
//! The API: [`compare`] over [`CompareOptions`] gives the [`Report`]; it prints nothing (its
//! progress goes to a callback).

use std::path::{Path, PathBuf};

use crate::Error;
use wmr_output::compare::{Coverage, Progress, Report, Tolerances, compare_paths_with, html};
use wmr_output::output;

/// How two images or folders are compared and what the comparison writes: what `wmr compare`
/// and `wmr run --check DIR` (a folder without a manifest) take from their flags.
#[derive(Clone, Debug, Default)]
pub struct CompareOptions {
    pub tolerances: Tolerances,
    pub outputs: CompareOutputs,
}

/// Where a comparison's outputs go.
#[derive(Clone, Debug, Default)]
pub struct CompareOutputs {
    pub diff_dir: Option<PathBuf>,
    pub report_md: Option<PathBuf>,
    pub html: Option<PathBuf>,
}

/// Compares `expected` with `actual` (files or folders) and writes the requested diff images
/// and markdown and HTML reports, each a transaction claimed before the comparison and put in
/// place once it is complete (the diff folder holds exactly this comparison's images). The
/// report says whether they matched; errors mean they could not be compared.
pub fn compare(
    expected: &Path,
    actual: &Path,
    coverage: Coverage,
    opts: &CompareOptions,
    progress: &mut dyn FnMut(Progress<'_>),
) -> Result<Report, Error> {
    let (tol, out) = (&opts.tolerances, &opts.outputs);
    super::interrupt::install();
    let outputs = super::outputs::ReportOutputs::begin(
        out.diff_dir.as_deref(),
        out.report_md.as_deref(),
        out.html.as_deref(),
    )?;
    let report = compare_paths_with(
        expected,
        actual,
        tol,
        coverage,
        outputs.diff_path(),
        progress,
    )?;
    super::interrupt::check()?;
    if let (Some(md), Some(tx)) = (&out.report_md, &outputs.report) {
        // Links are relative to where the report will be, to where the images will be.
        let text = wmr_output::compare::report::markdown(&report, md, out.diff_dir.as_deref());
        output::write_atomically(tx.path(), |w| w.write_all(text.as_bytes()))?;
    }
    if let Some(tx) = &outputs.html {
        let src = html::Sources {
            expected,
            actual,
            diff_dir: outputs.diff_path(),
        };
        output::write_atomically(tx.path(), |w| html::write(&report, &src, w))?;
    }
    outputs.commit()?;
    Ok(report)
}
