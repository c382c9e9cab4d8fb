//! The `[[mask]]` entries of a parsed manifest, checked: each is either a drawn element wmr
//! knows or a pixel rectangle inside the largest image a set may have, `run` only with the
//! robot, and every `images` glob one that builds. Errors are located at their key
//! (`mask[K].element`, ...) like the manifest's other values. Knows nothing of where an
//! element is drawn.

use std::ops::Range;

use serde::Deserialize;
use toml::Spanned;

use super::located::Located;
use super::validate::{MAX_RENDER_SIDE, Place};
use super::{MASK_ELEMENTS, MAX_MASKS, MaskRecord, mask_globs};
use wmr_base::shown::text;

/// The places of a mask's keys.
#[derive(Deserialize, Default)]
#[serde(default)]
pub(super) struct MaskPlaces {
    element: Option<Place>,
    run: Option<Place>,
    rect: Option<Spanned<Vec<Place>>>,
    images: Option<Spanned<Vec<Place>>>,
}

type Err<'a> = &'a dyn Fn(Option<Range<usize>>, &str, String) -> Located;

/// Checks every mask; `places` are the `[[mask]]` tables' places, in order.
pub(super) fn check(
    masks: &[MaskRecord],
    places: &[Spanned<MaskPlaces>],
    err: Err,
) -> Result<(), Located> {
    if masks.len() > MAX_MASKS {
        return Err(err(
            places.get(MAX_MASKS).map(Spanned::span),
            "mask",
            format!("{} masks, over the limit of {MAX_MASKS}", masks.len()),
        ));
    }
    let none = Spanned::new(0..0, MaskPlaces::default());
    for (k, m) in masks.iter().enumerate() {
        let p = places.get(k);
        let table = p.map(Spanned::span).filter(|s| !s.is_empty());
        check_one(k, m, p.unwrap_or(&none).get_ref(), table, err)?;
    }
    Ok(())
}

fn check_one(
    k: usize,
    m: &MaskRecord,
    p: &MaskPlaces,
    table: Option<Range<usize>>,
    err: Err,
) -> Result<(), Located> {
    let key = |f: &str| format!("mask[{k}].{f}");
    let at = |s: &Option<Place>| s.as_ref().map(Spanned::span).or(table.clone());
    match (&m.element, &m.rect) {
        (Some(_), Some(_)) => {
            return Err(err(
                p.rect.as_ref().map(Spanned::span).or(table.clone()),
                &key("rect"),
                "a mask is either an `element` or a `rect`, not both".into(),
            ));
        }
        (None, None) => {
            return Err(err(
                table.clone(),
                &format!("mask[{k}]"),
                format!(
                    "needs an `element` ({}) or a `rect` = [x, y, width, height] in px",
                    MASK_ELEMENTS.join(", ")
                ),
            ));
        }
        (Some(e), None) if !MASK_ELEMENTS.contains(&e.as_str()) => {
            return Err(err(
                at(&p.element),
                &key("element"),
                format!(
                    "`{}` is not an element wmr draws: one of {}",
                    text(e),
                    MASK_ELEMENTS.join(", ")
                ),
            ));
        }
        (Some(_), None) => {}
        (None, Some(r)) => check_rect(r, p.rect.as_ref(), &key("rect"), table.clone(), err)?,
    }
    if let Some(run) = &m.run {
        if m.element.as_deref() != Some("robot") {
            return Err(err(
                at(&p.run),
                &key("run"),
                "names the run of a robot: only with `element = \"robot\"`".into(),
            ));
        }
        if run.trim().is_empty() {
            return Err(err(
                at(&p.run),
                &key("run"),
                "is empty; it names one of the runs drawn".into(),
            ));
        }
    }
    check_images(k, m, p, table, err)
}

/// `[x, y, width, height]`: four values, a side above 0, inside the largest image a set may
/// have ([`MAX_RENDER_SIDE`] on each side).
fn check_rect(
    r: &[u32; 4],
    p: Option<&Spanned<Vec<Place>>>,
    key: &str,
    table: Option<Range<usize>>,
    err: Err,
) -> Result<(), Located> {
    let span = p.map(Spanned::span).or(table);
    if let Some(p) = p
        && p.get_ref().len() != 4
    {
        return Err(err(
            span,
            key,
            format!(
                "has {} values; it is [x, y, width, height] in px",
                p.get_ref().len()
            ),
        ));
    }
    let [x, y, w, h] = r.map(u64::from);
    if w == 0 || h == 0 {
        return Err(err(
            span,
            key,
            format!("{w} x {h} px covers nothing: width and height must be above 0"),
        ));
    }
    let max = u64::from(MAX_RENDER_SIDE);
    if x + w > max || y + h > max {
        return Err(err(
            span,
            key,
            format!("[{x}, {y}, {w}, {h}] reaches past {max} px, the largest image a set may have"),
        ));
    }
    Ok(())
}

