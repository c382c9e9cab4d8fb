//! FLIP over the box of changed pixels grown by the filters' support gives the whole-image
//! error map inside the box, bit for bit, and zeros outside it; and the mean and weighted
//! percentiles pooled from the box alone are `nv-flip`'s for the whole image.

use std::path::Path;

use wmr_app::compare::flip::{self, PIXELS_PER_DEGREE, Window};
use wmr_app::compare::pixelmatch::{self, Pixels};
use wmr_app::compare::{Tolerances, compare_images, load_png};

fn fixture(name: &str) -> image::RgbaImage {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/pixelmatch")
        .join(format!("{name}.png"));
    load_png(&p).unwrap().0
}

fn pixels(img: &image::RgbaImage) -> Pixels<'_> {
    Pixels {
        data: img.as_raw(),
        width: img.width() as usize,
        height: img.height() as usize,
    }
}

/// x0, y0, x1, y1 (exclusive ends).
type Rect = (u32, u32, u32, u32);

/// Inverts the colours of the pixels in x0..x1 by y0..y1 (and halves their opacity with
/// `translucent`).
fn change(img: &mut image::RgbaImage, (x0, y0, x1, y1): Rect, translucent: bool) {
    for y in y0..y1 {
        for x in x0..x1 {
            let p = &mut img.get_pixel_mut(x, y).0;
            for c in &mut p[..3] {
                *c = 255 - *c;
            }
            if translucent {
                p[3] /= 2;
            }
        }
    }
}

const PERCENTILES: [f64; 7] = [0.0, 0.25, 0.5, 0.9, 0.99, 0.999, 1.0];

/// Checks the box against the whole image for one pair.
fn check(label: &str, e: &image::RgbaImage, a: &image::RgbaImage) {
    let (w, h) = (e.width() as usize, e.height() as usize);
    let counts = pixelmatch::count(
        &pixels(e),
        &pixels(a),
        &Tolerances::default().pixelmatch(),
        None,
    );
    let changed = counts.changed.expect("the pair differs");
    let whole = Window {
        x0: 0,
        y0: 0,
        x1: w,
        y1: h,
    };
    let full = flip::error_map(e, a, whole);
    let win = Window::around(changed, flip::margin(PIXELS_PER_DEGREE), w, h);
    assert!(win.width() * win.height() < w * h || label.starts_with("whole"));
    let boxed = flip::error_map(e, a, win);
    let mut inside = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let v = full[y * w + x];
            if (win.x0..win.x1).contains(&x) && (win.y0..win.y1).contains(&y) {
                inside.push(v);
            } else {
                assert_eq!(v, 0.0, "{label}: ({x}, {y}) outside the box is {v}");
            }
        }
    }
    let same = inside
        .iter()
        .zip(&boxed)
        .filter(|(p, q)| p.to_bits() == q.to_bits())
        .count();
    assert_eq!(
        (same, boxed.len()),
        (inside.len(), inside.len()),
        "{label}: the box's map differs from the whole image's"
    );
    assert!(
        boxed.iter().any(|&v| v > 0.0),
        "{label}: nothing to compare"
    );

    // nv-flip's own pool over the whole map.
    let map = nv_flip::FlipImageFloat::with_data(w as u32, h as u32, &full);
    let mut pool = nv_flip::FlipPool::from_image(&map);
    let (mean, ps) = flip::pool(boxed, w * h, &PERCENTILES);
    assert_eq!(
        mean.to_bits(),
        f64::from(pool.mean()).to_bits(),
        "{label}: mean"
    );
    for (p, v) in PERCENTILES.iter().zip(ps) {
        let theirs = f64::from(pool.get_percentile(*p as f32, true));
        assert_eq!(v.to_bits(), theirs.to_bits(), "{label}: percentile {p}");
    }
    // And through wmr compare's own measurement (FLIP always computed).
    let tol = Tolerances {
        flip_always: true,
        flip_percentiles: PERCENTILES.iter().map(|p| (*p, 1.0)).collect(),
        ..Tolerances::default()
    };
    let (r, _) = compare_images(label, e, a, &tol);
    assert_eq!(r.flip_mean, Some(f64::from(pool.mean())), "{label}");
}

#[test]
fn the_box_gives_the_whole_images_flip() {
    let base = fixture("4a");
    let (w, h) = base.dimensions();
    let cases: [(&str, &[Rect], bool); 6] = [
        ("middle", &[(200, 150, 206, 154)], false),
        ("top-left corner", &[(0, 0, 3, 3)], false),
        ("bottom-right corner", &[(w - 2, h - 5, w, h)], false),
        ("near the left edge", &[(12, 200, 15, 260)], false),
        (
            "two far apart",
            &[(40, 60, 42, 61), (380, 300, 384, 310)],
            false,
        ),
        ("translucent", &[(100, 300, 130, 305)], true),
    ];
    for (label, rects, translucent) in cases {
        let mut changed = base.clone();
        for r in rects {
            change(&mut changed, *r, translucent);
        }
        check(label, &base, &changed);
        check(label, &changed, &base);
    }
}

#[test]
fn the_box_gives_the_whole_images_flip_on_pixelmatch_pairs() {
    // 1a/1b differ in a few places; 3a/3b too; 6a/6b over most of the image.
    for (a, b) in [("1a", "1b"), ("3a", "3b"), ("6a", "6b")] {
        check(&format!("whole {a}/{b}"), &fixture(a), &fixture(b));
    }
}
