//! Image regression: compare rendered PNGs (two files or two folders) by the metrics people
//! trust: the largest channel difference, pixels over a YIQ colour threshold with anti-aliased
//! edge pixels told apart (pixelmatch), and the mean and percentiles of NVIDIA's FLIP error map.
//! Writes difference images, a JSON report, a markdown summary and an HTML page. Knows nothing
//! of robots.

pub mod accept;
pub mod check_html;
pub mod check_markdown;
pub mod check_report;
#[cfg(test)]
mod fixtures;
pub mod flip;
pub mod html;
pub mod input;
pub mod links;
pub mod manifest;
pub mod mask;
pub mod parallel;
mod paths;
pub mod pixelmatch;
pub mod pr_comment;
pub mod report;

use std::path::PathBuf;

use image::RgbaImage;
use serde::Serialize;

pub use pixelmatch::Alpha;
use pixelmatch::{Counts, Pixels};

pub use input::{
    MAX_FILE_BYTES, MAX_FOLDER_DEPTH, MAX_FOLDER_FILES, MAX_PIXELS, MAX_SIDE, load_png,
};
pub use paths::write_diff_images;
pub use paths::{Progress, compare_paths, compare_paths_with};

/// Tolerances. The defaults pass a re-render on the same adapter and faint anti-aliasing
/// noise, and fail a moved robot, a changed colour or a missing legend.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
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
    /// Compute FLIP for every image that differs, even one whose pixel count (or `exact`)
    /// has already failed it; otherwise FLIP is computed only where it can change the verdict.
    pub flip_always: bool,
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
            flip_always: false,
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
    /// The FLIP mean; `None` where it was not needed: the pixel count (or `exact`) had already
    /// failed the image and `flip_always` was off.
    pub flip_mean: Option<f64>,
    /// (percentile, FLIP value at it) for each asked-for percentile; empty without a mean.
    pub flip_percentiles: Vec<(f64, f64)>,
    /// How the inputs were converted (16-bit or grey PNGs are compared as 8-bit RGBA).
    pub notes: Vec<String>,
    /// Difference image and expected | actual | difference strip, when written.
    pub diff_image: Option<String>,
    pub strip_image: Option<String>,
    /// Pixel rectangles [x, y, width, height] left out of the comparison (a manifest's
    /// `[[mask]]` entries, resolved for this image), and how many pixels they cover.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub masked: Vec<[u32; 4]>,
    pub masked_pixels: u64,
}

impl ImageReport {
    /// A passing report of an image that was not compared pixel by pixel: no measures, no
    /// size, nothing masked. Callers set what they know (`..ImageReport::unmeasured(name)`).
    pub fn unmeasured(name: String) -> Self {
        Self {
            name,
            passed: true,
            failures: Vec::new(),
            width: 0,
            height: 0,
            max_channel_diff: 0,
            diff_pixels: 0,
            diff_ratio: 0.0,
            aa_pixels: 0,
            flip_mean: None,
            flip_percentiles: Vec::new(),
            notes: Vec::new(),
            diff_image: None,
            strip_image: None,
            masked: Vec::new(),
            masked_pixels: 0,
        }
    }
}

