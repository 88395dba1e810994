//! The whole georeferencing of one drive: common epochs (the ABS records), wheel
//! distances, the ABS + accelerometer filter, pitch, gyro heading, then dead reckoning
//! alone or fused with GNSS, in the drive's CRS.

mod dead_reckoning;
mod distance_check;

pub use dead_reckoning::{dead_reckoning_data, heading_check, DeadReckoningData, HeadingCheck};
pub use distance_check::{distance_check, DistanceCheck};

use crate::accel::{AccelTuning, GapReport};
use crate::fusion::align::{align_to_gnss, InitialAlignment};
use crate::fusion::height::fuse_height;
use crate::fusion::{fuse, DrInputs, DrNoise, FusionReport, InitialState};
use crate::gnss::{gnss_measurements, gnss_trajectory, GnssMeasurement, GnssSkipped, GnssTuning};
use crate::grid::GridModel;
use crate::heading::GyroBias;
use crate::reference::{reference_trajectory, unwrap_angles};
use crate::resample::resample;
use crate::van::VanProfile;
use crate::wheels::Period;
use serde::Serialize;
use trasse_core::crs::{Crs, CrsBackend};
use trasse_core::stream::{DriveStreams, GnssFix};
use trasse_core::{Error, HeightDatum, Result, Trajectory, TrajectoryEpoch, TrajectorySource};

/// Where the pitch for the gravity term, the horizontal reduction and the gyro
/// correction comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PitchSource {
    /// Accelerometer minus the wheels' acceleration (no reference needed).
    Accelerometer,
    /// The reference trajectory's pitch (the thesis used the Applanix pitch, §6.2.2).
    Reference,
}

/// Options of [`georeference`].
#[derive(Debug, Clone, PartialEq)]
pub struct GeorefOptions {
    /// Which trajectory to produce: fused, dr, gnss or reference.
    pub source: TrajectorySource,
    /// Output CRS (`EPSG:…`); `None`: the UTM zone of the drive.
    pub crs: Option<String>,
    /// Library that computes the projection (PROJ with the feature `proj`).
    pub crs_backend: CrsBackend,
    /// Pitch source.
    pub pitch: PitchSource,
    /// Use the ABS + accelerometer filter for the distances (else the rear wheels alone).
    pub use_accel_filter: bool,
    /// Tuning of that filter; `None`: [`AccelTuning::from_specs`] with the van's threshold speed.
    pub accel: Option<AccelTuning>,
    /// Dead-reckoning sensor noise.
    pub dr_noise: DrNoise,
    /// GNSS error models and gating.
    pub gnss: GnssTuning,
    /// Start the dead reckoning at the reference trajectory instead of aligning to GNSS.
    pub init_from_reference: bool,
    /// Distance of the initial GNSS alignment, m.
    pub align_distance_m: f64,
    /// The height datum wanted: orthometric (the default) reduces ellipsoidal heights by
    /// the GNSS receiver's geoid separation where the drive has one, else by the EGM96
    /// geoid ([`apply_height_datum`]); ellipsoidal keeps them.
    pub heights: HeightDatum,
}

impl Default for GeorefOptions {
    fn default() -> Self {
        GeorefOptions {
            source: TrajectorySource::Fused,
            crs: None,
            crs_backend: CrsBackend::preferred(),
            pitch: PitchSource::Accelerometer,
            use_accel_filter: true,
            accel: None,
            dr_noise: DrNoise::default(),
            gnss: GnssTuning::default(),
            init_from_reference: false,
            align_distance_m: 300.0,
            heights: HeightDatum::Orthometric,
        }
    }
}

