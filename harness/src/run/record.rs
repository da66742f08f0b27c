//! What one run leaves: every recorded instant ([`Sample`]) and the run's record (counters,
//! warnings, its error). Its own file so that the closed loop that fills it and the metrics
//! that read it both import it, and not each other. Does not: run anything
//! (`super::closed_loop`) or summarise (`super::metrics`).

use nalgebra::Vector3;
use planner::JointVector;
use serde::{Deserialize, Serialize};

/// The default bound of a plausible tool error, as a share of the circle's radius: an arm
/// whose tool is a quarter of the radius off the circle is not tracing it (it fell, it was
/// stopped, its planner does nothing), whatever the method.
pub const PLAUSIBLE_SHARE_OF_RADIUS: f64 = 0.25;

/// The default bound of a plausible tool error on a path other than the circle [m]: 25 mm,
/// or a quarter of its shortest line or arc when that is smaller (blends, which a corner's
/// radius makes as short as it likes, do not count, nor the legs of a `file` path: a CAD
/// export's points are its tessellation, a fraction of a millimetre apart, not the task's legs).
pub const PLAUSIBLE_ERROR_M: f64 = 0.025;

/// The bound of a plausible tool error on `path` when the scenario gives none [m]: a quarter
/// of the circle's radius ([`PLAUSIBLE_SHARE_OF_RADIUS`]), else [`PLAUSIBLE_ERROR_M`] or a
/// quarter of the shortest line or arc.
pub fn default_plausible_error_m(path: &planner::path::Path) -> f64 {
    match path.radius_m() {
        Some(r) => PLAUSIBLE_SHARE_OF_RADIUS * r,
        None if path.kind() == "file" => PLAUSIBLE_ERROR_M,
        None => path
            .pieces()
            .iter()
            .filter(|p| p.kind != planner::path::PieceKind::Blend)
            .map(|p| p.length_m / 4.0)
            .fold(PLAUSIBLE_ERROR_M, f64::min),
    }
}

/// One recorded instant.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// Time [s].
    pub t_s: f64,
    /// Time-synchronous target position [m].
    pub target_m: Vector3<f64>,
    /// Measured tool position [m].
    pub actual_m: Vector3<f64>,
    /// |target - actual| [m].
    pub err_m: f64,
    /// Distance of the tool from the circle [m].
    pub path_err_m: f64,
    /// Orientation error [rad].
    pub ori_err_rad: f64,
    /// Measured joint positions [rad].
    pub q: JointVector,
    /// Measured joint velocities [rad/s].
    pub qdot: JointVector,
    /// Commanded joint velocities being held [rad/s].
    pub qdot_cmd: JointVector,
    /// The redundancy parameter (angle of the redundancy joint) [rad].
    pub psi_rad: f64,
    /// Smallest distance between the arm and an obstacle or the robot's fixed body [m]
    /// (infinity without either): the robot's collision geometry, or the capsule model under
    /// `[robot] collision = "capsules"`.
    pub clearance_m: f64,
    /// Shape-obstacle pairs in contact.
    pub contacts: usize,
    /// Whether the command in force from this instant on is shaped by obstacle avoidance
    /// (`planner::methods::Command::avoiding`).
    pub avoiding: bool,
    /// Joint torques the drive holds [N m] (`None` for the ideal drive and kinematic runs,
    /// whose torques are not modelled).
    pub torque_nm: Option<JointVector>,
}

/// Numbers per sample in [`Sample::to_row`].
pub const SAMPLE_ROW: usize = 43;

