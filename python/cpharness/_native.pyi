"""Type stubs of cpharness's native module (the Rust bindings)."""

from os import PathLike
from typing import Any, Dict, List, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, PathLike[str]]

class HarnessError(ValueError):
    """What the harness refused, with the line `harness` would print (file, line, key)."""

class Run:
    """One run: status, metrics, flags, marks and error as summary.json has them, the
    teaching segments, and the time series as numpy arrays."""

    @property
    def metrics(self) -> Optional[Dict[str, Any]]:
        """The runs.csv metrics (``err_max_mm``, ...); None when the run failed."""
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
    def segments(self) -> List[Dict[str, Any]]:
        """Per teaching segment, as segments.csv (``segment`` from 1)."""
    @property
    def series(self) -> Dict[str, npt.NDArray[np.float64]]:
        """Every recorded tick: ``t_s``, ``target_m`` and ``actual_m`` (N x 3), ``err_mm``,
        ``path_err_mm``, ``ori_err_deg``, ``q_rad``, ``qdot_rad_s``, ``qdot_cmd_rad_s``
        (N x 7), ``psi_rad``, ``clearance_mm``, ``contacts``, ``avoiding``, ``tau_nm`` (N x 7)."""
    def to_pandas(self) -> Any:
        """The series as a pandas DataFrame with series.csv's column names."""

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
    ) -> Run:
        """One run, as ``harness run`` runs it, in memory."""

def load(path: _Path) -> Scenario:
    """Loads a scenario file; FileNotFoundError or HarnessError with the CLI's message."""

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
    progress: bool = False,
) -> Dict[str, Any]:
    """``harness sweep TARGET --out OUT``; the outcome's counts (cpharness.sweep reads the tables)."""
