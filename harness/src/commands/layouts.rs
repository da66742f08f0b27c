//! `harness layouts SCENARIO`: every layout of a scenario, fixed and generated, each with its
//! class (free, blocking from where, infeasible and why) and the start configuration the
//! methods would take (its psi and branch), without running anything.

use std::path::Path;

use serde_json::{Value, json};

use crate::scenario::Scenario;
use crate::scenario::classify::{Class, classify};

/// The start configuration every method takes on `task` (`planner::methods::initial_configuration`:
/// per branch, IK at the teaching points clear of the obstacles with psi chained from the psi
/// farthest from the limits at P1; the branch with the largest limit margin wins): its psi,
/// branch and joint values, or why there is none.
fn start_of(
    sc: &Scenario,
    task: &planner::methods::Task<'_>,
    settings: &planner::methods::MethodSettings,
) -> Value {
    match planner::methods::initial_configuration(task, settings) {
        Ok(start) => {
            let mut v = super::fk::configuration(&sc.model, &start.q);
            // A start next to a branch boundary (a wrist or elbow at its singular value): the
            // branch the IK names is not determined by q there, and a method that holds one
            // branch may jump (its runs are flagged `branch N`). Said before anything runs.
            if v["branch"].is_null() {
                v["warning"] = json!(format!(
                    "the start lies on a boundary between IK branches ({} by the IK, undetermined from q): runs may change branch; a tool_roll_rad, another normal or start_psi_rad moves it",
                    start.branch
                ));
            }
            // The branch the methods hold is the IK's.
            v["branch"] = json!(start.branch.to_string());
            v
        }
        Err(e) => json!({ "error": e.to_string() }),
    }
}

/// What the feasibility map of a layout is: its grid (the branches are built as the start
/// needs them, so that this costs what a run's map costs).
fn map_json(map: &planner::feasibility::FeasibilityMap) -> Value {
    json!({
        "instants": map.times_s.len(),
        "psi_samples": map.psi_rad.len(),
        "psi_step_rad": map.psi_rad[1] - map.psi_rad[0],
    })
}

/// The layouts of the scenario at `path`: fixed ones, and per family its class counts and
/// every member with its class (and reason) and its obstacles as drawn.
///
/// # Errors
/// A scenario that does not load.
pub fn layouts(path: &Path, plot: Option<&Path>) -> anyhow::Result<Value> {
    layouts_of(&Scenario::load(path)?, plot)
}

/// [`layouts`] of a loaded scenario (the Python package's `describe_layouts`, whose scenario
/// may be no file).
///
/// # Errors
/// A layout whose map cannot be built, an unwritable plot folder.
pub fn layouts_of(sc: &Scenario, plot: Option<&Path>) -> anyhow::Result<Value> {
    let settings = sc.method_settings_axis().first().map(|(_, s)| *s).unwrap_or_default();
    if let Some(dir) = plot {
        std::fs::create_dir_all(dir).map_err(|e| anyhow::anyhow!("cannot create {}: {e}", dir.display()))?;
    }
    let fixed: Vec<Value> = sc
        .layouts
        .keys()
        .filter(|l| sc.family_of(l).is_none())
        .map(|l| {
            let map = sc.feasibility(l, &sc.first_task(), &settings)?;
            let task = planner::methods::Task { map: Some(&map), ..sc.task(l)? };
            let class = classify(&task, &settings);
            if let Some(dir) = plot {
                crate::report::psi_map_figure::write_psi_map(
                    &dir.join(format!("{}_psi_map", crate::report::style::safe(l))),
                    true,
                    &format!("{}, layout {l}", sc.name),
                    &task,
                    &settings,
                    &[],
                )?;
            }
            let blocked_at = match &class {
                Class::Blocking { first_blocked_s, .. } => {
                    Some(task.path.place(*first_blocked_s, task.teaching_points))
                }
                _ => None,
            };
            Ok(json!({
                "name": l,
                "classification": class,
                "first_blocked_at": blocked_at,
                "start": start_of(sc, &task, &settings),
                "map": map_json(&map),
                "obstacles": sc.layout_specs.get(l),
            }))
        })
        .collect::<anyhow::Result<_>>()?;
    let families: Vec<Value> = sc
        .families
        .iter()
        .map(|(name, members)| {
            let count = |class: &str| {
                members.iter().filter(|m| sc.classes.get(*m).is_some_and(|c| c.name() == class)).count()
            };
            json!({
                "family": name,
                "layouts": members.len(),
                "free": count("free"),
                "blocking": count("blocking"),
                "infeasible": count("infeasible"),
                "members": members.iter().map(|m| json!({
                    "name": m,
                    "classification": sc.classes.get(m),
                    "start": sc.task(m).ok().map(|task| start_of(sc, &task, &settings)),
                    "obstacles": sc.layout_specs.get(m),
                })).collect::<Vec<_>>(),
            })
        })
        .collect();
    Ok(json!({ "scenario": sc.name, "robot": sc.model.name(), "fixed": fixed, "families": families }))
}
