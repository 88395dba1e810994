//! IfcOpenShell checks our IFC: its validator passes and its geometry kernel's
//! evaluation of the alignment curves agrees with ours within 1 mm every 10 m
//! (`tests/ifc_check.py`). Needs a Python with `ifcopenshell` and `pytest` (the
//! validator's rule executor): `$TRASSE_PYTHON`, else `/opt/trasse-ifc-venv` (where
//! `.ci/run` installs them), else `python3`; skips with a printed
//! reason when there is none.

use std::path::{Path, PathBuf};
use std::process::Command;
use trasse_core::alignment::ElementSpec;
use trasse_core::{Alignment, Pose};
use trasse_export_ifc::{check_points_csv, write_file, WriteOptions};

fn python() -> Option<String> {
    // .ci/run installs ifcopenshell in this venv (Debian's python3 refuses pip, PEP 668).
    let venv = "/opt/trasse-ifc-venv/bin/python";
    let python = std::env::var("TRASSE_PYTHON").unwrap_or_else(|_| {
        if Path::new(venv).exists() {
            venv.into()
        } else {
            "python3".into()
        }
    });
    let probe = Command::new(&python)
        .args(["-c", "import ifcopenshell, ifcopenshell.geom, ifcopenshell.validate, _pytest"])
        .output();
    match probe {
        Ok(o) if o.status.success() => Some(python),
        Ok(o) => {
            println!(
                "skipping: {python} cannot import ifcopenshell (pip install ifcopenshell pytest; or set TRASSE_PYTHON): {}",
                String::from_utf8_lossy(&o.stderr).lines().last().unwrap_or("")
            );
            None
        }
        Err(e) => {
            println!("skipping: no {python} ({e}); set TRASSE_PYTHON to a Python with ifcopenshell");
            None
        }
    }
}

fn check(python: &str, alignments: &[Alignment], dir: &Path, stem: &str) {
    let ifc = dir.join(format!("{stem}.ifc"));
    let points = dir.join(format!("{stem}.csv"));
    // With a vertical datum and a header file name, as the exporter writes them.
    let options = WriteOptions {
        height_datum: trasse_core::HeightDatum::OrthometricEgm96,
        file_name: Some(format!("{stem}.ifc")),
        ..WriteOptions::default()
    };
    write_file(&ifc, alignments, &options).unwrap();
    assert!(std::fs::read_to_string(&ifc).unwrap().contains(",$,$,'EGM96 geoid',"));
    std::fs::write(&points, check_points_csv(alignments, 10.0)).unwrap();
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/ifc_check.py");
    let out = Command::new(python).arg(&script).arg(&ifc).arg(&points).output().unwrap();
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    println!("{text}");
    assert!(out.status.success(), "ifcopenshell check failed:\n{text}");
    assert!(text.contains(", 0 validation issues") && text.contains(" 0 failures"), "{text}");
}

#[test]
fn ifcopenshell_validates_and_evaluates_our_alignments_within_1_mm() {
    let Some(python) = python() else { return };
    let dir = tempfile::tempdir().unwrap();
    // The thesis track (13 elements, 7.3 km, crest and sag) and a short alignment with
    // a reverse clothoid through κ = 0 and a sharp grade break.
    let track = trasse_sim::load_track(
        &PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/tracks/thesis-ch5.toml"),
    )
    .unwrap();
    let mut thesis = track.alignment.clone();
    thesis.profile = Some(track.profile.clone());
    thesis.crs = Some(track.crs.clone());
    use ElementSpec::*;
    let mut reverse = Alignment::from_chain(
        "reverse",
        Pose::new(514_000.0, 5_404_000.0, 4.0),
        -50.0,
        &[
            Line { length_m: 30.0 },
            Clothoid {
                length_m: 90.0,
                curvature_start_per_m: -1.0 / 200.0,
                curvature_end_per_m: 1.0 / 150.0,
            },
            Arc { length_m: 40.0, curvature_per_m: 1.0 / 150.0 },
        ],
    )
    .unwrap();
    reverse.profile = Some(
        trasse_core::Profile::new(vec![
            trasse_core::Pvi {
                station_m: -50.0,
                elevation_m: 10.0,
                curve_length_m: 0.0,
                sigma_elevation_m: None,
            },
            trasse_core::Pvi {
                station_m: 40.0,
                elevation_m: 12.0,
                curve_length_m: 0.0,
                sigma_elevation_m: None,
            },
            trasse_core::Pvi {
                station_m: 110.0,
                elevation_m: 11.0,
                curve_length_m: 0.0,
                sigma_elevation_m: None,
            },
        ])
        .unwrap(),
    );
    check(&python, &[thesis, reverse], dir.path(), "checked");
}
