//! One multi-pass drive of `trasse_sim::zoo::drives` through `recover_drive`, printed:
//! `cargo run --release -p trasse-recover --example drive_once -- there-and-back 1 [merged|separate|whole] [gm1.0,every10,untimed10]`
//! (the last: a Gauss–Markov error of σ 1 m, τ 100 s added; every 10th sample; a
//! position every 10 m without times). Kind `design` drives the longest alignment of
//! the LandXML file `DESIGN=PATH` there and back. With `DRIVE_CSV=PATH` in the environment the
//! series is also written as a trajectory CSV (for `trasse recover`).

use trasse_recover::{recover_drive, PassesMode, RecoverOptions};
use trasse_sim::zoo::drives;

fn main() {
    env_logger::init();
    let args: Vec<String> = std::env::args().collect();
    let kind = args.get(1).map_or("there-and-back", String::as_str);
    let seed: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1);
    let mode = args.get(3).and_then(|m| PassesMode::parse(m)).unwrap_or_default();
    let mut d = match kind {
        "there-and-back" => drives::there_and_back(seed),
        "three-roads" => drives::three_roads(seed),
        "loop-twice" => drives::loop_twice(seed),
        "loop-once" => drives::loop_once(seed),
        "four-roads-ten-passes" => drives::four_roads_ten_passes(seed),
        "yard-visit" => drives::yard_visit(seed),
        "round-the-block" => drives::round_the_block(seed),
        "stop-at-a-fork" => drives::stop_at_a_fork(seed),
        "day-1" | "day-2" => drives::two_days(seed)[usize::from(kind == "day-2")].clone(),
        // The longest alignment of the LandXML file DESIGN, driven there and back.
        "design" => {
            let path = std::env::var("DESIGN").expect("DESIGN=path/to/design.xml");
            let designs = trasse_export_landxml::read_file(&path).expect("the design reads");
            let longest = designs.into_iter().max_by(|a, b| a.length_m().total_cmp(&b.length_m()));
            drives::there_and_back_on(&longest.expect("an alignment"), seed)
        }
        "stop-on-road" => {
            let d = drives::there_and_back(seed);
            let at = d.passes[0].samples.1 / 3;
            d.with_stop(at, 30.0, seed)
        }
        other => panic!("unknown drive {other}"),
    };
    for t in args.get(4).map_or("", String::as_str).split(',').filter(|t| !t.is_empty()) {
        d = if let Some(v) = t.strip_prefix("gm") {
            d.with_gauss_markov(v.parse().expect("σ"), 100.0, seed)
        } else if let Some(v) = t.strip_prefix("every") {
            d.every(v.parse().expect("k"))
        } else if let Some(v) = t.strip_prefix("untimed") {
            d.untimed_every_m(v.parse().expect("m"))
        } else {
            panic!("unknown transform {t}")
        };
    }
    if let Ok(path) = std::env::var("DRIVE_CSV") {
        std::fs::write(&path, d.to_csv()).expect("the CSV is written");
    }
    let t0 = std::time::Instant::now();
    let rec =
        recover_drive(&d.trajectory(), &RecoverOptions { name: kind.into(), ..Default::default() }, mode);
    let secs = t0.elapsed().as_secs_f64();
    let rec = match rec {
        Ok(r) => r,
        Err(e) => {
            println!("{kind} seed {seed}: {e} ({secs:.2} s)");
            return;
        }
    };
    println!("{kind} seed {seed}: {} points, {secs:.2} s", d.time_s.len());
    println!("truth passes: {:?}", d.passes);
    println!("truth connectors: {:?}", d.connectors);
    for c in &rec.layout.connectors {
        println!(
            "connector {:?} epochs {:?} turn {:.0}° length {:.0} m between {:?}",
            c.kind, c.epochs, c.turn_deg, c.length_m, c.between
        );
    }
    for p in &rec.layout.passes {
        println!(
            "pass road {} epochs {:?} forward {} offset {:.3} ± {:.3} m, stations {:.1}–{:.1}",
            p.road, p.epochs, p.forward, p.lane_offset_m, p.lane_offset_sigma_m, p.station_m.0, p.station_m.1
        );
    }
    for r in &rec.roads {
        let a = &r.alignment;
        println!(
            "road {}: {} elements, {:.1} m, RMS {:.3} m, noise {:?}",
            a.name,
            a.elements.len(),
            a.length_m(),
            r.residual_rms_m,
            r.noise.map(|n| n.to_string())
        );
        for e in &a.elements {
            println!(
                "  {:?} {:.1} m R {:.1}→{:.1} σR {:?}",
                e.kind,
                e.length_m,
                e.radius_start_m(),
                e.radius_end_m(),
                e.quality.as_ref().map(|q| q.sigma_radius_m)
            );
        }
    }
    for t in &d.roads {
        println!("truth {}: {} elements, {:.1} m", t.name, t.elements.len(), t.length_m());
    }
}
