"""tandem.Robot: models from URDF and TOML files, dynamics against Pinocchio's, errors."""

import json
import pickle

import numpy as np
import pytest

import tandem
from conftest import FIXTURES, ROOT


@pytest.mark.parametrize("name", ["panda", "ur5"])
def test_dynamics_equal_pinocchio(name):
    ref = json.loads((FIXTURES / "dynamics" / f"{name}.json").read_text())
    robot = tandem.Robot.from_urdf(ROOT / "robots" / f"{name}.urdf")
    assert robot.joint_names == ref["joint_names"]
    assert robot.dof == ref["dof"]
    for state in ref["states"]:
        q, v, a = state["q"], state["v"], state["a"]
        scale = 1.0 + np.max(np.abs(state["tau"]))
        np.testing.assert_allclose(robot.rnea(q, v, a), state["tau"], rtol=0, atol=1e-9 * scale)
        np.testing.assert_allclose(robot.mass_matrix(q), state["M"], rtol=0, atol=1e-9)
        np.testing.assert_allclose(robot.gravity(q), state["g"], rtol=0, atol=1e-9 * scale)
        np.testing.assert_allclose(
            robot.jacobian(q, ref["frame_name"]), state["jacobian"], rtol=0, atol=1e-9
        )


def test_mass_matrix_is_inverse_dynamics_column_by_column(panda):
    rng = np.random.default_rng(7)
    for _ in range(5):
        q = rng.uniform(-1, 1, panda.dof)
        m = panda.mass_matrix(q)
        g = panda.gravity(q)
        zero = np.zeros(panda.dof)
        for j in range(panda.dof):
            e = np.eye(panda.dof)[j]
            np.testing.assert_allclose(m[:, j], panda.rnea(q, zero, e) - g, atol=1e-10)
        np.testing.assert_allclose(m, m.T, atol=1e-12)


def test_limits_and_names(panda):
    lim = panda.limits
    assert set(lim) == {"lower", "upper", "velocity", "acceleration", "effort"}
    assert lim["velocity"].shape == (7,)
    np.testing.assert_allclose(lim["velocity"][:4], 2.175)
    assert np.all(np.isinf(lim["acceleration"])), "a URDF has no acceleration limits"
    assert "panda_hand" in panda.frame_names
    assert panda.name == "panda"


def test_toml_model_file_and_text():
    files = sorted((ROOT / "scenarios").glob("*.toml"))
    models = [f for f in files if "[[joint]]" in f.read_text()]
    assert models, "the bundled scenarios include model files"
    robot = tandem.Robot.from_toml(models[0])
    again = tandem.Robot.from_string(models[0].read_text(), "toml")
    assert again.joint_names == robot.joint_names
    assert tandem.Robot.from_file(models[0]).dof == robot.dof


def test_robot_pickles(panda):
    again = pickle.loads(pickle.dumps(panda))
    q = np.linspace(-0.5, 0.5, 7)
    np.testing.assert_array_equal(again.rnea(q, q, q), panda.rnea(q, q, q))


def test_bad_input_names_it(panda, tmp_path):
    with pytest.raises(tandem.InputError, match="q: expected 7 numbers"):
        panda.rnea([0.0] * 6, [0.0] * 7, [0.0] * 7)
    with pytest.raises(tandem.InputError, match=r"qd\[2\]"):
        panda.rnea([0.0] * 7, [0, 0, float("nan"), 0, 0, 0, 0], [0.0] * 7)
    with pytest.raises(tandem.InputError, match="no_such_frame"):
        panda.jacobian([0.0] * 7, "no_such_frame")
    with pytest.raises(tandem.InputError, match="missing.urdf"):
        tandem.Robot.from_urdf(tmp_path / "missing.urdf")
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'/><joint name='j' type='revolute'></robot>")
    with pytest.raises(tandem.InputError, match="bad.urdf"):
        tandem.Robot.from_urdf(bad)
    with pytest.raises(tandem.InputError, match="unknown model file type"):
        tandem.Robot.from_file(tmp_path / "model.stl")
    assert issubclass(tandem.InputError, ValueError)
