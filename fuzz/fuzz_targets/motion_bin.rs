//! Fuzz target: the INTDAQ binary parser must never panic, strict or lenient.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use trasse_import::ImportOptions;

fuzz_target!(|data: &[u8]| {
    for lenient in [false, true] {
        let o = ImportOptions { lenient };
        let p = Path::new("MOTION1.BIN");
        let _ = trasse_import::motion_bin::parse_motion_bin(data, p, &o);
    }
});
