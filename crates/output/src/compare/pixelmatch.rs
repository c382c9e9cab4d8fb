//! Per-pixel colour difference in the YIQ space with anti-aliasing detection: an exact port of
//! Mapbox's pixelmatch v7.2.0 (`index.js`: Kotsarenko and Ramos' YIQ metric, Vysniauskas'
//! anti-aliased pixel detection), so that the counts are pixelmatch's own, pixel for pixel.
//! Every expression keeps pixelmatch's order of operations in `f64` (JavaScript's numbers), the
//! neighbourhood scans keep its order (columns outside, rows inside: the first darkest and
//! brightest neighbour found wins a tie), and semi-transparent pixels are blended as it blends
//! them. `tests/it/pixelmatch.rs` checks the counts and difference images against pixelmatch's
//! own test suite.

use serde::Serialize;

/// What semi-transparent pixels are blended against before their colours are compared.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Alpha {
    /// pixelmatch's default (`checkerboard: true`): a fixed pseudo-random pattern of dark and
    /// light channels, so a transparent pixel differs from an opaque one of any colour.
    #[default]
    Checkerboard,
    /// Plain white (`checkerboard: false`): a transparent pixel equals an opaque white one.
    White,
}

/// An RGBA8 image as pixelmatch sees it: rows of 4-byte pixels, no padding.
#[derive(Clone, Copy, Debug)]
pub struct Pixels<'a> {
    pub data: &'a [u8],
    pub width: usize,
    pub height: usize,
}

impl Pixels<'_> {
    #[inline]
    fn at(&self, i: usize) -> [u8; 4] {
        let p = &self.data[4 * i..4 * i + 4];
        [p[0], p[1], p[2], p[3]]
    }
}

/// The background channel values pixelmatch blends against at byte offset `k` of the image.
#[inline]
fn background(k: usize, alpha: Alpha) -> [f64; 3] {
    match alpha {
        Alpha::White => [255.0; 3],
        Alpha::Checkerboard => {
            // `48 + 159 * (k % 2)`, `48 + 159 * ((k / 1.618033988749895 | 0) % 2)`, ...
            let k = k as f64;
            [
                48.0 + 159.0 * (k % 2.0),
                48.0 + 159.0 * ((k / 1.618_033_988_749_895).trunc() % 2.0),
                48.0 + 159.0 * ((k / 2.618_033_988_749_895).trunc() % 2.0),
            ]
        }
    }
}

/// Channel differences, blended against the background at byte offset `k` when either pixel
/// is not opaque.
#[inline]
fn channel_deltas(p: [u8; 4], q: [u8; 4], k: usize, alpha: Alpha) -> (f64, f64, f64) {
    let [r1, g1, b1, a1] = p.map(f64::from);
    let [r2, g2, b2, a2] = q.map(f64::from);
    if p[3] < 255 || q[3] < 255 {
        let [rb, gb, bb] = background(k, alpha);
        let da = a1 - a2;
        (
            (r1 * a1 - r2 * a2 - rb * da) / 255.0,
            (g1 * a1 - g2 * a2 - gb * da) / 255.0,
            (b1 * a1 - b2 * a2 - bb * da) / 255.0,
        )
    } else {
        (r1 - r2, g1 - g2, b1 - b2)
    }
}

#[inline]
fn brightness(dr: f64, dg: f64, db: f64) -> f64 {
    dr * 0.298_895_31 + dg * 0.586_622_47 + db * 0.114_482_23
}

/// pixelmatch's `colorDelta`: the squared YIQ distance between two different pixels (0 to
/// 35215), negative when the second is the brighter. `k` is the pixels' byte offset.
pub fn color_delta(p: [u8; 4], q: [u8; 4], k: usize, alpha: Alpha) -> f64 {
    let (dr, dg, db) = channel_deltas(p, q, k, alpha);
    let y = brightness(dr, dg, db);
    let i = dr * 0.595_977_99 - dg * 0.274_176_10 - db * 0.321_801_89;
    let q = dr * 0.211_470_17 - dg * 0.522_617_11 + db * 0.311_146_94;
    let delta = 0.5053 * y * y + 0.299 * i * i + 0.1957 * q * q;
    if y > 0.0 { -delta } else { delta }
}

/// pixelmatch's `brightnessDelta`: the brightness difference of a centre pixel (at byte offset
/// `k`, whose background both pixels are blended against) and a neighbour; exactly 0 for
/// identical pixels.
#[inline]
fn brightness_delta(centre: [u8; 4], other: [u8; 4], k: usize, alpha: Alpha) -> f64 {
    if centre == other {
        return 0.0;
    }
    let (dr, dg, db) = channel_deltas(centre, other, k, alpha);
    brightness(dr, dg, db)
}

/// The clamped 3 x 3 neighbourhood of (x, y) and whether it is cut by the image's border
/// (pixelmatch then counts one equal neighbour in advance).
#[inline]
fn neighbourhood(x: usize, y: usize, w: usize, h: usize) -> (usize, usize, usize, usize, u32) {
    let (x0, y0) = (x.saturating_sub(1), y.saturating_sub(1));
    let (x2, y2) = ((x + 1).min(w - 1), (y + 1).min(h - 1));
    let edge = x == x0 || x == x2 || y == y0 || y == y2;
    (x0, y0, x2, y2, u32::from(edge))
}

/// pixelmatch's `hasManySiblings`: whether (x, y) has 3 or more identical neighbours in `img`
/// (a cut-off neighbourhood at the border counts as one).
fn has_many_siblings(img: &Pixels, x: usize, y: usize) -> bool {
    let (w, h) = (img.width, img.height);
    let (x0, y0, x2, y2, mut zeroes) = neighbourhood(x, y, w, h);
    let val = img.at(y * w + x);
    for nx in x0..=x2 {
        for ny in y0..=y2 {
            if nx == x && ny == y {
                continue;
            }
            zeroes += u32::from(val == img.at(ny * w + nx));
            if zeroes > 2 {
                return true;
            }
        }
    }
    false
}

