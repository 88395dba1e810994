//! Shared rules of the fixed-size little-endian record formats (INTDAQ `.BIN`, SBET):
//! a file that is not a whole number of records is reported with the byte offset of
//! the partial record, bad records with their own offset.

use crate::text::ParseStats;
use std::io::Read as _;
use std::path::Path;
use trasse_core::error::{Error, Location, Result};

/// Bytes read at a time when a fixed-record log is streamed from its file: small enough
/// to stay in the CPU cache. Reading a 24 MB SBET into one buffer made the kernel fault
/// in and zero 24 MB of fresh pages, which cost more than parsing it.
const STREAM_BYTES: usize = 1 << 20;

/// The records of a file held in memory (`path` names it in errors), parsed by
/// `parse(records, byte offset of the first, stats, out)`.
pub(crate) fn records_in_memory<T>(
    data: &[u8],
    path: &Path,
    record_bytes: usize,
    lenient: bool,
    mut parse: impl FnMut(&[u8], usize, &mut ParseStats, &mut Vec<T>) -> Result<()>,
) -> Result<(Vec<T>, ParseStats)> {
    let mut stats = ParseStats::default();
    let n = whole_records(data.len(), record_bytes, path, lenient, &mut stats)?;
    let mut out = Vec::with_capacity(n);
    parse(&data[..n * record_bytes], 0, &mut stats, &mut out)?;
    Ok((out, stats))
}

/// The records of the file at `path`, parsed by `parse` in consecutive cache-sized
/// runs of whole records ([`STREAM_BYTES`]) instead of from one buffer of the file's
/// size; its length is checked as [`whole_records`] does. A file that shrinks while it
/// is read is an I/O error.
pub(crate) fn records_of_file<T>(
    path: &Path,
    record_bytes: usize,
    lenient: bool,
    mut parse: impl FnMut(&[u8], usize, &mut ParseStats, &mut Vec<T>) -> Result<()>,
) -> Result<(Vec<T>, ParseStats)> {
    let mut stats = ParseStats::default();
    let (mut f, len) = trasse_core::input::open_input(path, trasse_core::input::InputKind::Log)?;
    let len = usize::try_from(len).map_err(|_| Error::io(path, std::io::Error::other("file too large")))?;
    let n = whole_records(len, record_bytes, path, lenient, &mut stats)?;
    let total = n * record_bytes;
    let per = (STREAM_BYTES / record_bytes).max(1) * record_bytes;
    let mut buf = vec![0u8; per.min(total)];
    let mut out = Vec::with_capacity(n);
    let mut done = 0;
    while done < total {
        let k = per.min(total - done);
        f.read_exact(&mut buf[..k]).map_err(|e| Error::io(path, e))?;
        parse(&buf[..k], done, &mut stats, &mut out)?;
        done += k;
    }
    Ok((out, stats))
}

/// The number of whole records in `len` bytes. A trailing partial record is an error
/// naming its byte offset; in lenient mode it is skipped and counted instead.
pub(crate) fn whole_records(
    len: usize,
    record_bytes: usize,
    path: &Path,
    lenient: bool,
    stats: &mut ParseStats,
) -> Result<usize> {
    let whole = len / record_bytes;
    let rest = len % record_bytes;
    if rest != 0 {
        let err = Error::parse(
            Location::byte(path, (whole * record_bytes) as u64),
            format!(
                "a whole {record_bytes}-byte record (file size {len} is not a multiple of {record_bytes})"
            ),
            Some(format!("{rest} trailing bytes")),
        );
        if !lenient {
            return Err(err);
        }
        stats.bad_lines += 1;
        stats.note(err.to_string());
    }
    if whole == 0 {
        return Err(Error::parse(
            Location::file(path),
            format!("at least one {record_bytes}-byte record"),
            Some(format!("{len} bytes")),
        ));
    }
    Ok(whole)
}

/// A bad record at `offset`: an error, or skipped and counted when lenient.
#[cold]
pub(crate) fn bad_record(
    path: &Path,
    offset: usize,
    expected: String,
    found: String,
    lenient: bool,
    stats: &mut ParseStats,
) -> Result<()> {
    let err = Error::parse(Location::byte(path, offset as u64), expected, Some(found));
    if !lenient {
        return Err(err);
    }
    stats.note(err.to_string());
    Ok(())
}

/// Whether a record's time `t` comes strictly after `prev`: `Ok(false)` skips it
/// (lenient, counted as duplicated or backward), an error in strict mode.
#[inline]
pub(crate) fn time_order(
    prev: f64,
    t: f64,
    path: &Path,
    offset: usize,
    lenient: bool,
    stats: &mut ParseStats,
) -> Result<bool> {
    if t > prev {
        return Ok(true);
    }
    let what = if t == prev { "duplicated" } else { "backward" };
    let expected = format!("a time after the previous record's {prev}");
    bad_record(path, offset, expected, format!("{t} ({what} time)"), lenient, stats)?;
    if t == prev {
        stats.duplicate_times += 1;
    } else {
        stats.backward_times += 1;
    }
    Ok(false)
}

#[inline(always)]
pub(crate) fn f64_at(r: &[u8], at: usize) -> f64 {
    let mut b = [0u8; 8];
    b.copy_from_slice(&r[at..at + 8]);
    f64::from_le_bytes(b)
}
