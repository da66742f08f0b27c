//! The robot's SRDF where its description package keeps one: the pairs of links its authors
//! allowed to touch (MoveIt's Setup Assistant writes them), found without the user naming the
//! file. A package keeps it in `srdf/` or `config/` (example-robot-data, most `*_description`
//! packages), or in a sibling `*_moveit_config/config/`; the URDF's package is the nearest
//! folder above it with a `package.xml`, else the URDF's folder's parent (`pkg/urdf/robot.urdf`
//! and `pkg/robots/robot.urdf`).

use std::path::{Path, PathBuf};

/// What the search found.
#[derive(Clone, Debug, PartialEq)]
pub enum PackageSrdf {
    /// No SRDF of this robot with allowed pairs.
    None,
    /// One, or the one among several named after the URDF or the robot.
    Found(PathBuf),
    /// Several, none of them named after the URDF or the robot: which to use is the user's
    /// call (`[robot] srdf`).
    Several(Vec<PathBuf>),
}

/// The folder the URDF at `urdf` belongs to (see the module doc).
fn package_of(urdf: &Path) -> Option<PathBuf> {
    let dir = urdf.parent()?;
    let mut at = Some(dir);
    for _ in 0..3 {
        let Some(d) = at else { break };
        if d.join("package.xml").is_file() {
            return Some(d.to_path_buf());
        }
        at = d.parent();
    }
    dir.parent().map(Path::to_path_buf).filter(|p| !p.as_os_str().is_empty())
}

/// The folders an SRDF of the package at `pkg` may be in, and the URDF's own.
fn folders(urdf: &Path, pkg: Option<&Path>) -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = urdf.parent().map(Path::to_path_buf).into_iter().collect();
    if let Some(pkg) = pkg {
        out.push(pkg.join("srdf"));
        out.push(pkg.join("config"));
        if let Some(parent) = pkg.parent()
            && let Ok(entries) = std::fs::read_dir(parent)
        {
            let mut moveit: Vec<PathBuf> = entries
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| {
                    p.file_name().and_then(|n| n.to_str()).is_some_and(|n| n.ends_with("_moveit_config"))
                })
                .map(|p| p.join("config"))
                .collect();
            moveit.sort();
            out.extend(moveit);
        }
    }
    out
}

/// Whether the SRDF at `path` is of `robot` (its `<robot name>`) and allows some pair. Files
/// larger than 16 MB are not read (no SRDF is).
fn of_robot(path: &Path, robot: &str) -> bool {
    let Ok(text) = crate::files::read_text(path, 16 << 20) else { return false };
    let Ok(doc) = roxmltree::Document::parse(&text) else { return false };
    let root = doc.root_element();
    root.has_tag_name("robot")
        && root.attribute("name") == Some(robot)
        && doc.descendants().any(|n| n.has_tag_name("disable_collisions"))
}

/// The SRDF of the robot `robot` (its URDF name) in the package of the URDF at `urdf`.
pub fn find(urdf: &Path, robot: &str) -> PackageSrdf {
    let pkg = package_of(urdf);
    let mut found: Vec<PathBuf> = Vec::new();
    for folder in folders(urdf, pkg.as_deref()) {
        let Ok(entries) = std::fs::read_dir(&folder) else { continue };
        let mut here: Vec<PathBuf> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.extension().and_then(|e| e.to_str()).is_some_and(|e| e.eq_ignore_ascii_case("srdf"))
            })
            .filter(|p| of_robot(p, robot))
            .collect();
        here.sort();
        for p in here {
            if !found.contains(&p) {
                found.push(p);
            }
        }
    }
    let stem = |p: &Path| p.file_stem().and_then(|s| s.to_str()).map(str::to_owned);
    let urdf_stem = stem(urdf);
    match found.len() {
        0 => PackageSrdf::None,
        1 => PackageSrdf::Found(found.remove(0)),
        _ => {
            let named = |name: Option<&str>| found.iter().find(|p| stem(p).as_deref() == name).cloned();
            match named(urdf_stem.as_deref()).or_else(|| named(Some(robot))) {
                Some(p) => PackageSrdf::Found(p),
                None => PackageSrdf::Several(found),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn srdf(robot: &str, pairs: usize) -> String {
        let mut text = format!("<?xml version=\"1.0\"?>\n<robot name=\"{robot}\">\n");
        for k in 0..pairs {
            text.push_str(&format!(
                "  <disable_collisions link1=\"a{k}\" link2=\"b{k}\" reason=\"Never\"/>\n"
            ));
        }
        text + "</robot>\n"
    }

    #[test]
    fn a_package_srdf_is_found_beside_the_urdf_in_srdf_config_or_a_moveit_config() {
        let root = std::env::temp_dir().join(format!("srdf-find-{}", std::process::id()));
        let pkg = root.join("arm_description");
        std::fs::create_dir_all(pkg.join("urdf")).unwrap();
        std::fs::create_dir_all(pkg.join("srdf")).unwrap();
        let urdf = pkg.join("urdf/arm.urdf");
        std::fs::write(&urdf, "<robot name=\"arm\"/>").unwrap();
        assert_eq!(find(&urdf, "arm"), PackageSrdf::None);
        // Another robot's, and one without pairs, are not this robot's.
        std::fs::write(pkg.join("srdf/other.srdf"), srdf("other", 3)).unwrap();
        std::fs::write(pkg.join("srdf/empty.srdf"), srdf("arm", 0)).unwrap();
        assert_eq!(find(&urdf, "arm"), PackageSrdf::None);
        std::fs::write(pkg.join("srdf/arm_manipulation.srdf"), srdf("arm", 2)).unwrap();
        assert_eq!(find(&urdf, "arm"), PackageSrdf::Found(pkg.join("srdf/arm_manipulation.srdf")));
        // Two of this robot's: the one named after the URDF.
        let moveit = root.join("arm_moveit_config/config");
        std::fs::create_dir_all(&moveit).unwrap();
        std::fs::write(moveit.join("arm.srdf"), srdf("arm", 5)).unwrap();
        assert_eq!(find(&urdf, "arm"), PackageSrdf::Found(moveit.join("arm.srdf")));
        // Two named after neither: the user's call.
        std::fs::rename(moveit.join("arm.srdf"), moveit.join("arm_full.srdf")).unwrap();
        assert_eq!(
            find(&urdf, "arm"),
            PackageSrdf::Several(vec![pkg.join("srdf/arm_manipulation.srdf"), moveit.join("arm_full.srdf")])
        );
        std::fs::remove_dir_all(&root).ok();
    }
}
