//! Reporting the zoo: the outcome of each recovery, one line per case and one row per
//! family (aligned text or markdown), shared by the zoo runners
//! (`crates/trasse-recover/benches/zoo.rs` for position series, the fused-drive runner
//! of trasse-cli).

use super::Score;

/// One recovery of one case.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Seed of the case.
    pub seed: u64,
    /// Positions given to recovery.
    pub points: usize,
    /// Time of the recovery, s (CPU time in the position-series runner, wall time of
    /// the recovery stage in the fused one).
    pub secs: f64,
    /// The score, or why recovery failed.
    pub result: Result<Score, String>,
}

impl Outcome {
    /// The case's line: time, elements, kind cover, worst errors, σ coverage, and the
    /// case's parameters.
    pub fn line(&self, parameters: &str) -> String {
        let us = 1e6 * self.secs / self.points.max(1) as f64;
        match &self.result {
            Ok(s) => format!(
                "seed {}: {} pts, {:.3} s ({us:.1} µs/pt), {} → {} elements{}, kind cover {:.1} %, \
                 curves on straights {}, radius err. max {} %, TP err. max {} m, σ cover {} [{parameters}]",
                self.seed,
                self.points,
                self.secs,
                s.true_elements,
                s.recovered_elements,
                if s.sequence_right { " (exact)" } else { "" },
                100.0 * s.kind_cover,
                s.curves_on_straights,
                fmt_opt(s.radius_error_percent.iter().copied().reduce(f64::max), 3, ""),
                fmt_opt(s.tangent_point_error_m.iter().copied().reduce(f64::max), 2, ""),
                fmt_opt(s.sigma_coverage().map(|c| 100.0 * c), 0, " %"),
            ),
            Err(e) => format!(
                "seed {}: {} pts, {:.3} s ({us:.1} µs/pt), recovery failed: {e} [{parameters}]",
                self.seed, self.points, self.secs
            ),
        }
    }
}

/// Parses seeds: `1-8`, `3`, `1,4,6-8`.
pub fn parse_seeds(text: &str) -> Result<Vec<u64>, String> {
    let mut out = Vec::new();
    for part in text.split(',') {
        let bad = || format!("seeds: {part:?} is not a seed or a range like 1-8");
        match part.split_once('-') {
            Some((a, b)) => {
                let a: u64 = a.trim().parse().map_err(|_| bad())?;
                let b: u64 = b.trim().parse().map_err(|_| bad())?;
                if a > b {
                    return Err(bad());
                }
                out.extend(a..=b);
            }
            None => out.push(part.trim().parse().map_err(|_| bad())?),
        }
    }
    Ok(out)
}

/// The `q` quantile of `v` (linear between order statistics), `None` when empty.
fn percentile(v: &mut [f64], q: f64) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let pos = (v.len() - 1) as f64 * q;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    Some(v[lo] + (v[hi] - v[lo]) * (pos - lo as f64))
}

/// `v` with `digits` decimals and `unit`, or `–`.
pub fn fmt_opt(v: Option<f64>, digits: usize, unit: &str) -> String {
    v.map_or_else(|| "–".into(), |x| format!("{x:.digits$}{unit}"))
}

/// The summary of one family over its seeds, as printed.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Family name.
    pub name: String,
    /// Whether every true element is identifiable (the exact sequence is expected).
    pub identifiable: bool,
    /// Positions per case (range over the seeds).
    pub points: String,
    /// Cases with the exact element count and kind sequence, of all cases.
    pub exact: String,
    /// True element count → recovered counts (range).
    pub elements: String,
    /// Kind cover over the seeds, percent: mean / min.
    pub kind_cover: String,
    /// Recovered curves lying mostly on true lines, summed over the seeds.
    pub on_straights: usize,
    /// |Radius error| of matched arc pairs, percent: p50 / max.
    pub radius: String,
    /// Largest tangent-point error, m.
    pub tangent: String,
    /// Recovery time per position, µs: p50 / max over the seeds.
    pub us_per_point: String,
    /// Percent of σ checks with |error| ≤ 2σ, and the number of checks.
    pub sigma: String,
    /// Cases whose recovery failed.
    pub failed: usize,
}

