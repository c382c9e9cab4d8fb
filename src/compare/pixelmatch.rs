//! Per-pixel colour difference in the YIQ space with anti-aliasing detection, after Mapbox's
//! pixelmatch (Kotsalis' YIQ metric and Vysniauskas' anti-aliased pixel detection), so a
//! half-pixel shift of an edge can be told apart from a real change.

use image::RgbaImage;

/// RGBA blended over white, as pixelmatch does for translucent pixels.
fn blend(c: u8, a: f64) -> f64 {
    255.0 + (f64::from(c) - 255.0) * a
}

fn rgb(img: &RgbaImage, x: u32, y: u32) -> (f64, f64, f64) {
    let p = img.get_pixel(x, y).0;
    let a = f64::from(p[3]) / 255.0;
    (blend(p[0], a), blend(p[1], a), blend(p[2], a))
}

fn y_of(r: f64, g: f64, b: f64) -> f64 {
    r * 0.298_895_31 + g * 0.586_622_47 + b * 0.114_482_23
}

/// Squared YIQ distance between two pixels (0 to 35215), signed by which is brighter when
/// `y_only` is set (then only the brightness difference is returned).
pub fn color_delta(
    a: &RgbaImage,
    b: &RgbaImage,
    ax: u32,
    ay: u32,
    bx: u32,
    by: u32,
    y_only: bool,
) -> f64 {
    let (r1, g1, b1) = rgb(a, ax, ay);
    let (r2, g2, b2) = rgb(b, bx, by);
    let y = y_of(r1, g1, b1) - y_of(r2, g2, b2);
    if y_only {
        return y;
    }
    let i = (r1 * 0.595_977_99 - g1 * 0.274_176_08 - b1 * 0.321_801_91)
        - (r2 * 0.595_977_99 - g2 * 0.274_176_08 - b2 * 0.321_801_91);
    let q = (r1 * 0.211_470_17 - g1 * 0.522_617_69 + b1 * 0.311_147_52)
        - (r2 * 0.211_470_17 - g2 * 0.522_617_69 + b2 * 0.311_147_52);
    let delta = 0.5053 * y * y + 0.299 * i * i + 0.1957 * q * q;
    if y > 0.0 { -delta } else { delta }
}

/// The largest YIQ distance that `threshold` (0..1) allows.
pub fn max_delta(threshold: f64) -> f64 {
    35215.0 * threshold * threshold
}

fn same(a: &RgbaImage, x1: u32, y1: u32, x2: u32, y2: u32) -> bool {
    a.get_pixel(x1, y1) == a.get_pixel(x2, y2)
}

/// Whether (x, y) has many (3 or more) identical neighbours in `img`.
fn has_many_siblings(img: &RgbaImage, x: u32, y: u32) -> bool {
    let (w, h) = img.dimensions();
    let (x0, y0) = (x.saturating_sub(1), y.saturating_sub(1));
    let (x1, y1) = ((x + 1).min(w - 1), (y + 1).min(h - 1));
    let mut zeroes = u32::from(x == x0 || x == x1 || y == y0 || y == y1);
    for ny in y0..=y1 {
        for nx in x0..=x1 {
            if (nx, ny) == (x, y) {
                continue;
            }
            if same(img, x, y, nx, ny) {
                zeroes += 1;
            }
            if zeroes > 2 {
                return true;
            }
        }
    }
    false
}

/// Whether pixel (x, y) of `a` looks like anti-aliasing against `b`: it lies on an edge between
/// its darkest and brightest neighbours, and one of those sits in a flat area in both images.
pub fn antialiased(a: &RgbaImage, b: &RgbaImage, x: u32, y: u32) -> bool {
    let (w, h) = a.dimensions();
    let (x0, y0) = (x.saturating_sub(1), y.saturating_sub(1));
    let (x1, y1) = ((x + 1).min(w - 1), (y + 1).min(h - 1));
    let mut zeroes = u32::from(x == x0 || x == x1 || y == y0 || y == y1);
    let (mut min, mut max) = (0.0, 0.0);
    let (mut min_xy, mut max_xy) = (None, None);
    for ny in y0..=y1 {
        for nx in x0..=x1 {
            if (nx, ny) == (x, y) {
                continue;
            }
            let delta = color_delta(a, a, x, y, nx, ny, true);
            if delta == 0.0 {
                zeroes += 1;
                if zeroes > 2 {
                    return false;
                }
            } else if delta < min {
                min = delta;
                min_xy = Some((nx, ny));
            } else if delta > max {
                max = delta;
                max_xy = Some((nx, ny));
            }
        }
    }
    let (Some((mnx, mny)), Some((mxx, mxy))) = (min_xy, max_xy) else {
        return false;
    };
    (has_many_siblings(a, mnx, mny) && has_many_siblings(b, mnx, mny))
        || (has_many_siblings(a, mxx, mxy) && has_many_siblings(b, mxx, mxy))
}
