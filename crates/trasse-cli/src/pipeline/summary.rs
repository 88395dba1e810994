//! What the report shows besides the geometry: the sensor summary (the figures
//! `trasse inspect` prints), notes from the stages, and the accuracy of the trajectory
//! against the reference trajectory (SBET) when the drive has one.

use trasse_core::angle::wrap_pi;
use trasse_core::crs::{Crs, CrsBackend};
use trasse_core::registry::{AccuracyFigure, SummaryTable};
use trasse_core::stream::{DriveStreams, ReferenceEpoch};
use trasse_core::{Result, Trajectory, TrajectorySource};
use trasse_georef::pipeline::{apply_height_datum, GeorefReport};
use trasse_georef::reference::reference_trajectory;
use trasse_georef::resample::resample;
use trasse_import::diagnostics::{DriveDiagnostics, StreamDiagnostics};

fn opt(v: Option<f64>, decimals: usize) -> String {
    v.map_or("-".into(), |x| format!("{x:.decimals$}"))
}

/// The drive's streams by name.
fn named_streams(d: &DriveDiagnostics) -> [(&'static str, &StreamDiagnostics); 7] {
    let s = &d.streams;
    [
        ("abs", &s.abs),
        ("abs_time", &s.abs_time),
        ("imu", &s.imu),
        ("imu_events", &s.imu_events),
        ("pos_events", &s.pos_events),
        ("reference", &s.reference),
        ("gnss", &s.gnss),
    ]
}

/// The file name of a stream's log ("" when it has none).
fn file_name(st: &StreamDiagnostics) -> String {
    let file = st.file.as_deref().unwrap_or("");
    std::path::Path::new(file).file_name().map_or(file.into(), |n| n.to_string_lossy().into_owned())
}

/// One row per stream the drive has: file, records, GPS time span, rate, gaps, bad lines.
pub fn sensor_summary(d: &DriveDiagnostics) -> SummaryTable {
    let streams = named_streams(d);
    let columns = [
        "stream",
        "file",
        "records",
        "start, GPS s",
        "end, GPS s",
        "rate, Hz",
        "gaps",
        "longest gap, s",
        "bad lines",
    ];
    let rows = streams
        .iter()
        .filter(|(_, st)| st.file.is_some())
        .map(|(name, st)| {
            let file = file_name(st);
            vec![
                name.to_string(),
                file,
                st.records.to_string(),
                opt(st.start_gps_s, 3),
                opt(st.end_gps_s, 3),
                opt(st.rate_hz, 2),
                st.gaps.to_string(),
                opt(st.longest_gap_s, 2),
                st.bad_lines.to_string(),
            ]
        })
        .collect();
    SummaryTable { columns: columns.iter().map(|c| c.to_string()).collect(), rows }
}

/// Notes for the report: the drive's [`warnings`], then the key figures of its import
/// and georeferencing.
pub fn notes(warnings: Vec<String>, d: &DriveDiagnostics, g: &GeorefReport) -> Vec<String> {
    let mut out = warnings;
    if let Some(st) = &d.streams.abs.stationary {
        out.push(format!(
            "abs: {} stationary periods, {:.1} s in total (gyro bias estimated in each)",
            st.periods, st.total_s
        ));
    }
    if let Some(f) = &d.streams.imu.time_fit {
        out.push(format!(
            "imu: PC→GPS clock fit over {} sync pairs, residual RMS {} ms",
            f.pairs,
            opt(f.residual_rms_s.map(|r| r * 1e3), 3)
        ));
    }
    if g.heading_check.windows > 0 {
        out.push(format!(
            "georef: gyro vs rear-wheel heading over {} windows of 10 s: RMS {:.3}°, max {:.3}°",
            g.heading_check.windows, g.heading_check.rms_difference_deg, g.heading_check.max_difference_deg
        ));
    }
    if g.distance_check.wheel_to_gnss.is_finite() {
        out.push(format!(
            "georef: rear-wheel distance / GNSS distance {:.4} (median of {} windows of 5 s)",
            g.distance_check.wheel_to_gnss, g.distance_check.windows
        ));
    }
    if let Some(f) = &g.fusion {
        out.push(format!(
            "georef: {} GNSS fixes used, {} rejected, {} outages > 5 s; odometer scale error {:.2e}",
            f.fixes_used,
            f.fixes_rejected,
            f.outages.len(),
            f.mean_odometer_scale_error
        ));
        if let Some(e) = &f.gnss_estimate {
            out.push(format!("georef: {}", e.describe()));
        }
        if let Some(g) = f.describe_gyro_scale() {
            out.push(format!("georef: {g}"));
        }
    }
    if !g.gaps.is_empty() {
        out.push(format!("georef: {} ABS gaps bridged by the accelerometer", g.gaps.len()));
    }
    out
}

/// The import's and georeferencing's warnings, and the lines a lenient import skipped:
/// what `convert` shows on stderr and in its JSON summary.
pub fn warnings(d: &DriveDiagnostics, g: &GeorefReport) -> Vec<String> {
    let mut out: Vec<String> = d.warnings.iter().map(|w| format!("import: {w}")).collect();
    for (_, st) in named_streams(d).iter().filter(|(_, st)| st.file.is_some()) {
        let skipped = [
            (st.bad_lines, "malformed"),
            (st.duplicate_times, "with a repeated time"),
            (st.backward_times, "with a time going backwards"),
        ];
        let said: Vec<String> =
            skipped.iter().filter(|(n, _)| *n > 0).map(|(n, what)| format!("{n} {what}")).collect();
        if !said.is_empty() {
            out.push(format!("import: {}: skipped lines: {}", file_name(st), said.join(", ")));
        }
    }
    out.extend(g.warnings.iter().map(|w| format!("georef: {w}")));
    out
}

/// Root mean square.
fn rms(v: &[f64]) -> f64 {
    (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
}

/// The value below which `q` (0..1) of the values lie (nearest rank).
fn quantile(v: &[f64], q: f64) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let rank = ((q * s.len() as f64).ceil() as usize).clamp(1, s.len());
    s[rank - 1]
}

/// Slower than this, headings are not compared (at a standstill they mean nothing).
const MIN_HEADING_SPEED_MPS: f64 = 1.0;

/// The name of the drive's reference trajectory in labels: comma2k19's fused
/// `global_pose` for a comma2k19 segment, else the Applanix SBET.
pub fn reference_name(dir: &std::path::Path) -> &'static str {
    if trasse_import::comma2k19::is_segment(dir) {
        "comma2k19 global_pose"
    } else {
        "SBET"
    }
}

