//! `trasse batch DRIVES_ROOT --out DIR`: every drive under a root, in parallel, into
//! per-drive files and one GeoPackage network database; unchanged drives are skipped.

use super::convert::{progress_bar, SettingsArgs};
use super::BadInput;
use std::path::PathBuf;
use trasse_cli::batch::{run_batch, BatchOptions, DriveResult, Status};

/// Arguments of `trasse batch`.
#[derive(clap::Args)]
#[command(
    after_long_help = "Finds every drive under DRIVES_ROOT (a directory with a drive.toml, a comma2k19 \
segment, or files of the default name patterns), converts the drives in parallel into DIR/<drive id>.* and \
upserts each into the GeoPackage --db in its own transaction. A drive whose input files (the logs, \
drive.toml and van profile it reads; SHA-256) and settings equal those recorded in the database's drives \
table, and whose files are all in DIR, is skipped. \
A failing drive never stops the others. An interrupted run leaves the database as of the last committed \
drive; run again to finish. Writes the run summary to DIR/batch-summary-<time>-<pid>.json and its copy DIR/batch-summary.json (or to \
--summary) and exits 1 when any drive failed. Concurrent runs on one --db take turns on it (a lock file .<db name>.lock beside the database); \
temporary files of killed runs are removed. --jobs is capped at 8 per CPU. With --shard I/N the run takes only the drives whose \
drive id falls in shard I of N (a stable hash of the id), so that N workers — a Kubernetes Indexed Job, a Slurm array, see \
examples/cluster/ — convert every drive exactly once.\n\nExamples:\n  trasse batch drives/ --out network/ --jobs 2\n  \
trasse batch drives/ --out network/ --shard \"$SLURM_ARRAY_TASK_ID/4\""
)]
pub struct Args {
    /// Directory searched (recursively) for drives
    pub root: PathBuf,
    /// Output directory of the per-drive files
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// The GeoPackage network database (default DIR/network.gpkg)
    #[arg(long, value_name = "FILE.gpkg")]
    pub db: Option<PathBuf>,
    /// Worker threads (default: the number of CPUs)
    #[arg(long, short, value_name = "N")]
    pub jobs: Option<usize>,
    #[command(flatten)]
    pub settings: SettingsArgs,
    /// Per-drive exporters besides the database, comma-separated (see `trasse formats`)
    #[arg(long, value_name = "LIST", value_delimiter = ',', default_values_t = ["landxml", "gdf", "adas", "report"].map(String::from))]
    pub format: Vec<String>,
    /// Convert every drive, changed or not
    #[arg(long)]
    pub force: bool,
    /// Only shard I of N (0 ≤ I < N) of the drives, assigned by drive id: N workers with
    /// --shard 0/N … N-1/N on one database convert every drive exactly once
    /// (a Kubernetes Indexed Job's JOB_COMPLETION_INDEX, a Slurm array's SLURM_ARRAY_TASK_ID)
    #[arg(long, value_name = "I/N", value_parser = trasse_cli::batch::Shard::parse)]
    pub shard: Option<trasse_cli::batch::Shard>,
    /// Where to write the JSON run summary (default DIR/batch-summary-<time>-<pid>.json,
    /// copied to DIR/batch-summary.json)
    #[arg(long, value_name = "FILE")]
    pub summary: Option<PathBuf>,
    /// Print the JSON run summary on stdout instead of one line per drive
    #[arg(long)]
    pub json: bool,
    /// No progress bar and no per-drive lines
    #[arg(long, short)]
    pub quiet: bool,
}

/// Exit status for a run in which some drive failed (the summary says which).
#[derive(Debug, thiserror::Error)]
#[error("{failed} of {drives} drives failed (see {summary})")]
pub struct DrivesFailed {
    /// Failed drives.
    pub failed: usize,
    /// All drives.
    pub drives: usize,
    /// The summary file.
    pub summary: String,
}

/// More worker threads per CPU than this only wait on each other: `--jobs` is capped.
const MAX_JOBS_PER_CPU: usize = 8;

