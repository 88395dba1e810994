//! Fuzz target: the LandXML reader must never panic, overflow its stack or size an
//! allocation by a length or coordinate, whatever the bytes; every alignment it does
//! read must compare with itself in bounded work.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    if let Ok((alignments, _)) = trasse_export_landxml::read_bytes_with_report(data, Some(Path::new("a.xml"))) {
        for a in alignments.iter().take(2) {
            let _ = trasse_core::alignment::compare::compare(a, a);
        }
    }
});
