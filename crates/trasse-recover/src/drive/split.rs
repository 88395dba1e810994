//! Splitting a trajectory into passes at manoeuvres: reversals and U-turns, sharp
//! junction turns, roundabouts, stops after which the vehicle drives on in another
//! direction, and gaps the drive did not continue along its road through.
//!
//! Everything is read from the positions on a 2 m distance grid, in one sweep each
//! (time linear in the length):
//! - **stops**: the vehicle stays within 2 m (or 3σ of its stated position error) for
//!   5 s or more; a stop collapses to one point, so that standing-still jitter is no
//!   distance and no turn;
//! - **headings** from chords of ±`h` m, `h` the larger of 5 m, the median point
//!   spacing and 6× the positions' roughness (σ of their second differences), so a
//!   heading is good to a few degrees on 2 cm survey positions and on 3 m GNSS alike;
//! - **turns**: the heading change across a window `W` = max(40 m, 4h); a change of
//!   more than 60° there, driven at less than 12 m/s where times are known, marks a
//!   manoeuvre. A road's own curves stay below it (60° over 40 m is R 38 m); a junction
//!   turn (R 10–20 m), a roundabout and a U-turn do not. Each marked stretch grows by
//!   the window's reach on both sides, then along the bends tighter than R 50 m and the
//!   driving slower than half the drive's median speed that lead into and out of it
//!   (at most 200 m), so that no part of the manoeuvre is left to a pass; stretches
//!   closer than [`MIN_PASS_M`] join.
//!
//! The stops are returned too: recovery gives them speed 0 where the trajectory has no
//! speed, so that each is one point to it whatever its jitter.

use super::median;
use trasse_core::angle::{azimuth_of, wrap_pi};
use trasse_core::passes::ConnectorKind;
use trasse_core::Trajectory;

/// Shortest pass kept, m: a shorter stretch between two manoeuvres is part of them.
const MIN_PASS_M: f64 = 50.0;
/// Heading change across the turn window that marks a manoeuvre, degrees.
const TURN_DEG: f64 = 60.0;
/// Fastest a manoeuvre is driven, m/s (where the trajectory has times).
const MANOEUVRE_SPEED_MPS: f64 = 12.0;
/// Radius below which the bends next to a manoeuvre belong to it, m.
const R_TIGHT_M: f64 = 50.0;
/// Farthest a manoeuvre grows along such bends, m.
const MAX_GROW_M: f64 = 200.0;
/// Heading change across a stop that makes it a connector, degrees.
const STOP_TURN_DEG: f64 = 30.0;
/// Shortest stand-still that is a stop, s.
const STOP_S: f64 = 5.0;
/// Longest time between epochs that is no gap, s.
const GAP_S: f64 = 10.0;
/// Largest deviation of a gap's jump from the headings on either side for the drive
/// to have gone on along its road through the gap, degrees.
const GAP_TURN_DEG: f64 = 90.0;
/// Distance within which the drive after a gap is back on ground it drove before, m
/// (the lanes of one carriageway).
const REVISIT_M: f64 = 8.0;
/// Turning beyond the net heading change that makes a manoeuvre a roundabout, degrees:
/// a junction turn turns one way (excess ≈ 0), a roundabout deflects right, circles
/// left and deflects right again (excess ≈ twice the deflections and more).
const ROUNDABOUT_EXCESS_DEG: f64 = 90.0;
/// Longest manoeuvre that is on the road network, m: a longer one driven at less than
/// 5 m/s on average is off it (a yard, a car park).
const OFF_ROAD_M: f64 = 300.0;
/// Grid spacing of the headings, m.
const GRID_M: f64 = 2.0;

/// One manoeuvre found: its epoch range and kind.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Manoeuvre {
    /// First and one past the last epoch of the manoeuvre (empty for a plain gap).
    pub epochs: (usize, usize),
    /// What it is.
    pub kind: ConnectorKind,
    /// Heading change from before to after, degrees, positive left.
    pub turn_deg: f64,
    /// Path length through it, m.
    pub length_m: f64,
}

