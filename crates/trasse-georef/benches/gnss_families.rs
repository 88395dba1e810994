//! Issue 16's table: the GNSS families (Gauss–Markov σ 0.5–3 m, τ 30–600 s, multipath
//! jumps, outages 1–5 min, 1/5/10 Hz) × seeds 1–8, each drive simulated on the thesis
//! track, fused without the SBET and compared with the truth. Prints per family the
//! worst (max over seeds) and mean shape error over 60 s windows, heading RMS, absolute
//! RMS over raw GNSS RMS and outage growth, against the targets.
//!
//! `cargo bench -p trasse-georef --bench gnss_families` (all, ≈ 1 s per drive);
//! `FAMILIES=gm1.2,multipath SEEDS=1-3 cargo bench …` for a part; `VERBOSE=1` prints
//! every drive and the fusion's GNSS estimates. Experiments: `FIXED_MODEL=1` fuses
//! with the tuning's per-quality models (no estimate, no screen: before issue 16),
//! `TRUE_MODEL=1` with the simulated truth's σ, τ and white σ, `DR_ONLY=1` dead
//! reckons from the SBET's start without GNSS.
//!
//! Measured (this machine, seeds 1–8, worst / mean shape error over 60 s windows) on
//! the drive (σ 1.2 m, τ 100 s, 0.3 m white): dead reckoning alone from the
//! SBET 0.427 / 0.338 m (heading RMS 0.087°: a heading error δψ alone gives
//! ≈ 173 m·δψ over a 600 m window); fused with the fixed models 0.164 / 0.110 m,
//! with the simulated truth's model 0.159 / 0.107 m, with the drive's estimate
//! 0.161 / 0.111 m. The shape is the heading's: what is left is the gyro-bias walk
//! against the wandering GNSS error, which even the exact model does not beat.

#[path = "../tests/common/mod.rs"]
mod common;

use common::families::{all_families, run_family};

fn main() {
    let filter: Vec<String> =
        std::env::var("FAMILIES").map(|s| s.split(',').map(str::to_string).collect()).unwrap_or_default();
    let seeds: Vec<u64> = match std::env::var("SEEDS").ok().as_deref().and_then(|s| s.split_once('-')) {
        Some((a, b)) => (a.parse().unwrap()..=b.parse().unwrap()).collect(),
        None => (1..=8).collect(),
    };
    let verbose = std::env::var("VERBOSE").is_ok_and(|v| v != "0");
    println!(
        "{:<14} {:>6} {:>6} {:>6} | {:>6} {:>6} | {:>6} {:>6} | {:>6} | pass",
        "family", "shape", "mean", "goal", "hdg°", "mean", "abs/raw", "mean", "growth"
    );
    let mut all_pass = true;
    for f in all_families() {
        if !filter.is_empty() && !filter.iter().any(|x| f.name.contains(x.as_str())) {
            continue;
        }
        let tau = f.gnss.tau_s.unwrap_or(100.0);
        let goal = if tau >= 100.0 { 0.15 } else { 0.25 };
        let (mut shape, mut head, mut ratio, mut growth) = (vec![], vec![], vec![], vec![]);
        for &seed in &seeds {
            let r = run_family(&f, seed);
            let a = r.accuracy;
            if verbose {
                let fu = r.georef.report.fusion.as_ref().unwrap();
                println!(
                    "  {} seed {seed}: shape {:.3} m, heading {:.4}°, abs {:.3} m / raw {:.3} m, growth {:.3} m, used {} rejected {} screened {}",
                    f.name, a.shape_rms_m, a.heading_rms_deg, a.horizontal_rms_m, r.raw_rms_m,
                    r.outage_growth_m, fu.fixes_used, fu.fixes_rejected, fu.fixes_screened
                );
                println!(
                    "    {:?}\n    align {:?} first rejected {:?}",
                    fu.gnss_estimate,
                    r.georef.report.initial_alignment,
                    &fu.rejected_times_s[..fu.rejected_times_s.len().min(8)]
                );
            }
            shape.push(a.shape_rms_m);
            head.push(a.heading_rms_deg);
            ratio.push(a.horizontal_rms_m / r.raw_rms_m);
            growth.push(r.outage_growth_m);
        }
        let max = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let pass = max(&shape) <= goal && max(&head) <= 0.05 && max(&ratio) <= 0.9;
        all_pass &= pass;
        println!(
            "{:<14} {:>6.3} {:>6.3} {:>6.2} | {:>6.4} {:>6.4} | {:>7.3} {:>6.3} | {:>6.3} | {}",
            f.name,
            max(&shape),
            mean(&shape),
            goal,
            max(&head),
            mean(&head),
            max(&ratio),
            mean(&ratio),
            max(&growth),
            if pass { "yes" } else { "NO" }
        );
    }
    println!(
        "worst over seeds {seeds:?}; goals: shape ≤ 0.25 m (≤ 0.15 m where τ ≥ 100 s), heading RMS ≤ 0.05°, abs ≤ 0.9× raw; all met: {all_pass}"
    );
}
