//! Which passes drive the same road, and one series per road from all its passes.
//!
//! **Matching** (linear in the length: a hash grid of 20 m cells): each pass is sampled
//! every 5 m with its direction; two passes drive the same road where, along at least
//! half of the shorter one (and 100 m), a sample of one has a sample of the other
//! within [`MATCH_M`] that runs parallel or antiparallel to it within 25°. Crossing
//! roads meet at a point at an angle and never match; the two carriageways of a dual
//! carriageway are farther apart than one carriageway's lanes. Matched passes form
//! roads by union; each pass's direction relative to the road's longest pass follows
//! from the majority of its matches (the road's stations then run the way its first
//! pass in time drove it).
//!
//! **Merging** is a joint least-squares fit of one element chain to all passes with a
//! lateral offset per pass, solved by alternation: the offsets given the chain, then
//! the chain given the offsets. The chain of the longest pass is the start; every pass
//! is projected onto it, its lane offset is the median of its points' offsets, each
//! pass is moved onto the centre of the driven lanes (lanes are offsets within 1 m of
//! each other; the centre is their mean, each lane once), and the moved passes are
//! averaged on a common station grid. Averaging keeps each pass's error process (a
//! mean of `k` independent Gauss–Markov series is one with `σ/√k`), so recovery
//! identifies the merged noise as it would a single pass's and its σ's shrink as
//! passes add up.

use trasse_core::alignment::compare::Projector;
use trasse_core::angle::{azimuth_of, wrap_pi};
use trasse_core::{Alignment, Pose, Trajectory, TrajectoryEpoch};

/// Largest distance between two passes of one road, m (lanes of one carriageway).
const MATCH_M: f64 = 8.0;
/// Sample spacing of the passes for matching, m.
const SAMPLE_M: f64 = 5.0;
/// Hash-grid cell, m.
const CELL_M: f64 = 20.0;
/// Largest direction difference of matching samples, degrees (or from antiparallel).
const PARALLEL_DEG: f64 = 25.0;
/// Epochs slower than this are stopped, m/s (as recovery's default `stop_speed_mps`).
const STOPPED_MPS: f64 = 0.2;
/// Lane offsets closer than this are one lane, m.
const LANE_M: f64 = 1.0;

/// Samples of a pass every [`SAMPLE_M`]: position and azimuth of motion.
fn samples(traj: &Trajectory, (a, b): (usize, usize)) -> Vec<(f64, f64, f64)> {
    let pts: Vec<(f64, f64)> = traj.epochs[a..b]
        .iter()
        .filter(|x| x.easting_m.is_finite() && x.northing_m.is_finite())
        .map(|x| (x.easting_m, x.northing_m))
        .collect();
    let mut out = vec![];
    let mut last: Option<(f64, f64)> = None;
    for (k, p) in pts.iter().enumerate() {
        if last.is_some_and(|l| (p.0 - l.0).hypot(p.1 - l.1) < SAMPLE_M) {
            continue;
        }
        // Direction from the points a sample's length before and after.
        let back =
            pts[..k].iter().rev().find(|q| (q.0 - p.0).hypot(q.1 - p.1) >= SAMPLE_M).unwrap_or(&pts[0]);
        let ahead =
            pts[k..].iter().find(|q| (q.0 - p.0).hypot(q.1 - p.1) >= SAMPLE_M).unwrap_or(&pts[pts.len() - 1]);
        if back != ahead {
            out.push((p.0, p.1, azimuth_of(ahead.0 - back.0, ahead.1 - back.1)));
        }
        last = Some(*p);
    }
    out
}

