//! `trasse compare DESIGN OTHER`: how a (recovered) alignment differs from the design.
//! Either side is a LandXML file, an IFC 4.3 file (`.ifc`) or a core alignment model
//! as JSON (`.json`).

use super::BadInput;
use anyhow::Context;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use trasse_core::alignment::compare::{compare, Comparison};
use trasse_core::Alignment;

/// Arguments of `trasse compare`.
#[derive(clap::Args)]
pub struct Args {
    /// The design (reference) alignment: LandXML, IFC 4.3 (.ifc), a JSON alignment
    /// model (.json) or a simulator truth.json
    pub design: PathBuf,
    /// The alignment to compare with it (e.g. the recovered one), same formats
    pub other: PathBuf,
    /// Alignment name to pick in files holding several (a file with one alignment
    /// is used whatever its name)
    #[arg(long)]
    pub alignment: Option<String>,
    /// Print the comparison as JSON instead of a table
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &Args) -> anyhow::Result<()> {
    let design = read_alignment(&args.design, args.alignment.as_deref())?;
    let other = read_alignment(&args.other, args.alignment.as_deref())?;
    let c = compare(&design, &other);
    if args.json {
        let mut v = serde_json::to_value(&c).context("serialising the comparison")?;
        if let Some(map) = v.as_object_mut() {
            map.insert("design_file".into(), args.design.display().to_string().into());
            map.insert("other_file".into(), args.other.display().to_string().into());
        }
        println!("{}", serde_json::to_string_pretty(&v).context("serialising the comparison")?);
    } else {
        print!("{}", table(&args.design, &design, &args.other, &other, &c));
    }
    Ok(())
}

/// Reads one alignment from LandXML (the one named `name`, or the file's only one;
/// warnings go to stderr) or from JSON (a core model, or a `truth.json`).
pub fn read_alignment(path: &Path, name: Option<&str>) -> anyhow::Result<Alignment> {
    // A directory, a device or a file beyond the size limit is named as such.
    match trasse_core::input::check_input(path, trasse_core::input::InputKind::Alignment) {
        Err(trasse_core::Error::Io { source, .. }) if source.kind() == std::io::ErrorKind::NotFound => {
            return Err(BadInput(format!("{}: no such file", path.display())).into());
        }
        Err(e) => return Err(e.into()),
        Ok(_) => {}
    }
    let is_json = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("json"));
    let alignments = if is_json {
        let bytes = trasse_core::input::read_input(path, trasse_core::input::InputKind::Alignment)?;
        let text = String::from_utf8(bytes).map_err(|e| {
            trasse_core::Error::parse(
                trasse_core::Location::byte(path, e.utf8_error().valid_up_to() as u64),
                "UTF-8 JSON text",
                None,
            )
        })?;
        vec![alignment_from_json(&text).with_context(|| format!("reading {}", path.display()))?]
    } else {
        // IFC 4.3 by its extension, LandXML otherwise.
        let (alignments, warnings) = if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("ifc")) {
            trasse_export_ifc::read_file_with_report(path).map(|(a, r)| (a, r.warnings))?
        } else {
            trasse_export_landxml::read_file_with_report(path).map(|(a, r)| (a, r.warnings))?
        };
        for w in &warnings {
            eprintln!("warning: {w}");
        }
        alignments
    };
    let names = || alignments.iter().map(|a| a.name.as_str()).collect::<Vec<_>>().join(", ");
    if let Some(n) = name {
        if let Some(a) = alignments.iter().find(|a| a.name == n) {
            return Ok(a.clone());
        }
        if alignments.len() > 1 {
            return Err(BadInput(format!(
                "{}: no alignment named \"{n}\" (it has: {})",
                path.display(),
                names()
            ))
            .into());
        }
    }
    // A JSON model is checked as the LandXML reader checks each element: nothing that
    // would make the comparison's work unbounded.
    for a in &alignments {
        a.check_extent().with_context(|| format!("reading {}", path.display()))?;
    }
    match alignments.len() {
        0 => Err(BadInput(format!("{}: no alignment with horizontal elements", path.display())).into()),
        1 => Ok(alignments.into_iter().next().expect("one alignment")),
        k => Err(BadInput(format!(
            "{}: {k} alignments ({}); choose one with --alignment NAME",
            path.display(),
            names()
        ))
        .into()),
    }
}

/// A core alignment model, or the `alignment` member of a JSON object (the
/// simulator's `truth.json`).
fn alignment_from_json(text: &str) -> trasse_core::Result<Alignment> {
    match serde_json::from_str::<serde_json::Value>(text).ok().and_then(|v| v.get("alignment").cloned()) {
        Some(inner) => Alignment::from_json(&inner.to_string()),
        None => Alignment::from_json(text),
    }
}

/// Formats an optional number, `-` when absent.
fn opt(v: Option<f64>, decimals: usize) -> String {
    v.map(|x| format!("{x:.decimals$}")).unwrap_or_else(|| "-".into())
}

