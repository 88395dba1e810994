//! The input files of a drive with their SHA-256, and the digest of inputs plus
//! settings that `trasse batch` compares to skip drives that have not changed.

use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::io::Read as _;
use std::path::{Path, PathBuf};
use trasse_core::registry::SourceFile;
use trasse_core::{Error, Result};

/// Lower-case hex of bytes.
fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// SHA-256 and size of one file, read in 1 MiB blocks.
pub fn hash_file(path: &Path) -> Result<(String, u64)> {
    // Only regular files: hashing `/dev/zero` would never end.
    let (mut f, _) = trasse_core::input::open_input(path, trasse_core::input::InputKind::Log)?;
    let mut h = Sha256::new();
    let mut buf = vec![0u8; 1 << 20];
    let mut size = 0u64;
    loop {
        let n = f.read(&mut buf).map_err(|e| Error::io(path, e))?;
        if n == 0 {
            break;
        }
        size += n as u64;
        h.update(&buf[..n]);
    }
    Ok((hex(&h.finalize()), size))
}

/// Every regular file under `dir` (recursively, sorted, without dot-files such as the
/// temporary files of atomic writes), as paths relative to `dir`.
fn files_under(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    let mut stack = vec![PathBuf::new()];
    while let Some(rel) = stack.pop() {
        let abs = dir.join(&rel);
        for entry in std::fs::read_dir(&abs).map_err(|e| Error::io(&abs, e))? {
            let entry = entry.map_err(|e| Error::io(&abs, e))?;
            if entry.file_name().to_string_lossy().starts_with('.') {
                continue;
            }
            let ty = entry.file_type().map_err(|e| Error::io(entry.path(), e))?;
            let r = rel.join(entry.file_name());
            if ty.is_dir() {
                stack.push(r);
            } else if ty.is_file() || ty.is_symlink() && entry.path().is_file() {
                out.push(r);
            }
        }
    }
    out.sort();
    Ok(out)
}

/// The drive's input files with their SHA-256: the files the importer reads
/// ([`trasse_import::drive_input_files`]: drive.toml, the van profile, the stream logs)
/// and the van profile given on the command line. Other files in the directory — the
/// simulator's `truth.json`, notes, photos — are not inputs: changing them changes
/// nothing a conversion writes, so `batch` must not redo the drive for them (nor hash
/// them: a simulated 60-minute drive's truth is 18 MB). A comma2k19 segment, or a
/// directory the importer cannot resolve (its error comes from the import stage),
/// counts every file under it. Paths are relative to the drive directory (the van
/// override as given), so that a drive moved elsewhere keeps its digest; sorted. A file
/// named twice (the override being the drive's own van.toml) is hashed once.
pub fn source_files(dir: &Path, van_override: Option<&Path>) -> Result<Vec<SourceFile>> {
    let rel_paths = match trasse_import::drive_input_files(dir) {
        Ok(Some(files)) => {
            let mut r: Vec<PathBuf> = files
                .iter()
                .map(|f| f.strip_prefix(dir).map_or_else(|_| f.clone(), Path::to_path_buf))
                .collect();
            r.sort();
            r
        }
        Ok(None) | Err(_) => files_under(dir)?,
    };
    let mut out = Vec::with_capacity(rel_paths.len() + 1);
    let mut hashed: Vec<(PathBuf, String, u64)> = Vec::new();
    let mut hash_once = |path: &Path| -> Result<(String, u64)> {
        let key = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
        if let Some((_, h, n)) = hashed.iter().find(|(k, _, _)| *k == key) {
            return Ok((h.clone(), *n));
        }
        let (h, n) = hash_file(path)?;
        hashed.push((key, h.clone(), n));
        Ok((h, n))
    };
    for rel in rel_paths {
        let (sha256, size_bytes) = hash_once(&dir.join(&rel))?;
        out.push(SourceFile { path: rel.to_string_lossy().replace('\\', "/"), sha256, size_bytes });
    }
    if let Some(v) = van_override {
        let (sha256, size_bytes) = hash_once(v)?;
        out.push(SourceFile { path: v.display().to_string(), sha256, size_bytes });
    }
    Ok(out)
}

