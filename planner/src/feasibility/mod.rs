//! The (t, psi) feasibility map of a task and a layout (issue 33): at instants along the
//! circle and redundancy values psi on a grid, per IK branch, whether the arm reaches the
//! path's pose there with every joint inside its limits by [`LIMIT_MARGIN_RAD`] and every link
//! clear of every obstacle by the safety distance (the planner's own obstacle check: in-plane
//! for the paper's planes, 3D capsules otherwise), and for each excluded cell its cause (which
//! joint's limit, which obstacle, no IK). The field's tool for joint limits under one
//! redundancy parameter is this set of feasible psi per instant (Shimizu et al., IEEE T-RO
//! 2008, analytic intervals for S-R-S arms; for arms without a closed form, the same set
//! sampled, which is what this map does for every arm).
//!
//! Sampling: the instants are every teaching point and a uniform grid between them fine enough
//! that the tool moves at most [`MAX_ARC_STEP_M`] between two (2.5 mm with the closed-form
//! IK, 5 mm with the numerical one, whose cells cost ten times more; at least [`MIN_TIMES`] in
//! a turn); psi is sampled every [`PSI_STEP_RAD`] (5 or 7.5 degrees) over the redundancy
//! joint's whole range (`JointLimits::sampled_range`: past +-pi where the joint allows it, one
//! turn for a continuous joint). What it can miss: a feasible or blocked region narrower than one psi step, or
//! one that opens and closes between two instants; a band is taken as continuous across two
//! instants when its intervals share a psi sample. The methods refine what they take from the
//! map with the exact check at the instant they need (`Model::solve_clear_near`).
//!
//! The bands, the start chosen for the whole turn and the proofs of the classes are in
//! [`bands`].

pub mod bands;

use crate::error::Error;
use crate::fk::Kinematics;
use crate::ik::Branch;
use crate::model::Model;
use crate::path::Path;
use crate::redundancy::Start;
use robot::chain::JointVector;
use robot::obstacles::Obstacle;

/// Margin the map keeps from every joint limit [rad]: a cell closer than this to a limit is
/// excluded for that limit (the metrics count a joint within 1e-6 rad of a limit as at it).
pub const LIMIT_MARGIN_RAD: f64 = 0.01;

/// Largest tool travel between two instants of the map [m], with the closed-form IK (a cell
/// costs about a microsecond) and with the numerical IK (ten to twenty).
pub const MAX_ARC_STEP_M: [f64; 2] = [0.004, 0.005];

/// Fewest instants in one turn.
pub const MIN_TIMES: usize = 64;

/// Step of the psi grid [rad]: 5 degrees with the closed-form IK, 7.5 with the numerical IK.
pub const PSI_STEP_RAD: [f64; 2] = [5.0 * std::f64::consts::PI / 180.0, 7.5 * std::f64::consts::PI / 180.0];

/// What excludes a cell, or that it is feasible.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Cell {
    /// IK inside the limits and clear of every obstacle.
    Feasible,
    /// Not evaluated: no band from P1 reaches it on this branch ([`FeasibilityMap::build`]
    /// evaluates only what a band can reach; [`FeasibilityMap::build_full`] every cell).
    Unknown,
    /// The branch has no IK for the pose at this psi (out of reach, singular).
    NoIk,
    /// Joint `i` (chain index) is outside its limits or within [`LIMIT_MARGIN_RAD`] of one.
    Limit(u8),
    /// Obstacle `i` (index into the task's obstacles, the robot's body links among them) is
    /// within the safety distance.
    Obstacle(u16),
    /// The arm's own links of checked pair `i` (`crate::links::SelfCheck::pairs`) are nearer
    /// each other than the margin a clear psi keeps (`ClearanceOptions::margin_m`, 1 mm).
    SelfContact(u16),
}

/// What a map is of: the robot, the circle, the obstacles and the teaching points (the
/// methods' `Task` gives them, `crate::methods::Task::problem`).
#[derive(Clone, Copy, Debug)]
pub struct Problem<'a> {
    /// The robot.
    pub model: &'a Model,
    /// The circle.
    pub path: &'a Path,
    /// The obstacles.
    pub obstacles: &'a [Obstacle],
    /// Teaching points (for places in messages).
    pub teaching_points: usize,
}

/// Largest change of any joint between two neighbouring cells taken as one IK solution family
/// without a closer look [rad]. A larger change is bisected (up to [`FAMILY_BISECTIONS`]
/// times, solving at the midpoint from the nearer side): a family that moves fast but
/// continuously splits into small steps, a seam between two families keeps its jump in one.
pub const FAMILY_STEP_RAD: f64 = 0.25;

