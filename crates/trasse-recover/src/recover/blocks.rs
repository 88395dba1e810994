//! Long tracks in overlapping blocks: every block is recovered on its own (segmentation,
//! sequential initialisation, fit and model selection, in parallel), the blocks are
//! joined where both found the same piece boundary in their overlap, and one global
//! fit settles the joined chain.
//!
//! Why: model selection on a whole chain confirms its edits by global fits, and one
//! trouble spot (a fit that crawls, an edit that throws the chain downstream off the
//! data) costs iterations of the whole track. The longer the track, the more such
//! spots, so time grew faster than the number of points. A block bounds what one spot
//! costs, and the joined chain starts the global fit next to its optimum (one
//! iteration on the benchmark's 1 M points). Measured with `examples/bench_once`
//! pinned to one core (`taskset -c 0`): 300 k points 4.4 s whole, 2.8–3.1 s in blocks;
//! 1 M points 25–28 s whole, 8.7–9.4 s in blocks, as close to the design (0.031 m).

use super::{bin, cell_sigmas, fit_with_fallback, inv_sigmas, settle_model, Fitted, Observed, Prepared};
use crate::arclength::Cleaned;
use crate::chain::{Chain, Piece};
use crate::curvature::CurveSeries;
use crate::fit::{retrack, tracker, Points, Tracker};
use crate::RecoverOptions;
use rayon::prelude::*;
use trasse_core::ElementKind;

/// Overlap beyond each hand-over station, m: several elements of context, so that
/// both blocks see the pieces around the join as well as a whole-track fit would
/// (each block's own ends are handled like a drive that starts or ends mid-element).
const OVERLAP_M: f64 = 1500.0;

/// Farthest from its hand-over station that a join may lie, m.
const JOIN_WITHIN_M: f64 = 0.5 * OVERLAP_M;

/// Piece boundaries of two blocks closer than this are the same boundary, m.
const SAME_BOUNDARY_M: f64 = 5.0;

/// One recovered block: its fit and where its points start (index and station).
struct Block {
    fitted: Fitted,
    first_point: usize,
    station0_m: f64,
}

impl Block {
    /// The block's pieces and the station of its start.
    fn placed(&self) -> (&[Piece], f64) {
        (&self.fitted.chain.pieces, self.station0_m)
    }
}

/// Where two neighbouring blocks join: the earlier keeps its pieces before `before`,
/// the later its pieces from `after` on; `merged` is a line both found across the
/// hand-over, which takes the earlier's start and the later's end.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Join {
    before: usize,
    after: usize,
    merged: Option<Piece>,
}

/// The whole track's model from blocks, or `None` when the track is short enough to
/// be recovered whole, or two blocks found no common boundary to join at (then the
/// caller recovers it whole). `fit_var`: what a right alignment leaves
/// ([`super::fit_noise_variance`]), for each block's fallback.
pub(super) fn fit_in_blocks(prep: &Prepared, opts: &RecoverOptions, fit_var: f64) -> Option<Fitted> {
    let n = prep.c.e.len();
    if opts.block_points == 0 || n <= opts.block_points {
        return None;
    }
    let stations = &prep.obs.stations;
    let count = n.div_ceil(opts.block_points);
    let handovers: Vec<f64> = (1..count).map(|j| stations[j * n / count]).collect();
    let ranges: Vec<(usize, usize)> = (0..count)
        .map(|j| {
            let a = if j == 0 { 0 } else { stations.partition_point(|&s| s < handovers[j - 1] - OVERLAP_M) };
            let b =
                if j + 1 == count { n } else { stations.partition_point(|&s| s <= handovers[j] + OVERLAP_M) };
            (a, b)
        })
        .collect();
    let t0 = std::time::Instant::now();
    let blocks: Vec<Block> = ranges
        .par_iter()
        .map(|&(a, b)| {
            let t = std::time::Instant::now();
            let sub = block_of(prep, a, b);
            let fitted = fit_with_fallback(&sub, opts, fit_var);
            crate::debug::log(|| {
                let secs = t.elapsed().as_secs_f64();
                format!("block of points {a}..{b}: {} pieces, {secs:.3} s", fitted.chain.pieces.len())
            });
            Block { fitted, first_point: a, station0_m: stations[a] }
        })
        .collect();
    crate::debug::log(|| format!("{count} blocks recovered in {:.3} s", t0.elapsed().as_secs_f64()));
    let mut joins = Vec::with_capacity(count - 1);
    for (j, &at) in handovers.iter().enumerate() {
        let Some(join) = join(blocks[j].placed(), blocks[j + 1].placed(), at) else {
            crate::debug::log(|| format!("blocks {j} and {} have no common boundary near {at:.0} m", j + 1));
            return None;
        };
        joins.push(join);
    }
    let Some((mut chain, from)) = joined_chain(&blocks, &joins) else {
        crate::debug::log(|| "block joins overlap: recovered whole".into());
        return None;
    };
    let trackers: Option<Vec<Tracker>> =
        blocks.iter().map(|b| tracker(&b.fitted.chain, &b.fitted.out.eval, &b.fitted.setup)).collect();
    if let Some(trackers) = trackers {
        // Each block's pieces re-aimed at the states of their own block: the joined
        // chain rolls out from the first block's start, and a join a few millimetres and
        // microradians off would otherwise rotate the blocks behind it off the data.
        let tr = Tracker::gather(&trackers, &from);
        let identity: Vec<Option<usize>> = (0..chain.pieces.len()).map(Some).collect();
        retrack(&mut chain, &tr, &identity);
    }
    let feet = joined_feet(prep, &blocks, &chain, &from);
    let inv_sigma = inv_sigmas(&prep.c);
    let pts = Points { e: &prep.c.e, n: &prep.c.n, inv_sigma: &inv_sigma };
    let idx: Vec<usize> = (0..n).collect();
    Some(Fitted { blocks: count, ..settle_model((&pts, &idx), opts, chain, feet, false, false) })
}

