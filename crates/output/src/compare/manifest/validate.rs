//! The values of a parsed manifest, checked: sizes, frame lists, hashes (one canonical form),
//! tolerances and the renderer, each error located at its key in `golden.toml` (file, line,
//! column, key) as scenario errors are. A manifest that fails here is bad input (exit 2),
//! never "images differ".

use std::ops::Range;
use std::path::{Component, Path};

use serde::Deserialize;
use serde::de::IgnoredAny;
use toml::Spanned;

use super::located::{Located, Source};
use super::{MAX_IMAGES, Manifest};
use wmr_base::shown::text;

/// Where a value is in the file (its contents are not kept).
pub(super) type Place = Spanned<IgnoredAny>;

/// The places of the keys checked here, read from the same text; a key that cannot be placed
/// is reported without a line.
#[derive(Deserialize, Default)]
#[serde(default)]
struct Places {
    wmr_version: Option<Place>,
    scenario: Option<Place>,
    render: Option<RenderPlaces>,
    tolerances: Option<TolerancePlaces>,
    image: Vec<ImagePlaces>,
    mask: Vec<Spanned<super::validate_masks::MaskPlaces>>,
}

#[derive(Deserialize, Default)]
#[serde(default)]
struct RenderPlaces {
    renderer: Option<Place>,
    size: Option<Spanned<Vec<Place>>>,
    plot_size: Option<Spanned<Vec<Place>>>,
    stride: Option<Place>,
    frame_count: Option<Place>,
    frames: Option<Spanned<Vec<Place>>>,
    select: Option<Place>,
}

#[derive(Deserialize, Default)]
#[serde(default)]
struct TolerancePlaces {
    threshold: Option<Place>,
    max_diff_ratio: Option<Place>,
    flip_mean: Option<Place>,
    flip_percentiles: Option<Place>,
}

#[derive(Deserialize, Default)]
#[serde(default)]
struct ImagePlaces {
    path: Option<Place>,
    sha256: Option<Place>,
}

fn span(p: &Option<Place>) -> Option<Range<usize>> {
    p.as_ref().map(Spanned::span)
}

/// Most frames a set may have been made from: one per step of the longest run a scenario
/// allows (its step limit + 1; `wmr_app::golden` checks that the two agree).
pub const MAX_FRAME_COUNT: usize = 5_000_001;

/// Largest frame or plot side a set may have been drawn at (the scenario limit, which
/// `wmr_app::golden` checks this agrees with).
pub const MAX_RENDER_SIDE: u32 = 8192;

/// Checks every value of `m`, parsed from `loc.src`.
pub(super) fn check(m: &Manifest, loc: &Source) -> Result<(), Located> {
    let places: Places = toml::from_str(loc.src).unwrap_or_default();
    let err = |s: Option<Range<usize>>, key: &str, msg: String| loc.error(s, Some(key.into()), msg);
    if m.wmr_version.trim().is_empty() {
        return Err(err(
            span(&places.wmr_version),
            "wmr_version",
            "is empty; it names the wmr release that wrote the set".into(),
        ));
    }
    if m.scenario.trim().is_empty() {
        return Err(err(
            span(&places.scenario),
            "scenario",
            "is empty; it names a built-in scenario or a scenario file".into(),
        ));
    }
    check_render(m, places.render.unwrap_or_default(), &err)?;
    check_tolerances(m, places.tolerances.unwrap_or_default(), &err)?;
    check_images(m, &places.image, &err)?;
    super::validate_masks::check(&m.masks, &places.mask, &err)
}

type Err<'a> = &'a dyn Fn(Option<Range<usize>>, &str, String) -> Located;

