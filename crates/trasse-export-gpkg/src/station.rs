//! Station of a trajectory point on an alignment (orthogonal projection), so that the
//! `trajectory` layer can carry the fitted and observed curvature at each epoch.

use trasse_core::alignment::Stationed;
use trasse_core::{Alignment, Pose};

/// Spacing of the coarse samples the search starts from, m.
const SAMPLE_SPACING_M: f64 = 2.0;
/// Samples searched first either side of the previous match: successive epochs are
/// ≤ a few metres apart, so the nearest sample moves by one or two samples.
const NEAR_WINDOW: usize = 8;
/// Samples searched either side of the previous match when the nearest lies at the edge
/// of the near window, before falling back to all.
const WINDOW: usize = 150;
/// Farther than this from the alignment, a point is not on it, m.
pub const MAX_OFFSET_M: f64 = 50.0;

/// Finds stations of successive points along one alignment; successive queries reuse
/// the previous match because trajectory epochs come in travel order.
pub struct StationFinder<'a> {
    alignment: &'a Alignment,
    /// The same with its element stations: the Newton steps' lookups in O(log K).
    stationed: Stationed<'a>,
    samples: Vec<(f64, Pose)>,
    /// Sample indices by cell of [`MAX_OFFSET_M`]: a sample within that distance of a
    /// point lies in its cell or one of the eight around it.
    cells: std::collections::HashMap<(i64, i64), Vec<usize>>,
    last: usize,
}

/// The cell of a point in [`StationFinder::cells`].
fn cell(e: f64, n: f64) -> (i64, i64) {
    ((e / MAX_OFFSET_M).floor() as i64, (n / MAX_OFFSET_M).floor() as i64)
}

impl<'a> StationFinder<'a> {
    /// Samples `alignment` for the searches.
    pub fn new(alignment: &'a Alignment) -> Self {
        let samples: Vec<(f64, Pose)> =
            alignment.sample(SAMPLE_SPACING_M).into_iter().map(|s| (s.station_m, s.pose)).collect();
        let mut cells: std::collections::HashMap<(i64, i64), Vec<usize>> = Default::default();
        for (i, (_, p)) in samples.iter().enumerate() {
            cells.entry(cell(p.easting_m, p.northing_m)).or_default().push(i);
        }
        StationFinder { alignment, stationed: alignment.stationed(), samples, cells, last: 0 }
    }

    fn nearest_in(&self, range: std::ops::Range<usize>, e: f64, n: f64) -> (usize, f64) {
        range
            .map(|i| {
                let p = &self.samples[i].1;
                (i, (p.easting_m - e).powi(2) + (p.northing_m - n).powi(2))
            })
            .fold((0, f64::INFINITY), |best, c| if c.1 < best.1 { c } else { best })
    }

    /// Curvature of the alignment at `station_m`, 1/m.
    pub fn curvature_at(&self, station_m: f64) -> f64 {
        self.stationed.curvature_at(station_m)
    }

    /// Station and signed lateral offset (positive left of the alignment) of the point
    /// `(e, n)`, or `None` when its foot point lies beyond an end or it is farther than
    /// [`MAX_OFFSET_M`] away.
    pub fn find(&mut self, e: f64, n: f64) -> Option<(f64, f64)> {
        let len = self.samples.len();
        if len == 0 {
            return None;
        }
        // The nearest sample inside the near window, when it is not at an edge (then the
        // distance still falls beyond it); else the wider window, else all samples.
        let mut found = None;
        for w in [NEAR_WINDOW, WINDOW] {
            let lo = self.last.saturating_sub(w);
            let hi = (self.last + w + 1).min(len);
            let (i, d2) = self.nearest_in(lo..hi, e, n);
            if d2 <= MAX_OFFSET_M * MAX_OFFSET_M && !(i == lo && lo > 0) && !(i + 1 == hi && hi < len) {
                found = Some((i, d2));
                break;
            }
        }
        // Else the nearest of the samples in the cells around the point: none there, and
        // the point is on another road of the drive (no search of the whole alignment).
        let (i, d2) = match found {
            Some(f) => f,
            None => {
                let (ci, cj) = cell(e, n);
                let near = (-1..=1)
                    .flat_map(|di| (-1..=1).map(move |dj| (ci + di, cj + dj)))
                    .flat_map(|c| self.cells.get(&c).into_iter().flatten().copied());
                let d2 = |i: usize| {
                    let p = &self.samples[i].1;
                    (p.easting_m - e).powi(2) + (p.northing_m - n).powi(2)
                };
                near.map(|i| (i, d2(i)))
                    .fold((0, f64::INFINITY), |best, c| if c.1 < best.1 { c } else { best })
            }
        };
        if d2 > (MAX_OFFSET_M + SAMPLE_SPACING_M).powi(2) {
            return None;
        }
        self.last = i;
        // Newton on f(s) = (P − q(s))·t(s), the along-track distance to the foot point:
        // f'(s) = −1 + κ·d with d the left offset (the tangent turns left at rate κ).
        // Converges quadratically from a sample ≤ 1 m away: stop once the step is below
        // a micrometre (usually after 2 steps; each costs a clothoid evaluation).
        let mut sta = self.samples[i].0;
        for _ in 0..4 {
            let p = self.stationed.pose_at(sta);
            let (s, c) = p.heading_rad.sin_cos();
            let (de, dn) = (e - p.easting_m, n - p.northing_m);
            let along = de * s + dn * c;
            let left = -de * c + dn * s;
            let k = self.stationed.curvature_at(sta);
            let step = along / (1.0 - k * left).max(0.1);
            // Kept just beyond the ends: far beyond them a clothoid's evaluation costs
            // ever more, and such a point is not on the alignment anyway.
            sta = (sta + step).clamp(self.alignment.sta_start_m - 1.0, self.alignment.sta_end_m() + 1.0);
            if step.abs() < 1e-6 {
                break;
            }
        }
        let tol = 1e-3;
        if sta < self.alignment.sta_start_m - tol || sta > self.alignment.sta_end_m() + tol {
            return None;
        }
        let p = self.stationed.pose_at(sta);
        let (s, c) = p.heading_rad.sin_cos();
        // Left of azimuth θ is the direction (−cos θ, sin θ) in (E, N).
        let offset = -(e - p.easting_m) * c + (n - p.northing_m) * s;
        (offset.abs() <= MAX_OFFSET_M).then_some((sta, offset))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use trasse_core::alignment::ElementSpec;

    #[test]
    fn points_beside_an_arc_project_to_their_station() {
        let a = Alignment::from_chain(
            "t",
            Pose::new(1000.0, 1000.0, 0.0),
            10.0,
            &[
                ElementSpec::Line { length_m: 100.0 },
                ElementSpec::Arc { length_m: 400.0, curvature_per_m: 0.004 },
            ],
        )
        .unwrap();
        let mut f = StationFinder::new(&a);
        for sta in [12.0, 60.0, 150.0, 333.3, 509.0] {
            for off in [-3.0, 0.0, 2.5] {
                let p = a.pose_at(sta);
                let (s, c) = p.heading_rad.sin_cos();
                let (e, n) = (p.easting_m - off * c, p.northing_m + off * s);
                let (got, got_off) = f.find(e, n).unwrap();
                assert!(
                    (got - sta).abs() < 1e-6 && (got_off - off).abs() < 1e-6,
                    "{sta} {off}: {got} {got_off}"
                );
            }
        }
        assert!(f.find(1000.0, 900.0).is_none(), "before the start");
        assert!(f.find(5000.0, 5000.0).is_none(), "far away");
    }
}
