//! `trasse simulate` end to end: the thesis track's drive checked file by file against
//! drive-formats.md with small parsers written here (independent of trasse-sim).

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

fn trasse(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_trasse")).args(args).output().expect("trasse runs")
}

fn repo(path: &str) -> String {
    format!("{}/../../{path}", env!("CARGO_MANIFEST_DIR"))
}

/// `d+.dddddd` with exactly `decimals` decimals (optionally signed).
fn is_fixed(s: &str, decimals: usize, signed: bool) -> bool {
    let s = if signed { s.strip_prefix('-').unwrap_or(s) } else { s };
    let Some((int, frac)) = s.split_once('.') else { return false };
    !int.is_empty()
        && int.bytes().all(|b| b.is_ascii_digit())
        && frac.len() == decimals
        && frac.bytes().all(|b| b.is_ascii_digit())
}

fn is_uint(s: &str) -> bool {
    !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit())
}

/// `[section] key = value` lines of a simple TOML file (comments and blanks skipped).
fn toml_keys(text: &str) -> BTreeMap<String, String> {
    let mut section = String::new();
    let mut out = BTreeMap::new();
    for l in text.lines().map(str::trim).filter(|l| !l.is_empty() && !l.starts_with('#')) {
        if let Some(s) = l.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
            section = s.to_string();
        } else {
            let (k, v) = l.split_once('=').expect("key = value");
            let v = v.split(" #").next().unwrap().trim();
            assert!(out.insert(format!("{section}.{}", k.trim()), v.to_string()).is_none(), "duplicate {l}");
        }
    }
    out
}

fn check_auto(text: &str) -> usize {
    let mut last = f64::MIN;
    let mut n = 0;
    for (i, l) in text.lines().enumerate() {
        let f: Vec<&str> = l.split_whitespace().collect();
        assert_eq!(f.len(), 7, "AUTO line {}: {l}", i + 1);
        assert!(is_fixed(f[0], 6, false), "gps_time with 6 decimals: {l}");
        let t: f64 = f[0].parse().unwrap();
        assert!(t > last && (0.0..604800.0).contains(&t), "time order: {l}");
        last = t;
        for c in &f[1..5] {
            assert!(is_uint(c) && c.parse::<u32>().unwrap() < 65536, "counter: {l}");
        }
        assert_eq!((f[5], f[6]), ("0.00", "1"), "{l}");
        n += 1;
    }
    n
}

fn check_time_raw(text: &str) -> usize {
    let mut prev_gps = None;
    for l in text.lines() {
        let f: Vec<&str> = l.split_whitespace().collect();
        assert_eq!(f.len(), 12, "TIME.RAW: {l}");
        assert!(is_fixed(f[0], 6, false) && is_fixed(f[9], 6, true), "{l}");
        assert!(is_uint(f[1]) && is_uint(f[2]) && is_uint(f[3]) && f[3].len() == 5, "{l}");
        let weekday: u32 = f[4].parse().unwrap();
        let gps: u64 = f[5].parse().unwrap();
        assert_eq!(u64::from(weekday), gps / 86400);
        if let Some(p) = prev_gps {
            assert_eq!(gps, p + 1, "1 Hz");
        }
        prev_gps = Some(gps);
        assert!(f[6..9].iter().all(|x| x.len() == 2 && is_uint(x)));
        let hms: u64 = f[6].parse::<u64>().unwrap() * 3600
            + f[7].parse::<u64>().unwrap() * 60
            + f[8].parse::<u64>().unwrap();
        assert_eq!(hms, (gps - 18) % 86400, "UTC = GPS − 18 s");
        let (pc, diff): (f64, f64) = (f[0].parse().unwrap(), f[9].parse().unwrap());
        assert!((gps as f64 - pc - diff).abs() < 2e-6);
        assert!(is_uint(f[10]) && is_uint(f[11]));
    }
    text.lines().count()
}