/// Position, height and heading differences of `t` to the drive's SBET at `t`'s epochs
/// inside the SBET's time span (the SBET linearly interpolated, eq. 6.2; headings
/// unwrapped first). Empty when the drive has no SBET, the trajectory *is* the SBET, or
/// it has no CRS.
///
/// The SBET (50–200 Hz) is interpolated in latitude, longitude, height and true heading
/// at the trajectory's epochs first and only those points are projected: projecting
/// every SBET record cost 5–20 times as many projections, and over one SBET interval
/// (< 1 m) the projection is linear far below a micrometre.
///
/// `reference` names the reference in the figures' details (see [`reference_name`]).
/// Heights are compared in the trajectory's datum (the reference reduced by the same
/// geoid separation). Headings are compared with the reference's *direction of travel*
/// (the azimuth of its velocity, converted to grid like its positions), not its heading
/// column: the trajectory's heading is a direction of travel too, and a reference's
/// attitude heading may differ from it (comma2k19's `global_pose` orientation points
/// 0.9° off its own track).
pub fn accuracy_vs_reference(
    t: &Trajectory,
    streams: &DriveStreams,
    reference: &str,
) -> Result<Vec<AccuracyFigure>> {
    let is_reference = t.epochs.iter().all(|e| e.source == TrajectorySource::Reference);
    let Some(crs_name) = t.crs.as_deref() else { return Ok(vec![]) };
    if streams.reference.len() < 2 || is_reference || t.epochs.is_empty() {
        return Ok(vec![]);
    }
    let sbet = &streams.reference;
    let st: Vec<f64> = sbet.iter().map(|r| r.time_s).collect();
    if st.windows(2).any(|w| w[1] <= w[0]) {
        return Ok(vec![]);
    }
    let times: Vec<f64> = t.epochs.iter().map(|e| e.time_s).collect();
    if times.windows(2).any(|w| w[1] < w[0]) {
        return Ok(vec![]);
    }
    let col =
        |f: fn(&ReferenceEpoch) -> f64| resample(&st, &sbet.iter().map(f).collect::<Vec<f64>>(), &times);
    let lat = col(|r| r.lat_rad);
    let lon = col(|r| r.lon_rad);
    let alt = col(|r| r.alt_m);
    // The reference's direction of travel (true azimuth of its horizontal velocity; the
    // velocity components interpolate linearly), not its attitude heading.
    let (vn, ve): (Vec<f64>, Vec<f64>) = sbet
        .iter()
        .map(|r| {
            let (sw, cw) = r.wander_rad.sin_cos();
            (r.vel_mps[0] * cw - r.vel_mps[1] * sw, r.vel_mps[0] * sw + r.vel_mps[1] * cw)
        })
        .unzip();
    let (vn, ve) = (resample(&st, &vn, &times), resample(&st, &ve, &times));
    let hdg: Vec<f64> = vn
        .iter()
        .zip(&ve)
        .map(|(n, e)| if n.hypot(*e) > MIN_HEADING_SPEED_MPS { e.atan2(*n) } else { f64::NAN })
        .collect();
    // The trajectory epochs the SBET covers, and the SBET there.
    let covered: Vec<usize> =
        (0..times.len()).filter(|&k| lat[k].is_finite() && lon[k].is_finite()).collect();
    let at: Vec<ReferenceEpoch> = covered
        .iter()
        .map(|&k| ReferenceEpoch {
            time_s: times[k],
            lat_rad: lat[k],
            lon_rad: lon[k],
            alt_m: alt[k],
            vel_mps: [0.0; 3],
            roll_rad: 0.0,
            pitch_rad: 0.0,
            heading_rad: hdg[k],
            wander_rad: 0.0,
            accel_mps2: [0.0; 3],
            rate_rad_s: [0.0; 3],
        })
        .collect();
    let mut r = reference_trajectory(&at, &Crs::parse(crs_name)?, t.gps_week)?;
    let _ = apply_height_datum(&mut r, &streams.gnss, t.height_datum, CrsBackend::preferred());
    let (mut horiz, mut height, mut heading) = (Vec::new(), Vec::new(), Vec::new());
    for (&k, r) in covered.iter().zip(&r.epochs) {
        let e = &t.epochs[k];
        horiz.push((e.easting_m - r.easting_m).hypot(e.northing_m - r.northing_m));
        if e.height_m.is_finite() && r.height_m.is_finite() {
            height.push(e.height_m - r.height_m);
        }
        if e.heading_rad.is_finite() && r.heading_rad.is_finite() && e.speed_mps > MIN_HEADING_SPEED_MPS {
            heading.push(wrap_pi(e.heading_rad - r.heading_rad).to_degrees());
        }
    }
    if horiz.is_empty() {
        return Ok(vec![]);
    }
    let source = t.epochs[0].source.as_str();
    let detail = |n: usize| format!("{source} trajectory vs {reference} at {n} epochs");
    let fig = |quantity: &str, value: f64, unit: &str, n: usize| AccuracyFigure {
        quantity: quantity.into(),
        value,
        unit: unit.into(),
        detail: detail(n),
    };
    let mut out = vec![
        fig("horizontal position difference RMS", rms(&horiz), "m", horiz.len()),
        fig("horizontal position difference 95 %", quantile(&horiz, 0.95), "m", horiz.len()),
        fig("horizontal position difference max", quantile(&horiz, 1.0), "m", horiz.len()),
    ];
    if !height.is_empty() {
        out.push(fig("height difference RMS", rms(&height), "m", height.len()));
    }
    if !heading.is_empty() {
        let n = heading.len();
        let detail = format!("{source} trajectory vs the direction of travel of {reference} at {n} epochs");
        let abs: Vec<f64> = heading.iter().map(|h| h.abs()).collect();
        for (quantity, value) in [
            ("heading difference RMS (moving)", rms(&heading)),
            ("heading difference max (moving)", quantile(&abs, 1.0)),
        ] {
            out.push(AccuracyFigure { detail: detail.clone(), ..fig(quantity, value, "deg", n) });
        }
    }
    Ok(out)
}

