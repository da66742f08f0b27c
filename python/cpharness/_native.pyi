"""Type stubs of cpharness's native module (the Rust bindings)."""

from os import PathLike
from typing import Any, Callable, Dict, List, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, PathLike[str]]

class HarnessError(ValueError):
    """What the harness refused, with the line `harness` would print (file, line, key)."""

class RunFailed(RuntimeError):
    """A failed run was asked for a result it does not have (``run.err_max_mm``)."""

def version() -> str: ...

class Run:
    """One run: status, metrics, flags, marks and error as summary.json has them, the
    teaching segments, and the time series as numpy arrays. Pickles as plain data."""

    @property
    def metrics(self) -> Optional[Dict[str, Any]]:
        """The runs.csv metrics (``err_max_mm``, ...); None when the run failed."""
    @property
    def ok(self) -> bool:
        """The run did not fail (it may still be flagged or marked)."""
    def raise_for_status(self) -> "Run":
        """The run itself, or ``RunFailed`` with its error."""
    @property
    def err_max_mm(self) -> float:
        """Largest tool position error [mm]; ``RunFailed`` for a failed run (so are the others)."""
    @property
    def err_max_after_start_mm(self) -> float: ...
    @property
    def err_mean_mm(self) -> float: ...
    @property
    def err_rms_mm(self) -> float: ...
    @property
    def min_clearance_mm(self) -> float: ...
    @property
    def contacts(self) -> int: ...
    @property
    def limit_violations(self) -> int: ...
    @property
    def branch_jumps(self) -> int: ...
    @property
    def plan_time_us(self) -> float: ...
    @property
    def wall_time_s(self) -> float: ...
    @property
    def status(self) -> str:
        """``ok``, ``marked``, ``flagged`` or ``failed``."""
    @property
    def flags(self) -> List[str]: ...
    @property
    def marks(self) -> List[str]: ...
    @property
    def error(self) -> Optional[str]: ...
    @property
    def warnings(self) -> List[str]: ...
    @property
    def notes(self) -> List[str]: ...
    @property
    def run(self) -> Dict[str, Any]:
        """Scenario, robot, layout, method, step period, mode, plant, tunables."""
    @property
    def summary(self) -> Dict[str, Any]:
        """``harness run``'s summary.json."""
    @property
    def start(self) -> Optional[Dict[str, Any]]:
        """Where the run started (joint values, tool pose, whether psi was pinned)."""
    @property
    def segments(self) -> List[Dict[str, Any]]:
        """Per teaching segment, as segments.csv (``segment`` from 1)."""
    @property
    def series(self) -> Dict[str, npt.NDArray[np.float64]]:
        """Every recorded tick: ``t_s``, ``target_m`` and ``actual_m`` (N x 3), ``err_mm``,
        ``path_err_mm``, ``ori_err_deg``, ``q_rad``, ``qdot_rad_s``, ``qdot_cmd_rad_s``
        (N x 7), ``psi_rad``, ``clearance_mm``, ``contacts``, ``avoiding``, ``tau_nm`` (N x 7)."""
    def to_pandas(self) -> Any:
        """The series as a pandas DataFrame with series.csv's column names."""
    def save(self, folder: _Path) -> PathLike[str]:
        """Writes what ``harness run --out FOLDER`` writes."""

