//! The scenario-zoo runner: recovers every family of `trasse_sim::zoo` (and drives
//! along the real LandXML designs under `../shared/data/real/landxml/`) for a range of
//! seeds with `recover_points` and the default options, and prints per family and seed,
//! then per family, what a road engineer asks of the result: are the elements right
//! (count and kind sequence), how much of the length has the true kind, the radius
//! errors of the arcs, the largest tangent-point error, the time per point and how
//! often the reported σ's cover the errors (|error| ≤ 2σ).
//!
//! ```text
//! cargo bench -p trasse-recover --bench zoo -- [--families a,b,pos-*] [--seeds 1-8] [--quick] [--markdown] [--list]
//! taskset -c 0 cargo run --release -p trasse-recover --example zoo -- --markdown
//! ```
//! `--quick`: seeds 1–2. A family name ending in `*` selects every family with that
//! prefix. Without `../shared` the real designs are skipped with a printed reason.

use std::path::Path;
use std::time::Instant;
use trasse_recover::{recover_points, RecoverOptions};
use trasse_sim::zoo::{self, Case, Score};

/// Real designs shorter than this are not driven, m.
const MIN_DESIGN_M: f64 = 300.0;

/// What the command line asked for.
struct Args {
    families: Option<Vec<String>>,
    seeds: Vec<u64>,
    markdown: bool,
    list: bool,
}

fn parse_seeds(text: &str) -> Result<Vec<u64>, String> {
    let mut out = Vec::new();
    for part in text.split(',') {
        let bad = || format!("--seeds: {part:?} is not a seed or a range like 1-8");
        match part.split_once('-') {
            Some((a, b)) => {
                let (a, b): (u64, u64) =
                    (a.trim().parse().map_err(|_| bad())?, b.trim().parse().map_err(|_| bad())?);
                if a > b {
                    return Err(bad());
                }
                out.extend(a..=b);
            }
            None => out.push(part.trim().parse().map_err(|_| bad())?),
        }
    }
    Ok(out)
}

fn parse_args() -> Result<Args, String> {
    let mut args = Args { families: None, seeds: (1..=8).collect(), markdown: false, list: false };
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        match a.as_str() {
            "--families" => {
                let v = it.next().ok_or("--families needs a comma-separated list")?;
                args.families = Some(v.split(',').map(|s| s.trim().to_string()).collect());
            }
            "--seeds" => args.seeds = parse_seeds(&it.next().ok_or("--seeds needs a range, e.g. 1-8")?)?,
            "--quick" => args.seeds = vec![1, 2],
            "--markdown" => args.markdown = true,
            "--list" => args.list = true,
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

/// One recovery.
struct Outcome {
    seed: u64,
    points: usize,
    secs: f64,
    result: Result<Score, String>,
}

fn run_case(case: &Case) -> (f64, Result<Score, String>) {
    let t0 = Instant::now();
    let rec = recover_points(
        &case.easting_m,
        &case.northing_m,
        Some(&case.height_m),
        case.sigma_m.as_deref(),
        &RecoverOptions::default(),
    );
    let secs = t0.elapsed().as_secs_f64();
    (secs, rec.map(|r| zoo::score(&case.truth, &r.alignment)).map_err(|e| e.to_string()))
}

fn percentile(v: &mut [f64], q: f64) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    Some(v[((v.len() - 1) as f64 * q).round() as usize])
}

fn fmt_opt(v: Option<f64>, digits: usize, unit: &str) -> String {
    v.map_or_else(|| "–".into(), |x| format!("{x:.digits$}{unit}"))
}

/// The summary of one family over its seeds.
struct Summary {
    name: String,
    identifiable: bool,
    points: String,
    exact: String,
    elements: String,
    kind_cover: String,
    on_straights: usize,
    radius: String,
    tangent: String,
    us_per_point: String,
    sigma: String,
    failed: usize,
}

fn summarise(entry: &Entry, outs: &[Outcome]) -> Summary {
    let ok: Vec<&Score> = outs.iter().filter_map(|o| o.result.as_ref().ok()).collect();
    let mut radius: Vec<f64> = ok.iter().flat_map(|s| s.radius_error_percent.iter().copied()).collect();
    let tp = ok
        .iter()
        .flat_map(|s| s.tangent_point_error_m.iter().copied())
        .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.max(v))));
    let covers: Vec<f64> = ok.iter().map(|s| s.kind_cover).collect();
    let (checks, within) = ok.iter().fold((0, 0), |a, s| (a.0 + s.sigma_checks, a.1 + s.sigma_within_2));
    let mut us: Vec<f64> = outs.iter().map(|o| 1e6 * o.secs / o.points.max(1) as f64).collect();
    let rec: Vec<usize> = ok.iter().map(|s| s.recovered_elements).collect();
    let truth = ok.first().map(|s| s.true_elements);
    let pts_min = outs.iter().map(|o| o.points).min().unwrap_or(0);
    let pts_max = outs.iter().map(|o| o.points).max().unwrap_or(0);
    Summary {
        name: entry.name.clone(),
        identifiable: entry.identifiable,
        points: if pts_min == pts_max { format!("{pts_min}") } else { format!("{pts_min}–{pts_max}") },
        exact: format!("{}/{}", ok.iter().filter(|s| s.sequence_right).count(), outs.len()),
        elements: match (truth, rec.iter().min(), rec.iter().max()) {
            (Some(t), Some(a), Some(b)) if a == b => format!("{t} → {a}"),
            (Some(t), Some(a), Some(b)) => format!("{t} → {a}–{b}"),
            _ => "–".into(),
        },
        kind_cover: if covers.is_empty() {
            "–".into()
        } else {
            let mean = covers.iter().sum::<f64>() / covers.len() as f64;
            let min = covers.iter().copied().fold(f64::INFINITY, f64::min);
            format!("{:.1} / {:.1}", 100.0 * mean, 100.0 * min)
        },
        on_straights: ok.iter().map(|s| s.curves_on_straights).sum(),
        radius: match (percentile(&mut radius, 0.5), radius.iter().copied().reduce(f64::max)) {
            (Some(p), Some(m)) => format!("{p:.3} / {m:.3}"),
            _ => "–".into(),
        },
        tangent: fmt_opt(tp, 2, ""),
        us_per_point: fmt_opt(percentile(&mut us, 0.5), 1, ""),
        sigma: if checks == 0 {
            "–".into()
        } else {
            format!("{:.0} ({checks})", 100.0 * within as f64 / checks as f64)
        },
        failed: outs.iter().filter(|o| o.result.is_err()).count(),
    }
}

