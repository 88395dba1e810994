//! A whole drive: split into passes at its manoeuvres, passes over the same road
//! matched, one alignment per road from all its passes ([`recover_drive`]).
//!
//! The stages, in the order the data go through them:
//! 1. `split`: passes and manoeuvres (U-turns, junction turns, roundabouts, stops,
//!    gaps) from the positions alone;
//! 2. `roads`: passes over the same road matched (either direction, any lane) and,
//!    with [`PassesMode::Merged`], merged into one series on the centre of the driven
//!    lanes after a first fit of the road's longest pass;
//! 3. [`recover`] of each road's series (in parallel), then every pass projected onto
//!    its road's alignment for its lane offset, direction and stations.
//!
//! A drive without a manoeuvre is one pass over one road: [`recover_drive`] then gives
//! exactly what [`recover`] gives for the whole trajectory.

mod roads;
mod split;

use crate::{recover, RecoverOptions, Recovery};
use rayon::prelude::*;
use trasse_core::alignment::compare::Projector;
use trasse_core::passes::{Connector, DriveLayout, Pass};
use trasse_core::{Error, Result, Trajectory};

/// How passes over the same road become alignments.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PassesMode {
    /// One alignment per road from all passes over it (a lateral offset per pass).
    #[default]
    Merged,
    /// One alignment per pass.
    Separate,
    /// The whole trajectory is one pass over one road, manoeuvres or not (a road whose
    /// own curves are tighter than a junction turn: hairpins, a roundabout's ring).
    Whole,
}

impl PassesMode {
    /// `merged`, `separate` or `whole` (the CLI's `--passes` names).
    pub fn as_str(self) -> &'static str {
        match self {
            PassesMode::Merged => "merged",
            PassesMode::Separate => "separate",
            PassesMode::Whole => "whole",
        }
    }

    /// Parses [`as_str`](Self::as_str) names.
    pub fn parse(text: &str) -> Option<PassesMode> {
        [PassesMode::Merged, PassesMode::Separate, PassesMode::Whole].into_iter().find(|m| m.as_str() == text)
    }
}

/// What [`recover_drive`] found: one recovery per road and the drive's layout (which
/// pass belongs to which road, in which lane; the connectors between the passes).
#[derive(Debug, Clone)]
pub struct DriveRecovery {
    /// One recovery per road, in the time order of the roads' first passes. A drive
    /// of one road names its alignment [`RecoverOptions::name`]; more roads are
    /// `<name>-r1`, `<name>-r2`, …
    pub roads: Vec<Recovery>,
    /// The passes (road indices into [`roads`](Self::roads)) and connectors.
    pub layout: DriveLayout,
}

impl DriveRecovery {
    /// RMS of the orthogonal position residuals over all roads, m (each road's RMS
    /// weighted by the points it used).
    pub fn residual_rms_m(&self) -> f64 {
        let (sum, n) = self.roads.iter().fold((0.0, 0usize), |(s, n), r| {
            (s + r.residual_rms_m.powi(2) * r.points_used as f64, n + r.points_used)
        });
        if n == 0 {
            f64::NAN
        } else {
            (sum / n as f64).sqrt()
        }
    }

    /// The roads' alignments, in road order.
    pub fn alignments(&self) -> Vec<trasse_core::Alignment> {
        self.roads.iter().map(|r| r.alignment.clone()).collect()
    }
}

