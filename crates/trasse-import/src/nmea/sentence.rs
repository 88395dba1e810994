//! One NMEA 0183 sentence: framing, checksum and the fields of GGA, RMC, VTG, GSA.

use crate::text::{is_space, Bad};

/// Why a line is not a usable sentence.
pub(super) enum Problem {
    /// Well framed, but the checksum disagrees (always skipped, counted).
    Checksum(Bad),
    /// Not a well-formed sentence of a read type.
    Malformed(Bad),
}

/// GGA: time, position, fix quality, satellites, HDOP, altitude, geoid separation.
#[derive(Debug, Clone, Copy)]
pub(super) struct Gga {
    pub tod_ms: i64,
    pub quality: u8,
    pub position: Option<(f64, f64)>,
    pub satellites: u8,
    pub hdop: f64,
    pub alt_m: f64,
    pub geoid_sep_m: Option<f64>,
}

/// RMC: time, status, position, speed, course, date, mode indicator.
#[derive(Debug, Clone, Copy)]
pub(super) struct Rmc {
    pub tod_ms: i64,
    pub valid: bool,
    pub position: Option<(f64, f64)>,
    pub speed_kn: f64,
    pub course_deg: f64,
    pub date: (i32, u32, u32),
    pub mode: u8,
}

/// VTG: course over ground (true) and speed.
#[derive(Debug, Clone, Copy)]
pub(super) struct Vtg {
    pub course_deg: f64,
    pub speed_mps: f64,
}

/// GSA: HDOP and the number of satellites used.
#[derive(Debug, Clone, Copy)]
pub(super) struct Gsa {
    pub hdop: f64,
    pub satellites: u8,
}

/// A sentence of a type that is read.
pub(super) enum Sentence {
    Gga(Gga),
    Rmc(Rmc),
    Vtg(Vtg),
    Gsa(Gsa),
}

const MAX_FIELDS: usize = 32;
const TALKERS: [&[u8; 2]; 4] = [b"GP", b"GN", b"GL", b"GA"];

fn malformed(expected: &'static str, found: &[u8]) -> Problem {
    Problem::Malformed(Bad::new(expected, Some(found)))
}

/// Parses one line: `Ok(None)` for a well-formed sentence that is not read (other
/// talker or type, proprietary `$P…`, AIS `!…`).
pub(super) fn parse_sentence(line: &[u8]) -> Result<Option<Sentence>, Problem> {
    let line = trim(line);
    match line.first() {
        Some(b'!') => return Ok(None),
        Some(b'$') => {}
        _ => return Err(malformed("an NMEA sentence starting with `$`", line)),
    }
    let Some(star) = memchr::memrchr(b'*', line) else {
        return Err(malformed("a sentence ending in a `*hh` checksum", line));
    };
    let body = &line[1..star];
    let given = match &line[star + 1..] {
        [h, l] => match (hex(*h), hex(*l)) {
            (Some(h), Some(l)) => h << 4 | l,
            _ => return Err(malformed("two hex digits of checksum after `*`", &line[star..])),
        },
        other => return Err(malformed("two hex digits of checksum after `*`", other)),
    };
    let computed = body.iter().fold(0u8, |x, b| x ^ b);
    if computed != given {
        return Err(Problem::Checksum(Bad {
            expected: format!("checksum {computed:02X}").into(),
            found: Some(format!("{given:02X}")),
        }));
    }
    let mut f: [&[u8]; MAX_FIELDS] = [&[]; MAX_FIELDS];
    let mut n = 0;
    for part in body.split(|b| *b == b',') {
        if n == MAX_FIELDS {
            return Err(malformed("at most 32 comma-separated fields", body));
        }
        f[n] = part;
        n += 1;
    }
    let addr = f[0];
    if addr.first() == Some(&b'P') {
        return Ok(None);
    }
    if addr.len() != 5 || !addr.iter().all(u8::is_ascii_alphanumeric) {
        return Err(malformed("a 5-letter sentence address such as GPGGA", addr));
    }
    if !TALKERS.iter().any(|t| addr[..2] == t[..]) {
        return Ok(None);
    }
    let f = &f[..n];
    Ok(Some(match &addr[2..] {
        b"GGA" => Sentence::Gga(gga(f)?),
        b"RMC" => Sentence::Rmc(rmc(f)?),
        b"VTG" => Sentence::Vtg(vtg(f)?),
        b"GSA" => Sentence::Gsa(gsa(f)?),
        _ => return Ok(None),
    }))
}

