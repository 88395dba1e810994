//! Per-stream diagnostics of an imported drive — what `trasse inspect` prints: record
//! counts, first/last GPS time, median rate, gaps, skipped lines, counter wraps,
//! stationary periods and the IMU time-fit residuals.

use crate::abs::WheelPulses;
use crate::sync::TimeFit;
use crate::text::ParseStats;
use serde::Serialize;
use std::path::Path;
use trasse_core::stream::AbsRecord;

/// An interval longer than this many median intervals is a gap (one missing record
/// at a steady rate makes an interval of 2 medians; a logger's jitter stays far below
/// 1.5) — unless the stream's own jitter reaches that far ([`JITTER_FACTOR`]).
pub const GAP_FACTOR: f64 = 1.5;
/// A gap must also exceed the median interval by this many robust standard deviations
/// of the intervals (1.4826 × their median absolute deviation): CAN frames arrive
/// bunched (comma2k19's wheel speeds: median 11 ms, spread 0.2–26 ms, σ ≈ 4 ms), and
/// 694 of their ordinary intervals exceeded 1.5 medians. A steady stream (σ ≈ 0: GNSS
/// at 10 Hz, the van's loggers) keeps the 1.5-median rule.
pub const JITTER_FACTOR: f64 = 6.0;

/// The shortest interval that counts as a gap in a stream whose positive intervals are
/// `dt` with median `median` (reorders `dt`).
pub fn gap_threshold(dt: &mut [f64], median: f64) -> f64 {
    for d in dt.iter_mut() {
        *d = (*d - median).abs();
    }
    let mid = dt.len() / 2;
    let mad = if dt.is_empty() { 0.0 } else { *dt.select_nth_unstable_by(mid, f64::total_cmp).1 };
    (GAP_FACTOR * median).max(median + JITTER_FACTOR * 1.4826 * mad)
}

/// [`gap_threshold`] of increasing times (`None` with fewer than two distinct times).
pub fn gap_threshold_of_times(times: &[f64]) -> Option<f64> {
    let median = median_interval(times)?;
    let mut dt: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).filter(|d| *d > 0.0).collect();
    Some(gap_threshold(&mut dt, median))
}
/// Shortest run without wheel pulses that counts as a stationary period, s.
pub const MIN_STATIONARY_S: f64 = 1.0;

/// Wheel-indexed counts, named like the `AUTO*.DAT` columns.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct WheelCounts {
    /// Front right.
    pub fr: u64,
    /// Front left.
    pub fl: u64,
    /// Back (rear) right.
    pub br: u64,
    /// Back (rear) left.
    pub bl: u64,
}

/// Periods in which no wheel gave a pulse (standing, or slower than the ABS threshold).
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Stationary {
    /// Number of periods of at least [`MIN_STATIONARY_S`].
    pub periods: u64,
    /// Their total length, s.
    pub total_s: f64,
    /// The longest, s.
    pub longest_s: f64,
    /// `[start, end]` GPS times of each period.
    pub spans_gps_s: Vec<[f64; 2]>,
}

/// What `inspect` says about one stream.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct StreamDiagnostics {
    /// The file read (`None`: the drive has no such stream).
    pub file: Option<String>,
    /// Records delivered.
    pub records: u64,
    /// First GPS time, s of week (IMU: after synchronisation).
    pub start_gps_s: Option<f64>,
    /// Last GPS time, s of week.
    pub end_gps_s: Option<f64>,
    /// 1 / median interval, Hz.
    pub rate_hz: Option<f64>,
    /// Intervals longer than [`GAP_FACTOR`] median intervals (GNSS: between fixes, so
    /// no-fix epochs count as gaps).
    pub gaps: u64,
    /// The longest such interval, s.
    pub longest_gap_s: Option<f64>,
    /// Records skipped because their time repeated the previous one (lenient mode).
    pub duplicate_times: u64,
    /// Records skipped because their time went backwards (lenient mode).
    pub backward_times: u64,
    /// Malformed lines or records skipped (lenient; NMEA checksums always).
    pub bad_lines: u64,
    /// NMEA sentences with a wrong checksum.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bad_checksums: Option<u64>,
    /// GNSS epochs without a fix.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub no_fix_epochs: Option<u64>,
    /// ABS counter wraps per wheel.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub counter_wraps: Option<WheelCounts>,
    /// ABS: periods without pulses.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stationary: Option<Stationary>,
    /// IMU: the PC→GPS clock model and its residuals.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time_fit: Option<TimeFit>,
    /// The first few problems noticed, `file:line: why`.
    pub problems: Vec<String>,
}

