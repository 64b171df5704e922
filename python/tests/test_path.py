"""tandem.SplinePath against scipy's not-a-knot CubicSpline (what toppra's SplineInterpolator
uses), vectorized evaluation, errors and pickling."""

import pickle

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

import tandem


@pytest.mark.parametrize("seed", range(5))
def test_spline_equals_scipy_not_a_knot(seed):
    rng = np.random.default_rng(seed)
    m, dof = rng.integers(2, 9), rng.integers(1, 8)
    knots = np.cumsum(rng.uniform(0.2, 1.0, m)) if seed % 2 else None
    waypoints = rng.uniform(-2, 2, (m, dof))
    path = tandem.SplinePath(waypoints, knots)
    ks = np.linspace(0, 1, m) if knots is None else knots
    ref = CubicSpline(ks, waypoints, bc_type="not-a-knot")
    s = np.linspace(ks[0], ks[-1], 257)
    scale = 1 + np.max(np.abs(waypoints))
    np.testing.assert_allclose(path(s), ref(s), atol=1e-12 * scale)
    np.testing.assert_allclose(path.d(s), ref(s, 1), atol=1e-10 * scale)
    np.testing.assert_allclose(path.dd(s), ref(s, 2), atol=1e-8 * scale)
    assert path.domain == (ks[0], ks[-1])


def test_shapes(quickstart_path):
    assert quickstart_path(0.3).shape == (7,)
    assert quickstart_path(np.array([0.0, 0.5, 1.0])).shape == (3, 7)
    assert quickstart_path([0.1, 0.2]).shape == (2, 7)
    assert quickstart_path.d(np.zeros(0)).shape == (0, 7)
    np.testing.assert_allclose(quickstart_path(0.0), [0.0, -0.6, 0.0, -2.2, 0.0, 1.6, 0.8])


def test_bad_paths_are_input_errors(quickstart_path):
    with pytest.raises(tandem.InputError, match="outside the path's domain"):
        quickstart_path(1.5)
    with pytest.raises(tandem.InputError, match="waypoints"):
        tandem.SplinePath([1.0, 2.0, 3.0])
    with pytest.raises(tandem.InputError, match=r"waypoints\[1\]\[0\]"):
        tandem.SplinePath([[0.0, 1.0], [float("nan"), 1.0]])
    with pytest.raises(tandem.InputError, match="knots"):
        tandem.SplinePath([[0.0], [1.0], [2.0]], knots=[0.0, 1.0])
    with pytest.raises(tandem.InputError):
        tandem.SplinePath([[0.0], [1.0], [2.0]], knots=[0.0, 2.0, 1.0])


def test_path_pickles(quickstart_path):
    again = pickle.loads(pickle.dumps(quickstart_path))
    s = np.linspace(0, 1, 11)
    np.testing.assert_array_equal(again(s), quickstart_path(s))
