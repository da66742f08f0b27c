//! Paden-Kahan subproblems: the "spatial vector projection" steps of the closed form.
//!
//! Vectors are relative to a point on the axis (`u = p - r`, `v = q - r`), axes are unit.
//! Angles travel as sine/cosine pairs ([`SinCos`]) so that building the next rotation needs no
//! trigonometric call; `atan2` runs once per joint, at the end. Every function reports
//! degenerate geometry instead of returning NaN.

use nalgebra::{Matrix3, Vector3};

use robot::math::rotation_about_sc;

/// Why a subproblem has no (unique) answer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Failure {
    /// The angle is undetermined: a vector lies on the rotation axis.
    Degenerate,
    /// No rotation reaches the target; `excess` is how far it misses (m or m^2, >= 0).
    NoSolution {
        /// Size of the miss (for messages).
        excess: f64,
    },
}

/// An angle as its sine and cosine (`s^2 + c^2 = 1`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SinCos {
    /// Sine.
    pub s: f64,
    /// Cosine.
    pub c: f64,
}

impl SinCos {
    /// The angle in (-pi, pi] [rad].
    #[inline]
    pub fn angle(self) -> f64 {
        self.s.atan2(self.c)
    }

    /// Rotation matrix about the unit axis `w` by this angle.
    #[inline]
    pub fn matrix(self, w: &Vector3<f64>) -> Matrix3<f64> {
        rotation_about_sc(w, self.s, self.c)
    }
}

/// Relative size below which a projected vector counts as lying on the axis.
const DEGENERATE: f64 = 1e-12;
/// Relative tolerance within which a tangent (double) root is accepted.
const TANGENT: f64 = 1e-12;

/// Subproblem 1: the angle about `w` that turns `u` onto `v` (after projecting both onto
/// the plane perpendicular to `w`).
#[inline]
pub fn rotate_onto(w: &Vector3<f64>, u: &Vector3<f64>, v: &Vector3<f64>) -> Result<SinCos, Failure> {
    rotate_onto_conditioned(w, u, v).map(|(a, _)| a)
}

/// [`rotate_onto`] and its conditioning: the smaller of the two projections relative to the
/// vectors' lengths, in [0, 1] (small when a vector lies near the axis).
#[inline]
pub fn rotate_onto_conditioned(
    w: &Vector3<f64>,
    u: &Vector3<f64>,
    v: &Vector3<f64>,
) -> Result<(SinCos, f64), Failure> {
    let up = u - w * w.dot(u);
    let vp = v - w * w.dot(v);
    let scale = u.norm_squared().max(v.norm_squared()).max(f64::MIN_POSITIVE);
    let (nu2, nv2) = (up.norm_squared(), vp.norm_squared());
    if nu2 <= DEGENERATE * DEGENERATE * scale || nv2 <= DEGENERATE * DEGENERATE * scale {
        return Err(Failure::Degenerate);
    }
    let s = w.dot(&up.cross(&vp));
    let c = up.dot(&vp);
    let n = (s * s + c * c).sqrt();
    let cond = (nu2 / u.norm_squared()).min(nv2 / v.norm_squared()).sqrt();
    Ok((SinCos { s: s / n, c: c / n }, cond))
}

/// A root of subproblem 2 and its conditioning.
#[derive(Clone, Copy, Debug)]
pub struct TwoAxes {
    /// Angle of the first rotation.
    pub first: SinCos,
    /// Angle of the second rotation.
    pub second: SinCos,
    /// Conditioning in [0, 1]: the separation of the two roots relative to the vector length
    /// (small where they merge) or the projections of its subproblem-1 steps, whichever is
    /// smaller.
    pub separation: f64,
}

/// Subproblem 2: angles `(t1, t2)` with `R(w1, t1) R(w2, t2) u = v`, axes through one point.
/// `plus` selects the root with the positive component along `w1 x w2`.
#[inline]
pub fn two_axes(
    w1: &Vector3<f64>,
    w2: &Vector3<f64>,
    u: &Vector3<f64>,
    v: &Vector3<f64>,
    plus: bool,
) -> Result<TwoAxes, Failure> {
    let c12 = w1.dot(w2);
    let cross = w1.cross(w2);
    let cross_sq = cross.norm_squared();
    if cross_sq <= DEGENERATE {
        return Err(Failure::Degenerate);
    }
    let a1 = w1.dot(v);
    let a2 = w2.dot(u);
    let alpha = (a1 - c12 * a2) / cross_sq;
    let beta = (a2 - c12 * a1) / cross_sq;
    let uu = u.norm_squared();
    let g2 = (uu - alpha * alpha - beta * beta - 2.0 * alpha * beta * c12) / cross_sq;
    let gamma = if g2 >= 0.0 {
        g2.sqrt()
    } else if g2 >= -TANGENT * uu.max(f64::MIN_POSITIVE) {
        0.0
    } else {
        return Err(Failure::NoSolution { excess: -g2 });
    };
    let z = w1 * alpha + w2 * beta + cross * if plus { gamma } else { -gamma };
    let (second, c2) = rotate_onto_conditioned(w2, u, &z)?;
    let (first, c1) = rotate_onto_conditioned(w1, &z, v)?;
    let separation = (gamma * cross_sq.sqrt() / uu.sqrt().max(f64::MIN_POSITIVE)).min(1.0);
    Ok(TwoAxes { second, first, separation: separation.min(c1).min(c2) })
}

