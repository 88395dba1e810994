//! Fuzz target: the TIME*.RAW parser must never panic, strict or lenient.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use trasse_import::ImportOptions;

fuzz_target!(|data: &[u8]| {
    for lenient in [false, true] {
        let o = ImportOptions { lenient };
        let p = Path::new("TIME1.RAW");
        let _ = trasse_import::abs_time::parse_abs_time(data, p, &o);
    }
});
