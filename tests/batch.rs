//! End-to-end tests of `trasse batch`: a run killed mid-way leaves a consistent
//! database and the next run finishes the work; unchanged drives are skipped, changed
//! ones redone; a bad drive fails alone.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_trasse"))
}

fn trasse(args: &[&str]) -> Output {
    bin().args(args).output().expect("trasse runs")
}

/// Simulates `n` two-minute drives of the short track (seeds 1..=n) under `root/d<seed>`.
fn simulate_drives(root: &Path, n: u64) -> Vec<PathBuf> {
    let track = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/tracks/short.toml");
    (1..=n)
        .map(|seed| {
            let dir = root.join(format!("d{seed}"));
            let out = trasse(&[
                "simulate",
                "--track",
                track.to_str().unwrap(),
                "--out",
                dir.to_str().unwrap(),
                "--seed",
                &seed.to_string(),
                "--minutes",
                "2",
                "--imu-binary",
            ]);
            assert!(out.status.success(), "simulate: {}", String::from_utf8_lossy(&out.stderr));
            dir
        })
        .collect()
}

fn summary(out_dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out_dir.join("batch-summary.json")).unwrap()).unwrap()
}

/// Checks the database: SQLite integrity, and every table's rows belong to a drive of
/// the `drives` table that has all its layers (no half-written drive). Returns the drive ids.
fn check_db(db: &Path) -> Vec<String> {
    let c = rusqlite::Connection::open(db).unwrap();
    let ok: String = c.query_row("PRAGMA integrity_check", [], |r| r.get(0)).unwrap();
    assert_eq!(ok, "ok");
    let ids = |sql: &str| -> Vec<String> {
        let mut st = c.prepare(sql).unwrap();
        let mut v: Vec<String> = st.query_map([], |r| r.get(0)).unwrap().map(Result::unwrap).collect();
        v.sort();
        v
    };
    let drives = ids("SELECT drive_id FROM drives");
    for table in ["alignment_elements", "trajectory", "curvature", "tangent_points"] {
        assert_eq!(ids(&format!("SELECT DISTINCT drive_id FROM {table}")), drives, "table {table}");
    }
    drives
}

#[test]
fn killed_run_leaves_a_consistent_database_and_the_next_run_finishes() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().join("drives");
    let out_dir = tmp.path().join("net");
    let n = 6;
    simulate_drives(&root, n);
    let db = out_dir.join("network.gpkg");
    let args =
        ["batch", root.to_str().unwrap(), "--out", out_dir.to_str().unwrap(), "--jobs", "1", "--quiet"];

    // Kill (SIGKILL, no chance to clean up) as soon as the first drive is committed.
    let mut child = bin().args(args).stdout(Stdio::null()).stderr(Stdio::null()).spawn().unwrap();
    let deadline = Instant::now() + Duration::from_secs(120);
    while !db.exists() {
        assert!(child.try_wait().unwrap().is_none(), "batch finished before it could be interrupted");
        assert!(Instant::now() < deadline, "no database after 120 s");
        std::thread::sleep(Duration::from_millis(2));
    }
    assert!(child.try_wait().unwrap().is_none(), "batch finished before it could be interrupted");
    child.kill().unwrap();
    child.wait().unwrap();
    let done = check_db(&db);
    assert!(!done.is_empty() && done.len() < n as usize, "killed mid-way: {done:?}");

    // The next run converts exactly the rest and skips what was committed.
    let out = trasse(&args);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let s = summary(&out_dir);
    assert_eq!(s["drives"], n);
    assert_eq!(s["skipped"].as_u64().unwrap(), done.len() as u64, "{s}");
    assert_eq!(s["converted"].as_u64().unwrap(), n - done.len() as u64);
    let all = check_db(&db);
    let expected: Vec<String> = (1..=n).map(|i| format!("sim-short-seed{i}")).collect();
    assert_eq!(all, expected);

    // Nothing changed: everything is skipped, the database is untouched.
    let before = std::fs::read(&db).unwrap();
    let out = trasse(&args);
    assert_eq!(out.status.code(), Some(0));
    assert_eq!(summary(&out_dir)["skipped"], n);
    assert_eq!(std::fs::read(&db).unwrap(), before);
}

