//! wmr's outputs and comparison: [`output`] writes a run as a transaction (CSV, JSON, PNG,
//! GIF, MP4 with the `video` feature, the overview page); [`compare`] checks images against
//! each other and against golden manifests. It knows nothing of the command line.
#![forbid(unsafe_code)]

pub mod compare;
pub mod output;
