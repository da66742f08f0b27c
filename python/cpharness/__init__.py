"""cpharness: the configuration-plane trajectory planning harness, from Python.

The harness (Rust) loads scenarios, runs the planning methods in the closed loop with a
rapier3d multibody (or exact integration), and writes the paper's Table 5 and more. This
package binds it: what a run or a sweep computes is exactly what ``harness run`` and
``harness sweep`` compute.

    import cpharness
    sc = cpharness.load("scenarios/paper.toml")
    run = sc.run(method="cp-opt", layout="frame", mode="kinematic", step_period_s=0.75)
    run.err_max_mm, run.series["t_s"], run.series["psi_rad"]
    moved = sc.with_box("post2", name="post", centre_m=[0.3, 0.2, 0.3], size_m=[0.06, 0.06, 0.3])
    results = cpharness.sweep("scenarios/ci/paper.toml", jobs=2)
    results.runs          # runs.csv as a pandas DataFrame (a dict of lists without pandas)
    cpharness.table5([run, moved.run(method="cp-opt", layout="post2")])

Units are SI in the names (``err_max_mm``, ``step_period_s``, ``q_rad``). Errors are the CLI's
one-line messages: ``FileNotFoundError`` for a missing file, :class:`HarnessError` (a
``ValueError``) for everything else the harness refuses. The GIL is released while a run or a
sweep runs; Ctrl-C ends it and raises ``KeyboardInterrupt``.
"""

from __future__ import annotations

import csv
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Sequence, Union

from . import _native
from ._native import (
    HarnessError,
    Run,
    RunFailed,
    Scenario,
    fk,
    ik,
    load,
    loads,
    robot,
    sweep_into,
    tune_into,
    write_tables,
)

__all__ = [
    "HarnessError",
    "Results",
    "Run",
    "RunFailed",
    "Scenario",
    "TuneResults",
    "__version__",
    "fk",
    "ik",
    "load",
    "loads",
    "read_series",
    "robot",
    "segments",
    "sweep",
    "table5",
    "tables",
    "tune",
]

#: The package's version: the harness's.
__version__: str = _native.version()

Progress = Callable[[int, int, int], Any]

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
    """A finished sweep: the tables ``harness sweep`` wrote, read back.

    ``runs`` (runs.csv, one row per run), ``segments`` (segments.csv, one row per run and
    teaching segment), ``table5`` (table5.csv, the paper's Table 5 and its flags), ``stats``
    (stats.csv, statistics over layout families; empty without generated layouts) and
    ``cycles`` (cycles.csv) are pandas DataFrames when pandas is installed, dicts of column
    lists when not. :attr:`outcome` holds the counts (runs, failed runs, refused scenario
    files, wall time). Failed runs do not raise: their rows have ``status == "failed"`` and
    their ``error``. :attr:`out` is the folder the files are in, or None when the sweep went
    to a temporary folder, which is read into memory and removed (pass ``out=`` to keep the
    files: series, figures, run files).
    """

    NAMES = ("runs", "segments", "table5", "stats", "cycles", "pieces")

    def __init__(self, out: Optional[Path], outcome: Dict[str, Any]) -> None:
        self.out = out
        self.outcome = outcome
        self._kept: Dict[str, Any] = {}

    @classmethod
    def _read_and_remove(cls, folder: Path, outcome: Dict[str, Any]) -> "Results":
        """The tables of ``folder`` in memory, the folder removed."""
        results = cls(None, outcome)
        results._kept = {name: _table_if_there(folder / f"{name}.csv") for name in cls.NAMES}
        shutil.rmtree(folder, ignore_errors=True)
        return results

    def _read(self, name: str) -> Any:
        stem = name[: -len(".csv")]
        if stem in self._kept:
            return self._kept[stem]
        if self.out is None:
            return _table_of_nothing()
        return _table_if_there(self.out / name)

    @property
    def runs(self) -> Any:
        """runs.csv: one row per run."""
        return self._read("runs.csv")

    @property
    def segments(self) -> Any:
        """segments.csv: one row per run and teaching segment."""
        return self._read("segments.csv")

    @property
    def pieces(self) -> Any:
        """pieces.csv: one row per run and piece of a path other than the circle (line, arc,
        blend), with its length and the error and clearance there; empty for circles."""
        return self._read("pieces.csv")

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

    def series(self, run_id: str) -> Any:
        """The time series of run ``run_id`` (runs.csv's ``run_id``) as the sweep wrote it
        (runs.csv's ``series`` column names the file: Parquet or CSV, a row every 50 ms at the
        CSV's precision), read as :func:`read_series` reads it. Needs the sweep's folder: pass
        ``out=`` to :func:`sweep` (a temporary folder is removed with its series)."""
        if self.out is None:
            raise HarnessError(
                f"run {run_id}: the sweep went to a temporary folder, removed with its series; pass out= to sweep() to keep them"
            )
        # runs.csv read as text: a data frame (or _table without pandas) may take an id of
        # digits for a number.
        with open(self.out / "runs.csv", newline="") as f:
            for row in csv.DictReader(f):
                if row["run_id"] == run_id:
                    return read_series(self.out / row["series"])
        raise KeyError(f"no run {run_id!r} in {self.out / 'runs.csv'}")

    def __repr__(self) -> str:
        o = self.outcome
        where = f"in {self.out}" if self.out is not None else "(in memory; pass out= to keep the files)"
        return (
            f"<Results {o['runs']} runs, {o['failed_runs']} failed, "
            f"{o['failed_scenarios']} scenario files refused, {o['wall_time_s']:.1f} s "
            f"with {o['jobs']} jobs {where}>"
        )


