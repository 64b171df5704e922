"""The package gives the Rust library's numbers on every fixture problem: tandem.plan from
the problem's waypoints and limits, and load_scenario on its file, against `tandem solve`."""

import math

import numpy as np
import pytest

import tandem
from conftest import PROBLEMS, ROOT, problem_file, problem_limits, solve_cli

NAMES = ["a_panda_va", "b2_panda_vat_tight", "c_ur5_vt"]


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("stages", [100, 1000])
@pytest.mark.parametrize("certify", [True, False])
def test_same_durations_as_the_rust_program(name, stages, certify, tandem_bin, tmp_path):
    problem = problem_file(name)
    flags = ["--gridpoints", str(stages), "--certify", "on" if certify else "off"]
    cli = solve_cli(tandem_bin, PROBLEMS / f"{name}.json", tmp_path, *flags)
    robot = tandem.Robot.from_urdf(ROOT / "robots" / f"{problem['robot']}.urdf")
    path = tandem.SplinePath(problem["waypoints"], problem["path"]["ss_waypoints"])
    limits = problem_limits(problem)
    c = problem["constraints"]
    acc = c.get("joint_acceleration", {}).get("discretization", "interpolation")
    direct = tandem.plan(
        robot, path, gridpoints=stages, certify=certify, acceleration_discretization=acc, **limits
    )
    loaded = tandem.load_scenario(PROBLEMS / f"{name}.json").plan(gridpoints=stages, certify=certify)
    assert cli["status"] in ("solved", "planned"), cli["status"]
    for result in (direct, loaded):
        assert result.solved
        assert math.isclose(result.duration, cli["duration"], rel_tol=1e-12), (
            result.duration,
            cli["duration"],
        )
    np.testing.assert_array_equal(direct.sd_sq, loaded.sd_sq)
