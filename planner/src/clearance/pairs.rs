//! The pairs the methods' obstacle check visits (DESIGN 3.5): in each configuration plane,
//! the plane's link segments against every obstacle part's section grown by the link radius
//! and the safety distance (the paper's check; parry2d); for arms the planes do not cover,
//! the same segments as 3D capsules (parry3d); and for every link the segments' capsules leave
//! uncovered, its own convex shapes in 3D against the parts' true shapes
//! (`crate::links::Cover`). A part of the robot's own body is skipped for the chain bodies the
//! allowed-collision matrix lets touch it (`Part::checks_body`).

use nalgebra::{Matrix3, Vector2};
use parry2d_f64::math::{Pose as Pose2, Vector as V2};
use parry2d_f64::shape::{ConvexPolygon, Segment};

use super::Interference;
use crate::fk::Kinematics;
use crate::model::Model;
use robot::chain::Pose;
use robot::obstacles::{Obstacle, Part};

/// How far beyond the safety distance a covered link's pair is still reported by a full check
/// (`clear_beyond = None`) [m]: a pair farther apart changes no decision (the in-plane pairs
/// are reported only where a plane slices the grown part, which is nearer still).
pub const COVER_REPORT_M: f64 = 0.5;

/// Capacity of a section polygon: the 4 corners of the start square plus one per cut.
const MAX_VERTICES: usize = 32;

/// Section of `part` grown by `h` with the plane `plane` (origin, x, z in the plane, y its
/// normal), as a counter-clockwise convex polygon in the plane's (x, z) coordinates; `None`
/// when the plane misses the grown part.
pub fn section(part: &Part, h: f64, plane: &Pose) -> Option<Vec<Vector2<f64>>> {
    let mut buffers = [[Vector2::zeros(); MAX_VERTICES]; 2];
    section_into(part, h, plane, &mut buffers).map(|pts| pts.to_vec())
}

/// [`section`] into caller-provided buffers (no allocation); the slice borrows one of them.
fn section_into<'b>(
    part: &Part,
    h: f64,
    plane: &Pose,
    buffers: &'b mut [[Vector2<f64>; MAX_VERTICES]; 2],
) -> Option<&'b [Vector2<f64>]> {
    let r: &Matrix3<f64> = plane.rotation.matrix();
    let (ex, ey, ez) = (r.column(0).into_owned(), r.column(1).into_owned(), r.column(2).into_owned());
    let o = plane.translation.vector;
    // Quick rejection on the distance of the centre from the plane.
    let support_n = (part.rotation.transpose() * ey).abs().dot(&part.half_extents);
    let c = part.centre - o;
    if ey.dot(&c).abs() > support_n + h {
        return None;
    }
    // Start from the square around the centre's projection that holds the grown box.
    let (cx, cz, half) = (ex.dot(&c), ez.dot(&c), part.circumradius() + 2.0 * h);
    let [first, second] = buffers;
    let (mut cur, mut next) = (first, second);
    cur[..4].copy_from_slice(&[
        Vector2::new(cx - half, cz - half),
        Vector2::new(cx + half, cz - half),
        Vector2::new(cx + half, cz + half),
        Vector2::new(cx - half, cz + half),
    ]);
    let mut len = 4;
    let mut d = [0.0; MAX_VERTICES];
    for (n, offset) in part.bevel_planes() {
        let rhs = offset - n.dot(&o) + h;
        let a = Vector2::new(n.dot(&ex), n.dot(&ez));
        if a.norm_squared() < 1e-24 {
            if rhs < 0.0 {
                return None;
            }
            continue;
        }
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for i in 0..len {
            d[i] = a.dot(&cur[i]) - rhs;
            lo = lo.min(d[i]);
            hi = hi.max(d[i]);
        }
        if hi <= 0.0 {
            continue; // this plane cuts nothing
        }
        if lo > 0.0 {
            return None;
        }
        // Sutherland-Hodgman on a convex polygon.
        let mut out = 0;
        for i in 0..len {
            let j = (i + 1) % len;
            if d[i] <= 0.0 && out < MAX_VERTICES {
                next[out] = cur[i];
                out += 1;
            }
            if ((d[i] < 0.0 && d[j] > 0.0) || (d[i] > 0.0 && d[j] < 0.0)) && out < MAX_VERTICES {
                next[out] = cur[i] + (cur[j] - cur[i]) * (d[i] / (d[i] - d[j]));
                out += 1;
            }
        }
        std::mem::swap(&mut cur, &mut next);
        len = out;
        if len < 3 {
            return None;
        }
    }
    Some(&cur[..len])
}

