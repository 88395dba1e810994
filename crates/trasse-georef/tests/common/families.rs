//! The simulated GNSS families of issue 16: Gauss–Markov σ 0.5–3 m and τ 30–600 s with
//! a white part, multipath jumps of 2–10 m for 5–30 s, outages of 1–5 min, 1/5/10 Hz,
//! on the thesis track with ABS and the MotionPak, the SBET removed. Shared by the
//! tests (a few, small) and the `gnss_families` bench (all of them, seeds 1–8).

use super::*;
use trasse_georef::diagnostics::{compare, Accuracy};
use trasse_georef::pipeline::{georeference, GeorefOptions, Georeferenced};
use trasse_sim::{GnssErrorOptions, MultipathOptions};

/// One family of GNSS errors.
#[derive(Debug, Clone, Copy)]
pub struct Family {
    pub name: &'static str,
    pub gnss: GnssErrorOptions,
    pub minutes: f64,
    /// The 60-minute road of [`long_track`] instead of the thesis track.
    pub long: bool,
}

/// The thesis §5.2 track driven `copies` times in a row, every other copy mirrored
/// (the road never crosses itself): one stop at 55 % and one at the end, so the gyro
/// bias goes unanchored for half an hour (as the CLI's long benchmark drive).
pub fn long_track(copies: usize) -> trasse_sim::Track {
    let thesis = trasse_sim::load_track(&repo_root().join("examples/tracks/thesis-ch5.toml")).unwrap();
    let a = trasse_sim::track::repeat_mirrored(&thesis.alignment, copies, "long").unwrap();
    trasse_sim::Track::from_alignment(a, &thesis.crs).unwrap()
}

/// Gauss–Markov σ, τ and white σ, 1 Hz, the default 45–60 s outage.
pub fn gm(name: &'static str, sigma_m: f64, tau_s: f64, white_m: f64) -> Family {
    Family {
        name,
        gnss: GnssErrorOptions {
            sigma_horizontal_m: Some(sigma_m),
            tau_s: Some(tau_s),
            white_sigma_m: Some(white_m),
            ..Default::default()
        },
        minutes: 10.0,
        long: false,
    }
}

/// The issue's drive: σ 1.2 m, τ 100 s, 0.3 m white.
pub fn issue_drive() -> Family {
    gm("gm1.2-tau100", 1.2, 100.0, 0.3)
}

/// Every family of the issue.
pub fn all_families() -> Vec<Family> {
    let mut v = vec![
        issue_drive(),
        gm("gm0.5-tau30", 0.5, 30.0, 0.2),
        gm("gm0.5-tau600", 0.5, 600.0, 0.2),
        gm("gm1.2-tau30", 1.2, 30.0, 0.3),
        gm("gm1.2-tau600", 1.2, 600.0, 0.3),
        gm("gm3-tau30", 3.0, 30.0, 0.5),
        gm("gm3-tau100", 3.0, 100.0, 0.5),
        gm("gm3-tau600", 3.0, 600.0, 0.5),
    ];
    let base = issue_drive();
    let mut with = |name: &'static str, minutes: f64, f: &dyn Fn(&mut GnssErrorOptions)| {
        let mut g = base.gnss;
        f(&mut g);
        v.push(Family { name, gnss: g, minutes, long: false });
    };
    with("multipath", 10.0, &|g| g.multipath = Some(MultipathOptions::default()));
    with("outage60", 10.0, &|g| g.outage_s = Some(60.0));
    with("outage180", 15.0, &|g| g.outage_s = Some(180.0));
    with("outage300", 15.0, &|g| g.outage_s = Some(300.0));
    with("rate5hz", 10.0, &|g| g.rate_hz = Some(5.0));
    with("rate10hz", 10.0, &|g| g.rate_hz = Some(10.0));
    v.push(Family { name: "long60-gm1.2", minutes: 60.0, long: true, ..base });
    v.push(Family { name: "long60-gm3-t600", minutes: 60.0, long: true, ..gm("", 3.0, 600.0, 0.5) });
    v
}

/// What one drive of a family gave.
#[derive(Debug, Clone)]
pub struct FamilyRun {
    pub accuracy: Accuracy,
    /// RMS horizontal error of the raw fixes (the truth's record of them), m.
    pub raw_rms_m: f64,
    /// Largest error inside the longest outage minus the smaller error at its ends, m.
    pub outage_growth_m: f64,
    pub georef: Georeferenced,
    pub truth: trasse_sim::Truth,
}

/// Simulates, imports and fuses one drive of `family` with `seed`, the SBET removed.
pub fn run_family(family: &Family, seed: u64) -> FamilyRun {
    let d = if family.long {
        let dir = tempfile::tempdir().unwrap();
        let opts = trasse_sim::SimOptions {
            seed,
            minutes: Some(family.minutes),
            gnss: family.gnss,
            imu_binary: true,
            ..Default::default()
        };
        trasse_sim::simulate_drive(&long_track(5), &opts, dir.path()).unwrap();
        let imported = trasse_import::import_drive(dir.path(), &Default::default()).unwrap();
        let truth = trasse_sim::Truth::read(&dir.path().join("truth.json")).unwrap();
        SimDrive { dir, imported, truth }
    } else {
        sim_drive_with("thesis-ch5.toml", seed, family.minutes, family.gnss)
    };
    let mut streams = d.imported.streams.clone();
    streams.reference.clear();
    let mut o = GeorefOptions {
        crs: d.imported.crs.clone(),
        heights: trasse_core::HeightDatum::Ellipsoidal,
        ..Default::default()
    };
    // Experiments of the bench (its doc): the tuning's fixed models as before issue 16,
    // the simulated truth's model, dead reckoning alone from the SBET's start.
    if std::env::var("FIXED_MODEL").is_ok() {
        o.gnss.estimate_from_drive = false;
    }
    if std::env::var("TRUE_MODEL").is_ok() {
        o.gnss.estimate_from_drive = false;
        let m = &mut o.gnss.autonomous;
        m.correlated_sigma_m = family.gnss.sigma_horizontal_m.unwrap_or(0.85);
        m.correlation_time_s = family.gnss.tau_s.unwrap_or(100.0);
        m.white_sigma_m_per_hdop = family.gnss.white_sigma_m.unwrap_or(0.0).max(0.02) / 1.1;
    }
    if std::env::var("DR_ONLY").is_ok() {
        o.source = trasse_core::TrajectorySource::Dr;
        o.init_from_reference = true;
        streams = d.imported.streams.clone();
    }
    let g = georeference(&streams, &d.imported.van, &o).unwrap();
    let accuracy = compare(&g.trajectory, &d.truth.trajectory);
    let raw: Vec<f64> = d.truth.gnss_error_m.iter().map(|e| e[1].hypot(e[2])).collect();
    let truth = TruthSeries::new(&d.truth.trajectory);
    let outage_growth_m = g
        .report
        .fusion
        .as_ref()
        .and_then(|f| f.outages.iter().max_by(|a, b| (a.end_s - a.start_s).total_cmp(&(b.end_s - b.start_s))))
        .map_or(0.0, |o| truth.outage_growth_m(&g.trajectory, o.start_s, o.end_s));
    FamilyRun { accuracy, raw_rms_m: rms(&raw), outage_growth_m, georef: g, truth: d.truth }
}
