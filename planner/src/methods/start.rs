//! The configuration every method starts from (issue 33, issue 39): chosen on the feasibility
//! map for the whole turn, not at P1 alone. Two rules ([`StartRule`]): by default the start
//! whose psi keeps the largest margin to the edges of its band over the whole turn
//! (`FeasibilityMap::choose_widest_start`); the earlier rule, the start farthest from the joint
//! limits at P1 whose band runs around, on request. A pinned `start_psi_rad` is checked
//! against the map and refused, with where its band ends and which start works, when no band
//! runs from it.

use std::borrow::Cow;

use super::{MethodSettings, Start, Task};
use crate::error::{Error, Result};
use crate::feasibility::FeasibilityMap;
use crate::feasibility::bands::{Band, MapStart};
use crate::ik::Branch;

/// How the start is chosen among the bands of feasible psi that run around the turn (the
/// paper gives the joint angles at the teaching points in its lost Table 4, not a rule:
/// docs/REPRODUCTION.md measures what the choice moves).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum StartRule {
    /// The psi at P1 from which a psi path keeps the largest distance to the edges of its
    /// band (excluded cells, IK family seams) over the whole turn, moving at most one map
    /// sample per instant; among equals, the one whose psi, held, keeps the largest such
    /// distance, then the largest obstacle clearance of the method's model at the teaching
    /// points, then the largest joint-limit margin there.
    #[default]
    Margin,
    /// The rule before issue 39: per branch, the psi farthest from the joint limits at P1,
    /// moved to the nearest clear one, the best by its limit margin at the teaching points
    /// whose band runs around (a start on the edge of an obstacle's band when the obstacle is
    /// near that psi).
    Limits,
}

impl StartRule {
    /// Every rule, in the order of their names.
    pub const ALL: [StartRule; 2] = [StartRule::Margin, StartRule::Limits];

    /// The name in scenario files (`[method] start_rule`).
    pub fn name(self) -> &'static str {
        match self {
            StartRule::Margin => "margin",
            StartRule::Limits => "limits",
        }
    }
}

impl std::fmt::Display for StartRule {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for StartRule {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        StartRule::ALL
            .into_iter()
            .find(|r| r.name() == s)
            .ok_or_else(|| format!("unknown start rule {s:?}; expected one of margin, limits"))
    }
}

/// The map of `task` for `settings`' safety distance: the one the task carries (built once per
/// layout by the caller and shared by every run), or one built here.
pub fn map_of<'a>(task: &Task<'a>, settings: &MethodSettings) -> Cow<'a, FeasibilityMap> {
    match task.map {
        Some(m) if (m.safety_distance_m - settings.safety_distance_m).abs() < 1e-12 => Cow::Borrowed(m),
        _ => {
            let options = settings.clearance();
            Cow::Owned(FeasibilityMap::build(&task.problem(), options.safety_distance_m, options.margin_m))
        }
    }
}

/// The band a run that starts at `start` follows (`None` when the map holds the start's psi
/// infeasible, as a start pinned off the grid can be).
pub fn band_of(map: &FeasibilityMap, model: &crate::model::Model, start: &Start) -> Option<Band> {
    let psi = start.q[model.redundancy_joint()];
    map.band_at(start.branch, psi)
}

/// The smallest joint-limit margin of the exact IK at P1 on `branch` at `psi`, clear of the
/// obstacles (`None` when not).
fn exact_margin(task: &Task<'_>, settings: &MethodSettings, branch: Branch, psi: f64) -> Option<f64> {
    let model = task.model;
    let pose = task.path.sample(0.0).pose;
    let q = model.ik(&pose, psi, branch).ok()?;
    let options = settings.clearance();
    let mut ws = crate::fk::Kinematics::new(model);
    let clear = task.obstacles.is_empty()
        || model.is_clear(
            model.kinematics(&q, &mut ws),
            task.obstacles,
            options.safety_distance_m,
            options.margin_m,
        );
    clear.then(|| model.limit_margin(&q))
}