/// Signed distance between a segment and a convex polygon in 2D (parry2d): positive when
/// apart, negative (penetration depth) when they overlap.
fn signed_distance(a: Vector2<f64>, b: Vector2<f64>, polygon: &ConvexPolygon) -> f64 {
    let seg = Segment::new(V2::new(a.x, a.y), V2::new(b.x, b.y));
    let id = Pose2::IDENTITY;
    match parry2d_f64::query::contact(&id, &seg, &id, polygon, 1e3) {
        Ok(Some(c)) => c.dist,
        _ => f64::INFINITY,
    }
}

impl Model {
    /// Calls `visit` for every (plane, link, part) whose section exists, while it returns true,
    /// then for every (covered link piece, part) pair within [`COVER_REPORT_M`] of the safety
    /// distance. With `clear_beyond = Some(margin)` (a yes/no check), a part farther from every
    /// link of a plane than its circumradius, the inflation (with the polytope's 0.128 h
    /// excess) and the margin is skipped, and a piece whose bounding sphere is farther than
    /// the safety distance and the margin: their pairs' clearance exceeds the margin by
    /// construction, so the answer is the same and the slicing is saved (most parts are far
    /// from most links).
    pub(crate) fn visit_pairs(
        &self,
        kin: &Kinematics,
        obstacles: &[Obstacle],
        safety_distance_m: f64,
        clear_beyond: Option<f64>,
        mut visit: impl FnMut(Interference) -> bool,
    ) {
        let go_on = if self.clearance_check() == crate::model::ClearanceCheck::Capsules3d {
            self.visit_pairs_3d(kin, obstacles, safety_distance_m, clear_beyond, &mut visit)
        } else {
            self.visit_pairs_in_plane(kin, obstacles, safety_distance_m, clear_beyond, &mut visit)
        };
        if go_on && !self.covers().is_empty() {
            self.visit_cover_pairs(kin, obstacles, safety_distance_m, clear_beyond, &mut visit);
        }
    }

    /// The paper's in-plane pairs; false when `visit` asked to stop.
    fn visit_pairs_in_plane(
        &self,
        kin: &Kinematics,
        obstacles: &[Obstacle],
        safety_distance_m: f64,
        clear_beyond: Option<f64>,
        visit: &mut impl FnMut(Interference) -> bool,
    ) -> bool {
        let mut buffers = [[Vector2::zeros(); MAX_VERTICES]; 2];
        for (k, plane) in self.planes().iter().enumerate() {
            let frame = &kin.plane_frames[k];
            let pts = &kin.plane_points[k];
            if pts.len() < 2 {
                continue;
            }
            let h = self.link_radius_m() + safety_distance_m + plane.bias_m().abs();
            let local: Vec<Vector2<f64>> = pts
                .iter()
                .map(|p| {
                    let l = frame.inverse_transform_point(&(*p).into());
                    Vector2::new(l.x, l.z)
                })
                .collect();
            for part in obstacles.iter().flat_map(|o| o.parts.iter()) {
                let checked = |s: usize| self.segment_body(k, s).is_none_or(|b| part.checks_body(b));
                let near = match clear_beyond {
                    Some(margin) => {
                        let reach = 1.13 * h + margin.max(0.0);
                        pts.windows(2).enumerate().any(|(s, w)| {
                            checked(s) && !part.separated_beyond(&w[0], &w[1], 0.0, reach, false)
                        })
                    }
                    None => (0..pts.len() - 1).any(checked),
                };
                if !near {
                    continue;
                }
                let Some(poly) = section_into(part, h, frame, &mut buffers) else { continue };
                let pts: Vec<V2> = poly.iter().map(|p| V2::new(p.x, p.y)).collect();
                let Some(poly) = ConvexPolygon::from_convex_polyline(pts) else { continue };
                for (link, w) in local.windows(2).enumerate() {
                    if !checked(link) {
                        continue;
                    }
                    let pair = Interference {
                        plane: k,
                        link,
                        obstacle: part.name.clone(),
                        clearance_m: signed_distance(w[0], w[1], &poly),
                    };
                    if !visit(pair) {
                        return false;
                    }
                }
            }
        }
        true
    }

