//! The URDF's numbers and tree checked before a chain is built from them: every joint's
//! origin, axis and limits finite and sensible, every link's inertial physical, the tip
//! reachable from the base; each error names the joint or link.

use crate::error::{Error, Result};

/// The largest |velocity| and effort limit a joint may give [rad/s or m/s, N m or N].
pub const LIMIT_BOUND: f64 = 1e6;

/// The largest |lower| and |upper| position limit a joint may give [rad or m]: no arm's joint
/// turns 160 times round or slides a kilometre (one without limits is `type="continuous"`).
pub const POSITION_LIMIT_BOUND: f64 = 1e3;

/// The largest mass [kg] (and inertia [kg m^2]) a link may have.
pub const MAX_MASS_KG: f64 = 1e6;

/// The farthest an origin (a joint's, a link's inertial or collision shape's) may lie from its
/// frame [m]: a robot is metres across, and a kilometre-long link is a typo (1e308 made every
/// pose infinite).
pub const ORIGIN_BOUND_M: f64 = 1e3;

/// Refuses NaN and infinities in a joint's origin, axis and limits (they would load silently
/// and poison every pose), naming the joint and the attribute.
pub(super) fn check_joint_numbers(j: &urdf_rs::Joint) -> Result<()> {
    let bad = |what: &str, values: &[f64]| Error::UnsupportedJoint {
        joint: j.name.clone(),
        reason: format!("{what} = {values:?} is not finite"),
    };
    let xyz = j.origin.xyz.0;
    let rpy = j.origin.rpy.0;
    if !xyz.iter().all(|v| v.is_finite()) {
        return Err(bad("origin xyz", &xyz));
    }
    if xyz.iter().any(|v| v.abs() > ORIGIN_BOUND_M) {
        return Err(Error::UnsupportedJoint {
            joint: j.name.clone(),
            reason: format!(
                "origin xyz = {xyz:?} lies beyond {ORIGIN_BOUND_M:e} m of its parent link: no robot is that large"
            ),
        });
    }
    if !rpy.iter().all(|v| v.is_finite()) {
        return Err(bad("origin rpy", &rpy));
    }
    if j.joint_type != urdf_rs::JointType::Fixed {
        let axis = j.axis.xyz.0;
        if !axis.iter().all(|v| v.is_finite()) {
            return Err(bad("axis xyz", &axis));
        }
        let l = &j.limit;
        let finite_limits =
            j.joint_type == urdf_rs::JointType::Continuous || (l.lower.is_finite() && l.upper.is_finite());
        if !finite_limits {
            return Err(bad("limit lower/upper", &[l.lower, l.upper]));
        }
        // A range this wide is no joint's (the samplers' widths and midpoints overflow near
        // 1e308): a joint that turns without limits is `type="continuous"`.
        if j.joint_type != urdf_rs::JointType::Continuous
            && (l.lower.abs() > POSITION_LIMIT_BOUND || l.upper.abs() > POSITION_LIMIT_BOUND)
        {
            return Err(Error::UnsupportedJoint {
                joint: j.name.clone(),
                reason: format!(
                    "limit lower = {:e}, upper = {:e} lie beyond +-{POSITION_LIMIT_BOUND:e} (rad or m): no joint moves that far; one that turns without limits is type=\"continuous\"",
                    l.lower, l.upper
                ),
            });
        }
        // urdf-rs reads a missing <limit> as lower = upper = 0: a joint that cannot move.
        if j.joint_type != urdf_rs::JointType::Continuous && !(l.lower < l.upper) {
            return Err(Error::UnsupportedJoint {
                joint: j.name.clone(),
                reason: format!(
                    "limit lower = {}, upper = {} leave it no range (no <limit> element reads as 0 and 0): give its limits, or make it type=\"fixed\" or \"continuous\"",
                    l.lower, l.upper
                ),
            });
        }
        let sane = |v: f64| v.is_finite() && (0.0..=LIMIT_BOUND).contains(&v);
        if !(sane(l.velocity) && sane(l.effort)) {
            return Err(Error::UnsupportedJoint {
                joint: j.name.clone(),
                reason: format!(
                    "limit velocity = {:e} and effort = {:e} must be finite, >= 0 and at most {LIMIT_BOUND:e} (no drive gives more; the drive rules would compute infinite gains)",
                    l.velocity, l.effort
                ),
            });
        }
    }
    Ok(())
}

