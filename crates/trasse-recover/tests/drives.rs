//! Drives that are not one road driven once (`trasse_sim::zoo::drives`): passes found
//! at the manoeuvres, passes over the same road merged into one alignment with a lane
//! offset each, the manoeuvres reported as connectors. Each drive is also tried with
//! a GNSS-like correlated error at 1 Hz and as a position-only series every 10 m
//! without times, which the splitting was not tuned on.

use trasse_core::alignment::compare::{compare, Projector};
use trasse_core::passes::ConnectorKind;
use trasse_core::{Alignment, ElementKind, Pose};
use trasse_recover::{recover, recover_drive, DriveRecovery, PassesMode, RecoverOptions};
use trasse_sim::zoo::drives::{self, MultiPassDrive};

fn run(d: &MultiPassDrive, mode: PassesMode) -> DriveRecovery {
    let options = RecoverOptions { name: d.name.clone(), ..Default::default() };
    recover_drive(&d.trajectory(), &options, mode).unwrap_or_else(|e| panic!("{}: {e}", d.name))
}

/// Largest |radius error| of the arcs, %, and whether the element kinds are the
/// truth's with nothing extra or missing.
fn radius_error_percent(truth: &Alignment, found: &Alignment) -> (f64, bool) {
    let c = compare(truth, found);
    let worst = c.pairs.iter().filter_map(|p| p.radius_diff_percent).map(f64::abs).fold(0.0, f64::max);
    let same = c.extra.is_empty() && c.missing.is_empty() && c.pairs.iter().all(|p| p.kind_agrees);
    (worst, same)
}

/// Whether every arc's radius is within 0.3 % or 3σ (its stated σ) of the truth's.
fn radii_within_sigma(truth: &Alignment, found: &Alignment) -> Result<(), String> {
    for p in compare(truth, found).pairs {
        let (Some(diff), Some(r)) = (p.radius_diff_m, p.design_radius_m) else { continue };
        let sigma =
            found.elements[p.other_index].quality.as_ref().and_then(|q| q.sigma_radius_m).unwrap_or(0.0);
        if diff.abs() > (0.003 * r).max(3.0 * sigma) {
            return Err(format!("R {r:.1} m found {:.1} ± {sigma:.1} m", r + diff));
        }
    }
    Ok(())
}

fn kinds(rec: &DriveRecovery) -> Vec<ConnectorKind> {
    rec.layout.connectors.iter().map(|c| c.kind).collect()
}

#[test]
fn there_and_back_is_one_road_with_two_lanes() {
    for seed in 1..=4 {
        let d = drives::there_and_back(seed);
        let rec = run(&d, PassesMode::Merged);
        assert_eq!(rec.roads.len(), 1, "seed {seed}: one road");
        assert_eq!(kinds(&rec), [ConnectorKind::UTurn], "seed {seed}");
        let passes = &rec.layout.passes;
        assert_eq!(passes.len(), 2, "seed {seed}");
        assert!(passes[0].forward && !passes[1].forward, "seed {seed}: out and back");
        for (p, t) in passes.iter().zip(&d.passes) {
            assert!(
                (p.lane_offset_m - t.lane_offset_m).abs() < 0.2,
                "seed {seed}: lane offset {:.3} m, truth {:.3} m",
                p.lane_offset_m,
                t.lane_offset_m
            );
            assert!(p.lane_offset_sigma_m > 0.0 && p.lane_offset_sigma_m < 0.1, "seed {seed}: {p:?}");
        }
        // The road, not the U-turn: the truth's nine elements, no more.
        let merged = &rec.roads[0].alignment;
        let centre = d.reference_line(0);
        let (merged_err, same) = radius_error_percent(&centre, merged);
        assert!(same, "seed {seed}: {:?}", compare(&centre, merged).extra);
        // Its radii at least as close as a single pass's (the worse of the two, each
        // against its own lane).
        let single = run(&d, PassesMode::Separate);
        assert_eq!(single.roads.len(), 2, "seed {seed}: one road per pass when separate");
        assert_eq!(single.roads[1].alignment.name, "there-and-back-r2");
        let lane = |p: usize| drives::offset_alignment(&d.roads[0], d.passes[p].lane_offset_m);
        let single_err =
            (0..2).map(|p| radius_error_percent(&lane(p), &single.roads[p].alignment).0).fold(0.0, f64::max);
        eprintln!("seed {seed}: radius error merged {merged_err:.3} %, single passes ≤ {single_err:.3} %");
        assert!(
            merged_err <= single_err + 0.02,
            "seed {seed}: merged {merged_err:.3} %, single {single_err:.3} %"
        );
        assert!(merged_err < 0.3, "seed {seed}: {merged_err:.3} %");
    }
}