const HEADER: [&str; 12] = [
    "family",
    "points",
    "exact seq.",
    "elements true → rec.",
    "kind cover % mean / min",
    "curves on straights",
    "radius err. % p50 / max",
    "TP err. max m",
    "µs/point p50",
    "σ cover % (checks)",
    "failed",
    "all identifiable",
];

fn row(s: &Summary) -> [String; 12] {
    [
        s.name.clone(),
        s.points.clone(),
        s.exact.clone(),
        s.elements.clone(),
        s.kind_cover.clone(),
        s.on_straights.to_string(),
        s.radius.clone(),
        s.tangent.clone(),
        s.us_per_point.clone(),
        s.sigma.clone(),
        s.failed.to_string(),
        if s.identifiable { "yes".into() } else { "no".into() },
    ]
}

fn print_table(rows: &[Summary], markdown: bool) {
    let cells: Vec<[String; 12]> = rows.iter().map(row).collect();
    if markdown {
        println!("| {} |", HEADER.join(" | "));
        println!("|{}", "---|".repeat(HEADER.len()));
        for c in &cells {
            println!("| {} |", c.join(" | "));
        }
        return;
    }
    let mut width: Vec<usize> = HEADER.iter().map(|h| h.chars().count()).collect();
    for c in &cells {
        for (w, s) in width.iter_mut().zip(c) {
            *w = (*w).max(s.chars().count());
        }
    }
    let line = |c: &[String]| {
        c.iter()
            .zip(&width)
            .map(|(s, w)| format!("{s}{}", " ".repeat(w - s.chars().count())))
            .collect::<Vec<_>>()
            .join("  ")
    };
    println!("{}", line(&HEADER.map(String::from)));
    for c in &cells {
        println!("{}", line(c));
    }
}

pub fn main() {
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
            let (secs, result) = run_case(&case);
            match &result {
                Ok(s) => println!(
                    "  seed {seed}: {} pts, {:.3} s ({:.1} µs/pt), {} → {} elements{}, kind cover {:.1} %, radius err. max {} %, TP err. max {} m, σ cover {} [{}]",
                    case.len(),
                    secs,
                    1e6 * secs / case.len() as f64,
                    s.true_elements,
                    s.recovered_elements,
                    if s.sequence_right { " (exact)" } else { "" },
                    100.0 * s.kind_cover,
                    fmt_opt(s.radius_error_percent.iter().copied().reduce(f64::max), 3, ""),
                    fmt_opt(s.tangent_point_error_m.iter().copied().reduce(f64::max), 2, ""),
                    fmt_opt(s.sigma_coverage().map(|c| 100.0 * c), 0, " %"),
                    case.parameters,
                ),
                Err(err) => println!("  seed {seed}: {} pts, {secs:.3} s, recovery failed: {err} [{}]", case.len(), case.parameters),
            }
            outs.push(Outcome { seed, points: case.len(), secs, result });
        }
        if !outs.is_empty() {
            let failed: Vec<u64> = outs.iter().filter(|o| o.result.is_err()).map(|o| o.seed).collect();
            if !failed.is_empty() {
                println!("  failed seeds: {failed:?}");
            }
            summaries.push(summarise(e, &outs));
        }
    }
    let total = t_all.elapsed().as_secs_f64();
    println!();
    println!(
        "# Recovery on the scenario zoo: {} families × seeds {:?}, default options, {total:.1} s in all",
        summaries.len(),
        args.seeds
    );
    print_table(&summaries, args.markdown);
    for s in &skipped {
        println!("skipped: {s}");
    }
}
