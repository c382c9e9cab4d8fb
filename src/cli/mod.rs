//! The command line: each subcommand's clap `Args` and the one conversion of its flags into
//! the library's typed options (`wmr_app`). Nothing here simulates, draws or writes.

pub mod check;
pub mod compare;
pub mod golden;
pub mod identify;
pub mod list;
pub mod model;
pub mod run;
pub mod sweep;
pub mod values;
