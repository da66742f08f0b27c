//! The task path: a spatial circle through three points, traversed at constant speed
//! (paper section 5, DESIGN 4.1).

use nalgebra::{Matrix3, Rotation3, Vector3};

use crate::chain::Pose;
use crate::error::{Error, Result};

/// How the tool is oriented along the circle; the tool axis stays perpendicular to the
/// tangent either way.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ToolAxis {
    /// Tool z along -n (the circle's normal), constant orientation (tool x along X1).
    Normal,
    /// Tool z towards the centre, tool x along n: the orientation turns with the point.
    Radial,
}

/// A circle through three points at constant speed, one full turn starting at P1.
#[derive(Clone, Debug, PartialEq)]
pub struct Circle {
    /// Centre (circumcentre of the three points) [m].
    pub centre: Vector3<f64>,
    /// Radius [m].
    pub radius_m: f64,
    /// Arc frame: X1 towards P1, Z1 the normal n (P1 -> P2 -> P3 counter-clockwise), Y1 = Z1 x X1.
    pub frame: Matrix3<f64>,
    /// Speed along the circle [m/s].
    pub speed_m_s: f64,
    /// Tool orientation rule.
    pub tool_axis: ToolAxis,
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

impl Circle {
    /// The circle through `p1`, `p2`, `p3` [m], traversed from `p1` towards `p2`.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for coincident or collinear points, or a non-positive speed.
    pub fn through(
        p1: Vector3<f64>,
        p2: Vector3<f64>,
        p3: Vector3<f64>,
        speed_m_s: f64,
        tool_axis: ToolAxis,
    ) -> Result<Self> {
        if !(speed_m_s > 0.0 && speed_m_s.is_finite()) {
            return Err(Error::InvalidInput {
                what: format!("circle speed must be positive, got {speed_m_s} m/s"),
            });
        }
        let (a, b) = (p2 - p1, p3 - p1);
        let scale = a.norm().max(b.norm()).max((p3 - p2).norm());
        if a.norm() < 1e-9 || b.norm() < 1e-9 || (p3 - p2).norm() < 1e-9 {
            return Err(Error::InvalidInput { what: "circle points coincide".into() });
        }
        let n = a.cross(&b);
        if n.norm() < 1e-9 * scale * scale {
            return Err(Error::InvalidInput { what: "circle points are collinear".into() });
        }
        // Circumcentre: p1 + (|a|^2 (b x n) + |b|^2 (n x a)) / (2 |n|^2).
        let centre =
            p1 + (b.cross(&n) * a.norm_squared() + n.cross(&a) * b.norm_squared()) / (2.0 * n.norm_squared());
        let radius_m = (p1 - centre).norm();
        let x1 = (p1 - centre) / radius_m;
        let z1 = n.normalize();
        let y1 = z1.cross(&x1);
        Ok(Self { centre, radius_m, frame: Matrix3::from_columns(&[x1, y1, z1]), speed_m_s, tool_axis })
    }

    /// Time for the full turn [s].
    pub fn duration_s(&self) -> f64 {
        2.0 * std::f64::consts::PI * self.radius_m / self.speed_m_s
    }

    /// Angular rate along the circle [rad/s].
    pub fn omega(&self) -> f64 {
        self.speed_m_s / self.radius_m
    }

    /// Position, velocity, acceleration and orientation at `t` [s].
    pub fn sample(&self, t: f64) -> PathSample {
        let w = self.omega();
        let (s, c) = (w * t).sin_cos();
        let (x1, y1, z1) = (
            self.frame.column(0).into_owned(),
            self.frame.column(1).into_owned(),
            self.frame.column(2).into_owned(),
        );
        let radial = x1 * c + y1 * s;
        let tangent = -x1 * s + y1 * c;
        let position = self.centre + radial * self.radius_m;
        let velocity = tangent * self.speed_m_s;
        let acceleration = -radial * (self.speed_m_s * w);
        let (rotation, angular_velocity) = match self.tool_axis {
            ToolAxis::Normal => (Matrix3::from_columns(&[x1, -y1, -z1]), Vector3::zeros()),
            ToolAxis::Radial => {
                let z = -radial;
                let x = z1;
                (Matrix3::from_columns(&[x, z.cross(&x), z]), z1 * w)
            }
        };
        PathSample {
            pose: Pose::from_parts(position.into(), Rotation3::from_matrix_unchecked(rotation)),
            velocity,
            acceleration,
            angular_velocity,
        }
    }

    /// The times of `n` teaching points equally spaced from P1, and the end of the turn
    /// (`n + 1` knots, the last one back at P1) [s]. The paper uses eight.
    pub fn teaching_times(&self, n: usize) -> Vec<f64> {
        let d = self.duration_s();
        (0..=n).map(|k| d * k as f64 / n as f64).collect()
    }

