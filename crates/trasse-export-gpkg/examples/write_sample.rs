//! Writes a GeoPackage of a thesis-like drive (a 4.3 km rural road in UTM 32: tangents,
//! clothoids, arcs of R 350–1000 m, a crest and a sag curve), with a trajectory and
//! curvature samples, for checking the output with `ogrinfo` and `validate_gpkg`.
//!
//! `cargo run --release -p trasse-export-gpkg --example write_sample -- OUT.gpkg [--ogr DRIVER] [--all]`
//!
//! `--all` also writes `OUT.geojson`, `OUT.gdf.csv` and `OUT.adas.csv` beside it.

use trasse_core::alignment::ElementSpec;
use trasse_core::registry::{CurvatureSample, DriveMetadata, ExportInput, Exporter, SourceFile};
use trasse_core::{Alignment, Pose, Profile, Pvi, Trajectory, TrajectoryEpoch, TrajectorySource};

fn sample_alignment() -> Alignment {
    use ElementSpec::*;
    let spiral = |l, k0, k1| Clothoid { length_m: l, curvature_start_per_m: k0, curvature_end_per_m: k1 };
    let specs = [
        Line { length_m: 420.0 },
        spiral(100.0, 0.0, 1.0 / 600.0),
        Arc { length_m: 350.0, curvature_per_m: 1.0 / 600.0 },
        spiral(100.0, 1.0 / 600.0, 0.0),
        Line { length_m: 600.0 },
        spiral(90.0, 0.0, -1.0 / 350.0),
        Arc { length_m: 260.0, curvature_per_m: -1.0 / 350.0 },
        spiral(90.0, -1.0 / 350.0, 0.0),
        Line { length_m: 500.0 },
        spiral(80.0, 0.0, 1.0 / 1000.0),
        Arc { length_m: 420.0, curvature_per_m: 1.0 / 1000.0 },
        spiral(80.0, 1.0 / 1000.0, 0.0),
        Line { length_m: 1200.0 },
    ];
    let mut a = Alignment::from_chain("B27-sample", Pose::new(513_200.0, 5_403_000.0, 0.6), 0.0, &specs)
        .expect("valid chain");
    a.crs = Some("EPSG:25832".into());
    let pvi = |s, z, l| Pvi { station_m: s, elevation_m: z, curve_length_m: l, sigma_elevation_m: None };
    let end = a.sta_end_m();
    a.profile = Some(
        Profile::new(vec![
            pvi(0.0, 248.0, 0.0),
            pvi(1300.0, 274.0, 600.0),
            pvi(2600.0, 255.0, 800.0),
            pvi(end, 262.0, 0.0),
        ])
        .expect("valid profile"),
    );
    a
}

/// 10 Hz epochs at 20 m/s with a deterministic 5 cm weave, as a fused trajectory.
fn sample_trajectory(a: &Alignment) -> Trajectory {
    let n = (a.length_m() / 2.0) as usize;
    let epochs = (0..=n)
        .map(|i| {
            let sta = i as f64 * 2.0;
            let p = a.pose_at(sta);
            let weave = 0.05 * (sta / 37.0).sin();
            let (s, c) = p.heading_rad.sin_cos();
            TrajectoryEpoch {
                time_s: 345_600.0 + i as f64 * 0.1,
                easting_m: p.easting_m - weave * c,
                northing_m: p.northing_m + weave * s,
                height_m: f64::NAN,
                heading_rad: p.heading_rad,
                speed_mps: 20.0,
                sigma_e_m: 0.02,
                sigma_n_m: 0.02,
                source: TrajectorySource::Fused,
            }
        })
        .collect();
    Trajectory { crs: a.crs.clone(), gps_week: Some(1520), height_datum: Default::default(), epochs }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(out) = args.first() else {
        eprintln!("usage: write_sample OUT.gpkg [--ogr DRIVER] [--all]");
        std::process::exit(2);
    };
    let a = sample_alignment();
    let trajectory = sample_trajectory(&a);
    let curvature: Vec<CurvatureSample> = (0..=a.length_m() as usize)
        .map(|s| {
            let s = s as f64;
            let k = a.curvature_at(s);
            CurvatureSample {
                station_m: s,
                observed_per_m: k + 2e-5 * (s / 11.0).sin(),
                fitted_per_m: k,
                element: a.locate(s).0,
            }
        })
        .collect();
    let meta = DriveMetadata {
        source_files: vec![SourceFile { path: "AUTO1.DAT".into(), sha256: "0".repeat(64), size_bytes: 0 }],
        start_time_s: None,
        end_time_s: None,
        gps_week: Some(1520),
        software_version: None,
        settings: [("segmentation".to_string(), "sample".to_string())].into_iter().collect(),
        sensor_summary: Default::default(),
        accuracy: Vec::new(),
        notes: Vec::new(),
    };
    let alignments = [a];
    let input = ExportInput {
        drive_id: "sample",
        alignments: &alignments,
        trajectory: Some(&trajectory),
        curvature: &curvature,
        crs: Some("EPSG:25832"),
        drive: Some(&meta),
        layout: None,
    };
    match args.iter().position(|a| a == "--ogr").and_then(|i| args.get(i + 1)) {
        #[cfg(feature = "gdal")]
        Some(driver) => trasse_export_gpkg::export_ogr(&input, std::path::Path::new(out), driver)?,
        #[cfg(not(feature = "gdal"))]
        Some(_) => return Err("--ogr needs the gdal feature".into()),
        None => trasse_export_gpkg::GpkgExporter.export(&input, std::path::Path::new(out))?,
    }
    println!("wrote {out}: {} elements, {:.1} m", alignments[0].elements.len(), alignments[0].length_m());
    if args.iter().any(|a| a == "--all") {
        let base = std::path::Path::new(out).with_extension("");
        let others: [(&dyn Exporter, &str); 3] = [
            (&trasse_export_geojson::GeoJsonExporter, "geojson"),
            (&trasse_export_gdf::GdfExporter, "gdf.csv"),
            (&trasse_export_gdf::AdasExporter::default(), "adas.csv"),
        ];
        for (exporter, ext) in others {
            let path = base.with_extension(ext);
            exporter.export(&input, &path)?;
            println!("wrote {}", path.display());
        }
    }
    Ok(())
}
