//! Bands of the feasibility map: the feasible cells a psi that moves continuously with time can
//! follow, the start chosen for the whole turn, and the class of a layout with its proof.
//!
//! A band is followed forwards in time: from a set of feasible psi samples at one instant, the
//! next instant's reachable samples are the feasible ones that share a sample with it, grown
//! along psi through feasible neighbours (psi may move anywhere inside a connected interval
//! within one instant step, as a method's psi does at a bounded rate only approximately: the
//! instants are a few tenths of a second apart). A start runs around the turn when its band
//! reaches the last instant.

use super::{Cell, FeasibilityMap};
use crate::ik::Branch;

/// How [`FeasibilityMap::choose_widest_start`] rates equal starts: `(band, psi sample)` to a
/// pair compared in order (larger wins), `None` for a start that is no candidate.
pub type TieBreak<'a> = dyn Fn(&Band, usize) -> Option<(f64, f64)> + 'a;

/// The cells a band reaches, instant by instant, on one branch map.
#[derive(Clone, Debug, PartialEq)]
pub struct Band {
    /// The branch.
    pub branch: Branch,
    /// `reach[k][j]`: sample `j` of instant `k` is in the band (empty rows after its end; for
    /// a band that runs around, only the samples from which the end is reachable).
    pub reach: Vec<Vec<bool>>,
    /// The last instant it reaches.
    pub last: usize,
}

/// How a layout stands for the whole turn, from the map.
#[derive(Clone, Debug, PartialEq)]
pub enum Verdict {
    /// The start psi, held, stays feasible all along.
    Free,
    /// A band runs around the turn from the start, and the start psi, held, leaves it.
    Blocking {
        /// First instant at which the held start psi is excluded [s].
        first_blocked_s: f64,
        /// What excludes it there (`Cell::describe`).
        cause: String,
    },
    /// No band runs around the turn.
    Infeasible {
        /// Where the longest band closes [s] (0: nothing is feasible at P1).
        at_s: f64,
        /// Why, with the time, segment and causes.
        reason: String,
    },
}

/// The start the map chooses: a branch and a psi at P1 whose band runs around the turn.
#[derive(Clone, Debug, PartialEq)]
pub struct MapStart {
    /// The branch.
    pub branch: Branch,
    /// Psi at P1 [rad] (a sample of the map's grid; the methods refine it exactly).
    pub psi_rad: f64,
    /// Its band.
    pub band: Band,
    /// Its score: the smallest joint-limit margin along the band from it [rad].
    pub margin_rad: f64,
}

impl FeasibilityMap {
    fn feasible(&self, b: Branch, k: usize, j: usize) -> bool {
        self.cell(b, k, j) == Cell::Feasible
    }

    /// Whether samples `j` and `j + 1` of instant `k` are feasible and one IK family.
    fn psi_joined(&self, b: Branch, k: usize, j: usize) -> bool {
        self.branch_map(b).is_ok_and(|m| m.psi_joined[k * self.psi_rad.len() + j])
    }

    /// Whether instants `k` and `k + 1` of sample `j` are feasible and one IK family.
    fn time_joined(&self, b: Branch, k: usize, j: usize) -> bool {
        self.branch_map(b).is_ok_and(|m| m.time_joined[k * self.psi_rad.len() + j])
    }

    /// Grows `row` (a set of samples of instant `k`) along psi through feasible samples of
    /// the same IK family, inside `within` when given.
    fn grow(&self, b: Branch, k: usize, row: &mut [bool], within: Option<&[bool]>) {
        let n = row.len();
        let allowed = |j: usize| within.is_none_or(|w| w[j]);
        for j in 1..n {
            if row[j - 1] && !row[j] && allowed(j) && self.psi_joined(b, k, j - 1) {
                row[j] = true;
            }
        }
        for j in (0..n - 1).rev() {
            if row[j + 1] && !row[j] && allowed(j) && self.psi_joined(b, k, j) {
                row[j] = true;
            }
        }
    }