    /// Where on the circle the instant `t` lies, as failures report it: time, teaching segment
    /// (1-based, as in Table 5) and share of the turn, e.g. "t = 12.300 s, segment 3 (27% of
    /// the circle)".
    pub fn place(&self, t: f64, teaching_points: usize) -> String {
        let times = self.teaching_times(teaching_points.max(2));
        let segment = times.iter().filter(|&&s| s <= t + 1e-9).count().clamp(1, times.len() - 1);
        let share = 100.0 * t / self.duration_s().max(f64::MIN_POSITIVE);
        format!("t = {t:.3} s, segment {segment} ({share:.0}% of the circle)")
    }

    /// Where teaching point `k` (0-based, P1 = 0) lies, as failures report it: "teaching point
    /// 3 of 8 (t = 15.708 s, segment 3, 25% of the circle)".
    pub fn teaching_place(&self, k: usize, teaching_points: usize) -> String {
        let n = teaching_points.max(2);
        let t = self.teaching_times(n)[k.min(n)];
        let share = 100.0 * t / self.duration_s().max(f64::MIN_POSITIVE);
        format!(
            "teaching point {} of {n} (t = {t:.3} s, segment {}, {share:.0}% of the circle)",
            k + 1,
            k.min(n - 1) + 1
        )
    }

    /// Distance from `x` to the circle (the path error, independent of time) [m].
    pub fn distance_to(&self, x: &Vector3<f64>) -> f64 {
        let d = x - self.centre;
        let n = self.frame.column(2).into_owned();
        let axial = d.dot(&n);
        let in_plane = (d - n * axial).norm();
        (axial * axial + (in_plane - self.radius_m).powi(2)).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn circle(axis: ToolAxis) -> Circle {
        Circle::through(
            Vector3::new(0.6, 0.0, 0.4),
            Vector3::new(0.5, 0.1, 0.42),
            Vector3::new(0.4, 0.0, 0.45),
            0.01,
            axis,
        )
        .unwrap()
    }

    #[test]
    fn the_circle_passes_through_its_points_at_constant_speed() {
        let c = circle(ToolAxis::Normal);
        for p in [Vector3::new(0.6, 0.0, 0.4), Vector3::new(0.5, 0.1, 0.42), Vector3::new(0.4, 0.0, 0.45)] {
            assert!(c.distance_to(&p) < 1e-12);
        }
        assert!((c.sample(0.0).pose.translation.vector - Vector3::new(0.6, 0.0, 0.4)).norm() < 1e-12);
        let d = c.duration_s();
        assert!((c.sample(d).pose.translation.vector - c.sample(0.0).pose.translation.vector).norm() < 1e-12);
        // Finite differences of position give the velocity and acceleration.
        let (t, h) = (3.7, 1e-4);
        let p = |t: f64| c.sample(t).pose.translation.vector;
        let v = (p(t + h) - p(t - h)) / (2.0 * h);
        let a = (p(t + h) - 2.0 * p(t) + p(t - h)) / (h * h);
        assert!((v - c.sample(t).velocity).norm() < 1e-9);
        assert!((a - c.sample(t).acceleration).norm() < 1e-6);
        assert!((c.sample(t).velocity.norm() - 0.01).abs() < 1e-15);
    }

    #[test]
    fn the_tool_axis_stays_perpendicular_to_the_tangent() {
        for axis in [ToolAxis::Normal, ToolAxis::Radial] {
            let c = circle(axis);
            for k in 0..50 {
                let s = c.sample(k as f64 * 1.3);
                let z = s.pose.rotation * Vector3::z();
                assert!(z.dot(&s.velocity).abs() < 1e-15);
            }
        }
        // Radial: the angular velocity is what the orientation does.
        let c = circle(ToolAxis::Radial);
        let (t, h) = (2.0, 1e-5);
        let r = |t: f64| *c.sample(t).pose.rotation.matrix();
        let d = (r(t + h) - r(t - h)) / (2.0 * h) * r(t).transpose();
        let w = Vector3::new(d[(2, 1)], d[(0, 2)], d[(1, 0)]);
        assert!((w - c.sample(t).angular_velocity).norm() < 1e-8);
    }

    #[test]
    fn degenerate_points_are_refused() {
        let p = Vector3::new(0.5, 0.0, 0.4);
        assert!(Circle::through(p, p, Vector3::new(0.6, 0.0, 0.4), 0.01, ToolAxis::Normal).is_err());
        let err = Circle::through(p, p + Vector3::x() * 0.1, p + Vector3::x() * 0.2, 0.01, ToolAxis::Normal)
            .unwrap_err();
        assert!(err.to_string().contains("collinear"));
    }
}
