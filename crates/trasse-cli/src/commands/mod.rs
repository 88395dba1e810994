//! One module per subcommand; each exposes `Args` (clap) and `run`.

pub mod batch;
pub mod calibrate;
pub mod compare;
pub mod convert;
pub mod formats;
pub mod georef;
pub mod inspect;
pub mod recover;
pub mod simulate;

/// Marks an error as the user's input being wrong (exit code 2), for checks the CLI
/// itself makes (e.g. a missing input file).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct BadInput(pub String);
