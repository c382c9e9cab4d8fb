//! The library's error type and its exit codes: every failure of a command, typed, with the
//! file, line or key it concerns.

use std::path::PathBuf;

use crate::record::RecordError;
use wmr_model::dynamics::IdentifyError;
use wmr_model::kinematics::simulate::RunError;
use wmr_model::scenario::ScenarioError;
use wmr_output::output::transaction::TransactionError;
use wmr_output::output::{OutputError, WriteError};

#[cfg(feature = "gpu")]
pub use wmr_gpu::render::RenderError;

/// Why the GPU could not render, in a build without the `gpu` feature: it is not built in.
#[cfg(not(feature = "gpu"))]
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// `--renderer gpu`, or `renderer = "gpu"` in a scenario's `[render]` (exit 2).
    #[error(
        "this build of wmr has no GPU renderer: it was built without the `gpu` feature (use --renderer cpu or auto, or build wmr with its default features)"
    )]
    NotBuilt,
}

/// Everything that can stop a command. Exit code 2 for bad input (usage, scenario, record), 1
/// for failures while running (I/O, numerics, the GPU, a bug).
#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    #[error("{0}")]
    Usage(String),
    #[error(transparent)]
    Write(#[from] WriteError),
    /// The output could not be claimed: another run holds it, or it is not wmr's to replace.
    #[error(transparent)]
    Transaction(TransactionError),
    #[error(transparent)]
    Simulation(#[from] RunError),
    /// The GPU's; in a build without the `gpu` feature, only that it is not built in.
    #[error(transparent)]
    Render(#[from] RenderError),
    #[error(transparent)]
    Raster(#[from] wmr_draw::raster::RasterError),
    /// A golden folder's manifest that cannot be read or used.
    #[error(transparent)]
    Manifest(#[from] wmr_output::compare::manifest::ManifestError),
    /// A check that could not be made: no renderer of the kind the goldens need, or images
    /// that cannot be read (exit 3, apart from "images differ").
    #[error("the check could not be made: {0}")]
    Unavailable(String),
    #[error(transparent)]
    Compare(#[from] wmr_output::compare::CompareError),
    /// An encoder record or parameter file that cannot be used.
    #[error(transparent)]
    Record(#[from] RecordError),
    /// A record that reads but from which the model cannot be identified.
    #[error("{}: {reason}", data.display())]
    Identify {
        data: PathBuf,
        reason: IdentifyError,
    },
    /// SIGINT or SIGTERM stopped the command before it committed anything.
    #[error(
        "interrupted by {}; nothing of this run was kept, the output keeps its previous run",
        signal_name(*.0)
    )]
    Interrupted(i32),
    /// A sweep ran and wrote its table, but some variants' runs failed (their rows say why).
    #[error("{failed} of {rows} variants failed: their `error` cells in {} say why", table.display())]
    VariantsFailed {
        failed: usize,
        rows: usize,
        table: PathBuf,
    },
    /// A worker thread panicked or an invariant broke: a bug in wmr, not in the input.
    #[error("internal error: {0}")]
    Internal(String),
}

impl From<TransactionError> for Error {
    fn from(e: TransactionError) -> Self {
        match e {
            TransactionError::Write(w) => Self::Write(w),
            TransactionError::Interrupted(sig) => Self::Interrupted(sig),
            other => Self::Transaction(other),
        }
    }
}

impl From<OutputError> for Error {
    fn from(e: OutputError) -> Self {
        match e {
            OutputError::Write(w) => Self::Write(w),
            OutputError::Panicked(what) => Self::Internal(format!("the {what} panicked")),
        }
    }
}

/// A renderer's failure as the command's: the GPU's and the rasterizer's as they are, a
/// worker's panic as a bug.
impl From<wmr_draw::renderer::FrameError> for Error {
    fn from(e: wmr_draw::renderer::FrameError) -> Self {
        use wmr_draw::renderer::FrameError;
        match e {
            FrameError::Raster(r) => Self::Raster(r),
            #[cfg(feature = "gpu")]
            FrameError::Gpu(g) => match g.downcast::<RenderError>() {
                Ok(r) => Self::Render(*r),
                Err(other) => Self::Internal(other.to_string()),
            },
            #[cfg(not(feature = "gpu"))]
            FrameError::Gpu(g) => Self::Internal(g.to_string()),
            FrameError::Panicked => Self::Internal("a CPU render worker panicked".into()),
            FrameError::Refused => {
                Self::Internal("the frame writers stopped without an error".into())
            }
        }
    }
}

impl Error {
    pub fn exit_code(&self) -> i32 {
        match self {
            Self::Scenario(_)
            | Self::Usage(_)
            | Self::Record(_)
            | Self::Identify { .. }
            | Self::Manifest(_) => 2,
            Self::Unavailable(_) => 3,
            Self::Compare(wmr_output::compare::CompareError::Write { .. }) => 1,
            Self::Compare(_) => 2,
            Self::Transaction(t) => {
                if t.is_usage() {
                    2
                } else {
                    1
                }
            }
            Self::Write(_)
            | Self::Simulation(_)
            | Self::Raster(_)
            | Self::VariantsFailed { .. }
            | Self::Internal(_) => 1,
            Self::Interrupted(sig) => 128 + sig,
            #[cfg(feature = "gpu")]
            Self::Render(_) => 1,
            // The build lacks what the input asks for.
            #[cfg(not(feature = "gpu"))]
            Self::Render(RenderError::NotBuilt) => 2,
        }
    }
}

/// The name of a signal the interrupt handler catches (here, not in `interrupt`, which
/// returns this module's errors: no cycle between the two).
pub fn signal_name(sig: i32) -> &'static str {
    use signal_hook::consts::{SIGINT, SIGTERM};
    match sig {
        SIGINT => "SIGINT",
        SIGTERM => "SIGTERM",
        _ => "a signal",
    }
}
