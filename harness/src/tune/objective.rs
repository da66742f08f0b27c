//! What a tune optimises and requires: objectives (a runs.csv metric aggregated over the
//! training runs, and a direction) and constraints (a comparison every training run must
//! meet). Does not: read the tune file (`super::spec`) or run anything.

use crate::run::metrics::{RUN_METRICS, is_run_metric};

/// How the training runs' values of a metric become one number.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Aggregate {
    /// The median.
    Median,
    /// The 90th percentile.
    P90,
    /// The largest.
    Max,
    /// The mean.
    Mean,
}

impl Aggregate {
    /// Its name in a tune file and in column names.
    pub fn name(self) -> &'static str {
        match self {
            Aggregate::Median => "median",
            Aggregate::P90 => "p90",
            Aggregate::Max => "max",
            Aggregate::Mean => "mean",
        }
    }

    /// The aggregate of `values` (non-empty).
    pub fn of(self, values: &[f64]) -> f64 {
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        match self {
            Aggregate::Median => crate::report::stats::quantile(&v, 0.5),
            Aggregate::P90 => crate::report::stats::quantile(&v, 0.9),
            Aggregate::Max => v[v.len() - 1],
            Aggregate::Mean => v.iter().sum::<f64>() / v.len() as f64,
        }
    }
}

/// One objective: a runs.csv metric aggregated over the training runs, and its direction.
#[derive(Clone, Debug, PartialEq)]
pub struct Objective {
    /// The metric (`crate::run::metrics::RUN_METRICS`).
    pub metric: String,
    /// Over the runs.
    pub aggregate: Aggregate,
    /// Larger is better.
    pub maximize: bool,
}

impl Objective {
    /// Its column in trials.csv (`p90_err_max_after_start_mm`).
    pub fn column(&self) -> String {
        format!("{}_{}", self.aggregate.name(), self.metric)
    }

    /// `value` with the sign that makes smaller better.
    pub fn signed(&self, value: f64) -> f64 {
        if self.maximize { -value } else { value }
    }
}

/// A comparison a constraint makes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Op {
    /// `<=`
    Le,
    /// `<`
    Lt,
    /// `>=`
    Ge,
    /// `>`
    Gt,
    /// `==`
    Eq,
}

/// A constraint every training run must meet (`contacts == 0`, `limits_respected`).
#[derive(Clone, Debug, PartialEq)]
pub struct Constraint {
    /// As written.
    pub text: String,
    /// The metric.
    pub metric: String,
    /// The comparison.
    pub op: Op,
    /// The bound.
    pub bound: f64,
}

impl Constraint {
    /// Parses `metric OP number` or a yes/no metric alone.
    ///
    /// # Errors
    /// An unknown metric, operator or number.
    pub fn parse(text: &str) -> Result<Self, String> {
        let t = text.trim();
        let ops = [("<=", Op::Le), (">=", Op::Ge), ("==", Op::Eq), ("<", Op::Lt), (">", Op::Gt)];
        let found = ops.iter().find_map(|(s, op)| t.split_once(s).map(|(a, b)| (a.trim(), *op, b.trim())));
        let known = || {
            format!("the metrics are {}", RUN_METRICS.iter().map(|(k, _)| *k).collect::<Vec<_>>().join(", "))
        };
        let (metric, op, bound) = match found {
            Some((m, op, b)) => {
                let bound = match b {
                    "true" => 1.0,
                    "false" => 0.0,
                    b => b.parse::<f64>().map_err(|_| {
                        format!("constraint {text:?}: {b:?} is not a number (expected METRIC <= NUMBER)")
                    })?,
                };
                (m, op, bound)
            }
            None if t.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') && !t.is_empty() => {
                match RUN_METRICS.iter().find(|(k, _)| *k == t) {
                    Some((_, true)) => (t, Op::Eq, 1.0),
                    Some((_, false)) => {
                        return Err(format!(
                            "constraint {text:?}: {t} is a number, not yes/no; write e.g. \"{t} <= 0\""
                        ));
                    }
                    None => return Err(format!("constraint {text:?}: unknown metric {t:?}; {}", known())),
                }
            }
            None => {
                return Err(format!(
                    "constraint {text:?} does not parse: expected METRIC OP NUMBER (OP one of <=, <, >=, >, ==) or a yes/no metric (completed, collision_free, limits_respected)"
                ));
            }
        };
        if !is_run_metric(metric) {
            return Err(format!("constraint {text:?}: unknown metric {metric:?}; {}", known()));
        }
        Ok(Self { text: t.to_string(), metric: metric.to_string(), op, bound })
    }

    /// Whether a run with `value` (`None`: not measured, a failed run) meets it.
    pub fn holds(&self, value: Option<f64>) -> bool {
        let Some(v) = value else { return false };
        match self.op {
            Op::Le => v <= self.bound,
            Op::Lt => v < self.bound,
            Op::Ge => v >= self.bound,
            Op::Gt => v > self.bound,
            Op::Eq => v == self.bound,
        }
    }
}
