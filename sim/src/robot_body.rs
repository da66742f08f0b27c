//! The robot's fixed links (a torso, a head, the base column, the other arm) as colliders of
//! the physics world, so that an arm pushed into its own body is stopped there as it would
//! be: each fixed link gets a collision group of its own, and a moving link's colliders touch
//! only the fixed links it is not allowed to touch (the pairs the verdict checks,
//! `planner::geometry`): an allowed pair (the shoulder on the torso it is mounted on) would
//! otherwise be in contact from the start.

use std::collections::BTreeMap;

use planner::geometry::{Anchor, RobotGeometry};
use rapier3d_f64::prelude::*;

use crate::convert::pose_to;

/// Group bits left for fixed links after the arm's and the obstacles'.
const FREE_BITS: u32 = 30;

/// Inserts the fixed links' colliders (membership: their own bit; filter: `arm`) and returns,
/// per moving link name, the fixed links' bits its colliders must filter for; a warning when
/// the robot has more fixed links than there are group bits (those beyond are left to the
/// verdict alone).
pub(crate) fn insert_fixed_links(
    world_colliders: &mut ColliderSet,
    geometry: &RobotGeometry,
    arm: Group,
) -> (BTreeMap<String, Group>, Option<String>) {
    let mut bit_of: BTreeMap<&str, Group> = BTreeMap::new();
    let mut left_out = Vec::new();
    for l in geometry.links.iter().filter(|l| l.anchor == Anchor::Base) {
        let k = bit_of.len() as u32;
        if k >= FREE_BITS {
            left_out.push(l.name.as_str());
            continue;
        }
        let bit = Group::from_bits_truncate(1 << (2 + k));
        bit_of.insert(&l.name, bit);
        for s in &l.shapes {
            let collider = ColliderBuilder::new(s.shape.clone())
                .position(pose_to(&(l.anchor_from_link * s.link_from_shape)))
                .collision_groups(InteractionGroups::new(bit, arm, InteractionTestMode::And));
            world_colliders.insert(collider);
        }
    }
    let mut filters: BTreeMap<String, Group> = BTreeMap::new();
    for (moving, fixed) in geometry.body_pairs() {
        if let Some(bit) = bit_of.get(fixed) {
            *filters.entry(moving.to_owned()).or_insert(Group::empty()) |= *bit;
        }
    }
    let warning = (!left_out.is_empty()).then(|| {
        format!(
            "the robot has more than {FREE_BITS} fixed links with collision shapes: {} are not physics colliders (the verdict still checks them)",
            left_out.join(", ")
        )
    });
    (filters, warning)
}
