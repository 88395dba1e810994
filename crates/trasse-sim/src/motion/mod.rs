//! Vehicle motion along a track: the speed profile ([`plan`]) turned into the full
//! vehicle state at any GPS time ([`Drive::state`]).
//!
//! The reference point of the van is the centre of the rear axle; it runs exactly on
//! the alignment. The track is designed in grid coordinates, so:
//! - the speed over ground (along the slope) is `v = v_grid · √(1 + (g·k)²) / k` with
//!   `k` the grid-to-ground factor (point scale factor × height reduction,
//!   [`trasse_core::crs::GridFactors::ground_to_grid`]) and `g = dh/ds_grid`;
//! - pitch is `atan(g·k)` (the grade per ground metre);
//! - the true heading is the grid heading plus the meridian convergence γ;
//! - the yaw rate the gyro senses is the grid heading rate `κ·v_grid` (counter-clockwise
//!   positive). A straight grid line is a geodesic to far below the gyro's noise, and a
//!   geodesic has no yaw beyond the Earth's rotation, which is not modelled (for a
//!   level MEMS gyro it is indistinguishable from a constant part of the bias).

pub mod plan;

use crate::track::Track;
use plan::SpeedProfile;
use trasse_core::crs::Crs;
use trasse_core::Profile;

/// Spacing of the table of grid factors along the track, m.
const GEO_TABLE_SPACING_M: f64 = 10.0;

/// Normal gravity (Somigliana, GRS80) at latitude and ellipsoidal height, m/s².
pub fn normal_gravity_mps2(lat_deg: f64, height_m: f64) -> f64 {
    let s2 = lat_deg.to_radians().sin().powi(2);
    9.780_326_771_5 * (1.0 + 0.001_931_851_353 * s2) / (1.0 - 0.006_694_380_022_9 * s2).sqrt()
        - 3.086e-6 * height_m
}

/// The state of the van at one moment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VehicleState {
    /// GPS seconds of week.
    pub time_s: f64,
    /// Station on the alignment, m.
    pub station_m: f64,
    /// Grid easting, m.
    pub easting_m: f64,
    /// Grid northing, m.
    pub northing_m: f64,
    /// Grid azimuth, rad, clockwise from grid north.
    pub heading_grid_rad: f64,
    /// True azimuth (grid + meridian convergence), rad, clockwise from true north.
    pub heading_true_rad: f64,
    /// Meridian convergence γ, rad.
    pub convergence_rad: f64,
    /// Grid-to-ground factor `k` (grid distance = k × horizontal ground distance).
    pub ground_to_grid: f64,
    /// Horizontal curvature in the grid, 1/m, positive left.
    pub curvature_per_m: f64,
    /// Speed along the alignment in the grid, m/s.
    pub speed_grid_mps: f64,
    /// Speed over ground along the slope, m/s.
    pub speed_mps: f64,
    /// Acceleration along the path over ground, m/s².
    pub accel_mps2: f64,
    /// Yaw rate about the vertical, rad/s, counter-clockwise positive.
    pub yaw_rate_rad_s: f64,
    /// Height (profile elevation, treated as ellipsoidal), m.
    pub height_m: f64,
    /// Grade dh/ds in the grid.
    pub grade: f64,
    /// Rate of change of grade d²h/ds², 1/m.
    pub vertical_curvature_per_m: f64,
    /// Pitch, rad, positive nose up.
    pub pitch_rad: f64,
    /// Pitch rate, rad/s.
    pub pitch_rate_rad_s: f64,
    /// Centripetal (lateral, left positive) acceleration, m/s².
    pub lateral_accel_mps2: f64,
}

/// Grade change rate d²h/ds² of the profile at a station (the parabola's `r`, eq. 2.33).
pub fn vertical_curvature(profile: &Profile, station_m: f64) -> f64 {
    let n = profile.pvis.len();
    for i in 1..n.saturating_sub(1) {
        let p = &profile.pvis[i];
        let half = p.curve_length_m / 2.0;
        if half > 0.0 && (station_m - p.station_m).abs() < half {
            return (profile.grade_after(i) - profile.grade_after(i - 1)) / p.curve_length_m;
        }
    }
    0.0
}

/// Grid factors sampled along the track and interpolated linearly (they vary by parts
/// per billion over 10 m, so the interpolation error is nil for practical purposes).
struct GeoTable {
    sta0_m: f64,
    k: Vec<f64>,
    gamma_rad: Vec<f64>,
}

impl GeoTable {
    fn new(track: &Track, crs: &Crs) -> Result<Self, trasse_core::Error> {
        let n = (track.length_m() / GEO_TABLE_SPACING_M).ceil() as usize + 2;
        let mut k = Vec::with_capacity(n);
        let mut gamma_rad = Vec::with_capacity(n);
        let stationed = track.alignment.stationed();
        for i in 0..n {
            let sta = track.sta_start_m() + i as f64 * GEO_TABLE_SPACING_M;
            let pose = stationed.pose_at(sta.min(track.sta_end_m()));
            let (lat, lon) = crs.to_geographic(pose.easting_m, pose.northing_m)?;
            let f = crs.grid_factors(lat, lon)?;
            let (h, _) = track.profile.evaluate(sta);
            k.push(f.ground_to_grid(h));
            gamma_rad.push(f.convergence_rad);
        }
        Ok(GeoTable { sta0_m: track.sta_start_m(), k, gamma_rad })
    }

