//! Fuzz target: the drive.toml and van.toml readers must never panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = trasse_import::manifest::parse_manifest(text, Path::new("drive.toml"));
        let _ = trasse_import::manifest::parse_van(text, Path::new("van.toml"));
    }
});