/// Each glob of `images` builds; at most [`MAX_MASKS`] of them, none empty.
fn check_images(
    k: usize,
    m: &MaskRecord,
    p: &MaskPlaces,
    table: Option<Range<usize>>,
    err: Err,
) -> Result<(), Located> {
    let key = format!("mask[{k}].images");
    let at = |i: usize| {
        p.images
            .as_ref()
            .map(|s| s.get_ref().get(i).map_or_else(|| s.span(), Spanned::span))
            .or(table.clone())
    };
    if m.images.len() > MAX_MASKS {
        return Err(err(
            at(usize::MAX),
            &key,
            format!("{} globs, over the limit of {MAX_MASKS}", m.images.len()),
        ));
    }
    for (i, g) in m.images.iter().enumerate() {
        if g.trim().is_empty() {
            return Err(err(
                at(i),
                &key,
                "an empty glob; it matches image paths such as `frames/*`".into(),
            ));
        }
        if let Err(e) = mask_globs(std::slice::from_ref(g)) {
            let why = match e.kind() {
                globset::ErrorKind::UnclosedClass => "an unclosed `[`".to_string(),
                other => other.to_string(),
            };
            return Err(err(
                at(i),
                &key,
                format!("`{}` is not a glob: {why}", text(g)),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::{Manifest, ManifestError, MaskRecord};

    use super::super::validate::tests::GOOD;

    fn with(masks: &str) -> Result<Manifest, String> {
        let text = format!("{GOOD}{masks}");
        Manifest::parse(&text, "g/golden.toml").map_err(|e| match e {
            ManifestError::Invalid(e) => e.to_string(),
            other => panic!("{other:?}"),
        })
    }

    #[test]
    fn masks_read_and_round_trip_and_none_are_not_written() {
        let m = with(
            "\n[[mask]]\nelement = \"title\"\n\n[[mask]]\nrect = [1, 2, 3, 4]\nimages = [\"frames/*\"]\n\n[[mask]]\nelement = \"robot\"\nrun = \"a\"\n",
        )
        .unwrap();
        assert_eq!(
            m.masks,
            [
                MaskRecord {
                    element: Some("title".into()),
                    ..Default::default()
                },
                MaskRecord {
                    rect: Some([1, 2, 3, 4]),
                    images: vec!["frames/*".into()],
                    ..Default::default()
                },
                MaskRecord {
                    element: Some("robot".into()),
                    run: Some("a".into()),
                    ..Default::default()
                },
            ]
        );
        assert_eq!(Manifest::parse(&m.to_toml(), "again").unwrap(), m);
        let plain = Manifest::parse(GOOD, "g").unwrap();
        assert!(plain.masks.is_empty());
        assert!(!plain.to_toml().contains("mask"), "{}", plain.to_toml());
    }

    #[test]
    fn bad_masks_are_located_at_their_key() {
        let cases = [
            (
                "element = \"titel\"",
                ":21:11: key `mask[0].element`: `titel` is not an element",
            ),
            (
                "element = \"title\"\nrect = [0, 0, 1, 1]",
                ":22:8: key `mask[0].rect`: a mask is either",
            ),
            (
                "images = [\"frames/*\"]",
                "key `mask[0]`: needs an `element`",
            ),
            (
                "rect = [0, 0, 0, 5]",
                ":21:8: key `mask[0].rect`: 0 x 5 px covers nothing",
            ),
            (
                "rect = [8000, 0, 500, 5]",
                ":21:8: key `mask[0].rect`: [8000, 0, 500, 5] reaches past 8192 px",
            ),
            ("rect = [0, 0, 5]", ":21:8: key `rect`"),
            (
                "rect = [0, 0, 5, 5, 5]",
                ":21:8: key `mask[0].rect`: has 5 values",
            ),
            (
                "element = \"title\"\nrun = \"a\"",
                ":22:7: key `mask[0].run`: names the run of a robot",
            ),
            (
                "element = \"legend\"\nimages = [\"frames/*\", \"plots/[a\"]",
                ":22:23: key `mask[0].images`: `plots/[a` is not a glob",
            ),
            (
                "element = \"legend\"\nimage = [\"x\"]",
                "unknown field `image`",
            ),
            ("rect = [-1, 0, 5, 5]", ":21:9: key `rect`"),
        ];
        for (entry, want) in cases {
            let e = with(&format!("\n[[mask]]\n{entry}\n")).unwrap_err();
            assert!(e.contains(want), "{entry:?}: {e}");
        }
        let e =
            with("\n[[mask]]\nelement = \"time\"\n\n[[mask]]\nelement = \"robot\"\nrun = \" \"\n")
                .unwrap_err();
        assert!(e.contains(":25:7: key `mask[1].run`: is empty"), "{e}");
    }
}
