//! Drives that are not one road driven once: there and back with a U-turn, three roads
//! joined by a junction turn and a roundabout, three roads round a block (two junction
//! turns and a roundabout), a stop at a fork, a yard visit, a road driven twice, and
//! the same road on two days as two drives. Each is a position
//! series at 10 Hz with survey noise plus its truth: the roads' centre lines, which
//! stretch of the series is a pass over which road in which lane, and where the
//! manoeuvres are.
//!
//! Roads are driven in the right-hand lane, 1.75 m right of the centre line (lanes
//! 3.5 m wide); manoeuvres are driven at 4 m/s along free curves (cubic Hermite or a
//! chain of arcs) that leave one lane and arrive in the next.

use super::{chain_track, clothoid, survey_noise};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use trasse_core::alignment::ElementSpec;
use trasse_core::passes::ConnectorKind;
use trasse_core::{Alignment, Pose, Trajectory};

/// Lane offset of the right-hand lane from the centre line, m (negative: right).
pub const RIGHT_LANE_M: f64 = -1.75;
/// Speed through manoeuvres, m/s.
pub const MANOEUVRE_SPEED_MPS: f64 = 4.0;
/// Sample rate, Hz.
const RATE_HZ: f64 = 10.0;

/// A pass of the truth: which samples, which road, which direction and lane.
#[derive(Debug, Clone, PartialEq)]
pub struct TruthPass {
    /// Index into [`MultiPassDrive::roads`].
    pub road: usize,
    /// First and one past the last sample.
    pub samples: (usize, usize),
    /// Driven in the road's station direction.
    pub forward: bool,
    /// Lateral offset from the centre line, m, positive left of the station direction.
    pub lane_offset_m: f64,
}

/// A manoeuvre of the truth.
#[derive(Debug, Clone, PartialEq)]
pub struct TruthConnector {
    /// What it is.
    pub kind: ConnectorKind,
    /// First and one past the last sample (empty for a gap).
    pub samples: (usize, usize),
}

/// A simulated drive over several passes.
#[derive(Debug, Clone, PartialEq)]
pub struct MultiPassDrive {
    /// Name of the drive kind.
    pub name: String,
    /// The roads' centre lines.
    pub roads: Vec<Alignment>,
    /// Time of each sample, s.
    pub time_s: Vec<f64>,
    /// Easting of each sample, m.
    pub easting_m: Vec<f64>,
    /// Northing of each sample, m.
    pub northing_m: Vec<f64>,
    /// Height of each sample, m.
    pub height_m: Vec<f64>,
    /// The passes in time order.
    pub passes: Vec<TruthPass>,
    /// The manoeuvres in time order.
    pub connectors: Vec<TruthConnector>,
}

impl MultiPassDrive {
    /// The series as a trajectory without σ's, heading or speed (source `external`).
    pub fn trajectory(&self) -> Trajectory {
        let columns = [&self.time_s[..], &self.easting_m, &self.northing_m, &self.height_m];
        super::series_trajectory(columns, None, Some("EPSG:25832".into()))
    }

    /// The series as a trajectory CSV `time,easting,northing,height`, as `trasse recover` reads it.
    pub fn to_csv(&self) -> String {
        let mut out = String::from("time,easting,northing,height\n");
        for k in 0..self.time_s.len() {
            out.push_str(&format!(
                "{:.2},{:.4},{:.4},{:.4}\n",
                self.time_s[k], self.easting_m[k], self.northing_m[k], self.height_m[k]
            ));
        }
        out
    }
}

impl MultiPassDrive {
    /// The reference line of road `road` as recovery defines it: the centre of the
    /// lanes its passes drive (each lane once), [`offset_alignment`] of the centre line.
    pub fn reference_line(&self, road: usize) -> Alignment {
        let mut lanes: Vec<f64> =
            self.passes.iter().filter(|p| p.road == road).map(|p| p.lane_offset_m).collect();
        lanes.sort_by(f64::total_cmp);
        lanes.dedup();
        let centre = lanes.iter().sum::<f64>() / lanes.len().max(1) as f64;
        offset_alignment(&self.roads[road], centre)
    }

    /// The drive with every `k`-th sample only (10 Hz → 1 Hz: `k` = 10).
    pub fn every(&self, k: usize) -> MultiPassDrive {
        let k = k.max(1);
        self.keep(|i| i % k == 0)
    }

    /// The drive without times, a sample every `spacing_m` of path at most (as a
    /// position-only series is given).
    pub fn untimed_every_m(&self, spacing_m: f64) -> MultiPassDrive {
        let mut last: Option<(f64, f64)> = None;
        let keep: Vec<bool> = (0..self.time_s.len())
            .map(|i| {
                let p = (self.easting_m[i], self.northing_m[i]);
                let far = last.is_none_or(|l| (p.0 - l.0).hypot(p.1 - l.1) >= spacing_m);
                if far {
                    last = Some(p);
                }
                far
            })
            .collect();
        let mut d = self.keep(|i| keep[i]);
        d.time_s.fill(f64::NAN);
        d
    }

    /// The drive with a Gauss–Markov error per axis added (σ `sigma_m`, correlation
    /// time `tau_s`), as a GNSS receiver's.
    pub fn with_gauss_markov(&self, sigma_m: f64, tau_s: f64, seed: u64) -> MultiPassDrive {
        let mut rng = stream(seed, "multi-pass-gauss-markov");
        let mut d = self.clone();
        let de = super::gauss_markov(&d.time_s, sigma_m, tau_s, &mut rng);
        let dn = super::gauss_markov(&d.time_s, sigma_m, tau_s, &mut rng);
        for k in 0..d.time_s.len() {
            d.easting_m[k] += de[k];
            d.northing_m[k] += dn[k];
        }
        d
    }

