//! `trasse`: from survey-van logs to road design elements. A thin CLI: each
//! subcommand parses its arguments and calls one library stage.

mod commands;
// The registry lives in the library half (shared with the pipeline); `crate::registry` still names it.
use trasse_cli::registry;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Exit code for success.
const EXIT_OK: u8 = 0;
/// Exit code for a failure while running (I/O, a stage that could not finish).
const EXIT_FAILURE: u8 = 1;
/// Exit code for bad usage or bad input data (clap uses 2 for usage errors too).
const EXIT_BAD_INPUT: u8 = 2;

#[derive(Parser)]
#[command(
    name = "trasse",
    version,
    about = "Recover road design elements (tangents, arcs, clothoids, grades) from survey-van logs",
    long_about = "trasse turns the raw logs of a road-survey van (ABS wheel pulses, gyro and \
accelerometer, GNSS, an optional reference INS) into the road's geometric design elements, \
georeferenced in the agency's CRS and written as LandXML 1.2, GeoPackage and GDF-style attributes.\n\n\
Exit codes: 0 success, 1 failure while running, 2 bad usage or bad input data."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// List the input and output formats this build knows
    Formats,
    /// Convert a drive: import, georeference, recover and write LandXML, GeoPackage, GDF, ADAS, report
    Convert(commands::convert::Args),
    /// Convert every drive under a root in parallel into one GeoPackage; skips unchanged drives
    Batch(commands::batch::Args),
    /// Simulate a drive (van logs + truth) or a chapter-5 error scenario along a track
    Simulate(commands::simulate::Args),
    /// Summarise a drive's streams: records, GPS time span, rate, gaps, bad lines, sync
    Inspect(commands::inspect::Args),
    /// Compare two alignments (recovered vs design): matched elements, radii, offsets
    Compare(commands::compare::Args),
    /// Georeference a drive: trajectory CSV (or JSON) in the drive's CRS, fused with GNSS by default
    Georef(commands::georef::Args),
    /// Calibrate the wheel scale factors against the reference; writes a van profile
    Calibrate(commands::calibrate::Args),
    /// Recover the alignment of a trajectory CSV: JSON model, LandXML and other formats
    Recover(commands::recover::Args),
}

fn main() -> ExitCode {
    // The libraries' diagnostic traces (`log`), off unless RUST_LOG asks for them, e.g.
    // RUST_LOG=trasse_recover::decisions=debug; plain messages, as the rest of stderr.
    env_logger::Builder::from_default_env().format_timestamp(None).format_target(false).init();
    let cli = Cli::parse();
    // Commands whose --json puts their result on stdout put an error there too.
    let json_stdout = match &cli.command {
        Command::Convert(a) => a.json,
        Command::Batch(a) => a.json,
        Command::Inspect(a) => a.json,
        Command::Compare(a) => a.json,
        Command::Calibrate(a) => a.json,
        _ => false,
    };
    let result = match cli.command {
        Command::Formats => commands::formats::run(),
        Command::Convert(args) => commands::convert::run(&args),
        Command::Batch(args) => commands::batch::run(&args),
        Command::Simulate(args) => commands::simulate::run(&args),
        Command::Inspect(args) => commands::inspect::run(&args),
        Command::Compare(args) => commands::compare::run(&args),
        Command::Georef(args) => commands::georef::run(&args),
        Command::Calibrate(args) => commands::calibrate::run(&args),
        Command::Recover(args) => commands::recover::run(&args),
    };
    match result {
        Ok(()) => ExitCode::from(EXIT_OK),
        Err(err) => {
            let message = trasse_cli::error_text(err.as_ref());
            let code = exit_code_for(&err);
            eprintln!("error: {message}");
            if json_stdout {
                println!("{}", error_json(&message, code));
            }
            ExitCode::from(code)
        }
    }
}

/// Bad input (parse errors, invalid values, unknown CRS) exits 2, anything else 1.
fn exit_code_for(err: &anyhow::Error) -> u8 {
    let bad_input = err.chain().any(|cause| {
        matches!(
            cause.downcast_ref::<trasse_core::Error>(),
            Some(
                trasse_core::Error::Parse { .. }
                    | trasse_core::Error::Invalid { .. }
                    | trasse_core::Error::Crs { .. }
            )
        ) || cause.downcast_ref::<commands::BadInput>().is_some()
    });
    if bad_input {
        EXIT_BAD_INPUT
    } else {
        EXIT_FAILURE
    }
}

/// The JSON error object `--json` prints on stdout:
/// `{"error": {"message": …, "kind": "bad_input"|"failure", "exit_code": 2|1}}`.
fn error_json(message: &str, code: u8) -> String {
    let kind = if code == EXIT_BAD_INPUT { "bad_input" } else { "failure" };
    serde_json::json!({ "error": { "message": message, "kind": kind, "exit_code": code } }).to_string()
}