/// What georeferencing did (the drive report reads this).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GeorefReport {
    /// Output CRS, `None` for a local frame.
    pub crs: Option<String>,
    /// Trajectory source produced.
    pub source: TrajectorySource,
    /// Output epochs.
    pub epochs: usize,
    /// Stationary periods.
    pub stationary: Vec<Period>,
    /// Gyro bias estimates.
    pub gyro_bias: GyroBias,
    /// ABS gaps bridged by the accelerometer.
    pub gaps: Vec<GapReport>,
    /// Accelerometer bias at the end of the filter, m/s².
    pub accel_bias_mps2: Option<f64>,
    /// Gyro vs rear-wheel heading.
    pub heading_check: HeadingCheck,
    /// Rear-wheel distance vs GNSS.
    pub distance_check: DistanceCheck,
    /// How the start was found.
    pub initial_alignment: Option<InitialAlignment>,
    /// The fusion filter's account.
    pub fusion: Option<FusionReport>,
    /// Fixes not used as measurements.
    pub gnss_skipped: GnssSkipped,
    /// What the trajectory's heights are above.
    pub height_datum: HeightDatum,
    /// Things the user should know.
    pub warnings: Vec<String>,
}

/// A georeferenced drive.
#[derive(Debug, Clone, PartialEq)]
pub struct Georeferenced {
    /// The trajectory in the output CRS.
    pub trajectory: Trajectory,
    /// What was done.
    pub report: GeorefReport,
}

/// The output CRS: the option, else the UTM zone of the first GNSS fix or reference
/// epoch; `None` when the drive has no absolute position at all.
pub fn choose_crs(streams: &DriveStreams, crs: Option<&str>, backend: CrsBackend) -> Result<Option<Crs>> {
    if let Some(c) = crs {
        return Crs::parse_with(c, backend).map(Some);
    }
    let utm = |lat: f64, lon: f64| -> Result<Option<Crs>> {
        let zone = Crs::utm_for(lat, lon)?;
        Crs::from_epsg_with(zone.epsg(), backend).map(Some)
    };
    if let Some(f) = streams.gnss.iter().find(|f| f.lat_deg.is_finite() && f.lon_deg.is_finite()) {
        return utm(f.lat_deg, f.lon_deg);
    }
    if let Some(r) = streams.reference.first() {
        return utm(r.lat_rad.to_degrees(), r.lon_rad.to_degrees());
    }
    Ok(None)
}

/// Largest departure of the grid scale factor from 1 that passes without a warning:
/// transverse-Mercator zones and national grids stay within 0.1 % where they are meant
/// to be used, Web Mercator is 30–60 % off at road-survey latitudes.
const SCALE_WARNING: f64 = 0.01;

/// Turning the gyro must show over the 10 s windows, RMS in degrees, before the sign
/// of the wheels' gain on it is trusted (straight drives show noise only).
const TURNING_FOR_GAIN_DEG: f64 = 5.0;

/// Share of GNSS fixes the fusion may reject before it warns: drives whose dead
/// reckoning agrees with GNSS reject none, one with a flipped gyro sign rejected 63 %.
const REJECTED_FIXES_WARNING: f64 = 0.1;

/// Largest departure of the wheels' distance from the GNSS distance that passes without
/// a warning: tyre wear and pressure change a scale factor by well under 1 %.
const DISTANCE_WARNING: f64 = 0.05;

