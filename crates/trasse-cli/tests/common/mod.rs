//! What several CLI tests share.

use std::path::Path;

/// The real comma2k19 segment of `../shared` (60 s of a car drive), or `None` with the
/// reason printed when this clone has no `../shared` (the test then skips).
pub fn comma2k19_segment() -> Option<&'static str> {
    let seg = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/real/comma2k19-example1/b0c9d2329ad1606b_2018-08-02--08-34-47/40"
    );
    if Path::new(seg).is_dir() {
        Some(seg)
    } else {
        eprintln!("skipping: {seg} not found");
        None
    }
}