/// The pixel-by-pixel comparison (pixelmatch's count), with a mark per pixel when `marks`.
fn pixel_diff(
    expected: &RgbaImage,
    actual: &RgbaImage,
    tol: &Tolerances,
    marks: bool,
) -> (Counts, Option<Vec<u8>>) {
    let mut marks = marks.then(|| vec![pixelmatch::MARK_SAME; expected.as_raw().len() / 4]);
    let counts = pixelmatch::count(
        &pixels(expected),
        &pixels(actual),
        &tol.pixelmatch(),
        marks.as_deref_mut(),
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

/// Why the pixel comparison fails `tol`, in words; empty when it passes.
fn pixel_failures(r: &ImageReport, tol: &Tolerances) -> Vec<String> {
    let (max_channel, diff) = (r.max_channel_diff, r.diff_pixels);
    if tol.exact {
        return if max_channel > 0 {
            vec![format!(
                "not identical: channels differ by up to {max_channel}"
            )]
        } else {
            Vec::new()
        };
    }
    let total = (u64::from(r.width) * u64::from(r.height)).saturating_sub(r.masked_pixels);
    let allowed = tol
        .max_diff_pixels
        .max((tol.max_diff_ratio * total as f64).floor() as u64);
    if diff > allowed {
        return vec![format!(
            "{diff} pixels ({:.4} %) differ beyond threshold {} (allowed: {allowed})",
            100.0 * r.diff_ratio,
            tol.threshold
        )];
    }
    Vec::new()
}

/// Why the FLIP numbers fail `tol` (none with `exact`, which asks for identical pixels only).
fn flip_failures(r: &ImageReport, tol: &Tolerances) -> Vec<String> {
    let Some(mean) = r.flip_mean.filter(|_| !tol.exact) else {
        return Vec::new();
    };
    let mut failures = Vec::new();
    if mean > tol.flip_mean {
        failures.push(format!("FLIP mean {mean:.5} > {}", tol.flip_mean));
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

/// Fills in the FLIP mean and percentiles where they are needed (see
/// [`Tolerances::flip_always`]): zero for identical images, and over the changed pixels' box
/// otherwise.
fn measure_flip(
    r: &mut ImageReport,
    expected: &RgbaImage,
    actual: &RgbaImage,
    changed: Option<[usize; 4]>,
    tol: &Tolerances,
    mask: Option<&mask::Mask>,
) {
    let ps: Vec<f64> = tol.flip_percentiles.iter().map(|(p, _)| *p).collect();
    let values = match changed {
        None => vec![0.0; ps.len()],
        Some(_) if !r.failures.is_empty() && !tol.flip_always => return,
        Some(changed) => {
            let (mean, values) = match mask {
                Some(m) => flip::stats_outside(expected, actual, changed, &ps, m),
                None => flip::stats(expected, actual, changed, &ps),
            };
            r.flip_mean = Some(mean);
            values
        }
    };
    r.flip_mean.get_or_insert(0.0);
    r.flip_percentiles = ps.into_iter().zip(values).collect();
}

/// Compares two decoded images of the same size; `name` labels the report. Also returns the
/// per-pixel marks for [`diff_image`].
pub fn compare_images(
    name: &str,
    expected: &RgbaImage,
    actual: &RgbaImage,
    tol: &Tolerances,
) -> (ImageReport, Vec<u8>) {
    let (report, marks) = measure(name, expected, actual, tol, true, None);
    (report, marks.unwrap_or_default())
}

/// [`compare_images`] with the pixels inside `masked` ([x, y, width, height] each, clipped to
/// the image) left out: they count nowhere (pixels over the threshold, their ratio, which is
/// of the pixels left, the largest channel difference, FLIP, pooled over the pixels left) and
/// the report names them (`masked`, `masked_pixels`). No rectangles: [`compare_images`].
pub fn compare_images_masked(
    name: &str,
    expected: &RgbaImage,
    actual: &RgbaImage,
    tol: &Tolerances,
    masked: &[[u32; 4]],
) -> (ImageReport, Vec<u8>) {
    let m = mask::Mask::new(masked, expected.width(), expected.height());
    let m = (!masked.is_empty()).then_some(&m);
    let (report, marks) = measure(name, expected, actual, tol, true, m);
    (report, marks.unwrap_or_default())
}

/// [`compare_images`], with the marks only when asked for, and `mask`'s pixels left out.
fn measure(
    name: &str,
    expected: &RgbaImage,
    actual: &RgbaImage,
    tol: &Tolerances,
    want_marks: bool,
    mask: Option<&mask::Mask>,
) -> (ImageReport, Option<Vec<u8>>) {
    let (w, h) = expected.dimensions();
    // The covered pixels are made the expected image's, so nothing measured sees them.
    let covered = mask.map(|m| mask::with_pixels_of(actual, expected, m));
    let actual = covered.as_ref().unwrap_or(actual);
    let masked_pixels = mask.map_or(0, mask::Mask::pixels);
    let total = (u64::from(w) * u64::from(h)).saturating_sub(masked_pixels);
    let (px, marks) = pixel_diff(expected, actual, tol, want_marks);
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
        flip_mean: None,
        flip_percentiles: Vec::new(),
        notes: Vec::new(),
        diff_image: None,
        strip_image: None,
        masked: mask.map_or_else(Vec::new, |m| m.rects().to_vec()),
        masked_pixels,
    };
    report.failures = pixel_failures(&report, tol);
    measure_flip(&mut report, expected, actual, px.changed, tol, mask);
    let flip = flip_failures(&report, tol);
    report.failures.extend(flip);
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

/// [`diff_image`] with the rectangles `masked` drawn hatched ([`mask::hatch`]).
pub fn diff_image_masked(expected: &RgbaImage, marks: &[u8], masked: &[[u32; 4]]) -> RgbaImage {
    let mut out = diff_image(expected, marks);
    mask::hatch(&mut out, masked);
    out
}

/// Height of the band above a strip's panels that holds their labels.
pub const STRIP_LABEL_HEIGHT: u32 = 18;

/// expected | actual | difference, side by side, each panel labelled above.
pub fn strip(expected: &RgbaImage, actual: &RgbaImage, diff: &RgbaImage) -> RgbaImage {
    let (w, h) = expected.dimensions();
    let (gap, band) = (4, STRIP_LABEL_HEIGHT);
    let mut out =
        RgbaImage::from_pixel(3 * w + 2 * gap, h + band, image::Rgba([128, 128, 128, 255]));
    for (k, (img, label)) in [
        (expected, "expected"),
        (actual, "actual"),
        (diff, "difference"),
    ]
    .into_iter()
    .enumerate()
    {
        let x = k as u32 * (w + gap);
        draw_label(&mut out, label, x, w, band);
        image::imageops::replace(&mut out, img, i64::from(x), i64::from(band));
    }
    out
}

/// Writes `text` in white on a dark band `width` pixels wide at `x0`, `band` pixels high at
/// the top of `img`, with the crate's embedded font; clipped to the band.
fn draw_label(img: &mut RgbaImage, text: &str, x0: u32, width: u32, band: u32) {
    const BG: f32 = 40.0;
    let font = wmr_draw::draw::text::font();
    let size = 13.0;
    for y in 0..band {
        for x in x0..x0 + width {
            img.put_pixel(x, y, image::Rgba([BG as u8, BG as u8, BG as u8, 255]));
        }
    }
    let baseline = (0.5 * band as f32 + 0.36 * size).round() as i32;
    let mut pen = 3.0f32;
    for c in text.chars() {
        let (m, coverage) = font.rasterize(c, size);
        let left = x0 as i32 + pen.round() as i32 + m.xmin;
        let top = baseline - m.height as i32 - m.ymin;
        for (i, &a) in coverage.iter().enumerate() {
            let (x, y) = (
                left + (i % m.width.max(1)) as i32,
                top + (i / m.width.max(1)) as i32,
            );
            let inside = x >= x0 as i32 && x < (x0 + width) as i32 && y >= 0 && y < band as i32;
            if inside {
                let v = (BG + (255.0 - BG) * f32::from(a) / 255.0).round() as u8;
                img.put_pixel(x as u32, y as u32, image::Rgba([v, v, v, 255]));
            }
        }
        pen += m.advance_width;
    }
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
