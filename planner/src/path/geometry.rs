//! The shape of a general path: lines and arcs joined end to end, each corner between two
//! lines rounded by the circular fillet of its blend radius (Pilz's blend, a CNC corner
//! tolerance), parameterised by arc length.
//!
//! Why by arc length: the timing law (`super::timing`) maps time to arc length, so the shape
//! gives the position, the unit tangent and the curvature vector at a length and the sample
//! follows by the chain rule.

use nalgebra::Vector3;

use crate::error::{Error, Result};

/// Smallest length of a piece the path keeps [m]: a shorter line or arc is a typo (or a
/// point repeated in a file), and its direction is noise.
pub const MIN_PIECE_M: f64 = 1e-6;

/// Largest turn at a join that still counts as smooth [rad]: below it the pieces are tangent
/// and the tool need neither a blend nor a stop there.
/// (1e-4 rad: a CAD export's coordinates to seven decimals make a tangent join turn by about
/// 1e-6 rad; the speed's direction then jumps by 1e-4 of the speed, which no drive notices.)
pub const SMOOTH_TURN_RAD: f64 = 1e-4;

/// What a piece of the path is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PieceKind {
    /// A straight line.
    Line,
    /// An arc of a circle the scenario gives.
    Arc,
    /// The fillet that rounds a corner.
    Blend,
}

impl PieceKind {
    /// `line`, `arc` or `blend`, as pieces.csv and messages write it.
    pub fn name(self) -> &'static str {
        match self {
            PieceKind::Line => "line",
            PieceKind::Arc => "arc",
            PieceKind::Blend => "blend",
        }
    }
}

/// One piece: a line from `start` along `u`, or an arc about `centre` of `radius_m` from
/// `centre + r u` towards `v` (the tangent at the start) through `angle_rad`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Piece {
    /// Line, arc or blend.
    pub kind: PieceKind,
    /// Where the piece starts [m].
    pub start: Vector3<f64>,
    /// Length along the piece [m].
    pub length_m: f64,
    /// Line: the unit direction. Arc: the unit vector from the centre to the start.
    pub u: Vector3<f64>,
    /// Arc: the unit tangent at the start (`n x u`); unused for a line.
    pub v: Vector3<f64>,
    /// Arc: its centre [m]; unused for a line.
    pub centre: Vector3<f64>,
    /// Arc: its radius [m]; infinite for a line.
    pub radius_m: f64,
}

/// Position, unit tangent and curvature vector (d^2 p / ds^2) at one arc length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Local {
    /// Position [m].
    pub position: Vector3<f64>,
    /// Unit tangent, dp/ds.
    pub tangent: Vector3<f64>,
    /// Curvature vector, d^2p/ds^2 [1/m].
    pub curvature: Vector3<f64>,
}

impl Piece {
    /// The line from `a` to `b`.
    pub fn line(a: Vector3<f64>, b: Vector3<f64>) -> Self {
        let d = b - a;
        let length_m = d.norm();
        let u = if length_m > 0.0 { d / length_m } else { Vector3::x() };
        Self {
            kind: PieceKind::Line,
            start: a,
            length_m,
            u,
            v: Vector3::zeros(),
            centre: a,
            radius_m: f64::INFINITY,
        }
    }

    /// The arc about `centre` from `start`, starting along `tangent` (unit, orthogonal to
    /// `start - centre`), through `angle_rad`.
    pub fn arc(
        kind: PieceKind,
        centre: Vector3<f64>,
        start: Vector3<f64>,
        tangent: Vector3<f64>,
        angle_rad: f64,
    ) -> Self {
        let r = (start - centre).norm();
        Self {
            kind,
            start,
            length_m: r * angle_rad,
            u: (start - centre) / r,
            v: tangent,
            centre,
            radius_m: r,
        }
    }

    /// The arc's unit normal (`u x v`), the axis it turns about; zero for a line.
    pub fn normal(&self) -> Vector3<f64> {
        if self.kind == PieceKind::Line { Vector3::zeros() } else { self.u.cross(&self.v) }
    }