    /// The drive standing still for `seconds` at sample `at` (10 Hz samples of its
    /// position with 2 cm of white jitter, times after it shifted): a stop at a traffic
    /// light, say; the pass or manoeuvre holding `at` holds the stop.
    pub fn with_stop(&self, at: usize, seconds: f64, seed: u64) -> MultiPassDrive {
        let mut rng = stream(seed, "multi-pass-stop");
        let n = (seconds * RATE_HZ).round() as usize;
        let mut d = self.clone();
        let (e, nn, h) = (d.easting_m[at], d.northing_m[at], d.height_m[at]);
        for v in d.time_s[at + 1..].iter_mut() {
            *v += seconds;
        }
        let t0 = d.time_s[at];
        for k in 1..=n {
            let i = at + k;
            d.time_s.insert(i, t0 + k as f64 / RATE_HZ);
            d.easting_m.insert(i, e + 0.02 * super::normal(&mut rng));
            d.northing_m.insert(i, nn + 0.02 * super::normal(&mut rng));
            d.height_m.insert(i, h);
        }
        let shift = |i: usize| if i > at { i + n } else { i };
        for p in &mut d.passes {
            p.samples = (shift(p.samples.0), shift(p.samples.1));
        }
        for c in &mut d.connectors {
            c.samples = (shift(c.samples.0), shift(c.samples.1));
        }
        d
    }

    /// The drive from sample `first` on (its start not logged).
    pub fn from_sample(&self, first: usize) -> MultiPassDrive {
        let mut d = self.keep(|i| i >= first);
        let t0 = d.time_s.first().copied().unwrap_or(0.0);
        for t in &mut d.time_s {
            *t -= t0;
        }
        d
    }

    /// The drive without the samples `range` (positions missing there: a gap).
    pub fn without(&self, range: std::ops::Range<usize>) -> MultiPassDrive {
        self.keep(|i| !range.contains(&i))
    }

    /// The samples `keep` says, with the passes' and connectors' ranges mapped.
    fn keep(&self, keep: impl Fn(usize) -> bool) -> MultiPassDrive {
        let n = self.time_s.len();
        let kept: Vec<usize> = (0..n).filter(|&i| keep(i)).collect();
        // New index of the first kept sample at or after each old index.
        let map = |old: usize| kept.partition_point(|&i| i < old);
        let pick = |v: &[f64]| kept.iter().map(|&i| v[i]).collect::<Vec<f64>>();
        MultiPassDrive {
            name: self.name.clone(),
            roads: self.roads.clone(),
            time_s: pick(&self.time_s),
            easting_m: pick(&self.easting_m),
            northing_m: pick(&self.northing_m),
            height_m: pick(&self.height_m),
            passes: self
                .passes
                .iter()
                .map(|p| TruthPass { samples: (map(p.samples.0), map(p.samples.1)), ..p.clone() })
                .collect(),
            connectors: self
                .connectors
                .iter()
                .map(|c| TruthConnector { samples: (map(c.samples.0), map(c.samples.1)), ..c.clone() })
                .collect(),
        }
    }
}

/// One stretch of a drive.
enum Leg {
    /// Along road `road` from station `from_m` to `to_m` (backwards when smaller), in
    /// the lane at `lane_m` (positive left of the station direction).
    Road { road: usize, from_m: f64, to_m: f64, lane_m: f64 },
    /// Along a free path (points 0.5 m apart), a manoeuvre of this kind.
    Free { kind: ConnectorKind, points: Vec<(f64, f64)> },
    /// No samples for this long, s.
    Gap(f64),
}

/// The position `lane_m` left of the pose.
fn beside(p: Pose, lane_m: f64) -> Pose {
    // Left normal of the tangent (sin θ, cos θ) in (E, N): (−cos θ, sin θ).
    Pose::new(
        p.easting_m - lane_m * p.heading_rad.cos(),
        p.northing_m + lane_m * p.heading_rad.sin(),
        p.heading_rad,
    )
}

/// The alignment `offset_m` to the left of `a` (negative: right), as a chain of each
/// element's `offset_spec` (the offset of a clothoid is no clothoid: the lines after
/// a curve lie a few centimetres off; [`four_roads_track`]'s lanes are made exact).
pub fn offset_alignment(a: &Alignment, offset_m: f64) -> Alignment {
    let specs: Vec<ElementSpec> =
        a.elements.iter().map(|e| offset_spec(&ElementSpec::of(e), offset_m)).collect();
    let start = beside(a.elements[0].start, offset_m);
    Alignment::from_chain(a.name.clone(), start, a.sta_start_m, &specs).expect("a valid offset chain")
}

/// `a` with its stations the other way: its elements in reverse order from its end,
/// facing back, every curvature of the other sign (the road as driven against `a`).
pub fn reversed_alignment(a: &Alignment) -> Alignment {
    let specs: Vec<ElementSpec> = a.elements.iter().map(ElementSpec::of).collect();
    let end = a.pose_at(a.sta_end_m());
    let start = Pose::new(
        end.easting_m,
        end.northing_m,
        trasse_core::angle::normalize_azimuth(end.heading_rad + std::f64::consts::PI),
    );
    Alignment::from_chain(a.name.clone(), start, a.sta_start_m, &reversed(&specs))
        .expect("a valid reversed chain")
}

