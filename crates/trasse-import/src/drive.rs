//! A whole drive directory: the manifest (or discovery by name pattern), the van
//! profile, every stream file, the IMU clock synchronisation, and the diagnostics.

use crate::abs::{parse_abs, unwrap_counters};
use crate::diagnostics::{stationary_periods, DriveDiagnostics, StreamDiagnostics, WheelCounts};
use crate::discover::{ambiguity, scan, DriveFiles};
use crate::manifest::{read_manifest, read_van, DriveManifest};
use crate::sync::{fit_from_events, pair_events, TimeFit};
use crate::text::{read_file, ParseStats};
use crate::{abs_time, comma2k19, motion_bin, motion_txt, mpevent, nmea, posevent, sbet};
use std::path::{Path, PathBuf};
use trasse_core::error::{Error, Result};
use trasse_core::input::InputKind;
use trasse_core::registry::ImportOptions;
use trasse_core::stream::{DriveStreams, FixQuality};
use trasse_core::van::VanProfile;

/// Everything read from one drive directory.
#[derive(Debug, Clone)]
pub struct ImportedDrive {
    /// The drive directory.
    pub dir: PathBuf,
    /// All streams. IMU samples carry GPS time (`time_s`) when a clock model was
    /// available, and are normalised to the contract's axes: `wz` multiplied by the
    /// van's `gyro_sign`, `ax` by its `accel_sign`.
    pub streams: DriveStreams,
    /// The van profile (van.toml, or [`VanProfile::nominal`] when there is none).
    pub van: VanProfile,
    /// The van.toml read, `None` when the nominal profile is used.
    pub van_path: Option<PathBuf>,
    /// drive.toml, when the drive has one.
    pub manifest: Option<DriveManifest>,
    /// The files of each stream.
    pub files: DriveFiles,
    /// Output CRS from the manifest (`None`: the drive's UTM zone applies).
    pub crs: Option<String>,
    /// IMU PC→GPS clock model (comma2k19: boot→GPS) with its residuals.
    pub imu_time_fit: Option<TimeFit>,
    /// Per-stream diagnostics (what `trasse inspect` prints).
    pub diagnostics: DriveDiagnostics,
}

fn rel(base: &Path, p: &Path) -> PathBuf {
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        base.join(p)
    }
}

/// Checks a file the manifest names under `key`: a missing one, a directory or a device
/// (`van = "/dev/zero"`) is bad input located at the manifest, refused before anything
/// reads it.
fn named_input(manifest: &Path, key: &str, p: &Path, kind: InputKind) -> Result<()> {
    match trasse_core::input::check_input(p, kind) {
        Ok(_) => Ok(()),
        Err(Error::Io { source, .. }) => Err(Error::parse(
            trasse_core::Location::file(manifest),
            format!("{key} naming an existing file"),
            Some(format!("{} ({source})", p.display())),
        )),
        Err(Error::Parse { expected, found, .. }) => Err(Error::parse(
            trasse_core::Location::file(manifest),
            format!("{key} naming {expected}"),
            Some(format!("{}: {}", p.display(), found.unwrap_or_default())),
        )),
        Err(e) => Err(e),
    }
}

/// The files of a van-log drive directory, as [`import_drive`] resolves them.
struct Resolved {
    /// drive.toml, when present, with its path.
    manifest: Option<(PathBuf, DriveManifest)>,
    /// The stream files.
    files: DriveFiles,
    /// The van profile to read (manifest `van`, else `./van.toml` when present).
    van_path: Option<PathBuf>,
}

/// Reads drive.toml (when present) and finds the stream files (its `[files]`, else the
/// default patterns) and the van profile, checking that every named file exists and no
/// pattern is ambiguous.
fn resolve(dir: &Path) -> Result<Resolved> {
    let manifest_path = dir.join("drive.toml");
    let manifest = if manifest_path.is_file() { Some(read_manifest(&manifest_path)?) } else { None };
    let m = manifest.clone().unwrap_or_default();
    let (mut files, ambiguous) = scan(dir)?;
    for (kind, given) in [
        ("abs", &m.files.abs),
        ("abs_time", &m.files.abs_time),
        ("imu", &m.files.imu),
        ("imu_events", &m.files.imu_events),
        ("pos_events", &m.files.pos_events),
        ("reference", &m.files.reference),
        ("gnss", &m.files.gnss),
    ] {
        match given {
            Some(p) => {
                let p = rel(dir, p);
                named_input(&manifest_path, &format!("[files] {kind}"), &p, InputKind::Log)?;
                *files.slot(kind) = Some(p);
            }
            None => {
                if let Some((_, names)) = ambiguous.iter().find(|(k, _)| *k == kind) {
                    return Err(ambiguity(dir, kind, names));
                }
            }
        }
    }
    if files == DriveFiles::default() {
        return Err(Error::invalid(
            format!("drive {}", dir.display()),
            "no drive files found (AUTO*.DAT, MOTION*.TXT/.BIN, SBET*.OUT, *.NMEA, … or a drive.toml [files])",
        ));
    }
    let van_path = match &m.drive.van {
        Some(p) => {
            let p = rel(dir, p);
            named_input(&manifest_path, "[drive] van", &p, InputKind::Settings)?;
            Some(p)
        }
        None => Some(dir.join("van.toml")).filter(|p| p.is_file()),
    };
    Ok(Resolved { manifest: manifest.map(|m| (manifest_path, m)), files, van_path })
}