/// The points `a..b` of a prepared track as a track of their own, stations from its
/// first point (the smoothing and the noise levels stay those of the whole track).
fn block_of(prep: &Prepared, a: usize, b: usize) -> Prepared {
    let (c, obs) = (&prep.c, &prep.obs);
    let s0 = obs.stations[a];
    let shifted = |v: &[f64]| v[a..b].iter().map(|s| s - s0).collect::<Vec<f64>>();
    let stations = shifted(&obs.stations);
    let curve = CurveSeries {
        station_m: shifted(&obs.curve.station_m),
        heading_rad: obs.curve.heading_rad[a..b].to_vec(),
        curvature_per_m: obs.curve.curvature_per_m[a..b].to_vec(),
    };
    let kappa_cells = bin(&stations, &curve.curvature_per_m, prep.step);
    let sigma_cells = cell_sigmas(&kappa_cells, prep.sigma_k, prep.lag);
    Prepared {
        origin: prep.origin,
        c: Cleaned {
            e: c.e[a..b].to_vec(),
            n: c.n[a..b].to_vec(),
            h: c.h[a..b].to_vec(),
            w: c.w[a..b].to_vec(),
            first_index: c.first_index[a..b].to_vec(),
        },
        obs: Observed { stations, curve, ..*obs },
        kappa_cells,
        sigma_cells,
        ..*prep
    }
}

/// Where two neighbouring blocks join near the hand-over station `at_m`, each given by
/// its pieces and the station of its start: the boundary both have within
/// [`SAME_BOUNDARY_M`] between pieces of the same kinds, nearest `at_m`; failing that,
/// a line both have across `at_m`.
fn join((pa, a0): (&[Piece], f64), (pb, b0): (&[Piece], f64), at_m: f64) -> Option<Join> {
    let global = |pieces: &[Piece], mut s: f64| -> Vec<f64> {
        let mut out = Vec::with_capacity(pieces.len() + 1);
        out.push(s);
        for p in pieces {
            s += p.length_m;
            out.push(s);
        }
        out
    };
    let (sa, sb) = (global(pa, a0), global(pb, b0));
    let mut best: Option<(f64, Join)> = None;
    for i in 1..pa.len() {
        if (sa[i] - at_m).abs() > JOIN_WITHIN_M {
            continue;
        }
        for k in 1..pb.len() {
            let same = (sa[i] - sb[k]).abs() < SAME_BOUNDARY_M
                && pa[i - 1].kind == pb[k - 1].kind
                && pa[i].kind == pb[k].kind;
            let off = (sa[i] - at_m).abs() + (sa[i] - sb[k]).abs();
            if same && best.is_none_or(|(d, _)| off < d) {
                best = Some((off, Join { before: i, after: k, merged: None }));
            }
        }
    }
    if let Some((_, j)) = best {
        return Some(j);
    }
    let covering = |s: &[f64], pieces: &[Piece]| {
        let k = s.partition_point(|&v| v <= at_m).checked_sub(1)?;
        (k < pieces.len() && pieces[k].kind == ElementKind::Line).then_some(k)
    };
    let (i, k) = (covering(&sa, pa)?, covering(&sb, pb)?);
    let line = Piece { kind: ElementKind::Line, length_m: sb[k + 1] - sa[i], kappa: 0.0 };
    Some(Join { before: i, after: k + 1, merged: Some(line) })
}

