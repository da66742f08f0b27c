//! The one error type of the robot crate: reading a robot's files and describing its body.

use std::path::PathBuf;

/// Everything that can go wrong reading a robot: its URDF, its settings, its meshes and
/// SRDF, the chain and the joints it is built from.
///
/// Variants carry the file, line, link or joint a user needs to act; none of them is ever
/// replaced by a NaN or a silent fallback.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A robot file could not be read.
    #[error("cannot read {path}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        #[source]
        source: std::io::Error,
    },
    /// The URDF parser rejected the file.
    #[error("{path}: invalid URDF")]
    Urdf {
        /// The file.
        path: PathBuf,
        /// The parser's error.
        #[source]
        source: urdf_rs::UrdfError,
    },
    /// The URDF parses but its content is wrong (a loop in its tree, a name given twice, a
    /// joint whose link is missing): the file, the line of the element, what is wrong.
    #[error("{}{}: {message}", path.display(), line.map(|l| format!(":{l}")).unwrap_or_default())]
    UrdfContent {
        /// The file.
        path: PathBuf,
        /// The line of the element at fault (`None` when it is about the whole file).
        line: Option<usize>,
        /// What is wrong.
        message: String,
    },
    /// The per-robot planner settings file is malformed (the message names line and key).
    #[error("{path}: {message}")]
    Settings {
        /// The settings file.
        path: PathBuf,
        /// The TOML parser's message, with line, column and key.
        message: String,
    },
    /// A link named in the settings does not exist in the URDF.
    #[error("link {link:?} not found in the URDF")]
    MissingLink {
        /// The missing link name.
        link: String,
    },
    /// A joint named in the settings does not exist in the chain.
    #[error("joint {joint:?} is not an actuated joint of the chain {base} -> {tip}")]
    MissingJoint {
        /// The missing joint name.
        joint: String,
        /// Base link of the chain.
        base: String,
        /// Tip link of the chain.
        tip: String,
    },
    /// The tip link is not below the base link.
    #[error("no chain from {base} to {tip}: {reason}")]
    NoChain {
        /// Base link.
        base: String,
        /// Tip link.
        tip: String,
        /// Why.
        reason: String,
    },
    /// A joint type the planner cannot model.
    #[error("joint {joint}: {reason}")]
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// Why it is refused.
        reason: String,
    },
    /// A link's numbers (its inertial, its collision shapes' sizes and origins) are not a
    /// body's: the link, and what is wrong with it.
    #[error("invalid input: link {link}: {what}")]
    BadLink {
        /// The link.
        link: String,
        /// What is wrong.
        what: String,
    },
    /// An input contains NaN or infinity, or is otherwise not a valid value.
    #[error("invalid input: {what}")]
    InvalidInput {
        /// What was wrong.
        what: String,
    },
}

/// Result alias of the robot crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;