/// pixelmatch's `antialiased`: whether pixel (x, y) of `img` is likely anti-aliasing against
/// `other`: at most 2 equal neighbours, both a darker and a brighter one, and the darkest or
/// the brightest (the first found, scanning columns then rows) has 3+ identical neighbours in
/// both images.
pub fn antialiased(img: &Pixels, other: &Pixels, x: usize, y: usize, alpha: Alpha) -> bool {
    let (w, h) = (img.width, img.height);
    let (x0, y0, x2, y2, mut zeroes) = neighbourhood(x, y, w, h);
    let k = 4 * (y * w + x);
    let centre = img.at(y * w + x);
    let (mut min, mut max) = (0.0, 0.0);
    let (mut min_at, mut max_at) = ((0, 0), (0, 0));
    for nx in x0..=x2 {
        for ny in y0..=y2 {
            if nx == x && ny == y {
                continue;
            }
            let delta = brightness_delta(centre, img.at(ny * w + nx), k, alpha);
            if delta == 0.0 {
                zeroes += 1;
                if zeroes > 2 {
                    return false;
                }
            } else if delta < min {
                min = delta;
                min_at = (nx, ny);
            } else if delta > max {
                max = delta;
                max_at = (nx, ny);
            }
        }
    }
    if min == 0.0 || max == 0.0 {
        return false;
    }
    let flat = |(px, py): (usize, usize)| {
        has_many_siblings(img, px, py) && has_many_siblings(other, px, py)
    };
    flat(min_at) || flat(max_at)
}

/// The largest YIQ distance that `threshold` (0..1) allows: `35215 * threshold * threshold`.
pub fn max_delta(threshold: f64) -> f64 {
    35215.0 * threshold * threshold
}

/// How one pixel compared, for the difference image.
pub const MARK_SAME: u8 = 0;
pub const MARK_AA: u8 = 1;
pub const MARK_DIFF: u8 = 2;

/// What to count.
#[derive(Clone, Copy, Debug)]
pub struct Options {
    pub threshold: f64,
    /// pixelmatch's `includeAA`: count anti-aliased pixels as differences.
    pub include_aa: bool,
    pub alpha: Alpha,
}

/// The outcome of pixelmatch's loop over two images of the same size.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Counts {
    /// pixelmatch's return value: pixels over the threshold, anti-aliasing excluded.
    pub diff: u64,
    /// Pixels over the threshold judged anti-aliasing (0 with `include_aa`).
    pub aa: u64,
    /// The largest difference of any channel (alpha included) of any pixel.
    pub max_channel: u8,
    /// The smallest rectangle (x0, y0, x1, y1), inclusive, holding every pixel whose bytes
    /// differ; `None` for identical images.
    pub changed: Option<[usize; 4]>,
}

/// pixelmatch's main loop: classifies every pixel whose bytes differ. With `marks`, writes a
/// [`MARK_DIFF`] or [`MARK_AA`] per pixel over the threshold (the others are left alone).
pub fn count(a: &Pixels, b: &Pixels, opts: &Options, mut marks: Option<&mut [u8]>) -> Counts {
    let mut out = Counts::default();
    if a.data == b.data {
        return out;
    }
    let max_delta = max_delta(opts.threshold);
    let w = a.width;
    for y in 0..a.height {
        let row = 4 * y * w..4 * (y + 1) * w;
        if a.data[row.clone()] == b.data[row] {
            continue;
        }
        for x in 0..w {
            let i = y * w + x;
            let (p, q) = (a.at(i), b.at(i));
            if p == q {
                continue;
            }
            for c in 0..4 {
                out.max_channel = out.max_channel.max(p[c].abs_diff(q[c]));
            }
            out.changed = Some(match out.changed {
                None => [x, y, x, y],
                Some([x0, y0, x1, y1]) => [x0.min(x), y0, x1.max(x), y1.max(y)],
            });
            if color_delta(p, q, 4 * i, opts.alpha).abs() <= max_delta {
                continue;
            }
            let is_aa = !opts.include_aa
                && (antialiased(a, b, x, y, opts.alpha) || antialiased(b, a, x, y, opts.alpha));
            let mark = if is_aa {
                out.aa += 1;
                MARK_AA
            } else {
                out.diff += 1;
                MARK_DIFF
            };
            if let Some(m) = marks.as_deref_mut() {
                m[i] = mark;
            }
        }
    }
    out
}

/// pixelmatch's output image with its default options (`alpha: 0.1`, differences red
/// `[255, 0, 0]`, anti-aliasing yellow `[255, 255, 0]`): every other pixel is the expected
/// image's brightness faded towards white, truncated to a byte as pixelmatch's output buffer
/// stores it. All pixels opaque.
pub fn draw_diff(expected: &Pixels, marks: &[u8], out: &mut [u8]) {
    const ALPHA: f64 = 0.1;
    for (i, o) in out.chunks_exact_mut(4).enumerate() {
        let rgb = match marks[i] {
            MARK_DIFF => [255, 0, 0],
            MARK_AA => [255, 255, 0],
            _ => {
                let [r, g, b, a] = expected.at(i).map(f64::from);
                let val = 255.0 + (brightness(r, g, b) - 255.0) * ALPHA * a / 255.0;
                let v = val as u8;
                [v, v, v]
            }
        };
        o.copy_from_slice(&[rgb[0], rgb[1], rgb[2], 255]);
    }
}
