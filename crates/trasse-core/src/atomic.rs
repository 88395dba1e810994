//! Atomic output files: write to a temporary name in the target directory, then rename.
//! A failed or interrupted export leaves no partial file and never touches an earlier
//! run's file of the same name. [`StagedFiles`] does the same for a set of files that
//! must change together (all outputs of one run) or not at all.

use crate::error::{Error, Result};
use std::fs;
use std::path::{Path, PathBuf};

/// The temporary sibling used while `path` is being written.
pub fn temp_path_for(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

/// Calls `write` with a temporary path next to `path`; on success renames it to `path`,
/// on failure removes the temporary file and returns the error.
pub fn write_atomically<F>(path: &Path, write: F) -> Result<()>
where
    F: FnOnce(&Path) -> Result<()>,
{
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    }
    let tmp = temp_path_for(path);
    match write(&tmp) {
        Ok(()) => fs::rename(&tmp, path).map_err(|e| {
            let _ = fs::remove_file(&tmp);
            Error::io(path, e)
        }),
        Err(e) => {
            let _ = fs::remove_file(&tmp);
            Err(e)
        }
    }
}

/// Writes `bytes` to `path` atomically.
pub fn write_bytes_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomically(path, |tmp| fs::write(tmp, bytes).map_err(|e| Error::io(tmp, e)))
}

/// The process id in a temporary name made by [`temp_path_for`] (`.<name>.<pid>.tmp`)
/// or by [`StagedFiles`] (`.<name>.<pid>.staged`, the backup `.<name>.<pid>.old`), or in
/// the SQLite journal beside one of them (`…-journal`).
fn temp_owner(file_name: &str) -> Option<u32> {
    let rest = file_name.strip_prefix('.')?;
    let rest = rest.strip_suffix("-journal").unwrap_or(rest);
    let rest = [".tmp", ".staged", ".old"].iter().find_map(|suffix| rest.strip_suffix(suffix))?;
    let (_, pid) = rest.rsplit_once('.')?;
    pid.parse().ok()
}

/// Removes the temporary files in `dir` that runs killed while writing left behind:
/// names as [`temp_path_for`] makes them whose process no longer exists (another
/// running process's are left alone). Only where `/proc` tells which processes exist
/// (Linux); elsewhere nothing is removed. Returns the files removed.
pub fn remove_stale_temps(dir: &Path) -> Vec<PathBuf> {
    let mut removed = Vec::new();
    if !Path::new("/proc/self").exists() {
        return removed;
    }
    let Ok(entries) = fs::read_dir(dir) else { return removed };
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let Some(pid) = temp_owner(&name) else { continue };
        let alive = pid == std::process::id() || Path::new(&format!("/proc/{pid}")).exists();
        if !alive && entry.file_type().is_ok_and(|t| t.is_file()) && fs::remove_file(entry.path()).is_ok() {
            removed.push(entry.path());
        }
    }
    removed.sort();
    removed
}

/// Files written together, all or nothing: each target is first *staged* at a
/// temporary sibling (holding a copy of the existing target, so that a writer that
/// updates a file in place — the GeoPackage upsert — updates the copy), writers write
/// the staged paths, and [`commit`](Self::commit) renames them all into place. Until
/// then no target is touched; dropping the group uncommitted removes every staged file.
/// A rename that fails during the commit puts the targets already replaced back.
#[derive(Debug, Default)]
pub struct StagedFiles {
    files: Vec<(PathBuf, PathBuf)>,
}

/// The temporary sibling holding the staged version of `path`.
fn staged_path_for(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.staged", std::process::id()))
}

/// The hard link (or copy) of a replaced target kept until the commit is through.
fn backup_path_for(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.old", std::process::id()))
}

impl StagedFiles {
    /// An empty group.
    pub fn new() -> Self {
        Self::default()
    }

    /// Stages `target` and returns the path to write instead. Fails — before anything
    /// visible changed — when the target is a directory, its directory cannot be created
    /// or written, or an existing target cannot be read.
    pub fn stage(&mut self, target: &Path) -> Result<PathBuf> {
        if target.is_dir() {
            return Err(Error::io(
                target,
                std::io::Error::new(std::io::ErrorKind::IsADirectory, "is a directory, not a file"),
            ));
        }
        if let Some(dir) = target.parent().filter(|d| !d.as_os_str().is_empty()) {
            fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        }
        let staged = staged_path_for(target);
        let _ = fs::remove_file(&staged);
        // Registered first, so that a failed copy's partial file is removed on drop.
        self.files.push((target.to_path_buf(), staged.clone()));
        if target.exists() {
            fs::copy(target, &staged).map_err(|e| Error::io(target, e))?;
        } else {
            // Proves the directory writable, then leaves the name free for the writer.
            fs::write(&staged, b"").map_err(|e| Error::io(&staged, e))?;
            fs::remove_file(&staged).map_err(|e| Error::io(&staged, e))?;
        }
        Ok(staged)
    }

