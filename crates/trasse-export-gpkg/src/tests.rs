//! Opens written files with rusqlite the way QGIS (through GDAL) needs them.

use super::*;
use rusqlite::Connection;
use trasse_core::alignment::ElementSpec;
use trasse_core::registry::CurvatureSample;
use trasse_core::{Alignment, Pose, Profile, Pvi, Trajectory, TrajectoryEpoch, TrajectorySource};

mod index;

const CRS: &str = "EPSG:25832";

/// The tables with a geometry column (and an R-tree).
const LAYERS: [&str; 6] =
    ["alignment_elements", "tangent_points", "stations", "trajectory", "connectors", "adas_profile"];

fn alignment(name: &str, n0: f64) -> Alignment {
    let mut a = Alignment::from_chain(
        name,
        Pose::new(510_000.0, n0, 0.4),
        0.0,
        &[
            ElementSpec::Line { length_m: 200.0 },
            ElementSpec::Clothoid {
                length_m: 60.0,
                curvature_start_per_m: 0.0,
                curvature_end_per_m: 1.0 / 400.0,
            },
            ElementSpec::Arc { length_m: 150.0, curvature_per_m: 1.0 / 400.0 },
            ElementSpec::Clothoid {
                length_m: 60.0,
                curvature_start_per_m: 1.0 / 400.0,
                curvature_end_per_m: 0.0,
            },
            ElementSpec::Line { length_m: 130.0 },
        ],
    )
    .unwrap();
    let pvi = |s, z, l| Pvi { station_m: s, elevation_m: z, curve_length_m: l, sigma_elevation_m: None };
    a.profile = Some(
        Profile::new(vec![pvi(0.0, 300.0, 0.0), pvi(300.0, 306.0, 120.0), pvi(600.0, 303.0, 0.0)]).unwrap(),
    );
    a
}

/// Epochs every 0.6 m along the alignment, 0.3 m to the left.
fn trajectory_along(a: &Alignment) -> Trajectory {
    let epochs = (0..=1000)
        .map(|i| {
            let p = a.pose_at(i as f64 * 0.6);
            let (s, c) = p.heading_rad.sin_cos();
            TrajectoryEpoch {
                time_s: 1000.0 + i as f64 * 0.06,
                easting_m: p.easting_m - 0.3 * c,
                northing_m: p.northing_m + 0.3 * s,
                height_m: f64::NAN,
                heading_rad: p.heading_rad,
                speed_mps: 10.0,
                sigma_e_m: 0.03,
                sigma_n_m: 0.04,
                source: TrajectorySource::Fused,
            }
        })
        .collect();
    Trajectory { crs: Some(CRS.into()), gps_week: Some(1520), height_datum: Default::default(), epochs }
}

fn curvature_along(a: &Alignment) -> Vec<CurvatureSample> {
    (0..=600)
        .map(|i| {
            let s = i as f64;
            let (element, _) = a.locate(s);
            let k = a.curvature_at(s);
            CurvatureSample { station_m: s, observed_per_m: k + 1e-5, fitted_per_m: k, element }
        })
        .collect()
}

struct Drive {
    id: &'static str,
    alignments: Vec<Alignment>,
    trajectory: Trajectory,
    curvature: Vec<CurvatureSample>,
}

impl Drive {
    fn new(id: &'static str, n0: f64) -> Self {
        let a = alignment(id, n0);
        Drive { id, trajectory: trajectory_along(&a), curvature: curvature_along(&a), alignments: vec![a] }
    }
    fn input(&self) -> ExportInput<'_> {
        ExportInput {
            drive_id: self.id,
            alignments: &self.alignments,
            trajectory: Some(&self.trajectory),
            curvature: &self.curvature,
            crs: Some(CRS),
            drive: None,
            layout: None,
        }
    }
}

/// The R-tree of table `t` passes SQLite's `rtreecheck` and has the six GeoPackage
/// triggers; with `extent`, `gpkg_contents` also holds the extent of its entries.
/// `label` starts every message.
fn assert_rtree_sound(c: &Connection, t: &str, label: &str, extent: bool) {
    let check: String =
        c.query_row(&format!("SELECT rtreecheck('rtree_{t}_geom')"), [], |r| r.get(0)).unwrap();
    assert_eq!(check, "ok", "{label}rtree of {t}");
    let triggers = format!("SELECT count(*) FROM sqlite_master WHERE type = 'trigger' AND tbl_name = '{t}'");
    assert_eq!(count(c, &triggers), 6, "{label}triggers of {t}");
    if extent {
        let extent = |sql: &str| -> [Option<f64>; 4] {
            c.query_row(sql, [], |r| Ok([r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?])).unwrap()
        };
        assert_eq!(
            extent(&format!("SELECT min_x, max_x, min_y, max_y FROM gpkg_contents WHERE table_name = '{t}'")),
            extent(&format!("SELECT min(minx), max(maxx), min(miny), max(maxy) FROM rtree_{t}_geom")),
            "{label}extent of {t}"
        );
    }
}

