//! Shared machinery of the ASCII parsers: a line iterator over the whole file in
//! memory (BOM, CRLF, `#` comments), whitespace field splitting and number parsing on
//! byte slices, and the strict/lenient error policy. Nothing here allocates per line;
//! strings are built only when a problem is reported.

use std::borrow::Cow;
use std::path::Path;
use trasse_core::error::{Error, Location, Result};
use trasse_core::registry::{ImportOptions, ImportReport};

/// How many problem messages a parse keeps (the counts are always complete).
const MAX_PROBLEMS: usize = 20;

/// What a parse noticed besides the records (all counts are of skipped input).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct ParseStats {
    /// Records delivered.
    pub records: u64,
    /// Malformed lines or records skipped (lenient mode), bad NMEA checksums included.
    pub bad_lines: u64,
    /// NMEA sentences with a wrong checksum (always skipped; also in `bad_lines`).
    pub bad_checksums: u64,
    /// Records whose time equals the previous one (skipped in lenient mode).
    pub duplicate_times: u64,
    /// Records whose time is before the previous one (skipped in lenient mode).
    pub backward_times: u64,
    /// Well-formed input the format allows but this reader does not use (e.g. NMEA GSV).
    pub ignored: u64,
    /// The first few problems, `file:line: why`.
    pub problems: Vec<String>,
}

impl ParseStats {
    /// The report of the [`trasse_core::registry::Importer`] trait: every skipped line.
    pub fn to_report(&self) -> ImportReport {
        ImportReport {
            bad_lines: self.bad_lines + self.duplicate_times + self.backward_times,
            problems: self.problems.clone(),
        }
    }

    pub(crate) fn note(&mut self, problem: String) {
        if self.problems.len() < MAX_PROBLEMS {
            self.problems.push(problem);
        }
    }
}

/// Why one line could not be used: what was expected and what was there.
#[derive(Debug)]
pub(crate) struct Bad {
    pub expected: Cow<'static, str>,
    pub found: Option<String>,
}

impl Bad {
    /// `expected`, found `token` (shortened).
    pub fn new(expected: impl Into<Cow<'static, str>>, found: Option<&[u8]>) -> Self {
        Bad { expected: expected.into(), found: found.map(show) }
    }
}

/// A token as text for an error message: lossy UTF-8, at most 40 characters.
pub(crate) fn show(token: &[u8]) -> String {
    let s = String::from_utf8_lossy(token);
    let mut out: String = s.chars().take(40).collect();
    if s.chars().count() > 40 {
        out.push('…');
    }
    if out.is_empty() {
        out.push_str("nothing");
    }
    out
}

/// The strict/lenient policy of one file's parse.
pub(crate) struct Ctx<'p> {
    pub path: &'p Path,
    pub lenient: bool,
    pub stats: ParseStats,
}

impl<'p> Ctx<'p> {
    pub fn new(path: &'p Path, options: &ImportOptions) -> Self {
        Ctx { path, lenient: options.lenient, stats: ParseStats::default() }
    }

    /// Location of a line starting at `offset`.
    pub fn at(&self, line: u64, offset: usize) -> Location {
        Location { path: Some(self.path.to_path_buf()), line: Some(line), byte_offset: Some(offset as u64) }
    }

    /// A malformed line: an error in strict mode, counted (caller skips it) in lenient mode.
    pub fn bad(&mut self, line: u64, offset: usize, bad: Bad) -> Result<()> {
        let err = Error::parse(self.at(line, offset), bad.expected, bad.found);
        if self.lenient {
            self.stats.bad_lines += 1;
            self.stats.note(err.to_string());
            Ok(())
        } else {
            Err(err)
        }
    }

