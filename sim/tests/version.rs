//! The rapier version the summaries record is the one Cargo.lock resolves.

#[test]
fn the_recorded_rapier_version_is_the_locked_one() {
    let lock = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../Cargo.lock")).unwrap();
    let at = lock.find("name = \"rapier3d-f64\"").expect("rapier3d-f64 in Cargo.lock");
    let version =
        lock[at..].lines().nth(1).and_then(|l| l.strip_prefix("version = ")).unwrap().trim_matches('"');
    assert_eq!(version, sim::RAPIER_VERSION);
}
