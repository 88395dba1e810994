//! Nightly batch: every drive under a root converted in parallel into one GeoPackage
//! network database, skipping drives whose inputs and settings have not changed.
//!
//! Safety: each drive's per-drive files are written atomically, then its rows go into
//! the database in one SQLite transaction (`trasse-export-gpkg` upserts by `drive_id`),
//! with database writes serialised by a mutex. The `drives` row — holding the input
//! digest — is part of that transaction, so a drive counts as done exactly when its
//! transaction committed; a killed run leaves the database as of the last commit and the
//! next run redoes the rest. A failing or panicking drive is reported and the others go on.

use crate::pipeline::{self, Settings, Stage, Written, INPUT_DIGEST_KEY};
use rayon::prelude::*;
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;
use trasse_core::registry::Registry;

/// Options of a batch run.
#[derive(Debug, Clone)]
pub struct BatchOptions {
    /// Root directory searched for drives.
    pub root: PathBuf,
    /// Output directory of the per-drive files.
    pub out_dir: PathBuf,
    /// The GeoPackage network database.
    pub db: PathBuf,
    /// Worker threads.
    pub jobs: usize,
    /// Per-drive exporters (`gpkg` is the database and is always written).
    pub formats: Vec<String>,
    /// Processing settings of every drive.
    pub settings: Settings,
    /// Convert even drives that are unchanged.
    pub force: bool,
    /// Only the drives of this shard (one worker of several on one database).
    pub shard: Option<Shard>,
}

/// One of `count` shards of a drive list: the drives whose id's FNV-1a hash is
/// `index` modulo `count` (`--shard index/count`, index from 0 as a Kubernetes Indexed
/// Job's `JOB_COMPLETION_INDEX` and a Slurm array's `--array=0-(n-1)` count). The
/// assignment depends on the drive id alone, not on which drives a worker finds or
/// in what order, so `n` workers over the same drives take each exactly once.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct Shard {
    /// This shard, `0..count`.
    pub index: u32,
    /// Number of shards.
    pub count: u32,
}

impl Shard {
    /// Parses `i/n` with `0 ≤ i < n`.
    pub fn parse(text: &str) -> Result<Shard, String> {
        let bad = || format!("--shard {text:?}: expected I/N with 0 ≤ I < N, e.g. 0/4 … 3/4");
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let (index, count): (u32, u32) =
            (i.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// Whether the drive `drive_id` is this shard's.
    pub fn contains(&self, drive_id: &str) -> bool {
        // FNV-1a, 64 bit: stable across builds and platforms (std's hasher is not).
        let hash = drive_id
            .bytes()
            .fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3));
        hash % u64::from(self.count) == u64::from(self.index)
    }
}

/// The id a drive directory is sharded by: its drive id
/// ([`trasse_import::drive_id`]), or the directory's name where that cannot be read
/// (converting it then says why).
pub fn shard_key(dir: &Path) -> String {
    trasse_import::drive_id(dir).unwrap_or_else(|| {
        dir.file_name().map_or_else(|| dir.display().to_string(), |n| n.to_string_lossy().into_owned())
    })
}

/// The drives of a run: [`find_drives`] under the root, those of `o.shard` alone
/// when it is set; and how many the other shards have.
pub fn drives_of(o: &BatchOptions) -> std::io::Result<(Vec<PathBuf>, usize)> {
    let all = find_drives(&o.root, &o.out_dir)?;
    let Some(shard) = o.shard else { return Ok((all, 0)) };
    let total = all.len();
    let mine: Vec<PathBuf> = all.into_iter().filter(|d| shard.contains(&shard_key(d))).collect();
    let others = total - mine.len();
    Ok((mine, others))
}

/// What happened to one drive.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Converted and written.
    Converted,
    /// Unchanged since the last run.
    Skipped,
    /// Failed; the database holds its previous rows, if any.
    Failed,
}

