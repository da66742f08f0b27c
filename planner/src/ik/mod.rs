//! Closed-form inverse kinematics with a redundancy parameter (DESIGN 3.4).
//!
//! With the redundancy joint held at psi, the remaining six joints form a 6R chain with two
//! intersecting axes at one end and three at the other (cp7 and the iiwa: shoulder pair and
//! spherical wrist; the Panda with J7 held: spherical shoulder and the J5/J6 pair). Such a
//! chain decouples into the paper's in-plane triangle (the distance between the two points
//! fixes the middle joint, law of cosines = Paden-Kahan subproblem 3) and two "spatial vector
//! projections" (subproblem 2 for the pair, subproblems 2 and 1 for the triple). Each step has
//! two roots, so there are eight branches, enumerated rather than guessed.

mod numeric;
mod solver;
pub mod subproblem;

use std::fmt;
use std::str::FromStr;

pub(crate) use numeric::NumericIk;
pub(crate) use solver::{IkSolver, Raw};

/// One of the eight closed-form branches: the sign choices of the shoulder, elbow and wrist
/// steps (`true` = the `+` root).
///
/// "Shoulder" is the group of joints at the base end (J1/J2 on cp7 and the iiwa, J1-J3 on the
/// Panda), "wrist" the group at the tip end, "elbow" the joint between them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Branch {
    /// Sign of the shoulder root.
    pub shoulder: bool,
    /// Sign of the elbow root.
    pub elbow: bool,
    /// Sign of the wrist root.
    pub wrist: bool,
}

impl Branch {
    /// All eight branches in a fixed order (`s+e+w+` first).
    pub const ALL: [Branch; 8] = {
        let mut all = [Branch { shoulder: true, elbow: true, wrist: true }; 8];
        let mut i = 0;
        while i < 8 {
            all[i] = Branch { shoulder: i & 4 == 0, elbow: i & 2 == 0, wrist: i & 1 == 0 };
            i += 1;
        }
        all
    };

    /// Position of this branch in [`Branch::ALL`].
    pub fn index(self) -> usize {
        (usize::from(!self.shoulder) << 2) | (usize::from(!self.elbow) << 1) | usize::from(!self.wrist)
    }
}

impl fmt::Display for Branch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = |b: bool| if b { '+' } else { '-' };
        write!(f, "s{}e{}w{}", s(self.shoulder), s(self.elbow), s(self.wrist))
    }
}

impl FromStr for Branch {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        Branch::ALL
            .into_iter()
            .find(|b| b.to_string() == text)
            .ok_or_else(|| format!("unknown branch {text:?}; expected one like s+e-w+"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn branches_round_trip_through_text_and_index() {
        for (i, b) in Branch::ALL.into_iter().enumerate() {
            assert_eq!(b.index(), i);
            assert_eq!(b.to_string().parse::<Branch>().unwrap(), b);
        }
        assert_eq!(Branch::ALL[0].to_string(), "s+e+w+");
        assert!("x".parse::<Branch>().is_err());
    }
}
