//! End-to-end tests of `trasse convert`: a simulated drive from logs to every output,
//! the JSON summary, and exit codes and clean output directories on bad input.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn trasse(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_trasse")).args(args).output().expect("trasse runs")
}

fn short_track() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/tracks/short.toml")
}

/// The names of the files in `dir`, sorted.
fn names_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// Simulates the short track (the whole drive, binary IMU) into `dir`.
fn simulate(dir: &Path, seed: u64) {
    let out = trasse(&[
        "simulate",
        "--track",
        short_track().to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
        "--seed",
        &seed.to_string(),
        "--imu-binary",
    ]);
    assert!(out.status.success(), "simulate: {}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn converts_a_simulated_drive_to_every_output() {
    let tmp = tempfile::tempdir().unwrap();
    let drive = tmp.path().join("drive");
    let out_dir = tmp.path().join("out");
    simulate(&drive, 3);
    let out = trasse(&["convert", drive.to_str().unwrap(), "--out", out_dir.to_str().unwrap(), "--json"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    // stderr is not a terminal here: no progress bar, nothing at all on success.
    assert!(stderr.is_empty(), "{stderr}");
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON summary on stdout");
    let id = summary["drive_id"].as_str().unwrap();
    assert_eq!(id, "sim-short-seed3");
    let names = names_in(&out_dir);
    let expected: Vec<String> = ["README.txt", "adas.csv", "gdf.csv", "gpkg", "report.html", "xml"]
        .iter()
        .map(|e| format!("{id}.{e}"))
        .collect();
    assert_eq!(names, expected, "exactly the five outputs and their README, no temporary files");
    assert_eq!(summary["outputs"].as_array().unwrap().len(), 6);

    // Heights are orthometric (the GGA's altitude above sea level, separation 48.0 m)
    // and every output says so.
    let read = |ext: &str| std::fs::read_to_string(out_dir.join(format!("{id}.{ext}"))).unwrap();
    let xml = read("xml");
    assert!(xml.contains("verticalDatum=\"orthometric: geoid of the GNSS receiver"), "LandXML");
    assert!(
        read("adas.csv").lines().next().unwrap().ends_with(",elevation_orthometric_cm,direction"),
        "ADAS header"
    );
    assert!(read("gdf.csv").contains(",EL,") && read("gdf.csv").contains(",m (orthometric),"), "GDF EL unit");
    assert!(read("report.html").contains("orthometric heights above the geoid"), "report");
    let readme = read("README.txt");
    for needle in [
        "Heights: orthometric",
        "COUNTER-clockwise from grid north",
        "TRUE (geodetic)",
        "GRID distance",
        "positive for a LEFT",
        "- EL  elevation [m (orthometric)]",
        "sigmaPosition_m",
        "point scale factor",
    ] {
        assert!(readme.contains(needle), "README lacks {needle:?}:\n{readme}");
    }
    let truth: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(drive.join("truth.json")).unwrap()).unwrap();
    let true_start_m = truth["alignment"]["profile"]["pvis"][0]["elevation_m"].as_f64().unwrap() - 48.0;
    let pvi = xml.split("<PVI>").nth(1).unwrap().split('<').next().unwrap();
    let start_m: f64 = pvi.split_whitespace().nth(1).unwrap().parse().unwrap();
    assert!(
        (start_m - true_start_m).abs() < 3.0,
        "profile starts at {start_m} m, the truth at {true_start_m} m"
    );

    // The LandXML reads back to an alignment as long as the recovered one (the writer may
    // split a clothoid through zero curvature in two spirals); the track is 1500 m.
    let back = trasse_export_landxml::read_file(out_dir.join(format!("{id}.xml"))).unwrap();
    assert_eq!(back.len(), 1);
    assert!(back[0].elements.len() as u64 >= summary["elements"].as_u64().unwrap());
    let length = summary["length_m"].as_f64().unwrap();
    assert!((back[0].length_m() - length).abs() < 0.01, "{} vs {length}", back[0].length_m());
    assert!((length - 1500.0).abs() < 15.0, "recovered length {length}");
    assert_eq!(summary["trajectory_source"], "fused");
    // The drive has an SBET: the summary and the report carry the accuracy against it.
    let acc = summary["accuracy"].as_array().unwrap();
    let rms = acc.iter().find(|a| a["quantity"] == "horizontal position difference RMS").unwrap();
    assert!(rms["value"].as_f64().unwrap() < 5.0, "{rms}");
    let report = std::fs::read_to_string(out_dir.join(format!("{id}.report.html"))).unwrap();
    assert_eq!(report.matches("<svg").count(), 4);
    assert!(report.contains("horizontal position difference RMS") && report.contains("MOTION1.BIN"));

    // The GeoPackage's drives row records the inputs' SHA-256 and the input digest.
    let db = rusqlite::Connection::open(out_dir.join(format!("{id}.gpkg"))).unwrap();
    let (files, settings): (String, String) = db
        .query_row("SELECT source_files, settings FROM drives", [], |r| Ok((r.get(0)?, r.get(1)?)))
        .unwrap();
    assert!(files.contains("AUTO1.DAT") && files.contains("sha256"), "{files}");
    assert!(settings.contains(summary["input_sha256"].as_str().unwrap()), "{settings}");
    let datum: String = db.query_row("SELECT height_datum FROM drives", [], |r| r.get(0)).unwrap();
    assert!(datum.starts_with("orthometric heights"), "{datum}");
}

#[test]
fn format_subset_and_quiet() {
    let tmp = tempfile::tempdir().unwrap();
    let drive = tmp.path().join("d");
    let out_dir = tmp.path().join("o");
    simulate(&drive, 1);
    let out = trasse(&[
        "convert",
        drive.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
        "--format",
        "landxml,report",
        "--quiet",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.stdout.is_empty() && out.stderr.is_empty());
    let names = names_in(&out_dir);
    assert_eq!(names, ["sim-short-seed1.README.txt", "sim-short-seed1.report.html", "sim-short-seed1.xml"]);
}

#[test]
fn bad_input_exits_2_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let out_dir = tmp.path().join("o");
    let o = out_dir.to_str().unwrap();
    let missing = trasse(&["convert", "no/such/drive", "--out", o]);
    assert_eq!(missing.status.code(), Some(2));
    let err = String::from_utf8_lossy(&missing.stderr);
    assert!(err.contains("no/such/drive: does not exist"), "{err}");
    assert!(missing.stdout.is_empty());
    // With --json the error is a JSON object on stdout as well.
    let json = trasse(&["convert", "no/such/drive", "--out", o, "--json"]);
    assert_eq!(json.status.code(), Some(2));
    let v: serde_json::Value = serde_json::from_slice(&json.stdout).expect("a JSON error on stdout");
    assert_eq!(v["error"]["kind"], "bad_input");
    assert_eq!(v["error"]["exit_code"], 2);
    assert!(v["error"]["message"].as_str().unwrap().contains("does not exist"), "{v}");

    let bad = tmp.path().join("bad");
    std::fs::create_dir(&bad).unwrap();
    std::fs::write(bad.join("AUTO1.DAT"), "not an ABS record\n").unwrap();
    let b = bad.to_str().unwrap();
    let out = trasse(&["convert", b, "--out", o]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("AUTO1.DAT:1") && err.contains("import failed"), "{err}");

    let fmt = trasse(&["convert", b, "--out", o, "--format", "landxml,nope"]);
    assert_eq!(fmt.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&fmt.stderr).contains("unknown format \"nope\""));
    let crs = trasse(&["convert", b, "--out", o, "--crs", "EPSG:999999"]);
    assert_eq!(crs.status.code(), Some(2));
    let err = String::from_utf8_lossy(&crs.stderr);
    assert!(err.contains("EPSG:999999: unknown"), "{err}");
    let crs = trasse(&["convert", b, "--out", o, "--crs", "EPSG:9999"]);
    assert!(String::from_utf8_lossy(&crs.stderr).contains("EPSG:9999: unknown"));
    let crs = trasse(&["convert", b, "--out", o, "--crs", "UTM32"]);
    assert!(String::from_utf8_lossy(&crs.stderr).contains("expected an EPSG code"));
    let van = trasse(&["convert", b, "--out", o, "--van", "no/van.toml"]);
    assert_eq!(van.status.code(), Some(2));
    assert!(!out_dir.exists() || std::fs::read_dir(&out_dir).unwrap().next().is_none(), "nothing written");
}

/// Every file in `dir` with its bytes, sorted by name.
fn contents_of(dir: &Path) -> Vec<(String, Vec<u8>)> {
    names_in(dir).into_iter().map(|n| (n.clone(), std::fs::read(dir.join(&n)).unwrap_or_default())).collect()
}

#[test]
fn an_output_that_cannot_be_written_fails_the_whole_run() {
    let tmp = tempfile::tempdir().unwrap();
    let drive = tmp.path().join("d");
    let out_dir = tmp.path().join("o");
    simulate(&drive, 2);
    // A directory where the LandXML file should go: that format cannot be written, and
    // (all or nothing) neither is any other.
    std::fs::create_dir_all(out_dir.join("sim-short-seed2.xml")).unwrap();
    let out = trasse(&["convert", drive.to_str().unwrap(), "--out", out_dir.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1), "an I/O failure, not bad input");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("export failed") && err.contains("sim-short-seed2.xml: "), "{err}");
    // The reason once, though the I/O error is both in the message and its source.
    let after = err.rsplit(".xml: ").next().unwrap().trim();
    let reason = after.split(": ").next().unwrap();
    assert_eq!(err.matches(reason).count(), 1, "{err}");
    assert_eq!(names_in(&out_dir), ["sim-short-seed2.xml"], "no other output, no temporary file");
}

