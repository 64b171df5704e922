#!/usr/bin/env python3
"""Random soak of Tandem's RA planner against toppra 0.6.10 on single-arm problems.

From a master seed (printed, and recorded), case i draws with ``numpy.random.default_rng([seed, i])``:

* a robot: with probability 0.6 one of tandem-model's seeded random chains (``random_chain``,
  2 to 7 joints, serial, written as URDF by ``cargo run -p tandem-model --example random_urdf``),
  else the bundled ``robots/panda.urdf`` or ``robots/ur5.urdf`` (0.2 each);
* 3 to 8 waypoints, uniform in the central 90 % of the position limits (clipped to [-pi, pi]),
  on knots ``linspace(0, 1, m)``: toppra's SplineInterpolator (scipy not-a-knot); the problem file
  carries scipy's coefficients, so both tools follow the same path;
* velocity (probability 0.7), acceleration (0.6) and torque (0.6) limits, each present or absent,
  with at least one second-order limit (acceleration or torque); 30 % of the velocity and
  acceleration limits are asymmetric. Torque limits: f * w_j * max(G_j, 0.1 max_k G_k) with
  G_j = max over the path of |g_j(q(s))| (Pinocchio, 201 samples), f log-uniform in [0.9, 4]
  per problem and w_j uniform in [1, 1.3] per joint, so some are tight and a few infeasible;
* N log-uniform in [50, 5000]; boundary speeds 0 / 0.

Each case is solved by toppra (in a worker process, as ``peers_common.ToppraProblem``: the
fixtures' call) and by ``tandem solve <case>.json --method ra --gridpoints N --json``. Tandem also
solves the same case from its waypoints alone (its own not-a-knot spline), and its RNEA is
compared with Pinocchio's at 3 random states of the robot (``tandem dynamics --states``).

Results are appended, one JSON line per case, to ``<workdir>/seed-<S>/results.jsonl``; a rerun
with the same seed skips the cases already there (resumable). At the end the script investigates
the cases where only toppra succeeds and the largest duration differences (constraint
utilisation of both profiles, recomputed with Pinocchio), writes ``soak_results.json`` and
``SOAK.md`` and prints the summary.
"""

import argparse
import datetime
import json
import math
import multiprocessing
import os
import shlex
import shutil
import subprocess
import sys
import time
import warnings

import numpy as np

from peers_common import ToppraProblem, dirty_files, fmt, portable, pinocchio_model, rnea_function, run_tandem, sh, versions

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
BUNDLED = {"panda": os.path.join(ROOT, "robots", "panda.urdf"), "ur5": os.path.join(ROOT, "robots", "ur5.urdf")}
N_MIN, N_MAX = 50, 5000
LSCPU = "lscpu | grep -E '^(Architecture|Model name|CPU\\(s\\))'"
# Duration differences are reported by band of N.
BANDS = [("50 <= N < 200", 50, 200), ("200 <= N < 1000", 200, 1000), ("N >= 1000", 1000, 10 ** 9)]
CATEGORIES = {
    "toppra_only": "(1) toppra succeeds, Tandem does not",
    "both_ok": "(2) both succeed",
    "tandem_only": "(3) Tandem succeeds, toppra does not",
    "both_fail": "(4) both fail",
}


def rel(path):
    """A path relative to the repository when it is inside it (never an absolute path of the
    machine in the results), else as given."""
    p = os.path.abspath(path)
    return os.path.relpath(p, ROOT) if p.startswith(ROOT + os.sep) else path


def in_target(path, target):
    """A binary's path for the record: `$CARGO_TARGET_DIR/...` inside the cargo target dir,
    else relative to the repository."""
    p, t = os.path.abspath(path), os.path.abspath(target)
    return "$CARGO_TARGET_DIR/" + os.path.relpath(p, t) if p.startswith(t + os.sep) else rel(path)


# ----------------------------------------------------------------------------------- drawing


def log_uniform(rng, lo, hi):
    return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))


def random_urdf(ctx, chain_seed, dof, branch):
    """URDF file of random_chain(chain_seed, dof, branch probability), written once."""
    path = os.path.join(ctx["workdir"], "urdf", "random_%d_%d_%s.urdf" % (chain_seed, dof, branch))
    if not os.path.exists(path):
        text = subprocess.run([ctx["random_urdf"], str(chain_seed), str(dof), str(branch)],
                              check=True, capture_output=True, text=True).stdout
        tmp = path + ".%d.tmp" % os.getpid()
        with open(tmp, "w") as f:
            f.write(text)
        os.replace(tmp, path)
    return path


def is_prismatic(joint):
    sn = joint.shortname()
    return "Prismatic" in sn or sn.startswith("JointModelP")


def limits(rng, dof, prismatic, lo_rev, hi_rev, lo_pri, hi_pri):
    """Per-joint symmetric or (30 %) asymmetric bounds: upper uniform in the range for the
    joint type, lower = -upper times uniform(0.5, 1) when asymmetric."""
    up = np.where(prismatic, rng.uniform(lo_pri, hi_pri, dof), rng.uniform(lo_rev, hi_rev, dof))
    low = -up
    if rng.random() < 0.3:
        low = -up * rng.uniform(0.5, 1.0, dof)
    return {"lower": low.tolist(), "upper": up.tolist()}


