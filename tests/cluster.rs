//! The example cluster manifests (`examples/cluster/`) parse and agree with `trasse
//! batch --shard`: the Kubernetes Indexed Job's completions, parallelism and `--shard
//! …/N`, the Slurm array's `--array=0-(N-1)` and `--shard …/N`; the command each runs
//! is one `trasse batch` accepts. (`kubectl apply --dry-run=client` and `sbatch
//! --test-only` are not available here.)

use std::path::{Path, PathBuf};
use std::process::Command;

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/cluster").join(name)
}

/// The shard count of a `--shard "$VAR/N"` argument in `text` that names `var`.
fn shard_count(text: &str, var: &str) -> u32 {
    let at =
        text.find(&format!("--shard \"${var}/")).unwrap_or_else(|| panic!("--shard \"${var}/N\" in {text}"));
    let rest = &text[at + format!("--shard \"${var}/").len()..];
    rest[..rest.find('"').expect("closing quote")].parse().expect("N is a number")
}

/// `trasse batch` takes the manifests' options with `--shard shard`: run with
/// `--help` appended it prints its help (clap rejects unknown options and bad values
/// before that).
fn batch_accepts_shard(shard: &str) {
    let options = [
        "/data/drives",
        "--out",
        "/data/network",
        "--db",
        "/data/network/network.gpkg",
        "--jobs",
        "2",
        "--quiet",
        "--shard",
        shard,
        "--summary",
        "s.json",
    ];
    let out =
        Command::new(env!("CARGO_BIN_EXE_trasse")).arg("batch").args(options).arg("--help").output().unwrap();
    assert!(out.status.success(), "{options:?}: {}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn the_kubernetes_indexed_job_runs_one_shard_per_index() {
    let text = std::fs::read_to_string(example("kubernetes-indexed-job.yaml")).unwrap();
    let job: serde_yaml_ng::Value = serde_yaml_ng::from_str(&text).unwrap();
    assert_eq!(job["apiVersion"].as_str(), Some("batch/v1"));
    assert_eq!(job["kind"].as_str(), Some("Job"));
    let spec = &job["spec"];
    assert_eq!(spec["completionMode"].as_str(), Some("Indexed"), "the index is the shard");
    let completions = spec["completions"].as_u64().unwrap();
    assert_eq!(spec["parallelism"].as_u64(), Some(completions));
    assert_eq!(spec["template"]["spec"]["restartPolicy"].as_str(), Some("Never"));
    let container = &spec["template"]["spec"]["containers"][0];
    assert!(container["image"].as_str().is_some_and(|i| !i.is_empty()));
    let script = container["args"][0].as_str().unwrap();
    assert!(script.starts_with("exec trasse batch "), "{script}");
    assert_eq!(u64::from(shard_count(script, "JOB_COMPLETION_INDEX")), completions);
    let mounts = container["volumeMounts"].as_sequence().unwrap();
    assert!(
        script.contains(mounts[0]["mountPath"].as_str().unwrap()),
        "the drives and outputs are on the volume"
    );
    batch_accepts_shard("0/4");
}

#[test]
fn the_slurm_array_runs_one_shard_per_task() {
    let path = example("slurm-array.sh");
    let text = std::fs::read_to_string(&path).unwrap();
    let array = text.lines().find_map(|l| l.strip_prefix("#SBATCH --array=")).expect("#SBATCH --array=");
    let (first, last) = array.split_once('-').expect("a range");
    assert_eq!(first, "0", "array indices start at 0, as --shard's do");
    let tasks = last.parse::<u32>().unwrap() + 1;
    assert_eq!(shard_count(&text, "SLURM_ARRAY_TASK_ID"), tasks);
    assert!(text.contains("exec trasse batch "));
    if let Ok(out) = Command::new("bash").arg("-n").arg(&path).output() {
        assert!(out.status.success(), "bash -n: {}", String::from_utf8_lossy(&out.stderr));
    }
    batch_accepts_shard("3/4");
}
