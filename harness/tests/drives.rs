//! The drive models in the closed loop (issue 10): what a realistic plant changes on the
//! paper's scenario, and how bad `[sim]` values are reported.

use std::path::{Path, PathBuf};

use harness::run::closed_loop::{self, Mode, RunRecord, RunSpec};
use harness::run::metrics::Metrics;
use harness::scenario::Scenario;
use planner::methods::{MethodKind, MethodSettings};
use sim::{DriveKind, SimParams};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn run(sc: &Scenario, method: MethodKind, mode: Mode, drive: DriveKind) -> (RunRecord, Metrics) {
    let task = sc.task("frame").unwrap();
    // cp-opt with our end-of-step landing: its kinematic error (0.086 mm) is small enough that
    // the impedance drive's start transient shows (the paper's cp-opt, 0.181 mm, hides it).
    let settings =
        MethodSettings { step_period_s: 0.75, end_of_step_corrections: 2, ..MethodSettings::default() };
    let record = closed_loop::run(&RunSpec {
        task,
        method,
        settings,
        sim: SimParams { drive, ..SimParams::default() },
        mode,
        record_tick_s: 0.01,
        external: None,
        plausible_error_m: None,
        geometry: None,
        acm: None,
    });
    assert!(record.error.is_none(), "{method} {drive:?}: {:?}", record.error);
    let metrics = Metrics::of(&record, &task).expect("a completed run has metrics");
    (record, metrics)
}

#[test]
fn impedance_on_the_paper_frame_differs_visibly_from_kinematic_without_contacts() {
    let sc = Scenario::load(&root().join("scenarios/paper.toml")).unwrap();
    for method in [MethodKind::CpOpt, MethodKind::DiffIk] {
        let (_, kinematic) = run(&sc, method, Mode::Kinematic, DriveKind::Ideal);
        let (_, ideal) = run(&sc, method, Mode::Physics, DriveKind::Ideal);
        let (record, impedance) = run(&sc, method, Mode::Physics, DriveKind::Impedance);
        let (k, i, z) = (kinematic.whole.err_max_mm, ideal.whole.err_max_mm, impedance.whole.err_max_mm);
        // The ideal drive is the kinematic mode to micrometres; the impedance drive is not.
        assert!((i - k).abs() < 0.002, "{method}: ideal {i:.4} mm vs kinematic {k:.4} mm");
        assert!(z - k > 0.03, "{method}: impedance {z:.4} mm vs kinematic {k:.4} mm");
        assert!(impedance.collision_free && impedance.whole.contacts == 0, "{method}: contacts");
        let ratio = record.max_torque_ratio.expect("torque drives report their torques");
        assert!(ratio > 0.0 && ratio < 1.0, "{method}: torque ratio {ratio}");
        let torques = record.samples.iter().filter(|s| s.torque_nm.is_some()).count();
        assert_eq!(torques, record.samples.len(), "every sample has the drive torques");
    }
}

fn load_with_sim(dir: &Path, name: &str, sim: &str) -> String {
    let text = std::fs::read_to_string(root().join("scenarios/paper.toml")).unwrap().replace(
        "urdf = \"robots/cp7.urdf\"",
        &format!("urdf = {:?}", root().join("scenarios/robots/cp7.urdf")),
    );
    let text = match text.find("[sim]") {
        Some(i) => format!("{}[sim]\n{sim}\n", &text[..i]),
        None => format!("{text}\n[sim]\n{sim}\n"),
    };
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    Scenario::load(&path).map(|_| String::new()).unwrap_or_else(|e| format!("{e:#}"))
}

#[test]
fn bad_sim_values_name_the_file_the_line_and_the_key() {
    let dir = std::env::temp_dir().join(format!("harness_drives_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (file, sim, key) in [
        ("unknown_drive.toml", "drive = \"stiff\"", "drive"),
        ("unknown_interface.toml", "interface = \"fast\"", "interface"),
        ("negative_scale.toml", "drive = \"impedance\"\ndrive_gain_scale = -1.0", "drive_gain_scale"),
        ("long_delay.toml", "command_delay_s = 5.0", "command_delay_s"),
        ("noise.toml", "joint_noise_rad = -1e-3", "joint_noise_rad"),
        ("coarse_step.toml", "drive = \"impedance\"\nphysics_step_s = 0.0015", "physics_step_s"),
        ("unstable.toml", "drive = \"impedance\"\narmature_kg_m2 = 0.0\ndrive_gain_scale = 50.0", "drive"),
    ] {
        let err = load_with_sim(&dir, file, sim);
        assert!(err.contains(file), "{file}: {err}");
        assert!(err.contains(key), "{file}: no key {key} in {err}");
        // `file:LINE: [sim] key` (checked values) or `file: line LINE, column C, key` (parse errors).
        let after = err.split(file).nth(1).unwrap_or_default();
        let number = after.trim_start_matches(':').trim_start().trim_start_matches("line ");
        let line: usize =
            number.chars().take_while(char::is_ascii_digit).collect::<String>().parse().unwrap_or(0);
        assert!(line > 0, "{file}: no line number in {err}");
    }
    assert_eq!(load_with_sim(&dir, "good.toml", "drive = [\"ideal\", \"impedance\", \"velocity_pi\"]"), "");
}