    /// Checks that `t` comes strictly after `prev`. `Ok(true)`: use the record;
    /// `Ok(false)`: lenient mode, skip it (counted); `Err`: strict mode.
    pub fn time_order(&mut self, prev: Option<f64>, t: f64, line: u64, offset: usize) -> Result<bool> {
        let Some(p) = prev else { return Ok(true) };
        if t > p {
            return Ok(true);
        }
        let what = if t == p { "duplicated" } else { "backward" };
        let err = Error::parse(
            self.at(line, offset),
            format!("a time after the previous record's {p}"),
            Some(format!("{t} ({what} time)")),
        );
        if !self.lenient {
            return Err(err);
        }
        if t == p {
            self.stats.duplicate_times += 1;
        } else {
            self.stats.backward_times += 1;
        }
        self.stats.note(err.to_string());
        Ok(false)
    }

    /// Error for a file without a single usable record.
    pub fn empty(&self, what: &str) -> Error {
        let why = if self.stats.bad_lines + self.stats.duplicate_times + self.stats.backward_times > 0 {
            " (every line was skipped as bad)"
        } else {
            ""
        };
        Error::parse(Location::file(self.path), format!("at least one {what}{why}"), Some("none".into()))
    }

    /// Finishes a parse: an error if nothing was read, else the records and stats.
    pub fn finish<T>(mut self, records: Vec<T>, what: &str) -> Result<(Vec<T>, ParseStats)> {
        if records.is_empty() {
            return Err(self.empty(what));
        }
        self.stats.records = records.len() as u64;
        Ok((records, self.stats))
    }
}

/// The loop of every one-record-per-line format: skips comments, parses each line
/// with `parse`, requires strictly increasing `time_of` the records, and applies the
/// strict/lenient policy. `bytes_per_record` sizes the output up front; `what` names
/// a record in the "at least one …" error of an empty file.
pub(crate) fn parse_lines<T>(
    data: &[u8],
    path: &Path,
    options: &ImportOptions,
    bytes_per_record: usize,
    what: &str,
    parse: impl Fn(&[u8]) -> std::result::Result<T, Bad>,
    time_of: impl Fn(&T) -> f64,
) -> Result<(Vec<T>, ParseStats)> {
    let mut ctx = Ctx::new(path, options);
    let mut out = Vec::with_capacity(data.len() / bytes_per_record.max(1) + 1);
    let mut prev = f64::NEG_INFINITY;
    for (line_no, offset, line) in Lines::new(data) {
        if is_comment(line) {
            continue;
        }
        let rec = match parse(line) {
            Ok(r) => r,
            Err(bad) => {
                ctx.bad(line_no, offset, bad)?;
                continue;
            }
        };
        let t = time_of(&rec);
        if t <= prev && !ctx.time_order(Some(prev), t, line_no, offset)? {
            continue;
        }
        prev = t;
        out.push(rec);
    }
    ctx.finish(out, what)
}

/// Lines of a text file: `(line_number (1-based), byte_offset, content)` with the
/// UTF-8 BOM, the line ending (`\n`, `\r\n`) removed. Comments and blank lines are
/// returned too; test them with [`is_comment`].
pub(crate) struct Lines<'a> {
    data: &'a [u8],
    pos: usize,
    line: u64,
}

impl<'a> Lines<'a> {
    pub fn new(data: &'a [u8]) -> Self {
        let pos = if data.starts_with(b"\xEF\xBB\xBF") { 3 } else { 0 };
        Lines { data, pos, line: 0 }
    }
}

impl<'a> Iterator for Lines<'a> {
    type Item = (u64, usize, &'a [u8]);
    #[inline]
    fn next(&mut self) -> Option<Self::Item> {
        if self.pos >= self.data.len() {
            return None;
        }
        let start = self.pos;
        let rest = &self.data[start..];
        let (mut line, next) = match memchr::memchr(b'\n', rest) {
            Some(i) => (&rest[..i], start + i + 1),
            None => (rest, self.data.len()),
        };
        if let [head @ .., b'\r'] = line {
            line = head;
        }
        self.pos = next;
        self.line += 1;
        Some((self.line, start, line))
    }
}

/// A blank line or a `#` comment (the spec's comment rule for every ASCII format).
#[inline]
pub(crate) fn is_comment(line: &[u8]) -> bool {
    match line.iter().find(|b| !is_space(**b)) {
        None => true,
        Some(b) => *b == b'#',
    }
}

#[inline]
pub(crate) fn is_space(b: u8) -> bool {
    b == b' ' || b == b'\t' || b == b'\r' || b == 0x0b || b == 0x0c
}

/// Whitespace-separated fields of one line.
pub(crate) struct Fields<'a> {
    line: &'a [u8],
    pos: usize,
}