/// The element `offset_m` beside `s` (left positive): a line stays a line, an arc of
/// curvature κ becomes one of κ/(1 − oκ) over (1 − oκ) of its length, a clothoid one
/// between the offset end curvatures over the length that keeps its deflection (the
/// heading change of the offset curve is the road's).
fn offset_spec(s: &ElementSpec, offset_m: f64) -> ElementSpec {
    let o = offset_m;
    match *s {
        ElementSpec::Line { length_m } => line(length_m),
        ElementSpec::Arc { length_m, curvature_per_m: k } => arc(length_m * (1.0 - o * k), k / (1.0 - o * k)),
        ElementSpec::Clothoid { length_m, curvature_start_per_m: k0, curvature_end_per_m: k1 } => {
            let (a, b) = (k0 / (1.0 - o * k0), k1 / (1.0 - o * k1));
            let length = if (a + b).abs() > 1e-12 {
                length_m * (k0 + k1) / (a + b)
            } else {
                length_m * (1.0 - o * (k0 + k1) / 2.0)
            };
            clothoid(length, a, b)
        }
    }
}

/// Points 0.5 m apart along the cubic Hermite curve from `a` to `b` with tangents of
/// `scale_m` in their headings.
fn hermite(a: Pose, b: Pose, scale_m: f64) -> Vec<(f64, f64)> {
    let (ta, tb) = (
        trasse_core::angle::azimuth_to_unit(a.heading_rad),
        trasse_core::angle::azimuth_to_unit(b.heading_rad),
    );
    let at = |u: f64| {
        let (h00, h10, h01, h11) = (
            2.0 * u.powi(3) - 3.0 * u * u + 1.0,
            u.powi(3) - 2.0 * u * u + u,
            -2.0 * u.powi(3) + 3.0 * u * u,
            u.powi(3) - u * u,
        );
        (
            h00 * a.easting_m + h10 * scale_m * ta.0 + h01 * b.easting_m + h11 * scale_m * tb.0,
            h00 * a.northing_m + h10 * scale_m * ta.1 + h01 * b.northing_m + h11 * scale_m * tb.1,
        )
    };
    let fine: Vec<(f64, f64)> = (0..=2000).map(|k| at(k as f64 / 2000.0)).collect();
    let mut out = vec![fine[0]];
    let mut since = 0.0;
    for w in fine.windows(2) {
        since += (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1);
        if since >= 0.5 {
            out.push(w[1]);
            since = 0.0;
        }
    }
    out
}

/// Points 0.5 m apart along a chain of elements from `start`, and its end pose.
fn chain_path(start: Pose, specs: &[ElementSpec]) -> (Vec<(f64, f64)>, Pose) {
    let a = Alignment::from_chain("manoeuvre", start, 0.0, specs).expect("a valid chain");
    let pts = a.sample(0.5).iter().map(|s| (s.pose.easting_m, s.pose.northing_m)).collect();
    (pts, a.pose_at(a.sta_end_m()))
}

/// Samples the legs at [`RATE_HZ`] with survey noise.
fn drive(
    name: &str,
    roads: Vec<Alignment>,
    legs: &[Leg],
    road_speed_mps: f64,
    rng: &mut ChaCha8Rng,
) -> MultiPassDrive {
    let dt = 1.0 / RATE_HZ;
    let (mut t_now, mut time_s, mut e, mut n) = (0.0, vec![], vec![], vec![]);
    let (mut passes, mut connectors) = (vec![], vec![]);
    for leg in legs {
        let first = time_s.len();
        match leg {
            Leg::Road { road, from_m, to_m, lane_m } => {
                let st = roads[*road].stationed();
                let dir = (to_m - from_m).signum();
                let steps = ((to_m - from_m).abs() / (road_speed_mps * dt)).floor() as usize;
                for k in 0..=steps {
                    let s = from_m + dir * k as f64 * road_speed_mps * dt;
                    // The lane is on the driver's right: offset `lane_m` in station direction terms.
                    let p = beside(st.pose_at(s), *lane_m);
                    time_s.push(t_now);
                    e.push(p.easting_m);
                    n.push(p.northing_m);
                    t_now += dt;
                }
                passes.push(TruthPass {
                    road: *road,
                    samples: (first, time_s.len()),
                    forward: dir > 0.0,
                    lane_offset_m: *lane_m,
                });
            }
            Leg::Free { kind, points } => {
                let step = (MANOEUVRE_SPEED_MPS * dt / 0.5).round().max(1.0) as usize;
                // The first and last points are the lanes the legs either side drive in.
                for p in points.iter().skip(step).step_by(step) {
                    time_s.push(t_now);
                    e.push(p.0);
                    n.push(p.1);
                    t_now += dt;
                }
                connectors.push(TruthConnector { kind: *kind, samples: (first, time_s.len()) });
            }
            Leg::Gap(seconds) => {
                t_now += seconds;
                connectors.push(TruthConnector { kind: ConnectorKind::Gap, samples: (first, first) });
            }
        }
    }
    let err = survey_noise(&time_s, rng);
    for k in 0..time_s.len() {
        e[k] += err[0][k];
        n[k] += err[1][k];
    }
    let height_m = err[2].iter().map(|v| 100.0 + v).collect();
    MultiPassDrive {
        name: name.into(),
        roads,
        time_s,
        easting_m: e,
        northing_m: n,
        height_m,
        passes,
        connectors,
    }
}

fn line(length_m: f64) -> ElementSpec {
    ElementSpec::Line { length_m }
}

fn arc(length_m: f64, curvature_per_m: f64) -> ElementSpec {
    ElementSpec::Arc { length_m, curvature_per_m }
}

/// Transition, arc and transition of radius `r_m` (negative: right).
fn curve(transition_m: f64, arc_m: f64, r_m: f64) -> [ElementSpec; 3] {
    let k = 1.0 / r_m;
    [clothoid(transition_m, 0.0, k), arc(arc_m, k), clothoid(transition_m, k, 0.0)]
}