/// Refuses NaN and infinities in a link's inertial and collision shapes, naming the link.
pub(super) fn check_link_numbers(link: &urdf_rs::Link) -> Result<()> {
    let i = &link.inertial;
    let t = &i.inertia;
    let values = [i.mass.value, t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz];
    let origin = i.origin.xyz.0.into_iter().chain(i.origin.rpy.0);
    // A link of more than a thousand tonnes, or inertias to match, is a typo (1e308 kg
    // loaded and only flagged an effort of inf% in physics).
    if values.iter().any(|v| v.abs() > MAX_MASS_KG) {
        return Err(Error::BadLink {
            link: link.name.clone(),
            what: format!(
                "inertial (mass {:e} kg, inertia up to {:e} kg m^2) beyond {MAX_MASS_KG:e} kg: no link is that heavy",
                i.mass.value,
                values[1..].iter().fold(0.0f64, |m, v| m.max(v.abs()))
            ),
        });
    }
    if !(values.iter().all(|v| v.is_finite()) && origin.clone().all(f64::is_finite)) || i.mass.value < 0.0 {
        return Err(Error::BadLink {
            link: link.name.clone(),
            what: format!(
                "inertial (mass {}, inertia or origin) is not finite or the mass is negative",
                i.mass.value
            ),
        });
    }
    if i.mass.value > 0.0 {
        // A body's inertia is positive semi-definite (zero: a point mass, as on many tool
        // frames), and its principal moments satisfy the triangle inequality (no moment
        // exceeds the sum of the other two).
        let m = nalgebra::Matrix3::new(t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz);
        let mut e: Vec<f64> = m.symmetric_eigenvalues().iter().copied().collect();
        e.sort_by(f64::total_cmp);
        let scale = e[2].abs().max(f64::MIN_POSITIVE);
        if !(e[0] >= -1e-12 * scale) || e[2] > (e[0] + e[1]) * (1.0 + 1e-9) + 1e-12 * scale {
            return Err(Error::BadLink {
                link: link.name.clone(),
                what: format!(
                    "its inertia (ixx {}, iyy {}, izz {}, ixy {}, ixz {}, iyz {}) is not a body's: principal moments {:.3e}, {:.3e}, {:.3e} kg m^2 must be >= 0 and none above the sum of the other two",
                    t.ixx, t.iyy, t.izz, t.ixy, t.ixz, t.iyz, e[0], e[1], e[2]
                ),
            });
        }
    }
    for c in &link.collision {
        let dims: Vec<f64> = match &c.geometry {
            urdf_rs::Geometry::Box { size } => size.0.to_vec(),
            urdf_rs::Geometry::Cylinder { radius, length }
            | urdf_rs::Geometry::Capsule { radius, length } => {
                vec![*radius, *length]
            }
            urdf_rs::Geometry::Sphere { radius } => vec![*radius],
            urdf_rs::Geometry::Mesh { .. } => Vec::new(),
        };
        let pose = c.origin.xyz.0.into_iter().chain(c.origin.rpy.0);
        if !(dims.iter().all(|v| v.is_finite() && *v >= 0.0) && pose.clone().all(f64::is_finite)) {
            return Err(Error::BadLink {
                link: link.name.clone(),
                what: format!("collision geometry {dims:?} or its origin is not finite and non-negative"),
            });
        }
        let far = dims.iter().chain(&c.origin.xyz.0).any(|v| v.abs() > ORIGIN_BOUND_M);
        if far {
            return Err(Error::BadLink {
                link: link.name.clone(),
                what: format!(
                    "collision geometry {dims:?} at {:?} reaches beyond {ORIGIN_BOUND_M:e} m: no link is that large",
                    c.origin.xyz.0
                ),
            });
        }
    }
    if i.origin.xyz.0.iter().any(|v| v.abs() > ORIGIN_BOUND_M) {
        return Err(Error::BadLink {
            link: link.name.clone(),
            what: format!(
                "inertial origin {:?} lies beyond {ORIGIN_BOUND_M:e} m of the link",
                i.origin.xyz.0
            ),
        });
    }
    Ok(())
}

