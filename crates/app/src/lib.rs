//! wmr's library API: the pipelines behind every command (run, golden, check, sweep,
//! identify, compare, model, list) as functions over typed options that return typed results
//! and a typed [`Error`]. The `wmr` binary, the tests, the benches and the Python package call
//! this crate; it never parses flags or picks exit codes' wording for a terminal.
//!
//! The layers below are re-exported under their module names so that one dependency reaches
//! them all: [`kinematics`], [`control`], [`dynamics`] and [`scenario`] (the model crate),
//! [`draw`], [`plot`], [`view`], [`raster`], [`renderer`] and [`vector`] (the drawing crate),
//! [`render`] (the GPU crate, with the `gpu` feature), [`output`] and [`compare`] (the output
//! crate), and the leaves ([`infile`], [`shown`], [`located`], [`numfmt`], [`markup`]).
#![forbid(unsafe_code)]

pub mod compare_files;
pub mod error;
pub mod golden;
pub mod identify;
pub mod interrupt;
pub mod list;
pub mod model;
mod outputs;
pub mod painter;
pub mod record;
pub mod run;
pub mod run_check;
pub mod sweep;

pub use wmr_base::{color, infile, located, markup, numfmt, out, outln, say, say_err, shown};
pub use wmr_draw::{draw, plot, raster, renderer, vector, view};
#[cfg(feature = "gpu")]
pub use wmr_gpu::render;
pub use wmr_model::{control, dynamics, kinematics, scenario};
pub use wmr_output::{compare, output};

pub use error::Error;

/// How a command that checks something ended when it did not fail.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Done, and everything compared matched (exit 0).
    Pass,
    /// A comparison found differences beyond tolerance (exit 1): not an error, not a pass.
    Differ,
    /// The command finished and reported everything, but some of its input was invalid
    /// (exit 2): a check whose report holds a set that could not be read.
    Invalid,
    /// The command finished, but some of what it was to check could not be checked here
    /// (exit 3): a set that needs a GPU where none opens.
    Unchecked,
}

impl Verdict {
    /// [`Verdict::Pass`] when `passed`, else [`Verdict::Differ`].
    pub fn from_passed(passed: bool) -> Self {
        if passed { Self::Pass } else { Self::Differ }
    }

    /// The verdict of a finished check's exit code (0, 1, 2 or 3).
    pub fn from_exit_code(code: u8) -> Self {
        match code {
            0 => Self::Pass,
            2 => Self::Invalid,
            3 => Self::Unchecked,
            _ => Self::Differ,
        }
    }

    /// The process's exit code.
    pub fn exit_code(self) -> u8 {
        match self {
            Self::Pass => 0,
            Self::Differ => 1,
            Self::Invalid => 2,
            Self::Unchecked => 3,
        }
    }
}

/// JSON for stdout. Serializing the crate's own report types cannot fail (maps have string
/// keys; non-finite numbers become null), so a failure is a bug.
pub fn to_json<T: serde::Serialize>(value: &T) -> Result<String, crate::Error> {
    serde_json::to_string_pretty(value).map_err(|e| crate::Error::Internal(e.to_string()))
}
