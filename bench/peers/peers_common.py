"""What the peers' scripts share: toppra 0.6.10 set up from a problem file exactly as the shared
fixtures' `call` field records it, Tandem's `tandem solve <problem.json> --json` as a subprocess,
the duration formula and the versions of the Python packages.

Used by `toppra_time.py` (speed comparison) and `soak.py` (random soak). The toppra side:
``toppra.SplineInterpolator(ss_waypoints, waypoints)`` (scipy not-a-knot cubic),
``JointVelocityConstraint``, ``JointAccelerationConstraint`` (interpolation unless the file says
otherwise), ``JointTorqueConstraint`` (Pinocchio 4.1.0 RNEA, collocation unless the file says
otherwise), the ``seidel`` solver wrapper, ``ParametrizeSpline``, grid ``numpy.linspace`` over the
path domain.
"""

import json
import os
import platform
import statistics
import subprocess
import time

import numpy as np


def stats_ms(seconds):
    ms = [s * 1e3 for s in seconds]
    return {"median": statistics.median(ms), "min": min(ms), "repeats": len(ms)}


def duration(grid, sd):
    sd = np.asarray(sd, dtype=float)
    return float(np.sum(2.0 * np.diff(grid) / (sd[1:] + sd[:-1])))


# ----------------------------------------------------------------------------------- toppra


class ToppraProblem:
    """Path and constraint objects of one problem file, built once."""

    def __init__(self, problem_file):
        import toppra
        import toppra.constraint as tc

        with open(problem_file) as f:
            spec = json.load(f)
        self.problem_file = problem_file
        self.spec = spec
        self.name = spec["name"]
        self.path = toppra.SplineInterpolator(
            np.asarray(spec["path"]["ss_waypoints"], dtype=float),
            np.asarray(spec["waypoints"], dtype=float),
        )
        c = spec["constraints"]
        self.constraints = []
        self.kinds = []
        if "joint_velocity" in c:
            v = c["joint_velocity"]
            self.constraints.append(
                tc.JointVelocityConstraint(np.array([v["lower"], v["upper"]], dtype=float).T)
            )
            self.kinds.append("velocity")
        if "joint_acceleration" in c:
            a = c["joint_acceleration"]
            scheme = discretization(tc, a.get("discretization", "interpolation"))
            self.constraints.append(
                tc.JointAccelerationConstraint(
                    np.array([a["lower"], a["upper"]], dtype=float).T,
                    discretization_scheme=scheme,
                )
            )
            self.kinds.append("acceleration (%s)" % a.get("discretization", "interpolation"))
        if "joint_torque" in c:
            t = c["joint_torque"]
            urdf = os.path.join(os.path.dirname(os.path.abspath(problem_file)), spec["urdf"])
            model = pinocchio_model(urdf, spec["dof"], spec.get("joint_names"))
            inv_dyn = rnea_function(model)

            fs = t.get("dry_friction_coef") or [0.0] * spec["dof"]
            self.constraints.append(
                tc.JointTorqueConstraint(
                    inv_dyn,
                    np.array([t["lower"], t["upper"]], dtype=float).T,
                    np.asarray(fs, dtype=float),
                    discretization_scheme=discretization(tc, t.get("discretization", "collocation")),
                )
            )
            self.kinds.append("torque (pinocchio rnea, %s)" % t.get("discretization", "collocation"))
        b = spec.get("boundary", {})
        self.sd_start = float(b.get("sd_start", 0.0))
        self.sd_end = float(b.get("sd_end", 0.0))

    def solve_once(self, grid):
        """One solve as the fixtures' `call`: (wall, cpu) seconds of the constructor and of
        compute_parameterization, the return code and sd."""
        import toppra.algorithm as ta

        w0, c0 = time.perf_counter(), time.thread_time()
        inst = ta.TOPPRA(
            self.constraints, self.path, grid, solver_wrapper="seidel", parametrizer="ParametrizeSpline"
        )
        w1, c1 = time.perf_counter(), time.thread_time()
        sdd, sd, v, K = inst.compute_parameterization(self.sd_start, self.sd_end, return_data=True)
        w2, c2 = time.perf_counter(), time.thread_time()
        return (w1 - w0, w2 - w1), (c1 - c0, c2 - c1), inst.problem_data.return_code.name, sd

    def grid(self, n):
        """The N + 1 uniform gridpoints over the path domain (numpy.linspace)."""
        return np.linspace(self.path.path_interval[0], self.path.path_interval[1], n + 1)

    def solve(self, n):
        """One solve on N stages: status ("ok", "failed" or "error"), toppra's return code, sd
        and the duration (ok only), the exception text (error only)."""
        grid = self.grid(n)
        try:
            _, _, code, sd = self.solve_once(grid)
        except Exception as e:  # report, never hide
            return {"status": "error", "message": "%s: %s" % (type(e).__name__, e)}
        out = {"status": "ok" if code == "Ok" and sd is not None else "failed", "return_code": code}
        if out["status"] == "ok":
            out["sd"] = np.asarray(sd, dtype=float)
            out["duration"] = duration(grid, sd)
        return out

    def time(self, n, repeats):
        grid = self.grid(n)
        t = {clock: {"init": [], "solve": [], "total": []} for clock in ("wall", "cpu")}
        code, sd = None, None
        try:
            self.solve_once(grid)  # warm-up (not recorded)
            for _ in range(repeats):
                wall, cpu, code, sd = self.solve_once(grid)
                for clock, (ti, ts) in (("wall", wall), ("cpu", cpu)):
                    t[clock]["init"].append(ti)
                    t[clock]["solve"].append(ts)
                    t[clock]["total"].append(ti + ts)
        except Exception as e:  # report, never hide
            return {"status": "error", "message": "%s: %s" % (type(e).__name__, e)}
        out = {"status": "ok" if code == "Ok" and sd is not None else "failed", "return_code": code}
        if out["status"] == "ok":
            out["duration"] = duration(grid, sd)
        for clock in ("wall", "cpu"):
            out[clock] = {"%s_ms" % k: stats_ms(v) for k, v in t[clock].items()}
        return out


