//! Fuzz target: the NMEA parser must never panic, strict or lenient.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use trasse_import::ImportOptions;

fuzz_target!(|data: &[u8]| {
    for lenient in [false, true] {
        let o = ImportOptions { lenient };
        let p = Path::new("GPS1.NMEA");
        let _ = trasse_import::nmea::parse_nmea(data, p, &o);
    }
});
