use super::*;
use trasse_core::alignment::ElementSpec;
use trasse_core::{Profile, Pvi};

const CRS: &str = "EPSG:25832";

fn input<'a>(alignments: &'a [Alignment], crs: Option<&'a str>) -> ExportInput<'a> {
    ExportInput {
        drive_id: "d1",
        alignments,
        trajectory: None,
        curvature: &[],
        crs,
        drive: None,
        layout: None,
    }
}

/// A line 1 km due grid north on the central meridian of UTM 32 (E 500 000), where the
/// meridian convergence is zero, so grid and true north agree.
fn north_line() -> Alignment {
    Alignment::from_chain(
        "north",
        Pose::new(500_000.0, 5_400_000.0, 0.0),
        0.0,
        &[ElementSpec::Line { length_m: 1000.0 }],
    )
    .unwrap()
}

fn arc(curvature_per_m: f64) -> Alignment {
    Alignment::from_chain(
        "arc",
        Pose::new(510_000.0, 5_400_000.0, 1.0),
        100.0,
        &[ElementSpec::Arc { length_m: 300.0, curvature_per_m }],
    )
    .unwrap()
}

fn pvi(station_m: f64, elevation_m: f64, curve_length_m: f64) -> Pvi {
    Pvi { station_m, elevation_m, curve_length_m, sigma_elevation_m: None }
}

#[test]
fn adas_line_north_has_heading_zero_and_5m_offsets() {
    let a = [north_line()];
    let rows = adas_rows(&input(&a, Some(CRS)), DEFAULT_SPACING_M).unwrap();
    assert_eq!(rows.len(), 201);
    let crs = Crs::parse(CRS).unwrap();
    for (k, r) in rows.iter().enumerate() {
        assert_eq!(r.offset_m, 5.0 * k as f64);
        assert_eq!((r.heading_1e3_deg, r.curvature_1e6_per_m), (0, 0), "row {k}");
        let (lat, lon) = crs.to_geographic(500_000.0, 5_400_000.0 + r.offset_m).unwrap();
        assert!((r.lat_deg - lat).abs() < 1e-12 && (r.lon_deg - lon).abs() < 1e-12);
        assert_eq!((r.slope_1e3_deg, r.elevation_cm), (None, None));
    }
    assert!((rows[0].lon_deg - 9.0).abs() < 1e-9, "central meridian of zone 32");
    let csv = adas_csv(&rows, trasse_core::HeightDatum::Unknown);
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some(ADAS_CSV_HEADER));
    assert!(lines.next().unwrap().starts_with("north,0.000,48.7"), "{csv:.200}");
    assert!(lines.last().unwrap().starts_with("north,1000.000,"));
}

#[test]
fn adas_csv_rows_are_exact() {
    let row = |id: &str, slope: Option<i64>, elev: Option<i64>| AdasRow {
        road_element_id: id.into(),
        offset_m: 12.3456,
        lat_deg: 48.123456789,
        lon_deg: -9.000000004,
        curvature_1e6_per_m: -2000,
        heading_1e3_deg: 359_999,
        slope_1e3_deg: slope,
        elevation_cm: elev,
        direction: Direction::Positive,
    };
    let back = AdasRow { direction: Direction::Negative, ..row("d", None, Some(0)) };
    let csv = adas_csv(
        &[row("a", Some(-12), Some(25_000)), row("b,c", None, None), back],
        trasse_core::HeightDatum::Unknown,
    );
    let expected = format!(
        "{ADAS_CSV_HEADER}\n\
         a,12.346,48.12345679,-9.00000000,-2000,359999,-12,25000,positive\n\
         \"b,c\",12.346,48.12345679,-9.00000000,-2000,359999,,,positive\n\
         d,12.346,48.12345679,-9.00000000,-2000,359999,,0,negative\n"
    );
    assert_eq!(csv, expected);
}

#[test]
fn adas_arc_r500_has_curvature_2000_on_every_point() {
    for (k, expected) in [(1.0 / 500.0, 2000), (-1.0 / 500.0, -2000)] {
        let a = [arc(k)];
        let rows = adas_rows(&input(&a, Some(CRS)), 5.0).unwrap();
        assert_eq!(rows.len(), 61);
        assert!(rows.iter().all(|r| r.curvature_1e6_per_m == expected));
        assert_eq!(rows[0].offset_m, 0.0, "offsets count from the road element's start, not station 100");
    }
}

