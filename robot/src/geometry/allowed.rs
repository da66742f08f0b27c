//! The pairs of links allowed to touch (an allowed-collision matrix), which no check
//! reports: from an SRDF's `<disable_collisions>`, from the settings file's `[collision]
//! allowed`, or computed as MoveIt's Setup Assistant computes its default (its
//! `computeDefaultCollisions`): adjacent links (neighbours in the tree, a link without
//! shapes passed through), pairs in contact at the default configuration, pairs in contact in
//! at least [`ALWAYS_SHARE`] of random configurations, and pairs never in contact in any.
//!
//! One difference from the Setup Assistant: only the arm's chain joints are sampled. The
//! joints off the chain (a head, the other arm, the fingers) stay at their default values in
//! every run, so pairs that only their motion could bring together are not the runs' concern.

use std::collections::{BTreeMap, HashMap, HashSet};
use std::path::Path;

use super::RobotGeometry;
use crate::chain::Chain;
use crate::chain::{DOF, JointVector};
use crate::error::{Error, Result};
use crate::settings::RobotSettings;

/// Random configurations sampled when nothing gives the pairs (the Setup Assistant's
/// default sampling density).
pub const DEFAULT_SAMPLES: usize = 10_000;

/// Share of the samples in contact above which a pair is "always" in contact (the Setup
/// Assistant's default minimum collision fraction).
pub const ALWAYS_SHARE: f64 = 0.95;

/// Why a pair may touch.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum AllowedReason {
    /// Neighbours in the tree.
    Adjacent,
    /// In contact at the default configuration.
    Default,
    /// In contact in nearly every sample.
    Always,
    /// Never in contact in the samples.
    Never,
    /// Given by the user (an SRDF's or settings file's reason).
    Given(String),
}

impl AllowedReason {
    /// The reason as MoveIt's SRDF writes it.
    pub fn name(&self) -> &str {
        match self {
            Self::Adjacent => "Adjacent",
            Self::Default => "Default",
            Self::Always => "Always",
            Self::Never => "Never",
            Self::Given(s) => s,
        }
    }

    fn parse(s: &str) -> Self {
        match s {
            "Adjacent" => Self::Adjacent,
            "Default" => Self::Default,
            "Always" => Self::Always,
            "Never" => Self::Never,
            other => Self::Given(other.to_owned()),
        }
    }
}

/// The allowed pairs, by link names (each pair once, in name order).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct AllowedPairs {
    pairs: BTreeMap<(String, String), AllowedReason>,
}

fn key(a: &str, b: &str) -> (String, String) {
    if a <= b { (a.to_owned(), b.to_owned()) } else { (b.to_owned(), a.to_owned()) }
}

impl AllowedPairs {
    /// Allows `a`-`b` for `reason` (the first reason given stays).
    pub fn insert(&mut self, a: &str, b: &str, reason: AllowedReason) {
        self.pairs.entry(key(a, b)).or_insert(reason);
    }

    /// Whether `a`-`b` may touch.
    pub fn contains(&self, a: &str, b: &str) -> bool {
        self.pairs.contains_key(&key(a, b))
    }

    /// Every pair with its reason, in name order.
    pub fn iter(&self) -> impl Iterator<Item = (&str, &str, &AllowedReason)> {
        self.pairs.iter().map(|((a, b), r)| (a.as_str(), b.as_str(), r))
    }

    /// Number of pairs.
    pub fn len(&self) -> usize {
        self.pairs.len()
    }

    /// Whether no pair is allowed.
    pub fn is_empty(&self) -> bool {
        self.pairs.is_empty()
    }

    /// How many pairs each reason allows (`12 adjacent, 3 default, ...`).
    pub fn summary(&self) -> String {
        let mut counts: BTreeMap<&str, usize> = BTreeMap::new();
        for r in self.pairs.values() {
            *counts.entry(r.name()).or_default() += 1;
        }
        counts.iter().map(|(r, n)| format!("{n} {}", r.to_lowercase())).collect::<Vec<_>>().join(", ")
    }

    /// The pairs as a settings file's `[collision] allowed` (TOML lines).
    pub fn to_toml(&self) -> String {
        let mut out = String::from("allowed = [\n");
        for (a, b, r) in self.iter() {
            out.push_str(&format!("  {{ links = [{a:?}, {b:?}], reason = {:?} }},\n", r.name()));
        }
        out.push_str("]\n");
        out
    }
}

