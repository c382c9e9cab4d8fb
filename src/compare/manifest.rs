//! A golden folder's manifest, `golden.toml`: which scenario the images show, every setting
//! they were drawn with, which renderer (and adapter) drew them, the tolerances to check them
//! with, and each image's SHA-256 over its decoded pixels (so a re-render with the same pixels
//! passes without a pixel comparison, whatever its PNG bytes). Written by `wmr golden`, read by
//! `wmr check` and `wmr run --check`. Knows nothing of scenarios or renderers beyond their
//! names.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use super::Tolerances;

/// The manifest's file name inside a golden folder.
pub const FILE: &str = "golden.toml";

/// Most images one manifest may list (a golden set is a handful of frames and the plots).
pub const MAX_IMAGES: usize = 10_000;

/// Largest manifest file read.
pub const MAX_BYTES: u64 = 4 * 1024 * 1024;

/// `golden.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// The wmr release that wrote it.
    pub wmr_version: String,
    /// A built-in scenario's name, or a scenario file's path relative to the manifest's folder.
    pub scenario: String,
    pub render: RenderRecord,
    pub tolerances: Tolerances,
    /// The images of the set, by path relative to the manifest's folder.
    #[serde(rename = "image")]
    pub images: Vec<ImageRecord>,
}

/// The render settings the images were drawn with (the rest come from the scenario file).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RenderRecord {
    /// "cpu" or "gpu": `wmr check` draws with the same kind.
    pub renderer: String,
    /// The adapter (or CPU renderer) that drew them, in words.
    pub adapter: String,
    /// Frame size [width, height] in px.
    pub size: [u32; 2],
    /// Summary plot size [width, height] in px.
    pub plot_size: [u32; 2],
    /// Every `stride`-th step is a frame (from the scenario; recorded so a changed stride shows).
    pub stride: usize,
    /// How many frames the run drew, and which the set keeps (indices).
    pub frame_count: usize,
    pub frames: Vec<usize>,
}

/// One image of the set.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImageRecord {
    pub path: String,
    /// SHA-256 of the decoded pixels: width and height (4 bytes each, big-endian), then the
    /// RGBA bytes row by row.
    pub sha256: String,
}

/// Why a manifest cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ManifestError {
    #[error("{}: {why}", path.display())]
    Read { path: PathBuf, why: String },
    #[error("{}: {why}", path.display())]
    Invalid { path: PathBuf, why: String },
}

/// The SHA-256 of an image's decoded pixels, as lowercase hex.
pub fn pixel_hash(img: &image::RgbaImage) -> String {
    let mut h = Sha256::new();
    h.update(img.width().to_be_bytes());
    h.update(img.height().to_be_bytes());
    h.update(img.as_raw());
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

impl Manifest {
    /// Reads and checks `path` (size bounded before reading; image paths relative, inside
    /// the folder, and unique).
    pub fn read(path: &Path) -> Result<Self, ManifestError> {
        let read = |why: String| ManifestError::Read {
            path: path.to_path_buf(),
            why,
        };
        let len = std::fs::metadata(path)
            .map_err(|e| read(e.to_string()))?
            .len();
        if len > MAX_BYTES {
            return Err(read(format!("{len} bytes, over the limit of {MAX_BYTES}")));
        }
        let text = std::fs::read_to_string(path).map_err(|e| read(e.to_string()))?;
        let m: Manifest = toml::from_str(&text).map_err(|e| ManifestError::Invalid {
            path: path.to_path_buf(),
            why: e.to_string().trim_end().to_string(),
        })?;
        m.check(path)?;
        Ok(m)
    }

    fn check(&self, path: &Path) -> Result<(), ManifestError> {
        let invalid = |why: String| {
            Err(ManifestError::Invalid {
                path: path.to_path_buf(),
                why,
            })
        };
        if self.images.len() > MAX_IMAGES {
            return invalid(format!(
                "key `image`: {} images, over the limit of {MAX_IMAGES}",
                self.images.len()
            ));
        }
        let mut seen = std::collections::BTreeSet::new();
        for i in &self.images {
            let p = Path::new(&i.path);
            let plain = !i.path.is_empty()
                && p.components()
                    .all(|c| matches!(c, std::path::Component::Normal(_)));
            if !plain {
                return invalid(format!(
                    "key `image.path`: `{}` must be a relative path inside the folder",
                    i.path
                ));
            }
            if !seen.insert(i.path.as_str()) {
                return invalid(format!("key `image.path`: `{}` is listed twice", i.path));
            }
            if i.sha256.len() != 64 || !i.sha256.bytes().all(|b| b.is_ascii_hexdigit()) {
                return invalid(format!(
                    "key `image.sha256` of `{}`: not a SHA-256 in hex",
                    i.path
                ));
            }
        }
        if !matches!(self.render.renderer.as_str(), "cpu" | "gpu") {
            return invalid(format!(
                "key `render.renderer`: `{}` is not cpu or gpu",
                self.render.renderer
            ));
        }
        let t = &self.tolerances;
        if !(0.0..=1.0).contains(&t.threshold)
            || !(0.0..=1.0).contains(&t.max_diff_ratio)
            || !(0.0..=1.0).contains(&t.flip_mean)
        {
            return invalid(
                "key `tolerances`: threshold, max_diff_ratio and flip_mean are 0 to 1".into(),
            );
        }
        Ok(())
    }

    /// The manifest as TOML, with a header comment.
    pub fn to_toml(&self) -> String {
        let body = toml::to_string(self).expect("a manifest serializes");
        format!(
            "# Golden images written by `wmr golden`; `wmr check` draws the scenario again with\n\
             # these settings and compares the images listed here.\n{body}"
        )
    }
}

/// Every manifest under `dir` (itself included), sorted; at most `limit`, descending at most
/// `depth` folders.
pub fn find(dir: &Path, depth: usize, limit: usize) -> Result<Vec<PathBuf>, ManifestError> {
    let mut found = Vec::new();
    let mut stack = vec![(dir.to_path_buf(), 0usize)];
    while let Some((d, level)) = stack.pop() {
        let entries = std::fs::read_dir(&d).map_err(|e| ManifestError::Read {
            path: d.clone(),
            why: e.to_string(),
        })?;
        for e in entries.flatten() {
            let p = e.path();
            let Ok(kind) = e.file_type() else { continue };
            if kind.is_dir() && level < depth {
                stack.push((p, level + 1));
            } else if kind.is_file() && e.file_name() == FILE {
                found.push(p);
                if found.len() > limit {
                    return Err(ManifestError::Read {
                        path: dir.to_path_buf(),
                        why: format!("more than {limit} manifests"),
                    });
                }
            }
        }
    }
    found.sort();
    Ok(found)
}
