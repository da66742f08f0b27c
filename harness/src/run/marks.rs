//! What marks a completed run besides its numbers, as every output states it: the
//! obstacle contacts and the safety distance (from the record's first contact and closest
//! instant), the clamped commands, how an external planner's process ended, the labels it
//! set. Two strengths: a **flag** (a contact, here; the joint limits and IK branch jumps are
//! `super::metrics`') means the run is not a plain result of the method, a **mark** (inside
//! the safety distance, clamped commands, a process that ended badly) means it is a result
//! with something a reader must know. The README's table of marks lists every one.
//! Does not: decide the run's status or which marks fail a sweep (`super::summary`,
//! `crate::commands`).

use serde::{Deserialize, Serialize};

use super::record::{Instant, RunRecord};

/// The marks of one completed run (part of its metrics).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct RunMarks {
    /// The first contact with an obstacle: when and where, which link and which obstacle
    /// (`None` when no recorded instant had one).
    pub first_contact: Option<String>,
    /// The safety distance the method keeps [mm] (`None` when it keeps none: a method that
    /// does not read `safety_distance_m`, or a layout without obstacles).
    pub safety_distance_mm: Option<f64>,
    /// The smallest clearance when it is below the safety distance (and above contact): how
    /// close, when, which link and which obstacle.
    pub inside_safety_distance: Option<String>,
    /// Joint commands clamped to the velocity limit (a planner's command beyond it: the
    /// plant followed the limit, not the command).
    pub clamped_commands: u64,
    /// How an external planner's process ended when not cleanly.
    pub process: Vec<String>,
    /// The labels an external planner set on its commands, with their counts (informative).
    pub planner_labels: Vec<String>,
    /// A torque drive clipped its torque: on how many ticks of how many, and which joints
    /// (a flag: the arm did not get the torque the command needed).
    pub saturated: Option<String>,
    /// Drive ticks with a clipped torque (0 without saturation).
    pub saturated_ticks: u64,
    /// Joints whose gravity torque at the start, or (ideal drive) anywhere on the run,
    /// exceeds their effort limit (a flag: no drive of the robot holds the arm there).
    pub over_effort: Option<String>,
    /// The tool error beyond the plausibility bound (a flag: the arm is not tracing the
    /// circle, whatever the method; no such run can be the best).
    pub implausible: Option<String>,
    /// Two links of the arm that may not touch were in contact (a flag): at how many
    /// recorded instants, the first time and the pair.
    pub self_contact: Option<String>,
    /// Recorded instants with a self-contact (0 without).
    pub self_contacts: u64,
}

/// Which link and obstacle an instant names, and where on the path it lies.
fn at(i: &Instant, place: &dyn Fn(f64) -> String) -> String {
    let pair = match (&i.link, &i.obstacle) {
        (Some(l), Some(o)) => format!(": {l} and {o}"),
        _ => String::new(),
    };
    format!("{}{pair}", place(i.t_s))
}

