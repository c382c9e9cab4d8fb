//! A golden folder's manifest, `golden.toml`: which scenario the images show, every setting
//! they were drawn with, which renderer (and adapter) drew them, the tolerances to check them
//! with, and each image's SHA-256 over its decoded pixels (so a re-render with the same pixels
//! passes without a pixel comparison, whatever its PNG bytes). Written by `wmr golden`, read by
//! `wmr check` and `wmr run --check`. Knows nothing of scenarios or renderers beyond their
//! names.
//!
//! Manifests come from outside (a pull request can change them): [`Manifest::read`] reads one
//! within bounds and checks every value with errors that name the file, line, column and key
//! ([`validate`]); [`find`] looks for them below a folder without leaving the root it is given.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use super::Tolerances;

mod find;
mod located;
mod validate;
mod validate_masks;

pub use find::{Found, find, is_wmr_scratch};
pub use located::Located;
pub use validate::{MAX_FRAME_COUNT, MAX_RENDER_SIDE};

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
    /// Parts of the images left out of the comparison (`[[mask]]`); none by default, and an
    /// empty list is not written, so a manifest without masks reads and writes as before.
    #[serde(default, rename = "mask", skip_serializing_if = "Vec::is_empty")]
    pub masks: Vec<MaskRecord>,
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
    /// The `--frames` selection the set was made with (`first,middle,last`, `all`, frame
    /// numbers), evaluated again when the run draws another number of frames; absent in sets
    /// made before it was recorded (their `frames` stand for themselves).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub select: Option<String>,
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

/// A `[[mask]]` entry: pixels of some images left out of the comparison (and shown hatched).
/// Either a drawn element wmr knows (`element`, with `run` for the robot of a named run) or a
/// pixel rectangle (`rect`), never both; `images` limits it to the listed images that match
/// one of its globs (all of them without). Checked by [`validate`].
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaskRecord {
    /// One of [`MASK_ELEMENTS`]: where the check's own drawing put it, image by image.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub element: Option<String>,
    /// With `element = "robot"`: the run whose robot (runs drawn together); default the first.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub run: Option<String>,
    /// [x, y, width, height] in pixels, from the image's top left corner.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rect: Option<[u32; 4]>,
    /// Globs over the image paths the manifest lists (`frames/*`, `plots/path.png`); `*` stays
    /// within one folder, `**` crosses folders. Empty: every image.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub images: Vec<String>,
}

/// The elements a mask can name.
pub const MASK_ELEMENTS: [&str; 4] = ["title", "legend", "time", "robot"];

/// Most `[[mask]]` entries one manifest may hold, and most globs one entry may list.
pub const MAX_MASKS: usize = 1_000;

/// The globs of a mask's `images`, as a check matches them against the listed image paths.
pub fn mask_globs(patterns: &[String]) -> Result<globset::GlobSet, globset::Error> {
    let mut b = globset::GlobSetBuilder::new();
    for p in patterns {
        b.add(
            globset::GlobBuilder::new(p)
                .literal_separator(true)
                .backslash_escape(true)
                .build()?,
        );
    }
    b.build()
}

/// Why a manifest cannot be used (all bad input: exit 2).
#[derive(Debug, thiserror::Error)]
pub enum ManifestError {
    /// The file (or a folder searched for manifests) could not be read.
    #[error("{}: {why}", wmr_base::shown::path(path))]
    Read { path: PathBuf, why: String },
    /// A manifest that reads but does not hold a valid set: `FILE:LINE:COL: key `K`: ...`.
    #[error(transparent)]
    Invalid(#[from] Located),
    /// A manifest (or a folder) that names something outside the trust boundary: a file
    /// outside the root, not a regular file, or too large. Nothing of it was read.
    #[error("{}: key `{key}`: {why}", wmr_base::shown::path(path))]
    Refused {
        path: PathBuf,
        key: String,
        why: String,
    },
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
    /// Reads and checks `path`: a regular file of at most [`MAX_BYTES`] (refused before it is
    /// read otherwise), valid TOML of a manifest, every value in range (see [`validate`]).
    pub fn read(path: &Path) -> Result<Self, ManifestError> {
        let text =
            wmr_base::infile::read_text(path, MAX_BYTES).map_err(|why| ManifestError::Read {
                path: path.to_path_buf(),
                why: format!("the manifest {why}"),
            })?;
        Self::parse(&text, &path.display().to_string())
    }

    /// Parses and checks manifest text; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<Self, ManifestError> {
        let loc = located::Source { file, src: text };
        let m: Manifest = toml::from_str(text).map_err(|e| located::toml_error(&loc, &e))?;
        validate::check(&m, &loc)?;
        Ok(m)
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
