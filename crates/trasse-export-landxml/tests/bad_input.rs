//! Bad input gives errors naming the file, line (and byte) and what was expected.

use std::path::Path;
use trasse_export_landxml::{read_file, read_str_with_report};

/// A LandXML document with `units` as the Metric attributes and `geometry` inside CoordGeom.
fn doc(units: &str, geometry: &str) -> String {
    format!(
        "<?xml version=\"1.0\"?>\n<LandXML version=\"1.2\" date=\"2024-01-01\" time=\"00:00:00\">\n\
         <Units><Metric areaUnit=\"squareMeter\" linearUnit=\"meter\" volumeUnit=\"cubicMeter\" \
         temperatureUnit=\"celsius\" pressureUnit=\"HPA\"{units}/></Units>\n\
         <Alignments>\n<Alignment name=\"A\" length=\"100\" staStart=\"0\">\n<CoordGeom>\n{geometry}\n</CoordGeom>\n\
         </Alignment>\n</Alignments>\n</LandXML>\n"
    )
}

const LINE: &str = "<Line><Start>0 0</Start><End>100 0</End></Line>";

fn error(text: &str) -> String {
    read_str_with_report(text, Some(Path::new("bad.xml"))).unwrap_err().to_string()
}

#[test]
fn good_document_reads() {
    let (a, report) = read_str_with_report(&doc("", LINE), None).unwrap();
    assert_eq!(a.len(), 1);
    // "0 0" to "100 0" (northing first) heads north.
    assert_eq!(a[0].elements[0].start.heading_rad, 0.0);
    assert!(report.warnings.is_empty(), "{:?}", report.warnings);
}

#[test]
fn truncated_xml_names_line_and_open_element() {
    let full = doc("", LINE);
    let cut = &full[..full.find("<End>").unwrap() + 6];
    let e = error(cut);
    assert!(e.starts_with("bad.xml:7 (byte "), "{e}");
    assert!(e.contains("truncated") && e.contains("</End>"), "{e}");
    // Cut inside a tag.
    let cut = &full[..full.find("<End>").unwrap() + 3];
    let e = error(cut);
    assert!(e.starts_with("bad.xml:7"), "{e}");
}

#[test]
fn curve_without_radius_or_centre() {
    let e = error(&doc("", "<Curve rot=\"cw\"><Start>0 0</Start><End>10 10</End></Curve>"));
    assert!(e.starts_with("bad.xml:7 (byte "), "{e}");
    assert!(e.contains("<Center> point or a radius attribute"), "{e}");
    // With a radius but no Center, the centre follows from the chord.
    let ok = doc("", "<Curve rot=\"ccw\" radius=\"100\"><Start>0 0</Start><End>100 100</End></Curve>");
    let (a, _) = read_str_with_report(&ok, None).unwrap();
    let arc = &a[0].elements[0];
    assert!((arc.curvature_start_per_m - 0.01).abs() < 1e-15);
    assert!((arc.length_m - 50.0 * std::f64::consts::PI).abs() < 1e-9, "quarter circle");
    // From heading north around a centre to the east (N 0, E 100) is a right turn.
    let (a, _) = read_str_with_report(
        &doc("", "<Curve rot=\"cw\"><Start>0 0</Start><Center>0 100</Center><End>100 100</End></Curve>"),
        None,
    )
    .unwrap();
    assert!(a[0].elements[0].curvature_start_per_m < 0.0);
    assert!((a[0].elements[0].length_m - 50.0 * std::f64::consts::PI).abs() < 1e-9);
}

#[test]
fn unknown_unit() {
    let text = doc("", LINE).replace("linearUnit=\"meter\"", "linearUnit=\"furlong\"");
    let e = error(&text);
    assert!(e.starts_with("bad.xml:3 (byte "), "{e}");
    assert!(e.contains("linearUnit") && e.contains("\"furlong\""), "{e}");
    let e = error(&doc(" directionUnit=\"mils\"", LINE));
    assert!(e.contains("directionUnit") && e.contains("\"mils\""), "{e}");
}

