use super::*;
use crate::sample::sample_drive;
use quick_xml::events::Event;
use trasse_core::alignment::ElementSpec;
use trasse_core::{Alignment, Pose};

/// Parses the page as XML, checking that every end tag closes the open element, and
/// returns the element names in document order with their `class` and `data-plot` attributes.
fn parse(page: &str) -> Vec<(String, String, String)> {
    let mut reader = quick_xml::Reader::from_str(page);
    let mut stack: Vec<String> = Vec::new();
    let mut out = Vec::new();
    loop {
        match reader.read_event() {
            Ok(Event::Eof) => break,
            Ok(ev @ (Event::Start(_) | Event::Empty(_))) => {
                let (e, open) = match &ev {
                    Event::Start(e) => (e, true),
                    Event::Empty(e) => (e, false),
                    _ => unreachable!(),
                };
                let name = e.name().as_ref().to_string();
                let mut class = String::new();
                let mut plot = String::new();
                for a in e.attributes() {
                    let a = a.expect("well-formed attribute");
                    let v = a.value.to_string();
                    match a.key.as_ref() {
                        "class" => class = v,
                        "data-plot" => plot = v,
                        _ => {}
                    }
                }
                out.push((name.clone(), class, plot));
                if open {
                    stack.push(name);
                }
            }
            Ok(Event::End(e)) => {
                let name = e.name().as_ref().to_string();
                assert_eq!(stack.pop().as_deref(), Some(name.as_str()), "unbalanced </{name}>");
            }
            Ok(_) => {}
            Err(e) => panic!("not well-formed at byte {}: {e}", reader.buffer_position()),
        }
    }
    assert!(stack.is_empty(), "unclosed elements {stack:?}");
    out
}

/// The text of every cell of the rows whose class starts with `row_class`.
fn rows(page: &str, row_class: &str) -> Vec<Vec<String>> {
    let mut reader = quick_xml::Reader::from_str(page);
    let mut out: Vec<Vec<String>> = Vec::new();
    let (mut in_row, mut in_cell) = (false, 0usize);
    loop {
        match reader.read_event().unwrap() {
            Event::Eof => break,
            Event::Start(e) => match e.name().as_ref() {
                "tr" => {
                    in_row = e
                        .attributes()
                        .flatten()
                        .any(|a| a.key.as_ref() == "class" && a.value.starts_with(row_class));
                    if in_row {
                        out.push(Vec::new());
                    }
                }
                "td" if in_row => {
                    in_cell += 1;
                    out.last_mut().unwrap().push(String::new());
                }
                _ => {}
            },
            Event::End(e) if e.name().as_ref() == "td" && in_row => in_cell -= 1,
            Event::End(e) if e.name().as_ref() == "tr" => in_row = false,
            Event::Text(t) if in_cell > 0 => out.last_mut().unwrap().last_mut().unwrap().push_str(t.as_ref()),
            _ => {}
        }
    }
    out
}

/// The exporters' view of alignments alone: no trajectory, curvature, CRS or drive metadata.
fn bare_input<'a>(drive_id: &'a str, alignments: &'a [Alignment]) -> ExportInput<'a> {
    ExportInput {
        drive_id,
        alignments,
        trajectory: None,
        curvature: &[],
        crs: None,
        drive: None,
        layout: None,
    }
}

