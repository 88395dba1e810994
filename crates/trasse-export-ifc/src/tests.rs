use super::*;
use std::path::PathBuf;
use trasse_core::alignment::ElementSpec;
use trasse_core::{Alignment, Pose, Profile, Pvi};

fn shared(rel: &str) -> Option<PathBuf> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared").join(rel);
    if p.exists() {
        Some(p)
    } else {
        println!("skipping: {} not found (no ../shared next to the repository)", p.display());
        None
    }
}

fn pvi(station_m: f64, elevation_m: f64, curve_length_m: f64) -> Pvi {
    Pvi { station_m, elevation_m, curve_length_m, sigma_elevation_m: None }
}

/// Line, clothoid into a right arc, a reverse clothoid through κ = 0 into a left arc,
/// clothoid out, line; with a crest and a sag.
fn sample_alignment() -> Alignment {
    use ElementSpec::*;
    let specs = [
        Line { length_m: 120.0 },
        Clothoid { length_m: 80.0, curvature_start_per_m: 0.0, curvature_end_per_m: -1.0 / 400.0 },
        Arc { length_m: 150.0, curvature_per_m: -1.0 / 400.0 },
        Clothoid { length_m: 90.0, curvature_start_per_m: -1.0 / 400.0, curvature_end_per_m: 1.0 / 250.0 },
        Arc { length_m: 60.0, curvature_per_m: 1.0 / 250.0 },
        Clothoid { length_m: 50.0, curvature_start_per_m: 1.0 / 250.0, curvature_end_per_m: 0.0 },
        Line { length_m: 75.5 },
    ];
    let mut a =
        Alignment::from_chain("A1 'Süd'", Pose::new(513_123.25, 5_403_456.5, 1.1), 1000.0, &specs).unwrap();
    a.crs = Some("EPSG:25832".into());
    a.elements[2].quality = Some(trasse_core::alignment::ElementQuality {
        sigma_radius_m: Some(1.25),
        sigma_length_m: Some(0.5),
        residual_rms_m: Some(0.012),
        points: Some(42),
        design_check: Some("A < R/3 (RAS-L)".into()),
        ..Default::default()
    });
    a.profile = Some(
        Profile::new(vec![
            pvi(1000.0, 250.0, 0.0),
            pvi(1200.0, 254.0, 120.0),
            pvi(1400.0, 251.0, 100.0),
            pvi(1625.5, 255.0, 0.0),
        ])
        .unwrap(),
    );
    a
}

/// Largest horizontal distance, heading difference and elevation difference between
/// two alignments at every metre of the first one's stations.
fn max_differences(a: &Alignment, b: &Alignment) -> (f64, f64, f64) {
    let (mut d, mut h, mut z) = (0.0f64, 0.0f64, 0.0f64);
    for s in a.sample(1.0) {
        let p = b.pose_at(s.station_m);
        d = d.max(p.distance_to(&s.pose));
        h = h.max(trasse_core::angle::wrap_pi(p.heading_rad - s.pose.heading_rad).abs());
        if let (Some(pa), Some(pb)) = (&a.profile, &b.profile) {
            z = z.max((pa.evaluate(s.station_m).0 - pb.evaluate(s.station_m).0).abs());
        }
    }
    (d, h, z)
}

