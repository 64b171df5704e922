#!/usr/bin/env python3
"""Tandem's Python package against toppra 0.6.10, in one Python process, on the benchmark
problems at N = 1000 (the Python call and the array conversions included).

For each problem file, interleaved in one run:

* toppra as the reference results' ``call`` records it (``peers_common.ToppraProblem``:
  ``TOPPRA(constraints, path, gridpoints, solver_wrapper='seidel',
  parametrizer='ParametrizeSpline').compute_parameterization(...)``, Pinocchio's RNEA for torque);
  ``total`` = constructor + solve, wall clock;
* ``tandem.plan(robot, path, velocity=..., acceleration=..., torque=..., gridpoints=N,
  certify=...)`` timed from the call to a result whose ``duration`` and ``sd_sq`` have been read
  (wall clock), the robot and path built once, as toppra's path and constraints are. Two rows:
  ``certify=False`` (the planner's own plan, feasible at the gridpoints, as toppra's) and the
  default, certified (every limit holds between the gridpoints too).

Interleaved (toppra, Tandem, Tandem certified, in turn), medians over the repeats after one
warm-up round; the ratio is toppra's median over Tandem's.
Run with the peers' environment (toppra 0.6.10, Pinocchio 4.1.0) and the package installed:

    bench/peers/.venv/bin/python -m pip install ./python
    bench/peers/.venv/bin/python bench/peers/python_speed.py --repeats 30 --json bench/peers/python_speed.json
"""

import argparse
import json
import os
import statistics
import sys
import time

import numpy as np

import tandem

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from peers_common import ToppraProblem, duration, versions  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(HERE))
TARGETS = {"a_panda_va": 40.0, "b2_panda_vat_tight": 15.0}


def tandem_problem(problem_file):
    spec = json.load(open(problem_file))
    robot = tandem.Robot.from_urdf(os.path.join(os.path.dirname(problem_file), spec["urdf"]))
    path = tandem.SplinePath(spec["waypoints"], spec["path"]["ss_waypoints"])
    c = spec["constraints"]
    pair = lambda k: None if k not in c else (c[k]["lower"], c[k]["upper"])  # noqa: E731
    acc = c.get("joint_acceleration", {}).get("discretization", "interpolation")
    kwargs = dict(
        velocity=pair("joint_velocity"),
        acceleration=pair("joint_acceleration"),
        torque=pair("joint_torque"),
        acceleration_discretization=acc,
    )
    return robot, path, kwargs


def tandem_once(robot, path, kwargs, n, certify):
    start = time.perf_counter()
    r = tandem.plan(robot, path, gridpoints=n, certify=certify, **kwargs)
    _ = (r.duration, r.sd_sq)
    return time.perf_counter() - start, r


def summarize(runs):
    times = [t for t, _ in runs]
    r = runs[-1][1]
    return {
        "median_ms": statistics.median(times) * 1e3,
        "min_ms": min(times) * 1e3,
        "rust_plan_ms_median": statistics.median([x.timing["plan_ms"] for _, x in runs]),
        "duration": r.duration,
        "certified": None if r.certification is None else r.certification["certified"],
    }


def time_interleaved(tp, robot, path, kwargs, n, repeats):
    """toppra, Tandem uncertified and Tandem certified in turn, `repeats` rounds after one
    warm-up round: the machine's drift hits all three alike."""
    grid = tp.grid(n)
    toppra_total, sd = [], None
    own, certified = [], []
    for k in range(repeats + 1):
        wall, _, code, sd = tp.solve_once(grid)
        a = tandem_once(robot, path, kwargs, n, False)
        b = tandem_once(robot, path, kwargs, n, True)
        if k == 0:
            continue
        toppra_total.append(wall[0] + wall[1])
        own.append(a)
        certified.append(b)
    return (
        {"total_ms": statistics.median(toppra_total) * 1e3, "duration": duration(grid, sd), "return_code": code},
        summarize(own),
        summarize(certified),
    )