#[test]
fn sample_report_is_well_formed_with_one_svg_per_plot() {
    let d = sample_drive();
    let page = render(&d.input()).unwrap();
    let elements = parse(&page);
    let figures: Vec<&str> = elements.iter().filter(|e| e.0 == "figure").map(|e| e.2.as_str()).collect();
    assert_eq!(figures, ["map", "curvature", "heading", "height"]);
    // Exactly one <svg> per figure: count them between figure starts.
    let svgs = elements.iter().filter(|e| e.0 == "svg").count();
    assert_eq!(svgs, figures.len());
    for part in page.split("<figure").skip(1) {
        let body = &part[..part.find("</figure>").unwrap()];
        assert_eq!(body.matches("<svg").count(), 1, "one svg in each figure");
        assert!(body.contains("<polyline") || body.contains("<circle"), "the plot draws data");
    }
    // Self-contained: no scripts, no external resources (the only URL is the SVG namespace).
    assert!(!page.contains("<script") && !page.contains(" src=") && !page.contains(" href="));
    let urls = page.matches("http").count();
    assert_eq!(urls, page.matches("http://www.w3.org/2000/svg").count());
    // Sections of the contract.
    for id in ["map", "alignment-1", "sensors", "accuracy", "provenance", "notes"] {
        assert!(page.contains(&format!("<section id=\"{id}\">")), "section {id}");
    }
    assert!(page.contains("horizontal position RMS") && page.contains("MOTION1.BIN"));
}

#[test]
fn element_table_has_one_row_per_element_with_its_radius() {
    let d = sample_drive();
    let page = render(&d.input()).unwrap();
    let table = rows(&page, "element");
    let a = &d.alignments[0];
    assert_eq!(table.len(), a.elements.len());
    let expected = [
        ("line", "∞"),
        ("clothoid", "∞ → 600.00"),
        ("arc", "600.00"),
        ("clothoid", "600.00 → ∞"),
        ("line", "∞"),
        ("clothoid", "∞ → 350.00"),
        ("arc", "350.00"),
        ("clothoid", "350.00 → ∞"),
        ("line", "∞"),
    ];
    for (i, (row, (kind, radius))) in table.iter().zip(expected).enumerate() {
        assert_eq!(row[0], (i + 1).to_string());
        assert_eq!(row[1], kind, "row {row:?}");
        assert_eq!(row[6], radius, "row {row:?}");
    }
    // Stations run on, turn senses and the clothoid parameter √(R·L) = √(600·100).
    assert_eq!(table[2][3], "0+520.00");
    assert_eq!(table[2][2], "left");
    assert_eq!(table[6][2], "right");
    assert_eq!(table[1][7], format!("{:.1}", (600.0f64 * 100.0).sqrt()));
    let check = |r: &Vec<String>| r.last().unwrap().clone();
    assert!(check(&table[6]).contains("below the minimum") && check(&table[0]) == "ok");
    assert!(page.contains("<span class=\"fail\">"));
}

#[test]
fn bare_alignment_without_trajectory_or_profile_renders_notes() {
    let a = Alignment::from_chain(
        "bare <&>",
        Pose::new(0.0, 0.0, 1.0),
        -50.0,
        &[ElementSpec::Line { length_m: 80.0 }, ElementSpec::Arc { length_m: 40.0, curvature_per_m: -0.01 }],
    )
    .unwrap();
    let input = bare_input("d&1", std::slice::from_ref(&a));
    let page = render(&input).unwrap();
    let elements = parse(&page);
    assert_eq!(elements.iter().filter(|e| e.0 == "svg").count(), 4);
    assert!(page.contains("no heights in this drive"));
    assert!(page.contains("No reference trajectory (SBET or another INS solution)"));
    assert!(page.contains("Alignment bare &lt;&amp;&gt;") && page.contains("d&amp;1"));
    assert!(page.contains("local frame (no CRS)"));
    let table = rows(&page, "element");
    assert_eq!(table.len(), 2);
    assert_eq!(
        (table[0][3].as_str(), table[1][4].as_str(), table[1][6].as_str()),
        ("-0+050.00", "0+070.00", "100.00")
    );
}