/// Recovers every road of a drive from its passes.
pub fn recover_drive(
    trajectory: &Trajectory,
    options: &RecoverOptions,
    mode: PassesMode,
) -> Result<DriveRecovery> {
    options.validate()?;
    let found = split::split(trajectory);
    let found = match mode {
        PassesMode::Whole => split::whole(trajectory, found.stops),
        _ => found,
    };
    // Stops as speed 0 where the trajectory states no speed: recovery then merges each
    // into one point (their jitter, centimetres to metres, would be shape to it).
    let marked = mark_stops(trajectory, &found.stops);
    let trajectory = marked.as_ref().unwrap_or(trajectory);
    let ep = &trajectory.epochs;
    let times = |(a, b): (usize, usize)| {
        let t = |i: usize| ep.get(i).map_or(f64::NAN, |x| x.time_s);
        (t(a), if b > a { t(b - 1) } else { t(a) })
    };
    if found.manoeuvres.is_empty() && found.passes.len() == 1 {
        let rec = recover(trajectory, options)?;
        let a = &rec.alignment;
        let pass = Pass {
            road: 0,
            epochs: (0, ep.len()),
            forward: true,
            lane_offset_m: 0.0,
            lane_offset_sigma_m: f64::NAN,
            station_m: (a.sta_start_m, a.sta_end_m()),
            time_s: times((0, ep.len())),
        };
        return Ok(DriveRecovery {
            roads: vec![rec],
            layout: DriveLayout { passes: vec![pass], connectors: vec![] },
        });
    }
    let groups: Vec<Vec<(usize, bool)>> = match mode {
        PassesMode::Merged => roads::match_passes(trajectory, &found.passes),
        PassesMode::Separate | PassesMode::Whole => {
            (0..found.passes.len()).map(|p| vec![(p, true)]).collect()
        }
    };
    let name = |r: usize| {
        if groups.len() == 1 {
            options.name.clone()
        } else {
            format!("{}-r{}", options.name, r + 1)
        }
    };
    let recovered: Vec<Result<RoadResult>> = groups
        .par_iter()
        .enumerate()
        .map(|(r, members)| {
            let opts = RecoverOptions { name: name(r), ..options.clone() };
            road(trajectory, &found.passes, members, r, &opts).map_err(|e| {
                let list: Vec<String> = members
                    .iter()
                    .map(|&(p, _)| {
                        format!("{} (epochs {}–{})", p + 1, found.passes[p].0 + 1, found.passes[p].1)
                    })
                    .collect();
                Error::invalid(format!("road {} from pass(es) {}", r + 1, list.join(", ")), e.to_string())
            })
        })
        .collect();
    let mut roads_out = Vec::with_capacity(recovered.len());
    let mut passes: Vec<Option<Pass>> = vec![None; found.passes.len()];
    for res in recovered {
        let (rec, ps) = res?;
        roads_out.push(rec);
        for (p, mut pass) in ps {
            pass.time_s = times(pass.epochs);
            passes[p] = Some(pass);
        }
    }
    let passes: Vec<Pass> = passes.into_iter().map(|p| p.expect("every pass is in one road")).collect();
    let connectors = found
        .manoeuvres
        .iter()
        .map(|m| {
            let (a, b) = m.epochs;
            // A plain gap has no epochs: its place is the middle of the jump.
            let (lo, hi) = (a.saturating_sub(1).min(ep.len() - 1), b.min(ep.len() - 1));
            let mid = if b > a { &ep[(a + b) / 2] } else { &ep[lo] };
            let (easting_m, northing_m) = if b > a {
                (mid.easting_m, mid.northing_m)
            } else {
                ((ep[lo].easting_m + ep[hi].easting_m) / 2.0, (ep[lo].northing_m + ep[hi].northing_m) / 2.0)
            };
            let before = passes.iter().rposition(|p| p.epochs.1 <= a);
            let after = passes.iter().position(|p| p.epochs.0 >= b);
            Connector {
                kind: m.kind,
                epochs: m.epochs,
                easting_m,
                northing_m,
                time_s: times(m.epochs),
                length_m: m.length_m,
                turn_deg: m.turn_deg,
                between: (before, after),
            }
        })
        .collect();
    Ok(DriveRecovery { roads: roads_out, layout: DriveLayout { passes, connectors } })
}

/// The trajectory with speed 0 at the epochs of `stops` that state no speed (`None`
/// when there is nothing to mark).
fn mark_stops(trajectory: &Trajectory, stops: &[(usize, usize)]) -> Option<Trajectory> {
    let unmarked =
        |&(a, b): &(usize, usize)| trajectory.epochs[a..b].iter().any(|e| !e.speed_mps.is_finite());
    if !stops.iter().any(unmarked) {
        return None;
    }
    let mut t = trajectory.clone();
    for &(a, b) in stops {
        for e in &mut t.epochs[a..b] {
            if !e.speed_mps.is_finite() {
                e.speed_mps = 0.0;
            }
        }
    }
    Some(t)
}