    fn at(&self, station_m: f64) -> (f64, f64) {
        let x = ((station_m - self.sta0_m) / GEO_TABLE_SPACING_M).max(0.0);
        let i = (x as usize).min(self.k.len() - 2);
        let w = (x - i as f64).min(1.0);
        (
            self.k[i] + w * (self.k[i + 1] - self.k[i]),
            self.gamma_rad[i] + w * (self.gamma_rad[i + 1] - self.gamma_rad[i]),
        )
    }
}

/// What the wheel model needs at one moment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundRates {
    /// Grid curvature, 1/m, positive left.
    pub curvature_per_m: f64,
    /// Grid-to-ground factor k.
    pub ground_to_grid: f64,
    /// Ground distance along the slope per grid metre, `√(1 + (g·k)²)/k`.
    pub ground_per_grid: f64,
    /// Speed over ground along the slope, m/s.
    pub speed_mps: f64,
}

/// A planned drive along a track, starting at GPS time `t0_s`.
pub struct Drive<'a> {
    /// The track.
    pub track: &'a Track,
    /// Its CRS.
    pub crs: Crs,
    /// The speed profile.
    pub plan: SpeedProfile,
    /// GPS seconds of week at drive time 0.
    pub t0_s: f64,
    /// Local gravity at the start, m/s².
    pub gravity_mps2: f64,
    geo: GeoTable,
    /// The track's alignment with its element stations (lookups in O(log K)).
    stationed: trasse_core::alignment::Stationed<'a>,
}

impl<'a> Drive<'a> {
    /// Prepares the drive (CRS, grid factor table, gravity).
    pub fn new(track: &'a Track, plan: SpeedProfile, t0_s: f64) -> Result<Self, trasse_core::Error> {
        let crs = Crs::parse(&track.crs)?;
        let geo = GeoTable::new(track, &crs)?;
        let start = track.alignment.pose_at(track.sta_start_m());
        let (lat, _) = crs.to_geographic(start.easting_m, start.northing_m)?;
        let gravity_mps2 = normal_gravity_mps2(lat, track.profile.evaluate(track.sta_start_m()).0);
        Ok(Drive { track, crs, plan, t0_s, gravity_mps2, geo, stationed: track.alignment.stationed() })
    }

    /// Duration of the logs, s.
    pub fn duration_s(&self) -> f64 {
        self.plan.duration_s
    }

    /// GPS time of the end of the logs.
    pub fn t_end_s(&self) -> f64 {
        self.t0_s + self.plan.duration_s
    }

    /// The grid heading at GPS time `time_s`, rad (what [`state`](Self::state) gives as
    /// `heading_grid_rad`, without the rest).
    pub fn grid_heading_at(&self, time_s: f64) -> f64 {
        let kin = self.plan.at(time_s - self.t0_s);
        let station_m = (self.track.sta_start_m() + kin.distance_m).min(self.track.sta_end_m());
        let (i, local) = self.stationed.locate(station_m);
        self.track.alignment.elements[i].heading_at(local)
    }

    /// The state at GPS time `time_s`.
    pub fn state(&self, time_s: f64) -> VehicleState {
        let kin = self.plan.at(time_s - self.t0_s);
        let station_m = (self.track.sta_start_m() + kin.distance_m).min(self.track.sta_end_m());
        let alignment = &self.track.alignment;
        let (i, local) = self.stationed.locate(station_m);
        let element = &alignment.elements[i];
        let pose = element.pose_at(local);
        let kappa = element.curvature_at(local);
        let (height_m, grade) = self.track.profile.evaluate(station_m);
        let r = vertical_curvature(&self.track.profile, station_m);
        let (k, gamma) = self.geo.at(station_m);
        let gk = grade * k;
        let slope = (1.0 + gk * gk).sqrt();
        // v = v_grid·F with F = √(1+(gk)²)/k; dF/ds = g·k·r/√(1+(gk)²) (k constant locally).
        let f = slope / k;
        let df_ds = gk * r / slope;
        let vg = kin.speed_mps;
        VehicleState {
            time_s,
            station_m,
            easting_m: pose.easting_m,
            northing_m: pose.northing_m,
            heading_grid_rad: pose.heading_rad,
            heading_true_rad: trasse_core::angle::normalize_azimuth(pose.heading_rad + gamma),
            convergence_rad: gamma,
            ground_to_grid: k,
            curvature_per_m: kappa,
            speed_grid_mps: vg,
            speed_mps: vg * f,
            accel_mps2: kin.accel_mps2 * f + vg * vg * df_ds,
            yaw_rate_rad_s: kappa * vg,
            height_m,
            grade,
            vertical_curvature_per_m: r,
            pitch_rad: gk.atan(),
            pitch_rate_rad_s: k * r * vg / (1.0 + gk * gk),
            lateral_accel_mps2: vg * vg * kappa / k,
        }
    }

    /// The few quantities the wheel model needs at GPS time `time_s` (cheaper than
    /// [`state`](Self::state): no position).
    pub fn ground_rates(&self, time_s: f64) -> GroundRates {
        let kin = self.plan.at(time_s - self.t0_s);
        let station_m = (self.track.sta_start_m() + kin.distance_m).min(self.track.sta_end_m());
        let (_, grade) = self.track.profile.evaluate(station_m);
        let (k, _) = self.geo.at(station_m);
        let ground_per_grid = (1.0 + (grade * k).powi(2)).sqrt() / k;
        GroundRates {
            curvature_per_m: self.stationed.curvature_at(station_m),
            ground_to_grid: k,
            ground_per_grid,
            speed_mps: kin.speed_mps * ground_per_grid,
        }
    }

    /// WGS84 latitude and longitude of a state, degrees.
    pub fn geographic(&self, s: &VehicleState) -> Result<(f64, f64), trasse_core::Error> {
        self.crs.to_geographic(s.easting_m, s.northing_m)
    }
}