fn count(c: &Connection, sql: &str) -> i64 {
    c.query_row(sql, [], |r| r.get(0)).unwrap_or_else(|e| panic!("{sql}: {e}"))
}

fn rows_of(c: &Connection, table: &str, drive: &str) -> i64 {
    count(c, &format!("SELECT count(*) FROM \"{table}\" WHERE drive_id = '{drive}'"))
}

fn cell(v: rusqlite::types::ValueRef<'_>) -> String {
    use rusqlite::types::ValueRef;
    match v {
        ValueRef::Null => "NULL".into(),
        ValueRef::Integer(i) => i.to_string(),
        ValueRef::Real(x) => format!("{x:?}"),
        ValueRef::Text(t) => format!("{:?}", String::from_utf8_lossy(t)),
        ValueRef::Blob(b) => format!("blob{b:?}"),
    }
}

/// Every row of every trasse table as text, for before/after comparisons.
fn dump(path: &std::path::Path) -> Vec<String> {
    let c = Connection::open(path).unwrap();
    let mut out = Vec::new();
    for t in TABLE_NAMES.iter().filter(|t| **t != "layer_styles") {
        let mut st = c.prepare(&format!("SELECT * FROM \"{t}\" ORDER BY fid")).unwrap();
        let n = st.column_count();
        let rows = st
            .query_map([], |r| Ok((0..n).map(|i| cell(r.get_ref(i).unwrap())).collect::<Vec<_>>().join("|")))
            .unwrap();
        out.extend(rows.map(|r| format!("{t}: {}", r.unwrap())));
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
fn layers_geometry_types_srs_and_counts_match_the_model() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("d1.gpkg");
    let d = Drive::new("d1", 5_400_000.0);
    GpkgExporter.export(&d.input(), &path).unwrap();
    let c = Connection::open(&path).unwrap();
    assert_eq!(count(&c, "PRAGMA application_id"), 0x4750_4B47);
    assert_eq!(count(&c, "PRAGMA user_version"), 10300);

    let mut st = c.prepare("SELECT table_name, data_type FROM gpkg_contents ORDER BY table_name").unwrap();
    let contents: Vec<(String, String)> =
        st.query_map([], |r| Ok((r.get(0)?, r.get(1)?))).unwrap().map(Result::unwrap).collect();
    let mut expected: Vec<(String, String)> = TABLE_NAMES
        .iter()
        .map(|t| {
            let features = LAYERS.contains(t);
            (t.to_string(), if features { "features" } else { "attributes" }.to_string())
        })
        .collect();
    expected.sort();
    assert_eq!(contents, expected);

    let mut st = c.prepare("SELECT table_name, geometry_type_name, srs_id, z, m FROM gpkg_geometry_columns ORDER BY table_name").unwrap();
    let geoms: Vec<(String, String, i64, i64, i64)> = st
        .query_map([], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?, r.get(4)?)))
        .unwrap()
        .map(Result::unwrap)
        .collect();
    let g = |t: &str, ty: &str, srs: i64| (t.to_string(), ty.to_string(), srs, 0, 0);
    assert_eq!(
        geoms,
        [
            g("adas_profile", "POINT", 4326),
            g("alignment_elements", "LINESTRING", 25832),
            g("connectors", "POINT", 25832),
            g("stations", "POINT", 25832),
            g("tangent_points", "POINT", 25832),
            g("trajectory", "POINT", 25832),
        ]
    );
    let (org, code, def): (String, i64, String) = c
        .query_row(
            "SELECT organization, organization_coordsys_id, definition FROM gpkg_spatial_ref_sys WHERE srs_id = 25832",
            [],
            |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?)),
        )
        .unwrap();
    assert_eq!((org.as_str(), code), ("EPSG", 25832));
    assert!(def.contains("UTM zone 32N") && def.contains("ETRS"), "{def:.120}");

    let a = &d.alignments[0];
    let vertical = a.profile.as_ref().unwrap().elements().len() as i64;
    // Epochs are 0.6 m apart: the 1 m decimation keeps every second one (501 of 1001).
    for (t, n) in [
        ("alignment_elements", 5),
        ("tangent_points", 6),
        ("stations", 7),
        ("trajectory", 501),
        ("vertical_elements", vertical),
        ("curvature", 601),
        ("drives", 1),
    ] {
        assert_eq!(rows_of(&c, t, "d1"), n, "{t}");
    }
    assert_eq!(vertical, 3);
    for t in LAYERS {
        assert_eq!(
            count(&c, &format!("SELECT count(*) FROM rtree_{t}_geom")),
            rows_of(&c, t, "d1"),
            "rtree of {t}"
        );
        assert_eq!(
            count(&c, &format!("SELECT count(*) FROM gpkg_extensions WHERE table_name = '{t}' AND extension_name = 'gpkg_rtree_index'")),
            1
        );
        // The bulk-loaded index is a valid SQLite R-tree, with the standard six triggers
        // (created after loading it).
        assert_rtree_sound(&c, t, "", false);
    }
    // Its boxes are the points' coordinates rounded outwards to f32.
    let mut st = c
        .prepare("SELECT t.geom, r.minx, r.maxx, r.miny, r.maxy FROM trajectory t JOIN rtree_trajectory_geom r ON r.id = t.fid")
        .unwrap();
    let boxes = st
        .query_map([], |r| {
            Ok((r.get::<_, Vec<u8>>(0)?, [r.get::<_, f64>(1)?, r.get(2)?, r.get(3)?, r.get(4)?]))
        })
        .unwrap();
    let mut n = 0;
    for b in boxes {
        let (blob, [x0, x1, y0, y1]) = b.unwrap();
        // GP header without envelope (8 bytes), WKB byte order and type (5), then x, y.
        let x = f64::from_le_bytes(blob[13..21].try_into().unwrap());
        let y = f64::from_le_bytes(blob[21..29].try_into().unwrap());
        assert!(x0 <= x && x <= x1 && x1 - x0 < 0.07 && y0 <= y && y <= y1 && y1 - y0 < 0.7, "{x} {y}");
        n += 1;
    }
    assert_eq!(n, 501);
    // The GDF and ADAS tables hold the rows of trasse-export-gdf.
    assert_eq!(
        rows_of(&c, "gdf_attributes", "d1"),
        trasse_export_gdf::gdf_rows(&d.input()).unwrap().len() as i64
    );
    assert_eq!(rows_of(&c, "adas_profile", "d1"), 121, "600 m every 5 m");
    // Extents in gpkg_contents cover the elements.
    let (min_x, max_y): (f64, f64) = c
        .query_row(
            "SELECT min_x, max_y FROM gpkg_contents WHERE table_name = 'alignment_elements'",
            [],
            |r| Ok((r.get(0)?, r.get(1)?)),
        )
        .unwrap();
    assert!((min_x - 510_000.0).abs() < 1e-9 && max_y > 5_400_000.0 + 300.0);
}

