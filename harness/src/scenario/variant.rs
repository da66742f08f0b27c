//! A run's variant, typed: the settings of a scenario's lists that vary, each key with its
//! value, in the order of the axes. The label a table, a run key and a file name show
//! (`via=rest,compensation_gain=0.5`) is derived from it and never parsed back into settings:
//! a key is picked, dropped or replaced on the list itself. Does not: decide which keys a
//! method reads (`planner::methods::MethodKind::reads`) or make the axes (`super::axes`).

use std::fmt;

/// One varying setting: its scenario key and its value as labels write it
/// (`super::axes::fmt_value`).
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Setting {
    /// The scenario key (`via`, `speed_m_s`, `drive`).
    pub key: String,
    /// The value as labels write it (`rest`, `0.05`).
    pub value: String,
}

/// The varying settings of one run, in axis order (empty when nothing varies).
#[derive(Clone, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Variant(Vec<Setting>);

impl Variant {
    /// Nothing varies.
    pub fn new() -> Self {
        Self::default()
    }

    /// This variant with `key = value` after its settings.
    #[must_use]
    pub fn with(mut self, key: &str, value: String) -> Self {
        self.0.push(Setting { key: key.to_string(), value });
        self
    }

    /// Its settings, in order.
    pub fn settings(&self) -> &[Setting] {
        &self.0
    }

    /// Whether nothing varies.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// The value of `key` (`None` when it does not vary).
    pub fn get(&self, key: &str) -> Option<&str> {
        self.0.iter().find(|s| s.key == key).map(|s| s.value.as_str())
    }

    /// The settings whose keys `keep` holds.
    #[must_use]
    pub fn only(&self, keep: impl Fn(&str) -> bool) -> Self {
        Self(self.0.iter().filter(|s| keep(&s.key)).cloned().collect())
    }

    /// This variant without `key`.
    #[must_use]
    pub fn without(&self, key: &str) -> Self {
        self.only(|k| k != key)
    }

    /// This variant without any of `keys`.
    #[must_use]
    pub fn without_keys(&self, keys: &[&str]) -> Self {
        self.only(|k| !keys.contains(&k))
    }

    /// This variant with `key` set to `value`: in its place when it varies, else after the
    /// rest.
    #[must_use]
    pub fn set(mut self, key: &str, value: String) -> Self {
        match self.0.iter_mut().find(|s| s.key == key) {
            Some(s) => s.value = value,
            None => self.0.push(Setting { key: key.to_string(), value }),
        }
        self
    }

    /// This variant followed by `other`'s settings.
    #[must_use]
    pub fn then(mut self, other: &Variant) -> Self {
        self.0.extend(other.0.iter().cloned());
        self
    }

    /// The label: `key=value` of each setting, joined by commas (empty when nothing varies).
    pub fn label(&self) -> String {
        self.to_string()
    }
}

impl fmt::Display for Variant {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, s) in self.0.iter().enumerate() {
            if i > 0 {
                f.write_str(",")?;
            }
            write!(f, "{}={}", s.key, s.value)?;
        }
        Ok(())
    }
}

/// Written as its label: the files keep the form they always had.
impl serde::Serialize for Variant {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

/// Read from its label, the one place a label is read: a setting starts after a comma that is
/// followed by a key (`[a-z0-9_]+`) and `=`, so that a value holding commas (`[0.1, 0.2]`)
/// stays whole.
impl<'de> serde::Deserialize<'de> for Variant {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let label = String::deserialize(d)?;
        Variant::of_label(&label)
            .ok_or_else(|| serde::de::Error::custom(format!("not a variant label: {label:?}")))
    }
}

impl Variant {
    /// The variant a label states (`None` when a part has no `key=`).
    fn of_label(label: &str) -> Option<Self> {
        let is_key = |k: &str| !k.is_empty() && k.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
        let mut starts = vec![0];
        for (i, _) in label.match_indices(',') {
            let rest = &label[i + 1..];
            if rest.split_once('=').is_some_and(|(k, _)| is_key(k)) {
                starts.push(i + 1);
            }
        }
        let mut out = Variant::new();
        if label.is_empty() {
            return Some(out);
        }
        for (n, &a) in starts.iter().enumerate() {
            let b = starts.get(n + 1).map_or(label.len(), |&b| b - 1);
            let (k, v) = label[a..b].split_once('=')?;
            if !is_key(k) {
                return None;
            }
            out = out.with(k, v.to_string());
        }
        Some(out)
    }
}

#[cfg(test)]
mod tests {
    use super::Variant;

    #[test]
    fn a_variant_reads_back_from_its_label() {
        for v in [
            Variant::new(),
            Variant::new().with("via", "rest".into()),
            Variant::new().with("offsets", "[0.1, 0.2]".into()).with("drive_gain_scale", "2".into()),
        ] {
            let text = serde_json::to_string(&v).unwrap();
            assert_eq!(text, format!("\"{}\"", v.label()));
            assert_eq!(serde_json::from_str::<Variant>(&text).unwrap(), v);
        }
        assert!(serde_json::from_str::<Variant>("\"novalue\"").is_err());
    }

    #[test]
    fn a_label_is_derived_and_keys_are_picked_on_the_list() {
        let v = Variant::new().with("speed_m_s", "0.05".into()).with("via", "rest".into());
        assert_eq!(v.label(), "speed_m_s=0.05,via=rest");
        assert_eq!(v.get("via"), Some("rest"));
        assert_eq!(v.without("via").label(), "speed_m_s=0.05");
        assert_eq!(v.clone().set("via", "psi".into()).label(), "speed_m_s=0.05,via=psi");
        assert_eq!(v.clone().set("kp_per_s", "2".into()).label(), "speed_m_s=0.05,via=rest,kp_per_s=2");
        assert_eq!(
            v.only(|k| k == "via").then(&Variant::new().with("drive", "ideal".into())).label(),
            "via=rest,drive=ideal"
        );
        assert_eq!(Variant::new().label(), "");
    }
}