#[test]
fn unsupported_elements_and_spirals() {
    let e = error(&doc(
        "",
        "<IrregularLine><Start>0 0</Start><End>1 1</End><PntList2D>0 0 1 1</PntList2D></IrregularLine>",
    ));
    assert!(e.starts_with("bad.xml:7") && e.contains("unsupported element <IrregularLine>"), "{e}");
    let spiral = "<Spiral spiType=\"cubic\" length=\"50\" radiusStart=\"INF\" radiusEnd=\"200\" rot=\"cw\">\
                  <Start>0 0</Start><PI>30 0</PI><End>50 2</End></Spiral>";
    let e = error(&doc("", &format!("{LINE}\n{spiral}")));
    assert!(e.starts_with("bad.xml:8 (byte "), "{e}");
    assert!(e.contains("spiType=\"clothoid\"") && e.contains("spiType=\"cubic\""), "{e}");
}

#[test]
fn bad_numbers_and_rotations() {
    let e = error(&doc("", "<Line><Start>0 zero</Start><End>100 0</End></Line>"));
    assert!(e.starts_with("bad.xml:7") && e.contains("<Start>") && e.contains("0 zero"), "{e}");
    let e = error(&doc("", "<Curve rot=\"left\" radius=\"10\"><Start>0 0</Start><End>1 1</End></Curve>"));
    assert!(e.contains("rot=\"cw\" or rot=\"ccw\"") && e.contains("\"left\""), "{e}");
    let e = error(&doc("", "<Curve rot=\"cw\" radius=\"ten\"><Start>0 0</Start><End>1 1</End></Curve>"));
    assert!(e.contains("a number in attribute radius"), "{e}");
}

#[test]
fn spiral_that_is_not_its_clothoid() {
    // A clothoid of 50 m from INF to R = 200 m ends ~2.08 m to the side; this End is 10 m off.
    let spiral =
        "<Spiral spiType=\"clothoid\" length=\"50\" radiusStart=\"inf\" radiusEnd=\"200\" rot=\"cw\">\
                  <Start>0 0</Start><PI>33.3 0</PI><End>48 12</End></Spiral>";
    let e = error(&doc("", spiral));
    assert!(e.contains("bad.xml:7") && e.contains("End point"), "{e}");
    // A small miss is a warning.
    let spiral =
        "<Spiral spiType=\"Clothoid\" length=\"50\" radiusStart=\"INF\" radiusEnd=\"200\" rot=\"cw\">\
                  <Start>0 0</Start><PI>33.3 0</PI><End>49.9 2.05</End></Spiral>";
    let (a, report) = read_str_with_report(&doc("", spiral), Some(Path::new("warn.xml"))).unwrap();
    assert!(a[0].elements[0].curvature_end_per_m < 0.0 && a[0].elements[0].curvature_start_per_m == 0.0);
    assert!(
        report.warnings.iter().any(|w| w.starts_with("warn.xml:7") && w.contains("End point")),
        "{:?}",
        report.warnings
    );
    assert!(report.max_spiral_end_miss_m > 0.01 && report.max_spiral_end_miss_m < 0.5);
}

#[test]
fn not_landxml_and_missing_file() {
    let e = error("<?xml version=\"1.0\"?>\n<gpx/>");
    assert!(e.starts_with("bad.xml:2") && e.contains("<LandXML> root") && e.contains("<gpx>"), "{e}");
    let e = read_file("no/such/file.xml").unwrap_err().to_string();
    assert!(e.starts_with("no/such/file.xml"), "{e}");
}

#[test]
fn spiral_without_pi_takes_the_direction_before_or_fails() {
    let spiral =
        "<Spiral spiType=\"clothoid\" length=\"50\" radiusStart=\"INF\" radiusEnd=\"200\" rot=\"ccw\">\
                  <Start>100 0</Start><End>149.9 -2.08</End></Spiral>";
    let (a, report) = read_str_with_report(&doc("", &format!("{LINE}\n{spiral}")), None).unwrap();
    assert_eq!(a[0].elements[1].start.heading_rad, 0.0, "north, as the line before");
    assert!(report.warnings.iter().any(|w| w.contains("without a usable PI")), "{:?}", report.warnings);
    let e = error(&doc("", spiral));
    assert!(e.starts_with("bad.xml:7") && e.contains("<PI>"), "{e}");
}
