//! The library's error type and its exit codes.

use std::path::PathBuf;

use crate::kinematics::simulate::RunError;
use crate::scenario::ScenarioError;

/// Everything that can stop a command. Exit code 2 for bad input (usage, scenario), 1 for
/// failures while running (I/O, numerics).
#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    #[error("{0}")]
    Usage(String),
    #[error("cannot write {}: {source}", path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error(transparent)]
    Simulation(#[from] RunError),
    #[error(transparent)]
    Render(#[from] crate::render::RenderError),
    #[error(transparent)]
    Compare(#[from] crate::compare::CompareError),
}

impl Error {
    pub fn exit_code(&self) -> i32 {
        match self {
            Self::Scenario(_) | Self::Usage(_) => 2,
            Self::Compare(crate::compare::CompareError::Write { .. }) => 1,
            Self::Compare(_) => 2,
            Self::Write { .. } | Self::Simulation(_) | Self::Render(_) => 1,
        }
    }

    pub fn write(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Write {
            path: path.into(),
            source,
        }
    }
}
