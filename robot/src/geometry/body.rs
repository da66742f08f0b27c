//! The robot's own body as the methods see it: every link that does not move with the arm
//! (the base, a torso, a head, the other arm, the links off the chain at their fixed pose) as
//! an obstacle of every layout, made of its collision shapes' convex pieces
//! (`crate::obstacles::Part::convex_piece`), each exempt from the chain's bodies that the
//! allowed-collision matrix lets touch it (a base and the first link are neighbours). The
//! verdict checks the same links with the same shapes (`RobotGeometry::body_pairs`), so the
//! methods avoid what the verdict can report, and nothing else.

use parry3d_f64::shape::SharedShape;

use super::query::to_parry;
use super::{Anchor, RobotGeometry};
use crate::chain::DOF;
use crate::obstacles::{Obstacle, Part};

impl RobotGeometry {
    /// Bit `k` set when no link on the chain's body `k` is checked against the fixed link
    /// `fixed` (all are allowed to touch it, or the body carries no shapes).
    fn skipped_bodies(&self, fixed: usize) -> u8 {
        let mut mask = 0u8;
        for k in 0..DOF {
            let checked =
                self.body_pairs.iter().any(|&(a, b)| b == fixed && self.links[a].anchor == Anchor::Body(k));
            if !checked {
                mask |= 1 << k;
            }
        }
        mask
    }

    /// Every fixed link with shapes that some link of the arm is checked against, as an
    /// obstacle named by the link (its parts `link`, or `link/1`, `link/2`, ... for several
    /// pieces), in URDF order.
    ///
    /// # Errors
    /// A shape whose extents are not finite, named by its link.
    pub fn body_obstacles(&self) -> Result<Vec<Obstacle>, String> {
        let mut out = Vec::new();
        for (i, l) in self.links.iter().enumerate() {
            if l.moves() {
                continue;
            }
            let mask = self.skipped_bodies(i);
            if mask == u8::MAX >> (8 - DOF) {
                continue;
            }
            let frame = *l.anchor_from_link.rotation.matrix();
            let mut pieces: Vec<(parry3d_f64::math::Pose, SharedShape)> = Vec::new();
            for s in &l.shapes {
                let pose = to_parry(&(l.anchor_from_link * s.link_from_shape));
                match s.shape.as_compound() {
                    Some(c) => pieces.extend(c.shapes().iter().map(|(p, piece)| (pose * *p, piece.clone()))),
                    None => pieces.push((pose, s.shape.clone())),
                }
            }
            let several = pieces.len() > 1;
            let parts = pieces
                .into_iter()
                .enumerate()
                .map(|(k, (pose, shape))| {
                    let name = if several { format!("{}/{}", l.name, k + 1) } else { l.name.clone() };
                    Part::convex_piece(name, shape, pose, frame).map(|p| p.skipping_bodies(mask))
                })
                .collect::<Result<Vec<Part>, String>>()
                .map_err(|e| format!("body link {:?}: {e}", l.name))?;
            out.push(Obstacle { name: l.name.clone(), parts, body_link: true });
        }
        Ok(out)
    }
}
