//! Comparing files and folders: each pair read, decoded and measured on its own, folders on
//! all cores with the reports handed on in name order, at most a few pairs in memory at once.

use std::path::Path;

use image::RgbaImage;

use super::{CompareError, Coverage, ImageReport, Report, Tolerances, input, parallel};

fn write_png(path: &Path, img: &RgbaImage) -> Result<(), CompareError> {
    let w = |source| CompareError::Write {
        path: path.to_path_buf(),
        source,
    };
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(w)?;
    }
    // Renamed into place whole but not synced one by one: difference images can be drawn
    // again, and `wmr check` writes them into a staging folder whose commit syncs it once.
    crate::output::png::write_in_staging(path, img).map_err(|e| w(e.source))
}

/// An image's name as a relative path that stays inside the folder it is joined to: only its
/// plain components (no root, no `.` or `..`, no empty ones), control characters made `_`.
pub(crate) fn confined_name(name: &str) -> String {
    let parts: Vec<String> = name
        .split(['/', '\\'])
        .filter(|c| !c.is_empty() && *c != "." && *c != "..")
        .map(|c| {
            c.chars()
                .map(|ch| if ch.is_control() { '_' } else { ch })
                .collect()
        })
        .collect();
    if parts.is_empty() {
        "image".into()
    } else {
        parts.join("/")
    }
}

/// Writes the difference image and strip of a failed comparison into `dir` and names them in
/// `report`. Their names come from the image's name made to stay inside `dir`
/// ([`confined_name`]), whatever paths the compared images had. The rectangles of
/// `report.masked` are drawn hatched in both ([`super::mask`]).
pub fn write_diff_images(
    dir: &Path,
    report: &mut ImageReport,
    e: &RgbaImage,
    a: &RgbaImage,
    marks: &[u8],
) -> Result<(), CompareError> {
    // Masked pixels hatched: opaque in the difference image, translucent over the others.
    let d = super::diff_image_masked(e, marks, &report.masked);
    let name = confined_name(&report.name);
    let stem = name.trim_end_matches(".png").trim_end_matches(".PNG");
    let diff_rel = format!("{stem}.diff.png");
    let strip_rel = format!("{stem}.strip.png");
    write_png(&dir.join(&diff_rel), &d)?;
    let strip = if report.masked.is_empty() {
        super::strip(e, a, &d)
    } else {
        let (mut e, mut a) = (e.clone(), a.clone());
        super::mask::shade(&mut e, &report.masked);
        super::mask::shade(&mut a, &report.masked);
        super::strip(&e, &a, &d)
    };
    write_png(&dir.join(&strip_rel), &strip)?;
    report.diff_image = Some(diff_rel);
    report.strip_image = Some(strip_rel);
    Ok(())
}

/// Compares one pair of files; writes diff images into `diff_dir` when they differ. Files with
/// the same bytes are decoded once (which still checks that they hold a whole PNG).
fn compare_pair(
    name: &str,
    expected: &Path,
    actual: &Path,
    tol: &Tolerances,
    diff_dir: Option<&Path>,
) -> Result<ImageReport, CompareError> {
    let eb = input::read_png_bytes(expected)?;
    let ab = input::read_png_bytes(actual)?;
    let (e, e_from) = input::decode_png(expected, &eb)?;
    let (a, a_from) = if ab == eb {
        drop((eb, ab));
        (None, e_from)
    } else {
        drop(eb);
        let (a, from) = input::decode_png(actual, &ab)?;
        (Some(a), from)
    };
    let a_img = a.as_ref().unwrap_or(&e);
    if e.dimensions() != a_img.dimensions() {
        return Err(CompareError::SizeMismatch {
            expected: expected.to_path_buf(),
            actual: actual.to_path_buf(),
            ew: e.width(),
            eh: e.height(),
            aw: a_img.width(),
            ah: a_img.height(),
        });
    }
    let (mut report, marks) = super::measure(name, &e, a_img, tol, diff_dir.is_some(), None);
    for (path, from) in [(expected, e_from), (actual, a_from)] {
        report
            .notes
            .extend(from.map(|c| input::conversion_note(path, c)));
    }
    if let (Some(dir), false, Some(marks)) = (diff_dir, report.passed, marks) {
        write_diff_images(dir, &mut report, &e, a_img, &marks)?;
    }
    Ok(report)
}

