"""Issue 42: a researcher's afternoon in a notebook. Scenarios built and changed as data, the
numpy planner state, typed and pickled results, tables of ad-hoc runs, tune, and feedback
that says what a run used."""

import json
import pickle
import time
from pathlib import Path

import numpy as np
import pytest

import cpharness
from conftest import cli

PAPER = "scenarios/paper.toml"


def kinematic(sc):
    """A scenario that runs only cp-opt, kinematic, at T = 0.75 s (quick)."""
    # paper.toml's [method] lists (via, end_of_step_corrections) are sweep axes: None removes them.
    return sc.replace(sweep={"methods": ["cp-opt"], "modes": ["kinematic"], "step_periods_s": [0.75]}, method=None)


def test_a_box_moved_over_five_positions_gives_five_errors(root, tmp_path):
    d = cpharness.load(PAPER).to_dict()
    errors = []
    for x in np.linspace(0.26, 0.34, 5):
        d["layouts"]["post"] = {"boxes": [{"name": "post", "centre_m": [float(x), 0.16, 0.30], "size_m": [0.06, 0.06, 0.30]}]}
        # Built from a dict in another folder: its paths are absolute, it keeps its robot.
        sc = cpharness.Scenario.from_dict(d, base_dir=tmp_path)
        errors.append(sc.run(method="cp-opt", layout="post", mode="kinematic", step_period_s=0.75).err_max_mm)
    assert len(set(errors)) == 5, errors
    # with_box is the same box by a helper.
    helper = cpharness.load(PAPER).with_box("post2", name="post", centre_m=[0.34, 0.16, 0.30], size_m=[0.06, 0.06, 0.30])
    assert helper.run(method="cp-opt", layout="post2", mode="kinematic", step_period_s=0.75).err_max_mm == errors[-1]


def test_to_dict_to_toml_and_loads_round_trip_to_the_same_run(root, tmp_path):
    sc = cpharness.load(PAPER)
    d = sc.to_dict()
    assert Path(d["robot"]["urdf"]).is_absolute() and Path(d["robot"]["urdf"]).exists()
    a = sc.run(method="cp", layout="frame", mode="kinematic", step_period_s=0.5)
    b = cpharness.Scenario.from_dict(d).run(method="cp", layout="frame", mode="kinematic", step_period_s=0.5)
    saved = tmp_path / "elsewhere" / "copy.toml"
    saved.parent.mkdir()
    saved.write_text(sc.to_toml())
    c = cpharness.load(saved).run(method="cp", layout="frame", mode="kinematic", step_period_s=0.5)
    e = cpharness.loads(sc.to_toml()).run(method="cp", layout="frame", mode="kinematic", step_period_s=0.5)
    assert a.metrics == b.metrics == c.metrics == e.metrics
    assert cpharness.Scenario.from_dict(cpharness.Scenario.from_dict(d).to_dict()).to_dict() == d
    # replace merges into a table: the circle's points stay, its speed changes.
    faster = sc.replace(task={"speed_m_s": 0.02})
    assert faster.task["speed_m_s"] == 0.02 and faster.task["radius_m"] == sc.task["radius_m"]
    assert faster.task["duration_s"] == pytest.approx(sc.task["duration_s"] / 2)
    assert "sim" not in sc.replace(sim=None).to_dict()


def test_a_dict_is_checked_as_a_file_is(root):
    d = cpharness.load(PAPER).to_dict()
    d["task"]["speed_ms"] = d["task"].pop("speed_m_s")
    with pytest.raises(cpharness.HarnessError, match="speed_ms"):
        cpharness.Scenario.from_dict(d)
    d = cpharness.load(PAPER).to_dict()
    d["method"] = {"compensation_gain": 5.0}
    with pytest.raises(cpharness.HarnessError, match=r"<dict>: \[method\] compensation_gain: must be in \[0, 2\]"):
        cpharness.Scenario.from_dict(d)
    with pytest.raises(cpharness.HarnessError, match="task.tool_axis is None"):
        cpharness.Scenario.from_dict({**d, "task": {**d["task"], "tool_axis": None}})
    with pytest.raises(cpharness.HarnessError, match=r"<string>:\d+: \[task\]"):
        cpharness.loads(cpharness.load(PAPER).to_toml().replace("speed_m_s = 0.01", "speed_m_s = -1.0"))


def test_runs_and_scenarios_pickle_as_plain_data(root):
    sc = cpharness.load(PAPER)
    run = sc.run(method="cp-opt", layout="frame", mode="kinematic", step_period_s=0.75)
    back = pickle.loads(pickle.dumps(run))
    assert back.metrics == run.metrics and back.status == run.status and back.notes == run.notes
    for name, values in run.series.items():
        assert np.array_equal(back.series[name], values, equal_nan=True), name
    assert repr(back) == repr(run)
    again = pickle.loads(pickle.dumps(sc))
    assert again.to_dict() == sc.to_dict() and again.layouts == sc.layouts
    # An unpickled run still makes its table (its scenario and plan made again from its data).
    assert cpharness.table5([back]).equals(cpharness.table5([run]))


