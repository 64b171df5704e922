"""tandem.plan: the quick start, the spellings of limits, the result's fields, sampling,
CSV, pickling, infeasible problems and bad input."""

import concurrent.futures
import csv
import math
import pickle

import numpy as np
import pytest

import tandem
from conftest import FRANKA_ACCELERATION


def quickstart(panda, path, **kw):
    return tandem.plan(
        panda, path, velocity="model", acceleration=FRANKA_ACCELERATION, torque="model", **kw
    )


def test_quickstart_is_certified_and_checked(panda, quickstart_path):
    r = quickstart(panda, quickstart_path)
    assert r.status == "solved" and r.solved and r.reason is None
    assert abs(r.duration - 1.501) < 5e-5  # `tandem solve` prints 1.5010 s
    assert r.method == "ra"
    assert r.gridpoints.shape == (1001,) and r.sd_sq.shape == (1001,) and r.u.shape == (1000,)
    assert r.gridpoints[0] == 0.0 and r.gridpoints[-1] == 1.0
    assert r.sd_sq[0] == 0.0 and r.sd_sq[-1] == 0.0
    assert r.certification["certified"] is True
    assert r.certification["duration"] == r.duration
    assert r.check["ok"] is True and r.check["ok_at_gridpoints"] is True
    assert r.timing["plan_ms"] > 0
    # The duration is the profile's: T = sum 2 ds / (sd_i + sd_i+1).
    sd = np.sqrt(r.sd_sq)
    ds = np.diff(r.gridpoints)
    assert math.isclose(np.sum(2 * ds / (sd[:-1] + sd[1:])), r.duration, rel_tol=1e-12)


def test_uncertified_is_the_planners_own_plan(panda, quickstart_path):
    own = quickstart(panda, quickstart_path, certify=False)
    certified = quickstart(panda, quickstart_path)
    assert own.certification is None
    assert own.duration <= certified.duration
    assert certified.certification["uncertified_duration"] == own.duration
    assert own.check["ok_at_gridpoints"] is True


def test_limit_spellings_agree(panda, quickstart_path):
    vmax = panda.limits["velocity"]
    spellings = [
        "model",
        vmax,
        list(vmax),
        (-vmax, vmax),
        np.vstack([-vmax, vmax]),
    ]
    durations = {
        quickstart_plan_v(panda, quickstart_path, v) for v in spellings
    }
    assert len(durations) == 1, durations
    # A number means every joint.
    a = tandem.plan(panda, quickstart_path, velocity=2.0, gridpoints=200)
    b = tandem.plan(panda, quickstart_path, velocity=[2.0] * 7, gridpoints=200)
    assert a.duration == b.duration
    # A pair is (lower, upper): symmetric as the number, faster with a looser lower bound.
    c = tandem.plan(panda, quickstart_path, velocity=([-2.0] * 7, [2.0] * 7), gridpoints=200)
    assert c.duration == b.duration
    d = tandem.plan(panda, quickstart_path, velocity=([-9.0] * 7, [2.0] * 7), gridpoints=200)
    assert d.duration < b.duration


def quickstart_plan_v(panda, path, v):
    return tandem.plan(panda, path, velocity=v, acceleration=FRANKA_ACCELERATION, gridpoints=300).duration


def test_the_three_planners_agree(panda, quickstart_path):
    kw = dict(velocity="model", acceleration=FRANKA_ACCELERATION, gridpoints=400)
    ra = tandem.plan(panda, quickstart_path, method="ra", **kw)
    ni = tandem.plan(panda, quickstart_path, method="ni", **kw)
    dp = tandem.plan(panda, quickstart_path, method="dp", **kw)
    for other in (ni, dp):
        assert other.method in ("ni", "dp")
        assert abs(other.duration - ra.duration) / ra.duration < 5e-3, (other, ra)


def test_samples(panda, quickstart_path):
    r = quickstart(panda, quickstart_path)
    smp = r.sample()
    k = len(smp.t)
    assert k == int(np.ceil(r.duration / 0.001)) + 1 or k == int(r.duration / 0.001) + 2
    assert smp.t[0] == 0.0 and smp.t[-1] == pytest.approx(r.duration, abs=1e-12)
    for a in (smp.q, smp.qd, smp.qdd, smp.tau):
        assert a.shape == (k, 7)
    # q follows the path at s(t); qd = q'(s) sd.
    np.testing.assert_allclose(smp.q, quickstart_path(smp.s), atol=1e-12)
    np.testing.assert_allclose(smp.qd, quickstart_path.d(smp.s) * smp.sd[:, None], atol=1e-12)
    # torques are the model's inverse dynamics.
    i = k // 3
    np.testing.assert_allclose(smp.tau[i], panda.rnea(smp.q[i], smp.qd[i], smp.qdd[i]), atol=1e-9)
    # at given times
    at = r.sample(t=[0.0, 0.5, r.duration])
    assert at.q.shape == (3, 7)
    np.testing.assert_allclose(at.q[0], quickstart_path(0.0))
    np.testing.assert_allclose(at.q[-1], quickstart_path(1.0), atol=1e-12)
    coarse = r.sample(dt=0.1)
    assert len(coarse.t) == int(np.ceil(r.duration / 0.1)) + 1
    with pytest.raises(tandem.InputError):
        r.sample(dt=0.1, t=[0.0])
    with pytest.raises(tandem.InputError, match="dt"):
        r.sample(dt=-1.0)