impl Sample {
    /// The sample as plain numbers, exactly (SI, in field order; the contacts count, the
    /// avoidance switch and whether torques were modelled as 0/1-like numbers): what a pickled
    /// run of the Python package keeps.
    pub fn to_row(&self) -> [f64; SAMPLE_ROW] {
        let mut row = [0.0; SAMPLE_ROW];
        let torque = self.torque_nm.unwrap_or_else(JointVector::zeros);
        let parts: [&[f64]; 12] = [
            &[self.t_s],
            self.target_m.as_slice(),
            self.actual_m.as_slice(),
            &[self.err_m, self.path_err_m, self.ori_err_rad],
            self.q.as_slice(),
            self.qdot.as_slice(),
            self.qdot_cmd.as_slice(),
            &[self.psi_rad, self.clearance_m],
            &[self.contacts as f64],
            &[f64::from(u8::from(self.avoiding))],
            &[f64::from(u8::from(self.torque_nm.is_some()))],
            torque.as_slice(),
        ];
        for (slot, v) in row.iter_mut().zip(parts.into_iter().flatten()) {
            *slot = *v;
        }
        row
    }

    /// The sample of [`Sample::to_row`]'s numbers (`None` for a row of another length).
    pub fn from_row(row: &[f64]) -> Option<Self> {
        if row.len() != SAMPLE_ROW {
            return None;
        }
        let v3 = |i: usize| Vector3::new(row[i], row[i + 1], row[i + 2]);
        let j = |i: usize| JointVector::from_column_slice(&row[i..i + planner::DOF]);
        Some(Self {
            t_s: row[0],
            target_m: v3(1),
            actual_m: v3(4),
            err_m: row[7],
            path_err_m: row[8],
            ori_err_rad: row[9],
            q: j(10),
            qdot: j(17),
            qdot_cmd: j(24),
            psi_rad: row[31],
            clearance_m: row[32],
            contacts: row[33] as usize,
            avoiding: row[34] != 0.0,
            torque_nm: (row[35] != 0.0).then(|| j(36)),
        })
    }
}

/// One instant a mark of a run names: when, the configuration (to name the link and the
/// obstacle after the run), and the smallest clearance then [m].
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Instant {
    /// Time [s].
    pub t_s: f64,
    /// Joint positions [rad].
    pub q: [f64; planner::DOF],
    /// Smallest capsule-obstacle distance [m].
    pub clearance_m: f64,
    /// The link nearest an obstacle then, as the marks name it (`link panda_hand`, or under
    /// the capsule model `link of JOINT`; named after the run).
    #[serde(default)]
    pub link: Option<String>,
    /// What it is nearest, as the marks name it (`obstacle part 'box'`, `the robot's own
    /// link 'torso_lift_link'`).
    #[serde(default)]
    pub obstacle: Option<String>,
}

