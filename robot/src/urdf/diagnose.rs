//! Where a URDF that urdf-rs refuses is wrong. urdf-rs (serde over quick-xml) says what it
//! missed but not where: "missing field `child`", "unknown variant `wobbly`", "Wrong vector
//! element count, expected 3 found 2", "No elements found" for a truncated file, or an XML
//! error twice. This walks the same document with roxmltree, which keeps positions, against
//! the shape urdf-rs deserialises (urdf-rs 0.10's `deserialize.rs`: the required attributes
//! and children, the joint types, the vectors' lengths, the numbers), and returns the first
//! element at fault with its line. Only asked after urdf-rs failed, so a difference in what
//! the two accept can only change a message, never refuse a file urdf-rs reads.
//! Does not: check values (`super::checks`) or the tree (`super::tree`).

use roxmltree::{Document, Node, ParsingOptions};

/// The joint types urdf-rs reads, in its order.
const JOINT_TYPES: [&str; 7] =
    ["revolute", "continuous", "prismatic", "fixed", "floating", "planar", "spherical"];

/// Parses `text` as urdf-rs's parser would take it (a DTD allowed).
pub(super) fn document(text: &str) -> Result<Document<'_>, roxmltree::Error> {
    Document::parse_with_options(text, ParsingOptions { allow_dtd: true, ..ParsingOptions::default() })
}

/// The line and the fault of the first element of `text` that urdf-rs cannot read, if it is
/// one of the faults this knows (the XML itself, or the shape of a link or joint).
pub(super) fn locate(text: &str) -> Option<(usize, String)> {
    let doc = match document(text) {
        Ok(doc) => doc,
        Err(e) => {
            let message = e.to_string();
            let message = message.split(" at ").next().unwrap_or(&message).to_string();
            // These two have no position of their own (1:1): the file's end is the place.
            if matches!(e, roxmltree::Error::UnclosedRootNode | roxmltree::Error::UnexpectedEndOfStream) {
                let last = text.lines().count().max(1);
                return Some((
                    last,
                    format!("not well-formed XML: {message} (the file ends here: cut short?)"),
                ));
            }
            return Some((e.pos().row as usize, format!("not well-formed XML: {message}")));
        }
    };
    let line = |n: Node| doc.text_pos_at(n.range().start).row as usize;
    let root = doc.root_element();
    for element in root.children().filter(Node::is_element) {
        let fault = match element.tag_name().name() {
            "link" => link(element),
            "joint" => joint(element),
            "material" => required(element, "name").or_else(|| children_numbers(element, "color", "rgba", 4)),
            _ => None,
        };
        if let Some((at, what)) = fault {
            return Some((line(at), what));
        }
    }
    None
}

type Fault<'a, 'i> = Option<(Node<'a, 'i>, String)>;

/// Returns the fault of `$check` if it found one, and goes on otherwise.
macro_rules! fail {
    ($check:expr) => {
        if let Some(fault) = $check {
            return Some(fault);
        }
    };
}

/// `<tag name="..">` for messages.
fn called(n: Node) -> String {
    match n.attribute("name") {
        Some(name) => format!("<{} name=\"{name}\">", n.tag_name().name()),
        None => format!("<{}>", n.tag_name().name()),
    }
}

fn child<'a, 'i>(n: Node<'a, 'i>, tag: &str) -> Option<Node<'a, 'i>> {
    n.children().find(|c| c.is_element() && c.tag_name().name() == tag)
}

fn all<'a, 'i>(n: Node<'a, 'i>, tag: &'static str) -> impl Iterator<Item = Node<'a, 'i>> {
    n.children().filter(move |c| c.is_element() && c.tag_name().name() == tag)
}

/// A required attribute.
fn required<'a, 'i>(n: Node<'a, 'i>, key: &str) -> Fault<'a, 'i> {
    n.attribute(key)
        .is_none()
        .then(|| (n, format!("{} has no `{key}` attribute, which a URDF requires", called(n))))
}

