//! The vertical profile from heights along the recovered stationing (beyond the
//! thesis; element formulas §2.2.3, eq. 2.31–2.37): grades joined by symmetric
//! parabolic vertical curves centred on the PVIs.
//!
//! Structure from the grade diagram `dh/ds` of a smoothing spline (constant on
//! grades, linear through a vertical curve, segmented like κ(s)), then least squares
//! on the heights for every PVI's station, elevation and curve length together. The
//! height at `s` is the PVI polyline plus, within each curve, the parabola's offset
//! `Δg·(L/2 − |s − sᵥ|)²/(2L)` (eq. 2.36 seen from the PVI), so a point depends on
//! four consecutive PVIs only: the normal matrix is banded and solved in O(n).

use crate::banded::BandedSym;
use crate::segment::{local_noise_sigma, noise_sigma, segment};
use crate::spline::{smooth_pair_interior, SmoothingChoice};
use trasse_core::{ElementKind, Profile, Pvi};

/// Parameters per PVI: station, elevation, curve length.
const NP: usize = 3;

/// Height of the profile `pvis` (station, elevation, curve length) at `s`, using only
/// the PVIs around segment `j` (`s` in `[s_j, s_{j+1}]`).
fn height_local(p: &[[f64; 3]], j: usize, s: f64) -> f64 {
    height_and_gradient(p, j, s, &mut [0.0; 4 * NP])
}

/// [`height_local`] and its derivatives by the parameters of PVIs `j−1..=j+2`, in
/// `grad[(v − j + 1)·NP + c]` (slots of PVIs outside the profile stay zero).
///
/// With `Δᵢ = sᵢ₊₁ − sᵢ` and the grade `gᵢ = (zᵢ₊₁ − zᵢ)/Δᵢ`: `∂gᵢ/∂zᵢ₊₁ = 1/Δᵢ`,
/// `∂gᵢ/∂zᵢ = −1/Δᵢ`, `∂gᵢ/∂sᵢ = gᵢ/Δᵢ`, `∂gᵢ/∂sᵢ₊₁ = −gᵢ/Δᵢ`; a curve's offset
/// `Δg·u²/(2L)` with `u = L/2 − |s − sᵥ|` adds `u(L − u)/(2L²)·Δg` by `L` and
/// `sign(s − sᵥ)·u/L·Δg` by `sᵥ`.
fn height_and_gradient(p: &[[f64; 3]], j: usize, s: f64, grad: &mut [f64; 4 * NP]) -> f64 {
    let n = p.len();
    grad.fill(0.0);
    let slot = |v: usize, c: usize| (v + 1 - j) * NP + c;
    let delta = |i: usize| p[i + 1][0] - p[i][0];
    let grade = |i: usize| (p[i + 1][1] - p[i][1]) / delta(i);
    // factor·∂gᵢ into the gradient.
    let add_grade = |grad: &mut [f64; 4 * NP], i: usize, factor: f64| {
        let (d, g) = (delta(i), grade(i));
        grad[slot(i, 1)] -= factor / d;
        grad[slot(i + 1, 1)] += factor / d;
        grad[slot(i, 0)] += factor * g / d;
        grad[slot(i + 1, 0)] -= factor * g / d;
    };
    let g_j = grade(j);
    let mut z = p[j][1] + g_j * (s - p[j][0]);
    grad[slot(j, 1)] += 1.0;
    grad[slot(j, 0)] -= g_j;
    add_grade(grad, j, s - p[j][0]);
    for v in [j, j + 1] {
        if v == 0 || v + 1 >= n {
            continue;
        }
        let l = p[v][2];
        let d = (s - p[v][0]).abs();
        if l > 0.0 && d < 0.5 * l {
            let u = 0.5 * l - d;
            let q = u * u / (2.0 * l);
            let dg = grade(v) - grade(v - 1);
            z += dg * q;
            add_grade(grad, v, q);
            add_grade(grad, v - 1, -q);
            grad[slot(v, 2)] += dg * u * (l - u) / (2.0 * l * l);
            grad[slot(v, 0)] += dg * (u / l) * (s - p[v][0]).signum();
        }
    }
    z
}