def draw_case(ctx, index):
    """Writes case `index`'s problem file (and its waypoints-only twin); returns its description."""
    import pinocchio
    import toppra

    rng = np.random.default_rng([ctx["seed"], index])
    u = rng.random()
    if u < 0.6:
        dof = int(rng.integers(2, 8))
        chain_seed = int(rng.integers(0, 2 ** 62))
        branch = 0.0  # serial chains: single arms (see SOAK.md on branched trees)
        urdf = random_urdf(ctx, chain_seed, dof, branch)
        robot = {"kind": "random_chain", "seed": chain_seed, "dof": dof, "branch_probability": branch,
                 "urdf": rel(urdf)}
    else:
        name = "panda" if u < 0.8 else "ur5"
        urdf = BUNDLED[name]
        robot = {"kind": name, "urdf": rel(urdf)}
    model = pinocchio_model(urdf)
    dof = model.nq
    names = list(model.names)[1:]
    prismatic = np.array([is_prismatic(j) for j in list(model.joints)[1:]])
    lo = np.maximum(model.lowerPositionLimit, -math.pi)
    hi = np.minimum(model.upperPositionLimit, math.pi)
    mid = 0.5 * (lo + hi)
    m = int(rng.integers(3, 9))
    waypoints = mid + rng.uniform(-1.0, 1.0, (m, dof)) * 0.45 * (hi - lo)
    ss = np.linspace(0.0, 1.0, m)
    path = toppra.SplineInterpolator(ss, waypoints)
    cs = path.cspl

    has_v, has_a, has_t = rng.random() < 0.7, rng.random() < 0.6, rng.random() < 0.6
    if not (has_a or has_t):
        has_a, has_t = (True, False) if rng.random() < 0.5 else (False, True)
    constraints = {}
    v = limits(rng, dof, prismatic, 0.5, 3.0, 0.2, 1.0)
    a = limits(rng, dof, prismatic, 2.0, 20.0, 1.0, 5.0)
    if has_v:
        constraints["joint_velocity"] = v
    if has_a:
        constraints["joint_acceleration"] = dict(a, discretization="interpolation")
    data = model.createData()
    g_max = np.zeros(dof)
    for s in np.linspace(0.0, 1.0, 201):
        g_max = np.maximum(g_max, np.abs(pinocchio.computeGeneralizedGravity(model, data, path(s))))
    base = np.maximum(g_max, 0.1 * g_max.max())
    base = np.where(base > 0.0, base, 1.0)
    f = log_uniform(rng, 0.9, 4.0)
    tau = f * rng.uniform(1.0, 1.3, dof) * base
    torque = None
    if has_t:
        constraints["joint_torque"] = {
            "lower": (-tau).tolist(), "upper": tau.tolist(), "discretization": "collocation",
            "dry_friction_coef": [0.0] * dof}
        torque = {"scale": f, "gravity_utilisation": float(np.max(g_max / tau))}
    n = int(round(log_uniform(rng, N_MIN, N_MAX)))

    name = "soak_%d_%04d" % (ctx["seed"], index)
    case_dir = os.path.join(ctx["workdir"], "cases")
    file = os.path.join(case_dir, name + ".json")
    spec = {
        "name": name,
        "description": "random soak case %d of master seed %d (bench/peers/soak.py)" % (index, ctx["seed"]),
        "robot": robot["kind"],
        "urdf": os.path.relpath(urdf, case_dir),
        "dof": dof,
        "joint_names": names,
        "waypoints": waypoints.tolist(),
        "path": {"type": "cubic_spline", "bc_type": "not-a-knot", "ss_waypoints": ss.tolist(),
                 "domain": [0.0, 1.0], "breakpoints": cs.x.tolist(), "coefficients": cs.c.tolist(),
                 "coefficients_layout": "c[k][i][j]: power (3-k) of (s - breakpoints[i]) on segment i, joint j"},
        "constraints": constraints,
        "grid": {"N_values": [n], "spacing": "uniform"},
        "boundary": {"sd_start": 0.0, "sd_end": 0.0},
        "metadata": {"soak": {"master_seed": ctx["seed"], "index": index, "robot": robot, "torque": torque}},
    }
    with open(file, "w") as fh:
        json.dump(spec, fh, indent=1)
    own = dict(spec, path={k: spec["path"][k] for k in ("type", "bc_type", "ss_waypoints", "domain")})
    own_file = os.path.join(case_dir, name + "_waypoints.json")
    with open(own_file, "w") as fh:
        json.dump(own, fh, indent=1)
    case = {"index": index, "name": name, "problem_file": rel(file), "robot": robot, "dof": dof,
            "prismatic_joints": int(prismatic.sum()), "waypoints": m, "N": n,
            "constraints": [k for k in ("joint_velocity", "joint_acceleration", "joint_torque") if k in constraints],
            "torque": torque}
    return case, file, own_file, model


# ----------------------------------------------------------------------------------- checks


