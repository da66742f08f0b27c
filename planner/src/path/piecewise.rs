//! A general path: lines, arcs and their blends (`super::geometry`), a timing law over their
//! arc length (`super::timing`) and a tool orientation rule (`super::orientation`).

use nalgebra::{Rotation3, Vector3};

use super::geometry::{self, Leg, Piece, PieceKind};
use super::orientation::Orientation;
use super::timing::Timing;
use super::{PathPart, PathSample};
use crate::error::{Error, Result};
use robot::chain::Pose;

/// How the tool is to be oriented, before the path's shape is known.
#[derive(Clone, Debug, PartialEq)]
pub enum ToolRule {
    /// One orientation in the base frame.
    Fixed(Rotation3<f64>),
    /// Tool z against the normal of the path's plane (a planar path).
    Normal,
    /// Tool z towards the centre (one arc).
    Radial,
    /// The welding convention: the surface normal (one for the whole path, or one per leg:
    /// a closing leg takes the last one's), the work angle and the travel angle [rad].
    Seam(Vec<Vector3<f64>>, f64, f64),
    /// Orientations at the path's points (a file's rows), 0-based point index.
    AtPoints(Vec<(usize, Rotation3<f64>)>),
}

/// What a general path is made of, as the scenario gives it.
#[derive(Clone, Debug, PartialEq)]
pub struct PathSpec {
    /// `line`, `arc`, `segments` or `file`: what runs.csv calls the path.
    pub kind: &'static str,
    /// Where the path starts [m].
    pub start: Vector3<f64>,
    /// The legs after it.
    pub legs: Vec<Leg>,
    /// Blend radius at each corner (between leg k and k + 1; for a closed path the last is
    /// where it returns to its start) [m]; missing entries are 0.
    pub blend_radii_m: Vec<f64>,
    /// Per corner, whether its radius was given for it alone (a segment's own
    /// `blend_radius_m`): such a blend at a corner with an arc is an error, where the path's
    /// one radius leaves that corner a stop. Missing entries are false.
    pub blend_required: Vec<bool>,
    /// Whether the path returns to its start (a line back is added when it does not end there).
    pub closed: bool,
    /// Cruise speed [m/s].
    pub speed_m_s: f64,
    /// Acceleration of the speed profile [m/s^2]; required unless the path is closed and smooth.
    pub accel_m_s2: Option<f64>,
    /// The orientation rule.
    pub tool: ToolRule,
    /// The tool's turn about its own z axis after the rule [rad].
    pub tool_roll_rad: f64,
    /// Whether each piece's ends are teaching points too (`teaching_points_at = "pieces"`,
    /// Boryga and Grabos' baseline through the corners): the count stays the scenario's, the
    /// rest spread over the pieces by their lengths.
    pub knots_at_pieces: bool,
}

/// A general path, ready to sample.
#[derive(Clone, Debug, PartialEq)]
pub struct PiecewisePath {
    kind: &'static str,
    pieces: Vec<Piece>,
    /// Arc length at each piece's start [m].
    starts_m: Vec<f64>,
    bounds: Vec<(Vector3<f64>, f64)>,
    timing: Timing,
    orientation: Orientation,
    roll: Rotation3<f64>,
    closed: bool,
    speed_m_s: f64,
    tool_name: &'static str,
    knots_at_pieces: bool,
}

fn bad(part: PathPart, what: String) -> Error {
    Error::InvalidPath { part, what }
}

/// The normal of the plane all `pieces` lie in (pointing up the base z axis where it can).
fn plane_normal(pieces: &[Piece]) -> Result<Vector3<f64>> {
    let scale = pieces.iter().map(|p| p.length_m).sum::<f64>().max(1e-3);
    let candidate = pieces.iter().map(Piece::normal).find(|n| n.norm() > 0.5).or_else(|| {
        pieces.windows(2).map(|w| w[0].u.cross(&w[1].u)).find(|n| n.norm() > 1e-6).map(|n| n.normalize())
    });
    let Some(mut n) = candidate else {
        return Err(bad(
            PathPart::Tool,
            "tool_axis = \"normal\" needs a path that spans a plane; this one is a straight line (give tool_axis = \"fixed\" or \"seam\")".into(),
        ));
    };
    let up = if n.z.abs() > 1e-9 {
        n.z
    } else if n.y.abs() > 1e-9 {
        n.y
    } else {
        n.x
    };
    if up < 0.0 {
        n = -n;
    }
    let origin = pieces[0].start;
    for (i, p) in pieces.iter().enumerate() {
        let off = [p.start, p.end(), p.at(p.length_m / 2.0).position]
            .iter()
            .map(|x| (x - origin).dot(&n).abs())
            .fold(0.0, f64::max);
        if off > 1e-6 * scale.max(1.0) {
            return Err(bad(
                PathPart::Tool,
                format!(
                    "piece {} ({}): leaves the plane of the path by {:.3} mm, so tool_axis = \"normal\" has no plane to be normal to",
                    i + 1,
                    p.kind.name(),
                    off * 1e3
                ),
            ));
        }
    }
    Ok(n)
}

