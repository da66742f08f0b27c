//! The three planning methods of the paper and the resolved-rate baseline, behind one trait
//! (DESIGN 4.2-4.5).
//!
//! - [`MethodKind::Common`]: IK at the eight teaching points, per-joint piecewise quintic (or
//!   septic) polynomials between them, tracked with `qdot_d + Kp (q_d - q)` at the control
//!   tick (Boryga and Grabos, the paper's baseline);
//! - [`MethodKind::Cp`]: every step period T, the path velocity plus the compensation of the
//!   error at the interpolation point and the acceleration adjustment (paper Figs. 8-9),
//!   distributed over the configuration planes and held for T; psi jumps when a plane would
//!   interfere;
//! - [`MethodKind::CpOpt`]: `cp` with psi planned ahead over the path (bounded rate and
//!   acceleration) and the end-of-step correction that lands `FK(q + qdot T)` on the path;
//! - [`MethodKind::DiffIk`]: not the paper's: resolved-rate control (damped least squares with
//!   a null-space avoidance task), the baseline a user of this field would pick instead;
//! - [`MethodKind::External`]: a planner of the user's, run by the harness as a child process
//!   over `docs/PROTOCOL.md` (this crate only names it, [`external`]).

mod common;
mod cp;
pub mod diffik;
pub mod external;
pub mod provenance;
mod psi_plan;
pub mod settings;
pub mod start;
pub mod tunable;

use std::fmt;
use std::str::FromStr;

use crate::clearance::ClearanceOptions;
use crate::error::{Error, Result};
use crate::ik::Branch;
use crate::model::Model;
use crate::path::Path;
use robot::chain::JointVector;
use robot::obstacles::Obstacle;

pub use external::ExternalName;
pub use provenance::Addition;
pub use psi_plan::PsiPlan;
pub use settings::MethodSettings;
pub use start::{StartRule, initial_configuration};
pub use tunable::{TunableKind, TunableValue};

/// Which method.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum MethodKind {
    /// Joint-space polynomials through IK solutions at the teaching points.
    Common,
    /// Configuration-plane velocity planning, unoptimised.
    Cp,
    /// Configuration-plane velocity planning with the optimised velocity distribution.
    CpOpt,
    /// Resolved-rate control (differential IK), the field's standard baseline.
    DiffIk,
    /// A planner of the user's (`ext:NAME`), a child process run by the harness.
    External(ExternalName),
}

impl MethodKind {
    /// The built-in methods, in table order (external ones follow, by name).
    pub const ALL: [MethodKind; 4] =
        [MethodKind::Common, MethodKind::Cp, MethodKind::CpOpt, MethodKind::DiffIk];

    /// The `[method]` tunables this method reads (scenario keys, as in [`MethodSettings`]);
    /// the others do not change its runs. `safety_distance_m` and `start_rule` are read by
    /// every method because the start configuration is chosen by them.
    ///
    /// With `end_of_step_corrections > 0` (ours, not the paper's: [`provenance`]) `cp-opt`'s
    /// velocity from `compensation_gain` and `acceleration_adjustment` is only a first guess
    /// that the correction lands on the path, and their effect falls below a micrometre (the
    /// sweep reports such tunables as "no effect").
    pub fn tunables(self) -> &'static [&'static str] {
        static BUILT_IN: std::sync::OnceLock<[Vec<&'static str>; 4]> = std::sync::OnceLock::new();
        let lists = BUILT_IN.get_or_init(|| {
            MethodKind::ALL.map(|m| {
                settings::DESCRIPTORS.iter().filter(|d| d.read_by(m.name())).map(|d| d.key).collect()
            })
        });
        match self {
            MethodKind::Common => &lists[0],
            MethodKind::Cp => &lists[1],
            MethodKind::CpOpt => &lists[2],
            MethodKind::DiffIk => &lists[3],
            MethodKind::External(name) => name.tunables(),
        }
    }

    /// Whether this method reads the `[method]` tunable `key` ([`MethodKind::tunables`]).
    pub fn reads(self, key: &str) -> bool {
        // An external planner starts where the harness's start rule puts it.
        self.tunables().contains(&key) || (matches!(self, MethodKind::External(_)) && key == "start_rule")
    }

    /// The name used in scenario files and tables.
    pub fn name(self) -> &'static str {
        match self {
            MethodKind::Common => "common",
            MethodKind::Cp => "cp",
            MethodKind::CpOpt => "cp-opt",
            MethodKind::DiffIk => "diffik",
            MethodKind::External(name) => name.as_str(),
        }
    }
}

