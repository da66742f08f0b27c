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
            let name = l.trim_matches(|c| c == '[' || c == ']').trim();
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
