"""The GIL is released while Rust runs, and Ctrl-C ends a run (KeyboardInterrupt) at once."""

import csv
import signal
import subprocess
import sys
import threading
import time

import cpharness
from conftest import ROOT


def test_the_gil_is_released_while_a_run_runs(root):
    sc = cpharness.load("scenarios/paper.toml")
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    started = time.perf_counter()
    sc.run(method="cp", layout="frame", mode="physics")
    took = time.perf_counter() - started
    done.set()
    t.join()
    during = [x for x in ticks if started < x < started + took]
    # A held GIL would let the counter run only at the waiting thread's 50 ms looks.
    assert took > 0.3 and len(during) > took / 0.01, (took, len(during))


def test_ctrl_c_ends_a_run_and_raises_keyboard_interrupt(root):
    script = (
        "import time, cpharness\n"
        "class Slow:\n"
        "    def step(self, state):\n"
        "        time.sleep(0.001)\n"
        "        return [0.0] * 7\n"
        "sc = cpharness.load('scenarios/paper.toml')\n"
        "print('ready', flush=True)\n"
        "t = time.perf_counter()\n"
        "try:\n"
        "    sc.run(planner=Slow(), layout='none', mode='kinematic')\n"
        "    print('finished', flush=True)\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted after', round(time.perf_counter() - t, 2), flush=True)\n"
    )
    p = subprocess.Popen([sys.executable, "-c", script], cwd=ROOT, stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "ready"
    time.sleep(0.5)
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=30)
    assert out.startswith("interrupted after"), out
    assert float(out.split()[-1]) < 2.0, out


def test_ctrl_c_stops_a_sweep_and_keeps_its_finished_runs(root, tmp_path):
    out = tmp_path / "sweep"
    script = (
        "import cpharness\n"
        "print('ready', flush=True)\n"
        "try:\n"
        f"    cpharness.sweep('scenarios/ci/paper.toml', jobs=1, out={str(out)!r})\n"
        "    print('finished', flush=True)\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted', flush=True)\n"
    )
    p = subprocess.Popen([sys.executable, "-c", script], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    assert p.stdout.readline().strip() == "ready"
    time.sleep(6.0)
    p.send_signal(signal.SIGINT)
    stdout, _ = p.communicate(timeout=60)
    assert stdout.strip() == "interrupted", stdout
    with open(out / "runs.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    # The runs finished before Ctrl-C are written with their numbers; the rest are rows that
    # say they were not started (36 runs in the whole sweep).
    done = [r for r in rows if r["status"] == "ok"]
    skipped = [r for r in rows if r["error"] == "interrupted before it started"]
    assert len(rows) == 36 and done and skipped and len(done) + len(skipped) == 36, (len(done), len(skipped))
    assert all(r["err_max_mm"] for r in done) and not any(r["err_max_mm"] for r in skipped)