impl<'a> Fields<'a> {
    #[inline]
    pub fn new(line: &'a [u8]) -> Self {
        Fields { line, pos: 0 }
    }
}

impl<'a> Iterator for Fields<'a> {
    type Item = &'a [u8];
    #[inline]
    fn next(&mut self) -> Option<&'a [u8]> {
        let l = self.line;
        let mut i = self.pos;
        while i < l.len() && is_space(l[i]) {
            i += 1;
        }
        if i >= l.len() {
            self.pos = i;
            return None;
        }
        let start = i;
        while i < l.len() && !is_space(l[i]) {
            i += 1;
        }
        self.pos = i;
        Some(&l[start..i])
    }
}

/// Splits a line into exactly `N` whitespace-separated fields, or says how many there were.
#[inline]
pub(crate) fn split_exact<const N: usize>(line: &[u8]) -> std::result::Result<[&[u8]; N], Bad> {
    let mut out: [&[u8]; N] = [&[]; N];
    let mut n = 0usize;
    for f in Fields::new(line) {
        if n < N {
            out[n] = f;
        }
        n += 1;
    }
    if n == N {
        Ok(out)
    } else {
        Err(Bad { expected: format!("{N} whitespace-separated columns").into(), found: Some(format!("{n}")) })
    }
}

/// A finite decimal number (NaN, infinities and overflowing exponents are refused).
#[inline]
pub(crate) fn f64_field(tok: &[u8], what: &'static str) -> std::result::Result<f64, Bad> {
    match fast_float2::parse::<f64, _>(tok) {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(Bad::new(what, Some(tok))),
    }
}

/// Largest GPS time of week read, s: two weeks, for a drive whose logger counts on past
/// the week's end instead of wrapping. 1e308 is finite but no time (it made the export
/// fail after four files were written).
pub const MAX_GPS_TIME_S: f64 = 1_209_600.0;

/// Largest |PC time| read, s: seconds since 1970 run to 1e10 in the year 2286.
pub const MAX_PC_TIME_S: f64 = 1e10;

/// Heights read, m: the Dead Sea shore to above any road (and GNSS noise around it).
pub const HEIGHT_RANGE_M: (f64, f64) = (-1_000.0, 10_000.0);

/// A GPS time of week, `0 ≤ t ≤` [`MAX_GPS_TIME_S`] (`what` names the column).
pub(crate) fn gps_time_field(tok: &[u8], what: &'static str) -> std::result::Result<f64, Bad> {
    let v = f64_field(tok, what)?;
    if (0.0..=MAX_GPS_TIME_S).contains(&v) {
        Ok(v)
    } else {
        Err(Bad::new(format!("{what} within 0 … {MAX_GPS_TIME_S} s"), Some(tok)))
    }
}

/// A PC clock time, `|t| ≤` [`MAX_PC_TIME_S`].
pub(crate) fn check_pc_time(v: f64, tok: &[u8], what: &'static str) -> std::result::Result<f64, Bad> {
    if v.abs() <= MAX_PC_TIME_S {
        Ok(v)
    } else {
        Err(Bad::new(format!("{what} within ±{MAX_PC_TIME_S} s"), Some(tok)))
    }
}

