//! The settings a golden set keeps when it is drawn again: `wmr golden` over an existing set
//! (its `golden.toml` reads) takes the manifest's frames selection, sizes, renderer and
//! tolerances unless a flag overrides them ([`Kept`]), and `wmr check --update` re-selects the
//! frames of a run that now draws another number of them ([`frames_for`]). Also the renderers
//! a command opens, one per choice ([`Painters`]).
//!
//! Knows nothing of how sets are drawn, checked or written.

use std::path::Path;

use super::{DEFAULT_FRAMES, GoldenOptions, frame_selection};
use crate::Error;
use crate::painter::Painter;
use wmr_model::scenario::RendererChoice;
use wmr_output::compare::Tolerances;
use wmr_output::compare::manifest::{self, Manifest, MaskRecord, RenderRecord};

/// The frames `spec` keeps out of `n`, leniently, for a selection recorded in a manifest: as
/// [`frame_selection`], except that a frame number the run no longer draws stands for its
/// last frame and a word that is not known is left out (a manifest's `select` was checked
/// when it was read). Never empty when `n > 0`.
pub fn reselect(spec: &str, n: usize) -> Vec<usize> {
    if n == 0 {
        return Vec::new();
    }
    let mut out = Vec::new();
    for word in spec.split(',').map(str::trim).filter(|w| !w.is_empty()) {
        match word {
            "all" => out.extend(0..n),
            "first" => out.push(0),
            "middle" => out.push(n / 2),
            "last" => out.push(n - 1),
            number => {
                if let Ok(i) = number.parse::<usize>() {
                    out.push(i.min(n - 1));
                }
            }
        }
    }
    if out.is_empty() {
        out.push(n - 1);
    }
    out.sort_unstable();
    out.dedup();
    out
}

/// The frames a set recorded as `r` keeps when its run draws `n` frames: its `frames` while
/// the count is the one it was made from (hand edits kept); else its `select` evaluated again
/// ([`reselect`]), or, for a set without one, the listed frames that still exist plus the last.
pub fn frames_for(r: &RenderRecord, n: usize) -> Vec<usize> {
    if n == r.frame_count {
        return r.frames.clone();
    }
    if let Some(select) = &r.select {
        return reselect(select, n);
    }
    if n == 0 {
        return Vec::new();
    }
    let mut out: Vec<usize> = r.frames.iter().copied().filter(|&f| f < n).collect();
    out.push(n - 1);
    out.sort_unstable();
    out.dedup();
    out
}

/// What `wmr golden` draws one set with: the flags, else the existing set's manifest, else
/// the defaults.
pub(super) struct Kept {
    pub size: Option<(u32, u32)>,
    pub plot_size: Option<(u32, u32)>,
    pub renderer: RendererChoice,
    /// `None`: the renderer's own (exact for `cpu`).
    pub tolerances: Option<Tolerances>,
    /// The selection the new manifest records.
    pub select: Option<String>,
    /// The existing set's masks (written by hand; a new set has none).
    pub masks: Vec<MaskRecord>,
    /// The existing set's render record, when the frames come from it.
    from: Option<RenderRecord>,
}

impl Kept {
    /// The settings of the set in `folder` under `args`: an existing manifest that reads (it
    /// is bounded and checked as any manifest) gives what the flags leave open; one that does
    /// not read is replaced as if there were none.
    pub fn of(folder: &Path, args: &GoldenOptions) -> Kept {
        let path = folder.join(manifest::FILE);
        let old = std::fs::symlink_metadata(&path)
            .ok()
            .and_then(|_| Manifest::read(&path).ok());
        let old_renderer = old.as_ref().map(|m| match m.render.renderer.as_str() {
            "gpu" => RendererChoice::Gpu,
            _ => RendererChoice::Cpu,
        });
        let renderer = args
            .renderer
            .or(old_renderer)
            .unwrap_or(RendererChoice::Cpu);
        let pair = |p: [u32; 2]| (p[0], p[1]);
        // Tolerances go with the renderer: another one starts from its own.
        let tolerances = old
            .as_ref()
            .filter(|_| old_renderer == Some(renderer))
            .map(|m| m.tolerances.clone());
        let (select, from) = match (&args.frames, &old) {
            (Some(spec), _) => (Some(spec.trim().to_string()), None),
            (None, Some(m)) => (m.render.select.clone(), Some(m.render.clone())),
            (None, None) => (Some(DEFAULT_FRAMES.to_string()), None),
        };
        Kept {
            size: args.size.or(old.as_ref().map(|m| pair(m.render.size))),
            plot_size: args
                .plot_size
                .or(old.as_ref().map(|m| pair(m.render.plot_size))),
            renderer,
            tolerances,
            select,
            masks: old.as_ref().map(|m| m.masks.clone()).unwrap_or_default(),
            from,
        }
    }

    /// The frames kept out of the `n` the run draws: a `--frames` selection strictly (a frame
    /// that does not exist is a usage error), an existing set's as [`frames_for`] keeps them.
    pub fn frames(&self, n: usize) -> Result<Vec<usize>, Error> {
        match (&self.from, &self.select) {
            (Some(r), _) => Ok(frames_for(r, n)),
            (None, Some(spec)) => frame_selection(spec, n),
            (None, None) => frame_selection(DEFAULT_FRAMES, n),
        }
    }
}

/// The renderers a command opens, each choice once.
#[derive(Default)]
pub(crate) struct Painters(Vec<(RendererChoice, Painter)>);

impl Painters {
    /// The painter of `choice`, opened the first time it is asked for.
    pub fn open(&mut self, choice: RendererChoice) -> Result<&Painter, Error> {
        let k = match self.0.iter().position(|(c, _)| *c == choice) {
            Some(k) => k,
            None => {
                let opened = Painter::open(choice)?;
                self.0.push((choice, opened.painter));
                self.0.len() - 1
            }
        };
        Ok(&self.0[k].1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(frame_count: usize, frames: &[usize], select: Option<&str>) -> RenderRecord {
        RenderRecord {
            renderer: "cpu".into(),
            adapter: "cpu".into(),
            size: [64, 64],
            plot_size: [64, 64],
            stride: 5,
            frame_count,
            frames: frames.to_vec(),
            select: select.map(str::to_string),
        }
    }

    #[test]
    fn a_recorded_selection_is_evaluated_again_leniently() {
        assert_eq!(reselect("first,middle,last", 41), [0, 20, 40]);
        assert_eq!(reselect("0,10,20,55", 40), [0, 10, 20, 39]);
        assert_eq!(reselect("all", 3), [0, 1, 2]);
        assert_eq!(reselect("", 3), [2]);
        assert!(reselect("first", 0).is_empty());
    }

    #[test]
    fn frames_follow_the_count_the_run_draws() {
        // The same count: the listed frames, hand edits included.
        let r = record(56, &[0, 10, 20, 55], Some("first,middle,last"));
        assert_eq!(frames_for(&r, 56), [0, 10, 20, 55]);
        // Another count: the selection again.
        assert_eq!(frames_for(&r, 81), [0, 40, 80]);
        // No selection recorded: the listed frames that still exist, plus the last.
        let r = record(56, &[0, 10, 20, 55], None);
        assert_eq!(frames_for(&r, 41), [0, 10, 20, 40]);
        assert_eq!(frames_for(&r, 81), [0, 10, 20, 55, 80]);
    }
}
