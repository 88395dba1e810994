//! # trasse-export-report: the drive report as one self-contained HTML file
//!
//! Exporter `report` (`ID.report.html`, contract `shared/spec/outputs.md`): one page
//! with inline SVG plots and tables, no scripts, no network, no external files:
//!
//! - a summary (drive, CRS, height datum, length, element counts, trajectory, software);
//! - the **map** in real grid coordinates (equal scales): trajectory in grey, elements
//!   coloured by kind (line grey, arc red, clothoid blue — the GeoPackage's QGIS colours)
//!   and tagged `#n R …`/`#n A …`, element boundaries as dots, station ticks labelled
//!   `km+m`, a scale bar and a grid-north arrow; for a drive split into passes
//!   ([`ExportInput::layout`]) the roads named at their starts, the connectors (U-turns,
//!   junction turns, …) marked, and beneath the map the **passes** (road, direction,
//!   lane offset and its σ, stations, times) and **connectors** tables;
//! - per alignment (one per road): the **curvature diagram** (observed κ from the recovery, fitted κ
//!   of the elements coloured by kind and tagged with number and R or A — exactly
//!   linear along each element, thesis §2.2.1 table 2.3 — and the element boundaries),
//!   the **heading** and **height** profiles (grades and K values marked) against
//!   station (trajectory epochs placed on the alignment by their foot points, see
//!   [`place`]), the **element table** (scrolling sideways on a narrow screen) with
//!   start/end coordinates and azimuths, the σ's (defined beneath it), residual RMS and design check of
//!   [`trasse_core::alignment::ElementQuality`], and the PVI table of the profile;
//! - the **sensor summary** and **accuracy against the reference** (an SBET, comma2k19's `global_pose`) when the
//!   caller put them into [`DriveMetadata`]; provenance (files with SHA-256, settings)
//!   and notes.
//!
//! Plots are drawn with `plotters`' SVG backend; the page is well-formed XML (every
//! element closed) so that it can be checked with an XML parser. Curvature samples of
//! [`ExportInput::curvature`] belong to the first alignment (the first road).

pub mod chart;
pub mod html;
pub mod place;
pub mod plots;
pub mod sample;

use html::{esc, num};
use std::fmt::Write as _;
use std::path::Path;
use trasse_core::atomic::write_bytes_atomically;
use trasse_core::registry::{DriveMetadata, ExportInput, Exporter};
use trasse_core::{ElementKind, Result};

/// Most trajectory epochs placed on an alignment for the heading and height profiles:
/// more than any drive has (a 60-minute drive at 10 Hz has 36 000), so that every epoch
/// is drawn, a single wrong heading or height too; the charts keep only what shows on
/// the screen ([`chart::decimate_markers`]).
pub const MAX_PLACED_EPOCHS: usize = 10_000_000;

/// Exporter `report`: the HTML drive report described in the crate docs.
#[derive(Debug, Clone, Copy, Default)]
pub struct ReportExporter;

impl Exporter for ReportExporter {
    fn name(&self) -> &'static str {
        "report"
    }
    fn description(&self) -> &'static str {
        "self-contained HTML drive report: map, curvature diagram, profiles, element table, accuracy"
    }
    fn extension(&self) -> &'static str {
        "report.html"
    }
    fn export(&self, input: &ExportInput<'_>, path: &Path) -> Result<()> {
        write_report(input, path)
    }
}

/// Writes the report to `path` atomically.
pub fn write_report(input: &ExportInput<'_>, path: &Path) -> Result<()> {
    let page = render(input)?;
    write_bytes_atomically(path, page.as_bytes())
}

fn section(o: &mut String, id: &str, title: &str) {
    let _ = write!(o, "<section id=\"{}\">\n<h2>{}</h2>\n", esc(id), esc(title));
}

fn figure(o: &mut String, kind: &str, svg: &str) {
    let _ = write!(o, "<figure class=\"plot\" data-plot=\"{kind}\">\n{svg}</figure>\n");
}

fn overview(input: &ExportInput<'_>, meta: &DriveMetadata) -> Vec<(&'static str, String)> {
    let als = input.alignments;
    let count = |k: ElementKind| als.iter().flat_map(|a| &a.elements).filter(|e| e.kind == k).count();
    let mut rows = vec![
        ("drive", input.drive_id.to_string()),
        ("CRS", input.crs_name().unwrap_or("local frame (no CRS)").to_string()),
        ("heights", input.height_datum().describe().to_string()),
        ("alignments", als.iter().map(|a| a.name.as_str()).collect::<Vec<_>>().join(", ")),
        ("length, m", num(Some(als.iter().map(|a| a.length_m()).sum()), 2)),
        (
            "elements",
            format!(
                "{} ({} lines, {} arcs, {} clothoids)",
                als.iter().map(|a| a.elements.len()).sum::<usize>(),
                count(ElementKind::Line),
                count(ElementKind::Arc),
                count(ElementKind::Clothoid)
            ),
        ),
    ];
    if let Some(t) = input.trajectory {
        let mut sources: Vec<&str> = t.epochs.iter().map(|e| e.source.as_str()).collect();
        sources.dedup();
        sources.sort_unstable();
        sources.dedup();
        rows.push(("trajectory", format!("{} epochs ({})", t.epochs.len(), sources.join(", "))));
    }
    let epochs = input.trajectory.map(|t| t.epochs.as_slice()).unwrap_or_default();
    let start = meta.start_time_s.or_else(|| epochs.first().map(|e| e.time_s));
    let end = meta.end_time_s.or_else(|| epochs.last().map(|e| e.time_s));
    let week = meta.gps_week.or_else(|| input.trajectory.and_then(|t| t.gps_week));
    if start.is_some_and(f64::is_finite) {
        let span = format!(
            "{} – {} s of GPS week {} ({} s)",
            num(start, 1),
            num(end, 1),
            week.map_or("?".into(), |w| w.to_string()),
            num(end.zip(start).map(|(e, s)| e - s), 1)
        );
        rows.push(("time", span));
        let utc = |t: Option<f64>| week.zip(t).and_then(|(w, t)| trasse_core::calendar::gps_to_utc_iso(w, t));
        if let (Some(a), Some(b)) = (utc(start), utc(end)) {
            rows.push(("time (UTC)", format!("{a} – {b}")));
        }
    }
    let software =
        meta.software_version.clone().unwrap_or_else(|| format!("trasse {}", env!("CARGO_PKG_VERSION")));
    rows.push(("software", software));
    rows
}

