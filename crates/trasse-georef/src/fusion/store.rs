//! The forward pass of the fusion filter as its RTS pass needs it, stored compactly: the
//! transition's twelve entries that differ from the identity instead of all 64, and the
//! filtered state only at the epochs an update changed — elsewhere it is the predicted
//! state, bit for bit (one epoch in ten has a fix at 1 Hz fixes and 10 Hz epochs). As
//! [`Step`]s the 36 000 epochs of a 60-minute drive took 46 MB, and the kernel's fresh
//! pages for them cost more than the arithmetic on them.

use super::{BIAS, E, GE, GN, GS, MS, N, NS, PSI, SCALE, VS};
use crate::kalman::Step;

/// The entries of the transition that `propagate` sets; every other is the identity's.
const F_ENTRIES: [(usize, usize); 12] = [
    (E, PSI),
    (E, BIAS),
    (E, SCALE),
    (E, GS),
    (N, PSI),
    (N, BIAS),
    (N, SCALE),
    (N, GS),
    (PSI, BIAS),
    (PSI, GS),
    (GE, GE),
    (GN, GN),
];

/// One epoch's prediction and where its filtered state is.
struct Predicted {
    f: [f64; 12],
    x: VS,
    p: MS,
    /// Index into [`Steps::filtered`]; `None`: no update changed the prediction.
    filtered: Option<u32>,
}

/// The forward pass, epoch by epoch.
pub(super) struct Steps {
    predicted: Vec<Predicted>,
    filtered: Vec<(VS, MS)>,
}

/// The transition with the entries `f` (in [`F_ENTRIES`] order), else the identity.
fn dense(f: &[f64; 12]) -> MS {
    let mut m = MS::identity();
    for (v, &(r, c)) in f.iter().zip(&F_ENTRIES) {
        m[(r, c)] = *v;
    }
    m
}

impl Steps {
    /// Room for `n` epochs (the updated ones are few and grow as needed).
    pub(super) fn with_capacity(n: usize) -> Self {
        Steps { predicted: Vec::with_capacity(n), filtered: Vec::new() }
    }

    /// Appends an epoch: transition `f` (of the form [`F_ENTRIES`] describes), the
    /// prediction, and the filtered state when an update changed it.
    pub(super) fn push(&mut self, f: &MS, x_pred: VS, p_pred: MS, filtered: Option<(VS, MS)>) {
        let compact = F_ENTRIES.map(|(r, c)| f[(r, c)]);
        debug_assert!(
            dense(&compact).iter().zip(f.iter()).all(|(a, b)| a.to_bits() == b.to_bits()),
            "the transition has an entry outside F_ENTRIES"
        );
        let filtered = filtered.map(|s| {
            self.filtered.push(s);
            (self.filtered.len() - 1) as u32
        });
        self.predicted.push(Predicted { f: compact, x: x_pred, p: p_pred, filtered });
    }

    /// Number of epochs.
    pub(super) fn len(&self) -> usize {
        self.predicted.len()
    }

    /// The filtered state and covariance of epoch `k`.
    pub(super) fn filtered(&self, k: usize) -> (&VS, &MS) {
        let s = &self.predicted[k];
        match s.filtered {
            Some(i) => {
                let (x, p) = &self.filtered[i as usize];
                (x, p)
            }
            None => (&s.x, &s.p),
        }
    }

    /// Epoch `k` as the RTS pass reads it.
    pub(super) fn step(&self, k: usize) -> Step<NS> {
        let s = &self.predicted[k];
        let (x_filt, p_filt) = self.filtered(k);
        Step { f: dense(&s.f), x_pred: s.x, p_pred: s.p, x_filt: *x_filt, p_filt: *p_filt }
    }
}
