//! The paper's task path: a spatial circle through three points, traversed at constant speed
//! (paper section 5, DESIGN 4.1).

use nalgebra::{Matrix3, Rotation3, Vector3};

use super::PathSample;
use crate::error::{Error, Result};
use robot::chain::Pose;

/// How the tool is oriented along the circle; the tool axis stays perpendicular to the
/// tangent either way.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ToolAxis {
    /// Tool z along -n (the circle's normal), constant orientation (tool x along X1).
    Normal,
    /// Tool z towards the centre, tool x along n: the orientation turns with the point.
    Radial,
}

impl ToolAxis {
    /// `normal` or `radial`, as scenario files and the external protocol write it.
    pub fn name(self) -> &'static str {
        match self {
            ToolAxis::Normal => "normal",
            ToolAxis::Radial => "radial",
        }
    }
}

/// A speed that is positive and finite.
fn check_speed(speed_m_s: f64) -> Result<()> {
    if speed_m_s > 0.0 && speed_m_s.is_finite() {
        Ok(())
    } else {
        Err(Error::InvalidInput { what: format!("circle speed must be positive, got {speed_m_s} m/s") })
    }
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
    /// Rotation of the tool about its own z axis, added to the rule's orientation [rad]
    /// (0: tool x along X1 for [`ToolAxis::Normal`], along the normal for [`ToolAxis::Radial`]).
    pub tool_roll_rad: f64,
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
        check_speed(speed_m_s)?;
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
        Ok(Self::in_frame(centre, radius_m, (p1 - centre) / radius_m, n.normalize(), speed_m_s, tool_axis))
    }

    /// The circle about `centre` with X1 = `x1` (towards the start) and Z1 = `z1` (the normal),
    /// both unit and orthogonal; no roll.
    fn in_frame(
        centre: Vector3<f64>,
        radius_m: f64,
        x1: Vector3<f64>,
        z1: Vector3<f64>,
        speed_m_s: f64,
        tool_axis: ToolAxis,
    ) -> Self {
        let y1 = z1.cross(&x1);
        Self {
            centre,
            radius_m,
            frame: Matrix3::from_columns(&[x1, y1, z1]),
            speed_m_s,
            tool_axis,
            tool_roll_rad: 0.0,
        }
    }

    /// The circle about `centre` [m] of radius `radius_m` in the plane through it normal to
    /// `normal`, traversed counter-clockwise about the normal (right-hand rule), starting at
    /// `start_angle_rad` from the reference direction: the base x axis projected onto the
    /// plane, or the base y axis when the normal is within 1e-6 rad of x.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for a non-positive radius or speed, or a zero normal.
    pub fn about(
        centre: Vector3<f64>,
        radius_m: f64,
        normal: Vector3<f64>,
        start_angle_rad: f64,
        speed_m_s: f64,
        tool_axis: ToolAxis,
    ) -> Result<Self> {
        if !(radius_m > 0.0 && radius_m.is_finite()) {
            return Err(Error::InvalidInput {
                what: format!("circle radius must be positive, got {radius_m} m"),
            });
        }
        check_speed(speed_m_s)?;
        let n = normal.try_normalize(1e-12).ok_or_else(|| Error::InvalidInput {
            what: format!("circle normal must not be zero, got [{}, {}, {}]", normal.x, normal.y, normal.z),
        })?;
        let reference = |axis: Vector3<f64>| (axis - n * n.dot(&axis)).try_normalize(1e-6);
        let u = reference(Vector3::x()).or_else(|| reference(Vector3::y())).unwrap_or_else(Vector3::y);
        let v = n.cross(&u);
        let (s, c) = start_angle_rad.sin_cos();
        Ok(Self::in_frame(centre, radius_m, u * c + v * s, n, speed_m_s, tool_axis))
    }

    /// The same circle with the tool turned by `roll_rad` about its own z axis.
    pub fn with_tool_roll(mut self, roll_rad: f64) -> Self {
        self.tool_roll_rad = roll_rad;
        self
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
        let roll = Rotation3::from_axis_angle(&Vector3::z_axis(), self.tool_roll_rad);
        PathSample {
            pose: Pose::from_parts(position.into(), Rotation3::from_matrix_unchecked(rotation) * roll),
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
    fn a_circle_about_its_centre_is_the_one_through_its_points() {
        let (centre, normal) = (Vector3::new(0.55, 0.02, 0.35), Vector3::new(0.3, -0.4, 0.85));
        for start in [0.0, 1.0, -2.5] {
            let c = Circle::about(centre, 0.08, normal, start, 0.02, ToolAxis::Normal).unwrap();
            let p = |t: f64| c.sample(t).pose.translation.vector;
            let d = c.duration_s();
            let through =
                Circle::through(p(0.0), p(d / 3.0), p(2.0 * d / 3.0), 0.02, ToolAxis::Normal).unwrap();
            assert!((through.centre - centre).norm() < 1e-12 && (through.radius_m - 0.08).abs() < 1e-12);
            assert!((through.frame - c.frame).norm() < 1e-12, "same start, normal and direction of travel");
            assert!(c.frame.column(2).dot(&normal.normalize()) > 1.0 - 1e-12);
        }
        // The start angle is measured from the base x axis projected onto the plane.
        let flat = Circle::about(centre, 0.1, Vector3::z(), 0.0, 0.02, ToolAxis::Normal).unwrap();
        assert!((flat.sample(0.0).pose.translation.vector - (centre + Vector3::x() * 0.1)).norm() < 1e-12);
        let quarter =
            Circle::about(centre, 0.1, Vector3::z(), std::f64::consts::FRAC_PI_2, 0.02, ToolAxis::Normal)
                .unwrap();
        assert!((quarter.sample(0.0).pose.translation.vector - (centre + Vector3::y() * 0.1)).norm() < 1e-12);
        // A normal along x takes the base y axis as the reference.
        let side = Circle::about(centre, 0.1, Vector3::x(), 0.0, 0.02, ToolAxis::Normal).unwrap();
        assert!((side.sample(0.0).pose.translation.vector - (centre + Vector3::y() * 0.1)).norm() < 1e-12);
        for bad in [
            Circle::about(centre, 0.0, normal, 0.0, 0.02, ToolAxis::Normal),
            Circle::about(centre, 0.1, Vector3::zeros(), 0.0, 0.02, ToolAxis::Normal),
            Circle::about(centre, 0.1, normal, 0.0, -1.0, ToolAxis::Normal),
        ] {
            assert!(bad.is_err());
        }
    }

    #[test]
    fn the_tool_roll_turns_the_tool_about_its_own_axis_only() {
        for axis in [ToolAxis::Normal, ToolAxis::Radial] {
            let plain = circle(axis);
            let rolled = circle(axis).with_tool_roll(0.7);
            for k in 0..20 {
                let t = k as f64 * 2.1;
                let (a, b) = (plain.sample(t), rolled.sample(t));
                assert_eq!(a.pose.translation, b.pose.translation);
                assert!((a.pose.rotation * Vector3::z() - b.pose.rotation * Vector3::z()).norm() < 1e-12);
                let (xa, xb) = (a.pose.rotation * Vector3::x(), b.pose.rotation * Vector3::x());
                assert!((xa.dot(&xb) - 0.7f64.cos()).abs() < 1e-12, "turned by the roll");
                assert!((a.angular_velocity - b.angular_velocity).norm() < 1e-15);
            }
        }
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