#[test]
fn writes_and_reads_back_the_same_alignment() {
    let a = sample_alignment();
    let options =
        WriteOptions { unix_time_s: Some(0), project_name: Some("drive-1".into()), ..Default::default() };
    let text = to_string(std::slice::from_ref(&a), &options).unwrap();
    assert!(text.starts_with("ISO-10303-21;\nHEADER;"));
    assert!(text.contains("FILE_SCHEMA(('IFC4X3_ADD2'));"));
    assert!(text.contains("IFCPROJECTEDCRS('EPSG:25832'"));
    assert!(
        text.contains("IFCMAPCONVERSION(#") && text.contains(",513000.,5403000.,0.,1.,0.,1.);"),
        "{text}"
    );
    for ty in [
        "IFCCLOTHOID(",
        "IFCCIRCLE(",
        "IFCLINE(",
        "IFCGRADIENTCURVE(",
        "IFCPOLYNOMIALCURVE(",
        ".PARABOLICARC.",
    ] {
        assert!(text.contains(ty), "{ty} missing");
    }
    // The same input gives the same bytes (GlobalIds are derived, the time is given).
    assert_eq!(text, to_string(std::slice::from_ref(&a), &options).unwrap());

    let (back, report) = read_str_with_report(&text, None).unwrap();
    assert!(report.warnings.is_empty(), "{:?}", report.warnings);
    assert_eq!(report.crs.as_deref(), Some("EPSG:25832"));
    assert_eq!(back.len(), 1);
    let b = &back[0];
    assert_eq!(b.name, a.name);
    assert_eq!(b.crs, a.crs);
    assert_eq!(b.sta_start_m, 1000.0);
    assert_eq!(b.elements.len(), a.elements.len());
    for (x, y) in a.elements.iter().zip(&b.elements) {
        assert_eq!(x.kind, y.kind);
        assert!((x.length_m - y.length_m).abs() < 1e-9);
        assert!((x.curvature_start_per_m - y.curvature_start_per_m).abs() < 1e-12);
        assert!((x.curvature_end_per_m - y.curvature_end_per_m).abs() < 1e-12);
        assert_eq!(x.quality, y.quality, "fit quality read back from the trasse_Quality set");
    }
    assert!(
        text.contains("IFCPROPERTYSET(")
            && text.contains("'trasse_Quality'")
            && text.contains("IFCCOUNTMEASURE(42)")
    );
    let (d, h, z) = max_differences(&a, b);
    assert!(d < 1e-6 && h < 1e-9 && z < 1e-9, "offset {d} m, heading {h} rad, elevation {z} m");
    let (pa, pb) = (a.profile.as_ref().unwrap(), b.profile.as_ref().unwrap());
    assert_eq!(pa.pvis.len(), pb.pvis.len());
    for (x, y) in pa.pvis.iter().zip(&pb.pvis) {
        assert!((x.station_m - y.station_m).abs() < 1e-9 && (x.elevation_m - y.elevation_m).abs() < 1e-9);
        assert!((x.curve_length_m - y.curve_length_m).abs() < 1e-9);
    }
}

#[test]
fn local_frame_without_crs_has_no_map_conversion() {
    let mut a = sample_alignment();
    a.crs = None;
    a.profile = None;
    let text =
        to_string(std::slice::from_ref(&a), &WriteOptions { unix_time_s: Some(0), ..Default::default() })
            .unwrap();
    assert!(!text.contains("IFCMAPCONVERSION") && !text.contains("IFCGRADIENTCURVE"));
    assert!(text.contains("'Axis','Curve2D'") && !text.contains("'FootPrint'"));
    let (back, _) = read_str_with_report(&text, None).unwrap();
    assert_eq!(back[0].crs, None);
    assert!(back[0].profile.is_none());
    let (d, _, _) = max_differences(&a, &back[0]);
    assert!(d < 1e-6, "{d}");
}

#[test]
fn exporter_writes_atomically_and_names_itself() {
    let a = sample_alignment();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("d.ifc");
    let input = ExportInput {
        drive_id: "d",
        alignments: std::slice::from_ref(&a),
        trajectory: None,
        curvature: &[],
        crs: None,
        drive: None,
        layout: None,
    };
    IfcExporter.export(&input, &path).unwrap();
    let back = read_file(&path).unwrap();
    assert_eq!(back[0].crs.as_deref(), Some("EPSG:25832"));
    assert_eq!((IfcExporter.name(), IfcExporter.extension()), ("ifc", "ifc"));
    let empty = ExportInput { alignments: &[], ..input };
    let e = IfcExporter.export(&empty, &dir.path().join("e.ifc")).unwrap_err().to_string();
    assert!(e.contains("no alignment"), "{e}");
    assert!(!dir.path().join("e.ifc").exists());
}

#[test]
fn projected_crs_names_the_vertical_datum_of_the_heights() {
    use trasse_core::HeightDatum::*;
    let a = sample_alignment();
    for (datum, written) in [
        (OrthometricEgm96, "'EGM96 geoid'"),
        (Orthometric, "'geoid of the GNSS receiver'"),
        (Ellipsoidal, "'WGS 84 ellipsoid'"),
        (Unknown, "$"),
    ] {
        let options = WriteOptions { unix_time_s: Some(0), height_datum: datum, ..Default::default() };
        let text = to_string(std::slice::from_ref(&a), &options).unwrap();
        let crs = text.lines().find(|l| l.contains("=IFCPROJECTEDCRS(")).unwrap();
        assert!(crs.contains(&format!("('EPSG:25832',$,$,{written},$,$,#")), "{datum:?}: {crs}");
    }
    // The exporter takes it from the trajectory.
    let traj =
        trasse_core::Trajectory { crs: None, gps_week: None, height_datum: OrthometricEgm96, epochs: vec![] };
    let input = ExportInput {
        drive_id: "d",
        alignments: std::slice::from_ref(&a),
        trajectory: Some(&traj),
        curvature: &[],
        crs: None,
        drive: None,
        layout: None,
    };
    let dir = tempfile::tempdir().unwrap();
    IfcExporter.export(&input, &dir.path().join("d.ifc")).unwrap();
    assert!(std::fs::read_to_string(dir.path().join("d.ifc")).unwrap().contains(",$,$,'EGM96 geoid',"));
}

