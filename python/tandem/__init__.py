"""Tandem from Python: time-optimal robot trajectories that hold every limit.

The package wraps Tandem's Rust library (the extension module ``tandem._tandem``): robot models
and their dynamics (:class:`Robot`), joint-space and Cartesian paths (:class:`SplinePath`, :class:`CartesianPath`), planning along a
path (:func:`plan`), scenario and benchmark problem files of every kind
(:func:`load_scenario`), a bridge from toppra (:func:`from_toppra`) and sweeps over many
problems on any ``concurrent.futures`` executor, a Dask cluster's included (:func:`sweep`).

Units are SI throughout (rad, rad/s, rad/s^2, N m for revolute joints; m, m/s, m/s^2, N for
prismatic ones; s). Vectors over joints have length ``dof`` in the order of
``Robot.joint_names``. Bad input raises :class:`InputError` (a ``ValueError``) whose message
names the argument, joint, file or field and the value; an infeasible problem is a
:class:`Result` whose ``status`` is ``"infeasible"`` and whose ``reason`` says where and why.
"""

from ._tandem import CartesianPath, InputError, Robot, SplinePath, __version__
from ._result import Problem, Result, Samples, Scenario, load_scenario, plan
from ._sweep import sweep
from ._toppra import from_toppra

__all__ = [
    "CartesianPath",
    "InputError",
    "Problem",
    "Result",
    "Robot",
    "Samples",
    "Scenario",
    "SplinePath",
    "__version__",
    "from_toppra",
    "load_scenario",
    "plan",
    "sweep",
]
