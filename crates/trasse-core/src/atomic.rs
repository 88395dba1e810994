//! Atomic output files: write to a temporary name in the target directory, then rename.
//! A failed or interrupted export leaves no partial file and never touches an earlier
//! run's file of the same name.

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

/// The process id in a temporary name made by [`temp_path_for`] (`.<name>.<pid>.tmp`,
/// or its SQLite journal `…tmp-journal`).
fn temp_owner(file_name: &str) -> Option<u32> {
    let rest = file_name.strip_prefix('.')?;
    let rest = rest.strip_suffix(".tmp").or_else(|| rest.strip_suffix(".tmp-journal"))?;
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
}