/// Bisections of a neighbouring pair of cells with a large joint change ([`FAMILY_STEP_RAD`]):
/// four, so a family may move up to 16 x 0.25 = 4 rad between two cells.
pub const FAMILY_BISECTIONS: usize = 4;

/// The map of one branch: `cells[k * psi.len() + j]` at instant `k`, psi sample `j`.
#[derive(Clone, Debug, PartialEq)]
pub struct BranchMap {
    /// The branch.
    pub branch: Branch,
    /// Row-major cells (instant, psi).
    pub cells: Vec<Cell>,
    /// The IK solution of each evaluated cell that has one (a seed for the numerical IK where
    /// a method needs to land on the band: continuation cannot cross a gap in psi).
    pub solutions: Vec<Option<JointVector>>,
    /// `psi_joined[k * psi.len() + j]`: cells (k, j) and (k, j + 1) are feasible and their
    /// solutions one continuous family (a branch label can hold several: the numerical IK's
    /// sign pattern, a joint wider than a turn that wraps). A band never crosses a seam.
    pub psi_joined: Vec<bool>,
    /// `time_joined[k * psi.len() + j]`: cells (k, j) and (k + 1, j), likewise.
    pub time_joined: Vec<bool>,
}

/// What a map evaluates cells of: its own copies, so that a map outlives the task it was made
/// for and builds a branch the first time one is asked for.
#[derive(Clone, Debug)]
struct Context {
    model: Model,
    path: Path,
    obstacles: Vec<Obstacle>,
    teaching_points: usize,
    margin_m: f64,
    full: bool,
}

/// The feasibility map of a task (robot, circle, obstacles) for the methods' safety distance.
/// A branch's cells are computed the first time they are asked for (most runs need one or
/// two of the eight), the same whoever asks first.
#[derive(Clone, Debug)]
pub struct FeasibilityMap {
    /// Instants [s], increasing, the first 0 and the last the turn's end.
    pub times_s: Vec<f64>,
    /// Psi samples [rad], increasing.
    pub psi_rad: Vec<f64>,
    /// Names of the joints and of the obstacles, for the causes.
    pub joint_names: Vec<String>,
    /// Obstacle names.
    pub obstacle_names: Vec<String>,
    /// How messages name each obstacle: `obstacle 'frame'`, `body link 'base_link'`.
    pub obstacle_labels: Vec<String>,
    /// The safety distance the map was built for [m].
    pub safety_distance_m: f64,
    /// Teaching points of the task (for places in messages).
    pub teaching_points: usize,
    /// Duration of the turn [s].
    pub duration_s: f64,
    context: Context,
    /// Per branch ([`Branch::index`]): its map, `Err(causes at P1)` when nothing is feasible
    /// there on it.
    maps: [std::sync::OnceLock<std::result::Result<BranchMap, Vec<Cell>>>; 8],
}

impl Cell {
    /// What excludes a psi, as a verb phrase (`leaves cp7_joint3's limit`, `comes within the
    /// safety distance of obstacle 'pillar'`, `has no IK`), for the proofs of infeasibility.
    pub fn as_verb(self, map: &FeasibilityMap) -> String {
        match self {
            Cell::Feasible => "is feasible".into(),
            Cell::Unknown => "is not reached from P1".into(),
            Cell::NoIk => "has no IK".into(),
            Cell::Limit(i) => format!("leaves {}'s limit", map.joint_names[i as usize]),
            Cell::Obstacle(i) => {
                format!("comes within the safety distance of {}", map.obstacle_labels[i as usize])
            }
            Cell::SelfContact(i) => {
                format!("brings the arm's own links {} into contact", map.self_pair_name(i))
            }
        }
    }

    /// Why a cell is excluded, in words (`cp7_joint3's limit`, `box 'pillar'`, `no IK`).
    pub fn describe(self, map: &FeasibilityMap) -> String {
        match self {
            Cell::Feasible => "feasible".into(),
            Cell::Unknown => "not reached from P1".into(),
            Cell::NoIk => "no IK".into(),
            Cell::Limit(i) => format!("{}'s limit", map.joint_names[i as usize]),
            Cell::Obstacle(i) => format!("the safety distance of {}", map.obstacle_labels[i as usize]),
            Cell::SelfContact(i) => format!("the contact of {}", map.self_pair_name(i)),
        }
    }
}

