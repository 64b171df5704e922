"""The toppra bridge against toppra 0.6.10 itself: the same problem, the same grid, the same
duration within 1e-4, on the fixture problem and on random ones."""

import json

import numpy as np
import pytest

toppra = pytest.importorskip("toppra")
import toppra.algorithm as algo  # noqa: E402
import toppra.constraint as constraint  # noqa: E402

import tandem  # noqa: E402
from conftest import FIXTURES, PROBLEMS, random_waypoints  # noqa: E402

toppra.setup_logging("WARNING")


def toppra_problem(ss, waypoints, vlim, alim):
    path = toppra.SplineInterpolator(ss, waypoints)
    return path, [
        constraint.JointVelocityConstraint(vlim),
        constraint.JointAccelerationConstraint(alim),
    ]


def toppra_duration(path, constraints, grid):
    inst = algo.TOPPRA(constraints, path, gridpoints=grid, solver_wrapper="seidel")
    return inst.compute_trajectory(0, 0).duration


@pytest.mark.parametrize("stages", [100, 1000])
def test_fixture_problem_through_the_bridge(stages):
    problem = json.loads((PROBLEMS / "a_panda_va.json").read_text())
    c = problem["constraints"]
    vlim = np.array([c["joint_velocity"]["lower"], c["joint_velocity"]["upper"]]).T
    alim = np.array([c["joint_acceleration"]["lower"], c["joint_acceleration"]["upper"]]).T
    path, cons = toppra_problem(problem["path"]["ss_waypoints"], problem["waypoints"], vlim, alim)
    grid = np.linspace(0, 1, stages + 1)
    theirs = toppra_duration(path, cons, grid)
    stored = json.loads((FIXTURES / "topp" / "toppra" / f"a_panda_va_{stages}.json").read_text())
    assert abs(theirs - stored["duration_toppra_traj"]) < 1e-9 * theirs, "toppra as in the fixture"
    # The two lines that switch a toppra script over.
    problem = tandem.from_toppra(path, cons, gridpoints=grid)
    ours = problem.plan(certify=False)
    assert abs(ours.duration - theirs) / theirs < 1e-4, (ours.duration, theirs)
    certified = problem.plan()
    assert certified.check["ok"]
    assert certified.duration >= ours.duration


@pytest.mark.parametrize("seed", range(8))
def test_random_problems_through_the_bridge(seed, panda):
    rng = np.random.default_rng(100 + seed)
    m = int(rng.integers(3, 9))
    waypoints = random_waypoints(rng, panda, m)
    ss = np.sort(rng.uniform(0, 1, m))
    ss = (ss - ss[0]) / (ss[-1] - ss[0]) * rng.uniform(0.5, 3.0)
    vmax = rng.uniform(0.5, 2.5, 7)
    amax = rng.uniform(2.0, 20.0, 7)
    path, cons = toppra_problem(ss, waypoints, vmax, amax)
    grid = np.linspace(ss[0], ss[-1], 501)
    theirs = toppra_duration(path, cons, grid)
    ours = tandem.from_toppra(path, cons, gridpoints=grid).plan(certify=False)
    assert abs(ours.duration - theirs) / theirs < 1e-4, (seed, ours.duration, theirs)


def test_the_bridge_refuses_what_it_cannot_translate(panda):
    path = toppra.SplineInterpolator([0, 0.5, 1], np.zeros((3, 7)) + [[0], [0.5], [1]])
    torque = constraint.JointTorqueConstraint(lambda q, qd, qdd: np.zeros(7), np.ones((7, 2)) * [-1, 1], np.zeros(7))
    with pytest.raises(tandem.InputError, match="Python inverse dynamics"):
        tandem.from_toppra(path, [torque])
    natural = toppra.SplineInterpolator([0, 0.3, 0.6, 1], np.random.default_rng(1).uniform(-1, 1, (4, 7)), bc_type="natural")
    with pytest.raises(tandem.InputError, match="not-a-knot"):
        tandem.from_toppra(natural, [constraint.JointVelocityConstraint(np.ones(7))])
    with pytest.raises(tandem.InputError, match="SplineInterpolator"):
        tandem.from_toppra(tandem.SplinePath([[0.0], [1.0]]), [])