#[test]
fn header_names_the_drive_file_not_the_staged_path() {
    let a = sample_alignment();
    let dir = tempfile::tempdir().unwrap();
    for (id, expected) in [("A9-north", "A9-north.ifc"), ("a/b", "a_b-")] {
        // The pipeline writes to a hidden staged temporary and renames it afterwards.
        let staged = dir.path().join(".x.ifc.123.staged");
        let input = ExportInput {
            drive_id: id,
            alignments: std::slice::from_ref(&a),
            trajectory: None,
            curvature: &[],
            crs: None,
            drive: None,
            layout: None,
        };
        IfcExporter.export(&input, &staged).unwrap();
        let text = std::fs::read_to_string(&staged).unwrap();
        let header = text.lines().find(|l| l.starts_with("FILE_NAME(")).unwrap();
        let name = format!("{}.ifc", trasse_core::naming::file_stem(id));
        assert!(name.starts_with(expected), "{name}");
        assert!(header.starts_with(&format!("FILE_NAME('{name}',")), "{header}");
        assert!(!header.contains("staged") && !header.contains("123"), "{header}");
    }
    // Without a name (library use) the header's name is empty, whatever the path.
    let path = dir.path().join(".y.ifc.456.staged");
    write_file(&path, &[a], &WriteOptions { unix_time_s: Some(0), ..Default::default() }).unwrap();
    assert!(std::fs::read_to_string(&path).unwrap().contains("\nFILE_NAME('',"));
}

#[test]
fn bad_files_name_the_line_and_entity() {
    let good = to_string(&[sample_alignment()], &WriteOptions { unix_time_s: Some(0), ..Default::default() })
        .unwrap();
    let path = std::path::Path::new("bad.ifc");
    // A segment type trasse does not model.
    let bad = good.replacen(".CLOTHOID.", ".BLOSSCURVE.", 1);
    let line = bad.lines().position(|l| l.contains(".BLOSSCURVE.")).unwrap() + 1;
    let e = read_str_with_report(&bad, Some(path)).unwrap_err().to_string();
    assert!(e.starts_with(&format!("bad.ifc:{line}: expected #")), "{e}");
    assert!(
        e.contains("IFCALIGNMENTHORIZONTALSEGMENT: PredefinedType LINE") && e.contains(".BLOSSCURVE."),
        "{e}"
    );
    // A dangling reference.
    let bad = good.replacen("IFCALIGNMENTSEGMENT('", "IFCALIGNMENTSEGMENT_X('", 1);
    let e = read_str_with_report(&bad, Some(path)).unwrap_err().to_string();
    assert!(
        e.contains("an instance of IFCALIGNMENTSEGMENT") && e.contains("found IFCALIGNMENTSEGMENT_X"),
        "{e}"
    );
    // A syntax error.
    let bad = good.replacen("IFCCLOTHOID(#", "IFCCLOTHOID(##", 1);
    let line = bad.lines().position(|l| l.contains("##")).unwrap() + 1;
    let e = read_str_with_report(&bad, Some(path)).unwrap_err().to_string();
    assert!(e.starts_with(&format!("bad.ifc:{line}: expected an instance number")), "{e}");
    // Not IFC 4.3.
    let bad = good.replacen("IFC4X3_ADD2", "IFC2X3", 1);
    let e = read_str_with_report(&bad, Some(path)).unwrap_err().to_string();
    assert!(e.contains("an IFC 4.3 file") && e.contains("found IFC2X3"), "{e}");
    // A negative length.
    let bad = good.replacen(",120.,$,.LINE.)", ",-120.,$,.LINE.)", 1);
    let e = read_str_with_report(&bad, Some(path)).unwrap_err().to_string();
    assert!(e.contains("a valid segment") && e.contains("length must be > 0"), "{e}");
}