def test_table5_of_ad_hoc_runs_has_a_sweeps_columns(root, tmp_path):
    sc = kinematic(cpharness.load(PAPER)).replace(sweep={"layouts": ["frame"], "methods": ["cp", "cp-opt"]})
    swept = cpharness.sweep(sc, jobs=1)
    runs = [sc.run(method=m, layout="frame") for m in ["cp", "cp-opt"]]
    t5 = cpharness.table5(runs)
    assert list(t5.columns) == list(swept.table5.columns)
    assert list(t5["method"]) == list(swept.table5["method"])
    assert list(t5["run_id"]) == list(swept.table5["run_id"]), "the same runs, the same ids"
    assert np.allclose(t5["err_max_mm"], swept.table5["err_max_mm"], rtol=0, atol=0)
    segs = cpharness.segments(runs)
    assert list(segs.columns) == list(swept.segments.columns) and len(segs) == 16
    kept = cpharness.tables(runs, out=tmp_path / "tables")
    assert (tmp_path / "tables" / "table5.csv").exists() and len(kept.runs) == 2


def test_typed_results_and_run_failed(root, tmp_path, harness_bin):
    sc = cpharness.load(PAPER)
    run = sc.run(method="cp-opt", layout="frame", mode="kinematic", step_period_s=0.75)
    assert isinstance(run.err_max_mm, float) and run.err_max_mm == run.metrics["err_max_mm"]
    assert run.err_max_after_start_mm == run.metrics["err_max_after_start_mm"]
    assert run.raise_for_status() is run and run.ok
    assert "start" not in run.summary and run.start["q_rad"]
    assert cpharness.__version__ in cli(harness_bin, "--version").stdout

    class Wrong:
        def step(self, state):
            return [float("nan")] * 7

    failed = sc.run(planner=Wrong(), layout="none", mode="kinematic")
    assert failed.status == "failed" and failed.metrics is None and not failed.ok
    with pytest.raises(cpharness.RunFailed, match="not finite"):
        failed.err_max_mm
    with pytest.raises(cpharness.RunFailed, match="Wrong"):
        failed.raise_for_status()
    assert "failed:" in repr(failed)


def test_save_writes_what_harness_run_writes(root, harness_bin, tmp_path):
    run = cpharness.load(PAPER).run(method="cp", layout="frame", mode="kinematic", step_period_s=0.75)
    mine = run.save(tmp_path / "mine")
    cli(harness_bin, "run", PAPER, "--method", "cp", "--layout", "frame", "--mode", "kinematic", "--step-period", "0.75", "--out", tmp_path / "cli")
    assert (Path(mine) / "series.csv").read_bytes() == (tmp_path / "cli" / "series.csv").read_bytes()
    ours, theirs = (json.loads((p / "summary.json").read_text()) for p in [Path(mine), tmp_path / "cli"])
    for d in (ours, theirs):
        d.pop("wall_time_s"), d.pop("plan_time_us")
    assert ours == theirs
    assert set(run.summary) == set(theirs) | {"wall_time_s", "plan_time_us"}


class NumpyZero:
    """A zero planner that keeps what it was given."""

    def __init__(self):
        self.zero = np.zeros(7)
        self.seen = []

    def step(self, state):
        if len(self.seen) < 2:
            self.seen.append(state)
            self.first_q = state["q_rad"].copy()
        return self.zero


def test_the_numpy_state_is_arrays_filled_in_place(root):
    sc = cpharness.load(PAPER)
    planner = NumpyZero()
    run = sc.run(planner=planner, layout="frame", mode="kinematic", proximity_m=0.5)
    assert run.ok, run.error
    a, b = planner.seen
    assert a is b and a["q_rad"] is b["q_rad"], "the same dict and arrays every tick"
    assert a["q_rad"].shape == (7,) and a["jacobian"].shape == (6, 7) and a["tool"]["rotation"].shape == (3, 3)
    assert a["target"]["position_m"].shape == (3,) and a["target_twist"]["linear_m_s"].shape == (3,)
    assert isinstance(a["t_s"], float) and isinstance(a["tick"], int)
    p = a["proximity_arrays"]
    assert p["distance_m"].shape == (len(p["obstacle"]),) and p["point_m"].shape == (len(p["obstacle"]), 3)
    assert len(a["proximity"]) == len(p["obstacle"]), "the protocol's list of pairs beside the arrays"
    # The state the dict form gives, number for number, at the first tick.
    lists = {}

    class Lists:
        state_format = "lists"

        def step(self, state):
            lists.setdefault("first", state)
            return [0.0] * 7

    sc.run(planner=Lists(), layout="frame", mode="kinematic", proximity_m=0.5)
    first = lists["first"]
    assert np.array_equal(np.array(first["q_rad"]), planner.first_q)
    assert not isinstance(first["jacobian"], np.ndarray)


