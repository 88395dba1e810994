//! Output file names from drive ids. A drive id comes from the drive folder
//! (`drive.toml` `[drive] id`, else the directory name), which vans and people deliver:
//! it must never choose where outputs are written. [`file_stem`] turns any id into one
//! plain file name component; [`output_file`] joins it to the output directory and
//! checks that the result lies inside it. The id itself stays as it is, as data, in the
//! outputs' metadata.

use crate::error::{Error, Result};
use std::path::{Component, Path, PathBuf};

/// Longest file stem [`file_stem`] makes, bytes (extensions such as `.report.html`
/// are added to it; 255 bytes is the usual file-name limit).
pub const MAX_STEM_BYTES: usize = 120;

/// Names Windows reserves whatever the extension (a drive folder copied to a share).
const RESERVED: [&str; 22] = [
    "con", "prn", "aux", "nul", "com1", "com2", "com3", "com4", "com5", "com6", "com7", "com8", "com9",
    "lpt1", "lpt2", "lpt3", "lpt4", "lpt5", "lpt6", "lpt7", "lpt8", "lpt9",
];

/// FNV-1a, 64 bit: a stable tag that keeps two different ids that clean up alike apart.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

/// The file stem of the outputs of the drive `id`: `id` itself when it is a plain,
/// safe name, else a cleaned copy followed by `-` and 8 hex digits of the id's hash
/// (so that `a/b` and `a:b` stay two files). Path separators (`/`, `\`), `..`, a leading
/// dot, control characters and the characters Windows forbids (`<>:"|?*`) are replaced
/// by `_`, trailing dots and spaces too; the stem is at most [`MAX_STEM_BYTES`] long and
/// never empty (an empty id gives `drive-…`).
pub fn file_stem(id: &str) -> String {
    let mut out = String::with_capacity(id.len().min(MAX_STEM_BYTES));
    let mut prev_dot = false;
    for c in id.chars() {
        let bad = c.is_control() || matches!(c, '/' | '\\' | '<' | '>' | ':' | '"' | '|' | '?' | '*');
        // A dot at the start or after another dot (`..`) becomes `_`.
        let dot_bad = c == '.' && (out.is_empty() || prev_dot);
        prev_dot = c == '.';
        out.push(if bad || dot_bad { '_' } else { c });
    }
    if out.ends_with(['.', ' ']) {
        out.pop();
        out.push('_');
    }
    let reserved = RESERVED.contains(&out.split('.').next().unwrap_or("").to_ascii_lowercase().as_str());
    let changed = out != id || reserved || out.len() > MAX_STEM_BYTES || out.is_empty();
    if !changed {
        return out;
    }
    let tag = format!("-{:08x}", fnv1a(id.as_bytes()) as u32);
    let mut keep = MAX_STEM_BYTES - tag.len();
    while !out.is_char_boundary(keep.min(out.len())) {
        keep -= 1;
    }
    out.truncate(keep.min(out.len()));
    if out.is_empty() {
        out.push_str("drive");
    }
    if reserved {
        out.insert(0, '_');
    }
    out + &tag
}

/// `out_dir/<file_stem(id)>.<extension>`, checked to lie inside `out_dir`: one plain
/// name component, and no symbolic link at that name (writing through it could land
/// anywhere). `extension` is the exporter's, e.g. `xml` or `report.html`.
pub fn output_file(out_dir: &Path, id: &str, extension: &str) -> Result<PathBuf> {
    let name = format!("{}.{extension}", file_stem(id));
    let mut parts = Path::new(&name).components();
    let plain =
        matches!((parts.next(), parts.next()), (Some(Component::Normal(n)), None) if n == name.as_str());
    if !plain {
        return Err(Error::invalid(
            format!("output name {name:?} of drive {id:?}"),
            format!("it would not lie directly inside {}", out_dir.display()),
        ));
    }
    let path = out_dir.join(&name);
    if path.symlink_metadata().is_ok_and(|m| m.file_type().is_symlink()) {
        return Err(Error::invalid(
            format!("output {}", path.display()),
            "is a symbolic link; refusing to write through it (remove it or choose another --out)",
        ));
    }
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_ids_are_kept() {
        for id in ["stuttgart-2006-11-22-a", "Fahrt 12 (B27)", "drive.v2", "Mainbrücke_A1"] {
            assert_eq!(file_stem(id), id);
        }
    }

    #[test]
    fn hostile_ids_become_one_safe_component() {
        for id in [
            "../../evil",
            "..",
            ".",
            "",
            ".hidden",
            "a/b",
            "a\\b",
            "/etc/passwd",
            "x\u{0}y",
            "line\nbreak",
            "c:evil",
            "trailing.",
            "trailing ",
            "CON",
            "nul.txt",
            &"ü".repeat(400),
        ] {
            let s = file_stem(id);
            assert!(!s.is_empty() && s.len() <= MAX_STEM_BYTES, "{id:?} → {s:?}");
            assert!(
                !s.starts_with('.') && !s.contains("..") && !s.contains(['/', '\\', ':']),
                "{id:?} → {s:?}"
            );
            assert!(!s.chars().any(char::is_control) && !s.ends_with(['.', ' ']), "{id:?} → {s:?}");
            assert!(!RESERVED.contains(&s.to_ascii_lowercase().as_str()), "{id:?} → {s:?}");
            assert_ne!(s, id, "{id:?} must be changed");
            let p = output_file(Path::new("/out"), id, "xml").unwrap();
            assert_eq!(p.parent(), Some(Path::new("/out")), "{id:?} → {}", p.display());
        }
        assert!(file_stem("../../evil").starts_with("___.__evil-"), "{}", file_stem("../../evil"));
        assert!(file_stem("").starts_with("drive-"));
        // Two ids that clean up alike keep apart; the same id always gives the same stem.
        assert_ne!(file_stem("a/b"), file_stem("a:b"));
        assert_eq!(file_stem("a/b"), file_stem("a/b"));
    }

    #[cfg(unix)]
    #[test]
    fn a_symlink_at_the_output_name_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        std::os::unix::fs::symlink("/tmp/elsewhere.xml", dir.path().join("d1.xml")).unwrap();
        let e = output_file(dir.path(), "d1", "xml").unwrap_err().to_string();
        assert!(e.contains("symbolic link"), "{e}");
        assert!(output_file(dir.path(), "d1", "gpkg").is_ok());
    }
}