#[test]
fn element_geometry_follows_the_element_and_attributes_are_right() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("d1.gpkg");
    let d = Drive::new("d1", 5_400_000.0);
    write_gpkg(&d.input(), &path).unwrap();
    let c = Connection::open(&path).unwrap();
    let (blob, kind, radius, a_param, rot, sta_start): (
        Vec<u8>,
        String,
        Option<f64>,
        Option<f64>,
        String,
        f64,
    ) = c
        .query_row(
            "SELECT geom, kind, radius, clothoid_a, rot, sta_start FROM alignment_elements WHERE seq = 3",
            [],
            |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?, r.get(4)?, r.get(5)?)),
        )
        .unwrap();
    assert_eq!(
        (kind.as_str(), radius, a_param, rot.as_str(), sta_start),
        ("arc", Some(400.0), None, "ccw", 260.0)
    );
    // R 400, 1 cm: chord span 2R·acos(1 − e/R) = 5.657 m → 150 m needs 27 chords, 28 points.
    let n = u32::from_le_bytes(blob[45..49].try_into().unwrap());
    assert_eq!(n, 28);
    let e = &d.alignments[0].elements[2];
    let x0 = f64::from_le_bytes(blob[49..57].try_into().unwrap());
    let y0 = f64::from_le_bytes(blob[57..65].try_into().unwrap());
    assert!((x0 - e.start.easting_m).abs() < 1e-9 && (y0 - e.start.northing_m).abs() < 1e-9);
    let a: f64 =
        c.query_row("SELECT clothoid_a FROM alignment_elements WHERE seq = 2", [], |r| r.get(0)).unwrap();
    assert!((a - (400.0f64 * 60.0).sqrt()).abs() < 1e-9, "A² = R·L");
    let kinds: Vec<String> = c
        .prepare("SELECT kind FROM tangent_points ORDER BY sta")
        .unwrap()
        .query_map([], |r| r.get(0))
        .unwrap()
        .map(Result::unwrap)
        .collect();
    assert_eq!(kinds, ["POB", "TS", "SC", "CS", "ST", "POE"]);
    // Trajectory epochs 0.3 m left of the alignment: fitted curvature of the alignment at their station.
    let (sta, fitted, observed): (f64, f64, f64) = c
        .query_row(
            "SELECT sta, curvature_fitted, curvature_observed FROM trajectory WHERE abs(sta - 300.0) < 0.01",
            [],
            |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?)),
        )
        .unwrap();
    assert!((sta - 300.0).abs() < 1e-6 && fitted == 1.0 / 400.0 && (observed - fitted - 1e-5).abs() < 1e-12);
    let (files, week): (String, i64) =
        c.query_row("SELECT source_files, gps_week FROM drives", [], |r| Ok((r.get(0)?, r.get(1)?))).unwrap();
    assert_eq!((files.as_str(), week), ("[]", 1520));
}

