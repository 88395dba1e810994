//! Fuzz target: the trajectory CSV parser (local frame and projected) must never panic, strict or lenient.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use trasse_import::ImportOptions;

fuzz_target!(|data: &[u8]| {
    for lenient in [false, true] {
        let o = ImportOptions { lenient };
        let p = Path::new("traj.csv");
        let _ = trasse_import::traj_csv::parse_trajectory_csv(data, p, None, &o);
        let _ = trasse_import::traj_csv::parse_trajectory_csv(data, p, Some("EPSG:25832"), &o);
    }
});
