"""A Python object as the planner, in process: the messages it gets are the pipe's (checked
against docs/protocol.schema.json's keys), a planner of clients/python runs unchanged and gives
the same run as over the pipe, and a planner's faults are failed runs that name it."""

import json
import sys

import pytest

import cpharness
from conftest import ROOT, cli

sys.path.insert(0, str(ROOT / "clients" / "python" / "examples"))
sys.path.insert(0, str(ROOT / "clients" / "python"))


class Zero:
    """Holds the arm still: the tool stays at P1 while the target goes round."""

    def __init__(self):
        self.hello = None
        self.states = 0

    def reset(self, hello):
        self.hello = hello

    def step(self, state):
        self.states += 1
        self.last = state
        return [0.0] * 7

    def end(self, end):
        self.ended = end


def test_issue_35_a_zero_planner_runs_in_process_with_a_large_error(root):
    sc = cpharness.load("scenarios/paper.toml")
    planner = Zero()
    run = sc.run(planner=planner, layout="none", mode="kinematic")
    assert run.status != "failed" and run.error is None
    assert run.metrics["err_max_mm"] > 100.0, "the tool stays while the target goes round the circle"
    assert run.run["method"] == "ext:python"
    assert planner.hello["type"] == "hello" and planner.hello["protocol"] == 1
    assert planner.states > 1000
    assert planner.ended["completed"] is True
    assert abs(planner.ended["metrics"]["err_max_mm"] - run.metrics["err_max_mm"]) <= 1e-12


def test_the_messages_are_the_protocols(root):
    schema = json.loads((root / "docs" / "protocol.schema.json").read_text())
    defs = schema.get("$defs") or schema.get("definitions")
    planner = Zero()
    cpharness.load("scenarios/paper.toml").run(planner=planner, layout="frame", mode="kinematic", proximity_m=0.1)

    def required(name):
        d = defs[name]
        return set(d.get("required", []))

    assert required("Hello") <= set(planner.hello), required("Hello") - set(planner.hello)
    assert required("State") <= set(planner.last), required("State") - set(planner.last)
    assert len(planner.last["jacobian"]) == 6 and len(planner.last["jacobian"][0]) == 7
    assert planner.last["proximity"], "proximity_m=0.1 lists the pairs near the frame"
    assert {"body", "obstacle", "distance_m", "point_m", "normal"} <= set(planner.last["proximity"][0])


def test_a_clients_planner_runs_in_process_as_over_the_pipe(root, harness_bin, tmp_path):
    from rrc import ResolvedRate

    out = tmp_path / "pipe"
    cli(harness_bin, "run", "scenarios/ci/external.toml", "--method", "ext:rrc", "--layout", "frame", "--mode", "kinematic", "--out", out)
    piped = json.loads((out / "summary.json").read_text())
    sc = cpharness.load("scenarios/ci/external.toml")
    run = sc.run(method="ext:rrc", planner=ResolvedRate(), layout="frame", mode="kinematic")
    assert run.run == piped["run"]
    # JSON with float round trips and pythonize carry the same doubles: the same run.
    for key in ("err_max_mm", "err_rms_mm", "min_clearance_mm", "max_joint_speed_rad_s"):
        assert run.metrics[key] == piped["metrics"][key], key


def test_a_plan_mode_planner_runs_in_process(root):
    class Hold:
        name = "hold"
        mode = "plan"

        def plan(self, hello):
            q = hello["task"]["start_q_rad"]
            return {"t_s": [0.0, hello["task"]["duration_s"]], "q_rad": [q, q]}

    run = cpharness.load("scenarios/paper.toml").run(planner=Hold(), layout="none", mode="kinematic")
    assert run.error is None and run.metrics["err_max_mm"] > 100.0


@pytest.mark.parametrize(
    "answer, words",
    [
        (lambda s: [0.0] * 6, "6 joint velocities"),
        (lambda s: "fast", "returned a str"),
        (lambda s: [float("nan")] * 7, "not finite"),
        (lambda s: {"qdot_rad_s": [0.0] * 7, "speed": 1}, "its command from step: unknown field `speed`"),
        (lambda s: 1 / 0, "raised ZeroDivisionError"),
    ],
)
def test_a_planners_fault_is_a_failed_run_naming_it(root, answer, words):
    class Faulty:
        def step(self, state):
            return answer(state)

    run = cpharness.load("scenarios/paper.toml").run(planner=Faulty(), layout="none", mode="kinematic")
    assert run.status == "failed" and run.metrics is None
    assert "in-process planner `Faulty`" in run.error and words in run.error, run.error


def test_an_object_without_step_is_refused(root):
    with pytest.raises(TypeError, match="step"):
        cpharness.load("scenarios/paper.toml").run(planner=object(), layout="none")
    with pytest.raises(TypeError, match=r"pass an instance \(Zero\(\)\), not the class Zero"):
        cpharness.load("scenarios/paper.toml").run(planner=Zero, layout="none")
    with pytest.raises(cpharness.HarnessError, match="ext:NAME"):
        cpharness.load("scenarios/paper.toml").run(planner=Zero(), method="cp", layout="none")
