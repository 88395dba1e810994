//! NMEA 0183 from the low-cost GNSS receiver, `*.NMEA` (see `formats/nmea.md`).
//!
//! Sentences `GGA`, `RMC`, `VTG`, `GSA` from talkers `GP`, `GN`, `GL`, `GA` are read;
//! other well-formed sentences are ignored (counted). Checksums are verified; a
//! sentence with a wrong checksum is always skipped and counted. Sentences of the
//! same UTC time form one epoch; `VTG`/`GSA` (which carry no time) join the epoch of
//! the timed sentence before them. The RMC date plus the UTC time and the GPS − UTC
//! leap seconds of that date ([`crate::gpstime`]) give GPS time. Epochs with GGA fix
//! quality 0 (or, without GGA, RMC status `V`) are kept as `NoFix` gaps with `NaN`
//! coordinates — never as positions.

mod sentence;

use crate::discover::suffix_matches;
use crate::gpstime::{days_from_civil, utc_to_gps_seconds, week_and_seconds, WEEK_S};
use crate::text::{is_comment, read_file, Bad, Ctx, Lines, ParseStats};
use sentence::{parse_sentence, Gga, Gsa, Rmc, Sentence, Vtg};
use std::path::Path;
use trasse_core::error::{Error, Location, Result};
use trasse_core::registry::{ImportOptions, ImportReport, Imported, Importer};
use trasse_core::stream::{FixQuality, GnssFix};

/// Knots to m/s (1 kn = 1852 m/h).
const KNOT_MPS: f64 = 1852.0 / 3600.0;

/// The epochs of an NMEA file with the GPS week of their times.
#[derive(Debug, Clone, PartialEq)]
pub struct NmeaLog {
    /// One fix per epoch (no-fix epochs included), GPS seconds of week of `gps_week`;
    /// a log that crosses into the next week keeps counting past 604 800 s.
    pub fixes: Vec<GnssFix>,
    /// GPS week of the first epoch.
    pub gps_week: u16,
}

#[derive(Default)]
struct Epoch {
    line: u64,
    offset: usize,
    /// Days after the first epoch's UTC day (midnight rollovers).
    day: i64,
    tod_ms: i64,
    gga: Option<Gga>,
    rmc: Option<Rmc>,
    vtg: Option<Vtg>,
    gsa: Option<Gsa>,
}