/// The result of one run: its time series and what went wrong, if anything. Stored without
/// the samples (`run_store`), which go to the series file.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct RunRecord {
    /// The recorded instants.
    #[serde(skip)]
    pub samples: Vec<Sample>,
    /// The sweep stopped (Ctrl-C) before this run started; nothing was run.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub interrupted: bool,
    /// Whether the full circle was run.
    pub completed: bool,
    /// Why the run stopped early.
    pub error: Option<String>,
    /// Warnings (simulator model, clamps).
    pub warnings: Vec<String>,
    /// Time spent planning: method preparation plus every command [s].
    pub plan_time_s: f64,
    /// Control instants where psi had to jump.
    pub psi_jumps: usize,
    /// When the start transient ended: the drive's settling after the start step
    /// (`super::settling`), 0 for exact integration [s].
    #[serde(default)]
    pub start_transient_s: f64,
    /// The first command (before the plant's velocity clamp) [rad/s].
    #[serde(default)]
    pub first_command: Option<[f64; planner::DOF]>,
    /// The safety distance the method kept [m] (`[method] safety_distance_m`): a run whose
    /// smallest clearance is below it is marked.
    #[serde(default)]
    pub safety_distance_m: f64,
    /// The first recorded instant with a link in contact with an obstacle.
    #[serde(default)]
    pub first_contact: Option<Instant>,
    /// The recorded instant of the smallest clearance.
    #[serde(default)]
    pub closest: Option<Instant>,
    /// Recorded instants at which two links of the arm that may not touch were in contact
    /// (the robot's collision geometry; 0 under the capsule model, which has no self-check).
    #[serde(default)]
    pub self_contacts: u64,
    /// The first of them: the time and the two links.
    #[serde(default)]
    pub first_self_contact: Option<(f64, String, String)>,
    /// Where the pairs of links allowed to touch came from (`robot::geometry::AcmSource`),
    /// named in the self-contact flag; `None` under the capsule model.
    #[serde(default)]
    pub acm: Option<String>,
    /// How an external planner's process ended when it did not end cleanly (a status other
    /// than 0 after `end`, lingering past the grace time, descendants left behind).
    #[serde(default)]
    pub process_marks: Vec<String>,
    /// The labels an external planner set on its commands besides `psi_jump`, `singular` and
    /// `avoiding`, with their counts.
    #[serde(default)]
    pub planner_labels: Vec<String>,
    /// Length of the cycles the per-cycle results are taken over: the run's step period (the
    /// paper's 0.75 s for runs that do not depend on one) [s].
    #[serde(default)]
    pub cycle_s: f64,
    /// Commands with a damped (near-singular) distribution.
    pub singular_commands: usize,
    /// Joint commands clamped to the velocity limit.
    pub clamped_commands: u64,
    /// Drive ticks at which the raw command stream broke an acceleration limit of the robot's
    /// command interface (a real Panda would stop with a discontinuity reflex).
    pub accel_limit_violations: u64,
    /// Drive ticks at which it broke a jerk limit.
    pub jerk_limit_violations: u64,
    /// Drive ticks with at least one joint torque clipped to its effort (torque drives).
    pub torque_saturations: u64,
    /// Largest |torque| / effort asked of a drive (torque drives; the ideal drive: of the
    /// gravity torque it held, what a real drive would have needed at least).
    pub max_torque_ratio: Option<f64>,
    /// Drive ticks of a physics run.
    #[serde(default)]
    pub drive_ticks: u64,
    /// The joints whose torque a torque drive clipped, each with its ticks (`name N`).
    #[serde(default)]
    pub saturated_joints: Vec<String>,
    /// The joints whose gravity torque at the start exceeds their URDF effort limit, each with
    /// its share (`name 123%`): no drive of the robot can hold the arm there.
    #[serde(default)]
    pub over_effort: Vec<String>,
    /// The largest tool error a run may have and still be a result of its method [m] (the
    /// scenario's `[task] plausible_error_m`, by default [`PLAUSIBLE_SHARE_OF_RADIUS`] of
    /// the circle's radius); 0: no bound (a record from before the bound).
    #[serde(default)]
    pub plausible_error_m: f64,
    /// Wall time of the run [s] (not part of any deterministic output).
    pub wall_time_s: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sample_survives_its_row_to_the_bit() {
        let j = |k: f64| JointVector::from_fn(|i, _| (i as f64 + 1.0) * k + 0.1);
        let s = Sample {
            t_s: 1.25,
            target_m: Vector3::new(0.1, -0.2, 0.3),
            actual_m: Vector3::new(0.1 + 1e-17, -0.2, 0.3 / 7.0),
            err_m: 1.0 / 3.0,
            path_err_m: 2e-9,
            ori_err_rad: 0.01,
            q: j(0.3),
            qdot: j(-0.01),
            qdot_cmd: j(0.02),
            psi_rad: -1.5,
            clearance_m: f64::INFINITY,
            contacts: 3,
            avoiding: true,
            torque_nm: Some(j(4.0)),
        };
        assert_eq!(Sample::from_row(&s.to_row()), Some(s.clone()));
        let plain = Sample { torque_nm: None, avoiding: false, ..s };
        assert_eq!(Sample::from_row(&plain.to_row()), Some(plain));
        assert_eq!(Sample::from_row(&[0.0; 5]), None);
    }
}