#[test]
fn failures_are_isolated_and_changes_are_redone() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().join("drives");
    let out_dir = tmp.path().join("out");
    let drives = simulate_drives(&root, 2);
    let bad = root.join("broken");
    std::fs::create_dir_all(&bad).unwrap();
    std::fs::write(bad.join("AUTO1.DAT"), "no pulses here\n").unwrap();
    let db = tmp.path().join("elsewhere.gpkg");
    let args = [
        "batch",
        root.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
        "--db",
        db.to_str().unwrap(),
        "--jobs",
        "2",
    ];

    let out = trasse(&args);
    assert_eq!(out.status.code(), Some(1), "a failed drive makes the run fail");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("1 of 3 drives failed"), "{err}");
    let s = summary(&out_dir);
    assert_eq!((s["converted"].as_u64(), s["failed"].as_u64()), (Some(2), Some(1)), "{s}");
    let failed: Vec<&serde_json::Value> =
        s["results"].as_array().unwrap().iter().filter(|r| r["status"] == "failed").collect();
    assert!(failed[0]["error"].as_str().unwrap().contains("AUTO1.DAT:1"), "{}", failed[0]);
    assert_eq!(check_db(&db), ["sim-short-seed1", "sim-short-seed2"]);
    for id in ["sim-short-seed1", "sim-short-seed2"] {
        for ext in ["xml", "gdf.csv", "adas.csv", "report.html"] {
            assert!(out_dir.join(format!("{id}.{ext}")).is_file(), "{id}.{ext}");
        }
    }

    // Fix the broken drive away, change one drive's van profile: only that one is redone.
    std::fs::remove_dir_all(&bad).unwrap();
    let van = drives[1].join("van.toml");
    let text = std::fs::read_to_string(&van).unwrap();
    std::fs::write(&van, format!("{text}\n# edited\n")).unwrap();
    let out = trasse(&args);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let s = summary(&out_dir);
    let status = |id: &str| {
        s["results"].as_array().unwrap().iter().find(|r| r["drive_id"] == id).unwrap()["status"].clone()
    };
    assert_eq!(
        (status("sim-short-seed1"), status("sim-short-seed2")),
        ("skipped".into(), "converted".into())
    );
    // A lost per-drive output makes its drive run again; other settings redo everything.
    std::fs::remove_file(out_dir.join("sim-short-seed1.report.html")).unwrap();
    trasse(&args);
    assert_eq!(summary(&out_dir)["converted"], 1);
    let mut with_crs = args.to_vec();
    with_crs.extend(["--crs", "EPSG:25832"]);
    trasse(&with_crs);
    assert_eq!(summary(&out_dir)["converted"], 2);
    assert_eq!(check_db(&db), ["sim-short-seed1", "sim-short-seed2"]);

    // A database in EPSG:25832 takes no drive in EPSG:31467: each drive fails before any
    // of its files is written, and the earlier files stay as they were.
    let files = |id: &str| -> Vec<Vec<u8>> {
        ["xml", "gdf.csv", "adas.csv", "report.html", "README.txt"]
            .iter()
            .map(|ext| std::fs::read(out_dir.join(format!("{id}.{ext}"))).unwrap())
            .collect()
    };
    let before = files("sim-short-seed1");
    let db_before = std::fs::read(&db).unwrap();
    let mut other_crs = args.to_vec();
    other_crs.extend(["--crs", "EPSG:31467"]);
    let out = trasse(&other_crs);
    assert_eq!(out.status.code(), Some(1), "{}", String::from_utf8_lossy(&out.stderr));
    let s = summary(&out_dir);
    assert_eq!(s["failed"], 2, "{s}");
    let err = s["results"][0]["error"].as_str().unwrap();
    assert!(err.contains("srs_id 25832"), "{err}");
    assert_eq!(files("sim-short-seed1"), before, "per-drive files byte-identical");
    assert_eq!(std::fs::read(&db).unwrap(), db_before, "database unchanged");
}

