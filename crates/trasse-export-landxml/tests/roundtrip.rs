//! Write → read gives the same model: property test over random G1 chains, plus
//! quality, profile, CRS and the inflection-clothoid split; the written XML passes
//! the official XSD.

mod common;

use common::{assert_same, xmllint};
use proptest::prelude::*;
use trasse_core::alignment::{ElementQuality, ElementSpec};
use trasse_core::registry::{ExportInput, Exporter};
use trasse_core::{Alignment, Pose, Profile, Pvi};
use trasse_export_landxml::{read_file, read_str, to_string, LandXmlExporter, WriteOptions};

fn options() -> WriteOptions {
    WriteOptions { unix_time_s: Some(1_700_000_000), ..Default::default() }
}

/// A curvature of road-like magnitude (R between 30 m and 5 km) with a random sign.
fn curvature() -> impl Strategy<Value = f64> {
    (1.0 / 5000.0..1.0 / 30.0f64, any::<bool>()).prop_map(|(k, left)| if left { k } else { -k })
}

/// One element spec; arcs may turn up to 1.9π (then without a PI), clothoids do not
/// change the sign of their curvature (LandXML needs one `rot`).
fn spec() -> impl Strategy<Value = ElementSpec> {
    prop_oneof![
        (1.0..800.0f64).prop_map(|length_m| ElementSpec::Line { length_m }),
        (curvature(), 0.001..1.9f64).prop_map(|(k, turns_pi)| ElementSpec::Arc {
            length_m: turns_pi * std::f64::consts::PI / k.abs(),
            curvature_per_m: k,
        }),
        (curvature(), 0.0..1.0f64, 1.0..300.0f64, 0..3u8).prop_map(|(k, frac, length_m, shape)| {
            let (k0, k1) = match shape {
                0 => (0.0, k),
                1 => (k, 0.0),
                _ => (k, k * (0.05 + 0.9 * frac)),
            };
            ElementSpec::Clothoid { length_m, curvature_start_per_m: k0, curvature_end_per_m: k1 }
        }),
    ]
}

