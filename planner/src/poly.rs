//! Piecewise higher-degree polynomials in joint space (the common method, Boryga and Grabos).

/// Boundary state of one joint at a knot: position, velocity, acceleration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Knot {
    /// Position [rad].
    pub q: f64,
    /// Velocity [rad/s].
    pub qd: f64,
    /// Acceleration [rad/s^2].
    pub qdd: f64,
}

/// One polynomial segment on [0, duration], degree 5 (position, velocity, acceleration at both
/// ends) or 7 (and zero jerk at both ends).
#[derive(Clone, Debug, PartialEq)]
pub struct Segment {
    /// Coefficients c0..c7 of `q(s) = sum c_i s^i`, s in seconds from the segment start.
    pub coefficients: [f64; 8],
    /// Segment duration [s].
    pub duration_s: f64,
}

impl Segment {
    /// The polynomial of `degree` (5 or 7) joining `a` to `b` in `duration_s`.
    pub fn new(a: Knot, b: Knot, duration_s: f64, degree: u8) -> Self {
        let t = duration_s;
        let mut c = [0.0; 8];
        c[0] = a.q;
        c[1] = a.qd;
        c[2] = a.qdd / 2.0;
        // Remaining conditions at s = T, solved in closed form.
        let dq = b.q - a.q - a.qd * t - a.qdd * t * t / 2.0;
        let dv = b.qd - a.qd - a.qdd * t;
        let da = b.qdd - a.qdd;
        if degree >= 7 {
            // Also zero jerk at both ends: c3 = 0 and q'''(T) = 0.
            // Unknowns c4..c7 for q(T), q'(T), q''(T), q'''(T).
            let m = nalgebra::Matrix4::new(
                t.powi(4),
                t.powi(5),
                t.powi(6),
                t.powi(7),
                4.0 * t.powi(3),
                5.0 * t.powi(4),
                6.0 * t.powi(5),
                7.0 * t.powi(6),
                12.0 * t * t,
                20.0 * t.powi(3),
                30.0 * t.powi(4),
                42.0 * t.powi(5),
                24.0 * t,
                60.0 * t * t,
                120.0 * t.powi(3),
                210.0 * t.powi(4),
            );
            let rhs = nalgebra::Vector4::new(dq, dv, da, 0.0);
            let x = m.lu().solve(&rhs).unwrap_or_else(nalgebra::Vector4::zeros);
            c[4..8].copy_from_slice(x.as_slice());
        } else {
            c[3] = (20.0 * dq - 8.0 * dv * t + da * t * t) / (2.0 * t.powi(3));
            c[4] = (-30.0 * dq + 14.0 * dv * t - 2.0 * da * t * t) / (2.0 * t.powi(4));
            c[5] = (12.0 * dq - 6.0 * dv * t + da * t * t) / (2.0 * t.powi(5));
        }
        Self { coefficients: c, duration_s }
    }

    /// Position, velocity and acceleration at `s` seconds into the segment.
    pub fn eval(&self, s: f64) -> Knot {
        let c = &self.coefficients;
        let (mut q, mut qd, mut qdd) = (0.0, 0.0, 0.0);
        for i in (0..8).rev() {
            q = q * s + c[i];
        }
        for i in (1..8).rev() {
            qd = qd * s + c[i] * i as f64;
        }
        for i in (2..8).rev() {
            qdd = qdd * s + c[i] * (i * (i - 1)) as f64;
        }
        Knot { q, qd, qdd }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segments_meet_their_boundary_conditions() {
        let a = Knot { q: 0.3, qd: -0.2, qdd: 0.1 };
        let b = Knot { q: -0.5, qd: 0.4, qdd: -0.3 };
        for degree in [5, 7] {
            let s = Segment::new(a, b, 7.85, degree);
            let start = s.eval(0.0);
            let end = s.eval(7.85);
            for (got, want) in [(start, a), (end, b)] {
                assert!((got.q - want.q).abs() < 1e-12, "{degree}: {got:?}");
                assert!((got.qd - want.qd).abs() < 1e-12, "{degree}: {got:?}");
                assert!((got.qdd - want.qdd).abs() < 1e-12, "{degree}: {got:?}");
            }
        }
    }
}
