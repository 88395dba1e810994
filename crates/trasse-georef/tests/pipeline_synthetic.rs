//! The whole pipeline on closed-form streams: 20 s standing, 10 s accelerating at 1 m/s²
//! and 30 s at 10 m/s north, then a left circle of R = 200 m — wheel pulses from each wheel's own path (rear
//! `(1 ∓ B/2R)·d`), a gyro with a constant bias, exact GNSS fixes. With exact inputs the
//! fused trajectory must sit on the circle to centimetres, and the wheels alone
//! (eq. 3.8) must turn the van by `d/R`.

use trasse_core::crs::Crs;
use trasse_core::stream::{AbsRecord, DriveStreams, FixQuality, GnssFix, ImuSample};
use trasse_core::van::VanProfile;
use trasse_core::TrajectorySource;
use trasse_georef::pipeline::{georeference, GeorefOptions};

const R: f64 = 200.0;
const V: f64 = 10.0;
const T_STILL: f64 = 20.0;
const ACCEL: f64 = 1.0;
/// Straight before the circle: 50 m accelerating plus 300 m at speed.
const STRAIGHT_M: f64 = 350.0;
const T_END: f64 = 120.0;
const T0: f64 = 300_000.0;

/// Distance along the path at drive time `t`, and the acceleration.
fn distance(t: f64) -> (f64, f64) {
    let tau = (t - T_STILL).max(0.0);
    let ta = V / ACCEL;
    if tau < ta {
        (0.5 * ACCEL * tau * tau, if t > T_STILL { ACCEL } else { 0.0 })
    } else {
        (0.5 * V * ta + V * (tau - ta), 0.0)
    }
}

/// Distance along the path and true grid position/azimuth at drive time `t`.
fn truth(t: f64) -> (f64, f64, f64, f64) {
    let d = distance(t).0;
    let ds = STRAIGHT_M;
    if d <= ds {
        return (d, 0.0, d, 0.0);
    }
    let phi = (d - ds) / R; // turned left by phi; centre at (−R, ds)
    (d, -R + R * phi.cos(), ds + R * phi.sin(), -phi)
}

fn drive() -> (DriveStreams, VanProfile, Crs) {
    let crs = Crs::from_epsg(25832).unwrap();
    let (e0, n0) = (513_000.0, 5_403_000.0);
    let (lat0, lon0) = crs.to_geographic(e0, n0).unwrap();
    let f = crs.grid_factors(lat0, lon0).unwrap();
    let k = f.ground_to_grid(0.0);
    let van = VanProfile::nominal();
    let sf = van.abs.scale_factor_m_per_pulse.to_array();
    let half_b = van.vehicle.track_width_m / 2.0;
    let l = van.vehicle.wheelbase_m;
    let mut s = DriveStreams { drive_id: "synthetic".into(), ..Default::default() };
    // Wheel paths: ground distance; on the circle rear wheels at R ∓ B/2, fronts at √((R∓B/2)² + L²).
    let wheel_path = |t: f64| -> [f64; 4] {
        let (d, ..) = truth(t);
        let ds = STRAIGHT_M;
        let straight = d.min(ds) / k;
        let arc = (d - ds).max(0.0) / k / R; // turned angle in ground terms
        let fr = ((R + half_b).powi(2) + l * l).sqrt();
        let fl = ((R - half_b).powi(2) + l * l).sqrt();
        [
            straight + arc * fr,
            straight + arc * fl,
            straight + arc * (R + half_b),
            straight + arc * (R - half_b),
        ]
    };
    for i in 0..=(T_END * 10.0) as usize {
        let t = i as f64 * 0.1;
        let p = wheel_path(t);
        let counters = std::array::from_fn(|w| ((p[w] / sf[w]).floor() as u64 % 65_536) as u32);
        s.abs.push(AbsRecord { time_s: T0 + t, counters, baro_hpa: 0.0, forward: true });
    }
    let bias_deg_s = 0.1;
    for i in 0..=(T_END * 100.0) as usize {
        let t = i as f64 * 0.01;
        let (d, a) = distance(t);
        let yaw = if d > STRAIGHT_M { V / R } else { 0.0 };
        s.imu.push(ImuSample {
            pc_time_s: t,
            time_s: T0 + t,
            rate_deg_s: [0.0, 0.0, yaw.to_degrees() + bias_deg_s],
            accel_mps2: [a, 0.0, -9.806_65],
            temp_c: 20.0,
        });
    }
    for j in 0..=T_END as usize {
        let t = j as f64;
        let (_, e, n, az) = truth(t);
        let (lat, lon) = crs.to_geographic(e0 + e, n0 + n).unwrap();
        s.gnss.push(GnssFix {
            time_s: T0 + t,
            quality: FixQuality::Autonomous,
            lat_deg: lat,
            lon_deg: lon,
            height_m: 0.0,
            geoid_separation_m: f64::NAN,
            hdop: 1.0,
            satellites: 9,
            speed_mps: (t - T_STILL).clamp(0.0, V / ACCEL) * ACCEL,
            course_deg: (az + f.convergence_rad).to_degrees(),
        });
    }
    (s, van, crs)
}