#[test]
fn upsert_replaces_one_drive_and_keeps_the_others() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("all.gpkg");
    let d1 = Drive::new("d1", 5_400_000.0);
    let d2 = Drive::new("d2", 5_401_000.0);
    write_gpkg(&d1.input(), &path).unwrap();
    write_gpkg(&d2.input(), &path).unwrap();
    let d2_rows =
        |p: &std::path::Path| dump(p).into_iter().filter(|r| r.contains("\"d2\"")).collect::<Vec<_>>();
    let before = d2_rows(&path);
    assert!(before.len() > 1000);

    // Re-run d1 with a shorter alignment (3 elements) and no trajectory.
    let mut d1b = Drive::new("d1", 5_400_000.0);
    d1b.alignments[0].elements.truncate(3);
    d1b.alignments[0].profile = None;
    d1b.curvature.clear();
    let input = ExportInput { trajectory: None, ..d1b.input() };
    write_gpkg(&input, &path).unwrap();
    let c = Connection::open(&path).unwrap();
    for (t, d1n, d2n) in [
        ("alignment_elements", 3, 5),
        ("tangent_points", 4, 6),
        ("stations", 5, 7),
        ("trajectory", 0, 501),
        ("vertical_elements", 0, 3),
        ("curvature", 0, 601),
        ("drives", 1, 1),
    ] {
        assert_eq!((rows_of(&c, t, "d1"), rows_of(&c, t, "d2")), (d1n, d2n), "{t}");
    }
    for t in LAYERS {
        let rows = count(&c, &format!("SELECT count(*) FROM \"{t}\""));
        assert_eq!(count(&c, &format!("SELECT count(*) FROM rtree_{t}_geom")), rows, "rtree of {t}");
        // The first drive's bulk-loaded index, after SQLite's own deletes and inserts.
        let joined = format!("SELECT count(*) FROM \"{t}\" JOIN rtree_{t}_geom r ON r.id = fid");
        assert_eq!(count(&c, &joined), rows, "rtree ids of {t}");
        // The insert trigger set aside during the upsert is back, and the extent in
        // gpkg_contents is that of every drive's entries left.
        assert_rtree_sound(&c, t, "", true);
    }
    assert_eq!(d2_rows(&path), before, "d2 untouched");
    assert_eq!(count(&c, "SELECT count(*) FROM layer_styles"), 11, "styles not duplicated");
    // Another writer's plain insert goes through the re-created trigger into the index.
    blob::register_functions(&c).unwrap();
    let point = blob::encode(&crate::model::Geometry::Point(1.0, 2.0), 25832);
    c.execute("INSERT INTO tangent_points (geom, drive_id) VALUES (?1, 'x')", [point]).unwrap();
    let fid = c.last_insert_rowid();
    assert_eq!(
        count(&c, &format!("SELECT count(*) FROM rtree_tangent_points_geom WHERE id = {fid} AND minx = 1.0")),
        1
    );
}

#[test]
fn a_failed_export_leaves_nothing_behind() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("d1.gpkg");
    let mut bad = Drive::new("d1", 5_400_000.0);
    bad.trajectory.epochs[7].easting_m = f64::NAN;
    let e = write_gpkg(&bad.input(), &path).unwrap_err().to_string();
    assert!(e.contains("trajectory epoch 8") && e.contains("non-finite"), "{e}");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0, "no file, no temporary");

    // Into an existing file: a failure inside the transaction (here a user's trigger that
    // rejects trajectory rows, after the element rows were already replaced) rolls back.
    let good = Drive::new("d1", 5_400_000.0);
    write_gpkg(&good.input(), &path).unwrap();
    Connection::open(&path)
        .unwrap()
        .execute_batch(
            "CREATE TRIGGER lock BEFORE INSERT ON trajectory BEGIN SELECT RAISE(ABORT, 'locked'); END;",
        )
        .unwrap();
    let before = dump(&path);
    let mut changed = Drive::new("d1", 5_400_500.0);
    changed.alignments[0].elements.truncate(2);
    let e = write_gpkg(&changed.input(), &path).unwrap_err().to_string();
    assert!(e.contains("locked"), "{e}");
    assert_eq!(dump(&path), before);
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "no journal left");

    // A drive in another CRS is refused, the file unchanged.
    let other = Drive::new("d3", 5_400_000.0);
    let input = ExportInput { crs: Some("EPSG:25833"), ..other.input() };
    let e = write_gpkg(&input, &path).unwrap_err().to_string();
    assert!(e.contains("srs_id 25832, this drive in 25833"), "{e}");
    assert_eq!(dump(&path), before);
}

