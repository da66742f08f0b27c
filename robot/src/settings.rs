//! Per-robot planner settings: the small TOML file that sits beside each URDF.
//!
//! `scenarios/robots/cp7.urdf` has its settings in `scenarios/robots/cp7.toml`:
//!
//! ```toml
//! tip_link = "cp7_tool"              # planner tip link (default: inferred, `planner::infer`)
//! redundancy_joint = "cp7_joint4"    # joint whose angle is psi (default: inferred)
//! link_radius_m = 0.05               # capsule radius of every link [m] (default: inferred)
//! # base_link = "cp7_base"           # optional; default: the URDF's root link
//! # planes = [["cp7_joint1", "cp7_joint2", "cp7_joint3"], ["cp7_joint4"], ...]
//! #                                  # optional override of the plane grouping
//!
//! [drive]                            # optional: the drives and command interface (all optional,
//! impedance_stiffness_nm_rad = [...] # one value per joint; defaults: `sim::drive` docs)
//! ```

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::error::{Error, Result};

/// Link radius used when the URDF has no primitive collision shapes on the moving links [m].
pub const DEFAULT_LINK_RADIUS_M: f64 = 0.05;

/// One inferred setting: the key, the value as written in a settings file, and why.
#[derive(Clone, Debug, PartialEq)]
pub struct Inferred {
    /// Settings key (`tip_link`, `redundancy_joint`, `link_radius_m`).
    pub key: &'static str,
    /// The value, in TOML syntax.
    pub value: String,
    /// Why this value.
    pub why: String,
}

/// Settings the planner needs beyond the URDF. Unknown keys are errors. Every key is optional:
/// what a file (or a missing file) leaves out is inferred from the URDF (`planner::infer`), and
/// what it names overrides the inference.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSettings {
    /// Link whose frame is the end effector (tool) frame.
    #[serde(default)]
    pub tip_link: Option<String>,
    /// Joint whose angle is the redundancy parameter psi (DESIGN 3.2).
    #[serde(default)]
    pub redundancy_joint: Option<String>,
    /// Radius of the capsule around every link segment [m]; must be positive.
    #[serde(default)]
    pub link_radius_m: Option<f64>,
    /// Root of the chain; default: the URDF's root link.
    #[serde(default)]
    pub base_link: Option<String>,
    /// Optional override of the configuration-plane grouping: one list of actuated joint
    /// names per plane, in chain order. A plane whose first joint is not a roll joint starts
    /// with a fixed twist. Use it when the automatic decomposition is ambiguous.
    #[serde(default)]
    pub planes: Option<Vec<Vec<String>>>,
    /// Drive gains and command-interface limits of the simulated robot (`[drive]`); every key
    /// is optional, and the simulator documents the default rule of each.
    #[serde(default)]
    pub drive: DriveSettings,
    /// The robot's collision geometry (`[collision]`): the values of joints off the chain and
    /// the pairs of links allowed to touch (`crate::geometry`).
    #[serde(default)]
    pub collision: CollisionSettings,
    /// The file these settings were read from and its text, so that an error about a key
    /// names the file and the key's line (`None` for settings made in code).
    #[serde(skip)]
    pub origin: Option<SettingsOrigin>,
}

/// Where a settings file came from.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SettingsOrigin {
    /// The file.
    pub path: std::path::PathBuf,
    /// Its text.
    pub text: String,
}

/// `[collision]` of a robot settings file. Every key is optional.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CollisionSettings {
    /// Folders that hold package folders for the URDF's `package://` mesh paths, relative to
    /// the settings file (searched after a scenario's `[robot] package_paths`).
    #[serde(default)]
    pub package_paths: Vec<std::path::PathBuf>,
    /// Values of joints off the arm's chain (a head, the other arm, the fingers) [rad or m]
    /// (default: 0, or the middle of the limits when they exclude 0).
    #[serde(default)]
    pub joints: std::collections::BTreeMap<String, f64>,
    /// The pairs of links allowed to touch, never checked (default: computed, see
    /// `crate::geometry::allowed`; `harness robot --write-settings` writes them here).
    #[serde(default)]
    pub allowed: Option<Vec<AllowedEntry>>,
    /// Random configurations the computed pairs sample (default 10000).
    #[serde(default)]
    pub samples: Option<usize>,
    /// Seed of that sampling (default 0).
    #[serde(default)]
    pub seed: Option<u64>,
}

/// One allowed pair: `{ links = ["a", "b"], reason = "Adjacent" }`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AllowedEntry {
    /// The two links.
    pub links: [String; 2],
    /// Why (MoveIt's reasons: Adjacent, Default, Always, Never; or the user's).
    #[serde(default = "given_reason")]
    pub reason: String,
}

fn given_reason() -> String {
    "Given".into()
}

