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

/// Checks an `--out` directory before any work: it may be missing (it is created) but
/// not be a file.
pub fn check_out_dir(out: &std::path::Path) -> Result<(), BadInput> {
    if out.exists() && !out.is_dir() {
        return Err(BadInput(format!("--out {}: exists and is not a directory", out.display())));
    }
    Ok(())
}

/// Checks an output file option (`flag`, e.g. `--out`) before any work: the file may
/// exist (it is replaced) but not be a directory.
pub fn check_out_file(flag: &str, out: &std::path::Path) -> Result<(), BadInput> {
    if out.is_dir() {
        return Err(BadInput(format!("{flag} {}: is a directory; give the file to write", out.display())));
    }
    Ok(())
}