/// An attribute that must hold `count` numbers (1: a number), when it is there.
fn numbers<'a, 'i>(n: Node<'a, 'i>, key: &str, count: usize) -> Fault<'a, 'i> {
    let text = n.attribute(key)?;
    let parts: Vec<&str> = text.split_whitespace().collect();
    if let Some(bad) = parts.iter().find(|p| p.parse::<f64>().is_err()) {
        return Some((n, format!("{} {key}=\"{text}\": `{bad}` is not a number", called(n))));
    }
    (parts.len() != count).then(|| {
        let expected = if count == 1 { "one number".to_string() } else { format!("{count} numbers") };
        (n, format!("{} {key}=\"{text}\": {} numbers, expected {expected}", called(n), parts.len()))
    })
}

/// `key` of every child `tag` of `n` as `count` numbers.
fn children_numbers<'a, 'i>(n: Node<'a, 'i>, tag: &'static str, key: &str, count: usize) -> Fault<'a, 'i> {
    all(n, tag).find_map(|c| numbers(c, key, count))
}

fn origin<'a, 'i>(n: Node<'a, 'i>) -> Fault<'a, 'i> {
    let o = child(n, "origin")?;
    numbers(o, "xyz", 3).or_else(|| numbers(o, "rpy", 3)).or_else(|| numbers(o, "quat_xyzw", 4))
}

fn link<'a, 'i>(l: Node<'a, 'i>) -> Fault<'a, 'i> {
    fail!(required(l, "name"));
    if let Some(inertial) = child(l, "inertial") {
        fail!(origin(inertial));
        let Some(mass) = child(inertial, "mass") else {
            return Some((inertial, format!("the <inertial> of {} has no <mass value=...>", called(l))));
        };
        fail!(required(mass, "value").or_else(|| numbers(mass, "value", 1)));
        let Some(inertia) = child(inertial, "inertia") else {
            return Some((inertial, format!("the <inertial> of {} has no <inertia .../>", called(l))));
        };
        for key in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"] {
            fail!(required(inertia, key).or_else(|| numbers(inertia, key, 1)));
        }
    }
    for shape in all(l, "visual").chain(all(l, "collision")) {
        fail!(origin(shape));
        let Some(geometry) = child(shape, "geometry") else {
            return Some((
                shape,
                format!("a <{}> of {} has no <geometry>", shape.tag_name().name(), called(l)),
            ));
        };
        fail!(geometry_of(geometry, l));
    }
    None
}

fn geometry_of<'a, 'i>(g: Node<'a, 'i>, link: Node) -> Fault<'a, 'i> {
    let Some(shape) = g.children().find(Node::is_element) else {
        return Some((g, format!("a <geometry> of {} holds no shape", called(link))));
    };
    let needs: &[(&str, usize)] = match shape.tag_name().name() {
        "box" => &[("size", 3)],
        "cylinder" | "capsule" => &[("radius", 1), ("length", 1)],
        "sphere" => &[("radius", 1)],
        "mesh" => &[("filename", 0)],
        other => {
            return Some((
                shape,
                format!(
                    "<{other}> in a <geometry> of {}: not a shape (box, cylinder, capsule, sphere, mesh)",
                    called(link)
                ),
            ));
        }
    };
    for (key, count) in needs {
        fail!(required(shape, key));
        if *count > 0 {
            fail!(numbers(shape, key, *count));
        }
    }
    numbers(shape, "scale", 3)
}