/// The joined chain, and for each of its pieces the block and the block's piece it
/// came from (a merged line: the earlier block's line); `None` when a block would
/// give no piece (its two joins crossed: blocks shorter than their overlaps).
fn joined_chain(blocks: &[Block], joins: &[Join]) -> Option<(Chain, Vec<(usize, usize)>)> {
    let mut pieces = vec![];
    let mut from = vec![];
    let mut first = 0;
    for (j, blk) in blocks.iter().enumerate() {
        let end = joins.get(j).map_or(blk.fitted.chain.pieces.len(), |jn| jn.before);
        if end <= first {
            return None;
        }
        for k in first..end {
            pieces.push(blk.fitted.chain.pieces[k]);
            from.push((j, k));
        }
        if let Some(jn) = joins.get(j) {
            if let Some(line) = jn.merged {
                pieces.push(line);
                from.push((j, jn.before));
            }
            first = jn.after;
        }
    }
    Some((Chain::new(blocks[0].fitted.chain.start, pieces), from))
}

/// Foot stations on the joined chain: each point's foot in the block whose part of the
/// chain holds it, moved by where that part starts in the joined chain.
fn joined_feet(prep: &Prepared, blocks: &[Block], chain: &Chain, from: &[(usize, usize)]) -> Vec<f64> {
    let stations = chain.stations();
    // For each block: the first joined piece it gave, and the shift of its stations.
    let mut shift = vec![0.0; blocks.len()];
    let mut ends = vec![f64::INFINITY; blocks.len()];
    for (k, &(j, i)) in from.iter().enumerate() {
        if k == 0 || from[k - 1].0 != j {
            let own = blocks[j].fitted.chain.pieces[..i].iter().map(|p| p.length_m).sum::<f64>();
            shift[j] = stations[k] - own;
            if j > 0 {
                ends[j - 1] = blocks[j].station0_m + own;
            }
        }
    }
    let mut j = 0;
    let mut last = f64::NEG_INFINITY;
    (0..prep.c.e.len())
        .map(|p| {
            // (A merged line can reach past the end of the earlier block's points.)
            while j + 1 < blocks.len()
                && (prep.obs.stations[p] >= ends[j]
                    || p >= blocks[j].first_point + blocks[j].fitted.feet.len())
            {
                j += 1;
            }
            let blk = &blocks[j];
            // (Every point lies in its block; the smoothed station is the fallback.)
            let foot = p
                .checked_sub(blk.first_point)
                .and_then(|i| blk.fitted.feet.get(i))
                .map_or(prep.obs.stations[p], |f| f + shift[j]);
            last = last.max(foot);
            last
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn piece(kind: ElementKind, length_m: f64) -> Piece {
        let kappa = if kind == ElementKind::Line { 0.0 } else { 1e-3 };
        Piece { kind, length_m, kappa }
    }

    #[test]
    fn blocks_join_at_the_common_boundary_nearest_the_hand_over() {
        use ElementKind::{Arc, Clothoid, Line};
        // Block a from station 0: line 1000, clothoid 100, arc 200, clothoid 100, line 1200.
        let a = [
            piece(Line, 1000.0),
            piece(Clothoid, 100.0),
            piece(Arc, 200.0),
            piece(Clothoid, 100.0),
            piece(Line, 1200.0),
        ];
        // Block b from station 900 sees the same road, its boundaries 1–3 m off,
        // except that it took the first clothoid for a jump (line → arc at 1098 m).
        let b = [piece(Line, 198.0), piece(Arc, 203.0), piece(Clothoid, 101.0), piece(Line, 1100.0)];
        // Near 1100 m only the boundary at ~1300 m (arc → clothoid) is common.
        assert_eq!(join((&a, 0.0), (&b, 900.0), 1100.0), Some(Join { before: 3, after: 2, merged: None }));
        // Near 1450 m the clothoid → line boundary (1400 / 1402 m) is nearer.
        assert_eq!(join((&a, 0.0), (&b, 900.0), 1450.0), Some(Join { before: 4, after: 3, merged: None }));
        // Boundaries farther than JOIN_WITHIN_M from the hand-over do not count: in the
        // middle of the last line, the line both have there is merged.
        let got = join((&a, 0.0), (&b, 900.0), 2300.0).expect("a line across the hand-over");
        assert_eq!((got.before, got.after), (4, 4));
        let line = got.merged.expect("merged line");
        assert_eq!(line.kind, Line);
        assert!(
            (line.length_m - (2502.0 - 1400.0)).abs() < 1e-9,
            "from a's start to b's end: {}",
            line.length_m
        );
        // Nothing in common: no join.
        let c = [piece(Arc, 3000.0)];
        assert_eq!(join((&a, 0.0), (&c, 900.0), 2300.0), None);
    }
}
