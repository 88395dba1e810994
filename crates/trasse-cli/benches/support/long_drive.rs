//! A 60-minute simulated drive for the benchmarks: the thesis §5.2 track (13 elements,
//! 7290 m) driven five times in a row, every other copy mirrored so the road never
//! crosses itself, with a rolling profile (±1 % grades, 400 m vertical curves). At the
//! simulator's ≈ 36 km/h that is 60 minutes of logs: ≈ 360 000 IMU samples (100 Hz),
//! 36 000 ABS records (10 Hz), 3 600 NMEA epochs (1 Hz), an SBET at 50 Hz.

use std::path::Path;
use trasse_core::{Profile, Pvi};
use trasse_sim::{load_track, simulate_drive, DriveSummary, SimOptions, Track};

/// Copies of the thesis track in the long road.
pub const COPIES: usize = 5;
/// Drive duration, minutes.
pub const MINUTES: f64 = 60.0;

/// The long road as a simulator track.
pub fn long_track() -> Track {
    let thesis =
        load_track(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/tracks/thesis-ch5.toml"))
            .expect("the thesis track loads");
    let mut a = trasse_sim::track::repeat_mirrored(&thesis.alignment, COPIES, "long").expect("a valid chain");
    let end = a.sta_end_m();
    let mut pvis =
        vec![Pvi { station_m: 0.0, elevation_m: 250.0, curve_length_m: 0.0, sigma_elevation_m: None }];
    let mut sta = 2000.0;
    let mut z = 250.0;
    let mut up = true;
    while sta < end - 2000.0 {
        z += if up { 20.0 } else { -20.0 };
        up = !up;
        pvis.push(Pvi { station_m: sta, elevation_m: z, curve_length_m: 400.0, sigma_elevation_m: None });
        sta += 2000.0;
    }
    pvis.push(Pvi { station_m: end, elevation_m: z, curve_length_m: 0.0, sigma_elevation_m: None });
    a.profile = Some(Profile::new(pvis).expect("a valid profile"));
    Track::from_alignment(a, &thesis.crs).expect("a drivable track")
}

/// Simulates the 60-minute drive into `dir`, with `seed`; the IMU as MOTION1.BIN, or
/// as MOTION1.TXT when `text_imu` (for comparisons with text parsers).
pub fn write_long_drive(dir: &Path, seed: u64, text_imu: bool) -> DriveSummary {
    let options = SimOptions { seed, minutes: Some(MINUTES), imu_binary: !text_imu, ..SimOptions::default() };
    simulate_drive(&long_track(), &options, dir).expect("the long drive simulates")
}