/// The connectors of a drive counted by kind, e.g. `2 u_turn, 1 junction_turn`
/// (`none` without any).
pub fn connector_counts(layout: &trasse_core::passes::DriveLayout) -> String {
    let mut kinds: Vec<(&str, usize)> = vec![];
    for c in &layout.connectors {
        match kinds.iter_mut().find(|k| k.0 == c.kind.as_str()) {
            Some(k) => k.1 += 1,
            None => kinds.push((c.kind.as_str(), 1)),
        }
    }
    if kinds.is_empty() {
        return "none".into();
    }
    kinds.iter().map(|(k, n)| format!("{n} {k}")).collect::<Vec<_>>().join(", ")
}

/// `3 roads (4 passes; connectors: 2 u_turn, 1 junction_turn), ` for a drive of more
/// than one pass; empty for one road driven once.
pub fn layout_phrase(layout: &trasse_core::passes::DriveLayout, roads: usize) -> String {
    if !layout.is_split() {
        return String::new();
    }
    format!(
        "{roads} road{} ({} passes; connectors: {}), ",
        if roads == 1 { "" } else { "s" },
        layout.passes.len(),
        connector_counts(layout)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rms_and_quantiles() {
        let v = [3.0, 4.0, 0.0, 1.0, 2.0];
        assert!((rms(&[3.0, 4.0]) - (12.5f64).sqrt()).abs() < 1e-12);
        assert_eq!(quantile(&v, 1.0), 4.0);
        assert_eq!(quantile(&v, 0.5), 2.0);
        assert_eq!(quantile(&v, 0.0), 0.0);
    }
}