    /// Position, tangent and curvature at `s` along the piece (0 ..= length).
    pub fn at(&self, s: f64) -> Local {
        if self.kind == PieceKind::Line {
            return Local { position: self.start + self.u * s, tangent: self.u, curvature: Vector3::zeros() };
        }
        let r = self.radius_m;
        let (sin, cos) = (s / r).sin_cos();
        let radial = self.u * cos + self.v * sin;
        Local {
            position: self.centre + radial * r,
            tangent: self.v * cos - self.u * sin,
            curvature: -radial / r,
        }
    }

    /// Where the piece ends [m].
    pub fn end(&self) -> Vector3<f64> {
        self.at(self.length_m).position
    }

    /// Distance from `x` to the piece [m].
    pub fn distance_to(&self, x: &Vector3<f64>) -> f64 {
        if self.kind == PieceKind::Line {
            let s = (x - self.start).dot(&self.u).clamp(0.0, self.length_m);
            return (x - (self.start + self.u * s)).norm();
        }
        let d = x - self.centre;
        let n = self.normal();
        let axial = d.dot(&n);
        let in_plane = d - n * axial;
        let phi = in_plane.dot(&self.v).atan2(in_plane.dot(&self.u)).rem_euclid(std::f64::consts::TAU);
        if phi <= self.length_m / self.radius_m {
            (axial * axial + (in_plane.norm() - self.radius_m).powi(2)).sqrt()
        } else {
            (x - self.start).norm().min((x - self.end()).norm())
        }
    }

    /// A sphere around the piece (centre, radius): what the distance search skips by.
    pub fn bound(&self) -> (Vector3<f64>, f64) {
        let (a, b) = (self.start, self.end());
        if self.kind == PieceKind::Line || self.length_m > self.radius_m * std::f64::consts::PI {
            let c = if self.kind == PieceKind::Line { (a + b) / 2.0 } else { self.centre };
            let r = if self.kind == PieceKind::Line { self.length_m / 2.0 } else { self.radius_m };
            return (c, r);
        }
        // An arc under half a turn lies within the sphere on its chord's midpoint whose radius
        // reaches its farthest point (the arc's middle or its ends).
        let mid = (a + b) / 2.0;
        let r = (self.at(self.length_m / 2.0).position - mid).norm().max((a - mid).norm());
        (mid, r)
    }
}

/// One leg the scenario writes after the previous leg's end.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Leg {
    /// A line to `to`.
    Line {
        /// End [m].
        to: Vector3<f64>,
    },
    /// The arc through `via` to `to` (Pilz's interim form).
    ArcVia {
        /// A point on the arc [m].
        via: Vector3<f64>,
        /// End [m].
        to: Vector3<f64>,
    },
    /// The arc about `centre` to `to`, the shorter way round (Pilz's centre form).
    ArcCentre {
        /// Centre [m].
        centre: Vector3<f64>,
        /// End [m].
        to: Vector3<f64>,
    },
}

/// The arc from `a` through `via` to `b`.
fn arc_via(a: Vector3<f64>, via: Vector3<f64>, b: Vector3<f64>, place: &str) -> Result<Piece> {
    let (p, q) = (via - a, b - a);
    let scale = p.norm().max(q.norm()).max((b - via).norm());
    if p.norm() < MIN_PIECE_M || q.norm() < MIN_PIECE_M || (b - via).norm() < MIN_PIECE_M {
        return Err(bad(format!("{place}: the arc's start, via point and end must be distinct points")));
    }
    let n = p.cross(&q);
    if n.norm() < 1e-9 * scale * scale {
        return Err(bad(format!(
            "{place}: the arc's start, via point and end are collinear: no arc passes through them"
        )));
    }
    let centre =
        a + (q.cross(&n) * p.norm_squared() + n.cross(&p) * q.norm_squared()) / (2.0 * n.norm_squared());
    let (nz, u) = (n.normalize(), (a - centre).normalize());
    let v = nz.cross(&u);
    let e = b - centre;
    let angle = e.dot(&v).atan2(e.dot(&u)).rem_euclid(std::f64::consts::TAU);
    Ok(Piece::arc(PieceKind::Arc, centre, a, v, angle))
}

