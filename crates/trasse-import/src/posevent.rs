//! Applanix event file `POSEVENT*.TXT` (see `formats/posevent.md`): a header line
//! `Time_1 Event_1 Time_2 Event_2`, then 4 columns per record, GPS time and running
//! event number of channel 1 and of channel 2; `- -` marks a channel with no more events.

use crate::discover::pattern_matches;
use crate::text::{is_comment, read_file, split_exact, u64_field, Bad, Ctx, Lines, ParseStats};
use std::path::Path;
use trasse_core::error::Result;
use trasse_core::registry::{ImportOptions, ImportReport, Imported, Importer};
use trasse_core::stream::{PosEvent, PosEvents};

/// Parses a `POSEVENT*.TXT` file held in memory (`path` names it in errors). The
/// header line is recognised and may be missing.
pub fn parse_posevent(data: &[u8], path: &Path, options: &ImportOptions) -> Result<(PosEvents, ParseStats)> {
    let mut ctx = Ctx::new(path, options);
    let mut ev = PosEvents::default();
    // Per channel: whether it ended (`- -`) and on which line.
    let mut ended: [Option<u64>; 2] = [None, None];
    let mut records = 0u64;
    let mut first = true;
    for (line_no, offset, line) in Lines::new(data) {
        if is_comment(line) {
            continue;
        }
        if std::mem::take(&mut first) && is_header(line) {
            continue;
        }
        let chans = match parse_line(line) {
            Ok(c) => c,
            Err(bad) => {
                ctx.bad(line_no, offset, bad)?;
                continue;
            }
        };
        let mut keep = true;
        for (c, value) in chans.iter().enumerate() {
            let list = if c == 0 { &ev.channel_1 } else { &ev.channel_2 };
            match value {
                None => {}
                Some(e) => {
                    if let Some(end_line) = ended[c] {
                        let bad = Bad {
                            expected: format!("`- -` in channel {} (it ended on line {end_line})", c + 1)
                                .into(),
                            found: Some(format!("time {} event {}", e.time_s, e.number)),
                        };
                        ctx.bad(line_no, offset, bad)?;
                        keep = false;
                        break;
                    }
                    let last = list.last();
                    if !ctx.time_order(last.map(|l| l.time_s), e.time_s, line_no, offset)? {
                        keep = false;
                        break;
                    }
                    if let Some(l) = last.filter(|l| e.number <= l.number) {
                        let bad = Bad {
                            expected: format!("channel {} event number above {}", c + 1, l.number).into(),
                            found: Some(e.number.to_string()),
                        };
                        ctx.bad(line_no, offset, bad)?;
                        keep = false;
                        break;
                    }
                }
            }
        }
        if !keep {
            continue;
        }
        for (c, value) in chans.into_iter().enumerate() {
            match value {
                Some(e) if c == 0 => ev.channel_1.push(e),
                Some(e) => ev.channel_2.push(e),
                None => {
                    ended[c].get_or_insert(line_no);
                }
            }
        }
        records += 1;
    }
    if records == 0 {
        return Err(ctx.empty("event record (4 columns: Time_1 Event_1 Time_2 Event_2)"));
    }
    let mut stats = ctx.stats;
    stats.records = records;
    Ok((ev, stats))
}

fn is_header(line: &[u8]) -> bool {
    let mut f = crate::text::Fields::new(line);
    f.next().is_some_and(|t| t.eq_ignore_ascii_case(b"time_1"))
}

fn parse_line(line: &[u8]) -> std::result::Result<[Option<PosEvent>; 2], Bad> {
    let f = split_exact::<4>(line)?;
    let mut out = [None, None];
    for c in 0..2 {
        let (t, n) = (f[2 * c], f[2 * c + 1]);
        out[c] = match (t, n) {
            (b"-", b"-") => None,
            (b"-", _) | (_, b"-") => {
                return Err(Bad::new(
                    "either `- -` or a time and an event number for the channel",
                    Some(if t == b"-" { n } else { t }),
                ))
            }
            _ => {
                let time_s = crate::text::gps_time_field(t, "event GPS time of week in seconds")?;
                let number = u64_field(n, "running event number, an integer from 1")?;
                if number == 0 {
                    return Err(Bad::new("running event number, an integer from 1", Some(n)));
                }
                Some(PosEvent { time_s, number })
            }
        };
    }
    if out.iter().all(Option::is_none) {
        return Err(Bad::new("a time and event number in at least one channel", Some(line)));
    }
    Ok(out)
}

/// The `POSEVENT*.TXT` importer.
pub struct PosEventImporter;

impl Importer for PosEventImporter {
    fn name(&self) -> &'static str {
        "posevent"
    }
    fn description(&self) -> &'static str {
        "Applanix event file POSEVENT*.TXT (two channels, GPS time + event number)"
    }
    fn matches(&self, file_name: &str) -> bool {
        pattern_matches(file_name, "posevent", ".txt")
    }
    fn import(&self, path: &Path, options: &ImportOptions) -> Result<(Imported, ImportReport)> {
        let data = read_file(path)?;
        let (ev, stats) = parse_posevent(&data, path, options)?;
        Ok((Imported::PosEvents(ev), stats.to_report()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<(PosEvents, ParseStats)> {
        parse_posevent(text.as_bytes(), Path::new("POSEVENT1.TXT"), &Default::default())
    }

    #[test]
    fn both_channels_and_an_ended_one() {
        let (ev, s) =
            parse("Time_1 Event_1 Time_2 Event_2\n100.5 1 100.7 1\n101.5 2 - -\n102.5 3 - -\n").unwrap();
        assert_eq!(s.records, 3);
        assert_eq!(ev.channel_1.len(), 3);
        assert_eq!(ev.channel_2, vec![PosEvent { time_s: 100.7, number: 1 }]);
        assert_eq!(ev.channel_1[2], PosEvent { time_s: 102.5, number: 3 });
    }

    #[test]
    fn resumed_channel_half_dash_and_number_order_are_errors() {
        let e = parse("Time_1 Event_1 Time_2 Event_2\n1 1 - -\n2 2 3 1\n").unwrap_err().to_string();
        assert!(e.contains(":3 ") && e.contains("ended on line 2"), "{e}");
        assert!(parse("1 1 - 5\n").unwrap_err().to_string().contains("either `- -`"));
        assert!(parse("1 2 - -\n2 2 - -\n").unwrap_err().to_string().contains("event number above 2"));
        assert!(parse("- - - -\n").is_err());
        assert!(parse("Time_1 Event_1 Time_2 Event_2\n").unwrap_err().to_string().contains("at least one"));
    }
}