/// What [`split`] found: the passes' epoch ranges and the manoeuvres between, each in
/// time order.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct Split {
    /// First and one past the last epoch of each pass.
    pub passes: Vec<(usize, usize)>,
    /// The manoeuvres.
    pub manoeuvres: Vec<Manoeuvre>,
    /// First and one past the last epoch of each stop (within 2 m, or 3σ of the
    /// stated position error, for 5 s or more), on a pass or in a manoeuvre.
    pub stops: Vec<(usize, usize)>,
}

/// A region of the distance axis marked as a manoeuvre, m, with whether it holds a gap.
#[derive(Debug, Clone, Copy)]
struct Region {
    from_m: f64,
    to_m: f64,
    gap: bool,
    stop: bool,
}

/// The positions along the drive with stops collapsed: distance, position and time of
/// every epoch with a finite position.
struct Path {
    /// Epoch index of each point.
    index: Vec<usize>,
    d: Vec<f64>,
    e: Vec<f64>,
    n: Vec<f64>,
    t: Vec<f64>,
    /// Distance of each stop, m (a stop is one point of the path).
    stops: Vec<f64>,
    /// Median step between consecutive distinct points, m.
    spacing_m: f64,
    /// Distances at which a gap lies (between the point before and after).
    gaps: Vec<(f64, f64)>,
    /// Epoch ranges of the stops.
    stop_epochs: Vec<(usize, usize)>,
}

/// Splits `trajectory` at its manoeuvres.
pub(crate) fn split(trajectory: &Trajectory) -> Split {
    let path = Path::new(trajectory);
    let total_m = path.d.last().copied().unwrap_or(0.0);
    if path.d.len() < 3 || total_m < 2.0 * MIN_PASS_M {
        return whole(trajectory, path.stop_epochs);
    }
    let h = chord_m(&path);
    let w = (4.0 * h).max(40.0);
    let grid = Grid::new(&path, h);
    let mut regions = turn_regions(&path, &grid, w, h);
    regions.extend(stop_regions(&path, &grid, h));
    regions.extend(gap_regions(&path, &grid, h));
    regions.sort_by(|a, b| a.from_m.total_cmp(&b.from_m));
    let regions = join(regions, total_m);
    if regions.is_empty() {
        return whole(trajectory, path.stop_epochs);
    }
    let mut out = assemble(trajectory, &path, &grid, &regions, h);
    out.stops = path.stop_epochs;
    out
}

/// The whole trajectory as one pass, with its stops.
pub(crate) fn whole(trajectory: &Trajectory, stops: Vec<(usize, usize)>) -> Split {
    Split { passes: vec![(0, trajectory.epochs.len())], manoeuvres: vec![], stops }
}

impl Path {
    fn new(trajectory: &Trajectory) -> Path {
        let ok = |x: &trasse_core::TrajectoryEpoch| x.easting_m.is_finite() && x.northing_m.is_finite();
        let ep: Vec<(usize, &trasse_core::TrajectoryEpoch)> =
            trajectory.epochs.iter().enumerate().filter(|(_, x)| ok(x)).collect();
        let m = ep.len();
        let (mut e, mut n): (Vec<f64>, Vec<f64>) =
            ep.iter().map(|(_, x)| (x.easting_m, x.northing_m)).unzip();
        let t: Vec<f64> = ep.iter().map(|(_, x)| x.time_s).collect();
        // Stay points: the vehicle within `r` of where it stopped for STOP_S or more.
        let mut stops_at = vec![];
        let mut stop_epochs = vec![];
        let mut i = 0;
        while i < m {
            let sig = ep[i].1.sigma_e_m.hypot(ep[i].1.sigma_n_m);
            let r = if sig.is_finite() { (3.0 * sig).clamp(2.0, 6.0) } else { 2.0 };
            let mut j = i + 1;
            while j < m && (e[j] - e[i]).hypot(n[j] - n[i]) < r {
                j += 1;
            }
            if t[i].is_finite() && t[j - 1].is_finite() && t[j - 1] - t[i] >= STOP_S {
                let k = (j - i) as f64;
                let (ce, cn) = (e[i..j].iter().sum::<f64>() / k, n[i..j].iter().sum::<f64>() / k);
                e[i..j].fill(ce);
                n[i..j].fill(cn);
                stops_at.push(i);
                stop_epochs.push((ep[i].0, ep[j - 1].0 + 1));
                i = j;
            } else {
                i += 1;
            }
        }
        let d = crate::arclength::chord_stations(&e, &n);
        let mut gaps = vec![];
        let mut steps: Vec<f64> = d.windows(2).map(|w| w[1] - w[0]).filter(|s| *s > 0.0).collect();
        let spacing = median(&mut steps).unwrap_or(1.0);
        for k in 1..m {
            let dt = t[k] - t[k - 1];
            let step = d[k] - d[k - 1];
            let timed_gap = dt.is_finite() && dt > GAP_S;
            let untimed_jump = !dt.is_finite() && step > (10.0 * spacing).max(50.0);
            if timed_gap || untimed_jump {
                gaps.push((d[k - 1], d[k]));
            }
        }
        let stops = stops_at.iter().map(|&i| d[i]).collect();
        Path {
            index: ep.iter().map(|(i, _)| *i).collect(),
            d,
            e,
            n,
            t,
            stops,
            spacing_m: spacing,
            gaps,
            stop_epochs,
        }
    }

