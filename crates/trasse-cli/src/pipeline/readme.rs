//! `<drive id>.README.txt`: the short text written beside a drive's outputs (staged and
//! renamed with them) that says what their numbers mean — height datum, units, the
//! three heading conventions, grid vs ground lengths, the sign of curvature, the GDF
//! code list and what each σ is — so that the files can be taken as they are.

use super::Processed;
use std::fmt::Write as _;
use trasse_core::crs::Crs;
use trasse_core::HeightDatum;

/// File name suffix of the README after the drive id.
pub const README_EXTENSION: &str = "README.txt";

/// The grid scale factor at the drive's first epoch, with the height reduction at its
/// height (`None` in a local frame or where the CRS cannot say).
fn ground_to_grid(p: &Processed) -> Option<(f64, f64)> {
    let t = &p.trajectory;
    let crs = Crs::parse(t.crs.as_deref()?).ok()?;
    let e = t.epochs.iter().find(|e| e.easting_m.is_finite() && e.northing_m.is_finite())?;
    let (lat, lon) = crs.to_geographic(e.easting_m, e.northing_m).ok()?;
    let f = crs.grid_factors(lat, lon).ok()?;
    let h = if e.height_m.is_finite() { e.height_m } else { 0.0 };
    Some((f.scale_factor, f.ground_to_grid(h)))
}