def write_markdown(file, rows, args):
    v = versions()
    lines = [
        "# Tandem's Python package against toppra, one Python process",
        "",
        "Written by `bench/peers/python_speed.py` (its docstring says what is timed); rerun with",
        "",
        "```sh",
        "bench/peers/.venv/bin/python -m pip install ./python",
        f"bench/peers/.venv/bin/python bench/peers/python_speed.py --repeats {args.repeats} "
        "--markdown bench/peers/PYTHON.md --json bench/peers/python_speed.json",
        "```",
        "",
        f"Python {v.get('python')}, toppra {v.get('toppra')}, Pinocchio {v.get('pin')}, numpy "
        f"{v.get('numpy')}; {os.cpu_count()} cores, shared (interleaved, medians of {args.repeats} "
        "rounds after a warm-up, wall clock). Ratio = toppra's total (constructor + solve) over `tandem.plan`'s "
        "call, Python overhead included.",
        "",
        "| problem | N | toppra total (ms) | `tandem.plan`, certify=False (ms) | ratio | target | "
        "`tandem.plan`, certified (ms) | ratio | duration: toppra, Tandem (s) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        target = "" if r["target"] is None else (
            f"x{r['target']:.0f} {'met' if r['ratio'] >= r['target'] else '**not met**'}"
        )
        dt = r["toppra_duration"]
        lines.append(
            f"| {r['problem']} | {r['N']} | {r['toppra_total_ms']:.2f} | {r['tandem']['median_ms']:.3f} "
            f"| {r['ratio']:.1f} | {target} | {r['tandem_certified']['median_ms']:.3f} "
            f"| {r['ratio_certified']:.1f} | {dt:.6f}, {r['tandem']['duration']:.6f} |"
        )
    lines += [
        "",
        "`certify=False` is the planner's own plan, feasible at the gridpoints, the kind of plan",
        "toppra returns; the certified plan (the package's default) also holds every limit between",
        "the gridpoints, and its dense check and replanning cost the rest.",
        "",
    ]
    with open(file, "w") as out:
        out.write("\n".join(lines))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--problems", nargs="*", default=[
        os.path.join(ROOT, "bench", "problems", f"{n}.json") for n in ("a_panda_va", "b2_panda_vat_tight", "c_ur5_vt")
    ])
    ap.add_argument("-n", type=int, default=1000)
    ap.add_argument("--repeats", type=int, default=30)
    ap.add_argument("--json", help="write the results here")
    ap.add_argument("--markdown", help="write the table here (bench/peers/PYTHON.md)")
    args = ap.parse_args()
    rows = []
    for f in args.problems:
        tp = ToppraProblem(f)
        robot, path, kwargs = tandem_problem(f)
        theirs, own, certified = time_interleaved(tp, robot, path, kwargs, args.n, args.repeats)
        t_ms = theirs["total_ms"]
        row = {
            "problem": tp.name,
            "N": args.n,
            "toppra_total_ms": t_ms,
            "toppra_duration": theirs.get("duration"),
            "tandem": own,
            "tandem_certified": certified,
            "ratio": t_ms / own["median_ms"],
            "ratio_certified": t_ms / certified["median_ms"],
            "target": TARGETS.get(tp.name),
        }
        rows.append(row)
        print(
            f"{tp.name:20s} N={args.n}  toppra {t_ms:8.2f} ms  tandem.plan {own['median_ms']:7.3f} ms "
            f"(x{row['ratio']:.1f}; Rust {own['rust_plan_ms_median']:.3f} ms)  certified "
            f"{certified['median_ms']:7.3f} ms (x{row['ratio_certified']:.1f})"
            + (f"  target x{row['target']:.0f}: {'met' if row['ratio'] >= row['target'] else 'NOT met'}" if row["target"] else "")
        )
        d_t, d_o = theirs.get("duration"), own["duration"]
        if d_t is not None:
            print(f"{'':20s} durations: toppra {d_t:.9f} s, tandem {d_o:.9f} s ({(d_o - d_t) / d_t:+.2e})")
    if args.markdown:
        write_markdown(args.markdown, rows, args)
    if args.json:
        with open(args.json, "w") as out:
            json.dump({"versions": versions(), "repeats": args.repeats, "rows": rows}, out, indent=1)


if __name__ == "__main__":
    main()