#[test]
fn an_existing_non_geopackage_is_not_touched() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("x.gpkg");
    Connection::open(&path).unwrap().execute_batch("CREATE TABLE t (a); INSERT INTO t VALUES (1);").unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let d = Drive::new("d1", 5_400_000.0);
    let e = write_gpkg(&d.input(), &path).unwrap_err().to_string();
    assert!(e.contains("not a GeoPackage"), "{e}");
    assert_eq!(std::fs::read(&path).unwrap(), bytes);
}

#[test]
fn a_clothoid_through_zero_curvature_turns_both_ways() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.gpkg");
    let spiral =
        |k0, k1| ElementSpec::Clothoid { length_m: 60.0, curvature_start_per_m: k0, curvature_end_per_m: k1 };
    let a = [Alignment::from_chain(
        "s",
        Pose::new(0.0, 0.0, 1.0),
        0.0,
        &[spiral(0.004, -0.002), spiral(-0.002, 0.003), spiral(0.0, 0.002), spiral(0.002, 0.004)],
    )
    .unwrap()];
    let input = bare_input("s", &a);
    write_gpkg(&input, &path).unwrap();
    let c = Connection::open(&path).unwrap();
    let mut q = c.prepare("SELECT rot FROM alignment_elements ORDER BY seq").unwrap();
    let rot: Vec<String> = q.query_map([], |r| r.get(0)).unwrap().map(|r| r.unwrap()).collect();
    // Left into right, right into left; one that only touches κ = 0 turns one way.
    assert_eq!(rot, ["ccw-cw", "cw-ccw", "ccw", "ccw"]);
}

#[test]
fn local_frame_uses_undefined_cartesian_srs() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("local.gpkg");
    let a =
        [Alignment::from_chain("l", Pose::new(0.0, 0.0, 1.0), 0.0, &[ElementSpec::Line { length_m: 50.0 }])
            .unwrap()];
    let input = bare_input("l", &a);
    write_gpkg(&input, &path).unwrap();
    let c = Connection::open(&path).unwrap();
    assert_eq!(
        count(&c, "SELECT srs_id FROM gpkg_geometry_columns WHERE table_name = 'alignment_elements'"),
        -1
    );
    assert_eq!(count(&c, "SELECT count(*) FROM gdf_attributes"), 0);
    assert_eq!(count(&c, "SELECT count(*) FROM alignment_elements"), 1);
}

#[test]
fn styles_are_well_formed_qml_for_each_layer() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("d1.gpkg");
    write_gpkg(&Drive::new("d1", 5_400_000.0).input(), &path).unwrap();
    let c = Connection::open(&path).unwrap();
    let mut st =
        c.prepare("SELECT f_table_name, styleQML, useAsDefault FROM layer_styles ORDER BY id").unwrap();
    let styles: Vec<(String, String, i64)> =
        st.query_map([], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?))).unwrap().map(Result::unwrap).collect();
    let tables: Vec<&str> = styles.iter().map(|s| s.0.as_str()).collect();
    assert_eq!(
        tables,
        [
            "alignment_elements",
            "tangent_points",
            "stations",
            "trajectory",
            "adas_profile",
            "connectors",
            "vertical_elements",
            "curvature",
            "drives",
            "passes",
            "gdf_attributes"
        ]
    );
    for (t, qml, default) in &styles {
        assert_eq!(*default, 1);
        let mut reader = quick_xml::Reader::from_str(qml);
        let mut elements = 0;
        loop {
            match reader.read_event() {
                Ok(quick_xml::events::Event::Eof) => break,
                Ok(quick_xml::events::Event::Start(_) | quick_xml::events::Event::Empty(_)) => elements += 1,
                Ok(_) => {}
                Err(e) => panic!("{t}: QML not well-formed: {e}"),
            }
        }
        assert!(elements > 5, "{t}");
    }
    assert!(
        styles[0].1.contains("attr=\"kind\"") && styles[0].1.contains("round(&quot;radius&quot;)"),
        "{}",
        styles[0].1
    );
    // One colour scheme with the report: line grey, arc red, clothoid blue.
    for rgb in ["60,60,60,255", "215,25,28,255", "43,131,186,255"] {
        assert!(styles[0].1.contains(rgb), "{rgb}");
    }
    // Road stationing in the labels of the points.
    assert!(styles[1].1.contains("&quot;sta_label&quot;") && styles[2].1.contains("&quot;sta_label&quot;"));
}

