//! Runs every file of the nasty-input corpus (`tests/corpus/` at the repository root)
//! through its parser, strict and lenient: errors (naming the file) or counted skips,
//! never a panic, and the `ok-*` files accepted. See `tests/corpus/README.md`.

use std::path::{Path, PathBuf};
use trasse_core::Result;
use trasse_import::text::ParseStats;
use trasse_import::ImportOptions;

/// Parses one corpus file; `Ok` gives the number of skipped lines/records.
fn run(kind: &str, path: &Path, lenient: bool) -> Result<u64> {
    let o = ImportOptions { lenient };
    let data = std::fs::read(path).unwrap();
    let skipped = |s: &ParseStats| s.bad_lines + s.duplicate_times + s.backward_times;
    Ok(match kind {
        "abs" => skipped(&trasse_import::abs::parse_abs(&data, path, &o, 65536)?.1),
        "abs_time" => skipped(&trasse_import::abs_time::parse_abs_time(&data, path, &o)?.1),
        "motion_txt" => skipped(&trasse_import::motion_txt::parse_motion_txt(&data, path, &o)?.1),
        "motion_bin" => skipped(&trasse_import::motion_bin::parse_motion_bin(&data, path, &o)?.1),
        "mpevent" => skipped(&trasse_import::mpevent::parse_mpevent(&data, path, &o)?.1),
        "posevent" => skipped(&trasse_import::posevent::parse_posevent(&data, path, &o)?.1),
        "sbet" => skipped(&trasse_import::sbet::parse_sbet(&data, path, &o)?.1),
        "nmea" => skipped(&trasse_import::nmea::parse_nmea(&data, path, &o)?.1),
        "traj_csv" => skipped(&trasse_import::traj_csv::parse_trajectory_csv(&data, path, None, &o)?.1),
        "drive_toml" => {
            trasse_import::manifest::read_manifest(path)?;
            0
        }
        "van_toml" => {
            trasse_import::manifest::read_van(path)?;
            0
        }
        "npy" => {
            trasse_import::comma2k19::npy::parse_f64(&data, path)?;
            0
        }
        other => panic!("corpus directory {other} has no parser"),
    })
}

#[test]
fn every_corpus_file_is_rejected_counted_or_accepted_as_named() {
    let root = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/corpus"));
    let mut dirs: Vec<_> =
        std::fs::read_dir(&root).unwrap().map(|e| e.unwrap().path()).filter(|p| p.is_dir()).collect();
    dirs.sort();
    assert!(dirs.len() >= 12, "corpus directories: {dirs:?}");
    let mut checked = 0;
    for dir in dirs {
        let kind = dir.file_name().unwrap().to_str().unwrap().to_string();
        if kind == "landxml" {
            continue; // read by trasse-export-landxml's tests/corpus.rs
        }
        let mut files: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).collect();
        files.sort();
        for f in files {
            let name = f.file_name().unwrap().to_str().unwrap().to_string();
            let strict = run(&kind, &f, false);
            let lenient = run(&kind, &f, true);
            if name.starts_with("ok-") {
                assert_eq!(strict.as_ref().ok(), Some(&0), "{kind}/{name}: {strict:?}");
                assert_eq!(lenient.as_ref().ok(), Some(&0), "{kind}/{name}: {lenient:?}");
            } else if name.starts_with("skip-") {
                assert!(strict.as_ref().is_ok_and(|n| *n > 0), "{kind}/{name}: {strict:?}");
            } else {
                let e = strict.expect_err(&format!("{kind}/{name} must be an error in strict mode"));
                assert!(e.to_string().contains(&name), "{kind}/{name}: error must name the file: {e}");
                match lenient {
                    Ok(n) => assert!(n > 0, "{kind}/{name}: lenient accepted without counting"),
                    Err(e) => assert!(e.to_string().contains(&name), "{kind}/{name}: {e}"),
                }
            }
            checked += 1;
        }
    }
    assert!(checked >= 130, "only {checked} corpus files");
}