impl RunMarks {
    /// The marks of `record`; `contacts` is the count of recorded instants in contact,
    /// `place` says where on the path a time lies, `path_kind` is the path's kind (`circle`,
    /// `line`, ...: `planner::path::Path::kind`).
    pub fn of(
        record: &RunRecord,
        contacts: usize,
        err_max_mm: f64,
        place: &dyn Fn(f64) -> String,
        path_kind: &str,
    ) -> Self {
        let first_contact = record.first_contact.as_ref().filter(|_| contacts > 0).map(|i| {
            format!("in contact with an obstacle at {contacts} recorded instants, first at {}", at(i, place))
        });
        let keeps = record.safety_distance_m > 0.0 && record.closest.is_some();
        let safety_distance_mm = keeps.then_some(record.safety_distance_m * 1e3);
        let inside_safety_distance = record
            .closest
            .as_ref()
            .filter(|c| keeps && first_contact.is_none() && c.clearance_m < record.safety_distance_m)
            .map(|c| {
                format!(
                    "inside the safety distance: clearance {:.1} mm (the method keeps {:.1} mm) at {}",
                    c.clearance_m * 1e3,
                    record.safety_distance_m * 1e3,
                    at(c, place)
                )
            });
        let saturated = (record.torque_saturations > 0).then(|| {
            format!(
                "the drive saturated: torque clipped to the effort limit on {} of {} drive ticks ({:.1}%), joints {}",
                record.torque_saturations,
                record.drive_ticks,
                100.0 * record.torque_saturations as f64 / record.drive_ticks.max(1) as f64,
                record.saturated_joints.join(", ")
            )
        });
        let over_effort = if !record.over_effort.is_empty() {
            Some(format!(
                "holding the start against gravity needs more than the effort limit of {} (no drive of this robot can; a counterbalance the URDF leaves out? [sim] gravity = false models one)",
                record.over_effort.join(", ")
            ))
        } else {
            record.max_torque_ratio.filter(|r| *r > 1.0 && record.torque_saturations == 0 && record.drive_ticks > 0).map(|r| {
                format!(
                    "the gravity torque on the run's path reaches {:.0}% of a joint's effort limit (the ideal drive held it; a real one cannot)",
                    100.0 * r
                )
            })
        };
        let bound_mm = record.plausible_error_m * 1e3;
        let implausible = (bound_mm > 0.0 && err_max_mm > bound_mm).then(|| {
            format!(
                "implausible: the tool error reaches {err_max_mm:.1} mm, beyond the plausibility bound {bound_mm:.1} mm ([task] plausible_error_m): the arm is not tracing the {}",
                if path_kind == "circle" { "circle" } else { "path" }
            )
        });
        let self_contact =
            record.first_self_contact.as_ref().filter(|_| record.self_contacts > 0).map(|(t, a, b)| {
                format!(
                    "the arm touched itself at {} recorded instants, first at {}: links {a} and {b}{}",
                    record.self_contacts,
                    place(*t),
                    record
                        .acm
                        .as_ref()
                        .map_or_else(String::new, |acm| format!(" (pairs allowed to touch: {acm})"))
                )
            });
        Self {
            self_contact,
            self_contacts: record.self_contacts,
            first_contact,
            safety_distance_mm,
            inside_safety_distance,
            clamped_commands: record.clamped_commands,
            process: record.process_marks.clone(),
            planner_labels: record.planner_labels.clone(),
            saturated,
            saturated_ticks: record.torque_saturations,
            over_effort,
            implausible,
        }
    }

    /// The flags of the drive and the plausibility bound, one phrase each (they join
    /// `super::metrics::Metrics::flags`).
    pub fn flags(&self) -> Vec<String> {
        [&self.self_contact, &self.saturated, &self.over_effort, &self.implausible]
            .into_iter()
            .flatten()
            .cloned()
            .collect()
    }

    /// The marks that do not flag the run, one phrase each: inside the safety distance,
    /// clamped commands, the planner's process.
    pub fn marks(&self) -> Vec<String> {
        let mut out: Vec<String> = self.inside_safety_distance.iter().cloned().collect();
        if self.clamped_commands > 0 {
            out.push(format!(
                "{} joint commands clamped to the velocity limit (the plant followed the limit, not the command)",
                self.clamped_commands
            ));
        }
        out.extend(self.process.iter().cloned());
        out
    }

    /// Short tokens of the marks for Table 5's flags column (`safety 14.7 mm`, `clamped 1`,
    /// `process`).
    pub fn tokens(&self, clearance_mm: Option<f64>) -> Vec<String> {
        let mut out = Vec::new();
        if self.self_contact.is_some() {
            out.push(format!("self {}", self.self_contacts));
        }
        if self.saturated.is_some() {
            out.push(format!("saturated {}", self.saturated_ticks));
        }
        if self.over_effort.is_some() {
            out.push("effort".to_string());
        }
        if self.implausible.is_some() {
            out.push("implausible".to_string());
        }
        if self.inside_safety_distance.is_some()
            && let Some(c) = clearance_mm
        {
            out.push(format!("safety {c:.1} mm"));
        }
        if self.clamped_commands > 0 {
            out.push(format!("clamped {}", self.clamped_commands));
        }
        if !self.process.is_empty() {
            out.push("process".to_string());
        }
        out
    }
}
