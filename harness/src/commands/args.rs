//! The command line's shared argument parsing: joint vectors and poses given as
//! comma-separated numbers, and obstacle layout files.

use anyhow::{Context, anyhow, bail};
use nalgebra::{Matrix3, Rotation3, Translation3};
use planner::{DOF, JointVector, Pose};

/// Parses exactly `n` comma-separated values given to `flag`.
pub fn exactly<const N: usize>(flag: &str, values: &[f64]) -> anyhow::Result<[f64; N]> {
    let arr: [f64; N] = values
        .try_into()
        .map_err(|_| anyhow!("{flag} needs {N} comma-separated values, got {}", values.len()))?;
    if let Some(v) = arr.iter().find(|v| !v.is_finite()) {
        bail!("{flag}: {v} is not a finite number");
    }
    Ok(arr)
}

/// One finite value per joint, given to `flag`.
///
/// # Errors
/// When `values` does not have one finite value per joint.
pub fn joint_vector(flag: &str, values: &[f64]) -> anyhow::Result<JointVector> {
    Ok(JointVector::from(exactly::<DOF>(flag, values)?))
}

/// Builds a pose from a position and a row-major rotation matrix. Matrices typed with a few
/// digits are accepted when within 1e-3 of a rotation, and replaced by the nearest rotation.
///
/// # Errors
/// Wrong value counts, non-finite values, or a matrix farther than 1e-3 from a rotation.
pub fn pose_from_args(position: &[f64], rotation: &[f64]) -> anyhow::Result<Pose> {
    let p = exactly::<3>("--position", position)?;
    let r = exactly::<9>("--rotation", rotation)?;
    let m = Matrix3::from_row_slice(&r);
    let defect = (m.transpose() * m - Matrix3::identity()).amax();
    if defect > 1e-3 || m.determinant() < 0.0 {
        bail!(
            "--rotation is not a proper rotation matrix (|R^T R - I| = {defect:.2e}, det = {:.6})",
            m.determinant()
        );
    }
    let nearest = Rotation3::from_matrix_eps(&m, 1e-15, 100, Rotation3::identity());
    Ok(Pose::from_parts(Translation3::new(p[0], p[1], p[2]), nearest))
}

/// Reads an obstacle layout table (TOML) from `path`.
///
/// # Errors
/// Unreadable file, or a message with the file, line and key of the first problem.
pub fn read_obstacles(path: &std::path::Path) -> anyhow::Result<Vec<robot::obstacles::Obstacle>> {
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut spec: robot::obstacles::LayoutSpec = toml::from_str(&text)
        .map_err(|e| anyhow!("{}: {}", path.display(), robot::settings::describe_toml_error(&text, &e)))?;
    spec.resolve_files(path.parent().unwrap_or(std::path::Path::new(".")));
    spec.build().map_err(|e| anyhow!("{}: {e}", path.display()))
}
