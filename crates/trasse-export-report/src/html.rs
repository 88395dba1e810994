//! HTML pieces of the report: escaping, number formatting and the tables. The page is
//! written as well-formed XHTML-compatible markup (every element closed, every
//! attribute quoted) so that XML tools can check it and browsers render it as HTML.

use crate::plots::kind_css;
use std::fmt::Write as _;
use trasse_core::alignment::station_label;
use trasse_core::registry::{AccuracyFigure, DriveMetadata, SummaryTable};
use trasse_core::{Alignment, Element, ElementKind};

/// Text with `& < > " '` escaped, safe in element content and quoted attributes.
pub fn esc(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// A number with `decimals` decimals, `—` when absent or not finite, `∞` for infinity.
pub fn num(v: Option<f64>, decimals: usize) -> String {
    match v {
        Some(x) if x.is_finite() => format!("{x:.decimals$}"),
        Some(x) if x.is_infinite() => "∞".into(),
        _ => "—".into(),
    }
}

/// The radius cell of an element: `∞` for a line, `R` for an arc, `R₁ → R₂` for a
/// clothoid (2 decimals, `∞` at a tangent end).
pub fn radius_cell(e: &Element) -> String {
    match e.kind {
        ElementKind::Line => "∞".into(),
        ElementKind::Arc => num(e.radius_m(), 2),
        ElementKind::Clothoid => {
            format!("{} → {}", num(Some(e.radius_start_m()), 2), num(Some(e.radius_end_m()), 2))
        }
    }
}

/// The turn as the LandXML `rot` means it; a clothoid through κ = 0 turns one way,
/// then the other.
fn turn(e: &Element) -> &'static str {
    use trasse_core::alignment::Rotation::{Ccw, Cw};
    match (e.rotation(), e.rotation_end()) {
        (None, _) => "—",
        (Some(Ccw), Some(Cw)) => "left → right",
        (Some(Cw), Some(Ccw)) => "right → left",
        (Some(Ccw), _) => "left",
        (Some(Cw), _) => "right",
    }
}

/// A table from headings and rows of already escaped cell markup, in a box that
/// scrolls sideways when the table is wider than the window (a laptop's 900 px).
fn table(class: &str, headings: &[&str], rows: &[(String, Vec<String>)]) -> String {
    let mut o = format!("<div class=\"scroll\">\n<table class=\"{class}\">\n<thead><tr>");
    for h in headings {
        let _ = write!(o, "<th>{}</th>", esc(h));
    }
    o.push_str("</tr></thead>\n<tbody>\n");
    for (attrs, cells) in rows {
        let _ = write!(o, "<tr{attrs}>");
        for c in cells {
            let _ = write!(o, "<td>{c}</td>");
        }
        o.push_str("</tr>\n");
    }
    o.push_str("</tbody>\n</table>\n</div>\n");
    o
}

/// The drive's passes (road, direction, lane offset and its σ, stations, times) and
/// connectors, for a drive of more than one pass (`None` otherwise).
pub fn passes_table(layout: &trasse_core::passes::DriveLayout, alignments: &[Alignment]) -> Option<String> {
    if !layout.is_split() {
        return None;
    }
    let finite = |v: f64| v.is_finite().then_some(v);
    let rows: Vec<(String, Vec<String>)> = layout
        .passes
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let road = alignments.get(p.road).map_or("?", |a| a.name.as_str());
            (
                " class=\"pass\"".to_string(),
                vec![
                    (i + 1).to_string(),
                    esc(road),
                    (if p.forward { "forward" } else { "reverse" }).into(),
                    num(Some(p.lane_offset_m), 2),
                    num(finite(p.lane_offset_sigma_m), 3),
                    format!("{}–{}", num(finite(p.station_m.0), 1), num(finite(p.station_m.1), 1)),
                    format!("{}–{}", num(finite(p.time_s.0), 1), num(finite(p.time_s.1), 1)),
                ],
            )
        })
        .collect();
    let mut o = table(
        "passes",
        &["pass", "road", "direction", "lane offset, m (left +)", "σ, m", "stations, m", "GPS time, s"],
        &rows,
    );
    let rows: Vec<(String, Vec<String>)> = layout
        .connectors
        .iter()
        .map(|c| {
            let pass = |p: Option<usize>| p.map_or("–".into(), |p| (p + 1).to_string());
            (
                " class=\"connector\"".to_string(),
                vec![
                    esc(&c.kind.as_str().replace('_', " ")),
                    num(Some(c.turn_deg), 0),
                    num(Some(c.length_m), 0),
                    format!("{} → {}", pass(c.between.0), pass(c.between.1)),
                    format!("{}–{}", num(finite(c.time_s.0), 1), num(finite(c.time_s.1), 1)),
                ],
            )
        })
        .collect();
    if !rows.is_empty() {
        o.push_str(&table(
            "connectors",
            &["connector", "turn, ° (left +)", "length, m", "passes", "GPS time, s"],
            &rows,
        ));
    }
    Some(o)
}

