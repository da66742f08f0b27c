//! The checks of a scenario's `[task]` and `[sweep]` when it loads: the circles of every speed
//! and radius scale (each turn inside [`TURN_S`], reachable all along), the teaching points,
//! the pinned start and the plausibility bound, and the sweep's lists. Each error names the
//! file, the line and the key. Does not: build layouts (`super::layouts`) or read the file
//! (`super::Scenario::load`).

use anyhow::{anyhow, bail};
use planner::path::{Path, ToolAxis};

use super::circle;
use super::schema::{PathName, ScenarioFile, TaskSection, ToolAxisName};

/// The shortest and longest turn of the circle a scenario may ask for [s]: a shorter one is
/// over before a drive moves, a longer one fills memory with its series.
pub const TURN_S: (f64, f64) = (0.1, 1.0e5);

/// Most teaching points a task may have.
/// The shortest step period a sweep may ask for [s]: the servo tick.
pub const MIN_STEP_PERIOD_S: f64 = 1e-3;

pub const MAX_TEACHING_POINTS: usize = 10_000;

/// Instants of the circle checked for reach when a scenario loads (besides its teaching
/// points).
pub const REACH_SAMPLES: usize = 48;

/// A configuration reaching each teaching point of the circle, or the first instant
/// (teaching points and [`REACH_SAMPLES`] instants between them) where no branch and no psi
/// within the limits reaches the pose: every method would fail or follow a circle it cannot
/// reach there. Each instant is tried from the previous one's solution first (one Newton
/// solve on arms without the closed form), then on a coarse psi grid on every branch.
fn reach_along(
    model: &planner::Model,
    circle: &Path,
    teaching_points: usize,
) -> Result<Vec<planner::JointVector>, (f64, planner::Error)> {
    let teaching: Vec<f64> =
        circle.teaching_times(teaching_points).into_iter().take(teaching_points).collect();
    let mut at_teaching = Vec::new();
    let duration = circle.duration_s();
    // Each teaching point once, even where it falls on a sample (t = 0 always does).
    let mut times: Vec<(f64, bool)> =
        (0..REACH_SAMPLES).map(|k| (duration * k as f64 / REACH_SAMPLES as f64, false)).collect();
    times.extend(teaching.iter().map(|t| (*t, true)));
    times.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let (lo, hi) = model.limits(model.redundancy_joint()).sampled_range();
    let grid: Vec<f64> = (0..7).map(|k| lo + (hi - lo) * (k as f64 + 0.5) / 7.0).collect();
    let mut last: Option<(planner::Branch, f64, planner::JointVector)> = None;
    for (t, is_teaching) in times {
        let pose = circle.sample(t).pose;
        let tracked = last.and_then(|(b, psi, q)| model.ik_near(&pose, psi, b, &q).ok().map(|q| (b, psi, q)));
        if let Some(found) = tracked {
            last = Some(found);
            if is_teaching {
                at_teaching.push(found.2);
            }
            continue;
        }
        let mut first = None;
        let found = planner::Branch::ALL.iter().find_map(|b| {
            grid.iter().find_map(|psi| match model.ik(&pose, *psi, *b) {
                Ok(q) => Some((*b, *psi, q)),
                Err(e) => {
                    first.get_or_insert(e);
                    None
                }
            })
        });
        match found {
            Some(f) => {
                last = Some(f);
                if is_teaching {
                    at_teaching.push(f.2);
                }
            }
            None => return Err((t, first.expect("every branch was tried"))),
        }
    }
    Ok(at_teaching)
}