/// The arc about `centre` from `a` to `b`, the shorter way round.
fn arc_centre(a: Vector3<f64>, centre: Vector3<f64>, b: Vector3<f64>, place: &str) -> Result<Piece> {
    let (ra, rb) = ((a - centre).norm(), (b - centre).norm());
    if ra < MIN_PIECE_M {
        return Err(bad(format!("{place}: the arc's centre is its start point")));
    }
    if (ra - rb).abs() > 1e-4_f64.max(1e-4 * ra) {
        return Err(bad(format!(
            "{place}: the start is {ra:.6} m from the centre and the end {rb:.6} m: both must lie on one circle about it"
        )));
    }
    let n = (a - centre).cross(&(b - centre));
    if n.norm() < 1e-9 * ra * rb {
        return Err(bad(format!(
            "{place}: the start, centre and end are collinear: the arc's plane (or the shorter way round) is undefined"
        )));
    }
    let (nz, u) = (n.normalize(), (a - centre) / ra);
    let angle = ((a - centre).dot(&(b - centre)) / (ra * rb)).clamp(-1.0, 1.0).acos();
    Ok(Piece::arc(PieceKind::Arc, centre, a, nz.cross(&u), angle))
}

fn bad(what: String) -> Error {
    Error::InvalidPath { part: super::PathPart::Shape, what }
}

fn bad_blend(what: String) -> Error {
    Error::InvalidPath { part: super::PathPart::Blend, what }
}

/// The largest radius that fits every blended corner alike: per line, its length over the sum
/// of tan(turn / 2) of its blended ends.
fn uniform_fit(raw: &[Piece], tangent: &[f64], turn: &[f64], closed: bool) -> f64 {
    let (n, corners) = (raw.len(), tangent.len());
    let share = |k: usize| if tangent[k] > 0.0 { (turn[k] / 2.0).tan() } else { 0.0 };
    (0..n)
        .filter(|&i| raw[i].kind == PieceKind::Line)
        .map(|i| {
            let start = if i > 0 || closed { share((i + corners - 1) % corners) } else { 0.0 };
            let end = if i < corners { share(i) } else { 0.0 };
            if start + end > 0.0 { raw[i].length_m / (start + end) } else { f64::INFINITY }
        })
        .fold(f64::INFINITY, f64::min)
}

/// The legs' pieces before blending, each checked, named "piece k" (1-based) in messages.
pub fn raw_pieces(start: Vector3<f64>, legs: &[Leg]) -> Result<Vec<Piece>> {
    let mut at = start;
    let mut out = Vec::with_capacity(legs.len());
    for (i, leg) in legs.iter().enumerate() {
        let place =
            format!("piece {} ({})", i + 1, if matches!(leg, Leg::Line { .. }) { "line" } else { "arc" });
        let piece = match *leg {
            Leg::Line { to } => {
                let p = Piece::line(at, to);
                if p.length_m < MIN_PIECE_M {
                    return Err(bad(format!(
                        "{place}: a line of zero length (it ends where it starts, at [{:.6}, {:.6}, {:.6}])",
                        at.x, at.y, at.z
                    )));
                }
                p
            }
            Leg::ArcVia { via, to } => arc_via(at, via, to, &place)?,
            Leg::ArcCentre { centre, to } => arc_centre(at, centre, to, &place)?,
        };
        at = match *leg {
            Leg::Line { to } | Leg::ArcVia { to, .. } => to,
            Leg::ArcCentre { .. } => piece.end(),
        };
        out.push(piece);
    }
    Ok(out)
}