impl StreamDiagnostics {
    /// Diagnostics from a parse and the stream's GPS times (`NaN` times are left out).
    pub fn from_times(file: Option<&Path>, stats: &ParseStats, times: impl Iterator<Item = f64>) -> Self {
        // One pass into the positive intervals only (a 60-minute IMU log has 360 000):
        // the median and the gap count and maximum do not depend on their order, so the
        // same vector serves both — [`median_interval`] and [`gaps`] on the times.
        let (mut first, mut last) = (None, None);
        let mut dt: Vec<f64> = Vec::with_capacity(times.size_hint().0);
        for t in times.filter(|t| t.is_finite()) {
            match last {
                Some(l) if t - l > 0.0 => dt.push(t - l),
                Some(_) => {}
                None => first = Some(t),
            }
            last = Some(t);
        }
        let mut d = StreamDiagnostics {
            file: file.map(|p| p.display().to_string()),
            records: stats.records,
            start_gps_s: first,
            end_gps_s: last,
            duplicate_times: stats.duplicate_times,
            backward_times: stats.backward_times,
            bad_lines: stats.bad_lines,
            problems: stats.problems.clone(),
            ..Default::default()
        };
        if !dt.is_empty() {
            let mid = dt.len() / 2;
            let median = *dt.select_nth_unstable_by(mid, f64::total_cmp).1;
            d.rate_hz = Some(1.0 / median);
            let long: Vec<f64> = dt.iter().copied().filter(|&x| x > GAP_FACTOR * median).collect();
            let threshold = gap_threshold(&mut dt, median);
            let (n, longest) = long
                .into_iter()
                .filter(|&x| x > threshold)
                .fold((0, None), |(n, l): (u64, Option<f64>), x| (n + 1, Some(l.map_or(x, |l| l.max(x)))));
            d.gaps = n;
            d.longest_gap_s = longest;
        }
        d
    }
}

/// Median of the positive intervals of increasing times.
pub fn median_interval(times: &[f64]) -> Option<f64> {
    let mut dt: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).filter(|d| *d > 0.0).collect();
    if dt.is_empty() {
        return None;
    }
    let mid = dt.len() / 2;
    let (_, m, _) = dt.select_nth_unstable_by(mid, f64::total_cmp);
    Some(*m)
}

/// Count and longest of the intervals longer than `threshold` ([`gap_threshold`]).
pub fn gaps(times: &[f64], threshold: f64) -> (u64, Option<f64>) {
    let mut n = 0;
    let mut longest: Option<f64> = None;
    for w in times.windows(2) {
        let dt = w[1] - w[0];
        if dt > threshold {
            n += 1;
            longest = Some(longest.map_or(dt, |l: f64| l.max(dt)));
        }
    }
    (n, longest)
}

/// Runs of intervals in which no wheel counter moved, at least [`MIN_STATIONARY_S`] long.
pub fn stationary_periods(records: &[AbsRecord], pulses: &WheelPulses) -> Stationary {
    let mut st = Stationary::default();
    let mut start: Option<usize> = None;
    let close = |st: &mut Stationary, s: usize, e: usize| {
        let (t0, t1) = (records[s].time_s, records[e].time_s);
        if t1 - t0 >= MIN_STATIONARY_S {
            st.periods += 1;
            st.total_s += t1 - t0;
            st.longest_s = st.longest_s.max(t1 - t0);
            st.spans_gps_s.push([t0, t1]);
        }
    };
    for (i, d) in pulses.deltas.iter().enumerate() {
        let still = d.iter().all(|&p| p == 0);
        match (still, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                close(&mut st, s, i);
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        close(&mut st, s, pulses.deltas.len());
    }
    st
}

/// The whole drive as `inspect --json` prints it.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct DriveDiagnostics {
    /// Drive identifier.
    pub drive_id: String,
    /// GPS week of the times, when known.
    pub gps_week: Option<u16>,
    /// `van` (a van-log directory) or `comma2k19`.
    pub layout: String,
    /// The van profile used (`None`: the nominal profile, no van.toml found).
    pub van_profile: Option<String>,
    /// Per stream.
    pub streams: StreamsDiagnostics,
    /// Things the user should know (missing sync, nominal van profile, …).
    pub warnings: Vec<String>,
}