/// One drive's line of the run summary.
#[derive(Debug, Clone, serde::Serialize)]
pub struct DriveResult {
    /// The drive directory.
    pub dir: PathBuf,
    /// Drive id, when known.
    pub drive_id: Option<String>,
    /// Outcome.
    pub status: Status,
    /// Why it failed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// Digest of inputs and settings.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub input_sha256: Option<String>,
    /// Elements recovered.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub elements: Option<usize>,
    /// Files written.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub outputs: Vec<Written>,
    /// What the user should know about a converted drive (as `convert` shows them).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
    /// Wall time of this drive, s.
    pub seconds: f64,
    /// Of that, waiting for the database lock (another worker or run writing its drive), s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub db_wait_s: Option<f64>,
    /// Of that, writing the drive's transaction into the database (serialised), s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub db_write_s: Option<f64>,
}

/// The run summary (`batch-summary-<time>-<pid>.json`, copied to `batch-summary.json`).
#[derive(Debug, Clone, serde::Serialize)]
pub struct BatchSummary {
    /// Software version.
    pub software: String,
    /// The root searched.
    pub root: PathBuf,
    /// The database written.
    pub db: PathBuf,
    /// Worker threads (at most one per drive).
    pub jobs: usize,
    /// The shard this run converted (`--shard`), when it was one of several.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shard: Option<Shard>,
    /// Drives found under the root that belong to other shards (not counted in `drives`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub other_shards_drives: Option<usize>,
    /// Temporary files of killed runs removed before this one started.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub removed_temporaries: Vec<PathBuf>,
    /// Drives found.
    pub drives: usize,
    /// Drives converted.
    pub converted: usize,
    /// Drives skipped as unchanged.
    pub skipped: usize,
    /// Drives failed.
    pub failed: usize,
    /// Wall time of the run, s.
    pub seconds: f64,
    /// Per drive, in directory order.
    pub results: Vec<DriveResult>,
}

/// Whether `dir` holds a drive: a `drive.toml`, a comma2k19 segment, or any file of the
/// default name patterns (an ambiguous one too: converting it then says what is wrong).
pub fn is_drive(dir: &Path) -> bool {
    dir.join("drive.toml").is_file()
        || trasse_import::comma2k19::is_segment(dir)
        || match trasse_import::discover::discover(dir) {
            Ok(files) => files != trasse_import::discover::DriveFiles::default(),
            Err(_) => true,
        }
}

/// The drive directories under `root` (itself included), sorted; a drive's
/// subdirectories, dot-directories and `skip` (the output directory) are not searched.
pub fn find_drives(root: &Path, skip: &Path) -> std::io::Result<Vec<PathBuf>> {
    find_drives_within(root, skip, usize::MAX)
}

/// [`find_drives`] down to `max_depth` directories below `root` (0: `root` only).
pub fn find_drives_within(root: &Path, skip: &Path, max_depth: usize) -> std::io::Result<Vec<PathBuf>> {
    let skip = skip.canonicalize().ok();
    let mut out = Vec::new();
    let mut stack = vec![(root.to_path_buf(), 0)];
    while let Some((dir, depth)) = stack.pop() {
        if skip.is_some() && dir.canonicalize().ok() == skip {
            continue;
        }
        if is_drive(&dir) {
            out.push(dir);
            continue;
        }
        if depth == max_depth {
            continue;
        }
        for entry in std::fs::read_dir(&dir)? {
            let entry = entry?;
            if entry.file_type()?.is_dir() && !entry.file_name().to_string_lossy().starts_with('.') {
                stack.push((entry.path(), depth + 1));
            }
        }
    }
    out.sort();
    Ok(out)
}