/// Turn of the direction of travel from the end of `a` to the start of `b` [rad].
pub fn turn_rad(a: &Piece, b: &Piece) -> f64 {
    let ta = a.at(a.length_m).tangent;
    let tb = b.at(0.0).tangent;
    ta.dot(&tb).clamp(-1.0, 1.0).acos()
}

/// The fillet of `radius_m` in the corner where line `a` meets line `b`, and its tangent
/// length (how much of each line it takes).
fn fillet(a: &Piece, b: &Piece, radius_m: f64) -> (Piece, f64) {
    let (d1, d2) = (a.u, b.u);
    let alpha = turn_rad(a, b);
    let tangent_m = radius_m * (alpha / 2.0).tan();
    let corner = b.start;
    let from = corner - d1 * tangent_m;
    let m = (d2 - d1 * d1.dot(&d2)).normalize();
    (Piece::arc(PieceKind::Blend, from + m * radius_m, from, d1, alpha), tangent_m)
}

/// The pieces of a path after its corners are blended ([`blended`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Blended {
    /// The pieces in order.
    pub pieces: Vec<Piece>,
    /// Per piece, whether the tool stops at its end (a sharp corner inside the path).
    pub stops: Vec<bool>,
    /// Per corner, its arc length along the pieces (the middle of its blend) [m].
    pub corner_s: Vec<f64>,
    /// Per piece, the legs (0-based) it joins: `(k, k)` for a leg's own piece, `(k, k + 1)`
    /// (or back to 0 on a closed path) for the blend between them.
    pub legs: Vec<(usize, usize)>,
}

