//! QGIS styles (QML) stored in the `layer_styles` table, the table QGIS itself writes
//! into a GeoPackage, so that opening the file in QGIS shows the elements coloured by
//! kind with their radii (or clothoid parameters) as labels.
//!
//! The QML uses the `<prop k v>` symbol-layer form that every QGIS 3.x reads. Every
//! table's style also carries its columns' titles (with units) as field aliases: GDAL
//! reads `gpkg_data_columns` titles as alternative names only from 3.7 on, so QGIS on
//! GDAL 3.6 (Debian 12) shows aliases only from the style.

use crate::model::Table;

/// One default style: layer name, style name, QML text.
pub struct LayerStyle {
    /// The table it styles.
    pub table: &'static str,
    /// Its geometry column (empty for an attribute table), as QGIS looks styles up.
    pub geometry_column: &'static str,
    /// Name shown in QGIS's style manager.
    pub name: &'static str,
    /// One sentence.
    pub description: &'static str,
    /// The QML document.
    pub qml: String,
}

fn props(kv: &[(&str, &str)]) -> String {
    kv.iter().map(|(k, v)| format!("<prop k=\"{k}\" v=\"{v}\"/>")).collect()
}

fn line_symbol(name: &str, rgb: &str, width_mm: &str, dash: bool) -> String {
    let style = if dash { "dash" } else { "solid" };
    format!(
        "<symbol type=\"line\" name=\"{name}\" alpha=\"1\" clip_to_extent=\"1\" force_rhr=\"0\"><layer class=\"SimpleLine\" enabled=\"1\" locked=\"0\" pass=\"0\">{}</layer></symbol>",
        props(&[
            ("line_color", &format!("{rgb},255")),
            ("line_width", width_mm),
            ("line_width_unit", "MM"),
            ("line_style", style),
            ("capstyle", "round"),
            ("joinstyle", "round"),
        ])
    )
}

fn marker_symbol(name: &str, rgb: &str, size_mm: &str, shape: &str) -> String {
    format!(
        "<symbol type=\"marker\" name=\"{name}\" alpha=\"1\" clip_to_extent=\"1\" force_rhr=\"0\"><layer class=\"SimpleMarker\" enabled=\"1\" locked=\"0\" pass=\"0\">{}</layer></symbol>",
        props(&[
            ("name", shape),
            ("color", &format!("{rgb},255")),
            ("outline_color", "35,35,35,255"),
            ("outline_width", "0.2"),
            ("outline_width_unit", "MM"),
            ("size", size_mm),
            ("size_unit", "MM"),
        ])
    )
}

/// A categorized renderer on `attr`: `(value, label, symbol)` per category.
fn categorized(attr: &str, cats: &[(&str, &str, String)]) -> String {
    let categories: String = cats
        .iter()
        .enumerate()
        .map(|(i, (v, l, _))| {
            format!("<category symbol=\"{i}\" value=\"{v}\" label=\"{l}\" render=\"true\"/>")
        })
        .collect();
    let symbols: String = cats.iter().map(|(_, _, s)| s.as_str()).collect();
    format!(
        "<renderer-v2 type=\"categorizedSymbol\" attr=\"{attr}\" symbollevels=\"0\" enableorderby=\"0\" forceraster=\"0\"><categories>{categories}</categories><symbols>{symbols}</symbols></renderer-v2>"
    )
}

/// A single-symbol renderer.
fn single(symbol: String) -> String {
    format!(
        "<renderer-v2 type=\"singleSymbol\" symbollevels=\"0\" enableorderby=\"0\" forceraster=\"0\"><symbols>{symbol}</symbols></renderer-v2>"
    )
}

/// Simple labels from a QGIS expression (XML-escaped here); `placement` 2 = along lines,
/// 0 = around points.
fn labels(expression: &str, placement: u8) -> String {
    let expr =
        expression.replace('&', "&amp;").replace('"', "&quot;").replace('<', "&lt;").replace('>', "&gt;");
    format!(
        "<labeling type=\"simple\"><settings calloutType=\"simple\"><text-style fieldName=\"{expr}\" isExpression=\"1\" fontFamily=\"Sans Serif\" fontSize=\"8\" fontSizeUnit=\"Point\" textColor=\"20,20,20,255\" textOpacity=\"1\"><text-buffer bufferDraw=\"1\" bufferSize=\"0.8\" bufferSizeUnits=\"MM\" bufferColor=\"255,255,255,255\" bufferOpacity=\"1\"/></text-style><placement placement=\"{placement}\" dist=\"1.5\" distUnits=\"MM\" placementFlags=\"10\" repeatDistance=\"0\"/><rendering obstacle=\"1\" scaleVisibility=\"0\" drawLabels=\"1\" displayAll=\"0\"/></settings></labeling>"
    )
}

/// XML-escapes an attribute value.
fn xml_attr(text: &str) -> String {
    text.replace('&', "&amp;").replace('"', "&quot;").replace('<', "&lt;").replace('>', "&gt;")
}