def rnea_check(ctx, case, model, urdf, rng):
    """Largest |tau Tandem - tau Pinocchio| over 3 random states (q in the limits, v and a in
    [-2, 2]), absolute (N m or N) and relative to max(1, |tau|); and whether the joint orders agree."""
    import pinocchio

    lo = np.maximum(model.lowerPositionLimit, -math.pi)
    hi = np.minimum(model.upperPositionLimit, math.pi)
    states = [(rng.uniform(lo, hi), rng.uniform(-2, 2, model.nv), rng.uniform(-2, 2, model.nv)) for _ in range(3)]
    names = list(model.names)[1:]
    p = subprocess.run([ctx["tandem"], "dynamics", urdf, "--json"], capture_output=True, text=True)
    if p.returncode != 0:
        return {"status": "error", "message": (p.stderr or p.stdout)[-300:]}
    tandem_names = json.loads(p.stdout)["joint_names"]
    if sorted(tandem_names) != sorted(names):
        return {"status": "error", "message": "joint names differ: %s / %s" % (tandem_names, names)}
    # Tandem gets each state in its own joint order; the torques are compared joint by joint (by name).
    perm = [names.index(n) for n in tandem_names]
    sf = os.path.join(ctx["workdir"], "cases", case["name"] + "_states.json")
    with open(sf, "w") as f:
        json.dump([{"q": q[perm].tolist(), "v": v[perm].tolist(), "a": a[perm].tolist()} for q, v, a in states], f)
    p = subprocess.run([ctx["tandem"], "dynamics", urdf, "--states", sf, "--json"], capture_output=True, text=True)
    if p.returncode != 0:
        return {"status": "error", "message": (p.stderr or p.stdout)[-300:]}
    out = json.loads(p.stdout)
    data = model.createData()
    abs_d, rel_d = 0.0, 0.0
    for (q, v, a), r in zip(states, out["results"]):
        ref = pinocchio.rnea(model, data, q, v, a)[perm]
        d = np.abs(np.array(r["tau"]) - ref)
        abs_d = max(abs_d, float(d.max()))
        rel_d = max(rel_d, float(np.max(d / np.maximum(1.0, np.abs(ref)))))
    return {"status": "ok", "max_abs_diff": abs_d, "max_rel_diff": rel_d,
            "joint_order_agrees": tandem_names == names}


def compare_profiles(grid, sd_tp, x_td):
    sd_td = np.sqrt(np.maximum(x_td, 0.0))
    scale = max(float(np.max(sd_tp)), float(np.max(sd_td)), 1e-300)
    d = (sd_td - sd_tp) / scale
    k = int(np.argmax(np.abs(d)))
    return {"sd_diff_over_max_sd_min": float(d.min()), "sd_diff_over_max_sd_max": float(d.max()),
            "sd_diff_largest_at_gridpoint": k, "sd_diff_largest_at_s": float(grid[k])}


def run_case(ctx, index):
    warnings.simplefilter("ignore")
    t0 = time.monotonic()
    case, file, own_file, model = draw_case(ctx, index)
    rng = np.random.default_rng([ctx["seed"], index, 1])
    urdf = os.path.join(ROOT, case["robot"]["urdf"]) if not os.path.isabs(case["robot"]["urdf"]) else case["robot"]["urdf"]
    case["rnea"] = rnea_check(ctx, case, model, urdf, rng)
    n = case["N"]

    t1 = time.monotonic()
    try:
        tp = ToppraProblem(file)
        res = tp.solve(n)
        grid = tp.grid(n)
    except Exception as e:  # a set-up failure is reported, never hidden
        res, grid = {"status": "error", "message": "%s: %s" % (type(e).__name__, e)}, None
    sd_tp = res.pop("sd", None)
    if res.get("status") == "ok" and not math.isfinite(res["duration"]):
        res["status"], res["message"] = "failed", "profile reaches sd = 0 inside the path (infinite duration)"
    res["wall_s"] = time.monotonic() - t1
    case["toppra"] = res

    td = run_tandem(ctx["tandem"], file, "ra", n, 1, ctx["timeout"], profile=True)
    x_td = td.pop("sd_sq", None)
    td.pop("binding", None)
    td.pop("command", None)
    if td.get("status") == "optimal" and td.get("duration") is None:
        td["status"], td["message"] = "no duration", "optimal without a finite duration"
    case["tandem"] = td
    own = run_tandem(ctx["tandem"], own_file, "ra", n, 1, ctx["timeout"])
    case["tandem_own_spline"] = {k: own.get(k) for k in ("status", "duration", "message") if k in own}

    tp_ok = res.get("status") == "ok"
    td_ok = td.get("status") == "optimal"
    case["category"] = ("both_ok" if tp_ok and td_ok else "toppra_only" if tp_ok else
                        "tandem_only" if td_ok else "both_fail")
    if tp_ok and td_ok:
        case["duration_rel_diff"] = (td["duration"] - res["duration"]) / res["duration"]
        case.update(compare_profiles(grid, sd_tp, x_td))
    if td_ok and own.get("status") == "optimal":
        case["own_spline_duration_rel_diff"] = (own["duration"] - td["duration"]) / td["duration"]
    case["wall_s"] = time.monotonic() - t0
    return case


def _worker(args):
    ctx, index = args
    try:
        return run_case(ctx, index)
    except Exception as e:  # the soak records it as a case of its own, never drops it
        import traceback

        return {"index": index, "category": "harness_error", "message": "%s: %s" % (type(e).__name__, e),
                "traceback": traceback.format_exc()[-2000:]}


# ----------------------------------------------------------------------------------- investigation