/// The paths of `t` (speed major, then radius scale on the circle or acceleration on another
/// path: the order of `super::TaskVariant::path`) and a configuration at each teaching point
/// of the first; `dir` is the scenario's folder.
///
/// # Errors
/// A speed, scale or acceleration out of range, a path outside [`TURN_S`], teaching points
/// outside [2, [`MAX_TEACHING_POINTS`]], a circle that leaves the arm's reach (another path
/// that does is the third value: a warning, its runs failing where it leaves).
pub(super) fn paths(
    t: &TaskSection,
    dir: &std::path::Path,
    model: &planner::Model,
    at: &dyn Fn(&str, &str) -> String,
) -> anyhow::Result<(Vec<Path>, Vec<planner::JointVector>, Option<String>)> {
    let mut circles = Vec::new();
    if let Some(bad) = t.radius_scale.0.iter().find(|s| !(**s > 0.0 && s.is_finite())) {
        bail!("{}: radius scales must be positive, got {bad}", at("task", "radius_scale"));
    }
    let accels = minor_accels(t, at)?;
    // In the order of `TaskVariant::path`: speed major, radius scale or acceleration minor.
    for speed in &t.speed_m_s.0 {
        if !(*speed > 0.0 && speed.is_finite()) {
            bail!("{}: speeds must be positive, got {speed}", at("task", "speed_m_s"));
        }
        let circle = t.path == PathName::Circle;
        let minors: Vec<(f64, Option<f64>)> = if circle {
            t.radius_scale.0.iter().map(|s| (*s, None)).collect()
        } else {
            accels.iter().map(|a| (1.0, *a)).collect()
        };
        for (scale, accel) in minors {
            let c = if circle {
                Path::Circle(circle_of_task(t, *speed, scale, at)?)
            } else {
                let path = super::task_path::path_of(t, dir, *speed, accel, &|key| at("task", key))?;
                Path::Pieces(Box::new(path))
            };
            let d = c.duration_s();
            if !(TURN_S.0..=TURN_S.1).contains(&d) {
                bail!(
                    "{}: at {speed} m/s the {} takes {d:.3e} s; the harness runs paths of {} s to {} s (a shorter one is over before a drive moves, a longer one fills memory with its series)",
                    at("task", "speed_m_s"),
                    if t.path == PathName::Circle { "turn of the circle" } else { "path" },
                    TURN_S.0,
                    TURN_S.1
                );
            }
            circles.push(c);
        }
    }
    for n in &t.teaching_points.0 {
        if !(2..=MAX_TEACHING_POINTS).contains(n) {
            bail!("{}: must be between 2 and {MAX_TEACHING_POINTS}, got {n}", at("task", "teaching_points"));
        }
    }
    let task_path = circles[0].clone();
    // A circle the arm cannot follow is bad input, not a sweep of failed runs and of runs
    // that report how far they got. Another path (a seam from a CAD file) is the user's task
    // as it is: its runs fail where the path leaves the reach, each saying where, and the
    // scenario says so once as a warning.
    let reached = reach_along(model, &task_path, t.teaching_points.0[0]).map_err(|(at_s, e)| {
        // A redundancy joint that does not parameterise the self-motion reaches a pose
        // only at an isolated psi: say so when it is the cause.
        let hint = planner::infer::check_named_redundancy_joint(model)
            .map_or_else(String::new, |w| format!(" (likely because {w})"));
        format!(
            "{}: the {} leaves the arm's reach at {}, with every branch and every psi within the limits: {e}{hint}",
            at("task", if t.path == PathName::Circle { circle::circle_key(t) } else { "path" }),
            if t.path == PathName::Circle { "circle" } else { "path" },
            task_path.place(at_s, t.teaching_points.0[0])
        )
    });
    match reached {
        Ok(configurations) => Ok((circles, configurations, None)),
        Err(why) if t.path == PathName::Circle => Err(anyhow!(why)),
        Err(why) => Ok((circles, Vec::new(), Some(format!("{why}; its runs fail there")))),
    }
}

/// The circle of `t` at `speed` and radius `scale`.
fn circle_of_task(
    t: &TaskSection,
    speed: f64,
    scale: f64,
    at: &dyn Fn(&str, &str) -> String,
) -> anyhow::Result<planner::path::Circle> {
    let axis = match t.tool_axis {
        Some(ToolAxisName::Normal) => ToolAxis::Normal,
        Some(ToolAxisName::Radial) => ToolAxis::Radial,
        Some(other) => bail!(
            "{}: {other:?} is a rule of the other paths; the circle takes \"normal\" or \"radial\"",
            at("task", "tool_axis")
        ),
        None => bail!("{}: missing; the circle takes \"normal\" or \"radial\"", at("task", "tool_axis")),
    };
    super::task_path::check_keys(t, &|key| at("task", key))?;
    circle::circle_of(t, speed, scale, axis, &|key| at("task", key))
}

/// The accelerations of a path other than the circle (`[None]` when none is given), checked.
fn minor_accels(t: &TaskSection, at: &dyn Fn(&str, &str) -> String) -> anyhow::Result<Vec<Option<f64>>> {
    let Some(list) = &t.accel_m_s2 else { return Ok(vec![None]) };
    if let Some(bad) = list.0.iter().find(|a| !(**a > 0.0 && a.is_finite())) {
        bail!("{}: accelerations must be positive, got {bad}", at("task", "accel_m_s2"));
    }
    Ok(list.0.iter().map(|a| Some(*a)).collect())
}

