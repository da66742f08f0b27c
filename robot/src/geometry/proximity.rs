//! The pairs near each other at one configuration, with their nearest points and normals:
//! what an external planner reads as `state.proximity` (its avoidance input), from the robot's
//! collision shapes and the obstacles' true shapes, as the verdict measures them.

use nalgebra::Vector3;

use super::RobotGeometry;
use super::query::Placed;
use crate::chain::Chain;
use crate::chain::JointVector;
use crate::obstacles::Obstacle;

/// A moving link near an obstacle part or a fixed link of the robot.
#[derive(Clone, Debug, PartialEq)]
pub struct Near {
    /// Index into [`RobotGeometry::links`] of the moving link.
    pub link: usize,
    /// The joint that carries it: joints 0 to `body` move it.
    pub body: usize,
    /// The obstacle part's name, or the fixed link's.
    pub obstacle: String,
    /// Surface distance, negative in contact (the penetration depth) [m].
    pub distance_m: f64,
    /// The link's nearest point, in the base frame [m].
    pub point_m: Vector3<f64>,
    /// Unit normal at that point, from the link towards the obstacle.
    pub normal: Vector3<f64>,
}

/// The nearest points of two placed shapes within `within` [m], with the signed distance.
fn nearest(
    p1: &parry3d_f64::math::Pose,
    s1: &dyn parry3d_f64::shape::Shape,
    p2: &parry3d_f64::math::Pose,
    s2: &dyn parry3d_f64::shape::Shape,
    within: f64,
) -> Option<(f64, Vector3<f64>, Vector3<f64>)> {
    let c = parry3d_f64::query::contact(p1, s1, p2, s2, within).ok().flatten()?;
    // parry's contact distance is GJK's for separated shapes and EPA's depth in contact: the
    // verdict's signed distance (`query::signed_distance`), from the same query.
    let v = |p: parry3d_f64::math::Vector| Vector3::new(p.x, p.y, p.z);
    Some((c.dist, v(c.point1), v(c.normal1)))
}

impl RobotGeometry {
    /// Every (moving link, obstacle part) and (moving link, fixed link) pair nearer than
    /// `within` [m] at `q`, each with the nearest of its shapes' points: links in URDF order,
    /// parts before fixed links. `placed` is reused across calls.
    pub fn proximity(
        &self,
        chain: &Chain,
        q: &JointVector,
        obstacles: &[Obstacle],
        within: f64,
        placed: &mut Placed,
    ) -> Vec<Near> {
        self.place_into(chain, q, placed);
        let mut out = Vec::new();
        for (a, l) in self.links.iter().enumerate() {
            let super::Anchor::Body(body) = l.anchor else { continue };
            let c = placed.link_centres[a];
            let mut keep = |obstacle: &str, best: Option<(f64, Vector3<f64>, Vector3<f64>)>| {
                if let Some((d, point_m, normal)) = best {
                    out.push(Near {
                        link: a,
                        body,
                        obstacle: obstacle.to_owned(),
                        distance_m: d,
                        point_m,
                        normal,
                    });
                }
            };
            for part in obstacles.iter().flat_map(|o| &o.parts) {
                if part.separated_beyond(&c, &c, l.bound_radius_m, within, true) {
                    continue;
                }
                let (pose, shape) = part.shape();
                let best = l
                    .shapes
                    .iter()
                    .enumerate()
                    .filter_map(|(i, s)| {
                        nearest(&placed.poses[a][i], s.shape.as_ref(), pose, shape.as_ref(), within)
                    })
                    .min_by(|x, y| x.0.total_cmp(&y.0));
                keep(&part.name, best);
            }
            for &(_, b) in self.body_pairs.iter().filter(|p| p.0 == a) {
                let fixed = &self.links[b];
                if (c - placed.link_centres[b]).norm() - l.bound_radius_m - fixed.bound_radius_m >= within {
                    continue;
                }
                let mut best: Option<(f64, Vector3<f64>, Vector3<f64>)> = None;
                for (i, s) in l.shapes.iter().enumerate() {
                    for (j, t) in fixed.shapes.iter().enumerate() {
                        let found = nearest(
                            &placed.poses[a][i],
                            s.shape.as_ref(),
                            &placed.poses[b][j],
                            t.shape.as_ref(),
                            within,
                        );
                        if let Some(f) = found
                            && best.is_none_or(|b| f.0 < b.0)
                        {
                            best = Some(f);
                        }
                    }
                }
                keep(&fixed.name, best);
            }
        }
        out
    }
}