    /// The band of `b` from the feasible samples `seed` of instant 0.
    pub fn band_from(&self, b: Branch, seed: &[usize]) -> Band {
        let n = self.psi_rad.len();
        let mut first = vec![false; n];
        for &j in seed {
            first[j] = self.feasible(b, 0, j);
        }
        self.grow(b, 0, &mut first, None);
        let mut reach = vec![first];
        let mut last = 0;
        for k in 1..self.times_s.len() {
            let prev = &reach[k - 1];
            let mut row: Vec<bool> = (0..n).map(|j| prev[j] && self.time_joined(b, k - 1, j)).collect();
            self.grow(b, k, &mut row, None);
            let any = row.iter().any(|x| *x);
            reach.push(row);
            if !any {
                break;
            }
            last = k;
        }
        reach.resize(self.times_s.len(), vec![false; n]);
        // A band that runs around keeps only the cells from which the end is still reachable:
        // a method that takes a dead end (a region that closes before the turn ends) must later
        // cross infeasible psi to get out.
        if last + 1 == self.times_s.len() {
            for k in (0..last).rev() {
                let mut row: Vec<bool> =
                    (0..n).map(|j| reach[k][j] && reach[k + 1][j] && self.time_joined(b, k, j)).collect();
                self.grow(b, k, &mut row, Some(&reach[k]));
                reach[k] = row;
            }
        }
        Band { branch: b, reach, last }
    }

    /// Whether `band` runs to the end of the turn.
    pub fn runs_around(&self, band: &Band) -> bool {
        band.last + 1 == self.times_s.len() && band.reach[0].iter().any(|x| *x)
    }

    /// Every band that starts at P1: one per feasible interval of one IK family of each branch
    /// at instant 0.
    pub fn start_bands(&self) -> Vec<Band> {
        let n = self.psi_rad.len();
        let mut out = Vec::new();
        for b in self.startable() {
            let mut j = 0;
            while j < n {
                if self.feasible(b, 0, j) {
                    let start = j;
                    while j + 1 < n && self.psi_joined(b, 0, j) {
                        j += 1;
                    }
                    j += 1;
                    out.push(self.band_from(b, &(start..j).collect::<Vec<_>>()));
                } else {
                    j += 1;
                }
            }
        }
        out
    }

    /// The first instant index at which psi sample `j`, held, leaves `band`.
    pub fn held_until(&self, band: &Band, j: usize) -> Option<usize> {
        (0..self.times_s.len()).find(|&k| !band.reach[k][j])
    }

    /// The start for the whole turn: among the psi samples at P1 whose band runs around the
    /// turn, the one `score` rates highest (`None` from `score`: not a candidate), the first of
    /// equals. `None` when no band runs around.
    pub fn choose_start(&self, score: &dyn Fn(&Band, usize) -> Option<f64>) -> Option<MapStart> {
        let mut best: Option<MapStart> = None;
        for band in self.start_bands().into_iter().filter(|b| self.runs_around(b)) {
            for j in (0..self.psi_rad.len()).filter(|&j| band.reach[0][j]) {
                let Some(m) = score(&band, j) else { continue };
                if best.as_ref().is_none_or(|s| m > s.margin_rad) {
                    best = Some(MapStart {
                        branch: band.branch,
                        psi_rad: self.psi_rad[j],
                        band: band.clone(),
                        margin_rad: m,
                    });
                }
            }
        }
        best
    }

    /// The start with the largest psi margin over the whole turn: for every sample at P1 of
    /// every band that runs around, the largest margin a psi from it can keep to the band's
    /// edges (an excluded cell, a seam between IK families, the end of the joint's range) at
    /// every instant of the turn while moving at most one psi sample per instant (the margin
    /// of a psi path is its smallest distance to an edge, in samples, over the turn: a widest
    /// path, found backwards from the end). Among the samples with the largest such margin,
    /// the one whose psi, held, keeps the largest margin (what `cp` and `common` do until an
    /// obstacle or a limit moves them), then the one `tie` rates highest (`None`: not a
    /// candidate; the first of equals). `None` when no band runs around or no psi path of that
    /// rate does.
    pub fn choose_widest_start(&self, tie: &TieBreak<'_>) -> Option<MapStart> {
        let bands: Vec<(Band, Vec<usize>)> = self
            .start_bands()
            .into_iter()
            .filter(|b| self.runs_around(b))
            .map(|b| {
                let w = self.widest(&b);
                (b, w)
            })
            .collect();
        let top = bands.iter().flat_map(|(_, w)| w.iter().copied()).max().filter(|m| *m > 0)?;
        let held: Vec<Vec<usize>> = bands.iter().map(|(b, _)| self.held_margins(b)).collect();
        let top_held = bands
            .iter()
            .zip(&held)
            .flat_map(|((_, w), h)| w.iter().zip(h).filter(|(w, _)| **w == top).map(|(_, h)| *h))
            .max()
            .unwrap_or(0);
        let step = self.psi_rad[1] - self.psi_rad[0];
        let mut best: Option<((f64, f64), MapStart)> = None;
        for ((band, widest), held) in bands.iter().zip(&held) {
            for j in (0..self.psi_rad.len()).filter(|&j| widest[j] == top && held[j] == top_held) {
                let Some(t) = tie(band, j) else { continue };
                if best.as_ref().is_none_or(|(b, _)| t.0 > b.0 || (t.0 == b.0 && t.1 > b.1)) {
                    let start = MapStart {
                        branch: band.branch,
                        psi_rad: self.psi_rad[j],
                        band: band.clone(),
                        margin_rad: top as f64 * step,
                    };
                    best = Some((t, start));
                }
            }
        }
        best.map(|(_, s)| s)
    }