fn check_motion(text: &str) -> Vec<u64> {
    let mut centi = Vec::new();
    for (i, l) in text.lines().enumerate() {
        let f: Vec<&str> = l.split_whitespace().collect();
        assert_eq!(f.len(), 8, "MOTION line {}: {l}", i + 1);
        assert!(is_fixed(f[0], 4, false), "t with 4 decimals: {l}");
        assert!(f[1..].iter().all(|x| is_fixed(x, 5, true)), "channels with 5 decimals: {l}");
        let (int, frac) = f[0].split_once('.').unwrap();
        let t_cs = int.parse::<u64>().unwrap() * 100 + frac[..2].parse::<u64>().unwrap();
        assert_eq!(&frac[2..], "00");
        assert_eq!(t_cs, i as u64 + 1, "starts at 0.0100, 100 Hz");
        if i < 100 {
            let az: f64 = f[6].parse().unwrap();
            assert!((-10.3..-9.3).contains(&az), "az ≈ −9.81 at rest: {l}");
        }
        centi.push(t_cs);
    }
    assert_eq!(text.lines().next().unwrap().split_whitespace().next(), Some("0.0100"));
    centi
}

fn check_posevent(text: &str, mpevents: usize) -> (usize, usize) {
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("Time_1 Event_1 Time_2 Event_2"));
    let mut ended = [false; 2];
    let mut counts = [0usize; 2];
    for (row, l) in lines.enumerate() {
        let f: Vec<&str> = l.split_whitespace().collect();
        assert_eq!(f.len(), 4, "POSEVENT: {l}");
        for ch in 0..2 {
            let (t, n) = (f[2 * ch], f[2 * ch + 1]);
            if (t, n) == ("-", "-") {
                ended[ch] = true;
            } else {
                assert!(!ended[ch], "a channel that ended has no more events: {l}");
                assert!(is_fixed(t, 6, false), "{l}");
                assert_eq!(n.parse::<usize>().unwrap(), row + 1, "running event number: {l}");
                counts[ch] += 1;
            }
        }
        assert!(!(ended[0] && ended[1] && f[0] == "-" && f[2] == "-"), "no empty rows");
    }
    assert_eq!(counts[1], mpevents, "channel 2 holds the IMU sync pulses");
    (counts[0], counts[1])
}

fn check_sbet(bytes: &[u8]) -> usize {
    assert_eq!(bytes.len() % 136, 0, "whole 136-byte records");
    let recs: Vec<[f64; 17]> = bytes
        .chunks_exact(136)
        .map(|r| std::array::from_fn(|i| f64::from_le_bytes(r[8 * i..8 * i + 8].try_into().unwrap())))
        .collect();
    let dt = recs[1][0] - recs[0][0];
    for w in recs.windows(2) {
        assert!(((w[1][0] - w[0][0]) - dt).abs() < 1e-6, "constant rate");
    }
    for r in &recs {
        assert!(r.iter().all(|v| v.is_finite()));
        assert!(
            (r[1].to_degrees() - 48.8).abs() < 0.2 && (r[2].to_degrees() - 9.2).abs() < 0.2,
            "lat/lon in radians"
        );
        assert!((0.0..std::f64::consts::TAU).contains(&r[9]));
    }
    recs.len()
}

fn check_nmea(text: &str) -> (usize, usize) {
    assert!(text.ends_with("\r\n"));
    let lines: Vec<&str> = text.strip_suffix("\r\n").unwrap().split("\r\n").collect();
    let (mut gga, mut rmc) = (0, 0);
    let mut last_gga_time = String::new();
    for l in &lines {
        assert!(!l.contains('\n') && !l.contains('\r'));
        let (body, cs) = l.strip_prefix('$').unwrap().split_once('*').unwrap();
        assert_eq!(u8::from_str_radix(cs, 16).unwrap(), body.bytes().fold(0, |a, b| a ^ b), "checksum: {l}");
        assert_eq!(cs.len(), 2);
        let f: Vec<&str> = body.split(',').collect();
        assert!(f[0] == "GPGGA" || f[0] == "GNGGA" || f[0] == "GPRMC" || f[0] == "GNRMC", "{l}");
        assert!(is_fixed(f[1], 2, false) && f[1].len() == 9, "hhmmss.ss: {l}");
        if f[0].ends_with("GGA") {
            assert_eq!(f.len(), 15, "{l}");
            assert!(["0", "1", "2"].contains(&f[6]), "{l}");
            last_gga_time = f[1].to_string();
            gga += 1;
        } else {
            assert_eq!(f.len(), 13, "{l}");
            assert_eq!(f[1], last_gga_time, "RMC follows the GGA of its epoch");
            assert!(f[2] == "A" || f[2] == "V");
            assert_eq!(f[9].len(), 6);
            rmc += 1;
        }
    }
    (gga, rmc)
}

