//! QGIS styles (QML) stored in the `layer_styles` table, the table QGIS itself writes
//! into a GeoPackage, so that opening the file in QGIS shows the elements coloured by
//! kind with their radii (or clothoid parameters) as labels.
//!
//! The QML uses the `<prop k v>` symbol-layer form that every QGIS 3.x reads.

/// One default style: layer name, style name, QML text.
pub struct LayerStyle {
    /// The table it styles.
    pub table: &'static str,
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

fn qml(body: &str) -> String {
    format!(
        "<!DOCTYPE qgis PUBLIC 'http://mrcc.com/qgis.dtd' 'SYSTEM'>\n<qgis version=\"3.28.0\" styleCategories=\"Symbology|Labeling\" labelsEnabled=\"1\">{body}</qgis>\n"
    )
}

/// The default styles of the layers with geometry.
pub fn default_styles() -> Vec<LayerStyle> {
    let elements = categorized(
        "kind",
        &[
            ("line", "line (tangent)", line_symbol("0", "60,60,60", "0.9", false)),
            ("arc", "circular arc", line_symbol("1", "215,25,28", "1.2", false)),
            ("clothoid", "clothoid", line_symbol("2", "43,131,186", "1.2", false)),
        ],
    );
    let element_labels = labels(
        "CASE WHEN \"kind\" = 'arc' THEN 'R ' || format_number(\"radius\", 0) \
         WHEN \"kind\" = 'clothoid' THEN 'A ' || format_number(\"clothoid_a\", 0) END",
        2,
    );
    let points = single(marker_symbol("0", "255,200,0", "1.8", "circle"));
    let point_labels = labels("\"kind\" || ' ' || format_number(\"sta\", 1)", 0);
    let trajectory = single(marker_symbol("0", "150,150,150", "0.8", "circle"));
    let vertical = categorized(
        "kind",
        &[
            ("grade", "grade", line_symbol("0", "26,150,65", "0.6", true)),
            ("curve", "vertical curve", line_symbol("1", "166,97,26", "0.8", true)),
        ],
    );
    let vertical_labels = labels(
        "CASE WHEN \"kind\" = 'grade' THEN format_number(\"grade_start_pct\", 2) || ' %' \
         ELSE 'K ' || format_number(\"k_value\", 0) END",
        2,
    );
    vec![
        LayerStyle {
            table: "alignment_elements",
            name: "trasse elements",
            description: "elements coloured by kind, labelled with radius or clothoid parameter",
            qml: qml(&(elements + &element_labels)),
        },
        LayerStyle {
            table: "tangent_points",
            name: "trasse tangent points",
            description: "element boundaries labelled with kind and station",
            qml: qml(&(points + &point_labels)),
        },
        LayerStyle {
            table: "trajectory",
            name: "trasse trajectory",
            description: "decimated trajectory epochs",
            qml: qml(&trajectory),
        },
        LayerStyle {
            table: "vertical_elements",
            name: "trasse vertical elements",
            description: "grades and vertical curves, labelled with grade or K",
            qml: qml(&(vertical + &vertical_labels)),
        },
    ]
}