/// Input digest → drive id of every drive in the database's `drives` table (empty when
/// there is no database yet). Opening read-write lets SQLite roll back a transaction a
/// killed run left behind.
pub fn done_drives(db: &Path) -> Result<HashMap<String, String>, rusqlite::Error> {
    let mut out = HashMap::new();
    if !db.is_file() {
        return Ok(out);
    }
    let conn = rusqlite::Connection::open(db)?;
    // Another run may be writing a drive: wait for it rather than fail.
    conn.busy_timeout(DB_TURN_TIMEOUT)?;
    let has: bool = conn
        .query_row("SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = 'drives'", [], |r| {
            r.get::<_, i64>(0)
        })
        .map(|n| n > 0)?;
    if !has {
        return Ok(out);
    }
    let mut st = conn.prepare("SELECT drive_id, settings FROM drives")?;
    let rows = st.query_map([], |r| Ok((r.get::<_, String>(0)?, r.get::<_, Option<String>>(1)?)))?;
    for row in rows {
        let (id, settings) = row?;
        let map: BTreeMap<String, String> =
            settings.and_then(|s| serde_json::from_str(&s).ok()).unwrap_or_default();
        if let Some(d) = map.get(INPUT_DIGEST_KEY) {
            out.insert(d.clone(), id);
        }
    }
    Ok(out)
}

/// How long a run waits for its turn on the database (another run, or another process
/// reading it, holding the lock) before the drive fails.
const DB_TURN_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(600);

/// The lock file of `db`: `.<name>.lock` beside it.
pub fn lock_path(db: &Path) -> PathBuf {
    let name = db.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    db.with_file_name(format!(".{name}.lock"))
}

/// One run's turn on the database: an exclusive SQLite transaction on its lock file
/// ([`lock_path`]), so that concurrent runs (other processes) write their drives one at
/// a time, and the first to create the database does so before anyone else adds to it
/// (two runs each creating it and renaming it into place lost each other's drives).
/// SQLite waits for the turn ([`DB_TURN_TIMEOUT`]); a killed run's lock goes with its
/// process. The turn ends when this is dropped.
struct DbTurn(rusqlite::Connection);

impl DbTurn {
    fn take(db: &Path) -> Result<Self, rusqlite::Error> {
        let conn = rusqlite::Connection::open(lock_path(db))?;
        conn.busy_timeout(DB_TURN_TIMEOUT)?;
        conn.execute_batch("BEGIN EXCLUSIVE")?;
        Ok(DbTurn(conn))
    }
}

impl Drop for DbTurn {
    fn drop(&mut self) {
        let _ = self.0.execute_batch("COMMIT");
    }
}

/// State shared by the workers behind the database lock.
struct Db {
    /// Drive id → directory of the drives written or skipped in this run.
    ids: HashMap<String, PathBuf>,
}

