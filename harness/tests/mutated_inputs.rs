//! Issue 13, point 5: thousands of mutated scenario, settings and URDF files (lines deleted or
//! duplicated, types swapped, numbers out of range or NaN, text truncated). Nothing panics,
//! every failure is a one-line error that names the file or the joint, link or chain, and
//! whatever loads has finite kinematics.

mod common;

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

use common::repo;

/// One random mutation of `text`.
fn mutate(text: &str, rng: &mut Pcg64) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let pick = |rng: &mut Pcg64| rng.random_range(0..lines.len().max(1));
    match rng.random_range(0..6) {
        0 => {
            let k = pick(rng);
            lines.iter().enumerate().filter(|(i, _)| *i != k).map(|(_, l)| *l).collect::<Vec<_>>().join("\n")
        }
        1 => {
            let k = pick(rng);
            let mut out: Vec<&str> = lines.clone();
            out.insert(k, lines[k]);
            out.join("\n")
        }
        2..=4 => {
            // A number token replaced: by a string, out of range, zero, huge, NaN or infinity.
            let spans: Vec<(usize, usize)> = number_spans(text);
            if spans.is_empty() {
                return text[..text.len() / 2].to_string();
            }
            let (a, b) = spans[rng.random_range(0..spans.len())];
            let replacement = match rng.random_range(0..7) {
                0 => "\"x\"".to_string(),
                1 => format!("-{}", &text[a..b]),
                2 => "0".into(),
                3 => "1e300".into(),
                4 => "nan".into(),
                5 => "NaN".into(),
                _ => "inf".into(),
            };
            format!("{}{}{}", &text[..a], replacement, &text[b..])
        }
        _ => {
            let mut cut = rng.random_range(0..text.len().max(1));
            while !text.is_char_boundary(cut) {
                cut -= 1;
            }
            text[..cut].to_string()
        }
    }
}

/// Byte spans of decimal numbers in `text`.
fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let starts = bytes[i].is_ascii_digit()
            && (i == 0 || !(bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_'));
        if starts {
            let a = i;
            while i < bytes.len() && (bytes[i].is_ascii_digit() || matches!(bytes[i], b'.' | b'e' | b'-')) {
                i += 1;
            }
            out.push((a, i));
        } else {
            i += 1;
        }
    }
    out
}

/// The error is one line and names the file (or the joint, link or chain it is about).
fn assert_named(what: &str, message: &str, file: &str) {
    assert!(!message.trim().is_empty(), "{what}: empty error");
    assert!(!message.contains('\n'), "{what}: error on several lines: {message}");
    let named = message.contains(file)
        || ["joint ", "link ", "chain ", "psi", "tip"].iter().any(|w| message.contains(w));
    assert!(named, "{what}: error names nothing: {message}");
}

fn loads_finite(model: &planner::Model, what: &str) {
    let q = planner::JointVector::zeros();
    let tip = model.fk(&q);
    assert!(tip.translation.vector.iter().all(|v| v.is_finite()), "{what}: loaded with non-finite FK");
    assert!(model.link_radius_m().is_finite() && model.link_radius_m() > 0.0, "{what}: bad radius");
}

fn robot_cases(dir: &Path, stem: &str, n: usize, seed: u64, mutate_urdf: bool) -> (usize, usize) {
    let urdf_text = std::fs::read_to_string(repo().join(format!("scenarios/robots/{stem}.urdf"))).unwrap();
    let settings_text =
        std::fs::read_to_string(repo().join(format!("scenarios/robots/{stem}.toml"))).unwrap();
    let mut rng = Pcg64::seed_from_u64(seed);
    let (mut ok, mut refused) = (0, 0);
    for k in 0..n {
        let (urdf, settings) = if mutate_urdf {
            (mutate(&urdf_text, &mut rng), settings_text.clone())
        } else {
            (urdf_text.clone(), mutate(&settings_text, &mut rng))
        };
        let path = dir.join("arm.urdf");
        std::fs::write(&path, &urdf).unwrap();
        std::fs::write(dir.join("arm.toml"), &settings).unwrap();
        let what = format!("{stem} {} mutation {k}", if mutate_urdf { "URDF" } else { "settings" });
        let result = catch_unwind(AssertUnwindSafe(|| planner::load_robot(&path)));
        match result {
            Err(_) => panic!(
                "{what}: panicked\n--- urdf/settings:\n{}",
                if mutate_urdf { &urdf } else { &settings }
            ),
            Ok(Ok(model)) => {
                loads_finite(&model, &what);
                ok += 1;
            }
            Ok(Err(e)) => {
                let file = if mutate_urdf { "arm.urdf" } else { "arm.toml" };
                assert_named(&what, &e.to_string(), file);
                refused += 1;
            }
        }
    }
    (ok, refused)
}

#[test]
fn mutated_urdf_files_never_panic_and_fail_with_named_errors() {
    let dir = common::scratch("mutated", "urdf");
    let mut total = (0, 0);
    for (i, stem) in ["cp7", "kuka_iiwa", "xarm7"].into_iter().enumerate() {
        let (ok, refused) = robot_cases(&dir, stem, 700, 100 + i as u64, true);
        total = (total.0 + ok, total.1 + refused);
    }
    eprintln!("URDF: {} loaded, {} refused", total.0, total.1);
    assert!(total.1 > 300, "too few refusals: the mutations do not bite");
}

#[test]
fn mutated_settings_files_never_panic_and_fail_with_named_errors() {
    let dir = common::scratch("mutated", "settings");
    let mut total = (0, 0);
    for (i, stem) in ["cp7", "franka_panda"].into_iter().enumerate() {
        let (ok, refused) = robot_cases(&dir, stem, 700, 200 + i as u64, false);
        total = (total.0 + ok, total.1 + refused);
    }
    eprintln!("settings: {} loaded, {} refused", total.0, total.1);
    assert!(total.1 > 300, "too few refusals: the mutations do not bite");
}

#[test]
fn mutated_scenario_files_never_panic_and_fail_with_named_errors() {
    let dir = common::scratch("mutated", "scenario");
    std::fs::create_dir_all(dir.join("robots")).unwrap();
    for f in ["cp7.urdf", "cp7.toml"] {
        std::fs::copy(repo().join("scenarios/robots").join(f), dir.join("robots").join(f)).unwrap();
    }
    let text = std::fs::read_to_string(repo().join("scenarios/paper.toml")).unwrap();
    let mut rng = Pcg64::seed_from_u64(300);
    let (mut ok, mut refused) = (0, 0);
    for k in 0..600 {
        let mutated = mutate(&text, &mut rng);
        let path = dir.join("scenario.toml");
        std::fs::write(&path, &mutated).unwrap();
        let what = format!("scenario mutation {k}");
        match catch_unwind(AssertUnwindSafe(|| harness::scenario::Scenario::load(&path))) {
            Err(_) => panic!("{what}: panicked\n--- scenario:\n{mutated}"),
            Ok(Ok(_)) => ok += 1,
            Ok(Err(e)) => {
                assert_named(&what, &format!("{e:#}"), "scenario.toml");
                refused += 1;
            }
        }
    }
    eprintln!("scenario: {ok} loaded, {refused} refused");
    assert!(refused > 200, "too few refusals: the mutations do not bite");
}