#[test]
fn fused_pipeline_follows_the_circle() {
    let (s, van, _) = drive();
    let g = georeference(&s, &van, &GeorefOptions { crs: Some("EPSG:25832".into()), ..Default::default() })
        .unwrap();
    assert_eq!(g.report.stationary.len(), 1, "{:?}", g.report.stationary);
    // The standstill gives the gyro bias (0.1 °/s).
    let b = g.report.gyro_bias.samples[0].bias_rad_s.to_degrees();
    assert!((b - 0.1).abs() < 1e-6, "{b}");
    let mut worst = 0.0f64;
    let mut worst_h = 0.0f64;
    for e in &g.trajectory.epochs {
        let (_, te, tn, taz) = truth(e.time_s - T0);
        worst = worst.max((e.easting_m - 513_000.0 - te).hypot(e.northing_m - 5_403_000.0 - tn));
        if e.time_s - T0 > T_STILL + 5.0 {
            worst_h = worst_h.max(trasse_core::angle::wrap_pi(e.heading_rad - taz).abs().to_degrees());
        }
    }
    assert!(worst < 0.1, "worst position error {worst} m");
    assert!(worst_h < 0.05, "worst heading error {worst_h}°");
    // No turn without wheel motion: the heading at the end of the standstill is the start's.
    let f = g.report.fusion.as_ref().unwrap();
    assert_eq!(f.fixes_rejected, 0);
}

#[test]
fn wheels_alone_turn_the_van_by_d_over_r() {
    let (mut s, van, _) = drive();
    s.imu.clear();
    let o =
        GeorefOptions { crs: Some("EPSG:25832".into()), source: TrajectorySource::Dr, ..Default::default() };
    let g = georeference(&s, &van, &o).unwrap();
    let last = g.trajectory.epochs.last().unwrap();
    let (_, te, tn, taz) = truth(T_END);
    let dh = trasse_core::angle::wrap_pi(last.heading_rad - taz).to_degrees();
    // Eq. 3.12: one pulse of difference is SF/B ≈ 1.2°; the quantisation of the counters
    // bounds the heading error by that, not by the distance.
    assert!(dh.abs() < 1.3, "heading error {dh}°");
    let miss = (last.easting_m - 513_000.0 - te).hypot(last.northing_m - 5_403_000.0 - tn);
    assert!(miss < 10.0, "{miss}");
}

#[test]
fn calibration_against_rtk_fixes_recovers_the_scale_factors() {
    let (mut s, van, _) = drive();
    for f in &mut s.gnss {
        f.quality = FixQuality::RtkFixed;
    }
    let reference = trasse_georef::reference::gnss_as_reference(&s.gnss).expect("RTK fixes");
    // The van profile's factors are the truth here; start the filter 1 % off.
    let mut start = van.clone();
    let sf = van.abs.scale_factor_m_per_pulse.to_array();
    start.abs.scale_factor_m_per_pulse = trasse_core::van::WheelValues::from_array(sf.map(|x| x * 1.01));
    let iv = trasse_georef::wheels::wheel_intervals(&s.abs, 65_536).unwrap();
    let c = trasse_georef::calibrate(&iv, &reference, &start, &Default::default()).unwrap();
    for (w, truth) in sf.iter().enumerate() {
        let rel = c.scale_factor_m_per_pulse[w] / truth - 1.0;
        assert!(rel.abs() < 5e-4, "wheel {w}: {rel}");
    }
    assert!(c.rear_increment_error_sigma_m < 0.02, "{}", c.rear_increment_error_sigma_m);
}

#[test]
fn without_absolute_positions_the_result_is_a_local_frame() {
    let (mut s, van, _) = drive();
    s.gnss.clear();
    let g = georeference(&s, &van, &GeorefOptions { crs: Some("EPSG:25832".into()), ..Default::default() })
        .unwrap();
    assert_eq!(g.trajectory.crs, None, "no position to put into the CRS");
    assert_eq!(g.report.source, TrajectorySource::Dr);
    assert!(g.report.warnings.iter().any(|w| w.contains("local frame")), "{:?}", g.report.warnings);
    let first = &g.trajectory.epochs[0];
    assert_eq!((first.easting_m, first.northing_m), (0.0, 0.0));
    // The circle is still a circle: 350 m north, then 60 s on R = 200 m.
    let last = g.trajectory.epochs.last().unwrap();
    let (_, te, tn, _) = truth(T_END);
    // Local frame: heading 0 at the start is grid north, ground distances unscaled (k ≈ 0.9996).
    assert!(
        (last.easting_m - te).hypot(last.northing_m - tn) < 0.5,
        "{} {}",
        last.easting_m,
        last.northing_m
    );
}

