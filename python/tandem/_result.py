"""Problems, scenarios and their results: the Python face of the extension's handles.

A :class:`Result` holds plain data (numbers, numpy arrays, dicts) and a handle to the Rust
plan, which evaluates the trajectory. It pickles without the handle but with its recipe (the
problem or scenario it came from): ``sample`` on an unpickled result replans once from the
recipe, deterministically, and checks that it found the same duration.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import os
from typing import Any, Callable, NamedTuple, Optional, Sequence, Union

import numpy as np

from . import _tandem
from ._tandem import CartesianPath, InputError, Robot, SplinePath

# The fields every result has, whatever its system.
_COMMON = (
    "status",
    "reason",
    "infeasibility",
    "method",
    "duration",
    "gridpoints",
    "sd_sq",
    "u",
    "switch_points",
    "certification",
    "timing",
)


class Samples(NamedTuple):
    """A trajectory sampled in time: ``t``, ``s``, ``sd``, ``sdd`` have length K; ``q``,
    ``qd``, ``qdd`` and ``tau`` are K x dof arrays (rad, rad/s, rad/s^2, N m for revolute
    joints; ``tau`` is K x 0 for a plan without a robot model)."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    tau: np.ndarray
    s: np.ndarray
    sd: np.ndarray
    sdd: np.ndarray


def _samples(d: dict) -> Samples:
    return Samples(d["t"], d["q"], d["qd"], d["qdd"], d["tau"], d["s"], d["sd"], d["sdd"])


class Result:
    """The answer to one planning problem.

    Attributes:
        status: ``"solved"``, ``"infeasible"`` (no motion respects the limits: ``reason``
            says where and why) or ``"error"`` (a sweep's item that raised: ``reason`` is the
            message).
        reason: why there is no motion, or None.
        infeasibility: ``{"s", "gridpoint", "constraint", "message"}`` or None.
        method: the planner (``"ra"``, ``"ni"``, ``"dp"``, or the system's own names).
        duration: the motion's duration (s); ``inf`` without one.
        gridpoints: the path parameter at the N + 1 gridpoints.
        sd_sq: the squared path speed ``sdot^2`` at the gridpoints (N + 1, 1/s^2).
        u: the path acceleration per stage (N, 1/s^2).
        switch_points: ``[{"s", "kind"}]``, the phase plane's switching points.
        certification: what certified planning did (``certified``, ``rounds``,
            ``uncertified_duration``, ``price_percent``, ...), or None.
        timing: ``{"plan_ms": ...}``, wall time of planning (and certifying) in Rust.
        extra: the system's own fields (cooperating arms: ``load_shares`` per arm and
            gridpoint, ``gridpoint_states`` with the grasp forces, ``gridpoint_check``; robot
            and table: the whole report, ``best``, ``splits``, ``robot_alone``, ...; optimal
            control: ``cases``, each with its figures, ``check`` by simulation and
            ``trajectory``: ``t`` (K), ``base`` (K x 3), ``x``, ``costate``, ``u``,
            ``u_lower``, ``u_upper`` (K x n), ``end_effector`` (K x 2), ``deflection``).
        kind: the system (``"single_arm"``, ``"cooperating_arms"``, ``"robot_and_table"``,
            ``"optimal_control"``).
        name: the scenario's or problem's name.
    """

    status: str
    reason: Optional[str]
    infeasibility: Optional[dict]
    method: str
    duration: float
    gridpoints: np.ndarray
    sd_sq: np.ndarray
    u: np.ndarray
    switch_points: list
    certification: Optional[dict]
    timing: dict
    extra: dict
    kind: str
    name: str

    def __init__(self, fields: dict, handle: Any, recipe: Optional[Callable[[], Any]]):
        for key in _COMMON:
            setattr(self, key, fields.get(key))
        self.extra = dict(fields.get("extra") or {})
        for case in self.extra.get("cases", []):
            # An optimal-control case's trajectory: numpy arrays, one row per time sample.
            trajectory = case.get("trajectory")
            if isinstance(trajectory, dict):
                case["trajectory"] = {k: np.asarray(v, dtype=float) for k, v in trajectory.items()}
        self.kind = fields.get("kind", "single_arm")
        self.name = fields.get("name", "")
        self._handle = handle
        self._recipe = recipe
        self._check: Any = _UNSET

    @classmethod
    def failure(cls, name: str, message: str) -> "Result":
        """A result for an item that could not be planned (bad input, a crash)."""
        empty = np.zeros(0)
        fields = {
            "status": "error",
            "reason": message,
            "duration": math.inf,
            "gridpoints": empty,
            "sd_sq": empty,
            "u": empty,
            "switch_points": [],
            "timing": {},
            "name": name,
        }
        return cls(fields, None, None)

    @property
    def solved(self) -> bool:
        """Whether a motion was found."""
        return self.status == "solved"

    @property
    def check(self) -> Optional[dict]:
        """The independent checker's report on the motion (every limit at and between the
        gridpoints: ``ok``, ``ok_at_gridpoints``, the worst value of every limit and where),
        as a dict; None without a motion. Computed on first use."""
        if self._check is _UNSET:
            self._check = self._live().check() if self.solved else None
        return self._check

    def sample(
        self, dt: Optional[float] = None, t: Optional[Union[Sequence[float], np.ndarray]] = None
    ) -> Samples:
        """The trajectory every ``dt`` seconds from 0 to the end (default 1 ms; the end is
        always the last sample), or at the times ``t`` (s, clamped to the motion)."""
        if dt is not None and t is not None:
            raise InputError("sample: give dt or t, not both")
        handle = self._live()
        return _samples(handle.sample(dt) if t is None else handle.at(t))

    def to_csv(self, path: Union[str, os.PathLike], dt: Optional[float] = None) -> None:
        """Writes the trajectory sampled every ``dt`` s (default 1 ms) to a CSV file, in the
        format ``tandem check`` reads."""
        self._live().write_csv(os.fspath(path), dt)

    def _live(self) -> Any:
        if not self.solved:
            raise InputError(f"the plan has no trajectory: {self.reason}")
        if self._handle is None:
            if self._recipe is None:
                raise InputError("this result has no trajectory to evaluate")
            handle = self._recipe()
            again = handle.summary()["duration"]
            if again != self.duration:
                raise RuntimeError(
                    f"replanning this unpickled result gave {again} s, not {self.duration} s"
                )
            self._handle = handle
        return self._handle

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        state["_handle"] = None
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)

    def __repr__(self) -> str:
        what = f"{self.duration:.6g} s" if self.solved else f"{self.status}: {self.reason}"
        return f"Result({self.name or self.kind}, {self.method}, {what})"


