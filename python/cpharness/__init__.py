"""cpharness: the configuration-plane trajectory planning harness, from Python.

The harness (Rust) loads scenarios, runs the planning methods in the closed loop with a
rapier3d multibody (or exact integration), and writes the paper's Table 5 and more. This
package binds it: what a run or a sweep computes is exactly what ``harness run`` and
``harness sweep`` compute.

    import cpharness
    sc = cpharness.load("scenarios/paper.toml")
    run = sc.run(method="cp-opt", layout="frame", mode="kinematic", step_period_s=0.75)
    run.metrics["err_max_mm"], run.series["t_s"], run.series["psi_rad"]
    results = cpharness.sweep("scenarios/ci/paper.toml", jobs=2)
    results.runs          # runs.csv as a pandas DataFrame (a dict of lists without pandas)

Units are SI in the names (``err_max_mm``, ``step_period_s``, ``q_rad``). Errors are the CLI's
one-line messages: ``FileNotFoundError`` for a missing file, :class:`HarnessError` (a
``ValueError``) for everything else the harness refuses. The GIL is released while a run or a
sweep runs; Ctrl-C ends it and raises ``KeyboardInterrupt``.
"""

from __future__ import annotations

import csv
import os
import tempfile
from pathlib import Path
from typing import Any, Dict, List, Optional, Union

from ._native import HarnessError, Run, Scenario, fk, ik, load, robot, sweep_into

__all__ = ["HarnessError", "Results", "Run", "Scenario", "fk", "ik", "load", "robot", "sweep"]

PathLike = Union[str, "os.PathLike[str]"]


def _table(path: Path) -> Any:
    """A CSV the sweep wrote, as a DataFrame, or a dict of column lists without pandas
    (numbers as floats, empty cells as None, text as it is)."""
    try:
        import pandas
    except ImportError:
        pandas = None
    if pandas is not None:
        return pandas.read_csv(path)
    columns: Dict[str, List[Any]] = {}
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader, [])
        for name in header:
            columns[name] = []
        for row in reader:
            for name, cell in zip(header, row):
                columns[name].append(_cell(cell))
    return columns


def _cell(text: str) -> Any:
    if text == "":
        return None
    try:
        return float(text)
    except ValueError:
        return text


class Results:
    """A finished sweep: the tables ``harness sweep`` wrote into :attr:`out`, read back.

    ``runs`` (runs.csv, one row per run), ``segments`` (segments.csv, one row per run and
    teaching segment), ``table5`` (table5.csv, the paper's Table 5 and its flags), ``stats``
    (stats.csv, statistics over layout families; empty without generated layouts) and
    ``cycles`` (cycles.csv) are pandas DataFrames when pandas is installed, dicts of column
    lists when not. :attr:`outcome` holds the counts (runs, failed runs, refused scenario
    files, wall time). Failed runs do not raise: their rows have ``status == "failed"`` and
    their ``error``.
    """

    def __init__(self, out: Path, outcome: Dict[str, Any]) -> None:
        self.out = out
        self.outcome = outcome

    def _read(self, name: str) -> Any:
        path = self.out / name
        if not path.exists():
            return _table_of_nothing()
        return _table(path)

    @property
    def runs(self) -> Any:
        """runs.csv: one row per run."""
        return self._read("runs.csv")

    @property
    def segments(self) -> Any:
        """segments.csv: one row per run and teaching segment."""
        return self._read("segments.csv")

    @property
    def table5(self) -> Any:
        """table5.csv: the paper's Table 5 (largest error per segment, per method and T)."""
        return self._read("table5.csv")

    @property
    def stats(self) -> Any:
        """stats.csv: statistics over the generated layout families."""
        return self._read("stats.csv")

    @property
    def cycles(self) -> Any:
        """cycles.csv: one row per run and step-period cycle."""
        return self._read("cycles.csv")

    def __repr__(self) -> str:
        o = self.outcome
        return (
            f"<Results {o['runs']} runs, {o['failed_runs']} failed, "
            f"{o['failed_scenarios']} scenario files refused, {o['wall_time_s']:.1f} s "
            f"with {o['jobs']} jobs in {self.out}>"
        )


def _table_of_nothing() -> Any:
    try:
        import pandas
    except ImportError:
        return {}
    return pandas.DataFrame()


def sweep(
    path_or_dir: PathLike,
    jobs: Optional[int] = None,
    filter: Optional[str] = None,
    out: Optional[PathLike] = None,
    *,
    plot: bool = False,
    progress: bool = False,
) -> Results:
    """Runs ``harness sweep`` on a scenario file or a folder of them and returns its tables.

    ``jobs`` worker threads (default: every core); ``filter`` as ``--filter``
    (``"method=cp*,layout=frame"``); ``out`` the output folder (default: a new temporary
    folder, kept, named in ``Results.out``; an existing sweep folder is replaced as the CLI
    replaces it); ``plot`` writes the figures and index.html too.

    Raises HarnessError when nothing can run (no scenario loads, a filter matches nothing)
    and KeyboardInterrupt on Ctrl-C (the finished runs are written to ``out`` first).
    """
    target = Path(path_or_dir)
    folder = Path(out) if out is not None else Path(tempfile.mkdtemp(prefix="cpharness-sweep-"))
    outcome = sweep_into(str(target), str(folder), jobs=jobs, filter=filter, plot=plot, progress=progress)
    return Results(folder, outcome)
