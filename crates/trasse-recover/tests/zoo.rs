//! The zoo runner's path (`benches/zoo.rs`) on the two zoo families whose answer is
//! known exactly: exact positions along a straight and along the thesis track
//! (`thesis-clean`) give the true elements, of the true kinds, over all the length.

use trasse_recover::{recover_points, RecoverOptions};
use trasse_sim::zoo;

fn run(name: &str) -> zoo::Score {
    let c = zoo::family(name).expect("a zoo family").case(1);
    let r = recover_points(&c.easting_m, &c.northing_m, Some(&c.height_m), None, &RecoverOptions::default())
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    zoo::score(&c.truth, &r.alignment)
}

#[test]
fn exact_zoo_families_score_full_marks() {
    for name in ["straight", "thesis-clean"] {
        let s = run(name);
        assert!(s.sequence_right, "{name}: {} → {} elements", s.true_elements, s.recovered_elements);
        assert!(s.kind_cover > 0.99, "{name}: kind cover {}", s.kind_cover);
        assert_eq!(s.curves_on_straights, 0, "{name}");
        assert!(
            s.radius_error_percent.iter().all(|e| *e < 0.01),
            "{name}: radius errors {:?}",
            s.radius_error_percent
        );
        assert!(
            s.tangent_point_error_m.iter().all(|e| *e < 0.05),
            "{name}: TP errors {:?}",
            s.tangent_point_error_m
        );
    }
}