#[test]
fn a_clothoid_through_zero_curvature_turns_left_then_right() {
    let spiral =
        |k0, k1| ElementSpec::Clothoid { length_m: 60.0, curvature_start_per_m: k0, curvature_end_per_m: k1 };
    let a = Alignment::from_chain(
        "s",
        Pose::new(0.0, 0.0, 1.0),
        0.0,
        &[spiral(0.004, -0.002), spiral(-0.002, 0.003), spiral(-0.001, -0.003)],
    )
    .unwrap();
    let input = bare_input("s", std::slice::from_ref(&a));
    let page = render(&input).unwrap();
    let table = rows(&page, "element");
    let turns: Vec<&str> = table
        .iter()
        .filter_map(|r| r.iter().find(|c| c.contains('→') || *c == "right").map(|c| c.as_str()))
        .collect();
    assert_eq!(turns, ["left → right", "right → left", "right"], "{table:?}");
}

#[test]
fn export_is_atomic_and_replaces_an_earlier_report() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sample.report.html");
    std::fs::write(&path, "old").unwrap();
    let d = sample_drive();
    ReportExporter.export(&d.input(), &path).unwrap();
    let page = std::fs::read_to_string(&path).unwrap();
    assert!(page.starts_with("<!DOCTYPE html>") && page.ends_with("</html>\n"));
    let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names.len(), 1, "no temporary file left: {names:?}");
    // A target that cannot be replaced (a directory) fails and leaves nothing behind.
    let blocked = dir.path().join("blocked.report.html");
    std::fs::create_dir(&blocked).unwrap();
    assert!(ReportExporter.export(&d.input(), &blocked).is_err());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
    assert_eq!(std::fs::read_to_string(&path).unwrap(), page);
}

/// The SVG of the figure `kind`.
fn figure_svg<'p>(page: &'p str, kind: &str) -> &'p str {
    let start = page.find(&format!("data-plot=\"{kind}\"")).unwrap_or_else(|| panic!("figure {kind}"));
    let body = &page[start..];
    &body[..body.find("</figure>").unwrap()]
}

/// The texts an SVG draws (plotters puts each on a line of its own).
fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .map(|t| t[t.find('>').unwrap() + 1..t.find("</text>").unwrap()].trim().to_string())
        .collect()
}

#[test]
fn map_has_real_coordinates_station_ticks_element_tags_scale_and_north() {
    let d = sample_drive();
    let page = render(&d.input()).unwrap();
    let texts = svg_texts(figure_svg(&page, "map"));
    let has = |t: &str| texts.iter().any(|x| x == t);
    // 2.91 km: ticks every 100 m, labelled every 200 m in road stationing.
    for t in
        ["0+000.00", "1+000.00", "2+800.00", "#1", "#3 R 600", "#2 A 245", "#7 R 350", "500 m", "N", "(grid)"]
    {
        assert!(has(t), "{t} on the map: {texts:?}");
    }
    assert!(!has("0+100.00"), "odd hundreds unlabelled on a 2.9 km map");
    // Axis labels are whole real grid coordinates (the drive starts at E 513200, N 5403000).
    assert!(has("5403000") && has("513500"), "{texts:?}");
    assert!(!page.contains("easting −"));
    // GPS week 2345, 345570 s: 2024-12-18 23:59:12 UTC (18 leap seconds).
    assert!(page.contains("<td>2024-12-18T23:59:12.000Z – 2024-12-19T00:04:33.000Z</td>"), "UTC span");
    // One colour scheme with QGIS: line grey, arc red, clothoid blue.
    let svg = figure_svg(&page, "map");
    for c in ["#3C3C3C", "#D7191C", "#2B83BA"] {
        assert!(svg.contains(&format!("stroke=\"{c}\"")), "{c}");
    }
    assert_eq!(plots::kind_css(ElementKind::Clothoid), "#2b83ba");
}

