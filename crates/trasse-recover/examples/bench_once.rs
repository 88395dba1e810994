//! One timed recovery of `N` positions (default 10 000) along the benchmark's random
//! design, for profiling: `cargo run --release --example bench_once -- 100000`. With
//! `BENCH_WORST` set, it also prints where the recovered alignment lies furthest from
//! the design, the element pairs around that spot and the design elements not found.
//! A second argument picks another random design (seed; default 7, the benchmark's);
//! `BENCH_BLOCK_POINTS` overrides `RecoverOptions::block_points` (0: whole track).

#[path = "../benches/common/mod.rs"]
mod common;

use trasse_recover::{recover_points, RecoverOptions, Smoothing};

fn main() {
    // RUST_LOG=trasse_recover::decisions=debug prints the recovery's traces.
    env_logger::Builder::from_default_env().format_timestamp(None).format_target(false).init();
    let n: usize = std::env::args().nth(1).and_then(|a| a.parse().ok()).unwrap_or(10_000);
    let seed: u64 = std::env::args().nth(2).and_then(|a| a.parse().ok()).unwrap_or(7);
    let (design, e, no) = common::positions_on(n, seed);
    let mut opts = RecoverOptions { smoothing: Smoothing::SigmaM(common::SIGMA_M), ..Default::default() };
    if let Some(b) = std::env::var("BENCH_BLOCK_POINTS").ok().and_then(|v| v.parse().ok()) {
        opts.block_points = b;
    }
    let t0 = std::time::Instant::now();
    let rec = recover_points(&e, &no, None, Some(&vec![common::SIGMA_M; e.len()]), &opts).expect("recovers");
    let secs = t0.elapsed().as_secs_f64();
    let c = trasse_core::alignment::compare::compare(&design, &rec.alignment);
    println!(
        "{n} points: {secs:.3} s, {} elements (design {}: {} missing, {} extra), max lateral {:.3} m, rms {:.4} m",
        rec.alignment.elements.len(),
        design.elements.len(),
        c.missing.len(),
        c.extra.len(),
        c.lateral.max_abs_m,
        rec.residual_rms_m
    );
    if std::env::var_os("BENCH_WORST").is_some() {
        let at = c.lateral.max_at_design_station_m;
        println!("worst at design station {at:.1} m ({:+.3} m)", c.lateral.max_signed_m);
        for p in c.pairs.iter().filter(|p| (p.design_sta_start_m - at).abs() < 700.0) {
            println!(
                "  pair d{} o{} {:?}/{:?} sta {:.1}/{:.1} L {:.1}/{:.1} R {:?}/{:?} shift {:.2} {:.2}",
                p.design_index,
                p.other_index,
                p.design_kind,
                p.other_kind,
                p.design_sta_start_m,
                p.other_sta_start_m,
                p.design_length_m,
                p.other_length_m,
                p.design_radius_m,
                p.other_radius_m,
                p.start_shift_m,
                p.end_shift_m
            );
        }
        for m in c.missing.iter() {
            println!("  missing {:?} at {:.1} L {:.1} R {:?}", m.kind, m.sta_start_m, m.length_m, m.radius_m);
        }
    }
}