/// The smallest obstacle clearance [m] (of the method's model; infinite without obstacles)
/// and joint-limit margin [rad] of the exact IK at the teaching points along `band` from
/// `psi0` at P1, psi followed as the methods follow it (held while clear, else from the band's
/// nearest psi there to the nearest clear one, `Model::solve_clear_near`). `None` when a
/// teaching point cannot be reached so.
fn along_band(
    task: &Task<'_>,
    settings: &MethodSettings,
    map: &FeasibilityMap,
    band: &Band,
    psi0: f64,
) -> Option<(f64, f64)> {
    let model = task.model;
    let options = settings.clearance();
    let mut psi = psi0;
    let (mut clearance, mut margin) = (f64::INFINITY, f64::INFINITY);
    let mut near: Option<robot::chain::JointVector> = map.solution_near(band.branch, 0.0, psi0);
    for t in task.path.teaching_times(task.teaching_points.max(2)) {
        let c = clear_on_band(task, &options, map, Some(band), t, psi, band.branch, near.as_ref()).ok()?;
        margin = margin.min(model.limit_margin(&c.q));
        clearance = clearance.min(c.report.min_clearance_m());
        (psi, near) = (c.psi, Some(c.q));
    }
    Some((clearance, margin))
}

/// The start by `settings.start_rule` on `map` (`None` when no band runs around the turn, or,
/// for [`StartRule::Margin`], no psi path of its rate does): the map's sample, solved exactly.
fn by_rule(task: &Task<'_>, settings: &MethodSettings, map: &FeasibilityMap) -> Option<Start> {
    let pose0 = task.path.sample(0.0).pose;
    match settings.start_rule {
        StartRule::Margin => {
            let s =
                map.choose_widest_start(&|band, j| along_band(task, settings, map, band, map.psi_rad[j]))?;
            // The map's own solution there (the numerical IK may land on another family).
            let q = map
                .solution_near(s.branch, 0.0, s.psi_rad)
                .or_else(|| task.model.ik(&pose0, s.psi_rad, s.branch).ok())?;
            Some(Start { q, branch: s.branch })
        }
        StartRule::Limits => limits_rule(task, settings, map),
    }
}

/// [`StartRule::Limits`]: per branch, the psi farthest from the limits at P1, moved to the
/// nearest clear one, and psi chained through the teaching points to the nearest clear psi;
/// the candidates by their smallest limit margin there, best first; the first whose band on
/// the map runs around the turn.
fn limits_rule(task: &Task<'_>, settings: &MethodSettings, map: &FeasibilityMap) -> Option<Start> {
    let model = task.model;
    let pose0 = task.path.sample(0.0).pose;
    let options = settings.clearance();
    let mut candidates: Vec<(f64, Start)> = Vec::new();
    for branch in Branch::ALL {
        let Ok(far) = model.ik_best_psi(&pose0, branch, crate::redundancy::PsiSearch::default()) else {
            continue;
        };
        let Ok(c) = model.solve_clear(&pose0, far.psi, branch, task.obstacles, &options) else { continue };
        let Some(m) = chained_margin(task, settings, branch, &c) else { continue };
        candidates.push((m, Start { q: c.q, branch }));
    }
    candidates.sort_by(|a, b| b.0.total_cmp(&a.0));
    let r = model.redundancy_joint();
    candidates
        .into_iter()
        .map(|(_, s)| s)
        .find(|s| map.band_at(s.branch, s.q[r]).is_some_and(|band| map.runs_around(&band)))
}

/// The map's own choice when the rule finds none: among every psi sample at P1 whose band
/// runs around, the one with the largest limit margin along the teaching points.
fn fallback(task: &Task<'_>, settings: &MethodSettings, map: &FeasibilityMap) -> Option<MapStart> {
    map.choose_start(&|band, j| along_band(task, settings, map, band, map.psi_rad[j]).map(|(_, m)| m))
}

/// The start configuration: by `settings.start_rule` ([`StartRule`]) among the starts whose band
/// on the map runs around the whole turn; when the rule finds none, the map's own choice
/// (every psi sample at P1 whose band runs around, rated by its limit margin at the teaching
/// points), refined by golden-section search on the exact margin at P1 within one psi step. A
/// pinned `start_psi_rad` must be clear as it is and have a band that runs around.
///
/// # Errors
/// [`Error::Infeasible`] when no band runs around the turn (with where the longest closes and
/// why), or when the pinned psi's does not (with where it ends and a start that works).
pub fn initial_configuration(task: &Task<'_>, settings: &MethodSettings) -> Result<Start> {
    let map = map_of(task, settings);
    if let Some(psi) = task.start_psi_rad {
        return pinned(task, settings, &map, psi);
    }
    if let Some(start) = by_rule(task, settings, &map) {
        return Ok(start);
    }
    let Some(start) = fallback(task, settings, &map) else {
        return Err(Error::Infeasible { reason: map.verdict(None).reason() });
    };
    refined(task, settings, &map, &start)
}

