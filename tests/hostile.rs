//! Hostile and implausible input end to end (issue 21): each case made from the example
//! drive (`examples/drives/short`) by changing one thing, run through the binary. A
//! drive folder never chooses where outputs go; no input makes a command panic, abort
//! or run on; an implausible setting is refused naming the key, the value and the range
//! (exit 2) or warned about from what the data show; concurrent batches on one database
//! lose no drive. The parser-level cases are the corpus in `tests/corpus/`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn trasse(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_trasse")).args(args).output().expect("trasse runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A copy of the example drive in `dir/name`, with `edit` applied to it.
fn drive(dir: &Path, name: &str, edit: impl FnOnce(&Path)) -> PathBuf {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/drives/short");
    let d = dir.join(name);
    std::fs::create_dir_all(&d).unwrap();
    for e in std::fs::read_dir(&src).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), d.join(e.file_name())).unwrap();
    }
    edit(&d);
    d
}

/// Replaces `from` by `to` in the drive's file `name` (which must contain it).
fn replace(d: &Path, name: &str, from: &str, to: &str) {
    let p = d.join(name);
    let text = std::fs::read_to_string(&p).unwrap();
    assert!(text.contains(from), "{name} has no {from:?}");
    std::fs::write(&p, text.replacen(from, to, 1)).unwrap();
}

