//! Masks: pixel rectangles of an image left out of a comparison (a golden manifest's
//! `[[mask]]` entries, resolved for one image by the caller). A [`Mask`] says which pixels
//! are covered; a comparison sets the covered pixels of the actual image to the expected
//! image's (so no count, channel difference or FLIP value sees them, and FLIP is pooled over
//! the others), hashes compare with them blanked, and the pictures show them hatched:
//! diagonal grey and white stripes in the difference image, translucent stripes over the
//! expected and actual panels of a strip. Knows nothing of what was drawn where.

use image::{Rgba, RgbaImage};

/// Pixels of a `width` x `height` image covered by one or more rectangles.
#[derive(Clone, Debug)]
pub struct Mask {
    width: u32,
    bits: Vec<bool>,
    rects: Vec<[u32; 4]>,
    pixels: u64,
}

/// `[x, y, width, height]` clipped to a `width` x `height` image; `None` when nothing of it
/// is inside.
pub fn clip(r: [u32; 4], width: u32, height: u32) -> Option<[u32; 4]> {
    let [x, y, w, h] = r;
    let x1 = x.saturating_add(w).min(width);
    let y1 = y.saturating_add(h).min(height);
    (x < x1 && y < y1).then(|| [x, y, x1 - x, y1 - y])
}

impl Mask {
    /// The pixels of a `width` x `height` image inside any of `rects` (each clipped to the
    /// image; those wholly outside are dropped).
    pub fn new(rects: &[[u32; 4]], width: u32, height: u32) -> Self {
        let rects: Vec<[u32; 4]> = rects
            .iter()
            .filter_map(|&r| clip(r, width, height))
            .collect();
        let mut bits = vec![false; width as usize * height as usize];
        for &[x, y, w, h] in &rects {
            for row in y..y + h {
                let start = row as usize * width as usize + x as usize;
                bits[start..start + w as usize].fill(true);
            }
        }
        let pixels = bits.iter().filter(|&&b| b).count() as u64;
        Self {
            width,
            bits,
            rects,
            pixels,
        }
    }

    /// The rectangles, clipped to the image, as given (they may overlap).
    pub fn rects(&self) -> &[[u32; 4]] {
        &self.rects
    }

    /// How many pixels are covered (each once, however many rectangles hold it).
    pub fn pixels(&self) -> u64 {
        self.pixels
    }

    pub fn is_empty(&self) -> bool {
        self.pixels == 0
    }

    /// Whether pixel (x, y) is covered.
    pub fn contains(&self, x: u32, y: u32) -> bool {
        x < self.width
            && self
                .bits
                .get(y as usize * self.width as usize + x as usize)
                .copied()
                .unwrap_or(false)
    }

    /// Whether the pixel at index `i` (row by row) is covered.
    pub fn covers(&self, i: usize) -> bool {
        self.bits.get(i).copied().unwrap_or(false)
    }
}

/// `img` with every covered pixel taken from `from` (an image of the same size).
pub fn with_pixels_of(img: &RgbaImage, from: &RgbaImage, mask: &Mask) -> RgbaImage {
    let mut out = img.clone();
    let buf: &mut [u8] = &mut out;
    for (i, (o, f)) in buf
        .chunks_exact_mut(4)
        .zip(from.as_raw().chunks_exact(4))
        .enumerate()
    {
        if mask.covers(i) {
            o.copy_from_slice(f);
        }
    }
    out
}

/// `img` with every covered pixel made transparent black.
pub fn blanked(img: &RgbaImage, mask: &Mask) -> RgbaImage {
    let mut out = img.clone();
    let buf: &mut [u8] = &mut out;
    for (i, o) in buf.chunks_exact_mut(4).enumerate() {
        if mask.covers(i) {
            o.fill(0);
        }
    }
    out
}

/// The pixel hash ([`super::manifest::pixel_hash`]) of `img` with the covered pixels blanked.
pub fn masked_hash(img: &RgbaImage, mask: &Mask) -> String {
    super::manifest::pixel_hash(&blanked(img, mask))
}