_UNSET = object()


@dataclasses.dataclass(frozen=True)
class Problem:
    """A path-following problem: a robot (None: velocity and acceleration limits only, as a
    kinematic toppra problem), a path and its limits, and the planner's settings.

    Each limit is None (none), ``"model"`` (the robot's), a number (every joint,
    symmetric), an array per joint (symmetric) or a pair of arrays ``(lower, upper)``.
    ``gridpoints`` is the number of uniform stages N (N + 1 gridpoints, plus the path's
    breakpoints); ``grid`` gives the gridpoints themselves instead.
    """

    robot: Optional[Robot]
    path: Union[SplinePath, CartesianPath]
    velocity: Any = None
    acceleration: Any = None
    torque: Any = None
    method: str = "ra"
    gridpoints: Optional[int] = None
    grid: Optional[np.ndarray] = None
    certify: bool = True
    sd_start: float = 0.0
    sd_end: float = 0.0
    acceleration_discretization: str = "interpolation"
    torque_discretization: str = "collocation"
    cartesian_speed: Any = None
    name: str = ""

    def plan(self, method: Optional[str] = None, gridpoints: Optional[int] = None, **changes: Any) -> Result:
        """Plans it; ``method``, ``gridpoints`` and any other field given here replace the
        problem's own for this call."""
        if method is not None:
            changes["method"] = method
        if gridpoints is not None:
            changes["gridpoints"] = gridpoints
            changes.setdefault("grid", None)
        problem = dataclasses.replace(self, **changes) if changes else self
        handle = problem._handle()
        return _result(handle, "single_arm", problem.name, functools.partial(Problem._handle, problem))

    def _handle(self) -> Any:
        # Every field but the robot, the path and the name is a keyword of plan_path.
        settings = {
            f.name: getattr(self, f.name)
            for f in dataclasses.fields(self)
            if f.name not in ("robot", "path", "name")
        }
        return _tandem.plan_path(self.robot, self.path, **settings)