    /// The 3D fallback of the in-plane pairs for arms the paper's planes do not cover: every
    /// link segment (the same polylines) against every obstacle part, the signed distance
    /// between the segment and the cuboid (parry3d; negative inside, by the contact depth)
    /// less the link radius and the safety distance; false when `visit` asked to stop.
    fn visit_pairs_3d(
        &self,
        kin: &Kinematics,
        obstacles: &[Obstacle],
        safety_distance_m: f64,
        clear_beyond: Option<f64>,
        visit: &mut impl FnMut(Interference) -> bool,
    ) -> bool {
        use parry3d_f64::math::{Pose as P3, Vector as V3};
        use parry3d_f64::shape::Segment;
        let inflate = self.link_radius_m() + safety_distance_m;
        let parts: Vec<(&Part, (P3, parry3d_f64::shape::Cuboid))> =
            obstacles.iter().flat_map(|o| o.parts.iter()).map(|p| (p, p.parry())).collect();
        for (k, pts) in kin.plane_points.iter().enumerate() {
            for (link, w) in pts.windows(2).enumerate() {
                let body = self.segment_body(k, link);
                let segment = Segment::new(V3::new(w[0].x, w[0].y, w[0].z), V3::new(w[1].x, w[1].y, w[1].z));
                for (part, (pose, cuboid)) in &parts {
                    if body.is_some_and(|b| !part.checks_body(b)) {
                        continue;
                    }
                    if let Some(margin) = clear_beyond
                        && part.separated_beyond(&w[0], &w[1], 0.0, inflate + margin.max(0.0), false)
                    {
                        continue;
                    }
                    let d = parry3d_f64::query::distance(&P3::IDENTITY, &segment, pose, cuboid)
                        .map_or(f64::INFINITY, |d| d.distance);
                    let signed = if d > 0.0 {
                        d
                    } else {
                        parry3d_f64::query::contact(&P3::IDENTITY, &segment, pose, cuboid, 0.0)
                            .ok()
                            .flatten()
                            .map_or(0.0, |c| c.dist.min(0.0))
                    };
                    let pair = Interference {
                        plane: k,
                        link,
                        obstacle: part.name.clone(),
                        clearance_m: signed - inflate,
                    };
                    if !visit(pair) {
                        return false;
                    }
                }
            }
        }
        true
    }

    /// Every covered link's pieces against every part's true shape (the box, or the mesh or
    /// body piece), the signed distance less the safety distance; the pair's plane is its
    /// body's and its link index follows the plane's segments. False when `visit` asked to
    /// stop.
    fn visit_cover_pairs(
        &self,
        kin: &Kinematics,
        obstacles: &[Obstacle],
        safety_distance_m: f64,
        clear_beyond: Option<f64>,
        visit: &mut impl FnMut(Interference) -> bool,
    ) -> bool {
        let beyond = safety_distance_m + clear_beyond.map_or(COVER_REPORT_M, |m| m.max(0.0));
        let parts: Vec<&Part> = obstacles.iter().flat_map(|o| o.parts.iter()).collect();
        let mut near = vec![true; parts.len()];
        for (i, cover) in self.covers().iter().enumerate() {
            let body_pose = &kin.body_poses[cover.body];
            let plane = self.plane_of(cover.body);
            let link = kin.plane_points[plane].len().saturating_sub(1) + i;
            let world_from_body = robot::shapes::to_parry(body_pose);
            // A part beyond the whole link's sphere (by a nanometre more, for rounding) is
            // beyond each of its pieces: most of the map's checks end here, one bound a link
            // and part instead of one a piece and part, with the same answers.
            let (c, r) = cover.bound();
            let c = (body_pose * nalgebra::Point3::from(c)).coords;
            for (k, part) in parts.iter().enumerate() {
                near[k] =
                    part.checks_body(cover.body) && !part.separated_beyond(&c, &c, r, beyond + 1e-9, false);
            }
            for piece in &cover.pieces {
                let centre = (body_pose * nalgebra::Point3::from(piece.bound_centre)).coords;
                let mut pose = None;
                for (k, part) in parts.iter().enumerate() {
                    if !near[k]
                        || part.separated_beyond(&centre, &centre, piece.bound_radius_m, beyond, false)
                    {
                        continue;
                    }
                    let pose = *pose.get_or_insert_with(|| world_from_body * piece.body_from_shape);
                    let (part_pose, shape) = part.shape();
                    let d = robot::shapes::signed_distance(
                        &pose,
                        piece.shape.as_ref(),
                        part_pose,
                        shape.as_ref(),
                    );
                    let pair = Interference {
                        plane,
                        link,
                        obstacle: part.name.clone(),
                        clearance_m: d - safety_distance_m,
                    };
                    if !visit(pair) {
                        return false;
                    }
                }
            }
        }
        true
    }
}