/// How far a road's longest pass is extended by tangents at both ends for its other
/// passes, m: what they drive beyond it, up to this far, is part of the road (farther,
/// a tangent no longer follows a winding road well enough to project onto).
const EXTEND_M: f64 = 300.0;

/// How much of a pass's ends is not taken to extend its road beyond the road's longest
/// pass, m ([`roads::trim_beyond`]).
const END_MARGIN_M: f64 = 50.0;

/// Smallest σ given to the passes of a merged road, m (a trajectory CSV's positions
/// are written to 0.1 mm).
const MIN_SIGMA_M: f64 = 0.001;

/// One road's recovery and its passes (index in the drive, place on the road).
type RoadResult = (Recovery, Vec<(usize, Pass)>);

/// The epochs `range` of `trajectory` as a trajectory of their own.
fn part(t: &Trajectory, (a, b): (usize, usize)) -> Trajectory {
    Trajectory {
        crs: t.crs.clone(),
        gps_week: t.gps_week,
        height_datum: t.height_datum,
        epochs: t.epochs[a..b].to_vec(),
    }
}

/// One road from its passes (`members`: pass index and direction relative to the
/// first, its longest pass): its recovery and each pass's place on it.
fn road(
    trajectory: &Trajectory,
    ranges: &[(usize, usize)],
    members: &[(usize, bool)],
    road_index: usize,
    options: &RecoverOptions,
) -> Result<RoadResult> {
    // Which ends of the road a manoeuvre borders (the drive's own start and end do
    // not), in the direction of its longest pass, which its chain runs: a pass's
    // start is at the road's start when it drove that way, else at its end.
    let n = trajectory.epochs.len();
    let ends_of = |&(p, along): &(usize, bool)| {
        let (after, before) = (ranges[p].0 > 0, ranges[p].1 < n);
        if along {
            (after, before)
        } else {
            (before, after)
        }
    };
    let first = tight_ends_trimmed(part(trajectory, ranges[members[0].0]), ends_of(&members[0]));
    let rec = if members.len() == 1 {
        recover(&first, options)?
    } else {
        // Alternation of the joint fit: offsets given the first pass's chain, then
        // the chain given the offsets.
        let start = recover(&first, options)?;
        let core = (start.alignment.sta_start_m, start.alignment.sta_end_m());
        let reference = roads::extended(&start.alignment, EXTEND_M);
        let projector = Projector::new(&reference);
        let projected: Vec<roads::Projected> = members
            .iter()
            .enumerate()
            .map(|(k, &(p, _))| {
                let mut on = roads::project(trajectory, ranges[p], &projector, core);
                // The longest pass is the chain's own: all of it is the road.
                if k > 0 {
                    roads::trim_beyond(&mut on, core, END_MARGIN_M);
                }
                on
            })
            .collect();
        let offsets: Vec<f64> = projected.iter().map(|p| p.offset_m).collect();
        let centre = roads::lane_centre(&offsets);
        log::debug!(
            target: "trasse_recover::decisions",
            "road {}: passes {:?} on the first's chain: offsets {:?} m, spread {:?} m, centre {centre:.3} m",
            road_index + 1,
            members,
            offsets,
            projected.iter().map(|p| p.spread_m).collect::<Vec<_>>()
        );
        // Passes without σ's get the largest scatter of any pass about the first chain
        // (at least 1 mm) as σ: the merged series is smoother than any pass, and
        // cross-validation would take its averaged noise for shape; one σ for all,
        // since the first pass's scatter about its own chain is its fit's residual,
        // the others' their noise and their misfit, and weights thousands of times
        // apart make the smoothing follow the well-weighted stretch alone.
        let sigma = projected.iter().map(|p| p.spread_m).fold(MIN_SIGMA_M, f64::max);
        let merged =
            roads::merge(&projected, &reference, centre, spacing_m(&first), sigma, trajectory.crs.clone());
        let beside_manoeuvre =
            members.iter().map(ends_of).fold((false, false), |a, b| (a.0 || b.0, a.1 || b.1));
        let mut merged = tight_ends_trimmed(
            Trajectory { height_datum: trajectory.height_datum, ..merged },
            beside_manoeuvre,
        );
        // Stations in the direction the road was first driven.
        let earliest = members.iter().min_by_key(|m| m.0).expect("a road has passes");
        if !earliest.1 {
            merged.epochs.reverse();
        }
        recover(&merged, options)?
    };
    let projector = Projector::new(&rec.alignment);
    let whole = (rec.alignment.sta_start_m, rec.alignment.sta_end_m());
    let passes = members
        .iter()
        .map(|&(p, _)| {
            let on = roads::project(trajectory, ranges[p], &projector, whole);
            let stations =
                (on.points.first().map_or(f64::NAN, |x| x.0), on.points.last().map_or(f64::NAN, |x| x.0));
            let single = members.len() == 1;
            let pass = Pass {
                road: road_index,
                epochs: ranges[p],
                forward: on.forward,
                lane_offset_m: if single { 0.0 } else { on.offset_m },
                lane_offset_sigma_m: if single { f64::NAN } else { on.offset_sigma_m },
                station_m: stations,
                time_s: (f64::NAN, f64::NAN),
            };
            (p, pass)
        })
        .collect();
    Ok((rec, passes))
}