def _result(handle: Any, kind: str, name: str, recipe: Callable[[], Any]) -> Result:
    fields = handle.summary()
    fields.setdefault("kind", kind)
    fields.setdefault("name", name)
    return Result(fields, handle, recipe)


def plan(
    robot: Optional[Robot],
    path: Union[SplinePath, CartesianPath],
    velocity: Any = None,
    acceleration: Any = None,
    torque: Any = None,
    method: str = "ra",
    gridpoints: Optional[int] = None,
    *,
    grid: Optional[Sequence[float]] = None,
    certify: bool = True,
    sd_start: float = 0.0,
    sd_end: float = 0.0,
    acceleration_discretization: str = "interpolation",
    torque_discretization: str = "collocation",
    cartesian_speed: Any = None,
) -> Result:
    """The fastest motion of ``robot`` along ``path`` under the limits, certified by default
    (every limit holds between the gridpoints too, within 1e-6 relative).

    Args:
        robot: the robot (None: a kinematic problem, velocity and acceleration limits only).
        path: the joint-space path (its joints are the robot's, in ``joint_names`` order).
        velocity: joint velocity limits (rad/s or m/s).
        acceleration: joint acceleration limits (rad/s^2 or m/s^2).
        torque: joint torque limits (N m or N), through the robot's inverse dynamics; with
            ``"model"`` also its torque-speed laws and friction.
            Each limit is None, ``"model"``, a number, an array per joint or a pair of arrays
            ``(lower, upper)``.
        method: ``"ra"`` (reachability analysis, toppra's method), ``"ni"`` (phase-plane
            integration) or ``"dp"`` (dynamic programming).
        gridpoints: the number of uniform stages N (default 1000), plus the path's
            breakpoints; or ``grid``, the gridpoints themselves.
        certify: replan until every limit holds between the gridpoints too (default); False
            gives the planner's own plan, feasible at the gridpoints as other tools' are.
        sd_start, sd_end: the path speeds at the ends (1/s; default rest to rest).
        acceleration_discretization: ``"interpolation"`` (default, toppra's) or
            ``"collocation"``: the limits hold at both ends of a stage, or at its start.
        torque_discretization: ``"collocation"`` (default, toppra's) or ``"interpolation"``.
        cartesian_speed: limits on the linear speed of frames' origins (m/s): a number (the
            tool frame of a :class:`CartesianPath`), ``(frame, max)`` or ``{frame: max}``.

    Returns: a :class:`Result`; an infeasible problem is a result with ``status``
    ``"infeasible"``. Raises :class:`InputError` on bad input.
    """
    return Problem(
        robot,
        path,
        velocity=velocity,
        acceleration=acceleration,
        torque=torque,
        method=method,
        gridpoints=gridpoints,
        grid=None if grid is None else np.asarray(grid, dtype=float),
        certify=certify,
        sd_start=sd_start,
        sd_end=sd_end,
        acceleration_discretization=acceleration_discretization,
        torque_discretization=torque_discretization,
        cartesian_speed=cartesian_speed,
    ).plan()


@dataclasses.dataclass(frozen=True)
class Scenario:
    """A scenario file of any kind (``.toml``: one arm, cooperating arms, a robot with a
    table, optimal control) or a benchmark problem file (``.json``), loaded.

    ``plan(method=None, gridpoints=None, certify=None)`` overrides the file's settings as
    ``tandem solve``'s flags do and gives the numbers ``tandem solve`` gives."""

    file: str
    kind: str
    name: str

    def plan(
        self,
        method: Optional[str] = None,
        gridpoints: Optional[int] = None,
        certify: Optional[bool] = None,
    ) -> Result:
        """Plans the scenario with its planner (or ``method``) on its grid (or
        ``gridpoints`` stages)."""
        recipe = functools.partial(_plan_scenario, self.file, method, gridpoints, certify)
        return _result(recipe(), self.kind, self.name, recipe)


def _plan_scenario(file: str, method: Optional[str], gridpoints: Optional[int], certify: Optional[bool]) -> Any:
    return _tandem.load_scenario(file).plan(method, gridpoints, certify)


def load_scenario(path: Union[str, os.PathLike]) -> Scenario:
    """Reads and builds a scenario file (``.toml``) or a benchmark problem file (``.json``);
    errors name the file, line and field."""
    # Absolute, so that a worker in another folder finds it.
    file = os.path.abspath(os.fspath(path))
    handle = _tandem.load_scenario(file)
    return Scenario(file, handle.kind, handle.name)