impl fmt::Display for MethodKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for MethodKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        if s.starts_with(external::PREFIX) {
            return ExternalName::parse(s).map(MethodKind::External);
        }
        MethodKind::ALL.into_iter().find(|m| m.name() == s).ok_or_else(|| {
            format!("unknown method {s:?}; expected one of common, cp, cp-opt, diffik, or ext:NAME for an [external.NAME] planner")
        })
    }
}

/// How the common method chooses the joint velocities and accelerations at the via points.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ViaRule {
    /// Central finite differences of the teaching-point joint values inside; the path's
    /// velocity and acceleration mapped into joint space at the first and last point.
    Heuristic,
    /// Every segment starts and ends at rest (point-to-point polynomials).
    Rest,
    /// Every via velocity and acceleration is the path's, mapped into joint space
    /// (`qdot = J+ s'`, `qddot = J+ (s'' - Jdot qdot)`, with the configuration-plane
    /// distribution as the generalised inverse J+, so that the psi rate agrees with the knots).
    Path,
}

impl ViaRule {
    /// All rules.
    pub const ALL: [ViaRule; 3] = [ViaRule::Heuristic, ViaRule::Rest, ViaRule::Path];

    /// The name used in scenario files and tables.
    pub fn name(self) -> &'static str {
        match self {
            ViaRule::Heuristic => "heuristic",
            ViaRule::Rest => "rest",
            ViaRule::Path => "path",
        }
    }
}

impl fmt::Display for ViaRule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for ViaRule {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        ViaRule::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| format!("unknown via rule {s:?}; expected one of heuristic, rest, path"))
    }
}

/// How the common method closes the turn: which configuration its last knot (P1 at the end
/// of the turn) is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Closure {
    /// P1 reached from the last teaching point: IK at P1 with psi chained on from the last
    /// teaching point, as at every other teaching point (the field's joint-space method: the
    /// turn ends where the polynomials take it, not where it began).
    P1,
    /// Back to the start configuration (ours, the earlier reconstruction: the last segment then
    /// carries the whole psi change the obstacle avoidance made over the turn).
    Start,
}

impl Closure {
    /// All closures.
    pub const ALL: [Closure; 2] = [Closure::P1, Closure::Start];

    /// The name used in scenario files and tables.
    pub fn name(self) -> &'static str {
        match self {
            Closure::P1 => "p1",
            Closure::Start => "start",
        }
    }
}

impl fmt::Display for Closure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Closure {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Closure::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| format!("unknown closure {s:?}; expected one of p1, start"))
    }
}

impl MethodSettings {
    /// The in-plane check options these settings imply.
    pub fn clearance(&self) -> ClearanceOptions {
        ClearanceOptions { safety_distance_m: self.safety_distance_m, ..ClearanceOptions::default() }
    }
}

/// What a method plans for: the robot, the path and the obstacles.
#[derive(Clone, Copy, Debug)]
pub struct Task<'a> {
    /// The robot.
    pub model: &'a Model,
    /// The path.
    pub path: &'a Path,
    /// The obstacles the methods avoid: the layout's, then the links of the robot's own body
    /// (`robot::geometry::RobotGeometry::body_obstacles`; [`Obstacle::body_link`]).
    pub obstacles: &'a [Obstacle],
    /// Number of teaching points on the circle (the paper: eight).
    pub teaching_points: usize,
    /// The redundancy parameter at P1 when the scenario pins it (`[task] start_psi_rad`) [rad];
    /// `None`: the start the feasibility map chooses for the whole turn
    /// ([`start::initial_configuration`]).
    pub start_psi_rad: Option<f64>,
    /// The layout's feasibility map for the methods' safety distance, when the caller built it
    /// once for every run of the layout (`None`: each method builds its own).
    pub map: Option<&'a crate::feasibility::FeasibilityMap>,
}