#[test]
fn adas_heading_is_true_azimuth_east_of_the_central_meridian() {
    // Grid north 100 km east of the central meridian: true heading = γ (grid = true − γ),
    // γ ≈ Δλ sin φ (1 + Δλ² cos² φ / 3) for transverse Mercator.
    let a = [Alignment::from_chain(
        "east",
        Pose::new(600_000.0, 5_400_000.0, 0.0),
        0.0,
        &[ElementSpec::Line { length_m: 10.0 }],
    )
    .unwrap()];
    let rows = adas_rows(&input(&a, Some(CRS)), 5.0).unwrap();
    let (phi, dl) = (rows[0].lat_deg.to_radians(), (rows[0].lon_deg - 9.0).to_radians());
    let gamma_deg = (dl * phi.sin() * (1.0 + (dl * phi.cos()).powi(2) / 3.0)).to_degrees();
    assert!(gamma_deg > 1.0, "γ = {gamma_deg}°");
    assert!((rows[0].heading_1e3_deg as f64 - gamma_deg * 1e3).abs() <= 1.0, "{}", rows[0].heading_1e3_deg);
}

#[test]
fn adas_profile_gives_slope_and_elevation() {
    let mut a = north_line();
    a.profile = Some(
        Profile::new(vec![pvi(0.0, 100.0, 0.0), pvi(500.0, 110.0, 300.0), pvi(1000.0, 105.0, 0.0)]).unwrap(),
    );
    let rows = adas_rows(&input(&[a], Some(CRS)), 5.0).unwrap();
    // Station 100 on the +2 % grade: z = 102 m, slope atan(0.02) = 1.145763°.
    assert_eq!((rows[20].slope_1e3_deg, rows[20].elevation_cm), (Some(1146), Some(10200)));
    // Station 500, middle of the crest curve: z = 110 − 3·300/800, grade +0.5 %.
    assert_eq!(rows[100].elevation_cm, Some(((110.0 - 3.0 * 300.0 / 800.0) * 100.0f64).round() as i64));
    assert_eq!(rows[100].slope_1e3_deg, Some((0.005f64.atan().to_degrees() * 1e3).round() as i64));
}

#[test]
fn gdf_rows_describe_each_element() {
    let mut a = Alignment::from_chain(
        "B27, km 3",
        Pose::new(510_000.0, 5_400_000.0, 0.5),
        -50.0,
        &[
            ElementSpec::Line { length_m: 100.0 },
            ElementSpec::Clothoid { length_m: 80.0, curvature_start_per_m: 0.0, curvature_end_per_m: -0.002 },
            ElementSpec::Arc { length_m: 120.0, curvature_per_m: -0.002 },
        ],
    )
    .unwrap();
    a.elements[2].quality =
        Some(trasse_core::alignment::ElementQuality { sigma_radius_m: Some(2.5), ..Default::default() });
    let rows = gdf_rows(&input(std::slice::from_ref(&a), Some(CRS))).unwrap();
    let codes: Vec<&str> = rows.iter().map(|r| r.attribute.code.as_str()).collect();
    assert_eq!(codes, ["GT", "CU", "GT", "CS", "CE", "CP", "GT", "RA", "CU", "HD", "HD", "HD", "HD"]);
    let find = |code: &str| rows.iter().find(|r| r.attribute.code == code).unwrap();
    assert_eq!(find("RA").value, -500.0, "right turn: negative radius");
    assert_eq!(find("RA").accuracy, Some(2.5));
    // Clothoid from a tangent: A = √(R·L) = √(500·80) = 200 m (eq. 2.11).
    assert!((find("CP").value - 200.0).abs() < 1e-9);
    let ra = find("RA");
    assert_eq!((ra.pos_from_m, ra.pos_to_m, ra.rel_from, ra.rel_to), (180.0, 300.0, 0.6, 1.0));
    let hd: Vec<f64> = rows.iter().filter(|r| r.attribute.code == "HD").map(|r| r.pos_from_m).collect();
    assert_eq!(hd, [0.0, 100.0, 180.0, 300.0]);
    let crs = Crs::parse(CRS).unwrap();
    let true0 = true_heading_rad(&crs, &a.elements[0].start).unwrap().to_degrees();
    assert!((rows[9].value - true0).abs() <= 0.0005 && (true0 - 0.5f64.to_degrees()).abs() > 0.1);

    let csv = gdf_csv(&rows, trasse_core::HeightDatum::Unknown);
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], gdf::GDF_CSV_HEADER);
    assert_eq!(lines.len(), rows.len() + 1);
    assert_eq!(lines[8], "\"B27, km 3\",RA,-500.000,m,180.000,300.000,0.600000,1.000000,positive,d1,2.5");
    assert_eq!(lines[1], "\"B27, km 3\",GT,1,,0.000,100.000,0.000000,0.333333,both,d1,");
    // σκ = σR/R² = 2.5/250000 = 1e-5.
    assert!(
        lines[9].starts_with("\"B27, km 3\",CU,-0.0020000,1/m,180.000,") && lines[9].ends_with(",0.00001")
    );
}