/// Every file [`import_drive`] reads for the van-log drive in `dir`: drive.toml, the
/// van profile and the stream files, without duplicates, in that order. Other files in
/// the directory (a simulator's `truth.json`, notes, photos) are not inputs. `Ok(None)`
/// for a comma2k19 segment, whose inputs are all the files under it. Errors are the
/// ones [`import_drive`] would report (a missing `[files]` entry, an ambiguous pattern).
pub fn drive_input_files(dir: &Path) -> Result<Option<Vec<PathBuf>>> {
    if comma2k19::is_segment(dir) {
        return Ok(None);
    }
    let r = resolve(dir)?;
    let f = &r.files;
    let mut out: Vec<PathBuf> = Vec::new();
    let streams = [&f.abs, &f.abs_time, &f.imu, &f.imu_events, &f.pos_events, &f.reference, &f.gnss];
    let all = r.manifest.iter().map(|(p, _)| p).chain(&r.van_path).chain(streams.into_iter().flatten());
    for p in all {
        if !out.contains(p) {
            out.push(p.clone());
        }
    }
    Ok(Some(out))
}

/// The name of a drive directory (`.` resolved), the id of a drive without a manifest id.
fn dir_name(dir: &Path) -> String {
    dir.canonicalize()
        .ok()
        .as_deref()
        .unwrap_or(dir)
        .file_name()
        .map_or("drive".into(), |n| n.to_string_lossy().into_owned())
}

/// The id [`import_drive`] gives the drive in `dir` (manifest `id`, a comma2k19
/// segment's `<route>--<segment>`, else the directory name), read without importing;
/// `None` when the directory cannot be resolved (importing it then says why).
pub fn drive_id(dir: &Path) -> Option<String> {
    if comma2k19::is_segment(dir) {
        return Some(comma2k19::segment_id(dir));
    }
    let Resolved { manifest, .. } = resolve(dir).ok()?;
    Some(manifest.and_then(|(_, m)| m.drive.id).unwrap_or_else(|| dir_name(dir)))
}