/// A line of `before_m`, a curve (`curve(transition_m, arc_m, r_m)`) and a line of
/// `after_m`: the simulated roads' usual shape.
fn line_curve_line(
    before_m: f64,
    (transition_m, arc_m, r_m): (f64, f64, f64),
    after_m: f64,
) -> Vec<ElementSpec> {
    let mut specs = vec![line(before_m)];
    specs.extend(curve(transition_m, arc_m, r_m));
    specs.push(line(after_m));
    specs
}

fn road(name: &str, start: Pose, specs: &[ElementSpec]) -> Alignment {
    Alignment::from_chain(name, start, 0.0, specs).expect("a valid chain")
}

/// A 2.4 km road (R 400 m left, R 600 m right) driven out in the right lane, turned
/// round with a U-turn at its end and driven back in the other lane.
pub fn there_and_back(seed: u64) -> MultiPassDrive {
    let mut rng = stream(seed, "there-and-back");
    let mut specs = line_curve_line(300.0, (80.0, 250.0, 400.0), 400.0);
    specs.extend(curve(100.0, 300.0, -600.0));
    specs.push(line(300.0));
    let base = chain_track("there-and-back", 60.0, &specs).alignment;
    let speed = rng.random_range(12.0..18.0);
    there_and_back_along(&base, "there-and-back", speed, &mut rng)
}

/// `road` (any centre line: a real design, say) driven out in the right-hand lane,
/// turned round with a U-turn at its end and driven back in the other lane, at 12–18
/// m/s drawn from `seed`.
pub fn there_and_back_on(road: &Alignment, seed: u64) -> MultiPassDrive {
    let mut rng = stream(seed, "there-and-back-on");
    let speed = rng.random_range(12.0..18.0);
    there_and_back_along(road, &format!("{}-there-and-back", road.name), speed, &mut rng)
}

fn there_and_back_along(
    road: &Alignment,
    name: &str,
    speed_mps: f64,
    rng: &mut ChaCha8Rng,
) -> MultiPassDrive {
    let (start, end) = (road.sta_start_m, road.sta_end_m());
    let p = road.pose_at(end);
    let back = Pose::new(p.easting_m, p.northing_m, p.heading_rad + std::f64::consts::PI);
    let turn = hermite(beside(p, RIGHT_LANE_M), beside(back, RIGHT_LANE_M), 30.0);
    let legs = [
        Leg::Road { road: 0, from_m: start, to_m: end, lane_m: RIGHT_LANE_M },
        Leg::Free { kind: ConnectorKind::UTurn, points: turn },
        Leg::Road { road: 0, from_m: end, to_m: start, lane_m: -RIGHT_LANE_M },
    ];
    drive(name, vec![road.clone()], &legs, speed_mps, rng)
}

/// A road driven out, then into a yard beside its end (a slow 400 m of turns about a
/// 60 m square, a minute parked in the middle of it), and back along the road in the
/// other lane.
pub fn yard_visit(seed: u64) -> MultiPassDrive {
    let mut rng = stream(seed, "yard-visit");
    let specs = line_curve_line(400.0, (80.0, 200.0, 500.0), 300.0);
    let base = chain_track("yard-visit", 120.0, &specs).alignment;
    let end = base.sta_end_m();
    let p = base.pose_at(end);
    let back = Pose::new(p.easting_m, p.northing_m, p.heading_rad + std::f64::consts::PI);
    // Waypoints of the yard in the road's frame at its end: (ahead, left) m, heading.
    let at = |ahead: f64, left: f64, turn_deg: f64| {
        let (te, tn) = trasse_core::angle::azimuth_to_unit(p.heading_rad);
        Pose::new(
            p.easting_m + ahead * te - left * tn,
            p.northing_m + ahead * tn + left * te,
            p.heading_rad - turn_deg.to_radians(),
        )
    };
    let stops = [
        beside(p, RIGHT_LANE_M),
        at(40.0, -30.0, -90.0),
        at(80.0, -60.0, 0.0),
        at(110.0, -20.0, 90.0),
        at(70.0, 10.0, 180.0),
        at(30.0, -40.0, 90.0),
        at(60.0, -20.0, 0.0),
        beside(back, RIGHT_LANE_M),
    ];
    let mut yard = vec![];
    for w in stops.windows(2) {
        let part = hermite(w[0], w[1], 40.0);
        yard.extend(if yard.is_empty() { &part[..] } else { &part[1..] });
    }
    let speed = rng.random_range(12.0..18.0);
    let legs = [
        Leg::Road { road: 0, from_m: 0.0, to_m: end, lane_m: RIGHT_LANE_M },
        Leg::Free { kind: ConnectorKind::OffRoad, points: yard },
        Leg::Road { road: 0, from_m: end, to_m: 0.0, lane_m: -RIGHT_LANE_M },
    ];
    let d = drive("yard-visit", vec![base], &legs, speed, &mut rng);
    let (a, b) = d.connectors[0].samples;
    d.with_stop((a + b) / 2, 60.0, seed)
}

