//! The scenario-zoo runner: recovers every family of `trasse_sim::zoo` (and drives
//! along the real LandXML designs under `../shared/data/real/landxml/`) for a range of
//! seeds with `recover_points` and the default options, and prints per family and seed,
//! then per family, what a road engineer asks of the result: are the elements right
//! (count and kind sequence), how much of the length has the true kind, the radius
//! errors of the arcs, the largest tangent-point error, the time per point and how
//! often the reported σ's cover the errors (|error| ≤ 2σ). Time is the CPU time of
//! the recovery (all threads, `CLOCK_PROCESS_CPUTIME_ID`), per position.
//!
//! ```text
//! cargo bench -p trasse-recover --bench zoo -- [--families a,b,pos-*] [--seeds 1-8] [--quick] [--markdown] [--list] [--write-csv DIR]
//! taskset -c 0 cargo run --release -p trasse-recover --example zoo -- --markdown
//! ```
//! `--quick`: seeds 1–2. `--write-csv DIR`: also write every case as a CSV and its
//! truth. A family name ending in `*` selects every family with that prefix. Without
//! `../shared` the real designs are skipped with a printed reason.

use std::path::Path;
use std::time::Instant;
use trasse_recover::{recover_points, RecoverOptions};
use trasse_sim::zoo::table::{summarise, table, Outcome};
use trasse_sim::zoo::{self, Case, Score};

/// Real designs shorter than this are not driven, m (BC001 has 27 m ramps: a few
/// seconds of data).
const MIN_DESIGN_M: f64 = 50.0;

/// What the command line asked for.
struct Args {
    families: Option<Vec<String>>,
    seeds: Vec<u64>,
    markdown: bool,
    list: bool,
    write_csv: Option<std::path::PathBuf>,
}

fn parse_args() -> Result<Args, String> {
    let mut args =
        Args { families: None, seeds: (1..=8).collect(), markdown: false, list: false, write_csv: None };
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        match a.as_str() {
            "--families" => {
                let v = it.next().ok_or("--families needs a comma-separated list")?;
                args.families = Some(v.split(',').map(|s| s.trim().to_string()).collect());
            }
            "--seeds" => {
                args.seeds = zoo::table::parse_seeds(&it.next().ok_or("--seeds needs a range, e.g. 1-8")?)?
            }
            "--quick" => args.seeds = vec![1, 2],
            "--markdown" => args.markdown = true,
            "--list" => args.list = true,
            "--write-csv" => args.write_csv = Some(it.next().ok_or("--write-csv needs a directory")?.into()),
            // cargo bench passes --bench to harness-less benches.
            "--bench" => {}
            other => return Err(format!("unknown argument {other:?}")),
        }
    }
    Ok(args)
}

/// A family of the run: a zoo family or a real design.
enum Source {
    Zoo(zoo::Family),
    Design { alignment: trasse_core::Alignment, crs: String },
}

struct Entry {
    name: String,
    about: String,
    identifiable: bool,
    source: Source,
}

impl Entry {
    fn case(&self, seed: u64) -> Result<Case, String> {
        match &self.source {
            Source::Zoo(f) => Ok(f.case(seed)),
            Source::Design { alignment, crs } => {
                zoo::design_case(&self.name, alignment.clone(), crs, seed).map_err(|e| e.to_string())
            }
        }
    }
}

/// The real LandXML designs, one entry per alignment of at least [`MIN_DESIGN_M`].
fn designs(skipped: &mut Vec<String>) -> Vec<Entry> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/real/landxml");
    let Ok(read) = std::fs::read_dir(&dir) else {
        skipped.push(format!("real designs: {} is absent (a clone without ../shared)", dir.display()));
        return vec![];
    };
    let mut files: Vec<_> =
        read.flatten().map(|e| e.path()).filter(|p| p.extension().is_some_and(|x| x == "xml")).collect();
    files.sort();
    let mut out = Vec::new();
    for path in files {
        let stem = path
            .file_stem()
            .unwrap_or_default()
            .to_string_lossy()
            .split('_')
            .next()
            .unwrap_or("")
            .to_string();
        let alignments = match trasse_export_landxml::read_file(&path) {
            Ok(a) => a,
            Err(e) => {
                skipped.push(format!("{}: {e}", path.display()));
                continue;
            }
        };
        for a in alignments {
            let name = format!("design-{}-{}", stem.to_ascii_lowercase(), a.name.replace(' ', ""));
            if a.length_m() < MIN_DESIGN_M {
                skipped.push(format!("{name}: {:.0} m, shorter than {MIN_DESIGN_M} m", a.length_m()));
                continue;
            }
            let crs = a.crs.clone().unwrap_or_else(|| "EPSG:25832".into());
            // A design a van cannot drive (angle points, gaps) is reported, not run.
            if let Err(e) = trasse_sim::Track::from_alignment(a.clone(), &crs) {
                skipped.push(format!("{name}: {e}"));
                continue;
            }
            let kinds: Vec<&str> = a.elements.iter().map(|e| &e.kind.as_str()[..1]).collect();
            out.push(Entry {
                about: format!(
                    "{} ({:.0} m, {} elements {}), 10 Hz, survey noise",
                    path.file_name().unwrap_or_default().to_string_lossy(),
                    a.length_m(),
                    a.elements.len(),
                    if kinds.len() <= 20 { kinds.concat() } else { String::new() }
                ),
                name,
                identifiable: false,
                source: Source::Design { alignment: a, crs },
            });
        }
    }
    out
}