/// The start at a pinned psi: the branch whose band from it runs around with the largest
/// limit margin at the teaching points, or the error that says where its band closes and
/// which start works.
fn pinned(task: &Task<'_>, settings: &MethodSettings, map: &FeasibilityMap, psi: f64) -> Result<Start> {
    let pose0 = task.path.sample(0.0).pose;
    let mut best: Option<(f64, Start)> = None;
    let mut ends = Vec::new();
    for branch in Branch::ALL {
        if exact_margin(task, settings, branch, psi).is_none() {
            continue;
        }
        let Some(band) = map.band_at(branch, psi) else { continue };
        if !map.runs_around(&band) {
            ends.push(map.why_it_ends(&band).1);
            continue;
        }
        let Some((_, m)) = along_band(task, settings, map, &band, psi) else { continue };
        let q = task.model.ik(&pose0, psi, branch)?;
        if best.as_ref().is_none_or(|(bm, _)| m > *bm) {
            best = Some((m, Start { q, branch }));
        }
    }
    best.map(|(_, s)| s).ok_or_else(|| {
        let r = task.model.redundancy_joint();
        let works = Task { start_psi_rad: None, ..*task };
        let instead = by_rule(&works, settings, map)
            .map(|s| (s.q[r], s.branch))
            .or_else(|| fallback(task, settings, map).map(|s| (s.psi_rad, s.branch)))
            .map_or_else(
                || "no start runs around the turn on this layout".to_string(),
                |(psi, branch)| format!("a start that works: psi = {psi:.3} rad on branch {branch}"),
            );
        let why = if ends.is_empty() {
            "the arm at P1 is not clear of the obstacles or inside its limits at that psi on any branch"
                .to_string()
        } else {
            format!("its band closes {}", ends.join("; on another branch, "))
        };
        Error::Infeasible { reason: format!("start_psi_rad = {psi} rad: {why}; {instead}") }
    })
}

/// `start` refined within one psi step, inside its band's interval at P1, by golden-section
/// search on the exact limit margin at P1.
fn refined(
    task: &Task<'_>,
    settings: &MethodSettings,
    map: &FeasibilityMap,
    start: &MapStart,
) -> Result<Start> {
    let pose0 = task.path.sample(0.0).pose;
    let step = map.psi_rad[1] - map.psi_rad[0];
    let (lo_grid, hi_grid) = interval_around(map, &start.band, start.psi_rad);
    let (mut a, mut b) = ((start.psi_rad - step).max(lo_grid), (start.psi_rad + step).min(hi_grid));
    let score = |psi: f64| exact_margin(task, settings, start.branch, psi).unwrap_or(f64::NEG_INFINITY);
    let (mut best_psi, mut best_m) = (start.psi_rad, score(start.psi_rad));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..30 {
        let (x1, x2) = (b - g * (b - a), a + g * (b - a));
        let (m1, m2) = (score(x1), score(x2));
        for (x, m) in [(x1, m1), (x2, m2)] {
            if m > best_m {
                (best_psi, best_m) = (x, m);
            }
        }
        if m1 >= m2 { b = x2 } else { a = x1 }
    }
    let q = task.model.ik(&pose0, best_psi, start.branch)?;
    Ok(Start { q, branch: start.branch })
}

/// The psi nearest to `psi_prev` at `pose` (instant `t`) clear of the obstacles and inside the
/// limits, on `band`: the exact search from `psi_prev` (`Model::solve_clear_near`) when what
/// it finds lies on the band, else the search from the band's nearest psi at `t` (a jump the
/// other way, towards where the band continues).
///
/// # Errors
/// As `Model::solve_clear_near`.
#[allow(clippy::too_many_arguments)] // the search's inputs, as solve_clear_near's plus the band
pub fn clear_on_band(
    task: &Task<'_>,
    options: &crate::clearance::ClearanceOptions,
    map: &FeasibilityMap,
    band: Option<&Band>,
    t: f64,
    psi_prev: f64,
    branch: Branch,
    near: Option<&robot::chain::JointVector>,
) -> Result<crate::clearance::Cleared> {
    let model = task.model;
    let pose = task.path.sample(t).pose;
    let nearest = model.solve_clear_near(&pose, psi_prev, branch, task.obstacles, options, near);
    let Some(band) = band else { return nearest };
    if let Ok(c) = &nearest
        && map.on_band(band, t, c.psi)
    {
        return nearest;
    }
    match map.follow(band, t, psi_prev) {
        Some(hint) => {
            // Seeded with the map's solution there: the numerical IK's continuation along psi
            // from `near` cannot cross the gap the band goes round.
            let seed = map.solution_near(branch, t, hint);
            model.solve_clear_near(&pose, hint, branch, task.obstacles, options, seed.as_ref().or(near))
        }
        None => nearest,
    }
}