/// Three roads: the first turns right onto the second at a junction (R 15 m), the
/// second meets the third at a roundabout (R 18 m, entered and left by R 20 m
/// deflections, a left turn through it).
pub fn three_roads(seed: u64) -> MultiPassDrive {
    let mut rng = stream(seed, "three-roads");
    let s1 = line_curve_line(350.0, (60.0, 150.0, 350.0), 300.0);
    let r1 = chain_track("road-1", 90.0, &s1).alignment;
    let quarter = std::f64::consts::FRAC_PI_2;
    let (junction, q) = chain_path(
        beside(r1.pose_at(r1.sta_end_m()), RIGHT_LANE_M),
        &[line(5.0), arc(15.0 * quarter, -1.0 / 15.0), line(5.0)],
    );
    let s2 = line_curve_line(300.0, (80.0, 200.0, -500.0), 300.0);
    let r2 = road("road-2", beside(q, -RIGHT_LANE_M), &s2);
    let (eighth, half) = (std::f64::consts::FRAC_PI_4, std::f64::consts::PI);
    let (round, q) = chain_path(
        beside(r2.pose_at(r2.sta_end_m()), RIGHT_LANE_M),
        &[arc(20.0 * eighth, -1.0 / 20.0), arc(18.0 * half, 1.0 / 18.0), arc(20.0 * eighth, -1.0 / 20.0)],
    );
    let s3 = line_curve_line(400.0, (60.0, 200.0, 300.0), 200.0);
    let r3 = road("road-3", beside(q, -RIGHT_LANE_M), &s3);
    let speed = rng.random_range(12.0..18.0);
    let legs = [
        Leg::Road { road: 0, from_m: 0.0, to_m: r1.sta_end_m(), lane_m: RIGHT_LANE_M },
        Leg::Free { kind: ConnectorKind::JunctionTurn, points: junction },
        Leg::Road { road: 1, from_m: 0.0, to_m: r2.sta_end_m(), lane_m: RIGHT_LANE_M },
        Leg::Free { kind: ConnectorKind::Roundabout, points: round },
        Leg::Road { road: 2, from_m: 0.0, to_m: r3.sta_end_m(), lane_m: RIGHT_LANE_M },
    ];
    drive("three-roads", vec![r1, r2, r3], &legs, speed, &mut rng)
}

/// The chain `specs` from `start`: where it ends, relative to `start`, m (east, north),
/// and its end heading.
fn displacement(start_heading_rad: f64, specs: &[ElementSpec]) -> ((f64, f64), f64) {
    let a = Alignment::from_chain("probe", Pose::new(0.0, 0.0, start_heading_rad), 0.0, specs)
        .expect("a valid chain");
    let end = a.pose_at(a.sta_end_m());
    ((end.easting_m, end.northing_m), end.heading_rad)
}

/// A left junction turn of R 12 m through `turn_rad`, 5 m straight either side.
fn left_turn(turn_rad: f64) -> [ElementSpec; 3] {
    [line(5.0), arc(12.0 * turn_rad, 1.0 / 12.0), line(5.0)]
}

/// Three roads round a block, every manoeuvre a left turn: a junction turn (R 12 m,
/// 100°) from the first onto the second, a roundabout (R 18 m, entered and left by
/// R 20 m deflections, 120° net) onto the third, a junction turn (R 12 m) back onto
/// the first, which is then driven again for 600 m in the same lane. The third road's
/// two lines are solved for, so that the block closes exactly.
pub fn round_the_block(seed: u64) -> MultiPassDrive {
    let mut rng = stream(seed, "round-the-block");
    let s1 = line_curve_line(350.0, (60.0, 150.0, 350.0), 300.0);
    let r1 = road("road-1", Pose::new(500_000.0, 5_400_000.0, 90f64.to_radians()), &s1);
    let (turn_1, q) =
        chain_path(beside(r1.pose_at(r1.sta_end_m()), RIGHT_LANE_M), &left_turn(100f64.to_radians()));
    let s2 = line_curve_line(300.0, (80.0, 200.0, -500.0), 300.0);
    let r2 = road("road-2", beside(q, -RIGHT_LANE_M), &s2);
    let (eighth, deg) = (std::f64::consts::FRAC_PI_4, 1f64.to_radians());
    let (round, q) = chain_path(
        beside(r2.pose_at(r2.sta_end_m()), RIGHT_LANE_M),
        &[
            arc(20.0 * eighth, -1.0 / 20.0),
            arc(18.0 * 210.0 * deg, 1.0 / 18.0),
            arc(20.0 * eighth, -1.0 / 20.0),
        ],
    );
    // Road 3: line L1, a left curve, line L2, then the junction turn onto road 1's start
    // lane; L1 and L2 from the 2×2 system that puts the turn's end there.
    let c0 = beside(q, -RIGHT_LANE_M);
    let bend = curve(60.0, 200.0, 300.0);
    let (bend_d, h3) = displacement(c0.heading_rad, &bend);
    let back_onto_1 = trasse_core::angle::normalize_azimuth(h3 - r1.pose_at(0.0).heading_rad);
    let (turn_d, _) = displacement(h3, &left_turn(back_onto_1));
    let lane_1 = beside(r1.pose_at(0.0), RIGHT_LANE_M);
    let end_3 =
        beside(Pose::new(lane_1.easting_m - turn_d.0, lane_1.northing_m - turn_d.1, h3), -RIGHT_LANE_M);
    let (u, v) =
        (trasse_core::angle::azimuth_to_unit(c0.heading_rad), trasse_core::angle::azimuth_to_unit(h3));
    let (re, rn) = (end_3.easting_m - c0.easting_m - bend_d.0, end_3.northing_m - c0.northing_m - bend_d.1);
    let det = u.0 * v.1 - u.1 * v.0;
    let (l1, l2) = ((re * v.1 - rn * v.0) / det, (u.0 * rn - u.1 * re) / det);
    assert!(l1 > 100.0 && l2 > 100.0, "the block closes with lines of {l1:.0} and {l2:.0} m");
    let mut s3 = vec![line(l1)];
    s3.extend(bend);
    s3.push(line(l2));
    let r3 = road("road-3", c0, &s3);
    let (turn_2, _) = chain_path(beside(r3.pose_at(r3.sta_end_m()), RIGHT_LANE_M), &left_turn(back_onto_1));
    let speed = rng.random_range(12.0..18.0);
    let legs = [
        Leg::Road { road: 0, from_m: 0.0, to_m: r1.sta_end_m(), lane_m: RIGHT_LANE_M },
        Leg::Free { kind: ConnectorKind::JunctionTurn, points: turn_1 },
        Leg::Road { road: 1, from_m: 0.0, to_m: r2.sta_end_m(), lane_m: RIGHT_LANE_M },
        Leg::Free { kind: ConnectorKind::Roundabout, points: round },
        Leg::Road { road: 2, from_m: 0.0, to_m: r3.sta_end_m(), lane_m: RIGHT_LANE_M },
        Leg::Free { kind: ConnectorKind::JunctionTurn, points: turn_2 },
        Leg::Road { road: 0, from_m: 0.0, to_m: 600.0, lane_m: RIGHT_LANE_M },
    ];
    drive("round-the-block", vec![r1, r2, r3], &legs, speed, &mut rng)
}

