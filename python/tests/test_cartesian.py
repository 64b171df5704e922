"""tandem.CartesianPath: the tool follows the shape (forward kinematics at the lifted q), the
derivatives match differences, and a plan with it equals the scenario file's plan."""

import pickle

import numpy as np
import pytest

import tandem
from conftest import FRANKA_ACCELERATION, SCENARIOS

START = [0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785]
POINTS = [[0.0, 0.0, 0.0], [0.15, 0.0, 0.0], [0.15, 0.25, 0.0], [0.0, 0.25, -0.1]]


def polyline(panda, exact_at=600):
    return tandem.CartesianPath(
        panda,
        "polyline",
        POINTS,
        START,
        frame="panda_hand_tcp",
        relative=True,
        blend={"kind": "clothoid", "sharpness": 400.0},
        orientation="fixed",
        exact_at=exact_at,
    )


def test_the_tool_follows_a_line_at_fixed_orientation(panda):
    p0, r0 = panda.placement(START, "panda_hand_tcp")
    line = tandem.CartesianPath(panda, "line", [[0, 0, 0], [0.1, 0.2, -0.05]], START,
                                frame="panda_hand_tcp", relative=True, orientation="fixed")
    assert line.frame == "panda_hand_tcp" and line.dof == 7
    for s in np.linspace(0, 1, 11):
        p, r = panda.placement(line(s), "panda_hand_tcp")
        np.testing.assert_allclose(p, p0 + s * np.array([0.1, 0.2, -0.05]), atol=1e-9)
        np.testing.assert_allclose(r, r0, atol=1e-9)


def test_derivatives_are_the_differences(panda):
    path = polyline(panda)
    s = np.linspace(0.05, 0.95, 19)
    h = 1e-6
    np.testing.assert_allclose(path.d(s), (path(s + h) - path(s - h)) / (2 * h), atol=1e-5)
    np.testing.assert_allclose(path.dd(s), (path.d(s + h) - path.d(s - h)) / (2 * h), atol=1e-3)


def test_a_plan_along_it_is_the_scenarios_plan(panda):
    path = polyline(panda)
    ours = tandem.plan(panda, path, velocity="model", acceleration=FRANKA_ACCELERATION,
                       torque="model", gridpoints=600, cartesian_speed=0.4)
    theirs = tandem.load_scenario(SCENARIOS / "panda_cartesian_line.toml").plan()
    assert ours.solved and theirs.solved
    assert ours.duration == theirs.duration
    np.testing.assert_array_equal(ours.sd_sq, theirs.sd_sq)
    # The Cartesian speed limit holds: |J qd| <= 0.4 m/s on the samples.
    smp = ours.sample(dt=0.005)
    speeds = [np.linalg.norm(panda.jacobian(q, "panda_hand_tcp")[:3] @ qd) for q, qd in zip(smp.q, smp.qd)]
    assert max(speeds) <= 0.4 * (1 + 1e-6)
    assert max(speeds) > 0.39, "the limit binds on this path"


def test_pickles_and_errors(panda):
    path = polyline(panda, exact_at=50)
    again = pickle.loads(pickle.dumps(path))
    s = np.linspace(0, 1, 7)
    np.testing.assert_array_equal(again(s), path(s))
    with pytest.raises(tandem.InputError, match="shape"):
        tandem.CartesianPath(panda, "spiral", POINTS, START, relative=True)
    with pytest.raises(tandem.InputError, match="start: expected 7 numbers"):
        tandem.CartesianPath(panda, "line", POINTS[:2], START[:6])
    with pytest.raises(tandem.InputError, match="points"):
        tandem.CartesianPath(panda, "line", [[0, 0], [1, 1]], START)
    with pytest.raises(tandem.InputError, match="cartesian_speed"):
        tandem.plan(panda, tandem.SplinePath([START, START[::-1]]), velocity="model", cartesian_speed=0.4)
