//! Reads alignments from a LandXML file (any version), a core JSON model, a simulator
//! `truth.json` (its `alignment`) or a simulator track (`.toml`), writes them as
//! OpenDRIVE 1.8 and/or samples trasse's own evaluation of them every 10 m as CSV
//! (`road,s_m,easting_m,northing_m,elevation_m`; `road` is the 1-based road id the
//! writer gives, `s_m` the distance from the alignment's start). Used by
//! `.ci/checks/xodr.sh`, whose `xodr_check.py` evaluates the OpenDRIVE file
//! independently and compares it with the CSV.
//!
//! `cargo run -p trasse-export-xodr --example xodr_convert -- IN [--xodr OUT.xodr] [--samples OUT.csv] [--crs EPSG:n]`

use std::fmt::Write as _;
use std::process::ExitCode;
use trasse_core::{Alignment, Error, Result};
use trasse_export_xodr::{write_file, WriteOptions};

/// Spacing of the CSV samples, m.
const SPACING_M: f64 = 10.0;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

fn run(args: &[String]) -> Result<()> {
    let usage =
        || Error::invalid("usage", "xodr_convert IN [--xodr OUT.xodr] [--samples OUT.csv] [--crs EPSG:n]");
    let (input, rest) = args.split_first().ok_or_else(usage)?;
    let (mut xodr, mut samples, mut crs) = (None, None, None);
    let mut it = rest.iter();
    while let Some(flag) = it.next() {
        let value = it.next().ok_or_else(usage)?.clone();
        match flag.as_str() {
            "--xodr" => xodr = Some(value),
            "--samples" => samples = Some(value),
            "--crs" => crs = Some(value),
            _ => return Err(usage()),
        }
    }
    let alignments = read_alignments(input)?;
    if let Some(out) = xodr {
        let stem = std::path::Path::new(input).file_stem().map(|s| s.to_string_lossy().into_owned());
        let options = WriteOptions { crs, drive_id: stem, ..WriteOptions::default() };
        write_file(&out, &alignments, &options)?;
    }
    if let Some(out) = samples {
        std::fs::write(&out, samples_csv(&alignments)).map_err(|e| Error::io(&out, e))?;
    }
    Ok(())
}

fn read_alignments(input: &str) -> Result<Vec<Alignment>> {
    if input.ends_with(".json") {
        let text = std::fs::read_to_string(input).map_err(|e| Error::io(input, e))?;
        let value: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| Error::invalid(input, e.to_string()))?;
        return match value.get("alignment") {
            Some(inner) => Alignment::from_json(&inner.to_string()).map(|a| vec![a]),
            None => Alignment::from_json(&text).map(|a| vec![a]),
        };
    }
    if input.ends_with(".toml") {
        let track = trasse_sim::load_track(std::path::Path::new(input))
            .map_err(|e| Error::invalid(input, e.to_string()))?;
        return Ok(vec![track.alignment]);
    }
    let (alignments, report) = trasse_export_landxml::read_file_with_report(input)?;
    for w in &report.warnings {
        eprintln!("warning: {w}");
    }
    Ok(alignments)
}

/// trasse's own evaluation every 10 m (and at the end) of every alignment.
fn samples_csv(alignments: &[Alignment]) -> String {
    let mut out = String::from("road,s_m,easting_m,northing_m,elevation_m\n");
    for (i, a) in alignments.iter().enumerate() {
        for p in a.sample(SPACING_M) {
            let z =
                a.profile.as_ref().map(|p_| format!("{:.9}", p_.evaluate(p.station_m).0)).unwrap_or_default();
            let _ = writeln!(
                out,
                "{},{:.9},{:.9},{:.9},{z}",
                i + 1,
                p.station_m - a.sta_start_m,
                p.pose.easting_m,
                p.pose.northing_m
            );
        }
    }
    out
}