/// Parses an NMEA log held in memory (`path` names it in errors).
pub fn parse_nmea(data: &[u8], path: &Path, options: &ImportOptions) -> Result<(NmeaLog, ParseStats)> {
    let mut ctx = Ctx::new(path, options);
    let mut epochs: Vec<Epoch> = Vec::with_capacity(data.len() / 150 + 1);
    let mut pending_vtg: Option<Vtg> = None;
    let mut pending_gsa: Option<Gsa> = None;
    for (line_no, offset, line) in Lines::new(data) {
        if is_comment(line) {
            continue;
        }
        let s = match parse_sentence(line) {
            Ok(Some(s)) => s,
            Ok(None) => {
                ctx.stats.ignored += 1;
                continue;
            }
            Err(sentence::Problem::Checksum(bad)) => {
                // Always skipped, never fatal: the contract says so even without --lenient.
                ctx.stats.bad_lines += 1;
                ctx.stats.bad_checksums += 1;
                let e = Error::parse(ctx.at(line_no, offset), bad.expected, bad.found);
                ctx.stats.note(e.to_string());
                continue;
            }
            Err(sentence::Problem::Malformed(bad)) => {
                ctx.bad(line_no, offset, bad)?;
                continue;
            }
        };
        let tod_ms = match &s {
            Sentence::Gga(g) => g.tod_ms,
            Sentence::Rmc(r) => r.tod_ms,
            Sentence::Vtg(v) => {
                match epochs.last_mut() {
                    Some(e) => e.vtg = e.vtg.or(Some(*v)),
                    None => pending_vtg = Some(*v),
                }
                continue;
            }
            Sentence::Gsa(g) => {
                match epochs.last_mut() {
                    Some(e) => e.gsa = e.gsa.or(Some(*g)),
                    None => pending_gsa = Some(*g),
                }
                continue;
            }
        };
        let (day, new_epoch) = match epochs.last() {
            None => (0, true),
            Some(e) if e.tod_ms == tod_ms => (e.day, false),
            // A jump from late evening to early morning is a midnight rollover.
            Some(e) if tod_ms < e.tod_ms && e.tod_ms - tod_ms > 23 * 3_600_000 => (e.day + 1, true),
            Some(e) if tod_ms > e.tod_ms => (e.day, true),
            Some(e) => {
                let (p, t) = (e.tod_ms as f64 / 1000.0, tod_ms as f64 / 1000.0);
                ctx.time_order(Some(p), t, line_no, offset)?;
                continue;
            }
        };
        if new_epoch {
            epochs.push(Epoch {
                line: line_no,
                offset,
                day,
                tod_ms,
                vtg: pending_vtg.take(),
                gsa: pending_gsa.take(),
                ..Default::default()
            });
        }
        let e = epochs.last_mut().expect("an epoch was just ensured");
        let duplicate = match s {
            Sentence::Gga(g) if e.gga.is_none() => {
                e.gga = Some(g);
                false
            }
            Sentence::Rmc(r) if e.rmc.is_none() => {
                e.rmc = Some(r);
                false
            }
            _ => true,
        };
        if duplicate {
            // Two GGA (or RMC) of one second: a duplicated time; the first is kept.
            let t = tod_ms as f64 / 1000.0;
            ctx.time_order(Some(t), t, line_no, offset)?;
        }
    }
    finish(epochs, ctx)
}

fn finish(epochs: Vec<Epoch>, mut ctx: Ctx<'_>) -> Result<(NmeaLog, ParseStats)> {
    if epochs.is_empty() {
        return Err(ctx.empty("GGA or RMC sentence"));
    }
    // The date: the first RMC anchors the day count; later RMC dates must agree.
    let Some((anchor_idx, anchor)) = epochs.iter().enumerate().find_map(|(i, e)| e.rmc.map(|r| (i, r)))
    else {
        return Err(Error::parse(
            Location::file(ctx.path),
            "at least one RMC sentence (its date is needed to turn UTC into GPS time)",
            Some("none".into()),
        ));
    };
    let (y, m, d) = anchor.date;
    let base_days = days_from_civil(y, m, d) - epochs[anchor_idx].day;
    let mut fixes = Vec::with_capacity(epochs.len());
    let mut week0: Option<i64> = None;
    for e in &epochs {
        let days = base_days + e.day;
        if let Some(r) = e.rmc {
            if days_from_civil(r.date.0, r.date.1, r.date.2) != days {
                let bad = Bad {
                    expected: "an RMC date that follows from the earlier dates and times".into(),
                    found: Some(format!("{:04}-{:02}-{:02}", r.date.0, r.date.1, r.date.2)),
                };
                ctx.bad(e.line, e.offset, bad)?;
                continue;
            }
        }
        let (y, m, d) = crate::gpstime::civil_from_days(days);
        let Some(gps_s) = utc_to_gps_seconds(y, m, d, e.tod_ms as f64 / 1000.0) else {
            ctx.bad(e.line, e.offset, Bad::new("a date on or after the GPS epoch 1980-01-06", None))?;
            continue;
        };
        let (week, sow) = week_and_seconds(gps_s);
        let w0 = *week0.get_or_insert(week);
        fixes.push(fix_of(e, sow + (week - w0) as f64 * WEEK_S));
    }
    let Some(week) = week0 else { return Err(ctx.empty("datable GGA or RMC epoch")) };
    let gps_week = u16::try_from(week).map_err(|_| {
        Error::invalid(format!("NMEA file {}", ctx.path.display()), format!("GPS week {week} out of range"))
    })?;
    ctx.stats.records = fixes.len() as u64;
    Ok((NmeaLog { fixes, gps_week }, ctx.stats))
}

