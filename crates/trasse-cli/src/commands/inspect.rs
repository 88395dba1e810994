//! `trasse inspect DRIVE [--json] [--lenient]`: what is in a drive, stream by stream.

use std::fmt::Write as _;
use std::path::PathBuf;
use trasse_import::diagnostics::{DriveDiagnostics, StreamDiagnostics};
use trasse_import::{import_drive, ImportOptions};

/// Arguments of `trasse inspect`.
#[derive(clap::Args)]
pub struct Args {
    /// Drive directory (van logs with an optional drive.toml, or a comma2k19 segment)
    pub drive: PathBuf,
    /// Print the diagnostics as JSON
    #[arg(long)]
    pub json: bool,
    /// Skip and count malformed lines instead of stopping at the first
    #[arg(long)]
    pub lenient: bool,
}

pub fn run(args: &Args) -> anyhow::Result<()> {
    super::check_drive_dir(&args.drive, std::path::Path::new(""), &|d| format!("trasse inspect {d}"), None)?;
    let drive = import_drive(&args.drive, &ImportOptions { lenient: args.lenient }).map_err(|e| {
        let hint = !args.lenient && matches!(e, trasse_core::Error::Parse { .. });
        let e = anyhow::Error::from(e);
        if hint {
            e.context(format!(
                "cannot read drive {} (--lenient skips and counts bad lines)",
                args.drive.display()
            ))
        } else {
            e
        }
    })?;
    let d = &drive.diagnostics;
    if args.json {
        println!("{}", serde_json::to_string_pretty(d)?);
    } else {
        print!("{}", table(d));
    }
    Ok(())
}

fn num(v: Option<f64>, decimals: usize) -> String {
    v.map_or("-".into(), |x| format!("{x:.decimals$}"))
}

/// The human-readable summary.
fn table(d: &DriveDiagnostics) -> String {
    let mut o = String::new();
    let week = d.gps_week.map_or("unknown".into(), |w| w.to_string());
    let van = d.van_profile.as_deref().unwrap_or("nominal (no van.toml)");
    let _ = writeln!(o, "drive {} ({}), GPS week {week}, van profile {van}", d.drive_id, d.layout);
    let _ = writeln!(
        o,
        "{:<11}{:>9} {:>14} {:>14} {:>9} {:>5} {:>9} {:>5} {:>5} {:>5}  file",
        "stream", "records", "start_gps_s", "end_gps_s", "rate_hz", "gaps", "longest", "dup", "back", "bad"
    );
    let s = &d.streams;
    let rows: [(&str, &StreamDiagnostics); 7] = [
        ("abs", &s.abs),
        ("abs_time", &s.abs_time),
        ("imu", &s.imu),
        ("imu_events", &s.imu_events),
        ("pos_events", &s.pos_events),
        ("reference", &s.reference),
        ("gnss", &s.gnss),
    ];
    for (name, st) in rows {
        if st.file.is_none() {
            continue;
        }
        let _ = writeln!(
            o,
            "{name:<11}{:>9} {:>14} {:>14} {:>9} {:>5} {:>9} {:>5} {:>5} {:>5}  {}",
            st.records,
            num(st.start_gps_s, 3),
            num(st.end_gps_s, 3),
            num(st.rate_hz, 2),
            st.gaps,
            num(st.longest_gap_s, 2),
            st.duplicate_times,
            st.backward_times,
            st.bad_lines,
            st.file.as_deref().unwrap_or("")
        );
    }
    if let Some(w) = &s.abs.counter_wraps {
        let _ = writeln!(o, "abs: counter wraps fr {} fl {} br {} bl {}", w.fr, w.fl, w.br, w.bl);
    }
    if let Some(st) = &s.abs.stationary {
        let _ = writeln!(
            o,
            "abs: {} stationary periods (no wheel pulses ≥ 1 s), {:.1} s in total, longest {:.1} s",
            st.periods, st.total_s, st.longest_s
        );
    }
    if s.imu_events.file.is_some() {
        let _ = writeln!(o, "imu_events: times are PC clock seconds");
    }
    if let Some(f) = &s.imu.time_fit {
        let [a0, a1, a2] = f.coefficients;
        let from = match (f.source, f.channel) {
            (trasse_import::sync::FitSource::Events, Some(c)) => format!("fitted to POSEVENT channel {c}"),
            (trasse_import::sync::FitSource::Events, None) => "fitted".into(),
            (trasse_import::sync::FitSource::Manifest, _) => "from drive.toml [sync]".into(),
        };
        let _ = writeln!(o, "imu: T_gps = T_pc + {a0:.6} + {a1:.3e}·T_pc + {a2:.3e}·T_pc² ({from})");
        let ms = |v: Option<f64>| v.map_or("-".into(), |x| format!("{:.3} ms", x * 1e3));
        let _ = writeln!(
            o,
            "imu: time-fit residuals over {} pairs ({} unpaired): RMS {}, max {}",
            f.pairs,
            f.unpaired,
            ms(f.residual_rms_s),
            ms(f.residual_max_abs_s)
        );
    }
    if let Some(n) = s.gnss.no_fix_epochs {
        let _ = writeln!(o, "gnss: {n} epochs without fix (kept as gaps)");
    }
    if let Some(n) = s.gnss.bad_checksums.filter(|n| *n > 0) {
        let _ = writeln!(o, "gnss: {n} sentences with a bad checksum skipped");
    }
    for st in rows.iter().map(|r| r.1) {
        for p in &st.problems {
            let _ = writeln!(o, "problem: {p}");
        }
    }
    for w in &d.warnings {
        let _ = writeln!(o, "warning: {w}");
    }
    o
}
