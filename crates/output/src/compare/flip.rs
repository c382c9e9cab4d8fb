//! NVIDIA's FLIP (through `nv-flip`) over just the part of the images that can differ, with the
//! numbers `nv-flip` gives for the whole images.
//!
//! FLIP's error at a pixel is `colour^(1 - feature)`: the colour term filters both images with
//! a spatial filter of radius [`spatial_radius`], the feature term with edge and point filters
//! of radius [`feature_radius`] (both separable, rows then columns, clamped at the border). Where
//! the images agree within the spatial radius both filtered images are the same, the colour
//! term is exactly 0 and so is the error. So only pixels within the spatial radius of a
//! changed pixel can be non-zero, and each of them reads pixels within the larger radius of
//! its own: the box of changed pixels grown by [`margin`] (the sum) holds every input such a
//! pixel reads, FLIP over that box gives bit for bit the whole-image error map inside it, and
//! the whole-image map is zero outside it. `nv-flip`'s pool sums the map row by row in `f32`
//! (zeros add nothing) and its weighted percentiles skip the zeros sorted first, so
//! [`pool`] gives its mean and percentiles from the box alone; `tests/it/compare_flip.rs` checks
//! this against the whole-image computation.

use image::RgbaImage;

/// Pixels per degree of visual angle (`nv-flip`'s default: a 0.7 m wide 4K monitor at 0.7 m).
pub const PIXELS_PER_DEGREE: f32 = nv_flip::DEFAULT_PIXELS_PER_DEGREE;

/// FLIP's `calculateSpatialFilterRadius`: 3 standard deviations of its widest contrast
/// sensitivity Gaussian, in pixels (10 at the default pixels per degree).
pub fn spatial_radius(ppd: f32) -> usize {
    use std::f32::consts::PI;
    let b = [0.0047f32, 0.0053, 0.04, 1.0e-5, 1.0e-5, 0.025];
    let max_scale = b.into_iter().fold(0.0f32, f32::max);
    let pi_sq = PI * PI;
    (3.0f32 * (max_scale / (2.0 * pi_sq)).sqrt() * ppd).ceil() as usize
}

/// The radius of FLIP's edge and point detection filters (`setFeatureFilter`): 3 standard
/// deviations of `0.5 * 0.082 * ppd` (9 at the default pixels per degree).
pub fn feature_radius(ppd: f32) -> usize {
    let std_dev = 0.5f32 * 0.082 * ppd;
    (3.0f32 * std_dev).ceil() as usize
}

/// How far past the changed pixels FLIP must see: the spatial radius (where the error can be
/// non-zero) plus the larger filter radius (what those pixels read). 20 at the default.
pub fn margin(ppd: f32) -> usize {
    let s = spatial_radius(ppd);
    s + s.max(feature_radius(ppd))
}

/// A rectangle of pixels, x0..x1 by y0..y1 (exclusive ends).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Window {
    pub x0: usize,
    pub y0: usize,
    pub x1: usize,
    pub y1: usize,
}

impl Window {
    /// The changed pixels' box (x0, y0, x1, y1 inclusive) grown by `margin` and clipped to a
    /// `width` x `height` image.
    pub fn around(changed: [usize; 4], margin: usize, width: usize, height: usize) -> Self {
        let [x0, y0, x1, y1] = changed;
        Self {
            x0: x0.saturating_sub(margin),
            y0: y0.saturating_sub(margin),
            x1: (x1 + margin + 1).min(width),
            y1: (y1 + margin + 1).min(height),
        }
    }

    pub fn width(&self) -> usize {
        self.x1 - self.x0
    }

    pub fn height(&self) -> usize {
        self.y1 - self.y0
    }
}