class Scenario:
    """A scenario file, loaded and validated."""

    @property
    def name(self) -> str: ...
    @property
    def path(self) -> PathLike[str]: ...
    @property
    def urdf(self) -> PathLike[str]: ...
    @property
    def warnings(self) -> List[str]: ...
    @property
    def robot(self) -> Dict[str, Any]: ...
    @property
    def task(self) -> Dict[str, Any]: ...
    def sample_path(self, n: int = 200) -> Dict[str, Any]:
        """The task path at ``n`` instants: ``t_s``, ``position_m``, ``velocity_m_s``,
        ``acceleration_m_s2``, ``angular_velocity_rad_s`` (n x 3) and ``rotation`` (n x 3 x 3)."""
    @property
    def layouts(self) -> List[str]: ...
    @property
    def methods(self) -> List[str]: ...
    @property
    def step_periods_s(self) -> List[float]: ...
    @property
    def modes(self) -> List[str]: ...
    @property
    def axes(self) -> Dict[str, Any]: ...
    @property
    def tunables(self) -> Dict[str, Dict[str, Any]]: ...
    def describe_layouts(self) -> Dict[str, Any]:
        """Every layout's class, start and obstacles, as ``harness layouts`` prints them."""
    def distances(self, q: Sequence[float], *, layout: Optional[str] = None) -> Dict[str, Any]:
        """Every distance the verdict checks at ``q`` [rad], as ``harness scene --q`` prints it."""
    def feasibility_map(self, layout: str) -> Dict[str, Any]:
        """The (t, psi) map: ``t_s``, ``psi_rad``, per branch ``cells`` and ``cause`` (K x J)."""
    def run(
        self,
        *,
        method: Optional[str] = None,
        layout: Optional[str] = None,
        mode: Optional[str] = None,
        drive: Optional[str] = None,
        step_period_s: Optional[float] = None,
        via: Optional[str] = None,
        set: Optional[Union[Dict[str, Any], Sequence[str]]] = None,
        planner: Optional[Any] = None,
        proximity_m: Optional[float] = None,
        params: Optional[Dict[str, Any]] = None,
        timeout_s: Optional[float] = None,
    ) -> Run:
        """One run, as ``harness run`` runs it, in memory."""
    @staticmethod
    def from_dict(d: Dict[str, Any], *, base_dir: Optional[_Path] = None) -> "Scenario":
        """A scenario from a dict of its tables; relative paths from ``base_dir``."""
    def to_dict(self) -> Dict[str, Any]:
        """The tables, every path absolute."""
    def to_toml(self) -> str:
        """The TOML text, every path absolute."""
    def replace(self, **sections: Any) -> "Scenario":
        """A new scenario with these top-level tables merged in (None removes a key)."""
    def with_box(
        self,
        layout: str,
        *,
        name: str,
        centre_m: Sequence[float],
        size_m: Sequence[float],
        rpy_rad: Optional[Sequence[float]] = None,
    ) -> "Scenario":
        """A new scenario with a box added to ``layout``."""
    def with_frame(self, layout: str, **frame: Any) -> "Scenario":
        """A new scenario with a frame (a ``[[layouts.NAME.frames]]`` table's keys) added."""

def load(path: _Path) -> Scenario:
    """Loads a scenario file; FileNotFoundError or HarnessError with the CLI's message."""

def loads(toml_text: str, *, base_dir: Optional[_Path] = None) -> Scenario:
    """A scenario from TOML text; relative paths from ``base_dir``."""

def scenario_from_state(text: str, dir: _Path, label: str, lines: bool) -> Scenario: ...
def run_from_state(meta: str, rows: bytes) -> Run: ...
def write_tables(runs: Sequence[Run], out: _Path) -> None: ...
def tune_into(
    file: _Path,
    out: _Path,
    *,
    trials: Optional[int] = None,
    jobs: Optional[int] = None,
    resume: bool = False,
    progress: bool = False,
) -> Dict[str, Any]: ...

def robot(urdf: _Path, *, package_paths: Sequence[_Path] = ..., srdf: Optional[_Path] = None) -> Dict[str, Any]:
    """``harness robot --robot URDF [--package-path P ...] [--srdf S]`` as a dict."""

def fk(urdf: _Path, q: Sequence[float], *, links: bool = False) -> Dict[str, Any]:
    """``harness fk`` as a dict."""

def ik(
    urdf: _Path,
    position_m: Sequence[float],
    rotation: Union[Sequence[float], Sequence[Sequence[float]]],
    *,
    psi_rad: Optional[float] = None,
    all: bool = False,
    branch: Optional[str] = None,
) -> Dict[str, Any]:
    """``harness ik`` as a dict."""

def sweep_into(
    target: _Path,
    out: _Path,
    *,
    jobs: Optional[int] = None,
    filter: Optional[str] = None,
    plot: bool = False,
    svg: bool = False,
    series: Optional[str] = None,
    progress: Optional[Callable[[int, int, int], Any]] = None,
    bar: bool = False,
) -> Dict[str, Any]:
    """``harness sweep TARGET --out OUT``; the outcome's counts (cpharness.sweep reads the tables)."""

def read_series_file(path: _Path) -> Dict[str, npt.NDArray[np.float64]]:
    """A series file (.parquet or .csv) as float arrays, in the file's column order."""