impl FeasibilityMap {
    /// The map of `task` with the methods' `safety_distance_m` and `margin_m` (the signed
    /// clearance a clear psi must keep, `ClearanceOptions::margin_m`). Per branch, when first
    /// asked for: every psi at P1, and after it only the cells a band from P1 can reach and
    /// their neighbours (the others are [`Cell::Unknown`]: no method can get there on it).
    pub fn build(task: &Problem<'_>, safety_distance_m: f64, margin_m: f64) -> Self {
        Self::build_with(task, safety_distance_m, margin_m, false)
    }

    /// [`FeasibilityMap::build`] with every cell evaluated (for pictures and checks).
    pub fn build_full(task: &Problem<'_>, safety_distance_m: f64, margin_m: f64) -> Self {
        Self::build_with(task, safety_distance_m, margin_m, true)
    }

    fn build_with(task: &Problem<'_>, safety_distance_m: f64, margin_m: f64, full: bool) -> Self {
        let model = task.model;
        let duration_s = task.path.duration_s();
        let kind = usize::from(model.ik_kind() == crate::model::IkKind::Numerical);
        let times_s = task.path.map_instants(task.teaching_points, MAX_ARC_STEP_M[kind], MIN_TIMES);
        let (lo, hi) = model.limits(model.redundancy_joint()).sampled_range();
        let n_psi = (((hi - lo) / PSI_STEP_RAD[kind]).ceil() as usize).max(2) + 1;
        // The ends exactly: the joint's limits (a sample past one would read as outside it).
        let psi_rad: Vec<f64> = (0..n_psi)
            .map(|j| if j + 1 == n_psi { hi } else { lo + (hi - lo) * j as f64 / (n_psi - 1) as f64 })
            .collect();
        FeasibilityMap {
            times_s,
            psi_rad,
            joint_names: model.joints().iter().map(|j| j.name.clone()).collect(),
            obstacle_names: task.obstacles.iter().map(|o| o.name.clone()).collect(),
            obstacle_labels: task.obstacles.iter().map(robot::obstacles::Obstacle::described).collect(),
            safety_distance_m,
            teaching_points: task.teaching_points,
            duration_s,
            context: Context {
                model: model.clone(),
                path: task.path.clone(),
                obstacles: task.obstacles.to_vec(),
                teaching_points: task.teaching_points,
                margin_m,
                full,
            },
            maps: Default::default(),
        }
    }

    /// The map of `branch`, built now if nobody asked for it before; `Err` with the causes at
    /// P1 when no psi there is feasible on it.
    pub fn branch_map(&self, branch: Branch) -> std::result::Result<&BranchMap, &[Cell]> {
        self.maps[branch.index()].get_or_init(|| self.compute(branch)).as_ref().map_err(Vec::as_slice)
    }

    /// The branches with a feasible psi at P1, in [`Branch::ALL`] order (builds every branch).
    pub fn startable(&self) -> Vec<Branch> {
        Branch::ALL.into_iter().filter(|b| self.branch_map(*b).is_ok()).collect()
    }

    /// The causes at P1 of the branches with no feasible psi there (builds every branch).
    pub fn start_causes(&self) -> Vec<Cell> {
        let mut out: Vec<Cell> =
            Branch::ALL.into_iter().filter_map(|b| self.branch_map(b).err()).flatten().copied().collect();
        out.sort();
        out.dedup();
        out
    }

