//! Writes the report of the synthetic sample drive (`trasse_export_report::sample`, an
//! alignment built with `Alignment::from_chain`), for looking at the page and for the
//! headless-Chromium check `.ci/checks/report.sh`.
//!
//! `cargo run --release -p trasse-export-report --example write_report_sample -- OUT.html`

use trasse_core::registry::Exporter;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let Some(out) = std::env::args().nth(1) else {
        eprintln!("usage: write_report_sample OUT.html");
        std::process::exit(2);
    };
    let drive = trasse_export_report::sample::sample_drive();
    trasse_export_report::ReportExporter.export(&drive.input(), std::path::Path::new(&out))?;
    let bytes = std::fs::metadata(&out)?.len();
    println!("wrote {out}: {} elements, {bytes} bytes", drive.alignments[0].elements.len());
    Ok(())
}
