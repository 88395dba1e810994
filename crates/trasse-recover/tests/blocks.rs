//! Long tracks are recovered in overlapping blocks that are joined and fitted once more
//! as a whole: on a track short enough to recover whole as well, both must find the
//! same road.

#[path = "../benches/common/mod.rs"]
mod common;

use trasse_core::alignment::compare::compare;
use trasse_recover::{recover_points, RecoverOptions, Smoothing};

#[test]
fn a_track_recovered_in_blocks_is_the_track_recovered_whole() {
    // 16 km of the benchmark's random road at 1 m, 2 cm noise: 63 design elements.
    let (design, e, n) = common::positions(16_000);
    let sigma = vec![common::SIGMA_M; e.len()];
    let run = |block_points: usize| {
        let opts = RecoverOptions {
            smoothing: Smoothing::SigmaM(common::SIGMA_M),
            block_points,
            ..Default::default()
        };
        recover_points(&e, &n, None, Some(&sigma), &opts).expect("recovers")
    };
    let whole = run(0);
    // Five blocks of ~3 200 points, each reaching 1.5 km into its neighbours.
    let blocks = run(3_200);
    assert_eq!(whole.blocks, 1);
    assert_eq!(blocks.blocks, 5, "four joins found");
    for (name, rec) in [("whole", &whole), ("blocks", &blocks)] {
        let c = compare(&design, &rec.alignment);
        println!(
            "{name}: {} elements (design {}: {} missing, {} extra), max lateral {:.4} m, rms {:.4} m, {} final iterations",
            rec.alignment.elements.len(),
            design.elements.len(),
            c.missing.len(),
            c.extra.len(),
            c.lateral.max_abs_m,
            rec.residual_rms_m,
            rec.iterations
        );
        assert!(c.extra.is_empty(), "{name}: no extra elements");
        // The design runs on for 500 m after the drive: what it misses lies there.
        assert!(c.missing.iter().all(|m| m.sta_start_m > 15_900.0), "{name}: missed {:?}", c.missing);
        assert!(c.lateral.max_abs_m < 0.025, "{name}: within 2.5 cm of the design everywhere");
        assert!(c.kind_agreement.is_some_and(|k| k > 0.99), "{name}: kinds");
        assert!((rec.residual_rms_m / common::SIGMA_M - 1.0).abs() < 0.05, "{name}: residuals are the noise");
    }
    // The joined chain starts its final fit next to the optimum.
    assert!(blocks.iterations <= 3, "{} iterations", blocks.iterations);
    assert_eq!(blocks.alignment.elements.len(), whole.alignment.elements.len());
    for (a, b) in whole.alignment.elements.iter().zip(&blocks.alignment.elements) {
        assert_eq!(a.kind, b.kind);
        assert!((a.length_m - b.length_m).abs() < 2.0, "lengths {} vs {}", a.length_m, b.length_m);
    }
}
