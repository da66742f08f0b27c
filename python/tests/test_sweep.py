"""cpharness.sweep against `harness sweep`: the same runs.csv, read back as DataFrames."""

import csv

import pytest

import cpharness
from conftest import cli

CI_PAPER = "scenarios/ci/paper.toml"


def csv_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_issue_35_sweep_equals_harness_sweep(root, harness_bin, tmp_path):
    results = cpharness.sweep(CI_PAPER, jobs=2, out=tmp_path / "py")
    cli(harness_bin, "sweep", CI_PAPER, "--out", tmp_path / "cli", "--quiet", "--jobs", "2")
    rows = csv_rows(tmp_path / "cli" / "runs.csv")
    assert results.outcome["runs"] == len(rows) > 10
    # The files are the CLI's own, byte for byte (but for wall times, which runs.csv keeps
    # out of its columns).
    for name in ("runs.csv", "segments.csv", "table5.csv", "cycles.csv"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    runs = results.runs
    pandas = pytest.importorskip("pandas")
    assert isinstance(runs, pandas.DataFrame)
    cli_err = {r["run_id"]: r["err_max_mm"] for r in rows}
    for run_id, err in zip(runs["run_id"], runs["err_max_mm"]):
        assert err == pytest.approx(float(cli_err[run_id]), abs=1e-9) if cli_err[run_id] else pandas.isna(err)
    assert len(results.segments) > len(runs)
    assert "<Results" in repr(results)


def test_a_filter_that_matches_nothing_raises(root, tmp_path):
    with pytest.raises(cpharness.HarnessError, match="matches none"):
        cpharness.sweep(CI_PAPER, filter="method=nothing", out=tmp_path / "x")