/// Where a robot's allowed pairs came from (runs.csv's `acm`, the self-contact flag).
#[derive(Clone, Debug, Default, PartialEq)]
pub enum AcmSource {
    /// The SRDF the scenario (or the command line) names.
    Srdf(std::path::PathBuf),
    /// The SRDF found in the robot's description package (`super::srdf::find`).
    PackageSrdf(std::path::PathBuf),
    /// The settings file's `[collision] allowed`.
    Settings(String),
    /// Computed as MoveIt's Setup Assistant does; the package's SRDFs when it has several of
    /// this robot, none named after it (the user's call which).
    Computed {
        /// Random configurations sampled.
        samples: usize,
        /// Their seed.
        seed: u64,
        /// The package's SRDFs of the robot that were not taken.
        several: Vec<std::path::PathBuf>,
    },
    /// None set yet (a geometry built by hand).
    #[default]
    Unset,
}

impl std::fmt::Display for AcmSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Srdf(p) => write!(f, "srdf {}", p.display()),
            Self::PackageSrdf(p) => write!(f, "srdf {} (the package's)", p.display()),
            Self::Settings(from) => write!(f, "settings {from}"),
            Self::Computed { samples, seed, several } if several.is_empty() => {
                write!(f, "computed ({samples} samples, seed {seed})")
            }
            Self::Computed { samples, seed, several } => write!(
                f,
                "computed ({samples} samples, seed {seed}; the package has SRDFs of this robot, {}: name one as [robot] srdf)",
                several.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ")
            ),
            Self::Unset => write!(f, "none"),
        }
    }
}

impl AcmSource {
    /// As [`Display`](std::fmt::Display) writes it, each file named relative to `dir` when it
    /// lies in it (the scenario's folder: the same words whether the harness was given the
    /// scenario by a relative or an absolute path, as a sharded sweep's nodes are).
    pub fn shown_from(&self, dir: &std::path::Path) -> String {
        let rel = |p: &std::path::Path| {
            p.strip_prefix(dir).map_or_else(|_| p.to_owned(), std::path::Path::to_owned)
        };
        match self {
            Self::Srdf(p) => Self::Srdf(rel(p)).to_string(),
            Self::PackageSrdf(p) => Self::PackageSrdf(rel(p)).to_string(),
            Self::Settings(from) => {
                Self::Settings(rel(std::path::Path::new(from)).display().to_string()).to_string()
            }
            Self::Computed { samples, seed, several } => Self::Computed {
                samples: *samples,
                seed: *seed,
                several: several.iter().map(|p| rel(p)).collect(),
            }
            .to_string(),
            Self::Unset => self.to_string(),
        }
    }
}

/// The allowed pairs of `geometry` and where they came from: the SRDF when one is named, the
/// settings file's list when it has one, the SRDF of the URDF's package when it has one of
/// this robot (`super::srdf`), else computed.
///
/// # Errors
/// An unreadable SRDF, or a pair naming a link the URDF does not have.
pub(crate) fn resolve(
    robot: &urdf_rs::Robot,
    (urdf, chain): (&Path, &Chain),
    geometry: &RobotGeometry,
    settings: &RobotSettings,
    srdf: Option<&Path>,
) -> Result<(AllowedPairs, String, AcmSource)> {
    let links: HashSet<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
    let check = |a: &str, b: &str, place: &str| -> Result<()> {
        for l in [a, b] {
            if !links.contains(l) {
                return Err(Error::InvalidInput {
                    what: format!("{place}: link {l:?} is not a link of the URDF"),
                });
            }
        }
        Ok(())
    };
    let from_srdf = |path: &Path| -> Result<AllowedPairs> {
        let text = crate::files::read_text(path, crate::files::TEXT_LIMIT)
            .map_err(|e| Error::Io { path: path.to_owned(), source: e.into_io() })?;
        let pairs = srdf_pairs(&text, &robot.name)
            .map_err(|e| Error::InvalidInput { what: format!("{}: {e}", path.display()) })?;
        let mut out = AllowedPairs::default();
        for (a, b, r) in &pairs {
            check(a, b, &format!("{} <disable_collisions>", path.display()))?;
            out.insert(a, b, AllowedReason::parse(r));
        }
        Ok(out)
    };
    if let Some(path) = srdf {
        let out = from_srdf(path)?;
        let note = format!("allowed pairs: {} from {} ({})", out.len(), path.display(), out.summary());
        return Ok((out, note, AcmSource::Srdf(path.to_owned())));
    }
    if let Some(list) = &settings.collision.allowed {
        let mut out = AllowedPairs::default();
        for e in list {
            check(&e.links[0], &e.links[1], "[collision] allowed")?;
            if e.links[0] == e.links[1] {
                let file =
                    settings.origin.as_ref().map_or_else(String::new, |o| format!("{}: ", o.path.display()));
                return Err(Error::InvalidInput {
                    what: format!("{file}[collision] allowed: a pair of link {:?} with itself", e.links[0]),
                });
            }
            out.insert(&e.links[0], &e.links[1], AllowedReason::parse(&e.reason));
        }
        let from = settings
            .origin
            .as_ref()
            .map_or_else(|| "the settings".to_string(), |o| o.path.display().to_string());
        let note = format!("allowed pairs: {} from {from} ({})", out.len(), out.summary());
        return Ok((out, note, AcmSource::Settings(from)));
    }
    let several = match super::srdf::find(urdf, &robot.name) {
        super::srdf::PackageSrdf::Found(path) => {
            let out = from_srdf(&path)?;
            let note = format!(
                "allowed pairs: {} from {}, the SRDF of the robot's package ({}); name another as [robot] srdf",
                out.len(),
                path.display(),
                out.summary()
            );
            return Ok((out, note, AcmSource::PackageSrdf(path)));
        }
        super::srdf::PackageSrdf::Several(paths) => paths,
        super::srdf::PackageSrdf::None => Vec::new(),
    };
    let samples = settings.collision.samples.unwrap_or(DEFAULT_SAMPLES);
    let seed = settings.collision.seed.unwrap_or(0);
    let out = compute(robot, chain, geometry, samples, seed);
    let acm = AcmSource::Computed { samples, seed, several };
    let note = format!(
        "allowed pairs: {} computed as MoveIt's Setup Assistant does ({}; {acm}); `harness robot --write-settings` keeps them in the settings file",
        out.len(),
        out.summary()
    );
    Ok((out, note, acm))
}