/// Deepest element nesting a URDF may have: a URDF is a handful of levels deep; a file nested
/// thousands of levels deep would overflow the XML parser's stack (it recurses per level).
pub const MAX_XML_DEPTH: usize = 256;

/// The 1-based line where the elements of `text` nest deeper than [`MAX_XML_DEPTH`], if they
/// do: a scan of the tags alone (comments, CDATA, processing instructions and declarations
/// skipped, quoted attribute values respected), before the parser sees the file.
pub(super) fn too_deep(text: &str) -> Option<usize> {
    let b = text.as_bytes();
    let (mut i, mut depth) = (0usize, 0usize);
    let skip_to = |from: usize, end: &[u8]| -> usize {
        b[from..].windows(end.len()).position(|w| w == end).map_or(b.len(), |p| from + p + end.len())
    };
    while i < b.len() {
        if b[i] != b'<' {
            i += 1;
            continue;
        }
        let rest = &b[i..];
        if rest.starts_with(b"<!--") {
            i = skip_to(i + 4, b"-->");
        } else if rest.starts_with(b"<![CDATA[") {
            i = skip_to(i + 9, b"]]>");
        } else if rest.starts_with(b"<?") {
            i = skip_to(i + 2, b"?>");
        } else if rest.starts_with(b"<!") {
            i = skip_to(i + 2, b">");
        } else if rest.starts_with(b"</") {
            depth = depth.saturating_sub(1);
            i = skip_to(i + 2, b">");
        } else {
            // To the tag's end, past quoted values (which may hold '>').
            let mut j = i + 1;
            let mut quote: Option<u8> = None;
            while j < b.len() {
                match (quote, b[j]) {
                    (None, b'"' | b'\'') => quote = Some(b[j]),
                    (Some(q), c) if c == q => quote = None,
                    (None, b'>') => break,
                    _ => {}
                }
                j += 1;
            }
            if j == b.len() || b[j - 1] != b'/' {
                depth += 1;
                if depth > MAX_XML_DEPTH {
                    return Some(text[..i].matches('\n').count() + 1);
                }
            }
            i = j + 1;
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn joint(lower: &str, upper: &str) -> urdf_rs::Joint {
        let text = format!(
            r#"<robot name="r"><link name="a"/><link name="b"/><joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="{lower}" upper="{upper}" effort="1" velocity="1"/></joint></robot>"#
        );
        urdf_rs::read_from_string(&text).unwrap().joints.remove(0)
    }

    #[test]
    fn limits_beyond_a_thousand_or_without_range_are_refused_naming_the_joint() {
        for (lo, hi) in [("-9e307", "9e307"), ("-1e308", "1e308"), ("-1e200", "1e200"), ("0", "2e3")] {
            let e = check_joint_numbers(&joint(lo, hi)).unwrap_err().to_string();
            assert!(e.contains("j1") && e.contains("continuous") && e.contains("beyond"), "{e}");
        }
        for (lo, hi) in [("0", "0"), ("1", "-1")] {
            let e = check_joint_numbers(&joint(lo, hi)).unwrap_err().to_string();
            assert!(e.contains("j1") && e.contains("no range"), "{e}");
        }
        check_joint_numbers(&joint("-6.2832", "6.2832")).unwrap();
        check_joint_numbers(&joint("-1e3", "1e3")).unwrap();
        let mut far = joint("-1", "1");
        far.origin.xyz.0 = [0.0, 0.0, 1e308];
        let e = check_joint_numbers(&far).unwrap_err().to_string();
        let heavy = r#"<robot name="r"><link name="a"><inertial><mass value="1e308"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link></robot>"#;
        let link = urdf_rs::read_from_string(heavy).unwrap().links.remove(0);
        let m = check_link_numbers(&link).unwrap_err().to_string();
        assert!(m.contains("link a") && m.contains("no link is that heavy"), "{m}");
        assert!(e.contains("j1") && e.contains("origin xyz") && e.contains("beyond"), "{e}");
        let effort = joint("-1", "1");
        let huge =
            urdf_rs::Joint { limit: urdf_rs::JointLimit { effort: 1e308, ..effort.limit.clone() }, ..effort };
        let e = check_joint_numbers(&huge).unwrap_err().to_string();
        assert!(e.contains("j1") && e.contains("effort = 1e308"), "{e}");
    }
}
