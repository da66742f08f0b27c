#!/usr/bin/env python3
"""Markdown table of criterion estimates with ratios against the numerical peer.

Usage: python3 scripts/bench_table.py [target/criterion]
Reads <dir>/<group>/<bench>/new/estimates.json (criterion's output) for the IK groups.
"""
import json
import pathlib
import sys

root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "target/criterion")


def mean_ns(group, bench):
    path = root / group / bench / "new" / "estimates.json"
    if not path.exists():
        return None
    return json.loads(path.read_text())["mean"]["point_estimate"]


def fmt(ns):
    if ns is None:
        return "-"
    return f"{ns / 1000:.2f} us" if ns >= 1000 else f"{ns:.0f} ns"


robots = ["cp7", "iiwa", "panda"]
print("| robot | FK | closed-form IK, one (psi, branch) | all 8 branches | k numerical IK | k / closed form |")
print("| --- | --- | --- | --- | --- | --- |")
for r in robots:
    fk = mean_ns("fk", r)
    one = mean_ns("ik_closed_form", r)
    every = mean_ns("ik_all_branches", r)
    peer = mean_ns("ik_k_numerical", r)
    ratio = f"{peer / one:.0f}x" if peer and one else "-"
    print(f"| {r} | {fmt(fk)} | {fmt(one)} | {fmt(every)} | {fmt(peer)} | {ratio} |")

print()
print("| robot | distribute (configuration planes) | SVD pseudo-inverse | ratio | solve_clear, start already clear | solve_clear, start blocked |")
print("| --- | --- | --- | --- | --- | --- |")
for r in robots:
    cp = mean_ns("distribute", f"{r}_configuration_planes") or mean_ns(f"distribute/{r}", "configuration_planes")
    svd = mean_ns("distribute", f"{r}_svd_pseudo_inverse") or mean_ns(f"distribute/{r}", "svd_pseudo_inverse")
    ratio = f"{svd / cp:.1f}x" if cp and svd else "-"
    clear = mean_ns("solve_clear", f"{r}_already_clear") or mean_ns(f"solve_clear/{r}", "already_clear")
    blocked = mean_ns("solve_clear", f"{r}_blocked_start") or mean_ns(f"solve_clear/{r}", "blocked_start")
    print(f"| {r} | {fmt(cp)} | {fmt(svd)} | {ratio} | {fmt(clear)} | {fmt(blocked)} |")

sim_settings = ["pgs4", "pgs8", "pgs16", "pgs24_default", "pgs1_iter4_no_armature"]
if (root / "sim_step").exists():
    print()
    print("| setting | cp7 free | cp7 frame | iiwa free | iiwa frame | panda free | panda frame |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for s in sim_settings:
        cells = []
        for r in robots:
            for layout in ["free", "frame"]:
                ns = mean_ns("sim_step", f"{r}_{layout}_{s}")
                cells.append(f"{fmt(ns)} ({1e9 / ns / 1000:.0f}k/s)" if ns else "-")
        print(f"| {s} | " + " | ".join(cells) + " |")
    tradeoff = root / "sim_tradeoff.md"
    if tradeoff.exists():
        print()
        print(tradeoff.read_text().rstrip())

drives = ["ideal", "impedance", "velocity_pi", "impedance_rate_limited"]
if (root / "sim_drive").exists():
    print()
    print("| robot | " + " | ".join(drives) + " |")
    print("| --- | " + " | ".join("---" for _ in drives) + " |")
    for r in robots:
        ideal = mean_ns("sim_drive", f"{r}_ideal")
        cells = []
        for d in drives:
            ns = mean_ns("sim_drive", f"{r}_{d}")
            ratio = f", {ns / ideal:.2f}x" if ns and ideal and d != "ideal" else ""
            cells.append(f"{fmt(ns)}{ratio}" if ns else "-")
        print(f"| {r} | " + " | ".join(cells) + " |")
