//! The task path (DESIGN 4.1): the paper's circle, or a general path of lines, arcs and
//! blended corners with a trapezoidal speed profile (welding seams, a pick's approach and
//! lift). Every consumer (the methods, the feasibility map, the start, the metrics, the
//! figures, the external protocol) takes [`Path`], never a kind.

mod circle;
pub mod geometry;
pub mod orientation;
mod piecewise;
pub mod timing;

pub use nalgebra::Vector3;

pub use circle::{Circle, ToolAxis};
pub use geometry::{Leg, Piece, PieceKind};
pub use piecewise::{PathSpec, PiecewisePath, ToolRule};
use robot::chain::Pose;

/// Which part of a path's description an [`crate::Error::InvalidPath`] is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PathPart {
    /// Its points, legs and pieces.
    Shape,
    /// A corner's blend radius.
    Blend,
    /// The tool's orientation rule.
    Tool,
    /// The cruise speed.
    Speed,
    /// The acceleration of the speed profile.
    Acceleration,
}

/// Where the path is at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathSample {
    /// Target tool pose.
    pub pose: Pose,
    /// Linear velocity [m/s].
    pub velocity: Vector3<f64>,
    /// Linear acceleration [m/s^2].
    pub acceleration: Vector3<f64>,
    /// Angular velocity of the tool frame [rad/s].
    pub angular_velocity: Vector3<f64>,
}

/// The task path: one of its kinds.
#[derive(Clone, Debug, PartialEq)]
pub enum Path {
    /// The paper's circle, one turn at constant speed.
    Circle(Circle),
    /// Lines, arcs and blends (`line`, `arc`, `segments`, `file`).
    Pieces(Box<PiecewisePath>),
}

impl From<Circle> for Path {
    fn from(c: Circle) -> Self {
        Path::Circle(c)
    }
}