impl<'a> Task<'a> {
    /// The layout's own obstacles: [`Task::obstacles`] up to the robot's body links that
    /// follow them. What the physics and the verdict take: they check the body as the
    /// robot's own links, with the allowed-collision matrix.
    pub fn layout(&self) -> &'a [Obstacle] {
        let n = self.obstacles.iter().position(|o| o.body_link).unwrap_or(self.obstacles.len());
        &self.obstacles[..n]
    }

    /// What the feasibility map of this task is of.
    pub fn problem(&self) -> crate::feasibility::Problem<'a> {
        crate::feasibility::Problem {
            model: self.model,
            path: self.path,
            obstacles: self.obstacles,
            teaching_points: self.teaching_points,
        }
    }
}

/// The configuration every method starts from, and the branch it keeps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Start {
    /// Joint positions at P1 [rad].
    pub q: JointVector,
    /// The IK branch used along the whole path.
    pub branch: Branch,
}

/// A method's command at a control instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Command {
    /// Joint velocities to hold until the next instant [rad/s].
    pub qdot: JointVector,
    /// The psi the method aims at for the end of the period [rad].
    pub psi_target: f64,
    /// True when psi had to jump to clear an obstacle at this instant.
    pub psi_jump: bool,
    /// True when obstacle avoidance shapes this command: psi moved for an obstacle (a jump,
    /// `cp-opt`'s plan moving psi over the period, `common`'s knots moved apart by it) or
    /// `diffik`'s null-space task pushing a link away (per-cycle results, paper Fig. 15).
    pub avoiding: bool,
    /// True when the velocity distribution was damped near a singularity.
    pub singular: bool,
}

/// A planning method: given the measured state at a control instant, the joint velocity
/// command to hold until the next one.
pub trait Method {
    /// Time between control instants [s].
    fn period_s(&self) -> f64;
    /// The command at control instant `t` [s] for the measured joint positions `q` [rad].
    ///
    /// # Errors
    /// When the method cannot continue (pose unreachable, no clear psi).
    fn command(&mut self, t: f64, q: &JointVector) -> Result<Command>;
    /// [`Method::command`] with the measured joint velocities [rad/s] too, for methods that
    /// read them (an external planner's `state`); the built-in methods read positions only.
    ///
    /// # Errors
    /// As [`Method::command`].
    fn command_measured(&mut self, t: f64, q: &JointVector, _qdot: &JointVector) -> Result<Command> {
        self.command(t, q)
    }
}

/// Builds the method, with its preparation (teaching-point IK, psi plan).
///
/// # Errors
/// Invalid settings, or a preparation step that cannot reach the path clear of obstacles.
pub fn build<'a>(
    kind: MethodKind,
    task: Task<'a>,
    start: Start,
    settings: MethodSettings,
) -> Result<Box<dyn Method + 'a>> {
    settings
        .validate()
        .map_err(|(key, reason)| Error::InvalidInput { what: format!("setting `{key}` {reason}") })?;
    Ok(match kind {
        MethodKind::Common => Box::new(common::Common::new(task, start, settings)?),
        MethodKind::Cp => Box::new(cp::ConfigurationPlane::new(task, start, settings, false)?),
        MethodKind::CpOpt => Box::new(cp::ConfigurationPlane::new(task, start, settings, true)?),
        MethodKind::DiffIk => Box::new(diffik::DiffIk::new(task, start, settings)?),
        MethodKind::External(name) => {
            return Err(Error::InvalidInput {
                what: format!("{name} is an external planner: the harness runs it (harness::external)"),
            });
        }
    })
}
