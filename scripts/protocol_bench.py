#!/usr/bin/env python3
"""The external planner protocol's cost (issue 24), in one table for the README.

For cp7 on the paper's circle (62.8 s, impedance drive, servo tick 10 ms: 6,283 ticks), with
and without the frame: the round trip per tick with a planner that answers zero velocities
at once (`rrc_client --hold` in Rust, a Python `Planner` that returns zeros), i.e. what the
protocol itself costs (the state built, sent, read, answered, the answer read); and the wall
time of a whole run of the Rust client, the Python resolved-rate example and the built-in
diffik, alternately, best of --repeat; and the floor under all of it, a line of a state's size
through a pipe to `cat` and back. Where the `cpharness` package is installed (issue 35:
`pip install ./python`), the same two Python planners also run as objects in this process
(`Scenario.run(planner=...)`: the messages as dicts, no subprocess, no JSON). Standard library
only (and cpharness, when there).

    python3 scripts/protocol_bench.py [--repeat 5]
    target/ci-venv/bin/python scripts/protocol_bench.py [--repeat 5]   # with the in-process rows
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
HARNESS = os.path.join(ROOT, "target", "release", "harness")
CLIENT = os.path.join(ROOT, "target", "release", "examples", "rrc_client")

SCENARIO = """name = "protocol-bench"
[robot]
urdf = "{root}/scenarios/robots/cp7.urdf"
[task]
p1_m = [0.6470142500145333, 0.0, 0.32574643749636667]
p2_m = [0.4994646902069464, 0.08619785339595142, 0.35401404210866827]
p3_m = [0.5035210597785205, -0.08619785339595137, 0.370239520394965]
speed_m_s = 0.01
tool_axis = "normal"
[layouts.none]
[[layouts.frame.frames]]
name = "frame"
centre_m = [0.5143383078907675, -0.021016250986559043, 0.46173579846871854]
rpy_rad = [-0.2701000872578433, 1.2999730462836883, -2.90696311293128]
outer_width_m = 0.6
outer_height_m = 0.5
bar_thickness_m = 0.06
depth_m = 0.08
[external.rs_hold]
command = ["{client}", "--hold"]
[external.py_hold]
command = ["python3", "{hold}"]
[external.rs_rrc]
command = ["{client}"]
tunables = ["control_tick_s", "diffik_kp_per_s"]
[external.np_zero]
command = ["false"]
[external.py_rrc]
command = ["python3", "{root}/clients/python/examples/rrc.py"]
proximity_m = 0.1
tunables = ["control_tick_s", "diffik_kp_per_s", "diffik_damping", "diffik_influence_m", "diffik_null_gain"]
[sim]
drive = "impedance"
"""

HOLD = """import sys
sys.path.insert(0, {clients!r})
from harness_client import Planner, serve
class Hold(Planner):
    name = "hold"
    def step(self, state):
        return [0.0] * 7