def pinocchio_model(urdf, dof=None, joint_names=None):
    """Pinocchio's model of a URDF (fixed base), checked against the problem file's dof and joint
    order: a mismatch would compare different robots."""
    import pinocchio

    model = pinocchio.buildModelFromUrdf(urdf)
    if dof is not None and model.nq != dof:
        raise ValueError("%s: URDF has nq=%d, file says dof=%d" % (urdf, model.nq, dof))
    names = list(model.names)[1:]
    if joint_names and names != list(joint_names):
        raise ValueError("%s: Pinocchio's joint order %s differs from the file's %s" % (urdf, names, joint_names))
    return model


def rnea_function(model):
    """toppra's inverse dynamics callback: ``pinocchio.rnea(model, data, q, qd, qdd)``."""
    import pinocchio

    data = model.createData()

    def inv_dyn(q, qd, qdd):
        return pinocchio.rnea(model, data, q, qd, qdd)

    return inv_dyn


def discretization(tc, name):
    if name == "interpolation":
        return tc.DiscretizationType.Interpolation
    if name == "collocation":
        return tc.DiscretizationType.Collocation
    raise ValueError("unknown discretization %r" % name)


# ----------------------------------------------------------------------------------- Tandem


def run_tandem(binary, problem_file, method, n, repeats, timeout, profile=False, certify=False):
    """`tandem solve <problem_file> --method M --gridpoints N --repeat K --certify off|on --json`:
    status, exit code, duration and timing (optimal), message (otherwise); with profile=True also
    `sd_sq` and `binding` of an optimal solve and the `s`, `gridpoint` and `constraint` of an
    infeasible one. certify=False (the default) gives the planner's own plan, like toppra's; with
    certify=True the result also has `certification` (certified, rounds, time_ms: the dense check
    and the repair of the one certified plan, after the K timed solves)."""
    cmd = [binary, "solve", problem_file, "--method", method, "--gridpoints", str(n),
           "--repeat", str(repeats), "--certify", "on" if certify else "off", "--json"]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    start = time.monotonic()
    out, err = b"", b""
    try:
        out, err = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        p.kill()
        p.communicate()
        return {"status": "timeout", "message": "no answer within %d s" % timeout, "command": " ".join(cmd)}
    wall = time.monotonic() - start
    rc = p.returncode
    try:
        obj = json.loads(out.decode())
    except ValueError:
        return {"status": "error", "exit_code": rc, "message": (err or out).decode()[-500:],
                "command": " ".join(cmd)}
    res = {"status": obj.get("status", "error"), "exit_code": rc, "command": " ".join(cmd),
           "wall_s": wall}
    if rc == 0 and obj.get("status") == "optimal":
        res["duration"] = obj["duration"]
        res["solve_ms"] = {
            "median": obj["timing"]["solve_ms_median"],
            "min": obj["timing"]["solve_ms_min"],
            "repeats": obj["timing"].get("repeats", repeats),
        }
        c = obj.get("certification")
        if certify and c is not None:
            res["certification"] = {k: c.get(k) for k in (
                "certified", "rounds", "time_ms", "duration", "uncertified_duration", "price_percent",
                "gridpoints_added", "violation", "uncertified_violation")}
        if profile:
            res["sd_sq"] = np.asarray(obj["sd_sq"], dtype=float)
            res["binding"] = obj.get("binding")
    else:
        res["message"] = obj.get("message", "")
        if "not part of this build" in res["message"]:
            res["status"] = "not available"
        if profile:
            for k in ("s", "gridpoint", "constraint"):
                res[k] = obj.get(k)
    return res