/// The counts `trasse simulate` printed per file.
fn printed_counts(stdout: &str) -> BTreeMap<String, u64> {
    stdout
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            (f[0].to_string(), f[1].parse().unwrap())
        })
        .collect()
}

#[test]
fn thesis_drive_follows_the_contract_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("d");
    let track = repo("examples/tracks/thesis-ch5.toml");
    let o = trasse(&["simulate", "--track", &track, "--out", out.to_str().unwrap(), "--seed", "1"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8(o.stdout).unwrap();
    let printed = printed_counts(&stdout);

    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let want = [
        "AUTO1.DAT",
        "GPS1.NMEA",
        "MOTION1.TXT",
        "MPEVENT1.TXT",
        "POSEVENT1.TXT",
        "SBET1.OUT",
        "TIME1.RAW",
        "drive.toml",
        "truth.json",
        "van.toml",
    ];
    assert_eq!(names, want);
    let read = |f: &str| std::fs::read_to_string(out.join(f)).unwrap();

    assert_eq!(printed["AUTO1.DAT"], check_auto(&read("AUTO1.DAT")) as u64);
    assert_eq!(printed["TIME1.RAW"], check_time_raw(&read("TIME1.RAW")) as u64);
    let motion = check_motion(&read("MOTION1.TXT"));
    assert_eq!(printed["MOTION1.TXT"], motion.len() as u64);
    let mp = read("MPEVENT1.TXT");
    let mut prev = 0.0;
    for l in mp.lines() {
        assert!(is_fixed(l, 6, false), "MPEVENT: {l}");
        let pc: f64 = l.parse().unwrap();
        assert!(pc > prev);
        prev = pc;
        assert!(motion.binary_search(&((pc * 100.0).round() as u64)).is_ok(), "a pulse is sent at a sample");
    }
    assert_eq!(printed["MPEVENT1.TXT"], mp.lines().count() as u64);
    let (ch1, ch2) = check_posevent(&read("POSEVENT1.TXT"), mp.lines().count());
    assert!(ch1 > 200 && ch2 > 700);
    assert_eq!(printed["POSEVENT1.TXT"], ch1.max(ch2) as u64);
    let sbet = check_sbet(&std::fs::read(out.join("SBET1.OUT")).unwrap());
    assert_eq!(printed["SBET1.OUT"], sbet as u64);
    let (gga, rmc) = check_nmea(&read("GPS1.NMEA"));
    assert_eq!(gga, rmc);
    assert_eq!(printed["GPS1.NMEA"], (gga + rmc) as u64);

    let drive = toml_keys(&read("drive.toml"));
    let keys: Vec<&str> = drive.keys().map(String::as_str).collect();
    assert_eq!(
        keys,
        [
            "drive.crs",
            "drive.gps_week",
            "drive.id",
            "drive.van",
            "files.abs",
            "files.abs_time",
            "files.gnss",
            "files.imu",
            "files.imu_events",
            "files.pos_events",
            "files.reference",
            "sync.pos_event_channel"
        ]
    );
    assert_eq!(drive["drive.crs"], "\"EPSG:25832\"");
    assert!(is_uint(&drive["drive.gps_week"]));
    assert_eq!(drive["sync.pos_event_channel"], "2");
    for (k, v) in drive.iter().filter(|(k, _)| k.starts_with("files.") || *k == "drive.van") {
        assert!(out.join(v.trim_matches('"')).is_file(), "{k} = {v} exists");
    }
    let van = toml_keys(&read("van.toml"));
    let keys: Vec<&str> = van.keys().map(String::as_str).collect();
    assert_eq!(
        keys,
        [
            "abs.counter_modulus",
            "abs.scale_factor_m_per_pulse",
            "abs.threshold_speed_mps",
            "imu.accel_sign",
            "imu.gyro_sign",
            "vehicle.name",
            "vehicle.track_width_m",
            "vehicle.wheelbase_m"
        ]
    );
    assert_eq!(
        van["abs.scale_factor_m_per_pulse"],
        "{ fr = 0.03662, fl = 0.03684, br = 0.03685, bl = 0.03665 }"
    );
    assert_eq!(van["abs.counter_modulus"], "65536");
    assert_eq!(van["abs.threshold_speed_mps"], "0.367");
    assert_eq!((van["imu.gyro_sign"].as_str(), van["imu.accel_sign"].as_str()), ("1", "1"));

    let truth: serde_json::Value = serde_json::from_str(&read("truth.json")).unwrap();
    assert_eq!(truth["alignment"]["elements"].as_array().unwrap().len(), 13);
    assert!(truth["errors"]["wheel_scale_true_m_per_pulse"]["fr"].as_f64().unwrap() > 0.036);
    assert!(truth["trajectory"]["epochs"].as_array().unwrap().len() > 7000);
    assert_eq!(truth["gps_week"].as_u64().unwrap().to_string(), drive["drive.gps_week"]);
}

#[test]
fn bad_tracks_and_options_exit_2_with_a_clear_message() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("d");
    let out = out.to_str().unwrap();
    let xml = dir.path().join("design.xml");
    std::fs::write(&xml, "<LandXML/>").unwrap();
    let o = trasse(&["simulate", "--track", xml.to_str().unwrap(), "--out", out]);
    assert_eq!(o.status.code(), Some(2), "a broken LandXML design is bad input");
    assert!(String::from_utf8_lossy(&o.stderr).contains("design.xml"));
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "crs = \"EPSG:25832\"\nspeed = 3\n").unwrap();
    let o = trasse(&["simulate", "--track", bad.to_str().unwrap(), "--out", out]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("bad.toml:2") && err.contains("speed"), "{err}");
    let o = trasse(&["simulate", "--track", "no/such.toml", "--out", out]);
    assert_eq!(o.status.code(), Some(2));
    let short = repo("examples/tracks/short.toml");
    let o = trasse(&["simulate", "--track", &short, "--out", out, "--scenario", "bogus"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("heading-random-walk"));
    let o = trasse(&["simulate", "--track", &short, "--out", out, "--minutes", "-3"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!Path::new(out).exists(), "nothing written on bad input");
}

#[test]
fn scenarios_all_writes_six_trajectory_csvs() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s");
    let o = trasse(&[
        "simulate",
        "--track",
        &repo("examples/tracks/short.toml"),
        "--out",
        out.to_str().unwrap(),
        "--scenario",
        "all",
    ]);
    assert!(o.status.success());
    for name in ["clean", "distance-noise", "heading-random-walk", "distance-scale", "gyro-bias", "combined"]
    {
        let csv = std::fs::read_to_string(out.join(format!("{name}.csv"))).unwrap();
        assert!(csv.starts_with("time,easting,northing,"), "{name}");
        assert_eq!(csv.lines().count(), 1 + 151, "{name}: 1500 m every 10 m");
    }
    let help = trasse(&["simulate", "--help"]);
    let help = String::from_utf8_lossy(&help.stdout);
    for opt in ["--track", "--out", "--seed", "--minutes", "--scenario", "truth.json"] {
        assert!(help.contains(opt), "help mentions {opt}");
    }
}
