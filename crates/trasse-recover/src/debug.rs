//! Diagnostic traces of the recovery, written through the [`log`](https://docs.rs/log) crate at debug level
//! under three targets: [`DECISIONS`] (the recovery's decisions: smoothing, noise,
//! segmentation, model selection), [`FITS`] (one line per least-squares fit: points,
//! pieces, iterations, evaluations, time) and [`LM`] (one line per
//! Levenberg–Marquardt iteration). Without a logger, or with these targets off, each
//! check is one load of `log`'s level: the messages are never built. The `trasse`
//! binary prints them with `RUST_LOG`, e.g.
//! `RUST_LOG=trasse_recover::decisions=debug trasse recover track.csv --out out/`.

/// Target of the recovery's decisions.
pub(crate) const DECISIONS: &str = "trasse_recover::decisions";
/// Target of the one-line summary of every least-squares fit.
pub(crate) const FITS: &str = "trasse_recover::fits";
/// Target of every Levenberg–Marquardt iteration.
pub(crate) const LM: &str = "trasse_recover::lm";

/// Whether the recovery's decisions are traced.
pub(crate) fn enabled() -> bool {
    log::log_enabled!(target: DECISIONS, log::Level::Debug)
}

/// Whether every fit is traced.
pub(crate) fn fits() -> bool {
    log::log_enabled!(target: FITS, log::Level::Debug)
}

/// Whether every Levenberg–Marquardt iteration is traced.
pub(crate) fn lm_steps() -> bool {
    log::log_enabled!(target: LM, log::Level::Debug)
}

/// Logs the message as a decision when decisions are traced (built only then).
pub(crate) fn log(message: impl FnOnce() -> String) {
    if enabled() {
        log::debug!(target: DECISIONS, "{}", message());
    }
}
