//! Where a scenario was read from: its TOML text, the folder its relative paths start from, and
//! how messages name it (a file with its lines; `<dict>` for a scenario the Python package built
//! from a dict, whose lines the user never saw). The same text with every path made absolute
//! ([`Source::absolute_table`]) is what a scenario changed or saved elsewhere keeps: its robot,
//! meshes and planners' folders still resolve.
//!
//! Does not: validate anything (`super::Scenario::load` does, on this text).

use std::path::{Path, PathBuf};

use toml::{Table, Value};

/// A scenario's text and where its relative paths start.
#[derive(Clone, Debug)]
pub struct Source {
    /// The TOML text as read (or as written from a dict).
    pub text: String,
    /// The folder relative paths are relative to (the file's).
    pub dir: PathBuf,
    /// The file, or `dir/LABEL` for text that is no file (`<dict>`, `<string>`).
    pub path: PathBuf,
    /// Whether messages give the line of a key (a file's or a text's, not a dict's).
    pub lines: bool,
}

impl Source {
    /// How messages name it: the file, or the label (`<dict>`).
    pub fn shown(&self) -> String {
        match self.path.file_name() {
            Some(n) if !self.lines || n.to_string_lossy().starts_with('<') => {
                n.to_string_lossy().into_owned()
            }
            _ => self.path.display().to_string(),
        }
    }

    /// `file:line: [section] key` (`<dict>: [section] key` without lines).
    pub fn at(&self, section: &str, key: &str) -> String {
        let key = if key.is_empty() { String::new() } else { format!(" {key}") };
        let line = if self.lines { super::line_of_key(&self.text, section, key.trim()) } else { 0 };
        if section.is_empty() {
            // A key at the top of the file, outside every table.
            let key = key.trim();
            return if line > 0 {
                format!("{}:{line}: {key}", self.shown())
            } else {
                format!("{}: {key}", self.shown())
            };
        }
        if line > 0 {
            format!("{}:{line}: [{section}]{key}", self.shown())
        } else {
            format!("{}: [{section}]{key}", self.shown())
        }
    }

    /// A TOML parse error's words: the line and column of a text's, the key alone of a dict's
    /// (whose lines are the writer's, not the user's).
    pub fn toml_error(&self, e: &toml::de::Error) -> String {
        let described = robot::settings::describe_toml_error(&self.text, e);
        if self.lines {
            return described;
        }
        // `line 41, column 1, key `task.speed`: unknown field` -> `key `task.speed`: unknown field`.
        match described.strip_prefix("line ").and_then(|rest| rest.split_once(", column ")) {
            Some((_, rest)) => {
                let rest = rest.trim_start_matches(|c: char| c.is_ascii_digit());
                rest.trim_start_matches([',', ':']).trim_start().to_string()
            }
            None => described,
        }
    }

    /// The name of a scenario that does not give one: the file's stem (`scenario` for text
    /// that is no file).
    pub fn default_name(&self) -> String {
        let stem = self.path.file_stem().map_or_else(String::new, |s| s.to_string_lossy().into_owned());
        if stem.starts_with('<') { "scenario".to_string() } else { stem }
    }

    /// The text as a TOML table with every path absolute: `[robot] urdf`, `settings`, `srdf`
    /// and `package_paths`, every `[[layouts.NAME.meshes]] file`, `[tune] scenarios`, and every `[external.NAME]`'s
    /// `cwd` (written where it was left out, so that its command still starts where it did).
    ///
    /// # Errors
    /// Text that is not TOML (a loaded scenario's never is).
    pub fn absolute_table(&self) -> anyhow::Result<Table> {
        let mut table: Table = toml::from_str(&self.text)?;
        let abs = |v: &mut Value| {
            if let Value::String(s) = v {
                *s = absolute(&self.dir, Path::new(s.as_str()));
            }
        };
        if let Some(Value::Table(robot)) = table.get_mut("robot") {
            for key in ["urdf", "settings", "srdf"] {
                robot.get_mut(key).into_iter().for_each(abs);
            }
            if let Some(Value::Array(paths)) = robot.get_mut("package_paths") {
                paths.iter_mut().for_each(abs);
            }
        }
        if let Some(Value::Table(layouts)) = table.get_mut("layouts") {
            for (_, layout) in layouts.iter_mut() {
                let meshes = layout.as_table_mut().and_then(|l| l.get_mut("meshes"));
                if let Some(Value::Array(meshes)) = meshes {
                    meshes.iter_mut().filter_map(|m| m.get_mut("file")).for_each(abs);
                }
            }
        }
        if let Some(Value::Array(others)) = table.get_mut("tune").and_then(|t| t.get_mut("scenarios")) {
            others.iter_mut().for_each(abs);
        }
        if let Some(Value::Table(externals)) = table.get_mut("external") {
            for section in externals.iter_mut().filter_map(|(_, v)| v.as_table_mut()) {
                let cwd = section.get("cwd").and_then(Value::as_str).unwrap_or(".").to_string();
                section.insert("cwd".into(), Value::String(absolute(&self.dir, Path::new(&cwd))));
            }
        }
        Ok(table)
    }
}

/// `path` joined to `dir` unless absolute, without `.` parts (`..` kept: a symlinked folder's
/// parent is not the text's to decide).
fn absolute(dir: &Path, path: &Path) -> String {
    let joined = dir.join(path);
    std::path::absolute(&joined).unwrap_or(joined).display().to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_path_becomes_absolute_and_nothing_else_moves() {
        let text = r#"
name = "x"
[robot]
urdf = "robots/cp7.urdf"
package_paths = ["pkgs", "/abs/pkgs"]
[task]
speed_m_s = 0.01
[layouts.m]
[[layouts.m.meshes]]
file = "meshes/part.stl"
centre_m = [0.5, 0.0, 0.3]
[external.p]
command = ["python3", "planner.py"]
"#;
        let src = Source {
            text: text.into(),
            dir: "/data/study".into(),
            path: "/data/study/x.toml".into(),
            lines: true,
        };
        let t = src.absolute_table().unwrap();
        assert_eq!(t["robot"]["urdf"].as_str(), Some("/data/study/robots/cp7.urdf"));
        let pkgs: Vec<&str> =
            t["robot"]["package_paths"].as_array().unwrap().iter().filter_map(Value::as_str).collect();
        assert_eq!(pkgs, ["/data/study/pkgs", "/abs/pkgs"]);
        assert_eq!(t["layouts"]["m"]["meshes"][0]["file"].as_str(), Some("/data/study/meshes/part.stl"));
        assert_eq!(t["external"]["p"]["cwd"].as_str(), Some("/data/study"));
        assert_eq!(t["external"]["p"]["command"][1].as_str(), Some("planner.py"));
        assert_eq!(t["task"]["speed_m_s"].as_float(), Some(0.01));
        assert_eq!(src.at("task", "speed_m_s"), "/data/study/x.toml:7: [task] speed_m_s");
        let dict = Source { lines: false, path: "/data/study/<dict>".into(), ..src };
        assert_eq!(dict.at("task", "speed_m_s"), "<dict>: [task] speed_m_s");
        assert_eq!(dict.at("layouts.x", ""), "<dict>: [layouts.x]");
        let bad = Source { text: "[task]\nspeed = 1\n".into(), ..dict.clone() };
        let e = toml::from_str::<super::super::schema::TaskSection>("speed = 1\n").unwrap_err();
        assert!(!bad.toml_error(&e).contains("line"), "{}", bad.toml_error(&e));
        assert_eq!(dict.default_name(), "scenario");
    }
}