fn joint<'a, 'i>(j: Node<'a, 'i>) -> Fault<'a, 'i> {
    fail!(required(j, "name").or_else(|| required(j, "type")));
    let kind = j.attribute("type").unwrap_or_default();
    if !JOINT_TYPES.contains(&kind) {
        return Some((
            j,
            format!("{} type=\"{kind}\": not a joint type ({})", called(j), JOINT_TYPES.join(", ")),
        ));
    }
    for end in ["parent", "child"] {
        match child(j, end) {
            None => return Some((j, format!("{} has no <{end} link=...>", called(j)))),
            Some(e) => fail!(required(e, "link")),
        }
    }
    fail!(origin(j));
    if let Some(axis) = child(j, "axis") {
        fail!(required(axis, "xyz").or_else(|| numbers(axis, "xyz", 3)));
    }
    if let Some(limit) = child(j, "limit") {
        fail!(required(limit, "velocity"));
        for key in ["lower", "upper", "effort", "velocity", "acceleration", "deceleration", "jerk"] {
            fail!(numbers(limit, key, 1));
        }
    }
    if let Some(m) = child(j, "mimic") {
        fail!(
            required(m, "joint").or_else(|| numbers(m, "multiplier", 1)).or_else(|| numbers(m, "offset", 1))
        );
    }
    for (tag, keys) in [
        ("dynamics", &["damping", "friction"][..]),
        ("calibration", &["rising", "falling"][..]),
        ("safety_controller", &["soft_lower_limit", "soft_upper_limit", "k_position", "k_velocity"][..]),
    ] {
        if let Some(e) = child(j, tag) {
            if tag == "safety_controller" {
                fail!(required(e, "k_velocity"));
            }
            for key in keys {
                fail!(numbers(e, key, 1));
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"<robot name="r">
  <link name="a"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="b"><collision><geometry><box size="1 1 1"/></geometry></collision></link>
  <joint name="j" type="revolute">
    <parent link="a"/>
    <child link="b"/>
    <origin xyz="0 0 1" rpy="0 0 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>"#;

    fn fault(from: &str, to: &str) -> (usize, String) {
        let text = GOOD.replacen(from, to, 1);
        assert!(urdf_rs::read_from_string(&text).is_err(), "urdf-rs reads {to}");
        locate(&text).unwrap_or_else(|| panic!("nothing found for {to}"))
    }

    #[test]
    fn a_good_urdf_has_no_fault() {
        urdf_rs::read_from_string(GOOD).unwrap();
        assert_eq!(locate(GOOD), None);
    }

    #[test]
    fn each_fault_urdf_rs_reports_without_a_place_is_found_at_its_line() {
        let cases = [
            ("<child link=\"b\"/>", "", 4, "<joint name=\"j\"> has no <child link=...>"),
            ("type=\"revolute\"", "type=\"wobbly\"", 4, "type=\"wobbly\": not a joint type (revolute,"),
            ("xyz=\"0 0 1\"", "xyz=\"0 1\"", 7, "<origin> xyz=\"0 1\": 2 numbers, expected 3 numbers"),
            (
                "<mass value=\"1\"/>",
                "<mass value=\"one\"/>",
                2,
                "<mass> value=\"one\": `one` is not a number",
            ),
            ("<mass value=\"1\"/>", "", 2, "the <inertial> of <link name=\"a\"> has no <mass value=...>"),
            ("<link name=\"b\">", "<link>", 3, "<link> has no `name` attribute"),
            ("size=\"1 1 1\"", "radius=\"1\"", 3, "<box> has no `size` attribute"),
            (
                "<box size=\"1 1 1\"/>",
                "<cone/>",
                3,
                "<cone> in a <geometry> of <link name=\"b\">: not a shape",
            ),
            (" velocity=\"1\"", "", 8, "<limit> has no `velocity` attribute"),
            ("</robot>", "", 9, "not well-formed XML"),
            ("<robot name=\"r\">", "<robot name=\"r\">&nothing;", 1, "not well-formed XML: unknown entity"),
        ];
        for (from, to, line, expected) in cases {
            let (at, what) = fault(from, to);
            assert!(what.contains(expected), "{to}: {what}\nshould contain {expected}");
            assert_eq!(at, line, "{to}: {what}");
        }
    }
}