/// The whole report page.
pub fn render(input: &ExportInput<'_>) -> Result<String> {
    let meta = input.drive.cloned().unwrap_or_default();
    let mut o = String::with_capacity(1 << 20);
    let title = format!("trasse drive report: {}", input.drive_id);
    let _ = write!(
        o,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"/>\n\
         <title>{}</title>\n<style>{}</style>\n</head>\n<body>\n<h1>{}</h1>\n",
        esc(&title),
        html::CSS,
        esc(&title)
    );
    o.push_str(&html::key_values("summary", &overview(input, &meta)));
    let legend: String = [ElementKind::Line, ElementKind::Arc, ElementKind::Clothoid]
        .iter()
        .map(|k| {
            format!(
                "<span class=\"swatch\" style=\"background:{}\"></span>{} ",
                plots::kind_css(*k),
                k.as_str()
            )
        })
        .collect();
    let _ = writeln!(o, "<p class=\"note\">Element colours: {legend}</p>");

    section(&mut o, "map", "Map");
    let connectors = input.layout.map(|l| l.connectors.as_slice()).unwrap_or_default();
    figure(&mut o, "map", &plots::map(input.alignments, input.trajectory, connectors)?);
    if let Some(t) = input.layout.and_then(|l| html::passes_table(l, input.alignments)) {
        let _ = writeln!(
            o,
            "<h3>Passes and connectors</h3>\n<p class=\"note\">The drive was split at its manoeuvres \
             into passes; passes over the same road were recovered together as one alignment whose \
             reference line is the centre of the driven lanes. Lane offsets are from that line, \
             positive to the left of its station direction; the connectors are not design elements.</p>"
        );
        o.push_str(&t);
    }
    o.push_str("</section>\n");

    for (i, a) in input.alignments.iter().enumerate() {
        section(&mut o, &format!("alignment-{}", i + 1), &format!("Alignment {}", a.name));
        let samples = if i == 0 { input.curvature } else { &[] };
        let placed =
            input.trajectory.map(|t| place::place_epochs(a, t, MAX_PLACED_EPOCHS)).unwrap_or_default();
        o.push_str("<h3>Curvature diagram</h3>\n");
        figure(&mut o, "curvature", &plots::curvature(a, samples)?);
        o.push_str("<h3>Heading profile</h3>\n");
        figure(&mut o, "heading", &plots::heading(a, input.trajectory, &placed)?);
        o.push_str("<h3>Height profile</h3>\n");
        figure(&mut o, "height", &plots::height(a, input.trajectory, &placed)?);
        if !placed.is_empty() {
            let rms =
                (placed.iter().map(|p| p.offset_m * p.offset_m).sum::<f64>() / placed.len() as f64).sqrt();
            let max = placed.iter().map(|p| p.offset_m.abs()).fold(0.0, f64::max);
            let _ = writeln!(
                o,
                "<p class=\"note\">Lateral offset of the trajectory from the alignment over {} epochs: \
                 RMS {} m, max {} m.</p>",
                placed.len(),
                num(Some(rms), 3),
                num(Some(max), 3)
            );
        }
        o.push_str("<h3>Elements</h3>\n");
        o.push_str(&html::element_table(a));
        if let Some(t) = html::pvi_table(a) {
            o.push_str("<h3>Vertical profile</h3>\n");
            o.push_str(&t);
        }
        o.push_str("</section>\n");
    }

    section(&mut o, "sensors", "Sensors");
    if meta.sensor_summary.is_empty() {
        o.push_str("<p class=\"note\">No sensor summary for this drive.</p>\n");
    } else {
        o.push_str(&html::summary_table(&meta.sensor_summary, "sensors"));
    }
    o.push_str("</section>\n");

    section(&mut o, "accuracy", "Accuracy against the reference");
    if meta.accuracy.is_empty() {
        o.push_str(
            "<p class=\"note\">No reference trajectory (SBET or another INS solution) in this drive: no accuracy figures.</p>\n",
        );
    } else {
        o.push_str(&html::accuracy_table(&meta.accuracy));
    }
    o.push_str("</section>\n");

    if !meta.notes.is_empty() {
        section(&mut o, "notes", "Notes");
        o.push_str("<ul>\n");
        for n in &meta.notes {
            let _ = writeln!(o, "<li>{}</li>", esc(n));
        }
        o.push_str("</ul>\n</section>\n");
    }
    let prov = html::provenance(&meta);
    if !prov.is_empty() {
        section(&mut o, "provenance", "Provenance");
        o.push_str(&prov);
        o.push_str("</section>\n");
    }
    o.push_str("</body>\n</html>\n");
    Ok(o)
}

#[cfg(test)]
mod tests;