/// Four `batch --shard i/4` workers at once on one database (as a Kubernetes Indexed
/// Job or a Slurm array would start them): every drive converted by exactly one of
/// them, each worker's summary naming only its shard's drives, the database holding
/// each drive once, the same drives and elements as one worker gives; run again,
/// every worker skips its drives.
#[test]
fn four_shard_workers_convert_every_drive_exactly_once() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().join("drives");
    simulate_drives(&root, 6);
    let out = tmp.path().join("out");
    let db = out.join("network.gpkg");
    let workers = |round: &str| -> Vec<serde_json::Value> {
        let children: Vec<_> = (0..4)
            .map(|i| {
                let summary = out.join(format!("{round}-shard{i}.json"));
                bin()
                    .args(["batch", root.to_str().unwrap(), "--out", out.to_str().unwrap()])
                    .args(["--db", db.to_str().unwrap(), "--jobs", "1", "--quiet", "--format", "landxml"])
                    .args(["--shard", &format!("{i}/4"), "--summary", summary.to_str().unwrap()])
                    .stdout(Stdio::null())
                    .stderr(Stdio::piped())
                    .spawn()
                    .expect("trasse runs")
            })
            .collect();
        for c in children {
            let o = c.wait_with_output().unwrap();
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        }
        (0..4)
            .map(|i| {
                let text = std::fs::read_to_string(out.join(format!("{round}-shard{i}.json"))).unwrap();
                serde_json::from_str(&text).unwrap()
            })
            .collect()
    };
    let ids = |s: &serde_json::Value, status: &str| -> Vec<String> {
        s["results"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|r| r["status"] == status)
            .map(|r| r["drive_id"].as_str().unwrap().to_string())
            .collect()
    };
    let first = workers("first");
    let mut converted: Vec<String> = first.iter().flat_map(|s| ids(s, "converted")).collect();
    converted.sort();
    let all: Vec<String> = (1..=6).map(|k| format!("sim-short-seed{k}")).collect();
    assert_eq!(converted, all, "each drive converted by exactly one worker");
    for (i, s) in first.iter().enumerate() {
        assert_eq!(s["shard"]["index"], i as u64);
        assert_eq!(s["drives"].as_u64().unwrap() + s["other_shards_drives"].as_u64().unwrap(), 6, "{s}");
        for id in ids(s, "converted") {
            let shard = trasse_cli::batch::Shard { index: i as u32, count: 4 };
            assert!(shard.contains(&id), "{id} converted by worker {i}");
        }
    }
    assert_eq!(check_db(&db), all, "every drive once in the database");
    let elements = |db: &Path| -> i64 {
        let c = rusqlite::Connection::open(db).unwrap();
        c.query_row("SELECT count(*) FROM alignment_elements", [], |r| r.get(0)).unwrap()
    };
    // One worker over all drives gives the same database.
    let single_out = tmp.path().join("single");
    let single = trasse(&["batch", root.to_str().unwrap(), "--out", single_out.to_str().unwrap(), "--quiet"]);
    assert!(single.status.success(), "{}", String::from_utf8_lossy(&single.stderr));
    let single_db = single_out.join("network.gpkg");
    assert_eq!(check_db(&single_db), all);
    assert_eq!(elements(&db), elements(&single_db));
    // Again: nothing left to do in any shard.
    for s in workers("again") {
        assert!(ids(&s, "converted").is_empty() && ids(&s, "failed").is_empty(), "{s}");
    }
    assert_eq!(check_db(&db), all);
}
