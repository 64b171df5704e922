"""tandem.sweep on a local process pool, on threads and on a Dask LocalCluster with two worker
processes: the same results as a plain loop, in the items' order, failures as results."""

import concurrent.futures
import json
import os
import time

import numpy as np
import pytest

import tandem
from conftest import FIGURES, ROOT, random_waypoints

SWEEP_SIZE = 200


def write_scenarios(folder, count, panda):
    """count single-arm scenarios: the Panda through random waypoints (seeded), 200 stages."""
    rng = np.random.default_rng(2026)
    urdf = json.dumps(str(ROOT / "robots" / "panda.urdf"))
    files = []
    for i in range(count):
        rows = ",\n  ".join(json.dumps(list(map(float, w))) for w in random_waypoints(rng, panda, 4))
        text = f"""name = "sweep_{i:03d}"
[robot]
urdf = {urdf}
[path]
kind = "joint"
spline = "not_a_knot"
waypoints = [
  {rows},
]
[limits]
velocity = "model"
acceleration = [15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0]
torque = "model"
[planner]
method = "ra"
gridpoints = 200
"""
        f = folder / f"sweep_{i:03d}.toml"
        f.write_text(text)
        files.append(f)
    return files


def same(a, b):
    assert [r.name for r in a] == [r.name for r in b]
    assert [r.status for r in a] == [r.status for r in b]
    for x, y in zip(a, b):
        assert x.duration == y.duration, (x, y)
        np.testing.assert_array_equal(x.sd_sq, y.sd_sq)


def test_failures_are_results_in_order(tmp_path, panda):
    files = write_scenarios(tmp_path, 3, panda)
    broken = tmp_path / "broken.toml"
    broken.write_text("[robot]\nurdf = 3\n")
    items = [files[0], broken, tmp_path / "missing.toml", files[1]]
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        results = tandem.sweep(items, pool, progress=False)
    assert [r.status for r in results] == ["solved", "error", "error", "solved"]
    assert "broken.toml" in results[1].reason and "urdf" in results[1].reason
    assert "missing.toml" in results[2].reason
    assert results[0].name == "sweep_000"


def test_problems_and_overrides(panda, quickstart_path):
    problem = tandem.Problem(panda, quickstart_path, velocity="model", acceleration=10.0)
    results = tandem.sweep([problem, problem], method="ni", gridpoints=150, progress=False,
                           executor=concurrent.futures.ThreadPoolExecutor(2))
    alone = problem.plan(method="ni", gridpoints=150)
    assert [r.duration for r in results] == [alone.duration] * 2
    assert results[0].method == "ni" and len(results[0].u) >= 150


def test_process_pool_and_dask_agree_with_a_loop(tmp_path, panda):
    distributed = pytest.importorskip("distributed")
    files = write_scenarios(tmp_path, SWEEP_SIZE, panda)
    start = time.perf_counter()
    loop = [tandem.load_scenario(f).plan() for f in files]
    t_loop = time.perf_counter() - start

    start = time.perf_counter()
    pool = tandem.sweep(files, progress=False)  # the default: a local process pool
    t_pool = time.perf_counter() - start
    same(pool, loop)

    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        start = time.perf_counter()
        on_dask = tandem.sweep(files, client.get_executor(), progress=False)
        t_dask = time.perf_counter() - start
    same(on_dask, loop)
    assert all(r.solved for r in loop)
    # Results travel between processes: sample one that came back from a worker.
    smp = on_dask[7].sample(dt=0.05)
    assert smp.t[-1] == pytest.approx(loop[7].duration)
    FIGURES.append(
        f"sweep of {SWEEP_SIZE} scenarios on {os.cpu_count()} cores: loop {t_loop:.2f} s, "
        f"process pool {t_pool:.2f} s, Dask LocalCluster (2 workers) {t_dask:.2f} s "
        f"(Dask / pool = {t_dask / t_pool:.2f})"
    )
