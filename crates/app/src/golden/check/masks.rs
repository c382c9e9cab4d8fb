//! A golden set's `[[mask]]` entries resolved for one listed image of the run a check just
//! drew: a `rect` as written, an `element` where that drawing put it (the frame plan and the
//! summary figures are laid out again from the run's scenario and run, as they were drawn,
//! and asked through `wmr_draw::view::elements`). An element an image does not draw (a
//! figure's robot, a frame without a title) covers nothing there. Nothing here compares or
//! prints; the comparison of masked images is `wmr_output::compare::mask`'s.

use std::cell::OnceCell;
use std::path::Path;

use globset::GlobSet;
use image::RgbaImage;

use crate::Error;
use crate::run::RunOutcome;
use wmr_base::shown;
use wmr_draw::view::elements::{Element, PixelRect, figure_element_rects};
use wmr_draw::view::{FramePlan, SummaryPlot, summary_plots};
use wmr_output::compare::manifest::{self, Manifest, MaskRecord};
use wmr_output::compare::mask::{Mask, same_outside};

/// The masks of one set, for the run drawn to check it; the layouts are made once, when a
/// mask first names an element.
pub(super) struct Masks<'a> {
    masks: Vec<(&'a MaskRecord, Option<GlobSet>, Option<Element>)>,
    outcome: &'a RunOutcome,
    plan: OnceCell<FramePlan>,
    plots: OnceCell<Vec<SummaryPlot>>,
}

/// A bad mask (its manifest was checked when read, so only a `run` naming none of the runs
/// drawn gets here): bad input, naming the manifest and the key.
fn refused(path: &Path, k: usize, key: &str, why: String) -> Error {
    Error::Usage(format!(
        "{}: key `mask[{k}].{key}`: {why}",
        shown::path(path)
    ))
}

impl<'a> Masks<'a> {
    /// The masks of manifest `m` (at `path`) for `outcome`, the run drawn with its settings.
    pub(super) fn new(
        path: &Path,
        m: &'a Manifest,
        outcome: &'a RunOutcome,
    ) -> Result<Self, Error> {
        let first = outcome.scenario.simulation.name.as_str();
        let mut masks = Vec::with_capacity(m.masks.len());
        for (k, mask) in m.masks.iter().enumerate() {
            let globs = match mask.images.is_empty() {
                true => None,
                false => Some(
                    manifest::mask_globs(&mask.images)
                        .map_err(|e| refused(path, k, "images", e.to_string()))?,
                ),
            };
            if let Some(run) = mask.run.as_deref().filter(|r| *r != first) {
                return Err(refused(
                    path,
                    k,
                    "run",
                    format!(
                        "no run named `{}`: the set draws one run, `{}`",
                        shown::text(run),
                        shown::text(first)
                    ),
                ));
            }
            let element = match mask.element.as_deref() {
                Some("title") => Some(Element::Title),
                Some("legend") => Some(Element::Legend),
                Some("time") => Some(Element::Time),
                Some("robot") => Some(Element::Robot(0)),
                Some(other) => {
                    return Err(refused(
                        path,
                        k,
                        "element",
                        format!("`{}` is not an element wmr draws", shown::text(other)),
                    ));
                }
                None => None,
            };
            masks.push((mask, globs, element));
        }
        Ok(Self {
            masks,
            outcome,
            plan: OnceCell::new(),
            plots: OnceCell::new(),
        })
    }

    /// The pixel rectangles masked in the listed image `image` (a path as the manifest lists
    /// it), in the masks' order; empty without masks.
    pub(super) fn rects(&self, image: &str) -> Vec<PixelRect> {
        let mut out = Vec::new();
        for (mask, globs, element) in &self.masks {
            if globs.as_ref().is_some_and(|g| !g.is_match(image)) {
                continue;
            }
            match (mask.rect, element) {
                (Some(r), _) => out.push(r),
                (None, Some(e)) => out.extend(self.element_rects(image, *e)),
                (None, None) => {}
            }
        }
        out
    }

    /// Where the drawn run put `e` in `image`: frame `frames/frame_K.png` or figure
    /// `plots/NAME.png`; nothing for another image.
    fn element_rects(&self, image: &str, e: Element) -> Vec<PixelRect> {
        if let Some(k) = frame_index(image) {
            let plan = self.plan.get_or_init(|| self.frame_plan());
            return match k < plan.rows.len() {
                true => plan.element_rect(k, e).into_iter().collect(),
                false => Vec::new(),
            };
        }
        let Some(name) = image
            .strip_prefix("plots/")
            .and_then(|n| n.strip_suffix(".png"))
        else {
            return Vec::new();
        };
        let plots = self.plots.get_or_init(|| self.summary_plots());
        plots
            .iter()
            .filter(|p| p.name == name)
            .flat_map(|p| figure_element_rects(&p.figure, e))
            .collect()
    }

    /// The frames' plan, as the run's animation was planned.
    fn frame_plan(&self) -> FramePlan {
        let (s, run) = (&self.outcome.scenario, &self.outcome.run);
        match &self.outcome.monte_carlo {
            Some(mc) => FramePlan::with_monte_carlo(&s.simulation, run, &s.render, &mc.run),
            None => FramePlan::new(&s.simulation, run, &s.render),
        }
    }

    /// The summary figures, as the run's plots were drawn.
    fn summary_plots(&self) -> Vec<SummaryPlot> {
        let (s, run) = (&self.outcome.scenario, &self.outcome.run);
        let cfg = &s.render;
        let mut plots = summary_plots(&s.simulation, run, cfg, cfg.plot_width, cfg.plot_height);
        if let Some(mc) = &self.outcome.monte_carlo {
            plots.push(wmr_draw::view::monte_carlo::spread_plot(
                &s.simulation,
                &mc.run,
                cfg,
            ));
        }
        plots
    }
}

/// `K` of `frames/frame_K.png`.
fn frame_index(image: &str) -> Option<usize> {
    let k = image.strip_prefix("frames/frame_")?.strip_suffix(".png")?;
    k.bytes()
        .all(|b| b.is_ascii_digit())
        .then(|| k.parse().ok())
        .flatten()
}

/// Whether the drawn image passes at once: its pixel hash is the manifest's, or, with masks,
/// the two images are the same outside them (hashes with the masked pixels blanked; the
/// golden file's own hash was checked against the manifest's already).
pub(super) fn identical(
    expected: &RgbaImage,
    actual: &RgbaImage,
    sha256: &str,
    masked: &[PixelRect],
) -> bool {
    match masked.is_empty() {
        true => manifest::pixel_hash(actual) == sha256,
        false => same_outside(expected, actual, masked),
    }
}

/// `masked` clipped to a `width` x `height` image, and how many pixels it covers (an
/// [`wmr_output::compare::ImageReport`]'s `masked` and `masked_pixels`).
pub(super) fn covered(masked: &[PixelRect], width: u32, height: u32) -> (Vec<PixelRect>, u64) {
    let m = Mask::new(masked, width, height);
    (m.rects().to_vec(), m.pixels())
}

#[cfg(test)]
mod tests {
    #[test]
    fn frame_indices_come_from_frame_names_only() {
        use super::frame_index;
        assert_eq!(frame_index("frames/frame_0010.png"), Some(10));
        assert_eq!(frame_index("frames/frame_12345.png"), Some(12345));
        assert_eq!(frame_index("frames/frame_+1.png"), None);
        assert_eq!(frame_index("plots/frame_0001.png"), None);
        assert_eq!(frame_index("frames/frame_.png"), None);
    }
}