/// Reads the drive in `dir`: a comma2k19 segment, or a van-log directory with an
/// optional `drive.toml` (files it does not name are found by the default patterns).
pub fn import_drive(dir: &Path, options: &ImportOptions) -> Result<ImportedDrive> {
    if !dir.is_dir() {
        return Err(Error::io(
            dir,
            std::io::Error::new(std::io::ErrorKind::NotFound, "not a drive directory"),
        ));
    }
    if comma2k19::is_segment(dir) {
        return import_comma(dir, options);
    }
    let Resolved { manifest, files, van_path } = resolve(dir)?;
    let manifest_checked = manifest.clone();
    let manifest = manifest.map(|(_, m)| m);
    let m = manifest.clone().unwrap_or_default();
    let mut warnings = Vec::new();
    if let Some((p, m)) = &manifest_checked {
        warnings.extend(crate::plausible::check_drive(m, p)?);
    }
    let van = match &van_path {
        Some(p) => {
            let van = read_van(p)?;
            warnings.extend(crate::plausible::check_van(&van, p)?);
            van
        }
        None => {
            warnings
                .push("no van.toml: the nominal profile of the drive-format contract is used".to_string());
            VanProfile::nominal()
        }
    };
    if let Some(c) = &m.drive.crs {
        trasse_core::crs::Crs::parse(c)?;
    }
    let drive_id = m.drive.id.clone().unwrap_or_else(|| dir_name(dir));
    let mut s = DriveStreams { drive_id, gps_week: m.drive.gps_week, ..Default::default() };
    let mut d = DriveDiagnostics {
        layout: "van".into(),
        van_profile: van_path.as_ref().map(|p| p.display().to_string()),
        ..Default::default()
    };
    let o = options;
    let read = |p: &Path| read_file(p);

    if let Some(p) = &files.abs {
        let (recs, st) = parse_abs(&read(p)?, p, o, van.abs.counter_modulus)?;
        let pulses = unwrap_counters(&recs, van.abs.counter_modulus)?;
        let max_counter = recs.iter().flat_map(|r| r.counters).max().map_or(0, u64::from);
        let wraps = pulses.wraps.iter().sum();
        warnings.extend(crate::plausible::counter_warnings(max_counter, wraps, van.abs.counter_modulus, p));
        let mut sd = StreamDiagnostics::from_times(Some(p), &st, recs.iter().map(|r| r.time_s));
        let w = pulses.wraps;
        sd.counter_wraps = Some(WheelCounts { fr: w[0], fl: w[1], br: w[2], bl: w[3] });
        sd.stationary = Some(stationary_periods(&recs, &pulses));
        d.streams.abs = sd;
        s.abs = recs;
    }
    if let Some(p) = &files.abs_time {
        let (recs, st) = abs_time::parse_abs_time(&read(p)?, p, o)?;
        d.streams.abs_time = StreamDiagnostics::from_times(Some(p), &st, recs.iter().map(|r| r.gps_time_s));
        s.abs_time = recs;
    }
    let mut imu_stats = None;
    if let Some(p) = &files.imu {
        // A `.BIN` log is streamed from the file (binary::stream_records).
        let (recs, st) = if is_binary_ext(p) == Some(true) {
            motion_bin::read_motion_bin(p, o)?
        } else {
            let data = read(p)?;
            if is_binary_imu(p, &data) {
                motion_bin::parse_motion_bin(&data, p, o)?
            } else {
                motion_txt::parse_motion_txt(&data, p, o)?
            }
        };
        s.imu = recs;
        imu_stats = Some((p.clone(), st));
    }
    if let Some(p) = &files.imu_events {
        let (t, st) = mpevent::parse_mpevent(&read(p)?, p, o)?;
        // PC times: reported as they are (no GPS time before the fit).
        d.streams.imu_events = StreamDiagnostics::from_times(Some(p), &st, t.iter().copied());
        s.imu_events_pc_s = t;
    }
    if let Some(p) = &files.pos_events {
        let (ev, st) = posevent::parse_posevent(&read(p)?, p, o)?;
        let mut t: Vec<f64> = ev.channel_1.iter().chain(&ev.channel_2).map(|e| e.time_s).collect();
        t.sort_by(f64::total_cmp);
        d.streams.pos_events = StreamDiagnostics::from_times(Some(p), &st, t.into_iter());
        s.pos_events = ev;
    }
    if let Some(p) = &files.reference {
        let (recs, st) = sbet::read_sbet(p, o)?;
        d.streams.reference = StreamDiagnostics::from_times(Some(p), &st, recs.iter().map(|r| r.time_s));
        s.reference = recs;
    }
    if let Some(p) = &files.gnss {
        let (log, st) = nmea::parse_nmea(&read(p)?, p, o)?;
        match s.gps_week {
            None => s.gps_week = Some(log.gps_week),
            Some(w) if w != log.gps_week => warnings.push(format!(
                "drive.toml gps_week {w} differs from the NMEA dates' week {} (times are seconds of the NMEA week)",
                log.gps_week
            )),
            _ => {}
        }
        let mut sd = gnss_diagnostics(p, &st, &log.fixes);
        sd.bad_checksums = Some(st.bad_checksums);
        d.streams.gnss = sd;
        s.gnss = log.fixes;
    }

    // IMU clock: coefficients from drive.toml, else the sync-pulse fit.
    let fit = synchronise(&m, &s, &mut warnings)?;
    if let Some(f) = &fit {
        f.apply(&mut s.imu);
        if let Some(w) = s
            .imu
            .windows(2)
            .position(|w| w[1].time_s.partial_cmp(&w[0].time_s) != Some(std::cmp::Ordering::Greater))
        {
            let file = files.imu.as_ref().map_or_else(|| "the IMU log".into(), |p| p.display().to_string());
            return Err(Error::invalid(
                "IMU time fit",
                format!(
                    "{file}: GPS times do not increase at sample {} (PC time {} s, GPS {} s after {} s): the \
                     clock model of the sync pulses ({}) or drive.toml [sync] folds over",
                    w + 2,
                    s.imu[w + 1].pc_time_s,
                    s.imu[w + 1].time_s,
                    s.imu[w].time_s,
                    files.imu_events.as_ref().map_or_else(|| "none".into(), |p| p.display().to_string()),
                ),
            ));
        }
    }
    for smp in &mut s.imu {
        smp.rate_deg_s[2] *= f64::from(van.imu.gyro_sign);
        smp.accel_mps2[0] *= f64::from(van.imu.accel_sign);
    }
    if let Some((p, st)) = &imu_stats {
        let mut sd = StreamDiagnostics::from_times(Some(p), st, s.imu.iter().map(|x| x.time_s));
        sd.time_fit = fit.clone();
        d.streams.imu = sd;
    }
    d.drive_id = s.drive_id.clone();
    d.gps_week = s.gps_week;
    d.warnings = warnings;
    Ok(ImportedDrive {
        dir: dir.to_path_buf(),
        streams: s,
        van,
        van_path,
        crs: m.drive.crs.clone(),
        manifest,
        files,
        imu_time_fit: fit,
        diagnostics: d,
    })
}