/// Converts one drive (or skips it); errors are returned as text for the summary.
fn one_drive(
    dir: &Path,
    o: &BatchOptions,
    registry: &Registry,
    done: &HashMap<String, String>,
    db: &Mutex<Db>,
) -> Result<DriveResult, (Option<String>, String)> {
    let start = Instant::now();
    let hashed = pipeline::checksums(dir, &o.settings).map_err(|e| (None, crate::error_text(&e)))?;
    let digest = hashed.1.clone();
    if let Some(id) = done.get(&digest).filter(|_| !o.force) {
        let all_there = o
            .formats
            .iter()
            .all(|f| pipeline::output_path(registry, f, &o.out_dir, id).is_some_and(|p| p.is_file()));
        if all_there {
            let mut g = db.lock().unwrap_or_else(|p| p.into_inner());
            g.ids.insert(id.clone(), dir.to_path_buf());
            return Ok(DriveResult {
                dir: dir.to_path_buf(),
                drive_id: Some(id.clone()),
                status: Status::Skipped,
                error: None,
                input_sha256: Some(digest),
                elements: None,
                outputs: vec![],
                warnings: vec![],
                seconds: start.elapsed().as_secs_f64(),
                db_wait_s: None,
                db_write_s: None,
            });
        }
    }
    let p = pipeline::process_hashed_drive(dir, &o.settings, hashed, &|_: Stage| {})
        .map_err(|e| (None, crate::error_text(&e)))?;
    let id = Some(p.drive_id.clone());
    if let Some(other) = db.lock().unwrap_or_else(|p| p.into_inner()).ids.get(&p.drive_id) {
        let why = format!(
            "drive id {} is also the id of {}; give one a drive.toml [drive] id",
            p.drive_id,
            other.display()
        );
        return Err((id, why));
    }
    // The rows are built in parallel; only writing them is serialised. A database the
    // drive cannot go into (another CRS) refuses the drive before any of its files is written.
    let rows = trasse_export_gpkg::prepare(&p.input()).map_err(|e| (id.clone(), crate::error_text(&e)))?;
    trasse_export_gpkg::Srs::of(&p.input())
        .and_then(|srs| trasse_export_gpkg::check_existing(&o.db, &srs))
        .map_err(|e| (id.clone(), crate::error_text(&e)))?;
    let mut outputs = pipeline::export_drive(&p, registry, &o.formats, &o.out_dir, &|_| {})
        .map_err(|e| (id.clone(), crate::error_text(&e)))?;
    let waited = Instant::now();
    let (db_wait_s, db_write_s) = {
        let mut g = db.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(other) = g.ids.get(&p.drive_id) {
            let why = format!("drive id {} is also the id of {}", p.drive_id, other.display());
            return Err((id, why));
        }
        let turn = DbTurn::take(&o.db).map_err(|e| {
            (id.clone(), format!("database {} lock {}: {e}", o.db.display(), lock_path(&o.db).display()))
        })?;
        let wait_s = waited.elapsed().as_secs_f64();
        let write = Instant::now();
        rows.write(&o.db).map_err(|e| (id.clone(), crate::error_text(&e)))?;
        drop(turn);
        g.ids.insert(p.drive_id.clone(), dir.to_path_buf());
        (wait_s, write.elapsed().as_secs_f64())
    };
    let bytes = std::fs::metadata(&o.db).map(|m| m.len()).unwrap_or(0);
    outputs.push(Written { format: "gpkg".into(), path: o.db.clone(), bytes });
    Ok(DriveResult {
        dir: dir.to_path_buf(),
        drive_id: id,
        status: Status::Converted,
        error: None,
        input_sha256: Some(p.input_sha256.clone()),
        elements: Some(p.alignments.iter().map(|a| a.elements.len()).sum()),
        outputs,
        warnings: p.warnings.clone(),
        seconds: start.elapsed().as_secs_f64(),
        db_wait_s: Some(db_wait_s),
        db_write_s: Some(db_write_s),
    })
}