/// Fitted profile and its a-posteriori σ of unit weight, m.
#[derive(Debug, Clone, PartialEq)]
pub struct FittedProfile {
    /// The profile (with σ of every PVI elevation).
    pub profile: Profile,
    /// RMS of the height residuals, m.
    pub residual_rms_m: f64,
}

/// Smallest grade change a PVI keeps by default, as a fraction (0.1 %): below what a
/// designer draws (RAS-L and AASHTO design grades in steps of 0.1 % or coarser), and
/// above the 0.03–0.07 % that a van's height noise made PVIs change by.
pub const MIN_GRADE_CHANGE: f64 = 0.001;

/// Grade changes below this many σ are not significant (two-sided, 0.27 %).
const GRADE_CHANGE_Z: f64 = 3.0;

/// Recovers a profile from heights `h` at stations `s` (sorted), weights `w = 1/σ²`,
/// with PVIs of grade changes below [`MIN_GRADE_CHANGE`] merged.
/// `None` when there are too few finite heights (fewer than 10).
#[cfg(test)] // the pipeline no longer calls it; the tests check against it
pub fn fit_profile(s: &[f64], h: &[f64], w: &[f64]) -> Option<FittedProfile> {
    fit_profile_with(s, h, w, MIN_GRADE_CHANGE)
}

