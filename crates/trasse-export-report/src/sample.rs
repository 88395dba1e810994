//! A synthetic drive for the example, the tests and the CI rendering check: a 2.9 km
//! road in UTM 32 (tangents, clothoids, arcs of R 350 and 600 m, a crest curve) built
//! with [`Alignment::from_chain`], a weaving 10 Hz trajectory along it, observed
//! curvature with a deterministic ripple, element qualities and drive metadata with a
//! sensor summary and accuracy figures.

use trasse_core::alignment::{ElementQuality, ElementSpec};
use trasse_core::registry::{
    AccuracyFigure, CurvatureSample, DriveMetadata, ExportInput, SourceFile, SummaryTable,
};
use trasse_core::{Alignment, Pose, Profile, Pvi, Trajectory, TrajectoryEpoch, TrajectorySource};

/// Everything an [`ExportInput`] borrows, owned.
#[derive(Debug, Clone)]
pub struct SampleDrive {
    /// Drive id.
    pub drive_id: String,
    /// One alignment.
    pub alignments: Vec<Alignment>,
    /// The trajectory.
    pub trajectory: Trajectory,
    /// Observed and fitted curvature every metre.
    pub curvature: Vec<CurvatureSample>,
    /// Provenance, sensor summary, accuracy.
    pub meta: DriveMetadata,
}

impl SampleDrive {
    /// The export input borrowing this drive.
    pub fn input(&self) -> ExportInput<'_> {
        ExportInput {
            drive_id: &self.drive_id,
            alignments: &self.alignments,
            trajectory: Some(&self.trajectory),
            curvature: &self.curvature,
            crs: Some("EPSG:25832"),
            drive: Some(&self.meta),
            layout: None,
        }
    }
}

/// The element chain of the sample (radii 600 m left and 350 m right).
pub fn sample_specs() -> Vec<ElementSpec> {
    use ElementSpec::*;
    let spiral = |l, k0, k1| Clothoid { length_m: l, curvature_start_per_m: k0, curvature_end_per_m: k1 };
    vec![
        Line { length_m: 420.0 },
        spiral(100.0, 0.0, 1.0 / 600.0),
        Arc { length_m: 350.0, curvature_per_m: 1.0 / 600.0 },
        spiral(100.0, 1.0 / 600.0, 0.0),
        Line { length_m: 600.0 },
        spiral(90.0, 0.0, -1.0 / 350.0),
        Arc { length_m: 260.0, curvature_per_m: -1.0 / 350.0 },
        spiral(90.0, -1.0 / 350.0, 0.0),
        Line { length_m: 900.0 },
    ]
}

/// The sample drive.
pub fn sample_drive() -> SampleDrive {
    let mut a = Alignment::from_chain("sample", Pose::new(513_200.0, 5_403_000.0, 0.6), 0.0, &sample_specs())
        .expect("the sample chain is valid");
    a.crs = Some("EPSG:25832".into());
    let end = a.sta_end_m();
    let pvi =
        |s, z, l| Pvi { station_m: s, elevation_m: z, curve_length_m: l, sigma_elevation_m: Some(0.02) };
    a.profile = Some(
        Profile::new(vec![pvi(0.0, 248.0, 0.0), pvi(1400.0, 276.0, 600.0), pvi(end, 262.0, 0.0)])
            .expect("the sample profile is valid"),
    );
    for (i, e) in a.elements.iter_mut().enumerate() {
        let check = if i == 6 { "radius 350 m below the minimum 400 m of 80 km/h" } else { "ok" };
        e.quality = Some(ElementQuality {
            sigma_radius_m: (e.kind != trasse_core::ElementKind::Line).then_some(0.4 + 0.1 * i as f64),
            sigma_length_m: Some(0.05),
            sigma_position_m: Some(0.03),
            residual_rms_m: Some(0.021),
            points: Some((e.length_m / 1.0) as u64),
            design_check: Some(check.into()),
        });
    }
    let profile = a.profile.clone().expect("set above");
    // 10 Hz at 10 m/s with a deterministic 5 cm weave and 2 cm height ripple.
    let n = a.length_m() as usize;
    let epochs = (0..=n)
        .map(|i| {
            let sta = i as f64;
            let p = a.pose_at(sta);
            let weave = 0.05 * (sta / 37.0).sin();
            let (s, c) = p.heading_rad.sin_cos();
            TrajectoryEpoch {
                time_s: 345_600.0 + i as f64 * 0.1,
                easting_m: p.easting_m - weave * c,
                northing_m: p.northing_m + weave * s,
                height_m: profile.evaluate(sta).0 + 0.02 * (sta / 13.0).sin(),
                heading_rad: p.heading_rad + 0.002 * (sta / 7.0).sin(),
                speed_mps: 10.0,
                sigma_e_m: 0.03,
                sigma_n_m: 0.03,
                source: TrajectorySource::Fused,
            }
        })
        .collect();
    let trajectory =
        Trajectory { crs: a.crs.clone(), gps_week: Some(2345), height_datum: Default::default(), epochs };
    let curvature = (0..=n)
        .map(|i| {
            let s = i as f64;
            let k = a.curvature_at(s);
            CurvatureSample {
                station_m: s,
                observed_per_m: k + 8e-5 * (s / 11.0).sin() * (s / 3.1).cos(),
                fitted_per_m: k,
                element: a.locate(s).0,
            }
        })
        .collect();
    let row = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let meta = DriveMetadata {
        source_files: vec![SourceFile {
            path: "AUTO1.DAT".into(),
            sha256: "9f86d081884c7d659a2feaa0c55ad015a3bf4f1b2b0b822cd15d6c15b0f00a08".into(),
            size_bytes: 110_135,
        }],
        start_time_s: Some(345_570.0),
        end_time_s: Some(345_600.0 + n as f64 * 0.1),
        gps_week: Some(2345),
        software_version: None,
        settings: [("source".to_string(), "fused".to_string())].into_iter().collect(),
        sensor_summary: SummaryTable {
            columns: row(&["stream", "file", "records", "rate, Hz", "gaps", "bad lines"]),
            rows: vec![
                row(&["abs", "AUTO1.DAT", "2617", "10.00", "1", "0"]),
                row(&["imu", "MOTION1.BIN", "26167", "100.00", "0", "0"]),
                row(&["gnss", "GPS1.NMEA", "253", "1.00", "1", "0"]),
                row(&["reference", "SBET1.OUT", "13124", "50.00", "0", "0"]),
            ],
        },
        accuracy: vec![
            AccuracyFigure {
                quantity: "horizontal position RMS".into(),
                value: 0.12,
                unit: "m".into(),
                detail: "fused vs SBET, 2617 epochs".into(),
            },
            AccuracyFigure {
                quantity: "heading RMS".into(),
                value: 0.21,
                unit: "deg".into(),
                detail: "fused vs SBET".into(),
            },
        ],
        notes: vec!["sample drive: synthetic data, not a measurement".into()],
    };
    SampleDrive { drive_id: "sample".into(), alignments: vec![a], trajectory, curvature, meta }
}
