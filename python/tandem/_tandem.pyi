"""Type stubs of the extension module (python/src): what editors complete and check."""

import os
from typing import Any, Optional, Sequence, Tuple, Union, final

import numpy as np
import numpy.typing as npt

_ArrayLike = npt.ArrayLike
_PathLike = Union[str, "os.PathLike[str]"]

__all__ = [
    "InputError",
    "Robot",
    "SplinePath",
    "CartesianPath",
    "_cartesian_path",
    "PlanHandle",
    "ScenarioHandle",
    "plan_path",
    "load_scenario",
    "__version__",
]

__version__: str

class InputError(ValueError):
    """Bad input; the message names the file, argument, joint or field and the value."""

@final
class Robot:
    """A robot model with its dynamics; vectors over joints have length ``dof``."""

    @staticmethod
    def from_urdf(path: _PathLike) -> "Robot":
        """Reads a URDF file (``.urdf`` or ``.xml``)."""
    @staticmethod
    def from_toml(path: _PathLike) -> "Robot":
        """Reads a Tandem model file (``.toml``)."""
    @staticmethod
    def from_file(path: _PathLike) -> "Robot":
        """Reads a URDF or a Tandem model file, by its extension."""
    @staticmethod
    def from_string(text: str, format: str) -> "Robot":
        """Parses a model's text; ``format`` is ``"urdf"`` or ``"toml"``."""
    @property
    def name(self) -> str: ...
    @property
    def dof(self) -> int: ...
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def frame_names(self) -> list[str]: ...
    @property
    def limits(self) -> dict[str, np.ndarray]:
        """``lower``, ``upper``, ``velocity``, ``acceleration``, ``effort`` (length dof; inf
        where none)."""
    def rnea(self, q: _ArrayLike, qd: _ArrayLike, qdd: _ArrayLike) -> np.ndarray:
        """Inverse dynamics torques (length dof; N m or N)."""
    def mass_matrix(self, q: _ArrayLike) -> np.ndarray:
        """``M(q)``, dof x dof."""
    def gravity(self, q: _ArrayLike) -> np.ndarray:
        """Gravity torques ``g(q)`` (length dof)."""
    def jacobian(self, q: _ArrayLike, frame: str) -> np.ndarray:
        """6 x dof, world-aligned at the frame origin: linear rows (m/s) first."""
    def placement(self, q: _ArrayLike, frame: str) -> Tuple[np.ndarray, np.ndarray]:
        """The frame's origin (3, m) and rotation (3 x 3) in the world at ``q``."""

@final
class SplinePath:
    """A not-a-knot cubic spline through waypoints (toppra's ``SplineInterpolator``)."""

    def __new__(cls, waypoints: _ArrayLike, knots: Optional[_ArrayLike] = None) -> "SplinePath": ...
    @property
    def dof(self) -> int: ...
    @property
    def domain(self) -> Tuple[float, float]: ...
    @property
    def knots(self) -> list[float]: ...
    def __call__(self, s: Union[float, _ArrayLike]) -> np.ndarray:
        """``q(s)``: length dof for a number, len(s) x dof for an array."""
    def d(self, s: Union[float, _ArrayLike]) -> np.ndarray:
        """``q'(s)``."""
    def dd(self, s: Union[float, _ArrayLike]) -> np.ndarray:
        """``q''(s)``."""

@final
class CartesianPath:
    """A robot tool's Cartesian path (line, polyline with blends, arc) lifted to joint space by
    inverse kinematics; evaluated as a ``SplinePath``."""

    def __new__(
        cls,
        robot: Robot,
        shape: str,
        points: _ArrayLike,
        start: _ArrayLike,
        *,
        frame: Optional[str] = None,
        relative: bool = False,
        blend: Optional[dict[str, Any]] = None,
        orientation: Optional[str] = None,
        tool: Optional[dict[str, Any]] = None,
        ik: Optional[dict[str, Any]] = None,
        exact_at: Optional[int] = ...,  # 1000 stages
    ) -> "CartesianPath": ...
    @property
    def dof(self) -> int: ...
    @property
    def domain(self) -> Tuple[float, float]: ...
    @property
    def frame(self) -> Optional[str]: ...
    @property
    def breakpoints(self) -> list[float]: ...
    def __call__(self, s: Union[float, _ArrayLike]) -> np.ndarray: ...
    def d(self, s: Union[float, _ArrayLike]) -> np.ndarray: ...
    def dd(self, s: Union[float, _ArrayLike]) -> np.ndarray: ...

@final
class PlanHandle:
    """A planned motion in Rust, from ``plan_path`` or a scenario (``tandem.Result`` wraps
    it)."""

    def summary(self) -> dict[str, Any]: ...
    def check(self) -> Optional[dict[str, Any]]: ...
    def sample(self, dt: Optional[float] = None) -> dict[str, np.ndarray]: ...
    def at(self, t: _ArrayLike) -> dict[str, np.ndarray]: ...
    def write_csv(self, path: _PathLike, dt: Optional[float] = None) -> None: ...

@final
class ScenarioHandle:
    """A scenario or benchmark problem file, read and built."""

    @property
    def file(self) -> str: ...
    @property
    def kind(self) -> str: ...
    @property
    def name(self) -> str: ...
    def plan(
        self,
        method: Optional[str] = None,
        gridpoints: Optional[int] = None,
        certify: Optional[bool] = None,
    ) -> PlanHandle: ...

def plan_path(
    robot: Optional[Robot],
    path: Union[SplinePath, CartesianPath],
    *,
    velocity: Any = None,
    acceleration: Any = None,
    torque: Any = None,
    method: str = "ra",
    gridpoints: Optional[int] = None,
    grid: Optional[_ArrayLike] = None,
    certify: bool = True,
    sd_start: float = 0.0,
    sd_end: float = 0.0,
    acceleration_discretization: str = "interpolation",
    torque_discretization: str = "collocation",
    cartesian_speed: Any = None,
) -> PlanHandle: ...
def load_scenario(path: _PathLike) -> ScenarioHandle: ...
def _cartesian_path(robot: Robot, spec: str, exact_at: Sequence[float]) -> CartesianPath:
    """Rebuilds a pickled CartesianPath."""