def utilisation(file, n, x, u):
    """Per-gridpoint constraint utilisation of a profile (x = sd^2 at N + 1 gridpoints, u = sdd
    on N stages), recomputed from the problem file with the path and Pinocchio: max over joints
    of value / bound (bound = upper for values >= 0, |lower| below), for velocity at gridpoints
    0..N, acceleration at s_i with u_i (i < N) and at s_(i+1) with u_i (interpolation row), and
    torque at s_i with u_i (collocation, i < N). Returns the max of each and where."""
    import toppra

    with open(file) as f:
        spec = json.load(f)
    path = toppra.SplineInterpolator(spec["path"]["ss_waypoints"], spec["waypoints"])
    grid = np.linspace(0.0, 1.0, n + 1)
    q, qs, qss = path(grid), path(grid, 1), path(grid, 2)
    x = np.maximum(np.asarray(x, dtype=float), 0.0)
    u = np.asarray(u, dtype=float)
    sd = np.sqrt(x)

    def ratio(val, b):
        lo, hi = np.asarray(b["lower"]), np.asarray(b["upper"])
        return np.max(np.where(val >= 0, val / hi, val / lo), axis=1)

    out = {}
    c = spec["constraints"]

    def record(key, r):
        k = int(np.argmax(r))
        out[key] = {"max": float(r[k]), "at_gridpoint": k}

    if "joint_velocity" in c:
        record("velocity", ratio(qs * sd[:, None], c["joint_velocity"]))
    if "joint_acceleration" in c:
        a = c["joint_acceleration"]
        record("acceleration", ratio(qs[:-1] * u[:, None] + qss[:-1] * x[:-1, None], a))
        record("acceleration_next", ratio(qs[1:] * u[:, None] + qss[1:] * x[1:, None], a))
    if "joint_torque" in c:
        urdf = os.path.join(os.path.dirname(os.path.abspath(file)), spec["urdf"])
        inv = rnea_function(pinocchio_model(urdf, spec["dof"], spec["joint_names"]))
        tau = np.array([inv(q[i], qs[i] * sd[i], qs[i] * u[i] + qss[i] * x[i]) for i in range(n)])
        record("torque", ratio(tau, c["joint_torque"]))
    return out


def investigate(ctx, case):
    """Both profiles of one case again, with their constraint utilisation."""
    file = os.path.join(ROOT, case["problem_file"])
    n = case["N"]
    out = {}
    tp = ToppraProblem(file)
    grid = tp.grid(n)
    import toppra.algorithm as ta

    inst = ta.TOPPRA(tp.constraints, tp.path, grid, solver_wrapper="seidel", parametrizer="ParametrizeSpline")
    sdd, sd, _, K = inst.compute_parameterization(0.0, 0.0, return_data=True)
    if sd is not None:
        out["toppra_utilisation"] = utilisation(file, n, np.asarray(sd) ** 2, sdd)
    else:
        Kf = np.asarray(K, dtype=float)
        bad = [i for i in range(len(Kf)) if not np.all(np.isfinite(Kf[i]))]
        out["toppra_K_undefined_from_gridpoint"] = max(bad) if bad else None
    td = run_tandem(ctx["tandem"], file, "ra", n, 1, ctx["timeout"], profile=True)
    if td.get("status") == "optimal":
        p = subprocess.run([ctx["tandem"], "solve", file, "--method", "ra", "--gridpoints", str(n), "--json"],
                           capture_output=True, text=True)
        obj = json.loads(p.stdout)
        out["tandem_utilisation"] = utilisation(file, n, obj["sd_sq"], obj["sdd"])
        chk = (obj.get("check") or {}).get("at_gridpoints") or {}
        out["tandem_check_at_gridpoints_max_violation"] = chk.get("max_violation")
        if sd is not None:
            sd_td = np.sqrt(np.maximum(np.asarray(obj["sd_sq"]), 0.0))
            sd_tp = np.asarray(sd)
            x_tp, x_tdd = sd_tp ** 2, sd_td ** 2
            tol = 1e-12 * float(max(x_tp.max(), x_tdd.max()))
            # Greedy inversions: stages where Tandem starts higher (or equal) than toppra but ends
            # lower. The greedy step's reach x_i + 2 ds u_max(x_i) then decreases with x_i, so
            # toppra's back-off below the boundary at s_i lets it reach higher at s_(i+1).
            inv = [i for i in range(n) if x_tdd[i] >= x_tp[i] - tol and x_tdd[i + 1] < x_tp[i + 1] - tol]
            out["greedy_inversions"] = {"count": len(inv), "first": inv[:5]}
            interior = slice(1, n)
            out["interior_min_sd_over_max_sd"] = {
                "toppra": float(sd_tp[interior].min() / sd_tp.max()),
                "tandem": float(sd_td[interior].min() / sd_td.max())}
            c_tp = 2.0 * np.diff(grid) / (sd_tp[1:] + sd_tp[:-1])
            c_td = 2.0 * np.diff(grid) / (sd_td[1:] + sd_td[:-1])
            k = int(np.argmax(np.abs(c_td - c_tp)))
            out["largest_stage_time_diff"] = {
                "stage": k, "s": float(grid[k]), "dt_tandem_minus_toppra_over_T": float((c_td[k] - c_tp[k]) / c_tp.sum()),
                "x_toppra": [float(x_tp[k]), float(x_tp[k + 1])], "x_tandem": [float(x_tdd[k]), float(x_tdd[k + 1])]}
            # Where the profiles part: the first gridpoint with a relative difference above 1e-3.
            d = np.abs(sd_td - sd_tp) / max(float(sd_tp.max()), 1e-300)
            big = np.nonzero(d > 1e-3)[0]
            out["gridpoints_sd_diff_above_1e-3"] = [int(big[0]), int(big[-1]), int(len(big))] if len(big) else []
            # toppra's controllable-set upper bounds against Tandem's profile: Tandem above K_i
            # means Tandem's profile is outside what toppra considers controllable.
            Kf = np.asarray(K, dtype=float)
            x_td = np.asarray(obj["sd_sq"])
            excess = (x_td - Kf[:, 1]) / max(float(Kf[:, 1].max()), 1e-300)
            out["tandem_x_above_toppra_K_upper_max_rel"] = float(np.nanmax(excess))
    else:
        out["tandem"] = {k: td.get(k) for k in ("status", "message", "s", "gridpoint", "constraint")}
    return out


