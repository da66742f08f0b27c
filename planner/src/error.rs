//! The one error type of the planner crate; the robot's own errors are [`robot::Error`], carried
//! in [`Error::Robot`].

/// Everything that can go wrong in the planner: loading a robot (its files: [`Error::Robot`]),
/// decomposing it into configuration planes, and solving its kinematics.
///
/// Variants carry the numbers and names a user needs to act (which joint, which value, which
/// limit); none of them is ever replaced by a NaN or a silent fallback.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// Reading or describing the robot failed (its files, its chain, its joints, its
    /// collision geometry): [`robot::Error`], as it says it.
    #[error(transparent)]
    Robot(#[from] robot::Error),
    /// The chain has a number of actuated joints the planner is not built for.
    #[error(
        "chain {base} -> {tip} has {found} actuated joints ({joints}); the planner expects {expected} revolute joints"
    )]
    DofMismatch {
        /// The actuated joints found, base to tip, comma-separated.
        joints: String,
        /// Base link.
        base: String,
        /// Tip link.
        tip: String,
        /// Actuated joints found.
        found: usize,
        /// Actuated joints required.
        expected: usize,
    },
    /// The configuration-plane decomposition failed at a joint.
    #[error("cannot decompose into configuration planes at joint {joint}: {reason}")]
    Decomposition {
        /// The joint where the decomposition stopped.
        joint: String,
        /// Why.
        reason: String,
    },
    /// The closed-form IK does not cover this robot's structure (or this redundancy joint).
    #[error("closed-form IK not available: {reason}")]
    IkUnsupported {
        /// Which structural condition failed.
        reason: String,
    },
    /// The pose cannot be reached with this redundancy parameter and branch.
    #[error("unreachable: {condition}")]
    Unreachable {
        /// Which condition failed, with its numbers.
        condition: String,
    },
    /// The pose is singular for the closed form (a joint angle is undetermined).
    #[error("singular: {condition}")]
    Singular {
        /// Which joint or condition is undetermined.
        condition: String,
    },
    /// A joint value lies outside the joint's limits.
    #[error("joint {joint}: {value_rad} rad outside [{min_rad}, {max_rad}]")]
    JointLimit {
        /// The joint.
        joint: String,
        /// The value that was computed or requested [rad or m].
        value_rad: f64,
        /// Lower limit [rad or m].
        min_rad: f64,
        /// Upper limit [rad or m].
        max_rad: f64,
    },
    /// No redundancy value inside the limits keeps every plane clear of the obstacles.
    #[error(
        "obstacle {obstacle} blocks plane P{plane}: no {joint} angle within its limits clears it \
         (clearance {clearance_m:.4} m at the starting psi)"
    )]
    Blocked {
        /// The obstacle part still in the way.
        obstacle: String,
        /// The plane it blocks (1-based, as in the paper: P1, P2, ...).
        plane: usize,
        /// The redundancy joint that was searched.
        joint: String,
        /// Signed clearance of that part at the starting psi [m].
        clearance_m: f64,
    },
    /// A failure while planning for one place on the path (a teaching point, an instant of
    /// the psi plan): the place, then what failed there.
    #[error("{place}: {error}")]
    At {
        /// Where: "teaching point 3 of 8 (t = 15.708 s, segment 3, 25% of the circle)", or
        /// "psi plan at t = 21.000 s, segment 3 (33% of the circle)".
        place: String,
        /// What failed there (part of the message, not a separate cause, so that error
        /// chains print it once).
        error: Box<Error>,
    },
    /// An external planner failed (crashed, hung, answered what the protocol does not allow);
    /// the harness's message names the planner, the message and the planner's last words.
    #[error("{what}")]
    External {
        /// What happened.
        what: String,
    },
    /// No band of feasible psi runs around the turn (`crate::feasibility`), or none from a
    /// pinned start: where it closes and why.
    #[error("infeasible: {reason}")]
    Infeasible {
        /// Where and why, with the time, segment and causes.
        reason: String,
    },
    /// A path cannot be built as given (`crate::path`): which part of its description is at
    /// fault, so that a scenario reader names the key, and what, naming the piece or corner.
    #[error("invalid path: {what}")]
    InvalidPath {
        /// The part of the description at fault.
        part: crate::path::PathPart,
        /// What was wrong, with the piece or corner.
        what: String,
    },
    /// An input contains NaN or infinity, or is otherwise not a valid value.
    #[error("invalid input: {what}")]
    InvalidInput {
        /// What was wrong.
        what: String,
    },
}

impl Error {
    /// This error located at `place` on the path ([`Error::At`]); an error that already
    /// names its place keeps it.
    pub fn at(self, place: impl FnOnce() -> String) -> Self {
        match self {
            Error::At { .. } => self,
            other => Error::At { place: place(), error: Box::new(other) },
        }
    }
}

/// Result alias of the planner crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;