def test_csv_is_what_tandem_check_reads(panda, quickstart_path, tmp_path, tandem_bin):
    import subprocess

    r = quickstart(panda, quickstart_path)
    out = tmp_path / "trajectory.csv"
    r.to_csv(out)
    rows = list(csv.reader(out.open()))
    assert rows[0][0] == "t"
    assert len(rows) - 1 == len(r.sample().t)
    # The program's checker passes the plan the package certified.
    scenario = tmp_path / "quickstart.toml"
    from conftest import SCENARIOS

    scenario.write_text(
        (SCENARIOS / "panda_quickstart.toml")
        .read_text()
        .replace('"../robots/panda.urdf"', repr(str(SCENARIOS.parent / "robots" / "panda.urdf")).replace("'", '"'))
    )
    run = subprocess.run(
        [str(tandem_bin), "check", str(scenario), str(out)], capture_output=True, text=True
    )
    assert run.returncode == 0, run.stdout + run.stderr


def test_result_pickles_and_samples_after(panda, quickstart_path):
    r = quickstart(panda, quickstart_path)
    _ = r.check
    again = pickle.loads(pickle.dumps(r))
    assert again._handle is None
    assert again.duration == r.duration and again.check == r.check
    np.testing.assert_array_equal(again.sd_sq, r.sd_sq)
    np.testing.assert_array_equal(again.sample(dt=0.01).q, r.sample(dt=0.01).q)


def test_infeasible_is_a_result(panda, quickstart_path):
    r = tandem.plan(panda, quickstart_path, velocity="model", torque=1.0)
    assert r.status == "infeasible" and not r.solved
    assert "gravity alone exceeds" in r.reason
    assert r.infeasibility["gridpoint"] == 0
    assert "joint_torque" in r.infeasibility["constraint"]
    assert r.duration == math.inf
    assert r.check is None
    with pytest.raises(tandem.InputError, match="no trajectory"):
        r.sample()


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(velocity=[1.0, 2.0]), "velocity: expected a number, 7 numbers"),
        (dict(velocity="urdf"), 'velocity = "urdf"'),
        (dict(velocity=[1.0] * 6 + [float("nan")]), r"velocity\[6\] is NaN"),
        (dict(velocity=([1.0] * 7, [1.0] * 6 + [float("nan")])), r"velocity\[1\]\[6\] is NaN"),
        (dict(acceleration="model"), r"acceleration\[0\] \(panda_joint1\)"),
        (dict(velocity=1.0, method="fast"), 'method = "fast"'),
        (dict(velocity=1.0, gridpoints=0), "at least one stage"),
        (dict(), "no limits"),
        (dict(velocity=1.0, acceleration_discretization="exact"), "acceleration_discretization"),
        (dict(velocity=1.0, torque="model", torque_discretization="x"), "torque_discretization"),
    ],
)
def test_bad_input_raises_input_error(panda, quickstart_path, kwargs, match):
    with pytest.raises(tandem.InputError, match=match):
        tandem.plan(panda, quickstart_path, **kwargs)


def test_wrong_path_for_the_robot(panda):
    path = tandem.SplinePath([[0.0] * 6, [1.0] * 6])
    with pytest.raises(tandem.InputError):
        tandem.plan(panda, path, velocity="model")


def test_threads_plan_in_parallel_with_the_same_answers(panda, quickstart_path):
    kw = dict(velocity="model", acceleration=FRANKA_ACCELERATION, torque="model")
    alone = [tandem.plan(panda, quickstart_path, gridpoints=n, **kw).duration for n in (200, 300, 400, 500)]
    with concurrent.futures.ThreadPoolExecutor(4) as pool:
        together = list(
            pool.map(lambda n: tandem.plan(panda, quickstart_path, gridpoints=n, **kw).duration, (200, 300, 400, 500))
        )
    assert together == alone


def test_a_kinematic_problem_needs_no_robot(panda, quickstart_path):
    vmax = panda.limits["velocity"]
    with_robot = tandem.plan(panda, quickstart_path, velocity=vmax, acceleration=FRANKA_ACCELERATION)
    without = tandem.plan(None, quickstart_path, velocity=vmax, acceleration=FRANKA_ACCELERATION)
    assert without.duration == with_robot.duration
    assert without.sample(dt=0.1).tau.shape[1] == 0
    with pytest.raises(tandem.InputError, match="needs a robot model"):
        tandem.plan(None, quickstart_path, velocity=vmax, torque=10.0)


def test_the_quickstart_scenario_is_this_plan(panda, quickstart_path):
    from conftest import SCENARIOS

    # Scenario files impose torque limits by interpolation (docs/scenarios.md).
    ours = quickstart(panda, quickstart_path, torque_discretization="interpolation")
    theirs = tandem.load_scenario(SCENARIOS / "panda_quickstart.toml").plan()
    assert ours.duration == theirs.duration
    np.testing.assert_array_equal(ours.sd_sq, theirs.sd_sq)
    # `tandem solve` also checks the planner's own plan for its report; the library skips that
    # check when certification replans from its prediction.
    ours_c, theirs_c = dict(ours.certification), dict(theirs.certification)
    assert ours_c.pop("uncertified_violation") is None
    assert theirs_c.pop("uncertified_violation") > 0
    assert ours_c == theirs_c
    # Where torque binds (0.7 x effort), the two discretizations give different plans.
    tight = 0.7 * panda.limits["effort"]
    kw = dict(velocity="model", acceleration=FRANKA_ACCELERATION, torque=tight, gridpoints=200)
    a = tandem.plan(panda, quickstart_path, torque_discretization="collocation", **kw)
    b = tandem.plan(panda, quickstart_path, torque_discretization="interpolation", **kw)
    assert a.solved and b.solved and a.duration != b.duration