/// The pinned start and the plausibility bound of `t`.
///
/// # Errors
/// A bound that is not a positive length, a pinned psi outside the redundancy joint's limits.
pub(super) fn check_task_keys(
    t: &TaskSection,
    model: &planner::Model,
    at: &dyn Fn(&str, &str) -> String,
) -> anyhow::Result<()> {
    if let Some(e) = t.plausible_error_m
        && !(e.is_finite() && e > 0.0)
    {
        bail!("{}: must be a positive length [m], got {e}", at("task", "plausible_error_m"));
    }
    if let Some(psi) = t.start_psi_rad {
        let j = model.redundancy_joint();
        let l = model.limits(j);
        if !(psi.is_finite() && psi >= l.lower && psi <= l.upper) {
            bail!(
                "{}: {psi} rad is outside the limits [{}, {}] of the redundancy joint {}",
                at("task", "start_psi_rad"),
                l.lower,
                l.upper,
                model.joints()[j].name
            );
        }
    }
    Ok(())
}

/// The `[sweep]` lists: every layout named is `defined`, no list is empty, step periods are
/// positive and no longer than the `shortest` turn (a longer step would plan past the end of
/// the path).
///
/// # Errors
/// The first list that is not so, with its line.
pub(super) fn check_sweep(
    file: &ScenarioFile,
    shortest: f64,
    defined: &dyn Fn(&str) -> bool,
    at: &dyn Fn(&str, &str) -> String,
) -> anyhow::Result<()> {
    for period in file.sweep.iter().flat_map(|s| s.step_periods_s.iter().flatten()) {
        if *period > shortest {
            bail!(
                "{}: step period {period} s is longer than the circle's duration {shortest:.3} s",
                at("sweep", "step_periods_s")
            );
        }
    }
    if let Some(sweep) = &file.sweep {
        for l in sweep.layouts.iter().flatten() {
            if !defined(l) {
                bail!("{}: layout {l:?} is not defined", at("sweep", "layouts"));
            }
        }
        if sweep.step_periods_s.as_ref().is_some_and(Vec::is_empty) {
            bail!("{}: the list is empty; give at least one step period [s]", at("sweep", "step_periods_s"));
        }
        if sweep.methods.as_ref().is_some_and(Vec::is_empty) {
            bail!("{}: the list is empty; give at least one method", at("sweep", "methods"));
        }
        for period in sweep.step_periods_s.iter().flatten() {
            // Below the servo tick a step is no step (1e-9 s asked for 700 GB of cycles).
            if !(*period >= MIN_STEP_PERIOD_S && period.is_finite()) {
                bail!(
                    "{}: step periods must be at least {MIN_STEP_PERIOD_S} s (the servo tick), got {period}",
                    at("sweep", "step_periods_s")
                );
            }
        }
    }
    Ok(())
}

/// The simulator's settings checked before anything runs (a kinematic run steps at the physics
/// step too), and the ticks against the step they run on: a recording or control tick shorter
/// than the physics step would run at the step while runs.csv said otherwise.
///
/// # Errors
/// The key and the values.
pub fn check_steps(file: &ScenarioFile, at: &dyn Fn(&str, &str) -> String) -> anyhow::Result<()> {
    let sims = super::axes::sim_axis_of(&file.sim);
    for (_, params) in &sims {
        if let Err(sim::SimError::InvalidParameter { key, reason }) = params.validate() {
            bail!("{}: {reason}", at("sim", key));
        }
    }
    let coarsest = sims.iter().map(|(_, p)| p.dt_s).fold(0.0, f64::max);
    if let Some(r) = file.sim.record_tick_s
        && !(r >= coarsest && r <= 10.0)
    {
        bail!(
            "{}: must be between the physics step ({coarsest} s) and 10 s, got {r}",
            at("sim", "record_tick_s")
        );
    }
    for (_, settings) in super::axes::method_settings_axis_of(&file.method) {
        let tick = settings.control_tick_s;
        if tick < coarsest {
            bail!(
                "{}: {tick} s is shorter than the physics step ({coarsest} s), which it would run at; give at least that",
                at("method", "control_tick_s")
            );
        }
    }
    Ok(())
}