#[test]
fn reads_the_buildingsmart_clothoid_test_file() {
    let Some(path) = shared("data/real/ifc/Clothoid_100.0_inf_300_1_Meter.ifc") else { return };
    let (a, report) = read_file_with_report(&path).unwrap();
    assert_eq!(report.schema.as_deref(), Some("IFC4X3"));
    assert_eq!(a.len(), 1);
    let e = &a[0].elements[0];
    assert_eq!(
        (a[0].name.as_str(), e.kind, a[0].elements.len()),
        ("Spor", trasse_core::ElementKind::Clothoid, 1)
    );
    // From a tangent along +x (azimuth 90°) to R 300 left over 100 m: A² = R·L.
    assert_eq!((e.length_m, e.curvature_start_per_m), (100.0, 0.0));
    assert!((e.curvature_end_per_m - 1.0 / 300.0).abs() < 1e-15);
    assert!((e.start.heading_rad - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    assert!((e.clothoid_parameter_m().unwrap() - 30_000f64.sqrt()).abs() < 1e-9);
    // Clothoid series with τ = L²/(2A²): x = L(1 − τ²/10 + τ⁴/216), y = L(τ/3 − τ³/42 + τ⁵/1320).
    let end = e.end();
    let (l, t) = (100.0f64, 100.0f64 * 100.0 / 60_000.0);
    let x = l * (1.0 - t.powi(2) / 10.0 + t.powi(4) / 216.0);
    let y = l * (t / 3.0 - t.powi(3) / 42.0 + t.powi(5) / 1320.0);
    assert!((end.easting_m - x).abs() < 1e-6 && (end.northing_m - y).abs() < 1e-6, "{end:?} vs ({x}, {y})");
}

#[test]
fn reads_oda_bc001_like_the_landxml_design_and_round_trips_it() {
    let (Some(ifc), Some(xml)) = (
        shared("data/real/ifc/BC001_AL01_OpenDesignAlliance.ifc"),
        shared("data/real/landxml/BC001_Alignment.xml"),
    ) else {
        return;
    };
    let (from_ifc, report) = read_file_with_report(&ifc).unwrap();
    let from_xml = trasse_export_landxml::read_file(&xml).unwrap();
    assert_eq!(from_ifc.len(), 11, "{:?}", report.warnings);
    for a in &from_ifc {
        let x =
            from_xml.iter().find(|x| x.name == a.name).unwrap_or_else(|| panic!("{} not in LandXML", a.name));
        assert_eq!(a.elements.len(), x.elements.len(), "{}", a.name);
        // ODA's IFC has no stationing: distances start at 0 where the LandXML has staStart.
        let shifted = Alignment { sta_start_m: x.sta_start_m, ..a.clone() };
        let (d, _, _) = max_differences(x, &shifted);
        assert!(d < 1e-3, "{}: {d} m from the LandXML design", a.name);
    }
    // BC001 read from LandXML, written as IFC and read back: the same to the micrometre.
    let text = to_string(&from_xml, &WriteOptions { unix_time_s: Some(0), ..Default::default() }).unwrap();
    let back = read_str_with_report(&text, None).unwrap().0;
    assert_eq!(back.len(), from_xml.len());
    for (x, b) in from_xml.iter().zip(&back) {
        let (d, h, z) = max_differences(x, b);
        assert!(d < 1e-6 && h < 1e-9 && z < 1e-6, "{}: {d} m, {h} rad, {z} m", x.name);
        assert_eq!(x.profile.is_some(), b.profile.is_some());
    }
}

#[test]
fn thesis_track_round_trips() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/tracks/thesis-ch5.toml");
    let track = trasse_sim::load_track(&path).unwrap();
    let mut a = track.alignment.clone();
    a.crs = Some(track.crs.clone());
    a.profile = Some(track.profile.clone());
    let text =
        to_string(std::slice::from_ref(&a), &WriteOptions { unix_time_s: Some(0), ..Default::default() })
            .unwrap();
    let b = &read_str_with_report(&text, None).unwrap().0[0];
    let (d, h, z) = max_differences(&a, b);
    assert!(d < 1e-6 && h < 1e-9 && z < 1e-6, "{d} m, {h} rad, {z} m");
    assert_eq!(b.elements.len(), 13);
}

#[test]
fn reads_millimetres_degrees_and_a_rotated_map_conversion() {
    // Hand-written: mm and degrees; local x axis rotated 90° (to grid north), scale 1,
    // origin at (500000, 5400000). A 100 m line at 30° from local +x, a left arc R 200 m.
    let text = "ISO-10303-21;\nHEADER;\nFILE_SCHEMA(('IFC4X3_ADD2'));\nENDSEC;\nDATA;\n\
        #1=IFCSIUNIT(*,.LENGTHUNIT.,.MILLI.,.METRE.);\n\
        #2=IFCSIUNIT(*,.PLANEANGLEUNIT.,$,.RADIAN.);\n\
        #3=IFCMEASUREWITHUNIT(IFCPLANEANGLEMEASURE(0.017453292519943295),#2);\n\
        #4=IFCCONVERSIONBASEDUNIT(#9,.PLANEANGLEUNIT.,'degree',#3);\n\
        #5=IFCUNITASSIGNMENT((#1,#4));\n\
        #6=IFCPROJECTEDCRS('EPSG:25833',$,$,$,$,$,$);\n\
        #7=IFCMAPCONVERSION(#8,#6,500000.,5400000.,100.,0.,1.,1.);\n\
        #10=IFCALIGNMENT('0000000000000000000001',$,'R',$,$,$,$,$);\n\
        #11=IFCALIGNMENTHORIZONTAL('0000000000000000000002',$,$,$,$,$,$);\n\
        #12=IFCRELNESTS('0000000000000000000003',$,$,$,#10,(#11));\n\
        #13=IFCCARTESIANPOINT((0.,0.));\n\
        #14=IFCALIGNMENTHORIZONTALSEGMENT($,$,#13,30.,0.,0.,100000.,$,.LINE.);\n\
        #15=IFCALIGNMENTSEGMENT('0000000000000000000004',$,$,$,$,$,$,#14);\n\
        #16=IFCCARTESIANPOINT((86602.54037844386,50000.));\n\
        /* a comment */\n\
        #17=IFCALIGNMENTHORIZONTALSEGMENT($,$,#16,30.,200000.,200000.,50000.,$,.CIRCULARARC.);\n\
        #18=IFCALIGNMENTSEGMENT('0000000000000000000005',$,$,$,$,$,$,#17);\n\
        #19=IFCRELNESTS('0000000000000000000006',$,$,$,#11,(#15,#18));\n\
        ENDSEC;\nEND-ISO-10303-21;\n";
    let (a, report) = read_str_with_report(text, None).unwrap();
    assert_eq!(report.crs.as_deref(), Some("EPSG:25833"));
    let a = &a[0];
    assert_eq!((a.elements.len(), a.sta_start_m), (2, 0.0));
    let (l, arc) = (&a.elements[0], &a.elements[1]);
    // Local +x is grid north, so 30° from it is 120° from grid east: azimuth 330°.
    assert_eq!((l.start.easting_m, l.start.northing_m), (500_000.0, 5_400_000.0));
    assert!(
        (l.start.heading_rad - 330f64.to_radians()).abs() < 1e-12,
        "{}",
        l.start.heading_rad.to_degrees()
    );
    assert!((l.length_m - 100.0).abs() < 1e-12);
    assert!(
        (arc.start.northing_m - 5_400_086.602_540_378).abs() < 1e-6
            && (arc.start.easting_m - 499_950.0).abs() < 1e-6
    );
    assert!((arc.curvature_start_per_m - 1.0 / 200.0).abs() < 1e-15 && (arc.length_m - 50.0).abs() < 1e-12);
    let (d, _) = a.continuity_defects();
    assert!(d < 1e-9, "{d}");
}

#[test]
fn damaged_files_give_errors_not_panics() {
    let good = to_string(&[sample_alignment()], &WriteOptions { unix_time_s: Some(0), ..Default::default() })
        .unwrap();
    let bytes = good.as_bytes();
    // Every truncation (every 3rd byte) and a bad byte at every 5th position: an error
    // or a (possibly smaller) model, never a panic.
    for n in (0..bytes.len()).step_by(3) {
        let _ = read_str_with_report(&String::from_utf8_lossy(&bytes[..n]), None);
    }
    let bad_bytes = [b'#', b'(', b')', b',', b'\'', b'$', b'9', b'\\', b'.', 0xC3];
    for (k, bad) in (0..bytes.len()).step_by(5).zip(bad_bytes.iter().copied().cycle()) {
        let mut b = bytes.to_vec();
        b[k] = bad;
        let _ = read_str_with_report(&String::from_utf8_lossy(&b), None);
    }
    // A truncated file is an error naming the line where it stops.
    let e = read_str_with_report(&good[..good.len() / 2], Some(std::path::Path::new("cut.ifc"))).unwrap_err();
    assert!(e.to_string().starts_with("cut.ifc:"), "{e}");
}

#[test]
fn unwritable_models_are_refused_before_any_inf_or_nan() {
    let options = WriteOptions { unix_time_s: Some(0), ..Default::default() };
    let refused = |edit: &dyn Fn(&mut Alignment)| {
        let mut a = sample_alignment();
        edit(&mut a);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("x.ifc");
        let e = write_file(&path, &[a], &options).unwrap_err().to_string();
        assert!(!path.exists(), "{e}");
        e
    };
    // Zero and negative lengths (the old local check let them through: NaN clothoid
    // constants, zero-length arcs).
    let e = refused(&|a| a.elements[1].length_m = 0.0);
    assert!(e.contains("element 2") && e.contains("non-positive length"), "{e}");
    let e = refused(&|a| a.elements[0].length_m = -5.0);
    assert!(e.contains("element 1") && e.contains("non-positive length"), "{e}");
    let e = refused(&|a| a.elements[3].curvature_end_per_m = f64::NAN);
    assert!(e.contains("element 4") && e.contains("non-finite"), "{e}");
    // κ = 0 arc: an IfcCircle of radius inf.
    let e = refused(&|a| {
        a.elements[2].curvature_start_per_m = 0.0;
        a.elements[2].curvature_end_per_m = 0.0;
    });
    assert!(e.contains("\"A1 'Süd'\" element 3") && e.contains("arc of curvature 0"), "{e}");
    // Clothoid with constant curvature: IfcClothoid constant inf, start NaN.
    let e = refused(&|a| a.elements[1].curvature_end_per_m = 0.0);
    assert!(e.contains("element 2") && e.contains("curvature does not change"), "{e}");
    // A profile edited past its checks (two PVIs at one station: an infinite grade).
    let e = refused(&|a| a.profile.as_mut().unwrap().pvis[1].station_m = 1000.0);
    assert!(e.contains("PVI 2 is not after PVI 1"), "{e}");
    let e = refused(&|a| a.sta_start_m = f64::INFINITY);
    assert!(e.contains("non-finite start station"), "{e}");
    // What is refused is nowhere written as a number IFC cannot read.
    let text = to_string(&[sample_alignment()], &options).unwrap();
    assert!(!text.contains("inf") && !text.contains("NaN"));
}

#[test]
fn unparseable_crs_is_refused_before_writing() {
    let a = sample_alignment();
    let write = |crs: &str| {
        let options = WriteOptions { crs: Some(crs.into()), unix_time_s: Some(0), ..Default::default() };
        to_string(std::slice::from_ref(&a), &options).map_err(|e| e.to_string())
    };
    assert!(write("25832").unwrap().contains("=IFCPROJECTEDCRS('EPSG:25832',"));
    for (crs, why) in [
        ("UTM32", "CRS UTM32: expected an EPSG code such as EPSG:25832"),
        ("EPSG:99999", "CRS EPSG:99999: unknown"),
        ("EPSG:4326", "CRS EPSG:4326: is not a projected CRS"),
    ] {
        let e = write(crs).unwrap_err();
        assert!(e.starts_with(why), "{crs}: {e}");
    }
    // An alignment's own CRS is checked too.
    let mut bad = a.clone();
    bad.crs = Some("GK3".into());
    let e = to_string(&[bad], &WriteOptions::default()).unwrap_err().to_string();
    assert!(e.starts_with("CRS GK3: expected an EPSG code"), "{e}");
    // The exporter refuses in `check`, before the pipeline writes anything.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("d.ifc");
    let input = ExportInput {
        drive_id: "d",
        alignments: std::slice::from_ref(&a),
        trajectory: None,
        curvature: &[],
        crs: Some("EPSG:0"),
        drive: None,
        layout: None,
    };
    let e = IfcExporter.check(&input, &path).unwrap_err().to_string();
    assert!(e.starts_with("CRS EPSG:"), "{e}");
    assert!(IfcExporter.export(&input, &path).is_err() && !path.exists());
    IfcExporter.check(&ExportInput { crs: Some("EPSG:25833"), ..input }, &path).unwrap();
    IfcExporter.check(&ExportInput { crs: None, ..input }, &path).unwrap();
}
