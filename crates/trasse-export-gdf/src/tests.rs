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
    };
    let csv = adas_csv(
        &[row("a", Some(-12), Some(25_000)), row("b,c", None, None), row("d", None, Some(0))],
        trasse_core::HeightDatum::Unknown,
    );
    let expected = format!(
        "{ADAS_CSV_HEADER}\n\
         a,12.346,48.12345679,-9.00000000,-2000,359999,-12,25000\n\
         \"b,c\",12.346,48.12345679,-9.00000000,-2000,359999,,\n\
         d,12.346,48.12345679,-9.00000000,-2000,359999,,0\n"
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
