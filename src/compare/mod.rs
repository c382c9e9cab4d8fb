//! Image regression: compare rendered PNGs (two files or two folders) by the metrics people
//! trust: the largest channel difference, pixels over a YIQ colour threshold with anti-aliased
//! edge pixels told apart (pixelmatch), and the mean and percentiles of NVIDIA's FLIP error map.
//! Writes difference images, a JSON report and a markdown summary. Knows nothing of robots.

pub mod input;
pub mod pixelmatch;
pub mod report;

use std::path::{Path, PathBuf};

use image::RgbaImage;
use serde::Serialize;

pub use pixelmatch::Alpha;
use pixelmatch::{Counts, Pixels};

pub use input::{
    MAX_FILE_BYTES, MAX_FOLDER_DEPTH, MAX_FOLDER_FILES, MAX_PIXELS, MAX_SIDE, load_png,
};

/// Tolerances. The defaults pass a re-render on the same adapter and faint anti-aliasing
/// noise, and fail a moved robot, a changed colour or a missing legend.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Tolerances {
    /// YIQ colour-difference threshold, 0 to 1 (pixelmatch's default 0.1).
    pub threshold: f64,
    /// Count anti-aliased pixels as differences (pixelmatch's includeAA).
    pub include_aa: bool,
    /// What semi-transparent pixels are blended against (pixelmatch's `checkerboard`).
    pub alpha: Alpha,
    /// Pixels over the threshold that are still a pass.
    pub max_diff_pixels: u64,
    /// The same as a fraction of all pixels; the larger allowance of the two applies.
    pub max_diff_ratio: f64,
    /// Largest mean of the FLIP error map (0 to 1).
    pub flip_mean: f64,
    /// (percentile 0..1, largest FLIP value at it).
    pub flip_percentiles: Vec<(f64, f64)>,
    /// Every pixel identical; the other limits are ignored.
    pub exact: bool,
}

impl Default for Tolerances {
    fn default() -> Self {
        Self {
            threshold: 0.1,
            include_aa: false,
            alpha: Alpha::Checkerboard,
            max_diff_pixels: 0,
            max_diff_ratio: 0.0,
            flip_mean: 0.01,
            flip_percentiles: Vec::new(),
            exact: false,
        }
    }
}

impl Tolerances {
    /// The options of pixelmatch's count.
    pub fn pixelmatch(&self) -> pixelmatch::Options {
        pixelmatch::Options {
            threshold: self.threshold,
            include_aa: self.include_aa,
            alpha: self.alpha,
        }
    }
}

/// Why two images (or folders) could not be compared at all: exit code 2.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    #[error("{}: {why}", path.display())]
    BadInput { path: PathBuf, why: String },
    #[error("{} is {}x{} but {} is {}x{}: images of different sizes cannot be compared", expected.display(), ew, eh, actual.display(), aw, ah)]
    SizeMismatch {
        expected: PathBuf,
        actual: PathBuf,
        ew: u32,
        eh: u32,
        aw: u32,
        ah: u32,
    },
    #[error("cannot write {}: {source}", path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

/// What one comparison measured.
#[derive(Clone, Debug, Serialize)]
pub struct ImageReport {
    /// Path relative to the compared folders (or the expected file's name).
    pub name: String,
    pub passed: bool,
    /// Why it failed, in words; empty when it passed.
    pub failures: Vec<String>,
    pub width: u32,
    pub height: u32,
    pub max_channel_diff: u8,
    pub diff_pixels: u64,
    pub diff_ratio: f64,
    /// Pixels that differ but were judged anti-aliasing (not counted unless include_aa).
    pub aa_pixels: u64,
    pub flip_mean: f64,
    pub flip_percentiles: Vec<(f64, f64)>,
    /// How the inputs were converted (16-bit or grey PNGs are compared as 8-bit RGBA).
    pub notes: Vec<String>,
    /// Difference image and expected | actual | difference strip, when written.
    pub diff_image: Option<String>,
    pub strip_image: Option<String>,
}

fn flip_rgb(img: &RgbaImage) -> nv_flip::FlipImageRgb8 {
    // FLIP has no alpha: composite over white, as the images are seen.
    let data: Vec<u8> = img
        .pixels()
        .flat_map(|p| {
            let a = u16::from(p.0[3]);
            let c = |v: u8| ((u16::from(v) * a + 255 * (255 - a) + 127) / 255) as u8;
            [c(p.0[0]), c(p.0[1]), c(p.0[2])]
        })
        .collect();
    nv_flip::FlipImageRgb8::with_data(img.width(), img.height(), &data)
}