fn alignment() -> impl Strategy<Value = Alignment> {
    (
        -1e5..1e6f64,
        -1e5..7e6f64,
        0.0..std::f64::consts::TAU,
        -2000.0..2000.0f64,
        prop::collection::vec(spec(), 1..8),
        prop::option::of(0.001..0.5f64),
    )
        .prop_map(|(e, n, h, sta, specs, sigma)| {
            let mut a = Alignment::from_chain("random", Pose::new(e, n, h), sta, &specs).unwrap();
            if let Some(s) = sigma {
                for (i, el) in a.elements.iter_mut().enumerate() {
                    el.quality = Some(ElementQuality {
                        sigma_position_m: Some(s),
                        residual_rms_m: Some(s / 3.0),
                        points: Some(i as u64 * 10),
                        ..Default::default()
                    });
                }
            }
            a
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]
    #[test]
    fn write_then_read_gives_the_same_model(a in alignment()) {
        let text = to_string(std::slice::from_ref(&a), &options()).unwrap();
        let back = read_str(&text).unwrap();
        prop_assert_eq!(back.len(), 1);
        assert_same(&a, &back[0], 1e-6, 1e-12);
        for (x, y) in a.elements.iter().zip(&back[0].elements) {
            prop_assert_eq!(&x.quality, &y.quality);
        }
    }
}

fn sample_alignment() -> Alignment {
    let k = 1.0 / 450.0;
    let specs = [
        ElementSpec::Line { length_m: 120.0 },
        ElementSpec::Clothoid { length_m: 60.0, curvature_start_per_m: 0.0, curvature_end_per_m: k },
        ElementSpec::Arc { length_m: 200.0, curvature_per_m: k },
        ElementSpec::Clothoid { length_m: 60.0, curvature_start_per_m: k, curvature_end_per_m: 0.0 },
        ElementSpec::Line { length_m: 80.0 },
    ];
    let mut a =
        Alignment::from_chain("B27 km 3", Pose::new(513_223.5, 5_403_015.5, 1.2), -50.0, &specs).unwrap();
    a.crs = Some("EPSG:25832".into());
    a.profile = Some(
        Profile::new(vec![
            Pvi { station_m: -50.0, elevation_m: 312.0, curve_length_m: 0.0, sigma_elevation_m: None },
            Pvi { station_m: 200.0, elevation_m: 317.0, curve_length_m: 120.0, sigma_elevation_m: None },
            Pvi { station_m: 470.0, elevation_m: 314.3, curve_length_m: 0.0, sigma_elevation_m: None },
        ])
        .unwrap(),
    );
    a.elements[2].quality = Some(ElementQuality {
        sigma_radius_m: Some(3.5),
        sigma_length_m: Some(0.8),
        sigma_position_m: Some(0.05),
        residual_rms_m: Some(0.021),
        points: Some(200),
        design_check: Some("ok".into()),
    });
    a
}

#[test]
fn exporter_writes_valid_landxml_with_crs_profile_and_quality() {
    let a = sample_alignment();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("drive7.xml");
    let exporter = LandXmlExporter;
    assert_eq!((exporter.name(), exporter.extension()), ("landxml", "xml"));
    let input = ExportInput {
        drive_id: "drive7",
        alignments: std::slice::from_ref(&a),
        trajectory: None,
        curvature: &[],
        crs: Some("EPSG:25832"),
        drive: None,
        layout: None,
    };
    exporter.export(&input, &path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    for needle in [
        "<CoordinateSystem name=\"EPSG:25832\" epsgCode=\"25832\" verticalDatum=\"unknown: heights as the input gave them\"/>",
        "<Alignments name=\"drive7\">",
        "angularUnit=\"decimal degrees\" directionUnit=\"decimal degrees\"",
        "radiusStart=\"INF\" radiusEnd=\"450\"",
        "\" code=\"trasseQuality\">",
        "<Feature name=\"fit quality of the recovered element: sigmaRadius_m = 1-sigma standard deviation of the radius",
        "<Property label=\"designCheck\" value=\"ok\"/>",
        "<ParaCurve length=\"120\">200 317</ParaCurve>",
        "<Start>5403015.5 513223.5</Start>",
    ] {
        assert!(text.contains(needle), "missing {needle} in\n{text}");
    }
    if let Some(r) = xmllint(&path) {
        r.unwrap();
    }
    let back = read_file(&path).unwrap();
    assert_same(&a, &back[0], 1e-6, 1e-12);
    assert_eq!(back[0].crs.as_deref(), Some("EPSG:25832"));
    assert_eq!(back[0].profile, a.profile);
    assert_eq!(back[0].elements[2].quality, a.elements[2].quality);
    // The datum of the profile's elevations is named.
    let options = WriteOptions { height_datum: trasse_core::HeightDatum::Orthometric, ..options() };
    let ortho = to_string(std::slice::from_ref(&a), &options).unwrap();
    assert!(ortho.contains("verticalDatum=\"orthometric: geoid of the GNSS receiver"), "{ortho}");
    // Only the final file is left in the directory (atomic write).
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn directions_follow_the_xsd() {
    // Heading due east (azimuth 90°) is 270° counter-clockwise from north.
    let a = Alignment::from_chain(
        "east",
        Pose::new(0.0, 0.0, std::f64::consts::FRAC_PI_2),
        0.0,
        &[ElementSpec::Line { length_m: 10.0 }],
    )
    .unwrap();
    let text = to_string(&[a], &options()).unwrap();
    assert!(text.contains("<Line dir=\"270\" length=\"10\" staStart=\"0\">"), "{text}");
    assert!(
        text.contains("<Start>0 0</Start>")
            && text.contains("<End>0.0000000000000006123233995736766 10</End>"),
        "{text}"
    );
}

#[test]
fn inflection_clothoid_is_split_into_two_spirals() {
    let spec = [ElementSpec::Clothoid {
        length_m: 100.0,
        curvature_start_per_m: -1.0 / 400.0,
        curvature_end_per_m: 1.0 / 600.0,
    }];
    let a = Alignment::from_chain("s", Pose::new(100.0, 200.0, 0.3), 10.0, &spec).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.xml");
    trasse_export_landxml::write_file(&path, std::slice::from_ref(&a), &options()).unwrap();
    if let Some(r) = xmllint(&path) {
        r.unwrap();
    }
    let b = &read_file(&path).unwrap()[0];
    assert_eq!(b.elements.len(), 2);
    // κ = 0 after 100·(1/400)/(1/400 + 1/600) = 60 m.
    assert!((b.elements[0].length_m - 60.0).abs() < 1e-9 && b.elements[0].curvature_end_per_m == 0.0);
    for s in [10.0, 40.0, 69.9, 70.1, 110.0] {
        assert!(a.pose_at(s).distance_to(&b.pose_at(s)) < 1e-6, "station {s}");
        assert!((a.curvature_at(s) - b.curvature_at(s)).abs() < 1e-12);
    }
}

#[test]
fn several_alignments_get_unique_names() {
    let a = sample_alignment();
    let text = to_string(&[a.clone(), a], &options()).unwrap();
    let back = read_str(&text).unwrap();
    let names: Vec<&str> = back.iter().map(|a| a.name.as_str()).collect();
    assert_eq!(names, ["B27 km 3", "B27 km 3-2"]);
}

#[test]
fn nothing_to_write_is_an_error_and_leaves_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("empty.xml");
    assert!(trasse_export_landxml::write_file(&path, &[], &options()).is_err());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}
