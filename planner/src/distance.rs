//! Cheap lower bounds of distances between link segments and obstacle parts: what lets the
//! yes/no obstacle checks skip the pairs that are clear by construction (`crate::clearance`).

use crate::obstacles::Part;

/// A lower bound of the distance from the segment `a`-`b` to `part` [m]: the distance to the
/// box's longest axis (a segment through its centre) less the radius of its cross-section, so
/// that long bars are bounded tightly (a bounding sphere would not skip a link beside a bar).
pub(crate) fn part_distance_bound(
    part: &Part,
    a: &nalgebra::Vector3<f64>,
    b: &nalgebra::Vector3<f64>,
) -> f64 {
    let he = part.half_extents;
    let i = if he.x >= he.y && he.x >= he.z {
        0
    } else if he.y >= he.z {
        1
    } else {
        2
    };
    let axis = part.rotation.column(i).into_owned() * he[i];
    let cross = (he.norm_squared() - he[i] * he[i]).max(0.0).sqrt();
    segment_segment_distance(a, b, &(part.centre - axis), &(part.centre + axis)) - cross
}

/// Distance between the segments `p1`-`q1` and `p2`-`q2` (Ericson, Real-Time Collision
/// Detection, 5.1.9) [m].
fn segment_segment_distance(
    p1: &nalgebra::Vector3<f64>,
    q1: &nalgebra::Vector3<f64>,
    p2: &nalgebra::Vector3<f64>,
    q2: &nalgebra::Vector3<f64>,
) -> f64 {
    let (d1, d2, r) = (q1 - p1, q2 - p2, p1 - p2);
    let (a, e, f) = (d1.norm_squared(), d2.norm_squared(), d2.dot(&r));
    let eps = 1e-18;
    let (s, t) = if a <= eps && e <= eps {
        (0.0, 0.0)
    } else if a <= eps {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(&r);
        if e <= eps {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = d1.dot(&d2);
            let denom = a * e - b * b;
            let mut s = if denom > eps { ((b * f - c * e) / denom).clamp(0.0, 1.0) } else { 0.0 };
            let mut t = (b * s + f) / e;
            if t < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            }
            (s, t)
        }
    };
    ((p1 + d1 * s) - (p2 + d2 * t)).norm()
}