/// Grid azimuth in degrees `[0, 360)` with 4 decimals (1 cm across at 140 m).
fn azimuth_cell(heading_rad: f64) -> String {
    num(Some(heading_rad.to_degrees().rem_euclid(360.0)), 4)
}

/// What the σ columns of the element table mean, printed below it.
pub const SIGMA_NOTE: &str = "σ are 1σ standard deviations of the least-squares fit. \
σ R: of an arc's radius; of a clothoid's radius at its arc-side end (the end where it meets the arc; \
its parameter A = √(R·L) follows from that R and the length and has no σ of its own here). \
σ L: of the element length. σ position: of the element's start point, horizontally. \
Residual RMS: of the trajectory points' lateral distances from the element. \
Stations in km+m; coordinates in the CRS (grid metres); azimuths in degrees clockwise from grid north.";

/// The element table of one alignment: one row per element with stations, length,
/// radius, clothoid parameter, σ's, residual RMS and the design check.
pub fn element_table(a: &Alignment) -> String {
    let headings = [
        "#",
        "kind",
        "turn",
        "station start",
        "station end",
        "length, m",
        "radius, m",
        "clothoid A, m",
        "start E, m",
        "start N, m",
        "end E, m",
        "end N, m",
        "azimuth start, °",
        "azimuth end, °",
        "σ R, m",
        "σ L, m",
        "σ position, m",
        "residual RMS, m",
        "points",
        "design check",
    ];
    let rows: Vec<(String, Vec<String>)> = a
        .elements
        .iter()
        .zip(a.element_stations_m())
        .enumerate()
        .map(|(i, (e, s))| {
            let q = e.quality.clone().unwrap_or_default();
            let check = match q.design_check.as_deref() {
                None => "—".to_string(),
                Some(c) => {
                    let class = if c == "ok" { "ok" } else { "fail" };
                    format!("<span class=\"{class}\">{}</span>", esc(c))
                }
            };
            let kind = format!(
                "<span class=\"swatch\" style=\"background:{}\"></span>{}",
                kind_css(e.kind),
                e.kind.as_str()
            );
            let attrs = format!(" class=\"element kind-{}\" data-seq=\"{}\"", e.kind.as_str(), i + 1);
            let end = e.pose_at(e.length_m);
            let cells = vec![
                (i + 1).to_string(),
                kind,
                turn(e).into(),
                esc(&station_label(s)),
                esc(&station_label(s + e.length_m)),
                num(Some(e.length_m), 2),
                esc(&radius_cell(e)),
                num(e.clothoid_parameter_m(), 1),
                num(Some(e.start.easting_m), 3),
                num(Some(e.start.northing_m), 3),
                num(Some(end.easting_m), 3),
                num(Some(end.northing_m), 3),
                azimuth_cell(e.start.heading_rad),
                azimuth_cell(end.heading_rad),
                num(q.sigma_radius_m, 3),
                num(q.sigma_length_m, 3),
                num(q.sigma_position_m, 3),
                num(q.residual_rms_m, 3),
                q.points.map_or("—".into(), |p| p.to_string()),
                check,
            ];
            (attrs, cells)
        })
        .collect();
    let mut o = table("elements", &headings, &rows);
    let _ = writeln!(o, "<p class=\"note sigma\">{}</p>", esc(SIGMA_NOTE));
    o
}

/// The PVI table of a vertical profile (station, elevation, curve length, K, grades).
pub fn pvi_table(a: &Alignment) -> Option<String> {
    let p = a.profile.as_ref()?;
    let n = p.pvis.len();
    let rows = p
        .pvis
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let g_in = (i > 0).then(|| p.grade_after(i - 1) * 100.0);
            let g_out = (i + 1 < n).then(|| p.grade_after(i) * 100.0);
            let cells = vec![
                (i + 1).to_string(),
                num(Some(v.station_m), 2),
                num(Some(v.elevation_m), 3),
                num(v.sigma_elevation_m, 3),
                num(Some(v.curve_length_m), 1),
                num(p.k_value(i), 1),
                num(g_in, 3),
                num(g_out, 3),
            ];
            (" class=\"pvi\"".to_string(), cells)
        })
        .collect::<Vec<_>>();
    let headings = [
        "PVI",
        "station, m",
        "elevation, m",
        "σ elevation, m",
        "curve length, m",
        "K, m/%",
        "grade in, %",
        "grade out, %",
    ];
    Some(table("pvis", &headings, &rows))
}