#[test]
fn an_imu_shorter_than_the_drive_hands_the_heading_to_the_wheels() {
    let (mut s, van, _) = drive();
    s.imu.truncate(s.imu.len() / 2);
    let g = georeference(&s, &van, &GeorefOptions { crs: Some("EPSG:25832".into()), ..Default::default() })
        .unwrap();
    assert!(g.report.warnings.iter().any(|w| w.contains("outside the IMU")), "{:?}", g.report.warnings);
    let last = g.trajectory.epochs.last().unwrap();
    let (_, _, _, taz) = truth(T_END);
    assert!(trasse_core::angle::wrap_pi(last.heading_rad - taz).abs() < 1.5f64.to_radians());
}

#[test]
fn a_crs_that_stretches_the_ground_is_named_in_a_warning() {
    let (s, van, _) = drive();
    let scaled = |crs: &str| {
        let g =
            georeference(&s, &van, &GeorefOptions { crs: Some(crs.into()), ..Default::default() }).unwrap();
        g.report.warnings.into_iter().find(|w| w.contains("scales ground distances"))
    };
    assert_eq!(scaled("EPSG:25832"), None, "UTM within its zone: k ≈ 0.9996");
    // Web Mercator at the drive's latitude (about 49° N): k = 1/cos φ ≈ 1.52.
    let w = scaled("EPSG:3857").expect("a warning for Web Mercator");
    assert!(w.starts_with("EPSG:3857 scales ground distances by 1.5") && w.contains("% longer"), "{w}");
}

#[test]
fn a_gyro_turning_against_the_wheels_is_named_in_a_warning() {
    let (mut s, van, _) = drive();
    let opts = GeorefOptions { crs: Some("EPSG:25832".into()), ..Default::default() };
    let named = |s: &DriveStreams| {
        let g = georeference(s, &van, &opts).unwrap();
        let gain = g.report.heading_check.wheel_gain;
        (gain, g.report.warnings.into_iter().find(|w| w.contains("gyro_sign")))
    };
    let (gain, warning) = named(&s);
    assert!((gain - 1.0).abs() < 0.05 && warning.is_none(), "gain {gain}, {warning:?}");
    // A van profile with the wrong gyro_sign: the IMU's yaw rate comes out negated.
    for r in &mut s.imu {
        r.rate_deg_s[2] = -r.rate_deg_s[2];
    }
    let (gain, warning) = named(&s);
    assert!((gain + 1.0).abs() < 0.05, "gain {gain}");
    assert!(warning.is_some_and(|w| w.starts_with("the gyro turns against the rear wheels")));
}

#[test]
fn gnss_the_dead_reckoning_rejects_is_named_in_a_warning() {
    let (mut s, van, _) = drive();
    let opts = GeorefOptions { crs: Some("EPSG:25832".into()), ..Default::default() };
    let rejecting = |s: &DriveStreams| {
        let g = georeference(s, &van, &opts).unwrap();
        g.report.warnings.into_iter().find(|w| w.contains("failed the innovation gate"))
    };
    assert_eq!(rejecting(&s), None);
    // From half-way on the receiver reports positions 60 m north of the van.
    let half = s.gnss.len() / 2;
    for f in &mut s.gnss[half..] {
        f.lat_deg += 60.0 / 111_200.0;
    }
    let w = rejecting(&s).expect("a warning");
    assert!(w.contains(" GNSS fixes (") && w.contains("check the van profile"), "{w}");
}

#[test]
fn wheels_that_disagree_with_gnss_on_distance_are_named_in_a_warning() {
    let (s, mut van, _) = drive();
    let opts = GeorefOptions { crs: Some("EPSG:25832".into()), ..Default::default() };
    let checked = |van: &VanProfile| {
        let g = georeference(&s, van, &opts).unwrap();
        let c = g.report.distance_check;
        (
            c.wheel_to_gnss,
            c.windows,
            g.report.warnings.into_iter().find(|w| w.contains("rear wheels measure")),
        )
    };
    let (ratio, windows, warning) = checked(&van);
    assert!(
        (ratio - 1.0).abs() < 0.01 && windows >= 10 && warning.is_none(),
        "{ratio} over {windows}, {warning:?}"
    );
    // A profile with the scale factors of wheels 8 % larger.
    let sf = &mut van.abs.scale_factor_m_per_pulse;
    (sf.fr, sf.fl, sf.br, sf.bl) = (sf.fr * 1.08, sf.fl * 1.08, sf.br * 1.08, sf.bl * 1.08);
    let (ratio, _, warning) = checked(&van);
    assert!((ratio - 1.08).abs() < 0.01, "{ratio}");
    assert!(warning
        .is_some_and(|w| w.starts_with("the rear wheels measure 1.0") && w.contains("trasse calibrate")));
}