fn check_render(m: &Manifest, p: RenderPlaces, err: Err) -> Result<(), Located> {
    let r = &m.render;
    if !matches!(r.renderer.as_str(), "cpu" | "gpu") {
        return Err(err(
            span(&p.renderer),
            "render.renderer",
            format!("`{}` is not cpu or gpu", text(&r.renderer)),
        ));
    }
    side_pair("render.size", &r.size, p.size.as_ref(), err)?;
    side_pair("render.plot_size", &r.plot_size, p.plot_size.as_ref(), err)?;
    if r.stride == 0 {
        return Err(err(
            span(&p.stride),
            "render.stride",
            "must be above 0".into(),
        ));
    }
    if !(1..=MAX_FRAME_COUNT).contains(&r.frame_count) {
        return Err(err(
            span(&p.frame_count),
            "render.frame_count",
            format!(
                "{} is out of range: a run draws 1 to {MAX_FRAME_COUNT} frames",
                r.frame_count
            ),
        ));
    }
    let frames_at = |k: usize| {
        p.frames
            .as_ref()
            .map(|f| f.get_ref().get(k).map_or_else(|| f.span(), Spanned::span))
    };
    if r.frames.len() > MAX_IMAGES {
        return Err(err(
            frames_at(usize::MAX),
            "render.frames",
            format!("{} frames, over the limit of {MAX_IMAGES}", r.frames.len()),
        ));
    }
    for (k, &f) in r.frames.iter().enumerate() {
        if f >= r.frame_count {
            return Err(err(
                frames_at(k),
                "render.frames",
                format!(
                    "frame {f} does not exist: the set was made from {} frames (0 to {})",
                    r.frame_count,
                    r.frame_count - 1
                ),
            ));
        }
        if k > 0 && f <= r.frames[k - 1] {
            return Err(err(
                frames_at(k),
                "render.frames",
                format!(
                    "must be sorted and unique: frame {f} comes after frame {}",
                    r.frames[k - 1]
                ),
            ));
        }
    }
    check_select(r.select.as_deref(), &p, err)
}

/// Longest `render.select` read: a selection is a few words or frame numbers.
const MAX_SELECT_BYTES: usize = 64 * 1024;

/// `render.select`, when present: comma-separated `first`, `middle`, `last`, `all` or frame
/// numbers, not empty. Numbers past the frame count are allowed: the selection is evaluated
/// again against the count a run draws (one past it means its last frame).
fn check_select(select: Option<&str>, p: &RenderPlaces, err: Err) -> Result<(), Located> {
    let Some(s) = select else { return Ok(()) };
    let at = span(&p.select);
    if s.len() > MAX_SELECT_BYTES {
        return Err(err(
            at,
            "render.select",
            format!("{} bytes, over the limit of {MAX_SELECT_BYTES}", s.len()),
        ));
    }
    let words: Vec<&str> = s
        .split(',')
        .map(str::trim)
        .filter(|w| !w.is_empty())
        .collect();
    if words.is_empty() {
        return Err(err(
            at,
            "render.select",
            "is empty; it is the frames selection: first, middle, last, all or frame numbers"
                .into(),
        ));
    }
    for w in words {
        let known = matches!(w, "first" | "middle" | "last" | "all") || w.parse::<usize>().is_ok();
        if !known {
            return Err(err(
                at,
                "render.select",
                format!(
                    "`{}` is not first, middle, last, all or a frame number",
                    text(w)
                ),
            ));
        }
    }
    Ok(())
}

/// A `[width, height]`: exactly two values (the parsed array keeps only two, so the count
/// comes from the text), each side 16 to the scenario limit.
fn side_pair(
    key: &str,
    v: &[u32; 2],
    p: Option<&Spanned<Vec<Place>>>,
    err: Err,
) -> Result<(), Located> {
    let max = MAX_RENDER_SIDE;
    if let Some(p) = p
        && p.get_ref().len() != 2
    {
        return Err(err(
            Some(p.span()),
            key,
            format!(
                "has {} values; it is [width, height] in px",
                p.get_ref().len()
            ),
        ));
    }
    for (k, side) in v.iter().enumerate() {
        if !(16..=max).contains(side) {
            let at = p.map(|p| p.get_ref().get(k).map_or_else(|| p.span(), Spanned::span));
            return Err(err(
                at,
                key,
                format!(
                    "{} x {} px is out of range: each side must be 16 to {max} px",
                    v[0], v[1]
                ),
            ));
        }
    }
    Ok(())
}