/// `[drive]` of a robot settings file: per-joint gains of the simulated drives and limits of
/// the command interface, in chain order. The planner does not use them; they describe the
/// robot's hardware, so they live with the robot. Every value must be finite and positive.
#[derive(Clone, Copy, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriveSettings {
    /// Joint impedance stiffness K [N m/rad] of the `impedance` drive.
    pub impedance_stiffness_nm_rad: Option<[f64; 7]>,
    /// Joint impedance damping D [N m s/rad] of the `impedance` drive.
    pub impedance_damping_nm_s_rad: Option<[f64; 7]>,
    /// Proportional velocity gain Kv [N m s/rad] of the `velocity_pi` drive.
    pub velocity_gain_nm_s_rad: Option<[f64; 7]>,
    /// Integral gain Ki [N m/rad] of the `velocity_pi` drive (on the integral of the velocity
    /// error, which is an angle).
    pub velocity_integral_gain_nm_rad: Option<[f64; 7]>,
    /// Velocity limits of the `rate_limited` interface [rad/s] (default: the URDF's).
    pub velocity_limit_rad_s: Option<[f64; 7]>,
    /// Acceleration limits of the command interface [rad/s^2].
    pub acceleration_limit_rad_s2: Option<[f64; 7]>,
    /// Jerk limits of the command interface [rad/s^3].
    pub jerk_limit_rad_s3: Option<[f64; 7]>,
}

impl DriveSettings {
    /// Every key with its values, for validation and reports.
    pub fn entries(&self) -> [(&'static str, Option<[f64; 7]>); 7] {
        [
            ("impedance_stiffness_nm_rad", self.impedance_stiffness_nm_rad),
            ("impedance_damping_nm_s_rad", self.impedance_damping_nm_s_rad),
            ("velocity_gain_nm_s_rad", self.velocity_gain_nm_s_rad),
            ("velocity_integral_gain_nm_rad", self.velocity_integral_gain_nm_rad),
            ("velocity_limit_rad_s", self.velocity_limit_rad_s),
            ("acceleration_limit_rad_s2", self.acceleration_limit_rad_s2),
            ("jerk_limit_rad_s3", self.jerk_limit_rad_s3),
        ]
    }
}

impl RobotSettings {
    /// Parses settings from TOML text.
    ///
    /// # Errors
    /// A one-line message with line, column and key when the text is not valid settings.
    pub fn from_toml(text: &str) -> Result<Self, String> {
        let settings: Self = toml::from_str(text).map_err(|e| describe_toml_error(text, &e))?;
        // A capsule wider than a few metres is no link's (1e308 was blamed on the layouts).
        if let Some(r) = settings.link_radius_m
            && !(r.is_finite() && r > 0.0 && r <= MAX_LINK_RADIUS_M)
        {
            let line = key_line(text, "link_radius_m").unwrap_or(0);
            return Err(format!(
                "line {line}: key `link_radius_m` must be a positive length of at most {MAX_LINK_RADIUS_M} m, got {}",
                short(r)
            ));
        }
        for (key, values) in settings.drive.entries() {
            if let Some(v) =
                values.iter().flatten().find(|v| !(v.is_finite() && **v > 0.0 && **v <= MAX_DRIVE_VALUE))
            {
                let line = key_line(text, key).unwrap_or(0);
                return Err(format!(
                    "line {line}: key `drive.{key}`: every value must be positive and at most {MAX_DRIVE_VALUE:e}, got {}",
                    short(*v)
                ));
            }
        }
        Ok(settings)
    }
}

/// The widest link capsule a settings file may give [m].
pub const MAX_LINK_RADIUS_M: f64 = 2.0;

/// The largest drive setting (a stiffness, a gain, a limit) a settings file may give: no drive
/// has more, and larger ones made the drives' arithmetic overflow.
pub const MAX_DRIVE_VALUE: f64 = 1e9;

/// `v` as a message shows it: plainly, or with an exponent when it has more digits than sense.
fn short(v: f64) -> String {
    if v.abs() < 1e6 { format!("{v}") } else { format!("{v:e}") }
}

/// One-line description of a TOML deserialisation error:
/// `line L, column C, key `section.key`: message`.
pub fn describe_toml_error(text: &str, error: &toml::de::Error) -> String {
    let message = error.message().trim().replace('\n', " ");
    match error.span() {
        Some(span) => {
            let (line, column) = line_column(text, span.start);
            // The key path from toml's spans (`collision.allowed[0].links`), else the line's.
            let key = crate::toml_place::key_path_at(text, span.start).or_else(|| key_at_line(text, line));
            match key {
                Some(key) => format!("line {line}, column {column}, key `{key}`: {message}"),
                None => match table_at_line(text, line) {
                    Some(table) => format!("line {line}, column {column}, table `[{table}]`: {message}"),
                    None => format!("line {line}, column {column}: {message}"),
                },
            }
        }
        None => message,
    }
}

/// The dotted key assigned on 1-based `line` (with the section above it), if the line is an
/// assignment.
fn key_at_line(text: &str, line: usize) -> Option<String> {
    let lines: Vec<&str> = text.lines().collect();
    let this = lines.get(line.checked_sub(1)?)?.trim();
    let (key, _) = this.split_once('=')?;
    let key = key.trim().trim_matches('"');
    if key.is_empty() || key.starts_with('[') {
        return None;
    }
    let section = lines[..line - 1]
        .iter()
        .rev()
        .map(|l| l.trim())
        .find(|l| l.starts_with('['))
        .map(|l| l.trim_matches(|c| c == '[' || c == ']').trim().to_string());
    Some(match section {
        Some(s) if !s.is_empty() => format!("{s}.{key}"),
        _ => key.to_string(),
    })
}

/// The table a `[header]` or `[[header]]` on 1-based `line` opens (a table given twice is
/// an error at its header, which has no `=`).
fn table_at_line(text: &str, line: usize) -> Option<String> {
    let this = text.lines().nth(line.checked_sub(1)?)?.trim();
    let name = this.strip_prefix('[')?.split(']').next()?.trim_start_matches('[').trim();
    (!name.is_empty()).then(|| name.to_string())
}

/// 1-based line and column of byte `offset` in `text`.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
    (line, column)
}