    /// Renames every staged file onto its target; a staged file that no writer created
    /// is an error. On failure the targets are as they were before the commit.
    pub fn commit(mut self) -> Result<()> {
        let files = std::mem::take(&mut self.files);
        for (target, staged) in &files {
            if !staged.is_file() {
                let why = std::io::Error::new(std::io::ErrorKind::NotFound, "the writer left no file");
                for (_, s) in &files {
                    let _ = fs::remove_file(s);
                }
                return Err(Error::io(target, why));
            }
        }
        // Backups of the targets being replaced: hard links (no copy), else copies.
        let mut backups: Vec<Option<PathBuf>> = Vec::with_capacity(files.len());
        for (target, _) in &files {
            let b = backup_path_for(target);
            let _ = fs::remove_file(&b);
            if !target.exists() {
                backups.push(None);
                continue;
            }
            if let Err(e) = fs::hard_link(target, &b).or_else(|_| fs::copy(target, &b).map(|_| ())) {
                // Without a backup a failed rename could not put this output back: stop
                // before any target is touched.
                for (_, s) in &files {
                    let _ = fs::remove_file(s);
                }
                for kept in backups.iter().flatten() {
                    let _ = fs::remove_file(kept);
                }
                return Err(Error::io(target, e));
            }
            backups.push(Some(b));
        }
        let mut result = Ok(());
        let mut done = 0;
        for (target, staged) in &files {
            if let Err(e) = fs::rename(staged, target) {
                result = Err(Error::io(target, e));
                break;
            }
            done += 1;
        }
        if result.is_err() {
            for ((target, _), backup) in files.iter().zip(&backups).take(done) {
                match backup {
                    Some(b) => {
                        let _ = fs::rename(b, target);
                    }
                    None => {
                        let _ = fs::remove_file(target);
                    }
                }
            }
            for (_, staged) in &files {
                let _ = fs::remove_file(staged);
            }
        }
        for b in backups.iter().flatten() {
            let _ = fs::remove_file(b);
        }
        result
    }
}

impl Drop for StagedFiles {
    fn drop(&mut self) {
        for (_, staged) in &self.files {
            let _ = fs::remove_file(staged);
            // What an SQLite writer may leave beside a file it failed to update.
            let _ = fs::remove_file(format!("{}-journal", staged.display()));
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn stale_temporaries_of_dead_processes_are_removed() {
        let dir = tempfile::tempdir().unwrap();
        // A pid above the kernel's pid_max (4 194 304) belongs to no process.
        let dead = dir.path().join(".d1.gpkg.99999999.tmp");
        let journal = dir.path().join(".network.gpkg.99999999.tmp-journal");
        let mine = temp_path_for(&dir.path().join("d2.xml"));
        let keep = dir.path().join("d1.gpkg");
        for p in [&dead, &journal, &mine, &keep] {
            fs::write(p, b"x").unwrap();
        }
        let removed = remove_stale_temps(dir.path());
        if Path::new("/proc/self").exists() {
            assert_eq!(removed, vec![dead.clone(), journal.clone()]);
            assert!(!dead.exists() && !journal.exists());
        }
        assert!(mine.exists() && keep.exists());
        assert_eq!(temp_owner("d1.gpkg"), None);
        assert_eq!(temp_owner(".x.y.12.tmp"), Some(12));
        assert_eq!(temp_owner(".d1.xml.12.staged"), Some(12));
        assert_eq!(temp_owner(".d1.gpkg.12.staged-journal"), Some(12));
        assert_eq!(temp_owner(".d1.gpkg.12.old"), Some(12));
        assert_eq!(temp_owner(".d1.gpkg.staged"), None);
    }

    use super::*;

    #[test]
    fn failed_write_leaves_nothing_and_keeps_old_file() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out.xml");
        fs::write(&target, b"old").unwrap();
        let r = write_atomically(&target, |tmp| {
            fs::write(tmp, b"half").unwrap();
            Err(Error::invalid("test", "fails on purpose"))
        });
        assert!(r.is_err());
        assert_eq!(fs::read(&target).unwrap(), b"old");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1, "temp file removed");
        write_bytes_atomically(&target, b"new").unwrap();
        assert_eq!(fs::read(&target).unwrap(), b"new");
    }

    #[test]
    fn staged_files_change_nothing_until_all_are_committed() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("d.xml"), dir.path().join("d.gpkg"));
        fs::write(&b, b"old db").unwrap();
        // A failed run: one writer succeeded, the other never wrote; dropped uncommitted.
        {
            let mut g = StagedFiles::new();
            let sa = g.stage(&a).unwrap();
            let sb = g.stage(&b).unwrap();
            assert_eq!(fs::read(&sb).unwrap(), b"old db", "the existing target is copied to its stage");
            fs::write(&sa, b"new xml").unwrap();
        }
        assert!(!a.exists());
        assert_eq!(fs::read(&b).unwrap(), b"old db");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1, "no staged files left");
        // A directory where a target should go is refused at staging.
        fs::create_dir(dir.path().join("d.csv")).unwrap();
        assert!(StagedFiles::new().stage(&dir.path().join("d.csv")).is_err());
        // A writer that left no file fails the commit, and nothing changes.
        let mut g = StagedFiles::new();
        let sa = g.stage(&a).unwrap();
        let _ = g.stage(&b).unwrap();
        fs::write(&sa, b"new xml").unwrap();
        fs::remove_file(staged_path_for(&b)).unwrap();
        assert!(g.commit().is_err());
        assert!(!a.exists());
        assert_eq!(fs::read(&b).unwrap(), b"old db");
        // Both written: both replaced, no staged or backup files left.
        let mut g = StagedFiles::new();
        let (sa, sb) = (g.stage(&a).unwrap(), g.stage(&b).unwrap());
        fs::write(&sa, b"new xml").unwrap();
        fs::write(&sb, b"new db").unwrap();
        g.commit().unwrap();
        assert_eq!((fs::read(&a).unwrap(), fs::read(&b).unwrap()), (b"new xml".to_vec(), b"new db".to_vec()));
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 3);
    }
}
