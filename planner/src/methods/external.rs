//! The names of external planners (`ext:NAME`), which the harness runs as child processes
//! (`harness::external`, `docs/PROTOCOL.md`); this crate only names them.
//!
//! [`super::MethodKind`] is `Copy` with `&'static str` names because every table, key and
//! figure carries one; an external planner's name and the `[method]` tunables it reads come
//! from a scenario file at run time, so they are interned here once per process (a few bytes
//! per planner, never freed). One name has one set of tunables in a process: a second
//! scenario that declares `ext:NAME` with other tunables is refused, since its runs would
//! share keys, tables and the "no effect" analysis with the first.

use std::collections::BTreeMap;
use std::sync::{Mutex, OnceLock};

/// The prefix that marks an external planner in method names (`ext:rrc`).
pub const PREFIX: &str = "ext:";

/// An interned external planner name, `ext:NAME` (compares and orders by the text).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ExternalName(&'static str);

struct Entry {
    name: &'static str,
    tunables: Option<&'static [&'static str]>,
}

fn registry() -> &'static Mutex<BTreeMap<String, Entry>> {
    static REGISTRY: OnceLock<Mutex<BTreeMap<String, Entry>>> = OnceLock::new();
    REGISTRY.get_or_init(|| Mutex::new(BTreeMap::new()))
}

fn valid(short: &str) -> bool {
    !short.is_empty() && short.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

impl ExternalName {
    /// The interned name for `ext:NAME` (`text` with or without the prefix).
    ///
    /// # Errors
    /// A name that is empty or holds characters other than letters, digits, `_` and `-`.
    pub fn parse(text: &str) -> Result<Self, String> {
        let short = text.strip_prefix(PREFIX).unwrap_or(text);
        if !valid(short) {
            return Err(format!(
                "external planner name {short:?}: use letters, digits, `_` and `-` (it names files and table rows)"
            ));
        }
        let mut map = registry().lock().unwrap_or_else(|e| e.into_inner());
        let entry = map.entry(short.to_string()).or_insert_with(|| Entry {
            name: Box::leak(format!("{PREFIX}{short}").into_boxed_str()),
            tunables: None,
        });
        Ok(Self(entry.name))
    }

    /// Declares the `[method]` tunables the planner reads (scenario keys) and returns its name.
    ///
    /// # Errors
    /// An invalid name, or the name declared before with other tunables.
    pub fn declare(text: &str, tunables: &[String]) -> Result<Self, String> {
        let name = Self::parse(text)?;
        let mut sorted: Vec<&str> = tunables.iter().map(String::as_str).collect();
        sorted.sort_unstable();
        sorted.dedup();
        let mut map = registry().lock().unwrap_or_else(|e| e.into_inner());
        let entry = map.get_mut(name.short()).expect("parse interned it");
        match entry.tunables {
            Some(known) if known != sorted.as_slice() => Err(format!(
                "{} is declared with tunables [{}] elsewhere in this run and [{}] here; one planner name has one set of tunables",
                name.0,
                known.join(", "),
                sorted.join(", ")
            )),
            Some(_) => Ok(name),
            None => {
                let leaked: Vec<&'static str> =
                    sorted.iter().map(|s| &*Box::leak(s.to_string().into_boxed_str())).collect();
                entry.tunables = Some(Box::leak(leaked.into_boxed_slice()));
                Ok(name)
            }
        }
    }

    /// `ext:NAME`.
    pub fn as_str(self) -> &'static str {
        self.0
    }

    /// `NAME`, the key of its `[external.NAME]` section.
    pub fn short(self) -> &'static str {
        &self.0[PREFIX.len()..]
    }

    /// The `[method]` tunables it reads (none until a scenario declares it).
    pub fn tunables(self) -> &'static [&'static str] {
        let map = registry().lock().unwrap_or_else(|e| e.into_inner());
        map.get(self.short()).and_then(|e| e.tunables).unwrap_or(&[])
    }
}

impl std::fmt::Display for ExternalName {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_interned_and_tunables_declared_once() {
        let a = ExternalName::parse("ext:unit_test_a").unwrap();
        let b = ExternalName::parse("unit_test_a").unwrap();
        assert_eq!(a, b);
        assert!(std::ptr::eq(a.as_str(), b.as_str()));
        assert_eq!(a.as_str(), "ext:unit_test_a");
        assert_eq!(a.short(), "unit_test_a");
        assert!(a.tunables().is_empty());
        let keys = vec!["kp_per_s".to_string(), "control_tick_s".to_string()];
        ExternalName::declare("unit_test_a", &keys).unwrap();
        assert_eq!(a.tunables(), &["control_tick_s", "kp_per_s"]);
        ExternalName::declare("unit_test_a", &[keys[1].clone(), keys[0].clone()]).unwrap();
        let err = ExternalName::declare("unit_test_a", &keys[..1]).unwrap_err();
        assert!(
            err.contains("ext:unit_test_a is declared with tunables [control_tick_s, kp_per_s]"),
            "{err}"
        );
        assert!(ExternalName::parse("ext:").is_err());
        assert!(ExternalName::parse("ext:a b").unwrap_err().contains("letters, digits"));
    }
}
