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
}

/// Which link and obstacle an instant names, and where on the path it lies.
fn at(i: &Instant, place: &dyn Fn(f64) -> String) -> String {
    let pair = match (&i.link, &i.obstacle) {
        (Some(l), Some(o)) => format!(": link of {l} and obstacle part '{o}'"),
        _ => String::new(),
    };
    format!("{}{pair}", place(i.t_s))
}

impl RunMarks {
    /// The marks of `record`; `contacts` is the count of recorded instants in contact,
    /// `place` says where on the path a time lies.
    pub fn of(record: &RunRecord, contacts: usize, place: &dyn Fn(f64) -> String) -> Self {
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
        Self {
            first_contact,
            safety_distance_mm,
            inside_safety_distance,
            clamped_commands: record.clamped_commands,
            process: record.process_marks.clone(),
            planner_labels: record.planner_labels.clone(),
        }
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