#[test]
fn a_rerun_in_another_crs_leaves_the_earlier_outputs_byte_identical() {
    let tmp = tempfile::tempdir().unwrap();
    let drive = tmp.path().join("d");
    let out_dir = tmp.path().join("o");
    simulate(&drive, 5);
    let (d, o) = (drive.to_str().unwrap(), out_dir.to_str().unwrap());
    let first = trasse(&["convert", d, "--out", o, "--quiet"]);
    assert_eq!(first.status.code(), Some(0), "{}", String::from_utf8_lossy(&first.stderr));
    let before = contents_of(&out_dir);
    assert_eq!(before.len(), 6, "{:?}", names_in(&out_dir));
    // The GeoPackage holds EPSG:25832 layers: a drive in Gauss-Krüger zone 3 cannot go in.
    let again = trasse(&["convert", d, "--out", o, "--crs", "EPSG:31467"]);
    let err = String::from_utf8_lossy(&again.stderr);
    assert_eq!(again.status.code(), Some(2), "{err}");
    assert!(err.contains("sim-short-seed5.gpkg") && err.contains("srs_id 25832"), "{err}");
    assert_eq!(contents_of(&out_dir), before, "every earlier output byte-identical, nothing added");
    // Without the GeoPackage the same run goes through, every format in the new CRS.
    let other =
        trasse(&["convert", d, "--out", o, "--crs", "EPSG:31467", "--format", "landxml,gdf", "--quiet"]);
    assert_eq!(other.status.code(), Some(0), "{}", String::from_utf8_lossy(&other.stderr));
    let xml = std::fs::read_to_string(out_dir.join("sim-short-seed5.xml")).unwrap();
    assert!(xml.contains("31467"), "the LandXML is in the new CRS");
    assert_eq!(names_in(&out_dir).len(), 6, "no temporary file");
}

