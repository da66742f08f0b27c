//! Words about a scenario file: a message cut so that no huge value is echoed whole, the line
//! of a key, and the stable hash of the file's bytes.

/// Longest run of non-space characters a message quotes whole [chars]: a value of 200 KB (a
/// mutated file, a number printed in full) is cut to its head and tail with its length.
pub const EXCERPT_CHARS: usize = 120;

/// `message` on one line with every word longer than [`EXCERPT_CHARS`] cut to its first 60
/// and last 20 characters and its length (`999...999 (200000 chars)`), so that no message
/// echoes a huge value.
pub fn excerpt(message: &str) -> String {
    message
        .replace('\n', " ")
        .split(' ')
        .map(|w| {
            let n = w.chars().count();
            if n <= EXCERPT_CHARS {
                return w.to_string();
            }
            let head: String = w.chars().take(60).collect();
            let tail: String = w.chars().skip(n - 20).collect();
            format!("{head}...{tail} ({n} chars)")
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// Why `name` cannot name a row of the tables, if it cannot: a control character (a newline
/// splits a CSV row for a reader that does not honour quotes, and every message in two), or a
/// first character a spreadsheet reads as a formula (`=`, `+`, `@`, `-` before anything but a
/// digit or a dot: CSV injection, OWASP), or no character at all.
pub fn unfit_name(name: &str) -> Option<String> {
    if name.is_empty() {
        return Some("an empty name".into());
    }
    if let Some(c) = name.chars().find(|c| c.is_control()) {
        return Some(format!("{name:?} holds the control character {c:?}"));
    }
    let mut chars = name.chars();
    let (first, second) = (chars.next(), chars.next());
    let formula = matches!(first, Some('=' | '+' | '@'))
        || (first == Some('-') && !second.is_some_and(|c| c.is_ascii_digit() || c == '.'));
    formula.then(|| {
        format!("{name:?} starts with {:?}, which a spreadsheet reads as a formula", first.unwrap_or(' '))
    })
}

/// FNV-1a, 64 bit: a stable hash for ids and provenance (not for security).
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ u64::from(*b)).wrapping_mul(0x100_0000_01b3))
}

/// 1-based line of `key` in `[section]`, or in a table below it (`[[section.boxes]]`), or of the
/// section's header when the key is not written there; 0 when neither is found.
pub fn line_of_key(text: &str, section: &str, key: &str) -> usize {
    // `boxes.size_min_m` in `layouts.rand.random` is `size_min_m` in `layouts.rand.random.boxes`.
    if let Some((sub, rest)) = key.split_once('.')
        && !section.is_empty()
    {
        let line = line_of_key(text, &format!("{section}.{sub}"), rest);
        if line > 0 {
            return line;
        }
    }
    let mut in_section = section.is_empty();
    let mut header = 0;
    for (i, line) in text.lines().enumerate() {
        let l = line.trim();
        if l.starts_with('[') {
            // `[layouts."a b"]` is the table `layouts.a b`.
            let name = l.trim_matches(|c| c == '[' || c == ']').trim().replace('"', "");
            in_section = name == section || name.starts_with(&format!("{section}."));
            if in_section && header == 0 {
                header = i + 1;
            }
        } else if in_section && !key.is_empty() && l.split('=').next().is_some_and(|k| k.trim() == key) {
            return i + 1;
        }
    }
    header
}

#[cfg(test)]
mod name_tests {
    use super::unfit_name;

    #[test]
    fn names_that_would_break_a_row_or_run_as_a_formula_are_unfit() {
        for bad in ["", "a\nb", "tab\there", "=HYPERLINK(1)", "+1", "@x", "-cmd"] {
            assert!(unfit_name(bad).is_some(), "{bad:?}");
        }
        for good in ["frame", "rand#3", "-5cm", "-0.5", "near 2", "a/b", "x=1"] {
            assert!(unfit_name(good).is_none(), "{good:?}");
        }
    }
}
