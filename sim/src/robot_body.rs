//! The robot's fixed links (a torso, a head, the base column, the other arm) as colliders of
//! the physics world, so that an arm pushed into its own body is stopped there as it would
//! be: each fixed link gets a collision group of its own, and a moving link's colliders touch
//! only the fixed links it is not allowed to touch (the pairs the verdict checks,
//! `robot::geometry`): an allowed pair (the shoulder on the torso it is mounted on) would
//! otherwise be in contact from the start.

use std::collections::BTreeMap;

use rapier3d_f64::prelude::*;
use robot::geometry::{Anchor, RobotGeometry};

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

/// Inserts the colliders of `geometry`'s links carried by body `body` (rigid body `parent`),
/// which touch the obstacles (`groups.1`) and the fixed links `filters` gives them, and returns
/// each link's colliders for the [`Gate`].
pub(crate) fn insert_moving_links(
    world: &mut PhysicsWorld,
    geometry: &RobotGeometry,
    (body, parent): (usize, RigidBodyHandle),
    filters: &BTreeMap<String, Group>,
    (arm, obstacles): (Group, Group),
) -> Vec<GatedLink> {
    let sphere =
        |l: &robot::geometry::Link| (l.anchor_from_link * nalgebra::Point3::from(l.bound_centre)).coords;
    let mut out = Vec::new();
    for l in geometry.links.iter().filter(|l| l.anchor == Anchor::Body(body)) {
        let fixed_bits = filters.get(&l.name).copied().unwrap_or(Group::empty());
        let groups = InteractionGroups::new(arm, obstacles | fixed_bits, InteractionTestMode::And);
        let colliders = l
            .shapes
            .iter()
            .map(|s| {
                let collider = ColliderBuilder::new(s.shape.clone())
                    .position(pose_to(&(l.anchor_from_link * s.link_from_shape)))
                    .density(0.0)
                    .collision_groups(groups);
                world.colliders.insert_with_parent(collider, parent, &mut world.bodies)
            })
            .collect();
        let fixed = geometry
            .body_pairs()
            .filter(|p| p.0 == l.name)
            .filter_map(|p| geometry.link(p.1))
            .map(|f| (sphere(f), f.bound_radius_m))
            .collect();
        out.push(GatedLink {
            body,
            colliders,
            centre_body: sphere(l),
            radius_m: l.bound_radius_m,
            fixed,
            enabled: true,
            checked: None,
        });
    }
    out
}

/// Distance [m] beyond which a moving link's colliders are switched off: far more than a link
/// moves in a step and than rapier's contact prediction distance, so that a collider is off
/// only where it could have had no contact.
const GATE_MARGIN_M: f64 = 0.05;

/// Rounding allowance [m] of [`Gate::update`]'s skip rule: far above the rounding of the gap's
/// arithmetic (metres of coordinates, unit normals), far below a link's motion in a step.
const GATE_SLACK_M: f64 = 1e-9;

/// A moving link's colliders and the sphere that holds its shapes (body frame).
pub(crate) struct GatedLink {
    pub(crate) body: usize,
    pub(crate) colliders: Vec<ColliderHandle>,
    pub(crate) centre_body: nalgebra::Vector3<f64>,
    pub(crate) radius_m: f64,
    /// The fixed links it may touch: their spheres' centres (base frame) and radii.
    pub(crate) fixed: Vec<(nalgebra::Vector3<f64>, f64)>,
    pub(crate) enabled: bool,
    /// Where the sphere's centre was (base frame) when its gap to everything it may touch was
    /// last computed, and that gap [m] (see [`Gate::update`]).
    pub(crate) checked: Option<(nalgebra::Vector3<f64>, f64)>,
}

/// Switches a moving link's mesh colliders off while they are farther than [`GATE_MARGIN_M`]
/// from every obstacle part and every fixed link they may touch, on before they come nearer.
/// rapier recomputes a convex polyhedron's bounding box from all its points every step (a third
/// of a physics run with the iiwa's meshes, callgrind); a collider that is off has no bounding
/// box and no contacts, and it could have had none. The link's bounding sphere against a
/// part's bevel planes decides. The gap it bounds (the least of the parts' separation bounds
/// and the fixed spheres' distances) moves at most as far as the centre does (unit normals,
/// distances to points), so while the centre has moved less than the gap's distance from the
/// switching distance since the gap was computed, the decision cannot change and is not made
/// again: the same decisions as checking every step, at a fraction of the cost.
#[derive(Default)]
pub(crate) struct Gate {
    pub(crate) links: Vec<GatedLink>,
    /// The obstacles' parts.
    parts: Vec<robot::obstacles::Part>,
}

impl Gate {
    /// The gate of the moving links' colliders `links` (all on) among `obstacles`.
    pub(crate) fn new(links: Vec<GatedLink>, obstacles: &[robot::obstacles::Obstacle]) -> Self {
        Self { links, parts: obstacles.iter().flat_map(|o| o.parts.iter().cloned()).collect() }
    }

    /// Sets every gated link's colliders on or off for the coming step.
    pub(crate) fn update(&mut self, world: &mut PhysicsWorld, bodies: &[RigidBodyHandle]) {
        let parts = &self.parts;
        for l in &mut self.links {
            let pose = crate::convert::pose_from(world.bodies[bodies[l.body]].position());
            let c = (pose * nalgebra::Point3::from(l.centre_body)).coords;
            let reach = l.radius_m + GATE_MARGIN_M;
            if let Some((at, gap)) = l.checked
                && (c - at).norm() + GATE_SLACK_M < (gap - reach).abs()
            {
                continue;
            }
            let gap = parts
                .iter()
                .map(|p| p.separation_lower_bound(&c, &c, 0.0))
                .chain(l.fixed.iter().map(|(f, r)| (c - f).norm() - r))
                .fold(f64::INFINITY, f64::min);
            l.checked = Some((c, gap));
            // The same test as each bound less `reach` below zero: rounding keeps the order of
            // two numbers, so `x - reach < 0` exactly when `x < reach`.
            let near = gap < reach;
            if near != l.enabled {
                l.enabled = near;
                for h in &l.colliders {
                    if let Some(co) = world.colliders.get_mut(*h) {
                        co.set_enabled(near);
                    }
                }
            }
        }
    }
}
