//! Trajectory epochs placed on an alignment: the station of the foot point and the
//! signed lateral offset, so that observed heading and height can be drawn against
//! station beside the fitted elements.

use trasse_core::{Alignment, Trajectory};

/// One epoch on the alignment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placed {
    /// Index of the epoch in the trajectory.
    pub epoch: usize,
    /// Station of the foot point, m.
    pub station_m: f64,
    /// Lateral offset, m, positive to the left of the alignment.
    pub offset_m: f64,
}

/// Epochs farther than this from the alignment are not on it (another road, a detour).
pub const MAX_OFFSET_M: f64 = 30.0;

/// Samples searched first either side of the previous epoch's nearest one.
const NEAR_SAMPLES: usize = 8;

/// Places at most `max_points` evenly strided epochs of `t` on `a`; epochs whose foot
/// point falls beyond the alignment's ends or farther than [`MAX_OFFSET_M`] are left out.
///
/// The nearest of the alignment's samples (every ≈ `length/20000`, at least 0.5 m) is
/// searched among the few around the previous epoch's (epochs come in drive order),
/// and when that fails among the samples within [`MAX_OFFSET_M`] (a grid of cells that
/// size), those in a window after the previous epoch's first; then Newton steps
/// `Δs = (p − x(s))·t(s)` move the station to the foot point. Each epoch costs a
/// bounded search, also on a drive over several roads, where most epochs lie on the
/// others.
pub fn place_epochs(a: &Alignment, t: &Trajectory, max_points: usize) -> Vec<Placed> {
    let n = t.epochs.len();
    if n == 0 || a.elements.is_empty() || max_points == 0 {
        return Vec::new();
    }
    let spacing = (a.length_m() / 20_000.0).max(0.5);
    let samples = a.sample(spacing);
    let stationed = a.stationed();
    let stride = n.div_ceil(max_points).max(1);
    let window_back = (50.0 / spacing).ceil() as usize;
    let window_ahead = (500.0 / spacing).ceil() as usize;
    let (sta0, sta1) = (a.sta_start_m, a.sta_end_m());
    let d2 = |i: usize, e: f64, nn: f64| {
        let p = &samples[i].pose;
        (p.easting_m - e).powi(2) + (p.northing_m - nn).powi(2)
    };
    // Samples by cell of MAX_OFFSET_M: any sample within MAX_OFFSET_M of a point lies in
    // the point's cell or one of its eight neighbours.
    let cell = |e: f64, nn: f64| ((e / MAX_OFFSET_M).floor() as i64, (nn / MAX_OFFSET_M).floor() as i64);
    let mut grid: std::collections::HashMap<(i64, i64), Vec<usize>> = Default::default();
    for (i, sm) in samples.iter().enumerate() {
        grid.entry(cell(sm.pose.easting_m, sm.pose.northing_m)).or_default().push(i);
    }
    let nearest = |lo: usize, hi: usize, e: f64, nn: f64| {
        (lo..hi).min_by(|&i, &j| d2(i, e, nn).total_cmp(&d2(j, e, nn))).unwrap_or(lo)
    };
    let mut prev = 0usize;
    let mut out = Vec::with_capacity(n / stride + 1);
    for k in (0..n).step_by(stride) {
        let ep = &t.epochs[k];
        let (e, nn) = (ep.easting_m, ep.northing_m);
        if !(e.is_finite() && nn.is_finite()) {
            continue;
        }
        // Successive epochs are ≤ a few metres apart: the nearest sample is first sought
        // among the few around the previous one, and only when it lies at their edge (or
        // too far) in the wide window, then everywhere.
        let near = |lo: usize, hi: usize| {
            let i = nearest(lo, hi, e, nn);
            let edge = (i == lo && lo > 0) || (i + 1 == hi && hi < samples.len());
            (!edge && d2(i, e, nn) <= MAX_OFFSET_M * MAX_OFFSET_M).then_some(i)
        };
        let i = match near(prev.saturating_sub(NEAR_SAMPLES), (prev + NEAR_SAMPLES + 1).min(samples.len())) {
            Some(i) => i,
            None => {
                // The samples within MAX_OFFSET_M all lie in the cells around the epoch:
                // the nearest of them in the wide window after the previous epoch (at a
                // crossing, the branch the drive is on), else the nearest anywhere (an
                // epoch on another road of the drive has none, and is passed over
                // without a search of the whole alignment).
                let (ci, cj) = cell(e, nn);
                let close = (-1..=1)
                    .flat_map(|di| (-1..=1).map(move |dj| (ci + di, cj + dj)))
                    .flat_map(|c| grid.get(&c).into_iter().flatten().copied())
                    .filter(|&j| d2(j, e, nn) <= MAX_OFFSET_M * MAX_OFFSET_M);
                let window = prev.saturating_sub(window_back)..prev + window_ahead;
                let by_distance = |a: &usize, b: &usize| d2(*a, e, nn).total_cmp(&d2(*b, e, nn));
                match close
                    .clone()
                    .filter(|j| window.contains(j))
                    .min_by(by_distance)
                    .or(close.min_by(by_distance))
                {
                    Some(j) => j,
                    None => continue,
                }
            }
        };
        // Newton steps Δs = (p − x(s))·t(s); the first from the sample's own pose. Each
        // step costs a clothoid evaluation: below a millimetre the last step is taken
        // without evaluating the pose again (the station is then good to ~1e-9 m, and the
        // offset, across the tangent, does not change to first order).
        let along_at = |p: &trasse_core::Pose| {
            let (ts, tc) = p.heading_rad.sin_cos();
            (e - p.easting_m) * ts + (nn - p.northing_m) * tc
        };
        // Stations kept just beyond the ends: far beyond them a clothoid's evaluation
        // costs ever more (and the epoch is left out anyway).
        let clamp = |s: f64| s.clamp(sta0 - 1.0, sta1 + 1.0);
        let mut s = clamp(samples[i].station_m + along_at(&samples[i].pose));
        let mut p = stationed.pose_at(s);
        let mut along = along_at(&p);
        for _ in 0..3 {
            if along.abs() < 1e-3 {
                break;
            }
            s = clamp(s + along);
            p = stationed.pose_at(s);
            along = along_at(&p);
        }
        s += along;
        let (ts, tc) = p.heading_rad.sin_cos();
        // Left normal of the azimuth θ (clockwise from north) is (−cos θ, sin θ) in (E, N).
        let offset = -(e - p.easting_m) * tc + (nn - p.northing_m) * ts;
        if s < sta0 - 0.5 || s > sta1 + 0.5 || offset.abs() > MAX_OFFSET_M || along.abs() > 1.0 {
            continue;
        }
        prev = i;
        out.push(Placed { epoch: k, station_m: s, offset_m: offset });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use trasse_core::alignment::ElementSpec;
    use trasse_core::{Pose, TrajectoryEpoch, TrajectorySource};

    #[test]
    fn offsets_and_stations_of_points_beside_an_arc() {
        let a = Alignment::from_chain(
            "t",
            Pose::new(0.0, 0.0, 0.0),
            100.0,
            &[
                ElementSpec::Line { length_m: 100.0 },
                ElementSpec::Arc { length_m: 200.0, curvature_per_m: 0.01 },
            ],
        )
        .unwrap();
        let truth = [(150.0, 2.0), (220.0, -1.5), (120.0, 0.25)];
        let epoch = |e: f64, n: f64| TrajectoryEpoch {
            time_s: 0.0,
            easting_m: e,
            northing_m: n,
            height_m: f64::NAN,
            heading_rad: f64::NAN,
            speed_mps: 10.0,
            sigma_e_m: f64::NAN,
            sigma_n_m: f64::NAN,
            source: TrajectorySource::Simulated,
        };
        let mut epochs: Vec<TrajectoryEpoch> = truth
            .iter()
            .map(|&(sta, off)| {
                let p = a.pose_at(sta);
                let (s, c) = p.heading_rad.sin_cos();
                epoch(p.easting_m - off * c, p.northing_m + off * s)
            })
            .collect();
        epochs.push(epoch(500.0, -500.0));
        let t = Trajectory { crs: None, gps_week: None, height_datum: Default::default(), epochs };
        let placed = place_epochs(&a, &t, 100);
        assert_eq!(placed.len(), 3, "the far point is left out: {placed:?}");
        for (p, &(sta, off)) in placed.iter().zip(&truth) {
            assert!((p.station_m - sta).abs() < 1e-6, "{p:?} vs {sta}");
            assert!((p.offset_m - off).abs() < 1e-6, "{p:?} vs {off}");
        }
    }
}