/// Runs the batch; `on_done` is called after each drive (from the worker threads).
pub fn run_batch(
    o: &BatchOptions,
    on_done: &(dyn Fn(&DriveResult) + Sync),
) -> Result<BatchSummary, Box<dyn std::error::Error + Send + Sync>> {
    let start = Instant::now();
    let registry = crate::registry::build();
    pipeline::check_formats(&registry, &o.formats)?;
    std::fs::create_dir_all(&o.out_dir)?;
    let (drives, other_shards) = drives_of(o)?;
    // Temporary files of runs that were killed while writing.
    let mut stale = trasse_core::atomic::remove_stale_temps(&o.out_dir);
    if let Some(d) = o.db.parent().filter(|d| !d.as_os_str().is_empty()) {
        if d.canonicalize().ok() != o.out_dir.canonicalize().ok() {
            stale.extend(trasse_core::atomic::remove_stale_temps(d));
        }
    }
    let done = done_drives(&o.db).map_err(|e| format!("database {}: {e}", o.db.display()))?;
    let db = Mutex::new(Db { ids: HashMap::new() });
    // More workers than drives only wait (and 10 000 idle threads cost minutes).
    let jobs = o.jobs.clamp(1, drives.len().max(1));
    let pool = rayon::ThreadPoolBuilder::new().num_threads(jobs).build()?;
    let results: Vec<DriveResult> = pool.install(|| {
        drives
            .par_iter()
            .map(|dir| {
                let start = Instant::now();
                let run = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    one_drive(dir, o, &registry, &done, &db)
                }));
                let r = match run {
                    Ok(Ok(r)) => r,
                    Ok(Err((drive_id, error))) => failed(dir, drive_id, error, start),
                    Err(panic) => {
                        let what = panic
                            .downcast_ref::<&str>()
                            .map(|s| s.to_string())
                            .or_else(|| panic.downcast_ref::<String>().cloned())
                            .unwrap_or_else(|| "unknown panic".into());
                        failed(dir, None, format!("internal error (panic): {what}"), start)
                    }
                };
                on_done(&r);
                r
            })
            .collect()
    });
    let count = |s: Status| results.iter().filter(|r| r.status == s).count();
    Ok(BatchSummary {
        software: pipeline::software_version(),
        root: o.root.clone(),
        db: o.db.clone(),
        jobs,
        shard: o.shard,
        other_shards_drives: o.shard.map(|_| other_shards),
        removed_temporaries: stale,
        drives: results.len(),
        converted: count(Status::Converted),
        skipped: count(Status::Skipped),
        failed: count(Status::Failed),
        seconds: start.elapsed().as_secs_f64(),
        results,
    })
}

fn failed(dir: &Path, drive_id: Option<String>, error: String, start: Instant) -> DriveResult {
    DriveResult {
        dir: dir.to_path_buf(),
        drive_id,
        status: Status::Failed,
        error: Some(error),
        input_sha256: None,
        elements: None,
        outputs: vec![],
        warnings: vec![],
        seconds: start.elapsed().as_secs_f64(),
        db_wait_s: None,
        db_write_s: None,
    }
}

#[cfg(test)]
mod tests {
    use super::Shard;

    #[test]
    fn shards_parse_from_i_over_n() {
        assert_eq!(Shard::parse("0/4"), Ok(Shard { index: 0, count: 4 }));
        assert_eq!(Shard::parse(" 3 / 4 "), Ok(Shard { index: 3, count: 4 }));
        for bad in ["4/4", "1/0", "-1/4", "1", "a/b", "1/2/3", ""] {
            let e = Shard::parse(bad).unwrap_err();
            assert!(e.contains("expected I/N with 0 ≤ I < N"), "{bad}: {e}");
        }
    }

    #[test]
    fn every_drive_id_is_in_exactly_one_shard_and_stays_there() {
        for count in [1, 2, 3, 4, 7] {
            let shards: Vec<Shard> = (0..count).map(|index| Shard { index, count }).collect();
            let mut sizes = vec![0usize; count as usize];
            for k in 0..1000 {
                let id = format!("drive-{k:04}");
                let mine: Vec<u32> = shards.iter().filter(|s| s.contains(&id)).map(|s| s.index).collect();
                assert_eq!(mine.len(), 1, "{id} in shards {mine:?} of {count}");
                sizes[mine[0] as usize] += 1;
            }
            // Balanced to within a few σ of a fair draw.
            let fair = 1000.0 / count as f64;
            let sd = (fair * (1.0 - 1.0 / count as f64)).sqrt();
            assert!(sizes.iter().all(|&n| (n as f64 - fair).abs() < 4.0 * sd + 1.0), "{sizes:?}");
        }
        // FNV-1a 64 of the id (the published test vector for "a" is 0xaf63dc4c8601ec8c):
        // the assignment is fixed, whatever the build or machine.
        let four = |index| Shard { index, count: 4 };
        assert!(four(0).contains("a"));
        assert!(four(2).contains("sim-short-seed1") && four(3).contains("sim-short-seed2"));
    }
}