/// A stop at a fork: a road driven to a give-way line, twenty seconds standing there,
/// then a 45° bear to the right (R 15 m) onto a second road. The bend alone is too
/// slight for a junction turn; the stop with the heading changing after it is what
/// divides the two roads.
pub fn stop_at_a_fork(seed: u64) -> MultiPassDrive {
    let mut rng = stream(seed, "stop-at-a-fork");
    let s1 = line_curve_line(300.0, (60.0, 180.0, -450.0), 300.0);
    let r1 = road("road-1", Pose::new(500_000.0, 5_400_000.0, 20f64.to_radians()), &s1);
    let (fork, q) = chain_path(
        beside(r1.pose_at(r1.sta_end_m()), RIGHT_LANE_M),
        &[arc(15.0 * std::f64::consts::FRAC_PI_4, -1.0 / 15.0), line(5.0)],
    );
    let s2 = line_curve_line(350.0, (70.0, 200.0, 600.0), 250.0);
    let r2 = road("road-2", beside(q, -RIGHT_LANE_M), &s2);
    let speed = rng.random_range(12.0..18.0);
    let legs = [
        Leg::Road { road: 0, from_m: 0.0, to_m: r1.sta_end_m(), lane_m: RIGHT_LANE_M },
        Leg::Free { kind: ConnectorKind::Stop, points: fork },
        Leg::Road { road: 1, from_m: 0.0, to_m: r2.sta_end_m(), lane_m: RIGHT_LANE_M },
    ];
    let d = drive("stop-at-a-fork", vec![r1, r2], &legs, speed, &mut rng);
    let at = d.connectors[0].samples.0;
    d.with_stop(at, 20.0, seed)
}

/// The same road on two days, as two drives: [`there_and_back`]'s road driven out in
/// the right-hand lane on the first day, and on the second day back in the other lane
/// at another speed, with noise of its own (each drive one pass, one road).
pub fn two_days(seed: u64) -> [MultiPassDrive; 2] {
    let road_line = there_and_back(seed).roads[0].clone();
    let end = road_line.sta_end_m();
    let day = |n: usize, from_m: f64, to_m: f64, lane_m: f64| {
        let mut rng = stream(seed, &format!("two-days-{n}"));
        let speed = rng.random_range(12.0..18.0);
        let legs = [Leg::Road { road: 0, from_m, to_m, lane_m }];
        drive(&format!("day-{n}"), vec![road_line.clone()], &legs, speed, &mut rng)
    };
    [day(1, 0.0, end, RIGHT_LANE_M), day(2, end, 0.0, -RIGHT_LANE_M)]
}

/// The interchange loop ([`super::loop_track`], crossing itself) driven twice in the
/// same lane, a minute without positions between (the van went round to its start).
pub fn loop_twice(seed: u64) -> MultiPassDrive {
    let mut rng = stream(seed, "loop-twice");
    let track = super::loop_track().alignment;
    let end = track.sta_end_m();
    let speed = rng.random_range(12.0..18.0);
    let legs = [
        Leg::Road { road: 0, from_m: 0.0, to_m: end, lane_m: RIGHT_LANE_M },
        Leg::Gap(60.0),
        Leg::Road { road: 0, from_m: 0.0, to_m: end, lane_m: RIGHT_LANE_M },
    ];
    drive("loop-twice", vec![track], &legs, speed, &mut rng)
}

/// The pass over road 0 alone of [`loop_twice`]'s drive (its first pass), for comparing
/// one pass with two.
pub fn loop_once(seed: u64) -> MultiPassDrive {
    let mut d = loop_twice(seed);
    let (a, b) = d.passes[0].samples;
    d.time_s.truncate(b);
    d.easting_m.truncate(b);
    d.northing_m.truncate(b);
    d.height_m.truncate(b);
    d.passes.truncate(1);
    d.connectors.clear();
    debug_assert_eq!(a, 0);
    d
}

/// A 5.4 km road from `start`: lines of 300–900 m between curves of R 400–1500 m
/// (left or right, 60–120 m transitions, 100–400 m arcs), drawn from `rng`.
fn random_road(name: &str, start: Pose, rng: &mut ChaCha8Rng) -> Alignment {
    let mut specs = vec![line(rng.random_range(300.0..600.0))];
    let mut length = specs_length(&specs);
    while length < 5000.0 {
        let r = rng.random_range(400.0..1500.0) * if rng.random_bool(0.5) { 1.0 } else { -1.0 };
        specs.extend(curve(rng.random_range(60.0..120.0), rng.random_range(100.0..400.0), r));
        specs.push(line(rng.random_range(300.0..900.0)));
        length = specs_length(&specs);
    }
    road(name, start, &specs)
}