/// The `<aliases>` of a table's columns (their titles with units), by field index as
/// QGIS counts them: `fid` first, the geometry column not counted.
fn aliases(t: &Table) -> String {
    let items: String = t
        .columns
        .iter()
        .enumerate()
        .map(|(i, c)| {
            format!("<alias field=\"{}\" index=\"{}\" name=\"{}\"/>", c.name, i + 1, xml_attr(c.title))
        })
        .collect();
    format!("<aliases><alias field=\"fid\" index=\"0\" name=\"\"/>{items}</aliases>")
}

fn qml(body: &str, t: Option<&Table>) -> String {
    let (categories, fields) = match t {
        Some(t) => ("Symbology|Labeling|Fields", aliases(t)),
        None => ("Symbology|Labeling", String::new()),
    };
    format!(
        "<!DOCTYPE qgis PUBLIC 'http://mrcc.com/qgis.dtd' 'SYSTEM'>\n<qgis version=\"3.28.0\" styleCategories=\"{categories}\" labelsEnabled=\"1\">{body}{fields}</qgis>\n"
    )
}

/// The colours of the element kinds as `r,g,b`, the same in the report
/// (`trasse-export-report`'s `kind_colour`): line grey, arc red, clothoid blue.
pub const KIND_RGB: [(&str, &str); 3] =
    [("line", "60,60,60"), ("arc", "215,25,28"), ("clothoid", "43,131,186")];

/// The default styles of `tables`: symbols and labels for the layers with geometry,
/// field aliases for all.
pub fn default_styles(tables: &[Table]) -> Vec<LayerStyle> {
    let of = |name: &str| tables.iter().find(|t| t.name == name);
    let elements = categorized(
        "kind",
        &[
            ("line", "line (tangent)", line_symbol("0", KIND_RGB[0].1, "0.9", false)),
            ("arc", "circular arc", line_symbol("1", KIND_RGB[1].1, "1.2", false)),
            ("clothoid", "clothoid", line_symbol("2", KIND_RGB[2].1, "1.2", false)),
        ],
    );
    // Element number, then R or A rounded to the metre (round() rather than
    // format_number(), which inserts the locale's thousands separator).
    let element_labels = labels(
        "'#' || \"seq\" || CASE WHEN \"kind\" = 'arc' THEN ' R ' || round(\"radius\") \
         WHEN \"kind\" = 'clothoid' THEN ' A ' || round(\"clothoid_a\") ELSE '' END",
        2,
    );
    let points = single(marker_symbol("0", "255,200,0", "1.8", "circle"));
    let point_labels = labels("\"kind\" || ' ' || \"sta_label\"", 0);
    let stations = single(marker_symbol("0", "255,255,255", "1.6", "diamond"));
    let station_labels = labels("\"sta_label\"", 0);
    let trajectory = single(marker_symbol("0", "150,150,150", "0.8", "circle"));
    let adas = single(marker_symbol("0", "120,120,200", "0.8", "square"));
    let connectors = single(marker_symbol("0", "230,120,0", "3.0", "star"));
    let connector_labels = labels("\"kind\" || ' ' || round(\"turn\") || '°'", 0);
    let mut styles = vec![
        LayerStyle {
            table: "alignment_elements",
            geometry_column: crate::sqlite::GEOMETRY_COLUMN,
            name: "trasse elements",
            description: "elements coloured by kind, labelled with radius or clothoid parameter",
            qml: qml(&(elements + &element_labels), of("alignment_elements")),
        },
        LayerStyle {
            table: "tangent_points",
            geometry_column: crate::sqlite::GEOMETRY_COLUMN,
            name: "trasse tangent points",
            description: "element boundaries labelled with kind and station",
            qml: qml(&(points + &point_labels), of("tangent_points")),
        },
        LayerStyle {
            table: "stations",
            geometry_column: crate::sqlite::GEOMETRY_COLUMN,
            name: "trasse stations",
            description: "a station every 100 m labelled in road notation (km+m)",
            qml: qml(&(stations + &station_labels), of("stations")),
        },
        LayerStyle {
            table: "trajectory",
            geometry_column: crate::sqlite::GEOMETRY_COLUMN,
            name: "trasse trajectory",
            description: "decimated trajectory epochs",
            qml: qml(&trajectory, of("trajectory")),
        },
        LayerStyle {
            table: "adas_profile",
            geometry_column: crate::sqlite::GEOMETRY_COLUMN,
            name: "trasse ADAS shape points",
            description: "ADAS shape points every 5 m",
            qml: qml(&adas, of("adas_profile")),
        },
        LayerStyle {
            table: "connectors",
            geometry_column: crate::sqlite::GEOMETRY_COLUMN,
            name: "trasse connectors",
            description: "manoeuvres between passes labelled with kind and turn",
            qml: qml(&(connectors + &connector_labels), of("connectors")),
        },
    ];
    // The attribute tables: aliases only.
    for t in tables.iter().filter(|t| t.geometry.is_none()) {
        styles.push(LayerStyle {
            table: t.name,
            geometry_column: "",
            name: "trasse fields",
            description: "field aliases with units",
            qml: qml("", Some(t)),
        });
    }
    styles
}
