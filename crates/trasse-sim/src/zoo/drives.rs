//! Drives that are not one road driven once: there and back with a U-turn, three roads
//! joined by a junction turn and a roundabout, a road driven twice. Each is a position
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
use trasse_core::{Alignment, Pose, Trajectory, TrajectoryEpoch, TrajectorySource};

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
        let epochs = (0..self.time_s.len())
            .map(|k| TrajectoryEpoch {
                time_s: self.time_s[k],
                easting_m: self.easting_m[k],
                northing_m: self.northing_m[k],
                height_m: self.height_m[k],
                heading_rad: f64::NAN,
                speed_mps: f64::NAN,
                sigma_e_m: f64::NAN,
                sigma_n_m: f64::NAN,
                source: TrajectorySource::External,
            })
            .collect();
        Trajectory {
            crs: Some("EPSG:25832".into()),
            gps_week: None,
            height_datum: Default::default(),
            epochs,
        }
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

/// The alignment `offset_m` to the left of `a` (negative: right), as a chain: lines
/// stay lines, arcs of curvature κ become arcs of κ/(1 − oκ) over (1 − oκ) of their
/// length, clothoids become clothoids between the offset end curvatures (the offset
/// of a clothoid is not a clothoid; over a lane's offset the difference is
/// millimetres).
pub fn offset_alignment(a: &Alignment, offset_m: f64) -> Alignment {
    let o = offset_m;
    let specs: Vec<ElementSpec> = a
        .elements
        .iter()
        .map(|e| {
            let (k0, k1) = (e.curvature_start_per_m, e.curvature_end_per_m);
            match e.kind {
                trasse_core::ElementKind::Line => line(e.length_m),
                trasse_core::ElementKind::Arc => arc(e.length_m * (1.0 - o * k0), k0 / (1.0 - o * k0)),
                trasse_core::ElementKind::Clothoid => clothoid(
                    e.length_m * (1.0 - o * (k0 + k1) / 2.0),
                    k0 / (1.0 - o * k0),
                    k1 / (1.0 - o * k1),
                ),
            }
        })
        .collect();
    let start = beside(a.elements[0].start, o);
    Alignment::from_chain(a.name.clone(), start, a.sta_start_m, &specs).expect("a valid offset chain")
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

fn road(name: &str, start: Pose, specs: &[ElementSpec]) -> Alignment {
    Alignment::from_chain(name, start, 0.0, specs).expect("a valid chain")
}

/// A 2.4 km road (R 400 m left, R 600 m right) driven out in the right lane, turned
/// round with a U-turn at its end and driven back in the other lane.
pub fn there_and_back(seed: u64) -> MultiPassDrive {
    let mut rng = stream(seed, "there-and-back");
    let mut specs = vec![line(300.0)];
    specs.extend(curve(80.0, 250.0, 400.0));
    specs.push(line(400.0));
    specs.extend(curve(100.0, 300.0, -600.0));
    specs.push(line(300.0));
    let base = chain_track("there-and-back", 60.0, &specs).alignment;
    let end = base.sta_end_m();
    let p = base.pose_at(end);
    let back = Pose::new(p.easting_m, p.northing_m, p.heading_rad + std::f64::consts::PI);
    let turn = hermite(beside(p, RIGHT_LANE_M), beside(back, RIGHT_LANE_M), 30.0);
    let speed = rng.random_range(12.0..18.0);
    let legs = [
        Leg::Road { road: 0, from_m: 0.0, to_m: end, lane_m: RIGHT_LANE_M },
        Leg::Free { kind: ConnectorKind::UTurn, points: turn },
        Leg::Road { road: 0, from_m: end, to_m: 0.0, lane_m: -RIGHT_LANE_M },
    ];
    drive("there-and-back", vec![base], &legs, speed, &mut rng)
}

/// Three roads: the first turns right onto the second at a junction (R 15 m), the
/// second meets the third at a roundabout (R 18 m, entered and left by R 20 m
/// deflections, a left turn through it).
pub fn three_roads(seed: u64) -> MultiPassDrive {
    let mut rng = stream(seed, "three-roads");
    let mut s1 = vec![line(350.0)];
    s1.extend(curve(60.0, 150.0, 350.0));
    s1.push(line(300.0));
    let r1 = chain_track("road-1", 90.0, &s1).alignment;
    let quarter = std::f64::consts::FRAC_PI_2;
    let (junction, q) = chain_path(
        beside(r1.pose_at(r1.sta_end_m()), RIGHT_LANE_M),
        &[line(5.0), arc(15.0 * quarter, -1.0 / 15.0), line(5.0)],
    );
    let mut s2 = vec![line(300.0)];
    s2.extend(curve(80.0, 200.0, -500.0));
    s2.push(line(300.0));
    let r2 = road("road-2", beside(q, -RIGHT_LANE_M), &s2);
    let (eighth, half) = (std::f64::consts::FRAC_PI_4, std::f64::consts::PI);
    let (round, q) = chain_path(
        beside(r2.pose_at(r2.sta_end_m()), RIGHT_LANE_M),
        &[arc(20.0 * eighth, -1.0 / 20.0), arc(18.0 * half, 1.0 / 18.0), arc(20.0 * eighth, -1.0 / 20.0)],
    );
    let mut s3 = vec![line(400.0)];
    s3.extend(curve(60.0, 200.0, 300.0));
    s3.push(line(200.0));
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

fn stream(seed: u64, name: &str) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(super::stream_id(name));
    rng
}