/// `Some(true)` for `.BIN`, `Some(false)` for `.TXT`, `None` for any other name.
fn is_binary_ext(path: &Path) -> Option<bool> {
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("bin") => Some(true),
        Some("txt") => Some(false),
        _ => None,
    }
}

/// `.BIN` is binary, `.TXT` ASCII; any other name is told by its first bytes
/// (text logs hold no control characters besides tab, CR, LF).
fn is_binary_imu(path: &Path, data: &[u8]) -> bool {
    is_binary_ext(path)
        .unwrap_or_else(|| data.iter().take(512).any(|&b| b < 0x20 && !matches!(b, b'\t' | b'\r' | b'\n')))
}

/// RMS residual of the PC→GPS clock fit on the channel drive.toml names above which,
/// with the other channel fitting ten times better, the channel is wrong: an error.
const WRONG_CHANNEL_RMS_S: f64 = 0.01;

fn synchronise(m: &DriveManifest, s: &DriveStreams, warnings: &mut Vec<String>) -> Result<Option<TimeFit>> {
    let channel = m.sync.pos_event_channel;
    let chans = [s.pos_events.channel_1.as_slice(), s.pos_events.channel_2.as_slice()];
    let have_events = !s.imu_events_pc_s.is_empty() && chans.iter().any(|c| !c.is_empty());
    if let Some(coef) = m.sync.coefficients() {
        let pairs = match channel {
            Some(c @ (1 | 2)) if have_events => pair_events(&s.imu_events_pc_s, chans[usize::from(c) - 1]).0,
            _ => Vec::new(),
        };
        let mut f = TimeFit::given(coef, &pairs);
        f.channel = channel.filter(|_| !pairs.is_empty());
        return Ok(Some(f));
    }
    if !have_events {
        if !s.imu.is_empty() {
            warnings.push(
                "IMU not synchronised: no MPEVENT/POSEVENT pulses and no [sync] imu_a0… in drive.toml \
                 (IMU GPS times unknown)"
                    .into(),
            );
        }
        return Ok(None);
    }
    let fitted = fit_from_events(&s.imu_events_pc_s, chans, channel);
    // The channel named in drive.toml against the other one: pulses wired to channel 1
    // with `pos_event_channel = 2` pair badly or not at all.
    if let Some(c @ (1 | 2)) = channel {
        let o = 3 - c;
        let other = Some(chans[usize::from(o) - 1])
            .filter(|ev| !ev.is_empty())
            .and_then(|_| fit_from_events(&s.imu_events_pc_s, chans, Some(o)).ok());
        let rms = |f: &TimeFit| f.residual_rms_s.unwrap_or(f64::INFINITY);
        match (&fitted, other) {
            (Err(e), Some(of)) => {
                return Err(Error::invalid(
                    "drive.toml [sync] pos_event_channel",
                    format!(
                        "= {c}, but the IMU sync pulses do not fit channel {c} ({e}); they fit channel {o} \
                         with {:.6} s RMS: set pos_event_channel = {o}",
                        rms(&of)
                    ),
                ))
            }
            // A clock fit 10 ms off misplaces the IMU by 0.2 m at 80 km/h; the right
            // channel fits to microseconds.
            (Ok(f), Some(of)) if rms(f) > WRONG_CHANNEL_RMS_S && rms(f) > 10.0 * rms(&of) => {
                return Err(Error::invalid(
                    "drive.toml [sync] pos_event_channel",
                    format!(
                        "= {c}: the IMU sync pulses fit channel {c} with {:.6} s RMS but channel {o} with {:.6} \
                         s: set pos_event_channel = {o}",
                        rms(f),
                        rms(&of)
                    ),
                ))
            }
            (Ok(f), Some(of)) if rms(f) > 1e-3 && rms(f) > 10.0 * rms(&of) => warnings.push(format!(
                "drive.toml [sync] pos_event_channel = {c}: the IMU sync pulses fit channel {c} with {:.6} s \
                 RMS but channel {o} with {:.6} s: is the channel wrong?",
                rms(f),
                rms(&of)
            )),
            _ => {}
        }
    }
    match fitted {
        Ok(f) => Ok(Some(f)),
        Err(e) if s.imu.is_empty() => {
            warnings.push(format!("sync pulses could not be fitted: {e}"));
            Ok(None)
        }
        Err(e) => Err(e),
    }
}

