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
    let mut f = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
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

/// The drive's input files — every file in the drive directory and the van profile
/// given on the command line — with their SHA-256. Paths are relative to the drive
/// directory (the van override as given), so that a drive moved elsewhere keeps its digest.
pub fn source_files(dir: &Path, van_override: Option<&Path>) -> Result<Vec<SourceFile>> {
    let mut out = Vec::new();
    for rel in files_under(dir)? {
        let (sha256, size_bytes) = hash_file(&dir.join(&rel))?;
        out.push(SourceFile { path: rel.to_string_lossy().replace('\\', "/"), sha256, size_bytes });
    }
    if let Some(v) = van_override {
        let (sha256, size_bytes) = hash_file(v)?;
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
        std::fs::write(dir.path().join(".AUTO1.DAT.7.tmp"), b"half").unwrap();
        std::fs::create_dir(dir.path().join("sub")).unwrap();
        std::fs::write(dir.path().join("sub/x"), b"").unwrap();
        let files = source_files(dir.path(), None).unwrap();
        let names: Vec<&str> = files.iter().map(|f| f.path.as_str()).collect();
        assert_eq!(names, ["AUTO1.DAT", "sub/x"]);
        // FIPS 180-2 test vector "abc".
        assert_eq!(files[0].sha256, "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
        assert_eq!(files[1].sha256, "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
        let mut settings = BTreeMap::new();
        settings.insert("crs".to_string(), "EPSG:25832".to_string());
        let d1 = input_digest(&files, &settings);
        settings.insert("crs".to_string(), "EPSG:25833".to_string());
        assert_ne!(d1, input_digest(&files, &settings));
        std::fs::write(dir.path().join("AUTO1.DAT"), b"abd").unwrap();
        let changed = source_files(dir.path(), None).unwrap();
        assert_ne!(input_digest(&changed, &settings), input_digest(&files, &settings));
    }
}
