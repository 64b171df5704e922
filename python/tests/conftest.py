"""Shared fixtures: the repository's robots, scenarios and reference data, and the `tandem`
program (the Rust command line) to compare the package against."""

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

import tandem

ROOT = Path(__file__).resolve().parents[2]
FIXTURES = ROOT / "crates" / "tandem-fixtures" / "data"
PROBLEMS = ROOT / "bench" / "problems"
SCENARIOS = ROOT / "scenarios"
FRANKA_ACCELERATION = [15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0]
QUICKSTART = [
    [0.0, -0.6, 0.0, -2.2, 0.0, 1.6, 0.8],
    [0.9, -0.2, 0.3, -1.6, -0.4, 1.9, 1.2],
    [1.4, 0.4, 0.2, -1.2, 0.3, 2.4, 0.4],
    [0.4, 0.1, -0.4, -2.0, 0.6, 1.8, -0.3],
]


# Figures the tests measure (wall times), printed at the end of every run.
FIGURES = []


def pytest_terminal_summary(terminalreporter):
    for line in FIGURES:
        terminalreporter.write_line(line)


@pytest.fixture(scope="session")
def panda():
    return tandem.Robot.from_urdf(ROOT / "robots" / "panda.urdf")


@pytest.fixture(scope="session")
def quickstart_path():
    return tandem.SplinePath(QUICKSTART)


@pytest.fixture(scope="session")
def tandem_bin():
    """The `tandem` program, built in release mode if it is not yet (a no-op in CI, where the
    README's first command has built it)."""
    binary = os.environ.get("TANDEM_BIN")
    if binary:
        return Path(binary)
    subprocess.run(
        ["cargo", "build", "--release", "--locked", "-p", "tandem-cli"],
        cwd=ROOT,
        check=True,
    )
    return ROOT / "target" / "release" / "tandem"


def solve_cli(tandem_bin, file, out, *flags):
    """Runs `tandem solve file --out out --no-plots flags...`; returns its summary.json."""
    run = subprocess.run(
        [str(tandem_bin), "solve", str(file), "--out", str(out), "--no-plots", *flags],
        capture_output=True,
        text=True,
    )
    assert run.returncode in (0, 2), run.stderr
    return json.loads((Path(out) / "summary.json").read_text())


def problem_file(name):
    return json.loads((PROBLEMS / f"{name}.json").read_text())


def problem_limits(problem):
    """A fixture problem's limits as tandem.plan's arguments (pairs of lower, upper)."""
    c = problem["constraints"]
    pair = lambda k: None if k not in c else (c[k]["lower"], c[k]["upper"])  # noqa: E731
    return {
        "velocity": pair("joint_velocity"),
        "acceleration": pair("joint_acceleration"),
        "torque": pair("joint_torque"),
    }


def random_waypoints(rng, robot, m):
    """m waypoints inside the middle 60 % of the robot's joint ranges."""
    lim = robot.limits
    lo = np.maximum(lim["lower"], -np.pi)
    hi = np.minimum(lim["upper"], np.pi)
    mid = 0.5 * (lo + hi)
    return mid + rng.uniform(-1, 1, (m, robot.dof)) * 0.3 * (hi - lo)
