//! `[study]`: a scenario file that is one row of a sensitivity study (docs/REPRODUCTION.md):
//! which choice of the reproduction it varies, what the paper says about it (quoted), what we
//! chose, whose the choice is, and the run field along which the common method's error is
//! compared with the configuration-plane methods'. The sweep writes the comparison
//! (`crate::report::study`); this file only says what the table means.

use serde::Deserialize;

/// The run fields a study may vary besides the `[method]` tunables: the circle's radius (set by
/// `[task] radius_scale`), its speed and teaching points, the step period, the layout and the
/// plant (`kinematic`, `physics`, `physics-<drive>`).
pub const STUDY_AXES: [&str; 6] =
    ["radius_m", "speed_m_s", "teaching_points", "step_period_s", "layout", "plant"];

/// Whose a choice is.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
pub enum Whose {
    /// The paper states it.
    #[serde(rename = "the paper's")]
    Papers,
    /// The paper's value is lost (its tables) or unstated; ours is a guess.
    #[serde(rename = "lost, guessed")]
    Guessed,
    /// An addition of ours, not in the paper.
    #[serde(rename = "ours")]
    Ours,
}

impl Whose {
    /// As written in the file and the tables.
    pub fn name(self) -> &'static str {
        match self {
            Whose::Papers => "the paper's",
            Whose::Guessed => "lost, guessed",
            Whose::Ours => "ours",
        }
    }
}

/// `[study]` as written.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudySection {
    /// The choice this file varies, in a few words (`radius of the circle`).
    pub choice: String,
    /// What the paper says about it, quoted from its text.
    pub paper: String,
    /// What the harness does by default, in words.
    pub ours: String,
    /// Whose the choice is.
    pub whose: Whose,
    /// The run field the study varies: one of [`STUDY_AXES`] or a `[method]` tunable.
    pub axis: String,
    /// The axis value of our default, as the tables print it (`0.1`, `8`, `heuristic`).
    #[serde(default)]
    pub default: Option<String>,
    /// The paper's claimed range of common's error over the configuration-plane method's
    /// (`[6.0, 9.0]`: "six to nine times"), drawn in the figures.
    #[serde(default)]
    pub paper_ratio: Option<[f64; 2]>,
    /// Also tabulate, per run, the cycles in which obstacle avoidance moved psi against the
    /// others and the joint-speed amplitude (the paper's Fig. 15 and Fig. 18; default false).
    #[serde(default)]
    pub cycles: bool,
}

impl StudySection {
    /// Checks the axis names a field.
    ///
    /// # Errors
    /// The axis is neither a run field nor a tunable, in words.
    pub fn validate(&self) -> Result<(), String> {
        if STUDY_AXES.contains(&self.axis.as_str())
            || planner::methods::settings::kind_of(&self.axis).is_some()
        {
            Ok(())
        } else {
            Err(format!(
                "axis {:?} is not a run field ({}) nor a [method] tunable",
                self.axis,
                STUDY_AXES.join(", ")
            ))
        }
    }
}
