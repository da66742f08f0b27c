//! The report's replay pages (issue 14): the forward kinematics that runs in the page
//! (`harness/assets/replay_fk.js`, in node) against `harness fk`, on every bundled robot.

use std::path::PathBuf;
use std::process::Command;

use harness::scenario::Scenario;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

#[test]
fn the_pages_forward_kinematics_equals_harness_fk_to_1e_9_m() {
    let dir = std::env::temp_dir().join(format!("harness-report-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (scenario, urdf) in
        [("paper.toml", "cp7.urdf"), ("iiwa.toml", "kuka_iiwa.urdf"), ("panda.toml", "franka_panda.urdf")]
    {
        let sc = Scenario::load(&root().join("scenarios").join(scenario)).unwrap();
        // A few instants' joint values, as a replay page holds them (rounded to 1e-6 rad).
        let qs: Vec<[f64; 7]> = (0..5)
            .map(|k| {
                std::array::from_fn(|i| {
                    let l = sc.model.limits(i);
                    let mid = 0.5 * (l.lower + l.upper);
                    ((mid + 0.4 * (l.upper - l.lower) * ((k * 7 + i) as f64 * 1.3).sin()) * 1e6).round() / 1e6
                })
            })
            .collect();
        let input = serde_json::json!({ "chain": harness::report::replay::chain_json(&sc), "qs": qs });
        let input_path = dir.join(format!("{urdf}.json"));
        std::fs::write(&input_path, input.to_string()).unwrap();
        let script = format!(
            "const fk = require({:?}); const d = JSON.parse(require('fs').readFileSync({:?}, 'utf8')); \
             console.log(JSON.stringify(d.qs.map(q => {{ const t = fk.bodyPoses(d.chain, q).tip; return [t[3], t[7], t[11]]; }})));",
            root().join("harness/assets/replay_fk.js"),
            input_path
        );
        let out = Command::new("node")
            .args(["-e", &script])
            .output()
            .expect("node (Node.js) must be installed for this test");
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let page: Vec<[f64; 3]> = serde_json::from_slice(&out.stdout).unwrap();
        for (q, tip) in qs.iter().zip(&page) {
            let args: Vec<String> = q.iter().map(|v| format!("{v}")).collect();
            let fk = Command::new(env!("CARGO_BIN_EXE_harness"))
                .args([
                    "fk",
                    "--robot",
                    root().join("scenarios/robots").join(urdf).to_str().unwrap(),
                    "--q",
                    &args.join(","),
                ])
                .output()
                .unwrap();
            assert!(fk.status.success(), "{}", String::from_utf8_lossy(&fk.stderr));
            let v: serde_json::Value = serde_json::from_slice(&fk.stdout).unwrap();
            let p: Vec<f64> =
                v["position_m"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
            let d = ((tip[0] - p[0]).powi(2) + (tip[1] - p[1]).powi(2) + (tip[2] - p[2]).powi(2)).sqrt();
            assert!(d < 1e-9, "{urdf} q {q:?}: page {tip:?} vs harness fk {p:?} ({d:e} m)");
        }
    }
}
