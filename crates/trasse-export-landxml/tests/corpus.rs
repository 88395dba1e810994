//! The LandXML files of the hostile-input corpus (`tests/corpus/landxml/` at the
//! repository root): `ok-*` read, every other one an error naming the file and line,
//! never a panic, a stack overflow or an allocation sized by a length or coordinate.
//! A file nested 200 000 levels deep is built here rather than stored.

use std::path::PathBuf;
use trasse_export_landxml::{read_file, read_str_with_report};

#[test]
fn every_landxml_corpus_file_reads_or_is_a_located_error() {
    let dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/corpus/landxml"));
    let mut files: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).collect();
    files.sort();
    assert!(files.len() >= 10, "{files:?}");
    for f in files {
        let name = f.file_name().unwrap().to_str().unwrap().to_string();
        let started = std::time::Instant::now();
        let result = read_file(&f);
        assert!(started.elapsed().as_secs_f64() < 5.0, "{name} took {:?}", started.elapsed());
        if name.starts_with("ok-") {
            let a = result.unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(a.len(), 1, "{name}");
        } else {
            let e = result.expect_err(&name).to_string();
            assert!(e.contains(&name), "{name}: the error must name the file: {e}");
        }
    }
}

#[test]
fn absurd_sizes_name_the_limit() {
    let read = |n: &str| {
        let p = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/corpus/landxml")).join(n);
        read_file(&p).unwrap_err().to_string()
    };
    let e = read("spiral-1e9-long.xml");
    assert!(
        e.contains(":7")
            && e.contains(
                "length at most 100000 m on <Spiral> (no road element is larger), found 1000000000"
            ),
        "{e}"
    );
    let e = read("start-1e308.xml");
    assert!(e.contains(":7") && e.contains("coordinates within ±100000000 m in <Start>"), "{e}");
    let e = read("line-1e7-long.xml");
    assert!(e.contains("a road element on <Line>") && e.contains("length 10000000 m"), "{e}");
    let e = read("radius-1e9.xml");
    assert!(e.contains("radius at most 1000000 m on <Curve>"), "{e}");
    let e = read("sta-start-1e308.xml");
    assert!(e.contains("staStart within"), "{e}");
    let e = read("nested-300-deep.xml");
    assert!(e.contains("nested at most 256 deep"), "{e}");
}

#[test]
fn nesting_200_000_deep_is_an_error_not_a_stack_overflow() {
    let depth = 200_000;
    let text = format!("<LandXML>{}{}</LandXML>", "<a>".repeat(depth), "</a>".repeat(depth));
    let e = read_str_with_report(&text, Some(std::path::Path::new("deep.xml"))).unwrap_err().to_string();
    assert!(e.starts_with("deep.xml:1") && e.contains("nested at most 256 deep"), "{e}");
}
