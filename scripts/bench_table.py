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
