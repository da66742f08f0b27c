//! Distances between the robot's shapes and the obstacles, and between its own links, at a
//! configuration (parry: GJK between convex shapes, EPA for a penetration's depth).
//!
//! [`RobotGeometry::verdict`] is what a run records every instant: it skips a pair whose
//! bounding spheres are farther apart than the nearest distance found so far (they can
//! neither lower it nor touch), so that only the few near pairs get an exact query.
//! [`RobotGeometry::distances`] answers every pair exactly (`harness scene --q`, the check
//! against coal). Both measure a pair nearer than `exact::REFINE_BELOW_M` on the meshes
//! themselves (a contact is a contact of the robot's meshes).

use nalgebra::Vector3;
use parry3d_f64::math::Pose as P3;

use super::{Anchor, RobotGeometry};
use crate::chain::Chain;
use crate::chain::{JointVector, Pose};
use crate::obstacles::{Obstacle, Part};
pub use crate::shapes::{signed_distance, to_parry};

/// Every shape placed at one configuration.
#[derive(Clone, Debug, Default)]
pub struct Placed {
    /// Per link, per shape: its pose in the base frame.
    pub poses: Vec<Vec<P3>>,
    /// Per link, per shape: the centre of its bounding sphere in the base frame [m].
    pub centres: Vec<Vec<Vector3<f64>>>,
    /// Per link: the centre of the sphere that holds its shapes, in the base frame [m].
    pub link_centres: Vec<Vector3<f64>>,
    /// Per link: its frame at the previous placement (`None` before the first).
    previous: Vec<Option<Pose>>,
    /// Per link: how far any point of its bounding sphere may have moved since the previous
    /// placement [m] (infinity at the first).
    moved: Vec<f64>,
    /// Lower bounds on the distances of the last verdict, per (part, link), body pair and
    /// self pair, carried to the next as `bound - moved[a] - moved[b]` (conservative
    /// advancement: a pair that was far cannot have come near faster than its links moved).
    part_bounds: Vec<f64>,
    body_bounds: Vec<f64>,
    self_bounds: Vec<f64>,
}

/// How far any point within `radius` of `centre` (link frame) moves from `before` to `now`
/// [m]: the centre's displacement plus the radius times the rotation's change (its Frobenius
/// norm bounds the operator norm).
fn motion_bound(before: &Pose, now: &Pose, centre: &Vector3<f64>, radius: f64) -> f64 {
    let p = nalgebra::Point3::from(*centre);
    let dc = (now * p - before * p).norm();
    dc + radius * (now.rotation.matrix() - before.rotation.matrix()).norm()
}

/// A placed shape as the exact check sees it.
fn side<'a>(pose: &'a P3, s: &'a super::Shape) -> super::exact::Side<'a> {
    super::exact::Side { pose, convex: s.shape.as_ref(), mesh: s.mesh.as_deref() }
}

/// The distances of one configuration, every checked pair.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Distances {
    /// (moving link, obstacle: a layout part's name or a fixed link's, distance [m]).
    pub obstacles: Vec<(String, String, f64)>,
    /// (moving link, moving link, distance [m]) for every pair not allowed to touch.
    pub own: Vec<(String, String, f64)>,
}

/// What a run records at one instant.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Verdict {
    /// Smallest distance between a moving link and an obstacle or a fixed link [m]
    /// (infinity when there is none).
    pub min_distance_m: f64,
    /// The moving link and the obstacle (part or fixed link) of `min_distance_m`.
    pub nearest: Option<(String, String)>,
    /// Number of (moving link shape, obstacle) pairs touching or penetrating.
    pub contacts: usize,
    /// Deepest penetration [m] (0 without contact).
    pub deepest_penetration_m: f64,
    /// Pairs of moving links in contact (names).
    pub own_contacts: Vec<(String, String)>,
}

impl RobotGeometry {
    /// Every shape's pose at `q`.
    pub fn place(&self, chain: &Chain, q: &JointVector) -> Placed {
        let mut out = Placed::default();
        self.place_into(chain, q, &mut out);
        out
    }