/// `batch-summary-<UTC yyyymmddThhmmssZ>-<pid>.json`: a name no other run shares.
fn run_summary_name() -> String {
    let now = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs());
    let (date, time) = trasse_core::calendar::utc_date_time(now as i64);
    format!("batch-summary-{}T{}Z-{}.json", date.replace('-', ""), time.replace(':', ""), std::process::id())
}

fn line(r: &DriveResult) -> String {
    let id = r.drive_id.as_deref().unwrap_or("?");
    match r.status {
        Status::Converted => format!(
            "converted {} ({id}): {} elements in {:.2} s",
            r.dir.display(),
            r.elements.unwrap_or(0),
            r.seconds
        ),
        Status::Skipped => format!("skipped   {} ({id}): unchanged", r.dir.display()),
        Status::Failed => {
            format!("FAILED    {} ({id}): {}", r.dir.display(), r.error.as_deref().unwrap_or(""))
        }
    }
}

pub fn run(args: &Args) -> anyhow::Result<()> {
    if !args.root.is_dir() {
        return Err(BadInput(format!("{}: not a directory", args.root.display())).into());
    }
    super::check_out_dir(&args.out)?;
    if args.jobs == Some(0) {
        return Err(BadInput("--jobs must be at least 1".into()).into());
    }
    let settings = args.settings.to_settings()?;
    let formats: Vec<String> = args.format.iter().filter(|f| f.as_str() != "gpkg").cloned().collect();
    trasse_cli::pipeline::check_formats(&trasse_cli::registry::build(), &formats).map_err(BadInput)?;
    let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
    let max_jobs = MAX_JOBS_PER_CPU * cpus;
    let jobs = match args.jobs {
        Some(j) if j > max_jobs => {
            eprintln!(
                "warning: --jobs {j} is more than {MAX_JOBS_PER_CPU} per CPU ({cpus} CPUs): {max_jobs} jobs are used"
            );
            max_jobs
        }
        Some(j) => j,
        None => cpus,
    };
    let options = BatchOptions {
        root: args.root.clone(),
        out_dir: args.out.clone(),
        db: args.db.clone().unwrap_or_else(|| args.out.join("network.gpkg")),
        jobs,
        formats,
        settings,
        force: args.force,
        shard: args.shard,
    };
    let bar = progress_bar(trasse_cli::batch::drives_of(&options)?.0.len() as u64, args.quiet);
    bar.set_prefix("drives");
    let verbose = !args.quiet && !args.json;
    let summary = run_batch(&options, &|r| {
        bar.inc(1);
        if verbose {
            bar.suspend(|| eprintln!("{}", line(r)));
        }
    })
    .map_err(|e| anyhow::anyhow!("batch {}: {e}", args.root.display()))?;
    bar.finish_and_clear();
    let text = serde_json::to_string_pretty(&summary)? + "\n";
    let path = match &args.summary {
        Some(p) => p.clone(),
        None => {
            // Each run's own summary, so that concurrent or later runs into the same DIR
            // keep every one; batch-summary.json is a copy of the latest.
            let own = args.out.join(run_summary_name());
            trasse_core::atomic::write_bytes_atomically(&own, text.as_bytes())?;
            trasse_core::atomic::write_bytes_atomically(
                &args.out.join("batch-summary.json"),
                text.as_bytes(),
            )?;
            own
        }
    };
    trasse_core::atomic::write_bytes_atomically(&path, text.as_bytes())?;
    if args.json {
        print!("{text}");
    } else if !args.quiet {
        let shard = summary.shard.map_or(String::new(), |s| {
            format!(
                " of shard {}/{} ({} drives in other shards)",
                s.index,
                s.count,
                summary.other_shards_drives.unwrap_or(0)
            )
        });
        println!(
            "{} drives{shard}: {} converted, {} skipped, {} failed in {:.2} s ({} jobs); summary {}",
            summary.drives,
            summary.converted,
            summary.skipped,
            summary.failed,
            summary.seconds,
            summary.jobs,
            path.display()
        );
    }
    if summary.failed > 0 {
        return Err(DrivesFailed {
            failed: summary.failed,
            drives: summary.drives,
            summary: path.display().to_string(),
        }
        .into());
    }
    Ok(())
}