/// `(column name, title, description)` of `gpkg_data_columns` for table `t`.
fn data_columns(c: &Connection, t: &str) -> Vec<(String, String, String)> {
    let mut st = c
        .prepare("SELECT column_name, title, description FROM gpkg_data_columns WHERE table_name = ?1")
        .unwrap();
    st.query_map([t], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?))).unwrap().map(Result::unwrap).collect()
}

#[test]
fn every_column_is_described_with_its_unit_in_gpkg_data_columns() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("d.gpkg");
    let (d1, d2) = (Drive::new("d1", 5_400_000.0), Drive::new("d2", 5_401_000.0));
    write_gpkg(&d1.input(), &path).unwrap();
    write_gpkg(&d2.input(), &path).unwrap();
    let c = Connection::open(&path).unwrap();
    // Registered once, however many upserts (the NULL column_name defeats UNIQUE).
    assert_eq!(count(&c, "SELECT count(*) FROM gpkg_extensions WHERE extension_name = 'gpkg_schema'"), 2);
    for t in TABLE_NAMES.iter().filter(|t| **t != "layer_styles") {
        let mut st = c.prepare(&format!("PRAGMA table_info(\"{t}\")")).unwrap();
        let cols: Vec<String> = st
            .query_map([], |r| r.get(1))
            .unwrap()
            .map(Result::unwrap)
            .filter(|n: &String| n != "fid")
            .collect();
        let described = data_columns(&c, t);
        assert_eq!(described.len(), cols.len(), "{t}: {described:?}");
        for col in &cols {
            let (_, title, description) =
                described.iter().find(|d| &d.0 == col).unwrap_or_else(|| panic!("{t}.{col} not described"));
            assert!(!title.is_empty() && description.len() > 10, "{t}.{col}: {title:?} {description:?}");
        }
    }
    let titles: std::collections::HashMap<String, String> =
        data_columns(&c, "alignment_elements").into_iter().map(|(n, t, _)| (n, t)).collect();
    assert_eq!(titles["k_start"], "curvature at start, 1/m");
    assert_eq!(titles["sigma_radius"], "σ radius, m");
    let k: String = c
        .query_row(
            "SELECT description FROM gpkg_data_columns WHERE table_name = 'vertical_elements' AND column_name = 'k_value'",
            [],
            |r| r.get(0),
        )
        .unwrap();
    assert!(k.contains("m/%"), "{k}");
    // The stored styles carry the same titles as QGIS field aliases (QGIS on GDAL < 3.7
    // reads no alternative names from gpkg_data_columns).
    let qml: String = c
        .query_row("SELECT styleQML FROM layer_styles WHERE f_table_name = 'curvature'", [], |r| r.get(0))
        .unwrap();
    assert!(
        qml.contains("<alias field=\"curvature_fitted\" index=\"4\" name=\"fitted curvature, 1/m\"/>"),
        "{qml}"
    );
}