/// Summarises the outcomes of one family.
pub fn summarise(name: &str, identifiable: bool, outs: &[Outcome]) -> Summary {
    let ok: Vec<&Score> = outs.iter().filter_map(|o| o.result.as_ref().ok()).collect();
    let mut radius: Vec<f64> = ok.iter().flat_map(|s| s.radius_error_percent.iter().copied()).collect();
    let tp = ok
        .iter()
        .flat_map(|s| s.tangent_point_error_m.iter().copied())
        .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.max(v))));
    let covers: Vec<f64> = ok.iter().map(|s| s.kind_cover).collect();
    let (checks, within) = ok.iter().fold((0, 0), |a, s| (a.0 + s.sigma_checks, a.1 + s.sigma_within_2));
    let mut us: Vec<f64> = outs.iter().map(|o| 1e6 * o.secs / o.points.max(1) as f64).collect();
    let rec: Vec<usize> = ok.iter().map(|s| s.recovered_elements).collect();
    let truth = ok.first().map(|s| s.true_elements);
    let pts_min = outs.iter().map(|o| o.points).min().unwrap_or(0);
    let pts_max = outs.iter().map(|o| o.points).max().unwrap_or(0);
    Summary {
        name: name.to_string(),
        identifiable,
        points: if pts_min == pts_max { format!("{pts_min}") } else { format!("{pts_min}–{pts_max}") },
        exact: format!("{}/{}", ok.iter().filter(|s| s.sequence_right).count(), outs.len()),
        elements: match (truth, rec.iter().min(), rec.iter().max()) {
            (Some(t), Some(a), Some(b)) if a == b => format!("{t} → {a}"),
            (Some(t), Some(a), Some(b)) => format!("{t} → {a}–{b}"),
            _ => "–".into(),
        },
        kind_cover: if covers.is_empty() {
            "–".into()
        } else {
            let mean = covers.iter().sum::<f64>() / covers.len() as f64;
            let min = covers.iter().copied().fold(f64::INFINITY, f64::min);
            format!("{:.1} / {:.1}", 100.0 * mean, 100.0 * min)
        },
        on_straights: ok.iter().map(|s| s.curves_on_straights).sum(),
        radius: match (percentile(&mut radius, 0.5), radius.iter().copied().reduce(f64::max)) {
            (Some(p), Some(m)) => format!("{p:.3} / {m:.3}"),
            _ => "–".into(),
        },
        tangent: fmt_opt(tp, 2, ""),
        us_per_point: match (percentile(&mut us, 0.5), us.iter().copied().reduce(f64::max)) {
            (Some(p), Some(m)) => format!("{p:.0} / {m:.0}"),
            _ => "–".into(),
        },
        sigma: if checks == 0 {
            "–".into()
        } else {
            format!("{:.0} ({checks})", 100.0 * within as f64 / checks as f64)
        },
        failed: outs.iter().filter(|o| o.result.is_err()).count(),
    }
}

/// Column heads of the table.
pub const HEADER: [&str; 12] = [
    "family",
    "points",
    "exact seq.",
    "elements true → rec.",
    "kind cover % mean / min",
    "curves on straights",
    "radius err. % p50 / max",
    "TP err. max m",
    "µs/point p50 / max",
    "σ cover % (checks)",
    "failed",
    "all identifiable",
];

fn row(s: &Summary) -> [String; 12] {
    [
        s.name.clone(),
        s.points.clone(),
        s.exact.clone(),
        s.elements.clone(),
        s.kind_cover.clone(),
        s.on_straights.to_string(),
        s.radius.clone(),
        s.tangent.clone(),
        s.us_per_point.clone(),
        s.sigma.clone(),
        s.failed.to_string(),
        if s.identifiable { "yes".into() } else { "no".into() },
    ]
}

/// The table of the summaries, aligned text or markdown.
pub fn table(rows: &[Summary], markdown: bool) -> String {
    let cells: Vec<[String; 12]> = rows.iter().map(row).collect();
    let mut out = String::new();
    if markdown {
        out += &format!("| {} |\n|{}\n", HEADER.join(" | "), "---|".repeat(HEADER.len()));
        for c in &cells {
            out += &format!("| {} |\n", c.join(" | "));
        }
        return out;
    }
    let mut width: Vec<usize> = HEADER.iter().map(|h| h.chars().count()).collect();
    for c in &cells {
        for (w, s) in width.iter_mut().zip(c) {
            *w = (*w).max(s.chars().count());
        }
    }
    let line = |c: &[String]| {
        c.iter()
            .zip(&width)
            .map(|(s, w)| format!("{s}{}", " ".repeat(w - s.chars().count())))
            .collect::<Vec<_>>()
            .join("  ")
    };
    out += &line(&HEADER.map(String::from));
    out.push('\n');
    for c in &cells {
        out += &line(c);
        out.push('\n');
    }
    out
}
