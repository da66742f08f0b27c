//! `[layouts.NAME.shift]`: a fixed layout of the same file moved by each offset of a list, or
//! along a direction (a vector, or `"normal"`: the first frame's window normal) by each
//! distance of a list or a grid. Members are named `NAME#0`, `NAME#1`, ...

use std::collections::BTreeMap;

use anyhow::{anyhow, bail};
use nalgebra::{Rotation3, Vector3};
use robot::obstacles::LayoutSpec;
use serde::Deserialize;

use super::family::Generated;
use super::random::MAX_MEMBERS;

/// A shift direction: a vector, or the base layout's first frame normal.
#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub enum Direction {
    /// `"normal"`.
    Named(String),
    /// A vector (normalised).
    Vector([f64; 3]),
}

/// `[layouts.NAME.shift]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShiftFamily {
    /// The fixed layout of this file that is moved.
    pub base: String,
    /// Offsets, one layout each [m].
    #[serde(default)]
    pub offsets_m: Option<Vec<[f64; 3]>>,
    /// Direction of the shifts (with `distances_m` or `from_m`/`to_m`/`step_m`).
    #[serde(default)]
    pub direction: Option<Direction>,
    /// Distances along `direction` [m].
    #[serde(default)]
    pub distances_m: Option<Vec<f64>>,
    /// First distance of a grid [m].
    #[serde(default)]
    pub from_m: Option<f64>,
    /// Last distance of a grid [m] (included when on the grid).
    #[serde(default)]
    pub to_m: Option<f64>,
    /// Grid step [m].
    #[serde(default)]
    pub step_m: Option<f64>,
}

impl ShiftFamily {
    /// The shifted copies `NAME#0 ..` of the base layout.
    ///
    /// # Errors
    /// An unknown base layout, neither offsets nor a direction, an empty list, a bad grid.
    pub fn generate(
        &self,
        name: &str,
        fixed: &BTreeMap<String, LayoutSpec>,
        at: &dyn Fn(&str) -> String,
    ) -> anyhow::Result<Vec<Generated>> {
        let base = fixed
            .get(&self.base)
            .ok_or_else(|| anyhow!("{}: no fixed layout {:?} in this file", at("base"), self.base))?;
        let offsets: Vec<Vector3<f64>> = match (&self.offsets_m, &self.direction) {
            (Some(list), None) => list.iter().map(|o| Vector3::from(*o)).collect(),
            (None, Some(direction)) => {
                let d = match direction {
                    Direction::Vector(v) => Vector3::from(*v),
                    Direction::Named(s) if s == "normal" => {
                        let f = base.frames.first().ok_or_else(|| {
                            anyhow!("{}: \"normal\" needs a frame in layout {:?}", at("direction"), self.base)
                        })?;
                        Rotation3::from_euler_angles(f.rpy_rad[0], f.rpy_rad[1], f.rpy_rad[2]) * Vector3::z()
                    }
                    Direction::Named(s) => {
                        bail!("{}: {s:?} is neither \"normal\" nor a vector", at("direction"))
                    }
                };
                if !(d.norm() > 1e-9) {
                    bail!("{}: must not be zero", at("direction"));
                }
                let d = d.normalize();
                let distances: Vec<f64> = match (&self.distances_m, self.from_m, self.to_m, self.step_m) {
                    (Some(list), None, None, None) => list.clone(),
                    (None, Some(from), Some(to), Some(step)) => {
                        if !(step > 0.0 && from <= to && from.is_finite() && to.is_finite()) {
                            bail!(
                                "{}: need from_m <= to_m and step_m > 0, got {from}, {to}, {step}",
                                at("step_m")
                            );
                        }
                        // Counted before anything is allocated: a tiny step would ask for
                        // billions of layouts.
                        let n = ((to - from) / step + 1e-9).floor();
                        if !(n < MAX_MEMBERS as f64) {
                            bail!(
                                "{}: from_m = {from} to to_m = {to} in steps of {step} m is {n:.0} layouts, more than a family may hold ({MAX_MEMBERS}: each is classified on its own map before anything runs); take a larger step_m",
                                at("step_m")
                            );
                        }
                        (0..=n as usize).map(|k| from + k as f64 * step).collect()
                    }
                    _ => bail!("{}: give `distances_m`, or `from_m`, `to_m` and `step_m`", at("direction")),
                };
                distances.iter().map(|s| d * *s).collect()
            }
            _ => bail!("{}: give either `offsets_m` or `direction` (with its distances)", at("base")),
        };
        if offsets.is_empty() {
            bail!("{}: the family is empty", at("base"));
        }
        if offsets.len() > MAX_MEMBERS {
            bail!(
                "{}: {} layouts is more than a family may hold ({MAX_MEMBERS}: each is classified on its own map before anything runs); split the study into files",
                at("base"),
                offsets.len()
            );
        }
        offsets
            .iter()
            .enumerate()
            .map(|(k, o)| {
                let mut spec = base.clone();
                for b in &mut spec.boxes {
                    b.centre_m = (Vector3::from(b.centre_m) + o).into();
                }
                for f in &mut spec.frames {
                    f.centre_m = (Vector3::from(f.centre_m) + o).into();
                }
                for m in &mut spec.meshes {
                    m.centre_m = (Vector3::from(m.centre_m) + o).into();
                }
                let obstacles = spec.build().map_err(|e| anyhow!("{}: {e}", at("base")))?;
                Ok(Generated { name: format!("{name}#{k}"), spec, obstacles })
            })
            .collect()
    }
}
