"""Scenario.run against `harness run`: the same metrics to 1e-9 (they are the same code, so in
fact to the bit), numpy series matching series.csv, the errors the CLI prints."""

import csv
import json
import math

import numpy as np
import pytest

import cpharness
from conftest import cli

PAPER = "scenarios/paper.toml"


def cli_run(harness_bin, tmp_path, *args):
    out = tmp_path / "run"
    cli(harness_bin, "run", PAPER, "--out", out, *args)
    return json.loads((out / "summary.json").read_text()), out


def test_issue_35_run_equals_harness_run_to_1e9(root, harness_bin, tmp_path):
    sc = cpharness.load(PAPER)
    run = sc.run(method="cp-opt", layout="frame", mode="kinematic", step_period_s=0.75)
    summary, _ = cli_run(
        harness_bin, tmp_path, "--method", "cp-opt", "--layout", "frame", "--mode", "kinematic", "--step-period", "0.75"
    )
    assert run.status == summary["status"] == "ok"
    assert abs(run.metrics["err_max_mm"] - summary["metrics"]["err_max_mm"]) <= 1e-9
    # Every metric, not just the headline one.
    for key, value in summary["metrics"].items():
        if isinstance(value, float):
            assert abs(run.metrics[key] - value) <= 1e-9, key
        else:
            assert run.metrics[key] == value, key
    assert run.flags == summary["flags"] and run.marks == summary["marks"]
    assert run.run == summary["run"]
    assert len(run.segments) == len(summary["metrics"]["segments"]) == 8
    assert run.segments[0]["segment"] == 1
    assert run.segments[3]["err_max_mm"] == summary["metrics"]["segments"][3]["err_max_mm"]
    assert run.error is None