    /// Index of the first point at or beyond distance `s`.
    fn first_at(&self, s: f64) -> usize {
        self.d.partition_point(|&x| x < s)
    }
}

/// Half-length of the heading chords, m: see the module docs.
fn chord_m(path: &Path) -> f64 {
    let m = path.e.len();
    // Roughness: σ per axis of white noise from second differences (E|Δ²p|² = 12σ²
    // over both axes), robustly from their median (|Δ²p|² is σ²·χ²₂·6, median 6·1.386σ²).
    let mut dd: Vec<f64> = (1..m.saturating_sub(1))
        .filter(|&k| path.d[k + 1] > path.d[k] && path.d[k] > path.d[k - 1])
        .map(|k| {
            let a = path.e[k + 1] - 2.0 * path.e[k] + path.e[k - 1];
            let b = path.n[k + 1] - 2.0 * path.n[k] + path.n[k - 1];
            a * a + b * b
        })
        .collect();
    let rough = median(&mut dd).map_or(0.0, |v| (v / (6.0 * std::f64::consts::LN_2 * 2.0)).sqrt());
    5.0_f64.max(path.spacing_m).max(6.0 * rough)
}

/// Positions, times and chord headings on a regular distance grid.
struct Grid {
    e: Vec<f64>,
    n: Vec<f64>,
    t: Vec<f64>,
    /// Azimuth of the chord from −h to +h around each grid point, rad.
    heading: Vec<f64>,
}

impl Grid {
    fn new(path: &Path, h: f64) -> Grid {
        let total = *path.d.last().expect("points");
        let count = (total / GRID_M).floor() as usize + 1;
        let (mut e, mut n, mut t) = (vec![0.0; count], vec![0.0; count], vec![0.0; count]);
        let mut k = 0;
        for j in 0..count {
            let s = j as f64 * GRID_M;
            while k + 2 < path.d.len() && path.d[k + 1] <= s {
                k += 1;
            }
            let span = path.d[k + 1] - path.d[k];
            let f = if span > 0.0 { ((s - path.d[k]) / span).clamp(0.0, 1.0) } else { 0.0 };
            e[j] = path.e[k] + f * (path.e[k + 1] - path.e[k]);
            n[j] = path.n[k] + f * (path.n[k + 1] - path.n[k]);
            t[j] = path.t[k] + f * (path.t[k + 1] - path.t[k]);
        }
        let reach = (h / GRID_M).round().max(1.0) as usize;
        let heading = (0..count)
            .map(|j| {
                let (a, b) = (j.saturating_sub(reach), (j + reach).min(count - 1));
                azimuth_of(e[b] - e[a], n[b] - n[a])
            })
            .collect();
        Grid { e, n, t, heading }
    }

    fn len(&self) -> usize {
        self.e.len()
    }

    /// Grid index nearest to distance `s`, clamped.
    fn at(&self, s: f64) -> usize {
        ((s / GRID_M).round().max(0.0) as usize).min(self.len() - 1)
    }

    /// Heading change from grid index `a` to `b`, rad, positive left (the azimuth falls).
    fn turn(&self, a: usize, b: usize) -> f64 {
        -wrap_pi(self.heading[b] - self.heading[a])
    }
}