/// Writes `<dir>/<family>-seed<N>.csv` (time, easting, northing, height: what
/// `trasse recover` reads) and `….truth.json` (the true alignment, for `trasse compare`).
fn write_case(dir: &Path, case: &Case) {
    let stem = dir.join(format!("{}-seed{}", case.family, case.seed));
    let written = std::fs::create_dir_all(dir)
        .and_then(|_| std::fs::write(stem.with_extension("csv"), case.to_csv()))
        .and_then(|_| std::fs::write(stem.with_extension("truth.json"), case.truth.to_json()));
    if let Err(e) = written {
        eprintln!("zoo: cannot write {}: {e}", stem.display());
        std::process::exit(1);
    }
}

/// CPU time of this process so far, s (all threads): `clock_gettime`'s
/// `CLOCK_PROCESS_CPUTIME_ID` (ns; `/proc/…/schedstat` lags by up to a scheduler tick,
/// which made recoveries of a few ms read 0). On a machine shared with other jobs it
/// is far steadier than wall time; under `taskset -c 0` it is the work done.
#[cfg(all(target_os = "linux", target_pointer_width = "64"))]
fn cpu_s() -> f64 {
    #[repr(C)]
    struct Timespec {
        tv_sec: i64,
        tv_nsec: i64,
    }
    extern "C" {
        fn clock_gettime(clock: i32, tp: *mut Timespec) -> i32;
    }
    const CLOCK_PROCESS_CPUTIME_ID: i32 = 2;
    let mut t = Timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: glibc/musl's clock_gettime writes one timespec (two 64-bit fields on
    // 64-bit Linux) into the pointer it is given, which points at `t`.
    let rc = unsafe { clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &mut t) };
    if rc == 0 {
        t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
    } else {
        0.0
    }
}

/// Elsewhere (other systems, 32-bit Linux): wall time since the first call.
#[cfg(not(all(target_os = "linux", target_pointer_width = "64")))]
fn cpu_s() -> f64 {
    static START: std::sync::OnceLock<Instant> = std::sync::OnceLock::new();
    START.get_or_init(Instant::now).elapsed().as_secs_f64()
}

/// Recovers a case; the CPU time of the recovery (s) and the score.
fn run_case(case: &Case) -> (f64, Result<Score, String>) {
    let c0 = cpu_s();
    let rec = recover_points(
        &case.easting_m,
        &case.northing_m,
        Some(&case.height_m),
        case.sigma_m.as_deref(),
        &RecoverOptions::default(),
    );
    let secs = cpu_s() - c0;
    (secs, rec.map(|r| zoo::score(&case.truth, &r.alignment)).map_err(|e| e.to_string()))
}

pub fn main() {
    // RUST_LOG=trasse_recover::decisions=debug prints the recovery's traces.
    env_logger::Builder::from_default_env().format_timestamp(None).format_target(false).init();
    let args = match parse_args() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("zoo: {e}");
            std::process::exit(2);
        }
    };
    let mut skipped = Vec::new();
    let mut entries: Vec<Entry> = zoo::families()
        .into_iter()
        .map(|f| Entry {
            name: f.name.clone(),
            about: f.about.clone(),
            identifiable: f.identifiable,
            source: Source::Zoo(f),
        })
        .collect();
    let wants_designs = args.families.as_ref().is_none_or(|f| {
        f.iter().any(|n| "design-".starts_with(n.trim_end_matches('*')) || n.starts_with("design"))
    });
    if wants_designs {
        entries.extend(designs(&mut skipped));
    }
    if let Some(want) = &args.families {
        let selected = |name: &str| {
            want.iter().any(|w| match w.strip_suffix('*') {
                Some(prefix) => name.starts_with(prefix),
                None => name == w,
            })
        };
        for w in want {
            if !entries.iter().any(|e| match w.strip_suffix('*') {
                Some(p) => e.name.starts_with(p),
                None => e.name == *w,
            }) {
                eprintln!("zoo: no family {w:?} (--list lists them)");
                std::process::exit(2);
            }
        }
        entries.retain(|e| selected(&e.name));
    }
    if args.list {
        for e in &entries {
            println!("{:<28} {}", e.name, e.about);
        }
        for s in &skipped {
            println!("skipped: {s}");
        }
        return;
    }
    let t_all = Instant::now();
    let cpu_all = cpu_s();
    let mut recovery_cpu_s = 0.0;
    let mut summaries = Vec::new();
    for e in &entries {
        println!("## {} — {}", e.name, e.about);
        let mut outs = Vec::new();
        for &seed in &args.seeds {
            let case = match e.case(seed) {
                Ok(c) => c,
                Err(err) => {
                    println!("  seed {seed}: no case: {err}");
                    continue;
                }
            };
            if let Some(dir) = &args.write_csv {
                write_case(dir, &case);
            }
            let (secs, result) = run_case(&case);
            recovery_cpu_s += secs;
            let out = Outcome { seed, points: case.len(), secs, result };
            println!("  {}", out.line(&case.parameters));
            outs.push(out);
        }
        if !outs.is_empty() {
            let failed: Vec<u64> = outs.iter().filter(|o| o.result.is_err()).map(|o| o.seed).collect();
            if !failed.is_empty() {
                println!("  failed seeds: {failed:?}");
            }
            summaries.push(summarise(&e.name, e.identifiable, &outs));
        }
    }
    let total = t_all.elapsed().as_secs_f64();
    let cpu_total = cpu_s() - cpu_all;
    println!();
    println!(
        "# Recovery on the scenario zoo: {} families × seeds {:?}, default options, {total:.1} s wall, \
         {cpu_total:.1} s CPU in all, {recovery_cpu_s:.1} s CPU of it in recovery",
        summaries.len(),
        args.seeds
    );
    print!("{}", table(&summaries, args.markdown));
    for s in &skipped {
        println!("skipped: {s}");
    }
}