/// Whether two images are the same size and the same outside `rects` (compared by their
/// pixel hashes with the covered pixels blanked).
pub fn same_outside(expected: &RgbaImage, actual: &RgbaImage, rects: &[[u32; 4]]) -> bool {
    if expected.dimensions() != actual.dimensions() {
        return false;
    }
    let mask = Mask::new(rects, expected.width(), expected.height());
    masked_hash(expected, &mask) == masked_hash(actual, &mask)
}

/// The hatch's stripes: 4 px wide, running from bottom left to top right.
pub const HATCH_STRIPE: u32 = 4;
/// The hatch's colours: grey stripes on white.
pub const HATCH_GREY: [u8; 4] = [150, 150, 150, 255];
pub const HATCH_WHITE: [u8; 4] = [255, 255, 255, 255];

/// Whether (x, y) lies on one of the hatch's grey stripes.
pub fn on_grey_stripe(x: u32, y: u32) -> bool {
    ((x + y) / HATCH_STRIPE).is_multiple_of(2)
}

fn each_pixel(img: &mut RgbaImage, rects: &[[u32; 4]], f: impl Fn(u32, u32, &mut Rgba<u8>)) {
    let (w, h) = img.dimensions();
    for r in rects.iter().filter_map(|&r| clip(r, w, h)) {
        let [x0, y0, rw, rh] = r;
        for y in y0..y0 + rh {
            for x in x0..x0 + rw {
                f(x, y, img.get_pixel_mut(x, y));
            }
        }
    }
}

/// Draws `rects` hatched over `img`: grey and white diagonal stripes, opaque (the difference
/// image, where the covered pixels were not compared).
pub fn hatch(img: &mut RgbaImage, rects: &[[u32; 4]]) {
    each_pixel(img, rects, |x, y, p| {
        *p = Rgba(if on_grey_stripe(x, y) {
            HATCH_GREY
        } else {
            HATCH_WHITE
        });
    });
}

