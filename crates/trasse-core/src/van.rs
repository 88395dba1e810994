//! The van profile (`van.toml`): the vehicle and sensor constants a drive needs
//! (`../shared/spec/drive-formats.md`, section *van.toml*). Reading the file lives in
//! `trasse-import`; `trasse calibrate` writes a refined profile with the same types.

use serde::{Deserialize, Serialize};

/// One value per wheel, in the `AUTO*.DAT` column order names.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WheelValues {
    /// Front right.
    pub fr: f64,
    /// Front left.
    pub fl: f64,
    /// Back (rear) right.
    pub br: f64,
    /// Back (rear) left.
    pub bl: f64,
}

impl WheelValues {
    /// The values in [`crate::stream::wheel`] index order `[fr, fl, br, bl]`.
    pub fn to_array(self) -> [f64; 4] {
        [self.fr, self.fl, self.br, self.bl]
    }
    /// From values in [`crate::stream::wheel`] index order.
    pub fn from_array(v: [f64; 4]) -> Self {
        WheelValues { fr: v[0], fl: v[1], br: v[2], bl: v[3] }
    }
}

/// `[vehicle]`: the geometry of the van.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vehicle {
    /// Free-text vehicle name.
    pub name: String,
    /// B, distance between left and right wheels, m.
    pub track_width_m: f64,
    /// L, distance between front and rear axle, m.
    pub wheelbase_m: f64,
}

/// `[abs]`: the wheel-pulse sensors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AbsProfile {
    /// Metres per pulse of each wheel (nominal, or refined by `trasse calibrate`).
    pub scale_factor_m_per_pulse: WheelValues,
    /// 1σ of the scale factors, m/pulse, when a calibration estimated them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scale_factor_sigma_m_per_pulse: Option<WheelValues>,
    /// Below this speed the sensors give no pulses, m/s.
    pub threshold_speed_mps: f64,
    /// The counters wrap from `counter_modulus − 1` to 0.
    #[serde(default = "default_counter_modulus")]
    pub counter_modulus: u64,
}

fn default_counter_modulus() -> u64 {
    65_536
}

/// `[imu]`: mounting signs of the IMU.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImuProfile {
    /// +1: positive `wz` = counter-clockwise seen from above; −1 the opposite.
    #[serde(default = "plus_one")]
    pub gyro_sign: i8,
    /// +1: positive `ax` = forward acceleration; −1 the opposite.
    #[serde(default = "plus_one")]
    pub accel_sign: i8,
}

fn plus_one() -> i8 {
    1
}

impl Default for ImuProfile {
    fn default() -> Self {
        ImuProfile { gyro_sign: 1, accel_sign: 1 }
    }
}

/// A van profile as in `van.toml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VanProfile {
    /// The vehicle geometry.
    pub vehicle: Vehicle,
    /// The wheel-pulse sensors.
    pub abs: AbsProfile,
    /// The IMU mounting.
    #[serde(default)]
    pub imu: ImuProfile,
}

impl VanProfile {
    /// The example profile of the drive-format contract (VW LT 35 of the thesis), used
    /// when a drive has no `van.toml`.
    pub fn nominal() -> Self {
        VanProfile {
            vehicle: Vehicle { name: "VW LT 35".into(), track_width_m: 1.72, wheelbase_m: 3.55 },
            abs: AbsProfile {
                scale_factor_m_per_pulse: WheelValues { fr: 0.03662, fl: 0.03684, br: 0.03685, bl: 0.03665 },
                scale_factor_sigma_m_per_pulse: None,
                threshold_speed_mps: 0.367,
                counter_modulus: 65_536,
            },
            imu: ImuProfile::default(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wheel_arrays_follow_column_order() {
        let w = VanProfile::nominal().abs.scale_factor_m_per_pulse;
        let a = w.to_array();
        assert_eq!(a[crate::stream::wheel::FL], 0.03684);
        assert_eq!(WheelValues::from_array(a), w);
    }
}