/// The smallest joint-limit margin along the teaching points from the clear start `c` on
/// `branch`, psi chained to the nearest clear one at each (the rule before the map), or
/// `None` when a teaching point has none.
fn chained_margin(
    task: &Task<'_>,
    settings: &MethodSettings,
    branch: Branch,
    c: &crate::clearance::Cleared,
) -> Option<f64> {
    let model = task.model;
    let options = settings.clearance();
    let (mut psi, mut near, mut margin) = (c.psi, c.q, model.limit_margin(&c.q));
    let times = task.path.teaching_times(task.teaching_points);
    for t in times.iter().take(task.teaching_points).skip(1) {
        let pose = task.path.sample(*t).pose;
        let next = model.solve_clear_near(&pose, psi, branch, task.obstacles, &options, Some(&near)).ok()?;
        margin = margin.min(model.limit_margin(&next.q));
        (psi, near) = (next.psi, next.q);
    }
    Some(margin)
}

/// The psi range of the band's interval at P1 that holds `psi` [rad].
fn interval_around(map: &FeasibilityMap, band: &Band, psi: f64) -> (f64, f64) {
    let row = &band.reach[0];
    let j = map.psi_index(psi);
    let (mut lo, mut hi) = (j, j);
    while lo > 0 && row[lo - 1] {
        lo -= 1;
    }
    while hi + 1 < row.len() && row[hi + 1] {
        hi += 1;
    }
    (map.psi_rad[lo], map.psi_rad[hi])
}

/// The class of the layout of `task` from its map and the start the methods take (a pinned
/// `start_psi_rad` included): free, blocking from where and why, or infeasible with the
/// proof (`crate::feasibility::bands::FeasibilityMap::verdict`).
pub fn verdict(task: &Task<'_>, settings: &MethodSettings) -> crate::feasibility::bands::Verdict {
    use crate::feasibility::bands::Verdict;
    let map = map_of(task, settings);
    let with_map = Task { map: Some(&map), ..*task };
    match initial_configuration(&with_map, settings) {
        Err(e) => {
            let at_s = match map.verdict(None) {
                Verdict::Infeasible { at_s, .. } => at_s,
                _ => 0.0,
            };
            let reason = match e {
                Error::Infeasible { reason } => reason,
                other => other.to_string(),
            };
            Verdict::Infeasible { at_s, reason }
        }
        Ok(start) => {
            // The start psi held, checked exactly at the map's instants (the map's samples lie
            // up to half a step away from it).
            let psi = start.q[task.model.redundancy_joint()];
            let options = settings.clearance();
            let mut ws = crate::fk::Kinematics::new(task.model);
            let mut seed = Some(start.q);
            let mut check = |t: f64, seed: Option<&robot::chain::JointVector>| {
                let pose = task.path.sample(t).pose;
                crate::feasibility::evaluate(
                    &task.problem(),
                    &pose,
                    psi,
                    start.branch,
                    &seed.into_iter().collect::<Vec<_>>(),
                    options.safety_distance_m,
                    options.margin_m,
                    &mut ws,
                )
            };
            let mut previous = (0.0, start.q);
            for &t in &map.times_s {
                let (cell, q) = check(t, seed.as_ref());
                if cell != crate::feasibility::Cell::Feasible {
                    // The first blocked instant to a millisecond, between the last clear one
                    // and this (the map's instants are a few tenths of a second apart).
                    let (mut a, mut b, mut cause) = (previous.0, t, cell);
                    let mut seed_a = previous.1;
                    while b - a > 1e-3 && t > 0.0 {
                        let mid = 0.5 * (a + b);
                        match check(mid, Some(&seed_a)) {
                            (crate::feasibility::Cell::Feasible, Some(q)) => (a, seed_a) = (mid, q),
                            (c, _) => (b, cause) = (mid, c),
                        }
                    }
                    return Verdict::Blocking { first_blocked_s: b, cause: cause.describe(&map) };
                }
                seed = q;
                if let Some(q) = q {
                    previous = (t, q);
                }
            }
            Verdict::Free
        }
    }
}
