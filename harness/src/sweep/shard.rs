//! Splitting a sweep into shards: a deterministic partition of the expanded run list,
//! balanced by expected cost, so that a Slurm job array can run the pieces independently.
//!
//! Every shard expands the same scenarios with the same filter into the same run list, then
//! keeps its own part: the runs are dealt, most expensive first (ties by key), each to the
//! shard with the least expected work so far (ties to the lowest index). The result depends
//! only on the run list and the shard count, never on the machine or the order of arrival.

use std::fmt;
use std::str::FromStr;

use super::plan::RunPlan;
use crate::scenario::Mode;
use crate::scenario::Scenario;

/// Shard `index` of `count` (1-based, as written on the command line: `--shard 2/3`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// Which shard, 1..=count.
    pub index: usize,
    /// How many shards.
    pub count: usize,
}

impl Shard {
    /// The whole sweep as one shard.
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (k, n) =
            s.split_once('/').ok_or_else(|| format!("--shard {s:?} is not K/N (for example 2/3)"))?;
        let parse = |v: &str, what: &str| {
            v.trim()
                .parse::<usize>()
                .map_err(|_| format!("--shard {s:?}: {what} {v:?} is not a whole number"))
        };
        let (index, count) = (parse(k, "K")?, parse(n, "N")?);
        if count == 0 || index == 0 || index > count {
            return Err(format!("--shard {s:?}: need 1 <= K <= N"));
        }
        Ok(Shard { index, count })
    }
}

/// Relative cost of a kinematic run against a physics run of the same length (exact
/// integration instead of rapier steps; the planning and the clearance checks remain).
pub const KINEMATIC_COST: f64 = 0.2;

/// Expected cost of a run, in physics steps: the path's duration over the physics step,
/// times [`KINEMATIC_COST`] for kinematic runs.
pub fn expected_cost(plan: &RunPlan, scenarios: &[Scenario]) -> f64 {
    let steps = scenarios[plan.scenario].task_paths[plan.task.path].duration_s() / plan.sim.dt_s;
    match plan.mode {
        Mode::Physics => steps,
        Mode::Kinematic => steps * KINEMATIC_COST,
    }
}

/// The shard (0-based) of every plan, for `count` shards, by longest-expected-first dealing.
pub fn assign(plans: &[RunPlan], scenarios: &[Scenario], count: usize) -> Vec<usize> {
    let count = count.max(1);
    let mut order: Vec<usize> = (0..plans.len()).collect();
    let cost: Vec<f64> = plans.iter().map(|p| expected_cost(p, scenarios)).collect();
    order.sort_by(|&a, &b| cost[b].total_cmp(&cost[a]).then_with(|| plans[a].key.cmp(&plans[b].key)));
    let mut load = vec![0.0f64; count];
    let mut shard_of = vec![0; plans.len()];
    for i in order {
        let target =
            (0..count).min_by(|&a, &b| load[a].total_cmp(&load[b]).then(a.cmp(&b))).expect("count >= 1");
        load[target] += cost[i];
        shard_of[i] = target;
    }
    shard_of
}

/// The plans of `shard`, in key order.
pub fn select(plans: Vec<RunPlan>, scenarios: &[Scenario], shard: Shard) -> Vec<RunPlan> {
    if shard.count == 1 {
        return plans;
    }
    let shard_of = assign(&plans, scenarios, shard.count);
    plans.into_iter().zip(shard_of).filter(|(_, s)| *s + 1 == shard.index).map(|(p, _)| p).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shard_parses_and_refuses_nonsense() {
        assert_eq!("2/3".parse::<Shard>().unwrap(), Shard { index: 2, count: 3 });
        for bad in ["3", "0/3", "4/3", "a/3", "1/0", "-1/2"] {
            let err = bad.parse::<Shard>().unwrap_err();
            assert!(err.contains(bad), "{bad}: {err}");
        }
        assert_eq!(Shard { index: 1, count: 4 }.to_string(), "1/4");
    }
}