/// Groups the passes into roads: for each road, its passes and whether each runs in
/// the direction of the road's longest pass.
pub(crate) fn match_passes(traj: &Trajectory, passes: &[(usize, usize)]) -> Vec<Vec<(usize, bool)>> {
    let sampled: Vec<Vec<(f64, f64, f64)>> = passes.iter().map(|&r| samples(traj, r)).collect();
    let cell = |e: f64, n: f64| ((e / CELL_M).floor() as i64, (n / CELL_M).floor() as i64);
    let mut grid: std::collections::HashMap<(i64, i64), Vec<(usize, usize)>> = Default::default();
    for (p, s) in sampled.iter().enumerate() {
        for (k, x) in s.iter().enumerate() {
            grid.entry(cell(x.0, x.1)).or_default().push((p, k));
        }
    }
    let np = passes.len();
    // counts[p][q] = (parallel, antiparallel) samples of p beside q.
    let mut counts = vec![vec![(0usize, 0usize); np]; np];
    let limit = PARALLEL_DEG.to_radians();
    for (p, s) in sampled.iter().enumerate() {
        for x in s {
            let (ci, cj) = cell(x.0, x.1);
            let mut nearest: Vec<Option<(f64, f64)>> = vec![None; np];
            for di in -1..=1 {
                for dj in -1..=1 {
                    for &(q, k) in grid.get(&(ci + di, cj + dj)).into_iter().flatten() {
                        if q == p {
                            continue;
                        }
                        let y = sampled[q][k];
                        let d = (y.0 - x.0).hypot(y.1 - x.1);
                        if d <= MATCH_M && nearest[q].is_none_or(|b| d < b.0) {
                            nearest[q] = Some((d, y.2));
                        }
                    }
                }
            }
            for (q, hit) in nearest.iter().enumerate() {
                if let Some((_, az)) = hit {
                    let diff = wrap_pi(az - x.2).abs();
                    if diff < limit {
                        counts[p][q].0 += 1;
                    } else if diff > std::f64::consts::PI - limit {
                        counts[p][q].1 += 1;
                    }
                }
            }
        }
    }
    // Union of matched pairs, with the relative direction along the union's edges.
    let mut edges: Vec<Vec<(usize, bool)>> = vec![vec![]; np];
    for p in 0..np {
        for q in p + 1..np {
            let beside = |a: usize, b: usize| counts[a][b].0 + counts[a][b].1;
            let shorter = sampled[p].len().min(sampled[q].len()).max(1);
            let overlap = beside(p, q).max(beside(q, p));
            if overlap * 2 >= shorter && overlap as f64 * SAMPLE_M >= 100.0 {
                let same = counts[p][q].0 + counts[q][p].0 >= counts[p][q].1 + counts[q][p].1;
                edges[p].push((q, same));
                edges[q].push((p, same));
            }
        }
    }
    let mut road_of: Vec<Option<usize>> = vec![None; np];
    let mut roads: Vec<Vec<(usize, bool)>> = vec![];
    // Longest passes first: each road's first pass is its longest.
    let mut order: Vec<usize> = (0..np).collect();
    order.sort_by_key(|&p| std::cmp::Reverse(sampled[p].len()));
    for &start in &order {
        if road_of[start].is_some() {
            continue;
        }
        let r = roads.len();
        let mut members = vec![(start, true)];
        road_of[start] = Some(r);
        let mut k = 0;
        while k < members.len() {
            let (p, dir) = members[k];
            for &(q, same) in &edges[p] {
                if road_of[q].is_none() {
                    road_of[q] = Some(r);
                    members.push((q, dir == same));
                }
            }
            k += 1;
        }
        members.sort_by_key(|m| m.0);
        // The road's first member is its longest pass.
        if let Some(i) = members.iter().position(|m| m.0 == start) {
            members.swap(0, i);
        }
        roads.push(members);
    }
    // Roads in the time order of their first pass.
    roads.sort_by_key(|m| m.iter().map(|x| x.0).min());
    roads
}

/// One pass projected onto a chain: its points in the chain's station order with
/// their station and lateral offset.
pub(crate) struct Projected {
    /// (station, offset, epoch) in station order.
    pub points: Vec<(f64, f64, TrajectoryEpoch)>,
    /// Median lateral offset, m, positive left of the chain's direction.
    pub offset_m: f64,
    /// 1σ of the offset, m (residual spread over the effective sample size).
    pub offset_sigma_m: f64,
    /// RMS of the points' offsets about [`offset_m`](Self::offset_m), m: the pass's
    /// lateral scatter about the chain.
    pub spread_m: f64,
    /// Whether the stations rise in the pass's epoch order (its first tenth against
    /// its last).
    pub forward: bool,
}

/// `chain` with tangents of `by_m` before its start and after its end: the other
/// passes of a road that drive beyond its longest pass are projected onto those.
pub(crate) fn extended(chain: &Alignment, by_m: f64) -> Alignment {
    use trasse_core::alignment::ElementSpec;
    let first = chain.elements[0].start;
    let (te, tn) = trasse_core::angle::azimuth_to_unit(first.heading_rad);
    let start = Pose::new(first.easting_m - by_m * te, first.northing_m - by_m * tn, first.heading_rad);
    let mut specs = vec![ElementSpec::Line { length_m: by_m }];
    specs.extend(chain.elements.iter().map(ElementSpec::of));
    specs.push(ElementSpec::Line { length_m: by_m });
    Alignment::from_chain(chain.name.clone(), start, chain.sta_start_m - by_m, &specs)
        .unwrap_or_else(|_| chain.clone())
}