/// The README of the drive's outputs `files` (file names beside it).
pub fn readme_text(p: &Processed, files: &[String]) -> String {
    let datum = p.trajectory.height_datum;
    let crs = p.trajectory.crs.as_deref().unwrap_or("none (a local engineering frame)");
    let mut o = String::new();
    let _ = writeln!(o, "trasse outputs of drive {} ({})", p.drive_id, super::software_version());
    let _ = writeln!(o, "{}", "=".repeat(60));
    let _ = writeln!(o, "\nFiles: {}", files.join(", "));
    let _ =
        writeln!(o, "\nCoordinates: {crs}, easting and northing in metres (LandXML points: northing first).");
    let _ = writeln!(o, "\nHeights: {}.", datum.describe());
    match datum {
        HeightDatum::Orthometric => o.push_str(
            "  = the GNSS ellipsoidal height minus the geoid separation N that the receiver reported \
             (NMEA GGA field 11), interpolated in time; convert again with --heights ellipsoidal.\n",
        ),
        HeightDatum::OrthometricEgm96 => o.push_str(
            "  = the ellipsoidal height minus the EGM96 geoid undulation N (degree-360 spherical \
             harmonics, evaluated every 250 m along the drive and interpolated): the drive's GNSS \
             reports no geoid separation. EGM96 and a national geoid can differ by decimetres; \
             convert again with --heights ellipsoidal to apply your own.\n",
        ),
        HeightDatum::Ellipsoidal => o.push_str(
            "  --heights ellipsoidal was asked for (or no geoid could be applied): subtract your \
             geoid model's N for heights above sea level.\n",
        ),
        HeightDatum::Unknown => {}
    }
    o.push_str(
        "  Named in: LandXML CoordinateSystem@verticalDatum, GeoPackage drives.height_datum, \
         GDF EL unit (m (orthometric) / m (orthometric EGM96) / m (ellipsoidal)), ADAS column elevation_<datum>_cm, \
         the report's summary; with --format ifc IfcProjectedCRS.VerticalDatum, with --format xodr \
         the OpenDRIVE header's userData trasse:heightDatum.\n",
    );
    o.push_str(
        "\nUnits: lengths, stations, radii, offsets and clothoid parameters A in m; curvature in 1/m \
         (ADAS: 1e-6 1/m); grades in %; angles in \
         decimal degrees (ADAS headings and slopes in 1e-3 deg, elevations in cm); K of a vertical \
         curve in m per % of grade change; times GPS seconds of week (GPS week in the GeoPackage).\n",
    );
    o.push_str("\nStations: metres along the alignment from its staStart in the drive direction.\n");
    if p.layout.is_split() {
        let _ = writeln!(
            o,
            "\nRoads and passes: the drive was split at its manoeuvres into {} passes over {} road(s) \
             ({}). Each road is one alignment (LandXML Alignment, GeoPackage alignment_elements.alignment), \
             recovered from all its passes together; its reference line is the CENTRE OF THE DRIVEN LANES \
             (the mean of the passes' lane offsets, each lane once), and its stations run the way its first \
             pass drove it. GeoPackage passes: each pass's road, direction (forward = along the \
             stations) and lane offset from the reference line (m, positive left of the station \
             direction, with its 1σ); connectors: the manoeuvres between passes (u_turn, junction_turn, \
             roundabout, stop, gap, off_road), which are not design elements. --passes separate gives one \
             alignment per pass, --passes whole takes the drive as one road driven once.",
            p.layout.passes.len(),
            p.alignments.len(),
            super::summary::connector_counts(&p.layout)
        );
    }
    o.push_str("\nGrid vs ground: every length, station and radius is a GRID distance in the CRS.");
    if let Some((k, kh)) = ground_to_grid(p) {
        let _ = write!(
            o,
            " At the drive the point scale factor is {k:.6} and with the height reduction a ground \
             distance d becomes {kh:.6} × d on the grid (ground = grid / {kh:.6}; {:+.0} mm per km).",
            (kh - 1.0) * 1e6
        );
    }
    o.push('\n');
    o.push_str(
        "\nHeadings (three conventions):\n\
         - LandXML dir, dirStart, dirEnd: decimal degrees COUNTER-clockwise from grid north (as the \
         LandXML 1.2 XSD defines directions).\n\
         - GeoPackage heading columns and trajectory CSV heading_deg: grid azimuth, degrees CLOCKWISE \
         from GRID north.\n\
         - GDF HD and ADAS true_heading_1e-3_deg: TRUE (geodetic) azimuth, degrees clockwise from \
         true north = grid azimuth + meridian convergence.\n\
         (IFC StartDirection and OpenDRIVE hdg, when written: RADIANS counter-clockwise from the grid \
         x (east) axis = 90° − grid azimuth, in radians.)\n",
    );
    o.push_str(
        "\nCurvature sign: positive for a LEFT (counter-clockwise) turn in the drive direction, \
         negative for a right turn; signed radii (GDF RA) likewise. LandXML rot=ccw is a left, \
         cw a right turn. A clothoid through zero curvature (S-shaped, reverse) turns both ways: \
         LandXML writes it as two spirals, each with its own rot; the GeoPackage rot is then \
         ccw-cw or cw-ccw and the report says left → right or right → left.\n\
         Direction of travel (GDF and ADAS column direction): curvature, radius, heading and slope \
         hold in the direction the row names — positive (along increasing station), negative \
         (against it) or both (the value does not depend on it). A road driven both ways (a pass \
         against its stations) has each such value once per direction, the negative one as seen \
         driving back: curvatures and slopes with the other sign, headings turned by 180°; \
         positions and offsets are metres from the road's start either way.\n",
    );
    o.push_str(
        "\nWhat each sigma (σ) is: all are 1-sigma standard deviations estimated by the recovery's \
         least-squares fit (scaled by its residuals' variance and by their autocorrelation time: \
         errors correlated along the drive count as fewer independent ones; raised where the noise \
         identified from the drive is a slow wander or a dead-reckoned drift, which the fit \
         absorbs), in the unit of the quantity.\n\
         - sigmaRadius_m / sigma_radius / σ radius: of the radius of an arc; of a clothoid of the \
         radius at its END (R = 1/curvature at the end; none for a clothoid ending on a tangent).\n\
         - sigmaLength_m: of the element's length.\n\
         - sigmaPosition_m: of the element's start point, horizontal (square root of the sum of the \
         easting and northing variances), never below the trajectory's own σ around that point.\n\
         - residualRms_m: not a σ: the RMS of the orthogonal distances of the trajectory points \
         fitted to the element.\n\
         - σ elevation (profile): of the PVI elevation.\n\
         - trajectory sigma_e_m / sigma_n_m: of each epoch's easting / northing from the \
         georeferencing filter.\n\
         - GDF accuracy: of the row's value, in its unit, propagated from the above (RA, CU of arcs; \
         CE, CP of clothoids); empty where nothing is estimated.\n",
    );
    o.push_str(
        "\nGDF attribute codes (ID.gdf.csv attribute_code; value in unit, over pos_from_m..pos_to_m):\n",
    );
    for a in trasse_export_gdf::catalogue::catalogue() {
        let unit = if a.code == "EL" {
            trasse_export_gdf::elevation_unit(datum).to_string()
        } else if a.unit.is_empty() {
            "-".to_string()
        } else {
            a.unit.clone()
        };
        let _ = writeln!(o, "- {}  {} [{}]: {}", a.code, a.name, unit, a.note);
    }
    if !p.meta.accuracy.is_empty() {
        o.push_str("\nAccuracy against the reference:\n");
        for f in &p.meta.accuracy {
            let _ = writeln!(o, "- {}: {:.3} {} ({})", f.quantity, f.value, f.unit, f.detail);
        }
    }
    o
}
