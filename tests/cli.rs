//! End-to-end tests of the `trasse` binary: exit codes and messages a script relies on.

use std::process::Command;

fn trasse(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_trasse")).args(args).output().expect("trasse runs")
}

#[test]
fn formats_lists_both_directions() {
    let out = trasse(&["formats"]);
    assert_eq!(out.status.code(), Some(0));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("Importers (read):") && text.contains("Exporters (write):"), "{text}");
}

#[test]
fn bad_usage_exits_2() {
    assert_eq!(trasse(&["no-such-command"]).status.code(), Some(2));
    assert_eq!(trasse(&["simulate"]).status.code(), Some(2), "missing --track/--out");
}

#[test]
fn missing_track_file_is_bad_input_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("d");
    let out = trasse(&["simulate", "--track", "no/such/track.toml", "--out", out_dir.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("no/such/track.toml"), "{err}");
    assert!(!out_dir.exists(), "nothing written on failure");
}
