//! Reading `Profile/ProfAlign` into the core [`Profile`] (PVIs with symmetric
//! parabolic curves, thesis §2.2.3).
//!
//! `ParaCurve` maps one to one. A `CircCurve` (circular vertical curve of radius `R`,
//! its `length` the arc length) becomes the parabola between the same grades over the
//! circle's horizontal span `R·|sin α₂ − sin α₁|` (`αᵢ = atan gᵢ`; IFC's "horizontal
//! length", 49.9975 m for STN01's 50 m curves of R = 5000 m). The two differ in
//! elevation by far less than a millimetre for road grades; the circle's small
//! asymmetry on steep grades (its tangent points sit `T·cos αᵢ` from the PVI) is lost. `UnsymParaCurve` is read only
//! when both halves are equal. A profile the core model cannot hold is dropped with
//! a warning, keeping the horizontal alignment.

use crate::dom::Node;
use crate::read::Ctx;
use trasse_core::error::Result;
use trasse_core::{Profile, Pvi};

/// One vertical element as the file states it.
enum Vertical {
    /// A grade break (or an end).
    Pvi,
    /// A symmetric parabola of this horizontal length, m.
    Para(f64),
    /// A circular curve: stated length, m, and radius, m.
    Circ(f64, f64),
}

/// The profile of an `Alignment` node: the `ProfAlign` named like the alignment, or
/// else the first one.
pub(crate) fn read_profile(ctx: &mut Ctx<'_>, alignment: &Node, name: &str) -> Result<Option<Profile>> {
    let prof_aligns: Vec<&Node> =
        alignment.children_named("Profile").flat_map(|p| p.children_named("ProfAlign")).collect();
    let Some(&chosen) =
        prof_aligns.iter().find(|p| p.attr("name") == Some(name)).or_else(|| prof_aligns.first())
    else {
        return Ok(None);
    };
    if prof_aligns.len() > 1 {
        let others: Vec<&str> = prof_aligns
            .iter()
            .filter(|p| !std::ptr::eq(**p, chosen))
            .map(|p| p.attr("name").unwrap_or("unnamed"))
            .collect();
        ctx.warn(
            chosen,
            format!(
                "alignment \"{name}\" has {} ProfAligns: \"{}\" is read, {} ignored",
                prof_aligns.len(),
                chosen.attr("name").unwrap_or("unnamed"),
                others.join(", ")
            ),
        );
    }
    let (lin, elev) = (ctx.units.linear_m, ctx.units.elevation_m);
    let mut raw: Vec<(f64, f64, Vertical)> = Vec::new();
    for node in &chosen.children {
        let kind = match node.name.as_str() {
            "PVI" => Vertical::Pvi,
            "ParaCurve" => Vertical::Para(ctx.req_num(node, "length")? * lin),
            "CircCurve" => {
                Vertical::Circ(ctx.req_num(node, "length")? * lin, ctx.req_num(node, "radius")?.abs() * lin)
            }
            "UnsymParaCurve" => {
                let (a, b) = (ctx.req_num(node, "lengthIn")? * lin, ctx.req_num(node, "lengthOut")? * lin);
                if (a - b).abs() > 1e-6 {
                    ctx.warn(node, format!("unsymmetric vertical curve ({a} m in, {b} m out): profile of \"{name}\" not read"));
                    return Ok(None);
                }
                Vertical::Para(a + b)
            }
            "Feature" => continue,
            other => {
                ctx.warn(node, format!("unknown vertical element <{other}>: profile of \"{name}\" not read"));
                return Ok(None);
            }
        };
        let v = ctx.numbers(node, 2)?;
        let (station_m, elevation_m) = (v[0] * lin, v[1] * elev);
        if let Some(last) = raw.last() {
            let repeated = (station_m - last.0).abs() < 1e-6 && (elevation_m - last.1).abs() < 1e-6;
            if repeated && matches!((&kind, &last.2), (Vertical::Pvi, _) | (_, Vertical::Pvi)) {
                ctx.warn(node, format!("repeated PVI at station {station_m} dropped"));
                if matches!(last.2, Vertical::Pvi) {
                    raw.pop();
                } else {
                    continue;
                }
            }
        }
        raw.push((station_m, elevation_m, kind));
    }
    let grade = |a: &(f64, f64, Vertical), b: &(f64, f64, Vertical)| (b.1 - a.1) / (b.0 - a.0);
    let mut pvis = Vec::with_capacity(raw.len());
    for (i, (station_m, elevation_m, kind)) in raw.iter().enumerate() {
        let inner = i > 0 && i + 1 < raw.len();
        let mut curve_length_m = match *kind {
            Vertical::Pvi => 0.0,
            Vertical::Para(l) => l,
            Vertical::Circ(l, r) if inner => {
                // The circle tangent to both grades spans R·|sin α₂ − sin α₁| horizontally.
                let (g1, g2) = (grade(&raw[i - 1], &raw[i]), grade(&raw[i], &raw[i + 1]));
                let span = r * (g2.atan().sin() - g1.atan().sin()).abs();
                if span.is_finite() {
                    span
                } else {
                    l
                }
            }
            Vertical::Circ(l, _) => l,
        };
        if !inner && curve_length_m > 0.0 {
            ctx.warn(chosen, format!("vertical curve at the profile end (station {station_m}) ignored"));
            curve_length_m = 0.0;
        }
        pvis.push(Pvi {
            station_m: *station_m,
            elevation_m: *elevation_m,
            curve_length_m,
            sigma_elevation_m: None,
        });
    }
    fit_rounded_curves(&mut pvis);
    match Profile::new(pvis) {
        Ok(p) => Ok(Some(p)),
        Err(e) => {
            ctx.warn(chosen, format!("profile of \"{name}\" not read: {e}"));
            Ok(None)
        }
    }
}

/// Curves that touch in the file (reverse curves, a curve starting at the first PVI)
/// overlap slightly once made symmetric and rounded: by up to 1.3 cm over 84 m in
/// BC001 (`T50068A`). Overlaps up to 1 mm or 0.1 % of the PVI spacing are removed by
/// shortening both curves (elevations change by ≪ 1 mm); larger ones are left for
/// [`Profile::new`] to reject.
fn fit_rounded_curves(pvis: &mut [Pvi]) {
    for i in 0..pvis.len().saturating_sub(1) {
        let space = pvis[i + 1].station_m - pvis[i].station_m;
        let need = 0.5 * (pvis[i].curve_length_m + pvis[i + 1].curve_length_m);
        if need > space && need - space <= (1e-3 * space).max(1e-3) {
            let scale = space / need * (1.0 - 1e-12);
            pvis[i].curve_length_m *= scale;
            pvis[i + 1].curve_length_m *= scale;
        }
    }
}