# ----------------------------------------------------------------------------------- summary


def quantiles(values):
    if not values:
        return {"count": 0}
    a = np.abs(np.asarray(values))
    return {"count": len(values), "median_abs": float(np.median(a)), "p90_abs": float(np.quantile(a, 0.9)),
            "p99_abs": float(np.quantile(a, 0.99)), "max_abs": float(a.max()), "min_signed": float(np.min(values)),
            "max_signed": float(np.max(values)), "fraction_negative": float(np.mean(np.asarray(values) < 0))}


def summarize(cases):
    counts = {k: sum(1 for c in cases if c["category"] == k) for k in list(CATEGORIES) + ["harness_error"]}
    ok = [c for c in cases if c["category"] == "both_ok"]
    bands = {"all": quantiles([c["duration_rel_diff"] for c in ok])}
    for label, lo, hi in BANDS:
        bands[label] = quantiles([c["duration_rel_diff"] for c in ok if lo <= c["N"] < hi])
    own = [c["own_spline_duration_rel_diff"] for c in cases if "own_spline_duration_rel_diff" in c]
    rnea = [c["rnea"] for c in cases if c.get("rnea", {}).get("status") == "ok"]
    by_robot = {}
    for c in cases:
        if "robot" not in c:
            continue
        r = by_robot.setdefault(c["robot"]["kind"], {k: 0 for k in CATEGORIES})
        r[c["category"]] = r.get(c["category"], 0) + 1
    return {
        "cases": len(cases),
        "counts": counts,
        "duration_rel_diff_tandem_minus_toppra": bands,
        "by_robot": by_robot,
        "rnea_vs_pinocchio": {
            "robots_checked": len(rnea),
            "max_abs_diff": max((r["max_abs_diff"] for r in rnea), default=None),
            "max_rel_diff": max((r["max_rel_diff"] for r in rnea), default=None),
            "joint_order_disagreements": sum(1 for r in rnea if not r["joint_order_agrees"]),
            "errors": sum(1 for c in cases if c.get("rnea", {}).get("status") == "error"),
        },
        "own_spline_vs_coefficients": quantiles(own),
    }


def worst(cases, k, n_min=0):
    ok = [c for c in cases if c["category"] == "both_ok" and c["N"] >= n_min]
    return sorted(ok, key=lambda c: -abs(c["duration_rel_diff"]))[:k]


def case_line(c):
    tp, td = c.get("toppra", {}), c.get("tandem", {})
    return "| %d | %s | %s | %d | %d | %s | %s | %s | %s | %s | %s |" % (
        c["index"], c["robot"]["kind"], c["dof"], c["waypoints"], c["N"],
        ", ".join(k.replace("joint_", "") for k in c["constraints"]),
        fmt((c.get("torque") or {}).get("gravity_utilisation"), ".3f"),
        tp.get("return_code") or tp.get("status"),
        td.get("status"), fmt(c.get("duration_rel_diff"), ".2e"), "`%s`" % c["problem_file"])


