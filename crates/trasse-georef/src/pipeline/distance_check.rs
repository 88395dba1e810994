//! The rear wheels' distance against GNSS: a scale factor off by a few per cent or more
//! (a wrong tyre, a van profile of another van) shows as the ratio of the wheels'
//! distance to the GNSS chord over windows of a few seconds.

use crate::gnss::GnssMeasurement;
use crate::heading::integrate;
use crate::resample::resample;
use serde::Serialize;

/// Time a window spans, s: long enough for the chord to dwarf the fixes' noise (metres),
/// short enough for it to stay within 1 % of the arc on all but hairpins.
const WINDOW_S: f64 = 5.0;
/// A window whose fixes lie further apart in time spans an outage and is not used, s.
const MAX_WINDOW_S: f64 = 7.0;
/// Chord a window must cover, m (the van moving at 6 m/s or more).
const MIN_CHORD_M: f64 = 30.0;
/// Windows needed for a ratio.
const MIN_WINDOWS: usize = 10;

/// Ratio of the rear wheels' ground distance to the GNSS distance on the ground.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DistanceCheck {
    /// Windows of about 5 s compared.
    pub windows: usize,
    /// Median over the windows of wheel distance / GNSS chord: about 1 with the right
    /// scale factors (1.00 on the simulated drives), 2 with them doubled (`NaN`: fewer
    /// than 10 windows of driving).
    pub wheel_to_gnss: f64,
}

impl Default for DistanceCheck {
    fn default() -> Self {
        DistanceCheck { windows: 0, wheel_to_gnss: f64::NAN }
    }
}

/// Compares the cumulative wheel distance `ground_m` (per interval of `epochs_s`) with
/// the chords between GNSS fixes about [`WINDOW_S`] apart. `grid_scale` is the CRS's
/// point scale factor at the drive (grid chord = scale × ground distance).
pub fn distance_check(
    epochs_s: &[f64],
    ground_m: &[f64],
    fixes: &[GnssMeasurement],
    grid_scale: f64,
) -> DistanceCheck {
    // The wheels' distance at each fix (NaN outside the ABS span).
    let travelled_m = integrate(0.0, ground_m);
    let fix_times: Vec<f64> = fixes.iter().map(|f| f.time_s).collect();
    let at_fix = resample(epochs_s, &travelled_m, &fix_times);
    let mut ratios = Vec::new();
    let mut j = 0;
    while j < fixes.len() {
        let a = &fixes[j];
        let Some(k) = (j + 1..fixes.len()).find(|&k| fixes[k].time_s - a.time_s >= WINDOW_S) else {
            break;
        };
        let b = &fixes[k];
        let chord_m = (b.easting_m - a.easting_m).hypot(b.northing_m - a.northing_m) / grid_scale;
        let wheels_m = at_fix[k] - at_fix[j];
        if wheels_m.is_finite() && b.time_s - a.time_s <= MAX_WINDOW_S && chord_m >= MIN_CHORD_M {
            ratios.push(wheels_m / chord_m);
        }
        j = k;
    }
    let windows = ratios.len();
    if windows < MIN_WINDOWS {
        return DistanceCheck { windows, wheel_to_gnss: f64::NAN };
    }
    DistanceCheck { windows, wheel_to_gnss: super::median(ratios.into_iter()).unwrap_or(f64::NAN) }
}