/// Draws `rects` hatched over `img` so that what lies under them still shows: the grey
/// stripes blended half over the pixels, the pixels between them left alone (the expected
/// and actual panels of a strip).
pub fn shade(img: &mut RgbaImage, rects: &[[u32; 4]]) {
    each_pixel(img, rects, |x, y, p| {
        if on_grey_stripe(x, y) {
            for (v, g) in p.0.iter_mut().zip(HATCH_GREY).take(3) {
                *v = ((u16::from(*v) + u16::from(g)) / 2) as u8;
            }
            p.0[3] = 255;
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rects_are_clipped_and_counted_once() {
        let m = Mask::new(&[[2, 2, 4, 4], [4, 4, 10, 10], [50, 0, 3, 3]], 8, 8);
        assert_eq!(m.rects(), [[2, 2, 4, 4], [4, 4, 4, 4]]);
        assert_eq!(m.pixels(), 16 + 16 - 4);
        assert!(m.contains(2, 2) && m.contains(7, 7) && !m.contains(1, 2) && !m.contains(8, 0));
        assert_eq!(clip([0, 0, u32::MAX, u32::MAX], 5, 6), Some([0, 0, 5, 6]));
        assert_eq!(clip([5, 0, 1, 1], 5, 6), None);
    }

    #[test]
    fn hashes_compare_outside_the_mask_only() {
        let a = RgbaImage::from_pixel(6, 4, Rgba([10, 20, 30, 255]));
        let mut b = a.clone();
        b.put_pixel(5, 3, Rgba([0, 0, 0, 255]));
        assert!(!same_outside(&a, &b, &[]));
        assert!(!same_outside(&a, &b, &[[0, 0, 5, 4]]));
        assert!(same_outside(&a, &b, &[[5, 3, 1, 1]]));
    }

    #[test]
    fn hatching_alternates_stripes() {
        let mut img = RgbaImage::from_pixel(16, 16, Rgba([0, 0, 255, 255]));
        hatch(&mut img, &[[0, 0, 8, 16]]);
        assert_eq!(img.get_pixel(0, 0).0, HATCH_GREY);
        assert_eq!(img.get_pixel(4, 0).0, HATCH_WHITE);
        assert_eq!(img.get_pixel(1, 2).0, HATCH_GREY);
        assert_eq!(img.get_pixel(1, 3).0, HATCH_WHITE);
        assert_eq!(img.get_pixel(8, 0).0, [0, 0, 255, 255], "outside the rect");
        let mut s = RgbaImage::from_pixel(8, 8, Rgba([0, 0, 0, 255]));
        shade(&mut s, &[[0, 0, 8, 8]]);
        assert_eq!(s.get_pixel(0, 0).0, [75, 75, 75, 255]);
        assert_eq!(s.get_pixel(4, 0).0, [0, 0, 0, 255]);
    }
}

#[cfg(test)]
mod compare_tests {
    use super::super::{Tolerances, compare_images, compare_images_masked};
    use image::{Rgba, RgbaImage};

    /// A grey image, and the same with a black block at (10, 10) and a red pixel at (30, 5).
    fn pair() -> (RgbaImage, RgbaImage) {
        let e = RgbaImage::from_pixel(40, 30, Rgba([200, 200, 200, 255]));
        let mut a = e.clone();
        for y in 10..16 {
            for x in 10..20 {
                a.put_pixel(x, y, Rgba([0, 0, 0, 255]));
            }
        }
        a.put_pixel(30, 5, Rgba([255, 0, 0, 255]));
        (e, a)
    }

    #[test]
    fn masked_pixels_count_nowhere() {
        let (e, a) = pair();
        let tol = Tolerances {
            flip_always: true,
            ..Tolerances::default()
        };
        let (plain, _) = compare_images("x", &e, &a, &tol);
        assert_eq!(plain.diff_pixels, 61);
        assert!(!plain.passed);
        let (r, marks) = compare_images_masked("x", &e, &a, &tol, &[[8, 8, 14, 10]]);
        assert_eq!((r.diff_pixels, r.masked_pixels), (1, 140));
        assert_eq!(r.masked, [[8, 8, 14, 10]]);
        assert!((r.diff_ratio - 1.0 / (1200.0 - 140.0)).abs() < 1e-12);
        assert!(r.flip_mean.unwrap() < plain.flip_mean.unwrap());
        assert_eq!(marks.len(), 1200);
        let both = [[8, 8, 14, 10], [28, 0, 100, 100]];
        let (r, _) = compare_images_masked("x", &e, &a, &Tolerances { exact: true, ..tol }, &both);
        assert!(r.passed, "{:?}", r.failures);
        assert_eq!((r.max_channel_diff, r.flip_mean), (0, Some(0.0)));
        assert_eq!(r.masked, [[8, 8, 14, 10], [28, 0, 12, 30]]);
        assert_eq!(r.masked_pixels, 140 + 360);
    }

    #[test]
    fn the_difference_image_shows_the_mask_hatched() {
        let (e, a) = pair();
        let masked = [[8, 8, 14, 10]];
        let (r, marks) = compare_images_masked("x", &e, &a, &Tolerances::default(), &masked);
        let dir = tempfile::tempdir().unwrap();
        let mut r = r;
        super::super::write_diff_images(dir.path(), &mut r, &e, &a, &marks).unwrap();
        let d = image::open(dir.path().join("x.diff.png"))
            .unwrap()
            .to_rgba8();
        for (x, y, p) in d.enumerate_pixels() {
            if (8..22).contains(&x) && (8..18).contains(&y) {
                let want = if super::on_grey_stripe(x, y) {
                    super::HATCH_GREY
                } else {
                    super::HATCH_WHITE
                };
                assert_eq!(p.0, want, "({x}, {y})");
            }
        }
        assert_eq!(
            d.get_pixel(30, 5).0,
            [255, 0, 0, 255],
            "the unmasked change is red"
        );
        let s = image::open(dir.path().join("x.strip.png"))
            .unwrap()
            .to_rgba8();
        let band = super::super::STRIP_LABEL_HEIGHT;
        // The actual panel: the black block shows through the stripes.
        let at = |x: u32, y: u32| s.get_pixel(x + 44, y + band).0;
        assert_eq!(at(10, 14), [75, 75, 75, 255]);
        assert_eq!(at(12, 10), [0, 0, 0, 255]);
        assert_eq!(s.get_pixel(2 * 44 + 10, 14 + band).0, super::HATCH_GREY);
        assert_eq!(
            s.get_pixel(10, 14 + band).0,
            [175, 175, 175, 255],
            "expected, shaded"
        );
    }
}