/// Stretches where the heading turns by more than [`TURN_DEG`] across the window `w`.
fn turn_regions(path: &Path, grid: &Grid, w: f64, h: f64) -> Vec<Region> {
    let half = (w / 2.0 / GRID_M).round() as usize;
    let reach_m = w / 2.0 + h;
    let mut out: Vec<Region> = vec![];
    let timed = path.t.iter().all(|t| t.is_finite());
    for j in half..grid.len().saturating_sub(half) {
        let (a, b) = (j - half, j + half);
        if grid.turn(a, b).abs() < TURN_DEG.to_radians() {
            continue;
        }
        if timed {
            let dt = grid.t[b] - grid.t[a];
            if dt > 0.0 && ((b - a) as f64 * GRID_M) / dt > MANOEUVRE_SPEED_MPS {
                continue;
            }
        }
        let s = j as f64 * GRID_M;
        let r = Region { from_m: s - reach_m, to_m: s + reach_m, gap: false, stop: false };
        match out.last_mut() {
            Some(last) if r.from_m <= last.to_m => last.to_m = r.to_m,
            _ => out.push(r),
        }
    }
    // The bends and the slow driving that lead into and out of a manoeuvre (the
    // gentler start of a turn into a yard, a roundabout's entry) are part of it: grow
    // each stretch while the track bends tighter than R_TIGHT_M or, where there are
    // times, is driven at less than half the drive's median speed; at most MAX_GROW_M
    // either way.
    let half = (h.max(10.0) / GRID_M).round() as usize;
    let limit = 2.0 * half as f64 * GRID_M / R_TIGHT_M;
    let speed = |j: usize| {
        let (a, b) = (j.saturating_sub(half), (j + half).min(grid.len() - 1));
        let dt = grid.t[b] - grid.t[a];
        if timed && dt > 0.0 {
            (b - a) as f64 * GRID_M / dt
        } else {
            f64::NAN
        }
    };
    let mut speeds: Vec<f64> =
        (0..grid.len()).step_by(half.max(1)).map(speed).filter(|v| v.is_finite()).collect();
    let slow_below = 0.5 * median(&mut speeds).unwrap_or(f64::NAN);
    let tight = |j: usize| {
        let bends = j >= half && j + half < grid.len() && grid.turn(j - half, j + half).abs() > limit;
        bends || speed(j) < slow_below
    };
    let cells = (MAX_GROW_M / GRID_M) as usize;
    for r in &mut out {
        let (mut a, mut b) = (grid.at(r.from_m), grid.at(r.to_m));
        let (a0, b0) = (a, b);
        while a > 0 && a0 - a < cells && tight(a) {
            a -= 1;
        }
        while b + 1 < grid.len() && b - b0 < cells && tight(b) {
            b += 1;
        }
        r.from_m = r.from_m.min(a as f64 * GRID_M);
        r.to_m = r.to_m.max(b as f64 * GRID_M);
    }
    out
}

/// Stops after which the drive goes on in another direction.
fn stop_regions(path: &Path, grid: &Grid, h: f64) -> Vec<Region> {
    let reach = (h / GRID_M).round().max(1.0) as usize + 1;
    path.stops
        .iter()
        .filter_map(|&s| {
            let j = grid.at(s);
            let (a, b) = (j.checked_sub(reach)?, j + reach);
            (b < grid.len() && grid.turn(a, b).abs() > STOP_TURN_DEG.to_radians()).then_some(Region {
                from_m: s - 2.0 * h,
                to_m: s + 2.0 * h,
                gap: false,
                stop: true,
            })
        })
        .collect()
}

