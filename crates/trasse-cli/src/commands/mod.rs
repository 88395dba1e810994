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

/// Checks that `dir` is a drive before any work. A directory that is no drive but holds
/// drives a few levels down (a comma2k19 route, a day's folder of drives) is bad input
/// whose message names them: `rerun(d)` is the command line for drive `d`, and `all`
/// the one for every drive at once where the command has one (`trasse batch`). `skip`
/// (an output directory) is not searched.
pub fn check_drive_dir(
    dir: &std::path::Path,
    skip: &std::path::Path,
    rerun: &dyn Fn(&str) -> String,
    all: Option<String>,
) -> Result<(), BadInput> {
    if !dir.exists() {
        return Err(BadInput(format!("{}: does not exist (give the drive's directory)", dir.display())));
    }
    if !dir.is_dir() {
        return Err(BadInput(format!(
            "{}: is a file, not a drive directory (give the directory that holds it)",
            dir.display()
        )));
    }
    if trasse_cli::batch::is_drive(dir) {
        return Ok(());
    }
    let Ok(found) = trasse_cli::batch::find_drives_within(dir, skip, 3) else { return Ok(()) };
    let Some(first) = found.first() else { return Ok(()) };
    let (dir, first) = (dir.display(), first.display().to_string());
    Err(BadInput(match (found.len(), all) {
        (1, _) => format!("{dir}: not a drive itself; the drive is {first}: `{}`", rerun(&first)),
        (n, Some(all)) => format!(
            "{dir}: not a drive itself, but it holds {n} drives below it ({first}, …): convert one of \
             those, or all of them with `{all}`"
        ),
        (n, None) => format!(
            "{dir}: not a drive itself, but it holds {n} drives below it ({first}, …): `{}`",
            rerun(&first)
        ),
    }))
}

/// Parses `--passes`.
pub fn passes_mode(text: &str) -> Result<trasse_recover::PassesMode, BadInput> {
    trasse_recover::PassesMode::parse(text.trim())
        .ok_or_else(|| BadInput(format!("--passes {text}: expected merged, separate or whole")))
}
