//! The search space of a tune: what values one parameter may take (a range, log-scaled or
//! whole numbers, or a list of choices), a value at a point of the unit interval, and the grid
//! of the grid sampler. Does not: read the tune file (`super::spec`) or sample
//! (`super::sampler`).

use planner::methods::{TunableKind, TunableValue};

/// The values one parameter may take.
#[derive(Clone, Debug, PartialEq)]
pub enum Domain {
    /// A range `[min, max]`, log-scaled or whole numbers when asked.
    Range {
        /// Smallest value.
        min: f64,
        /// Largest value.
        max: f64,
        /// Sampled uniformly in the logarithm.
        log: bool,
        /// Whole numbers only.
        integer: bool,
    },
    /// A list of values.
    Choices(Vec<TunableValue>),
}

/// One parameter of the search space.
#[derive(Clone, Debug, PartialEq)]
pub struct Param {
    /// The `[method]` key.
    pub key: String,
    /// Its kind of value.
    pub kind: TunableKind,
    /// What it may take.
    pub domain: Domain,
}

impl Param {
    /// The value at `u` in [0, 1) of the domain (uniform in the log for `log` ranges).
    pub fn at(&self, u: f64) -> TunableValue {
        match &self.domain {
            Domain::Range { min, max, log, integer } => {
                if *integer {
                    let span = max - min + 1.0;
                    let k = (min + (u * span).floor()).min(*max);
                    if self.kind == TunableKind::Real {
                        TunableValue::Real(k)
                    } else {
                        TunableValue::Integer(k as i64)
                    }
                } else if *log {
                    TunableValue::Real((min.ln() + u * (max.ln() - min.ln())).exp().clamp(*min, *max))
                } else {
                    TunableValue::Real((min + u * (max - min)).clamp(*min, *max))
                }
            }
            Domain::Choices(c) => c[((u * c.len() as f64).floor() as usize).min(c.len() - 1)].clone(),
        }
    }

    /// The value as a number for figures and the model (choices by their index).
    pub fn number(&self, v: &TunableValue) -> f64 {
        match (v, &self.domain) {
            (TunableValue::Real(x), _) => *x,
            (TunableValue::Integer(x), _) => *x as f64,
            (other, Domain::Choices(c)) => c.iter().position(|x| x == other).unwrap_or(0) as f64,
            (TunableValue::Bool(b), _) => f64::from(u8::from(*b)),
            (TunableValue::Choice(_), _) => 0.0,
        }
    }

    /// Whether the parameter is drawn on a log scale.
    pub fn is_log(&self) -> bool {
        matches!(self.domain, Domain::Range { log: true, .. })
    }

    /// Where `v` lies at an end of a range: within [`EDGE_SHARE`] of it (in the range's own
    /// coordinate, the log for `log` ranges), or on it for whole numbers; `None` inside, and
    /// for choices. A best value at an end says the optimum may lie beyond the range.
    pub fn at_edge(&self, v: &TunableValue) -> Option<&'static str> {
        let Domain::Range { min, max, log, integer } = self.domain else { return None };
        let x = self.number(v);
        let (lo, hi, x) =
            if log { (min.ln(), max.ln(), x.max(f64::MIN_POSITIVE).ln()) } else { (min, max, x) };
        let tolerance = if integer { 0.0 } else { EDGE_SHARE * (hi - lo) };
        if x <= lo + tolerance {
            Some("lower")
        } else if x >= hi - tolerance {
            Some("upper")
        } else {
            None
        }
    }
}

/// How near an end of its range a best value counts as at it, as a share of the range.
pub const EDGE_SHARE: f64 = 0.02;

/// One note per parameter of `space` whose value in `values` lies at an end of its range
/// ([`Param::at_edge`]): `KEY = V is at the upper end of its range [min, max]: ...`.
pub fn edge_notes(space: &[Param], values: &[TunableValue]) -> Vec<String> {
    space
        .iter()
        .zip(values)
        .filter_map(|(p, v)| {
            let end = p.at_edge(v)?;
            let Domain::Range { min, max, .. } = p.domain else { return None };
            Some(format!(
                "{} = {v} is at the {end} end of its range [{min}, {max}]: the best may lie beyond it; widen the range to see",
                p.key
            ))
        })
        .collect()
}

/// The grid of one parameter: `n` values evenly spread over the range (in the log for `log`
/// ranges; whole numbers once each), or every choice.
pub fn grid_values(p: &Param, n: usize) -> Vec<TunableValue> {
    match &p.domain {
        Domain::Choices(c) => c.clone(),
        Domain::Range { min, max, log, integer } => {
            let at = |k: usize| {
                let f = k as f64 / (n - 1) as f64;
                if *log { (min.ln() + f * (max.ln() - min.ln())).exp() } else { min + f * (max - min) }
            };
            if *integer {
                let mut v: Vec<i64> = (0..n).map(|k| at(k).round() as i64).collect();
                v.dedup();
                v.into_iter().map(|k| whole(p, k as f64)).collect()
            } else {
                (0..n).map(|k| TunableValue::Real(at(k).clamp(*min, *max))).collect()
            }
        }
    }
}

/// Points of the grid sampler: the product of every parameter's grid.
pub fn grid_size(space: &[Param], n: usize) -> usize {
    space.iter().map(|p| grid_values(p, n).len()).product()
}

/// A whole number as a value of `p`'s kind (a real for `integer = true` on a real key).
pub fn whole(p: &Param, k: f64) -> TunableValue {
    if p.kind == TunableKind::Real { TunableValue::Real(k) } else { TunableValue::Integer(k as i64) }
}