#[test]
fn a_folder_of_drives_is_pointed_at_its_drives() {
    let tmp = tempfile::tempdir().unwrap();
    let day = tmp.path().join("day");
    let out_dir = tmp.path().join("o");
    simulate(&day.join("route").join("a"), 1);
    let one = trasse(&["convert", day.to_str().unwrap(), "--out", out_dir.to_str().unwrap()]);
    assert_eq!(one.status.code(), Some(2));
    let err = String::from_utf8_lossy(&one.stderr);
    let drive = day.join("route").join("a");
    assert!(err.contains(&format!("the drive is {}", drive.display())), "{err}");
    // The other commands that read a drive say the same, with their own command line.
    let t = tmp.path().join("t.csv");
    for args in [vec!["inspect"], vec!["georef", "--out", t.to_str().unwrap()]] {
        let o = trasse(&[&args[..1], &[day.to_str().unwrap()], &args[1..]].concat());
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(&format!("`trasse {} {}", args[0], drive.display())), "{err}");
    }
    assert!(!t.exists());
    simulate(&day.join("b"), 2);
    let two = trasse(&["convert", day.to_str().unwrap(), "--out", out_dir.to_str().unwrap()]);
    assert_eq!(two.status.code(), Some(2));
    let err = String::from_utf8_lossy(&two.stderr);
    assert!(err.contains("2 drives below it") && err.contains("trasse batch"), "{err}");
    assert!(!out_dir.exists(), "nothing written");
}