#[test]
fn stations_labels_times_and_element_ends_are_written() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("d.gpkg");
    let mut d = Drive::new("d1", 5_400_000.0);
    for (i, e) in d.trajectory.epochs.iter_mut().enumerate() {
        e.height_m = 300.0 + i as f64 * 0.001;
    }
    write_gpkg(&d.input(), &path).unwrap();
    let c = Connection::open(&path).unwrap();
    let a = &d.alignments[0];
    // A station point every 100 m with road notation, grid azimuth and curvature.
    let mut st = c
        .prepare(
            "SELECT geom, sta, sta_label, azimuth, curvature, radius, element_seq FROM stations ORDER BY sta",
        )
        .unwrap();
    type StationRow = (Vec<u8>, f64, String, f64, f64, Option<f64>, i64);
    let rows: Vec<StationRow> = st
        .query_map([], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?, r.get(4)?, r.get(5)?, r.get(6)?)))
        .unwrap()
        .map(Result::unwrap)
        .collect();
    let labels: Vec<&str> = rows.iter().map(|r| r.2.as_str()).collect();
    assert_eq!(labels, ["0+000.00", "0+100.00", "0+200.00", "0+300.00", "0+400.00", "0+500.00", "0+600.00"]);
    let (blob, sta, _, azimuth, kappa, radius, seq) = &rows[3];
    let p = a.pose_at(300.0);
    let x = f64::from_le_bytes(blob[13..21].try_into().unwrap());
    let y = f64::from_le_bytes(blob[21..29].try_into().unwrap());
    assert!((x - p.easting_m).abs() < 1e-9 && (y - p.northing_m).abs() < 1e-9 && *sta == 300.0);
    assert!((azimuth - p.heading_rad.to_degrees().rem_euclid(360.0)).abs() < 1e-9);
    assert_eq!((*kappa, *radius, *seq), (1.0 / 400.0, Some(400.0), 3), "on the arc");
    // Element ends and azimuths, and the σ's the LandXML has.
    let (e, n, az, label): (f64, f64, f64, String) = c
        .query_row(
            "SELECT end_easting, end_northing, azimuth_end, sta_end_label FROM alignment_elements WHERE seq = 3",
            [],
            |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?)),
        )
        .unwrap();
    let end = a.pose_at(410.0);
    assert!((e - end.easting_m).abs() < 1e-6 && (n - end.northing_m).abs() < 1e-6, "{e} {n}");
    assert!((az - end.heading_rad.to_degrees()).abs() < 1e-6 && label == "0+410.00");
    let tp: String =
        c.query_row("SELECT sta_label FROM tangent_points WHERE kind = 'SC'", [], |r| r.get(0)).unwrap();
    assert_eq!(tp, "0+260.00");
    // GPS week 1520, 1000 s of week: 2009-02-22 00:16:40 GPS = 00:16:25 UTC (15 leap seconds).
    let utc: String =
        c.query_row("SELECT time_utc FROM trajectory ORDER BY fid LIMIT 1", [], |r| r.get(0)).unwrap();
    assert_eq!(utc, "2009-02-22T00:16:25.000Z");
    let start: String = c.query_row("SELECT start_utc FROM drives", [], |r| r.get(0)).unwrap();
    assert_eq!(start, utc);
    // The trajectory is 3-D: z flag 1 and ISO WKB Point Z (1001) with the height.
    assert_eq!(count(&c, "SELECT z FROM gpkg_geometry_columns WHERE table_name = 'trajectory'"), 1);
    let (blob, h): (Vec<u8>, f64) = c
        .query_row("SELECT geom, height FROM trajectory ORDER BY fid LIMIT 1 OFFSET 10", [], |r| {
            Ok((r.get(0)?, r.get(1)?))
        })
        .unwrap();
    assert_eq!(u32::from_le_bytes(blob[9..13].try_into().unwrap()), 1001);
    assert_eq!(f64::from_le_bytes(blob[29..37].try_into().unwrap()), h);
    assert!((h - 300.02).abs() < 1e-9, "every second epoch kept: {h}");
    // ADAS points are WGS84 longitude/latitude points equal to their lat/lon columns.
    let (blob, lat, lon): (Vec<u8>, f64, f64) = c
        .query_row("SELECT geom, lat, lon FROM adas_profile LIMIT 1", [], |r| {
            Ok((r.get(0)?, r.get(1)?, r.get(2)?))
        })
        .unwrap();
    assert_eq!(i32::from_le_bytes(blob[4..8].try_into().unwrap()), 4326);
    assert_eq!(f64::from_le_bytes(blob[13..21].try_into().unwrap()), lon);
    assert_eq!(f64::from_le_bytes(blob[21..29].try_into().unwrap()), lat);
    assert!((48.0..49.0).contains(&lat) && (9.0..10.0).contains(&lon), "{lat} {lon}");
    // Vertical elements are a table by station: no second drawing over the elements.
    let mut st = c.prepare("PRAGMA table_info(vertical_elements)").unwrap();
    let cols: Vec<String> = st.query_map([], |r| r.get(1)).unwrap().map(Result::unwrap).collect();
    assert!(!cols.contains(&"geom".to_string()) && cols.contains(&"sta_start_label".to_string()));
}