/// SHA-256 over the file list (path, size, hash) and the settings: equal digests mean
/// the same inputs processed the same way.
pub fn input_digest(files: &[SourceFile], settings: &BTreeMap<String, String>) -> String {
    let mut h = Sha256::new();
    for f in files {
        h.update(format!("file\t{}\t{}\t{}\n", f.path, f.size_bytes, f.sha256).as_bytes());
    }
    for (k, v) in settings {
        h.update(format!("setting\t{k}\t{v}\n").as_bytes());
    }
    hex(&h.finalize())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sha256_of_known_bytes_and_digest_changes_with_inputs() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("AUTO1.DAT"), b"abc").unwrap();
        std::fs::write(dir.path().join("van.toml"), b"").unwrap();
        std::fs::write(dir.path().join(".AUTO1.DAT.7.tmp"), b"half").unwrap();
        std::fs::write(dir.path().join("truth.json"), b"{}").unwrap();
        std::fs::create_dir(dir.path().join("sub")).unwrap();
        std::fs::write(dir.path().join("sub/x"), b"").unwrap();
        // Only what the importer reads: not the simulator's truth, notes or temporaries.
        let files = source_files(dir.path(), None).unwrap();
        let names: Vec<&str> = files.iter().map(|f| f.path.as_str()).collect();
        assert_eq!(names, ["AUTO1.DAT", "van.toml"]);
        // FIPS 180-2 test vector "abc", and the empty input.
        assert_eq!(files[0].sha256, "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
        assert_eq!(files[1].sha256, "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
        assert_eq!((files[0].size_bytes, files[1].size_bytes), (3, 0));
        let mut settings = BTreeMap::new();
        settings.insert("crs".to_string(), "EPSG:25832".to_string());
        let d1 = input_digest(&files, &settings);
        std::fs::write(dir.path().join("truth.json"), b"{\"changed\": true}").unwrap();
        assert_eq!(input_digest(&source_files(dir.path(), None).unwrap(), &settings), d1);
        settings.insert("crs".to_string(), "EPSG:25833".to_string());
        assert_ne!(d1, input_digest(&files, &settings));
        std::fs::write(dir.path().join("AUTO1.DAT"), b"abd").unwrap();
        let changed = source_files(dir.path(), None).unwrap();
        assert_ne!(input_digest(&changed, &settings), input_digest(&files, &settings));
        // The van override is listed as given; being the drive's own van.toml, its hash is reused.
        let van = dir.path().join("van.toml");
        let with_van = source_files(dir.path(), Some(&van)).unwrap();
        assert_eq!(with_van.len(), 3);
        assert_eq!(with_van[2].path, van.display().to_string());
        assert_eq!(with_van[2].sha256, with_van[1].sha256);
    }

    #[test]
    fn files_named_by_the_manifest_count_wherever_they_are() {
        // A shared van profile beside the drive and a log with a name no pattern matches.
        let root = tempfile::tempdir().unwrap();
        let drive = root.path().join("d");
        std::fs::create_dir_all(root.path().join("vans")).unwrap();
        std::fs::create_dir(&drive).unwrap();
        std::fs::write(root.path().join("vans/lt35.toml"), b"[vehicle]").unwrap();
        std::fs::write(drive.join("wheels.log"), b"1").unwrap();
        std::fs::write(drive.join("notes.txt"), b"not an input").unwrap();
        std::fs::write(
            drive.join("drive.toml"),
            b"[drive]\nvan = \"../vans/lt35.toml\"\n[files]\nabs = \"wheels.log\"\n",
        )
        .unwrap();
        let files = source_files(&drive, None).unwrap();
        let names: Vec<&str> = files.iter().map(|f| f.path.as_str()).collect();
        assert_eq!(names, ["../vans/lt35.toml", "drive.toml", "wheels.log"]);
        // Editing the shared profile changes the digest (it changes the conversion).
        let settings = BTreeMap::new();
        let before = input_digest(&files, &settings);
        std::fs::write(root.path().join("vans/lt35.toml"), b"[vehicle]\n").unwrap();
        assert_ne!(input_digest(&source_files(&drive, None).unwrap(), &settings), before);
    }

    #[test]
    fn unresolvable_directory_counts_every_file() {
        // Two IMU logs make the pattern ambiguous: the import stage reports that, and the
        // digest covers every file (without dot-files).
        let dir = tempfile::tempdir().unwrap();
        for n in ["MOTION1.TXT", "MOTION2.TXT", ".x.tmp"] {
            std::fs::write(dir.path().join(n), b"").unwrap();
        }
        std::fs::create_dir(dir.path().join("sub")).unwrap();
        std::fs::write(dir.path().join("sub/x"), b"").unwrap();
        let files = source_files(dir.path(), None).unwrap();
        let names: Vec<&str> = files.iter().map(|f| f.path.as_str()).collect();
        assert_eq!(names, ["MOTION1.TXT", "MOTION2.TXT", "sub/x"]);
    }
}