#[test]
fn warnings_go_to_stderr_and_the_summary_unless_quiet() {
    let tmp = tempfile::tempdir().unwrap();
    let drive = tmp.path().join("d");
    let out_dir = tmp.path().join("o");
    simulate(&drive, 4);
    let (d, o) = (drive.to_str().unwrap(), out_dir.to_str().unwrap());
    let args = ["convert", d, "--out", o, "--format", "landxml", "--crs", "EPSG:3857", "--json"];
    let out = trasse(&args);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let stderr = String::from_utf8_lossy(&out.stderr);
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let warnings: Vec<&str> =
        summary["warnings"].as_array().unwrap().iter().map(|w| w.as_str().unwrap()).collect();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(warnings[0].starts_with("georef: EPSG:3857 scales ground distances by 1.5"), "{warnings:?}");
    assert_eq!(stderr.trim_end(), format!("warning: {}", warnings[0]));
    let quiet = trasse(&[&args[..], &["--quiet"]].concat());
    assert_eq!(quiet.status.code(), Some(0));
    assert!(quiet.stderr.is_empty(), "{}", String::from_utf8_lossy(&quiet.stderr));

    // A line a lenient import skipped is a warning too.
    let abs = drive.join("AUTO1.DAT");
    let mut text = std::fs::read_to_string(&abs).unwrap();
    let at = text.match_indices('\n').nth(99).unwrap().0 + 1;
    text.insert_str(at, "garbage here\n");
    std::fs::write(&abs, text).unwrap();
    let lenient = trasse(&["convert", d, "--out", o, "--format", "landxml", "--lenient"]);
    assert_eq!(lenient.status.code(), Some(0), "{}", String::from_utf8_lossy(&lenient.stderr));
    let stderr = String::from_utf8_lossy(&lenient.stderr);
    assert_eq!(stderr.trim_end(), "warning: import: AUTO1.DAT: skipped lines: 1 malformed");
}

#[test]
fn a_wrong_counter_modulus_is_named_instead_of_driven() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path().join("d");
    simulate(&d, 2);
    // Counters that start 5536 pulses short of the wrap, so every wheel wraps at 65536
    // about 200 m into the drive.
    let abs = std::fs::read_to_string(d.join("AUTO1.DAT")).unwrap();
    let shifted: String = abs
        .lines()
        .map(|l| {
            let mut f: Vec<String> = l.split(' ').map(str::to_string).collect();
            for c in &mut f[1..5] {
                *c = ((c.parse::<u64>().unwrap() + 60_000) % 65_536).to_string();
            }
            f.join(" ") + "\n"
        })
        .collect();
    let rear_right = |l: &str| l.split(' ').nth(3).unwrap().parse::<u64>().unwrap();
    let lines: Vec<&str> = shifted.lines().collect();
    assert!(rear_right(lines[0]) == 60_000 && rear_right(lines[lines.len() - 1]) < 60_000, "wraps");
    std::fs::write(d.join("AUTO1.DAT"), shifted).unwrap();
    let t = tmp.path().join("t.csv");
    let georef = trasse(&["georef", d.to_str().unwrap(), "--out", t.to_str().unwrap()]);
    assert!(georef.status.success(), "the right modulus: {}", String::from_utf8_lossy(&georef.stderr));

    let van = std::fs::read_to_string(d.join("van.toml")).unwrap();
    assert!(van.contains("counter_modulus = 65536"), "{van}");
    std::fs::write(d.join("van.toml"), van.replace("counter_modulus = 65536", "counter_modulus = 1048576"))
        .unwrap();
    let out_dir = tmp.path().join("o");
    let out = trasse(&["convert", d.to_str().unwrap(), "--out", out_dir.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("wrap at 65536, not at the van profile's counter_modulus = 1048576"), "{err}");
    assert!(!out_dir.exists() || names_in(&out_dir).is_empty(), "nothing written");
}