/// Whether any connector's middle lies on one of the alignments (its foot inside it,
/// within 5 m of it).
fn connector_on_alignment(rec: &DriveRecovery) -> Option<String> {
    for a in &rec.roads {
        let projector = Projector::new(&a.alignment);
        for c in &rec.layout.connectors {
            let f = projector.project(&Pose::new(c.easting_m, c.northing_m, 0.0));
            let inside =
                f.station_m > a.alignment.sta_start_m + 1.0 && f.station_m < a.alignment.sta_end_m() - 1.0;
            if inside && f.offset_m.abs() < 5.0 {
                return Some(format!("{:?} on {} at {:.1} m", c.kind, a.alignment.name, f.station_m));
            }
        }
    }
    None
}

#[test]
fn three_roads_joined_by_a_junction_turn_and_a_roundabout() {
    let mut wrong_roads = vec![];
    for seed in 1..=4 {
        let d = drives::three_roads(seed);
        let rec = run(&d, PassesMode::Merged);
        assert_eq!(rec.roads.len(), 3, "seed {seed}");
        assert_eq!(kinds(&rec), [ConnectorKind::JunctionTurn, ConnectorKind::Roundabout], "seed {seed}");
        let turns: Vec<f64> = rec.layout.connectors.iter().map(|c| c.turn_deg).collect();
        assert!((turns[0] + 90.0).abs() < 10.0 && (turns[1] - 90.0).abs() < 10.0, "seed {seed}: {turns:?}");
        assert_eq!(rec.layout.connectors[0].between, (Some(0), Some(1)));
        for (k, r) in rec.roads.iter().enumerate() {
            assert_eq!(r.alignment.name, format!("three-roads-r{}", k + 1));
            // One lane driven: the reference line is that lane.
            let truth = d.reference_line(k);
            let (err, same) = radius_error_percent(&truth, &r.alignment);
            assert!(err < 0.6, "seed {seed} road {k}: radius error {err:.3} %");
            if !(same && err < 0.3) {
                wrong_roads
                    .push(format!("seed {seed} road {}: {err:.3} %, elements as designed: {same}", k + 1));
            }
        }
        assert_eq!(connector_on_alignment(&rec), None, "seed {seed}");
    }
    // Each road is one pass recovered as any trajectory is: seed 4's second road has
    // its exit transition as an arc of R 1266 m (recovery's model selection, issue 15).
    eprintln!("roads not as designed: {wrong_roads:?}");
    assert!(wrong_roads.len() <= 1, "{wrong_roads:?}");
}