#[test]
fn gdf_profile_rows() {
    let mut a = north_line();
    a.profile = Some(
        Profile::new(vec![pvi(0.0, 100.0, 0.0), pvi(500.0, 110.0, 300.0), pvi(1000.0, 105.0, 0.0)]).unwrap(),
    );
    let rows = gdf_rows(&input(&[a], Some(CRS))).unwrap();
    let vertical: Vec<(&str, f64, f64, f64)> = rows
        .iter()
        .filter(|r| ["SL", "SS", "SE", "EL"].contains(&r.attribute.code.as_str()))
        .map(|r| (r.attribute.code.as_str(), r.value, r.pos_from_m, r.pos_to_m))
        .collect();
    let el_mid = 108.5;
    assert_eq!(
        vertical,
        [
            ("SL", 2.0, 0.0, 350.0),
            ("EL", 100.0, 0.0, 0.0),
            ("EL", 107.0, 350.0, 350.0),
            ("SS", 2.0, 350.0, 650.0),
            ("SE", -1.0, 350.0, 650.0),
            ("EL", el_mid, 650.0, 650.0),
            ("SL", -1.0, 650.0, 1000.0),
            ("EL", 105.0, 1000.0, 1000.0),
        ]
    );
}

#[test]
fn no_crs_is_a_clear_error() {
    let a = [north_line()];
    let e = gdf_rows(&input(&a, None)).unwrap_err().to_string();
    assert!(e.contains("needs a CRS"), "{e}");
    let e = adas_rows(&input(&a, None), 5.0).unwrap_err().to_string();
    assert!(e.contains("ADAS") && e.contains("needs a CRS"), "{e}");
    assert!(adas_rows(&input(&a, Some(CRS)), 0.0).is_err());
}

#[test]
fn exports_are_atomic_and_a_failure_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let a = [north_line()];
    let ok = input(&a, Some(CRS));
    let gdf_path = dir.path().join("d1.gdf.csv");
    let adas_path = dir.path().join("d1.adas.csv");
    GdfExporter.export(&ok, &gdf_path).unwrap();
    AdasExporter::default().export(&ok, &adas_path).unwrap();
    let before = std::fs::read(&adas_path).unwrap();
    assert!(std::fs::read_to_string(&gdf_path).unwrap().starts_with(gdf::GDF_CSV_HEADER));

    // Without a CRS both fail; the earlier files stay as they were, nothing else appears.
    let bad = input(&a, None);
    assert!(GdfExporter.export(&bad, &dir.path().join("d2.gdf.csv")).is_err());
    assert!(AdasExporter::default().export(&bad, &adas_path).is_err());
    assert_eq!(std::fs::read(&adas_path).unwrap(), before);
    let mut names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(names, ["d1.adas.csv", "d1.gdf.csv"]);
}

#[test]
fn helpers() {
    assert_eq!(significant4(0.0123456), "0.01235");
    assert_eq!(significant4(2.5), "2.5");
    assert_eq!(significant4(123456.0), "123500");
    assert_eq!(csv_field("a\"b"), "\"a\"\"b\"");
    let mut a = north_line();
    a.name = " ".into();
    assert_eq!(road_element_id(2, &a), "alignment_3");
}

/// A layout of `passes` over road 0 in the given directions.
fn layout(directions: &[bool]) -> trasse_core::passes::DriveLayout {
    let pass = |forward: bool| trasse_core::passes::Pass {
        road: 0,
        epochs: (0, 1),
        forward,
        lane_offset_m: 0.0,
        lane_offset_sigma_m: f64::NAN,
        station_m: (100.0, 400.0),
        time_s: (f64::NAN, f64::NAN),
    };
    trasse_core::passes::DriveLayout {
        passes: directions.iter().map(|&f| pass(f)).collect(),
        connectors: vec![],
    }
}

/// An R 500 m left arc climbing at 2 %.
fn climbing_arc() -> Alignment {
    let mut a = arc(1.0 / 500.0);
    a.profile = Some(Profile::new(vec![pvi(100.0, 200.0, 0.0), pvi(400.0, 206.0, 0.0)]).unwrap());
    a
}