fn specs_length(specs: &[ElementSpec]) -> f64 {
    specs
        .iter()
        .map(|s| match s {
            ElementSpec::Line { length_m }
            | ElementSpec::Arc { length_m, .. }
            | ElementSpec::Clothoid { length_m, .. } => *length_m,
        })
        .sum()
}

/// A 60-minute drive of 10 passes over 4 roads: four 5.4 km roads leave a hub in the
/// four diagonal directions; each is driven out, turned round with a U-turn and driven
/// back, then a junction turn at the hub leads onto the next; the first road is
/// driven out and back once more at the end (the bench of issue 17: 10 passes, 4 roads).
pub fn four_roads_ten_passes(seed: u64) -> MultiPassDrive {
    let mut rng = stream(seed, "four-roads-ten-passes");
    let hub = (500_000.0, 5_400_000.0);
    let roads: Vec<Alignment> = (0..4)
        .map(|k| {
            let az = (45.0 + 90.0 * k as f64).to_radians();
            let start = Pose::new(hub.0 + 25.0 * az.sin(), hub.1 + 25.0 * az.cos(), az);
            random_road(&format!("road-{}", k + 1), start, &mut rng)
        })
        .collect();
    let speed = rng.random_range(14.0..16.0);
    let mut legs = vec![];
    for (i, &r) in [0usize, 1, 2, 3, 0].iter().enumerate() {
        let a = &roads[r];
        let end = a.sta_end_m();
        if i > 0 {
            // From the previous road's start (arriving at the hub) onto this one.
            let prev = &roads[[0usize, 1, 2, 3, 0][i - 1]];
            let p = prev.pose_at(0.0);
            let arrive = Pose::new(p.easting_m, p.northing_m, p.heading_rad + std::f64::consts::PI);
            let points = hermite(beside(arrive, RIGHT_LANE_M), beside(a.pose_at(0.0), RIGHT_LANE_M), 25.0);
            legs.push(Leg::Free { kind: ConnectorKind::JunctionTurn, points });
        }
        legs.push(Leg::Road { road: r, from_m: 0.0, to_m: end, lane_m: RIGHT_LANE_M });
        let p = a.pose_at(end);
        let back = Pose::new(p.easting_m, p.northing_m, p.heading_rad + std::f64::consts::PI);
        legs.push(Leg::Free {
            kind: ConnectorKind::UTurn,
            points: hermite(beside(p, RIGHT_LANE_M), beside(back, RIGHT_LANE_M), 30.0),
        });
        legs.push(Leg::Road { road: r, from_m: end, to_m: 0.0, lane_m: -RIGHT_LANE_M });
    }
    drive("four-roads-ten-passes", roads, &legs, speed, &mut rng)
}

/// The specs of the lane `offset_m` left of the road `specs` from `start` (negative:
/// right), parallel to it to the millimetre: each element's `offset_spec`, and since
/// the offset of a clothoid is no clothoid, the line before each curve lengthened or
/// shortened until the lane's tangent after the curve lies exactly `offset_m` from the
/// road's (the last line ends beside the road's end).
fn lane_specs(start: Pose, specs: &[ElementSpec], offset_m: f64) -> Vec<ElementSpec> {
    let o = offset_m;
    let offset = |s: &ElementSpec| offset_spec(s, o);
    let centre = Alignment::from_chain("centre", start, 0.0, specs).expect("a valid chain");
    let ends: Vec<Pose> = centre.elements.iter().map(|e| e.end()).collect();
    let end_of = |from: Pose, part: &[ElementSpec]| {
        Alignment::from_chain("lane", from, 0.0, part)
            .map_or(from, |a| a.elements[a.elements.len() - 1].end())
    };
    // Signed distance of `p` left of the line through `q` along its heading, and along it.
    let frame = |p: Pose, q: Pose| {
        let (te, tn) = trasse_core::angle::azimuth_to_unit(q.heading_rad);
        let (de, dn) = (p.easting_m - q.easting_m, p.northing_m - q.northing_m);
        (-de * tn + dn * te, de * te + dn * tn)
    };
    let is_line = |s: &ElementSpec| matches!(s, ElementSpec::Line { .. });
    let mut out = vec![];
    let mut at = beside(start, o);
    let mut j = 0;
    while j < specs.len() {
        let group_end = (j + 1..specs.len()).find(|&m| is_line(&specs[m])).unwrap_or(specs.len());
        match specs[j] {
            ElementSpec::Line { length_m } if group_end > j + 1 => {
                let group: Vec<ElementSpec> = specs[j + 1..group_end].iter().map(offset).collect();
                let target = ends[group_end - 1];
                let miss = |l: f64| {
                    let mut part = vec![line(l)];
                    part.extend(group.iter().copied());
                    frame(end_of(at, &part), target).0 - o
                };
                let (e0, e1) = (miss(length_m), miss(length_m + 1.0));
                let l = if (e1 - e0).abs() > 1e-6 { length_m - e0 / (e1 - e0) } else { length_m };
                out.push(line(l.max(0.1)));
                out.extend(group.iter().copied());
                at = end_of(at, &out[out.len() - group.len() - 1..]);
                j = group_end;
            }
            ElementSpec::Line { .. } => {
                // The last line: to beside the road's end.
                let along = -frame(at, ends[specs.len() - 1]).1;
                out.push(line(along.max(0.1)));
                at = end_of(at, &out[out.len() - 1..]);
                j += 1;
            }
            _ => {
                out.push(offset(&specs[j]));
                at = end_of(at, &out[out.len() - 1..]);
                j += 1;
            }
        }
    }
    out
}