impl ToolRule {
    /// `fixed`, `normal`, `radial`, `seam` or `file` (orientations from the path's file).
    pub fn name(&self) -> &'static str {
        match self {
            ToolRule::Fixed(_) => "fixed",
            ToolRule::Normal => "normal",
            ToolRule::Radial => "radial",
            ToolRule::Seam(..) => "seam",
            ToolRule::AtPoints(_) => "file",
        }
    }
}

impl PiecewisePath {
    /// The path `spec` describes.
    ///
    /// # Errors
    /// A degenerate piece, a blend that does not fit, a rule that is undefined on the path
    /// (`normal` off the plane, `radial` on anything but one arc, `seam` along its normal),
    /// a bad speed or acceleration, each naming its piece or corner.
    pub fn new(spec: &PathSpec) -> Result<Self> {
        let positive = |x: f64| x > 0.0 && x.is_finite();
        if !positive(spec.speed_m_s) {
            return Err(bad(
                PathPart::Speed,
                format!("the speed must be positive, got {} m/s", spec.speed_m_s),
            ));
        }
        if let Some(a) = spec.accel_m_s2.filter(|a| !positive(*a)) {
            return Err(bad(
                PathPart::Acceleration,
                format!("the acceleration must be positive, got {a} m/s^2"),
            ));
        }
        let mut legs = spec.legs.clone();
        let end = geometry::raw_pieces(spec.start, &legs)?.last().map_or(spec.start, Piece::end);
        if spec.closed && (end - spec.start).norm() > geometry::MIN_PIECE_M {
            legs.push(Leg::Line { to: spec.start });
        }
        let raw = geometry::raw_pieces(spec.start, &legs)?;
        if raw.is_empty() {
            return Err(bad(PathPart::Shape, "the path has no piece".into()));
        }
        let blended = geometry::blended(&raw, &spec.blend_radii_m, &spec.blend_required, spec.closed)?;
        let (pieces, stops) = (&blended.pieces, &blended.stops);
        let mut starts_m = Vec::with_capacity(pieces.len());
        let mut s = 0.0;
        let mut stretches = Vec::new();
        let mut stretch_start = 0.0;
        for (p, stop) in pieces.iter().zip(stops) {
            starts_m.push(s);
            s += p.length_m;
            if *stop {
                stretches.push(s - stretch_start);
                stretch_start = s;
            }
        }
        stretches.push(s - stretch_start);
        if spec.accel_m_s2.is_none() && (!spec.closed || stretches.len() > 1) {
            let why = if spec.closed {
                let k = stops.iter().position(|x| *x).unwrap_or(0);
                format!(
                    "the tool stops at the sharp corner after piece {} ({})",
                    k + 1,
                    pieces[k].kind.name()
                )
            } else {
                "an open path starts and ends at rest".to_string()
            };
            return Err(bad(PathPart::Acceleration, format!("{why}: give accel_m_s2 for its speed profile")));
        }
        let timing = Timing::new(&stretches, spec.speed_m_s, spec.accel_m_s2);
        let orientation = orientation_of(spec, &blended, s, legs.len())?;
        orientation.check(pieces)?;
        let bounds = pieces.iter().map(Piece::bound).collect();
        Ok(Self {
            kind: spec.kind,
            pieces: blended.pieces,
            starts_m,
            bounds,
            timing,
            orientation,
            roll: Rotation3::from_axis_angle(&Vector3::z_axis(), spec.tool_roll_rad),
            closed: spec.closed,
            speed_m_s: spec.speed_m_s,
            tool_name: spec.tool.name(),
            knots_at_pieces: spec.knots_at_pieces,
        })
    }