/// The pixels of `img` inside `win` as FLIP's RGB8, composited over white (FLIP has no alpha).
fn flip_rgb(img: &RgbaImage, win: Window) -> nv_flip::FlipImageRgb8 {
    let raw = img.as_raw();
    let stride = 4 * img.width() as usize;
    let mut data = Vec::with_capacity(3 * win.width() * win.height());
    for y in win.y0..win.y1 {
        let row = &raw[y * stride + 4 * win.x0..y * stride + 4 * win.x1];
        for p in row.chunks_exact(4) {
            let a = u16::from(p[3]);
            let c = |v: u8| ((u16::from(v) * a + 255 * (255 - a) + 127) / 255) as u8;
            data.extend_from_slice(&[c(p[0]), c(p[1]), c(p[2])]);
        }
    }
    nv_flip::FlipImageRgb8::with_data(win.width() as u32, win.height() as u32, &data)
}

/// FLIP's error map of `expected` against `actual` inside `win`, row by row.
pub fn error_map(expected: &RgbaImage, actual: &RgbaImage, win: Window) -> Vec<f32> {
    nv_flip::flip(
        flip_rgb(expected, win),
        flip_rgb(actual, win),
        PIXELS_PER_DEGREE,
    )
    .to_vec()
}

/// `nv-flip`'s `FlipPool` over an image of `total` pixels whose non-zero values are all in
/// `values` (row by row in the same order as the image's): its mean and its weighted
/// percentiles (`get_percentile(p, true)`), computed as it computes them.
pub fn pool(mut values: Vec<f32>, total: usize, percentiles: &[f64]) -> (f64, Vec<f64>) {
    if total == 0 {
        return (0.0, vec![0.0; percentiles.len()]);
    }
    let sum = values.iter().fold(0.0f32, |s, v| s + v);
    let mean = sum / total as f32;
    values.sort_unstable_by(f32::total_cmp);
    let ps = percentiles
        .iter()
        .map(|&p| {
            // nv-flip keeps the percentile within the values it has (p <= 1 - 1/n).
            let p = (p as f32).clamp(0.0, 1.0 - (total as f32).recip());
            let target = p * sum;
            let mut running = 0.0f32;
            let found = values.iter().find(|&&v| {
                running += v;
                running > target
            });
            f64::from(found.copied().unwrap_or(0.0))
        })
        .collect();
    (f64::from(mean), ps)
}

/// The FLIP mean and the asked-for weighted percentiles of two images whose changed pixels lie
/// in `changed` (x0, y0, x1, y1 inclusive): the numbers `nv-flip` gives for the whole images.
pub fn stats(
    expected: &RgbaImage,
    actual: &RgbaImage,
    changed: [usize; 4],
    percentiles: &[f64],
) -> (f64, Vec<f64>) {
    let (w, h) = (expected.width() as usize, expected.height() as usize);
    let win = Window::around(changed, margin(PIXELS_PER_DEGREE), w, h);
    pool(error_map(expected, actual, win), w * h, percentiles)
}

/// [`stats`] over the pixels `mask` leaves: the error map in the window with the covered
/// pixels taken out, pooled over the pixels left (the covered ones counted nowhere). The
/// caller has made the covered pixels of both images the same.
pub fn stats_outside(
    expected: &RgbaImage,
    actual: &RgbaImage,
    changed: [usize; 4],
    percentiles: &[f64],
    mask: &super::mask::Mask,
) -> (f64, Vec<f64>) {
    let (w, h) = (expected.width() as usize, expected.height() as usize);
    let win = Window::around(changed, margin(PIXELS_PER_DEGREE), w, h);
    let map = error_map(expected, actual, win);
    let values = map
        .into_iter()
        .enumerate()
        .filter(|(i, _)| {
            let (x, y) = (win.x0 + i % win.width(), win.y0 + i / win.width());
            !mask.covers(y * w + x)
        })
        .map(|(_, v)| v)
        .collect();
    let left = (w * h).saturating_sub(mask.pixels() as usize);
    pool(values, left, percentiles)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_support_at_the_default_pixels_per_degree() {
        assert_eq!(spatial_radius(PIXELS_PER_DEGREE), 10);
        assert_eq!(feature_radius(PIXELS_PER_DEGREE), 9);
        assert_eq!(margin(PIXELS_PER_DEGREE), 20);
        let w = Window::around([3, 50, 10, 60], 20, 100, 70);
        assert_eq!(
            w,
            Window {
                x0: 0,
                y0: 30,
                x1: 31,
                y1: 70
            }
        );
    }
}
