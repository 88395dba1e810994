//! Reads alignments from LandXML (any version), IFC 4.3, a core JSON model or a
//! simulator `truth.json`, or a simulator track (TOML), and writes them as IFC 4.3;
//! with `--points FILE.csv` also trasse's own evaluation of them every 10 m (for
//! `.ci/checks/ifc.sh`, which compares it with ifcopenshell's geometry of the file).
//!
//! `cargo run -p trasse-export-ifc --example ifc_convert -- IN OUT.ifc [--points P.csv]`

use std::path::Path;
use std::process::ExitCode;
use trasse_core::{Alignment, Error, Result};
use trasse_export_ifc::{check_points_csv, write_file, WriteOptions};

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (input, output, points) = match args.as_slice() {
        [i, o] => (i, o, None),
        [i, o, flag, p] if flag == "--points" => (i, o, Some(p)),
        _ => {
            eprintln!("usage: ifc_convert IN.xml|IN.ifc|IN.json|IN.toml OUT.ifc [--points POINTS.csv]");
            return ExitCode::from(2);
        }
    };
    let run = || -> Result<()> {
        let alignments = read(Path::new(input))?;
        write_file(output, &alignments, &WriteOptions::default())?;
        if let Some(p) = points {
            std::fs::write(p, check_points_csv(&alignments, 10.0)).map_err(|e| Error::io(p, e))?;
        }
        eprintln!("{input}: {} alignments written to {output}", alignments.len());
        Ok(())
    };
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

fn read(path: &Path) -> Result<Vec<Alignment>> {
    let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
    let (alignments, warnings) = match ext.as_str() {
        "json" => {
            let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
            let value: serde_json::Value =
                serde_json::from_str(&text).map_err(|e| Error::invalid("JSON input", e.to_string()))?;
            let a = match value.get("alignment") {
                Some(inner) => Alignment::from_json(&inner.to_string())?,
                None => Alignment::from_json(&text)?,
            };
            (vec![a], Vec::new())
        }
        "toml" => {
            let track = trasse_sim::load_track(path).map_err(|e| Error::invalid("track", e.to_string()))?;
            let mut a = track.alignment;
            a.crs = Some(track.crs);
            a.profile = a.profile.or(Some(track.profile));
            (vec![a], Vec::new())
        }
        "ifc" => trasse_export_ifc::read_file_with_report(path).map(|(a, r)| (a, r.warnings))?,
        _ => trasse_export_landxml::read_file_with_report(path).map(|(a, r)| (a, r.warnings))?,
    };
    for w in warnings {
        eprintln!("warning: {w}");
    }
    Ok(alignments)
}