/// A free-form summary table, cells escaped.
pub fn summary_table(t: &SummaryTable, class: &str) -> String {
    let headings: Vec<&str> = t.columns.iter().map(String::as_str).collect();
    let rows: Vec<(String, Vec<String>)> =
        t.rows.iter().map(|r| (String::new(), r.iter().map(|c| esc(c)).collect())).collect();
    table(class, &headings, &rows)
}

/// The accuracy figures as a table.
pub fn accuracy_table(figures: &[AccuracyFigure]) -> String {
    let rows: Vec<(String, Vec<String>)> = figures
        .iter()
        .map(|f| {
            let decimals = if f.value.abs() >= 100.0 { 1 } else { 3 };
            (
                String::new(),
                vec![esc(&f.quantity), num(Some(f.value), decimals), esc(&f.unit), esc(&f.detail)],
            )
        })
        .collect();
    table("accuracy", &["quantity", "value", "unit", "detail"], &rows)
}

/// Key/value rows: a two-column table.
pub fn key_values(class: &str, rows: &[(&str, String)]) -> String {
    let rows: Vec<(String, Vec<String>)> =
        rows.iter().map(|(k, v)| (String::new(), vec![esc(k), esc(v)])).collect();
    table(class, &["item", "value"], &rows)
}

/// Source files with their SHA-256 and the processing settings.
pub fn provenance(meta: &DriveMetadata) -> String {
    let mut o = String::new();
    if !meta.source_files.is_empty() {
        let rows: Vec<(String, Vec<String>)> = meta
            .source_files
            .iter()
            .map(|f| {
                (
                    String::new(),
                    vec![esc(&f.path), f.size_bytes.to_string(), format!("<code>{}</code>", esc(&f.sha256))],
                )
            })
            .collect();
        o.push_str(&table("sources", &["file", "bytes", "SHA-256"], &rows));
    }
    if !meta.settings.is_empty() {
        let rows: Vec<(&str, String)> = meta.settings.iter().map(|(k, v)| (k.as_str(), v.clone())).collect();
        o.push_str(&key_values("settings", &rows));
    }
    o
}

/// The page's style sheet (no external fonts or files).
pub const CSS: &str = "body{font-family:sans-serif;max-width:1380px;margin:0 auto;padding:12px;color:#222}\
h1{font-size:1.6em;margin-bottom:0.2em}h2{border-bottom:1px solid #ccc;padding-bottom:2px;margin-top:1.6em}\
figure{margin:0.6em 0}svg{max-width:100%;height:auto;display:block}\
table{border-collapse:collapse;margin:0.5em 0;font-size:0.85em}\
div.scroll{overflow-x:auto;max-width:100%}table.elements{font-size:0.8em}\
table.elements td:last-child{min-width:16em}\
table.elements td:first-child,table.elements th:first-child{position:sticky;left:0;background:#fff}\
table.elements th:first-child{background:#f2f2f2}\
th,td{border:1px solid #ccc;padding:2px 6px;text-align:right}td{white-space:nowrap}table.elements td:last-child,table.accuracy td:last-child{white-space:normal}th{background:#f2f2f2}\
td:first-child,th:first-child{text-align:left}table.elements td:nth-child(2),table.elements td:nth-child(3),\
table.elements td:last-child,table.sources td,table.settings td,table.summary td,table.sensors td{text-align:left}\
.ok{color:#176b17}.fail{color:#b00000;font-weight:bold}\
.swatch{display:inline-block;width:0.8em;height:0.8em;margin-right:0.3em;vertical-align:middle}\
p.note{color:#555}code{font-size:0.9em}";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_markup_and_formats_numbers() {
        assert_eq!(esc("a<b & \"c\"'"), "a&lt;b &amp; &quot;c&quot;&#39;");
        assert_eq!(num(Some(350.004), 2), "350.00");
        assert_eq!(num(Some(f64::INFINITY), 2), "∞");
        assert_eq!(num(Some(f64::NAN), 2), "—");
        assert_eq!(num(None, 1), "—");
    }
}
