//! Diagnostic traces of the recovery on stderr, each switched on by an environment
//! variable: `TRASSE_DEBUG_RECOVER` (the recovery's decisions), `TRASSE_DEBUG_FIT`
//! (one line per least-squares fit: points, pieces, iterations, evaluations, time) and
//! `TRASSE_DEBUG_LM` (one line per Levenberg–Marquardt iteration). The variables are
//! read once: hot loops only test a cached flag.

use std::sync::OnceLock;

/// The traces that are on.
struct Flags {
    recover: bool,
    fits: bool,
    lm_steps: bool,
}

fn flags() -> &'static Flags {
    static FLAGS: OnceLock<Flags> = OnceLock::new();
    FLAGS.get_or_init(|| {
        let on = |name: &str| std::env::var_os(name).is_some();
        Flags {
            recover: on("TRASSE_DEBUG_RECOVER"),
            fits: on("TRASSE_DEBUG_FIT"),
            lm_steps: on("TRASSE_DEBUG_LM"),
        }
    })
}

/// Whether the recovery's decisions are traced (`TRASSE_DEBUG_RECOVER`).
pub(crate) fn enabled() -> bool {
    flags().recover
}

/// Whether every fit is traced (`TRASSE_DEBUG_FIT`).
pub(crate) fn fits() -> bool {
    flags().fits
}

/// Whether every Levenberg–Marquardt iteration is traced (`TRASSE_DEBUG_LM`).
pub(crate) fn lm_steps() -> bool {
    flags().lm_steps
}

/// Writes the message to stderr when the recovery's decisions are traced (built only
/// then).
pub(crate) fn log(message: impl FnOnce() -> String) {
    if enabled() {
        eprintln!("{}", message());
    }
}