def markdown(meta, summary, cases, notes):
    L = ["# Random soak: Tandem RA against toppra 0.6.10", ""]
    L.append("Generated by `bench/peers/soak.py` on %s; do not edit the tables by hand (the *Findings* section "
             "comes from `bench/peers/soak_notes.md`). How to rerun: `bench/peers/README.md`, section *Random soak*." %
             meta["date"])
    L.append("")
    L.append("```")
    L.append("$ %s" % meta["command"])
    L.append("master seed %d, %d cases, %d worker processes, %.1f min wall clock in this run%s" % (
        meta["seed"], summary["cases"], meta["jobs"], meta["run_wall_s"] / 60.0,
        " (resumed: %d cases from earlier runs)" % meta["resumed_cases"] if meta["resumed_cases"] else ""))
    L.append("$ nproc; %s; load average before / after" % meta.get("lscpu_command", "lscpu | head -n 3"))
    L.append(meta["nproc"])
    L.append(meta["lscpu_head"])
    L.append("%s / %s" % (meta["loadavg_before"], meta["loadavg_after"]))
    L.append("```")
    L.append("")
    L.append("Versions: %s. Tandem: `%s` (release), %s." % (
        ", ".join("%s %s" % kv for kv in meta["versions"].items()), meta["tandem_binary"], meta["tandem_source"]))
    L.append("")
    L.append("## Outcomes")
    L.append("")
    L.append("| outcome | cases |")
    L.append("|---|---:|")
    for k, label in CATEGORIES.items():
        L.append("| %s | %d |" % (label, summary["counts"][k]))
    if summary["counts"]["harness_error"]:
        L.append("| harness error (the script failed on the case) | %d |" % summary["counts"]["harness_error"])
    L.append("")
    L.append("By robot:")
    L.append("")
    L.append("| robot | (1) | (2) | (3) | (4) |")
    L.append("|---|---:|---:|---:|---:|")
    for r, v in sorted(summary["by_robot"].items()):
        L.append("| %s | %d | %d | %d | %d |" % (r, v.get("toppra_only", 0), v.get("both_ok", 0),
                                                 v.get("tandem_only", 0), v.get("both_fail", 0)))
    L.append("")
    L.append("## Duration differences (both succeed)")
    L.append("")
    L.append("rel diff = (T Tandem - T toppra) / T toppra, T = sum 2 ds / (sd_i + sd_(i+1)) for both. toppra backs off "
             "up to ~1e-4 relative below the controllable-set boundary at each forward step, so Tandem's T is "
             "expected a little shorter (negative rel diff).")
    L.append("")
    L.append("| N band | cases | median abs | p90 abs | p99 abs | max abs | min signed | max signed | share negative |")
    L.append("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for band, q in summary["duration_rel_diff_tandem_minus_toppra"].items():
        if q["count"] == 0:
            L.append("| %s | 0 | - | - | - | - | - | - | - |" % band)
            continue
        L.append("| %s | %d | %.1e | %.1e | %.1e | %.1e | %.1e | %.1e | %.2f |" % (
            band, q["count"], q["median_abs"], q["p90_abs"], q["p99_abs"], q["max_abs"], q["min_signed"],
            q["max_signed"], q["fraction_negative"]))
    L.append("")
    r = summary["rnea_vs_pinocchio"]
    L.append("## Model checks")
    L.append("")
    L.append("- RNEA, Tandem (`tandem dynamics --states`) against Pinocchio, 3 random states per case (q in the limits, "
             "v and a in [-2, 2]): %d cases checked, largest |difference| %s N m (or N), largest relative "
             "(to max(1, |tau|)) %s; joint order disagreements: %d; errors: %d." % (
                 r["robots_checked"], fmt(r["max_abs_diff"], ".1e"), fmt(r["max_rel_diff"], ".1e"),
                 r["joint_order_disagreements"], r["errors"]))
    o = summary["own_spline_vs_coefficients"]
    if o["count"]:
        L.append("- Tandem's own not-a-knot spline through the waypoints against scipy's coefficients (Tandem RA "
                 "duration, same N): %d cases, median |rel diff| %.1e, max %.1e." % (o["count"], o["median_abs"], o["max_abs"]))
    L.append("")
    head = ("| case | robot | dof | waypoints | N | limits | gravity / torque limit | toppra | Tandem | rel diff | "
            "problem file |")
    sep = "|---:|---|---:|---:|---:|---|---:|---|---|---:|---|"
    for title, sel in (("Cases (1): toppra succeeds, Tandem does not", [c for c in cases if c["category"] == "toppra_only"]),
                       ("Largest duration differences, all N", worst(cases, 10)),
                       ("Largest duration differences, N >= 1000", worst(cases, 10, 1000))):
        L.append("## %s" % title)
        L.append("")
        if not sel:
            L.append("None.")
            L.append("")
            continue
        L.append(head)
        L.append(sep)
        for c in sel:
            L.append(case_line(c))
        L.append("")
    L.append("## Cases (3): Tandem succeeds, toppra does not")
    L.append("")
    three = [c for c in cases if c["category"] == "tandem_only"]
    if not three:
        L.append("None.")
    else:
        L.append(head)
        L.append(sep)
        for c in three:
            L.append(case_line(c))
    L.append("")
    L.append("## Cases (4): both fail")
    L.append("")
    four = [c for c in cases if c["category"] == "both_fail"]
    reasons = {}
    for c in four:
        key = "toppra %s / Tandem %s" % (c["toppra"].get("return_code") or c["toppra"].get("status"), c["tandem"].get("status"))
        reasons[key] = reasons.get(key, 0) + 1
    L.append("%d cases: %s. Gravity / torque limit among them: %s." % (
        len(four), ", ".join("%s: %d" % kv for kv in sorted(reasons.items())) or "-",
        ", ".join(fmt((c.get("torque") or {}).get("gravity_utilisation"), ".3f") for c in four) or "-"))
    L.append("")
    inv = [c for c in cases if "investigation" in c]
    if inv:
        L.append("## Investigated cases (constraint utilisation recomputed with Pinocchio)")
        L.append("")
        L.append("max over the path of value / limit for each constraint; 1 = the limit is reached. *gp > 1e-3* = "
                 "first, last gridpoint and number of gridpoints where |sd Tandem - sd toppra| / max sd > 1e-3; "
                 "*x over K* = largest (x Tandem - toppra's K upper) / max K upper.")
        L.append("")
        L.append("*inversions* = stages where Tandem's x starts >= toppra's and ends below it (the greedy reach "
                 "x_i + 2 ds u_max(x_i) decreasing in x_i), count and first; *dip* = smallest interior sd / max sd, "
                 "toppra / Tandem; *worst stage* = the stage whose time differs most, its s and share of T.")
        L.append("")
        L.append("| case | N | rel diff | toppra util (vel / acc / acc next / torque) | Tandem util | Tandem max violation at gridpoints | gp > 1e-3 | x over K | inversions | dip | worst stage |")
        L.append("|---:|---:|---:|---|---|---|---|---:|---|---|---|")

        def u(d):
            if not d:
                return "-"
            return " / ".join(fmt(d[k]["max"], ".6f") if k in d else "-"
                              for k in ("velocity", "acceleration", "acceleration_next", "torque"))

        for c in inv:
            i = c["investigation"]
            chk = i.get("tandem_check_at_gridpoints_max_violation")
            chk = ", ".join("%s %.0e" % (k, v) for k, v in sorted(chk.items()) if v) or "0" if chk else "-"
            gi, dip, ws = i.get("greedy_inversions"), i.get("interior_min_sd_over_max_sd"), i.get("largest_stage_time_diff")
            L.append("| %d | %d | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
                c["index"], c["N"], fmt(c.get("duration_rel_diff"), ".2e"), u(i.get("toppra_utilisation")),
                u(i.get("tandem_utilisation")), chk,
                i.get("gridpoints_sd_diff_above_1e-3", "-"), fmt(i.get("tandem_x_above_toppra_K_upper_max_rel"), ".1e"),
                "%d %s" % (gi["count"], gi["first"]) if gi else "-",
                "%.1e / %.1e" % (dip["toppra"], dip["tandem"]) if dip else "-",
                "%d (s %.3f, %+.1e)" % (ws["stage"], ws["s"], ws["dt_tandem_minus_toppra_over_T"]) if ws else "-"))
        L.append("")
    if notes:
        L.append("## Findings")
        L.append("")
        L.append(notes.strip())
        L.append("")
    return "\n".join(L)