/// A root of subproblem 3 and its conditioning.
#[derive(Clone, Copy, Debug)]
pub struct AtDistance {
    /// The angle.
    pub angle: SinCos,
    /// |sin| of the half-separation of the two roots: small near the singularity where they
    /// merge (arm straight or folded).
    pub separation: f64,
}

/// Subproblem 3: an angle `t` with `|R(w, t) u - v| = delta`; `plus` selects `t0 + a` over
/// `t0 - a`.
#[inline]
pub fn at_distance(
    w: &Vector3<f64>,
    u: &Vector3<f64>,
    v: &Vector3<f64>,
    delta: f64,
    plus: bool,
) -> Result<AtDistance, Failure> {
    let up = u - w * w.dot(u);
    let vp = v - w * w.dot(v);
    let axial = w.dot(&(u - v));
    let dp2 = delta * delta - axial * axial;
    let (nu, nv) = (up.norm(), vp.norm());
    let scale = u.norm().max(v.norm()).max(f64::MIN_POSITIVE);
    if nu <= DEGENERATE * scale || nv <= DEGENERATE * scale {
        return Err(Failure::Degenerate);
    }
    let s0 = w.dot(&up.cross(&vp)) / (nu * nv);
    let c0 = up.dot(&vp) / (nu * nv);
    let ca = (nu * nu + nv * nv - dp2) / (2.0 * nu * nv);
    let ca = if ca.abs() <= 1.0 {
        ca
    } else if ca.abs() <= 1.0 + TANGENT {
        ca.signum()
    } else {
        return Err(Failure::NoSolution { excess: (ca.abs() - 1.0) * 2.0 * nu * nv });
    };
    let sa = (1.0 - ca * ca).sqrt();
    let sa_signed = if plus { sa } else { -sa };
    // t = t0 + a or t0 - a by the angle-addition formulas.
    let s = s0 * ca + c0 * sa_signed;
    let c = c0 * ca - s0 * sa_signed;
    let n = (s * s + c * c).sqrt();
    Ok(AtDistance { angle: SinCos { s: s / n, c: c / n }, separation: sa })
}

#[cfg(test)]
mod tests {
    use super::*;
    use robot::math::rotation_about;

    fn unit(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z).normalize()
    }

    #[test]
    fn subproblem_1_recovers_the_angle() {
        let w = unit(0.2, 0.3, 0.9);
        let u = Vector3::new(0.4, -0.1, 0.3);
        let v = rotation_about(&w, -2.1) * u;
        assert!((rotate_onto(&w, &u, &v).unwrap().angle() + 2.1).abs() < 1e-14);
        assert_eq!(rotate_onto(&w, &(w * 2.0), &v), Err(Failure::Degenerate));
    }

    #[test]
    fn subproblem_2_both_roots_solve_the_equation() {
        let w1 = unit(0.0, 0.1, 1.0);
        let w2 = unit(1.0, 0.2, -0.1);
        let u = Vector3::new(0.3, 0.5, -0.2);
        let v = rotation_about(&w1, 0.7) * rotation_about(&w2, -1.3) * u;
        let mut found = false;
        for plus in [true, false] {
            let r = two_axes(&w1, &w2, &u, &v, plus).unwrap();
            let got = r.first.matrix(&w1) * r.second.matrix(&w2) * u;
            assert!((got - v).norm() < 1e-14);
            found |= (r.first.angle() - 0.7).abs() < 1e-12 && (r.second.angle() + 1.3).abs() < 1e-12;
        }
        assert!(found);
    }

    #[test]
    fn subproblem_3_both_roots_are_at_the_distance() {
        let w = unit(0.1, 1.0, 0.2);
        let u = Vector3::new(0.5, 0.1, 0.2);
        let v = Vector3::new(-0.3, 0.4, 0.1);
        let delta = (rotation_about(&w, 0.9) * u - v).norm();
        let mut found = false;
        for plus in [true, false] {
            let t = at_distance(&w, &u, &v, delta, plus).unwrap().angle.angle();
            assert!(((rotation_about(&w, t) * u - v).norm() - delta).abs() < 1e-14);
            found |= (t - 0.9).abs() < 1e-12;
        }
        assert!(found);
        assert!(matches!(at_distance(&w, &u, &v, 5.0, true), Err(Failure::NoSolution { .. })));
    }
}