    /// `line`, `arc`, `segments` or `file`.
    pub fn kind(&self) -> &'static str {
        self.kind
    }

    /// The tool rule's name ([`ToolRule::name`]).
    pub fn tool_axis_name(&self) -> &'static str {
        self.tool_name
    }

    /// The pieces, in order.
    pub fn pieces(&self) -> &[Piece] {
        &self.pieces
    }

    /// Whether the path returns to its start.
    pub fn closed(&self) -> bool {
        self.closed
    }

    /// Cruise speed [m/s].
    pub fn speed_m_s(&self) -> f64 {
        self.speed_m_s
    }

    /// Time from start to end [s].
    pub fn duration_s(&self) -> f64 {
        self.timing.duration_s()
    }

    /// Arc length [m].
    pub fn length_m(&self) -> f64 {
        self.timing.length_m()
    }

    /// The timing law.
    pub fn timing(&self) -> &Timing {
        &self.timing
    }

    /// The piece (0-based) at arc length `s`, found by bisection.
    pub fn piece_at_s(&self, s: f64) -> usize {
        self.starts_m.partition_point(|x| *x <= s).saturating_sub(1)
    }

    /// Arc length at the start of piece `k` [m].
    pub fn piece_start_m(&self, k: usize) -> f64 {
        self.starts_m[k]
    }

    /// Position, velocity, acceleration and orientation at `t` [s].
    pub fn sample(&self, t: f64) -> PathSample {
        let (s, sd, sdd) = self.timing.at(t);
        let k = self.piece_at_s(s);
        let piece = &self.pieces[k];
        let local = piece.at((s - self.starts_m[k]).min(piece.length_m));
        let sigma = (s - self.starts_m[k]).min(piece.length_m);
        let (rotation, rate) = self.orientation.at(s, k, sigma, piece, &local);
        PathSample {
            pose: Pose::from_parts(local.position.into(), rotation * self.roll),
            velocity: local.tangent * sd,
            acceleration: local.curvature * (sd * sd) + local.tangent * sdd,
            angular_velocity: rate * sd,
        }
    }

    /// The `n + 1` knots of `n` teaching points equally spaced over arc length from the
    /// start, the last the path's end (its start again when it is closed) [s].
    pub fn teaching_times(&self, n: usize) -> Vec<f64> {
        let (length, duration) = (self.length_m(), self.duration_s());
        if self.knots_at_pieces {
            let mut knots: Vec<f64> =
                self.knots_through_pieces(n).iter().map(|s| self.timing.time_at(*s)).collect();
            if let Some(last) = knots.last_mut() {
                *last = duration;
            }
            return knots;
        }
        (0..=n)
            .map(|k| if k == n { duration } else { self.timing.time_at(length * k as f64 / n as f64) })
            .collect()
    }

    /// Whether each piece's ends are teaching points ([`PathSpec::knots_at_pieces`]).
    pub fn knots_at_pieces(&self) -> bool {
        self.knots_at_pieces
    }

    /// The `n + 1` knots' arc lengths with every piece's ends among them: the pieces' ends
    /// first, the `n - pieces` others given to the pieces by the largest remainder of their
    /// share of the length, each piece cut equally (a piece gets none when `n` is less than the
    /// pieces: the caller refuses that, [`PiecewisePath::min_teaching_points`]).
    fn knots_through_pieces(&self, n: usize) -> Vec<f64> {
        let pieces = self.pieces.len();
        let spare = n.saturating_sub(pieces);
        let length = self.length_m();
        let share: Vec<f64> = self.pieces.iter().map(|p| spare as f64 * p.length_m / length).collect();
        let mut extra: Vec<usize> = share.iter().map(|x| x.floor() as usize).collect();
        let mut order: Vec<usize> = (0..pieces).collect();
        order.sort_by(|a, b| {
            (share[*b] - share[*b].floor()).total_cmp(&(share[*a] - share[*a].floor())).then(a.cmp(b))
        });
        let given: usize = extra.iter().sum();
        for k in order.into_iter().take(spare - given) {
            extra[k] += 1;
        }
        let mut knots = Vec::with_capacity(n + 1);
        for (k, p) in self.pieces.iter().enumerate() {
            let cuts = extra[k] + 1;
            knots.extend((0..cuts).map(|j| self.starts_m[k] + p.length_m * j as f64 / cuts as f64));
        }
        knots.push(length);
        knots
    }

    /// The fewest teaching points the path takes with [`PathSpec::knots_at_pieces`]: one per
    /// piece.
    pub fn min_teaching_points(&self) -> usize {
        if self.knots_at_pieces { self.pieces.len() } else { 2 }
    }

    /// Where `t` lies, in words: "t = 12.300 s, segment 3, piece 2 (line), 37% of the path,
    /// s = 0.123 m".
    pub fn place(&self, t: f64, teaching_points: usize) -> String {
        let times = self.teaching_times(teaching_points.max(2));
        let segment = times.iter().filter(|&&x| x <= t + 1e-9).count().clamp(1, times.len() - 1);
        format!("t = {t:.3} s, segment {segment}, {}", self.place_of_s(self.timing.at(t).0))
    }

    /// "piece 2 (line), 37% of the path, s = 0.123 m".
    pub fn place_of_s(&self, s: f64) -> String {
        let k = self.piece_at_s(s);
        let share = 100.0 * s / self.length_m().max(f64::MIN_POSITIVE);
        format!("piece {} ({}), {share:.0}% of the path, s = {s:.3} m", k + 1, self.pieces[k].kind.name())
    }

    /// Where teaching point `k` (0-based) lies, in words.
    pub fn teaching_place(&self, k: usize, teaching_points: usize) -> String {
        let n = teaching_points.max(2);
        let t = self.teaching_times(n)[k.min(n)];
        let s = self.timing.at(t).0;
        format!(
            "teaching point {} of {n} (t = {t:.3} s, segment {}, {})",
            k + 1,
            k.min(n - 1) + 1,
            self.place_of_s(s)
        )
    }

    /// Distance from `x` to the path [m]: the nearest piece, skipping those whose bounding
    /// sphere is farther than the best so far.
    pub fn distance_to(&self, x: &Vector3<f64>) -> f64 {
        let mut best = f64::INFINITY;
        for (p, (c, r)) in self.pieces.iter().zip(&self.bounds) {
            if (x - c).norm() - r < best {
                best = best.min(p.distance_to(x));
            }
        }
        best
    }
}

