//! Tracks: the shipped TOML files, closed forms of their geometry, and clear errors.

mod common;

use std::path::Path;
use trasse_core::ElementKind;
use trasse_sim::{load_track, parse_track, SimError, Track};

#[test]
fn thesis_track_has_the_thirteen_elements_of_section_5_2() {
    let t = load_track(&common::example_track("thesis-ch5.toml")).unwrap();
    let a = &t.alignment;
    assert_eq!(a.elements.len(), 13);
    use ElementKind::*;
    let kinds: Vec<ElementKind> = a.elements.iter().map(|e| e.kind).collect();
    assert_eq!(
        kinds,
        [Line, Clothoid, Arc, Clothoid, Line, Clothoid, Arc, Clothoid, Line, Clothoid, Arc, Clothoid, Line]
    );
    let lines: Vec<f64> = a.elements.iter().filter(|e| e.kind == Line).map(|e| e.length_m).collect();
    assert_eq!(lines, [1500.0, 1000.0, 400.0, 400.0]);
    let radii: Vec<f64> = a.elements.iter().filter_map(|e| e.radius_m()).collect();
    for (r, want) in radii.iter().zip([585.0, 500.0, 550.0]) {
        assert!((r - want).abs() < 1e-9, "{r}");
    }
    let clothoids: Vec<f64> = a.elements.iter().filter(|e| e.kind == Clothoid).map(|e| e.length_m).collect();
    assert_eq!(clothoids.len(), 6);
    assert!(clothoids.iter().all(|&l| l == 200.0 || l == 300.0));
    assert!((a.length_m() - 7290.0).abs() < 1e-9, "≈ 7 km, 729 s at 10 m/s");
    let (gap, kink) = a.continuity_defects();
    assert!(gap < 1e-9 && kink < 1e-12);
    assert_eq!(t.crs, "EPSG:25832");
    assert_eq!(t.profile.pvis.len(), 4);
    assert!((t.profile.evaluate(0.0).0 - 250.0).abs() < 1e-9);
    // Mixed turn directions: right, left, right.
    let signs: Vec<bool> =
        a.elements.iter().filter(|e| e.kind == Arc).map(|e| e.curvature_start_per_m > 0.0).collect();
    assert_eq!(signs, [false, true, false]);
}

#[test]
fn short_track_loads() {
    let t = load_track(&common::example_track("short.toml")).unwrap();
    assert!((t.length_m() - 1500.0).abs() < 1e-9);
    let (_, g) = t.profile.evaluate(10.0);
    assert!((g - 0.03).abs() < 1e-12, "starts on +3 %");
    let (h, g) = t.profile.evaluate(1500.0);
    assert!((h - 305.0).abs() < 1e-9 && (g + 0.02).abs() < 1e-12);
}

#[test]
fn arc_positions_lie_on_their_circle() {
    let (r, len) = (300.0, 1500.0);
    let t = common::arc_track(r, len);
    // Start heading east, turning left: the centre lies R north of the start.
    let (ce, cn) = (513000.0, 5403000.0 + r);
    for s in t.alignment.sample(7.0) {
        let d = (s.pose.easting_m - ce).hypot(s.pose.northing_m - cn);
        assert!((d - r).abs() < 1e-6, "station {}: {d}", s.station_m);
        // The azimuth is perpendicular to the radius: heading = 90° − s/R.
        let want = trasse_core::angle::normalize_azimuth(std::f64::consts::FRAC_PI_2 - s.station_m / r);
        assert!(trasse_core::angle::wrap_pi(s.pose.heading_rad - want).abs() < 1e-9);
    }
}

#[test]
fn clothoid_end_offsets_follow_eq_2_25_and_2_26() {
    let t = load_track(&common::example_track("thesis-ch5.toml")).unwrap();
    for idx in [1usize, 5, 9] {
        let e = &t.alignment.elements[idx];
        let (l, r) = (e.length_m, e.radius_end_m());
        let x = l - l.powi(3) / (40.0 * r * r) + l.powi(5) / (3456.0 * r.powi(4));
        let y = l * l / (6.0 * r) - l.powi(4) / (336.0 * r.powi(3)) + l.powi(6) / (42240.0 * r.powi(5));
        let end = e.end();
        let (de, dn) = (end.easting_m - e.start.easting_m, end.northing_m - e.start.northing_m);
        let (s, c) = e.start.heading_rad.sin_cos();
        let along = de * s + dn * c;
        let right = de * c - dn * s;
        let side = if e.curvature_end_per_m < 0.0 { right } else { -right };
        assert!((along - x).abs() < 1e-3, "element {}: X {along} vs {x}", idx + 1);
        assert!((side - y).abs() < 1e-3, "element {}: Y {side} vs {y}", idx + 1);
        // Spiral angle Φ = L/(2R), eq. 2.24.
        let turn = trasse_core::angle::wrap_pi(end.heading_rad - e.start.heading_rad).abs();
        assert!((turn - l / (2.0 * r)).abs() < 1e-12);
    }
}

fn bad(text: &str) -> String {
    match parse_track(text, Path::new("tracks/bad.toml")) {
        Err(e @ SimError::Track { .. }) => {
            assert!(e.is_bad_input());
            e.to_string()
        }
        other => panic!("expected a track error, got {other:?}"),
    }
}

const HEAD: &str =
    "crs = \"EPSG:25832\"\n[start]\neasting_m = 513000.0\nnorthing_m = 5403000.0\nazimuth_deg = 0.0\n";