/// The text report: header, lateral offset, one row per matched pair, then the
/// missing and extra elements.
fn table(dp: &Path, d: &Alignment, op: &Path, o: &Alignment, c: &Comparison) -> String {
    let mut s = String::new();
    let head = |p: &Path, a: &Alignment| {
        format!(
            "\"{}\" in {} ({} elements, {:.3} m, stations {:.3} .. {:.3})",
            a.name,
            p.display(),
            a.elements.len(),
            a.length_m(),
            a.sta_start_m,
            a.sta_end_m()
        )
    };
    let _ = writeln!(s, "design: {}", head(dp, d));
    let _ = writeln!(s, "other:  {}", head(op, o));
    let _ = writeln!(
        s,
        "matched {} pairs, kind agreement {}, {} missing, {} extra",
        c.pairs.len(),
        c.kind_agreement.map(|k| format!("{:.1} %", 100.0 * k)).unwrap_or_else(|| "-".into()),
        c.missing.len(),
        c.extra.len()
    );
    let l = &c.lateral;
    let _ = writeln!(
        s,
        "lateral offset of other from design (every {} m): max {:.3} m ({:+.3} m, + = left) at design station {:.1}, \
         RMS {:.3} m, {} samples ({} beyond the design's ends)",
        l.spacing_m, l.max_abs_m, l.max_signed_m, l.max_at_design_station_m, l.rms_m, l.samples, l.outside
    );
    let _ = writeln!(
        s,
        "stations below are the design's; shifts are distances between corresponding tangent points\n"
    );
    let _ = writeln!(
        s,
        "{:>3} {:>3}  {:<8} {:<8} {:>10} {:>10} {:>9} {:>10} {:>10} {:>8} {:>7} {:>9} {:>9}",
        "#d",
        "#o",
        "design",
        "other",
        "sta start",
        "sta end",
        "dL [m]",
        "R des [m]",
        "R oth [m]",
        "dR [m]",
        "dR [%]",
        "shift s",
        "shift e"
    );
    for p in &c.pairs {
        let _ = writeln!(
            s,
            "{:>3} {:>3}  {:<8} {:<8} {:>10.3} {:>10.3} {:>9.3} {:>10} {:>10} {:>8} {:>7} {:>9.3} {:>9.3}{}",
            p.design_index + 1,
            p.other_index + 1,
            p.design_kind.as_str(),
            p.other_kind.as_str(),
            p.design_sta_start_m,
            p.design_sta_end_m,
            p.length_diff_m,
            opt(p.design_radius_m, 2),
            opt(p.other_radius_m, 2),
            opt(p.radius_diff_m, 3),
            opt(p.radius_diff_percent, 2),
            p.start_shift_m,
            p.end_shift_m,
            if p.kind_agrees { "" } else { "  kind differs" }
        );
    }
    for (title, list) in [
        ("missing (design elements without counterpart)", &c.missing),
        ("extra (other elements without counterpart)", &c.extra),
    ] {
        if list.is_empty() {
            continue;
        }
        let _ = writeln!(s, "\n{title}:");
        for u in list.iter() {
            let _ = writeln!(
                s,
                "  #{:<3} {:<8} stations {:.3} .. {:.3}, length {:.3} m{}",
                u.index + 1,
                u.kind.as_str(),
                u.sta_start_m,
                u.sta_end_m,
                u.length_m,
                u.radius_m.map(|r| format!(", R {r:.2} m")).unwrap_or_default()
            );
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use trasse_core::alignment::ElementSpec;
    use trasse_core::Pose;

    fn line(name: &str) -> Alignment {
        Alignment::from_chain(name, Pose::new(0.0, 0.0, 0.0), 0.0, &[ElementSpec::Line { length_m: 50.0 }])
            .unwrap()
    }

    #[test]
    fn reads_landxml_json_and_truth_and_picks_by_name() {
        let dir = tempfile::tempdir().unwrap();
        let xml = dir.path().join("two.xml");
        trasse_export_landxml::write_file(&xml, &[line("a"), line("b")], &Default::default()).unwrap();
        assert_eq!(read_alignment(&xml, Some("b")).unwrap().name, "b");
        let e = read_alignment(&xml, None).unwrap_err().to_string();
        assert!(e.contains("2 alignments (a, b)") && e.contains("--alignment"), "{e}");
        let e = read_alignment(&xml, Some("c")).unwrap_err().to_string();
        assert!(e.contains("no alignment named \"c\""), "{e}");

        let json = dir.path().join("model.json");
        std::fs::write(&json, line("m").to_json()).unwrap();
        assert_eq!(read_alignment(&json, Some("ignored: only one")).unwrap().name, "m");
        let truth = dir.path().join("truth.json");
        std::fs::write(&truth, format!("{{\"format\": \"x\", \"alignment\": {}}}", line("t").to_json()))
            .unwrap();
        assert_eq!(read_alignment(&truth, None).unwrap().name, "t");

        let c = compare(&line("a"), &read_alignment(&json, None).unwrap());
        let text = table(&xml, &line("a"), &json, &line("m"), &c);
        assert!(text.contains("matched 1 pairs, kind agreement 100.0 %, 0 missing, 0 extra"), "{text}");
    }
}