/// `(link1, link2, reason)` of every `<disable_collisions>` of an SRDF.
fn srdf_pairs(text: &str, robot: &str) -> std::result::Result<Vec<(String, String, String)>, String> {
    let doc = roxmltree::Document::parse(text).map_err(|e| format!("not a readable SRDF ({e})"))?;
    // MoveIt refuses an SRDF of another robot than the URDF's: its pairs name another arm.
    let root = doc.root_element();
    if !root.has_tag_name("robot") {
        let line = doc.text_pos_at(root.range().start).row;
        return Err(format!(
            "line {line}: the root element is <{}>, not <robot>: not an SRDF",
            root.tag_name().name()
        ));
    }
    if let Some(name) = root.attribute("name").filter(|n| *n != robot) {
        let line = doc.text_pos_at(root.range().start).row;
        return Err(format!("line {line}: the SRDF is of robot {name:?}, the URDF of {robot:?}"));
    }
    let mut out = Vec::new();
    for n in doc.descendants().filter(|n| n.has_tag_name("disable_collisions")) {
        // Only for a message: finding a line scans the text from its start, which for every
        // pair of a 200,000-pair file took minutes.
        let line = || doc.text_pos_at(n.range().start).row;
        let (Some(a), Some(b)) = (n.attribute("link1"), n.attribute("link2")) else {
            return Err(format!("line {}: <disable_collisions> needs link1 and link2", line()));
        };
        if a == b {
            return Err(format!("line {}: <disable_collisions> pairs link {a:?} with itself", line()));
        }
        out.push((a.to_owned(), b.to_owned(), n.attribute("reason").unwrap_or("Given").to_owned()));
    }
    if out.is_empty() {
        return Err("it has no <disable_collisions>: every pair of links would be checked, adjacent ones included, which touch at their joints (generate the pairs with MoveIt's Setup Assistant, or name no SRDF to have them computed)".into());
    }
    Ok(out)
}

/// SplitMix64 (Steele, Lea and Flood 2014): the samples' generator, written out so that a
/// seed gives the same pairs whatever version of a random crate is built.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The Setup Assistant's default matrix over `samples` random configurations of the chain.
pub fn compute(
    robot: &urdf_rs::Robot,
    chain: &Chain,
    geometry: &RobotGeometry,
    samples: usize,
    seed: u64,
) -> AllowedPairs {
    let mut out = AllowedPairs::default();
    for (a, b) in adjacent(robot, geometry) {
        out.insert(&a, &b, AllowedReason::Adjacent);
    }
    let n = geometry.links.len();
    let candidates = |out: &AllowedPairs| -> Vec<(usize, usize)> {
        let mut v = Vec::new();
        for a in 0..n {
            for b in a + 1..n {
                let (la, lb) = (&geometry.links[a], &geometry.links[b]);
                if (la.moves() || lb.moves()) && !out.contains(&la.name, &lb.name) {
                    v.push((a, b));
                }
            }
        }
        v
    };
    let default_q = JointVector::from_fn(|i, _| {
        let l = &chain.joints[i].limits;
        if l.lower <= 0.0 && 0.0 <= l.upper { 0.0 } else { 0.5 * (l.lower + l.upper) }
    });
    let placed = geometry.place(chain, &default_q);
    for (a, b) in candidates(&out) {
        if geometry.touching(&placed, a, b) {
            out.insert(&geometry.links[a].name, &geometry.links[b].name, AllowedReason::Default);
        }
    }
    let pairs = candidates(&out);
    let mut hits = vec![0usize; pairs.len()];
    let mut rng = SplitMix64(seed);
    let ranges: [(f64, f64); DOF] = std::array::from_fn(|i| chain.joints[i].limits.sampled_range());
    for _ in 0..samples {
        let q = JointVector::from_fn(|i, _| ranges[i].0 + rng.next_unit() * (ranges[i].1 - ranges[i].0));
        let placed = geometry.place(chain, &q);
        for (k, &(a, b)) in pairs.iter().enumerate() {
            if geometry.touching(&placed, a, b) {
                hits[k] += 1;
            }
        }
    }
    for (k, &(a, b)) in pairs.iter().enumerate() {
        let reason = if hits[k] == 0 {
            AllowedReason::Never
        } else if hits[k] as f64 >= ALWAYS_SHARE * samples as f64 {
            AllowedReason::Always
        } else {
            continue;
        };
        out.insert(&geometry.links[a].name, &geometry.links[b].name, reason);
    }
    out
}