/// Diagnostics of every stream kind (absent streams have 0 records and no file).
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct StreamsDiagnostics {
    /// ABS wheel pulses.
    pub abs: StreamDiagnostics,
    /// ABS logger time log.
    pub abs_time: StreamDiagnostics,
    /// IMU (GPS times after synchronisation).
    pub imu: StreamDiagnostics,
    /// IMU sync pulses (PC times).
    pub imu_events: StreamDiagnostics,
    /// Applanix events (GPS times, both channels).
    pub pos_events: StreamDiagnostics,
    /// Reference trajectory.
    pub reference: StreamDiagnostics,
    /// GNSS.
    pub gnss: StreamDiagnostics,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rate_and_gaps_from_times() {
        let t = [0.0, 0.1, 0.2, 0.5, 0.6, 0.7, 1.7];
        let d = StreamDiagnostics::from_times(None, &ParseStats::default(), t.into_iter());
        assert!((d.rate_hz.unwrap() - 10.0).abs() < 1e-9);
        assert_eq!(d.gaps, 2);
        assert!((d.longest_gap_s.unwrap() - 1.0).abs() < 1e-12);
        assert_eq!((d.start_gps_s, d.end_gps_s), (Some(0.0), Some(1.7)));
        // Repeated, backward and non-finite times: as median_interval and gaps say.
        let t = [f64::NAN, 3.0, 3.1, 3.1, 3.0, 3.4, f64::INFINITY, 3.5, 3.6, 4.6, 4.7];
        let d = StreamDiagnostics::from_times(None, &ParseStats::default(), t.into_iter());
        let finite: Vec<f64> = t.iter().copied().filter(|t| t.is_finite()).collect();
        let median = median_interval(&finite).unwrap();
        assert_eq!(d.rate_hz, Some(1.0 / median));
        assert_eq!((d.gaps, d.longest_gap_s), gaps(&finite, gap_threshold_of_times(&finite).unwrap()));
        assert_eq!((d.start_gps_s, d.end_gps_s), (Some(3.0), Some(4.7)));
        // Bunched frames (CAN): intervals spread from 2 to 22 ms around 12 ms are jitter,
        // not 30 % gaps; 100 ms without a frame is a gap.
        let mut t = vec![0.0];
        for k in 0..1000 {
            let dt = [0.012, 0.002, 0.022, 0.012, 0.007, 0.017][k % 6];
            t.push(t[k] + if k == 500 { 0.1 } else { dt });
        }
        let d = StreamDiagnostics::from_times(None, &ParseStats::default(), t.iter().copied());
        assert_eq!(d.gaps, 1, "{d:?}");
        assert!((d.longest_gap_s.unwrap() - 0.1).abs() < 1e-9);
        let none = StreamDiagnostics::from_times(None, &ParseStats::default(), [2.0].into_iter());
        assert_eq!((none.rate_hz, none.gaps, none.start_gps_s), (None, 0, Some(2.0)));
    }

    #[test]
    fn stationary_needs_all_wheels_still_for_a_second() {
        let rec = |t: f64, c: u32| AbsRecord { time_s: t, counters: [c; 4], baro_hpa: 0.0, forward: true };
        let mut recs: Vec<AbsRecord> = (0..5).map(|i| rec(i as f64 * 0.1, i)).collect();
        recs.extend((5..25).map(|i| rec(i as f64 * 0.1, 4)));
        recs.push(rec(2.5, 9));
        let p = crate::abs::unwrap_counters(&recs, 65536).unwrap();
        let s = stationary_periods(&recs, &p);
        assert_eq!(s.periods, 1);
        assert!((s.spans_gps_s[0][0] - 0.4).abs() < 1e-12 && (s.spans_gps_s[0][1] - 2.4).abs() < 1e-12);
    }
}