/// The pieces with each corner `k` (between piece k and k + 1, 0-based; for a closed path
/// the last corner is between the last piece and the first) rounded by `radii[k]`; a zero
/// radius, or a corner where the pieces are tangent, keeps the corner, and so does a corner at
/// an arc unless `required[k]` (its radius was given for that corner alone). Returns the
/// pieces and, per piece, whether the tool must stop at its end (a sharp corner), and the arc
/// length of each corner along the result (the middle of its blend).
///
/// # Errors
/// A blend required at a corner with an arc (only corners between two lines are rounded), one
/// at a reversal, or one whose tangent length exceeds what its lines leave: each names the
/// corner and, for the last, the largest radius that fits there and at every corner alike.
pub fn blended(raw: &[Piece], radii: &[f64], required: &[bool], closed: bool) -> Result<Blended> {
    let n = raw.len();
    let corners = if closed { n } else { n.saturating_sub(1) };
    let next = |k: usize| (k + 1) % n;
    // Tangent length per corner, checked against the lines' lengths.
    let mut tangent = vec![0.0; corners];
    let mut turn = vec![0.0; corners];
    for k in 0..corners {
        let (a, b) = (&raw[k], &raw[next(k)]);
        turn[k] = turn_rad(a, b);
        let r = radii.get(k).copied().unwrap_or(0.0);
        if r <= 0.0 || turn[k] < SMOOTH_TURN_RAD {
            continue;
        }
        let place = format!("corner {} (between piece {} and piece {})", k + 1, k + 1, next(k) + 1);
        if a.kind != PieceKind::Line || b.kind != PieceKind::Line {
            if !required.get(k).copied().unwrap_or(false) {
                continue;
            }
            return Err(bad_blend(format!(
                "{place}: the pieces turn by {:.4} deg there and a blend rounds a corner between two lines only (an arc must join tangentially, within {SMOOTH_TURN_RAD} rad, or the tool stops at the corner: blend radius 0)",
                turn[k].to_degrees()
            )));
        }
        if turn[k] > std::f64::consts::PI - 1e-6 {
            return Err(bad_blend(format!(
                "{place}: the path turns back on itself there; no blend rounds a reversal"
            )));
        }
        tangent[k] = r * (turn[k] / 2.0).tan();
    }
    for k in 0..corners {
        if tangent[k] == 0.0 {
            continue;
        }
        // What the two lines leave for this corner once their other corners took theirs.
        let before = if k > 0 || closed { tangent[(k + corners - 1) % corners] } else { 0.0 };
        let after = if next(k) < corners { tangent[next(k)] } else { 0.0 };
        let room = (raw[k].length_m - before).min(raw[next(k)].length_m - after);
        if tangent[k] > room + 1e-12 {
            let r = radii[k];
            let fits = room.max(0.0) / (turn[k] / 2.0).tan();
            return Err(bad_blend(format!(
                "corner {} (between piece {} and piece {}): blend radius {r} m needs {:.6} m of each line, the lines leave {:.6} m; the largest radius that fits there, the other corners as given, is {:.6} m, and at every blended corner alike {:.6} m",
                k + 1,
                k + 1,
                next(k) + 1,
                tangent[k],
                room.max(0.0),
                fits,
                uniform_fit(raw, &tangent, &turn, closed)
            )));
        }
    }
    let mut pieces = Vec::with_capacity(2 * n);
    let mut stops = Vec::with_capacity(2 * n);
    let mut legs = Vec::with_capacity(2 * n);
    let mut corner_s = vec![0.0; corners];
    let mut s = 0.0;
    for (k, p) in raw.iter().enumerate() {
        let cut_start = if k > 0 || closed { tangent[(k + corners - 1) % corners] } else { 0.0 };
        let cut_end = tangent.get(k).copied().unwrap_or(0.0);
        let piece = if p.kind == PieceKind::Line {
            Piece::line(p.start + p.u * cut_start, p.start + p.u * (p.length_m - cut_end))
        } else {
            *p
        };
        // Only corners inside the path stop the tool: its end is a stop anyway.
        let sharp = k + 1 < n && tangent[k] == 0.0 && turn[k] >= SMOOTH_TURN_RAD;
        if piece.length_m > 1e-12 {
            s += piece.length_m;
            pieces.push(piece);
            stops.push(sharp);
            legs.push((k, k));
        } else if let Some(last) = stops.last_mut() {
            *last |= sharp;
        }
        if k < corners && tangent[k] > 0.0 {
            let blend = fillet(p, &raw[next(k)], radii[k]).0;
            corner_s[k] = s + blend.length_m / 2.0;
            s += blend.length_m;
            pieces.push(blend);
            stops.push(false);
            legs.push((k, next(k)));
        } else if k < corners {
            corner_s[k] = s;
        }
    }
    Ok(Blended { pieces, stops, corner_s, legs })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z)
    }

    #[test]
    fn a_blend_is_tangent_to_both_lines_and_of_its_radius() {
        let raw = raw_pieces(
            v(0.0, 0.0, 0.0),
            &[Leg::Line { to: v(0.2, 0.0, 0.0) }, Leg::Line { to: v(0.2, 0.1, 0.05) }],
        )
        .unwrap();
        let Blended { pieces, stops, .. } = blended(&raw, &[0.02], &[], false).unwrap();
        assert_eq!(
            pieces.iter().map(|p| p.kind).collect::<Vec<_>>(),
            [PieceKind::Line, PieceKind::Blend, PieceKind::Line]
        );
        assert_eq!(stops, [false, false, false]);
        for w in pieces.windows(2) {
            let (a, b) = (w[0].at(w[0].length_m), w[1].at(0.0));
            assert!((a.position - b.position).norm() < 1e-12, "C0 at the join");
            assert!((a.tangent - b.tangent).norm() < 1e-12, "C1 at the join");
        }
        let blend = pieces[1];
        assert!((blend.radius_m - 0.02).abs() < 1e-12);
        // Its centre is a radius from both lines.
        assert!((raw[0].distance_to(&blend.centre) - 0.02).abs() < 1e-12);
        assert!((raw[1].distance_to(&blend.centre) - 0.02).abs() < 1e-12);
    }

    #[test]
    fn a_corner_without_a_blend_is_a_stop_and_a_blend_too_large_names_what_fits() {
        let legs = [Leg::Line { to: v(0.1, 0.0, 0.0) }, Leg::Line { to: v(0.1, 0.1, 0.0) }];
        let raw = raw_pieces(Vector3::zeros(), &legs).unwrap();
        let stops = blended(&raw, &[0.0], &[], false).unwrap().stops;
        assert_eq!(stops, [true, false]);
        let err = blended(&raw, &[0.5], &[], false).unwrap_err().to_string();
        assert!(
            err.contains("corner 1") && err.contains("the other corners as given, is 0.100000 m"),
            "{err}"
        );
        assert!(blended(&raw, &[0.1], &[], false).is_ok(), "the largest radius fits");
    }

    #[test]
    fn the_largest_radius_at_every_corner_alike_is_the_tightest_lines() {
        // Legs of 0.10, 0.15 and 0.10 m with two right-angle corners: the middle line takes
        // r at each end, so 0.075 m is the largest common radius, 0.15 - r the largest at one
        // corner while the other keeps r.
        let legs = [
            Leg::Line { to: v(0.1, 0.0, 0.0) },
            Leg::Line { to: v(0.1, 0.15, 0.0) },
            Leg::Line { to: v(0.0, 0.15, 0.0) },
        ];
        let raw = raw_pieces(Vector3::zeros(), &legs).unwrap();
        let err = blended(&raw, &[0.12, 0.12], &[], false).unwrap_err().to_string();
        assert!(err.contains("at every blended corner alike 0.075000 m"), "{err}");
        assert!(blended(&raw, &[0.075, 0.075], &[], false).is_ok());
        assert!(blended(&raw, &[0.0751, 0.0751], &[], false).is_err());
    }

    #[test]
    fn a_corner_at_an_arc_is_a_stop_unless_its_blend_was_asked_for() {
        let legs = [
            Leg::Line { to: v(0.1, 0.0, 0.0) },
            Leg::ArcVia { via: v(0.2, 0.05, 0.0), to: v(0.1, 0.1, 0.0) },
        ];
        let raw = raw_pieces(Vector3::zeros(), &legs).unwrap();
        let Blended { pieces, stops, .. } = blended(&raw, &[0.01], &[false], false).unwrap();
        assert_eq!((pieces.len(), stops[0]), (2, true), "the path's one radius leaves it a stop");
        let err = blended(&raw, &[0.01], &[true], false).unwrap_err().to_string();
        assert!(err.contains("corner 1") && err.contains("turn by"), "{err}");
    }

    #[test]
    fn arcs_in_both_forms_pass_through_their_points() {
        let (a, via, b) = (v(0.5, 0.0, 0.3), v(0.45, 0.05, 0.3), v(0.4, 0.0, 0.3));
        let p = arc_via(a, via, b, "x").unwrap();
        assert!((p.end() - b).norm() < 1e-12 && p.distance_to(&via) < 1e-12);
        let c = arc_centre(a, v(0.45, 0.0, 0.3), v(0.45, 0.05, 0.3), "x").unwrap();
        assert!((c.length_m - 0.05 * std::f64::consts::FRAC_PI_2).abs() < 1e-12, "the shorter way");
        for (s, h) in [(0.01, 1e-5), (0.05, 1e-5)] {
            let d = (p.at(s + h).position - p.at(s - h).position) / (2.0 * h);
            let dd = (p.at(s + h).tangent - p.at(s - h).tangent) / (2.0 * h);
            assert!((d - p.at(s).tangent).norm() < 1e-8 && (dd - p.at(s).curvature).norm() < 1e-5);
        }
        assert!(arc_via(a, (a + b) / 2.0, b, "piece 2 (arc)").unwrap_err().to_string().contains("collinear"));
        assert!(
            arc_centre(a, v(0.45, 0.0, 0.3), v(0.3, 0.0, 0.3), "p")
                .unwrap_err()
                .to_string()
                .contains("one circle")
        );
    }
}