    fn compute(&self, branch: Branch) -> std::result::Result<BranchMap, Vec<Cell>> {
        let ctx = &self.context;
        let task = Problem {
            model: &ctx.model,
            path: &ctx.path,
            obstacles: &ctx.obstacles,
            teaching_points: ctx.teaching_points,
        };
        let (n_t, n_psi) = (self.times_s.len(), self.psi_rad.len());
        let mut ws = Kinematics::new(&ctx.model);
        let mut cells = vec![Cell::Unknown; n_t * n_psi];
        // Seeds of the numerical IK: the neighbouring cells' solutions (the closed form ignores
        // them).
        let mut solutions: Vec<Option<JointVector>> = vec![None; n_t * n_psi];
        let poses: Vec<robot::chain::Pose> = self.times_s.iter().map(|t| ctx.path.sample(*t).pose).collect();
        let mut eval =
            |k: usize, j: usize, cells: &mut Vec<Cell>, solutions: &mut Vec<Option<JointVector>>| {
                let i = k * n_psi + j;
                if cells[i] != Cell::Unknown {
                    return cells[i];
                }
                // The previous instant's solution at this psi first (the tool has moved a few
                // millimetres), then the neighbouring psi's (a whole psi step away).
                let at = |i: Option<usize>| i.and_then(|i| solutions[i].as_ref());
                let neighbours = [
                    at(k.checked_sub(1).map(|p| p * n_psi + j)),
                    at(j.checked_sub(1).map(|l| k * n_psi + l)),
                    at((j + 1 < n_psi).then(|| k * n_psi + j + 1)),
                ];
                let zero = JointVector::zeros();
                let mut seeds = [&zero; 3];
                let mut n_seeds = 0;
                for q in neighbours.into_iter().flatten() {
                    seeds[n_seeds] = q;
                    n_seeds += 1;
                }
                let seeds = &seeds[..n_seeds];
                let (cell, q) = evaluate(
                    &task,
                    &poses[k],
                    self.psi_rad[j],
                    branch,
                    seeds,
                    self.safety_distance_m,
                    ctx.margin_m,
                    &mut ws,
                );
                cells[i] = cell;
                solutions[i] = q;
                cell
            };
        let mut reach: Vec<bool> =
            (0..n_psi).map(|j| eval(0, j, &mut cells, &mut solutions) == Cell::Feasible).collect();
        if !reach.iter().any(|x| *x) {
            let mut causes = cells[..n_psi].to_vec();
            causes.sort();
            causes.dedup();
            return Err(causes);
        }
        for k in 1..n_t {
            let mut row = vec![false; n_psi];
            for j in 0..n_psi {
                if (ctx.full || reach[j]) && eval(k, j, &mut cells, &mut solutions) == Cell::Feasible {
                    row[j] = reach[j] || ctx.full;
                }
            }
            // Grow along psi through feasible neighbours, evaluating them on the way.
            for j in 1..n_psi {
                if row[j - 1] && !row[j] && eval(k, j, &mut cells, &mut solutions) == Cell::Feasible {
                    row[j] = true;
                }
            }
            for j in (0..n_psi - 1).rev() {
                if row[j + 1] && !row[j] && eval(k, j, &mut cells, &mut solutions) == Cell::Feasible {
                    row[j] = true;
                }
            }
            // The neighbours of the reached intervals, for the causes where a band ends.
            for (j, _) in row.iter().enumerate().filter(|(_, reached)| **reached) {
                for n in [j.checked_sub(1), (j + 1 < n_psi).then_some(j + 1)].into_iter().flatten() {
                    eval(k, n, &mut cells, &mut solutions);
                }
            }
            if !ctx.full && !row.iter().any(|x| *x) {
                break;
            }
            reach = row;
        }
        let (psi_joined, time_joined) = self.joins(branch, &cells, &solutions);
        Ok(BranchMap { branch, cells, solutions, psi_joined, time_joined })
    }

    /// Which neighbouring feasible cells are one solution family ([`BranchMap::psi_joined`],
    /// [`BranchMap::time_joined`]).
    fn joins(
        &self,
        branch: Branch,
        cells: &[Cell],
        solutions: &[Option<JointVector>],
    ) -> (Vec<bool>, Vec<bool>) {
        let (n_t, n_psi) = (self.times_s.len(), self.psi_rad.len());
        let solved = |i: usize| match (cells[i], &solutions[i]) {
            (Cell::Feasible, Some(q)) => Some(q),
            _ => None,
        };
        let mut psi_joined = vec![false; n_t * n_psi];
        let mut time_joined = vec![false; n_t * n_psi];
        for k in 0..n_t {
            for j in 0..n_psi {
                let i = k * n_psi + j;
                let Some(qa) = solved(i) else { continue };
                let here = (self.times_s[k], self.psi_rad[j]);
                if j + 1 < n_psi
                    && let Some(qb) = solved(i + 1)
                {
                    psi_joined[i] = self.one_family(branch, (here, qa), ((here.0, self.psi_rad[j + 1]), qb));
                }
                if k + 1 < n_t
                    && let Some(qb) = solved(i + n_psi)
                {
                    time_joined[i] = self.one_family(branch, (here, qa), ((self.times_s[k + 1], here.1), qb));
                }
            }
        }
        (psi_joined, time_joined)
    }

