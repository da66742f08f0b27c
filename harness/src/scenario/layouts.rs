//! The `[layouts.NAME]` tables of a scenario: fixed obstacles as written, or a generated
//! family (`super::random`, `super::shift`), all built, and every generated member classified
//! (`super::classify`). Does not: decide the keep-out rules (`super::family`).

use std::collections::BTreeMap;

use anyhow::{anyhow, bail};
use planner::methods::{MethodSettings, Task};
use robot::obstacles::{LayoutSpec, Obstacle};
use serde::Deserialize;

use super::classify::{Class, classify};
use super::family::{KeepOut, Locate};
use super::random::RandomFamily;
use super::shift::ShiftFamily;

/// What a `[layouts.NAME]` table holds.
#[derive(Clone, Debug)]
pub enum LayoutEntry {
    /// Obstacles as written.
    Fixed(LayoutSpec),
    /// A random family.
    Random(RandomFamily),
    /// Shifted copies of a fixed layout.
    Shift(ShiftFamily),
}

/// Parses one `[layouts.NAME]` value; mesh files are relative to `dir` (the scenario's folder).
///
/// # Errors
/// Schema errors, with the section and key.
pub fn parse_entry(
    name: &str,
    value: toml::Value,
    dir: &std::path::Path,
    at: &Locate<'_>,
) -> anyhow::Result<LayoutEntry> {
    let table =
        value.as_table().ok_or_else(|| anyhow!("{}: must be a table", at(&format!("layouts.{name}"), "")))?;
    let (random, shift) = (table.contains_key("random"), table.contains_key("shift"));
    if random || shift {
        if table.len() != 1 {
            bail!(
                "{}: a generated layout has only its `random` or `shift` table, not {:?}",
                at(&format!("layouts.{name}"), ""),
                table.keys().collect::<Vec<_>>()
            );
        }
        if random {
            let section = format!("layouts.{name}.random");
            let v = table["random"].clone();
            return RandomFamily::deserialize(v)
                .map(LayoutEntry::Random)
                .map_err(|e| anyhow!("{}: {}", at(&section, key_of(&e.to_string())), e.message_or_self()));
        }
        let section = format!("layouts.{name}.shift");
        let v = table["shift"].clone();
        return ShiftFamily::deserialize(v)
            .map(LayoutEntry::Shift)
            .map_err(|e| anyhow!("{}: {}", at(&section, key_of(&e.to_string())), e.message_or_self()));
    }
    let mut spec = LayoutSpec::deserialize(value).map_err(|e| {
        anyhow!("{}: {}", at(&format!("layouts.{name}"), key_of(&e.to_string())), e.message_or_self())
    })?;
    spec.resolve_files(dir);
    Ok(LayoutEntry::Fixed(spec))
}

/// The key a serde message is about (`unknown field `x``, `missing field `x``), if it names one.
fn key_of(message: &str) -> &str {
    message.split('`').nth(1).unwrap_or("")
}

trait MessageOrSelf {
    fn message_or_self(&self) -> String;
}
impl MessageOrSelf for toml::de::Error {
    fn message_or_self(&self) -> String {
        self.message().trim().replace('\n', " ")
    }
}

/// The layouts of a scenario by name (fixed and generated), the families they belong to, and
/// the class of every generated one.
#[derive(Clone, Debug, Default)]
pub struct Layouts {
    /// Every layout's obstacles.
    pub obstacles: BTreeMap<String, Vec<Obstacle>>,
    /// Every layout's spec (fixed as written, generated as drawn).
    pub specs: BTreeMap<String, LayoutSpec>,
    /// Family name -> member names, in order.
    pub families: BTreeMap<String, Vec<String>>,
    /// Class of every family member.
    pub classes: BTreeMap<String, Class>,
    /// The feasibility map each member was classified on (the first circle and teaching
    /// points, the first settings' safety distance), kept for its runs.
    pub maps: BTreeMap<String, planner::feasibility::FeasibilityMap>,
}

impl Layouts {
    /// The family `layout` belongs to, if it is generated.
    pub fn family_of<'a>(&self, layout: &'a str) -> Option<&'a str> {
        layout.split_once('#').map(|(f, _)| f).filter(|f| self.families.contains_key(*f))
    }
}

/// Builds every layout of a scenario file: fixed ones first (shift families need them), then
/// the families, each member classified (in parallel; the result does not depend on it).
///
/// # Errors
/// Bad obstacles or family specifications, with the file, line and key.
pub fn build(
    entries: &BTreeMap<String, LayoutEntry>,
    keep: &KeepOut<'_>,
    teaching_points: usize,
    start_psi_rad: Option<f64>,
    settings: &MethodSettings,
    at: &Locate<'_>,
) -> anyhow::Result<Layouts> {
    use rayon::prelude::*;
    let mut out = Layouts::default();
    let mut fixed = BTreeMap::new();
    for (name, entry) in entries {
        if let LayoutEntry::Fixed(spec) = entry {
            let built = spec
                .build()
                .map_err(|e| anyhow!("{}: layout {name:?}: {e}", at(&format!("layouts.{name}"), "")))?;
            out.obstacles.insert(name.clone(), built);
            out.specs.insert(name.clone(), spec.clone());
            fixed.insert(name.clone(), spec.clone());
        }
    }
    for (name, entry) in entries {
        if name.contains('#') {
            bail!(
                "{}: layout names may not contain '#' (generated layouts are named NAME#k)",
                at("layouts", name)
            );
        }
        let members = match entry {
            LayoutEntry::Fixed(_) => continue,
            LayoutEntry::Random(family) => {
                let section = format!("layouts.{name}.random");
                let locate = |key: &str| at(&section, key);
                family.validate(&locate)?;
                family.generate(name, keep, &locate)?
            }
            LayoutEntry::Shift(family) => {
                let section = format!("layouts.{name}.shift");
                let locate = |key: &str| at(&section, key);
                family.generate(name, &fixed, &locate)?
            }
        };
        let classes: Vec<(Class, planner::feasibility::FeasibilityMap)> = members
            .par_iter()
            .map(|m| {
                let world = keep.world(&m.obstacles);
                let task = Task {
                    model: keep.model,
                    path: keep.circle,
                    obstacles: &world,
                    teaching_points,
                    start_psi_rad,
                    map: None,
                };
                let options = settings.clearance();
                let map = planner::feasibility::FeasibilityMap::build(
                    &task.problem(),
                    options.safety_distance_m,
                    options.margin_m,
                );
                (classify(&Task { map: Some(&map), ..task }, settings), map)
            })
            .collect();
        out.families.insert(name.clone(), members.iter().map(|m| m.name.clone()).collect());
        for (m, (class, map)) in members.into_iter().zip(classes) {
            out.maps.insert(m.name.clone(), map);
            out.classes.insert(m.name.clone(), class);
            out.specs.insert(m.name.clone(), m.spec);
            out.obstacles.insert(m.name, m.obstacles);
        }
    }
    Ok(out)
}

/// `LayoutSpec` as JSON for `harness layouts`.
pub fn spec_json(spec: &LayoutSpec) -> serde_json::Value {
    serde_json::to_value(spec).unwrap_or_default()
}