/// [`fit_profile`] keeping only PVIs whose grade change is at least
/// `min_grade_change` (a fraction) and significant (beyond 3σ of the fitted grades);
/// the others are merged into one grade and the profile refitted.
pub fn fit_profile_with(s: &[f64], h: &[f64], w: &[f64], min_grade_change: f64) -> Option<FittedProfile> {
    let keep: Vec<usize> = (0..s.len()).filter(|&i| h[i].is_finite() && s[i].is_finite()).collect();
    if keep.len() < 10 {
        return None;
    }
    let mut st: Vec<f64> = keep.iter().map(|&i| s[i]).collect();
    let hs: Vec<f64> = keep.iter().map(|&i| h[i]).collect();
    let ws: Vec<f64> = keep.iter().map(|&i| w[i]).collect();
    for j in 1..st.len() {
        if st[j] <= st[j - 1] {
            st[j] = st[j - 1] + 1e-6;
        }
    }
    let total = st[st.len() - 1] - st[0];
    // Grade diagram.
    let sm = smooth_pair_interior(&st, &[&hs], Some(&ws), SmoothingChoice::Gcv, 50.0);
    let knots = sm.splines[0].at_knots();
    let step = 10f64.max(sm.bandwidth_m).min(total / 10.0).max(1e-3);
    let cells = ((total / step).ceil() as usize).max(1);
    let mut sum = vec![0.0; cells];
    let mut cnt = vec![0.0; cells];
    for (x, k) in st.iter().zip(&knots) {
        let c = (((x - st[0]) / step) as usize).min(cells - 1);
        sum[c] += k.d1;
        cnt[c] += 1.0;
    }
    let mut grade: Vec<f64> = vec![f64::NAN; cells];
    for c in 0..cells {
        if cnt[c] > 0.0 {
            grade[c] = sum[c] / cnt[c];
        }
    }
    fill_gaps(&mut grade);
    // Cells closer than ~2 kernel widths share their noise: difference at that lag.
    let lag = ((2.0 * sm.bandwidth_m / step).ceil() as usize).max(1);
    let sigma = noise_sigma(&grade).max(1e-5);
    let sigmas = local_noise_sigma(&grade, 15.max(2 * lag), sigma, lag);
    let segs = segment(&grade, st[0], step, &sigmas, 3, 1.0);
    // PVIs between consecutive grades; a linear-grade piece between them is the curve.
    let line_fit = |a: f64, b: f64| {
        let (i0, i1) = (st.partition_point(|&x| x < a), st.partition_point(|&x| x < b));
        if i1 < i0 + 2 {
            return None;
        }
        let n = (i1 - i0) as f64;
        let (mx, my) = (st[i0..i1].iter().sum::<f64>() / n, hs[i0..i1].iter().sum::<f64>() / n);
        let sxx: f64 = st[i0..i1].iter().map(|x| (x - mx).powi(2)).sum();
        let sxy: f64 = st[i0..i1].iter().zip(&hs[i0..i1]).map(|(x, y)| (x - mx) * (y - my)).sum();
        let g = if sxx > 0.0 { sxy / sxx } else { 0.0 };
        Some((my - g * mx, g))
    };
    let mut grades: Vec<(f64, f64, (f64, f64))> = vec![]; // (start, end, line)
    let mut curves: Vec<f64> = vec![]; // curve length before grade i (i ≥ 1)
    let mut pending_curve = 0.0;
    for sg in &segs {
        let (a, b) = (sg.start_m, sg.end_m);
        if sg.kind == ElementKind::Clothoid && !grades.is_empty() {
            pending_curve += b - a;
            continue;
        }
        match line_fit(a, b) {
            Some(line) => {
                if !grades.is_empty() {
                    curves.push(pending_curve);
                }
                pending_curve = 0.0;
                grades.push((a, b, line));
            }
            None => pending_curve += b - a,
        }
    }
    if grades.is_empty() {
        grades.push((st[0], st[st.len() - 1], line_fit(st[0], st[st.len() - 1] + 1.0)?));
    }
    let mut p: Vec<[f64; 3]> = vec![];
    let z_at = |line: (f64, f64), x: f64| line.0 + line.1 * x;
    p.push([st[0], z_at(grades[0].2, st[0]), 0.0]);
    for i in 1..grades.len() {
        let (l1, l2) = (grades[i - 1].2, grades[i].2);
        let gap_mid = 0.5 * (grades[i - 1].1 + grades[i].0);
        let mut x = if (l1.1 - l2.1).abs() > 1e-9 { (l2.0 - l1.0) / (l1.1 - l2.1) } else { gap_mid };
        if !(x > grades[i - 1].0 && x < grades[i].1) {
            x = gap_mid;
        }
        p.push([x, z_at(l1, x), curves[i - 1]]);
    }
    p.push([st[st.len() - 1], z_at(grades[grades.len() - 1].2, st[st.len() - 1]), 0.0]);
    dedupe_and_clamp(&mut p);
    let (mut rms, mut sig) = refine(&mut p, &st, &hs, &ws);
    // Merge PVIs whose grade change is below the minimum or not significant: the
    // weakest of each neighbourhood per round, then refit.
    for _ in 0..p.len() {
        let weak = weak_pvis(&p, &sig, min_grade_change);
        if weak.is_empty() {
            break;
        }
        for &v in weak.iter().rev() {
            p.remove(v);
        }
        dedupe_and_clamp(&mut p);
        (rms, sig) = refine(&mut p, &st, &hs, &ws);
    }
    let pvis = p
        .iter()
        .zip(sig)
        .map(|(q, s)| Pvi {
            station_m: q[0],
            elevation_m: q[1],
            curve_length_m: q[2],
            sigma_elevation_m: Some(s),
        })
        .collect();
    Profile::new(pvis).ok().map(|profile| FittedProfile { profile, residual_rms_m: rms })
}

/// Interior PVIs (ascending) whose grade change `Δg` is below `min_grade_change` or
/// below [`GRADE_CHANGE_Z`] of its σ (from the elevation σ's `sig`, correlations
/// between them ignored), no two neighbours: of neighbours, the one of smaller
/// `|Δg|`/threshold.
fn weak_pvis(p: &[[f64; 3]], sig: &[f64], min_grade_change: f64) -> Vec<usize> {
    let n = p.len();
    let delta = |i: usize| p[i + 1][0] - p[i][0];
    let grade = |i: usize| (p[i + 1][1] - p[i][1]) / delta(i);
    let score = |v: usize| {
        let dg = grade(v) - grade(v - 1);
        let (a, b) = (1.0 / delta(v - 1), 1.0 / delta(v));
        let s = |i: usize| if sig[i].is_finite() { sig[i] } else { 0.0 };
        let var = (s(v + 1) * b).powi(2) + (s(v) * (a + b)).powi(2) + (s(v - 1) * a).powi(2);
        dg.abs() / min_grade_change.max(GRADE_CHANGE_Z * var.sqrt()).max(1e-12)
    };
    let mut weak: Vec<(usize, f64)> =
        (1..n.saturating_sub(1)).map(|v| (v, score(v))).filter(|c| c.1 < 1.0).collect();
    weak.sort_by(|a, b| a.1.total_cmp(&b.1));
    let mut taken: Vec<usize> = vec![];
    for (v, _) in weak {
        if taken.iter().all(|&t| t.abs_diff(v) > 1) {
            taken.push(v);
        }
    }
    taken.sort_unstable();
    taken
}

