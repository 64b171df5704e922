"""From toppra to Tandem in two lines: a toppra path and its joint constraints as a Tandem
:class:`Problem`, with the same spline and the same limits and discretization."""

from __future__ import annotations

from typing import Any, Optional, Sequence

import numpy as np

from ._result import Problem
from ._tandem import InputError, SplinePath


def _discretization(constraint: Any) -> str:
    kind = getattr(constraint, "get_discretization_type", lambda: None)()
    name = getattr(kind, "name", str(kind)).lower()
    if name in ("interpolation", "collocation"):
        return name
    raise InputError(f"{type(constraint).__name__}: unknown discretization {kind!r}")


def from_toppra(
    path: Any,
    constraints: Sequence[Any],
    gridpoints: Optional[Sequence[float]] = None,
    method: str = "ra",
    certify: bool = True,
) -> Problem:
    """The Tandem problem of a toppra problem.

    Args:
        path: a ``toppra.SplineInterpolator`` (not-a-knot, its default end condition).
        constraints: toppra ``JointVelocityConstraint`` and ``JointAccelerationConstraint``
            objects (at most one of each). A ``JointTorqueConstraint`` holds a Python inverse
            dynamics that Tandem cannot run: plan with a :class:`tandem.Robot` and
            ``torque=`` instead.
        gridpoints: toppra's gridpoints, if the toppra script gives them (default: Tandem's
            1000 uniform stages).
        method, certify: as :func:`tandem.plan`.

    Returns: a :class:`Problem` without a robot; ``.plan()`` plans it.

    The spline is rebuilt from the interpolator's waypoints and knots, and compared with it
    at 200 points: a spline with other end conditions is refused.
    """
    # toppra's interpolators give (knots, positions); other paths give None.
    given = getattr(path, "waypoints", None)
    if not (isinstance(given, tuple) and len(given) == 2):
        raise InputError(
            f"path: expected a toppra SplineInterpolator, got {type(path).__name__}"
        )
    knots = np.asarray(given[0], dtype=float)
    waypoints = np.asarray(given[1], dtype=float)
    if waypoints.ndim == 1:
        waypoints = waypoints[:, None]
    spline = SplinePath(waypoints, knots)
    s = np.linspace(knots[0], knots[-1], 200)
    theirs = np.asarray(path(s), dtype=float).reshape(len(s), -1)
    gap = float(np.max(np.abs(spline(s) - theirs)))
    scale = max(1.0, float(np.max(np.abs(theirs))))
    if gap > 1e-9 * scale:
        raise InputError(
            f"path: the interpolator is not the not-a-knot spline through its waypoints "
            f"(they differ by {gap:.3g}): only toppra's default end condition is supported"
        )
    velocity = acceleration = None
    discretization = "interpolation"
    for c in constraints:
        name = type(c).__name__
        if hasattr(c, "vlim") and "Velocity" in name:
            if velocity is not None:
                raise InputError("constraints: more than one joint velocity constraint")
            velocity = np.asarray(c.vlim, dtype=float).T.copy()
        elif hasattr(c, "alim") and "Acceleration" in name:
            if acceleration is not None:
                raise InputError("constraints: more than one joint acceleration constraint")
            acceleration = np.asarray(c.alim, dtype=float).T.copy()
            discretization = _discretization(c)
        elif "Torque" in name:
            raise InputError(
                f"constraints: {name} holds a Python inverse dynamics that Tandem cannot "
                "run: plan with tandem.Robot.from_urdf(...) and torque=... instead"
            )
        else:
            raise InputError(f"constraints: {name} is not supported by the bridge")
    grid = None if gridpoints is None else np.asarray(gridpoints, dtype=float)
    return Problem(
        None,
        spline,
        velocity=velocity,
        acceleration=acceleration,
        method=method,
        grid=grid,
        certify=certify,
        acceleration_discretization=discretization,
        name="from_toppra",
    )
