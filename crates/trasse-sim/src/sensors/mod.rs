//! Sensor models writing the files of a drive directory (drive-formats.md).

pub mod abs;
pub mod gnss;
pub mod imu;
pub mod sbet;

use crate::motion::Drive;
use crate::sensor_errors::wheel_offsets_m;
use serde::{Deserialize, Serialize};
use trasse_core::van::VanProfile;

/// Ground path of each wheel over the whole drive (fr, fl, br, bl), m.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WheelPaths {
    /// Path along the ground (slope) each wheel covered.
    pub total_m: [f64; 4],
    /// The part of it covered above the threshold speed (what the counters saw).
    pub sensed_m: [f64; 4],
}

/// Integrates the wheel paths on a fixed step of drive time (midpoint rule in station:
/// curvature and slope are taken at the step's middle), so that the counter value at
/// any record time is an interpolation within one short step.
pub(crate) struct StepClock<'d> {
    drive: &'d Drive<'d>,
    step_s: f64,
    offsets: [(f64, f64); 4],
    threshold_mps: f64,
    /// Index of the current node (node j at drive time j·step).
    j: u64,
    station_m: f64,
    total: [f64; 4],
    sensed: [f64; 4],
    prev_sensed: [f64; 4],
    prev_total: [f64; 4],
}

impl<'d> StepClock<'d> {
    pub fn new(drive: &'d Drive<'d>, van: &VanProfile, step_s: f64) -> Self {
        StepClock {
            drive,
            step_s,
            offsets: wheel_offsets_m(van),
            threshold_mps: van.abs.threshold_speed_mps,
            j: 0,
            station_m: drive.plan.at(0.0).distance_m,
            total: [0.0; 4],
            sensed: [0.0; 4],
            prev_sensed: [0.0; 4],
            prev_total: [0.0; 4],
        }
    }

    fn node_time(&self, j: u64) -> f64 {
        j as f64 * self.step_s
    }

    /// Steps until the current node is at or after drive time `tau_s`.
    pub fn advance_to(&mut self, tau_s: f64) {
        while self.node_time(self.j) < tau_s {
            let (ta, tb) = (self.node_time(self.j), self.node_time(self.j + 1));
            let sb = self.drive.plan.at(tb).distance_m;
            let ds = sb - self.station_m;
            self.prev_sensed = self.sensed;
            self.prev_total = self.total;
            if ds > 0.0 {
                let g = self.drive.ground_rates(self.drive.t0_s + 0.5 * (ta + tb));
                let kg = g.curvature_per_m * g.ground_to_grid; // ground curvature
                for (i, &(x, y)) in self.offsets.iter().enumerate() {
                    let factor = ((1.0 - kg * y).powi(2) + (kg * x).powi(2)).sqrt();
                    let d = factor * g.ground_per_grid * ds;
                    self.total[i] += d;
                    if g.speed_mps * factor >= self.threshold_mps {
                        self.sensed[i] += d;
                    }
                }
            }
            self.station_m = sb;
            self.j += 1;
        }
    }

    fn weight(&self, tau_s: f64) -> f64 {
        if self.j == 0 {
            return 1.0;
        }
        ((tau_s - self.node_time(self.j - 1)) / self.step_s).clamp(0.0, 1.0)
    }

    /// Sensed path of each wheel at drive time `tau_s` within the last step.
    pub fn sensed_at(&self, tau_s: f64) -> [f64; 4] {
        let w = self.weight(tau_s);
        std::array::from_fn(|i| self.prev_sensed[i] + w * (self.sensed[i] - self.prev_sensed[i]))
    }

    /// The paths at drive time `tau_s` within the last step.
    pub fn paths_at(&self, tau_s: f64) -> WheelPaths {
        let w = self.weight(tau_s);
        WheelPaths {
            total_m: std::array::from_fn(|i| self.prev_total[i] + w * (self.total[i] - self.prev_total[i])),
            sensed_m: self.sensed_at(tau_s),
        }
    }
}
