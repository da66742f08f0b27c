//! Physics simulation of the arm (rapier3d-f64 multibody). Not built yet: see issue 4.
//!
//! Does: nothing so far; the crate exists so that the workspace layout of DESIGN section 2
//! is in place. Does not: plan.
#![deny(missing_docs)]
