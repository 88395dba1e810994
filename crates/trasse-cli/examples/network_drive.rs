//! Writes a simulated van drive of 10 passes over 4 roads
//! (`trasse_sim::zoo::drives::four_roads_track`: four roads driven out and back from a
//! junction, U-turns at their ends, right turns between them, the fourth road twice)
//! to a directory with the roads' centre lines as `roads.json`, so that `trasse
//! convert` can be timed on it and its roads compared, e.g.
//!
//! ```text
//! cargo run --release -p trasse-cli --example network_drive -- /tmp/net60 [SEED] [ROAD_M]
//! taskset -c 1 /usr/bin/time -v target/release/trasse convert /tmp/net60 --out /tmp/net60-out --quiet
//! ```

use trasse_sim::zoo::drives::four_roads_track;
use trasse_sim::{simulate_drive, SimOptions, Track};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(dir) = args.first() else {
        eprintln!("usage: network_drive OUT_DIR [SEED] [ROAD_M]");
        std::process::exit(2);
    };
    let seed = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(1);
    let road_m = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(3600.0);
    let (track, roads) = four_roads_track(seed, road_m);
    let track = Track::from_alignment(track, "EPSG:25832").expect("a drivable track");
    let options = SimOptions { seed, imu_binary: true, ..SimOptions::default() };
    let dir = std::path::Path::new(dir);
    let s = simulate_drive(&track, &options, dir).expect("the drive simulates");
    let json: Vec<serde_json::Value> =
        roads.iter().map(|a| serde_json::from_str(&a.to_json()).expect("JSON")).collect();
    std::fs::write(dir.join("roads.json"), serde_json::to_string(&json).expect("JSON")).expect("roads.json");
    println!(
        "wrote {}: {:.0} s, {:.0} m driven, {} files, 4 roads of {road_m:.0} m in roads.json",
        dir.display(),
        s.duration_s,
        s.distance_m,
        s.files.len()
    );
}
