//! Reads alignments from a LandXML file (any version), a core JSON model or a
//! simulator `truth.json` (its `alignment`) and writes
//! them as LandXML 1.2; prints the reader's warnings. Used by `.ci/checks/landxml.sh`.
//!
//! `cargo run -p trasse-export-landxml --example landxml_convert -- IN.xml|IN.json OUT.xml`

use std::process::ExitCode;
use trasse_core::Alignment;
use trasse_export_landxml::{read_file_with_report, write_file, WriteOptions};

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [input, output] = args.as_slice() else {
        eprintln!("usage: landxml_convert IN.xml|IN.json OUT.xml");
        return ExitCode::from(2);
    };
    let alignments = if input.ends_with(".json") {
        std::fs::read_to_string(input)
            .map_err(|e| trasse_core::Error::io(input, e))
            .and_then(|t| from_json(&t))
    } else {
        read_file_with_report(input).map(|(a, report)| {
            for w in &report.warnings {
                eprintln!("warning: {w}");
            }
            eprintln!(
                "{input}: LandXML {}, {} alignments, {} clothoids, largest clothoid end miss {:.3e} m",
                report.version.as_deref().unwrap_or("?"),
                a.len(),
                report.spirals,
                report.max_spiral_end_miss_m
            );
            a
        })
    };
    match alignments.and_then(|a| write_file(output, &a, &WriteOptions::default())) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

/// A core alignment model, or the `alignment` of a JSON object holding one.
fn from_json(text: &str) -> trasse_core::Result<Vec<Alignment>> {
    let value: serde_json::Value =
        serde_json::from_str(text).map_err(|e| trasse_core::Error::invalid("JSON input", e.to_string()))?;
    match value.get("alignment") {
        Some(inner) => Alignment::from_json(&inner.to_string()).map(|a| vec![a]),
        None => Alignment::from_json(text).map(|a| vec![a]),
    }
}