/// The orientation rule of `spec` on its blended pieces (`length_m` long, from `legs` legs).
fn orientation_of(
    spec: &PathSpec,
    blended: &geometry::Blended,
    length_m: f64,
    legs: usize,
) -> Result<Orientation> {
    let pieces = &blended.pieces;
    Ok(match &spec.tool {
        ToolRule::Fixed(r) => Orientation::Fixed(*r),
        ToolRule::Normal => {
            let n = plane_normal(pieces)?;
            let x = pieces[0].at(0.0).tangent;
            let z = -n;
            Orientation::Fixed(Rotation3::from_matrix_unchecked(nalgebra::Matrix3::from_columns(&[
                x,
                z.cross(&x),
                z,
            ])))
        }
        ToolRule::Radial => {
            if pieces.len() != 1 || pieces[0].kind != PieceKind::Arc {
                return Err(bad(
                    PathPart::Tool,
                    format!(
                        "tool_axis = \"radial\" points the tool at an arc's centre; this {} path has no single centre (give \"fixed\", \"normal\" or \"seam\")",
                        spec.kind
                    ),
                ));
            }
            Orientation::Radial { normal: pieces[0].normal() }
        }
        ToolRule::Seam(normals, work, travel) => {
            if normals.is_empty() || (normals.len() > 1 && normals.len() != spec.legs.len()) {
                return Err(bad(
                    PathPart::Tool,
                    format!(
                        "{} surface normals for {} legs: give one, or one per leg",
                        normals.len(),
                        spec.legs.len()
                    ),
                ));
            }
            let leg = |k: usize| normals[k.min(normals.len() - 1)];
            let per_piece: Vec<_> = blended.legs.iter().map(|(a, b)| (leg(*a), leg(*b))).collect();
            Orientation::seam(&per_piece, *work, *travel)?
        }
        ToolRule::AtPoints(points) => {
            Orientation::Keys(keys_at_points(points, &blended.corner_s, length_m, legs))
        }
    })
}

/// The arc length of each point's orientation: the path's start, each corner (the middle of
/// its blend) and its end; `corner_s` has the corners after leg 1, 2, ...
fn keys_at_points(
    points: &[(usize, Rotation3<f64>)],
    corner_s: &[f64],
    length_m: f64,
    legs: usize,
) -> Vec<(f64, Rotation3<f64>)> {
    points
        .iter()
        .map(|(i, r)| {
            let s = match *i {
                0 => 0.0,
                i if i >= legs => length_m,
                i => corner_s.get(i - 1).copied().unwrap_or(length_m),
            };
            (s, *r)
        })
        .collect()
}
