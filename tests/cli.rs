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

#[test]
fn an_output_of_the_wrong_kind_is_bad_input_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("a-file");
    std::fs::write(&file, "keep me").unwrap();
    let (f, d) = (file.to_str().unwrap(), dir.path().to_str().unwrap());
    let drive = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/drives/short");
    let cases: [(&[&str], String); 6] = [
        (&["convert", drive, "--out", f], format!("--out {f}: exists and is not a directory")),
        (&["batch", drive, "--out", f], format!("--out {f}: exists and is not a directory")),
        (&["recover", f, "--out", f], format!("--out {f}: exists and is not a directory")),
        (&["georef", drive, "--out", d], format!("--out {d}: is a directory")),
        (
            &["georef", drive, "--out", &format!("{d}/t.csv"), "--report", d],
            format!("--report {d}: is a directory"),
        ),
        (&["calibrate", drive, "--out", d], format!("--out {d}: is a directory")),
    ];
    for (args, message) in cases {
        let out = trasse(args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(&message), "{args:?}: {err}");
    }
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "keep me");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "nothing written");
}
