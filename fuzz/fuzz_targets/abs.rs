//! Fuzz target: the AUTO*.DAT parser and counter unwrapping must never panic, strict or lenient.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use trasse_import::ImportOptions;

fuzz_target!(|data: &[u8]| {
    for lenient in [false, true] {
        let o = ImportOptions { lenient };
        let p = Path::new("AUTO1.DAT");
        let _ = trasse_import::abs::parse_abs(data, p, &o, 65536);
        let _ = trasse_import::abs::parse_abs(data, p, &o, 7)
            .map(|(r, _)| trasse_import::abs::unwrap_counters(&r, 7));
    }
});