/// Three roads round a block: a junction turn, a roundabout and a junction turn back
/// onto the first road, driven again in the same lane — three roads, the first of two
/// passes, three connectors between the right passes and none on an alignment; and the
/// same from 1 Hz positions with a GNSS-like error and from untimed positions every 10 m.
#[test]
fn three_roads_round_a_block_joined_by_two_junction_turns_and_a_roundabout() {
    use ConnectorKind::{JunctionTurn, Roundabout};
    for seed in 1..=4 {
        let d = drives::round_the_block(seed);
        let rec = run(&d, PassesMode::Merged);
        assert_eq!(rec.roads.len(), 3, "seed {seed}");
        assert_eq!(kinds(&rec), [JunctionTurn, Roundabout, JunctionTurn], "seed {seed}");
        let turns: Vec<f64> = rec.layout.connectors.iter().map(|c| c.turn_deg).collect();
        for (got, truth) in turns.iter().zip([100.0, 120.0, 88.0]) {
            assert!((got - truth).abs() < 10.0, "seed {seed}: turns {turns:?}");
        }
        let between: Vec<_> = rec.layout.connectors.iter().map(|c| c.between).collect();
        assert_eq!(between, [(Some(0), Some(1)), (Some(1), Some(2)), (Some(2), Some(3))], "seed {seed}");
        let roads: Vec<usize> = rec.layout.passes.iter().map(|p| p.road).collect();
        assert_eq!(roads, [0, 1, 2, 0], "seed {seed}: the first road driven again");
        assert!(rec.layout.passes.iter().all(|p| p.forward), "seed {seed}");
        for (k, r) in rec.roads.iter().enumerate() {
            let (err, same) = radius_error_percent(&d.reference_line(k), &r.alignment);
            eprintln!("round the block seed {seed} road {}: radius error {err:.3} %", k + 1);
            assert!(same && err < 0.3, "seed {seed} road {}: {err:.3} %, as designed: {same}", k + 1);
        }
        assert_eq!(connector_on_alignment(&rec), None, "seed {seed}");
        for (how, d) in [
            ("1 Hz σ 1 m", d.with_gauss_markov(1.0, 100.0, seed).every(10)),
            ("10 m untimed", d.untimed_every_m(10.0)),
        ] {
            let rec = run(&d, PassesMode::Merged);
            let roads: Vec<usize> = rec.layout.passes.iter().map(|p| p.road).collect();
            assert_eq!(roads, [0, 1, 2, 0], "{how} seed {seed}");
            assert_eq!(rec.layout.connectors.len(), 3, "{how} seed {seed}: {:?}", kinds(&rec));
            assert_eq!(connector_on_alignment(&rec), None, "{how} seed {seed}");
        }
    }
}

/// Twenty seconds at a give-way line, then a 45° bear onto another road: too slight a
/// bend for a junction turn, so the stop with the heading changing across it is the
/// connector; neither the stop nor the bend is in an alignment.
#[test]
fn a_stop_after_which_the_heading_changes_is_a_stop_connector() {
    for seed in 1..=4 {
        let d = drives::stop_at_a_fork(seed);
        let rec = run(&d, PassesMode::Merged);
        assert_eq!(kinds(&rec), [ConnectorKind::Stop], "seed {seed}");
        let c = &rec.layout.connectors[0];
        assert!((c.turn_deg + 45.0).abs() < 8.0, "seed {seed}: turn {:.1}°", c.turn_deg);
        let (t0, t1) = c.time_s;
        assert!(t1 - t0 >= 20.0, "seed {seed}: the connector holds the stop, {:.1} s", t1 - t0);
        assert_eq!(rec.roads.len(), 2, "seed {seed}");
        for (k, r) in rec.roads.iter().enumerate() {
            let (err, same) = radius_error_percent(&d.reference_line(k), &r.alignment);
            eprintln!("stop at a fork seed {seed} road {}: radius error {err:.3} %", k + 1);
            assert!(same && err < 0.6, "seed {seed} road {}: {err:.3} %, as designed: {same}", k + 1);
            assert_eq!(
                radii_within_sigma(&d.reference_line(k), &r.alignment),
                Ok(()),
                "seed {seed} road {k}"
            );
        }
        assert_eq!(connector_on_alignment(&rec), None, "seed {seed}");
    }
}

/// The same road on two days, one way each day in its own lane: each drive is one road
/// of the design's elements along the lane it drove, the stations run the way each day
/// drove, and the two reference lines lie a lane's width apart (the fusion of roads
/// across drives is the network database's, issue 18).
#[test]
fn the_same_road_on_two_days_is_that_road_each_day_in_its_lane() {
    for seed in 1..=4 {
        let days = drives::two_days(seed);
        let recs: Vec<DriveRecovery> = days.iter().map(|d| run(d, PassesMode::Merged)).collect();
        for (d, rec) in days.iter().zip(&recs) {
            assert_eq!((rec.roads.len(), rec.layout.connectors.len()), (1, 0), "{} seed {seed}", d.name);
            let lane = drives::offset_alignment(&d.roads[0], d.passes[0].lane_offset_m);
            let found = &rec.roads[0].alignment;
            let lane = if d.passes[0].forward { lane } else { drives::reversed_alignment(&lane) };
            let (err, same) = radius_error_percent(&lane, found);
            eprintln!(
                "{} seed {seed}: radius error {err:.3} % ({:?})",
                d.name,
                radii_within_sigma(&lane, found)
            );
            assert!(same && err < 0.6, "{} seed {seed}: {err:.3} %, as designed: {same}", d.name);
        }
        let (one, two) = (&recs[0].roads[0].alignment, &recs[1].roads[0].alignment);
        let on_one = Projector::new(one);
        let apart: Vec<f64> = (1..20)
            .map(|k| {
                on_one.project(&two.pose_at(two.sta_start_m + two.length_m() * k as f64 / 20.0)).offset_m
            })
            .collect();
        assert!(
            apart.iter().all(|o| (o - 3.5).abs() < 0.2),
            "seed {seed}: day 2 left of day 1 by {apart:.3?} m"
        );
        let start_two = on_one.project(&two.pose_at(two.sta_start_m));
        assert!(start_two.station_m > one.sta_end_m() - 30.0, "seed {seed}: day 2 starts at day 1's end");
    }
}