fn fill_gaps(v: &mut [f64]) {
    let mut last = None;
    for i in 0..v.len() {
        if v[i].is_finite() {
            last = Some(v[i]);
        } else if let Some(l) = last {
            v[i] = l;
        }
    }
    let first = v.iter().copied().find(|x| x.is_finite()).unwrap_or(0.0);
    for x in v.iter_mut() {
        if !x.is_finite() {
            *x = first;
        }
    }
}

/// Keeps stations increasing and curves within half the neighbouring gaps.
fn dedupe_and_clamp(p: &mut Vec<[f64; 3]>) {
    let mut i = 1;
    while i < p.len() {
        if p[i][0] <= p[i - 1][0] + 1e-3 {
            if i + 1 == p.len() {
                p.remove(i - 1);
            } else {
                p.remove(i);
            }
        } else {
            i += 1;
        }
    }
    let n = p.len();
    p[0][2] = 0.0;
    p[n - 1][2] = 0.0;
    for i in 1..n.saturating_sub(1) {
        let room = (p[i][0] - p[i - 1][0]).min(p[i + 1][0] - p[i][0]);
        p[i][2] = p[i][2].clamp(0.0, room);
    }
}

/// Gauss–Newton on all PVI parameters (first and last stations fixed) with a banded
/// normal matrix; returns the residual RMS and each elevation's σ.
fn refine(p: &mut Vec<[f64; 3]>, s: &[f64], h: &[f64], w: &[f64]) -> (f64, Vec<f64>) {
    let n_p = p.len();
    let np = n_p * NP;
    let fixed = |k: usize| {
        let (v, c) = (k / NP, k % NP);
        (c == 0 || c == 2) && (v == 0 || v + 1 == n_p)
    };
    let mut sigmas = vec![f64::NAN; n_p];
    let mut rms = f64::NAN;
    let mut mu = 1e-3;
    let cost_of = |p: &[[f64; 3]]| -> f64 {
        let mut j = 0;
        let mut c = 0.0;
        for (i, &x) in s.iter().enumerate() {
            while j + 2 < p.len() && x >= p[j + 1][0] {
                j += 1;
            }
            c += w[i] * (h[i] - height_local(p, j, x)).powi(2);
        }
        c
    };
    // Normal equations (JᵀWJ, JᵀWr) at `p`, with the Jacobian of
    // [`height_and_gradient`]; only the parameters a point depends on enter.
    let normal_equations = |p: &[[f64; 3]]| {
        let mut nm = BandedSym::zeros(np, 4 * NP);
        let mut g = vec![0.0; np];
        let mut grad = [0.0; 4 * NP];
        let mut jac: Vec<(usize, f64)> = Vec::with_capacity(4 * NP);
        let mut j = 0;
        for (i, &x) in s.iter().enumerate() {
            while j + 2 < n_p && x >= p[j + 1][0] {
                j += 1;
            }
            let r = h[i] - height_and_gradient(p, j, x, &mut grad);
            jac.clear();
            for (slot, &d) in grad.iter().enumerate() {
                let v = (j + slot / NP).wrapping_sub(1);
                let k = v.wrapping_mul(NP).wrapping_add(slot % NP);
                if d != 0.0 && v < n_p && !fixed(k) {
                    jac.push((k, d));
                }
            }
            for &(a, da) in &jac {
                g[a] += w[i] * da * r;
                for &(b, db) in &jac {
                    if b <= a {
                        nm.add(a, b, w[i] * da * db);
                    }
                }
            }
        }
        (nm, g)
    };
    let mut cost = cost_of(p);
    // A rejected step leaves `p`, and so its normal equations, as they were.
    let mut normal: Option<(BandedSym, Vec<f64>)> = None;
    for _ in 0..15 {
        let (mut nm, mut g) = normal.get_or_insert_with(|| normal_equations(p)).clone();
        for k in 0..np {
            let d = nm.get(k, k);
            if fixed(k) || d == 0.0 {
                // Not a free parameter (or not seen by any point): pin it.
                nm.add(k, k, 1.0 - d);
                g[k] = 0.0;
            } else {
                nm.add(k, k, mu * d);
            }
        }
        let Some(ch) = nm.cholesky() else { break };
        let mut step = g.clone();
        ch.solve_in_place(&mut step);
        let mut q = p.clone();
        for k in 0..np {
            if !fixed(k) {
                q[k / NP][k % NP] += step[k];
            }
        }
        let ordered = q.windows(2).all(|w| w[1][0] > w[0][0] + 1e-3);
        if !ordered {
            mu *= 10.0;
            continue;
        }
        dedupe_and_clamp(&mut q);
        if q.len() != n_p {
            break;
        }
        let c = cost_of(&q);
        if c < cost {
            let gain = cost - c;
            *p = q;
            normal = None;
            cost = c;
            mu = (mu / 3.0).max(1e-9);
            if gain < 1e-10 * cost {
                break;
            }
        } else {
            mu *= 10.0;
        }
        // σ of the elevations from the normal matrix (its damping vanishes as μ → 0).
        let z = ch.inverse_band();
        let dof = (s.len() as f64 - np as f64).max(1.0);
        let s0 = (cost / dof).sqrt();
        for v in 0..n_p {
            sigmas[v] = z.get(v * NP + 1, v * NP + 1).max(0.0).sqrt() * s0;
        }
    }
    let wsum: f64 = w.iter().sum();
    if wsum > 0.0 {
        rms = (cost / wsum).sqrt();
    }
    // Correlated height errors hold fewer independent heights than points: the
    // elevations' σ grow by √τ (see `crate::autocorr`).
    let mut j = 0;
    let residuals: Vec<f64> = s
        .iter()
        .enumerate()
        .map(|(i, &x)| {
            while j + 2 < p.len() && x >= p[j + 1][0] {
                j += 1;
            }
            w[i].sqrt() * (h[i] - height_local(p, j, x))
        })
        .collect();
    let tau = crate::autocorr::integrated_autocorrelation_time(&residuals);
    sigmas.iter_mut().for_each(|v| *v *= tau.sqrt());
    (rms, sigmas)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn height_gradient_matches_central_differences() {
        // Four PVIs, both interior ones with curves; points on grades and in curves.
        let p = vec![[0.0, 100.0, 0.0], [300.0, 109.0, 200.0], [700.0, 101.0, 240.0], [1000.0, 104.0, 0.0]];
        let mut grad = [0.0; 4 * NP];
        for s in [10.0, 150.0, 230.0, 299.0, 310.0, 390.0, 450.0, 600.0, 690.0, 760.0, 900.0] {
            let j = if s < 300.0 {
                0
            } else if s < 700.0 {
                1
            } else {
                2
            };
            height_and_gradient(&p, j, s, &mut grad);
            for (slot, &d) in grad.iter().enumerate() {
                let v = (j + slot / NP).wrapping_sub(1);
                if v >= p.len() {
                    assert_eq!(d, 0.0);
                    continue;
                }
                let c = slot % NP;
                let step = 1e-5;
                let (mut up, mut dn) = (p.clone(), p.clone());
                up[v][c] += step;
                dn[v][c] -= step;
                let numeric = (height_local(&up, j, s) - height_local(&dn, j, s)) / (2.0 * step);
                assert!((d - numeric).abs() < 1e-6, "s {s} PVI {v} parameter {c}: {d} vs {numeric}");
            }
        }
    }

    #[test]
    fn recovers_grades_and_a_crest_curve() {
        // +3 % to −2 % with a 400 m curve at station 600 (K = 80), 1 m points, σ 2 cm.
        use rand::SeedableRng;
        use rand_distr::{Distribution, Normal};
        let truth = Profile::new(vec![
            Pvi { station_m: 0.0, elevation_m: 100.0, curve_length_m: 0.0, sigma_elevation_m: None },
            Pvi { station_m: 600.0, elevation_m: 118.0, curve_length_m: 400.0, sigma_elevation_m: None },
            Pvi { station_m: 1500.0, elevation_m: 100.0, curve_length_m: 0.0, sigma_elevation_m: None },
        ])
        .unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let noise = Normal::new(0.0, 0.02).unwrap();
        let s: Vec<f64> = (0..=1500).map(|i| i as f64).collect();
        let h: Vec<f64> = s.iter().map(|&x| truth.evaluate(x).0 + noise.sample(&mut rng)).collect();
        let w = vec![2500.0; s.len()];
        let fp = fit_profile(&s, &h, &w).unwrap();
        let p = &fp.profile;
        assert_eq!(p.pvis.len(), 3, "{p:?}");
        assert!((p.pvis[1].station_m - 600.0).abs() < 2.0, "{p:?}");
        assert!((p.pvis[1].elevation_m - 118.0).abs() < 0.05);
        assert!((p.pvis[1].curve_length_m - 400.0).abs() < 10.0, "{p:?}");
        assert!((p.k_value(1).unwrap() - 80.0).abs() < 2.0);
        assert!(fp.residual_rms_m < 0.025);
        assert!(p.pvis[1].sigma_elevation_m.unwrap() < 0.02);
    }

    #[test]
    fn grade_changes_below_the_minimum_merge_a_real_one_stays() {
        // +1.00 % → +1.05 % at 500 m → +1.00 % at 1000 m (changes of 0.05 %, far
        // beyond their σ at 2 cm every metre, below any design), then −2 % from 1600 m
        // with a 300 m curve.
        use rand::SeedableRng;
        use rand_distr::{Distribution, Normal};
        let pvi = |s: f64, z: f64, l: f64| Pvi {
            station_m: s,
            elevation_m: z,
            curve_length_m: l,
            sigma_elevation_m: None,
        };
        let truth = Profile::new(vec![
            pvi(0.0, 100.0, 0.0),
            pvi(500.0, 105.0, 0.0),
            pvi(1000.0, 110.25, 0.0),
            pvi(1600.0, 116.25, 300.0),
            pvi(2400.0, 100.25, 0.0),
        ])
        .unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let noise = Normal::new(0.0, 0.02).unwrap();
        let s: Vec<f64> = (0..=2400).map(|i| i as f64).collect();
        let h: Vec<f64> = s.iter().map(|&x| truth.evaluate(x).0 + noise.sample(&mut rng)).collect();
        let w = vec![2500.0; s.len()];
        let p = fit_profile(&s, &h, &w).unwrap().profile;
        assert_eq!(p.pvis.len(), 3, "{p:?}");
        assert!((p.pvis[1].station_m - 1600.0).abs() < 5.0, "{p:?}");
        assert!((p.pvis[1].curve_length_m - 300.0).abs() < 15.0, "{p:?}");
    }

    #[test]
    fn weak_pvis_are_those_below_the_minimum_or_their_sigma_not_two_neighbours() {
        // Grade changes at PVIs 1, 2, 3: +0.05 %, −0.05 %, −3 %; σ 1 mm.
        let p = [
            [0.0, 100.0, 0.0],
            [500.0, 105.0, 0.0],
            [1000.0, 110.25, 0.0],
            [1600.0, 116.25, 300.0],
            [2400.0, 100.25, 0.0],
        ];
        let sig = [1e-3; 5];
        // PVIs 1 and 2 are both weak; one per round (the other may not be once merged).
        assert_eq!(weak_pvis(&p, &sig, MIN_GRADE_CHANGE).len(), 1);
        assert!(weak_pvis(&p, &sig, 1e-4).is_empty());
        // With σ 2 m a 0.05 % change over 500 m is not significant whatever the minimum.
        assert_eq!(weak_pvis(&p, &[2.0; 5], 1e-4).len(), 1);
        // The −3 % change stays even at σ 0.5 m (its 3σ: 0.3 %).
        assert!(!weak_pvis(&p, &[0.5; 5], 1e-4).contains(&3));
    }
}
