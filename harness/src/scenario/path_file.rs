//! A `path = "file"` task's CSV: one point a row, `x_m,y_m,z_m` and optionally
//! `roll_rad,pitch_rad,yaw_rad` (URDF rpy), as a CAD package exports a seam.
//!
//! Why a reader of its own: every row is checked where it is (its line number in the message),
//! a header is optional, and the file goes through the bounded reader like every other input.

use std::path::Path;

use anyhow::{anyhow, bail};
use nalgebra::{Rotation3, Vector3};

/// Most points a path file may hold: a seam of a million points is a point cloud, not a path.
pub const MAX_POINTS: usize = 100_000;

/// The points of a path file, and their orientations when every row gives one.
#[derive(Clone, Debug, PartialEq)]
pub struct PathPoints {
    /// Positions [m].
    pub points: Vec<Vector3<f64>>,
    /// Orientations, one per point, when the file has six columns.
    pub rotations: Option<Vec<Rotation3<f64>>>,
}

/// Reads `path` (shown as `shown` in messages).
///
/// # Errors
/// The file unreadable, a row that is not three or six numbers (or differs from the first in
/// its count), a number that is not finite or beyond [`super::circle::TASK_EXTENT_M`], fewer
/// than two points, more than [`MAX_POINTS`]: each naming the file and its line.
pub fn read(path: &Path, shown: &str) -> anyhow::Result<PathPoints> {
    let text =
        robot::files::read_text(path, robot::files::TEXT_LIMIT).map_err(|e| anyhow!("{shown}: {e}"))?;
    let mut points = Vec::new();
    let mut rotations = Vec::new();
    let mut columns = None;
    for (i, line) in text.lines().enumerate() {
        let at = || format!("{shown}:{}", i + 1);
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        if columns.is_none()
            && cells.first().is_some_and(|c| c.starts_with(|ch: char| ch.is_ascii_alphabetic()))
        {
            let names = cells.join(",");
            if names != "x_m,y_m,z_m" && names != "x_m,y_m,z_m,roll_rad,pitch_rad,yaw_rad" {
                bail!(
                    "{}: header {names:?}: expected x_m,y_m,z_m or x_m,y_m,z_m,roll_rad,pitch_rad,yaw_rad",
                    at()
                );
            }
            columns = Some(cells.len());
            continue;
        }
        let values: Vec<f64> = cells
            .iter()
            .enumerate()
            .map(|(k, c)| {
                c.parse::<f64>().map_err(|_| anyhow!("{}: column {}: {c:?} is not a number", at(), k + 1))
            })
            .collect::<anyhow::Result<_>>()?;
        if values.len() != 3 && values.len() != 6 {
            bail!(
                "{}: {} values; a row is x_m,y_m,z_m or x_m,y_m,z_m,roll_rad,pitch_rad,yaw_rad",
                at(),
                values.len()
            );
        }
        if *columns.get_or_insert(values.len()) != values.len() {
            bail!("{}: {} values where the file's rows have {}", at(), values.len(), columns.unwrap_or(0));
        }
        if let Some(v) = values.iter().find(|v| !v.is_finite() || v.abs() > super::circle::TASK_EXTENT_M) {
            bail!("{}: {v} must be a finite number within {} m", at(), super::circle::TASK_EXTENT_M);
        }
        if points.len() == MAX_POINTS {
            bail!("{}: more than {MAX_POINTS} points", at());
        }
        points.push(Vector3::new(values[0], values[1], values[2]));
        if values.len() == 6 {
            rotations.push(Rotation3::from_euler_angles(values[3], values[4], values[5]));
        }
    }
    if points.len() < 2 {
        bail!("{shown}: {} point(s); a path needs at least two", points.len());
    }
    let rotations = (rotations.len() == points.len()).then_some(rotations);
    Ok(PathPoints { points, rotations })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read_text(text: &str) -> anyhow::Result<PathPoints> {
        static NEXT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let k = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!("path_file_{}_{k}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("seam.csv");
        std::fs::write(&file, text).unwrap();
        let out = read(&file, "seam.csv");
        std::fs::remove_dir_all(&dir).ok();
        out
    }

    #[test]
    fn rows_of_three_or_six_numbers_with_an_optional_header() {
        let p = read_text("x_m,y_m,z_m\n0.5,0,0.3\n\n0.5,0.1,0.3\n").unwrap();
        assert_eq!(p.points.len(), 2);
        assert!(p.rotations.is_none());
        let q = read_text("0.5,0,0.3,3.14,0,0\n0.5,0.1,0.3,3.14,0,0.1\n").unwrap();
        assert_eq!(q.rotations.unwrap().len(), 2);
    }

    #[test]
    fn a_bad_row_is_named_by_its_line() {
        let cases = [
            ("x_m,y_m,z_m\n0.5,0,0.3\n0.5,0.1\n", "seam.csv:3: 2 values"),
            ("0.5,0,0.3\n0.5,0.1,nan\n", "seam.csv:2: NaN must be a finite number"),
            ("0.5,0,0.3\n0.5,zero,0.3\n", "seam.csv:2: column 2: \"zero\" is not a number"),
            ("0.5,0,0.3\n", "seam.csv: 1 point(s)"),
            ("0.5,0,0.3\n0.5,0.1,0.3,0,0,0\n", "seam.csv:2: 6 values where the file's rows have 3"),
            ("x,y,z\n0.5,0,0.3\n", "seam.csv:1: header"),
        ];
        for (text, expected) in cases {
            let err = read_text(text).unwrap_err().to_string();
            assert!(err.starts_with(expected), "{text:?}: {err}");
        }
    }
}