/// Gaps across which the drive did not go on along its road: the jump runs against
/// the heading before or the heading after it (more than 90° off: the road cannot have
/// led there), or the drive after it goes over ground it drove before (a road driven
/// again after the van went round, out of sight, to its start). Through an outage on
/// a winding road the jump cuts the bends but still runs forward, onto new ground.
fn gap_regions(path: &Path, grid: &Grid, h: f64) -> Vec<Region> {
    let reach = (h / GRID_M).round().max(1.0) as usize + 1;
    let limit = GAP_TURN_DEG.to_radians();
    let cell = |e: f64, n: f64| ((e / REVISIT_M).floor() as i64, (n / REVISIT_M).floor() as i64);
    let mut seen: std::collections::HashMap<(i64, i64), Vec<usize>> = Default::default();
    if !path.gaps.is_empty() {
        for j in 0..grid.len() {
            seen.entry(cell(grid.e[j], grid.n[j])).or_default().push(j);
        }
    }
    // Whether grid point j lies within REVISIT_M of a grid point before index `before`.
    let revisits = |j: usize, before: usize| {
        let (ci, cj) = cell(grid.e[j], grid.n[j]);
        (-1..=1).any(|di| {
            (-1..=1).any(|dj| {
                seen.get(&(ci + di, cj + dj))
                    .into_iter()
                    .flatten()
                    .any(|&k| k < before && (grid.e[k] - grid.e[j]).hypot(grid.n[k] - grid.n[j]) < REVISIT_M)
            })
        })
    };
    let mut out = vec![];
    for &(d0, d1) in &path.gaps {
        let (a, b) = (grid.at(d0), grid.at(d1));
        let before = grid.heading[a.saturating_sub(reach)];
        let after = grid.heading[(b + reach).min(grid.len() - 1)];
        let jump = azimuth_of(grid.e[b] - grid.e[a], grid.n[b] - grid.n[a]);
        let forward = wrap_pi(jump - before).abs() < limit && wrap_pi(after - jump).abs() < limit;
        let next: Vec<usize> = (b..(b + reach * 4).min(grid.len())).collect();
        let again = !next.is_empty()
            && next.iter().filter(|&&j| revisits(j, a.saturating_sub(reach))).count() * 2 > next.len();
        if !forward || again {
            out.push(Region { from_m: d0 - h, to_m: d1 + h, gap: true, stop: false });
        }
    }
    out
}

/// Joins overlapping regions and those closer than [`MIN_PASS_M`], clamped to the drive.
fn join(regions: Vec<Region>, total_m: f64) -> Vec<Region> {
    let mut out: Vec<Region> = vec![];
    for mut r in regions {
        r.from_m = r.from_m.max(0.0);
        r.to_m = r.to_m.min(total_m);
        match out.last_mut() {
            Some(last) if r.from_m < last.to_m + MIN_PASS_M => {
                last.to_m = last.to_m.max(r.to_m);
                last.gap |= r.gap;
                last.stop &= r.stop;
            }
            _ => out.push(r),
        }
    }
    // A pass shorter than MIN_PASS_M at either end of the drive is part of the manoeuvre.
    if let Some(first) = out.first_mut() {
        if first.from_m < MIN_PASS_M {
            first.from_m = 0.0;
        }
    }
    if let Some(last) = out.last_mut() {
        if last.to_m > total_m - MIN_PASS_M {
            last.to_m = total_m;
        }
    }
    out
}

/// The passes between the regions and the manoeuvres they are, in epoch indices.
fn assemble(trajectory: &Trajectory, path: &Path, grid: &Grid, regions: &[Region], h: f64) -> Split {
    let n_ep = trajectory.epochs.len();
    let m = path.d.len();
    let epoch_at = |k: usize| if k >= m { n_ep } else { path.index[k] };
    let mut out = Split::default();
    let mut pass_from = Some(0usize);
    let reach = (h / GRID_M).round().max(1.0) as usize + 1;
    for r in regions {
        let (ka, kb) = (path.first_at(r.from_m), path.first_at(r.to_m));
        // A gap's region starts with the last point before it: that point belongs to
        // the pass before, the manoeuvre starts after it.
        let kb = if r.to_m >= *path.d.last().expect("points") { m } else { kb };
        let (ea, eb) = (if ka == 0 { 0 } else { epoch_at(ka) }, epoch_at(kb));
        if let Some(from) = pass_from.take() {
            if ea > from {
                out.passes.push((from, ea));
            }
        }
        let (ga, gb) = (grid.at(r.from_m), grid.at(r.to_m));
        let before = ga.saturating_sub(reach);
        let after = (gb + reach).min(grid.len() - 1);
        let turn = grid.turn(before, after);
        let stride = (2.0 * h / GRID_M).round().max(1.0) as usize;
        let total_turn: f64 =
            (ga..gb).step_by(stride).map(|j| grid.turn(j, (j + stride).min(gb)).abs()).sum();
        let length_m = r.to_m - r.from_m;
        // A long slow wander is off the road network whichever way it leaves; a
        // reversal is a U-turn even where positions stopped during it (a GNSS outage,
        // a receiver that drops standing epochs).
        let kind = if !r.gap && length_m > OFF_ROAD_M && slow(grid, ga, gb) {
            ConnectorKind::OffRoad
        } else if turn.abs() > 135f64.to_radians() && !(r.gap && length_m > OFF_ROAD_M) {
            ConnectorKind::UTurn
        } else if r.gap {
            ConnectorKind::Gap
        } else if r.stop {
            ConnectorKind::Stop
        } else if total_turn - turn.abs() > ROUNDABOUT_EXCESS_DEG.to_radians() {
            ConnectorKind::Roundabout
        } else {
            ConnectorKind::JunctionTurn
        };
        log::debug!(
            target: "trasse_recover::decisions",
            "manoeuvre {:?} at {:.0}–{:.0} m: turn {:.0}°, total turning {:.0}°",
            kind,
            r.from_m,
            r.to_m,
            turn.to_degrees(),
            total_turn.to_degrees()
        );
        out.manoeuvres.push(Manoeuvre { epochs: (ea, eb), kind, turn_deg: turn.to_degrees(), length_m });
        pass_from = Some(eb);
    }
    if let Some(from) = pass_from {
        if from < n_ep {
            out.passes.push((from, n_ep));
        }
    }
    out
}