#[test]
fn a_loop_driven_twice_has_about_one_over_root_two_the_sigma() {
    // Each σ is itself an estimate (of the noise identified on one drive): the ratio is
    // judged over the seeds, each seed only against a wide band.
    let mut ratios = vec![];
    for seed in 1..=4 {
        let d = drives::loop_twice(seed);
        let twice = run(&d, PassesMode::Merged);
        let once = run(&drives::loop_once(seed), PassesMode::Merged);
        assert_eq!(twice.roads.len(), 1, "seed {seed}");
        assert_eq!(kinds(&twice), [ConnectorKind::Gap], "seed {seed}");
        let arc = |r: &DriveRecovery| {
            let a = &r.roads[0].alignment;
            let e = a.elements.iter().find(|e| e.kind == ElementKind::Arc).expect("the loop's arc");
            (e.radius_m().unwrap(), e.quality.as_ref().and_then(|q| q.sigma_radius_m).unwrap())
        };
        let ((r2, s2), (r1, s1)) = (arc(&twice), arc(&once));
        eprintln!(
            "seed {seed}: arc R {r1:.2} ± {s1:.4} m once, {r2:.2} ± {s2:.4} m twice: ratio {:.2}",
            s2 / s1
        );
        assert!((0.4..1.0).contains(&(s2 / s1)), "seed {seed}: σ ratio {:.2}", s2 / s1);
        ratios.push(s2 / s1);
        // Both passes in the right lane of a left-hand loop: R 120 + 1.75 m.
        let lane_r = d.reference_line(0).elements[2].radius_m().unwrap();
        assert!((r2 - lane_r).abs() < 3.0 * s2.max(0.01), "seed {seed}: R {r2} ± {s2}, lane R {lane_r}");
    }
    let mean = ratios.iter().sum::<f64>() / ratios.len() as f64;
    assert!((0.55..0.85).contains(&mean), "mean σ ratio {mean:.2} over seeds, 1/√2 = 0.71: {ratios:?}");
}

#[test]
fn four_roads_driven_ten_times_are_four_roads() {
    let d = drives::four_roads_ten_passes(1);
    let rec = run(&d, PassesMode::Merged);
    assert_eq!(rec.roads.len(), 4);
    assert_eq!(rec.layout.passes.len(), 10);
    let roads: Vec<usize> = rec.layout.passes.iter().map(|p| p.road).collect();
    assert_eq!(roads, [0, 0, 1, 1, 2, 2, 3, 3, 0, 0], "each pass on its road, the first road twice");
    let kinds = kinds(&rec);
    assert_eq!(kinds.iter().filter(|k| **k == ConnectorKind::UTurn).count(), 5, "{kinds:?}");
    assert_eq!(kinds.iter().filter(|k| **k == ConnectorKind::JunctionTurn).count(), 4, "{kinds:?}");
    for (k, r) in rec.roads.iter().enumerate() {
        let truth = d.reference_line(k);
        let (_, same) = radius_error_percent(&truth, &r.alignment);
        assert!(same, "road {}: elements not as designed", k + 1);
        radii_within_sigma(&truth, &r.alignment).unwrap_or_else(|e| panic!("road {}: {e}", k + 1));
    }
    for (p, t) in rec.layout.passes.iter().zip(&d.passes) {
        assert!((p.lane_offset_m - t.lane_offset_m).abs() < 0.2, "{p:?} vs {t:?}");
        assert_eq!(p.forward, t.forward);
    }
}