/// 1-based line of the first line that assigns `key` (for messages about valid TOML with an
/// invalid value).
pub fn key_line(text: &str, key: &str) -> Option<usize> {
    text.lines()
        .position(|l| {
            let l = l.trim_start();
            l.strip_prefix(key).is_some_and(|rest| rest.trim_start().starts_with('='))
        })
        .map(|i| i + 1)
}

/// The settings file that belongs to `urdf`: same folder, same stem, extension `.toml`.
pub fn settings_path_for(urdf: &Path) -> PathBuf {
    urdf.with_extension("toml")
}

/// Reads the settings file at `path`.
///
/// # Errors
/// [`Error::Io`] when it cannot be read, [`Error::Settings`] (with line and key) when invalid.
pub fn read_settings(path: &Path) -> Result<RobotSettings> {
    let text = crate::files::read_text(path, crate::files::TEXT_LIMIT)
        .map_err(|e| Error::Io { path: path.to_owned(), source: e.into_io() })?;
    let mut settings = RobotSettings::from_toml(&text)
        .map_err(|message| Error::Settings { path: path.to_owned(), message })?;
    settings.origin = Some(crate::settings::SettingsOrigin { path: path.to_owned(), text });
    Ok(settings)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_key_is_an_error_with_its_line() {
        let text = "tip_link = \"a\"\nredundancy_joint = \"j\"\nlink_radius_m = 0.05\ntipp = 1\n";
        let err = RobotSettings::from_toml(text).unwrap_err();
        assert!(err.starts_with("line 4"), "{err}");
        assert!(err.contains("tipp"), "{err}");
    }

    /// Issue 53: a pair of one link in an inline table was `key `collision.{ links``, and a
    /// table given twice named no key.
    #[test]
    fn a_value_inside_an_array_and_a_table_given_twice_are_named() {
        let text = "tip_link = \"a\"\nredundancy_joint = \"j\"\nlink_radius_m = 0.05\n[collision]\nallowed = [\n  { links = [\"a\", \"b\"] },\n  { links = [\"a\"] },\n]\n";
        let err = RobotSettings::from_toml(text).unwrap_err();
        assert!(
            err.starts_with("line 7, column 13, key `collision.allowed[1].links`: invalid length 1"),
            "{err}"
        );
        let twice = format!("{text}[collision]\n");
        let err = RobotSettings::from_toml(&twice).unwrap_err();
        assert!(err.contains("line 9, column 2, table `[collision]`:"), "{err}");
    }

    #[test]
    fn negative_radius_is_refused() {
        let text = "tip_link = \"a\"\nredundancy_joint = \"j\"\nlink_radius_m = -1.0\n";
        let err = RobotSettings::from_toml(text).unwrap_err();
        assert!(err.contains("line 3") && err.contains("link_radius_m"), "{err}");
    }

    #[test]
    fn drive_gains_need_seven_positive_values() {
        let base = "tip_link = \"a\"\nredundancy_joint = \"j\"\nlink_radius_m = 0.05\n[drive]\n";
        let err = RobotSettings::from_toml(&format!("{base}jerk_limit_rad_s3 = [1.0, 2.0]\n")).unwrap_err();
        assert!(err.contains("line 5") && err.contains("jerk_limit_rad_s3"), "{err}");
        let err =
            RobotSettings::from_toml(&format!("{base}impedance_stiffness_nm_rad = [1, 2, 3, 4, 5, 6, -7]\n"))
                .unwrap_err();
        assert!(err.contains("line 5") && err.contains("-7"), "{err}");
        let ok =
            RobotSettings::from_toml(&format!("{base}impedance_stiffness_nm_rad = [1, 2, 3, 4, 5, 6, 7]\n"))
                .unwrap();
        assert_eq!(ok.tip_link.as_deref(), Some("a"));
        assert_eq!(ok.drive.impedance_stiffness_nm_rad.unwrap()[6], 7.0);
    }

    #[test]
    fn wrong_type_names_the_line() {
        let text = "tip_link = 3\nredundancy_joint = \"j\"\nlink_radius_m = 0.05\n";
        let err = RobotSettings::from_toml(text).unwrap_err();
        assert!(err.starts_with("line 1"), "{err}");
    }
}