#[test]
fn a_road_driven_both_ways_gets_its_directed_values_for_each_direction() {
    let a = [climbing_arc()];
    let there_and_back = layout(&[true, false]);
    let mut both = input(&a, Some(CRS));
    both.layout = Some(&there_and_back);
    let rows = gdf_rows(&both).unwrap();
    let of = |code: &str, d: Direction| -> Vec<f64> {
        rows.iter().filter(|r| r.attribute.code == code && r.direction == d).map(|r| r.value).collect()
    };
    assert_eq!(of("RA", Direction::Positive), [500.0]);
    assert_eq!(of("RA", Direction::Negative), [-500.0], "a left arc is a right one driven back");
    assert_eq!(of("CU", Direction::Negative), [-0.002]);
    assert_eq!(of("SL", Direction::Positive), [2.0]);
    assert_eq!(of("SL", Direction::Negative), [-2.0], "uphill one way is downhill the other");
    let (hd_pos, hd_neg) = (of("HD", Direction::Positive), of("HD", Direction::Negative));
    assert_eq!(hd_pos.len(), 2);
    for (p, n) in hd_pos.iter().zip(&hd_neg) {
        assert!(((n - p).rem_euclid(360.0) - 180.0).abs() < 1.5e-3, "heading {p} one way, {n} the other");
    }
    // Values that do not depend on the direction are written once, as `both`.
    assert_eq!(of("GT", Direction::Both), [2.0]);
    assert_eq!(of("EL", Direction::Both), [200.0, 206.0]);
    assert!(of("GT", Direction::Positive).is_empty() && of("GT", Direction::Negative).is_empty());
    // The σ of a radius is the same in both directions; positions stay from the start.
    let ra: Vec<&GdfRow> = rows.iter().filter(|r| r.attribute.code == "RA").collect();
    assert_eq!((ra[0].pos_from_m, ra[0].pos_to_m), (ra[1].pos_from_m, ra[1].pos_to_m));
    let csv = gdf_csv(&rows, trasse_core::HeightDatum::Unknown);
    assert!(csv.contains("\narc,RA,-500.000,m,0.000,300.000,0.000000,1.000000,negative,d1,\n"), "{csv}");
    assert!(csv.contains("\narc,GT,2,,0.000,300.000,0.000000,1.000000,both,d1,\n"), "{csv}");

    let points = adas_rows(&both, 5.0).unwrap();
    assert_eq!(points.len(), 2 * 61, "each shape point once per direction");
    let (pos, neg): (Vec<&AdasRow>, Vec<&AdasRow>) =
        points.iter().partition(|r| r.direction == Direction::Positive);
    for (p, n) in pos.iter().zip(&neg) {
        assert_eq!(
            (p.offset_m, p.lat_deg, p.lon_deg, p.elevation_cm),
            (n.offset_m, n.lat_deg, n.lon_deg, n.elevation_cm)
        );
        assert_eq!((p.curvature_1e6_per_m, n.curvature_1e6_per_m), (2000, -2000));
        assert_eq!(n.slope_1e3_deg, p.slope_1e3_deg.map(|s| -s));
        assert_eq!((n.heading_1e3_deg - p.heading_1e3_deg).rem_euclid(360_000), 180_000);
    }
    assert!(adas_csv(&points, trasse_core::HeightDatum::Unknown)
        .lines()
        .last()
        .unwrap()
        .ends_with(",negative"));
}

#[test]
fn a_road_driven_one_way_gets_that_direction_alone() {
    let a = [climbing_arc()];
    let once = input(&a, Some(CRS));
    let forward_twice = layout(&[true, true]);
    let back_only = layout(&[false]);
    let directions = |l: Option<&trasse_core::passes::DriveLayout>| {
        let input = ExportInput { layout: l, ..input(&a, Some(CRS)) };
        let mut d: Vec<Direction> = gdf_rows(&input).unwrap().iter().map(|r| r.direction).collect();
        d.dedup();
        d.sort_by_key(|d| d.as_str());
        d.dedup();
        let points: Vec<Direction> = adas_rows(&input, 5.0).unwrap().iter().map(|r| r.direction).collect();
        (d, points.len(), points[0])
    };
    assert_eq!(
        directions(once.layout),
        (vec![Direction::Both, Direction::Positive], 61, Direction::Positive)
    );
    assert_eq!(
        directions(Some(&forward_twice)),
        (vec![Direction::Both, Direction::Positive], 61, Direction::Positive)
    );
    assert_eq!(
        directions(Some(&back_only)),
        (vec![Direction::Both, Direction::Negative], 61, Direction::Negative)
    );
    let back = ExportInput { layout: Some(&back_only), ..input(&a, Some(CRS)) };
    assert_eq!(gdf_rows(&back).unwrap().iter().find(|r| r.attribute.code == "RA").unwrap().value, -500.0);
}