/// The specs driven backwards: reversed, every curvature of the other sign.
fn reversed(specs: &[ElementSpec]) -> Vec<ElementSpec> {
    specs
        .iter()
        .rev()
        .map(|s| match *s {
            ElementSpec::Line { length_m } => line(length_m),
            ElementSpec::Arc { length_m, curvature_per_m } => arc(length_m, -curvature_per_m),
            ElementSpec::Clothoid { length_m, curvature_start_per_m, curvature_end_per_m } => {
                clothoid(length_m, -curvature_end_per_m, -curvature_start_per_m)
            }
        })
        .collect()
}

/// A lane-to-lane U-turn of R 10 m arcs: 54.02° right, 288.04° left, 54.02° right,
/// which ends 3.5 m to the left of its start, facing back.
fn teardrop() -> [ElementSpec; 3] {
    let (r, t1) = (10.0, 0.942_830_155_747_711_2_f64);
    [arc(r * t1, -1.0 / r), arc(r * (std::f64::consts::PI + 2.0 * t1), 1.0 / r), arc(r * t1, -1.0 / r)]
}

/// One continuous track for the van simulator of 10 passes over 4 roads (the bench of
/// issue 17 through `convert`): four roads of `road_m` (lines of 300–900 m between
/// curves of R 400–1500 m) leave a junction in four directions; each is driven out in
/// the right-hand lane, turned round with a U-turn (`teardrop`), driven back, and a
/// right turn (R 15 m) at the junction leads onto the next; the fourth road is driven
/// out and back twice. Returns the track and the roads' centre lines.
pub fn four_roads_track(seed: u64, road_m: f64) -> (Alignment, Vec<Alignment>) {
    let mut rng = stream(seed, "four-roads-track");
    let roads: Vec<Vec<ElementSpec>> = (0..4)
        .map(|_| {
            let mut specs = vec![line(rng.random_range(300.0..600.0))];
            while specs_length(&specs) < road_m {
                let r = rng.random_range(400.0..1500.0) * if rng.random_bool(0.5) { 1.0 } else { -1.0 };
                specs.extend(curve(rng.random_range(60.0..120.0), rng.random_range(100.0..400.0), r));
                specs.push(line(rng.random_range(300.0..900.0)));
            }
            specs
        })
        .collect();
    let junction = [line(5.0), arc(15.0 * std::f64::consts::FRAC_PI_2, -1.0 / 15.0), line(5.0)];
    let start = Pose::new(500_000.0, 5_400_000.0, 30f64.to_radians());
    let mut chain: Vec<ElementSpec> = vec![];
    let mut centres = vec![];
    // The pose where the chain so far ends.
    let end_of = |chain: &[ElementSpec]| {
        Alignment::from_chain("track", start, 0.0, chain)
            .map_or(start, |a| a.elements[a.elements.len() - 1].end())
    };
    for (k, specs) in roads.iter().enumerate() {
        if k > 0 {
            chain.extend(junction);
        }
        // The road's centre line starts half a lane left of where its out lane starts.
        let centre_start = beside(if chain.is_empty() { start } else { end_of(&chain) }, -RIGHT_LANE_M);
        let road_line = road(&format!("road-{}", k + 1), centre_start, specs);
        let out_lane = lane_specs(centre_start, specs, RIGHT_LANE_M);
        let back_lane = reversed(&lane_specs(centre_start, specs, -RIGHT_LANE_M));
        let times = if k == 3 { 2 } else { 1 };
        for t in 0..times {
            if t > 0 {
                chain.extend(teardrop());
            }
            chain.extend(out_lane.iter().copied());
            chain.extend(teardrop());
            chain.extend(back_lane.iter().copied());
        }
        centres.push(road_line);
    }
    let track = Alignment::from_chain("four-roads", start, 0.0, &chain).expect("a valid chain");
    (track, centres)
}

fn stream(seed: u64, name: &str) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(super::stream_id(name));
    rng
}

#[cfg(test)]
mod tests {
    use super::*;
    use trasse_core::alignment::compare::Projector;

    /// The lanes of [`four_roads_track`] are parallel to their road to the millimetre.
    #[test]
    fn lanes_are_parallel_to_their_road() {
        let mut rng = stream(5, "lanes");
        let mut specs = vec![line(400.0)];
        for _ in 0..4 {
            let r = rng.random_range(400.0..1500.0) * if rng.random_bool(0.5) { 1.0 } else { -1.0 };
            specs.extend(curve(rng.random_range(60.0..120.0), rng.random_range(100.0..400.0), r));
            specs.push(line(rng.random_range(300.0..900.0)));
        }
        let start = Pose::new(500_000.0, 5_400_000.0, 0.3);
        let centre = road("c", start, &specs);
        let projector = Projector::new(&centre);
        for o in [RIGHT_LANE_M, -RIGHT_LANE_M] {
            let lane =
                Alignment::from_chain("lane", beside(start, o), 0.0, &lane_specs(start, &specs, o)).unwrap();
            // On the road's lines the lane is exact; inside a transition the offset of a
            // clothoid is no clothoid (a few centimetres for R ≥ 400 m).
            let (mut on_lines, mut anywhere) = (0.0_f64, 0.0_f64);
            for s in lane.sample(5.0) {
                let f = projector.project(&s.pose);
                let off = (f.offset_m - o).abs();
                anywhere = anywhere.max(off);
                if centre.curvature_at(f.station_m) == 0.0 {
                    on_lines = on_lines.max(off);
                }
            }
            assert!(
                on_lines < 0.005 && anywhere < 0.15,
                "lane {o} m: {on_lines:.4} m off parallel on the lines, {anywhere:.3} m anywhere"
            );
            let end = lane.pose_at(lane.sta_end_m());
            let f = projector.project(&end);
            assert!((f.station_m - centre.sta_end_m()).abs() < 0.05, "ends beside the road's end: {f:?}");
        }
    }
}