/// The pixel-by-pixel comparison: a mark per pixel (pixelmatch's classification), the pixels
/// over the threshold told apart from anti-aliasing, and the largest channel difference.
fn pixel_diff(expected: &RgbaImage, actual: &RgbaImage, tol: &Tolerances) -> (Counts, Vec<u8>) {
    let mut marks = vec![pixelmatch::MARK_SAME; expected.as_raw().len() / 4];
    let counts = pixelmatch::count(
        &pixels(expected),
        &pixels(actual),
        &tol.pixelmatch(),
        Some(&mut marks),
    );
    (counts, marks)
}

fn pixels(img: &RgbaImage) -> Pixels<'_> {
    Pixels {
        data: img.as_raw(),
        width: img.width() as usize,
        height: img.height() as usize,
    }
}

/// The FLIP error map's mean and the asked-for percentiles (all zero for identical images).
fn flip_stats(
    expected: &RgbaImage,
    actual: &RgbaImage,
    identical: bool,
    tol: &Tolerances,
) -> (f64, Vec<(f64, f64)>) {
    if identical {
        return (
            0.0,
            tol.flip_percentiles
                .iter()
                .map(|(p, _)| (*p, 0.0))
                .collect(),
        );
    }
    let map = nv_flip::flip(
        flip_rgb(expected),
        flip_rgb(actual),
        nv_flip::DEFAULT_PIXELS_PER_DEGREE,
    );
    let mut pool = nv_flip::FlipPool::from_image(&map);
    let mean = f64::from(pool.mean());
    let ps: Vec<(f64, f64)> = tol
        .flip_percentiles
        .iter()
        .map(|(p, _)| (*p, f64::from(pool.get_percentile(*p as f32, true))))
        .collect();
    (mean, ps)
}

/// Why a measured comparison fails `tol`, in words; empty when it passes.
fn failures(r: &ImageReport, tol: &Tolerances) -> Vec<String> {
    let mut failures = Vec::new();
    let (max_channel, diff) = (r.max_channel_diff, r.diff_pixels);
    if tol.exact {
        if max_channel > 0 {
            failures.push(format!(
                "not identical: channels differ by up to {max_channel}"
            ));
        }
        return failures;
    }
    let total = u64::from(r.width) * u64::from(r.height);
    let allowed = tol
        .max_diff_pixels
        .max((tol.max_diff_ratio * total as f64).floor() as u64);
    if diff > allowed {
        failures.push(format!(
            "{diff} pixels ({:.4} %) differ beyond threshold {} (allowed: {allowed})",
            100.0 * r.diff_ratio,
            tol.threshold
        ));
    }
    if r.flip_mean > tol.flip_mean {
        failures.push(format!("FLIP mean {:.5} > {}", r.flip_mean, tol.flip_mean));
    }
    for ((p, v), (_, limit)) in r.flip_percentiles.iter().zip(&tol.flip_percentiles) {
        if v > limit {
            failures.push(format!(
                "FLIP {:.0}th percentile {v:.5} > {limit}",
                100.0 * p
            ));
        }
    }
    failures
}

/// Compares two decoded images of the same size; `name` labels the report.
pub fn compare_images(
    name: &str,
    expected: &RgbaImage,
    actual: &RgbaImage,
    tol: &Tolerances,
) -> (ImageReport, Vec<u8>) {
    let (w, h) = expected.dimensions();
    let total = u64::from(w) * u64::from(h);
    let (px, marks) = pixel_diff(expected, actual, tol);
    let (flip_mean, flip_percentiles) = flip_stats(expected, actual, px.max_channel == 0, tol);
    let mut report = ImageReport {
        name: name.to_string(),
        passed: false,
        failures: Vec::new(),
        width: w,
        height: h,
        max_channel_diff: px.max_channel,
        diff_pixels: px.diff,
        diff_ratio: px.diff as f64 / total.max(1) as f64,
        aa_pixels: px.aa,
        flip_mean,
        flip_percentiles,
        notes: Vec::new(),
        diff_image: None,
        strip_image: None,
    };
    report.failures = failures(&report, tol);
    report.passed = report.failures.is_empty();
    (report, marks)
}