def read_series(path: PathLike) -> Any:
    """A sweep's series file (``series/<key>.parquet``, or ``.csv`` from ``series="csv"``;
    runs.csv's ``series`` column names it) read by the harness's own reader, so neither pyarrow
    nor pandas is needed: a pandas DataFrame when pandas is installed, a dict of float numpy
    arrays when not, the columns in the file's order (nulls and empty cells NaN; ``contacts``
    integers in the DataFrame). ``pandas.read_parquet`` reads the Parquet files as well (with
    pyarrow installed). :attr:`Run.series` is the unrounded series at every recorded tick."""
    columns = _native.read_series_file(str(path))
    try:
        import pandas
    except ImportError:
        return columns
    frame = pandas.DataFrame(columns)
    if "contacts" in frame:
        frame["contacts"] = frame["contacts"].astype("int64")
    return frame


def _table_of_nothing() -> Any:
    try:
        import pandas
    except ImportError:
        return {}
    return pandas.DataFrame()


def _table_if_there(path: Path) -> Any:
    """The CSV at ``path`` as :func:`_table` reads it, an empty table when it was not written."""
    return _table(path) if path.exists() else _table_of_nothing()


def _progress_display(progress: Union[bool, Progress, None]) -> Optional[Progress]:
    """``progress=True``: tqdm's ``auto`` bar (a widget in a notebook, text in a terminal) where
    tqdm is installed, a line every tenth of the runs on stderr otherwise; a callable is called
    as ``progress(done, total, failed)``."""
    if progress is None or progress is False:
        return None
    if callable(progress):
        return progress
    try:
        from tqdm.auto import tqdm
    except ImportError:
        import sys

        def line(done: int, total: int, failed: int) -> None:
            if done == total or done % max(1, total // 10) == 0:
                print(f"cpharness: {done}/{total} runs, {failed} failed", file=sys.stderr, flush=True)

        return line
    bar: Dict[str, Any] = {}

    def update(done: int, total: int, failed: int) -> None:
        if "bar" not in bar:
            bar["bar"] = tqdm(total=total, unit="run")
        b = bar["bar"]
        b.set_postfix(failed=failed, refresh=False)
        b.update(done - b.n)
        if done == total:
            b.close()

    return update


def sweep(
    path_or_dir: Union[PathLike, Scenario],
    jobs: Optional[int] = None,
    filter: Optional[str] = None,
    out: Optional[PathLike] = None,
    *,
    plot: Union[bool, str] = False,
    series: Optional[str] = None,
    progress: Union[bool, Progress, None] = False,
) -> Results:
    """Runs ``harness sweep`` on a scenario file, a folder of them or a :class:`Scenario`, and
    returns its tables.

    ``jobs`` worker threads (default: every core); ``filter`` as ``--filter``
    (``"method=cp*,layout=frame"``); ``out`` the output folder (an existing sweep folder is
    replaced as the CLI replaces it; default: a temporary folder whose tables are read into
    memory and which is then removed); ``plot=True`` writes the figures (PNG) and index.html
    too, ``plot="svg"`` SVG beside every PNG as well (keep them with ``out=``); ``series``
    the runs' series files, ``"parquet"`` or ``"csv"`` (default: the scenarios' ``[sweep]
    series``, else Parquet; :meth:`Results.series` reads either). ``progress=True`` shows a bar (tqdm's, a notebook widget where tqdm
    is installed; lines on stderr otherwise); a callable is called after every run as
    ``progress(done, total, failed)``.

    Raises HarnessError when nothing can run (no scenario loads, a filter matches nothing)
    and KeyboardInterrupt on Ctrl-C (the finished runs are written to ``out`` first).
    """
    temporary = out is None
    folder = Path(out) if out is not None else Path(tempfile.mkdtemp(prefix="cpharness-sweep-"))
    # A Scenario object is swept as its TOML (every path absolute) in a folder of its own.
    written = Path(tempfile.mkdtemp(prefix="cpharness-scenario-")) if isinstance(path_or_dir, Scenario) else None
    try:
        if isinstance(path_or_dir, Scenario) and written is not None:
            target = written / f"{path_or_dir.name}.toml"
            target.write_text(path_or_dir.to_toml())
        else:
            target = Path(path_or_dir)
        display = _progress_display(progress)
        if plot not in (False, True, "png", "svg"):
            raise ValueError(f"plot: True (PNG figures), \"svg\" (PNG and SVG) or False, not {plot!r}")
        outcome = sweep_into(
            str(target),
            str(folder),
            jobs=jobs,
            filter=filter,
            plot=bool(plot),
            svg=plot == "svg",
            series=series,
            progress=display,
        )
    except BaseException:
        if temporary:
            shutil.rmtree(folder, ignore_errors=True)
        raise
    finally:
        if written is not None:
            shutil.rmtree(written, ignore_errors=True)
    if temporary:
        return Results._read_and_remove(folder, outcome)
    return Results(folder, outcome)


def tables(runs: Sequence[Run], out: Optional[PathLike] = None) -> Results:
    """The tables a sweep writes (runs.csv, segments.csv, table5.csv, cycles.csv, stats.csv,
    summary.json) for any list of runs, by the harness's own writer: the same rows and columns
    as a sweep's. ``out`` keeps the files (default: in memory only)."""
    runs = list(runs)
    folder = Path(out) if out is not None else Path(tempfile.mkdtemp(prefix="cpharness-tables-"))
    try:
        write_tables(runs, str(folder))
    except BaseException:
        if out is None:
            shutil.rmtree(folder, ignore_errors=True)
        raise
    failed = sum(1 for r in runs if not r.ok)
    outcome = {"runs": len(runs), "failed_runs": failed, "failed_scenarios": 0, "wall_time_s": 0.0, "jobs": 1}
    if out is None:
        return Results._read_and_remove(folder, outcome)
    return Results(folder, outcome)


def table5(runs: Sequence[Run]) -> Any:
    """table5.csv of these runs (the paper's Table 5: per scenario, layout and step period, one
    row per method and plant, the segments' largest errors): :func:`tables` ``(runs).table5``."""
    return tables(runs).table5


def segments(runs: Sequence[Run]) -> Any:
    """segments.csv of these runs (one row per run and teaching segment)."""
    return tables(runs).segments


class TuneResults:
    """A finished ``harness tune``: ``trials`` (trials.csv), ``pareto`` (pareto.csv, the front,
    best first), ``validation`` (validation.csv, every test run of the defaults and of each
    front point), ``best_toml`` (best.toml's text, None when no trial was feasible),
    ``status`` (``done``, ``no_feasible``, ``left_to_others``) and its ``message``, and
    ``out``, the folder with every file ``harness tune`` writes."""

    def __init__(self, out: Path, outcome: Dict[str, Any]) -> None:
        self.out = out
        self.status: str = outcome["status"]
        self.message: str = outcome["message"]
        self.trials = _table_if_there(out / "trials.csv")
        self.pareto = _table_if_there(out / "pareto.csv")
        self.validation = _table_if_there(out / "validation.csv")
        best = out / "best.toml"
        self.best_toml: Optional[str] = best.read_text() if best.exists() else None

    def __repr__(self) -> str:
        return f"<TuneResults {self.status}: {self.message}>"


def tune(
    path: PathLike,
    out: PathLike,
    *,
    trials: Optional[int] = None,
    jobs: Optional[int] = None,
    resume: bool = False,
    progress: bool = False,
) -> TuneResults:
    """Runs ``harness tune PATH --out OUT`` (the scenario's ``[tune]`` table: the method, the
    tunables' ranges, objectives and constraints, the training and test layouts) and returns
    its tables. ``trials`` overrides the file's; ``resume`` continues the journal in ``out``;
    ``progress`` prints a line per batch on stderr. Raises HarnessError for a refused tune
    file, KeyboardInterrupt on Ctrl-C (``resume=True`` continues)."""
    outcome = tune_into(str(path), str(out), trials=trials, jobs=jobs, resume=resume, progress=progress)
    return TuneResults(Path(out), outcome)


def _run_from_state(meta: str, samples: bytes) -> Run:
    """A pickled run (pickle calls this)."""
    return _native.run_from_state(meta, samples)


def _scenario_from_state(text: str, base_dir: str, label: str, lines: bool) -> Scenario:
    """A pickled scenario (pickle calls this)."""
    return _native.scenario_from_state(text, base_dir, label, lines)