/// Projects the pass's epochs onto the chain of `projector`, keeping those whose foot
/// lies inside it; its lane offset and σ come from the points whose stations lie in
/// `core_m` (the chain's own stretch, when the chain is [`extended`]).
pub(crate) fn project(
    traj: &Trajectory,
    range: (usize, usize),
    projector: &Projector<'_>,
    core_m: (f64, f64),
) -> Projected {
    let mut points: Vec<(f64, f64, TrajectoryEpoch)> = traj.epochs[range.0..range.1]
        .iter()
        .filter(|x| x.easting_m.is_finite() && x.northing_m.is_finite())
        // A stop is one place, not hundreds of offsets.
        .filter(|x| !(x.speed_mps.is_finite() && x.speed_mps.abs() < STOPPED_MPS))
        .filter_map(|x| {
            let f = projector.project(&Pose::new(x.easting_m, x.northing_m, 0.0));
            f.inside.then_some((f.station_m, f.offset_m, *x))
        })
        .collect();
    let k = (points.len() / 10).max(1).min(points.len());
    let mean = |s: &[(f64, f64, TrajectoryEpoch)]| s.iter().map(|x| x.0).sum::<f64>() / s.len().max(1) as f64;
    let forward = mean(&points[points.len() - k..]) >= mean(&points[..k]);
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    let in_core = |p: &&(f64, f64, TrajectoryEpoch)| p.0 >= core_m.0 && p.0 <= core_m.1;
    let mut offsets: Vec<f64> = points.iter().filter(in_core).map(|p| p.1).collect();
    let offset_m = super::median(&mut offsets).unwrap_or(0.0);
    let resid: Vec<f64> = points.iter().filter(in_core).map(|p| p.1 - offset_m).collect();
    let n = resid.len().max(1) as f64;
    let var = resid.iter().map(|r| r * r).sum::<f64>() / n;
    let tau = crate::autocorr::integrated_autocorrelation_time(&resid);
    Projected { points, offset_m, offset_sigma_m: (var * tau / n).sqrt(), spread_m: var.sqrt(), forward }
}

/// Drops from a pass projected onto an [`extended`] chain its points beyond the chain's
/// own stretch `core_m` that lie within `margin_m` of the pass's ends: a pass's first
/// and last metres are the way into and out of a manoeuvre, whose bends the splitting
/// trimmed from each pass differently; beyond the road's longest pass they would be
/// the road's ends (a spiral into a junction turn), inside it they are averaged away.
pub(crate) fn trim_beyond(pass: &mut Projected, core_m: (f64, f64), margin_m: f64) {
    let (Some(first), Some(last)) = (pass.points.first().map(|p| p.0), pass.points.last().map(|p| p.0))
    else {
        return;
    };
    pass.points.retain(|p| {
        (p.0 >= core_m.0 && p.0 <= core_m.1) || (p.0 >= first + margin_m && p.0 <= last - margin_m)
    });
}

/// The centre of the driven lanes: the mean of the lane offsets, each lane (offsets
/// within [`LANE_M`]) counted once.
pub(crate) fn lane_centre(offsets: &[f64]) -> f64 {
    let mut sorted = offsets.to_vec();
    sorted.sort_by(f64::total_cmp);
    let mut lanes: Vec<Vec<f64>> = vec![];
    for o in sorted {
        match lanes.last_mut() {
            Some(l) if o - l[l.len() - 1] < LANE_M => l.push(o),
            _ => lanes.push(vec![o]),
        }
    }
    let means: Vec<f64> = lanes.iter().map(|l| l.iter().sum::<f64>() / l.len() as f64).collect();
    means.iter().sum::<f64>() / means.len().max(1) as f64
}

