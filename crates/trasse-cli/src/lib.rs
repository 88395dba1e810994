//! The library half of the `trasse` binary: the format registry, the per-drive
//! pipeline (import → georeferencing → recovery → export) that `trasse convert`,
//! `trasse batch` and the benchmarks share, and the batch runner. It only wires the
//! stage crates together through their public APIs.

pub mod batch;
pub mod pipeline;
pub mod registry;

/// An error and its causes on one line, `outer: inner: …`. A cause whose text the
/// line already ends with is left out: I/O errors name their file and say why, and
/// also hand out the reason as their source.
pub fn error_text(e: &(dyn std::error::Error + 'static)) -> String {
    let mut s = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        let text = c.to_string();
        if !s.ends_with(&text) {
            s.push_str(": ");
            s.push_str(&text);
        }
        cause = c.source();
    }
    s
}

#[cfg(test)]
mod tests {
    use crate::pipeline::{Stage, StageError};

    #[test]
    fn error_text_names_each_reason_once() {
        let io = std::io::Error::new(std::io::ErrorKind::IsADirectory, "Is a directory");
        let source = trasse_core::Error::io("out/d.xml", io);
        assert_eq!(super::error_text(&source), "out/d.xml: Is a directory");
        let e = StageError { drive: "d".into(), stage: Stage::Export, source };
        assert_eq!(super::error_text(&e), "drive d: export failed: out/d.xml: Is a directory");
    }
}