    /// Per psi sample at P1, the smallest distance in samples to an edge of `band` that the
    /// sample, held, keeps over the whole turn (0: it leaves the band).
    pub fn held_margins(&self, band: &Band) -> Vec<usize> {
        let n = self.psi_rad.len();
        let mut m = self.edge_distances(band.branch, 0, &band.reach[0]);
        for k in 1..self.times_s.len() {
            let d = self.edge_distances(band.branch, k, &band.reach[k]);
            for j in 0..n {
                m[j] = if self.time_joined(band.branch, k - 1, j) { m[j].min(d[j]) } else { 0 };
            }
        }
        m
    }

    /// Per psi sample at P1, the widest margin a psi path from it keeps over the whole turn
    /// on `band`, in samples (0: not on the band, or no such path at one sample per instant).
    pub fn widest(&self, band: &Band) -> Vec<usize> {
        let (n_t, n) = (self.times_s.len(), self.psi_rad.len());
        let b = band.branch;
        let mut v = self.edge_distances(b, n_t - 1, &band.reach[n_t - 1]);
        for k in (0..n_t - 1).rev() {
            let d = self.edge_distances(b, k, &band.reach[k]);
            let mut here = vec![0; n];
            for j in (0..n).filter(|&j| band.reach[k][j]) {
                // Psi moves at most one sample within the instant, inside its run, then on.
                let lower = (j > 0 && self.psi_joined(b, k, j - 1) && band.reach[k][j - 1]).then(|| j - 1);
                let upper = (j + 1 < n && self.psi_joined(b, k, j) && band.reach[k][j + 1]).then_some(j + 1);
                let onwards = [Some(j), lower, upper]
                    .into_iter()
                    .flatten()
                    .filter(|&i| band.reach[k + 1][i] && self.time_joined(b, k, i))
                    .map(|i| v[i])
                    .max()
                    .unwrap_or(0);
                here[j] = d[j].min(onwards);
            }
            v = here;
        }
        v
    }

    /// Per sample of `row` (instant `k`), its distance in samples to the nearest edge of its
    /// run (a sample outside `row`, a seam, the end of the range): 1 at the run's ends, 0
    /// outside.
    fn edge_distances(&self, b: Branch, k: usize, row: &[bool]) -> Vec<usize> {
        let n = row.len();
        let mut d = vec![0; n];
        let mut j = 0;
        while j < n {
            if !row[j] {
                j += 1;
                continue;
            }
            let lo = j;
            while j + 1 < n && row[j + 1] && self.psi_joined(b, k, j) {
                j += 1;
            }
            for (i, di) in d.iter_mut().enumerate().take(j + 1).skip(lo) {
                *di = (i - lo).min(j - i) + 1;
            }
            j += 1;
        }
        d
    }

    /// The sample of branch map `b` at P1 that stands for a start at `psi`: the nearest psi
    /// sample if it is feasible, else the nearer feasible of its two neighbours (a start moved
    /// to the edge of an obstacle lies between a blocked and a clear sample).
    pub fn start_sample(&self, b: Branch, psi: f64) -> Option<usize> {
        let j = self.psi_index(psi);
        let mut candidates = vec![j];
        candidates
            .extend([j.checked_sub(1), (j + 1 < self.psi_rad.len()).then_some(j + 1)].into_iter().flatten());
        candidates
            .into_iter()
            .filter(|&i| self.feasible(b, 0, i))
            .min_by(|x, y| (self.psi_rad[*x] - psi).abs().total_cmp(&(self.psi_rad[*y] - psi).abs()))
    }

    /// The band from a start at `psi` on `branch` ([`FeasibilityMap::start_sample`]).
    pub fn band_at(&self, branch: Branch, psi: f64) -> Option<Band> {
        self.branch_map(branch).ok()?;
        let j = self.start_sample(branch, psi)?;
        Some(self.band_from(branch, &[j]))
    }

