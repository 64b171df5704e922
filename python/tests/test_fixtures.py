"""The package gives the Rust library's numbers on every fixture problem, at 1e-12 relative:
load_scenario on the problem file against `tandem solve` on it, and tandem.plan from the
problem's waypoints and limits against `tandem solve` on a scenario file that says the same."""

import json
import math

import numpy as np
import pytest

import tandem
from conftest import PROBLEMS, ROOT, problem_file, problem_limits, solve_cli

NAMES = ["a_panda_va", "b2_panda_vat_tight", "c_ur5_vt"]
CASES = [(n, stages, certify) for n in NAMES for stages in (100, 1000) for certify in (True, False)]


def flags(stages, certify):
    return ["--gridpoints", str(stages), "--certify", "on" if certify else "off"]


def scenario_text(problem):
    """The problem as a single-arm scenario file: the spline through its waypoints at its
    knots, its limits per joint and their discretizations."""
    c = problem["constraints"]
    lines = [
        f'name = "{problem["name"]}_as_scenario"',
        "[robot]",
        f"urdf = {json.dumps(str(ROOT / 'robots' / (problem['robot'] + '.urdf')))}",
        "[path]",
        'kind = "joint"',
        'spline = "not_a_knot"',
        f"waypoints = {json.dumps(problem['waypoints'])}",
        f"knots = {json.dumps(problem['path']['ss_waypoints'])}",
        "[limits]",
    ]
    for key, name in (("joint_velocity", "velocity"), ("joint_acceleration", "acceleration"), ("joint_torque", "torque")):
        if key in c:
            lines.append(f"{name} = {{ lower = {json.dumps(c[key]['lower'])}, upper = {json.dumps(c[key]['upper'])} }}")
    if "joint_acceleration" in c:
        lines.append(f'acceleration_discretization = "{c["joint_acceleration"].get("discretization", "interpolation")}"')
    if "joint_torque" in c:
        lines.append(f'torque_discretization = "{c["joint_torque"].get("discretization", "collocation")}"')
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("name, stages, certify", CASES)
def test_load_scenario_equals_tandem_solve_on_the_problem_file(name, stages, certify, tandem_bin, tmp_path):
    cli = solve_cli(tandem_bin, PROBLEMS / f"{name}.json", tmp_path, *flags(stages, certify))
    assert cli["status"] == "optimal", cli["status"]
    loaded = tandem.load_scenario(PROBLEMS / f"{name}.json").plan(gridpoints=stages, certify=certify)
    assert loaded.solved
    assert math.isclose(loaded.duration, cli["duration"], rel_tol=1e-12), (loaded.duration, cli["duration"])


@pytest.mark.parametrize("name, stages, certify", CASES)
def test_plan_equals_tandem_solve_on_the_same_problem(name, stages, certify, tandem_bin, tmp_path):
    problem = problem_file(name)
    scenario = tmp_path / f"{name}.toml"
    scenario.write_text(scenario_text(problem))
    cli = solve_cli(tandem_bin, scenario, tmp_path / "out", *flags(stages, certify))
    assert cli["status"] == "optimal", cli["status"]
    robot = tandem.Robot.from_urdf(ROOT / "robots" / f"{problem['robot']}.urdf")
    path = tandem.SplinePath(problem["waypoints"], problem["path"]["ss_waypoints"])
    acc = problem["constraints"].get("joint_acceleration", {}).get("discretization", "interpolation")
    direct = tandem.plan(
        robot, path, gridpoints=stages, certify=certify, acceleration_discretization=acc,
        **problem_limits(problem),
    )
    assert direct.solved
    assert math.isclose(direct.duration, cli["duration"], rel_tol=1e-12), (direct.duration, cli["duration"])
    # The problem file's path is scipy's polynomial coefficients, the spline is refitted
    # from the waypoints: the same curve to rounding, so nearly the same plan.
    loaded = tandem.load_scenario(PROBLEMS / f"{name}.json").plan(gridpoints=stages, certify=certify)
    assert abs(direct.duration - loaded.duration) < 1e-8 * loaded.duration
    np.testing.assert_allclose(direct.sd_sq, loaded.sd_sq, rtol=1e-8, atol=1e-12)