# ----------------------------------------------------------------------------------- main


def save_case(case, dest):
    """Copies a case's problem file (and its random URDF) under dest, with the urdf field
    rewritten relative to dest."""
    os.makedirs(dest, exist_ok=True)
    src = os.path.join(ROOT, case["problem_file"])
    with open(src) as f:
        spec = json.load(f)
    urdf = os.path.normpath(os.path.join(os.path.dirname(src), spec["urdf"]))
    if case["robot"]["kind"] == "random_chain":
        shutil.copy(urdf, os.path.join(dest, os.path.basename(urdf)))
        urdf = os.path.join(dest, os.path.basename(urdf))
    spec["urdf"] = os.path.relpath(urdf, dest)
    out = os.path.join(dest, os.path.basename(src))
    with open(out, "w") as f:
        json.dump(spec, f, indent=1)
        f.write("\n")
    return rel(out)


def main():
    target = os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target"))
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cases", type=int, default=1000, help="number of random problems (indices 0 .. cases-1)")
    ap.add_argument("--seed", type=int, default=None, help="master seed (default: drawn from os.urandom, printed)")
    ap.add_argument("--jobs", type=int, default=2, help="worker processes (at most 2 on the shared machine)")
    ap.add_argument("--only", default=None, help="comma-separated case indices to (re)run, e.g. 17,230")
    ap.add_argument("--tandem", default=os.path.join(target, "release", "tandem"))
    examples = [os.path.join(target, p, "examples", "random_urdf") for p in ("release", "debug")]
    ap.add_argument("--random-urdf", default=next((e for e in examples if os.path.exists(e)), examples[0]),
                    help="the tandem-model example binary (cargo build [--release] -p tandem-model --example "
                         "random_urdf; default: the release build, else the debug one)")
    ap.add_argument("--workdir", default=os.path.join(ROOT, "target", "peers-soak"),
                    help="problem files, URDFs and the resumable results (default <repo>/target/peers-soak)")
    ap.add_argument("--timeout", type=int, default=300, help="per Tandem command, s")
    ap.add_argument("--investigate", type=int, default=10,
                    help="investigate this many of the largest differences (all N and N >= 1000) and every case (1)")
    ap.add_argument("--save-cases", default=None,
                    help="comma-separated case indices to copy to bench/peers/soak_cases/ as reproducers")
    ap.add_argument("--source", default=None, help="which Tandem sources the binary was built from (recorded)")
    ap.add_argument("--notes", default=os.path.join(HERE, "soak_notes.md"),
                    help="hand-written findings appended to SOAK.md")
    ap.add_argument("--out-json", default=os.path.join(HERE, "soak_results.json"))
    ap.add_argument("--out-md", default=os.path.join(HERE, "SOAK.md"))
    ap.add_argument("--report-only", action="store_true",
                    help="rewrite SOAK.md from --out-json and --notes (after editing the findings) and save "
                         "--save-cases; run nothing")
    args = ap.parse_args()

    if args.report_only:
        with open(args.out_json) as f:
            res = json.load(f)
        notes = open(args.notes).read() if args.notes and os.path.exists(args.notes) else ""
        good = [c for c in res["cases"] if c["category"] != "harness_error"]
        if args.save_cases:
            by_index = {c["index"]: c for c in good}
            for i in (int(x) for x in args.save_cases.split(",")):
                print("saved %s" % save_case(by_index[i], os.path.join(HERE, "soak_cases")))
        with open(args.out_md, "w") as f:
            f.write(markdown(res["meta"], res["summary"], good, notes))
        print("wrote %s" % rel(args.out_md))
        return

    seed = args.seed if args.seed is not None else int.from_bytes(os.urandom(4), "little")
    print("master seed %d" % seed, flush=True)
    jobs = max(1, min(args.jobs, 2))
    for tool in (args.tandem, args.random_urdf):
        if not os.path.exists(tool):
            sys.exit("%s not found (cargo build --release -p tandem-cli; cargo build --release -p tandem-model "
                     "--example random_urdf)" % tool)
    workdir = os.path.join(os.path.abspath(args.workdir), "seed-%d" % seed)
    for d in ("cases", "urdf"):
        os.makedirs(os.path.join(workdir, d), exist_ok=True)
    ctx = {"seed": seed, "workdir": workdir, "tandem": os.path.abspath(args.tandem),
           "random_urdf": os.path.abspath(args.random_urdf), "timeout": args.timeout}
    store = os.path.join(workdir, "results.jsonl")
    done = {}
    if os.path.exists(store):
        with open(store) as f:
            for line in f:
                if line.strip():
                    c = json.loads(line)
                    done[c["index"]] = c
    if args.only:
        todo = [int(x) for x in args.only.split(",")]
    else:
        todo = [i for i in range(args.cases) if i not in done]
    resumed = sum(1 for i in range(args.cases) if i in done and i not in todo)
    print("%d cases to run, %d already in %s" % (len(todo), resumed, rel(store)), flush=True)

    dirty = dirty_files(ROOT)
    meta = {
        "command": " ".join(["bench/peers/soak.py"] + [shlex.quote(a) for a in sys.argv[1:]]),
        "seed": seed, "jobs": jobs,
        "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M:%S UTC"),
        "nproc": sh("nproc"), "lscpu_command": LSCPU, "lscpu_head": sh(LSCPU), "uname": sh("uname -srm"),
        "loadavg_before": " ".join("%.2f" % x for x in os.getloadavg()),
        "versions": versions(), "tandem_binary": in_target(args.tandem, target),
        "tandem_source": args.source or "built from the work tree at %s%s" % (
            sh("git -C %s rev-parse HEAD" % ROOT), " (uncommitted changes in: %s)" % ", ".join(dirty) if dirty else ""),
    }
    t0 = time.monotonic()
    with open(store, "a") as out:
        pool = multiprocessing.get_context("fork").Pool(jobs) if jobs > 1 else None
        it = pool.imap_unordered(_worker, [(ctx, i) for i in todo]) if pool else map(_worker, [(ctx, i) for i in todo])
        for k, c in enumerate(it, 1):
            done[c["index"]] = c
            out.write(json.dumps(c) + "\n")
            out.flush()
            if c["category"] == "harness_error":
                print("case %d: HARNESS ERROR %s" % (c["index"], c["message"]), flush=True)
                continue
            print("[%d/%d %.0fs] case %d %s dof %d N %d %s: toppra %s, Tandem %s, rel diff %s" % (
                k, len(todo), time.monotonic() - t0, c["index"], c["robot"]["kind"], c["dof"], c["N"],
                "+".join(x.replace("joint_", "")[:3] for x in c["constraints"]),
                c["toppra"].get("return_code") or c["toppra"].get("status"), c["tandem"].get("status"),
                fmt(c.get("duration_rel_diff"), ".1e")), flush=True)
        if pool:
            pool.close()
            pool.join()
    meta["run_wall_s"] = time.monotonic() - t0
    meta["resumed_cases"] = resumed
    meta["loadavg_after"] = " ".join("%.2f" % x for x in os.getloadavg())

    cases = [done[i] for i in sorted(done) if i < args.cases or (args.only and i in todo)]
    good = [c for c in cases if c["category"] != "harness_error"]
    picked = {c["index"] for c in good if c["category"] == "toppra_only"}
    picked |= {c["index"] for c in worst(good, args.investigate)}
    picked |= {c["index"] for c in worst(good, args.investigate, 1000)}
    for c in good:
        if c["index"] in picked:
            print("investigating case %d" % c["index"], flush=True)
            try:
                c["investigation"] = investigate(ctx, c)
            except Exception as e:
                c["investigation"] = {"error": "%s: %s" % (type(e).__name__, e)}
    if args.save_cases:
        for i in (int(x) for x in args.save_cases.split(",")):
            print("saved %s" % save_case(done[i], os.path.join(HERE, "soak_cases")))
    meta, cases = portable(meta, ROOT, target), portable(cases, ROOT, target)
    good = [c for c in cases if c["category"] != "harness_error"]
    summary = summarize(cases)
    notes = open(args.notes).read() if args.notes and os.path.exists(args.notes) else ""
    with open(args.out_json, "w") as f:
        f.write('{"meta": %s,\n "summary": %s,\n "cases": [\n' % (json.dumps(meta, indent=1), json.dumps(summary, indent=1)))
        f.write(",\n".join("  " + json.dumps(c) for c in cases))
        f.write("\n ]}\n")
    with open(args.out_md, "w") as f:
        f.write(markdown(meta, summary, good, notes))
    print(json.dumps(summary["counts"]))
    print(json.dumps(summary["duration_rel_diff_tandem_minus_toppra"], indent=1))
    print("wrote %s and %s" % (rel(args.out_json), rel(args.out_md)))


if __name__ == "__main__":
    main()
