"""The type stubs are the extension's real signatures (mypy's stubtest against the built
module), and the package type-checks against them."""

import subprocess
import sys

import pytest

pytest.importorskip("mypy")


def run(folder, *args):
    # From an empty folder: mypy then reads the installed package, not a source tree.
    return subprocess.run([sys.executable, "-m", *args], cwd=folder, capture_output=True, text=True)


def test_stubs_match_the_extension(tmp_path):
    r = run(tmp_path, "mypy.stubtest", "tandem._tandem")
    assert r.returncode == 0, r.stdout + r.stderr


def test_the_package_type_checks(tmp_path):
    r = run(tmp_path, "mypy", "--ignore-missing-imports", "--no-incremental", "-p", "tandem")
    assert r.returncode == 0, r.stdout + r.stderr