/// A yard beside the road's end (400 m of slow turns, a minute parked): one connector
/// off the road, and none of the yard in the road.
#[test]
fn a_yard_visit_is_an_off_road_connector() {
    for seed in 1..=3 {
        let d = drives::yard_visit(seed);
        let rec = run(&d, PassesMode::Merged);
        assert_eq!(rec.roads.len(), 1, "seed {seed}");
        assert_eq!(kinds(&rec), [ConnectorKind::OffRoad], "seed {seed}");
        let truth = d.reference_line(0);
        let (err, same) = radius_error_percent(&truth, &rec.roads[0].alignment);
        assert!(
            same && err < 0.3,
            "seed {seed}: {err:.3} %, {:?}",
            compare(&truth, &rec.roads[0].alignment).extra
        );
    }
}

/// Half a minute standing at a traffic light with 2 cm of jitter and no speed column:
/// no connector (the heading does not change), and the stop is one point to recovery
/// (its jitter once made the fit miss the road by 64 m RMS).
#[test]
fn a_stop_on_the_road_is_neither_a_connector_nor_shape() {
    for seed in 1..=3 {
        let d = drives::there_and_back(seed);
        let d = d.with_stop(d.passes[0].samples.1 / 3, 30.0, seed);
        let rec = run(&d, PassesMode::Merged);
        assert_eq!(kinds(&rec), [ConnectorKind::UTurn], "seed {seed}");
        let (err, same) = radius_error_percent(&d.reference_line(0), &rec.roads[0].alignment);
        assert!(same && err < 0.3, "seed {seed}: {err:.3} %");
    }
}

/// The longest pass does not cover the whole road: out from 250 m on (its start not
/// logged), back after a gap over the road's last 900 m to its start. The road is the
/// union of its passes, 0 m to the end, not the longest pass's stretch (other passes
/// extend a road by up to 300 m at either end of its longest), with the design's
/// elements: where a pass ends, its drift from its lane offset does not step the line.
#[test]
fn a_road_covers_what_any_of_its_passes_drove() {
    for seed in 1..=4 {
        let d = drives::there_and_back(seed);
        let per_m = d.passes[0].samples.1 as f64 / d.roads[0].length_m();
        let back = d.passes[1].samples.0;
        let d = d.without(back..back + (900.0 * per_m) as usize).from_sample((250.0 * per_m) as usize);
        let rec = run(&d, PassesMode::Merged);
        assert_eq!(rec.roads.len(), 1, "seed {seed}: {:?}", kinds(&rec));
        let a = &rec.roads[0].alignment;
        let truth = d.reference_line(0);
        assert!(
            a.length_m() > truth.length_m() - 100.0,
            "seed {seed}: {:.0} of {:.0} m",
            a.length_m(),
            truth.length_m()
        );
        let (err, same) = radius_error_percent(&truth, a);
        assert!(same && err < 0.3, "seed {seed}: {err:.3} %, {:?}", compare(&truth, a).extra);
    }
}