/// Radius below which the end of a road's series is what the splitting left of the
/// manoeuvre beside it, m (the splitting's own limit for the bends next to one).
const END_TIGHT_R_M: f64 = 50.0;
/// How far from either end of a road's series tight bends are looked for, m.
const END_TIGHT_REACH_M: f64 = 30.0;

/// `t` without what it holds of a manoeuvre at the ends `ends` says (start, end) a
/// manoeuvre borders: where the track bends tighter than [`END_TIGHT_R_M`] within
/// [`END_TIGHT_REACH_M`] of such an end (three points
/// a chord apart, the chord 5 m or two spacings), the positions up to one chord beyond
/// the tightest bend go. The splitting's windows see a turn only once half of them
/// lies on it, and a fused trajectory rounds a turn's start: a road once began with
/// 2 m of R 27 m after 28 m of R 215 m of its junction turn, which the first fit
/// missed by 13× the noise and recovery refitted twice over.
fn tight_ends_trimmed(t: Trajectory, ends: (bool, bool)) -> Trajectory {
    let n = t.epochs.len();
    if n < 10 || ends == (false, false) {
        return t;
    }
    let chord = (2.0 * spacing_m(&t)).max(5.0);
    let mut along = vec![0.0; n];
    for i in 1..n {
        let (a, b) = (&t.epochs[i - 1], &t.epochs[i]);
        let step = (b.easting_m - a.easting_m).hypot(b.northing_m - a.northing_m);
        along[i] = along[i - 1] + if step.is_finite() { step } else { 0.0 };
    }
    let total = along[n - 1];
    if total < 4.0 * (END_TIGHT_REACH_M + chord) {
        return t;
    }
    // Curvature of the circle through the points a chord before and after `i`.
    let at = |s: f64| along.partition_point(|&x| x < s).min(n - 1);
    let tight = |i: usize| {
        let (a, c) = (at(along[i] - chord), at(along[i] + chord));
        if a == i || c == i {
            return false;
        }
        let p = |k: usize| (t.epochs[k].easting_m, t.epochs[k].northing_m);
        let (pa, pb, pc) = (p(a), p(i), p(c));
        let cross = (pb.0 - pa.0) * (pc.1 - pa.1) - (pb.1 - pa.1) * (pc.0 - pa.0);
        let sides = (pb.0 - pa.0).hypot(pb.1 - pa.1)
            * (pc.0 - pb.0).hypot(pc.1 - pb.1)
            * (pc.0 - pa.0).hypot(pc.1 - pa.1);
        sides > 0.0 && 2.0 * cross.abs() / sides > 1.0 / END_TIGHT_R_M
    };
    let start = (0..n).take_while(|&i| ends.0 && along[i] <= END_TIGHT_REACH_M).filter(|&i| tight(i)).last();
    let end = (0..n)
        .rev()
        .take_while(|&i| ends.1 && total - along[i] <= END_TIGHT_REACH_M)
        .filter(|&i| tight(i))
        .last();
    let from = start.map_or(0, |i| at(along[i] + chord));
    let to = end.map_or(n, |i| at(along[i] - chord) + 1);
    if from == 0 && to == n || from >= to {
        return t;
    }
    log::debug!(
        target: "trasse_recover::decisions",
        "road series: {:.1} m and {:.1} m of tight bends at its ends left out",
        along[from],
        total - along[to - 1]
    );
    Trajectory { epochs: t.epochs[from..to].to_vec(), ..t }
}