/// `Ok` for a height within [`HEIGHT_RANGE_M`] (or NaN: not given).
pub(crate) fn check_height(v: f64, what: &str) -> std::result::Result<f64, String> {
    let (lo, hi) = HEIGHT_RANGE_M;
    if v.is_nan() || (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err(format!("{what} within {lo} … {hi} m"))
    }
}

/// Exactly `N` whitespace-separated finite numbers, parsed in one pass over the line
/// (the hot path of the ASCII IMU reader); `what[k]` names column `k` in errors.
#[inline]
pub(crate) fn floats<const N: usize>(
    line: &[u8],
    what: &[&'static str; N],
) -> std::result::Result<[f64; N], Bad> {
    let mut out = [0.0; N];
    let n = line.len();
    let mut i = 0;
    for (k, slot) in out.iter_mut().enumerate() {
        while i < n && is_space(line[i]) {
            i += 1;
        }
        if i >= n {
            return Err(column_count::<N>(line));
        }
        match fast_float2::parse_partial::<f64, _>(&line[i..]) {
            Ok((v, used)) if v.is_finite() && (i + used == n || is_space(line[i + used])) => {
                *slot = v;
                i += used;
            }
            _ => {
                let mut end = i;
                while end < n && !is_space(line[end]) {
                    end += 1;
                }
                return Err(Bad::new(what[k], Some(&line[i..end])));
            }
        }
    }
    while i < n && is_space(line[i]) {
        i += 1;
    }
    if i < n {
        return Err(column_count::<N>(line));
    }
    Ok(out)
}

#[cold]
fn column_count<const N: usize>(line: &[u8]) -> Bad {
    Bad {
        expected: format!("{N} whitespace-separated columns").into(),
        found: Some(Fields::new(line).count().to_string()),
    }
}

/// An unsigned decimal integer without sign or fraction.
#[inline]
pub(crate) fn u64_field(tok: &[u8], what: &'static str) -> std::result::Result<u64, Bad> {
    if tok.is_empty() || tok.len() > 19 {
        return Err(Bad::new(what, Some(tok)));
    }
    let mut v = 0u64;
    for &b in tok {
        if !b.is_ascii_digit() {
            return Err(Bad::new(what, Some(tok)));
        }
        v = v * 10 + u64::from(b - b'0');
    }
    Ok(v)
}

/// The whole log file in memory: a regular file within the log size limit
/// ([`trasse_core::input`]); errors name the file.
pub(crate) fn read_file(path: &Path) -> Result<Vec<u8>> {
    trasse_core::input::read_input(path, trasse_core::input::InputKind::Log)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_strip_bom_and_crlf_and_count_from_one() {
        let data = b"\xEF\xBB\xBFa b\r\n# c\r\n\r\nlast";
        let v: Vec<_> = Lines::new(data).collect();
        assert_eq!(v.len(), 4);
        assert_eq!(v[0], (1, 3, &b"a b"[..]));
        assert!(is_comment(v[1].2) && is_comment(v[2].2) && !is_comment(v[3].2));
        assert_eq!(v[3], (4, 15, &b"last"[..]));
    }

    #[test]
    fn numbers_refuse_nan_inf_and_junk() {
        assert_eq!(f64_field(b"-9.89282", "x").unwrap(), -9.89282);
        for bad in [&b"nan"[..], b"NaN", b"inf", b"1e400", b"1.2.3", b"", b"1,5"] {
            assert!(f64_field(bad, "x").is_err(), "{}", show(bad));
        }
        assert_eq!(u64_field(b"65535", "c").unwrap(), 65535);
        for bad in [&b"-1"[..], b"1.0", b"99999999999999999999", b"+3"] {
            assert!(u64_field(bad, "c").is_err());
        }
    }

    #[test]
    fn split_exact_reports_the_column_count() {
        assert_eq!(split_exact::<3>(b" 1\t2  3 ").unwrap(), [&b"1"[..], b"2", b"3"]);
        let e = split_exact::<3>(b"1 2 3 4").unwrap_err();
        assert_eq!(e.found.as_deref(), Some("4"));
    }
}