    /// Whether the solutions `a.1` at (t, psi) `a.0` and `b.1` at `b.0` are one continuous
    /// family on `branch`: no joint changes by more than [`FAMILY_STEP_RAD`] between them, or
    /// the solution at the midpoint (solved from `a`'s) is one family with both halves,
    /// bisected at most [`FAMILY_BISECTIONS`] times.
    fn one_family(
        &self,
        branch: Branch,
        a: ((f64, f64), &JointVector),
        b: ((f64, f64), &JointVector),
    ) -> bool {
        let model = &self.context.model;
        let jump = |x: &JointVector, y: &JointVector| {
            (0..robot::chain::DOF)
                .map(|i| {
                    let d = y[i] - x[i];
                    // A continuous joint's angles a turn apart are one position.
                    if model.limits(i).lower.is_finite() { d.abs() } else { robot::math::wrap_pi(d).abs() }
                })
                .fold(0.0, f64::max)
        };
        fn bisect(
            map: &FeasibilityMap,
            branch: Branch,
            a: ((f64, f64), JointVector),
            b: ((f64, f64), JointVector),
            depth: usize,
            jump: &dyn Fn(&JointVector, &JointVector) -> f64,
        ) -> bool {
            if jump(&a.1, &b.1) <= FAMILY_STEP_RAD {
                return true;
            }
            if depth == 0 {
                return false;
            }
            let mid = (0.5 * (a.0.0 + b.0.0), 0.5 * (a.0.1 + b.0.1));
            let pose = map.context.path.sample(mid.0).pose;
            let Ok(q) = map.context.model.ik_from(&pose, mid.1, branch, Start::Continue(&a.1)) else {
                return false;
            };
            bisect(map, branch, a, (mid, q), depth - 1, jump)
                && bisect(map, branch, (mid, q), b, depth - 1, jump)
        }
        bisect(self, branch, (a.0, *a.1), (b.0, *b.1), FAMILY_BISECTIONS, &jump)
    }

    /// The cell of `branch` at instant `k`, psi sample `j` ([`Cell::NoIk`] on a branch with
    /// nothing feasible at P1, whose cells are not kept).
    pub fn cell(&self, branch: Branch, k: usize, j: usize) -> Cell {
        match self.branch_map(branch) {
            Ok(m) => m.cells[k * self.psi_rad.len() + j],
            Err(_) if k == 0 => Cell::NoIk,
            Err(_) => Cell::Unknown,
        }
    }

    /// The solution the map found on `branch` at the instant at or after `t` and the psi sample
    /// nearest `psi`, if it has one there.
    pub fn solution_near(&self, branch: Branch, t: f64, psi: f64) -> Option<JointVector> {
        let m = self.branch_map(branch).ok()?;
        m.solutions[self.time_index_after(t) * self.psi_rad.len() + self.psi_index(psi)]
    }

    /// The nearest psi sample to `psi`.
    pub fn psi_index(&self, psi: f64) -> usize {
        let (lo, hi) = (self.psi_rad[0], self.psi_rad[self.psi_rad.len() - 1]);
        let x = (psi - lo) / (hi - lo) * (self.psi_rad.len() - 1) as f64;
        (x.round().max(0.0) as usize).min(self.psi_rad.len() - 1)
    }

    /// The instant index at or after `t` (the last one past the end).
    pub fn time_index_after(&self, t: f64) -> usize {
        self.times_s.partition_point(|s| *s < t - 1e-9).min(self.times_s.len() - 1)
    }

    /// `link_a and link_b` of the arm's own checked pair `i` (a cause [`Cell::SelfContact`]).
    pub fn self_pair_name(&self, i: u16) -> String {
        self.context.model.self_check().map_or_else(|| format!("pair {i}"), |c| c.pair_name(i as usize))
    }

    /// Where `t` is on the path, as failures report it.
    pub fn place(&self, t: f64) -> String {
        if self.context.path.circle().is_none() {
            return self.context.path.place(t, self.teaching_points);
        }
        let n = self.teaching_points.max(2);
        let segment = ((t / self.duration_s * n as f64).floor() as usize + 1).clamp(1, n);
        format!("t = {t:.1} s, segment {segment} ({:.0}% of the circle)", 100.0 * t / self.duration_s)
    }
}

