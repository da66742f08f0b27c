//! Scenarios as data: a scenario from a dict or from TOML text, the dict and the TOML of a
//! loaded one (every path absolute, so that a changed or saved copy keeps its robot, meshes and
//! planners' folders), a copy with sections changed (`replace`) or an obstacle added, and the
//! plain state a pickled scenario keeps. Every one of them goes through the harness's own
//! loader, with its checks and its one-line messages (`<dict>: [task] p1_m: ...`).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use harness::scenario::Scenario as Loaded;
use harness::scenario::source::Source;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde_json::Value;

use crate::errors::{harness_error, to_py};

/// What a pickled scenario keeps: its text as read, the folder its paths start from, the
/// label messages name it by, and whether they give lines.
pub type SourceState = (String, PathBuf, String, bool);

/// What `__reduce__` returns: the function that rebuilds, and its arguments.
pub type Reduce<'py, A> = (Bound<'py, PyAny>, A);

/// A scenario's [`SourceState`].
pub fn state_of(src: &Source) -> SourceState {
    let label = src.path.file_name().map_or_else(|| "<string>".into(), |n| n.to_string_lossy().into_owned());
    (src.text.clone(), src.dir.clone(), label, src.lines)
}

/// Loads a scenario from `text` (relative paths from `dir`), the GIL released.
pub fn from_text(py: Python<'_>, text: &str, dir: &Path, label: &str, lines: bool) -> PyResult<Arc<Loaded>> {
    py.detach(|| Loaded::from_text(text, dir, label, lines)).map(Arc::new).map_err(|e| to_py(&e))
}

/// `base_dir` or the working folder.
pub fn base_dir(base_dir: Option<PathBuf>) -> PyResult<PathBuf> {
    match base_dir {
        Some(d) => Ok(d),
        None => {
            std::env::current_dir().map_err(|e| harness_error(format!("base_dir: the working folder: {e}")))
        }
    }
}

/// A Python dict (of dicts, lists, numbers, strings and booleans) as TOML text, for the loader.
pub fn dict_to_toml(d: &Bound<'_, PyAny>) -> PyResult<String> {
    if !d.is_instance_of::<PyDict>() {
        return Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "d: a dict of the scenario's tables ({{\"robot\": {{...}}, \"task\": {{...}}, ...}}), not a {}",
            d.get_type().qualname()?
        )));
    }
    let value: Value = pythonize::depythonize(d).map_err(|e| harness_error(format!("<dict>: {e}")))?;
    json_to_toml(value)
}

fn json_to_toml(value: Value) -> PyResult<String> {
    if let Some(path) = first_null(&value, String::new()) {
        return Err(harness_error(format!("<dict>: {path} is None; leave the key out for its default")));
    }
    let table: toml::Table = serde_json::from_value(value)
        .map_err(|e| harness_error(format!("<dict>: not a scenario table: {e}")))?;
    toml::to_string(&table).map_err(|e| harness_error(format!("<dict>: cannot be written as TOML: {e}")))
}

/// The dotted path of the first `None` in `v` (TOML has no null).
fn first_null(v: &Value, at: String) -> Option<String> {
    match v {
        Value::Null => Some(if at.is_empty() { "the dict".into() } else { at }),
        Value::Object(m) => m
            .iter()
            .find_map(|(k, v)| first_null(v, if at.is_empty() { k.clone() } else { format!("{at}.{k}") })),
        Value::Array(a) => a.iter().enumerate().find_map(|(i, v)| first_null(v, format!("{at}[{i}]"))),
        _ => None,
    }
}

/// The scenario's tables, every path absolute, as JSON values.
pub fn absolute_json(sc: &Loaded) -> PyResult<Value> {
    let table = sc.source.absolute_table().map_err(|e| to_py(&e))?;
    serde_json::to_value(&table).map_err(|e| harness_error(e.to_string()))
}

/// The scenario's tables, every path absolute, as TOML text.
pub fn absolute_toml(sc: &Loaded) -> PyResult<String> {
    let table = sc.source.absolute_table().map_err(|e| to_py(&e))?;
    toml::to_string(&table).map_err(|e| harness_error(e.to_string()))
}

/// `patch` merged into `base`: tables key by key (recursively), anything else replaced, `None`
/// removing a key.
pub fn merge(base: &mut Value, patch: Value) {
    match (base, patch) {
        (Value::Object(b), Value::Object(p)) => {
            for (k, v) in p {
                match v {
                    Value::Null => {
                        b.remove(&k);
                    }
                    Value::Object(_) if b.get(&k).is_some_and(Value::is_object) => {
                        merge(b.get_mut(&k).expect("just checked"), v);
                    }
                    v => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (b, p) => *b = p,
    }
}

/// A copy of `sc` with `sections` (`{"task": {...}, "layouts": {...}}`) merged in, loaded
/// anew from the same folder (its paths are absolute by then).
pub fn replaced(py: Python<'_>, sc: &Loaded, sections: Value) -> PyResult<Arc<Loaded>> {
    let mut tables = absolute_json(sc)?;
    merge(&mut tables, sections);
    reload(py, sc, tables)
}

/// `tables` (a changed copy of `sc`'s) loaded as a new scenario from `sc`'s folder.
fn reload(py: Python<'_>, sc: &Loaded, tables: Value) -> PyResult<Arc<Loaded>> {
    let text = json_to_toml(tables)?;
    from_text(py, &text, &sc.source.dir, "<dict>", false)
}

/// A copy of `sc` with `entry` appended to `layouts.LAYOUT.KIND` (`boxes`, `frames`,
/// `meshes`); the layout is made when it does not exist.
pub fn with_obstacle(
    py: Python<'_>,
    sc: &Loaded,
    layout: &str,
    kind: &str,
    entry: Value,
) -> PyResult<Arc<Loaded>> {
    let mut tables = absolute_json(sc)?;
    let layouts = tables
        .as_object_mut()
        .expect("a scenario is a table")
        .entry("layouts")
        .or_insert_with(|| Value::Object(Default::default()));
    let table = layouts
        .as_object_mut()
        .ok_or_else(|| harness_error("layouts is not a table"))?
        .entry(layout.to_string())
        .or_insert_with(|| Value::Object(Default::default()));
    let list = table
        .as_object_mut()
        .ok_or_else(|| harness_error(format!("layouts.{layout} is not a table")))?
        .entry(kind.to_string())
        .or_insert_with(|| Value::Array(Vec::new()));
    list.as_array_mut()
        .ok_or_else(|| harness_error(format!("layouts.{layout}.{kind} is not a list")))?
        .push(entry);
    reload(py, sc, tables)
}