fn gga(f: &[&[u8]]) -> Result<Gga, Problem> {
    if f.len() < 10 {
        return Err(malformed("a GGA sentence with at least 10 fields (through the altitude)", f[0]));
    }
    let tod_ms = time_of_day(f[1])?;
    let quality = if f[6].is_empty() { 0 } else { small_int(f[6], "GGA fix quality digit")? };
    let satellites = if f[7].is_empty() { 0 } else { small_int(f[7], "GGA satellites used (0–255)")? };
    let hdop = opt_num(f[8], "GGA HDOP")?;
    let position = position(f[2], f[3], f[4], f[5])?;
    if quality > 0 && position.is_none() {
        return Err(malformed("GGA latitude and longitude for a fix with quality > 0", f[6]));
    }
    let alt_m = opt_num(f[9], "GGA altitude in metres")?;
    if crate::text::check_height(alt_m, "").is_err() {
        return Err(malformed("GGA altitude within -1000 … 10000 m", f[9]));
    }
    let geoid_sep_m = match f.get(11) {
        Some(s) if !s.is_empty() => Some(num(s, "GGA geoid separation in metres")?),
        _ => None,
    };
    Ok(Gga { tod_ms, quality, position, satellites, hdop, alt_m, geoid_sep_m })
}

fn rmc(f: &[&[u8]]) -> Result<Rmc, Problem> {
    if f.len() < 10 {
        return Err(malformed("an RMC sentence with at least 10 fields (through the date)", f[0]));
    }
    let tod_ms = time_of_day(f[1])?;
    let valid = match f[2] {
        b"A" => true,
        b"V" => false,
        other => return Err(malformed("RMC status A (valid) or V (void)", other)),
    };
    let position = position(f[3], f[4], f[5], f[6])?;
    if valid && position.is_none() {
        return Err(malformed("RMC latitude and longitude with status A", f[2]));
    }
    let speed_kn = opt_num(f[7], "RMC speed over ground in knots")?;
    let course_deg = opt_num(f[8], "RMC course over ground in degrees")?;
    let date = date(f[9])?;
    let mode = f.get(12).and_then(|m| m.first().copied()).unwrap_or(b'A');
    Ok(Rmc { tod_ms, valid, position, speed_kn, course_deg, date, mode })
}

fn vtg(f: &[&[u8]]) -> Result<Vtg, Problem> {
    if f.len() < 8 {
        return Err(malformed("a VTG sentence with at least 8 fields", f[0]));
    }
    let course_deg = opt_num(f[1], "VTG true course in degrees")?;
    let kmh = opt_num(f[7], "VTG speed in km/h")?;
    let kn = opt_num(f[5], "VTG speed in knots")?;
    let mut speed_mps = if kmh.is_nan() { kn * super::KNOT_MPS } else { kmh / 3.6 };
    if f.get(9).is_some_and(|m| m == b"N") {
        speed_mps = f64::NAN;
    }
    Ok(Vtg { course_deg, speed_mps })
}

fn gsa(f: &[&[u8]]) -> Result<Gsa, Problem> {
    if f.len() < 18 {
        return Err(malformed("a GSA sentence with at least 18 fields", f[0]));
    }
    let satellites = f[3..15].iter().filter(|s| !s.is_empty()).count() as u8;
    Ok(Gsa { hdop: opt_num(f[16], "GSA HDOP")?, satellites })
}

fn trim(mut s: &[u8]) -> &[u8] {
    while let [first, rest @ ..] = s {
        if is_space(*first) {
            s = rest;
        } else {
            break;
        }
    }
    while let [rest @ .., last] = s {
        if is_space(*last) {
            s = rest;
        } else {
            break;
        }
    }
    s
}

fn hex(b: u8) -> Option<u8> {
    (b as char).to_digit(16).map(|d| d as u8)
}