/// One cell: IK, the limit margin, the obstacle check. The solution is returned for seeding.
#[allow(clippy::too_many_arguments)] // one cell's inputs, passed through from the loop
pub(crate) fn evaluate(
    task: &Problem<'_>,
    pose: &robot::chain::Pose,
    psi: f64,
    branch: Branch,
    seeds: &[&JointVector],
    safety_distance_m: f64,
    margin_m: f64,
    ws: &mut Kinematics,
) -> (Cell, Option<JointVector>) {
    let model = task.model;
    // Continuation from the neighbouring cells' solutions (a few Newton steps each); the
    // structured seeds only for a cell with no solved neighbour (P1's first psi). With the
    // numerical IK a cell next to a band counts as unreachable when Newton continues to it from
    // none of its neighbours (the closed form ignores seeds).
    let solved = if seeds.is_empty() || model.ik_kind() == crate::model::IkKind::ClosedForm {
        model.ik_from(pose, psi, branch, Start::Quick(None))
    } else {
        let mut last = None;
        for s in seeds {
            match model.ik_from(pose, psi, branch, Start::Continue(s)) {
                Err(e @ Error::Unreachable { .. }) => last = Some(Err(e)),
                other => {
                    last = Some(other);
                    break;
                }
            }
        }
        last.expect("at least one seed")
    };
    let q = match solved {
        Ok(q) => q,
        Err(Error::JointLimit { joint, .. }) => {
            let i = model.joint_index(&joint).unwrap_or(0);
            return (Cell::Limit(i as u8), None);
        }
        Err(_) => return (Cell::NoIk, None),
    };
    let closest = (0..robot::chain::DOF)
        .map(|i| (i, model.limits(i).margin(q[i])))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .expect("seven joints");
    if closest.1 < LIMIT_MARGIN_RAD {
        return (Cell::Limit(closest.0 as u8), Some(q));
    }
    if task.obstacles.is_empty() && model.self_check().is_none() {
        return (Cell::Feasible, Some(q));
    }
    let kin = model.kinematics(&q, ws);
    // The arm's own links: apart by the margin a clear psi keeps, not by the safety distance,
    // which is the methods' allowance for obstacles they know less well (MoveIt pads
    // self-collisions by nothing either).
    if let Some(pair) = model.self_check().and_then(|c| c.first_within(&kin.body_poses, margin_m)) {
        return (Cell::SelfContact(u16::try_from(pair).unwrap_or(u16::MAX)), Some(q));
    }
    let Some(part) = model.first_blocking_part(kin, task.obstacles, safety_distance_m, margin_m) else {
        return (Cell::Feasible, Some(q));
    };
    let owner = part.split('/').next().unwrap_or_default();
    let i = task.obstacles.iter().position(|o| o.name == owner).unwrap_or(0);
    (Cell::Obstacle(u16::try_from(i).unwrap_or(u16::MAX)), Some(q))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cp7_map() -> FeasibilityMap {
        let model = crate::load_robot(
            &std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/robots/cp7.urdf"),
        )
        .unwrap();
        let path = Path::from(
            crate::path::Circle::about(
                nalgebra::Vector3::new(0.55, 0.0, 0.35),
                0.1,
                nalgebra::Vector3::new(0.25, 0.1, 1.0),
                0.0,
                0.01,
                crate::path::ToolAxis::Normal,
            )
            .unwrap(),
        );
        let task = Problem { model: &model, path: &path, obstacles: &[], teaching_points: 8 };
        FeasibilityMap::build(&task, 0.02, 0.0)
    }

    #[test]
    fn neighbouring_solutions_are_one_family_and_a_turn_apart_are_not() {
        let map = cp7_map();
        let branch = map.startable()[0];
        let m = map.branch_map(branch).unwrap();
        let n = map.psi_rad.len();
        // Two feasible neighbours along psi at P1: one family, and the map joined them.
        let j =
            (0..n - 1).find(|&j| m.cells[j] == Cell::Feasible && m.cells[j + 1] == Cell::Feasible).unwrap();
        let (qa, qb) = (m.solutions[j].unwrap(), m.solutions[j + 1].unwrap());
        let a = ((0.0, map.psi_rad[j]), &qa);
        assert!(map.one_family(branch, a, ((0.0, map.psi_rad[j + 1]), &qb)));
        assert!(m.psi_joined[j]);
        // The same pose with the first joint a turn on (a joint wider than a turn that
        // wraps): the joints jump, and no bisection splits a jump into small steps.
        let mut wrapped = qb;
        wrapped[0] += std::f64::consts::TAU;
        assert!(!map.one_family(branch, a, ((0.0, map.psi_rad[j + 1]), &wrapped)));
        // Another branch's solution at the same cell is another family too.
        let other = Branch::ALL.into_iter().find(|b| *b != branch && map.branch_map(*b).is_ok()).unwrap();
        if let Some(q_other) = map.branch_map(other).unwrap().solutions[j + 1] {
            assert!(!map.one_family(branch, a, ((0.0, map.psi_rad[j + 1]), &q_other)));
        }
    }
}