/// The passes moved onto the centre line (each by `centre − its offset` along the
/// chain's left normal) and averaged on a station grid of `spacing_m`: one trajectory
/// in the chain's direction, each point on the chain's normal at its station at the
/// passes' mean offset there. Heights are averaged too; σ's combine as independent
/// (`√Σσ²/k`). The merged series has no times: its points are in station order, and
/// the passes' times run in different directions.
pub(crate) fn merge(
    passes: &[Projected],
    chain: &Alignment,
    centre_m: f64,
    spacing_m: f64,
    sigma_m: f64,
    crs: Option<String>,
) -> Trajectory {
    let st = chain.stationed();
    let lo = passes.iter().filter_map(|p| p.points.first().map(|x| x.0)).fold(f64::INFINITY, f64::min);
    let hi = passes.iter().filter_map(|p| p.points.last().map(|x| x.0)).fold(f64::NEG_INFINITY, f64::max);
    let mut epochs = vec![];
    if lo.is_finite() && hi > lo {
        let count = ((hi - lo) / spacing_m).floor() as usize + 1;
        let mut cursor = vec![0usize; passes.len()];
        for j in 0..count {
            let s = lo + j as f64 * spacing_m;
            let mut acc = Accumulator::default();
            for (p, pass) in passes.iter().enumerate() {
                let pts = &pass.points;
                if pts.len() < 2 || s < pts[0].0 || s > pts[pts.len() - 1].0 {
                    continue;
                }
                while cursor[p] + 2 < pts.len() && pts[cursor[p] + 1].0 <= s {
                    cursor[p] += 1;
                }
                let (a, b) = (&pts[cursor[p]], &pts[cursor[p] + 1]);
                // Interpolating across a gap in the pass would invent positions.
                if b.0 - a.0 > 10.0 * spacing_m.max(1.0) {
                    continue;
                }
                let f = if b.0 > a.0 { ((s - a.0) / (b.0 - a.0)).clamp(0.0, 1.0) } else { 0.0 };
                let lerp = |x: f64, y: f64| x + f * (y - x);
                // The offset from the chain, not the position, is interpolated: it varies
                // slowly, where a chord between sparse points cuts inside a curve.
                acc.add(
                    lerp(a.1, b.1) - pass.offset_m + centre_m,
                    lerp(a.2.height_m, b.2.height_m),
                    or(lerp(a.2.sigma_e_m, b.2.sigma_e_m), sigma_m),
                    or(lerp(a.2.sigma_n_m, b.2.sigma_n_m), sigma_m),
                    a.2.source,
                );
            }
            if let Some(ep) = acc.epoch(st.pose_at(s)) {
                epochs.push(ep);
            }
        }
    }
    Trajectory { crs, gps_week: None, height_datum: Default::default(), epochs }
}

/// `v`, or `fallback` where `v` is unknown.
fn or(v: f64, fallback: f64) -> f64 {
    if v.is_finite() {
        v
    } else {
        fallback
    }
}

/// Sums of the passes' values at one station.
#[derive(Default)]
struct Accumulator {
    k: usize,
    offset: f64,
    h: (f64, usize),
    var_e: (f64, usize),
    var_n: (f64, usize),
    source: Option<trasse_core::TrajectorySource>,
}

impl Accumulator {
    fn add(&mut self, offset: f64, h: f64, se: f64, sn: f64, src: trasse_core::TrajectorySource) {
        self.k += 1;
        self.offset += offset;
        if h.is_finite() {
            self.h = (self.h.0 + h, self.h.1 + 1);
        }
        if se.is_finite() {
            self.var_e = (self.var_e.0 + se * se, self.var_e.1 + 1);
        }
        if sn.is_finite() {
            self.var_n = (self.var_n.0 + sn * sn, self.var_n.1 + 1);
        }
        self.source.get_or_insert(src);
    }

    /// The epoch at the mean offset from the chain's pose `at`.
    fn epoch(&self, at: Pose) -> Option<TrajectoryEpoch> {
        let k = self.k as f64;
        let mean = |(sum, count): (f64, usize)| if count > 0 { sum / count as f64 } else { f64::NAN };
        let sigma = |(sum, count): (f64, usize)| {
            if count == self.k && count > 0 {
                sum.sqrt() / k
            } else {
                f64::NAN
            }
        };
        (self.k > 0).then(|| TrajectoryEpoch {
            time_s: f64::NAN,
            // Left normal of the tangent (sin θ, cos θ) in (E, N): (−cos θ, sin θ).
            easting_m: at.easting_m - self.offset / k * at.heading_rad.cos(),
            northing_m: at.northing_m + self.offset / k * at.heading_rad.sin(),
            height_m: mean(self.h),
            heading_rad: f64::NAN,
            speed_mps: f64::NAN,
            sigma_e_m: sigma(self.var_e),
            sigma_n_m: sigma(self.var_n),
            source: self.source.unwrap_or(trasse_core::TrajectorySource::External),
        })
    }
}