def test_column_and_row_vectors_are_answers_and_other_shapes_say_theirs(root):
    sc = cpharness.load(PAPER)

    class Shaped:
        def __init__(self, shape):
            self.zero = np.zeros(shape)

        def step(self, state):
            return self.zero

    for shape in [(7,), (7, 1), (1, 7)]:
        assert sc.run(planner=Shaped(shape), layout="none", mode="kinematic").ok, shape

    class NumpyCommand:
        def step(self, state):
            return {"qdot_rad_s": np.zeros(7), "labels": {"singular": np.bool_(False)}}

    assert sc.run(planner=NumpyCommand(), layout="none", mode="kinematic").ok, "numpy inside a command dict"
    with pytest.raises(TypeError, match="layout: a str"):
        sc.run(method="cp", layout=1)
    bad = sc.run(planner=Shaped((7, 2)), layout="none", mode="kinematic")
    assert "shape (7, 2)" in bad.error and "(7,)" in bad.error


def test_a_late_answer_in_process_is_a_failed_row(root):
    class Slow:
        def step(self, state):
            if state["tick"] == 3:
                time.sleep(0.3)
            return np.zeros(7)

    run = cpharness.load(PAPER).run(planner=Slow(), layout="none", mode="kinematic", timeout_s=0.1)
    assert run.status == "failed" and "timeout" in run.error and "Slow" in run.error, run.error


def test_arguments_are_named_in_errors(root):
    sc = cpharness.load(PAPER)
    with pytest.raises(TypeError, match="step_period_s"):
        sc.run(method="cp", layout="none", step_period_s="0.5")
    with pytest.raises(TypeError, match="centre_m"):
        sc.with_box("x", name="b", centre_m=0.3, size_m=[0.1, 0.1, 0.1])
    with pytest.raises(cpharness.HarnessError, match="timeout_s"):
        sc.run(method="cp", layout="none", timeout_s=1.0)


def test_notes_say_what_the_run_used(root):
    sc = cpharness.load(PAPER).replace(sim={"drive": ["ideal", "impedance"]})
    run = sc.run(method="cp", layout="none", mode="physics", drive="impedance", step_period_s=0.75)
    assert not any("drive=ideal" in n for n in run.notes), run.notes
    assert any("plant physics-impedance" in n for n in run.notes), run.notes
    # cp reads no `via` and no `end_of_step_corrections`: paper.toml's lists of them are not its.
    assert not any("via=" in n or "end_of_step_corrections" in n for n in run.notes), run.notes
    kinematic_run = sc.run(method="diffik", layout="none", mode="kinematic", drive="impedance", step_period_s=0.5)
    assert any("drive= is not read by a kinematic run" in n for n in kinematic_run.notes), kinematic_run.notes
    assert any("step_period_s= is not read by diffik" in n for n in kinematic_run.notes), kinematic_run.notes


def test_tunables_say_default_range_unit_and_methods(root):
    t = cpharness.load(PAPER).tunables
    gain = t["cp-opt"]["compensation_gain"]
    assert gain["default"] == 1.0 and gain["min"] == 0.0 and gain["max"] == 2.0 and gain["range"] == "[0, 2]"
    assert set(gain["methods"]) == {"cp", "cp-opt"}
    assert t["cp-opt"]["psi_rate_max_rad_s"]["unit"] == "rad/s" and t["cp-opt"]["psi_rate_max_rad_s"]["min_exclusive"]
    assert t["common"]["via"]["choices"] == ["heuristic", "rest", "path"]


def test_a_sweep_without_out_leaves_no_folder_and_reports_progress(root, tmp_path, monkeypatch):
    monkeypatch.setenv("TMPDIR", str(tmp_path))
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", None)
    seen = []
    sc = kinematic(cpharness.load(PAPER)).replace(sweep={"layouts": ["none"]})
    results = cpharness.sweep(sc, jobs=1, progress=lambda done, total, failed: seen.append((done, total, failed)))
    assert results.out is None and len(results.runs) == 1 and list(tmp_path.iterdir()) == []
    assert seen == [(1, 1, 0)]
    assert pickle.loads(pickle.dumps(results)).runs.equals(results.runs)


def test_tune_returns_its_tables(root, tmp_path):
    sc = kinematic(cpharness.load(PAPER)).replace(
        tune={
            "method": "cp-opt",
            "train_layouts": ["frame"],
            "test_layouts": ["post"],
            "sampler": "random",
            "trials": 2,
            "batch_size": 2,
            "seed": 3,
            "space": {"compensation_gain": {"min": 0.5, "max": 1.5}},
            "objectives": [{"metric": "err_max_after_start_mm", "aggregate": "max", "direction": "minimize"}],
        }
    )
    path = tmp_path / "tune.toml"
    path.write_text(sc.to_toml())
    done = cpharness.tune(path, tmp_path / "out", jobs=1)
    assert done.status == "done", done.message
    assert len(done.trials) == 2 and "compensation_gain" in done.trials.columns
    assert len(done.pareto) >= 1 and len(done.validation) >= 1 and "[method]" in done.best_toml