#[test]
fn an_older_file_gets_the_new_layers_and_columns_on_upsert() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("old.gpkg");
    write_gpkg(&Drive::new("d1", 5_400_000.0).input(), &path).unwrap();
    // Make it what an older trasse wrote: adas_profile an attribute table, no stations,
    // no schema extension, no element σ columns.
    {
        let c = Connection::open(&path).unwrap();
        c.execute_batch(
            "DROP TRIGGER rtree_adas_profile_geom_insert; DROP TRIGGER rtree_adas_profile_geom_delete;
             DROP TRIGGER rtree_adas_profile_geom_update1; DROP TRIGGER rtree_adas_profile_geom_update2;
             DROP TRIGGER rtree_adas_profile_geom_update3; DROP TRIGGER rtree_adas_profile_geom_update4;
             DROP TABLE rtree_adas_profile_geom; DROP TABLE stations; DROP TABLE rtree_stations_geom;
             DELETE FROM gpkg_geometry_columns WHERE table_name IN ('adas_profile', 'stations');
             DELETE FROM gpkg_contents WHERE table_name = 'stations';
             DELETE FROM gpkg_extensions WHERE table_name IN ('adas_profile', 'stations') OR extension_name = 'gpkg_schema';
             UPDATE gpkg_contents SET data_type = 'attributes', srs_id = NULL, min_x = NULL, min_y = NULL, max_x = NULL, max_y = NULL WHERE table_name = 'adas_profile';
             ALTER TABLE adas_profile DROP COLUMN geom;
             ALTER TABLE alignment_elements DROP COLUMN sigma_length;
             DROP TABLE gpkg_data_columns; DROP TABLE gpkg_data_column_constraints;
             DELETE FROM layer_styles;",
        )
        .unwrap();
    }
    write_gpkg(&Drive::new("d2", 5_401_000.0).input(), &path).unwrap();
    let c = Connection::open(&path).unwrap();
    assert_eq!(
        count(&c, "SELECT count(*) FROM gpkg_contents WHERE table_name = 'adas_profile' AND data_type = 'features' AND srs_id = 4326"),
        1
    );
    assert_eq!(rows_of(&c, "adas_profile", "d1"), 121);
    assert_eq!(count(&c, "SELECT count(*) FROM adas_profile WHERE geom IS NULL"), 121, "d1's old rows");
    assert_eq!(count(&c, "SELECT count(*) FROM rtree_adas_profile_geom"), 121, "d2's new rows");
    assert_rtree_sound(&c, "adas_profile", "upgraded ", true);
    assert_rtree_sound(&c, "stations", "new ", true);
    assert_eq!(count(&c, "SELECT count(*) FROM alignment_elements WHERE sigma_length IS NULL"), 10);
    assert_eq!(data_columns(&c, "alignment_elements").len(), 29);
}

#[test]
fn passes_and_connectors_of_a_drive_of_two_roads() {
    use trasse_core::passes::{Connector, ConnectorKind, DriveLayout, Pass};
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("d2.gpkg");
    let mut d = Drive::new("d2", 5_400_000.0);
    d.alignments[0].name = "d2-r1".into();
    let mut second = alignment("d2-r2", 5_401_000.0);
    second.profile = None;
    d.alignments.push(second);
    let pass = |road, epochs, forward, lane_offset_m| Pass {
        road,
        epochs,
        forward,
        lane_offset_m,
        lane_offset_sigma_m: if road == 0 { 0.01 } else { f64::NAN },
        station_m: (0.0, 500.0),
        time_s: (1000.0, 1020.0),
    };
    let layout = DriveLayout {
        passes: vec![
            pass(0, (0, 400), true, -1.75),
            pass(0, (450, 850), false, 1.75),
            pass(1, (900, 1001), true, 0.0),
        ],
        connectors: vec![Connector {
            kind: ConnectorKind::UTurn,
            epochs: (400, 450),
            easting_m: 510_100.0,
            northing_m: 5_400_300.0,
            time_s: (1024.0, 1027.0),
            length_m: 60.0,
            turn_deg: 179.0,
            between: (Some(0), Some(1)),
        }],
    };
    let input = ExportInput { layout: Some(&layout), ..d.input() };
    write_gpkg(&input, &path).unwrap();
    let c = Connection::open(&path).unwrap();
    assert_eq!(rows_of(&c, "passes", "d2"), 3);
    let row: (String, String, f64, Option<f64>, i64, i64) = c
        .query_row(
            "SELECT alignment, direction, lane_offset, lane_offset_sigma, epoch_start, epoch_end FROM passes WHERE pass = 2",
            [],
            |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?, r.get(4)?, r.get(5)?)),
        )
        .unwrap();
    assert_eq!(row, ("d2-r1".into(), "reverse".into(), 1.75, Some(0.01), 451, 850));
    let sigma: Option<f64> =
        c.query_row("SELECT lane_offset_sigma FROM passes WHERE pass = 3", [], |r| r.get(0)).unwrap();
    assert_eq!(sigma, None, "a road driven once has no lane-offset σ");
    let (kind, before, after): (String, i64, i64) = c
        .query_row("SELECT kind, pass_before, pass_after FROM connectors", [], |r| {
            Ok((r.get(0)?, r.get(1)?, r.get(2)?))
        })
        .unwrap();
    assert_eq!((kind.as_str(), before, after), ("u_turn", 1, 2));
    assert_eq!(count(&c, "SELECT count(DISTINCT alignment) FROM alignment_elements"), 2);
    // A drive written without a layout is one pass over its alignment.
    let one = Drive::new("d1", 5_400_000.0);
    write_gpkg(&one.input(), &path).unwrap();
    let c = Connection::open(&path).unwrap();
    assert_eq!(rows_of(&c, "passes", "d1"), 1);
    assert_eq!(rows_of(&c, "connectors", "d1"), 0);
    assert_eq!(rows_of(&c, "passes", "d2"), 3, "the other drive's passes stay");
}
