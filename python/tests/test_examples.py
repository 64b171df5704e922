"""Every example in python/examples runs to its end (each asserts its own figures)."""

import subprocess
import sys

import pytest

from conftest import ROOT

EXAMPLES = sorted((ROOT / "python" / "examples").glob("*.py"))


def test_there_are_the_four_examples():
    assert {e.stem for e in EXAMPLES} >= {"quickstart", "torque_limits", "cooperating_arms", "robot_and_table"}


@pytest.mark.parametrize("example", EXAMPLES, ids=[e.stem for e in EXAMPLES])
def test_example_runs(example):
    run = subprocess.run([sys.executable, str(example)], cwd=ROOT, capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr
    assert run.stdout.strip()