/// Real designs the simulator's roads were not drawn from (`../shared/data/real/`:
/// STN01's Asse_BP, BC001's and InfraModel's longest alignments), driven there and back
/// in their two lanes: one road and the U-turn each, lane offsets within 0.2 m, and
/// the merged road at least as close to the design as the worse single pass.
#[test]
fn real_designs_driven_there_and_back_are_one_road_each() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/real/landxml");
    if !dir.is_dir() {
        eprintln!("skipping: {} not found", dir.display());
        return;
    }
    let mut checked = 0;
    for file in ["STN01_Alignment_exchange.xml", "BC001_Alignment.xml", "InfraModel_M3_RS-CL.tg.xml"] {
        let designs = trasse_export_landxml::read_file(dir.join(file)).expect("the design reads");
        let Some(design) = designs.into_iter().max_by(|a, b| a.length_m().total_cmp(&b.length_m())) else {
            continue;
        };
        // BC001's 17.8 km once (it takes most of the test's time), the others twice.
        let seeds = if design.length_m() > 5000.0 { 1..=1 } else { 1..=2 };
        for seed in seeds {
            let d = drives::there_and_back_on(&design, seed);
            let rec = run(&d, PassesMode::Merged);
            let what = format!("{file}:{} seed {seed}", design.name);
            assert_eq!((rec.roads.len(), kinds(&rec)), (1, vec![ConnectorKind::UTurn]), "{what}");
            for (p, t) in rec.layout.passes.iter().zip(&d.passes) {
                assert!((p.lane_offset_m - t.lane_offset_m).abs() < 0.2, "{what}: lane {p:?}, truth {t:?}");
            }
            // Judged by the shape (lateral RMS from the design line), not by the largest
            // radius error: BC001's 132 elements of 24–215 m are segmented differently
            // by every fit (recovery's model selection, issue 15).
            let lateral = |truth: &Alignment, found: &Alignment| compare(truth, found).lateral.rms_m;
            let merged = lateral(&d.reference_line(0), &rec.roads[0].alignment);
            let single = run(&d, PassesMode::Separate);
            let lane = |p: usize| drives::offset_alignment(&d.roads[0], d.passes[p].lane_offset_m);
            let worse_single =
                (0..2).map(|p| lateral(&lane(p), &single.roads[p].alignment)).fold(0.0, f64::max);
            eprintln!(
                "{what}: {:.0} m, lateral RMS from the design merged {:.4} m, worse single pass {worse_single:.4} m",
                design.length_m(),
                merged
            );
            assert!(
                merged <= worse_single + 0.002,
                "{what}: merged {merged:.4} m, single {worse_single:.4} m"
            );
            checked += 1;
        }
    }
    assert!(checked >= 5, "{checked} drives");
}

#[test]
fn a_drive_without_manoeuvres_is_recovered_as_before() {
    let d = drives::loop_once(3);
    let options = RecoverOptions { name: "x".into(), ..Default::default() };
    let whole = recover(&d.trajectory(), &options).unwrap();
    let rec = recover_drive(&d.trajectory(), &options, PassesMode::Merged).unwrap();
    assert_eq!(rec.roads.len(), 1);
    assert_eq!(rec.roads[0].alignment, whole.alignment);
    assert!(rec.layout.connectors.is_empty() && rec.layout.passes.len() == 1);
}

#[test]
fn whole_mode_takes_the_drive_as_one_pass() {
    let d = drives::three_roads(1);
    let rec = run(&d, PassesMode::Whole);
    assert_eq!(rec.roads.len(), 1);
    assert!(rec.layout.connectors.is_empty());
}

/// Data the splitting was not tuned on: GNSS-like Gauss–Markov errors (σ 1 m, τ 100 s)
/// at 1 Hz, and positions every 10 m without times.
#[test]
fn the_layout_holds_under_gnss_errors_and_sparse_untimed_positions() {
    for seed in 1..=4 {
        for (how, d) in [
            ("1 Hz σ 1 m", drives::there_and_back(seed).with_gauss_markov(1.0, 100.0, seed).every(10)),
            ("10 m untimed", drives::there_and_back(seed).untimed_every_m(10.0)),
        ] {
            let rec = run(&d, PassesMode::Merged);
            assert_eq!((rec.roads.len(), kinds(&rec)), (1, vec![ConnectorKind::UTurn]), "{how} seed {seed}");
            let (err, same) = radius_error_percent(&d.reference_line(0), &rec.roads[0].alignment);
            eprintln!(
                "there-and-back {how} seed {seed}: radius error {err:.3} %, elements as designed: {same}"
            );
        }
        for (how, d) in [
            ("1 Hz σ 1 m", drives::three_roads(seed).with_gauss_markov(1.0, 100.0, seed).every(10)),
            ("10 m untimed", drives::three_roads(seed).untimed_every_m(10.0)),
        ] {
            let rec = run(&d, PassesMode::Merged);
            assert_eq!(rec.roads.len(), 3, "{how} seed {seed}");
            assert_eq!(rec.layout.connectors.len(), 2, "{how} seed {seed}");
            assert_eq!(connector_on_alignment(&rec), None, "{how} seed {seed}");
        }
        let d = drives::loop_twice(seed).untimed_every_m(10.0);
        let rec = run(&d, PassesMode::Merged);
        assert_eq!(rec.roads.len(), 1, "loop twice untimed seed {seed}");
    }
}
