"""A parametric study from Python (docs/python.md): the paper's post moved along a line past
the circle, cp-opt's and diffik's largest error after the start against the post's position.

    python python/examples/box_study.py docs/python_box_study.png   # from the repository's root
"""

import sys
from typing import Dict, List

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import cpharness

sc = cpharness.load("scenarios/paper.toml")
xs = np.linspace(0.22, 0.38, 9)  # the post's centre x [m]; y, z and size as paper.toml's
runs: Dict[str, List[cpharness.Run]] = {"cp-opt": [], "diffik": []}
for x in xs:
    layout = f"post_x{x:.2f}"  # named by the position, so that Table 5 tells them apart
    moved = sc.with_box(layout, name="post", centre_m=[x, 0.16, 0.30], size_m=[0.06, 0.06, 0.30])
    for method in runs:
        runs[method].append(moved.run(method=method, layout=layout, mode="kinematic", step_period_s=0.75))

fig, ax = plt.subplots(figsize=(6, 3.5))
for method, rs in runs.items():
    ok = [r for r in rs if r.ok]
    ax.plot([x for x, r in zip(xs, rs) if r.ok], [r.err_max_after_start_mm for r in ok], "o-", label=method)
    # A run inside the method's safety distance is marked, one in contact flagged: say so.
    noted = [(x, r.err_max_after_start_mm) for x, r in zip(xs, rs) if r.ok and r.status != "ok"]
    if noted:
        ax.plot(*zip(*noted), "x", color="red", markersize=10)
ax.set_xlabel("post centre x [m]")
ax.set_ylabel("largest error after the start [mm]")
ax.set_yscale("log")
ax.set_title("cp7, the paper's circle, kinematic, T = 0.75 s (x: marked or flagged)", fontsize=10)
ax.legend()
fig.tight_layout()
fig.savefig(sys.argv[1] if len(sys.argv) > 1 else "box_study.png", dpi=110)
print(cpharness.table5([r for rs in runs.values() for r in rs])[["layout", "method", "err_max_after_start_mm", "contacts", "status"]])