/// Compares every PNG under `expected` with the same path under `actual`, noting the ones
/// missing on either side (under `actual` only with [`Coverage::Same`]). The pairs are
/// compared on all cores, their reports added in name order as each is next, so only the
/// pairs being compared are in memory.
fn compare_folders(
    expected: &Path,
    actual: &Path,
    tol: &Tolerances,
    (coverage, diff_dir): (Coverage, Option<&Path>),
    report: &mut Report,
    progress: &mut dyn FnMut(Progress<'_>),
) -> Result<(), CompareError> {
    let limits = input::FolderLimits::default();
    let (exp, act) = (
        input::pngs_under(expected, limits)?,
        input::pngs_under(actual, limits)?,
    );
    if exp.is_empty() {
        return Err(CompareError::BadInput {
            path: expected.to_path_buf(),
            why: "holds no PNG files".into(),
        });
    }
    if act.is_empty() && coverage == Coverage::Same {
        return Err(CompareError::BadInput {
            path: actual.to_path_buf(),
            why: "holds no PNG files".into(),
        });
    }
    let (both, only_expected): (Vec<&String>, Vec<&String>) =
        exp.iter().partition(|n| act.binary_search(n).is_ok());
    report.missing_in_actual = only_expected.into_iter().cloned().collect();
    if coverage == Coverage::Same {
        report.missing_in_expected = act
            .iter()
            .filter(|n| exp.binary_search(n).is_err())
            .cloned()
            .collect();
    }
    progress(Progress::Started(both.len()));
    let workers = parallel::workers();
    let mut failed = None;
    parallel::ordered_map(
        &both,
        workers,
        2 * workers,
        |name| {
            compare_pair(
                name,
                &expected.join(name),
                &actual.join(name),
                tol,
                diff_dir,
            )
        },
        |r| match r {
            Ok(image) => {
                progress(Progress::Compared(&image));
                report.images.push(image);
                true
            }
            Err(e) => {
                failed = Some(e);
                false
            }
        },
    );
    failed.map_or(Ok(()), Err)
}

/// How far a folder comparison has got, as it goes.
pub enum Progress<'a> {
    /// This many pairs will be compared.
    Started(usize),
    /// One pair's report, in name order.
    Compared(&'a ImageReport),
}

/// Compares two PNG files, or two folders of them file by file.
pub fn compare_paths(
    expected: &Path,
    actual: &Path,
    tol: &Tolerances,
    coverage: Coverage,
    diff_dir: Option<&Path>,
) -> Result<Report, CompareError> {
    compare_paths_with(expected, actual, tol, coverage, diff_dir, &mut |_| {})
}

/// [`compare_paths`] that reports each pair as it is compared (for a progress bar, or to print
/// failures as they come).
pub fn compare_paths_with(
    expected: &Path,
    actual: &Path,
    tol: &Tolerances,
    coverage: Coverage,
    diff_dir: Option<&Path>,
    progress: &mut dyn FnMut(Progress<'_>),
) -> Result<Report, CompareError> {
    let (expected_is_dir, actual_is_dir) = (input::is_folder(expected)?, input::is_folder(actual)?);
    let mut report = Report {
        expected: expected.display().to_string(),
        actual: actual.display().to_string(),
        tolerances: tol.clone(),
        passed: true,
        images: Vec::new(),
        missing_in_actual: Vec::new(),
        missing_in_expected: Vec::new(),
    };
    match (expected_is_dir, actual_is_dir) {
        (false, false) => {
            let name = expected
                .file_name()
                .map_or_else(|| "image.png".into(), |n| n.to_string_lossy().into_owned());
            report
                .images
                .push(compare_pair(&name, expected, actual, tol, diff_dir)?);
        }
        (true, true) => compare_folders(
            expected,
            actual,
            tol,
            (coverage, diff_dir),
            &mut report,
            progress,
        )?,
        (true, false) | (false, true) => {
            let (dir, file) = if expected_is_dir {
                (expected, actual)
            } else {
                (actual, expected)
            };
            return Err(CompareError::BadInput {
                path: file.to_path_buf(),
                why: format!(
                    "is a file but {} is a folder: compare two files or two folders",
                    dir.display()
                ),
            });
        }
    }
    report.passed = report.images.iter().all(|i| i.passed)
        && report.missing_in_actual.is_empty()
        && report.missing_in_expected.is_empty();
    Ok(report)
}