fn check_tolerances(m: &Manifest, p: TolerancePlaces, err: Err) -> Result<(), Located> {
    let t = &m.tolerances;
    let fraction = |v: f64| v.is_finite() && (0.0..=1.0).contains(&v);
    for (key, v, at) in [
        ("tolerances.threshold", t.threshold, &p.threshold),
        (
            "tolerances.max_diff_ratio",
            t.max_diff_ratio,
            &p.max_diff_ratio,
        ),
        ("tolerances.flip_mean", t.flip_mean, &p.flip_mean),
    ] {
        if !fraction(v) {
            return Err(err(
                span(at),
                key,
                format!("{v} is out of range: it is a fraction, 0 to 1"),
            ));
        }
    }
    for &(q, limit) in &t.flip_percentiles {
        if !fraction(q) || !fraction(limit) {
            return Err(err(
                span(&p.flip_percentiles),
                "tolerances.flip_percentiles",
                format!(
                    "({q}, {limit}) is out of range: a percentile and a FLIP value, each 0 to 1"
                ),
            ));
        }
    }
    Ok(())
}

fn check_images(m: &Manifest, places: &[ImagePlaces], err: Err) -> Result<(), Located> {
    if m.images.len() > MAX_IMAGES {
        return Err(err(
            None,
            "image",
            format!("{} images, over the limit of {MAX_IMAGES}", m.images.len()),
        ));
    }
    let mut seen = std::collections::BTreeSet::new();
    for (k, i) in m.images.iter().enumerate() {
        let p = places.get(k);
        let path_at = p.and_then(|p| span(&p.path));
        let key = |f: &str| format!("image[{k}].{f}");
        let plain = !i.path.is_empty()
            && Path::new(&i.path)
                .components()
                .all(|c| matches!(c, Component::Normal(_)));
        if !plain {
            return Err(err(
                path_at,
                &key("path"),
                format!(
                    "`{}` must be a relative path inside the set's folder (no `..`, not absolute)",
                    text(&i.path)
                ),
            ));
        }
        if !seen.insert(i.path.as_str()) {
            return Err(err(
                path_at,
                &key("path"),
                format!("`{}` is listed twice", text(&i.path)),
            ));
        }
        let sha_at = p.and_then(|p| span(&p.sha256));
        let h = &i.sha256;
        if h.len() != 64 || !h.bytes().all(|b| b.is_ascii_hexdigit()) {
            return Err(err(
                sha_at,
                &key("sha256"),
                format!(
                    "not a SHA-256: 64 hex digits, {} characters given",
                    h.chars().count()
                ),
            ));
        }
        if h.bytes().any(|b| b.is_ascii_uppercase()) {
            return Err(err(
                sha_at,
                &key("sha256"),
                "upper-case hex: a SHA-256 is written in lower case (the one form `wmr golden` \
                 writes), so that it compares equal"
                    .into(),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
pub(super) mod tests {
    use super::super::{Manifest, ManifestError};

    /// A valid manifest the validation tests edit (the masks' tests too).
    pub(in super::super) const GOOD: &str = r#"wmr_version = "1.0.0"
scenario = "lecture10-spin"

[render]
renderer = "cpu"
adapter = "cpu"
size = [64, 64]
plot_size = [64, 64]
stride = 5
frame_count = 21
frames = [0, 10, 20]

[tolerances]
exact = true

[[image]]
path = "frames/frame_0000.png"
sha256 = "0123456789abcdef0123456789abcdef0123456789abcdef0123456789abcdef"
"#;

    fn error(edit: (&str, &str)) -> String {
        let text = GOOD.replacen(edit.0, edit.1, 1);
        assert_ne!(text, GOOD, "the edit {edit:?} applies");
        match Manifest::parse(&text, "g/golden.toml") {
            Err(ManifestError::Invalid(e)) => e.to_string(),
            other => panic!("{edit:?}: {other:?}"),
        }
    }

    #[test]
    fn a_good_manifest_reads_and_round_trips() {
        let m = Manifest::parse(GOOD, "g/golden.toml").unwrap();
        assert_eq!(m.render.frames, [0, 10, 20]);
        assert_eq!(Manifest::parse(&m.to_toml(), "again").unwrap(), m);
        assert_eq!(m.render.select, None, "absent in older manifests");
        assert!(
            !m.to_toml().contains("select"),
            "and not written when absent"
        );
        let with = GOOD.replace(
            "frames = [0, 10, 20]",
            "frames = [0, 10, 20]\nselect = \"first,5,last\"",
        );
        let m = Manifest::parse(&with, "g/golden.toml").unwrap();
        assert_eq!(m.render.select.as_deref(), Some("first,5,last"));
        assert_eq!(Manifest::parse(&m.to_toml(), "again").unwrap(), m);
    }

    #[test]
    fn bad_values_are_located_at_their_key() {
        let cases = [
            (
                ("size = [64, 64]", "size = [0, 0]"),
                "g/golden.toml:7:9: key `render.size`",
            ),
            (
                ("size = [64, 64]", "size = [64, 64, 64]"),
                "g/golden.toml:7:8: key `render.size`: has 3 values",
            ),
            (
                ("plot_size = [64, 64]", "plot_size = [64, 9000]"),
                "g/golden.toml:8:18: key `render.plot_size`",
            ),
            (("stride = 5", "stride = 0"), ":9:10: key `render.stride`"),
            (
                ("frames = [0, 10, 20]", "frames = [0, 10, 21]"),
                ":11:18: key `render.frames`: frame 21 does not exist",
            ),
            (
                ("frames = [0, 10, 20]", "frames = [0, 10, 10]"),
                ":11:18: key `render.frames`: must be sorted and unique",
            ),
            (
                ("frame_count = 21", "frame_count = 0"),
                ":10:15: key `render.frame_count`",
            ),
            (("\"1.0.0\"", "\"  \""), ":1:15: key `wmr_version`"),
            (
                ("0123456789abcdef0123", "0123456789ABCDEF0123"),
                ":18:10: key `image[0].sha256`: upper-case hex",
            ),
            (
                ("0123456789abcdef0123", "0123"),
                ":18:10: key `image[0].sha256`: not a SHA-256",
            ),
            (
                ("exact = true", "threshold = nan"),
                ":14:13: key `tolerances.threshold`",
            ),
            (
                ("exact = true", "flip_mean = 2.0"),
                ":14:13: key `tolerances.flip_mean`",
            ),
            (
                ("\"frames/frame_0000.png\"", "\"../x.png\""),
                ":17:8: key `image[0].path`",
            ),
            (
                ("renderer = \"cpu\"", "renderer = \"tpu\""),
                ":5:12: key `render.renderer`",
            ),
            (
                (
                    "frames = [0, 10, 20]",
                    "frames = [0, 10, 20]\nselect = \"first,fist\"",
                ),
                ":12:10: key `render.select`: `fist` is not first",
            ),
            (
                (
                    "frames = [0, 10, 20]",
                    "frames = [0, 10, 20]\nselect = \" , \"",
                ),
                ":12:10: key `render.select`: is empty",
            ),
        ];
        for (edit, want) in cases {
            let e = error(edit);
            assert!(e.contains(want), "{edit:?}: {e}");
        }
    }

    #[test]
    fn type_errors_are_located_too() {
        let e = error(("stride = 5", "stride = -5"));
        assert!(e.starts_with("g/golden.toml:9:10: key `stride`"), "{e}");
        let e = error(("stride = 5", "stride = 5\nextra = 1"));
        assert!(e.contains("unknown field `extra`"), "{e}");
    }
}
