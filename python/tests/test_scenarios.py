"""tandem.load_scenario on every bundled scenario: the numbers `tandem solve` prints, kind by
kind, and the result's shape (extra fields, sampling, pickling)."""

import math
import pickle

import pytest

import tandem
from conftest import SCENARIOS, solve_cli

FILES = sorted(f for f in SCENARIOS.glob("*.toml") if "[[joint]]" not in f.read_text())


def close(a, b):
    return math.isclose(a, b, rel_tol=1e-12, abs_tol=0.0)


@pytest.mark.parametrize("file", FILES, ids=[f.stem for f in FILES])
def test_same_numbers_as_tandem_solve(file, tandem_bin, tmp_path):
    cli = solve_cli(tandem_bin, file, tmp_path)
    scenario = tandem.load_scenario(file)
    assert scenario.name == cli["scenario"]
    result = scenario.plan()
    assert result.kind == scenario.kind
    if scenario.kind in ("single_arm", "cooperating_arms"):
        assert result.status == "solved", result.reason
        assert close(result.duration, cli["duration"]), (result.duration, cli["duration"])
        assert result.certification["certified"] == cli["certification"]["certified"]
        assert result.certification["rounds"] == cli["certification"]["rounds"]
        assert result.check["ok"] == cli["check"]["ok"]
        if scenario.kind == "cooperating_arms":
            shares = result.extra["load_shares"]
            assert len(shares) == len(cli["load_shares"]) >= 2
            for ours, theirs in zip(shares, cli["load_shares"]):
                assert ours == pytest.approx(theirs, rel=1e-12, abs=1e-15)
            assert len(result.extra["gridpoint_states"]) == len(result.gridpoints)
    elif scenario.kind == "robot_and_table":
        expected = (cli["certification"] or {}).get("duration") or cli["best"]["duration"]
        assert close(result.duration, expected), (result.duration, expected)
        assert result.extra["best"] == pytest.approx(cli["best"], rel=1e-12)
        assert [s["a"] for s in result.extra["splits"]] == [s["a"] for s in cli["splits"]]
    elif scenario.kind == "optimal_control":
        ours = result.extra["cases"]
        assert [c["status"] for c in ours] == [c["status"] for c in cli["cases"]]
        for a, b in zip(ours, cli["cases"]):
            assert close(a["cost"], b["cost"]), (a["cost"], b["cost"])
        with pytest.raises(tandem.InputError, match="one trajectory per case"):
            result.sample()
        for case in ours:
            tr = case["trajectory"]
            k = len(tr["t"])
            assert k > 10 and tr["t"][0] == 0.0 and tr["t"][-1] == pytest.approx(cli["t_final"])
            assert tr["x"].shape[0] == tr["u"].shape[0] == tr["base"].shape[0] == k
            # x = [q; qd], q the joint angles and (flexible links) the modal coordinates.
            assert tr["x"].shape[1] % 2 == 0 and tr["x"].shape[1] >= 2 * tr["u"].shape[1]
            # The controls stay within their bounds that move with the state.
            assert (tr["u"] <= tr["u_upper"] + 1e-9).all() and (tr["u"] >= tr["u_lower"] - 1e-9).all()
            assert case["check"]["bound_violation"] <= 1e-6
    else:
        pytest.fail(f"unknown kind {scenario.kind}")
    if scenario.kind != "optimal_control":
        samples = result.sample(dt=0.01)
        # Cooperating arms planned by NI: the duration is NI's fine profile's, the trajectory
        # times the profile at the gridpoints (as trajectory.csv), within 0.1 %.
        rel = 1e-3 if result.method.endswith("-ni") else 1e-9
        assert samples.t[-1] == pytest.approx(result.duration, rel=rel)
        again = pickle.loads(pickle.dumps(result))
        assert again.duration == result.duration
        assert again.sample(dt=0.01).q.tolist() == samples.q.tolist()


def test_overrides_are_the_command_lines(tandem_bin, tmp_path):
    file = SCENARIOS / "panda_quickstart.toml"
    cli = solve_cli(tandem_bin, file, tmp_path, "--method", "ni", "--gridpoints", "300", "--certify", "off")
    result = tandem.load_scenario(file).plan(method="ni", gridpoints=300, certify=False)
    assert result.method == "ni"
    assert close(result.duration, cli["duration"])
    assert result.certification["enabled"] is False


def test_bad_files_name_the_field(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('[robot]\nurdf = "robot.urdf"\n[path]\nwaypoints = [[0.0], [1.0]]\n[limits]\nvelocty = 1.0\n')
    with pytest.raises(tandem.InputError, match=r"bad.toml:6.*velocty.*velocity"):
        tandem.load_scenario(bad)
    with pytest.raises(tandem.InputError, match="expected a scenario"):
        tandem.load_scenario(tmp_path / "x.yaml")