    /// [`Self::place`] into `out`, reusing its buffers (a run places the robot every
    /// recorded instant).
    pub fn place_into(&self, chain: &Chain, q: &JointVector, out: &mut Placed) {
        let n = self.links.len();
        out.poses.resize_with(n, Vec::new);
        out.centres.resize_with(n, Vec::new);
        out.link_centres.resize(n, Vector3::zeros());
        out.previous.resize(n, None);
        out.moved.resize(n, f64::INFINITY);
        let mut bodies = [Pose::identity(); crate::chain::DOF];
        for (k, p) in chain.body_poses_iter(q).enumerate() {
            bodies[k] = p;
        }
        for (i, l) in self.links.iter().enumerate() {
            let world_from_link = match l.anchor {
                Anchor::Base => l.anchor_from_link,
                Anchor::Body(k) => bodies[k] * l.anchor_from_link,
            };
            out.poses[i].clear();
            out.poses[i].extend(l.shapes.iter().map(|s| to_parry(&(world_from_link * s.link_from_shape))));
            out.centres[i].clear();
            out.centres[i].extend(
                l.shapes.iter().map(|s| (world_from_link * nalgebra::Point3::from(s.bound_centre)).coords),
            );
            out.link_centres[i] = (world_from_link * nalgebra::Point3::from(l.bound_centre)).coords;
            out.moved[i] = out.previous[i].as_ref().map_or(f64::INFINITY, |before| {
                motion_bound(before, &world_from_link, &l.bound_centre, l.bound_radius_m)
            });
            out.previous[i] = Some(world_from_link);
        }
    }

    /// A lower bound on the distance between links `a` and `b` [m] (their bounding spheres).
    fn link_link_bound(&self, placed: &Placed, a: usize, b: usize) -> f64 {
        (placed.link_centres[a] - placed.link_centres[b]).norm()
            - self.links[a].bound_radius_m
            - self.links[b].bound_radius_m
    }

    /// Signed distance between links `a` and `b` [m] (the nearest of their shapes).
    fn link_link(&self, placed: &Placed, a: usize, b: usize, prune_above: f64) -> f64 {
        let mut best = f64::INFINITY;
        for (i, sa) in self.links[a].shapes.iter().enumerate() {
            for (j, sb) in self.links[b].shapes.iter().enumerate() {
                let bound = (placed.centres[a][i] - placed.centres[b][j]).norm()
                    - sa.bound_radius_m
                    - sb.bound_radius_m;
                if bound > best.min(prune_above) {
                    continue;
                }
                let (pa, pb) = (&placed.poses[a][i], &placed.poses[b][j]);
                let d = signed_distance(pa, sa.shape.as_ref(), pb, sb.shape.as_ref());
                let d = super::exact::refine(&side(pa, sa), &side(pb, sb), d);
                best = best.min(d);
            }
        }
        best
    }

    /// Signed distance between link `a` and an obstacle part [m] (its true shape: the box,
    /// or the mesh piece its box holds, whose bevel planes still bound the distance).
    fn link_part(&self, placed: &Placed, a: usize, part: &Part, prune_above: f64) -> f64 {
        let (pose, shape) = part.shape();
        let mut best = f64::INFINITY;
        for (i, s) in self.links[a].shapes.iter().enumerate() {
            let c = &placed.centres[a][i];
            let bound = part.separation_lower_bound(c, c, s.bound_radius_m);
            if bound > best.min(prune_above) {
                continue;
            }
            let d = signed_distance(&placed.poses[a][i], s.shape.as_ref(), pose, shape.as_ref());
            let other = super::exact::Side { pose, convex: shape.as_ref(), mesh: None };
            best = best.min(super::exact::refine(&side(&placed.poses[a][i], s), &other, d));
        }
        best
    }

    /// Every checked distance at `q`: each moving link to each obstacle part and to each
    /// fixed link it may touch, and each pair of moving links not allowed to touch.
    pub fn distances(&self, chain: &Chain, q: &JointVector, obstacles: &[Obstacle]) -> Distances {
        let placed = self.place(chain, q);
        let parts: Vec<&Part> = obstacles.iter().flat_map(|o| &o.parts).collect();
        let mut out = Distances::default();
        for (a, l) in self.links.iter().enumerate().filter(|(_, l)| l.moves()) {
            for part in &parts {
                out.obstacles.push((
                    l.name.clone(),
                    part.name.clone(),
                    self.link_part(&placed, a, part, f64::INFINITY),
                ));
            }
            for &(_, b) in self.body_pairs.iter().filter(|p| p.0 == a) {
                out.obstacles.push((
                    l.name.clone(),
                    self.links[b].name.clone(),
                    self.link_link(&placed, a, b, f64::INFINITY),
                ));
            }
        }
        for &(a, b) in &self.self_pairs {
            out.own.push((
                self.links[a].name.clone(),
                self.links[b].name.clone(),
                self.link_link(&placed, a, b, f64::INFINITY),
            ));
        }
        out
    }

    /// What a run records at `q`: the nearest obstacle or fixed link, the contacts, the
    /// pairs of moving links in contact.
    pub fn verdict(&self, chain: &Chain, q: &JointVector, obstacles: &[Obstacle]) -> Verdict {
        self.verdict_in(chain, q, obstacles, &mut Placed::default())
    }

