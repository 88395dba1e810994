//! The OpenDRIVE written for the thesis track and BC001 passes the ASAM Quality
//! Checker for OpenDRIVE without an issue and agrees within 1 mm at every 10 m with an
//! independent evaluation of its planView (both in `.ci/checks/xodr_check.py`). Runs
//! with the first Python that can import `qc_opendrive` and `scipy`: `$TRASSE_XODR_PYTHON`,
//! the virtual environment `.ci/run` makes (`/opt/trasse-xodr-venv/bin/python`), or
//! `python3`; skips with a printed reason when there is none.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use trasse_core::Alignment;
use trasse_export_xodr::{write_file, WriteOptions};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The first Python with the checker's packages, or why there is none.
fn python() -> Result<String, String> {
    let mut candidates: Vec<String> = std::env::var("TRASSE_XODR_PYTHON").into_iter().collect();
    candidates.extend(["/opt/trasse-xodr-venv/bin/python".to_owned(), "python3".to_owned()]);
    let mut why = Vec::new();
    for py in candidates {
        match Command::new(&py).args(["-c", "import qc_opendrive, scipy"]).output() {
            Ok(o) if o.status.success() => return Ok(py),
            Ok(o) => {
                why.push(format!("{py}: {}", String::from_utf8_lossy(&o.stderr).lines().last().unwrap_or("")))
            }
            Err(e) => why.push(format!("{py}: {e}")),
        }
    }
    Err(why.join("; "))
}

/// trasse's own evaluation every 10 m, the CSV `xodr_check.py` compares with.
fn samples_csv(alignments: &[Alignment]) -> String {
    let mut out = String::from("road,s_m,easting_m,northing_m,elevation_m\n");
    for (i, a) in alignments.iter().enumerate() {
        for p in a.sample(10.0) {
            let z =
                a.profile.as_ref().map(|pr| format!("{:.9}", pr.evaluate(p.station_m).0)).unwrap_or_default();
            let (s, e, n) = (p.station_m - a.sta_start_m, p.pose.easting_m, p.pose.northing_m);
            let _ = writeln!(out, "{},{s:.9},{e:.9},{n:.9},{z}", i + 1);
        }
    }
    out
}

fn check(python: &str, name: &str, alignments: &[Alignment], crs: Option<&str>) {
    let dir = tempfile::tempdir().unwrap();
    let xodr = dir.path().join(format!("{name}.xodr"));
    let csv = dir.path().join(format!("{name}.csv"));
    let options =
        WriteOptions { crs: crs.map(str::to_owned), drive_id: Some(name.into()), ..WriteOptions::default() };
    write_file(&xodr, alignments, &options).unwrap();
    std::fs::write(&csv, samples_csv(alignments)).unwrap();
    let out = Command::new(python)
        .arg(repo().join(".ci/checks/xodr_check.py"))
        .args([&xodr, &csv])
        .output()
        .expect("runs python3");
    let stdout = String::from_utf8_lossy(&out.stdout);
    println!("{stdout}");
    assert!(out.status.success(), "{name}: {stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("0 problems") && stdout.contains("max plan"), "{stdout}");
}

#[test]
fn asam_checker_and_independent_evaluator_accept_our_output() {
    let python = match python() {
        Ok(py) => py,
        Err(why) => {
            println!("skipping: no python imports qc_opendrive and scipy ({why}); pip install asam-qc-opendrive scipy");
            return;
        }
    };
    let track = trasse_sim::load_track(&repo().join("examples/tracks/thesis-ch5.toml")).unwrap();
    check(&python, "thesis-ch5", &[track.alignment], None);
    let bc001 = repo().join("../shared/data/real/landxml/BC001_Alignment.xml");
    if bc001.exists() {
        check(&python, "BC001", &trasse_export_landxml::read_file(&bc001).unwrap(), None);
    } else {
        println!("skipping BC001: {} not found", bc001.display());
    }
}