/// Georeferences a drive. The report warns when the output CRS scales ground
/// distances by more than 1 % at the drive, and when the sensors disagree: the gyro
/// with the wheels, or the dead reckoning with GNSS.
pub fn georeference(
    streams: &DriveStreams,
    van: &VanProfile,
    options: &GeorefOptions,
) -> Result<Georeferenced> {
    let mut g = georeference_unchecked(streams, van, options)?;
    if let Some(w) =
        apply_height_datum(&mut g.trajectory, &streams.gnss, options.heights, options.crs_backend)
    {
        g.report.warnings.push(w);
    }
    g.report.height_datum = g.trajectory.height_datum;
    if let Some(w) = grid_scale_warning(&g.trajectory, options.crs_backend)? {
        g.report.warnings.push(w);
    }
    let r = &mut g.report;
    let h = r.heading_check;
    // The RMS difference alone does not tell: uncalibrated rear wheels turn by tens of
    // degrees per km on their own. The sign of the gain does: 0.99–1.01 on the simulated
    // drives, −0.99 on the example drive with its gyro sign flipped.
    if h.rms_gyro_turn_deg > TURNING_FOR_GAIN_DEG && h.wheel_gain < 0.0 {
        r.warnings.push(format!(
            "the gyro turns against the rear wheels (gain {:.2} over {} windows of 10 s): the van \
             profile's gyro_sign is probably wrong",
            h.wheel_gain, h.windows
        ));
    }
    let d = r.distance_check;
    if (d.wheel_to_gnss - 1.0).abs() > DISTANCE_WARNING {
        r.warnings.push(format!(
            "the rear wheels measure {:.3}× the distance GNSS does (median of {} windows of 5 s): \
             the van profile's scale_factor_m_per_pulse are probably wrong (trasse calibrate measures them)",
            d.wheel_to_gnss, d.windows
        ));
    }
    if let Some(f) = &r.fusion {
        let offered = f.fixes_used + f.fixes_rejected;
        if offered > 0 && f.fixes_rejected as f64 > REJECTED_FIXES_WARNING * offered as f64 {
            r.warnings.push(format!(
                "{} of {offered} GNSS fixes ({:.0} %) failed the innovation gate: the dead reckoning \
                 disagrees with GNSS and the trajectory may be wrong (check the van profile, or \
                 compare with --source gnss)",
                f.fixes_rejected,
                100.0 * f.fixes_rejected as f64 / offered as f64
            ));
        }
    }
    Ok(g)
}

/// Puts the ellipsoidal heights of `t` into the `wanted` datum. Orthometric (either
/// variant): each epoch's height minus the geoid separation N the GNSS receiver
/// reported (GGA field 11), interpolated linearly in time between the fixes that carry
/// one and held beyond the first and last (N changes by centimetres over kilometres);
/// the datum becomes [`HeightDatum::Orthometric`]. A drive whose GNSS gives no
/// separation (comma2k19, an SBET-only drive) takes N from the EGM96 geoid instead
/// ([`crate::geoid::undulation_along`]) and becomes [`HeightDatum::OrthometricEgm96`].
/// A trajectory not in ellipsoidal heights (a local frame, heights already reduced) is
/// left as it is. Returns a warning when no geoid could be applied (a CRS that cannot
/// give latitudes).
pub fn apply_height_datum(
    t: &mut Trajectory,
    gnss: &[GnssFix],
    wanted: HeightDatum,
    backend: CrsBackend,
) -> Option<String> {
    if t.height_datum != HeightDatum::Ellipsoidal || !wanted.is_orthometric() {
        return None;
    }
    let (times, sep): (Vec<f64>, Vec<f64>) = gnss
        .iter()
        .filter(|f| f.time_s.is_finite() && f.geoid_separation_m.is_finite())
        .map(|f| (f.time_s, f.geoid_separation_m))
        .unzip();
    if times.is_empty() {
        let n = match t.crs.as_deref() {
            Some(name) => {
                Crs::parse_with(name, backend).and_then(|crs| crate::geoid::undulation_along(t, &crs))
            }
            None => return None, // a local frame: no latitude, no geoid
        };
        return match n {
            Ok(n) => {
                for (e, n) in t.epochs.iter_mut().zip(n) {
                    e.height_m -= n;
                }
                t.height_datum = HeightDatum::OrthometricEgm96;
                None
            }
            Err(e) => Some(format!(
                "the GNSS data give no geoid separation and the EGM96 geoid could not be applied ({e}): \
                 heights are ellipsoidal (WGS 84), not orthometric"
            )),
        };
    }
    let mut k = 0;
    for e in &mut t.epochs {
        while k + 1 < times.len() && times[k + 1] <= e.time_s {
            k += 1;
        }
        let n = if e.time_s <= times[0] || k + 1 == times.len() {
            sep[k]
        } else {
            sep[k] + (sep[k + 1] - sep[k]) * (e.time_s - times[k]) / (times[k + 1] - times[k])
        };
        e.height_m -= n;
    }
    t.height_datum = HeightDatum::Orthometric;
    None
}