#[test]
fn unknown_keys_and_bad_values_are_named() {
    let e = bad(&format!(
        "{HEAD}[[elements]]\ntype = \"arc\"\nradius = 300.0\nlength_m = 10.0\nturn = \"left\"\n"
    ));
    assert!(e.starts_with("tracks/bad.toml:"), "{e}");
    assert!(e.contains("radius"), "{e}");
    let e = bad(&format!("speed_kmh = 36\n{HEAD}[[elements]]\ntype = \"line\"\nlength_m = 10.0\n"));
    assert!(e.contains("speed_kmh") && e.starts_with("tracks/bad.toml:1"), "{e}");
    let e = bad(&format!(
        "{HEAD}[[elements]]\ntype = \"arc\"\nradius_m = -5.0\nlength_m = 10.0\nturn = \"left\"\n"
    ));
    assert!(e.contains("element 1 (arc)") && e.contains("radius_m"), "{e}");
    let e = bad(&format!("{HEAD}[[elements]]\ntype = \"arc\"\nradius_m = 50.0\nlength_m = 10.0\n"));
    assert!(e.contains("turn"), "{e}");
    let e = bad(&format!(
        "{HEAD}[[elements]]\ntype = \"clothoid\"\nlength_m = 10.0\nradius_start_m = inf\nradius_end_m = inf\nturn = \"left\"\n"
    ));
    assert!(e.contains("must differ"), "{e}");
    let e = bad(&format!("{HEAD}[[elements]]\ntype = \"spiral\"\nlength_m = 10.0\n"));
    assert!(e.contains("spiral"), "{e}");
    let e = bad(&HEAD.replace("EPSG:25832", "EPSG:4326"));
    assert!(e.contains("not a projected CRS"), "{e}");
    let e = bad(HEAD);
    assert!(e.contains("no [[elements]]"), "{e}");
    let e = bad(&format!("{HEAD}[[elements]]\ntype = \"line\"\nlength_m = 100.0\n[profile]\nstart_height_m = 1.0\n[[profile.pvi]]\nstation_m = 50.0\nelevation_m = 2.0\n"));
    assert!(e.contains("end_grade_percent"), "{e}");
}

#[test]
fn profile_from_grades() {
    let t = common::track(&format!(
        "{HEAD}[[elements]]\ntype = \"line\"\nlength_m = 1000.0\n[profile]\nstart_height_m = 100.0\n\
         [[profile.grades]]\ngrade_percent = 2.0\nlength_m = 500.0\ncurve_length_m = 300.0\n\
         [[profile.grades]]\ngrade_percent = -1.0\n"
    ));
    // Same crest as the core's closed-form test: PVI 500 m at 110 m, K = 100 m/%.
    let p = &t.profile;
    assert_eq!(p.pvis.len(), 3);
    assert!((p.pvis[1].elevation_m - 110.0).abs() < 1e-9 && (p.pvis[2].elevation_m - 105.0).abs() < 1e-9);
    assert!((p.evaluate(500.0).0 - (110.0 - 3.0 * 300.0 / 800.0)).abs() < 1e-9);
}

#[test]
fn landxml_tracks_ask_for_the_reader_and_alignments_can_be_wrapped() {
    let e = load_track(Path::new("design.xml")).unwrap_err();
    assert!(e.to_string().contains("LandXML tracks need the LandXML reader"), "{e}");
    let t = common::arc_track(200.0, 100.0);
    let mut a = t.alignment.clone();
    a.profile = None;
    let w = Track::from_alignment(a, "EPSG:25832").unwrap();
    assert_eq!(w.profile.pvis.len(), 2);
    assert_eq!(w.profile.evaluate(50.0), (0.0, 0.0));
    assert!(Track::from_alignment(t.alignment, "EPSG:4326").is_err());
}

#[test]
fn an_angle_point_or_a_gap_cannot_be_driven() {
    let t = common::arc_track(200.0, 100.0);
    let mut a = t.alignment.clone();
    let n = a.elements.len();
    // The arc track's last element, followed by a line that starts 41° off its end.
    let end = a.elements[n - 1].end();
    let kinked = trasse_core::Pose::new(end.easting_m, end.northing_m, end.heading_rad + 41f64.to_radians());
    a.elements.push(trasse_core::Element::line(kinked, 50.0).unwrap());
    let e = Track::from_alignment(a.clone(), "EPSG:25832").unwrap_err();
    let text = e.to_string();
    assert!(e.is_bad_input() && text.contains(&format!("element {n} (a ")), "{text}");
    assert!(
        text.contains(&format!("element {} (a line) starts 0.00 m away and turned by 41.0°", n + 1)),
        "{text}"
    );
    // Tangent but 0.3 m away.
    let moved = trasse_core::Pose::new(end.easting_m + 0.3, end.northing_m, end.heading_rad);
    a.elements[n] = trasse_core::Element::line(moved, 50.0).unwrap();
    let text = Track::from_alignment(a.clone(), "EPSG:25832").unwrap_err().to_string();
    assert!(text.contains("starts 0.30 m away and turned by 0.0°"), "{text}");
    // Joined where and as the arc ends: drivable.
    a.elements[n] = trasse_core::Element::line(end, 50.0).unwrap();
    assert!(Track::from_alignment(a, "EPSG:25832").is_ok());
}