/// Pairs of links with shapes that are neighbours in the tree, a link without shapes passed
/// through (its neighbours are each other's).
fn adjacent(robot: &urdf_rs::Robot, geometry: &RobotGeometry) -> Vec<(String, String)> {
    let mut graph: HashMap<&str, Vec<&str>> = HashMap::new();
    for j in &robot.joints {
        graph.entry(j.parent.link.as_str()).or_default().push(j.child.link.as_str());
        graph.entry(j.child.link.as_str()).or_default().push(j.parent.link.as_str());
    }
    let solid: HashSet<&str> = geometry.links.iter().map(|l| l.name.as_str()).collect();
    let mut out = Vec::new();
    for l in &geometry.links {
        let mut seen: HashSet<&str> = HashSet::from([l.name.as_str()]);
        let mut stack: Vec<&str> = vec![l.name.as_str()];
        while let Some(at) = stack.pop() {
            for &next in graph.get(at).into_iter().flatten() {
                if !seen.insert(next) {
                    continue;
                }
                if solid.contains(next) {
                    if l.name.as_str() < next {
                        out.push((l.name.clone(), next.to_owned()));
                    }
                } else {
                    stack.push(next);
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::srdf_pairs;

    /// Issue 53: an SRDF of 200,000 pairs (a generator's duplicates) is read in one pass;
    /// finding each pair's line made it quadratic (more than a minute).
    #[test]
    fn an_srdf_of_many_pairs_is_read_in_one_pass() {
        let pair = "  <disable_collisions link1=\"a\" link2=\"b\" reason=\"Adjacent\"/>\n";
        let text = format!("<robot name=\"r\">\n{}</robot>\n", pair.repeat(200_000));
        let pairs = srdf_pairs(&text, "r").unwrap();
        assert_eq!(pairs.len(), 200_000);
        let bad =
            format!("<robot name=\"r\">\n{}  <disable_collisions link1=\"a\"/>\n</robot>\n", pair.repeat(3));
        assert_eq!(srdf_pairs(&bad, "r").unwrap_err(), "line 5: <disable_collisions> needs link1 and link2");
        let foo = format!("<foo name=\"r\">\n{pair}</foo>\n");
        assert_eq!(
            srdf_pairs(&foo, "r").unwrap_err(),
            "line 1: the root element is <foo>, not <robot>: not an SRDF"
        );
    }

    /// Issue 53: an SRDF of another robot, a link paired with itself, or no pairs at all were
    /// taken as they were; each is refused with its line.
    #[test]
    fn an_srdf_of_another_robot_a_self_pair_or_no_pairs_is_refused() {
        let doc = |name: &str, pairs: &str| {
            format!("<?xml version=\"1.0\"?>\n<robot name=\"{name}\">\n{pairs}</robot>\n")
        };
        let pair = |a: &str, b: &str| {
            format!("  <disable_collisions link1=\"{a}\" link2=\"{b}\" reason=\"Adjacent\"/>\n")
        };
        let good = doc("arm", &pair("l1", "l2"));
        assert_eq!(srdf_pairs(&good, "arm").unwrap(), vec![("l1".into(), "l2".into(), "Adjacent".into())]);
        let e = srdf_pairs(&good, "other").unwrap_err();
        assert!(e.contains("line 2") && e.contains("\"arm\"") && e.contains("\"other\""), "{e}");
        let e =
            srdf_pairs(&doc("arm", &format!("{}{}", pair("l1", "l2"), pair("l3", "l3"))), "arm").unwrap_err();
        assert!(e.contains("line 4") && e.contains("\"l3\" with itself"), "{e}");
        let e = srdf_pairs(&doc("arm", ""), "arm").unwrap_err();
        assert!(e.contains("no <disable_collisions>"), "{e}");
    }
}