/// The difference image as pixelmatch draws it by default: pixels over the threshold red,
/// anti-aliasing yellow, the rest the expected image's brightness faded to 10 %.
pub fn diff_image(expected: &RgbaImage, marks: &[u8]) -> RgbaImage {
    let mut out = RgbaImage::new(expected.width(), expected.height());
    pixelmatch::draw_diff(&pixels(expected), marks, &mut out);
    out
}

/// expected | actual | difference, side by side.
pub fn strip(expected: &RgbaImage, actual: &RgbaImage, diff: &RgbaImage) -> RgbaImage {
    let (w, h) = expected.dimensions();
    let gap = 4;
    let mut out = RgbaImage::from_pixel(3 * w + 2 * gap, h, image::Rgba([128, 128, 128, 255]));
    image::imageops::replace(&mut out, expected, 0, 0);
    image::imageops::replace(&mut out, actual, i64::from(w + gap), 0);
    image::imageops::replace(&mut out, diff, i64::from(2 * (w + gap)), 0);
    out
}

/// The outcome of comparing files or folders.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub expected: String,
    pub actual: String,
    pub tolerances: Tolerances,
    pub passed: bool,
    pub images: Vec<ImageReport>,
    /// Relative paths present in the expected folder only, and in the actual folder only.
    pub missing_in_actual: Vec<String>,
    pub missing_in_expected: Vec<String>,
}

/// Which files a folder comparison requires.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Coverage {
    /// Both folders hold the same files (`wmr compare`).
    Same,
    /// Every expected file is in the actual folder; extra actual files are fine (`--check`).
    ExpectedOnly,
}

fn write_png(path: &Path, img: &RgbaImage) -> Result<(), CompareError> {
    let w = |source| CompareError::Write {
        path: path.to_path_buf(),
        source,
    };
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(w)?;
    }
    crate::output::png::write(path, img).map_err(|e| w(e.source))
}

/// Compares one pair of files; writes diff images into `diff_dir` when they differ.
fn compare_pair(
    name: &str,
    expected: &Path,
    actual: &Path,
    tol: &Tolerances,
    diff_dir: Option<&Path>,
) -> Result<ImageReport, CompareError> {
    let (e, en) = load_png(expected)?;
    let (a, an) = load_png(actual)?;
    if e.dimensions() != a.dimensions() {
        return Err(CompareError::SizeMismatch {
            expected: expected.to_path_buf(),
            actual: actual.to_path_buf(),
            ew: e.width(),
            eh: e.height(),
            aw: a.width(),
            ah: a.height(),
        });
    }
    let (mut report, marks) = compare_images(name, &e, &a, tol);
    report.notes.extend(en.into_iter().chain(an));
    if let (Some(dir), false) = (diff_dir, report.passed) {
        let d = diff_image(&e, &marks);
        let stem = name.trim_end_matches(".png").trim_end_matches(".PNG");
        let diff_rel = format!("{stem}.diff.png");
        let strip_rel = format!("{stem}.strip.png");
        write_png(&dir.join(&diff_rel), &d)?;
        write_png(&dir.join(&strip_rel), &strip(&e, &a, &d))?;
        report.diff_image = Some(diff_rel);
        report.strip_image = Some(strip_rel);
    }
    Ok(report)
}

/// Compares every PNG under `expected` with the same path under `actual`, noting the ones
/// missing on either side (under `actual` only with [`Coverage::Same`]).
fn compare_folders(
    expected: &Path,
    actual: &Path,
    tol: &Tolerances,
    coverage: Coverage,
    diff_dir: Option<&Path>,
    report: &mut Report,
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
    for name in &exp {
        if act.binary_search(name).is_ok() {
            report.images.push(compare_pair(
                name,
                &expected.join(name),
                &actual.join(name),
                tol,
                diff_dir,
            )?);
        } else {
            report.missing_in_actual.push(name.clone());
        }
    }
    if coverage == Coverage::Same {
        report.missing_in_expected = act
            .into_iter()
            .filter(|n| exp.binary_search(n).is_err())
            .collect();
    }
    Ok(())
}

/// Compares two PNG files, or two folders of them file by file.
pub fn compare_paths(
    expected: &Path,
    actual: &Path,
    tol: &Tolerances,
    coverage: Coverage,
    diff_dir: Option<&Path>,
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
        (true, true) => compare_folders(expected, actual, tol, coverage, diff_dir, &mut report)?,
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
