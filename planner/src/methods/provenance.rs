//! Which parts of a run are the paper's and which are ours (issue 32).
//!
//! The paper (its section "Trajectory planning between interpolation points" and the
//! experiment section) describes, for the configuration-plane method: the path velocity at the
//! interpolation point distributed over the planes (Fig. 8), the compensation of the error at
//! the interpolation point (Fig. 8: "compensation adjustment"), the acceleration adjusting the
//! direction and magnitude of the velocity (Fig. 9), psi moved when a plane interferes
//! ("the joint angle has a sudden change in some specific position to avoid complex
//! obstacles", Fig. 15(a)), and an optimisation of the velocity distribution that it does not
//! spell out (Fig. 15(b), Fig. 18: "the overall amplitude of angular velocities are relatively
//! small due to the optimization"), which `cp-opt` reads as psi planned ahead with bounded rate
//! and acceleration. For the common method (its reference 3, Boryga and Grabos) it describes
//! joint-space polynomial blends through the IK solutions at the teaching points.
//!
//! Everything else a method can do is ours: opt-in, and named in every label of a run that
//! uses it ([`MethodKind::additions`], [`label_suffix`]), so that no table row reads as the
//! paper's method when it is not. docs/DESIGN.md 4.2-4.4 gives the sentence each step rests
//! on; docs/REPRODUCTION.md measures what each choice moves.

use super::{Closure, MethodKind, MethodSettings, ViaRule};

/// One addition of ours that a run uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Addition {
    /// Its short name in labels (`landing`).
    pub name: &'static str,
    /// The tunable that switches it on (`end_of_step_corrections`), or `method` when the whole
    /// method is ours.
    pub key: &'static str,
    /// What it is, in words.
    pub what: &'static str,
}

/// Whose a run's method is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Source {
    /// The paper's method as the paper describes it (the lost details guessed, docs/REPRODUCTION.md).
    Paper,
    /// The paper's method with an addition of ours, or a method of ours.
    Ours,
    /// A planner of the user's (`ext:NAME`).
    External,
}

impl Source {
    /// `paper`, `ours` or `external` (runs.csv's and table5's `source`).
    pub fn name(self) -> &'static str {
        match self {
            Source::Paper => "paper",
            Source::Ours => "ours",
            Source::External => "external",
        }
    }
}

const LANDING: Addition = Addition {
    name: "landing",
    key: "end_of_step_corrections",
    what: "the end-of-step correction: the held velocity corrected until FK(q + qdot T) lands on s(t + T)",
};
const PATH_VIAS: Addition = Addition {
    name: "path vias",
    key: "via",
    what: "via-point velocities and accelerations from the path's, through the configuration-plane distribution",
};
const START_CLOSURE: Addition = Addition {
    name: "closure at the start",
    key: "common_closure",
    what: "the turn closed by returning to the start configuration",
};
const RESOLVED_RATE: Addition = Addition {
    name: "resolved-rate control",
    key: "method",
    what: "resolved-rate control with a null-space avoidance task, the field's baseline; not in the paper",
};

impl MethodKind {
    /// The additions of ours that a run of this method with `settings` uses (empty: the
    /// paper's method as the paper describes it).
    pub fn additions(self, settings: &MethodSettings) -> Vec<Addition> {
        let mut out = Vec::new();
        match self {
            MethodKind::Common => {
                if settings.via == ViaRule::Path {
                    out.push(PATH_VIAS);
                }
                if settings.common_closure == Closure::Start {
                    out.push(START_CLOSURE);
                }
            }
            MethodKind::Cp => {}
            MethodKind::CpOpt => {
                if settings.end_of_step_corrections > 0 {
                    out.push(LANDING);
                }
            }
            MethodKind::DiffIk => out.push(RESOLVED_RATE),
            MethodKind::External(_) => {}
        }
        out
    }

    /// Whose a run of this method with `settings` is.
    pub fn source(self, settings: &MethodSettings) -> Source {
        match self {
            MethodKind::External(_) => Source::External,
            _ if self.additions(settings).is_empty() => Source::Paper,
            _ => Source::Ours,
        }
    }
}

/// What a run's label adds after the method and its variant: ` (ours)` for a method of ours,
/// ` (ours: landing)` for the paper's method with additions of ours, nothing otherwise.
pub fn label_suffix(additions: &[Addition]) -> String {
    if additions.is_empty() {
        String::new()
    } else if additions.iter().any(|a| a.key == "method") {
        " (ours)".to_string()
    } else {
        format!(" (ours: {})", additions.iter().map(|a| a.name).collect::<Vec<_>>().join(", "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_are_the_papers_and_every_addition_is_named() {
        let d = MethodSettings::default();
        for m in [MethodKind::Common, MethodKind::Cp, MethodKind::CpOpt] {
            assert_eq!(m.source(&d), Source::Paper, "{m}");
            assert_eq!(label_suffix(&m.additions(&d)), "");
        }
        let landing = MethodSettings { end_of_step_corrections: 2, ..d };
        assert_eq!(MethodKind::CpOpt.source(&landing), Source::Ours);
        assert_eq!(label_suffix(&MethodKind::CpOpt.additions(&landing)), " (ours: landing)");
        // cp does not read the key: its runs stay the paper's.
        assert_eq!(MethodKind::Cp.source(&landing), Source::Paper);
        let path = MethodSettings { via: ViaRule::Path, common_closure: Closure::Start, ..d };
        assert_eq!(
            label_suffix(&MethodKind::Common.additions(&path)),
            " (ours: path vias, closure at the start)"
        );
        assert_eq!(label_suffix(&MethodKind::DiffIk.additions(&d)), " (ours)");
        for m in MethodKind::ALL {
            for a in m.additions(&landing).iter().chain(&m.additions(&path)) {
                assert!(a.key == "method" || m.reads(a.key), "{m} does not read {}", a.key);
            }
        }
    }
}
