//! Fuzz target: the .npy float64 reader (npyz behind our own header checks) must never panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let _ = trasse_import::comma2k19::npy::parse_f64(data, Path::new("value"));
});
