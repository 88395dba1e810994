//! How one drive divides into **passes** over roads and the **connectors** between
//! them (U-turns, junction turns, roundabouts, stops, gaps): the drive's layout that
//! recovery finds before fitting elements and exporters write beside the alignments.
//!
//! A pass is a stretch of the trajectory driven along one road in one direction
//! without a manoeuvre; each pass belongs to one road (one alignment of the drive),
//! driven in the road's station direction or against it, in a lane at a lateral
//! offset from the road's reference line. The reference line of a road driven in
//! several lanes is the centre of the driven lanes (the mean of the lane offsets, each
//! lane counted once), so its lane offsets are centred on 0.

use serde::{Deserialize, Serialize};

/// What a connector between two passes is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ConnectorKind {
    /// The direction of travel reverses (U-turn, three-point turn, turnaround).
    UTurn,
    /// A sharp turn from one road onto another (more than about 60° within a few tens of metres).
    JunctionTurn,
    /// A circulation turning through more than 270° in total (a roundabout, a turning loop).
    Roundabout,
    /// The vehicle stood still and drove on in another direction.
    Stop,
    /// No positions for a while, and the drive did not continue along the road it left.
    Gap,
    /// A long stretch driven slowly and tortuously off the road network (yard, car park).
    OffRoad,
}

impl ConnectorKind {
    /// Lower-case name as written in outputs (`u_turn`, `junction_turn`, …).
    pub fn as_str(self) -> &'static str {
        match self {
            ConnectorKind::UTurn => "u_turn",
            ConnectorKind::JunctionTurn => "junction_turn",
            ConnectorKind::Roundabout => "roundabout",
            ConnectorKind::Stop => "stop",
            ConnectorKind::Gap => "gap",
            ConnectorKind::OffRoad => "off_road",
        }
    }
}

/// A manoeuvre between two passes, reported instead of fitted.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Connector {
    /// What the manoeuvre is.
    pub kind: ConnectorKind,
    /// Index of the first and one past the last trajectory epoch of the manoeuvre.
    pub epochs: (usize, usize),
    /// Easting of the manoeuvre's middle epoch, m.
    pub easting_m: f64,
    /// Northing of the manoeuvre's middle epoch, m.
    pub northing_m: f64,
    /// Time of the first and last epoch, GPS seconds of week (`NaN` without times).
    #[serde(with = "pair_nan")]
    pub time_s: (f64, f64),
    /// Length driven through the manoeuvre, m (across a gap: the straight jump).
    pub length_m: f64,
    /// Heading change from the pass before to the pass after, degrees, positive left
    /// (counter-clockwise), in (−180, 180].
    pub turn_deg: f64,
    /// Passes before and after (indices into [`DriveLayout::passes`]), where there are.
    pub between: (Option<usize>, Option<usize>),
}

/// One pass over a road.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Pass {
    /// Index of the road (the drive's alignment) it belongs to.
    pub road: usize,
    /// Index of the first and one past the last trajectory epoch.
    pub epochs: (usize, usize),
    /// Whether it was driven in the road's station direction.
    pub forward: bool,
    /// Lateral offset of the pass from the road's reference line, m, positive to the
    /// left of the station direction (a right-hand lane driven against the stations
    /// has a positive offset).
    pub lane_offset_m: f64,
    /// 1σ of [`lane_offset_m`](Self::lane_offset_m), m (under the residuals'
    /// correlation; `NaN` when the road has this pass alone).
    #[serde(with = "crate::serde_nan")]
    pub lane_offset_sigma_m: f64,
    /// Stations of the road the pass covers, m (from ≤ to, whatever its direction).
    pub station_m: (f64, f64),
    /// Time of the first and last epoch, GPS seconds of week (`NaN` without times).
    #[serde(with = "pair_nan")]
    pub time_s: (f64, f64),
}

/// A drive's passes and connectors.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct DriveLayout {
    /// The passes in time order.
    pub passes: Vec<Pass>,
    /// The connectors in time order.
    pub connectors: Vec<Connector>,
}

impl DriveLayout {
    /// Whether the drive was split: more than one pass, or a connector (a drive that
    /// is one road driven once has neither, and outputs say nothing of passes).
    pub fn is_split(&self) -> bool {
        self.passes.len() > 1 || !self.connectors.is_empty()
    }
}

/// `(f64, f64)` pairs with `NaN` as `null` in JSON.
mod pair_nan {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(v: &(f64, f64), s: S) -> Result<S::Ok, S::Error> {
        let f = |x: f64| x.is_finite().then_some(x);
        (f(v.0), f(v.1)).serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<(f64, f64), D::Error> {
        let (a, b) = <(Option<f64>, Option<f64>)>::deserialize(d)?;
        Ok((a.unwrap_or(f64::NAN), b.unwrap_or(f64::NAN)))
    }
}