/// The warning for a trajectory whose CRS distorts lengths at its first epoch by more
/// than [`SCALE_WARNING`]: its lengths and radii are grid values (as they must be), but
/// not what the road measures on the ground.
fn grid_scale_warning(t: &Trajectory, backend: CrsBackend) -> Result<Option<String>> {
    let (Some(name), Some(first)) = (&t.crs, t.epochs.first()) else {
        return Ok(None);
    };
    let crs = Crs::parse_with(name, backend)?;
    let (lat_deg, lon_deg) = crs.to_geographic(first.easting_m, first.northing_m)?;
    let k = crs.grid_factors(lat_deg, lon_deg)?.scale_factor;
    if (k - 1.0).abs() <= SCALE_WARNING {
        return Ok(None);
    }
    let (percent, how) = (100.0 * (k - 1.0).abs(), if k > 1.0 { "longer" } else { "shorter" });
    Ok(Some(format!(
        "{name} scales ground distances by {k:.3} at the drive: lengths and radii in it are {percent:.1} % \
         {how} than on the ground (the drive's UTM zone or a national grid keeps this below 0.1 %)"
    )))
}

/// [`georeference`] without its warnings about the CRS and the sensors.
fn georeference_unchecked(
    streams: &DriveStreams,
    van: &VanProfile,
    options: &GeorefOptions,
) -> Result<Georeferenced> {
    let crs = choose_crs(streams, options.crs.as_deref(), options.crs_backend)?;
    let week = streams.gps_week;
    let empty_report = |source, crs: Option<&Crs>, epochs| GeorefReport {
        crs: crs.map(|c| c.name()),
        source,
        epochs,
        stationary: vec![],
        gyro_bias: GyroBias::default(),
        gaps: vec![],
        accel_bias_mps2: None,
        heading_check: HeadingCheck::default(),
        distance_check: DistanceCheck::default(),
        initial_alignment: None,
        fusion: None,
        gnss_skipped: GnssSkipped::default(),
        height_datum: HeightDatum::Unknown,
        warnings: vec![],
    };
    match options.source {
        TrajectorySource::Reference => {
            let c = crs.as_ref().ok_or_else(|| {
                Error::invalid("source reference", "the drive has no reference trajectory (SBET)")
            })?;
            if streams.reference.is_empty() {
                return Err(Error::invalid(
                    "source reference",
                    "the drive has no reference trajectory (SBET)",
                ));
            }
            let t = reference_trajectory(&streams.reference, c, week)?;
            let n = t.epochs.len();
            return Ok(Georeferenced {
                trajectory: t,
                report: empty_report(TrajectorySource::Reference, Some(c), n),
            });
        }
        TrajectorySource::Gnss => {
            let c =
                crs.as_ref().ok_or_else(|| Error::invalid("source gnss", "the drive has no GNSS fixes"))?;
            let (meas, skipped) = gnss_measurements(&streams.gnss, Some(c), &options.gnss)?;
            if meas.is_empty() {
                return Err(Error::invalid("source gnss", "the drive has no usable GNSS fix"));
            }
            let t = gnss_trajectory(&meas, c, week)?;
            let mut report = empty_report(TrajectorySource::Gnss, Some(c), t.epochs.len());
            report.gnss_skipped = skipped;
            return Ok(Georeferenced { trajectory: t, report });
        }
        TrajectorySource::Fused | TrajectorySource::Dr => {}
        other => {
            return Err(Error::invalid(
                "trajectory source",
                format!(
                    "{} is not produced by georeferencing (use fused, dr, gnss or reference)",
                    other.as_str()
                ),
            ))
        }
    }
    let dr = dead_reckoning_data(streams, van, options)?;
    let (meas, skipped) = match &crs {
        Some(c) => gnss_measurements(&streams.gnss, Some(c), &options.gnss)?,
        None => (Vec::new(), GnssSkipped::default()),
    };
    let height_m = median(meas.iter().map(|m| m.height_m).filter(|h| h.is_finite()))
        .or_else(|| median(streams.reference.iter().map(|r| r.alt_m)))
        .unwrap_or(0.0);
    let mut warnings = dr.warnings.clone();
    let (init, alignment, absolute) =
        initial_state(streams, &dr, &meas, crs.as_ref(), options, &mut warnings)?;
    // Without any absolute position the result is in a local frame, not in the CRS.
    let crs = if absolute { crs } else { None };
    let mut grid = GridModel::new(crs.as_ref());
    let distances = match meas.first() {
        Some(m) => {
            // A model of its own: the fusion's caches its factors where it last moved.
            let factors = GridModel::new(crs.as_ref()).factors(m.easting_m, m.northing_m)?;
            let k = factors.ground_to_grid(height_m);
            distance_check(&dr.epochs_s, &dr.ground_m, &meas, k)
        }
        None => DistanceCheck::default(),
    };
    let inputs = DrInputs {
        epochs_s: &dr.epochs_s,
        ground_m: &dr.ground_m,
        dpsi_rad: &dr.dpsi_rad,
        still: &dr.still,
        stationary_bias: &dr.gyro_bias.samples,
        height_m,
    };
    let mut source = options.source;
    if source == TrajectorySource::Fused && meas.is_empty() {
        warnings.push("no usable GNSS fix: the trajectory is dead reckoning only".into());
        source = TrajectorySource::Dr;
    }
    let updates: &[GnssMeasurement] = if source == TrajectorySource::Fused { &meas } else { &[] };
    let mut noise = options.dr_noise;
    if dr.gyro_heading && dr.gyro_bias.samples.is_empty() {
        warnings.push("no stationary period: the gyro bias is left to the GNSS fusion".into());
        noise.gyro_bias_sigma_deg_s = noise.gyro_bias_unknown_sigma_deg_s;
    }
    // The gyro's white noise as the stops show it (the data sheet gives only a bound).
    if let Some(arw) = dr.gyro_bias.angle_random_walk_rad_rts().filter(|a| *a > 0.0) {
        noise.gyro_arw_deg_rts = arw.to_degrees();
    }
    let fused = fuse(&inputs, &init, updates, &noise, &options.gnss, &mut grid)?;
    let (heights, _) = if source == TrajectorySource::Fused {
        fuse_height(&dr.epochs_s, &dr.climb_m, &dr.slope_m, &meas)
    } else {
        let h0 = meas.first().map(|m| m.height_m).unwrap_or(f64::NAN);
        (crate::heading::integrate(h0, &dr.climb_m), vec![])
    };
    let epochs = (0..dr.epochs_s.len())
        .map(|k| TrajectoryEpoch {
            time_s: dr.epochs_s[k],
            easting_m: fused.easting_m[k],
            northing_m: fused.northing_m[k],
            height_m: heights[k],
            heading_rad: trasse_core::angle::normalize_azimuth(fused.grid_heading_rad[k]),
            speed_mps: dr.speed_mps[k],
            sigma_e_m: fused.sigma_e_m[k],
            sigma_n_m: fused.sigma_n_m[k],
            source,
        })
        .collect::<Vec<_>>();
    let report = GeorefReport {
        crs: crs.as_ref().map(|c| c.name()),
        source,
        epochs: epochs.len(),
        stationary: dr.stationary.clone(),
        gyro_bias: dr.gyro_bias.clone(),
        gaps: dr.gaps.clone(),
        accel_bias_mps2: dr.accel_bias_mps2.is_finite().then_some(dr.accel_bias_mps2),
        heading_check: heading_check(&dr),
        distance_check: distances,
        initial_alignment: alignment,
        fusion: Some(fused.report),
        gnss_skipped: skipped,
        height_datum: HeightDatum::Unknown,
        warnings,
    };
    Ok(Georeferenced {
        trajectory: Trajectory {
            // Heights from GNSS (or nothing, in a local frame) are ellipsoidal until
            // [`apply_height_datum`] reduces them.
            height_datum: if crs.is_some() { HeightDatum::Ellipsoidal } else { HeightDatum::Unknown },
            crs: crs.map(|c| c.name()),
            gps_week: week,
            epochs,
        },
        report,
    })
}

