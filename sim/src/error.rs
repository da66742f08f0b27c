//! The one error type of the simulator crate.

/// What can go wrong building or driving the simulation.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// The chain has a joint the simulator cannot model.
    #[error("joint {joint}: {reason}")]
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// Why.
        reason: String,
    },
    /// A parameter is out of range.
    #[error("simulation parameter `{key}`: {reason}")]
    InvalidParameter {
        /// The parameter name (as in scenario files).
        key: &'static str,
        /// Why.
        reason: String,
    },
    /// A state or command contains NaN or infinity, or the physics produced one.
    #[error("non-finite value: {what}")]
    NonFinite {
        /// Where.
        what: String,
    },
}