# ----------------------------------------------------------------------------------- misc


def sh(cmd):
    try:
        return subprocess.run(cmd, shell=True, capture_output=True, text=True, timeout=30).stdout.strip()
    except Exception as e:
        return "(%s failed: %s)" % (cmd, e)


def dirty_files(root):
    """Tracked files with uncommitted changes in the work tree at root."""
    out = subprocess.run(["git", "-C", root, "status", "--porcelain", "--untracked-files=no"],
                         capture_output=True, text=True).stdout
    return [line[3:] for line in out.splitlines() if line.strip()]


def portable(obj, root, target=None):
    """obj (JSON-like) with every path of this machine made portable: the cargo target dir
    becomes `$CARGO_TARGET_DIR`, the repository root becomes a relative path (the recorded
    commands then read as run from the repository)."""
    if isinstance(obj, dict):
        return {k: portable(v, root, target) for k, v in obj.items()}
    if isinstance(obj, list):
        return [portable(v, root, target) for v in obj]
    if isinstance(obj, str):
        if target:
            obj = obj.replace(os.path.abspath(target) + os.sep, "$CARGO_TARGET_DIR/")
        return obj.replace(os.path.abspath(root) + os.sep, "")
    return obj


def versions():
    import importlib.metadata as md

    out = {"python": platform.python_version()}
    for pkg in ["toppra", "pin", "numpy", "scipy"]:
        try:
            out[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            out[pkg] = None
    return out


def fmt(v, spec=".3f"):
    return "-" if v is None else format(v, spec)


def main(argv):
    """`peers_common.py portable FILE.json...`: rewrites each file with portable() paths (root:
    this repository; target: $CARGO_TARGET_DIR), for results written by tools outside Python (the
    copp bench)."""
    import sys

    if len(argv) < 2 or argv[0] != "portable":
        sys.exit("usage: peers_common.py portable FILE.json...")
    root = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
    for name in argv[1:]:
        with open(name) as f:
            obj = json.load(f)
        with open(name, "w") as f:
            json.dump(portable(obj, root, os.environ.get("CARGO_TARGET_DIR")), f, indent=2)
            f.write("\n")


if __name__ == "__main__":
    import sys

    main(sys.argv[1:])