def test_series_are_numpy_arrays_matching_series_csv(root, harness_bin, tmp_path):
    sc = cpharness.load(PAPER)
    run = sc.run(method="cp", layout="none", mode="physics", drive="impedance", step_period_s=0.75)
    _, out = cli_run(
        harness_bin, tmp_path, "--method", "cp", "--layout", "none", "--mode", "physics", "--drive", "impedance", "--step-period", "0.75"
    )
    s = run.series
    assert isinstance(s["t_s"], np.ndarray) and s["t_s"].dtype == np.float64
    n = len(s["t_s"])
    assert s["q_rad"].shape == (n, 7) and s["target_m"].shape == (n, 3) and s["tau_nm"].shape == (n, 7)
    assert np.all(np.isnan(s["clearance_mm"])), "no obstacles: no clearance"
    with open(out / "series.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    # series.csv keeps every 50 ms, rounded to 1e-9 rad and 1 nm; the arrays keep every tick.
    by_t = {round(t, 6): k for k, t in enumerate(s["t_s"])}
    for row in rows[:: max(1, len(rows) // 50)]:
        k = by_t[round(float(row["t_s"]), 6)]
        for j in range(7):
            assert abs(s["q_rad"][k, j] - float(row[f"q{j + 1}_rad"])) <= 1e-9
        assert abs(s["err_mm"][k] - float(row["err_mm"])) <= 1e-6
        assert abs(s["psi_rad"][k] - float(row["psi_rad"])) <= 1e-9
        assert abs(s["tau_nm"][k, 1] - float(row["tau2_nm"])) <= 1e-6
    assert abs(np.max(s["err_mm"]) - run.metrics["err_max_mm"]) <= 1e-9
    pandas = pytest.importorskip("pandas")
    df = run.to_pandas()
    assert isinstance(df, pandas.DataFrame) and len(df) == n
    assert set(rows[0].keys()) <= set(df.columns), set(rows[0].keys()) - set(df.columns)


def test_set_and_defaults_are_the_clis(root, harness_bin, tmp_path):
    sc = cpharness.load(PAPER)
    run = sc.run(method="cp-opt", layout="frame", mode="kinematic", set={"end_of_step_corrections": 2})
    summary, _ = cli_run(
        harness_bin, tmp_path, "--method", "cp-opt", "--layout", "frame", "--mode", "kinematic", "--set", "end_of_step_corrections=2"
    )
    assert run.metrics["err_max_mm"] == summary["metrics"]["err_max_mm"]
    assert run.run["tunables"]["end_of_step_corrections"] == 2
    assert any("first value" in n for n in run.notes)
    assert not any("drive=" in n for n in run.notes), "exact integration has no drive"
    defaulted = sc.run(mode="kinematic")
    assert defaulted.run["method"] == "common" and defaulted.run["layout"] == "none"
    assert "no method= given: took common, the scenario's first" in defaulted.notes
    assert "no layout= given: took none, the scenario's first" in defaulted.notes


def test_a_missing_file_raises_naming_it(root):
    with pytest.raises(FileNotFoundError, match="no/such/scenario.toml"):
        cpharness.load("no/such/scenario.toml")


def test_bad_input_raises_the_clis_line(root, harness_bin, tmp_path):
    sc = cpharness.load(PAPER)
    with pytest.raises(cpharness.HarnessError) as e:
        sc.run(method="cp", layout="nowhere")
    line = cli(harness_bin, "run", PAPER, "--method", "cp", "--layout", "nowhere", "--out", tmp_path / "x", check=False).stderr
    assert str(e.value) in line and "nowhere" in str(e.value)
    with pytest.raises(cpharness.HarnessError, match="compensation_gain"):
        sc.run(method="common", layout="none", set={"compensation_gain": 0.5})
    with pytest.raises(cpharness.HarnessError, match="unknown drive"):
        sc.run(method="cp", layout="none", drive="hydraulic")
    with pytest.raises(cpharness.HarnessError, match="method"):
        sc.run(method="rrt", layout="none")
    with pytest.raises(cpharness.HarnessError, match="--via: cp-opt does not read it"):
        sc.run(method="cp-opt", layout="none", via="path")
    bad = tmp_path / "bad.toml"
    bad.write_text((root / PAPER).read_text().replace("speed_m_s", "speed_ms", 1))
    with pytest.raises(cpharness.HarnessError, match=r"bad.toml: line \d+.*speed_ms"):
        cpharness.load(bad)


def test_scenario_is_inspectable(root):
    sc = cpharness.load(PAPER)
    assert sc.name == "paper" and set(sc.layouts) >= {"none", "frame"}
    assert sc.methods == ["common", "cp", "cp-opt", "diffik"]
    assert 0.75 in sc.step_periods_s
    assert sc.robot["redundancy_joint"] == "cp7_joint4" and len(sc.robot["joints"]) == 7
    task = sc.task
    assert task["radius_m"] > 0 and len(task["teaching_times_s"]) == task["teaching_points"] == 8
    assert "compensation_gain" in sc.tunables["cp-opt"]
    m = sc.feasibility_map("frame")
    k, j = len(m["t_s"]), len(m["psi_rad"])
    branch = m["startable"][0]
    cells = m["branches"][branch]["cells"]
    assert cells.shape == (k, j) and (cells == 0).any()
    layouts = sc.describe_layouts()
    assert {f["name"] for f in layouts["fixed"]} >= {"none", "frame"}


def test_robot_fk_ik_are_the_clis(root, harness_bin):
    urdf = "scenarios/robots/cp7.urdf"
    q = [0.1, 0.5, -0.2, -1.2, 0.3, 0.8, 0.0]
    assert cpharness.fk(urdf, q) == json.loads(cli(harness_bin, "fk", "--robot", urdf, "--q", ",".join(map(str, q))).stdout)
    assert cpharness.robot(urdf) == json.loads(cli(harness_bin, "robot", "--robot", urdf).stdout)
    pose = cpharness.fk(urdf, q)
    sol = cpharness.ik(urdf, pose["position_m"], pose["rotation"], psi_rad=pose["psi_rad"], branch=pose["branch"])
    assert max(abs(a - b) for a, b in zip(sol["solutions"][0]["q"], q)) < 1e-9, sol
    flat = cpharness.ik(urdf, pose["position_m"], pose["rotation_row_major"], psi_rad=pose["psi_rad"], all=True)
    assert any(max(abs(a - b) for a, b in zip(s["q"], q)) < 1e-9 for s in flat["solutions"])
    with pytest.raises(FileNotFoundError, match="nothing.urdf"):
        cpharness.robot("nothing.urdf")
    assert not math.isnan(pose["psi_rad"])


def test_issue_41_distances_are_harness_scene_q(root, harness_bin):
    """Scenario.distances is `harness scene --q`: the same pairs and the same numbers."""
    scenario = "scripts/geometry/panda_box.toml"
    q = [0.1, -0.3, 0.2, -2.0, 0.1, 1.8, 0.6]
    ours = cpharness.load(scenario).distances(q, layout="box")
    out = cli(harness_bin, "scene", scenario, "--layout", "box", "--q", ",".join(repr(v) for v in q)).stdout
    theirs = json.loads(out)
    assert ours["distances"] == theirs["distances"] and ours["self"] == theirs["self"]
    links = {d["link"] for d in ours["distances"]}
    assert "panda_hand" in links and "panda_leftfinger" in links
    assert all(math.isfinite(d["distance_m"]) for d in ours["distances"])
    with pytest.raises(cpharness.HarnessError, match="outside its limits"):
        cpharness.load(scenario).distances([0.0, 0.0, 0.0, -3.5, 0.0, 0.0, 0.0], layout="box")