/// Whether the drive moved at less than 5 m/s on average over grid `a..b` (unknown: no).
fn slow(grid: &Grid, a: usize, b: usize) -> bool {
    let dt = grid.t[b] - grid.t[a];
    dt.is_finite() && dt > 0.0 && (b - a) as f64 * GRID_M / dt < 5.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use trasse_sim::zoo;

    /// Every zoo family is one road driven once, whatever its noise, spacing or
    /// self-crossing: no manoeuvre may be found in any of them.
    #[test]
    fn zoo_families_are_one_pass() {
        let mut wrong = vec![];
        for family in zoo::families() {
            for seed in 1..=8 {
                let case = family.case(seed);
                let found = split(&case.trajectory());
                if !found.manoeuvres.is_empty() || found.passes.len() != 1 {
                    wrong.push(format!("{} seed {seed}: {:?}", family.name, found.manoeuvres));
                }
            }
        }
        assert!(wrong.is_empty(), "{}", wrong.join("\n"));
    }

    /// Real designs driven at 10 Hz and 15 m/s, and sampled every metre without times:
    /// those whose curves are all R ≥ 40 m (BC001, InfraModel, STN01) are one pass each.
    #[test]
    fn real_designs_without_tight_curves_are_one_pass() {
        let dir = std::path::PathBuf::from(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../../shared/data/real/landxml"
        ));
        if !dir.is_dir() {
            eprintln!("skipping: ../shared/data/real/landxml not found");
            return;
        }
        let mut wrong = vec![];
        let mut checked = 0;
        for file in ["BC001_Alignment.xml", "InfraModel_M3_RS-CL.tg.xml", "STN01_Alignment_exchange.xml"] {
            for design in trasse_export_landxml::read_file(dir.join(file)).expect("design reads") {
                if design.length_m() < 2.0 * MIN_PASS_M {
                    continue;
                }
                let timed = zoo::design_case(file, design.clone(), "EPSG:25832", 1).expect("drivable");
                let mut untimed = timed.trajectory();
                let s = design.sample(1.0);
                untimed.epochs = s
                    .iter()
                    .map(|p| trasse_core::TrajectoryEpoch {
                        time_s: f64::NAN,
                        easting_m: p.pose.easting_m,
                        northing_m: p.pose.northing_m,
                        ..untimed.epochs[0]
                    })
                    .collect();
                for (how, t) in [("10 Hz", timed.trajectory()), ("1 m untimed", untimed)] {
                    let found = split(&t);
                    checked += 1;
                    if !found.manoeuvres.is_empty() {
                        wrong.push(format!("{file}:{} {how}: {:?}", design.name, found.manoeuvres));
                    }
                }
            }
        }
        assert!(checked >= 10, "{checked} series");
        assert!(wrong.is_empty(), "{}", wrong.join("\n"));
    }
}