serve(Hold())
"""


def run(scenario, method, layout):
    out = subprocess.run(
        [HARNESS, "run", scenario, "--method", method, "--layout", layout, "--out", os.path.join(os.path.dirname(scenario), "out")],
        check=True, capture_output=True, text=True,
    )
    summary = json.loads(out.stdout)
    if summary.get("error"):
        sys.exit("%s on %s failed: %s" % (method, layout, summary["error"]))
    ticks = round(62.832 / 0.01)
    return summary["wall_time_s"], summary["plan_time_us"] / ticks


def in_process(scenario, method, planner, layout):
    """The run of a Python object as `method`'s planner, in this process (cpharness); with no
    object, the built-in `method` run by cpharness in this process on the same plant."""
    import cpharness

    if planner is None:
        run = cpharness.load(scenario).run(method=method, layout=layout)
    else:
        run = cpharness.load(scenario).run(method=method, planner=planner, layout=layout)
    if run.error:
        sys.exit("%s in process on %s failed: %s" % (method, layout, run.error))
    ticks = round(62.832 / 0.01)
    return run.summary["wall_time_s"], run.summary["plan_time_us"] / ticks


def objects():
    """The two Python planners as objects (None without cpharness)."""
    try:
        import cpharness  # noqa: F401
    except ImportError:
        return None
    sys.path.insert(0, os.path.join(ROOT, "clients", "python"))
    sys.path.insert(0, os.path.join(ROOT, "clients", "python", "examples"))
    from harness_client import Planner
    from rrc import ResolvedRate

    class Hold(Planner):
        name = "hold"

        def step(self, state):
            return [0.0] * 7

    import numpy

    class NumpyZero:
        """A plain object: the numpy state, filled in place; the answer an array it keeps."""

        def __init__(self):
            self.zero = numpy.zeros(7)

        def step(self, state):
            return self.zero

    return {"ext:py_hold": Hold, "ext:py_rrc": ResolvedRate, "ext:np_zero": NumpyZero, "diffik": lambda: None}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    subprocess.run(["cargo", "build", "--release", "--quiet", "-p", "harness", "--bin", "harness", "--example", "rrc_client",
                    "--example", "pipe_floor"], check=True, cwd=ROOT)
    tmp = tempfile.mkdtemp(prefix="protocol-bench-")
    hold = os.path.join(tmp, "hold.py")
    with open(hold, "w") as f:
        f.write(HOLD.format(clients=os.path.join(ROOT, "clients", "python")))
    scenario = os.path.join(tmp, "bench.toml")
    with open(scenario, "w") as f:
        f.write(SCENARIO.format(root=ROOT, client=CLIENT, hold=hold))
    methods = ["ext:rs_hold", "ext:py_hold", "ext:rs_rrc", "ext:py_rrc", "diffik"]
    made = objects()
    if made:
        methods[4:4] = ["in:py_hold", "in:py_rrc", "in:np_zero", "in:diffik"]
    best = {}
    floor = float("inf")
    for _ in range(args.repeat):
        out = subprocess.run([os.path.join(ROOT, "target", "release", "examples", "pipe_floor")], check=True,
                             capture_output=True, text=True)
        floor = min(floor, float(out.stdout))
        for layout in ["none", "frame"]:
            for m in methods:
                if m.startswith("in:"):
                    ext = "diffik" if m == "in:diffik" else "ext:" + m[3:]
                    wall, per_tick = in_process(scenario, ext, made[ext](), layout)
                else:
                    wall, per_tick = run(scenario, m, layout)
                w0, p0 = best.get((m, layout), (float("inf"), float("inf")))
                best[(m, layout)] = (min(w0, wall), min(p0, per_tick))
    print("| planner | layout | command time per tick [us] | whole run [s] | run / diffik |")
    print("| --- | --- | ---: | ---: | ---: |")
    names = {
        "ext:rs_hold": "Rust client, zero answer (`rrc_client --hold`): the protocol alone",
        "ext:py_hold": "Python client, zero answer: the protocol alone",
        "ext:rs_rrc": "Rust client, resolved rate (`harness/examples/rrc_client.rs`)",
        "ext:py_rrc": "Python resolved rate (`clients/python/examples/rrc.py`)",
        "in:py_hold": "Python object in process (`cpharness`), zero answer",
        "in:py_rrc": "Python resolved rate in process (`cpharness`, rrc.py's object)",
        "in:np_zero": "Python object in process, numpy state, zero answer",
        "in:diffik": "built-in `diffik`, run by `cpharness` in this process",
        "diffik": "built-in `diffik` (in-process)",
    }
    for layout in ["none", "frame"]:
        base = best[("diffik", layout)][0]
        for m in methods:
            wall, per_tick = best[(m, layout)]
            print("| %s | %s | %.1f | %.2f | %.2fx |" % (names[m], layout, per_tick, wall, wall / base))
    print("| the pipe alone: 1,300 bytes to `cat` and back, no JSON (`harness/examples/pipe_floor.rs`) | - | %.1f | - | - |" % floor)


if __name__ == "__main__":
    main()