#[test]
fn curvature_and_height_plots_mark_kinds_radii_grades_and_k() {
    let d = sample_drive();
    let page = render(&d.input()).unwrap();
    let curvature = figure_svg(&page, "curvature");
    let texts = svg_texts(curvature);
    for t in ["#3 R 600", "#4 A 245", "#7 R 350", "#5", "fitted arc", "fitted clothoid", "fitted line"] {
        assert!(texts.iter().any(|x| x == t), "{t} in the curvature diagram: {texts:?}");
    }
    assert!(curvature.contains("stroke=\"#D7191C\"") && curvature.contains("stroke=\"#2B83BA\""));
    let texts = svg_texts(figure_svg(&page, "height"));
    // The sample's profile: +2 % up to a crest of K 205 (600 m curve, 2.927 % change), then −0.93 %.
    for t in ["+2.00 %", "K 205", "-0.93 %"] {
        assert!(texts.iter().any(|x| x == t), "{t} in the height profile: {texts:?}");
    }
}

#[test]
fn element_table_has_coordinates_azimuths_defined_sigmas_and_scrolls() {
    let d = sample_drive();
    let page = render(&d.input()).unwrap();
    let table = rows(&page, "element");
    let e = &d.alignments[0].elements[2];
    let end = e.pose_at(e.length_m);
    assert_eq!(table[2][8], format!("{:.3}", e.start.easting_m));
    assert_eq!(table[2][11], format!("{:.3}", end.northing_m));
    assert_eq!(table[2][12], format!("{:.4}", e.start.heading_rad.to_degrees().rem_euclid(360.0)));
    assert!(
        page.contains("<th>σ R, m</th>")
            && page.contains("σ R: of an arc&#39;s radius; of a clothoid&#39;s radius at its arc-side end")
    );
    // The table sits in a box that scrolls sideways on a narrow screen.
    assert!(page.contains("<div class=\"scroll\">\n<table class=\"elements\">"));
    assert!(html::CSS.contains("div.scroll{overflow-x:auto"));
}

#[test]
fn a_drive_of_two_roads_has_its_passes_connectors_and_road_names() {
    use trasse_core::passes::{Connector, ConnectorKind, DriveLayout, Pass};
    let mut d = sample_drive();
    let mut second = d.alignments[0].clone();
    second.name = "sample-r2".into();
    for e in &mut second.elements {
        e.start.northing_m += 2000.0;
    }
    d.alignments[0].name = "sample-r1".into();
    d.alignments.push(second);
    let pass = |road, forward, lane_offset_m| Pass {
        road,
        epochs: (0, 10),
        forward,
        lane_offset_m,
        lane_offset_sigma_m: 0.012,
        station_m: (0.0, 900.0),
        time_s: (100.0, 190.0),
    };
    let layout = DriveLayout {
        passes: vec![pass(0, true, -1.75), pass(0, false, 1.75), pass(1, true, 0.0)],
        connectors: vec![Connector {
            kind: ConnectorKind::UTurn,
            epochs: (10, 20),
            easting_m: 513_300.0,
            northing_m: 5_403_100.0,
            time_s: (190.0, 200.0),
            length_m: 80.0,
            turn_deg: 180.0,
            between: (Some(0), Some(1)),
        }],
    };
    let page = render(&ExportInput { layout: Some(&layout), ..d.input() }).unwrap();
    assert!(page.contains("Passes and connectors"));
    let passes = rows(&page, "pass");
    assert_eq!(passes.len(), 3, "{passes:?}");
    assert_eq!(passes[1][..4], ["2", "sample-r1", "reverse", "1.75"]);
    let connectors = rows(&page, "connector");
    assert_eq!(connectors[0][0], "u turn");
    assert_eq!(connectors[0][3], "1 → 2");
    let map = figure_svg(&page, "map");
    let texts = svg_texts(map);
    assert!(texts.iter().any(|t| t == "u turn"), "{texts:?}");
    assert!(texts.iter().any(|t| t == "sample-r2"), "the roads are named on the map");
    // One road driven once: no passes table.
    let one = sample_drive();
    assert!(!render(&one.input()).unwrap().contains("Passes and connectors"));
}