fn median(values: impl Iterator<Item = f64>) -> Option<f64> {
    let mut v: Vec<f64> = values.collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    Some(v[v.len() / 2])
}

/// The start of dead reckoning: aligned to the GNSS fixes, else the reference, else a
/// local frame at the origin heading north (the flag is `false` then).
fn initial_state(
    streams: &DriveStreams,
    dr: &DeadReckoningData,
    meas: &[GnssMeasurement],
    crs: Option<&Crs>,
    options: &GeorefOptions,
    warnings: &mut Vec<String>,
) -> Result<(InitialState, Option<InitialAlignment>, bool)> {
    let t0 = dr.epochs_s[0];
    let from_reference = |crs: &Crs| -> Result<Option<InitialState>> {
        let r = &streams.reference;
        if r.len() < 2 || t0 < r[0].time_s || t0 > r[r.len() - 1].time_s {
            return Ok(None);
        }
        let t: Vec<f64> = r.iter().map(|x| x.time_s).collect();
        let at = |v: Vec<f64>| resample(&t, &v, &[t0])[0];
        let lat = at(r.iter().map(|x| x.lat_rad).collect()).to_degrees();
        let lon = at(r.iter().map(|x| x.lon_rad).collect()).to_degrees();
        let hdg = at(unwrap_angles(&r.iter().map(|x| x.heading_rad).collect::<Vec<_>>()));
        let (e, n) = crs.to_grid(lat, lon)?;
        Ok(Some(InitialState {
            easting_m: e,
            northing_m: n,
            true_heading_rad: hdg,
            position_sigma_m: 0.05,
            heading_sigma_rad: 0.05f64.to_radians(),
        }))
    };
    if let Some(c) = crs {
        if options.init_from_reference {
            if let Some(s) = from_reference(c)? {
                return Ok((s, None, true));
            }
            warnings.push("the reference does not cover the first epoch: aligned to GNSS instead".into());
        }
        if let Some(a) =
            align_to_gnss(&dr.epochs_s, &dr.ground_m, &dr.dpsi_rad, meas, options.align_distance_m)
        {
            let (lat, lon) = c.to_geographic(a.easting_m, a.northing_m)?;
            let gamma = c.grid_factors(lat, lon)?.convergence_rad;
            let s = InitialState {
                easting_m: a.easting_m,
                northing_m: a.northing_m,
                true_heading_rad: a.grid_heading_rad + gamma,
                position_sigma_m: (2.0 * a.residual_rms_m).max(1.0),
                heading_sigma_rad: a.heading_sigma_rad,
            };
            return Ok((s, Some(a), true));
        }
        if let Some(s) = from_reference(c)? {
            warnings.push("too few GNSS fixes to align the start: started at the reference".into());
            return Ok((s, None, true));
        }
        if let Some(m) = meas.first() {
            warnings.push(
                "the GNSS fixes span too little path to align the heading: heading unknown (0 ± 180°)".into(),
            );
            return Ok((
                InitialState {
                    easting_m: m.easting_m,
                    northing_m: m.northing_m,
                    true_heading_rad: 0.0,
                    position_sigma_m: 10.0,
                    heading_sigma_rad: std::f64::consts::PI,
                },
                None,
                true,
            ));
        }
    }
    warnings.push("no absolute position: dead reckoning in a local frame from (0, 0), heading north".into());
    Ok((
        InitialState {
            easting_m: 0.0,
            northing_m: 0.0,
            true_heading_rad: 0.0,
            position_sigma_m: 0.0,
            heading_sigma_rad: 0.0,
        },
        None,
        false,
    ))
}
