use super::*;

/// A sentence with its correct checksum.
fn s(body: &str) -> String {
    let cs = body.bytes().fold(0u8, |x, b| x ^ b);
    format!("${body}*{cs:02X}\n")
}

fn parse(text: &str, lenient: bool) -> Result<(NmeaLog, ParseStats)> {
    parse_nmea(text.as_bytes(), Path::new("GPS1.NMEA"), &ImportOptions { lenient })
}

#[test]
fn one_epoch_from_all_four_sentences() {
    let text = [
        s("GPRMC,120000.00,A,4846.8000,N,00910.8000,E,19.438,90.0,221106,,,A"),
        s("GPVTG,90.0,T,,M,19.438,N,36.000,K,A"),
        s("GPGGA,120000.00,4846.8000,N,00910.8000,E,1,08,1.2,250.0,M,48.0,M,,"),
        s("GPGSA,A,3,01,02,03,04,05,06,07,,,,,,2.0,1.1,1.6"),
        s("GBGSV,1,1,01,01,45,090,40"),
        s("PUBX,00,120000.00"),
    ]
    .concat();
    let (log, st) = parse(&text, false).unwrap();
    assert_eq!(log.gps_week, 1402);
    assert_eq!(st.ignored, 2);
    let f = log.fixes[0];
    // 2006-11-22 is Wednesday of week 1402: 3 days + 12 h + 14 leap seconds.
    assert_eq!(f.time_s, 3.0 * 86_400.0 + 43_200.0 + 14.0);
    assert_eq!(f.quality, FixQuality::Autonomous);
    assert!((f.lat_deg - 48.78).abs() < 1e-12 && (f.lon_deg - 9.18).abs() < 1e-12);
    assert_eq!((f.height_m, f.hdop, f.satellites), (298.0, 1.2, 8));
    assert!((f.speed_mps - 19.438 * 1852.0 / 3600.0).abs() < 1e-12);
    assert_eq!(f.course_deg, 90.0);
}

#[test]
fn an_altitude_without_separation_stays_above_the_receivers_geoid() {
    let text = [
        s("GPRMC,120000.00,A,4846.8000,N,00910.8000,E,19.438,90.0,221106,,,A"),
        s("GPGGA,120000.00,4846.8000,N,00910.8000,E,1,08,1.2,250.0,M,,M,,"),
    ]
    .concat();
    let (log, _) = parse(&text, false).unwrap();
    // Height − separation is what georeferencing makes of it: the GGA altitude itself,
    // not that altitude less an EGM96 N of 48 m.
    let f = log.fixes[0];
    assert_eq!((f.height_m, f.geoid_separation_m), (250.0, 0.0));
}

#[test]
fn no_fix_epochs_are_gaps_not_positions() {
    let text = [
        s("GNRMC,120000.0,V,,,,,,,221106,,,N"),
        s("GNGGA,120000.0,,,,,0,00,99.9,,,,,,"),
        s("GNRMC,120001.0,A,4846.8,N,00910.8,E,0.0,,221106,,,D"),
        s("GNGGA,120001.0,4846.8,N,00910.8,E,2,05,1.5,250.0,M,,M,,"),
        // Quality 0 with a stale position: still no position.
        s("GNGGA,120002.0,4846.8,N,00910.8,E,0,05,1.5,250.0,M,,M,,"),
    ]
    .concat();
    let (log, _) = parse(&text, false).unwrap();
    assert_eq!(log.fixes.len(), 3);
    assert_eq!(log.fixes[0].quality, FixQuality::NoFix);
    assert!(log.fixes[0].lat_deg.is_nan() && log.fixes[0].speed_mps.is_nan());
    assert_eq!(log.fixes[1].quality, FixQuality::Differential);
    assert_eq!(log.fixes[1].height_m, 250.0); // no geoid separation given
    assert!(log.fixes[2].lat_deg.is_nan() && log.fixes[2].quality == FixQuality::NoFix);
}

#[test]
fn midnight_rollover_uses_each_date_leap_seconds() {
    // 2016-12-31 23:59:59 UTC (GPS−UTC 17) then 2017-01-01 00:00:00 (18): 2 GPS seconds apart,
    // and both fall into GPS week 1930 (the first one already after its Sunday midnight).
    let text = [
        s("GPRMC,235959.0,A,4846.8,N,00910.8,E,10.0,0.0,311216,,,A"),
        s("GPGGA,235959.0,4846.8,N,00910.8,E,1,08,1.0,250.0,M,48.0,M,,"),
        s("GPGGA,000000.0,4846.8,N,00910.8,E,1,08,1.0,250.0,M,48.0,M,,"),
        s("GPRMC,000000.0,A,4846.8,N,00910.8,E,10.0,0.0,010117,,,A"),
    ]
    .concat();
    let (log, _) = parse(&text, false).unwrap();
    assert_eq!(log.gps_week, 1930);
    assert_eq!(log.fixes[0].time_s, 16.0);
    assert_eq!(log.fixes[1].time_s, 18.0);
}

#[test]
fn bad_checksum_is_skipped_and_counted_even_when_strict() {
    let good = s("GPRMC,120000.00,A,4846.8,N,00910.8,E,1.0,0.0,221106,,,A");
    let mut bad = s("GPGGA,120001.00,4846.8,N,00910.8,E,1,08,1.0,250.0,M,48.0,M,,");
    bad.replace_range(bad.len() - 3..bad.len() - 1, "00");
    let (log, st) = parse(&(good + &bad), false).unwrap();
    assert_eq!((log.fixes.len(), st.bad_checksums, st.bad_lines), (1, 1, 1));
    assert!(
        st.problems[0].contains("GPS1.NMEA:2") && st.problems[0].contains("checksum"),
        "{:?}",
        st.problems
    );
}

#[test]
fn malformed_sentences_and_backward_time_are_errors_naming_the_line() {
    let rmc = s("GPRMC,120000.00,A,4846.8,N,00910.8,E,1.0,0.0,221106,,,A");
    let e = parse(&(rmc.clone() + &s("GPGGA,120001.00,4846.8,X,00910.8,E,1,08,1.0,250.0,M,48.0,M,,")), false)
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("GPS1.NMEA:2") && e.contains("hemisphere N or S, found X"), "{e}");
    let e = parse(&(rmc.clone() + &s("GPGGA,115959.00,4846.8,N,00910.8,E,1,08,1.0,250.0,M,,M,,")), false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("backward"), "{e}");
    let e = parse(&(rmc.clone() + "GPGGA,no dollar\n"), false).unwrap_err().to_string();
    assert!(e.contains("starting with `$`"), "{e}");
    let e = parse(&s("GPGGA,120000.00,4846.8,N,00910.8,E,1,08,1.0,250.0,M,,M,,"), false).unwrap_err();
    assert!(e.to_string().contains("RMC sentence"), "{e}");
    let e = parse(&s("GPRMC,120000.00,A,4846.8,N,00910.8,E,1.0,0.0,310206,,,A"), false).unwrap_err();
    assert!(e.to_string().contains("RMC date ddmmyy, found 310206"), "{e}");
    assert!(parse("", false).unwrap_err().to_string().contains("at least one GGA or RMC"));
    let (log, st) = parse(&(rmc + "garbage\n"), true).unwrap();
    assert_eq!((log.fixes.len(), st.bad_lines), (1, 1));
}