    /// Why a band ends: the time and segment of the first instant it does not reach, and the
    /// causes of the samples there it would have needed (its last interval, one sample wider).
    pub fn why_it_ends(&self, band: &Band) -> (f64, String) {
        let k = (band.last + 1).min(self.times_s.len() - 1);
        let n = self.psi_rad.len();
        let row = &band.reach[band.last];
        let (lo, hi) = match (row.iter().position(|x| *x), row.iter().rposition(|x| *x)) {
            (Some(a), Some(b)) => (a.saturating_sub(1), (b + 1).min(n - 1)),
            _ => (0, n - 1),
        };
        let mut causes: Vec<Cell> = (lo..=hi)
            .map(|j| self.cell(band.branch, k, j))
            .filter(|c| *c != Cell::Feasible && *c != Cell::Unknown)
            .collect();
        causes.sort();
        causes.dedup();
        let words: Vec<String> = causes.iter().map(|c| c.as_verb(self)).collect();
        let t = self.times_s[k];
        (
            t,
            format!(
                "at {} on branch {}: every psi it could reach ({:.2} to {:.2} rad) {}",
                self.place(t),
                band.branch,
                self.psi_rad[lo],
                self.psi_rad[hi],
                if words.is_empty() { "is out of the map's reach".into() } else { words.join(" or ") }
            ),
        )
    }

    /// The class of the layout from the map and the start the methods take (`start`, when a
    /// band runs around the turn).
    pub fn verdict(&self, start: Option<&MapStart>) -> Verdict {
        let Some(start) = start else {
            let bands = self.start_bands();
            let Some(longest) = bands.iter().max_by_key(|b| b.last) else {
                let causes = self.causes_at_start();
                return Verdict::Infeasible {
                    at_s: 0.0,
                    reason: format!(
                        "the start is blocked: at P1 ({}) every psi on every branch {causes}",
                        self.place(0.0)
                    ),
                };
            };
            let (at_s, why) = self.why_it_ends(longest);
            return Verdict::Infeasible {
                at_s,
                reason: format!("no band of feasible psi runs around the turn; the longest closes {why}"),
            };
        };
        let j = self.psi_index(start.psi_rad);
        match self.held_until(&start.band, j) {
            None => Verdict::Free,
            Some(k) => Verdict::Blocking {
                first_blocked_s: self.times_s[k],
                cause: self.cell(start.band.branch, k, j).describe(self),
            },
        }
    }

    /// The causes at P1 over every branch and psi, in words.
    fn causes_at_start(&self) -> String {
        let mut causes: Vec<Cell> = self
            .startable()
            .into_iter()
            .flat_map(|b| (0..self.psi_rad.len()).map(move |j| (b, j)))
            .map(|(b, j)| self.cell(b, 0, j))
            .filter(|c| *c != Cell::Unknown && *c != Cell::Feasible)
            .chain(self.start_causes())
            .collect();
        causes.sort();
        causes.dedup();
        if causes.is_empty() {
            return "has no IK".into();
        }
        causes.iter().map(|c| c.as_verb(self)).collect::<Vec<_>>().join(" or ")
    }

    /// Whether `psi` at `t` lies on `band`, to one psi step (the sample nearest it or a
    /// neighbour is in the band at the instant at or after `t`).
    pub fn on_band(&self, band: &Band, t: f64, psi: f64) -> bool {
        let k = self.time_index_after(t);
        let j = self.psi_index(psi);
        let row = &band.reach[k];
        row[j] || (j > 0 && row[j - 1]) || (j + 1 < row.len() && row[j + 1])
    }

    /// The psi a method holding `psi_prev` should take at `t` to stay in `band`: `psi_prev`
    /// when the band holds it at the instants around `t`, else the band's nearest sample there
    /// (`None` past the band's end).
    pub fn follow(&self, band: &Band, t: f64, psi_prev: f64) -> Option<f64> {
        let k = self.time_index_after(t);
        let k0 = k.saturating_sub(1);
        let row = &band.reach[k];
        let j = self.psi_index(psi_prev);
        if row[j] && ((self.times_s[k] - t).abs() < 1e-9 || band.reach[k0][j]) {
            return Some(psi_prev);
        }
        (0..row.len())
            .filter(|&i| row[i])
            .min_by(|a, b| {
                (self.psi_rad[*a] - psi_prev).abs().total_cmp(&(self.psi_rad[*b] - psi_prev).abs())
            })
            .map(|i| self.psi_rad[i])
    }
}

impl Verdict {
    /// The verdict's reason in words (empty for a free layout).
    pub fn reason(&self) -> String {
        match self {
            Verdict::Free => String::new(),
            Verdict::Blocking { first_blocked_s, cause } => {
                format!("the start psi, held, is blocked from t = {first_blocked_s:.2} s by {cause}")
            }
            Verdict::Infeasible { reason, .. } => reason.clone(),
        }
    }
}