impl Path {
    /// `circle`, `line`, `arc`, `segments` or `file`: what runs.csv calls the path.
    pub fn kind(&self) -> &'static str {
        match self {
            Path::Circle(_) => "circle",
            Path::Pieces(p) => p.kind(),
        }
    }

    /// The tool rule as scenarios write it (`normal`, `radial`, `fixed`, `seam`, `file`).
    pub fn tool_axis_name(&self) -> &'static str {
        match self {
            Path::Circle(c) => c.tool_axis.name(),
            Path::Pieces(p) => p.tool_axis_name(),
        }
    }

    /// The circle, when the path is one.
    pub fn circle(&self) -> Option<&Circle> {
        match self {
            Path::Circle(c) => Some(c),
            Path::Pieces(_) => None,
        }
    }

    /// The pieces of a general path (none for the circle).
    pub fn pieces(&self) -> &[Piece] {
        match self {
            Path::Circle(_) => &[],
            Path::Pieces(p) => p.pieces(),
        }
    }

    /// Whether the path ends where it starts (the circle does).
    pub fn closed(&self) -> bool {
        match self {
            Path::Circle(_) => true,
            Path::Pieces(p) => p.closed(),
        }
    }

    /// Time from start to end [s].
    pub fn duration_s(&self) -> f64 {
        match self {
            Path::Circle(c) => c.duration_s(),
            Path::Pieces(p) => p.duration_s(),
        }
    }

    /// Arc length [m].
    pub fn length_m(&self) -> f64 {
        match self {
            Path::Circle(c) => std::f64::consts::TAU * c.radius_m,
            Path::Pieces(p) => p.length_m(),
        }
    }

    /// Cruise speed [m/s] (the circle's constant speed).
    pub fn speed_m_s(&self) -> f64 {
        match self {
            Path::Circle(c) => c.speed_m_s,
            Path::Pieces(p) => p.speed_m_s(),
        }
    }

    /// The circle's radius; `None` for other paths [m].
    pub fn radius_m(&self) -> Option<f64> {
        self.circle().map(|c| c.radius_m)
    }

    /// A point the path is around: the circle's centre, or the middle of a general path's
    /// bounding box [m] (what layouts placed relative to the task are placed from).
    pub fn centre(&self) -> Vector3<f64> {
        match self {
            Path::Circle(c) => c.centre,
            Path::Pieces(p) => {
                let pts: Vec<Vector3<f64>> = (0..=64)
                    .map(|k| p.sample(p.duration_s() * f64::from(k) / 64.0).pose.translation.vector)
                    .collect();
                let lo = pts.iter().fold(pts[0], |a, b| a.inf(b));
                let hi = pts.iter().fold(pts[0], |a, b| a.sup(b));
                (lo + hi) / 2.0
            }
        }
    }

    /// Position, velocity, acceleration and orientation at `t` [s].
    pub fn sample(&self, t: f64) -> PathSample {
        match self {
            Path::Circle(c) => c.sample(t),
            Path::Pieces(p) => p.sample(t),
        }
    }

    /// The knots of `n` teaching points equally spaced over arc length from the start, and
    /// the end (`n + 1` knots; the circle's and a closed path's last is back at the start) [s].
    pub fn teaching_times(&self, n: usize) -> Vec<f64> {
        match self {
            Path::Circle(c) => c.teaching_times(n),
            Path::Pieces(p) => p.teaching_times(n),
        }
    }

    /// Whether the teaching knots are equally spaced in time (the circle, a path at constant
    /// speed): what lets the common method keep one segment duration.
    pub fn uniform_knots(&self) -> bool {
        match self {
            Path::Circle(_) => true,
            Path::Pieces(p) => !p.timing().rest_to_rest() && !p.knots_at_pieces(),
        }
    }

    /// Where the instant `t` lies, as failures report it.
    pub fn place(&self, t: f64, teaching_points: usize) -> String {
        match self {
            Path::Circle(c) => c.place(t, teaching_points),
            Path::Pieces(p) => p.place(t, teaching_points),
        }
    }

    /// Where teaching point `k` (0-based) lies, as failures report it.
    pub fn teaching_place(&self, k: usize, teaching_points: usize) -> String {
        match self {
            Path::Circle(c) => c.teaching_place(k, teaching_points),
            Path::Pieces(p) => p.teaching_place(k, teaching_points),
        }
    }

    /// Distance from `x` to the path (the path error, independent of time) [m].
    pub fn distance_to(&self, x: &Vector3<f64>) -> f64 {
        match self {
            Path::Circle(c) => c.distance_to(x),
            Path::Pieces(p) => p.distance_to(x),
        }
    }

    /// How far along the path the target is at `t` [m].
    pub fn arc_length_at(&self, t: f64) -> f64 {
        match self {
            Path::Circle(c) => c.speed_m_s * t.clamp(0.0, c.duration_s()),
            Path::Pieces(p) => p.timing().at(t).0,
        }
    }

    /// The piece (0-based) the tool's target is on at `t`; `None` for the circle.
    pub fn piece_at(&self, t: f64) -> Option<usize> {
        match self {
            Path::Circle(_) => None,
            Path::Pieces(p) => Some(p.piece_at_s(p.timing().at(t).0)),
        }
    }

    /// The times at which the target enters each piece, and the end (`pieces + 1` values;
    /// none for the circle) [s].
    pub fn piece_spans_s(&self) -> Vec<f64> {
        match self {
            Path::Circle(_) => Vec::new(),
            Path::Pieces(p) => {
                let mut t: Vec<f64> =
                    (0..p.pieces().len()).map(|k| p.timing().time_at(p.piece_start_m(k))).collect();
                t.push(p.duration_s());
                t
            }
        }
    }

    /// The instants of the feasibility map: `teaching_points` segments each cut so that the
    /// tool moves at most `arc_step_m` between two instants, and at least `min_times` in all.
    pub fn map_instants(&self, teaching_points: usize, arc_step_m: f64, min_times: usize) -> Vec<f64> {
        let segments = teaching_points.max(1);
        let per_segment = ((self.duration_s() * self.speed_m_s() / segments as f64) / arc_step_m)
            .ceil()
            .max((min_times as f64 / segments as f64).ceil()) as usize;
        let n = per_segment * segments;
        match self {
            Path::Circle(c) => {
                let duration_s = c.duration_s();
                (0..=n).map(|k| duration_s * k as f64 / n as f64).collect()
            }
            Path::Pieces(p) => {
                // Equal steps of arc length: at cruise the tool moves most per unit of time.
                let per_segment =
                    ((p.length_m() / segments as f64) / arc_step_m).ceil().max(per_segment as f64) as usize;
                let n = per_segment * segments;
                let (length, duration) = (p.length_m(), p.duration_s());
                (0..=n)
                    .map(|k| if k == n { duration } else { p.timing().time_at(length * k as f64 / n as f64) })
                    .collect()
            }
        }
    }
}

#[cfg(test)]
mod tests;