fn num(s: &[u8], what: &'static str) -> Result<f64, Problem> {
    match fast_float2::parse::<f64, _>(s) {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(malformed(what, s)),
    }
}

fn opt_num(s: &[u8], what: &'static str) -> Result<f64, Problem> {
    if s.is_empty() {
        Ok(f64::NAN)
    } else {
        num(s, what)
    }
}

fn small_int(s: &[u8], what: &'static str) -> Result<u8, Problem> {
    if s.is_empty() || s.len() > 3 || !s.iter().all(u8::is_ascii_digit) {
        return Err(malformed(what, s));
    }
    let v = s.iter().fold(0u32, |v, b| v * 10 + u32::from(b - b'0'));
    u8::try_from(v).map_err(|_| malformed(what, s))
}

fn digits2(s: &[u8]) -> Option<u32> {
    match s {
        [a, b] if a.is_ascii_digit() && b.is_ascii_digit() => {
            Some(u32::from(a - b'0') * 10 + u32::from(b - b'0'))
        }
        _ => None,
    }
}

/// `hhmmss` or `hhmmss.sss` to milliseconds of the UTC day.
fn time_of_day(s: &[u8]) -> Result<i64, Problem> {
    const WHAT: &str = "UTC time hhmmss.ss";
    if s.len() < 6 {
        return Err(malformed(WHAT, s));
    }
    let (h, m) = (digits2(&s[0..2]), digits2(&s[2..4]));
    let sec =
        if s[4..].iter().all(|b| b.is_ascii_digit() || *b == b'.') { num(&s[4..], WHAT).ok() } else { None };
    match (h, m, sec) {
        (Some(h), Some(m), Some(sec)) if h < 24 && m < 60 && (0.0..61.0).contains(&sec) => {
            Ok(i64::from(h * 3600 + m * 60) * 1000 + (sec * 1000.0).round() as i64)
        }
        _ => Err(malformed(WHAT, s)),
    }
}

/// `ddmmyy` (years 80–99 are 19xx, 00–79 are 20xx).
fn date(s: &[u8]) -> Result<(i32, u32, u32), Problem> {
    const WHAT: &str = "RMC date ddmmyy";
    if s.len() != 6 {
        return Err(malformed(WHAT, s));
    }
    match (digits2(&s[0..2]), digits2(&s[2..4]), digits2(&s[4..6])) {
        (Some(d), Some(m), Some(y)) => {
            let year = if y >= 80 { 1900 + y as i32 } else { 2000 + y as i32 };
            if crate::gpstime::valid_date(year, m, d) {
                Ok((year, m, d))
            } else {
                Err(malformed(WHAT, s))
            }
        }
        _ => Err(malformed(WHAT, s)),
    }
}

/// `ddmm.mmmm,N,dddmm.mmmm,E` to signed degrees; all four empty means "no position".
fn position(lat: &[u8], ns: &[u8], lon: &[u8], ew: &[u8]) -> Result<Option<(f64, f64)>, Problem> {
    if lat.is_empty() && lon.is_empty() {
        return Ok(None);
    }
    let lat = degrees_minutes(lat, 90.0, "latitude ddmm.mmmm (degrees ≤ 90, minutes < 60)")?;
    let lon = degrees_minutes(lon, 180.0, "longitude dddmm.mmmm (degrees ≤ 180, minutes < 60)")?;
    let lat = match ns {
        b"N" => lat,
        b"S" => -lat,
        other => return Err(malformed("hemisphere N or S", other)),
    };
    let lon = match ew {
        b"E" => lon,
        b"W" => -lon,
        other => return Err(malformed("hemisphere E or W", other)),
    };
    Ok(Some((lat, lon)))
}

fn degrees_minutes(s: &[u8], max_deg: f64, what: &'static str) -> Result<f64, Problem> {
    if s.first().is_some_and(|b| !b.is_ascii_digit()) {
        return Err(malformed(what, s));
    }
    let v = num(s, what)?;
    let deg = (v / 100.0).floor();
    let min = v - deg * 100.0;
    let out = deg + min / 60.0;
    if min >= 60.0 || out > max_deg {
        return Err(malformed(what, s));
    }
    Ok(out)
}