fn gnss_diagnostics(p: &Path, st: &ParseStats, fixes: &[trasse_core::stream::GnssFix]) -> StreamDiagnostics {
    let all: Vec<f64> = fixes.iter().map(|f| f.time_s).collect();
    let fixed: Vec<f64> = fixes.iter().filter(|f| f.quality != FixQuality::NoFix).map(|f| f.time_s).collect();
    let mut sd = StreamDiagnostics::from_times(Some(p), st, all.iter().copied());
    if let Some(threshold) = crate::diagnostics::gap_threshold_of_times(&all) {
        let (g, longest) = crate::diagnostics::gaps(&fixed, threshold);
        // No-fix epochs at either end are gaps too (nothing bridges them).
        let lead = fixed.first().map_or(0.0, |f| f - all[0]);
        let trail = fixed.last().map_or(0.0, |l| all[all.len() - 1] - l);
        let ends: Vec<f64> = [lead, trail].into_iter().filter(|d| *d > threshold).collect();
        sd.gaps = g + ends.len() as u64;
        sd.longest_gap_s = ends.into_iter().chain(longest).reduce(f64::max);
        if fixed.is_empty() {
            sd.gaps = 1;
            sd.longest_gap_s = Some(all[all.len() - 1] - all[0]);
        }
    }
    sd.no_fix_epochs = Some((all.len() - fixed.len()) as u64);
    sd
}

fn import_comma(dir: &Path, options: &ImportOptions) -> Result<ImportedDrive> {
    let seg = comma2k19::import_segment(dir, options)?;
    let s = seg.streams;
    let mut d = DriveDiagnostics {
        drive_id: s.drive_id.clone(),
        gps_week: s.gps_week,
        layout: "comma2k19".into(),
        van_profile: Some(format!("built in: {}", seg.van.vehicle.name)),
        warnings: vec![format!(
            "comma2k19: ABS counters synthesised from CAN wheel speeds at {} m per pulse; IMU and wheel times \
             from the boot→GPS fit of global_pose",
            comma2k19::PULSE_M
        )],
        ..Default::default()
    };
    let (p, st) = &seg.abs;
    let pulses = unwrap_counters(&s.abs, comma2k19::COUNTER_MODULUS)?;
    let mut sd = StreamDiagnostics::from_times(Some(p), st, s.abs.iter().map(|r| r.time_s));
    let w = pulses.wraps;
    sd.counter_wraps = Some(WheelCounts { fr: w[0], fl: w[1], br: w[2], bl: w[3] });
    sd.stationary = Some(stationary_periods(&s.abs, &pulses));
    d.streams.abs = sd;
    let (p, st) = &seg.imu;
    d.streams.imu = StreamDiagnostics::from_times(Some(p), st, s.imu.iter().map(|x| x.time_s));
    d.streams.imu.time_fit = Some(seg.clock.clone());
    let (p, st) = &seg.gnss;
    d.streams.gnss = gnss_diagnostics(p, st, &s.gnss);
    let (p, st) = &seg.reference;
    d.streams.reference = StreamDiagnostics::from_times(Some(p), st, s.reference.iter().map(|r| r.time_s));
    let files = DriveFiles {
        abs: Some(seg.abs.0.clone()),
        imu: Some(seg.imu.0.clone()),
        reference: Some(seg.reference.0.clone()),
        gnss: Some(seg.gnss.0.clone()),
        ..Default::default()
    };
    Ok(ImportedDrive {
        dir: dir.to_path_buf(),
        streams: s,
        van: seg.van,
        van_path: None,
        manifest: None,
        files,
        crs: None,
        imu_time_fit: Some(seg.clock),
        diagnostics: d,
    })
}