/// Every file under `dir`, recursively.
fn files_under(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// `convert` of the drive into `out`: its output, and the time it took.
fn convert(d: &Path, out: &Path) -> (Output, Duration) {
    let t0 = Instant::now();
    let o = trasse(&["convert", d.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    (o, t0.elapsed())
}

/// `convert` must refuse the drive as bad input (exit 2) within seconds, with every
/// `wanted` text in its message, and write nothing.
fn refused(d: &Path, wanted: &[&str]) {
    let out = d.parent().unwrap().join(format!("{}.out", d.file_name().unwrap().to_string_lossy()));
    let (o, took) = convert(d, &out);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{}: {e}", d.display());
    for w in wanted {
        assert!(e.contains(w), "{}: expected {w:?} in: {e}", d.display());
    }
    assert!(took < Duration::from_secs(10), "{}: took {took:?}", d.display());
    assert!(!out.exists() || files_under(&out).is_empty(), "{}: wrote {:?}", d.display(), files_under(&out));
}

#[test]
fn a_drive_id_never_chooses_where_outputs_go() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().join("a/b/c");
    std::fs::create_dir_all(&root).unwrap();
    let d =
        drive(&root, "evil", |d| replace(d, "drive.toml", "id = \"sim-short-seed1\"", "id = \"../../evil\""));
    let out = root.join("x.out");
    let (o, _) = convert(&d, &out);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let before: Vec<PathBuf> = files_under(tmp.path()).into_iter().filter(|p| !p.starts_with(&out)).collect();
    let inputs = files_under(&d);
    assert_eq!(before, inputs, "only the drive's own files lie outside --out");
    let written = files_under(&out);
    assert_eq!(written.len(), 6, "the five default formats and the README: {written:?}");
    for p in &written {
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        assert!(name.starts_with("___.__evil-") && !name.contains(".."), "{name}");
        assert_eq!(p.parent(), Some(out.as_path()));
    }
    // The id itself is data: the LandXML names the alignment with it.
    let xml = written.iter().find(|p| p.extension().is_some_and(|e| e == "xml")).unwrap();
    assert!(std::fs::read_to_string(xml).unwrap().contains("name=\"../../evil\""));

    // An empty id or one with a control character is refused (it could be no file name
    // and no XML attribute).
    let d = drive(tmp.path(), "empty-id", |d| replace(d, "drive.toml", "\"sim-short-seed1\"", "\"\""));
    refused(&d, &["drive.toml: expected [drive] id a name of 1 to 200 characters", "empty"]);
    let d =
        drive(tmp.path(), "bell-id", |d| replace(d, "drive.toml", "\"sim-short-seed1\"", "\"a\\u0007b\""));
    refused(&d, &["control character (U+0007)"]);
}

#[test]
fn non_regular_and_missing_inputs_are_refused_at_once() {
    let tmp = tempfile::tempdir().unwrap();
    let d = drive(tmp.path(), "dev-zero", |d| {
        replace(d, "drive.toml", "van = \"van.toml\"", "van = \"/dev/zero\"")
    });
    refused(&d, &["drive.toml: expected [drive] van naming a regular file", "/dev/zero: a character device"]);
    let d =
        drive(tmp.path(), "nope", |d| replace(d, "drive.toml", "van = \"van.toml\"", "van = \"nope.toml\""));
    refused(&d, &["drive.toml: expected [drive] van naming an existing file", "nope.toml"]);
    let d = drive(tmp.path(), "dir-abs", |d| {
        std::fs::create_dir(d.join("logs")).unwrap();
        replace(d, "drive.toml", "abs = \"AUTO1.DAT\"", "abs = \"logs\"");
    });
    refused(&d, &["[files] abs naming a regular file", "a directory"]);
    // compare names a directory as one.
    let o = trasse(&["compare", tmp.path().to_str().unwrap(), d.join("truth.json").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("expected a regular file as an alignment file, found a directory"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn implausible_van_and_manifest_values_name_key_value_and_range() {
    let tmp = tempfile::tempdir().unwrap();
    let van =
        |name: &str, from: &str, to: &str| drive(tmp.path(), name, |d| replace(d, "van.toml", from, to));
    refused(
        &van("scale", "fr = 0.03662", "fr = 1e-300"),
        &["van.toml: expected abs.scale_factor_m_per_pulse.fr between 0.001 and 1 m/pulse, found 1e-300"],
    );
    refused(
        &van("threshold", "threshold_speed_mps = 0.367", "threshold_speed_mps = 1e9"),
        &["abs.threshold_speed_mps between 0 and 5 m/s, found 1000000000"],
    );
    refused(
        &van("track", "track_width_m = 1.72", "track_width_m = 1e9"),
        &["vehicle.track_width_m between 0.5 and 5 m, found 1000000000"],
    );
    refused(
        &van("modulus", "counter_modulus = 65536", "counter_modulus = 1099511627776"),
        &["abs.counter_modulus between 2 and 4294967296"],
    );
    let d = drive(tmp.path(), "a0", |d| replace(d, "drive.toml", "[sync]\n", "[sync]\nimu_a0 = -1e9\n"));
    refused(&d, &["drive.toml: expected [sync] imu_a0 between -1300000 and 1300000 s, found -1000000000"]);
    // The sync pulses went to POSEVENT channel 2; drive.toml naming channel 1 is refused
    // from what the pulses show.
    let d = drive(tmp.path(), "channel", |d| {
        replace(d, "drive.toml", "pos_event_channel = 2", "pos_event_channel = 1")
    });
    refused(&d, &["[sync] pos_event_channel: = 1", "set pos_event_channel = 2"]);
}

#[test]
fn unusual_values_are_converted_with_warnings_from_the_data() {
    let tmp = tempfile::tempdir().unwrap();
    let warned = |name: &str, file: &str, from: &str, to: &str, wanted: &[&str]| {
        let d = drive(tmp.path(), name, |d| replace(d, file, from, to));
        let (o, _) = convert(&d, &tmp.path().join(format!("{name}.out")));
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(0), "{name}: {e}");
        for w in wanted {
            assert!(e.contains(w), "{name}: expected {w:?} in: {e}");
        }
    };
    // The example's counters stay below 40 821: 16-bit counters.
    warned(
        "mod-1e9",
        "van.toml",
        "counter_modulus = 65536",
        "counter_modulus = 1000000000",
        &["counter_modulus = 1000000000 is not a power of two", "stay below 65536"],
    );
    warned(
        "mod-2-32",
        "van.toml",
        "counter_modulus = 65536",
        "counter_modulus = 4294967296",
        &["if they are 16-bit counters, set counter_modulus = 65536"],
    );
    warned(
        "gyro",
        "van.toml",
        "gyro_sign = 1",
        "gyro_sign = -1",
        &["the gyro turns against the rear wheels", "gyro_sign is probably wrong"],
    );
}

#[test]
fn absurd_times_fail_at_import_naming_file_line_and_field() {
    let tmp = tempfile::tempdir().unwrap();
    let d = drive(tmp.path(), "t1e308", |d| {
        let p = d.join("AUTO1.DAT");
        let text = std::fs::read_to_string(&p).unwrap();
        let (head, last) = text.trim_end().rsplit_once('\n').unwrap();
        let rest = last.split_once(' ').unwrap().1;
        std::fs::write(&p, format!("{head}\n1e308 {rest}\n")).unwrap();
    });
    let lines = std::fs::read_to_string(d.join("AUTO1.DAT")).unwrap().lines().count();
    refused(
        &d,
        &[
            &format!("AUTO1.DAT:{lines} (byte "),
            "expected GPS time of week in seconds (column 1) within 0 … 1209600 s, found 1e308",
        ],
    );
    // inspect reports it the same way.
    let o = trasse(&["inspect", d.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains(&format!("AUTO1.DAT:{lines}")), "{}", stderr(&o));
}

/// A LandXML document with `geometry` in its CoordGeom.
fn landxml(geometry: &str) -> String {
    format!(
        "<?xml version=\"1.0\"?>\n<LandXML version=\"1.2\"><Units><Metric linearUnit=\"meter\"/></Units>\n\
         <Alignments><Alignment name=\"A\" staStart=\"0\"><CoordGeom>\n{geometry}\n</CoordGeom></Alignment>\
         </Alignments></LandXML>\n"
    )
}

#[test]
fn compare_never_aborts_or_runs_on() {
    let tmp = tempfile::tempdir().unwrap();
    let good = tmp.path().join("good.xml");
    std::fs::write(&good, landxml("<Line><Start>0 0</Start><End>100 0</End></Line>")).unwrap();
    let depth = 200_000;
    let cases = [
        ("deep.xml", format!("<LandXML>{}{}</LandXML>", "<a>".repeat(depth), "</a>".repeat(depth)), "nested at most 256 deep"),
        (
            "spiral.xml",
            landxml(
                "<Spiral spiType=\"clothoid\" length=\"1e9\" radiusStart=\"INF\" radiusEnd=\"200\" rot=\"cw\">\
                 <Start>0 0</Start><End>48 12</End></Spiral>",
            ),
            "length at most 100000 m on <Spiral>",
        ),
        (
            "start.xml",
            landxml("<Line><Start>1e308 1e308</Start><End>100 0</End></Line>"),
            "coordinates within ±100000000 m in <Start>",
        ),
    ];
    for (name, text, wanted) in cases {
        let p = tmp.path().join(name);
        std::fs::write(&p, text).unwrap();
        let t0 = Instant::now();
        let o = trasse(&["compare", good.to_str().unwrap(), p.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
        assert!(stderr(&o).contains(name) && stderr(&o).contains(wanted), "{name}: {}", stderr(&o));
        assert!(t0.elapsed() < Duration::from_secs(10), "{name}: {:?}", t0.elapsed());
    }
    // A JSON model gets the same limits.
    let json = tmp.path().join("long.json");
    let a = trasse_core::Alignment {
        name: "long".into(),
        crs: None,
        sta_start_m: 0.0,
        elements: vec![trasse_core::Element::line(trasse_core::Pose::new(0.0, 0.0, 0.0), 1e9).unwrap()],
        profile: None,
    };
    std::fs::write(&json, a.to_json()).unwrap();
    let o = trasse(&["compare", good.to_str().unwrap(), json.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("length 1000000000 m, more than 100000 m"), "{}", stderr(&o));
}

fn summary(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn a_batch_converts_the_good_drives_and_reports_the_bad_ones() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().join("root");
    let id = |d: &Path, id: &str| replace(d, "drive.toml", "\"sim-short-seed1\"", &format!("\"{id}\""));
    drive(&root, "good1", |d| id(d, "good1"));
    drive(&root, "good2", |d| id(d, "good2"));
    drive(&root, "evil", |d| id(d, "../../evil"));
    drive(&root, "zero", |d| {
        id(d, "zero");
        replace(d, "drive.toml", "van = \"van.toml\"", "van = \"/dev/zero\"");
    });
    let out = tmp.path().join("net/out");
    // A temporary file of a killed run (no process has pid 99999999).
    std::fs::create_dir_all(&out).unwrap();
    let stale = out.join(".good1.gpkg.99999999.tmp");
    std::fs::write(&stale, b"half a GeoPackage").unwrap();
    let t0 = Instant::now();
    let o = trasse(&["batch", root.to_str().unwrap(), "--out", out.to_str().unwrap(), "--jobs", "10000"]);
    assert!(t0.elapsed() < Duration::from_secs(60), "{:?}", t0.elapsed());
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("warning: --jobs 10000 is more than 8 per CPU"), "{}", stderr(&o));
    let s = summary(&out.join("batch-summary.json"));
    assert_eq!((s["converted"].as_u64(), s["failed"].as_u64()), (Some(3), Some(1)), "{s}");
    assert!(s["jobs"].as_u64().unwrap() <= 4, "{s}");
    let bad = s["results"].as_array().unwrap().iter().find(|r| r["status"] == "failed").unwrap();
    assert!(bad["dir"].as_str().unwrap().ends_with("zero"), "{bad}");
    assert!(bad["error"].as_str().unwrap().contains("/dev/zero: a character device"), "{bad}");
    assert!(!stale.exists(), "the stale temporary file is removed");
    if Path::new("/proc/self").exists() {
        assert_eq!(s["removed_temporaries"][0].as_str(), stale.to_str());
    }
    // Nothing outside --out but the inputs; the evil drive's files inside it.
    let outside: Vec<PathBuf> = files_under(tmp.path())
        .into_iter()
        .filter(|p| !p.starts_with(&out) && !p.starts_with(&root))
        .collect();
    assert!(outside.is_empty(), "{outside:?}");
    assert!(files_under(&out).iter().any(|p| p.to_string_lossy().contains("___.__evil-")));
    // Each run's summary has its own name.
    let own: Vec<PathBuf> = files_under(&out)
        .into_iter()
        .filter(|p| p.file_name().unwrap().to_string_lossy().starts_with("batch-summary-"))
        .collect();
    assert_eq!(own.len(), 1, "{own:?}");
}

#[test]
fn two_concurrent_batches_on_one_database_lose_no_drive() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().join("root");
    let n = 6;
    for i in 1..=n {
        drive(&root, &format!("d{i}"), |d| {
            replace(d, "drive.toml", "\"sim-short-seed1\"", &format!("\"d{i}\""))
        });
    }
    let out = tmp.path().join("out");
    let run = || {
        Command::new(env!("CARGO_BIN_EXE_trasse"))
            .args(["batch", root.to_str().unwrap(), "--out", out.to_str().unwrap(), "--jobs", "2", "--quiet"])
            .spawn()
            .expect("trasse runs")
    };
    let (mut a, mut b) = (run(), run());
    let (ra, rb) = (a.wait().unwrap(), b.wait().unwrap());
    assert!(ra.success() && rb.success(), "{ra:?} {rb:?}");
    let c = rusqlite::Connection::open(out.join("network.gpkg")).unwrap();
    let drives: i64 = c.query_row("SELECT count(*) FROM drives", [], |r| r.get(0)).unwrap();
    assert_eq!(drives, n);
    let own: Vec<PathBuf> = files_under(&out)
        .into_iter()
        .filter(|p| p.file_name().unwrap().to_string_lossy().starts_with("batch-summary-"))
        .collect();
    assert_eq!(own.len(), 2, "each run keeps its own summary: {own:?}");
    for p in own {
        let s = summary(&p);
        assert_eq!(s["failed"].as_u64(), Some(0), "{s}");
        assert_eq!(s["drives"].as_u64(), Some(n as u64), "{s}");
    }
}