/// One epoch's fix from its sentences (GGA first, RMC where GGA is missing).
fn fix_of(e: &Epoch, time_s: f64) -> GnssFix {
    let nan = f64::NAN;
    let mut f = GnssFix {
        time_s,
        quality: FixQuality::NoFix,
        lat_deg: nan,
        lon_deg: nan,
        height_m: nan,
        geoid_separation_m: nan,
        hdop: nan,
        satellites: 0,
        speed_mps: nan,
        course_deg: nan,
    };
    match (e.gga, e.rmc) {
        (Some(g), _) => {
            f.quality = FixQuality::from_gga(g.quality);
            f.satellites = g.satellites;
            f.hdop = g.hdop;
            if let (FixQuality::NoFix, _) | (_, None) = (f.quality, g.position) {
                f.quality = FixQuality::NoFix;
            } else if let Some((lat, lon)) = g.position {
                f.lat_deg = lat;
                f.lon_deg = lon;
                // GGA's altitude is above the receiver's geoid (NMEA 0183); without the
                // separation the ellipsoidal height is unknown, so the altitude is carried as
                // it is with N = 0: reduced by nothing, it stays above the receiver's geoid
                // (taking it for ellipsoidal and reducing it by EGM96 put it N metres low).
                let n = g.geoid_sep_m.unwrap_or(0.0);
                f.height_m = g.alt_m + n;
                f.geoid_separation_m = n;
            }
        }
        (None, Some(r)) => {
            if let (true, Some((lat, lon))) = (r.valid, r.position) {
                f.quality = match r.mode {
                    b'D' => FixQuality::Differential,
                    b'R' => FixQuality::RtkFixed,
                    b'F' => FixQuality::RtkFloat,
                    b'E' => FixQuality::Estimated,
                    b'N' => FixQuality::NoFix,
                    _ => FixQuality::Autonomous,
                };
                if f.quality != FixQuality::NoFix {
                    f.lat_deg = lat;
                    f.lon_deg = lon;
                }
            }
        }
        (None, None) => {}
    }
    if f.quality == FixQuality::NoFix {
        return f;
    }
    if f.hdop.is_nan() {
        f.hdop = e.gsa.map_or(nan, |g| g.hdop);
    }
    if f.satellites == 0 {
        f.satellites = e.gsa.map_or(0, |g| g.satellites);
    }
    let rmc_valid = e.rmc.filter(|r| r.valid);
    f.speed_mps = rmc_valid.map_or(nan, |r| r.speed_kn * KNOT_MPS);
    f.course_deg = rmc_valid.map_or(nan, |r| r.course_deg);
    if let Some(v) = e.vtg {
        if f.speed_mps.is_nan() {
            f.speed_mps = v.speed_mps;
        }
        if f.course_deg.is_nan() {
            f.course_deg = v.course_deg;
        }
    }
    f
}

/// The NMEA importer.
pub struct NmeaImporter;

impl Importer for NmeaImporter {
    fn name(&self) -> &'static str {
        "nmea"
    }
    fn description(&self) -> &'static str {
        "NMEA 0183 *.NMEA (GGA, RMC, VTG, GSA; talkers GP/GN/GL/GA; checksums; GPS time)"
    }
    fn matches(&self, file_name: &str) -> bool {
        suffix_matches(file_name, ".nmea")
    }
    fn import(&self, path: &Path, options: &ImportOptions) -> Result<(Imported, ImportReport)> {
        let data = read_file(path)?;
        let (log, stats) = parse_nmea(&data, path, options)?;
        Ok((Imported::Gnss(log.fixes), stats.to_report()))
    }
}

#[cfg(test)]
mod tests;
