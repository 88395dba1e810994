//! Feature `gdal`: files written by both back ends, read back through libgdal in the same
//! process as rusqlite's bundled SQLite (the combination dependencies.md saw segfault
//! without the `--exclude-libs` link argument of build.rs).
#![cfg(feature = "gdal")]

use gdal::vector::LayerAccess;
use gdal::Dataset;
use std::path::Path;
use trasse_core::alignment::ElementSpec;
use trasse_core::registry::{ExportInput, Exporter};
use trasse_core::{Alignment, Pose, Profile, Pvi};
use trasse_export_gpkg::{export_ogr, GpkgExporter};

fn alignment() -> Alignment {
    let mut a = Alignment::from_chain(
        "g",
        Pose::new(512_000.0, 5_402_000.0, 1.2),
        0.0,
        &[
            ElementSpec::Line { length_m: 150.0 },
            ElementSpec::Clothoid { length_m: 50.0, curvature_start_per_m: 0.0, curvature_end_per_m: -0.004 },
            ElementSpec::Arc { length_m: 100.0, curvature_per_m: -0.004 },
        ],
    )
    .unwrap();
    let pvi = |s, z, l| Pvi { station_m: s, elevation_m: z, curve_length_m: l, sigma_elevation_m: None };
    a.profile = Some(
        Profile::new(vec![pvi(0.0, 100.0, 0.0), pvi(150.0, 103.0, 80.0), pvi(300.0, 101.0, 0.0)]).unwrap(),
    );
    a
}

fn input(a: &[Alignment]) -> ExportInput<'_> {
    ExportInput {
        drive_id: "g1",
        alignments: a,
        trajectory: None,
        curvature: &[],
        crs: Some("EPSG:25832"),
        drive: None,
        layout: None,
    }
}

/// Layer name → (feature count, geometry type name, EPSG code of the layer SRS).
fn layers(path: &Path) -> Vec<(String, u64, String, Option<i32>)> {
    let ds = Dataset::open(path).unwrap();
    let mut out: Vec<_> = ds
        .layers()
        .map(|l| {
            let srs = l.spatial_ref().and_then(|s| s.auth_code().ok());
            let ty = gdal::vector::geometry_type_to_name(l.defn().geometry_type());
            (l.name(), l.feature_count(), ty, srs)
        })
        .collect();
    out.sort();
    out
}

#[test]
fn rusqlite_geopackage_reads_in_gdal_in_the_same_process() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("g1.gpkg");
    let a = [alignment()];
    GpkgExporter.export(&input(&a), &path).unwrap();
    let l = layers(&path);
    let find = |n: &str| l.iter().find(|x| x.0 == n).unwrap_or_else(|| panic!("{n} in {l:?}")).clone();
    assert_eq!(
        find("alignment_elements"),
        ("alignment_elements".into(), 3, "Line String".into(), Some(25832))
    );
    assert_eq!(find("tangent_points").1, 4);
    assert_eq!(find("vertical_elements").1, 3);
    assert_eq!(find("layer_styles").1, 11, "6 layers' styles and 5 attribute tables' aliases");
    // GDAL reads our geometry blobs: the first element's start point.
    let ds = Dataset::open(&path).unwrap();
    let mut layer = ds.layer_by_name("alignment_elements").unwrap();
    let f = layer.features().next().unwrap();
    let (x, y, _) = f.geometry().unwrap().get_point(0);
    assert!((x - 512_000.0).abs() < 1e-9 && (y - 5_402_000.0).abs() < 1e-9);
}

#[test]
fn ogr_writes_geopackage_and_flatgeobuf_with_the_same_tables() {
    let dir = tempfile::tempdir().unwrap();
    let a = [alignment()];
    let gpkg = dir.path().join("ogr.gpkg");
    export_ogr(&input(&a), &gpkg, "GPKG").unwrap();
    let l = layers(&gpkg);
    let names: Vec<&str> = l.iter().map(|x| x.0.as_str()).collect();
    assert_eq!(
        names,
        [
            "adas_profile",
            "alignment_elements",
            "connectors",
            "curvature",
            "drives",
            "gdf_attributes",
            "passes",
            "stations",
            "tangent_points",
            "trajectory",
            "vertical_elements"
        ]
    );
    let el = l.iter().find(|x| x.0 == "alignment_elements").unwrap();
    assert_eq!((el.1, el.3), (3, Some(25832)));
    assert_eq!(l.iter().find(|x| x.0 == "adas_profile").unwrap().1, 61, "300 m every 5 m");

    let fgb = dir.path().join("fgb");
    export_ogr(&input(&a), &fgb, "FlatGeobuf").unwrap();
    assert!(fgb.join("alignment_elements.fgb").is_file());
    assert_eq!(layers(&fgb.join("tangent_points.fgb"))[0].1, 4);
    // Re-running replaces the directory as a whole.
    export_ogr(&input(&a), &fgb, "FlatGeobuf").unwrap();
    assert_eq!(layers(&fgb.join("alignment_elements.fgb"))[0].1, 3);
    let mut names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(names, ["fgb", "ogr.gpkg"]);
}

#[test]
fn a_failed_ogr_export_leaves_nothing_behind() {
    let dir = tempfile::tempdir().unwrap();
    let a = [alignment()];
    let e = export_ogr(&input(&a), &dir.path().join("x.foo"), "NoSuchDriver").unwrap_err().to_string();
    assert!(e.contains("NoSuchDriver"), "{e}");
    // GeoJSON holds one layer: the second layer fails, the half-written file is removed.
    // (GDAL's own handler prints "ERROR 6: GeoJSON driver doesn't support …" to stderr.)
    let e = export_ogr(&input(&a), &dir.path().join("x.geojson"), "GeoJSON").unwrap_err().to_string();
    assert!(e.contains("GeoJSON"), "{e}");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}