/// Median distance between consecutive positions, m (at least 0.2 m).
fn spacing_m(t: &Trajectory) -> f64 {
    let mut steps: Vec<f64> = t
        .epochs
        .windows(2)
        .map(|w| (w[1].easting_m - w[0].easting_m).hypot(w[1].northing_m - w[0].northing_m))
        .filter(|s| s.is_finite() && *s > 0.0)
        .collect();
    median(&mut steps).map_or(1.0, |m| m.max(0.2))
}

/// [`crate::segment::median`] (reordering `v`), `None` for no values.
fn median(v: &mut [f64]) -> Option<f64> {
    (!v.is_empty()).then(|| crate::segment::median(v))
}

#[cfg(test)]
mod tests {
    use super::tight_ends_trimmed;
    use trasse_core::alignment::ElementSpec;
    use trasse_core::{Alignment, Pose, Trajectory, TrajectoryEpoch, TrajectorySource};

    /// Positions every metre along `specs`.
    fn series(specs: &[ElementSpec]) -> Trajectory {
        let a = Alignment::from_chain("t", Pose::new(0.0, 0.0, 1.0), 0.0, specs).unwrap();
        let epochs = a
            .sample(1.0)
            .iter()
            .map(|s| TrajectoryEpoch {
                time_s: f64::NAN,
                easting_m: s.pose.easting_m,
                northing_m: s.pose.northing_m,
                height_m: f64::NAN,
                heading_rad: f64::NAN,
                speed_mps: f64::NAN,
                sigma_e_m: f64::NAN,
                sigma_n_m: f64::NAN,
                source: TrajectorySource::External,
            })
            .collect();
        Trajectory { crs: None, gps_week: None, height_datum: Default::default(), epochs }
    }

    /// Length of a series, m.
    fn length_m(t: &Trajectory) -> f64 {
        t.epochs
            .windows(2)
            .map(|w| (w[1].easting_m - w[0].easting_m).hypot(w[1].northing_m - w[0].northing_m))
            .sum()
    }

    #[test]
    fn a_turns_rest_at_an_end_beside_a_manoeuvre_goes_and_nothing_else() {
        // 6 m of an R 20 m turn before 400 m of line, and a line ending in an R 200 m bend.
        let specs = [
            ElementSpec::Arc { length_m: 6.0, curvature_per_m: 1.0 / 20.0 },
            ElementSpec::Line { length_m: 400.0 },
            ElementSpec::Arc { length_m: 20.0, curvature_per_m: -1.0 / 200.0 },
        ];
        let t = series(&specs);
        let total = length_m(&t);
        let trimmed = tight_ends_trimmed(t.clone(), (true, true));
        let cut = total - length_m(&trimmed);
        assert!((6.0..16.0).contains(&cut), "{cut:.1} m cut: the R 20 m turn and a chord");
        let first = &trimmed.epochs[0];
        assert!(first.easting_m.hypot(first.northing_m) > 6.0, "it starts past the turn");
        // Not where no manoeuvre borders the end (the drive's own start), and an
        // R 200 m bend is the road's.
        assert_eq!(tight_ends_trimmed(t.clone(), (false, true)).epochs.len(), t.epochs.len());
        let straight = series(&specs[1..]);
        assert_eq!(tight_ends_trimmed(straight.clone(), (true, true)).epochs.len(), straight.epochs.len());
    }
}
