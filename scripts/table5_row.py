"""One Table 5 row rebuilt from runs.csv and segments.csv with pandas (the README's example).

    python3 scripts/table5_row.py [SWEEP_OUT]    # default: results

Picks the first cp-opt run that has a Table 5 row, rebuilds its table5.csv row from runs.csv (the
whole circle) and segments.csv (one row per teaching segment), and exits 1 if they differ.
CI runs it on the CI sweep.
"""

import sys

import pandas as pd

out = sys.argv[1] if len(sys.argv) > 1 else "results"
runs = pd.read_csv(f"{out}/runs.csv")  # one row per run, typed columns
segments = pd.read_csv(f"{out}/segments.csv")  # one row per run and teaching segment
table5 = pd.read_csv(f"{out}/table5.csv")

# Generated layouts have no Table 5 of their own (stats.csv summarises them): a run in table5.csv.
ok = runs[(runs.method == "cp-opt") & (runs.status == "ok") & runs.run_id.isin(table5.run_id)]
run = ok.iloc[0]
per_segment = segments[segments.run_id == run.run_id].set_index("segment").err_max_mm
row = table5[(table5.run_id == run.run_id) & (table5.step_period_s == run.step_period_s)].iloc[0]
rebuilt = {f"seg{k}_err_max_mm": v for k, v in per_segment.items()}
rebuilt |= {c: run[c] for c in ["err_max_mm", "err_max_after_start_mm", "err_mean_mm", "min_clearance_mm"]}

print(f"{run.scenario} / {run.layout} / T = {run.step_period_s} s / {run.method_label} / {run.plant}")
bad = [c for c, v in rebuilt.items() if abs(row[c] - v) > 1e-9]
for c, v in rebuilt.items():
    print(f"  {c:24} runs+segments {v:10.6f}   table5 {row[c]:10.6f}")
print(f"  dtypes: step_period_s {runs.step_period_s.dtype}, teaching_points {runs.teaching_points.dtype}, "
      f"completed {runs.completed.dtype}, compensation_gain {runs.compensation_gain.dtype}")
if bad:
    sys.exit(f"table5_row: {', '.join(bad)} differ")