    /// [`Self::verdict`] with the shapes placed into `placed` (reused across instants). A
    /// link whose bounding sphere is farther from a part or link than the nearest distance
    /// found so far (or than contact, for a self pair) gets no exact query.
    pub fn verdict_in(
        &self,
        chain: &Chain,
        q: &JointVector,
        obstacles: &[Obstacle],
        placed: &mut Placed,
    ) -> Verdict {
        self.place_into(chain, q, placed);
        let n = self.links.len();
        let parts: Vec<&Part> = obstacles.iter().flat_map(|o| &o.parts).collect();
        for (bounds, len) in [
            (&mut placed.part_bounds, parts.len() * n),
            (&mut placed.body_bounds, self.body_pairs.len()),
            (&mut placed.self_bounds, self.self_pairs.len()),
        ] {
            if bounds.len() != len {
                *bounds = vec![f64::NEG_INFINITY; len];
            }
        }
        let mut out = Verdict { min_distance_m: f64::INFINITY, ..Verdict::default() };
        let mut nearest: Option<(usize, &str)> = None;
        // Counts a contact; whether `d` is the new nearest.
        let note = |out: &mut Verdict, d: f64| -> bool {
            if d <= 0.0 {
                out.contacts += 1;
                out.deepest_penetration_m = out.deepest_penetration_m.max(-d);
            }
            let nearer = d < out.min_distance_m;
            if nearer {
                out.min_distance_m = d;
            }
            nearer
        };
        // Every (link, part) and (link, fixed link) pair with a lower bound on its distance
        // (bounding spheres, bevel planes, the last verdict's bound less the motion since),
        // nearest first: once the nearest are measured, the rest are skipped by their bounds.
        let mut order: Vec<(f64, usize)> = Vec::with_capacity(parts.len() * n + self.body_pairs.len());
        for (p, part) in parts.iter().enumerate() {
            for (a, l) in self.links.iter().enumerate().filter(|(_, l)| l.moves()) {
                let c = &placed.link_centres[a];
                let k = p * n + a;
                let bound = part
                    .separation_lower_bound(c, c, l.bound_radius_m)
                    .max(placed.part_bounds[k] - placed.moved[a]);
                placed.part_bounds[k] = bound;
                order.push((bound, k));
            }
        }
        let body_base = parts.len() * n;
        for (k, &(a, b)) in self.body_pairs.iter().enumerate() {
            let bound = self.link_link_bound(placed, a, b).max(placed.body_bounds[k] - placed.moved[a]);
            placed.body_bounds[k] = bound;
            order.push((bound, body_base + k));
        }
        order.sort_by(|x, y| x.0.total_cmp(&y.0));
        for &(bound, key) in &order {
            let above = out.min_distance_m.max(0.0);
            if bound > above {
                break;
            }
            if key < body_base {
                let (p, a) = (key / n, key % n);
                let d = self.link_part(placed, a, parts[p], above);
                placed.part_bounds[key] = d.min(above);
                if note(&mut out, d) {
                    nearest = Some((a, parts[p].name.as_str()));
                }
            } else {
                let k = key - body_base;
                let (a, b) = self.body_pairs[k];
                let d = self.link_link(placed, a, b, above);
                placed.body_bounds[k] = d.min(above);
                if note(&mut out, d) {
                    nearest = Some((a, self.links[b].name.as_str()));
                }
            }
        }
        for (k, &(a, b)) in self.self_pairs.iter().enumerate() {
            let carried = placed.self_bounds[k] - placed.moved[a] - placed.moved[b];
            let bound = self.link_link_bound(placed, a, b).max(carried);
            if bound > 0.0 {
                placed.self_bounds[k] = bound;
                continue;
            }
            let d = self.link_link(placed, a, b, f64::INFINITY);
            placed.self_bounds[k] = d;
            if d <= 0.0 {
                out.own_contacts.push((self.links[a].name.clone(), self.links[b].name.clone()));
            }
        }
        out.nearest = nearest.map(|(a, what)| (self.links[a].name.clone(), what.to_owned()));
        out
    }

    /// Whether links `a` and `b` touch with the shapes placed (for the allowed pairs' sampling).
    pub(crate) fn touching(&self, placed: &Placed, a: usize, b: usize) -> bool {
        for (i, sa) in self.links[a].shapes.iter().enumerate() {
            for (j, sb) in self.links[b].shapes.iter().enumerate() {
                let bound = (placed.centres[a][i] - placed.centres[b][j]).norm()
                    - sa.bound_radius_m
                    - sb.bound_radius_m;
                if bound > 0.0 {
                    continue;
                }
                let hit = parry3d_f64::query::intersection_test(
                    &placed.poses[a][i],
                    sa.shape.as_ref(),
                    &placed.poses[b][j],
                    sb.shape.as_ref(),
                );
                if hit.is_ok_and(|h| h.intersecting) {
                    return true;
                }
            }
        }
        false
    }
}
