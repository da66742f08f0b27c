//! `--fail-on`: which marks of a run make `harness sweep` and `harness merge` exit 1 (a failed
//! run always does, unless `--allow-failures`). By default none: a sweep measures, and a
//! contact or a limit reached is a result its rows mark; a CI sweep that must not collide
//! passes `--fail-on flagged` (`.ci/run` does), so that a collision reaches CI.

use std::str::FromStr;

use crate::run::metrics::Metrics;
use crate::sweep::execute::RunResult;

/// One kind of mark `--fail-on` can name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FailOn {
    /// A link in contact with an obstacle.
    Contact,
    /// A joint at or outside its limits.
    Limits,
    /// An IK branch change.
    Branch,
    /// Two links of the arm that may not touch in contact.
    SelfContact,
    /// A torque drive clipped its torque to the effort limit.
    Saturated,
    /// A joint's gravity torque beyond its effort limit.
    Effort,
    /// A tool error beyond the plausibility bound.
    Implausible,
    /// Any flag: contact, limits, branch, self, saturated, effort, implausible.
    Flagged,
    /// Inside the method's safety distance (or in contact).
    Safety,
    /// A joint command clamped to the velocity limit.
    Clamped,
    /// An external planner's process that ended badly.
    Process,
    /// Any flag or mark.
    Marked,
}

/// The names `--fail-on` accepts, in the order the help lists them.
pub const NAMES: [(&str, FailOn); 12] = [
    ("contact", FailOn::Contact),
    ("limits", FailOn::Limits),
    ("branch", FailOn::Branch),
    ("self", FailOn::SelfContact),
    ("saturated", FailOn::Saturated),
    ("effort", FailOn::Effort),
    ("implausible", FailOn::Implausible),
    ("flagged", FailOn::Flagged),
    ("safety", FailOn::Safety),
    ("clamped", FailOn::Clamped),
    ("process", FailOn::Process),
    ("marked", FailOn::Marked),
];

impl FromStr for FailOn {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        NAMES.iter().find(|(n, _)| *n == s).map(|(_, k)| *k).ok_or_else(|| {
            format!(
                "unknown mark {s:?} for --fail-on; expected one of {}",
                NAMES.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(", ")
            )
        })
    }
}

impl FailOn {
    /// Whether the completed run with `m` carries this mark.
    pub fn matches(self, m: &Metrics) -> bool {
        let contact = m.whole.contacts > 0;
        match self {
            FailOn::Contact => contact,
            FailOn::Limits => m.limit_violations > 0,
            FailOn::Branch => m.branch_jumps > 0,
            FailOn::SelfContact => m.marks.self_contact.is_some(),
            FailOn::Saturated => m.marks.saturated.is_some(),
            FailOn::Effort => m.marks.over_effort.is_some(),
            FailOn::Implausible => m.marks.implausible.is_some(),
            FailOn::Flagged => !m.flags().is_empty(),
            FailOn::Safety => contact || m.marks.inside_safety_distance.is_some(),
            FailOn::Clamped => m.marks.clamped_commands > 0,
            FailOn::Process => !m.marks.process.is_empty(),
            FailOn::Marked => !m.flags().is_empty() || !m.marks.marks().is_empty(),
        }
    }

    fn name(self) -> &'static str {
        NAMES.iter().find(|(_, k)| *k == self).map_or("?", |(n, _)| n)
    }
}

/// The reason to exit 1 when runs carry a mark of `fail_on`: how many, and the first few run
/// ids with their status; `None` when no run does.
pub fn offending(results: &[RunResult], fail_on: &[FailOn]) -> Option<String> {
    let hits: Vec<(&RunResult, FailOn)> = results
        .iter()
        .filter_map(|r| {
            let m = r.metrics.as_ref()?;
            fail_on.iter().find(|k| k.matches(m)).map(|k| (r, *k))
        })
        .collect();
    if hits.is_empty() {
        return None;
    }
    let names: Vec<String> = hits
        .iter()
        .take(3)
        .map(|(r, k)| {
            let (method, variant) = (r.plan.method.to_string(), r.plan.variant.label());
            let what = [method.as_str(), &r.plan.layout, &r.plan.plant, &variant];
            let what: Vec<&str> = what.into_iter().filter(|w| !w.is_empty()).collect();
            format!("{} ({}: {})", r.plan.id, what.join(" "), k.name())
        })
        .collect();
    let more = if hits.len() > 3 { format!(" and {} more", hits.len() - 3) } else { String::new() };
    let count =
        if hits.len() == 1 { "1 run carries".to_string() } else { format!("{} runs carry", hits.len()) };
    Some(format!(
        "{count} a mark of --fail-on {}: {}{more} (their rows in runs.csv say what and where)",
        fail_on.iter().map(|k| k.name()).collect::<Vec<_>>().join(","),
        names.join(", ")
    ))
}
